//! Expectations: named checks a scenario file carries in its `expect` section, each on a
//! figure of the run's summary, on a telemetry column over a window, or on an event, with a
//! tolerance and an optional source (the published result it reproduces). `hydro-headless
//! test` and [`crate::check`] run the scenario and evaluate them.
//!
//! ```ron
//! expect: [
//!     (
//!         name: "turning diameter",
//!         of: Figure("turning_diameter"),
//!         expected: Near(value: 15.9, tolerance: Abs(0.5)),
//!         kind: Validation,
//!         source: "Prestero 2001, §6.2",
//!     ),
//!     (
//!         name: "holds depth",
//!         of: Series(column: "z", minus: "setpoint.depth", stat: MaxAbs, from: 30.0),
//!         expected: AtMost(0.05),
//!     ),
//!     (name: "stays sound", of: Event(Diverges), expected: Is(false)),
//! ]
//! ```
//!
//! Values are in the figure's or the column's SI unit (angles in radians, except the
//! summary's `*_deg` figures).

use serde::{Deserialize, Serialize};

use bevy_hydrodynamics::model::SpecError;

/// The error about `field`.
fn bad(field: &str, message: String) -> SpecError {
    SpecError {
        field: field.to_string(),
        message,
    }
}

/// One named check of a run.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Expectation {
    /// What the check is called in the report (unique in the file).
    pub name: String,
    /// What is measured.
    pub of: Measure,
    /// What it must be.
    pub expected: Expected,
    /// Whether the expected value is a published result or today's value pinned.
    #[serde(default)]
    pub kind: CheckKind,
    /// Where the expected value comes from (a citation: seed, section, table or figure);
    /// required for a [`CheckKind::Validation`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// In a fleet: the member it is about; without it, every member is checked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<String>,
}

/// What a check measures.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum Measure {
    /// A figure of the run's summary (`summary.json`), by its path there:
    /// `turning_diameter`, `cross_track.rms`, `setpoint_changes[0].rise_time`
    /// ([`FIGURES`] lists them with their units).
    Figure(String),
    /// A statistic of a telemetry column over the rows `telemetry.csv` holds from `from` to
    /// `to` \[s\] (both included; the whole run without them).
    Series {
        /// The column, as the CSV's header names it (`z`, `theta`, `propeller.thrust`).
        column: String,
        /// Another column subtracted from it row by row (`setpoint.depth`: the depth error);
        /// the difference of two angles (columns in rad) is wrapped to (−π, π].
        #[serde(default, skip_serializing_if = "Option::is_none")]
        minus: Option<String>,
        /// The statistic.
        stat: Stat,
        /// Start of the window \[s\].
        #[serde(default, skip_serializing_if = "Option::is_none")]
        from: Option<f64>,
        /// End of the window \[s\].
        #[serde(default, skip_serializing_if = "Option::is_none")]
        to: Option<f64>,
    },
    /// Something that happens or not (expected with [`Expected::Is`]).
    Event(Event),
}

/// A statistic of a column over a window (rows whose value is not a number, a sensor
/// without a reading, are left out).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stat {
    /// The largest value.
    Max,
    /// The smallest value.
    Min,
    /// The largest |value|.
    MaxAbs,
    /// The mean.
    Mean,
    /// The root mean square.
    Rms,
    /// The largest minus the smallest value.
    Range,
    /// The first value in the window.
    First,
    /// The last value in the window.
    Last,
    /// The last minus the first value in the window (`z`: the depth gained).
    Change,
}

/// Something that happens in a run, or not.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub enum Event {
    /// The run diverges (the scenario's `divergence` limits, or a state that is not a number).
    Diverges,
    /// The mission's guidance passes waypoint `k` (0 is the start) and moves on to the next.
    ReachesWaypoint(usize),
    /// A sensor column has a reading at some time (`dvl.u`: the DVL locks on the bottom).
    Reads(String),
}

/// What a measured value must be.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum Expected {
    /// Within `tolerance` of `value`.
    Near {
        /// The expected value.
        value: f64,
        /// How far from it the measured value may be.
        tolerance: Tolerance,
    },
    /// At most this.
    AtMost(f64),
    /// At least this.
    AtLeast(f64),
    /// In this closed interval.
    Between(f64, f64),
    /// An [`Measure::Event`] happens (`true`) or not.
    Is(bool),
    /// Below the same figure of another scenario (its file, relative to this one's folder):
    /// a published ordering, such as "case 2 turns tightest".
    LessThanIn(String),
    /// Above the same figure of another scenario.
    GreaterThanIn(String),
}

impl Expected {
    /// The other scenario file a comparison names.
    pub fn other_scenario(&self) -> Option<&str> {
        match self {
            Expected::LessThanIn(f) | Expected::GreaterThanIn(f) => Some(f),
            _ => None,
        }
    }
}

/// A tolerance.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub enum Tolerance {
    /// Absolute, in the measured value's unit.
    Abs(f64),
    /// Relative to |value|: 0.05 is 5 %.
    Rel(f64),
}

/// The two kinds of check, told apart in every report.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum CheckKind {
    /// The expected value is a published result (its `source` cites it).
    Validation,
    /// The expected value is a closed form worked out from the vehicle file's own numbers
    /// (its `source` gives it): a check of the physics, not of a published result.
    Analytic,
    /// The expected value is what the code produced when the check was written (no published
    /// number): a change that moves it fails, which says nothing of who is right.
    #[default]
    Regression,
}

impl CheckKind {
    /// `validation`, `analytic` or `regression`.
    pub fn label(self) -> &'static str {
        match self {
            CheckKind::Validation => "validation",
            CheckKind::Analytic => "analytic",
            CheckKind::Regression => "regression",
        }
    }
}

/// The summary's figures a check may name, with their units; `[N]` stands for an index.
pub const FIGURES: &[(&str, &str)] = &[
    ("steps", ""),
    ("duration", "s"),
    ("steady_u", "m/s"),
    ("steady_v", "m/s"),
    ("steady_speed", "m/s"),
    ("steady_yaw_rate", "rad/s"),
    ("steady_yaw_rate_deg", "deg/s"),
    ("turning_diameter", "m"),
    ("steady_glide_angle", "rad"),
    ("steady_glide_angle_deg", "deg"),
    ("final_depth_change", "m"),
    ("max_depth_excursion", "m"),
    ("max_abs_pitch", "rad"),
    ("max_abs_pitch_deg", "deg"),
    ("setpoint_changes[N].t", "s"),
    ("setpoint_changes[N].from", ""),
    ("setpoint_changes[N].to", ""),
    ("setpoint_changes[N].rise_time", "s"),
    ("setpoint_changes[N].settling_time", "s"),
    ("setpoint_changes[N].overshoot_percent", "%"),
    ("setpoint_changes[N].steady_state_error", ""),
    ("cross_track.rms", "m"),
    ("cross_track.max", "m"),
    ("station_error.rms", "m"),
    ("station_error.max", "m"),
    ("station_error.max_second_half", "m"),
    ("station_error.depth_max_second_half", "m"),
    ("circle_error.rms", "m"),
    ("circle_error.max", "m"),
    ("circle_error.rms_second_half", "m"),
    ("circle_error.max_second_half", "m"),
    ("circle_error.radius", "m"),
    ("goto.final_distance", "m"),
    ("goto.final_heading_error", "rad"),
    ("goto.final_speed", "m/s"),
    ("goto.within_half_a_metre_from", "s"),
];

/// The entry of [`FIGURES`] that `path` names (an index written as digits), if any.
pub fn figure(path: &str) -> Option<&'static (&'static str, &'static str)> {
    let generic = generic_path(path)?;
    FIGURES.iter().find(|(name, _)| *name == generic)
}

/// `path` with every `[digits]` written `[N]`; `None` for a malformed index.
fn generic_path(path: &str) -> Option<String> {
    let mut out = String::new();
    let mut rest = path;
    while let Some(open) = rest.find('[') {
        let close = rest[open..].find(']')? + open;
        let index = &rest[open + 1..close];
        if index.is_empty() || !index.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        out.push_str(&rest[..open]);
        out.push_str("[N]");
        rest = &rest[close + 1..];
    }
    out.push_str(rest);
    Some(out)
}

/// The unit of a telemetry column, where it is known (the state's and the set-points').
pub fn column_unit(column: &str) -> &'static str {
    match column {
        "t" => "s",
        "x"
        | "y"
        | "z"
        | "setpoint.depth"
        | "mission.cross_track"
        | "sensor.depth"
        | "dvl.altitude"
        | "gps.x"
        | "gps.y" => "m",
        "phi" | "theta" | "psi" | "setpoint.heading" | "sensor.heading" | "imu.roll"
        | "imu.pitch" => "rad",
        "u" | "v" | "w" | "setpoint.speed" | "dvl.u" | "dvl.v" | "dvl.w" => "m/s",
        "p" | "q" | "r" | "imu.p" | "imu.q" | "imu.r" => "rad/s",
        "imu.ax" | "imu.ay" | "imu.az" => "m/s²",
        _ => "",
    }
}

/// Times of the rows a run records: every `every` steps of `dt` \[s\] up to `duration`, and
/// the last.
#[derive(Clone, Copy, Debug)]
pub struct Recording {
    /// The step \[s\].
    pub dt: f64,
    /// Steps between recorded rows.
    pub every: u32,
    /// Steps in the run.
    pub steps: u64,
}

impl Recording {
    /// Whether a recorded row falls in `[from, to]` \[s\].
    fn has_row_in(&self, from: f64, to: f64) -> bool {
        let end = self.end();
        if from > end + 1e-9 {
            return false;
        }
        let period = self.dt * self.every as f64;
        // the first recorded step at or after `from` (a nanosecond of slack for rounding, as
        // the evaluation allows), counted in f64 so that no window overflows
        let k = ((from - 1e-9) / period).ceil().max(0.0) * self.every as f64;
        (k <= self.steps as f64 && k * self.dt <= to + 1e-9) || end <= to + 1e-9
    }

    /// The run's end \[s\].
    fn end(&self) -> f64 {
        self.steps as f64 * self.dt
    }
}

impl Expectation {
    /// Checks what can be checked from the file alone (names, tolerances, windows against
    /// the run's `recording`); `field` is where the expectation is written (`expect[2]`).
    pub fn validate(&self, field: &str, recording: Recording) -> Result<(), SpecError> {
        let at = |f: &str| format!("{field}.{f}");
        if self.name.trim().is_empty() {
            return Err(bad(&at("name"), "a check needs a name".into()));
        }
        if self.kind != CheckKind::Regression
            && self.source.as_deref().is_none_or(|s| s.trim().is_empty())
        {
            return Err(bad(
                &at("source"),
                "a Validation check cites the published result it reproduces in `source`, an Analytic one its closed form (or the check is a Regression)".into(),
            ));
        }
        self.validate_measure(&at("of"), recording)?;
        self.validate_expected(&at("expected"))
    }

    fn validate_measure(&self, field: &str, recording: Recording) -> Result<(), SpecError> {
        match &self.of {
            Measure::Figure(path) if figure(path).is_none() => Err(bad(
                field,
                format!(
                    "`{path}` is not a figure of the summary; the figures are: {}",
                    FIGURES.iter().map(|f| f.0).collect::<Vec<_>>().join(", ")
                ),
            )),
            Measure::Series { from, to, .. } => {
                let end = recording.end();
                let (from, to) = (from.unwrap_or(0.0), to.unwrap_or(end));
                if from.is_finite() && from > end + 1e-9 {
                    return Err(bad(
                        field,
                        format!("the window starts at {from} s, after the run's end ({end} s)"),
                    ));
                }
                if !(from.is_finite() && to.is_finite() && from >= 0.0 && from <= to) {
                    return Err(bad(
                        field,
                        format!("the window {from} s to {to} s is empty or not a time span"),
                    ));
                }
                if !recording.has_row_in(from, to) {
                    return Err(bad(
                        field,
                        format!(
                            "the window {from} s to {to} s holds no recorded row (the run records every {} s up to {end} s)",
                            recording.dt * recording.every as f64
                        ),
                    ));
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }

    fn validate_expected(&self, field: &str) -> Result<(), SpecError> {
        let finite = |v: f64, what: &str| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(bad(field, format!("{what} {v} is not a finite number")))
            }
        };
        let is_event = matches!(self.of, Measure::Event(_));
        match self.expected {
            Expected::Is(_) if !is_event => Err(bad(
                field,
                "`Is` is for events; a figure or a series takes Near, AtMost, AtLeast or Between"
                    .into(),
            )),
            Expected::Is(_) => Ok(()),
            _ if is_event => Err(bad(
                field,
                "an event is expected with Is(true) or Is(false)".into(),
            )),
            Expected::LessThanIn(_) | Expected::GreaterThanIn(_)
                if !matches!(self.of, Measure::Figure(_)) =>
            {
                Err(bad(
                    field,
                    "a comparison with another scenario is made on a figure of the summary (of: Figure(..))".into(),
                ))
            }
            Expected::LessThanIn(_) | Expected::GreaterThanIn(_) => Ok(()),
            Expected::Near { value, tolerance } => {
                finite(value, "the value")?;
                let (Tolerance::Abs(t) | Tolerance::Rel(t)) = tolerance;
                finite(t, "the tolerance")?;
                if t < 0.0 {
                    return Err(bad(field, format!("the tolerance {t} is negative")));
                }
                Ok(())
            }
            Expected::AtMost(v) | Expected::AtLeast(v) => finite(v, "the bound"),
            Expected::Between(a, b) => {
                finite(a, "the lower bound")?;
                finite(b, "the upper bound")?;
                if a > b {
                    return Err(bad(field, format!("Between({a}, {b}): the bounds are reversed")));
                }
                Ok(())
            }
        }
    }

    /// The columns the check reads.
    pub fn columns(&self) -> Vec<&str> {
        match &self.of {
            Measure::Series { column, minus, .. } => std::iter::once(column.as_str())
                .chain(minus.as_deref())
                .collect(),
            Measure::Event(Event::Reads(column)) => vec![column.as_str()],
            Measure::Event(Event::ReachesWaypoint(_)) => vec!["mission.target"],
            _ => Vec::new(),
        }
    }

    /// The measured value's unit.
    pub fn unit(&self) -> &'static str {
        match &self.of {
            Measure::Figure(path) => figure(path).map_or("", |f| f.1),
            Measure::Series { column, .. } => column_unit(column),
            Measure::Event(_) => "",
        }
    }
}

/// Checks a scenario's expectations against the file alone (see [`Expectation::validate`]):
/// names unique, tolerances and windows sound.
pub fn validate_all(expect: &[Expectation], recording: Recording) -> Result<(), SpecError> {
    for (i, e) in expect.iter().enumerate() {
        let field = format!("expect[{i}]");
        e.validate(&field, recording)?;
        // one name, one check: in a fleet a name may repeat only for two different members
        let clash = |o: &Expectation| {
            o.name == e.name
                && (o.vehicle.is_none() || e.vehicle.is_none() || o.vehicle == e.vehicle)
        };
        if expect[..i].iter().any(clash) {
            return Err(bad(
                &format!("{field}.name"),
                format!("`{}`: two checks have this name", e.name),
            ));
        }
    }
    Ok(())
}

/// Checks that every column the expectations read is one of `header`'s (the telemetry's
/// columns of the vehicle `member`, `None` outside a fleet) and that a check naming a
/// `vehicle` names one of `members`.
pub fn validate_columns(
    expect: &[Expectation],
    member: Option<&str>,
    members: &[&str],
    header: &str,
) -> Result<(), SpecError> {
    let columns: Vec<&str> = header.split(',').collect();
    for (i, e) in expect.iter().enumerate() {
        let field = format!("expect[{i}]");
        if let Some(v) = &e.vehicle {
            if members.is_empty() {
                return Err(bad(
                    &format!("{field}.vehicle"),
                    format!(
                        "`{v}`: this scenario holds one vehicle, not a fleet; leave `vehicle` out"
                    ),
                ));
            }
            if !members.contains(&v.as_str()) {
                return Err(bad(
                    &format!("{field}.vehicle"),
                    format!(
                        "`{v}` is not a vehicle of the fleet ({})",
                        members.join(", ")
                    ),
                ));
            }
            if Some(v.as_str()) != member {
                continue;
            }
        }
        if let Some(c) = e.columns().into_iter().find(|c| !columns.contains(c)) {
            let whose = member
                .map(|m| format!(" of vehicle `{m}`"))
                .unwrap_or_default();
            return Err(bad(
                &format!("{field}.of"),
                format!("`{c}` is not a telemetry column{whose}; the columns are: {header}"),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const REC: Recording = Recording {
        dt: 0.01,
        every: 10,
        steps: 1000,
    };

    fn series(from: Option<f64>, to: Option<f64>) -> Expectation {
        Expectation {
            name: "depth".into(),
            of: Measure::Series {
                column: "z".into(),
                minus: None,
                stat: Stat::Max,
                from,
                to,
            },
            expected: Expected::AtMost(1.0),
            kind: CheckKind::Regression,
            source: None,
            vehicle: None,
        }
    }

    #[test]
    fn figure_paths_take_any_index() {
        assert_eq!(
            figure("setpoint_changes[12].rise_time")
                .expect("figure('setpoint_changes[12].rise_time')")
                .1,
            "s"
        );
        assert_eq!(
            figure("turning_diameter")
                .expect("figure('turning_diameter')")
                .1,
            "m"
        );
        assert!(figure("setpoint_changes[].rise_time").is_none());
        assert!(figure("setpoint_changes[x].rise_time").is_none());
        assert!(figure("turning_radius").is_none());
    }

    #[test]
    fn windows_must_hold_a_recorded_row() {
        // rows at every 0.1 s up to 10 s
        assert!(series(None, None).validate("e", REC).is_ok());
        assert!(series(Some(2.0), Some(2.0)).validate("e", REC).is_ok());
        assert!(series(Some(10.0), None).validate("e", REC).is_ok());
        let between_rows = series(Some(2.01), Some(2.05)).validate("e", REC);
        assert!(
            between_rows
                .expect_err("a window between two rows")
                .message
                .contains("holds no recorded row")
        );
        let reversed = series(Some(3.0), Some(2.0)).validate("e", REC);
        assert!(
            reversed
                .expect_err("reversed fails")
                .message
                .contains("empty")
        );
        let past_end = series(Some(11.0), Some(12.0)).validate("e", REC);
        assert!(past_end.is_err());
    }

    #[test]
    fn tolerances_and_kinds_are_checked() {
        let mut e = series(None, None);
        e.expected = Expected::Near {
            value: 1.0,
            tolerance: Tolerance::Rel(-0.1),
        };
        let err = e
            .validate("expect[0]", REC)
            .expect_err("e.validate('expect[0]', REC) fails");
        assert_eq!(err.field, "expect[0].expected");
        assert!(err.message.contains("negative"), "{}", err.message);
        e.expected = Expected::Is(true);
        assert!(e.validate("e", REC).is_err());
        e.expected = Expected::Between(2.0, 1.0);
        assert!(
            e.validate("e", REC)
                .expect_err("reversed bounds")
                .message
                .contains("reversed")
        );
        e.expected = Expected::AtLeast(0.0);
        e.kind = CheckKind::Validation;
        assert_eq!(
            e.validate("e", REC)
                .expect_err("e.validate('e', REC) fails")
                .field,
            "e.source"
        );
    }

    #[test]
    fn a_misspelt_field_of_a_series_is_refused() {
        let text = r#"(name: "a", of: Series(column: "z", minsu: "setpoint.depth", stat: Max), expected: AtMost(1.0))"#;
        let parsed: Result<Expectation, _> =
            bevy_hydrodynamics::files::ron_options().from_str(text);
        let err = parsed.expect_err("an unknown field");
        assert!(err.to_string().contains("minsu"), "{err}");
    }

    #[test]
    fn a_name_repeats_only_for_two_members() {
        let mut a = series(None, None);
        let mut b = series(None, None);
        assert!(validate_all(&[a.clone(), b.clone()], REC).is_err());
        a.vehicle = Some("red".into());
        assert!(
            validate_all(&[a.clone(), b.clone()], REC).is_err(),
            "one for all, one for red"
        );
        b.vehicle = Some("blue".into());
        assert!(validate_all(&[a, b], REC).is_ok());
    }

    #[test]
    fn columns_and_members_are_checked() {
        let e = series(None, None);
        assert!(validate_columns(std::slice::from_ref(&e), None, &[], "t,x,y,z").is_ok());
        let err = validate_columns(std::slice::from_ref(&e), None, &[], "t,x,y")
            .expect_err("validate_columns(std::slice::from_ref(&e), None, &[], 't,... fails");
        assert!(err.message.contains("`z` is not a telemetry column"));
        let mut named = e.clone();
        named.vehicle = Some("b".into());
        assert!(validate_columns(std::slice::from_ref(&named), None, &[], "t,z").is_err());
        assert!(validate_columns(std::slice::from_ref(&named), Some("a"), &["a"], "t,z").is_err());
        assert!(validate_columns(&[named], Some("a"), &["a", "b"], "t").is_ok());
    }
}

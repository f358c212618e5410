//! Runs a scenario and evaluates its expectations ([`crate::expect`]): the engine of
//! `hydro-headless test` and the API a game project calls from its own `#[test]`:
//!
//! ```no_run
//! #[test]
//! fn my_auv_still_turns_as_it_did() {
//!     hydro_scenario::check::check("assets/scenarios/my_auv_turn.ron").unwrap();
//! }
//! ```
//!
//! A failing check makes [`check`] return an error that prints the table `hydro-headless
//! test` prints: the scenario, the check, the measured and the expected values.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use bevy_hydrodynamics::files::FileError;
use serde::Serialize;

use std::collections::BTreeMap;

use bevy_hydrodynamics::model::SpecError;

use bevy_hydrodynamics::model::control::wrap_angle;

use crate::expect::{
    CheckKind, Event, Expectation, Expected, Measure, Stat, Tolerance, column_unit, validate_all,
    validate_columns,
};
use crate::fleet::{Loaded, load_any};
use crate::record::{Row, Summary};
use crate::run::{OutputError, run_fleet_observed, run_until};
use crate::scenario::LoadedScenario;
use crate::telemetry::telemetry_header;

/// The outcome of one check (of one vehicle, in a fleet).
#[derive(Serialize, Clone, Debug, PartialEq)]
pub struct CheckResult {
    /// The check's name (the scenario's `expect[..].name`), or `runs to its end` for the
    /// check every run has.
    pub name: String,
    /// In a fleet: the vehicle checked.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<String>,
    /// `validation` (a published result), `analytic` (a closed form) or `regression`
    /// (today's value pinned).
    pub kind: &'static str,
    /// The citation of the expected value.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// The measured value (`None`: the run gave none; an event: 1 if it happened, else 0).
    pub measured: Option<f64>,
    /// The measured value as the report writes it, with its unit.
    pub measured_text: String,
    /// What was expected, as the report writes it.
    pub expected: String,
    /// The measured value minus the expected one (a `Near`'s value, a comparison's other
    /// scenario's figure); `None` for a bound or an event.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deviation: Option<f64>,
    /// Whether the check passed.
    pub passed: bool,
    /// Its index in the scenario's `expect` (`None` for `runs to its end`).
    #[serde(skip)]
    pub check: Option<usize>,
}

impl CheckResult {
    /// The check's label: its name, with the vehicle in a fleet.
    pub fn label(&self) -> String {
        match &self.vehicle {
            Some(v) => format!("{} [{v}]", self.name),
            None => self.name.clone(),
        }
    }
}

/// The checks of one scenario.
#[derive(Serialize, Clone, Debug, PartialEq)]
pub struct ScenarioReport {
    /// The scenario file, as given.
    pub scenario: String,
    /// Every check, in the file's order (a fleet's check once per vehicle, in the fleet's
    /// order), then `runs to its end` where a run diverged unexpectedly.
    pub results: Vec<CheckResult>,
}

impl ScenarioReport {
    /// Whether every check passed.
    pub fn passed(&self) -> bool {
        self.results.iter().all(|r| r.passed)
    }

    /// The checks that failed.
    pub fn failures(&self) -> impl Iterator<Item = &CheckResult> {
        self.results.iter().filter(|r| !r.passed)
    }
}

/// Why [`check`] did not pass.
#[derive(thiserror::Error)]
pub enum CheckError {
    /// The scenario or its vehicle file is malformed or invalid (file, field, line).
    #[error(transparent)]
    File(#[from] FileError),
    /// The run could not record.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The scenario holds no expectations: there is nothing to check.
    #[error(
        "{0}: the scenario holds no expectations (`expect: [...]`), so there is nothing to check"
    )]
    NoExpectations(PathBuf),
    /// A check failed: the report, printed as `hydro-headless test` prints it.
    #[error("{}", Table(std::slice::from_ref(.0)))]
    Failed(ScenarioReport),
}

// `unwrap()` in a test prints the error's Debug: the table (from a line of its own, below
// the panic's "called `Result::unwrap()` on an `Err` value:"), not a struct dump.
impl fmt::Debug for CheckError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "\n{self}")
    }
}

/// Runs the scenario at `path` and evaluates its expectations; `Ok` when every one passes
/// (and no run diverged unless a check expected it).
pub fn check(path: impl AsRef<Path>) -> Result<ScenarioReport, CheckError> {
    check_with(path.as_ref(), &[])
}

/// [`check`] with `PATH=VALUE` overrides, as `hydro-headless run --set` takes them.
pub fn check_with(path: &Path, overrides: &[String]) -> Result<ScenarioReport, CheckError> {
    let prepared = prepare(path, overrides)?;
    if expectations(&prepared.loaded).is_empty() {
        return Err(CheckError::NoExpectations(path.to_path_buf()));
    }
    let report = run_checks(prepared, &AtomicBool::new(false))?;
    match report.passed() {
        true => Ok(report),
        false => Err(CheckError::Failed(report)),
    }
}

/// The expectations of a loaded scenario.
pub fn expectations(loaded: &Loaded) -> &[Expectation] {
    match loaded {
        Loaded::One(one) => &one.scenario.expect,
        Loaded::Fleet(fleet) => &fleet.scenario.expect,
    }
}

/// A scenario ready to check: loaded, with the scenarios its comparisons name.
pub struct Prepared {
    /// The scenario file.
    pub path: PathBuf,
    /// It, loaded.
    pub loaded: Loaded,
    /// The other scenarios its checks compare with ([`Expected::LessThanIn`]), by the name
    /// the checks give them.
    pub others: BTreeMap<String, LoadedScenario>,
}

/// Loads the scenario at `path` with `overrides` and every scenario its comparisons name (an
/// error there names this file's check and the other file's own error).
pub fn prepare(path: &Path, overrides: &[String]) -> Result<Prepared, FileError> {
    let loaded = load_any(path, overrides)?;
    if expectations(&loaded).is_empty() {
        return Ok(Prepared {
            path: path.to_path_buf(),
            loaded,
            others: BTreeMap::new(),
        });
    }
    // the text once, for the line of any error about the expectations
    let text = bevy_hydrodynamics::files::read_text(path)?;
    validate(path, &text, &loaded)?;
    let mut others = BTreeMap::new();
    for (i, e) in expectations(&loaded).iter().enumerate() {
        let Some(other) = e.expected.other_scenario() else {
            continue;
        };
        if others.contains_key(other) {
            continue;
        }
        let file = path.parent().unwrap_or(Path::new(".")).join(other);
        let invalid = |message: String| {
            FileError::invalid(
                path,
                &text,
                SpecError {
                    field: format!("expect[{i}].expected"),
                    message,
                },
            )
        };
        match load_any(&file, &[]) {
            Ok(Loaded::One(one)) => {
                others.insert(other.to_string(), *one);
            }
            Ok(Loaded::Fleet(_)) => {
                return Err(invalid(format!(
                    "`{other}` holds a fleet: a comparison is made with a scenario of one vehicle"
                )));
            }
            Err(err) => {
                return Err(invalid(format!(
                    "cannot load `{other}` to compare with: {err}"
                )));
            }
        }
    }
    Ok(Prepared {
        path: path.to_path_buf(),
        loaded,
        others,
    })
}

/// Checks the expectations of `loaded` (from `path`, whose text is `text`): against the file
/// alone ([`crate::expect::validate_all`]: names, tolerances, windows) and against each
/// vehicle's telemetry columns and the fleet's members ([`crate::expect::validate_columns`]).
fn validate(path: &Path, text: &str, loaded: &Loaded) -> Result<(), FileError> {
    let invalid = |e| FileError::invalid(path, text, e);
    match loaded {
        Loaded::One(one) => {
            let expect = &one.scenario.expect;
            validate_all(expect, one.scenario.recording()).map_err(invalid)?;
            validate_columns(expect, None, &[], &telemetry_header(one)).map_err(invalid)
        }
        Loaded::Fleet(fleet) => {
            let expect = &fleet.scenario.expect;
            validate_all(expect, fleet.scenario.recording()).map_err(invalid)?;
            let names: Vec<&str> = fleet.members.iter().map(|m| m.name.as_str()).collect();
            for m in &fleet.members {
                let header = telemetry_header(&m.loaded);
                validate_columns(expect, Some(&m.name), &names, &header).map_err(invalid)?;
            }
            Ok(())
        }
    }
}

/// Runs a prepared scenario keeping no telemetry (and the scenarios it compares with) and
/// evaluates its expectations, passed or not; stops before the next step once `stop` is set
/// (the run then fails its `runs to its end`).
pub fn run_checks(prepared: Prepared, stop: &AtomicBool) -> Result<ScenarioReport, OutputError> {
    let Prepared {
        path,
        loaded,
        others,
    } = prepared;
    let io = |source| OutputError {
        path: path.clone(),
        source,
    };
    let mut other_summaries = BTreeMap::new();
    for (name, other) in others {
        let summary = run_until(other, |_| Ok(()), stop).map_err(io)?;
        // a run that diverged or was stopped has no figure to compare with
        let sound = summary.diverged.is_none() && summary.interrupted.is_none();
        let json = serde_json::to_value(&summary).unwrap_or_default();
        other_summaries.insert(name, if sound { json } else { serde_json::Value::Null });
    }
    let results = match loaded {
        Loaded::One(one) => {
            let expect = one.scenario.expect.clone();
            let header = telemetry_header(&one);
            let mut probes = Probes::new(&expect, None, &header, one.scenario.duration);
            let record = |row: &Row| {
                probes.add(row);
                Ok(())
            };
            let summary = run_until(*one, record, stop).map_err(io)?;
            probes.finish(&summary, &other_summaries)
        }
        Loaded::Fleet(fleet) => {
            let expect = fleet.scenario.expect.clone();
            let mut probes: Vec<Probes> = fleet
                .members
                .iter()
                .map(|m| {
                    let header = telemetry_header(&m.loaded);
                    Probes::new(&expect, Some(&m.name), &header, fleet.scenario.duration)
                })
                .collect();
            let outcome = run_fleet_observed(*fleet, stop, &mut |i, row| probes[i].add(row))?;
            let mut per_vehicle: Vec<Vec<CheckResult>> = probes
                .into_iter()
                .zip(&outcome.summaries)
                .map(|(p, s)| p.finish(s, &other_summaries))
                .collect();
            fleet_order(&expect, &mut per_vehicle)
        }
    };
    Ok(ScenarioReport {
        scenario: path.display().to_string(),
        results,
    })
}

/// A fleet's results in the file's order of checks, each check's vehicles in the fleet's
/// order, then each vehicle's `runs to its end`.
fn fleet_order(expect: &[Expectation], per_vehicle: &mut [Vec<CheckResult>]) -> Vec<CheckResult> {
    let mut out = Vec::new();
    for (i, _) in expect.iter().enumerate() {
        for results in per_vehicle.iter_mut() {
            if let Some(k) = results.iter().position(|r| r.check == Some(i)) {
                out.push(results.remove(k));
            }
        }
    }
    out.extend(per_vehicle.iter_mut().flat_map(std::mem::take));
    out
}

/// What a check gathers from the rows while the run goes on.
#[derive(Clone, Debug)]
enum Gather {
    /// Nothing: a figure of the summary, or whether the run diverged.
    Nothing,
    /// A statistic of `column − minus` (wrapped to (−π, π] for two angles, `angle`) over the
    /// window `[from, to]` \[s\].
    Series {
        column: usize,
        minus: Option<usize>,
        angle: bool,
        from: f64,
        to: f64,
        stats: Stats,
    },
    /// Whether the column ever held a number.
    Reads { column: usize, read: bool },
    /// The largest target waypoint.
    Target { column: usize, max: f64 },
}

/// A running statistic (sums in row order: the same bits every run).
#[derive(Clone, Debug, Default)]
struct Stats {
    n: u64,
    sum: f64,
    sum_sq: f64,
    max: f64,
    min: f64,
    first: f64,
    last: f64,
}

impl Stats {
    fn add(&mut self, v: f64) {
        if self.n == 0 {
            (self.max, self.min, self.first) = (v, v, v);
        }
        self.n += 1;
        self.sum += v;
        self.sum_sq += v * v;
        self.max = self.max.max(v);
        self.min = self.min.min(v);
        self.last = v;
    }

    fn get(&self, stat: Stat) -> Option<f64> {
        let n = self.n as f64;
        (self.n > 0).then(|| match stat {
            Stat::Max => self.max,
            Stat::Min => self.min,
            Stat::MaxAbs => self.max.abs().max(self.min.abs()),
            Stat::Mean => self.sum / n,
            Stat::Rms => (self.sum_sq / n).sqrt(),
            Stat::Range => self.max - self.min,
            Stat::First => self.first,
            Stat::Last => self.last,
            Stat::Change => self.last - self.first,
        })
    }
}

/// The checks of one vehicle, gathering as its rows come.
struct Probes {
    vehicle: Option<String>,
    /// The run's planned duration \[s\].
    duration: f64,
    /// Each check's index in the scenario's `expect`, the check, what it gathers.
    checks: Vec<(usize, Expectation, Gather)>,
}

/// Index of `name` in the telemetry header's columns (checked at load).
fn column_index(columns: &[&str], name: &str) -> usize {
    columns
        .iter()
        .position(|c| *c == name)
        .unwrap_or(usize::MAX)
}

impl Probes {
    /// The checks of `expect` that concern the vehicle `vehicle` (`None` outside a fleet),
    /// whose telemetry has the columns `header`.
    fn new(expect: &[Expectation], vehicle: Option<&str>, header: &str, duration: f64) -> Self {
        let columns: Vec<&str> = header.split(',').collect();
        let index = |name: &str| column_index(&columns, name);
        let checks = expect
            .iter()
            .enumerate()
            .filter(|(_, e)| e.vehicle.is_none() || e.vehicle.as_deref() == vehicle)
            .map(|(i, e)| {
                let gather = match &e.of {
                    Measure::Figure(_) | Measure::Event(Event::Diverges) => Gather::Nothing,
                    Measure::Series {
                        column,
                        minus,
                        from,
                        to,
                        ..
                    } => Gather::Series {
                        column: index(column),
                        minus: minus.as_deref().map(index),
                        angle: minus.as_deref().is_some_and(|m| {
                            column_unit(column) == "rad" && column_unit(m) == "rad"
                        }),
                        from: from.unwrap_or(f64::NEG_INFINITY),
                        to: to.unwrap_or(f64::INFINITY),
                        stats: Stats::default(),
                    },
                    Measure::Event(Event::Reads(column)) => Gather::Reads {
                        column: index(column),
                        read: false,
                    },
                    Measure::Event(Event::ReachesWaypoint(_)) => Gather::Target {
                        column: index("mission.target"),
                        max: f64::NEG_INFINITY,
                    },
                };
                (i, e.clone(), gather)
            })
            .collect();
        Self {
            vehicle: vehicle.map(str::to_string),
            duration,
            checks,
        }
    }

    /// Takes in one recorded row.
    fn add(&mut self, row: &Row) {
        let value = |i: usize| row.value(i).unwrap_or(f64::NAN);
        for (_, _, gather) in &mut self.checks {
            match gather {
                Gather::Nothing => {}
                Gather::Series {
                    column,
                    minus,
                    angle,
                    from,
                    to,
                    stats,
                } => {
                    // a nanosecond of slack: a window written 60.0 holds the row at 60 s
                    let within = row.t >= *from - 1e-9 && row.t <= *to + 1e-9;
                    let v = value(*column) - minus.map_or(0.0, value);
                    // ψ − ψ_d across ±π is a small error, not 2π
                    let v = if *angle { wrap_angle(v) } else { v };
                    if within && v.is_finite() {
                        stats.add(v);
                    }
                }
                Gather::Reads { column, read } => *read |= value(*column).is_finite(),
                Gather::Target { column, max } => *max = max.max(value(*column)),
            }
        }
    }

    /// The results, once the run has ended with `summary` (and the scenarios compared with
    /// with theirs, `others`).
    fn finish(
        self,
        summary: &Summary,
        others: &BTreeMap<String, serde_json::Value>,
    ) -> Vec<CheckResult> {
        let json = serde_json::to_value(summary).unwrap_or_default();
        let mut divergence_expected = false;
        let mut out: Vec<CheckResult> = Vec::with_capacity(self.checks.len() + 1);
        for (index, e, gather) in &self.checks {
            divergence_expected |= matches!(e.of, Measure::Event(Event::Diverges));
            let measured = match (&e.of, gather) {
                (Measure::Figure(path), _) => lookup(&json, path),
                (Measure::Series { stat, .. }, Gather::Series { stats, .. }) => stats.get(*stat),
                (Measure::Event(Event::Diverges), _) => Some(flag(summary.diverged.is_some())),
                (_, Gather::Reads { read, .. }) => Some(flag(*read)),
                (Measure::Event(Event::ReachesWaypoint(k)), Gather::Target { max, .. }) => {
                    Some(flag(*max > *k as f64))
                }
                _ => None,
            };
            let other = match (&e.of, e.expected.other_scenario()) {
                (Measure::Figure(path), Some(file)) => {
                    others.get(file).and_then(|j| lookup(j, path))
                }
                _ => None,
            };
            let mut result = judge(e, self.vehicle.clone(), measured, other);
            result.check = Some(*index);
            out.push(result);
        }
        let stopped = summary
            .diverged
            .as_ref()
            .map(|d| format!("diverged at step {} (t = {} s): {}", d.step, d.t, d.reason));
        let stopped = stopped.or_else(|| {
            summary
                .interrupted
                .map(|i| format!("interrupted at step {} (t = {} s)", i.step, i.t))
        });
        if let Some(why) = stopped
            && !(divergence_expected && summary.diverged.is_some())
        {
            out.push(CheckResult {
                name: "runs to its end".into(),
                vehicle: self.vehicle,
                kind: CheckKind::Regression.label(),
                source: None,
                measured: None,
                measured_text: why,
                expected: format!("runs to {} s", significant(self.duration, 6)),
                deviation: None,
                passed: false,
                check: None,
            });
        }
        out
    }
}

/// An event's measured value: 1 if it happened, else 0.
fn flag(happened: bool) -> f64 {
    if happened { 1.0 } else { 0.0 }
}

/// The number at `path` (`a.b[2].c`) in the summary's JSON; `None` where it holds none
/// (a figure the run could not give: no turn, no mission).
fn lookup(json: &serde_json::Value, path: &str) -> Option<f64> {
    let mut node = json;
    for part in path.split('.') {
        let (name, index) = match part.split_once('[') {
            Some((name, rest)) => (name, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (part, None),
        };
        node = node.get(name)?;
        if let Some(i) = index {
            node = node.get(i)?;
        }
    }
    node.as_f64()
}

/// The result of check `e` of `vehicle` given what was `measured` (and, for a comparison,
/// the `other` scenario's value).
fn judge(
    e: &Expectation,
    vehicle: Option<String>,
    measured: Option<f64>,
    other: Option<f64>,
) -> CheckResult {
    let unit = e.unit();
    let with_unit = |text: String| match unit {
        "" => text,
        "%" => format!("{text} %"),
        u => format!("{text} {u}"),
    };
    let is_event = matches!(e.of, Measure::Event(_));
    let measured_text = match measured {
        Some(m) if is_event => yes_no(m > 0.5).to_string(),
        Some(m) if m.is_finite() => with_unit(significant(m, 6)),
        _ => "no value".to_string(),
    };
    let (expected, passed) = match e.expected {
        Expected::Near { value, tolerance } => {
            let (text, allowed) = match tolerance {
                Tolerance::Abs(t) => (with_unit(format!("{} ± {}", plain(value), plain(t))), t),
                Tolerance::Rel(t) => (
                    format!(
                        "{} ± {} %",
                        with_unit(plain(value)),
                        significant(t * 100.0, 6)
                    ),
                    t * value.abs(),
                ),
            };
            (text, measured.is_some_and(|m| (m - value).abs() <= allowed))
        }
        Expected::AtMost(b) => (
            format!("≤ {}", with_unit(plain(b))),
            measured.is_some_and(|m| m <= b),
        ),
        Expected::AtLeast(b) => (
            format!("≥ {}", with_unit(plain(b))),
            measured.is_some_and(|m| m >= b),
        ),
        Expected::Between(a, b) => (
            with_unit(format!("{} to {}", plain(a), plain(b))),
            measured.is_some_and(|m| a <= m && m <= b),
        ),
        Expected::LessThanIn(ref file) | Expected::GreaterThanIn(ref file) => {
            let less = matches!(e.expected, Expected::LessThanIn(_));
            let value = other.map_or("no value".into(), |o| with_unit(significant(o, 6)));
            let text = format!("{} {value} ({file})", if less { "<" } else { ">" });
            let holds = match (measured, other) {
                (Some(m), Some(o)) if less => m < o,
                (Some(m), Some(o)) => m > o,
                _ => false,
            };
            (text, holds)
        }
        Expected::Is(happens) => (
            yes_no(happens).to_string(),
            measured.is_some_and(|m| (m > 0.5) == happens),
        ),
    };
    let reference = match e.expected {
        Expected::Near { value, .. } => Some(value),
        Expected::LessThanIn(_) | Expected::GreaterThanIn(_) => other,
        _ => None,
    };
    CheckResult {
        name: e.name.clone(),
        vehicle,
        kind: e.kind.label(),
        source: e.source.clone(),
        measured,
        measured_text,
        expected,
        deviation: reference.zip(measured).map(|(r, m)| m - r),
        passed,
        check: None,
    }
}

fn yes_no(b: bool) -> &'static str {
    if b { "yes" } else { "no" }
}

/// A value as the file gives it: in full (`0.05`, `15.9`), or in exponent form when very large
/// or very small (`1e-6`).
fn plain(x: f64) -> String {
    if x != 0.0 && !(1e-4..1e7).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// `x` to `digits` significant digits, trailing zeros dropped (`15.8734`, `0.00123`; very small
/// or large in exponent form, `2.00e-9`).
pub fn significant(x: f64, digits: i32) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let magnitude = x.abs().log10().floor() as i32;
    if !(-4..=8).contains(&magnitude) {
        return format!("{x:.*e}", (digits - 1).max(0) as usize);
    }
    let decimals = (digits - 1 - magnitude).max(0) as usize;
    let text = format!("{x:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// The reports of many scenarios as `hydro-headless test` prints them: one line per check
/// (scenario, check, measured, expected, kind, result), then each failure in full and a last
/// line `test result: ok.` or `FAILED.` with the counts.
pub struct Table<'a>(pub &'a [ScenarioReport]);

impl fmt::Display for Table<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let head = [
            "scenario", "check", "measured", "expected", "kind", "result",
        ];
        let rows: Vec<[String; 6]> = self
            .0
            .iter()
            .flat_map(|s| {
                s.results.iter().map(|r| {
                    [
                        s.scenario.clone(),
                        r.label(),
                        r.measured_text.clone(),
                        r.expected.clone(),
                        r.kind.to_string(),
                        if r.passed { "ok" } else { "FAILED" }.to_string(),
                    ]
                })
            })
            .collect();
        let width = |k: usize| {
            rows.iter()
                .map(|r| r[k].chars().count())
                .chain([head[k].len()])
                .max()
                .unwrap_or(0)
        };
        let widths: Vec<usize> = (0..6).map(width).collect();
        let line = |cells: [&str; 6]| {
            let mut text = String::new();
            for (k, c) in cells.iter().enumerate() {
                let pad = widths[k] - c.chars().count();
                text.push_str(c);
                if k < 5 {
                    text.push_str(&" ".repeat(pad + 2));
                }
            }
            text
        };
        writeln!(f, "{}", line(head))?;
        for r in &rows {
            writeln!(f, "{}", line(std::array::from_fn(|k| r[k].as_str())))?;
        }
        let failed: Vec<(&ScenarioReport, &CheckResult)> = self
            .0
            .iter()
            .flat_map(|s| s.failures().map(move |r| (s, r)))
            .collect();
        if !failed.is_empty() {
            writeln!(f, "\nfailures:")?;
        }
        for (s, r) in &failed {
            let source = r
                .source
                .as_ref()
                .map(|c| format!(" ({c})"))
                .unwrap_or_default();
            writeln!(
                f,
                "    {} :: {}: measured {}, expected {} [{}{source}]",
                s.scenario,
                r.label(),
                r.measured_text,
                r.expected,
                r.kind,
            )?;
        }
        let total: usize = self.0.iter().map(|s| s.results.len()).sum();
        let verdict = if failed.is_empty() { "ok" } else { "FAILED" };
        write!(
            f,
            "\ntest result: {verdict}. {} passed; {} failed; {} scenarios",
            total - failed.len(),
            failed.len(),
            self.0.len()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits() {
        assert_eq!(significant(15.873_449, 6), "15.8734");
        assert_eq!(significant(0.001_234_567_8, 3), "0.00123");
        assert_eq!(significant(120.0, 6), "120");
        assert_eq!(significant(-2.5, 6), "-2.5");
        assert_eq!(significant(2e-9, 3), "2.00e-9");
    }

    #[test]
    fn figures_are_found_by_path() {
        let json = serde_json::json!({
            "turning_diameter": 15.9,
            "setpoint_changes": [{"rise_time": 2.0}, {"rise_time": null}],
            "cross_track": {"rms": 0.5},
        });
        assert_eq!(lookup(&json, "turning_diameter"), Some(15.9));
        assert_eq!(lookup(&json, "setpoint_changes[0].rise_time"), Some(2.0));
        assert_eq!(lookup(&json, "setpoint_changes[1].rise_time"), None);
        assert_eq!(lookup(&json, "setpoint_changes[2].rise_time"), None);
        assert_eq!(lookup(&json, "cross_track.rms"), Some(0.5));
        assert_eq!(lookup(&json, "goto.final_distance"), None);
    }

    #[test]
    fn statistics_over_a_window() {
        let mut s = Stats::default();
        assert_eq!(s.get(Stat::Max), None);
        for v in [1.0, -3.0, 2.0] {
            s.add(v);
        }
        assert_eq!(s.get(Stat::Max), Some(2.0));
        assert_eq!(s.get(Stat::Min), Some(-3.0));
        assert_eq!(s.get(Stat::MaxAbs), Some(3.0));
        assert_eq!(s.get(Stat::Mean), Some(0.0));
        assert_eq!(s.get(Stat::Rms), Some((14.0f64 / 3.0).sqrt()));
        assert_eq!(s.get(Stat::Range), Some(5.0));
        assert_eq!(s.get(Stat::First), Some(1.0));
        assert_eq!(s.get(Stat::Last), Some(2.0));
        assert_eq!(s.get(Stat::Change), Some(1.0));
    }

    #[test]
    fn the_difference_of_two_angles_is_wrapped() {
        let e = Expectation {
            name: "heading held".into(),
            of: Measure::Series {
                column: "psi".into(),
                minus: Some("setpoint.heading".into()),
                stat: Stat::MaxAbs,
                from: None,
                to: None,
            },
            expected: Expected::AtMost(0.1),
            kind: CheckKind::Regression,
            source: None,
            vehicle: None,
        };
        let header = format!("{},setpoint.heading", crate::telemetry::STATE_COLUMNS);
        let mut probes = Probes::new(std::slice::from_ref(&e), None, &header, 1.0);
        // ψ = 3.1 rad against a set-point of −3.1 rad: 0.083 rad apart across ±π, not 6.2
        let mut eta = nalgebra::Vector6::zeros();
        eta[5] = 3.1;
        let row = Row {
            t: 0.0,
            eta,
            nu: nalgebra::Vector6::zeros(),
            commands: Vec::new(),
            actuators: Vec::new(),
            autopilot: vec![-3.1],
        };
        probes.add(&row);
        let summary = crate::record::SummaryBuilder::default().finish("v", 0, None);
        let [result] = &probes.finish(&summary, &BTreeMap::new())[..] else {
            panic!("one result");
        };
        let expected = 2.0 * std::f64::consts::PI - 6.2;
        assert!((result.measured.expect("a value") - expected).abs() < 1e-12);
        assert!(result.passed);
    }

    fn expectation(expected: Expected) -> Expectation {
        Expectation {
            name: "d".into(),
            of: Measure::Figure("turning_diameter".into()),
            expected,
            kind: CheckKind::Validation,
            source: Some("Prestero 2001".into()),
            vehicle: None,
        }
    }

    #[test]
    fn comparisons() {
        let near = |tolerance| {
            expectation(Expected::Near {
                value: 10.0,
                tolerance,
            })
        };
        let abs = near(Tolerance::Abs(0.5));
        assert!(judge(&abs, None, Some(10.5), None).passed);
        assert!(!judge(&abs, None, Some(10.51), None).passed);
        assert!(!judge(&abs, None, None, None).passed);
        assert_eq!(judge(&abs, None, Some(10.2), None).expected, "10 ± 0.5 m");
        assert_eq!(judge(&abs, None, Some(10.2), None).measured_text, "10.2 m");
        let rel = near(Tolerance::Rel(0.05));
        assert!(judge(&rel, None, Some(9.5), None).passed);
        assert!(!judge(&rel, None, Some(9.49), None).passed);
        assert_eq!(judge(&rel, None, Some(10.0), None).expected, "10 m ± 5 %");
        let tiny = judge(&expectation(Expected::AtMost(1e-6)), None, Some(0.0), None);
        assert_eq!(tiny.expected, "≤ 1e-6 m");
        assert!(judge(&expectation(Expected::AtMost(1.0)), None, Some(1.0), None).passed);
        assert!(!judge(&expectation(Expected::AtLeast(1.0)), None, Some(0.9), None).passed);
        let between = expectation(Expected::Between(1.0, 2.0));
        assert!(judge(&between, None, Some(1.5), None).passed);
        assert!(!judge(&between, None, Some(f64::NAN), None).passed);
        assert_eq!(judge(&between, None, None, None).measured_text, "no value");
        let below = expectation(Expected::LessThanIn("case1.ron".into()));
        let result = judge(&below, None, Some(0.3), Some(0.4));
        assert!(result.passed);
        assert_eq!(result.expected, "< 0.4 m (case1.ron)");
        assert!(!judge(&below, None, Some(0.4), Some(0.4)).passed);
        assert!(!judge(&below, None, Some(0.3), None).passed);
        let above = expectation(Expected::GreaterThanIn("case1.ron".into()));
        assert!(judge(&above, None, Some(0.5), Some(0.4)).passed);
        assert!(!judge(&above, None, Some(0.3), Some(0.4)).passed);
    }
}

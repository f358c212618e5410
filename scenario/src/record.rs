//! Telemetry rows, the CSV writer and the run summary. (The columns' names and values are
//! built together in [`crate::telemetry`].)

use std::io::Write;

use std::collections::BTreeMap;

use bevy_hydrodynamics::model::control::{StepFigures, step_figures, wrap_angle};

use crate::scenario::SetpointSchedule;
use nalgebra::{Matrix3, Vector3, Vector6};
use serde::Serialize;

/// One recorded sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Time \[s\].
    pub t: f64,
    /// η = (x, y, z [m, NED, z = depth], φ, θ, ψ \[rad\]).
    pub eta: Vector6<f64>,
    /// ν = (u, v, w \[m/s\], p, q, r \[rad/s\]).
    pub nu: Vector6<f64>,
    /// The commands that acted over the step that ended at `t`, one per channel (clamped to
    /// their ranges; at t = 0 the initial ones).
    pub commands: Vec<f64>,
    /// Each actuator's state now, then the actuators' reported figures over the last step.
    pub actuators: Vec<f64>,
    /// The closed loop: with an autopilot, [`crate::telemetry::AUTOPILOT_COLUMNS`] (set-points [m, rad, m/s],
    /// θ_d \[rad\], ψ_ref \[rad\], the mission's cross-track error \[m\] and target waypoint); then,
    /// with sensors, their readings ([`crate::sensor_telemetry::columns`]); empty without
    /// either.
    pub autopilot: Vec<f64>,
}

impl Row {
    /// The row of the state `eta`, `nu` at `t` \[s\] with `actuators`' commands, states and
    /// reported figures (none without actuators) and no closed-loop columns: what every front
    /// end records (the runner adds the autopilot's and the sensors' columns).
    pub fn of_state(
        t: f64,
        eta: Vector6<f64>,
        nu: Vector6<f64>,
        actuators: Option<&bevy_hydrodynamics::model::ActuatorState>,
    ) -> Self {
        let (commands, states) = actuators.map_or_else(Default::default, |a| {
            (a.commands.clone(), [&a.state[..], &a.outputs[..]].concat())
        });
        Self {
            t,
            eta,
            nu,
            commands,
            actuators: states,
            autopilot: Vec::new(),
        }
    }

    /// The value of column `i` of the row, in the CSV's order (t, η, ν, commands, actuators,
    /// closed loop); `None` past its end.
    pub fn value(&self, i: usize) -> Option<f64> {
        let parts: [&[f64]; 6] = [
            std::slice::from_ref(&self.t),
            self.eta.as_slice(),
            self.nu.as_slice(),
            &self.commands,
            &self.actuators,
            &self.autopilot,
        ];
        let mut i = i;
        for part in parts {
            match part.get(i) {
                Some(&v) => return Some(v),
                None => i -= part.len(),
            }
        }
        None
    }

    /// The row as a CSV line (shortest round-trip decimal of each f64: same bits, same text).
    pub fn csv_line(&self) -> String {
        let mut cols = vec![self.t];
        cols.extend(self.eta.iter());
        cols.extend(self.nu.iter());
        cols.extend(&self.commands);
        cols.extend(&self.actuators);
        cols.extend(&self.autopilot);
        cols.iter()
            .map(|c| c.to_string())
            .collect::<Vec<_>>()
            .join(",")
    }
}

/// Writes rows as CSV.
pub struct CsvWriter<W: Write> {
    out: W,
}

impl<W: Write> CsvWriter<W> {
    /// Starts a CSV with its header ([`crate::telemetry::csv_header`]).
    pub fn new(mut out: W, header: &str) -> std::io::Result<Self> {
        writeln!(out, "{header}")?;
        Ok(Self { out })
    }

    /// Appends one row.
    pub fn write(&mut self, row: &Row) -> std::io::Result<()> {
        writeln!(self.out, "{}", row.csv_line())
    }

    /// Flushes what was written.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

/// Where and why a run diverged.
#[derive(Serialize, Clone, Debug, PartialEq)]
pub struct DivergenceReport {
    /// The vehicle's name.
    pub vehicle: String,
    /// Fixed step at which it was detected.
    pub step: u64,
    /// Simulated time \[s\].
    pub t: f64,
    /// What was wrong.
    pub reason: String,
}

/// Where a run stopped on a signal (SIGINT, SIGTERM).
#[derive(Serialize, Clone, Copy, Debug, PartialEq)]
pub struct Interrupted {
    /// Steps run when it stopped.
    pub step: u64,
    /// Simulated time reached \[s\].
    pub t: f64,
}

/// Figures of merit of a run; averages are over its last half.
#[derive(Serialize, Clone, Debug, PartialEq)]
pub struct Summary {
    /// Vehicle name.
    pub vehicle: String,
    /// Steps run.
    pub steps: u64,
    /// Simulated time reached \[s\].
    pub duration: f64,
    /// Mean surge speed u over the last half \[m/s\].
    pub steady_u: f64,
    /// Mean sway speed v over the last half \[m/s\] (+ = to starboard).
    pub steady_v: f64,
    /// Mean speed through the water |(u, v, w)| over the last half \[m/s\].
    pub steady_speed: f64,
    /// Mean yaw rate r over the last half \[rad/s\] (negative: turning to port).
    pub steady_yaw_rate: f64,
    /// The same in [deg/s].
    pub steady_yaw_rate_deg: f64,
    /// Diameter of the circle fitted (least squares) to the horizontal track over the last
    /// half \[m\]; `null` when the vehicle turns by less than 30° over it, or when the track is
    /// not as long as the arc it turned through (±50 %: turning on the spot).
    pub turning_diameter: Option<f64>,
    /// Mean flight-path angle below the horizontal over the last half \[rad\] (+ = descending):
    /// atan2(depth gained, horizontal path length); a glider's glide angle. `null` when the
    /// vehicle moved less than 1 mm over it.
    pub steady_glide_angle: Option<f64>,
    /// The same in \[deg\].
    pub steady_glide_angle_deg: Option<f64>,
    /// Depth at the end minus depth at the start \[m\] (+ = deeper).
    pub final_depth_change: f64,
    /// Largest |depth − depth at the start| of the run \[m\] (the depth excursion).
    pub max_depth_excursion: f64,
    /// Largest |θ| of the run \[rad\].
    pub max_abs_pitch: f64,
    /// The same in \[deg\].
    pub max_abs_pitch_deg: f64,
    /// Channels whose command was clamped to its range, with the number of steps it was.
    pub clamped: BTreeMap<String, u64>,
    /// Present when the run diverged.
    pub diverged: Option<DivergenceReport>,
    /// Present when a signal stopped the run before its end: the figures are those of the
    /// part run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub interrupted: Option<Interrupted>,
    /// With an autopilot: the figures of each set-point change (rise time 10–90 %, settling
    /// time 2 %, overshoot, steady-state error at the next change or the end).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub setpoint_changes: Vec<SetpointChange>,
    /// With a mission: the cross-track error to the active leg over the run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cross_track: Option<CrossTrack>,
    /// With a station set: the position error while it was.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub station_error: Option<StationError>,
    /// With a circle set: the distance from it while it was.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub circle_error: Option<CircleError>,
    /// With a goto target set: where the run ended relative to it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub goto: Option<GotoOutcome>,
}

/// Distance from the circle being followed, |p − c| − R (+ outside) \[m\].
#[derive(Serialize, Clone, Copy, Debug, PartialEq)]
pub struct CircleError {
    /// RMS over the time the circle was set \[m\].
    pub rms: f64,
    /// Largest |error| \[m\].
    pub max: f64,
    /// RMS over the second half of that time \[m\].
    pub rms_second_half: f64,
    /// Largest |error| over the second half \[m\].
    pub max_second_half: f64,
    /// Radius of the circle \[m\].
    pub radius: f64,
}

/// The end of a go-to-point run.
#[derive(Serialize, Clone, Copy, Debug, PartialEq)]
pub struct GotoOutcome {
    /// Horizontal distance to the target at the end \[m\].
    pub final_distance: f64,
    /// Heading minus the target's heading at the end, wrapped \[rad\].
    pub final_heading_error: f64,
    /// Horizontal speed over ground at the end |(u, v)| \[m/s\].
    pub final_speed: f64,
    /// The first time from which the vehicle stayed within 0.5 m of the target \[s\].
    pub within_half_a_metre_from: Option<f64>,
}

/// Position error while holding a station \[m\].
#[derive(Serialize, Clone, Copy, Debug, PartialEq)]
pub struct StationError {
    /// RMS of the horizontal distance to the station \[m\].
    pub rms: f64,
    /// Largest horizontal distance \[m\].
    pub max: f64,
    /// Largest horizontal distance over the second half of the time held \[m\].
    pub max_second_half: f64,
    /// Largest |depth − station depth| over the second half \[m\].
    pub depth_max_second_half: f64,
}

/// Cross-track error of a mission (LOS guidance's e to the active leg) over every step \[m\].
#[derive(Serialize, Clone, Copy, Debug, PartialEq)]
pub struct CrossTrack {
    /// Root mean square \[m\].
    pub rms: f64,
    /// Largest |e| \[m\].
    pub max: f64,
}

/// The response to one set-point change.
#[derive(Serialize, Clone, Debug, PartialEq)]
pub struct SetpointChange {
    /// Which set-point: `depth` \[m\], `heading` \[rad\] or `speed` \[m/s\].
    pub signal: &'static str,
    /// Its figures (in the signal's unit; a heading's `to` is unwrapped next to `from`).
    #[serde(flatten)]
    pub figures: StepFigures,
}

/// Circle through points in the least-squares sense (Kåsa fit): centre and radius.
pub fn fit_circle(points: &[(f64, f64)]) -> Option<(Vector3<f64>, f64)> {
    let mut a = Matrix3::zeros();
    let mut b = Vector3::zeros();
    for &(x, y) in points {
        let row = Vector3::new(x, y, 1.0);
        a += row * row.transpose();
        b -= row * (x * x + y * y);
    }
    let s = a.lu().solve(&b)?;
    let (cx, cy) = (-0.5 * s.x, -0.5 * s.y);
    let r2 = cx * cx + cy * cy - s.z;
    (r2 > 0.0).then(|| (Vector3::new(cx, cy, 0.0), r2.sqrt()))
}

/// A set-point's name, how to pick it from the set-points, how to measure it from a row, and
/// whether it is an angle.
type Signal = (
    &'static str,
    fn(&bevy_hydrodynamics::model::control::Setpoints) -> Option<f64>,
    fn(&Sample) -> f64,
    bool,
);

/// The figures of a cross-track error series; `None` for none.
fn cross_track(e: &[f64]) -> Option<CrossTrack> {
    if e.is_empty() {
        return None;
    }
    let rms = (e.iter().map(|e| e * e).sum::<f64>() / e.len() as f64).sqrt();
    let max = e.iter().map(|e| e.abs()).fold(0.0, f64::max);
    Some(CrossTrack { rms, max })
}

/// An angle's samples made continuous (each step the wrapped increment) \[rad\].
fn unwrapped(samples: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    for (t, a) in samples {
        let next = match out.last() {
            Some(&(_, prev)) => prev + wrap_angle(a - prev),
            None => a,
        };
        out.push((t, next));
    }
    out
}

/// One step's state as the summary keeps it (of a [`Row`], what its figures need).
#[derive(Clone, Copy, Debug)]
struct Sample {
    /// Time \[s\].
    t: f64,
    /// η, as in [`Row::eta`].
    eta: Vector6<f64>,
    /// ν, as in [`Row::nu`].
    nu: Vector6<f64>,
}

/// Accumulates the summary's figures from every step (recorded or not).
#[derive(Default, Clone, Debug)]
pub struct SummaryBuilder {
    rows: Vec<Sample>,
    /// Steps each channel's command was clamped, by channel.
    pub clamped: BTreeMap<String, u64>,
    /// The autopilot's set-point schedule, for the figures of its changes.
    pub setpoints: Option<SetpointSchedule>,
    cross_track: Vec<f64>,
    /// Where a signal stopped the run, if one did.
    pub interrupted: Option<Interrupted>,
}

impl SummaryBuilder {
    /// Adds one state (the summary needs t, η and ν only).
    pub fn add(&mut self, row: &Row) {
        if let Some(&e) = row.autopilot.get(5)
            && e.is_finite()
        {
            self.cross_track.push(e);
        }
        self.rows.push(Sample {
            t: row.t,
            eta: row.eta,
            nu: row.nu,
        });
    }

    /// The position error while a station is set.
    fn station_error(&self) -> Option<StationError> {
        let schedule = self.setpoints.as_ref()?;
        let errors: Vec<(f64, f64)> = self
            .rows
            .iter()
            .filter_map(|r| {
                let st = schedule.at(r.t).station?;
                let d = (r.eta[0] - st.north).hypot(r.eta[1] - st.east);
                Some((d, (r.eta[2] - st.depth).abs()))
            })
            .collect();
        if errors.is_empty() {
            return None;
        }
        let rms = (errors.iter().map(|e| e.0 * e.0).sum::<f64>() / errors.len() as f64).sqrt();
        let late = &errors[errors.len() / 2..];
        let max_of =
            |v: &[(f64, f64)], f: fn(&(f64, f64)) -> f64| v.iter().map(f).fold(0.0, f64::max);
        Some(StationError {
            rms,
            max: max_of(&errors[..], |e| e.0),
            max_second_half: max_of(late, |e| e.0),
            depth_max_second_half: max_of(late, |e| e.1),
        })
    }

    /// The distance from the circle while one is set.
    fn circle_error(&self) -> Option<CircleError> {
        let schedule = self.setpoints.as_ref()?;
        let mut radius = 0.0;
        let errors: Vec<f64> = self
            .rows
            .iter()
            .filter_map(|r| {
                let c = schedule.at(r.t).circle?;
                radius = c.radius;
                Some((r.eta[0] - c.north).hypot(r.eta[1] - c.east) - c.radius)
            })
            .collect();
        let all = cross_track(&errors)?;
        let late = cross_track(&errors[errors.len() / 2..])?;
        Some(CircleError {
            rms: all.rms,
            max: all.max,
            rms_second_half: late.rms,
            max_second_half: late.max,
            radius,
        })
    }

    /// Where the run ended relative to the goto target in force at its end.
    fn goto_outcome(&self) -> Option<GotoOutcome> {
        let schedule = self.setpoints.as_ref()?;
        let last = self.rows.last()?;
        let g = schedule.at(last.t).goto?;
        let distance = |r: &Sample| (r.eta[0] - g.north).hypot(r.eta[1] - g.east);
        let out = self.rows.iter().rposition(|r| distance(r) >= 0.5);
        let within = match out {
            Some(k) => self.rows.get(k + 1).map(|r| r.t),
            None => self.rows.first().map(|r| r.t),
        };
        Some(GotoOutcome {
            final_distance: distance(last),
            final_heading_error: wrap_angle(last.eta[5] - g.heading),
            final_speed: last.nu[0].hypot(last.nu[1]),
            within_half_a_metre_from: within,
        })
    }

    /// The figures of every set-point change of the schedule.
    fn setpoint_changes(&self) -> Vec<SetpointChange> {
        let Some(schedule) = &self.setpoints else {
            return Vec::new();
        };
        let signals: [Signal; 3] = [
            ("depth", |s| s.depth, |r| r.eta[2], false),
            ("heading", |s| s.heading, |r| r.eta[5], true),
            ("speed", |s| s.speed, |r| r.nu[0], false),
        ];
        let mut out = Vec::new();
        for (signal, pick, measure, angle) in signals {
            // the times this set-point changes, with its new value
            let mut changes: Vec<(f64, f64)> = Vec::new();
            let mut last = None;
            for (t, s) in schedule.times.iter().zip(&schedule.setpoints) {
                if pick(s) != last {
                    last = pick(s);
                    if let Some(v) = last {
                        changes.push((*t, v));
                    }
                }
            }
            for (k, &(t0, to)) in changes.iter().enumerate() {
                let t1 = changes.get(k + 1).map_or(f64::INFINITY, |c| c.0);
                let rows = self
                    .rows
                    .iter()
                    .filter(|r| r.t >= t0 - 1e-9 && r.t < t1 - 1e-9);
                let samples = if angle {
                    unwrapped(rows.map(|r| (r.t, measure(r))))
                } else {
                    rows.map(|r| (r.t, measure(r))).collect()
                };
                let Some(&(_, from)) = samples.first() else {
                    continue;
                };
                let target = if angle {
                    from + wrap_angle(to - from)
                } else {
                    to
                };
                if let Some(figures) = step_figures(&samples, target) {
                    out.push(SetpointChange { signal, figures });
                }
            }
        }
        out
    }

    /// The summary of what was added.
    pub fn finish(&self, vehicle: &str, steps: u64, diverged: Option<DivergenceReport>) -> Summary {
        let half = &self.rows[self.rows.len() / 2..];
        let mean =
            |f: fn(&Sample) -> f64| half.iter().map(f).sum::<f64>() / half.len().max(1) as f64;
        let steady_yaw_rate = mean(|r| r.nu[5]);
        let span_t = half.last().map_or(0.0, |l| l.t) - half.first().map_or(0.0, |f| f.t);
        let turned = (steady_yaw_rate * span_t).abs();
        let turning_diameter = if turned > 30f64.to_radians() {
            let points: Vec<(f64, f64)> = half.iter().map(|r| (r.eta[0], r.eta[1])).collect();
            let path: f64 = points
                .windows(2)
                .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
                .sum();
            // a track that is a circle is as long as the arc it turned through; one that is
            // not (turning on the spot) has no diameter
            fit_circle(&points)
                .filter(|(_, r)| path > 1e-3 && (path - r * turned).abs() < 0.5 * path)
                .map(|(_, r)| 2.0 * r)
        } else {
            None
        };
        let depth = |r: Option<&Sample>| r.map_or(0.0, |r| r.eta[2]);
        let glide = glide_angle(half);
        let max_abs_pitch = self.rows.iter().map(|r| r.eta[4].abs()).fold(0.0, f64::max);
        Summary {
            vehicle: vehicle.to_string(),
            steps,
            duration: self.rows.last().map_or(0.0, |l| l.t),
            steady_u: mean(|r| r.nu[0]),
            steady_v: mean(|r| r.nu[1]),
            steady_speed: mean(|r| r.nu.fixed_rows::<3>(0).norm()),
            steady_yaw_rate,
            steady_yaw_rate_deg: steady_yaw_rate.to_degrees(),
            turning_diameter,
            steady_glide_angle: glide,
            steady_glide_angle_deg: glide.map(f64::to_degrees),
            final_depth_change: depth(self.rows.last()) - depth(self.rows.first()),
            max_depth_excursion: self
                .rows
                .iter()
                .map(|r| (r.eta[2] - depth(self.rows.first())).abs())
                .fold(0.0, f64::max),
            max_abs_pitch,
            max_abs_pitch_deg: max_abs_pitch.to_degrees(),
            clamped: self.clamped.clone(),
            diverged,
            interrupted: self.interrupted,
            setpoint_changes: self.setpoint_changes(),
            cross_track: cross_track(&self.cross_track),
            station_error: self.station_error(),
            circle_error: self.circle_error(),
            goto: self.goto_outcome(),
        }
    }
}

/// atan2(depth gained, horizontal path length) over `rows` \[rad\]; `None` under 1 mm of motion.
fn glide_angle(rows: &[Sample]) -> Option<f64> {
    let (first, last) = (rows.first()?, rows.last()?);
    let dz = last.eta[2] - first.eta[2];
    let path: f64 = rows
        .windows(2)
        .map(|w| (w[1].eta[0] - w[0].eta[0]).hypot(w[1].eta[1] - w[0].eta[1]))
        .sum();
    (dz.hypot(path) >= 1e-3).then(|| dz.atan2(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight descent at 30° below the horizontal, a climb at 10° on a helix (the path
    /// length, not the displacement, is the horizontal run), and no motion.
    #[test]
    fn the_glide_angle_is_the_flight_path_angle_over_the_last_half() {
        let row = |x: f64, y: f64, z: f64| Sample {
            t: 0.0,
            eta: Vector6::new(x, y, z, 0.0, 0.0, 0.0),
            nu: Vector6::zeros(),
        };
        let tan30 = 30f64.to_radians().tan();
        let line: Vec<Sample> = (0..=100)
            .map(|k| row(k as f64, 0.0, 10.0 + tan30 * k as f64))
            .collect();
        let g = glide_angle(&line).expect("moving");
        assert!((g - 30f64.to_radians()).abs() < 1e-12, "{g}");
        let tan10 = 10f64.to_radians().tan();
        let helix: Vec<Sample> = (0..=2000)
            .map(|k| {
                let a = k as f64 * 0.01;
                row(5.0 * a.cos(), 5.0 * a.sin(), 50.0 - tan10 * 5.0 * a)
            })
            .collect();
        let g = glide_angle(&helix).expect("moving");
        // the chords are 4e-6 shorter than the arc
        assert!((g + 10f64.to_radians()).abs() < 1e-5, "{g}");
        assert_eq!(glide_angle(&[row(1.0, 2.0, 3.0), row(1.0, 2.0, 3.0)]), None);
    }

    /// A steady turn at yaw rate r and speed U on a circle of radius U/r, sampled every 0.01 s
    /// for `seconds`: the last half turns through r·seconds/2.
    fn turning(r: f64, seconds: f64) -> Summary {
        let (u, dt) = (1.5, 0.01);
        let mut b = SummaryBuilder::default();
        let n = (seconds / dt).round() as usize;
        for k in 0..=n {
            let t = k as f64 * dt;
            let psi = r * t;
            let (x, y) = ((u / r) * psi.sin(), (u / r) * (1.0 - psi.cos()));
            b.add(&Row {
                t,
                eta: Vector6::new(x, y, 10.0, 0.0, 0.0, psi),
                nu: Vector6::new(u, 0.0, 0.0, 0.0, 0.0, r),
                commands: vec![],
                actuators: vec![],
                autopilot: vec![],
            });
        }
        b.finish("test", n as u64, None)
    }

    /// The summary's rule: a turning diameter only when the last half turns through more than
    /// 30°, and then the circle's, 2U/r.
    #[test]
    fn the_turning_diameter_needs_30_degrees_of_turn() {
        let seconds = 20.0;
        // 29° and 31° over the last 10 s
        let slow = turning(29f64.to_radians() / 10.0, seconds);
        assert_eq!(slow.turning_diameter, None);
        let r = 31f64.to_radians() / 10.0;
        let fast = turning(r, seconds);
        let d = fast.turning_diameter.expect("turning");
        assert!(
            (d - 2.0 * 1.5 / r).abs() < 1e-9 * d,
            "D = {d} m, 2U/r = {}",
            2.0 * 1.5 / r
        );
        assert!((fast.steady_yaw_rate - r).abs() < 1e-15 && (fast.steady_u - 1.5).abs() < 1e-15);
    }

    #[test]
    fn circle_fit_recovers_a_circle() {
        let pts: Vec<(f64, f64)> = (0..50)
            .map(|i| {
                let a = i as f64 * 0.1;
                (3.0 + 7.5 * a.cos(), -2.0 + 7.5 * a.sin())
            })
            .collect();
        let (c, r) = fit_circle(&pts).expect("a circle");
        assert!((c.x - 3.0).abs() < 1e-9 && (c.y + 2.0).abs() < 1e-9 && (r - 7.5).abs() < 1e-9);
    }
}

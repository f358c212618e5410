//! Scenario files: a vehicle, an initial state, the water, an input schedule, how long and how
//! finely to run, and what to record.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub use bevy_hydrodynamics::SensorsSpec;
use bevy_hydrodynamics::files::{self, FileError};
use bevy_hydrodynamics::model::control::{
    Autopilot, AutopilotSpec, Circle, GotoTarget, LosGains, LosGuidance, Setpoints, Station,
    Waypoint,
};
use bevy_hydrodynamics::model::math::rzyx;
use bevy_hydrodynamics::model::{ActuatorState, Environment, Integrator, SpecError, VehicleModel};
use bevy_hydrodynamics::{ControllerSpec, InitialState};

use crate::expect::Expectation;
use crate::policy::LoadedPolicy;
use crate::tasks::Goal;
use nalgebra::{Vector3, Vector6};
use serde::{Deserialize, Serialize};

/// Initial pose and velocity.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// Body-origin position (north, east, depth) \[m\].
    pub position: [f64; 3],
    /// Attitude (roll φ, pitch θ, yaw ψ) \[rad\]; ψ = 0 heads north.
    #[serde(default)]
    pub attitude: [f64; 3],
    /// Body velocity ν = (u, v, w, p, q, r) [m/s, rad/s].
    #[serde(default)]
    pub velocity: [f64; 6],
    /// Initial state of actuators, by name, in their channel's unit (a vehicle under way
    /// starts with its shaft turning: `{"propeller": 25.0}`); the others start at the state
    /// their file gives. Their commands start there too.
    #[serde(default)]
    pub actuators: BTreeMap<String, f64>,
}

/// From time `t` on, these commands, by channel (`{"rudder": 0.17, "propeller": 25.0}`); a
/// channel left out keeps its previous command (at first its actuator's initial state).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InputStep {
    /// Time the step takes effect \[s\].
    pub t: f64,
    /// Commands by channel name, in the channels' units.
    #[serde(default)]
    pub commands: BTreeMap<String, f64>,
    /// A desired generalized force τ = (X, Y, Z \[N\], K, M, N \[N·m\]) for the vehicle's thrust
    /// allocation, from `t` on (body axes about the origin; only the allocation's DOFs
    /// count): the allocation then drives the thrusters, whatever `commands` says for them.
    #[serde(default)]
    pub allocation: Option<[f64; 6]>,
}

/// A position in a sorted list of change times that moves forward with time: a look-up is
/// O(1) amortised while time only grows (a step back searches from the start).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Cursor(usize);

impl Cursor {
    /// How many of `times` (sorted) have begun at time `t` \[s\] (each from 1 ns before it).
    pub fn begun(&mut self, times: &[f64], t: f64) -> usize {
        let t = t + 1e-9;
        if self.0 > times.len() || (self.0 > 0 && times[self.0 - 1] > t) {
            self.0 = times.partition_point(|&s| s <= t);
        }
        while self.0 < times.len() && times[self.0] <= t {
            self.0 += 1;
        }
        self.0
    }
}

/// A scenario's input schedule resolved to the vehicle's channels: the full command vector
/// from each change on (one flat list, `channels` values a change), looked up with a
/// [`Cursor`] (O(1) amortised per step as time moves forward) or by binary search.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct InputSchedule {
    times: Vec<f64>,
    commands: Vec<f64>,
    allocation: Vec<Option<Vector6<f64>>>,
    initial: Vec<f64>,
}

impl InputSchedule {
    /// Resolves `inputs` against the vehicle's channels, starting from `initial` (one per
    /// channel). A channel the vehicle does not have is an error naming it and the valid ones.
    pub fn new(
        inputs: &[InputStep],
        vehicle: &VehicleModel,
        initial: Vec<f64>,
    ) -> Result<Self, SpecError> {
        let set = &vehicle.actuators;
        let mut current = initial.clone();
        let mut tau = None;
        let mut schedule = Self {
            initial,
            ..Self::default()
        };
        for (i, step) in inputs.iter().enumerate() {
            for (name, &value) in &step.commands {
                let Some(k) = set.channel(name) else {
                    return Err(bad(
                        &format!("inputs[{i}].commands.{name}"),
                        vehicle.unknown_channel(name),
                    ));
                };
                current[k] = value;
            }
            if let Some(t) = step.allocation {
                if vehicle.allocator.is_none() {
                    return Err(bad(
                        &format!("inputs[{i}].allocation"),
                        format!(
                            "the vehicle `{}` has no `allocation` in its file",
                            vehicle.spec.name.escape_debug()
                        ),
                    ));
                }
                tau = Some(Vector6::from(t));
            }
            schedule.times.push(step.t);
            schedule.commands.extend_from_slice(&current);
            schedule.allocation.push(tau);
        }
        Ok(schedule)
    }

    /// How many steps of the schedule have begun at time `t` \[s\] (a step takes effect from
    /// 1 ns before its time).
    fn begun(&self, t: f64) -> usize {
        self.times.partition_point(|&s| s <= t + 1e-9)
    }

    /// The commands after `k` changes.
    fn commands_after(&self, k: usize) -> &[f64] {
        let n = self.initial.len();
        match k {
            0 => &self.initial,
            k => &self.commands[(k - 1) * n..k * n],
        }
    }

    /// The commands in force at time `t` \[s\], one per channel.
    pub fn at(&self, t: f64) -> &[f64] {
        self.commands_after(self.begun(t))
    }

    /// The desired τ for the allocation at time `t` \[s\], once one has been given.
    pub fn allocation_at(&self, t: f64) -> Option<Vector6<f64>> {
        self.begun(t)
            .checked_sub(1)
            .and_then(|k| self.allocation[k])
    }

    /// [`Self::at`] and [`Self::allocation_at`] through `cursor`: O(1) amortised as `t` grows.
    pub fn at_cursor(&self, t: f64, cursor: &mut Cursor) -> (&[f64], Option<Vector6<f64>>) {
        let k = cursor.begun(&self.times, t);
        let tau = k.checked_sub(1).and_then(|k| self.allocation[k]);
        (self.commands_after(k), tau)
    }
}

/// From time `t` on, these set-points; one left out keeps its previous value (at first: none,
/// that loop disengaged). Heading in \[rad\] (0 north, + towards east), depth in \[m\] (+ down),
/// speed in \[m/s\].
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SetpointStep {
    /// Time the set-points take effect \[s\].
    pub t: f64,
    /// Depth z_d \[m\].
    #[serde(default)]
    pub depth: Option<f64>,
    /// Heading ψ_d \[rad\].
    #[serde(default)]
    pub heading: Option<f64>,
    /// Surge speed u_d \[m/s\].
    #[serde(default)]
    pub speed: Option<f64>,
    /// A glider's yo-yo band (top, bottom) \[m\].
    #[serde(default)]
    pub yo_yo: Option<(f64, f64)>,
    /// A station to hold: (north, east, depth \[m\], heading \[rad\]).
    #[serde(default)]
    pub station: Option<Station>,
    /// A circle to follow: (north, east, radius \[m\], speed \[m/s\], clockwise).
    #[serde(default)]
    pub circle: Option<Circle>,
    /// A point to go to: (north, east \[m\], heading \[rad\]).
    #[serde(default)]
    pub goto: Option<GotoTarget>,
}

/// A mission, one of: waypoints flown by LOS guidance from the vehicle's initial position, a
/// circle for the tracking loop, a point with a final heading for the goto loop (the last two
/// from t = 0 on, for the whole run).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MissionSpec {
    /// Waypoints (north, east, depth) \[m\], in order; the path starts at the initial position.
    #[serde(default)]
    pub waypoints: Option<Vec<Waypoint>>,
    /// Lookahead distance and acceptance radius \[m\] (with `waypoints`).
    #[serde(default)]
    pub guidance: Option<LosGains>,
    /// A circle: (north, east, radius \[m\], speed \[m/s\], clockwise).
    #[serde(default)]
    pub circle: Option<Circle>,
    /// A target: (north, east \[m\], heading \[rad\]).
    #[serde(default)]
    pub goto: Option<GotoTarget>,
}

/// A scenario's closed-loop part: the controllers, a set-point schedule and a mission. The
/// input schedule still sets every channel; a channel an engaged loop commands is the loop's.
/// A mission sets the heading (and, with a depth loop, the depth) set-points from t = 0 on;
/// the schedule's other set-points (speed) still apply.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AutopilotScenario {
    /// The loops, their gains and outputs.
    pub controllers: AutopilotSpec,
    /// Set-point changes, in time order.
    #[serde(default)]
    pub setpoints: Vec<SetpointStep>,
    /// Waypoints to fly, if any.
    #[serde(default)]
    pub mission: Option<MissionSpec>,
}

/// A scenario's autopilot, resolved against its vehicle.
#[derive(Clone, Debug)]
pub struct LoadedAutopilot {
    /// The loops, at rest.
    pub pilot: Autopilot,
    /// The set-point schedule.
    pub schedule: SetpointSchedule,
    /// The mission's guidance (its path from the initial position), if any.
    pub mission: Option<LosGuidance>,
}

/// A set-point schedule resolved: the full set-points from each change on.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SetpointSchedule {
    /// Times of the changes \[s\].
    pub times: Vec<f64>,
    /// The set-points in force from each change on.
    pub setpoints: Vec<Setpoints>,
}

impl SetpointSchedule {
    /// Resolves and checks `steps` against the autopilot's loops and limits.
    pub fn new(steps: &[SetpointStep], autopilot: &Autopilot) -> Result<Self, SpecError> {
        let mut current = Setpoints::default();
        let mut schedule = Self::default();
        let mut last = f64::NEG_INFINITY;
        for (i, step) in steps.iter().enumerate() {
            let field = format!("autopilot.setpoints[{i}]");
            if !(step.t.is_finite() && step.t >= 0.0) || step.t < last {
                return Err(bad(
                    &format!("{field}.t"),
                    format!(
                        "{} s: set-point times must be finite, ≥ 0 and in increasing order",
                        step.t
                    ),
                ));
            }
            last = step.t;
            let given = Setpoints {
                depth: step.depth,
                heading: step.heading,
                speed: step.speed,
                yo_yo: step.yo_yo,
                station: step.station,
                circle: step.circle,
                goto: step.goto,
            };
            autopilot.check(&given, &field)?;
            current.depth = step.depth.or(current.depth);
            current.heading = step.heading.or(current.heading);
            current.speed = step.speed.or(current.speed);
            current.yo_yo = step.yo_yo.or(current.yo_yo);
            current.station = step.station.or(current.station);
            current.circle = step.circle.or(current.circle);
            current.goto = step.goto.or(current.goto);
            schedule.times.push(step.t);
            schedule.setpoints.push(current);
        }
        Ok(schedule)
    }

    /// A mission's circle and goto target in force from t = 0 on, under every change that
    /// does not set its own.
    fn with_path(&mut self, circle: Option<Circle>, goto: Option<GotoTarget>) {
        if self.times.first().is_none_or(|&t| t > 0.0) {
            self.times.insert(0, 0.0);
            self.setpoints.insert(0, Setpoints::default());
        }
        for s in &mut self.setpoints {
            s.circle = s.circle.or(circle);
            s.goto = s.goto.or(goto);
        }
    }

    /// [`Self::at`] through `cursor`: O(1) amortised as `t` grows.
    pub fn at_cursor(&self, t: f64, cursor: &mut Cursor) -> Setpoints {
        match cursor.begun(&self.times, t) {
            0 => Setpoints::default(),
            k => self.setpoints[k - 1],
        }
    }

    /// The set-points in force at time `t` \[s\] (a change takes effect from 1 ns before its time).
    pub fn at(&self, t: f64) -> Setpoints {
        match self.times.partition_point(|&s| s <= t + 1e-9) {
            0 => Setpoints::default(),
            k => self.setpoints[k - 1],
        }
    }
}

/// What to record.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RecordSpec {
    /// Record one CSV row every this many steps (the first and last state always).
    pub every: u32,
}

impl Default for RecordSpec {
    fn default() -> Self {
        Self { every: 1 }
    }
}

/// Limits beyond which the run counts as diverged and stops (exit code 3): the plugin's
/// [`bevy_hydrodynamics::HydroSettings`], which checks them (`plugins::systems::divergence`).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct DivergenceSpec {
    /// Largest linear speed \[m/s\].
    pub max_speed: f64,
    /// Largest angular speed \[rad/s\].
    pub max_angular_speed: f64,
}

impl Default for DivergenceSpec {
    fn default() -> Self {
        Self {
            max_speed: 50.0,
            max_angular_speed: 50.0,
        }
    }
}

/// A scenario as its RON file describes it.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Vehicle file, relative to the scenario file's folder.
    pub vehicle: String,
    /// `PATH=VALUE` overrides of the vehicle file's fields (e.g. `"buoyancy.force=299"`).
    #[serde(default)]
    pub vehicle_overrides: Vec<String>,
    /// Initial state.
    pub initial: InitialSpec,
    /// Water properties and current.
    #[serde(default)]
    pub environment: Environment,
    /// Piecewise-constant input schedule, in time order.
    #[serde(default)]
    pub inputs: Vec<InputStep>,
    /// Controllers and their set-points (closed loop), if any.
    #[serde(default)]
    pub autopilot: Option<AutopilotScenario>,
    /// Controllers of the user's kinds ([`ControllerKind`](bevy_hydrodynamics::ControllerKind),
    /// registered by their crate), `controllers: [SpeedHold(…)]`, each checked against the
    /// vehicle at load and put on its body at spawn; they run after the autopilot in
    /// `HydroSystems::Control` and their columns follow its columns in the telemetry.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub controllers: Vec<ControllerSpec>,
    /// A trained policy flying the vehicle, if any (`policy: (file: "../policies/remus_depth.onnx",
    /// goal: Depth(target: 15.0))`; [`crate::policy`], the `policy` feature): it commands its
    /// channels every step, before the autopilot, acting once a control period.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub policy: Option<PolicySpec>,
    /// Sensors, if any.
    #[serde(default)]
    pub sensors: Option<SensorsSpec>,
    /// Depth of a flat seabed \[m\], if any: a fixed Rapier collider the vehicle rests on and a
    /// DVL locks on to.
    #[serde(default)]
    pub seabed: Option<f64>,
    /// Simulated time \[s\].
    pub duration: f64,
    /// Fixed step \[s\].
    pub dt: f64,
    /// How each step advances the vehicles' state: `Midpoint` (the default, the explicit
    /// midpoint rule the validation holds to) or `SemiImplicitEuler` (one evaluation of the
    /// model per step instead of two: first order, for arenas that trade accuracy for speed).
    #[serde(default)]
    pub integrator: Integrator,
    /// Recording options.
    #[serde(default)]
    pub record: RecordSpec,
    /// Divergence limits.
    #[serde(default)]
    pub divergence: DivergenceSpec,
    /// Many vehicles in one world ([`crate::fleet`]): each member starts from this scenario's
    /// `vehicle`, `vehicle_overrides`, `initial`, `inputs` and `autopilot` and changes what
    /// it gives; the scenario's own vehicle is then not spawned.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fleet: Option<FleetSpec>,
    /// Checks of the run ([`crate::expect`]): what `hydro-headless test` and
    /// [`crate::check::check`] evaluate (and check at load, [`crate::check::prepare`]); a plain
    /// run, with its overrides, ignores them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub expect: Vec<Expectation>,
}

/// A trained policy flying a scenario's vehicle ([`crate::policy`]).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PolicySpec {
    /// Its ONNX file (exported by `bevy_hydro.onnx`), relative to the scenario file's folder.
    pub file: String,
    /// What it aims at: its task's [`Goal`] (`Depth(target: 15.0)`); a station task's
    /// default is the start.
    #[serde(default)]
    pub goal: Option<Goal>,
}

/// A scenario with its vehicle loaded and checked.
#[derive(Clone, Debug)]
pub struct LoadedScenario {
    /// The scenario file.
    pub path: PathBuf,
    /// What it says (after overrides).
    pub scenario: Scenario,
    /// Its vehicle file.
    pub vehicle_path: PathBuf,
    /// Its vehicle (after overrides).
    pub vehicle: Arc<VehicleModel>,
    /// The actuators at the start.
    pub initial_actuators: ActuatorState,
    /// The input schedule, resolved to the vehicle's channels.
    pub schedule: InputSchedule,
    /// The autopilot, if the scenario has one.
    pub autopilot: Option<LoadedAutopilot>,
    /// The policy flying it, if the scenario has one.
    pub policy: Option<LoadedPolicy>,
}

/// The deepest seabed a scenario may have \[m\] (the Challenger Deep is 10 935 m).
const MAX_SEABED_DEPTH: f64 = 11_000.0;

/// The shortest step a scenario may take \[s\] (bevy_time panics below a nanosecond; a
/// microsecond already resolves any actuator this crate models).
pub const MIN_DT: f64 = 1e-6;

/// The most steps a run may take (about four hours of one core at 15 µs a step).
pub const MAX_STEPS: u64 = 1_000_000_000;

/// How far from the earth origin a vehicle may start \[m\]: ten thousand kilometres.
pub const MAX_DISTANCE: f64 = 1e7;

pub(crate) fn bad(field: &str, message: String) -> SpecError {
    SpecError {
        field: field.to_string(),
        message,
    }
}

impl Scenario {
    /// A seabed must be a finite depth below the free surface and below the start.
    fn validate_seabed(&self) -> Result<(), SpecError> {
        let Some(depth) = self.seabed else {
            return Ok(());
        };
        let (surface, start) = (self.environment.surface, self.initial.position[2]);
        if !(depth.is_finite() && depth > surface && depth.abs() <= MAX_SEABED_DEPTH) {
            return Err(bad(
                "seabed",
                format!(
                    "{depth} m: a seabed must lie below the surface ({surface} m) and at most {MAX_SEABED_DEPTH} m deep"
                ),
            ));
        }
        if start >= depth {
            return Err(bad(
                "seabed",
                format!("{depth} m: the vehicle starts at {start} m, at or below the seabed"),
            ));
        }
        Ok(())
    }

    /// Number of fixed steps (duration / dt, rounded; [`Self::validate`] refuses a duration
    /// that is not a whole number of steps).
    pub fn steps(&self) -> u64 {
        (self.duration / self.dt).round() as u64
    }

    /// Checks the step and the duration: dt in [[`MIN_DT`], 1] s, a duration of a whole number
    /// of steps (to 1e-9 of a step), at most [`MAX_STEPS`] of them.
    fn validate_time(&self) -> Result<(), SpecError> {
        if !(self.dt.is_finite() && (MIN_DT..=1.0).contains(&self.dt)) {
            return Err(bad(
                "dt",
                format!("{:?} s: the step must be in [{MIN_DT:?}, 1] s", self.dt),
            ));
        }
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return Err(bad(
                "duration",
                format!("{} s: must be positive", self.duration),
            ));
        }
        let steps = self.duration / self.dt;
        if steps > MAX_STEPS as f64 {
            return Err(bad(
                "duration",
                format!(
                    "{:?} s is {steps:.3e} steps of {:?} s, more than the {MAX_STEPS:.0e} a run may take",
                    self.duration, self.dt
                ),
            ));
        }
        if self.steps() == 0 {
            return Err(bad(
                "duration",
                format!(
                    "{} s is shorter than one step of {} s",
                    self.duration, self.dt
                ),
            ));
        }
        if (steps - steps.round()).abs() > 1e-9 * steps.max(1.0) {
            return Err(bad(
                "duration",
                format!(
                    "{:?} s is not a whole number of steps of {:?} s (it would run {} step(s), {:?} s): give a multiple of dt",
                    self.duration,
                    self.dt,
                    self.steps(),
                    self.steps() as f64 * self.dt
                ),
            ));
        }
        Ok(())
    }

    /// Checks the initial state: finite, within [`MAX_DISTANCE`] of the origin, angles within
    /// ±4π.
    fn validate_initial(&self) -> Result<(), SpecError> {
        let init = &self.initial;
        let angle = 4.0 * std::f64::consts::PI;
        for (name, values, max) in [
            ("initial.position", &init.position[..], MAX_DISTANCE),
            ("initial.attitude", &init.attitude[..], angle),
            ("initial.velocity", &init.velocity[..], f64::INFINITY),
        ] {
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                return Err(bad(
                    &format!("{name}[{i}]"),
                    format!("{} is not a finite number", values[i]),
                ));
            }
            if let Some(i) = values.iter().position(|v| v.abs() > max) {
                return Err(bad(
                    &format!("{name}[{i}]"),
                    format!("{:?}: beyond ±{max:.4e}", values[i]),
                ));
            }
        }
        Ok(())
    }

    /// The size of the telemetry this run writes, roughly \[bytes\] (25 bytes a column).
    pub fn telemetry_bytes(&self, columns: usize) -> f64 {
        (self.steps() / self.record.every.max(1) as u64 + 1) as f64 * columns as f64 * 25.0
    }

    /// Checks every value; names the field.
    pub fn validate(&self) -> Result<(), SpecError> {
        self.validate_time()?;
        self.environment.validate()?;
        self.validate_initial()?;
        let mut last = f64::NEG_INFINITY;
        for (i, step) in self.inputs.iter().enumerate() {
            if !(step.t.is_finite() && step.t >= 0.0) || step.t < last {
                return Err(bad(
                    &format!("inputs[{i}].t"),
                    format!(
                        "{} s: input times must be finite, ≥ 0 and in increasing order",
                        step.t
                    ),
                ));
            }
            last = step.t;
            if let Some(j) = step
                .allocation
                .and_then(|a| a.iter().position(|v| !v.is_finite()))
            {
                return Err(bad(
                    &format!("inputs[{i}].allocation[{j}]"),
                    "not a finite number".into(),
                ));
            }
            for (name, v) in &step.commands {
                if !v.is_finite() {
                    return Err(bad(
                        &format!("inputs[{i}].commands.{name}"),
                        format!("{v} is not a finite number"),
                    ));
                }
            }
        }
        if let Some(sensors) = &self.sensors {
            sensors
                .validate()
                .map_err(|(f, m)| bad(&format!("sensors.{f}"), m))?;
        }
        self.validate_seabed()?;
        if self.record.every == 0 {
            return Err(bad("record.every", "must be at least 1".into()));
        }
        let d = &self.divergence;
        if !(d.max_speed > 0.0 && d.max_angular_speed > 0.0) {
            return Err(bad("divergence", "limits must be positive".into()));
        }
        Ok(())
    }

    /// The times of the rows this run records.
    pub fn recording(&self) -> crate::expect::Recording {
        crate::expect::Recording {
            dt: self.dt,
            every: self.record.every,
            steps: self.steps(),
        }
    }

    /// Checks that the step resolves what the vehicle's actuators do (an oscillating fin's
    /// beat needs 20 steps a period).
    pub fn check_step(&self, vehicle: &VehicleModel) -> Result<(), SpecError> {
        match vehicle.actuators.step_too_long(self.dt) {
            Some((max, why)) => Err(bad(
                "dt",
                format!(
                    "{} s is too long for this vehicle: {why}, so dt must be at most {max:.6} s (or narrow the fin's frequency_range)",
                    self.dt
                ),
            )),
            _ => Ok(()),
        }
    }

    /// The vehicle's actuators at the start: their files' initial states with the scenario's
    /// `initial.actuators` over them (an unknown name or a state outside its channel's range
    /// is an error naming it).
    pub fn initial_actuators(&self, vehicle: &VehicleModel) -> Result<ActuatorState, SpecError> {
        let set = &vehicle.actuators;
        let mut state = set.initial_state();
        for (name, &value) in &self.initial.actuators {
            let field = format!("initial.actuators.{name}");
            let Some(k) = set.channel(name) else {
                return Err(bad(&field, vehicle.unknown_channel(name)));
            };
            let ch = &set.channels[k];
            if !(value.is_finite() && (ch.min..=ch.max).contains(&value)) {
                return Err(bad(
                    &field,
                    format!(
                        "{value} {}: outside the channel's range ({}, {})",
                        ch.unit, ch.min, ch.max
                    ),
                ));
            }
            let x = set.follower(k);
            state.state[x] = value;
            state.acting[x] = value;
            state.commands[k] = value;
        }
        Ok(state)
    }

    /// The scenario's autopilot resolved against the vehicle, with its set-point schedule.
    pub fn resolve_autopilot(
        &self,
        vehicle: &VehicleModel,
    ) -> Result<Option<LoadedAutopilot>, SpecError> {
        let Some(a) = &self.autopilot else {
            return Ok(None);
        };
        let pilot = a.controllers.resolve(vehicle, "autopilot.controllers")?;
        let mut schedule = SetpointSchedule::new(&a.setpoints, &pilot)?;
        let mission = match &a.mission {
            Some(m) => self.resolve_mission(m, &pilot, &mut schedule)?,
            None => None,
        };
        Ok(Some(LoadedAutopilot {
            pilot,
            schedule,
            mission,
        }))
    }

    /// A mission: waypoints resolved to their guidance, or a circle or goto target checked
    /// against the autopilot's loops and put into the set-points from t = 0 on.
    fn resolve_mission(
        &self,
        m: &MissionSpec,
        pilot: &Autopilot,
        schedule: &mut SetpointSchedule,
    ) -> Result<Option<LosGuidance>, SpecError> {
        let field = "autopilot.mission";
        let given = [m.waypoints.is_some(), m.circle.is_some(), m.goto.is_some()];
        if given.iter().filter(|&&g| g).count() != 1 {
            return Err(bad(
                field,
                "a mission is one of `waypoints` (with `guidance`), `circle` or `goto`".into(),
            ));
        }
        let path = Setpoints {
            circle: m.circle,
            goto: m.goto,
            ..Setpoints::default()
        };
        pilot.check_paths(&path, field)?;
        schedule.with_path(m.circle, m.goto);
        match (&m.waypoints, m.guidance) {
            (Some(waypoints), Some(guidance)) => {
                self.resolve_waypoints(waypoints, guidance, pilot).map(Some)
            }
            (Some(_), None) => Err(bad(
                field,
                "`waypoints` need a `guidance` (lookahead, acceptance_radius)".into(),
            )),
            _ => Ok(None),
        }
    }

    /// A waypoint mission's guidance, its path starting at the initial position; checks the
    /// waypoints (at least one, finite, depths within the depth loop's limits) and the
    /// guidance's figures.
    fn resolve_waypoints(
        &self,
        waypoints: &[Waypoint],
        g: LosGains,
        pilot: &Autopilot,
    ) -> Result<LosGuidance, SpecError> {
        let field = "autopilot.mission";
        if pilot.heading.is_none() {
            return Err(bad(
                field,
                "a mission needs a `heading` loop in `controllers`".into(),
            ));
        }
        if waypoints.is_empty() {
            return Err(bad(
                &format!("{field}.waypoints"),
                "the waypoint list is empty: give at least one (north, east, depth) [m]".into(),
            ));
        }
        let (lo, hi) = pilot.limits.depth;
        for (i, &Waypoint(x, y, z)) in waypoints.iter().enumerate() {
            let f = format!("{field}.waypoints[{i}]");
            if !(x.is_finite() && y.is_finite() && z.is_finite()) {
                return Err(bad(&f, format!("({x}, {y}, {z}) is not finite")));
            }
            if pilot.depth.is_some() && !(lo..=hi).contains(&z) {
                return Err(bad(
                    &f,
                    format!("depth {z} m is outside the depth loop's limits ({lo}, {hi}) m"),
                ));
            }
        }
        for (name, v) in [
            ("lookahead", g.lookahead),
            ("acceptance_radius", g.acceptance_radius),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(
                    &format!("{field}.guidance.{name}"),
                    format!("{v} m: must be > 0"),
                ));
            }
        }
        let [x0, y0, z0] = self.initial.position;
        let mut path = vec![Waypoint(x0, y0, z0)];
        path.extend(waypoints);
        Ok(LosGuidance::new(path, g).expect("at least two points"))
    }

    /// The initial state in the model's terms.
    pub fn initial_state(&self) -> InitialState {
        let [phi, theta, psi] = self.initial.attitude;
        InitialState {
            position: Vector3::from(self.initial.position),
            attitude: rzyx(phi, theta, psi),
            nu: Vector6::from(self.initial.velocity),
        }
    }
}

/// Parses a scenario and applies its overrides. Its input schedule (which may hold millions
/// of steps) goes through the overrides' JSON copy only when an override writes it.
pub(crate) fn parse_scenario(
    path: &Path,
    text: &str,
    overrides: &[String],
) -> Result<Scenario, FileError> {
    let mut scenario: Scenario = files::parse_with_overrides(path, text, &[])?;
    if overrides.is_empty() {
        return Ok(scenario);
    }
    let keep = !overrides
        .iter()
        .any(|o| o.trim_start().starts_with("inputs"));
    let inputs = if keep {
        std::mem::take(&mut scenario.inputs)
    } else {
        Vec::new()
    };
    let mut scenario = files::apply_overrides(path, text, scenario, overrides)?;
    if keep {
        scenario.inputs = inputs;
    }
    Ok(scenario)
}

/// Vehicles already loaded, by file and overrides (a fleet loads each distinct one once).
pub(crate) type VehicleCache = std::collections::HashMap<(PathBuf, Vec<String>), Arc<VehicleModel>>;

/// Loads a scenario and its vehicle. `overrides` are `PATH=VALUE`; a path starting with
/// `vehicle.` goes to the vehicle file, any other to the scenario. A scenario with a `fleet`
/// is refused here: load it with [`crate::fleet::load_any`].
pub fn load(path: &Path, overrides: &[String]) -> Result<LoadedScenario, FileError> {
    let text = files::read_text(path)?;
    let (for_vehicle, for_scenario) = split_overrides(overrides);
    let scenario = parse_scenario(path, &text, &for_scenario)?;
    scenario
        .validate()
        .map_err(|e| FileError::invalid(path, &text, e))?;
    if scenario.fleet.is_some() {
        return Err(FileError::invalid(
            path,
            &text,
            bad(
                "fleet",
                "this scenario holds a fleet of vehicles: run it with `hydro-headless run` or `hydro-headless sweep` (hydro_scenario::fleet::load_any), or from Python with FleetSimulator".into(),
            ),
        ));
    }
    resolve(
        path,
        &text,
        scenario,
        &for_vehicle,
        &mut VehicleCache::new(),
        &|e| e,
    )
}

/// `overrides` split into those of the vehicle file (their `vehicle.` taken off) and those of
/// the scenario.
pub(crate) fn split_overrides(overrides: &[String]) -> (Vec<String>, Vec<String>) {
    let (for_vehicle, for_scenario): (Vec<String>, Vec<String>) = overrides
        .iter()
        .cloned()
        .partition(|o| o.starts_with("vehicle."));
    let for_vehicle = for_vehicle
        .iter()
        .map(|o| o["vehicle.".len()..].to_string())
        .collect();
    (for_vehicle, for_scenario)
}

/// A validated scenario (from the file `path` holding `text`) resolved against its vehicle
/// file (with its `vehicle_overrides`, then `extra` over them; loaded once per `cache`). The
/// errors about the scenario go through `rename` (a fleet's member names itself in them).
pub(crate) fn resolve(
    path: &Path,
    text: &str,
    scenario: Scenario,
    extra: &[String],
    cache: &mut VehicleCache,
    rename: &dyn Fn(SpecError) -> SpecError,
) -> Result<LoadedScenario, FileError> {
    let invalid = |e| FileError::invalid(path, text, rename(e));
    let vehicle_path = path
        .parent()
        .unwrap_or(Path::new("."))
        .join(&scenario.vehicle);
    let mut vehicle_overrides = scenario.vehicle_overrides.clone();
    vehicle_overrides.extend(extra.iter().cloned());
    let key = (vehicle_path.clone(), vehicle_overrides);
    let vehicle = match cache.get(&key) {
        Some(v) => v.clone(),
        None => {
            let vehicle_text = files::read_text(&vehicle_path).map_err(|e| match e {
                FileError::Io { source, .. } => invalid(bad(
                    "vehicle",
                    format!(
                        "cannot read the vehicle file {}: {source}",
                        vehicle_path.display()
                    ),
                )),
                other => other,
            })?;
            let v = Arc::new(files::vehicle_from_str(
                &vehicle_path,
                &vehicle_text,
                &key.1,
            )?);
            cache.insert(key, v.clone());
            v
        }
    };
    scenario.check_step(&vehicle).map_err(invalid)?;
    let initial_actuators = scenario.initial_actuators(&vehicle).map_err(invalid)?;
    let schedule = InputSchedule::new(
        &scenario.inputs,
        &vehicle,
        initial_actuators.commands.clone(),
    )
    .map_err(invalid)?;
    let autopilot = scenario.resolve_autopilot(&vehicle).map_err(invalid)?;
    let policy =
        LoadedPolicy::resolve(&scenario, path, &vehicle, autopilot.as_ref()).map_err(invalid)?;
    for (i, c) in scenario.controllers.iter().enumerate() {
        let field = |f: String| match f.is_empty() {
            true => format!("controllers[{i}]"),
            false => format!("controllers[{i}].{}.{f}", c.name()),
        };
        (c.controller().validate(&vehicle))
            .map_err(|(f, m)| invalid(bad(&field(f), format!("{}: {m}", c.name()))))?;
    }
    Ok(LoadedScenario {
        path: path.to_path_buf(),
        scenario,
        vehicle_path,
        vehicle,
        initial_actuators,
        schedule,
        autopilot,
        policy,
    })
}

// The fleet's format (its loading and checks are `crate::fleet`'s): here, beside the scenario
// that holds it, so that the format depends on nothing of the runner.

/// The most vehicles a fleet may hold.
pub const MAX_VEHICLES: usize = 100_000;

/// Many vehicles in one world. Each one starts from the scenario's `vehicle`,
/// `vehicle_overrides`, `initial`, `inputs` and `autopilot` and changes what it gives.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct FleetSpec {
    /// Vehicles one by one.
    #[serde(default)]
    pub vehicles: Vec<MemberSpec>,
    /// Rectangular grids of vehicles.
    #[serde(default)]
    pub grids: Vec<GridSpec>,
    /// Vehicles spread at random over a box, from a seed.
    #[serde(default)]
    pub spreads: Vec<SpreadSpec>,
}

/// One vehicle of a fleet (or the template of a pattern's vehicles).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct MemberSpec {
    /// Its name, unique in the fleet: letters, digits, `_`, `-`, `.` (not first); its
    /// telemetry goes to `vehicles/<name>/`. A pattern's vehicles add their index to it.
    pub name: String,
    /// Vehicle file, relative to the scenario file's folder (default: the scenario's).
    #[serde(default)]
    pub vehicle: Option<String>,
    /// `PATH=VALUE` overrides of its vehicle file, after the scenario's `vehicle_overrides`.
    #[serde(default)]
    pub vehicle_overrides: Vec<String>,
    /// Initial state (default: the scenario's).
    #[serde(default)]
    pub initial: Option<InitialSpec>,
    /// Input schedule (default: the scenario's).
    #[serde(default)]
    pub inputs: Option<Vec<InputStep>>,
    /// Autopilot (default: the scenario's).
    #[serde(default)]
    pub autopilot: Option<AutopilotScenario>,
}

/// A rectangular grid of vehicles, rows along north and columns along east, all with the
/// same heading: `{name}_{i}_{j}` for row i and column j, counted from 0.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// The grid's vehicles; `each.initial.position` is that of `{name}_0_0`.
    pub each: MemberSpec,
    /// Rows (along north) and columns (along east).
    pub count: (u32, u32),
    /// Distance between neighbours along north and along east \[m\].
    pub spacing: (f64, f64),
}

/// Vehicles at positions drawn uniformly from a box (SplitMix64 from `seed`; the same seed,
/// the same fleet): `{name}_{k}`, k counted from 0.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpreadSpec {
    /// The vehicles; `each.initial` gives all but the position (and the yaw, with `yaw`).
    pub each: MemberSpec,
    /// How many.
    pub count: u32,
    /// Seed of the draws.
    pub seed: u64,
    /// Corner of the box with the smallest (north, east, depth) \[m\].
    pub min: [f64; 3],
    /// Corner of the box with the largest (north, east, depth) \[m\].
    pub max: [f64; 3],
    /// A range the yaw ψ is drawn from, uniformly \[rad\] (default: `each.initial`'s yaw).
    #[serde(default)]
    pub yaw: Option<(f64, f64)>,
}

#[cfg(test)]
mod tests {
    use super::Cursor;

    /// The cursor agrees with a binary search, times going forward, standing still, and now
    /// and then jumping back.
    #[test]
    fn the_cursor_agrees_with_a_binary_search() {
        let times: Vec<f64> = (0..500).map(|i| (i / 3) as f64 * 0.07).collect();
        let mut cursor = Cursor::default();
        let mut x: u64 = 7;
        let mut t = 0.0;
        for _ in 0..20_000 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            t = match x >> 60 {
                0 => (t - 0.1f64).max(0.0),
                1..=3 => t,
                _ => t + (x >> 40) as f64 / (1u64 << 24) as f64 * 0.05,
            };
            let want = times.partition_point(|&s| s <= t + 1e-9);
            assert_eq!(cursor.begun(&times, t), want, "t = {t}");
        }
        assert!(t > 12.0, "the times were all covered: t = {t}");
    }
}

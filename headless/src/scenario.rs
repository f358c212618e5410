//! Scenario files: a vehicle, an initial state, the water, an input schedule, how long and how
//! finely to run, and what to record.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use bevy_hydrodynamics::InitialState;
use bevy_hydrodynamics::files::{self, FileError};
use bevy_hydrodynamics::model::math::rzyx;
use bevy_hydrodynamics::model::{ControlInputs, Environment, SpecError, VehicleModel};
use nalgebra::{Vector3, Vector6};
use serde::{Deserialize, Serialize};

/// Initial pose and velocity.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// Body-origin position (north, east, depth) [m].
    pub position: [f64; 3],
    /// Attitude (roll φ, pitch θ, yaw ψ) [rad]; ψ = 0 heads north.
    #[serde(default)]
    pub attitude: [f64; 3],
    /// Body velocity ν = (u, v, w, p, q, r) [m/s, rad/s].
    #[serde(default)]
    pub velocity: [f64; 6],
}

/// From time `t` on, these inputs (an input left out keeps its previous value; all start at 0).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InputStep {
    /// Time the step takes effect [s].
    pub t: f64,
    /// Rudder δr [rad], + turns to port.
    #[serde(default)]
    pub rudder: Option<f64>,
    /// Stern planes δs [rad], + dives.
    #[serde(default)]
    pub stern_plane: Option<f64>,
    /// Propeller command n [-], 1 = nominal thrust.
    #[serde(default)]
    pub propeller: Option<f64>,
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

/// Limits beyond which the run counts as diverged and stops (exit code 3).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct DivergenceSpec {
    /// Largest linear speed [m/s].
    pub max_speed: f64,
    /// Largest angular speed [rad/s].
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
    /// Simulated time [s].
    pub duration: f64,
    /// Fixed step [s].
    pub dt: f64,
    /// Recording options.
    #[serde(default)]
    pub record: RecordSpec,
    /// Divergence limits.
    #[serde(default)]
    pub divergence: DivergenceSpec,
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
}

fn bad(field: &str, message: String) -> SpecError {
    SpecError {
        field: field.to_string(),
        message,
    }
}

impl Scenario {
    /// Number of fixed steps (duration / dt, rounded).
    pub fn steps(&self) -> u64 {
        (self.duration / self.dt).round() as u64
    }

    /// Checks every value; names the field.
    pub fn validate(&self) -> Result<(), SpecError> {
        if !(self.dt.is_finite() && self.dt > 0.0 && self.dt <= 1.0) {
            return Err(bad(
                "dt",
                format!("{} s: the step must be in (0, 1] s", self.dt),
            ));
        }
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return Err(bad(
                "duration",
                format!("{} s: must be positive", self.duration),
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
        self.environment.validate()?;
        let init = &self.initial;
        for (name, values) in [
            ("initial.position", &init.position[..]),
            ("initial.attitude", &init.attitude[..]),
            ("initial.velocity", &init.velocity[..]),
        ] {
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                return Err(bad(
                    &format!("{name}[{i}]"),
                    format!("{} is not a finite number", values[i]),
                ));
            }
        }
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
            for (name, v) in [
                ("rudder", step.rudder),
                ("stern_plane", step.stern_plane),
                ("propeller", step.propeller),
            ] {
                if v.is_some_and(|v| !v.is_finite()) {
                    return Err(bad(
                        &format!("inputs[{i}].{name}"),
                        "not a finite number".into(),
                    ));
                }
            }
        }
        if self.record.every == 0 {
            return Err(bad("record.every", "must be at least 1".into()));
        }
        let d = &self.divergence;
        if !(d.max_speed > 0.0 && d.max_angular_speed > 0.0) {
            return Err(bad("divergence", "limits must be positive".into()));
        }
        Ok(())
    }

    /// The inputs in force at time `t` [s].
    pub fn inputs_at(&self, t: f64) -> ControlInputs {
        let mut c = ControlInputs::default();
        for step in self.inputs.iter().take_while(|s| s.t <= t + 1e-9) {
            c.rudder = step.rudder.unwrap_or(c.rudder);
            c.stern_plane = step.stern_plane.unwrap_or(c.stern_plane);
            c.propeller = step.propeller.unwrap_or(c.propeller);
        }
        c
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

/// Loads a scenario and its vehicle. `overrides` are `PATH=VALUE`; a path starting with
/// `vehicle.` goes to the vehicle file, any other to the scenario.
pub fn load(path: &Path, overrides: &[String]) -> Result<LoadedScenario, FileError> {
    let text = files::read_text(path)?;
    let (for_vehicle, for_scenario): (Vec<String>, Vec<String>) = overrides
        .iter()
        .cloned()
        .partition(|o| o.starts_with("vehicle."));
    let scenario: Scenario = files::parse_with_overrides(path, &text, &for_scenario)?;
    scenario
        .validate()
        .map_err(|e| FileError::invalid(path, &text, e))?;
    let vehicle_path = path
        .parent()
        .unwrap_or(Path::new("."))
        .join(&scenario.vehicle);
    let mut vehicle_overrides = scenario.vehicle_overrides.clone();
    vehicle_overrides.extend(
        for_vehicle
            .iter()
            .map(|o| o["vehicle.".len()..].to_string()),
    );
    let vehicle = files::load_vehicle(&vehicle_path, &vehicle_overrides)?;
    Ok(LoadedScenario {
        path: path.to_path_buf(),
        scenario,
        vehicle_path,
        vehicle: Arc::new(vehicle),
    })
}

//! The Rust side of one Python simulation: a [`Simulation`] with the channels Python controls,
//! free of any Python type (so that it can be stepped with the GIL released).

use std::path::PathBuf;

use bevy::app::App;
use bevy_hydrodynamics::model::VehicleModel;
use hydro_scenario::record::{DivergenceReport, Row};
use hydro_scenario::run::Simulation;
use hydro_scenario::scenario::{self, SensorsSpec};
use hydro_scenario::sensor_telemetry;

/// Length of a state: η (6) and ν (6).
pub const STATE_LEN: usize = 12;

/// A loaded simulation and what Python controls of it.
pub struct Core {
    /// The simulation.
    pub sim: Simulation,
    /// The scenario file.
    path: PathBuf,
    /// The constructor's overrides.
    base: Vec<String>,
    /// Their indices among the vehicle's channels.
    controlled: Vec<usize>,
    /// The controlled channels' names.
    names: Vec<String>,
    /// The controlled channels' (lower, upper) limits.
    limits: (Vec<f64>, Vec<f64>),
    /// Why the run diverged, once it has.
    pub diverged: Option<String>,
}

// SAFETY: a headless `App` is `!Send`/`!Sync` only for its runner (`run_once` or the schedule
// runner's closure over plain settings, never called here) and a sub-app's extract closure
// (none in a headless app); its `World` is `Send + Sync` apart from `!Send` data, which
// `Core::load` refuses (`no_non_send_data`). A `Core` is only stepped through `&mut` (one
// thread at a time) and read through `&` without interior mutation.
unsafe impl Send for Core {}
// SAFETY: as above; `&Core` only reads the world.
unsafe impl Sync for Core {}

/// Refuses a world holding `!Send` data, which another thread must not touch.
pub fn no_non_send_data(app: &App) -> Result<(), String> {
    let n = app.world().storages().non_sends.len();
    if n == 0 {
        return Ok(());
    }
    Err(format!(
        "the simulation's world holds {n} !Send resources and cannot be stepped from Python's threads"
    ))
}

/// The indices of the channels `names` among `vehicle`'s (`None`: every channel).
pub fn controlled_channels(
    vehicle: &VehicleModel,
    names: Option<&[String]>,
) -> Result<Vec<usize>, String> {
    let set = &vehicle.actuators;
    match names {
        None => Ok((0..set.channels.len()).collect()),
        Some(names) => names
            .iter()
            .map(|n| set.channel(n).ok_or_else(|| vehicle.unknown_channel(n)))
            .collect(),
    }
}

/// The names and (lower, upper) limits of `vehicle`'s channels `controlled`.
pub fn channel_ranges(
    vehicle: &VehicleModel,
    controlled: &[usize],
) -> (Vec<String>, Vec<f64>, Vec<f64>) {
    let set = &vehicle.actuators;
    let mut out = (Vec::new(), Vec::new(), Vec::new());
    for &k in controlled {
        let c = &set.channels[k];
        out.0.push(c.name.clone());
        out.1.push(c.min);
        out.2.push(c.max);
    }
    out
}

/// Checks an action's values: each must be a number. A value outside its channel's range is
/// not an error: the actuators clamp it, as they do every command from any front end (the
/// rule is the plugin's, `plugins::control` and `model::actuators`; `ActuatorStates::clamped`
/// says which were, and the runner's summary counts them).
pub fn check_values(action: &[f64], names: &[String]) -> Result<(), String> {
    for (i, &a) in action.iter().enumerate() {
        if !a.is_finite() {
            return Err(format!(
                "action[{i}] = {a} for `{}` is not a finite number",
                names[i]
            ));
        }
    }
    Ok(())
}

/// What Python is told of a divergence.
pub fn diverged_message(d: &DivergenceReport) -> String {
    format!(
        "vehicle `{}` diverged at step {} (t = {} s): {}",
        d.vehicle, d.step, d.t, d.reason
    )
}

/// Writes a telemetry row's η, ν into `out` (length [`STATE_LEN`]).
pub fn write_state(row: &Row, out: &mut [f64]) {
    out[..6].copy_from_slice(row.eta.as_slice());
    out[6..STATE_LEN].copy_from_slice(row.nu.as_slice());
}

/// The names of a sensor suite's readings (none without a suite).
pub fn sensor_names(suite: Option<&SensorsSpec>) -> Vec<String> {
    suite.map(sensor_telemetry::columns).unwrap_or_default()
}

impl Core {
    /// Loads the scenario with `overrides`; `controlled` names the channels Python commands
    /// (`None`: every channel).
    pub fn load(
        path: PathBuf,
        overrides: Vec<String>,
        controlled: Option<Vec<String>>,
    ) -> Result<Self, String> {
        let loaded = scenario::load(&path, &overrides).map_err(|e| e.to_string())?;
        let controlled = controlled_channels(&loaded.vehicle, controlled.as_deref())?;
        let (names, lo, hi) = channel_ranges(&loaded.vehicle, &controlled);
        let sim = Simulation::new(loaded);
        no_non_send_data(&sim.app)?;
        Ok(Self {
            sim,
            path,
            base: overrides,
            controlled,
            names,
            limits: (lo, hi),
            diverged: None,
        })
    }

    /// Reloads the scenario with the constructor's overrides and `extra`, controlling the
    /// same channels by name (an override may put them at other places among the vehicle's).
    pub fn reset(&mut self, extra: &[String]) -> Result<(), String> {
        let mut overrides = self.base.clone();
        overrides.extend_from_slice(extra);
        let fresh = Self::load(self.path.clone(), overrides, Some(self.names.clone()))?;
        // all but the constructor's overrides anew: the simulation, the channels' indices and
        // limits (a vehicle override may change a limit)
        let base = std::mem::take(&mut self.base);
        *self = Self { base, ..fresh };
        Ok(())
    }

    /// The controlled channels' names.
    pub fn channel_names(&self) -> &[String] {
        &self.names
    }

    /// The controlled channels' (lower, upper) limits.
    pub fn limits(&self) -> &(Vec<f64>, Vec<f64>) {
        &self.limits
    }

    /// Checks an action: one finite value per controlled channel, within its range.
    pub fn check_action(&self, action: &[f64]) -> Result<(), String> {
        let names = &self.names;
        if action.len() != names.len() {
            return Err(format!(
                "an action has {} values; this simulation controls {} channels ({})",
                action.len(),
                names.len(),
                names.join(", ")
            ));
        }
        check_values(action, names)
    }

    /// Runs `repeat` steps with `action` on the controlled channels; the divergence, if any.
    pub fn step(&mut self, action: &[f64], repeat: usize) -> Result<(), String> {
        if let Some(d) = &self.diverged {
            return Err(format!("{d}; reset() the simulation"));
        }
        for _ in 0..repeat {
            let controlled = &self.controlled;
            let report = self.sim.step_with(|commands| {
                for (&k, &a) in controlled.iter().zip(action) {
                    commands[k] = a;
                }
            });
            if let Some(d) = report {
                let why = diverged_message(&d);
                self.diverged = Some(why.clone());
                return Err(why);
            }
        }
        Ok(())
    }

    /// Writes η, ν into `out` (length [`STATE_LEN`]).
    pub fn state(&self, out: &mut [f64]) {
        write_state(&self.sim.row(), out);
    }

    /// The sensors' readings.
    pub fn sensors(&self) -> Vec<f64> {
        match &self.sim.loaded.scenario.sensors {
            Some(suite) => sensor_telemetry::values(suite, self.sim.app.world(), self.sim.vehicle),
            None => Vec::new(),
        }
    }

    /// The sensor readings' names.
    pub fn sensor_columns(&self) -> Vec<String> {
        sensor_names(self.sim.loaded.scenario.sensors.as_ref())
    }

    /// The fixed step \[s\].
    pub fn dt(&self) -> f64 {
        self.sim.loaded.scenario.dt
    }
}

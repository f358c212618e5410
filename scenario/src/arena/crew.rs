//! What flies a vehicle of the arena besides the caller's commands: the scenario's schedules
//! (inputs, allocation τ, autopilot set-points), its sensors and its autopilot — the crew —
//! run in the order and with the numbers of the runner's `apply_inputs` and the plugin's Sense
//! and Control systems.

use std::sync::Arc;
use std::time::Duration;

use bevy_hydrodynamics::Autopilot;
use bevy_hydrodynamics::model::sensors::DvlSpec;
use bevy_hydrodynamics::model::{Environment, VehicleState};
use bevy_hydrodynamics::plugins::control::measured_state;
use bevy_hydrodynamics::plugins::sensor_suite::SensorSet;
use nalgebra::Vector6;

use super::Allocated;
use crate::scenario::{Cursor, InputSchedule, LoadedScenario, SetpointSchedule};

/// A vehicle's crew as loaded: the schedules it follows and its sensors and autopilot at rest,
/// from which each start (and each restart) of the vehicle takes a fresh copy.
#[derive(Clone, Debug, Default)]
pub struct Crew {
    /// The input schedule (commands, allocation τ), read at the arena's time each step; `None`:
    /// the caller's commands alone.
    pub inputs: Option<InputSchedule>,
    /// The autopilot's set-point schedule; `None`: the set-points the caller writes
    /// ([`super::Arena::autopilot_mut`]).
    pub setpoints: Option<SetpointSchedule>,
    /// The sensors, before their first reading.
    pub sensors: Option<SensorSet>,
    /// The autopilot, its loops at rest.
    pub autopilot: Option<Autopilot>,
}

impl Crew {
    /// A scenario's crew: its schedules, sensors and autopilot (with its mission); the field
    /// and why where the scenario's sensors cannot be carried outside Bevy (a user's kind).
    pub fn of_scenario(loaded: &LoadedScenario) -> Result<Self, (String, String)> {
        let s = &loaded.scenario;
        let sensors = s.sensors.as_ref().map(SensorSet::of_suite).transpose()?;
        let autopilot = loaded.autopilot.as_ref().map(|a| Autopilot {
            pilot: a.pilot.clone(),
            mission: a.mission.clone(),
            ..Autopilot::default()
        });
        Ok(Self {
            inputs: Some(loaded.schedule.clone()),
            setpoints: loaded.autopilot.as_ref().map(|a| a.schedule.clone()),
            sensors,
            autopilot,
        })
    }
}

/// A crew under way: its plan and where the schedules stand, the channels the caller commands
/// itself, the sensors' and the autopilot's state.
#[derive(Clone, Debug)]
pub(super) struct Crewed {
    pub plan: Arc<Crew>,
    pub cursors: (Cursor, Cursor),
    /// Channels the input schedule leaves to the caller's commands.
    pub controlled: Vec<usize>,
    /// Per channel, whether the input schedule writes it (not one of `controlled`).
    scheduled: Vec<bool>,
    /// Boxed, as the autopilot: a vehicle without them carries 8 bytes for each, not their
    /// kilobytes (10,000 REMUS in 20 MB, not 50).
    pub sensors: Option<Box<SensorSet>>,
    pub autopilot: Option<Box<Autopilot>>,
    /// What the DVL's beam meets this step \[m\] (the basin's fixed colliders; `None`: nothing
    /// in reach, or open water).
    pub altitude: Option<f64>,
}

impl Crewed {
    /// A fresh start of `plan`, the caller commanding `controlled`.
    pub fn start(plan: Arc<Crew>, controlled: Vec<usize>) -> Self {
        let mut crew = Self {
            sensors: plan.sensors.clone().map(Box::new),
            autopilot: plan.autopilot.clone().map(Box::new),
            plan,
            cursors: Default::default(),
            controlled: Vec::new(),
            scheduled: Vec::new(),
            altitude: None,
        };
        crew.control(&controlled);
        crew
    }

    /// Leaves the channels `controlled` to the caller.
    pub fn control(&mut self, controlled: &[usize]) {
        let channels = self.plan.inputs.as_ref().map_or(0, |i| i.at(0.0).len());
        self.scheduled = (0..channels).map(|k| !controlled.contains(&k)).collect();
        self.controlled = controlled.to_vec();
    }

    /// The DVL's spec, if the crew has one.
    pub fn dvl(&self) -> Option<DvlSpec> {
        self.sensors.as_ref()?.dvl.as_ref().map(|d| d.sensor.spec)
    }

    /// The inputs scheduled at `t` \[s\] into `commands` (the caller's channels left alone),
    /// the allocation's τ and the autopilot's set-points: the runner's `apply_inputs`.
    pub fn schedule(&mut self, t: f64, commands: &mut [f64], allocation: &mut Allocated) {
        if let Some(inputs) = &self.plan.inputs {
            let (scheduled, tau) = inputs.at_cursor(t, &mut self.cursors.0);
            for ((c, &s), &writes) in commands.iter_mut().zip(scheduled).zip(&self.scheduled) {
                if writes {
                    *c = s;
                }
            }
            if tau.is_some() {
                allocation.tau = tau;
            }
        }
        if let (Some(schedule), Some(a)) = (&self.plan.setpoints, &mut self.autopilot) {
            a.setpoints = schedule.at_cursor(t, &mut self.cursors.1);
        }
    }

    /// The plugin's Sense then Control at the start of a step from `state`: the sensors read
    /// (`nu_dot` the last step's model ν̇, `dt` the step integrated; a DVL reads
    /// [`Self::altitude`]), then the autopilot flies
    /// from the measured state over `control_dt` (the fixed step as Bevy's `Time<Fixed>`
    /// holds it), writing `commands` and the allocation's τ.
    pub fn sense_and_control(
        &mut self,
        (state, nu_dot): (&VehicleState, &Vector6<f64>),
        environment: &Environment,
        (dt, control_dt): (f64, f64),
        (commands, allocation): (&mut [f64], &mut Allocated),
    ) {
        if let Some(s) = &mut self.sensors {
            s.sense(state, nu_dot, environment, dt, self.altitude);
        }
        let Some(autopilot) = &mut self.autopilot else {
            return;
        };
        if control_dt <= 0.0 {
            return;
        }
        let truth = (state.eta(), state.nu);
        let (eta, nu) = match self.sensors.as_deref() {
            Some(s) => measured_state(&truth.0, &truth.1, s.measurements()),
            None => truth,
        };
        let mut tau = allocation.tau.unwrap_or_default();
        if autopilot.fly(&eta, &nu, control_dt, commands, &mut tau) {
            allocation.tau = Some(tau);
        }
    }
}

/// The fixed step as Bevy's `Time<Fixed>` holds it and its systems read it
/// (`delta_secs_f64`): `dt` \[s\] through a `Duration` (whole nanoseconds).
pub(super) fn control_step(dt: f64) -> f64 {
    Duration::try_from_secs_f64(dt).map_or(0.0, |d| d.as_secs_f64())
}

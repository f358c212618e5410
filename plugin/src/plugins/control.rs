//! The control layer in Bevy: an [`Autopilot`] component runs its loops in
//! [`HydroSystems::Control`](crate::HydroSystems::Control) from the body's state and writes
//! [`Controls`] (and the [`Allocation`]'s τ for loops that command a DOF).

use bevy::ecs::intern::Interned;
use bevy::ecs::schedule::ScheduleLabel;
use bevy::prelude::*;

use crate::components::{Allocation, Controls, Diverged, HydroBody, HydroState};
use crate::model::control::autopilot::{self, Commands, Setpoints};
use crate::model::control::los::{LosCommand, LosGuidance};
use crate::model::{SpecError, VehicleModel};
use crate::plugins::HydroSystems;
use crate::plugins::sensors::{Compass, DepthSensor};

/// A vehicle's autopilot and its set-points. Change `setpoints` to steer; a `None` set-point
/// disengages that loop (its channel is then the user's), and setting it again takes over
/// bumplessly from the command in force. With a `mission`, its LOS guidance sets the heading
/// (and, with a depth loop, the depth) set-points every step.
#[derive(Component, Clone, Debug, Default)]
pub struct Autopilot {
    /// The resolved loops with their state (see [`crate::model::control::autopilot`]).
    pub pilot: autopilot::Autopilot,
    /// What to hold.
    pub setpoints: Setpoints,
    /// Waypoint guidance, when flying a mission.
    pub mission: Option<LosGuidance>,
    /// What the guidance asked for in the last step.
    pub guidance: Option<LosCommand>,
}

impl Autopilot {
    /// The autopilot `spec` for `vehicle` (an error names the spec's field: a channel the
    /// vehicle lacks, a DOF its allocation does not command, bad gains).
    pub fn new(spec: &autopilot::AutopilotSpec, vehicle: &VehicleModel) -> Result<Self, SpecError> {
        Ok(Self {
            pilot: spec.resolve(vehicle, "autopilot")?,
            ..Self::default()
        })
    }
}

/// Runs every [`Autopilot`] in [`HydroSystems::Control`]. Part of [`crate::HydroPlugins`].
#[derive(Debug, Clone)]
pub struct AutopilotPlugin {
    /// The schedule the hydrodynamics run in.
    pub schedule: Interned<dyn ScheduleLabel>,
}

impl Default for AutopilotPlugin {
    fn default() -> Self {
        Self {
            schedule: FixedUpdate.intern(),
        }
    }
}

impl Plugin for AutopilotPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(self.schedule, run_autopilots.in_set(HydroSystems::Control));
    }
}

/// What the autopilot system reads and writes of each body.
type AutopilotQuery<'a> = (
    &'a HydroBody,
    &'a HydroState,
    &'a mut Autopilot,
    &'a mut Controls,
    Option<&'a mut Allocation>,
    (Option<&'a DepthSensor>, Option<&'a Compass>),
);

/// Control: each autopilot's loops from η, ν over the fixed step → `Controls`, `Allocation`;
/// depth and heading from the vehicle's [`DepthSensor`] and [`Compass`] when it has them.
pub fn run_autopilots(time: Res<Time>, mut bodies: Query<AutopilotQuery, Without<Diverged>>) {
    let dt = time.delta_secs_f64();
    if dt <= 0.0 {
        return;
    }
    for (body, state, mut autopilot, mut controls, allocation, (depth, compass)) in &mut bodies {
        // what the sensors measured, where the vehicle has them; the truth otherwise
        let mut eta = state.eta;
        if let Some(z) = depth.and_then(|d| d.reading) {
            eta[2] = z;
        }
        if let Some(psi) = compass.and_then(|c| c.reading) {
            eta[5] = psi;
        }
        if controls.values.len() < body.model.actuators.channels.len() {
            *controls = Controls::for_model(&body.model);
        }
        let mut tau = allocation.as_ref().map_or_else(Default::default, |a| a.tau);
        let autopilot = &mut *autopilot;
        if let Some(los) = &mut autopilot.mission {
            let command = los.update(eta[0], eta[1]);
            autopilot.setpoints.heading = Some(command.heading);
            if autopilot.pilot.depth.is_some() {
                autopilot.setpoints.depth = Some(command.depth);
            }
            autopilot.guidance = Some(command);
        }
        let mut commands = Commands {
            channels: &mut controls.values,
            tau: &mut tau,
            allocation_used: false,
        };
        autopilot
            .pilot
            .update(&autopilot.setpoints, &eta, &state.nu, dt, &mut commands);
        if commands.allocation_used
            && let Some(mut a) = allocation
        {
            a.tau = tau;
            a.enabled = true;
        }
    }
}

//! The control layer in Bevy: an [`Autopilot`] component runs its loops in
//! [`crate::HydroSystems::Control`] from the body's state and writes
//! [`Controls`] (and the [`Allocation`]'s τ for loops that command a DOF).

use bevy::ecs::intern::Interned;
use bevy::ecs::schedule::ScheduleLabel;
use bevy::prelude::*;
use nalgebra::Vector6;

use crate::components::{Allocation, Controls, Diverged, HydroBody, HydroState};
use crate::model::control::autopilot::{self, Commands, Setpoints};
use crate::model::control::los::{LosCommand, LosGuidance};
use crate::model::{SpecError, VehicleModel};
use crate::plugins::HydroSystems;
use crate::plugins::sensors::{Compass, DepthSensor, Dvl, Gps, Imu};

/// A vehicle's autopilot and its set-points. Change `setpoints` to steer; a `None` set-point
/// disengages that loop (its channel is then the user's), and setting it again takes over at
/// the measured state from the command in force: a set-point at the state leaves the command
/// where it was, one away from it is a step to fly (docs/autopilots.md, "Engaging a loop"). With a `mission`, its LOS guidance sets the heading
/// (and, with a depth loop, the depth) set-points every step.
#[derive(Component, Clone, Debug, Default, Reflect)]
#[reflect(opaque)]
#[reflect(Component, Debug, Default, Clone)]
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
        app.register_type::<Autopilot>()
            .add_systems(self.schedule, run_autopilots.in_set(HydroSystems::Control));
    }
}

/// What the autopilot system reads and writes of each body.
type AutopilotQuery<'a> = (
    &'a HydroBody,
    &'a HydroState,
    &'a mut Autopilot,
    &'a mut Controls,
    Option<&'a mut Allocation>,
    Measurements<'a>,
);

/// The sensors a body may carry, as the autopilot reads them.
pub type Measurements<'a> = (
    Option<&'a DepthSensor>,
    Option<&'a Compass>,
    Option<&'a Imu>,
    Option<&'a Dvl>,
    Option<&'a Gps>,
);

/// η and ν as the vehicle's sensors measured them: depth (depth sensor), heading (compass),
/// roll, pitch and rates (IMU), velocity (DVL, with bottom lock) and north, east (GPS, with a
/// fix); each other value is the truth `eta`, `nu`. (No navigation filter: a value a sensor
/// cannot give now is not estimated from the others.)
pub fn measured_state(
    eta: &Vector6<f64>,
    nu: &Vector6<f64>,
    sensors: Measurements,
) -> (Vector6<f64>, Vector6<f64>) {
    let (depth, compass, imu, dvl, gps) = sensors;
    let (mut eta, mut nu) = (*eta, *nu);
    if let Some(z) = depth.and_then(|d| d.reading) {
        eta[2] = z;
    }
    if let Some(psi) = compass.and_then(|c| c.reading) {
        eta[5] = psi;
    }
    if let Some(r) = imu.and_then(|s| s.reading) {
        (eta[3], eta[4]) = (r.roll, r.pitch);
        nu.fixed_rows_mut::<3>(3).copy_from(&r.gyro);
    }
    if let Some(r) = dvl.and_then(|s| s.reading) {
        nu.fixed_rows_mut::<3>(0).copy_from(&r.velocity);
    }
    if let Some([x, y]) = gps.and_then(|s| s.reading) {
        (eta[0], eta[1]) = (x, y);
    }
    (eta, nu)
}

impl Autopilot {
    /// One control step of `dt` \[s\] from the measured η, ν: the mission's guidance sets the
    /// heading (and, with a depth loop, the depth) set-points, then every loop with a
    /// set-point writes its output into `channels` (one per channel) and `tau` (the
    /// allocation's desired τ [N, N·m]). Returns whether a loop wrote τ (the allocation is
    /// then to be switched on). What [`run_autopilots`] does for each body, and the arena core
    /// for each of its vehicles.
    pub fn fly(
        &mut self,
        eta: &Vector6<f64>,
        nu: &Vector6<f64>,
        dt: f64,
        channels: &mut [f64],
        tau: &mut Vector6<f64>,
    ) -> bool {
        if let Some(los) = &mut self.mission {
            let command = los.update(eta[0], eta[1]);
            self.setpoints.heading = Some(command.heading);
            if self.pilot.depth.is_some() {
                self.setpoints.depth = Some(command.depth);
            }
            self.guidance = Some(command);
        }
        let mut commands = Commands {
            channels,
            tau,
            allocation_used: false,
        };
        self.pilot
            .update(&self.setpoints, eta, nu, dt, &mut commands);
        commands.allocation_used
    }
}

/// Control: each autopilot's loops from η, ν over the fixed step → `Controls`, `Allocation`;
/// the state from the vehicle's sensors where it has them ([`measured_state`],
/// [`Autopilot::fly`]).
pub fn run_autopilots(time: Res<Time>, mut bodies: Query<AutopilotQuery, Without<Diverged>>) {
    let dt = time.delta_secs_f64();
    if dt <= 0.0 {
        return;
    }
    for (body, state, mut autopilot, mut controls, allocation, sensors) in &mut bodies {
        let (eta, nu) = measured_state(&state.eta, &state.nu, sensors);
        if controls.values.len() < body.model.actuators.channels.len() {
            *controls = Controls::for_model(&body.model);
        }
        let mut tau = allocation.as_ref().map_or_else(Default::default, |a| a.tau);
        let used = autopilot.fly(&eta, &nu, dt, &mut controls.values, &mut tau);
        if used && let Some(mut a) = allocation {
            a.tau = tau;
            a.enabled = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::sensors::{DvlReading, DvlSpec, GpsSpec, ImuReading, ImuSpec, NoiseSpec};
    use nalgebra::Vector3;

    /// Each reading replaces its part of η, ν; a sensor without a reading (no lock, no fix)
    /// leaves the truth.
    #[test]
    fn the_controllers_see_each_reading_in_place_of_the_truth() {
        let state = HydroState {
            eta: Vector6::new(1.0, 2.0, 3.0, 0.1, 0.2, 0.3),
            nu: Vector6::new(1.5, 0.1, 0.2, 0.01, 0.02, 0.03),
            ..HydroState::default()
        };
        let mut depth = DepthSensor::new(NoiseSpec::default(), 0);
        depth.reading = Some(3.5);
        let mut compass = Compass::new(NoiseSpec::default(), 0);
        compass.reading = Some(0.35);
        let mut imu = Imu::new(ImuSpec::default(), 0);
        imu.reading = Some(ImuReading {
            accel: Vector3::zeros(),
            gyro: Vector3::new(-0.01, -0.02, -0.03),
            roll: 0.15,
            pitch: 0.25,
        });
        let dvl_spec = DvlSpec {
            position: [0.0; 3],
            noise: NoiseSpec::default(),
            max_altitude: 10.0,
        };
        let mut dvl = Dvl::new(dvl_spec, 0);
        dvl.reading = Some(DvlReading {
            velocity: Vector3::new(1.4, 0.0, 0.3),
            altitude: 5.0,
        });
        let mut gps = Gps::new(GpsSpec::default(), 0);
        gps.reading = Some([1.2, 2.2]);
        let all = (
            Some(&depth),
            Some(&compass),
            Some(&imu),
            Some(&dvl),
            Some(&gps),
        );
        let (eta, nu) = measured_state(&state.eta, &state.nu, all);
        assert_eq!(eta, Vector6::new(1.2, 2.2, 3.5, 0.15, 0.25, 0.35));
        assert_eq!(nu, Vector6::new(1.4, 0.0, 0.3, -0.01, -0.02, -0.03));
        (dvl.reading, gps.reading) = (None, None);
        let lost = (None, None, None, Some(&dvl), Some(&gps));
        assert_eq!(
            measured_state(&state.eta, &state.nu, lost),
            (state.eta, state.nu)
        );
    }
}

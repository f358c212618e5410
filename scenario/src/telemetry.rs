//! The telemetry's columns, their names and their values side by side, so that the two cannot
//! drift apart: time, η, ν, each channel's command, each actuator's state and reported
//! figures ([`csv_header`]); with an autopilot its set-points and references
//! ([`AUTOPILOT_COLUMNS`]); with sensors their readings ([`crate::sensor_telemetry`]); with a
//! seabed what the contacts did ([`CONTACT_COLUMNS`]). The
//! whole header of a scenario's run is [`telemetry_header`], a row of it [`vehicle_row`].

use bevy::prelude::*;
use bevy_hydrodynamics::model::VehicleModel;
use bevy_hydrodynamics::nalgebra::{Vector3, Vector6};
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::Velocity;

use crate::record::Row;
use crate::scenario::LoadedScenario;
use crate::sensor_telemetry;

/// The CSV columns every run has: time, η, ν.
pub const STATE_COLUMNS: &str = "t,x,y,z,phi,theta,psi,u,v,w,p,q,r";

/// The CSV header for a vehicle: time, η, ν, then each channel's command (clamped: what
/// acted over the step that ended at t), each actuator's state (`propeller.n`, `rudder.delta`) and its reported figures
/// (`propeller.thrust`).
pub fn csv_header(vehicle: &VehicleModel) -> String {
    let set = &vehicle.actuators;
    let mut cols = vec![STATE_COLUMNS.to_string()];
    cols.extend(set.channel_names().iter().map(|c| c.to_string()));
    cols.extend(set.state_names().iter().cloned());
    cols.extend(set.output_names().iter().cloned());
    cols.join(",")
}

/// The autopilot's telemetry columns (after [`csv_header`]'s): the set-points in force and the
/// loops' inner references, `NaN` while a loop is disengaged.
pub const AUTOPILOT_COLUMNS: &str = "setpoint.depth,setpoint.heading,setpoint.speed,autopilot.pitch_command,autopilot.heading_reference,mission.cross_track,mission.target";

/// The contacts' telemetry columns, with a seabed (after the sensors'): what the contacts did
/// to the body over the step that ended at t ([`ContactForces`]): the force along the contact
/// normals, pushing the body off \[N\], and the mean contact force in earth axes (NED) \[N\];
/// all zero in free flight.
pub const CONTACT_COLUMNS: &str = "contact.normal,contact.fx,contact.fy,contact.fz";

/// The telemetry's CSV header for a scenario's vehicle: [`csv_header`], then its controllers'
/// columns ([`AUTOPILOT_COLUMNS`] with an autopilot, then the user's controllers'), the
/// sensors' columns with sensors, and
/// [`CONTACT_COLUMNS`] with a seabed.
pub fn telemetry_header(loaded: &LoadedScenario) -> String {
    let mut header = csv_header(&loaded.vehicle);
    for c in loaded.controllers() {
        for column in c.columns() {
            header = format!("{header},{column}");
        }
    }
    if let Some(suite) = &loaded.scenario.sensors {
        header = format!("{header},{}", sensor_telemetry::columns(suite).join(","));
    }
    if loaded.scenario.seabed.is_some() {
        header = format!("{header},{CONTACT_COLUMNS}");
    }
    header
}

/// The telemetry row of `vehicle` (spawned from `loaded`) at time `t` \[s\]: its state and the
/// inputs in force.
pub fn vehicle_row(world: &World, vehicle: Entity, loaded: &LoadedScenario, t: f64) -> Row {
    let model = &loaded.vehicle;
    let (eta, nu) = vehicle_state(world, vehicle, &model.r_g);
    let mut row = Row::of_state(
        t,
        eta,
        nu,
        world.get::<ActuatorStates>(vehicle).map(|a| &a.0),
    );
    // the controllers' telemetry (AUTOPILOT_COLUMNS with an autopilot, then the user's), then
    // the sensors' readings (sensor_telemetry::columns) with sensors
    let body = world.entity(vehicle);
    for c in loaded.controllers() {
        let before = row.autopilot.len();
        c.read(body, &mut row.autopilot);
        debug_assert_eq!(
            row.autopilot.len() - before,
            c.columns().len(),
            "{c:?} read a value for each of its columns"
        );
    }
    if let Some(suite) = &loaded.scenario.sensors {
        row.autopilot
            .extend(sensor_telemetry::values(suite, world, vehicle));
    }
    if loaded.scenario.seabed.is_some() {
        let c = world
            .get::<ContactForces>(vehicle)
            .copied()
            .unwrap_or_default();
        row.autopilot
            .extend([c.normal, c.force.x, c.force.y, c.force.z]);
    }
    row
}

/// [`AUTOPILOT_COLUMNS`]' values (NaN for a loop that is off).
pub fn autopilot_values(a: &Autopilot) -> Vec<f64> {
    let or_nan = |v: Option<f64>| v.unwrap_or(f64::NAN);
    let s = &a.setpoints;
    vec![
        or_nan(s.depth),
        or_nan(s.heading),
        or_nan(s.speed),
        or_nan(a.pilot.pitch_command()),
        or_nan(a.pilot.heading_reference()),
        or_nan(a.guidance.map(|g| g.cross_track)),
        or_nan(a.guidance.map(|g| g.target as f64)),
    ]
}

/// η and ν of a vehicle ([`EarthPose::state_or_read`]).
fn vehicle_state(
    world: &World,
    vehicle: Entity,
    r_g: &Vector3<f64>,
) -> (Vector6<f64>, Vector6<f64>) {
    let pose = world.get::<EarthPose>(vehicle).copied().unwrap_or_default();
    let transform = world.get::<Transform>(vehicle).copied().unwrap_or_default();
    let velocity = world.get::<Velocity>(vehicle).copied().unwrap_or_default();
    let origin = world
        .get_resource::<FloatingOrigin>()
        .copied()
        .unwrap_or_default();
    let s = pose.state_or_read(&transform, &velocity, r_g, &origin);
    (s.eta(), s.nu)
}

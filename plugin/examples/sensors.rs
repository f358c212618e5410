//! Sensors read by a system of one's own: REMUS with a depth sensor, a compass and an IMU
//! (seeded noise), turning at 0.17 rad of rudder; a system in `FixedPostUpdate` prints their
//! readings every 5 s beside the true state. The sensors measure in `HydroSystems::Sense`, so a
//! controller in `HydroSystems::Control` of the same step reads them fresh.
//!
//! ```text
//! cargo run -p bevy_hydrodynamics --example sensors
//! ```

mod common;

use std::sync::Arc;

use bevy::prelude::*;
use bevy_hydrodynamics::nalgebra::{UnitQuaternion, Vector3, Vector6};
use bevy_hydrodynamics::prelude::*;

fn main() {
    let remus = Arc::new(
        load_vehicle("assets/vehicles/remus100.ron".as_ref(), &[]).expect("the shipped file"),
    );
    let dt = 0.01;
    let mut app = common::headless_app(dt);
    app.add_systems(FixedPostUpdate, print_readings);
    let start = InitialState {
        position: Vector3::new(0.0, 0.0, 30.0),
        attitude: UnitQuaternion::identity(),
        nu: Vector6::new(1.5, 0.0, 0.0, 0.0, 0.0, 0.0),
    };
    let mut controls = Controls::for_model(&remus);
    controls
        .set("propeller", 25.0)
        .expect("REMUS has a propeller");
    controls.set("rudder", 0.17).expect("and a rudder");
    let suite = SensorsSpec {
        seed: 7,
        depth: Some(NoiseSpec {
            std_dev: 0.02,
            bias: 0.0,
        }), // [m]
        compass: Some(NoiseSpec {
            std_dev: 0.005,
            bias: 0.01,
        }), // [rad]
        imu: Some(ImuSpec::default()), // noiseless
        ..default()
    };
    let mut commands = app.world_mut().commands();
    let mut vehicle = commands.spawn(hydro_body_bundle(remus.clone(), &start));
    vehicle.insert(controls);
    insert_sensors(&mut vehicle, &suite);
    app.world_mut().flush();
    common::run_for(&mut app, 30.0, dt);
}

/// Every 5 s: each sensor's last reading against the state it measured.
fn print_readings(
    steps: Res<HydroStepCount>,
    time: Res<Time<Fixed>>,
    vehicles: Query<(&HydroState, &DepthSensor, &Compass, &Imu)>,
) {
    let t = steps.0 as f64 * time.timestep().as_secs_f64();
    if !steps.0.is_multiple_of(500) {
        return;
    }
    for (state, depth, compass, imu) in &vehicles {
        let (Some(z), Some(psi), Some(imu)) = (depth.reading, compass.reading, imu.reading) else {
            continue;
        };
        println!(
            "t = {t:4.1} s  depth {z:7.3} m (true {:7.3})  heading {:7.2}° (true {:7.2}°)  \
             yaw rate {:6.3} rad/s  specific force z {:6.3} m/s²",
            state.eta[2],
            psi.to_degrees(),
            state.eta[5].to_degrees(),
            imu.gyro.z,
            imu.accel.z
        );
    }
}

//! A free flight of REMUS in the demo starts with depth and heading hold engaged and flies
//! level; with the holds let go it does not (the bare model is not straight-line stable).

use std::path::Path;

use bevy::prelude::*;
use bevy_hydrodynamics::prelude::*;
use hydro_demo::simulation::DemoVehicle;
use hydro_demo::{StartPlan, headless_demo_app, wait_for_vehicle};

/// Flies REMUS from the demo's start for `seconds`; `hold` false lets go of both holds once
/// the autopilot is there. Returns the largest |z − z0| [m] and |ψ| [rad] over the flight.
fn fly(seconds: f64, hold: bool) -> (f64, f64) {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/vehicles/remus100.ron");
    let plan = StartPlan::from_vehicle(&file).expect("plan");
    let (z0, dt) = (plan.initial.position.z, plan.dt);
    let mut app = headless_demo_app(plan);
    wait_for_vehicle(&mut app, "remus100.ron");
    let (mut dz, mut dpsi) = (0.0f64, 0.0f64);
    for _ in 0..(seconds / dt).round() as usize {
        app.update();
        let world = app.world_mut();
        let mut q =
            world.query_filtered::<(&HydroState, Option<&mut Autopilot>), With<DemoVehicle>>();
        let (state, autopilot) = q.single_mut(world).expect("the vehicle");
        if let Some(mut a) = autopilot
            && !hold
        {
            a.setpoints.depth = None;
            a.setpoints.heading = None;
        }
        dz = dz.max((state.eta[2] - z0).abs());
        dpsi = dpsi.max(state.eta[5].abs());
    }
    let world = app.world_mut();
    let mut q = world.query_filtered::<&Autopilot, With<DemoVehicle>>();
    assert!(q.single(world).is_ok(), "the autopilot is on the vehicle");
    (dz, dpsi)
}

#[test]
fn remus_flies_level_under_the_demo_autopilot_and_not_without_it() {
    let (dz, dpsi) = fly(30.0, true);
    println!(
        "held: |z − z0| ≤ {dz:.3} m, |ψ| ≤ {:.2}°",
        dpsi.to_degrees()
    );
    assert!(
        dz < 0.15 && dpsi < 2f64.to_radians(),
        "held: {dz} m, {dpsi} rad"
    );
    let (dz, dpsi) = fly(30.0, false);
    println!(
        "let go: |z − z0| ≤ {dz:.3} m, |ψ| ≤ {:.2}°",
        dpsi.to_degrees()
    );
    assert!(
        dz > 1.0 || dpsi > 10f64.to_radians(),
        "let go: {dz} m, {dpsi} rad"
    );
}

/// A played scenario with sensors (`remus_sensor_suite.ron`, its seabed at 40 m) gives the
/// vehicle its sensors: the GPS fixes while the vehicle is awash at the start and loses the fix
/// as it dives; the IMU reads on; the DVL has no lock yet at 20 s (the seabed is still beyond
/// its 30 m).
#[test]
fn a_played_scenario_gives_the_vehicle_its_sensors() {
    let file =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/remus_sensor_suite.ron");
    let plan = StartPlan::from_scenario(&file).expect("plan");
    assert_eq!(plan.seabed_depth, 40.0);
    let dt = plan.dt;
    let mut app = headless_demo_app(plan);
    wait_for_vehicle(&mut app, "remus_sensor_suite.ron");
    let mut fixes = 0;
    for _ in 0..(20.0 / dt).round() as usize {
        app.update();
        let world = app.world_mut();
        let mut q = world.query_filtered::<&Gps, With<DemoVehicle>>();
        fixes += q.single(world).map_or(0, |g| g.reading.is_some() as usize);
    }
    let world = app.world_mut();
    let mut q = world.query_filtered::<(&HydroState, &Imu, &Dvl, &Gps), With<DemoVehicle>>();
    let (state, imu, dvl, gps) = q.single(world).expect("the vehicle with its sensors");
    println!("at 20 s: z = {:.2} m, {fixes} GPS fixes", state.eta[2]);
    assert!(fixes > 10, "{fixes} fixes");
    assert!(gps.reading.is_none() && dvl.reading.is_none());
    let pitch = imu.reading.expect("IMU reading").pitch;
    assert!((pitch - state.eta[4]).abs() < 0.02, "IMU pitch {pitch}");
}

//! A free flight of REMUS in the demo starts with depth and heading hold engaged and flies
//! level; with the holds let go it does not (the bare model is not straight-line stable).

use std::path::Path;

use bevy::prelude::*;
use bevy_hydrodynamics::prelude::*;
use hydro_demo::simulation::DemoVehicle;
use hydro_demo::{StartPlan, headless_demo_app, wait_for_vehicle};

/// Flies REMUS from the demo's start for `seconds`; `hold` false lets go of both holds once
/// the autopilot is there. Returns the largest |z − z0| \[m\] and |ψ| \[rad\] over the flight.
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

/// The hybrid AUV under the demo's depth hold takes a 5 m step (five presses of `PageDown`,
/// 20 s after the start) and settles within 10 cm and 5° of pitch in 90 s; with REMUS's inner
/// pitch gains its hull is still swinging through ±23° then (5.5 m down).
#[test]
fn the_hybrid_auv_takes_a_5_m_depth_step_under_the_demo_autopilot() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/vehicles/hybrid_auv.ron");
    let plan = StartPlan::from_vehicle(&file).expect("plan");
    let (z0, dt) = (plan.initial.position.z, plan.dt);
    let mut app = headless_demo_app(plan);
    wait_for_vehicle(&mut app, "hybrid_auv.ron");
    let (mut max_theta, mut last) = (0.0f64, (0.0, 0.0));
    for k in 0..(110.0 / dt).round() as usize {
        app.update();
        let world = app.world_mut();
        let mut q =
            world.query_filtered::<(&HydroState, Option<&mut Autopilot>), With<DemoVehicle>>();
        let (state, autopilot) = q.single_mut(world).expect("the vehicle");
        if k == 2000
            && let Some(mut a) = autopilot
        {
            a.setpoints.depth = Some(z0 + 5.0);
        }
        if k >= 2000 {
            max_theta = max_theta.max(state.eta[4].abs());
        }
        last = (state.eta[2], state.eta[4]);
    }
    println!(
        "hybrid, 5 m step: max |θ| {:.1}°, at 110 s z − z0 = {:.3} m, θ = {:.2}°",
        max_theta.to_degrees(),
        last.0 - z0,
        last.1.to_degrees()
    );
    assert!((last.0 - z0 - 5.0).abs() < 0.1, "z − z0 = {}", last.0 - z0);
    assert!(last.1.abs() < 5f64.to_radians(), "θ = {} rad", last.1);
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

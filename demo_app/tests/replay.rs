//! The demo flies on the headless runner's physics: a scenario played through the demo's own
//! app set-up (vehicle file through the asset system, scene colliders, command schedule) gives
//! the headless runner's telemetry.

use std::path::{Path, PathBuf};

use bevy_hydrodynamics::prelude::*;
use hydro_demo::simulation::{DemoVehicle, Telemetry};
use hydro_demo::{StartPlan, headless_demo_app};
use hydro_scenario::record::Row;

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../assets/scenarios")
        .join(name)
}

/// Runs `plan` in the demo's windowless app until `steps` steps have been recorded.
fn demo_rows(plan: StartPlan, steps: usize) -> Vec<Row> {
    let mut app = headless_demo_app(plan);
    app.world_mut().resource_mut::<Telemetry>().keep_all = true;
    hydro_demo::wait_for_vehicle(&mut app, "replay");
    for _ in 0..steps + 1000 {
        if app.world().resource::<Telemetry>().all.len() > steps {
            break;
        }
        app.update();
    }
    assert!(
        app.world().resource::<Telemetry>().all.len() > steps,
        "the simulation stopped recording"
    );
    app.world().resource::<Telemetry>().all.clone()
}

#[test]
fn remus_turn_10_in_the_demo_matches_the_headless_telemetry() {
    let path = scenario("remus_turn_10.ron");
    let loaded = hydro_scenario::scenario::load(&path, &[]).expect("scenario loads");
    let steps = loaded.scenario.steps() as usize;
    let mut headless = Vec::new();
    hydro_scenario::run::run_with(loaded, |row| {
        headless.push(row.clone());
        Ok(())
    })
    .expect("headless run");
    assert_eq!(headless.len(), steps + 1, "record every step");

    let plan = StartPlan::from_scenario(&path).expect("plan");
    let demo = demo_rows(plan, steps);

    let mut worst = 0.0f64;
    for (k, (d, h)) in demo.iter().zip(&headless).enumerate().skip(1) {
        assert_eq!(d.t, h.t, "row {k}: time");
        assert_eq!(d.commands, h.commands, "row {k}: commands");
        assert_eq!(
            d.actuators, h.actuators,
            "row {k}: actuator states and figures"
        );
        let diff = (d.eta - h.eta).abs().max().max((d.nu - h.nu).abs().max());
        worst = worst.max(diff);
    }
    // the same code on the same inputs: the same bits
    assert_eq!(worst, 0.0, "largest difference in η, ν over {steps} steps");
    let last = &demo[steps];
    assert!((last.t - 120.0).abs() < 1e-9);
    // and it did turn: the vehicle is far from straight ahead (120 s at ≈ 0.65 m/s)
    assert!(last.eta[5].abs() > 1.0, "heading changed: {}", last.eta[5]);
}

/// The headless runner's rows for the first `steps` steps of a scenario, every step.
fn headless_rows(path: &Path, steps: u64) -> Vec<Row> {
    let loaded = hydro_scenario::scenario::load(path, &[]).expect("scenario loads");
    let mut sim = hydro_scenario::simulation::Simulation::new(loaded);
    let mut rows = vec![sim.row()];
    while sim.step < steps {
        assert!(sim.step().is_none(), "diverged");
        rows.push(sim.row());
    }
    rows
}

#[test]
fn an_allocation_scenario_in_the_demo_matches_the_headless_telemetry() {
    // the X4-AUV flown through its allocation: surge, then yaw added at 10 s
    let path = scenario("x4_sphere_manoeuvre.ron");
    let steps = 1500;
    let headless = headless_rows(&path, steps);
    let demo = demo_rows(
        StartPlan::from_scenario(&path).expect("plan"),
        steps as usize,
    );
    for (k, (d, h)) in demo
        .iter()
        .zip(&headless)
        .enumerate()
        .skip(1)
        .take(steps as usize)
    {
        assert_eq!(d.t, h.t, "row {k}: time");
        assert_eq!(d.commands, h.commands, "row {k}: the allocation's commands");
        assert_eq!(
            d.actuators, h.actuators,
            "row {k}: shaft speeds and thrusts"
        );
        assert_eq!((d.eta, d.nu), (h.eta, h.nu), "row {k}: state");
    }
    let last = &demo[steps as usize];
    assert!(last.nu[0] > 0.1, "under way: u = {}", last.nu[0]);
    assert!(
        last.nu[5].abs() > 1e-3,
        "turning after 10 s: r = {}",
        last.nu[5]
    );
    assert!(
        last.actuators.iter().take(4).any(|n| n.abs() > 1.0),
        "the shafts turn: {:?}",
        last.actuators
    );
}

#[test]
fn neutral_scenario_applies_its_vehicle_overrides() {
    // remus_turn_10_neutral sets buoyancy.force = 299 N on the vehicle file
    let plan = StartPlan::from_scenario(&scenario("remus_turn_10_neutral.ron")).expect("plan");
    assert_eq!(plan.overrides, vec!["buoyancy.force=299.0".to_string()]);
    let mut app = headless_demo_app(plan);
    for _ in 0..5000 {
        app.update();
        let world = app.world_mut();
        if let Some(body) = world
            .query::<(&HydroBody, &DemoVehicle)>()
            .iter(world)
            .next()
        {
            assert_eq!(body.0.model.spec.buoyancy.force, 299.0);
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    panic!("the vehicle never loaded");
}

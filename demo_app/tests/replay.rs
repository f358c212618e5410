//! The demo flies on the headless runner's physics: a scenario played through the demo's own
//! app set-up (vehicle file through the asset system, scene colliders, command schedule) gives
//! the headless runner's telemetry.

use std::path::{Path, PathBuf};

use bevy_hydrodynamics::prelude::*;
use hydro_demo::simulation::{DemoVehicle, Telemetry};
use hydro_demo::{StartPlan, headless_demo_app};
use hydro_headless::record::Row;

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../assets/scenarios")
        .join(name)
}

/// Runs `plan` in the demo's windowless app until `steps` steps have been recorded.
fn demo_rows(plan: StartPlan, steps: usize) -> Vec<Row> {
    let mut app = headless_demo_app(plan);
    app.world_mut().resource_mut::<Telemetry>().keep_all = true;
    let mut waited = 0;
    while app
        .world_mut()
        .query::<&DemoVehicle>()
        .iter(app.world())
        .next()
        .is_none()
    {
        app.update();
        waited += 1;
        assert!(waited < 10_000, "the vehicle file never loaded");
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    while app.world().resource::<Telemetry>().all.len() <= steps {
        app.update();
    }
    app.world().resource::<Telemetry>().all.clone()
}

#[test]
fn remus_turn_10_in_the_demo_matches_the_headless_telemetry() {
    let path = scenario("remus_turn_10.ron");
    let loaded = hydro_headless::scenario::load(&path, &[]).expect("scenario loads");
    let steps = loaded.scenario.steps() as usize;
    let mut headless = Vec::new();
    hydro_headless::run::run_with(loaded, |row| {
        headless.push(*row);
        Ok(())
    })
    .expect("headless run");
    assert_eq!(headless.len(), steps + 1, "record every step");

    let plan = StartPlan::from_scenario(&path).expect("plan");
    let demo = demo_rows(plan, steps);

    let mut worst = 0.0f64;
    for (k, (d, h)) in demo.iter().zip(&headless).enumerate().skip(1) {
        assert_eq!(d.t, h.t, "row {k}: time");
        assert_eq!(d.inputs, h.inputs, "row {k}: inputs");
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

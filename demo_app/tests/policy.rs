//! A trained policy in the demo: `remus_depth_policy.ron` played through the demo's own app
//! set-up flies as the headless runner flies it (the policy's pilot attached, the scenario's
//! depth sensor on the body, before the first step), `--policy` alone holds the start depth,
//! and a file that does not fit is refused before any window opens.

use std::path::{Path, PathBuf};

use bevy::prelude::With;
use bevy_hydrodynamics::prelude::HydroState;
use hydro_demo::policy::{Flying, flying, flying_line};
use hydro_demo::simulation::{DemoVehicle, PilotMode, Telemetry};
use hydro_demo::{DemoOptions, StartError, StartPlan, headless_demo_app, wait_for_vehicle};
use hydro_scenario::policy::PolicyPilot;

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets")
}

#[test]
fn the_trained_remus_in_the_demo_flies_as_the_headless_runner_flies_it() {
    let path = assets().join("scenarios/remus_depth_policy.ron");
    let steps = 3000;
    let loaded = hydro_scenario::scenario::load(&path, &[]).expect("scenario loads");
    let mut sim = hydro_scenario::simulation::Simulation::new(loaded);
    let mut headless = vec![sim.row()];
    while sim.step < steps {
        assert!(sim.step().is_none(), "diverged");
        headless.push(sim.row());
    }
    let plan = StartPlan::from_scenario(&path).expect("plan");
    assert!(plan.policy.is_some(), "the scenario's policy");
    let mut app = headless_demo_app(plan);
    app.world_mut().resource_mut::<Telemetry>().keep_all = true;
    wait_for_vehicle(&mut app, "remus_depth_policy.ron");
    while app.world().resource::<Telemetry>().all.len() <= steps as usize {
        app.update();
    }
    let demo = app.world().resource::<Telemetry>().all.clone();
    for (k, (d, h)) in demo.iter().zip(&headless).enumerate().skip(1) {
        assert_eq!(d.commands, h.commands, "row {k}: commands");
        assert_eq!((d.eta, d.nu), (h.eta, h.nu), "row {k}: state");
    }
    let world = app.world_mut();
    let mut q = world.query_filtered::<&PolicyPilot, With<DemoVehicle>>();
    let pilot = q.single(world).expect("the pilot");
    assert_eq!(flying(None, Some(pilot)), Flying::Policy);
    let line = flying_line(PilotMode::Scenario, None, Some(pilot));
    assert!(
        line.starts_with("flying: policy remus_depth.onnx → 15.0 m   action stern_plane"),
        "{line}"
    );
    let z = demo[steps as usize].eta[2];
    println!("{line}; at 30 s z = {z:.3} m");
    assert!((z - 15.0).abs() < 0.25, "at 30 s the depth is {z}");
}

#[test]
fn a_policy_alone_holds_the_depth_the_free_flight_starts_at() {
    let options = DemoOptions {
        policy: Some(assets().join("policies/remus_depth.onnx")),
        ..DemoOptions::default()
    };
    let plan = StartPlan::from_options(&options).expect("plan");
    let dt = plan.dt;
    let mut app = headless_demo_app(plan);
    wait_for_vehicle(&mut app, "remus100.ron");
    for _ in 0..(30.0 / dt).round() as usize {
        app.update();
    }
    let world = app.world_mut();
    let mut q = world.query_filtered::<(&PolicyPilot, &HydroState), With<DemoVehicle>>();
    let (pilot, state) = q.single(world).expect("the pilot");
    assert!(pilot.engaged && pilot.fault().is_none());
    println!(
        "free flight by the policy: z = {:.3} m after 30 s, goal {:?}",
        state.eta[2],
        pilot.goal()
    );
    assert!((state.eta[2] - 12.0).abs() < 0.3, "z = {}", state.eta[2]);
}

#[test]
fn m_hands_control_from_the_policy_to_the_keyboard_the_autopilot_and_back() {
    use bevy::input::ButtonInput;
    use bevy::prelude::KeyCode;
    use bevy_hydrodynamics::prelude::Autopilot;
    let options = DemoOptions {
        policy: Some(assets().join("policies/remus_depth.onnx")),
        ..DemoOptions::default()
    };
    let mut app = headless_demo_app(StartPlan::from_options(&options).expect("plan"));
    app.init_resource::<ButtonInput<KeyCode>>();
    wait_for_vehicle(&mut app, "remus100.ron");
    let who = |app: &mut bevy::prelude::App| {
        let world = app.world_mut();
        let mut q = world.query_filtered::<(&Autopilot, &PolicyPilot), With<DemoVehicle>>();
        let (a, p) = q.single(world).expect("autopilot and pilot");
        flying(Some(a), Some(p))
    };
    app.update();
    assert_eq!(
        who(&mut app),
        Flying::Policy,
        "the policy flies from the start"
    );
    for expected in [Flying::Keyboard, Flying::Autopilot, Flying::Policy] {
        app.world_mut()
            .resource_mut::<ButtonInput<KeyCode>>()
            .press(KeyCode::KeyM);
        app.update();
        let mut keys = app.world_mut().resource_mut::<ButtonInput<KeyCode>>();
        keys.release(KeyCode::KeyM);
        keys.clear();
        app.update();
        assert_eq!(who(&mut app), expected);
    }
    // flying again, the policy's depth hold is let go (the heading hold keeps the rudder)
    let world = app.world_mut();
    let mut q = world.query_filtered::<&Autopilot, With<DemoVehicle>>();
    let a = q.single(world).expect("autopilot");
    assert!(
        a.setpoints.depth.is_none() && a.setpoints.heading.is_some(),
        "{:?}",
        a.setpoints
    );
}

#[test]
fn a_bad_policy_file_is_refused_before_the_window() {
    let bad = std::env::temp_dir().join(format!("hydro-demo-bad-{}.onnx", std::process::id()));
    std::fs::write(&bad, b"\x08\x07 not a model").expect("written");
    let options = DemoOptions {
        policy: Some(bad.clone()),
        ..DemoOptions::default()
    };
    match StartPlan::from_options(&options) {
        Err(e @ StartError::Policy(_)) => {
            let text = e.to_string();
            assert!(
                text.contains(&bad.display().to_string()) && text.contains("not an ONNX model"),
                "{text}"
            );
        }
        other => panic!("{other:?}"),
    }
}

//! The typed doors, tested from outside the plugin crate with the `custom_actuator` example's
//! own kinds: a vectored thruster (an actuator kind), an altimeter (a sensor kind) and a speed
//! hold (a controller kind).

#[path = "../examples/custom_actuator/kinds.rs"]
mod kinds;

use std::path::{Path, PathBuf};

use bevy::prelude::PluginGroup;
use bevy_hydrodynamics::prelude::*;
use hydro_scenario::scenario::{self, LoadedScenario};
use hydro_scenario::simulation::Simulation;

fn example(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/custom_actuator")
        .join(file)
}

fn load(path: &Path, overrides: &[&str]) -> LoadedScenario {
    kinds::register_kinds();
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    scenario::load(path, &overrides).expect("the example's scenario loads")
}

/// Runs `steps` steps; the body state (η, ν) after each.
fn fly(loaded: LoadedScenario, steps: u64) -> Vec<[f64; 12]> {
    let plugins = HydroPlugins::default()
        .build()
        .add(kinds::CustomKindsPlugin);
    let mut sim = Simulation::with_plugins(loaded, plugins);
    (0..steps)
        .map(|_| {
            assert!(sim.step().is_none(), "no divergence");
            let row = sim.row();
            let mut s = [0.0; 12];
            s[..6].copy_from_slice(row.eta.as_slice());
            s[6..].copy_from_slice(row.nu.as_slice());
            s
        })
        .collect()
}

/// The example's scenario without its autopilot and its speed hold, the nozzle held at `angle`
/// \[rad\].
fn open_loop(angle: f64) -> LoadedScenario {
    let commands = format!(
        "inputs=[{{\"t\": 0.0, \"commands\": {{\"propeller\": 25.0, \"propeller_angle\": {angle}, \"stern_plane\": 0.0}}}}]"
    );
    load(
        &example("vectored_turn.ron"),
        &["autopilot=null", "controllers=[]", &commands],
    )
}

#[test]
fn the_vectored_thruster_unswivelled_flies_bit_for_bit_as_the_built_in_thruster() {
    let vectored = open_loop(0.0);
    // the same scenario with REMUS's own file, its rudder held at zero
    let built_in = load(
        &example("vectored_turn.ron"),
        &[
            "vehicle=../../../assets/vehicles/remus100.ron",
            "autopilot=null",
            "controllers=[]",
            "inputs=[{\"t\": 0.0, \"commands\": {\"propeller\": 25.0, \"rudder\": 0.0, \"stern_plane\": 0.0}}]",
        ],
    );
    assert_eq!(vectored.vehicle.spec.name, "REMUS 100, vectored");
    assert_eq!(built_in.vehicle.spec.name, "REMUS 100");
    let (a, b) = (fly(vectored, 500), fly(built_in, 500));
    assert_eq!(a, b);
    // and the swivel does something: held at +0.2 rad the bow turns to port
    let turned = fly(open_loop(0.2), 500);
    assert!(
        turned[499][5] < a[499][5] - 0.1,
        "{} against {}",
        turned[499][5],
        a[499][5]
    );
}

#[test]
fn the_swivelled_thrust_and_its_moment_are_the_thrusters_turned_about_z() {
    let loaded = open_loop(0.0);
    let set = &loaded.vehicle.actuators;
    let nozzle = set.actuators[set.actuator("propeller").expect("the nozzle")].clone();
    assert_eq!(nozzle.kind(), "vectored thruster");
    let env = Environment::default();
    let (attitude, nu_r) = (Default::default(), Default::default());
    let ctx = bevy_hydrodynamics::model::actuators::ActuatorContext {
        attitude: &attitude,
        nu_r: &nu_r,
        environment: &env,
        submerged: 1.0,
        depth: 50.0,
    };
    let (n, delta) = (25.0_f64, 0.2_f64);
    let tau = nozzle.tau(&[n, delta], &ctx);
    // the built-in law at rest (no inflow): T = ρ D⁴ K_T n², Q = ρ D⁵ K_Q n² (Fossen 2011 eq. 9.6)
    let rho = env.density;
    let t = rho * 0.14_f64.powi(4) * 0.01560838323837559 * n * n;
    let q = rho * 0.14_f64.powi(5) * -0.015683479086672735 * n * n;
    let (s, c) = delta.sin_cos();
    // r = (−0.72, 0, 0), d = (cos δ, sin δ, 0): r × T d = (0, 0, −0.72 T sin δ)
    let expected = [t * c, t * s, 0.0, q * c, q * s, -0.72 * t * s];
    for (k, (got, want)) in tau.iter().zip(expected).enumerate() {
        assert!(
            (got - want).abs() <= 1e-12 * t.abs(),
            "τ[{k}] = {got}, closed form {want}"
        );
    }
}

#[test]
fn the_altimeter_reads_the_height_above_the_seabed_and_is_recorded() {
    let loaded = load(
        &example("vectored_turn.ron"),
        &["sensors.others[0].Altimeter.noise.std_dev=0"],
    );
    let columns = hydro_scenario::telemetry::telemetry_header(&loaded);
    // the sensors' columns, then the seabed's contact columns
    let tail = ",sensor.depth,altimeter.altitude,contact.normal,contact.fx,contact.fy,contact.fz";
    assert!(columns.ends_with(tail), "{columns}");
    let plugins = HydroPlugins::default()
        .build()
        .add(kinds::CustomKindsPlugin);
    let mut sim = Simulation::with_plugins(loaded, plugins);
    let mut depth_before = sim.row().eta[2];
    for step in 0..3000 {
        assert!(sim.step().is_none());
        if step == 0 {
            // Rapier takes the seabed's collider in at its first step, after the sensors
            depth_before = sim.row().eta[2];
            continue;
        }
        // the sensors measure the state each step starts from
        let reading = sim
            .app
            .world()
            .get::<kinds::Altimeter>(sim.vehicle())
            .and_then(|a| a.reading);
        let truth = 70.0 - depth_before;
        let got = reading.expect("the seabed is in range");
        assert!(
            (got - truth).abs() < 1e-3,
            "altimeter {got} m, seabed 70 m − depth = {truth} m"
        );
        let row = hydro_scenario::telemetry::vehicle_row(
            sim.app.world(),
            sim.vehicle(),
            sim.loaded(),
            0.0,
        );
        let recorded = row.autopilot[row.autopilot.len() - 5];
        assert_eq!(recorded, got, "the telemetry's altimeter column");
        depth_before = sim.row().eta[2];
    }
}

#[test]
fn a_user_kind_is_named_in_the_errors_as_a_built_in_one_is() {
    kinds::register_kinds();
    let text = std::fs::read_to_string(example("vectored_turn.ron")).expect("the example");
    let dir = tempdir();
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).expect("a scratch file");
        path
    };
    std::fs::copy(
        example("vectored_remus.ron"),
        dir.join("vectored_remus.ron"),
    )
    .expect("copy");
    // an unknown sensor kind: the message lists the registered ones
    let sonar = write(
        "sonar.ron",
        &text.replace("Altimeter(max_range", "Sonar(max_range"),
    );
    let err = scenario::load(&sonar, &[])
        .expect_err("no Sonar kind")
        .to_string();
    assert!(err.contains("Sonar") && err.contains("Altimeter"), "{err}");
    // a value the kind refuses: the field through its kind, and the line
    let range = write(
        "range.ron",
        &text.replace("max_range: 40.0", "max_range: -1.0"),
    );
    let err = scenario::load(&range, &[])
        .expect_err("a negative range")
        .to_string();
    assert!(
        err.contains("sensors.others[0].Altimeter.max_range") && err.contains("-1 m"),
        "{err}"
    );
    // the vehicle file: a swivel past π/2 (field and line), an unknown field of the kind
    write("vectored_turn.ron", &text);
    let vehicle = std::fs::read_to_string(example("vectored_remus.ron")).expect("the vehicle");
    write(
        "vectored_remus.ron",
        &vehicle.replace("max_angle: 0.3491", "max_angle: 2.0"),
    );
    let err = scenario::load(&dir.join("vectored_turn.ron"), &[]).expect_err("too far");
    let err = err.to_string();
    let line = vehicle
        .lines()
        .position(|l| l.contains("max_angle"))
        .expect("a max_angle")
        + 1;
    assert!(
        err.contains(&format!(
            "vectored_remus.ron:{line}: field `actuators[0].VectoredThruster.max_angle`"
        )),
        "{err}"
    );
    write(
        "vectored_remus.ron",
        &vehicle.replace("max_angle:", "max_angel:"),
    );
    let err = scenario::load(&dir.join("vectored_turn.ron"), &[]).expect_err("a typo");
    assert!(err.to_string().contains("max_angel"), "{err}");
}

/// The speed hold, a user's controller, flies the propeller from the scenario file: spawned and
/// recorded through the same door as the built-in autopilot (whose columns come first), it
/// brings the surge speed through the water from 1.5 m/s to its 1.3 m/s and holds it there
/// through the turn; its column is speed − u_r.
#[test]
fn a_user_controller_flies_its_channel_and_is_recorded_after_the_autopilot() {
    let loaded = load(&example("vectored_turn.ron"), &[]);
    let header = hydro_scenario::telemetry::telemetry_header(&loaded);
    let columns: Vec<&str> = header.split(',').collect();
    let at = |name: &str| columns.iter().position(|c| *c == name).expect(name);
    assert_eq!(
        at("speed_hold.error"),
        at("mission.target") + 1,
        "after the autopilot's"
    );
    assert!(
        at("speed_hold.error") < at("sensor.depth"),
        "before the sensors'"
    );
    let plugins = HydroPlugins::default()
        .build()
        .add(kinds::CustomKindsPlugin);
    let mut sim = Simulation::with_plugins(loaded, plugins);
    let error = at("speed_hold.error") - (columns.len() - sim.row().autopilot.len());
    let mut worst: f64 = 0.0;
    let mut propeller = Vec::new();
    // the hold reads the state at the step's start: the last row's
    let mut before = sim.row().nu[0];
    while sim.step < 6000 {
        assert!(sim.step().is_none(), "no divergence");
        let row = sim.row();
        let e = row.autopilot[error];
        assert_eq!(e, 1.3 - before, "speed − u_r in still water");
        before = row.nu[0];
        propeller.push(row.commands[0]);
        if sim.step >= 4000 {
            worst = worst.max((row.nu[0] - 1.3).abs());
        }
    }
    assert!(worst < 0.02, "u within {worst} m/s of 1.3 m/s over 40–60 s");
    // it moved the shaft off the schedule's 25 rev/s, and within its range
    assert!(propeller.iter().all(|n| (-25.0..=25.0).contains(n)));
    assert!(propeller[3000] < 24.0, "{}", propeller[3000]);
    // without it, the schedule's 25 rev/s flies the vehicle at about 1.5 m/s
    let free = load(&example("vectored_turn.ron"), &["controllers=[]"]);
    let plugins = HydroPlugins::default()
        .build()
        .add(kinds::CustomKindsPlugin);
    let mut sim = Simulation::with_plugins(free, plugins);
    while sim.step < 6000 {
        assert!(sim.step().is_none());
    }
    assert!(sim.row().nu[0] > 1.4, "{}", sim.row().nu[0]);
}

/// A controller is checked against its vehicle at load: a channel the vehicle lacks, a gain
/// that is not a number, a kind nobody registered, each named with the file, the field and
/// the line.
#[test]
fn a_user_controller_is_checked_against_its_vehicle_at_load() {
    kinds::register_kinds();
    let path = example("vectored_turn.ron");
    let text = std::fs::read_to_string(&path).expect("the example");
    let line = text
        .lines()
        .position(|l| l.contains("SpeedHold("))
        .expect("a speed hold")
        + 1;
    let err = scenario::load(
        &path,
        &["controllers[0].SpeedHold.channel=\"rudder\"".into()],
    )
    .expect_err("no rudder on the vectored REMUS")
    .to_string();
    assert!(
        err.contains("field `controllers[0].SpeedHold.channel`")
            && err.contains("no channel `rudder`")
            && err.contains("propeller_angle"),
        "{err}"
    );
    let err = scenario::load(&path, &["controllers[0].SpeedHold.kp=1e999".into()])
        .expect_err("an infinite gain")
        .to_string();
    assert!(err.contains("controllers[0].SpeedHold.kp"), "{err}");
    let dir = tempdir();
    std::fs::copy(
        example("vectored_remus.ron"),
        dir.join("vectored_remus.ron"),
    )
    .expect("copy");
    let unknown = dir.join("unknown_controller.ron");
    std::fs::write(&unknown, text.replace("SpeedHold(", "DepthKeeper(")).expect("a scratch file");
    let err = scenario::load(&unknown, &[])
        .expect_err("no DepthKeeper kind")
        .to_string();
    assert!(
        err.contains(&format!("unknown_controller.ron:{line}"))
            && err.contains("DepthKeeper")
            && err.contains("SpeedHold"),
        "{err}"
    );
    let bad = dir.join("bad_channel.ron");
    std::fs::write(
        &bad,
        text.replace(
            "channel: \"propeller\", speed",
            "channel: \"rudder\", speed",
        ),
    )
    .expect("a scratch file");
    let err = scenario::load(&bad, &[])
        .expect_err("no rudder")
        .to_string();
    assert!(err.contains(&format!("bad_channel.ron:{line}")), "{err}");
}

/// A scratch folder of its own for each test binary run.
fn tempdir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("custom_kinds_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    dir
}

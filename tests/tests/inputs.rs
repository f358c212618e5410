//! Actuator commands through the plugin and the headless runner: clamping to the file's
//! `limits`, the propeller astern, and a schedule of several steps.

mod common;

use bevy_hydrodynamics::prelude::Controls;
use hydro_scenario::record::Row;
use hydro_scenario::record::Summary;
use hydro_scenario::run::run_with;
use hydro_scenario::scenario::InputSchedule;
use hydro_scenario::simulation::Simulation;

fn rows_of(loaded: hydro_scenario::scenario::LoadedScenario) -> (Vec<Row>, Summary) {
    let mut rows = vec![];
    let summary = run_with(loaded, |r| {
        rows.push(r.clone());
        Ok(())
    })
    .expect("run");
    (rows, summary)
}

/// Commands beyond REMUS's channel ranges (±0.5236 rad fins, ±25 rev/s propeller) act as the
/// limits: the run with rudder 1.2, stern planes −0.9 and propeller 40 moves bit for bit as
/// the one at the limits (the telemetry records what acted, the summary what was clamped).
#[test]
fn commands_are_clamped_to_the_limits() {
    let over = common::scenario(
        "remus_turn_10.ron",
        &[
            "duration=10",
            "inputs[0].commands.rudder=1.2",
            "inputs[0].commands.stern_plane=-0.9",
            "inputs[0].commands.propeller=40",
        ],
    );
    let at = common::scenario(
        "remus_turn_10.ron",
        &[
            "duration=10",
            "inputs[0].commands.rudder=0.5236",
            "inputs[0].commands.stern_plane=-0.5236",
            "inputs[0].commands.propeller=25",
        ],
    );
    let inside = common::scenario(
        "remus_turn_10.ron",
        &[
            "duration=10",
            "inputs[0].commands.rudder=0.5",
            "inputs[0].commands.stern_plane=-0.5",
        ],
    );
    let ((over, clamped), (at, at_limits), (inside, _)) =
        (rows_of(over), rows_of(at), rows_of(inside));
    assert_eq!(over.len(), at.len());
    for (a, b) in over.iter().zip(&at) {
        assert_eq!((a.eta, a.nu), (b.eta, b.nu), "t = {}", a.t);
    }
    // propeller, rudder, stern planes: what acted is recorded, and that it was clamped
    let fin = common::vehicle("remus100.ron", &[]).actuators.channels[1].max; // 0.5236 rad
    assert_eq!(over[5].commands, vec![25.0, fin, -fin]);
    let steps = over.len() as u64 - 1;
    let counts: Vec<(&str, u64)> = clamped
        .clamped
        .iter()
        .map(|(k, v)| (k.as_str(), *v))
        .collect();
    assert_eq!(
        counts,
        vec![
            ("propeller", steps),
            ("rudder", steps),
            ("stern_plane", steps)
        ]
    );
    assert!(
        at_limits.clamped.is_empty(),
        "at the limits nothing is clamped"
    );
    let last = |r: &[Row]| r[r.len() - 1].eta;
    assert!(
        (last(&over) - last(&inside)).norm() > 1e-3,
        "a command inside the limits differs"
    );
}

/// Astern from rest (W = B, r_G = 0, K_prop = 0): pure surge backwards on the closed form of
/// `surge_tanh.rs` mirrored, u(t) = −U tanh(t U |X_u|u|| / (m − X_u̇)): X_u|u| u|u| keeps opposing
/// the motion, and the propeller at −1500 rpm gives −X_prop (the same K_T astern).
#[test]
fn the_propeller_astern_backs_the_vehicle_on_the_mirrored_tanh() {
    let (worst, row) = common::surge_from_rest(-25.0);
    println!(
        "astern: u(10 s) = {} m/s, worst relative error {worst:e}",
        row.nu[0]
    );
    assert!(
        row.nu[0] < -1.0 && row.eta[0] < -5.0,
        "backing: u = {}, x = {}",
        row.nu[0],
        row.eta[0]
    );
    assert!(worst < 1e-5, "{worst:e}");
}

/// A schedule of three steps: each input holds until a later step changes it (inputs left out
/// keep theirs), the vehicle's `Controls` carry them in the step they are due, and the motion
/// answers (the rudder reversed at 6 s reverses the yaw rate).
#[test]
fn a_multi_step_schedule_drives_the_vehicle() {
    let mut loaded = common::scenario("remus_turn_10_neutral.ron", &["duration=16"]);
    let steps = [
        common::commands(0.0, &[("rudder", 0.2), ("propeller", 25.0)]),
        common::commands(2.5, &[("stern_plane", 0.05)]),
        common::commands(6.0, &[("rudder", -0.2), ("propeller", 12.5)]),
    ];
    loaded.schedule = InputSchedule::new(&steps, &loaded.vehicle, vec![0.0; 3]).expect("valid");
    let mut sim = Simulation::new(loaded);
    let yaw_at = |sim: &Simulation| sim.row().nu[5];
    let (mut r_before, mut r_after) = (0.0, 0.0);
    while sim.step < 1600 {
        assert!(sim.step().is_none());
        let t = sim.time() - 0.01; // the inputs of the step just run
        let c = sim
            .app
            .world()
            .get::<Controls>(sim.vehicle())
            .expect("controls")
            .clone();
        let (rudder, stern, prop) = match t {
            t if t < 2.5 - 1e-9 => (0.2, 0.0, 25.0),
            t if t < 6.0 - 1e-9 => (0.2, 0.05, 25.0),
            _ => (-0.2, 0.05, 12.5),
        };
        let got = ["rudder", "stern_plane", "propeller"].map(|n| c.get(n).expect("channel"));
        assert_eq!(got, [rudder, stern, prop], "t = {t}");
        if sim.step == 600 {
            r_before = yaw_at(&sim);
        }
        if sim.step == 1600 {
            r_after = yaw_at(&sim);
        }
    }
    println!("yaw rate at 6 s {r_before} rad/s, at 16 s {r_after} rad/s");
    assert!(
        r_before < -0.05 && r_after > 0.05,
        "{r_before} then {r_after}"
    );
}

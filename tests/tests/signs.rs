//! One physical check per sign: +δs (trailing edge down) dives, +δr (trailing edge to port)
//! turns to port. Neutral buoyancy so that only the fins act.

mod common;

use hydro_scenario::simulation::Simulation;

fn run(overrides: &[&str], seconds: f64) -> hydro_scenario::record::Row {
    let mut sim = Simulation::new(common::scenario("remus_straight_neutral.ron", overrides));
    while sim.time() < seconds - 1e-9 {
        assert!(sim.step().is_none());
    }
    sim.row()
}

#[test]
fn positive_stern_plane_pitches_nose_down_and_dives() {
    let base = run(&["inputs[0].commands.stern_plane=0"], 5.0);
    let dive = run(&["inputs[0].commands.stern_plane=0.1745"], 5.0);
    assert!(
        dive.eta[4] < base.eta[4] - 0.05,
        "pitch {} vs {} without fins",
        dive.eta[4],
        base.eta[4]
    );
    assert!(
        dive.eta[2] > base.eta[2] + 0.2,
        "depth {} vs {} without fins",
        dive.eta[2],
        base.eta[2]
    );
    let rise = run(&["inputs[0].commands.stern_plane=-0.1745"], 5.0);
    assert!(
        rise.eta[4] > base.eta[4] + 0.05 && rise.eta[2] < base.eta[2] - 0.2,
        "−δs rises"
    );
}

#[test]
fn positive_rudder_turns_to_port() {
    let turn = run(&["inputs[0].commands.rudder=0.1745"], 10.0);
    assert!(
        turn.nu[5] < -0.05,
        "yaw rate r = {} rad/s (port is negative)",
        turn.nu[5]
    );
    assert!(
        turn.eta[5] < -0.5,
        "heading ψ = {} rad went to port",
        turn.eta[5]
    );
    assert!(
        turn.eta[1] < -1.0,
        "the track bends west (y < 0): y = {}",
        turn.eta[1]
    );
    let starboard = run(&["inputs[0].commands.rudder=-0.1745"], 10.0);
    assert!(
        starboard.nu[5] > 0.05 && starboard.eta[5] > 0.5,
        "−δr turns to starboard"
    );
}

//! Benchmarks: one REMUS step through the whole Bevy + Rapier stack, and one evaluation of the
//! pure model (the Solve step's midpoint acceleration). Run with `cargo bench -p hydro_headless`.

use std::path::Path;

use bevy_hydrodynamics::model::dynamics::Actuation;
use bevy_hydrodynamics::model::dynamics::{BodyState, Dynamics};
use bevy_hydrodynamics::model::math::rzyx;
use bevy_hydrodynamics::model::{Effect, Environment, all_effects};
use divan::{Bencher, black_box};
use hydro_headless::run::Simulation;
use hydro_headless::scenario;
use nalgebra::Vector6;

fn main() {
    divan::main();
}

fn turn_scenario() -> scenario::LoadedScenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/remus_turn_10.ron");
    scenario::load(&path, &["duration=100000".to_string()]).expect("scenario loads")
}

/// One fixed step of the REMUS turn: read state, solve, apply, Rapier step, writeback.
#[divan::bench]
fn remus_step_bevy_rapier(bencher: Bencher) {
    let mut sim = Simulation::new(turn_scenario());
    bencher.bench_local(|| black_box(sim.step()));
}

/// One evaluation of ν̇ for REMUS (two passes through every effect, the midpoint rule).
#[divan::bench]
fn remus_model_acceleration(bencher: Bencher) {
    let loaded = turn_scenario();
    let effects = all_effects();
    let list: Vec<&dyn Effect> = effects.iter().map(|e| e.as_ref()).collect();
    let state = BodyState {
        attitude: rzyx(0.05, -0.1, 1.0),
        depth: 50.0,
        nu: Vector6::new(1.4, 0.05, -0.1, 0.02, -0.01, -0.1),
    };
    let env = Environment::default();
    // propeller at 1500 rpm, rudder 0.17 rad, stern planes 0 (remus100.ron's channel order)
    let acting = [25.0, 0.17, 0.0];
    let actuation = Actuation::new(&loaded.vehicle, &acting, &env);
    let dynamics = Dynamics {
        vehicle: &loaded.vehicle,
        effects: &list,
        actuation,
        environment: &env,
        tau_external: Vector6::zeros(),
    };
    bencher.bench_local(|| black_box(dynamics.step_acceleration(black_box(&state), 0.01, 4)));
}

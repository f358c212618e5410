//! Benchmarks: one REMUS step through the whole Bevy + Rapier stack, one step of vehicles whose
//! actuators all move (the ROV's four lagged thrusters through the allocation, the glider's
//! pump, battery and fin servos), the actuators alone, and one evaluation of the pure model
//! (the Solve step's midpoint acceleration). Run with `cargo bench -p hydro_scenario`.

use std::path::Path;

use bevy_hydrodynamics::model::dynamics::Actuation;
use bevy_hydrodynamics::model::dynamics::{Dynamics, VehicleState};
use bevy_hydrodynamics::model::math::rzyx;
use bevy_hydrodynamics::model::{Effect, Environment, all_effects};
use divan::{Bencher, black_box};
use hydro_scenario::scenario;
use hydro_scenario::simulation::Simulation;
use nalgebra::{Vector3, Vector6};

fn main() {
    divan::main();
}

fn load(file: &str) -> scenario::LoadedScenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../assets/scenarios")
        .join(file);
    scenario::load(&path, &["duration=100000".to_string()]).expect("scenario loads")
}

fn turn_scenario() -> scenario::LoadedScenario {
    load("remus_turn_10.ron")
}

/// One fixed step of the ROV turning on the spot: the allocation and four thrusters with lag
/// and slew, through Bevy + Rapier.
#[divan::bench]
fn rov_allocation_step_bevy_rapier(bencher: Bencher) {
    let mut sim = Simulation::new(load("rov_yaw.ron"));
    bencher.bench_local(|| black_box(sim.step()));
}

/// One fixed step of the glider's helix: pump, moving mass and rate-limited fins move, so the
/// mass matrices are rebuilt every step.
#[divan::bench]
fn glider_step_bevy_rapier(bencher: Bencher) {
    let mut sim = Simulation::new(load("hybrid_glider_helix_descent.ron"));
    bencher.bench_local(|| black_box(sim.step()));
}

/// The mini CyberSeal (seed 000 case 4): four oscillating fins, the geometry-derived hull.
#[divan::bench]
fn cyberseal_step_bevy_rapier(bencher: Bencher) {
    let mut sim = Simulation::new(load("cyberseal_case4.ron"));
    bencher.bench_local(|| black_box(sim.step()));
}

/// The actuators alone: the hybrid AUV's five actuators moved over one step (clamp, lag, rate
/// limit, mid-step state).
#[divan::bench]
fn hybrid_actuators_alone(bencher: Bencher) {
    let loaded = load("hybrid_glider_helix_descent.ron");
    let set = &loaded.vehicle.actuators;
    let mut st = loaded.initial_actuators.clone();
    let commands = loaded.schedule.at(0.0).to_vec();
    bencher.bench_local(|| {
        set.actuate(black_box(&commands), &mut st, 0.02, |_| true);
        black_box(st.acting[0])
    });
}

/// One fixed step of the REMUS turn: read state, solve, apply, Rapier step, writeback.
#[divan::bench]
fn remus_step_bevy_rapier(bencher: Bencher) {
    let mut sim = Simulation::new(turn_scenario());
    bencher.bench_local(|| black_box(sim.step()));
}

/// The same step through a whole `app.update()` (every schedule of the frame), as the runner
/// stepped before it ran the fixed schedule alone (`app::step_fixed`): the difference is the
/// frame's cost.
#[divan::bench]
fn remus_step_whole_update(bencher: Bencher) {
    let mut sim = Simulation::new(turn_scenario());
    let mut cursors = hydro_scenario::simulation::Cursors::default();
    bencher.bench_local(|| {
        let (t, vehicle) = (sim.time(), sim.vehicle());
        let member = &sim.members[0];
        let world = sim.app.world_mut();
        hydro_scenario::simulation::apply_inputs(
            world,
            vehicle,
            &member.loaded,
            &mut cursors,
            t,
            |_| {},
        );
        sim.app.update();
        sim.step += 1;
    });
}

/// One evaluation of ν̇ for REMUS (two passes through every effect, the midpoint rule).
#[divan::bench]
fn remus_model_acceleration(bencher: Bencher) {
    let loaded = turn_scenario();
    let effects = all_effects();
    let list: Vec<&dyn Effect> = effects.iter().map(|e| e.as_ref()).collect();
    let state = VehicleState::new(
        Vector3::new(0.0, 0.0, 50.0),
        rzyx(0.05, -0.1, 1.0),
        Vector6::new(1.4, 0.05, -0.1, 0.02, -0.01, -0.1),
    );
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
    bencher.bench_local(|| black_box(dynamics.midpoint_step(black_box(&state), 0.01)));
}

/// The pure model's evaluation with the effects of the constant-thrust model only (restoring,
/// coefficients, the thrusters' forces): the cost of the other effects is the difference to
/// `remus_model_acceleration`.
#[divan::bench]
fn remus_model_acceleration_three_effects(bencher: Bencher) {
    use bevy_hydrodynamics::model::effects::{ActuatorForces, CoefficientModel, Restoring};
    let loaded = turn_scenario();
    let thrusters = ActuatorForces { kind: "thruster" };
    let list: [&dyn Effect; 3] = [&Restoring, &CoefficientModel, &thrusters];
    let state = VehicleState::new(
        Vector3::new(0.0, 0.0, 50.0),
        rzyx(0.05, -0.1, 1.0),
        Vector6::new(1.4, 0.05, -0.1, 0.02, -0.01, -0.1),
    );
    let env = Environment::default();
    let acting = [25.0, 0.17, 0.0];
    let dynamics = Dynamics {
        vehicle: &loaded.vehicle,
        effects: &list,
        actuation: Actuation::new(&loaded.vehicle, &acting, &env),
        environment: &env,
        tau_external: Vector6::zeros(),
    };
    bencher.bench_local(|| black_box(dynamics.midpoint_step(black_box(&state), 0.01)));
}

//! The Bevy + Rapier path against the same equations integrated by the model alone (no Bevy,
//! same dt, Rapier's substeps): REMUS with a 10° rudder for 120 s.

mod common;

use bevy_hydrodynamics::model::integrator::{self, RigidState};
use bevy_hydrodynamics::model::{Effect, all_effects};
use bevy_rapier3d::rapier::dynamics::IntegrationParameters;
use hydro_headless::run::Simulation;

#[test]
fn remus_turn_matches_the_model_alone() {
    let loaded = common::scenario("remus_turn_10.ron", &[]);
    let s = loaded.scenario.clone();
    let model = loaded.vehicle.clone();
    let init = s.initial_state();
    let mut pure = RigidState::from_origin(&model, init.position, init.attitude, &init.nu);
    let effects = all_effects();
    let list: Vec<&dyn Effect> = effects.iter().map(|e| e.as_ref()).collect();
    let substeps = IntegrationParameters::default().num_solver_iterations;
    let dt = s.dt as f32 as f64; // Rapier's step is an f32
    let mut actuators = loaded.initial_actuators.clone();
    let schedule = loaded.schedule.clone();
    let mut sim = Simulation::new(loaded);
    let (mut distance, mut worst, mut last) = (0.0, 0.0f64, init.position);
    while sim.step < s.steps() {
        let commands = schedule.at(sim.time()).to_vec();
        assert!(sim.step().is_none(), "diverged");
        integrator::step(
            &model,
            &list,
            &mut pure,
            &mut actuators,
            &commands,
            &s.environment,
            dt,
            substeps,
        );
        let p = pure.origin(&model);
        distance += (p - last).norm();
        last = p;
        let row = sim.row();
        let bevy = nalgebra::Vector3::new(row.eta[0], row.eta[1], row.eta[2]);
        worst = worst.max((bevy - p).norm());
    }
    println!(
        "distance run {distance:.3} m, largest position difference {worst:.3e} m ({:.2e} of the distance)",
        worst / distance
    );
    assert!(distance > 50.0, "the vehicle really moved: {distance} m");
    assert!(
        worst <= 1e-3 * distance,
        "position difference {worst} m over {distance} m"
    );
}

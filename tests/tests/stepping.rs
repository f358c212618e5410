//! One `app.update()` of the headless app is exactly one fixed step.

mod common;

use bevy_hydrodynamics::HydroStepCount;
use hydro_headless::run::Simulation;

#[test]
fn each_update_is_exactly_one_fixed_step() {
    let mut sim = Simulation::new(common::scenario("remus_straight.ron", &[]));
    assert_eq!(
        sim.app.world().resource::<HydroStepCount>().0,
        0,
        "start-up runs no step"
    );
    for n in 1..=25 {
        sim.step();
        assert_eq!(sim.app.world().resource::<HydroStepCount>().0, n);
    }
    let row = sim.row();
    assert!((row.t - 0.25).abs() < 1e-12);
    // 25 steps at ~1.5 m/s: about 0.375 m travelled
    assert!((row.eta[0] - 0.375).abs() < 0.01, "x = {}", row.eta[0]);
}

//! One `app.update()` of the headless app is exactly one fixed step.

mod common;

use bevy_hydrodynamics::HydroStepCount;
use hydro_scenario::simulation::Simulation;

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

/// The runner's step (`app::step_fixed`: the fixed schedule alone) and a whole
/// `app.update()` give the same bits: a turn, a mission flown by the autopilot, the sensors
/// with their noise, the ROV's allocation.
#[test]
fn the_fixed_schedule_alone_steps_like_a_whole_update() {
    use hydro_scenario::simulation::{Cursors, apply_inputs};
    for file in [
        "remus_turn_10.ron",
        "remus_mission.ron",
        "remus_sensor_suite.ron",
        "rov_station_keeping.ron",
    ] {
        let mut fast = Simulation::new(common::scenario(file, &[]));
        let mut whole = Simulation::new(common::scenario(file, &[]));
        let mut cursors = Cursors::default();
        for k in 1..=400u64 {
            fast.step();
            let t = whole.time();
            let vehicle = whole.vehicle();
            apply_inputs(
                whole.app.world_mut(),
                vehicle,
                &whole.members[0].loaded,
                &mut cursors,
                t,
                |_| {},
            );
            whole.app.update();
            whole.step += 1;
            assert_eq!(
                fast.row().csv_line(),
                whole.row().csv_line(),
                "{file}: step {k}"
            );
        }
    }
}

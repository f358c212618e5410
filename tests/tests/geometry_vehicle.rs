//! REMUS described by its geometry alone runs the turn scenario through the whole stack.

mod common;

use hydro_headless::run::run_with;

#[test]
fn remus_from_geometry_runs_the_turn() {
    let coefficients =
        run_with(common::scenario("remus_turn_10.ron", &[]), |_| Ok(())).expect("run");
    let loaded = common::scenario(
        "remus_turn_10.ron",
        &["vehicle=../vehicles/remus100_geometry.ron"],
    );
    assert!(loaded.vehicle.geometry.is_some());
    let geometry = run_with(loaded, |_| Ok(())).expect("run");
    println!(
        "coefficient table: D = {:?} m, u = {:.3} m/s; geometry: D = {:?} m, u = {:.3} m/s",
        coefficients.turning_diameter,
        coefficients.steady_u,
        geometry.turning_diameter,
        geometry.steady_u
    );
    assert!(geometry.diverged.is_none(), "{:?}", geometry.diverged);
    assert_eq!(geometry.steps, 12_000);
    assert!(geometry.steady_yaw_rate < 0.0, "+δr turns to port");
    assert!(
        geometry
            .turning_diameter
            .is_some_and(|d| d > 1.0 && d < 100.0),
        "{:?}",
        geometry.turning_diameter
    );
}

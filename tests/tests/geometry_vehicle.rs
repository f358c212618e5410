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

#[test]
fn the_hybrid_auv_from_its_geometry_runs_straight() {
    let loaded = common::scenario(
        "remus_straight_neutral.ron",
        &[
            "vehicle=../vehicles/hybrid_auv.ron",
            "vehicle_overrides=[]",
            "duration=30",
        ],
    );
    let g = loaded.vehicle.geometry.clone().expect("a geometry vehicle");
    // the seeds' dimensions: 0.214 m diameter; 1.81 m long as assumed in the file
    assert!((g.diameter - 0.214).abs() < 1e-12 && (g.length - 1.81).abs() < 1e-12);
    // neutral as written: B = ρ g ∇ of the modelled hull, to the file's 5 digits
    let b = 1025.0 * 9.81 * g.volume;
    assert!(
        (b - loaded.vehicle.spec.buoyancy.force).abs() < 1e-3 * b,
        "B {b} vs file {}",
        loaded.vehicle.spec.buoyancy.force
    );
    let summary = run_with(loaded, |_| Ok(())).expect("run");
    println!(
        "hybrid AUV, 3 N thrust: u = {:.3} m/s, r = {:.4} deg/s, depth change {:.3} m",
        summary.steady_u, summary.steady_yaw_rate_deg, summary.final_depth_change
    );
    assert!(summary.diverged.is_none());
    // a symmetric vehicle with no propeller torque does not turn
    assert!(
        summary.steady_yaw_rate.abs() < 1e-6,
        "yaw rate {}",
        summary.steady_yaw_rate
    );
    assert!(
        summary.steady_u > 0.5 && summary.steady_u < 2.0,
        "u = {}",
        summary.steady_u
    );
}

//! Vehicles described by their geometry alone run through the whole stack: REMUS turning (its
//! diameter checked against the track's own kinematics, beside the coefficient table's), and the
//! hybrid AUV running straight at the speed its own drag and thrust give in closed form.

mod common;

use bevy_hydrodynamics::model::Hydrodynamics;
use hydro_scenario::record::{Row, Summary};
use hydro_scenario::run::run_with;

/// A run's summary and every state.
fn run_rows(loaded: hydro_scenario::scenario::LoadedScenario) -> (Summary, Vec<Row>) {
    let mut rows = vec![];
    let summary = run_with(loaded, |row| {
        rows.push(row.clone());
        Ok(())
    })
    .expect("run");
    (summary, rows)
}

/// Diameter of the last half's track from its kinematics: 2 × horizontal distance / heading
/// change (a steady turn), independent of the summary's circle fit.
fn kinematic_diameter(rows: &[Row]) -> f64 {
    let half = &rows[rows.len() / 2..];
    let (mut track, mut turn) = (0.0, 0.0);
    for w in half.windows(2) {
        track += (w[1].eta[0] - w[0].eta[0]).hypot(w[1].eta[1] - w[0].eta[1]);
        let pi = std::f64::consts::PI;
        turn += (w[1].eta[5] - w[0].eta[5] + pi).rem_euclid(2.0 * pi) - pi;
    }
    2.0 * track / turn.abs()
}

#[test]
fn remus_from_geometry_runs_the_turn() {
    let (table, table_rows) = run_rows(common::scenario("remus_turn_10.ron", &[]));
    let loaded = common::scenario(
        "remus_turn_10.ron",
        &["vehicle=../vehicles/remus100_geometry.ron"],
    );
    assert!(loaded.vehicle.geometry.is_some());
    let (geometry, rows) = run_rows(loaded);
    println!(
        "coefficient table: D = {:?} m (track {:.3} m), u = {:.3} m/s; geometry: D = {:?} m (track {:.3} m), u = {:.3} m/s",
        table.turning_diameter,
        kinematic_diameter(&table_rows),
        table.steady_u,
        geometry.turning_diameter,
        kinematic_diameter(&rows),
        geometry.steady_u
    );
    assert!(geometry.diverged.is_none(), "{:?}", geometry.diverged);
    assert_eq!(geometry.steps, 12_000);
    assert!(geometry.steady_yaw_rate < 0.0, "+δr turns to port");
    // both settle into a steady turn: the fitted circle is the track's
    for (name, summary, rows) in [
        ("table", &table, &table_rows),
        ("geometry", &geometry, &rows),
    ] {
        let d = summary.turning_diameter.expect("turning");
        let k = kinematic_diameter(rows);
        assert!(
            (d - k).abs() < 0.01 * k,
            "{name}: fitted D = {d} m, track kinematics {k} m"
        );
    }
}

#[test]
fn the_hybrid_auv_from_its_geometry_runs_straight_at_its_closed_form_speed() {
    let loaded = common::scenario(
        "remus_straight_neutral.ron",
        &[
            "vehicle=../vehicles/hybrid_auv.ron",
            "vehicle_overrides=[]",
            "duration=30",
            // the water its figures are for (B = W there)
            "environment.density=1025",
            // CG on the axis: with it 1 cm low, slowing from 1.5 m/s (m z_g u̇) rocks it in
            // pitch and heave by 10⁻³ rad/s, which costs the surge 2·10⁻⁵ of its speed
            "vehicle.rigid_body.r_g=[0,0,0]",
        ],
    );
    let g = loaded.vehicle.geometry.clone().expect("a geometry vehicle");
    // the seeds' dimensions: 0.214 m diameter; 1.81 m long as assumed in the file
    assert!((g.diameter - 0.214).abs() < 1e-12 && (g.length - 1.81).abs() < 1e-12);
    // neutral as written: B = ρ g ∇ of the modelled hull, to the file's 5 digits (605.55 N)
    let b = 1025.0 * 9.81 * g.volume;
    let file_b = loaded.vehicle.spec.buoyancy.force;
    assert!((b - file_b).abs() <= 0.005, "B {b} N vs file {file_b} N");
    // W = B to the last bit for a pure surge (the file's B is 1.7 mN short of m g)
    let mut loaded = loaded;
    let mut spec = loaded.vehicle.spec.clone();
    spec.buoyancy.force = spec.rigid_body.mass * 9.81;
    loaded.vehicle =
        std::sync::Arc::new(bevy_hydrodynamics::model::VehicleModel::new(spec).expect("valid"));
    // pure surge: (m − X_u̇) u̇ = T − D u², D = |X_u|u|| + the four fins' zero-lift drag
    let v = loaded.vehicle.clone();
    let Hydrodynamics::Surfaces(s) = &v.hydrodynamics else {
        panic!("run-time geometry model")
    };
    let fin_drag: f64 = s
        .fins
        .iter()
        .map(|f| 0.5 * s.density * f.area * f.zero_lift_drag)
        .sum();
    let drag = -s.axial_drag + fin_drag;
    let mass = v.mass() + s.m_a[(0, 0)];
    // the propeller at its 25 rev/s in the scenario, 3 N in this water
    let thrust = v.actuators.actuators[0]
        .as_thruster()
        .expect("a propeller")
        .thrust(25.0, 0.0, 1025.0);
    assert!((thrust - 3.0).abs() < 1e-12);
    let big_u = (thrust / drag).sqrt();
    let u0 = loaded.scenario.initial.velocity[0];
    // from above U: u(t) = U coth(D U t/M + atanh(U/u0))
    let u_at = |t: f64| big_u / (drag * big_u * t / mass + (big_u / u0).atanh()).tanh();
    let (summary, rows) = run_rows(loaded);
    assert!(summary.diverged.is_none());
    let mut worst = 0.0f64;
    for row in &rows {
        worst = worst.max((row.nu[0] - u_at(row.t)).abs() / u_at(row.t));
    }
    let half = &rows[rows.len() / 2..];
    let steady = half.iter().map(|r| u_at(r.t)).sum::<f64>() / half.len() as f64;
    println!(
        "hybrid AUV, 3 N thrust: u = {:.6} m/s, closed form {steady:.6} m/s (U = {big_u:.6} m/s); worst relative error along the run {worst:e}; r = {:e} rad/s",
        summary.steady_u, summary.steady_yaw_rate
    );
    // a symmetric vehicle with no propeller torque does not turn
    assert!(
        summary.steady_yaw_rate.abs() < 1e-9,
        "yaw rate {}",
        summary.steady_yaw_rate
    );
    assert!(worst < 1e-5, "u(t) off the closed form by {worst:e}");
    assert!(
        (summary.steady_u - steady).abs() < 1e-5 * steady,
        "steady u {} vs {steady}",
        summary.steady_u
    );
}

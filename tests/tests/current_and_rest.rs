//! A neutral vehicle at rest stays put; in a uniform current it ends up drifting with the water.

mod common;

use hydro_scenario::simulation::Simulation;

#[test]
fn a_neutral_vehicle_at_rest_stays_put() {
    let mut sim = Simulation::new(common::custom(
        common::sphere(0.5),
        common::at([0.0, 0.0, 20.0], [0.0; 6]),
        vec![],
        100.0,
        0.01,
    ));
    while sim.step < 10_000 {
        assert!(sim.step().is_none());
    }
    let row = sim.row();
    let moved = ((row.eta[0]).powi(2) + row.eta[1].powi(2) + (row.eta[2] - 20.0).powi(2)).sqrt();
    assert!(moved < 1e-5, "moved {moved} m in 100 s");
    assert!(row.nu.norm() < 1e-7, "ν = {}", row.nu);
}

#[test]
fn a_damped_body_in_a_current_drifts_with_the_water() {
    let mut loaded = common::custom(
        common::coupled_neutral(),
        common::at([0.0, 0.0, 20.0], [0.0; 6]),
        vec![],
        300.0,
        0.01,
    );
    loaded.scenario.environment.current = [0.3, -0.2, 0.0];
    let mut sim = Simulation::new(loaded);
    while sim.step < 30_000 {
        assert!(sim.step().is_none());
    }
    // earth-frame velocity of the body origin from ν and the attitude
    let row = sim.row();
    let att = bevy_hydrodynamics::model::math::rzyx(row.eta[3], row.eta[4], row.eta[5]);
    let v_earth = att * row.nu.fixed_rows::<3>(0).into_owned();
    let err = (v_earth - nalgebra::Vector3::new(0.3, -0.2, 0.0)).norm();
    // Rapier's f32 velocity stops changing once a substep's increment h·|a| falls below half
    // an ulp of |v|: with the slowest time constant τ = (m + X_u̇)/d = 42 kg / 2 kg/s = 21 s and
    // h = dt/4 that leaves a floor of τ·2⁻²⁴·|v_c|/h ≈ 1.8·10⁻⁴ m/s (measured: 1.0·10⁻⁴).
    eprintln!("earth velocity error after 300 s: {err:e} m/s");
    assert!(
        err < 1e-3,
        "earth velocity {v_earth} vs current (0.3, −0.2, 0)"
    );
}

/// Without gravity nothing weighs or floats: sphere.ron, neutral in the sea, stays where it is
/// through Bevy and Rapier (its file's B alone pushed it up by 42.3 N).
#[test]
fn without_gravity_a_neutral_sphere_stays_put() {
    let mut loaded = common::custom(
        common::vehicle("sphere.ron", &[]),
        common::at([0.0, 0.0, 20.0], [0.0; 6]),
        vec![],
        10.0,
        0.01,
    );
    loaded.scenario.environment.gravity = 0.0;
    let mut sim = Simulation::new(loaded);
    while sim.step < 1000 {
        assert!(sim.step().is_none());
    }
    let row = sim.row();
    assert!(
        (row.eta[2] - 20.0).abs() < 1e-12 && row.nu.norm() == 0.0,
        "η = {}, ν = {}",
        row.eta,
        row.nu
    );
}

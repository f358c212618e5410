//! A uniform, constant current is a Galilean change of frame: a vehicle in it moves relative to
//! the water exactly as it moves in still water, its earth track being the still-water track
//! plus v_c t. For a rotating body that takes the current's apparent acceleration in body axes,
//! ν̇_c = −ω × v_c, through M_A (Fossen 2011 eq. 10.1 and Property 10.1); dropping it or
//! flipping its sign would push a turning REMUS sideways by M_A ω v_c ≈ 35.5·0.2·0.4 ≈ 3 N.

mod common;

use bevy_hydrodynamics::model::math::rzyx;
use hydro_scenario::simulation::Simulation;
use nalgebra::Vector3;

/// Largest difference in position (m, relative to the drifting water) and in ν_r over 30 s of a
/// turning, pitching run in the current `current` against the same run in still water, at step
/// `dt` \[s\]. Measured at dt = 0.01 s: ν_r to 4·10⁻⁵ (coefficients) and 2·10⁻⁵ (geometry),
/// second order in dt (1.2·10⁻⁵ at dt = 0.005 s); positions to 1–7 mm over 50 m, the f32 floor of
/// two tracks 15 m apart. With the current taken at the step's start attitude the ν_r error was
/// first order, 6.8·10⁻⁴ and 3.6·10⁻⁴.
fn drift_vs_still(vehicle: &str, current: [f64; 3], dt: f64) -> (f64, f64, f64) {
    let overrides = [
        &*format!("vehicle={vehicle}"),
        "duration=30",
        &*format!("dt={dt}"),
        "initial.velocity=[1.4,0.1,-0.05,0.05,0.1,-0.2]",
    ];
    let still = common::scenario("remus_turn_20_neutral.ron", &overrides);
    let mut moving = common::scenario("remus_turn_20_neutral.ron", &overrides);
    moving.scenario.environment.current = current;
    // the same motion relative to the water: ν = ν_r + Rᵀ v_c at the start
    let init = moving.scenario.initial_state();
    let v_c = Vector3::from(current);
    let nu_c = init.attitude.inverse_transform_vector(&v_c);
    for i in 0..3 {
        moving.scenario.initial.velocity[i] += nu_c[i];
    }
    let (mut a, mut b) = (Simulation::new(still), Simulation::new(moving));
    let (mut dx, mut dnu, mut travelled) = (0.0f64, 0.0f64, 0.0f64);
    let steps = a.scenario.steps();
    while a.step < steps {
        assert!(a.step().is_none() && b.step().is_none());
        let (ra, rb) = (a.row(), b.row());
        let t = ra.t;
        let pa = Vector3::new(ra.eta[0], ra.eta[1], ra.eta[2]);
        let pb = Vector3::new(rb.eta[0], rb.eta[1], rb.eta[2]) - v_c * t;
        dx = dx.max((pa - pb).norm());
        let att = rzyx(rb.eta[3], rb.eta[4], rb.eta[5]);
        let nu_r_b = rb.nu.fixed_rows::<3>(0) - att.inverse_transform_vector(&v_c);
        dnu = dnu.max((ra.nu.fixed_rows::<3>(0) - nu_r_b).norm());
        dnu = dnu.max((ra.nu.fixed_rows::<3>(3) - rb.nu.fixed_rows::<3>(3)).norm());
        travelled = travelled.max(pa.norm());
    }
    (dx, dnu, travelled)
}

#[test]
fn a_coefficient_vehicle_in_a_current_moves_as_in_still_water() {
    let (dx, dnu, run) = drift_vs_still("../vehicles/remus100.ron", [0.4, -0.3, 0.05], 0.01);
    println!(
        "coefficient REMUS: largest difference {dx:e} m in position, {dnu:e} in ν_r over {run:.1} m"
    );
    assert!(dx < 1e-2 && dnu < 1e-4, "{dx} m, {dnu}");
}

#[test]
fn a_geometry_vehicle_in_a_current_moves_as_in_still_water() {
    let (dx, dnu, run) =
        drift_vs_still("../vehicles/remus100_geometry.ron", [0.4, -0.3, 0.05], 0.01);
    println!(
        "geometry REMUS: largest difference {dx:e} m in position, {dnu:e} in ν_r over {run:.1} m"
    );
    assert!(dx < 1e-2 && dnu < 1e-4, "{dx} m, {dnu}");
}

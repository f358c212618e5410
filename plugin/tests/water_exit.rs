//! Crossing the free surface: the added mass taken up on entry takes its momentum from the
//! body (von Kármán 1929), and on exit the entrained water stays behind: no crossing makes
//! energy. A sphere with g = 0, B = 0 and no damping crosses the surface at 1 m/s.

use std::path::Path;

use bevy_hydrodynamics::files::{load_vehicle, vehicle_from_str};
use bevy_hydrodynamics::model::VehicleState;
use bevy_hydrodynamics::model::dynamics::Actuation;
use bevy_hydrodynamics::model::integrator;
use bevy_hydrodynamics::model::math::rzyx;
use bevy_hydrodynamics::model::{
    ActuatorState, BodyState, Dynamics, Effect, Environment, VehicleModel, all_effects,
};
use nalgebra::{UnitQuaternion, Vector3, Vector6};
use proptest::prelude::*;

/// ρ of the sphere's water \[kg/m³\] and its radius \[m\].
const RHO: f64 = 1030.0;
const RADIUS: f64 = 0.2;

/// A solid sphere as dense as the water, M_A = ½ρV on the translational diagonal (Lamb), no
/// damping and no buoyancy: with g = 0 nothing but the waterline acts on it.
fn sphere() -> VehicleModel {
    let volume = 4.0 / 3.0 * std::f64::consts::PI * RADIUS.powi(3);
    let (m, a) = (RHO * volume, 0.5 * RHO * volume);
    let i = 0.4 * m * RADIUS * RADIUS;
    let text = format!(
        "Vehicle(name: \"sphere\", rigid_body: (mass: {m}, r_g: (0, 0, 0), inertia: ({i}, {i}, {i})),
         buoyancy: (force: 0.0, r_b: (0, 0, 0)),
         hydrodynamics: Physical(added_mass: [({a}, 0, 0, 0, 0, 0), (0, {a}, 0, 0, 0, 0), (0, 0, {a}, 0, 0, 0),
             (0, 0, 0, 0, 0, 0), (0, 0, 0, 0, 0, 0), (0, 0, 0, 0, 0, 0)]),
         hull: (length: {d}, diameter: {d}))",
        d = 2.0 * RADIUS
    );
    vehicle_from_str(Path::new("<sphere>"), &text, &[]).unwrap_or_else(|e| panic!("{e}"))
}

fn weightless() -> Environment {
    Environment {
        gravity: 0.0,
        ..Environment::default()
    }
}

/// Heave speed w \[m/s\] and the largest rise of ½νᵀ(M_RB + f M_A)ν \[J\] over a straight vertical
/// run from depth `z0` \[m\] at heave speed `w0` until the centre is at `z1`.
fn cross(z0: f64, w0: f64, z1: f64) -> (f64, f64) {
    let v = sphere();
    let env = weightless();
    let effects = all_effects();
    let list: Vec<&dyn Effect> = effects.iter().map(|e| e.as_ref()).collect();
    let nu = Vector6::new(0.0, 0.0, w0, 0.0, 0.0, 0.0);
    let mut s = VehicleState::new(Vector3::new(0.0, 0.0, z0), rzyx(0.0, 0.0, 0.0), nu);
    let energy = |s: &VehicleState| {
        let nu = s.nu;
        let f = v.slices.submersion(&s.attitude, s.position.z, 0.0).fraction;
        0.5 * nu.dot(&((v.m_rb + f * v.m_a) * nu))
    };
    let (mut last, mut rise) = (energy(&s), 0.0f64);
    while (s.position.z - z1) * (z0 - z1) > 0.0 {
        integrator::step(
            &v,
            &list,
            &mut s,
            &mut ActuatorState::default(),
            &[],
            &env,
            1e-4,
        );
        let e = energy(&s);
        rise = rise.max(e - last);
        last = e;
    }
    (s.nu[2], rise)
}

/// Rising through the surface at 1 m/s, the sphere leaves at 1 m/s: the water it carried stays
/// behind (the conservative Lagrangian gave √(1 + a/m) = 1.2247 m/s).
#[test]
fn a_sphere_leaving_the_water_is_no_faster_than_it_came() {
    let (w_exit, rise) = cross(1.0, -1.0, -1.0);
    println!(
        "exit: 1.0 m/s in, {} m/s out; largest energy rise {rise:e} J",
        -w_exit
    );
    assert!(-w_exit <= 1.0 + 1e-9, "left at {} m/s", -w_exit);
    assert!((-w_exit - 1.0).abs() < 1e-9, "nothing acts while it leaves");
    assert!(rise <= 1e-12, "energy rose by {rise} J in a step");
}

/// Falling into the water at 1 m/s, the body shares its momentum with the added mass it takes
/// up: m w0 = (m + a) w1, w1 = 1/1.5 m/s for a/m = ½ (von Kármán's impact model).
#[test]
fn a_sphere_entering_the_water_shares_its_momentum_with_the_added_mass() {
    let (w_in, rise) = cross(-1.0, 1.0, 1.0);
    println!("entry: 1.0 m/s in, {w_in} m/s once under; largest energy rise {rise:e} J");
    assert!(
        (w_in - 1.0 / 1.5).abs() < 1e-4,
        "w = {w_in} m/s, momentum gives {}",
        1.0 / 1.5
    );
    assert!(rise <= 1e-12, "energy rose by {rise} J in a step");
}

fn remus() -> VehicleModel {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/vehicles/remus100.ron");
    load_vehicle(&path, &[]).unwrap_or_else(|e| panic!("{e}"))
}

proptest! {
    /// With no effect but the waterline and no current, dE/dt = −½ |ḟ| νᵀM_Aν for
    /// E = ½νᵀ(M_RB + f M_A)ν: entry is inelastic, exit leaves the water's energy behind, and
    /// no motion across the surface makes energy.
    #[test]
    fn crossing_the_surface_never_makes_energy(
        nu in proptest::array::uniform6(-2.0f64..2.0).prop_map(Vector6::from),
        depth in -0.08f64..0.08,
        phi in -1.0f64..1.0,
        theta in -1.2f64..1.2,
    ) {
        let v = remus();
        let attitude: UnitQuaternion<f64> = rzyx(phi, theta, 0.4);
        let env = Environment::default();
        let dynamics = Dynamics { vehicle: &v, effects: &[], actuation: Actuation::default(), environment: &env, tau_external: Vector6::zeros() };
        let f = v.slices.submersion(&attitude, depth, 0.0).fraction;
        prop_assume!(f > 0.0 && f < 1.0);
        let nu_dot = dynamics.acceleration(&BodyState { attitude, depth, nu });
        let f_dot = v.slices.fraction_gradient(&attitude, depth, 0.0).dot(&nu);
        let m = v.m_rb + f * v.m_a;
        let kinetic = nu.dot(&(v.m_a * nu));
        let de_dt = nu.dot(&(m * nu_dot)) + 0.5 * f_dot * kinetic;
        let expected = -0.5 * f_dot.abs() * kinetic;
        prop_assert!((de_dt - expected).abs() <= 1e-9 * (1.0 + kinetic * f_dot.abs()), "dE/dt = {de_dt}, −½|ḟ|νᵀM_Aν = {expected}");
        prop_assert!(de_dt <= 1e-9 * (1.0 + kinetic));
    }
}

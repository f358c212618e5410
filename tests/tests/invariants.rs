//! Invariants that hold for every state: the Coriolis terms do no work, damping only dissipates,
//! and the solve conserves the energy balance `d/dt ½νᵀMν = νᵀ τ_dissipative`.

mod common;

use bevy_hydrodynamics::model::coriolis::{c_a, c_rb, file_c_rb_times};
use bevy_hydrodynamics::model::damping::damping_force;
use bevy_hydrodynamics::model::dynamics::Actuation;
use bevy_hydrodynamics::model::effects::{AddedMassCoriolis, Damping};
use bevy_hydrodynamics::model::math::is_symmetric;
use bevy_hydrodynamics::model::math::rzyx;
use bevy_hydrodynamics::model::vehicle::rigid_body_mass_matrix;
use bevy_hydrodynamics::model::{BodyState, Dynamics, Effect, Environment, Hydrodynamics};
use nalgebra::Vector6;
use proptest::prelude::*;

fn vec6() -> impl Strategy<Value = Vector6<f64>> {
    proptest::array::uniform6(-3.0f64..3.0).prop_map(Vector6::from)
}

/// A file's M_RB is symmetric to the bit (the step takes C_RB(ν)ν of it without symmetrizing:
/// `coriolis::file_c_rb_times`), for every shipped vehicle.
#[test]
fn every_shipped_vehicles_rigid_body_mass_matrix_is_exactly_symmetric() {
    let files = std::fs::read_dir(common::assets().join("vehicles")).expect("vehicles");
    let mut seen = 0;
    for entry in files {
        let name = entry
            .expect("entry")
            .file_name()
            .to_string_lossy()
            .to_string();
        let v = common::vehicle(&name, &[]);
        assert!(is_symmetric(&v.m_rb), "{name}: {}", v.m_rb);
        seen += 1;
    }
    assert!(seen >= 9, "{seen} vehicles");
}

proptest! {
    /// ... and for any rigid body: mass, centre of gravity and a symmetric inertia about the
    /// origin with products of inertia.
    #[test]
    fn a_rigid_body_mass_matrix_is_exactly_symmetric(
        mass in 0.1f64..1e4,
        r_g in proptest::array::uniform3(-1.0f64..1.0),
        i in proptest::array::uniform6(-50.0f64..50.0),
    ) {
        let inertia = nalgebra::Matrix3::new(i[0], -i[3], -i[4], -i[3], i[1], -i[5], -i[4], -i[5], i[2]);
        let m = rigid_body_mass_matrix(mass, &nalgebra::Vector3::from(r_g), &inertia);
        prop_assert!(is_symmetric(&m), "{}", m);
    }

    /// The step's vector form does no work either, and it is the matrix's to the bit.
    #[test]
    fn c_rb_times_nu_does_no_work_and_is_the_matrix_product(nu in vec6()) {
        let v = common::coupled();
        let fast = file_c_rb_times(&v.m_rb, &nu);
        prop_assert_eq!(fast, c_rb(&v.m_rb, &nu) * nu);
        let power = nu.dot(&fast);
        prop_assert!(power.abs() < 1e-10 * (1.0 + nu.norm_squared()), "νᵀC_RBν = {}", power);
    }

    #[test]
    fn c_rb_does_no_work(nu in vec6()) {
        let v = common::coupled();
        let power = nu.dot(&(c_rb(&v.m_rb, &nu) * nu));
        prop_assert!(power.abs() < 1e-10 * (1.0 + nu.norm_squared()), "νᵀC_RBν = {power}");
    }

    #[test]
    fn c_a_does_no_work(nu in vec6()) {
        let v = common::coupled();
        let power = nu.dot(&(c_a(&v.m_a, &nu) * nu));
        prop_assert!(power.abs() < 1e-10 * (1.0 + nu.norm_squared()), "νᵀC_Aν = {power}");
    }

    #[test]
    fn damping_only_dissipates(nu in vec6(), lin in proptest::array::uniform6(0.0f64..50.0), quad in proptest::array::uniform6(0.0f64..200.0)) {
        let power = nu.dot(&damping_force(&lin, &quad, &nu));
        prop_assert!(power <= 0.0, "damping power {power} > 0");
    }

    /// A geometry vehicle's hull drag opposes the flow at every Reynolds number, from the
    /// CyberSeal's creeping sideslip to a sprint (its low-Re terms included,
    /// `model::geometry::reynolds`).
    #[test]
    fn hull_drag_only_dissipates_at_every_speed(nu in vec6(), exponent in -5.0f64..0.5, nu_water in 0.3e-6f64..1.8e-6) {
        let scaled = nu * 10f64.powf(exponent);
        for file in ["cyberseal.ron", "hybrid_auv.ron"] {
            let v = common::vehicle(file, &[]);
            let Hydrodynamics::Surfaces(s) = &v.hydrodynamics else { unreachable!() };
            let power = scaled.dot(&s.hull_drag(&scaled, nu_water));
            prop_assert!(power <= 0.0, "{file}: hull drag power {power} > 0 at ν = {scaled}");
        }
    }

    /// With no current and no restoring forces, the rate of change of the kinetic energy of body
    /// plus fluid equals the damping power alone: C_RB and C_A exchange energy, never make it.
    #[test]
    fn energy_changes_only_by_damping(nu in vec6(), phi in -1.0f64..1.0, theta in -1.0f64..1.0) {
        let v = common::coupled();
        let Hydrodynamics::Physical(p) = &v.spec.hydrodynamics else { unreachable!() };
        let effects: [&dyn Effect; 2] = [&AddedMassCoriolis, &Damping];
        let state = BodyState { attitude: rzyx(phi, theta, 0.3), depth: 5.0, nu };
        let env = Environment::default();
        let dynamics = Dynamics { vehicle: &v, effects: &effects, actuation: Actuation::default(), environment: &env, tau_external: Vector6::zeros() };
        let nu_dot = dynamics.acceleration(&state);
        let de_dt = nu.dot(&((v.m_rb + v.m_a) * nu_dot));
        let damping_power = nu.dot(&damping_force(&p.linear_damping, &p.quadratic_damping, &nu));
        prop_assert!((de_dt - damping_power).abs() < 1e-9 * (1.0 + damping_power.abs()), "dE/dt {de_dt} vs damping power {damping_power}");
        prop_assert!(de_dt <= 1e-12);
    }
}

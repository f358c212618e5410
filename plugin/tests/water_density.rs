//! The water's density and gravity: buoyancy is the displaced volume's weight in the water the
//! vehicle is in, and the hydrodynamic forces and added mass scale with ρ relative to the
//! density the file gives them at.

use std::path::Path;

use bevy_hydrodynamics::files::load_vehicle;
use bevy_hydrodynamics::model::VehicleState;
use bevy_hydrodynamics::model::dynamics::Actuation;
use bevy_hydrodynamics::model::integrator;
use bevy_hydrodynamics::model::math::rzyx;
use bevy_hydrodynamics::model::{
    ActuatorState, BodyState, Dynamics, Effect, Environment, VehicleModel, all_effects,
};
use nalgebra::{Vector3, Vector6};

fn vehicle(file: &str, overrides: &[&str]) -> VehicleModel {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../assets/vehicles")
        .join(file);
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    load_vehicle(&path, &o).unwrap_or_else(|e| panic!("{e}"))
}

fn nu_dot(v: &VehicleModel, env: &Environment, nu: Vector6<f64>) -> Vector6<f64> {
    let effects = all_effects();
    let list: Vec<&dyn Effect> = effects.iter().map(|e| e.as_ref()).collect();
    let dynamics = Dynamics {
        vehicle: v,
        effects: &list,
        actuation: Actuation::default(),
        environment: env,
        tau_external: Vector6::zeros(),
    };
    dynamics.acceleration(&BodyState {
        attitude: rzyx(0.0, 0.0, 0.0),
        depth: 5.0,
        nu,
    })
}

/// sphere.ron (neutral in sea water, ρ = 1030 kg/m³) with no gravity: no weight and no
/// buoyancy, so at rest it stays at rest (B from the file pushed it up by 42.3 N).
#[test]
fn without_gravity_a_neutral_sphere_stays_at_rest() {
    let v = vehicle("sphere.ron", &[]);
    let env = Environment {
        gravity: 0.0,
        ..Environment::default()
    };
    let a = nu_dot(&v, &env, Vector6::zeros());
    assert!(a.norm() == 0.0, "ν̇ = {a}");
}

/// In fresh water (ρ = 1000 kg/m³) the sea-water-neutral sphere weighs (1030 − 1000)·g·V more
/// than it floats, and accelerates by that over m + ½ρ_fresh V from rest; its drag ½ρC_dA w²
/// scales with ρ too, so it ends sinking at w_t = √(30 g V / (7.604·1000/1030)).
#[test]
fn a_sphere_neutral_in_the_sea_sinks_in_fresh_water_as_its_weight_excess_predicts() {
    let v = vehicle("sphere.ron", &[]);
    let env = Environment {
        density: 1000.0,
        ..Environment::default()
    };
    let volume = 4.0 / 3.0 * std::f64::consts::PI * 0.1f64.powi(3);
    let excess = (1030.0 - 1000.0) * 9.81 * volume;
    let expected = excess / (1030.0 * volume + 0.5 * 1000.0 * volume);
    let a = nu_dot(&v, &env, Vector6::zeros());
    println!("fresh water: ẇ = {} m/s², expected {expected} m/s²", a[2]);
    assert!(
        (a[2] - expected).abs() < 1e-9 * expected,
        "ẇ = {} m/s²",
        a[2]
    );
    assert!(a[0].abs() + a[1].abs() < 1e-15);
    // terminal speed
    let effects = all_effects();
    let list: Vec<&dyn Effect> = effects.iter().map(|e| e.as_ref()).collect();
    let mut s = VehicleState::new(
        Vector3::new(0.0, 0.0, 50.0),
        rzyx(0.0, 0.0, 0.0),
        Vector6::zeros(),
    );
    for _ in 0..6000 {
        integrator::step(
            &v,
            &list,
            &mut s,
            &mut ActuatorState::default(),
            &[],
            &env,
            0.01,
        );
    }
    let w_t = (excess / (7.604225018014095 * 1000.0 / 1030.0)).sqrt();
    let w = s.nu[2];
    println!("terminal: w = {w} m/s, expected {w_t} m/s");
    assert!((w - w_t).abs() < 1e-6 * w_t, "w = {w} m/s after 60 s");
}

/// The coefficient model's forces are ρ times geometry: in water of ρ they are ρ/1030 of the
/// sea-water table's (REMUS's coefficients are Prestero's, for ρ = 1030 kg/m³).
#[test]
fn the_coefficient_model_scales_with_the_density() {
    let v = vehicle("remus100.ron", &["actuators=[]"]);
    let nu = Vector6::new(1.4, 0.1, -0.05, 0.02, 0.03, -0.1);
    let sea = Environment::default();
    let fresh = Environment {
        density: 1000.0,
        ..sea
    };
    let (a_sea, a_fresh) = (
        nu_dot(
            &v,
            &Environment {
                gravity: 0.0,
                ..sea
            },
            nu,
        ),
        nu_dot(
            &v,
            &Environment {
                gravity: 0.0,
                ..fresh
            },
            nu,
        ),
    );
    // M ν̇ = τ_hydro − C_RB ν: with C_RB ν removed, τ_hydro scales by ρ/ρ_ref, M_A too
    let k = 1000.0 / 1030.0;
    let c_rb = bevy_hydrodynamics::model::coriolis::c_rb(&v.m_rb, &nu) * nu;
    let tau_sea = (v.m_rb + v.m_a) * a_sea + c_rb;
    let tau_fresh = (v.m_rb + k * v.m_a) * a_fresh + c_rb;
    let err = (tau_fresh - k * tau_sea).norm() / tau_sea.norm();
    assert!(
        err < 1e-12,
        "τ fresh {tau_fresh} vs {k}·τ sea {}: {err:e}",
        k * tau_sea
    );
}

/// A file may state the density its figures are given at: sphere.ron's B read as fresh-water
/// figures weighs 1030/1000 as much in the sea; a geometry file states it as `water_density`,
/// and a second, different figure is refused with the field named.
#[test]
fn the_reference_density_is_the_files_and_a_conflict_is_refused() {
    let sea = Environment::default();
    let v = vehicle("sphere.ron", &[]);
    assert_eq!(v.reference_density, 1030.0);
    assert_eq!(
        v.buoyancy(&sea),
        v.spec.buoyancy.force,
        "at its own density the file's B, bit for bit"
    );
    let fresh_figures = vehicle("sphere.ron", &["reference_density=1000"]);
    let b = fresh_figures.buoyancy(&sea);
    assert!(
        (b - 1.03 * v.spec.buoyancy.force).abs() < 1e-12 * b,
        "B = {b} N"
    );
    let on_mars = Environment {
        gravity: 3.71,
        ..sea
    };
    assert!((v.buoyancy(&on_mars) - v.spec.buoyancy.force * 3.71 / 9.81).abs() < 1e-12);
    let volume = 4.0 / 3.0 * std::f64::consts::PI * 0.1f64.powi(3);
    assert!(
        (v.displaced_volume() - volume).abs() < 1e-12 * volume,
        "∇ = {} m³",
        v.displaced_volume()
    );
    let hybrid = vehicle("hybrid_auv.ron", &[]);
    assert_eq!(hybrid.reference_density, 1025.0);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/vehicles/hybrid_auv.ron");
    let err = load_vehicle(&path, &["reference_density=1030".into()]).expect_err("two densities");
    let text = err.to_string();
    assert!(
        text.contains("reference_density") && text.contains("water_density"),
        "{text}"
    );
}

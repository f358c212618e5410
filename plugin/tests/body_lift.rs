//! Hoerner's body lift of a geometry vehicle, ahead and astern: it acts at its centre of
//! pressure against the crossflow there, so it never does positive work, and for flow from
//! behind its centre of pressure lies 0.65 l from the tail.

use std::path::Path;

use bevy_hydrodynamics::files::load_vehicle;
use bevy_hydrodynamics::model::geometry::SurfaceModel;
use bevy_hydrodynamics::model::{FinDeflections, Hydrodynamics, VehicleModel};
use nalgebra::Vector6;
use proptest::prelude::*;

fn remus_geometry() -> VehicleModel {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/vehicles/remus100_geometry.ron");
    load_vehicle(&path, &[]).unwrap_or_else(|e| panic!("{e}"))
}

fn surfaces(v: &VehicleModel) -> SurfaceModel {
    match &v.hydrodynamics {
        Hydrodynamics::Surfaces(s) => (**s).clone(),
        _ => panic!("a geometry vehicle at run time"),
    }
}

/// The body lift alone (the fins taken off).
fn hull_only(v: &VehicleModel) -> SurfaceModel {
    let mut s = surfaces(v);
    s.fins.clear();
    s
}

/// Backing at 1 m/s with 0.2 m/s sideslip: by hand, Y = −½ρd²c_ydβ·|u|·v (against v) and
/// N = x_cp·Y with x_cp 0.65 l from the tail, the end the flow meets first.
#[test]
fn backing_with_sideslip_the_body_lift_opposes_the_sideslip() {
    let v = remus_geometry();
    let g = v.geometry.as_ref().expect("figures");
    let (l, d) = (g.length, g.diameter);
    let c_ydb = 0.003 * 180.0 / std::f64::consts::PI * (l / d); // Prestero eq 4.32, per rad
    let rho = 1030.0; // remus100_geometry.ron's water_density
    let y = -0.5 * rho * d * d * c_ydb * 1.0 * 0.2;
    let x_cp_astern = g.origin_from_nose - 0.35 * l;
    let nu_r = Vector6::new(-1.0, 0.2, 0.0, 0.0, 0.0, 0.0);
    let tau = hull_only(&v).lift(&nu_r, &FinDeflections::default());
    let power = nu_r.dot(&tau);
    println!(
        "astern: τ = {tau:?}, power {power} W (hand: Y = {y} N, N = {} N·m)",
        x_cp_astern * y
    );
    assert!(
        (tau[1] - y).abs() < 1e-9 * y.abs(),
        "Y = {} N, by hand {y} N",
        tau[1]
    );
    assert!(
        (tau[5] - x_cp_astern * y).abs() < 1e-9 * y.abs(),
        "N = {} N·m",
        tau[5]
    );
    assert_eq!(
        (tau[0], tau[2], tau[3], tau[4]),
        (0.0, 0.0, 0.0, 0.0),
        "no X (Prestero), no Z, K, M"
    );
    assert!(power < 0.0, "the body lift does {power} W of work");
}

proptest! {
    /// With δ = 0 the Lift effect (body lift and every fin) never does positive work, ahead or
    /// astern, turning or not.
    #[test]
    fn lift_never_does_positive_work(nu_r in proptest::array::uniform6(-2.0f64..2.0).prop_map(Vector6::from)) {
        let v = remus_geometry();
        let power = nu_r.dot(&surfaces(&v).lift(&nu_r, &FinDeflections::default()));
        let hull = nu_r.dot(&hull_only(&v).lift(&nu_r, &FinDeflections::default()));
        prop_assert!(hull <= 1e-12 * (1.0 + nu_r.norm_squared()), "body lift power {hull} W at {nu_r:?}");
        prop_assert!(power <= 1e-9 * (1.0 + nu_r.norm_squared()), "lift power {power} W at {nu_r:?}");
    }
}

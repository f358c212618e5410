//! Lamb's exact added mass of a sphere or prolate spheroid wherever the body origin is: the
//! matrix about the centre C moved to the origin O, M_A,O = Hᵀ(r_C) M_A,C H(r_C) (Fossen 2011
//! eq. 3.42 ff.), with H(r) = [[I, S(r)ᵀ], [0, I]] and r_C the centre from the origin.

use bevy_hydrodynamics::model::geometry::{
    AxialDrag, GeometryModel, GeometrySpec, HullShape, derive, lamb_factors,
};
use nalgebra::{Matrix3, Matrix6, Vector3};

fn spec(hull: &HullShape, origin_from_nose: f64) -> GeometrySpec {
    GeometrySpec {
        hull: hull.clone(),
        origin_from_nose: Some(origin_from_nose),
        fins: None,
        surfaces: vec![],
        water_density: 1025.0,
        axial_drag: AxialDrag::Coefficient(0.2),
        crossflow_drag: 1.1,
        model: GeometryModel::Surfaces,
    }
}

fn m_a(hull: &HullShape, origin_from_nose: f64) -> Matrix6<f64> {
    derive(&spec(hull, origin_from_nose))
        .coefficients
        .added_mass()
}

fn skew(r: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

/// H(r) of Fossen 2011 eq. 3.42 ff.: velocities at O to velocities at the point r from O.
fn transport(r: &Vector3<f64>) -> Matrix6<f64> {
    let mut h = Matrix6::identity();
    h.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&skew(r).transpose());
    h
}

/// Lamb's matrix about the centre of a spheroid of semi-axes a ≥ b (a sphere for a = b).
fn lamb_at_centre(a: f64, b: f64, rho: f64) -> Matrix6<f64> {
    let (k1, k2, kp) = lamb_factors(b / a);
    let m = 4.0 / 3.0 * std::f64::consts::PI * rho * a * b * b;
    let i = m * (a * a + b * b) / 5.0;
    Matrix6::from_diagonal(&nalgebra::Vector6::new(
        k1 * m,
        k2 * m,
        k2 * m,
        0.0,
        kp * i,
        kp * i,
    ))
}

/// Every entry changes by no more than the origin's move warrants: a 10⁻⁶ d step off the
/// centre changes nothing at 10⁻⁵ (it used to double Y_v̇ and Z_ẇ by falling back on strips).
#[test]
fn the_added_mass_is_continuous_in_the_origin() {
    for (hull, l) in [
        (HullShape::Sphere { diameter: 0.4 }, 0.4),
        (
            HullShape::ProlateSpheroid {
                length: 1.6,
                diameter: 0.2,
            },
            1.6,
        ),
    ] {
        let centre = m_a(&hull, 0.5 * l);
        let scale = centre.abs().max();
        for step in [1e-9, 1e-6, 1e-3] {
            let moved = m_a(&hull, 0.5 * l + step * l);
            let change = (moved - centre).abs().max() / scale;
            println!(
                "{hull:?}: origin moved {step} l, largest change of M_A {change:e} of its largest entry"
            );
            assert!(
                change < 10.0 * step,
                "{hull:?}: a {step} l move changes M_A by {change:e} of its largest entry"
            );
        }
    }
}

/// The sphere's matrix moved back to its centre is ½ρV·I on the translations and nothing else,
/// wherever the origin is; a spheroid's is Lamb's diagonal.
#[test]
fn about_its_centre_the_body_is_lambs_wherever_the_origin_is() {
    let rho = 1025.0;
    for (hull, a, b) in [
        (HullShape::Sphere { diameter: 0.4 }, 0.2, 0.2),
        (
            HullShape::ProlateSpheroid {
                length: 1.6,
                diameter: 0.2,
            },
            0.8,
            0.1,
        ),
    ] {
        let expected = lamb_at_centre(a, b, rho);
        for origin in [0.0, 0.3 * a, a, a + 1e-7, 1.7 * a, 2.0 * a] {
            // body x is forward: the centre, a aft of the nose, is at body x = origin − a
            let r_c = Vector3::new(origin - a, 0.0, 0.0);
            let at_origin = m_a(&hull, origin);
            let h = transport(&r_c);
            let h_inv = transport(&-r_c);
            let at_centre = h_inv.transpose() * at_origin * h_inv;
            let err = (at_centre - expected).abs().max() / expected.abs().max();
            assert!(
                err < 1e-9,
                "{hull:?}, origin {origin} m aft of the nose: about the centre {at_centre:.5} vs Lamb {expected:.5} ({err:e})"
            );
            let err_o =
                (at_origin - h.transpose() * expected * h).abs().max() / expected.abs().max();
            assert!(err_o < 1e-9, "Hᵀ M_A,C H at the origin: {err_o:e}");
        }
    }
}

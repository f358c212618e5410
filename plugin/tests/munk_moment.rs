//! The sign and size of the added-mass Coriolis force −C_A(ν_r)ν_r, pinned to numbers that do not
//! come from the code: the Munk moment of a prolate spheroid from Lamb's published table, and
//! every component of −C_A(ν)ν for a diagonal M_A written out by hand. (Energy checks cannot
//! tell +C_A, −C_A, C_Aᵀ or zero apart: all do no work.)

use std::path::Path;

use bevy_hydrodynamics::files::vehicle_from_str;
use bevy_hydrodynamics::model::effects::AddedMassCoriolis;
use bevy_hydrodynamics::model::math::rzyx;
use bevy_hydrodynamics::model::waterline::Submersion;
use bevy_hydrodynamics::model::{Effect, EffectContext, Environment, VehicleModel};
use nalgebra::Vector6;
use proptest::prelude::*;

/// A `Physical` vehicle with added mass diag(a) [kg, kg·m²], neutral, 1 m × 0.2 m.
fn with_added_mass(a: [f64; 6]) -> VehicleModel {
    let text = format!(
        "Vehicle(name: \"diag\", rigid_body: (mass: 30, r_g: (0, 0, 0), inertia: (0.2, 3, 3)),
         buoyancy: (force: 294.3, r_b: (0, 0, 0)),
         hydrodynamics: Physical(added_mass: [({}, 0, 0, 0, 0, 0), (0, {}, 0, 0, 0, 0), (0, 0, {}, 0, 0, 0),
             (0, 0, 0, {}, 0, 0), (0, 0, 0, 0, {}, 0), (0, 0, 0, 0, 0, {})]),
         hull: (length: 1.0, diameter: 0.2))",
        a[0], a[1], a[2], a[3], a[4], a[5]
    );
    vehicle_from_str(Path::new("<diag>"), &text, &[]).unwrap_or_else(|e| panic!("{e}"))
}

/// τ of the added-mass Coriolis effect, fully submerged in water of the file's density.
fn tau(v: &VehicleModel, nu: &Vector6<f64>) -> Vector6<f64> {
    let env = Environment::default();
    let ctx = EffectContext {
        vehicle: v,
        attitude: &rzyx(0.0, 0.0, 0.0),
        depth: 10.0,
        nu,
        nu_r: nu,
        deflections: &Default::default(),
        actuators: &[],
        environment: &env,
        submersion: &Submersion::full(&v.slices),
    };
    AddedMassCoriolis.tau(&ctx)
}

/// A prolate spheroid of a/b = 5 (l = 1 m, d = 0.2 m) at 5.7° angle of attack: Lamb's
/// (Hydrodynamics, 1932, §373) k1 = 0.059 (Blevins' α = 0.05912 at l/d = 5, Prestero Table 4.1)
/// and k2 = 0.894, so the Munk moment
/// M = (k2 − k1) ρ∇ u w = −(Z_ẇ − X_u̇) u w is nose-up for w > 0 (it raises the angle of attack:
/// destabilising), about 0.84 ρ∇ u w; sideslip gives N = −(k2 − k1) ρ∇ u v, nose away from the
/// flow; and no force at all in pure translation.
#[test]
fn the_munk_moment_of_a_prolate_spheroid_is_destabilising_and_lambs_size() {
    let rho = 1030.0;
    let volume = 4.0 / 3.0 * std::f64::consts::PI * 0.5 * 0.1 * 0.1;
    let m = rho * volume;
    let (k1, k2) = (0.059, 0.894);
    let v = with_added_mass([k1 * m, k2 * m, k2 * m, 0.0, 0.0, 0.0]);
    let (u, w) = (1.0, 0.1);
    let pitch = tau(&v, &Vector6::new(u, 0.0, w, 0.0, 0.0, 0.0));
    let munk = (k2 - k1) * m * u * w;
    println!(
        "Munk moment {} N·m, Lamb (k2 − k1) ρ∇ u w = {munk} N·m",
        pitch[4]
    );
    assert!(pitch[4] > 0.0, "nose up for w > 0: M = {}", pitch[4]);
    assert!(
        (pitch[4] - munk).abs() < 1e-12 * munk,
        "M = {} N·m",
        pitch[4]
    );
    assert!(pitch.fixed_rows::<3>(0).norm() < 1e-12 && pitch[3] == 0.0 && pitch[5] == 0.0);
    let yaw = tau(&v, &Vector6::new(u, w, 0.0, 0.0, 0.0, 0.0));
    assert!((yaw[5] + munk).abs() < 1e-12 * munk, "N = {} N·m", yaw[5]);
}

proptest! {
    /// For diagonal M_A = diag(a1 … a6) the added-mass Coriolis force, written out by hand from
    /// Kirchhoff's equations (Fossen 2011 eq. 6.43 with the blocks diagonal; Imlay 1961):
    /// X = a2 v r − a3 w q, Y = a3 w p − a1 u r, Z = a1 u q − a2 v p,
    /// K = (a2 − a3) v w + (a5 − a6) q r, M = (a3 − a1) u w + (a6 − a4) p r,
    /// N = (a1 − a2) u v + (a4 − a5) p q.
    #[test]
    fn minus_c_a_nu_matches_the_hand_written_terms(
        a in proptest::array::uniform6(0.0f64..50.0),
        nu in proptest::array::uniform6(-2.0f64..2.0),
    ) {
        let v = with_added_mass(a);
        let [u, vv, w, p, q, r] = nu;
        let [a1, a2, a3, a4, a5, a6] = a;
        let expected = Vector6::new(
            a2 * vv * r - a3 * w * q,
            a3 * w * p - a1 * u * r,
            a1 * u * q - a2 * vv * p,
            (a2 - a3) * vv * w + (a5 - a6) * q * r,
            (a3 - a1) * u * w + (a6 - a4) * p * r,
            (a1 - a2) * u * vv + (a4 - a5) * p * q,
        );
        let got = tau(&v, &Vector6::from(nu));
        prop_assert!((got - expected).norm() < 1e-9 * (1.0 + expected.norm()), "{got} vs {expected}");
    }
}

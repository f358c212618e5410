//! Restoring forces for any centre of gravity and of buoyancy, against Fossen's (2011) eq. 4.6
//! written out component by component (the unit test in `restoring.rs` covers x_g = y_g = 0,
//! r_B = 0 only).

use bevy_hydrodynamics::model::math::rzyx;
use bevy_hydrodynamics::model::restoring::restoring_force;
use nalgebra::{Vector3, Vector6};
use proptest::prelude::*;

proptest! {
    #[test]
    fn restoring_force_is_fossens_eq_4_6(
        w in 0.0f64..500.0, b in 0.0f64..500.0,
        rg in proptest::array::uniform3(-0.2f64..0.2), rb in proptest::array::uniform3(-0.2f64..0.2),
        phi in -3.0f64..3.0, theta in -1.5f64..1.5, psi in -3.0f64..3.0,
    ) {
        let [xg, yg, zg] = rg;
        let [xb, yb, zb] = rb;
        let (sf, cf) = phi.sin_cos();
        let (st, ct) = theta.sin_cos();
        // g(η), Fossen 2011 eq. 4.6; τ = −g(η)
        let g = Vector6::new(
            (w - b) * st,
            -(w - b) * ct * sf,
            -(w - b) * ct * cf,
            -(yg * w - yb * b) * ct * cf + (zg * w - zb * b) * ct * sf,
            (zg * w - zb * b) * st + (xg * w - xb * b) * ct * cf,
            -(xg * w - xb * b) * ct * sf - (yg * w - yb * b) * st,
        );
        let tau = restoring_force(&rzyx(phi, theta, psi), w, b, &Vector3::from(rg), &Vector3::from(rb));
        prop_assert!((tau + g).norm() < 1e-9 * (1.0 + g.norm()), "τ = {tau}, −g = {}", -g);
    }
}

/// A level body whose centre of buoyancy lies 5 cm ahead of its origin, W = B: buoyancy pushes
/// the nose up, M = x_B B.
#[test]
fn buoyancy_ahead_of_the_centre_of_gravity_lifts_the_nose() {
    let tau = restoring_force(
        &rzyx(0.0, 0.0, 0.7),
        300.0,
        300.0,
        &Vector3::zeros(),
        &Vector3::new(0.05, 0.0, 0.0),
    );
    assert!(
        (tau - Vector6::new(0.0, 0.0, 0.0, 0.0, 15.0, 0.0)).norm() < 1e-12,
        "{tau}"
    );
}

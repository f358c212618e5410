//! Restoring forces g(η): weight and buoyancy.

use nalgebra::{UnitQuaternion, Vector3, Vector6};

use super::math::stack;

/// Generalized restoring force on the right-hand side, `τ = −g(η)` [N, N·m]: weight W at r_G and
/// buoyancy B at r_B, both along earth z, resolved in body axes (Fossen 2011 eq. 4.5; equals
/// seed 001 eq. 3.9 for REMUS, whose y_g = 0 and x_g = 0 hide two sign slips in 3.9's K and N).
pub fn restoring_force(
    attitude: &UnitQuaternion<f64>,
    weight: f64,
    buoyancy: f64,
    r_g: &Vector3<f64>,
    r_b: &Vector3<f64>,
) -> Vector6<f64> {
    let down = attitude.inverse_transform_vector(&Vector3::z());
    let f_g = weight * down;
    let f_b = -buoyancy * down;
    stack(&(f_g + f_b), &(r_g.cross(&f_g) + r_b.cross(&f_b)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::math::rzyx;

    /// seed 001 eq 3.9 (x_g = y_g = 0, as for REMUS) against the vector form.
    #[test]
    fn matches_seed_hydrostatics() {
        let (w, b) = (299.0, 306.0);
        let r_g = Vector3::new(0.0, 0.0, 0.0196);
        let r_b = Vector3::zeros();
        for (phi, theta) in [(0.0, 0.0), (0.3, -0.2), (-0.5, 0.7)] {
            let g = restoring_force(&rzyx(phi, theta, 1.0), w, b, &r_g, &r_b);
            let (sf, cf) = f64::sin_cos(phi);
            let (st, ct) = f64::sin_cos(theta);
            let zg = r_g.z;
            let expected = Vector6::new(
                -(w - b) * st,
                (w - b) * ct * sf,
                (w - b) * ct * cf,
                -(zg * w) * ct * sf,
                -(zg * w) * st,
                0.0,
            );
            assert!((g - expected).norm() < 1e-12, "{g} vs {expected}");
        }
    }
}

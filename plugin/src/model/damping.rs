//! Hydrodynamic damping D(ν_r) ν_r of the physical model.

use nalgebra::Vector6;

/// Damping force on the right-hand side, `τ = −(D_L + D_Q |ν_r|) ν_r` [N, N·m], diagonal linear
/// and quadratic damping (Fossen 2011 eq. 6.63–6.65). With non-negative coefficients
/// `ν_rᵀ τ ≤ 0`: damping never adds energy.
pub fn damping_force(linear: &[f64; 6], quadratic: &[f64; 6], nu_r: &Vector6<f64>) -> Vector6<f64> {
    Vector6::from_fn(|i, _| -(linear[i] + quadratic[i] * nu_r[i].abs()) * nu_r[i])
}

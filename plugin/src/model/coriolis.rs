//! Coriolis–centripetal terms `C(ν) ν` of the rigid body and of the added mass.

use nalgebra::{Matrix6, Vector6};

use super::math::{is_symmetric, m2c, m2c_times, symmetric_m2c_times};

/// Rigid-body Coriolis–centripetal matrix C_RB(ν) from M_RB (Fossen 2011 eq. 3.56 via
/// Theorem 3.2). Together with M_RB it reproduces the rigid-body equations of seed 001
/// eq. 3.5 (with their typos corrected: x_g(q² + r²)).
pub fn c_rb(m_rb: &Matrix6<f64>, nu: &Vector6<f64>) -> Matrix6<f64> {
    m2c(m_rb, nu)
}

/// `C_RB(ν) ν` [N, N·m]: [`c_rb`] times ν to the bit, without building the matrix (the step's
/// form; `m_rb` symmetrized where it is not symmetric, as [`c_rb`] does: a rigid body with
/// point masses added may be off by a rounding).
pub fn c_rb_times(m_rb: &Matrix6<f64>, nu: &Vector6<f64>) -> Vector6<f64> {
    m2c_times(m_rb, nu)
}

/// [`c_rb_times`] of a vehicle file's own M_RB, symmetric to the bit by construction
/// (`vehicle::rigid_body_mass_matrix` of a symmetric inertia: `tests/tests/invariants.rs`), so
/// not looked at.
pub fn file_c_rb_times(m_rb: &Matrix6<f64>, nu: &Vector6<f64>) -> Vector6<f64> {
    debug_assert!(is_symmetric(m_rb), "M_RB is not symmetric: {m_rb}");
    symmetric_m2c_times(m_rb, nu)
}

/// Added-mass Coriolis–centripetal matrix C_A(ν_r) from M_A (Fossen 2011 eq. 6.43, Munk
/// moment included). Only for physical-model vehicles: the coefficient model's cross terms
/// already contain it.
pub fn c_a(m_a: &Matrix6<f64>, nu_r: &Vector6<f64>) -> Matrix6<f64> {
    m2c(m_a, nu_r)
}

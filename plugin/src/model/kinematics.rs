//! Between the model's body-frame velocity at the origin and a rigid-body engine's world-frame
//! velocity at the centre of mass.

use nalgebra::{UnitQuaternion, Vector3, Vector6};

use super::math::{ang, lin, stack};

/// Body velocity ν at the origin from the world velocity of the centre of mass and the world
/// angular velocity: `ν2 = Rᵀ ω`, `ν1 = Rᵀ v_G − ν2 × r_G`.
pub fn body_velocity(
    attitude: &UnitQuaternion<f64>,
    r_g: &Vector3<f64>,
    v_com: &Vector3<f64>,
    omega: &Vector3<f64>,
) -> Vector6<f64> {
    let w = attitude.inverse_transform_vector(omega);
    let v = attitude.inverse_transform_vector(v_com) - w.cross(r_g);
    stack(&v, &w)
}

/// World velocity of the centre of mass and world angular velocity from ν (inverse of
/// [`body_velocity`]).
pub fn world_velocity(
    attitude: &UnitQuaternion<f64>,
    r_g: &Vector3<f64>,
    nu: &Vector6<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let (v, w) = (lin(nu), ang(nu));
    (
        attitude.transform_vector(&(v + w.cross(r_g))),
        attitude.transform_vector(&w),
    )
}

/// World acceleration of the centre of mass and world angular acceleration that realise the
/// body acceleration ν̇ (time derivatives of [`world_velocity`]):
/// `a_G = R (ν̇1 + ω × ν1 + ν̇2 × r_G + ω × (ω × r_G))`, `α = R ν̇2`.
pub fn com_acceleration(
    attitude: &UnitQuaternion<f64>,
    r_g: &Vector3<f64>,
    nu: &Vector6<f64>,
    nu_dot: &Vector6<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let (v, w) = (lin(nu), ang(nu));
    let (vd, wd) = (lin(nu_dot), ang(nu_dot));
    let a = vd + w.cross(&v) + wd.cross(r_g) + w.cross(&w.cross(r_g));
    (
        attitude.transform_vector(&a),
        attitude.transform_vector(&wd),
    )
}

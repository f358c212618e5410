//! The one place where SNAME/NED axes meet Bevy's Y-up axes.
//!
//! | SNAME / NED | Bevy |
//! |---|---|
//! | body x (forward) | local −Z |
//! | body y (starboard) | local +X |
//! | body z (down) | local −Y |
//! | north | world −Z |
//! | east | world +X |
//! | down (depth) | world −Y |
//!
//! The map (x, y, z) ↦ (y, −z, −x) is a proper rotation, so it serves positions, velocities,
//! forces, torques and angular velocities alike, in the body and in the world.

use bevy::math::{Quat, Vec3};
use bevy::transform::components::Transform;
use bevy_rapier3d::prelude::Velocity;
use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3, Vector6};

use crate::model::VehicleState;
use crate::model::kinematics::{body_velocity, world_velocity};
use crate::model::math::euler_zyx;

/// The rotation taking NED (or FRD) coordinates to Bevy coordinates.
fn ned_to_bevy_rotation() -> UnitQuaternion<f64> {
    let m = Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, -1.0, -1.0, 0.0, 0.0);
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m))
}

/// A NED/FRD vector as a Bevy vector: (x, y, z) ↦ (y, −z, −x).
pub fn ned_to_bevy(v: &Vector3<f64>) -> Vec3 {
    Vec3::new(v.y as f32, -v.z as f32, -v.x as f32)
}

/// A Bevy vector as a NED/FRD vector: (X, Y, Z) ↦ (−Z, X, −Y).
pub fn bevy_to_ned(v: Vec3) -> Vector3<f64> {
    Vector3::new(-(v.z as f64), v.x as f64, -(v.y as f64))
}

/// A body-to-earth (FRD → NED) rotation as a Bevy rotation (local → world).
pub fn attitude_to_bevy(q: &UnitQuaternion<f64>) -> Quat {
    let p = ned_to_bevy_rotation();
    let b = p * q * p.inverse();
    Quat::from_xyzw(b.i as f32, b.j as f32, b.k as f32, b.w as f32).normalize()
}

/// A Bevy rotation (local → world) as a body-to-earth (FRD → NED) rotation.
pub fn attitude_from_bevy(q: Quat) -> UnitQuaternion<f64> {
    let p = ned_to_bevy_rotation();
    let b = UnitQuaternion::from_quaternion(Quaternion::new(
        q.w as f64, q.x as f64, q.y as f64, q.z as f64,
    ));
    p.inverse() * b * p
}

/// A rigid body's Bevy pose (its `Transform`, at the body origin) and Rapier velocity (world,
/// at the centre of mass `r_g` [m, body axes]) in the model's terms: the body-to-earth attitude,
/// η = (x, y, z, φ, θ, ψ) and ν at the origin.
pub fn model_state(
    r_g: &Vector3<f64>,
    transform: &Transform,
    velocity: &Velocity,
) -> (UnitQuaternion<f64>, Vector6<f64>, Vector6<f64>) {
    let attitude = attitude_from_bevy(transform.rotation);
    let origin = bevy_to_ned(transform.translation);
    let (phi, theta, psi) = euler_zyx(&attitude);
    let eta = Vector6::new(origin.x, origin.y, origin.z, phi, theta, psi);
    let nu = body_velocity(
        &attitude,
        r_g,
        &bevy_to_ned(velocity.linear),
        &bevy_to_ned(velocity.angular),
    );
    (attitude, eta, nu)
}

/// A vehicle's state as Bevy's `Transform` (translation and rotation of the body origin,
/// relative to the world origin `origin` [m, NED]) and Rapier's `Velocity` (world, at the
/// centre of mass `r_g` [m, body axes]): `(translation, rotation, linear, angular)`.
pub fn state_to_bevy(
    state: &VehicleState,
    r_g: &Vector3<f64>,
    origin: &Vector3<f64>,
) -> (Vec3, Quat, Vec3, Vec3) {
    let (v_com, omega) = world_velocity(&state.attitude, r_g, &state.nu);
    (
        ned_to_bevy(&(state.position - origin)),
        attitude_to_bevy(&state.attitude),
        ned_to_bevy(&v_com),
        ned_to_bevy(&omega),
    )
}

/// The vehicle's state from its `Transform` and `Velocity` (inverse of [`state_to_bevy`]).
pub fn state_from_bevy(
    transform: &Transform,
    velocity: &Velocity,
    r_g: &Vector3<f64>,
    origin: &Vector3<f64>,
) -> VehicleState {
    let attitude = attitude_from_bevy(transform.rotation);
    VehicleState {
        position: bevy_to_ned(transform.translation) + origin,
        attitude,
        nu: body_velocity(
            &attitude,
            r_g,
            &bevy_to_ned(velocity.linear),
            &bevy_to_ned(velocity.angular),
        ),
    }
}

/// Depth \[m\] of a Bevy world position (depth = −Y).
pub fn depth_of(translation: Vec3) -> f64 {
    -(translation.y as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::math::rzyx;

    #[test]
    fn axes_map_as_the_table_says() {
        assert_eq!(ned_to_bevy(&Vector3::x()), Vec3::NEG_Z);
        assert_eq!(ned_to_bevy(&Vector3::y()), Vec3::X);
        assert_eq!(ned_to_bevy(&Vector3::z()), Vec3::NEG_Y);
        let q = attitude_to_bevy(&UnitQuaternion::identity());
        assert!(
            q.angle_between(Quat::IDENTITY) < 1e-6,
            "level, heading north = Bevy identity (forward −Z)"
        );
    }

    #[test]
    fn vectors_round_trip() {
        let v = Vector3::new(1.25, -3.5, 7.0);
        assert!((bevy_to_ned(ned_to_bevy(&v)) - v).norm() < 1e-6);
        let b = Vec3::new(-2.0, 0.5, 4.0);
        assert!((ned_to_bevy(&bevy_to_ned(b)) - b).length() < 1e-6);
    }

    #[test]
    fn attitudes_round_trip_and_rotate_consistently() {
        for (phi, theta, psi) in [
            (0.0, 0.0, 0.0),
            (0.3, -0.4, 1.2),
            (-1.0, 0.8, -2.5),
            (0.0, 0.0, 3.0),
        ] {
            let q = rzyx(phi, theta, psi);
            let back = attitude_from_bevy(attitude_to_bevy(&q));
            let (a, b, c) = euler_zyx(&back);
            assert!((a - phi).abs() < 1e-6 && (b - theta).abs() < 1e-6 && (c - psi).abs() < 1e-6);
            // rotating in NED then mapping = mapping then rotating in Bevy
            let v = Vector3::new(0.3, 1.0, -2.0);
            let lhs = ned_to_bevy(&(q * v));
            let rhs = attitude_to_bevy(&q) * ned_to_bevy(&v);
            assert!((lhs - rhs).length() < 1e-5);
        }
    }

    #[test]
    fn heading_east_points_along_bevy_plus_x_and_nose_up_points_up() {
        let east = attitude_to_bevy(&rzyx(0.0, 0.0, std::f64::consts::FRAC_PI_2)) * Vec3::NEG_Z;
        assert!((east - Vec3::X).length() < 1e-6);
        let up = attitude_to_bevy(&rzyx(0.0, std::f64::consts::FRAC_PI_2, 0.0)) * Vec3::NEG_Z;
        assert!(
            (up - Vec3::Y).length() < 1e-6,
            "positive pitch θ raises the nose"
        );
        assert_eq!(depth_of(Vec3::new(0.0, -50.0, 0.0)), 50.0);
    }
}

//! Tubes between points, for the parts drawn as rods (an open frame's edges, a thruster's
//! strut): where a unit Bevy cylinder goes, and a box's edges.

use bevy::prelude::*;
use bevy_hydrodynamics::frames::ned_to_bevy;
use bevy_hydrodynamics::nalgebra::Vector3;

/// The transform that stretches a unit-height Bevy cylinder (standing along local Y) from `a`
/// to `b` (body axes \[m\]).
pub fn tube_between(a: &Vector3<f64>, b: &Vector3<f64>) -> Transform {
    let (a, b) = (ned_to_bevy(a), ned_to_bevy(b));
    let along = b - a;
    Transform::from_translation(0.5 * (a + b))
        .with_rotation(Quat::from_rotation_arc(
            Vec3::Y,
            along.normalize_or(Vec3::Y),
        ))
        .with_scale(Vec3::new(1.0, along.length(), 1.0))
}

/// The twelve edges of a box of `size` centred on `centre` (body axes \[m\]), as pairs of ends.
pub fn box_edges(centre: &Vector3<f64>, size: &Vector3<f64>) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    let corner = |i: usize| {
        let s = |bit: usize| if (i >> bit) & 1 == 1 { 0.5 } else { -0.5 };
        centre + Vector3::new(s(0) * size.x, s(1) * size.y, s(2) * size.z)
    };
    let mut edges = Vec::new();
    for i in 0..8 {
        for bit in 0..3 {
            if (i >> bit) & 1 == 0 {
                edges.push((corner(i), corner(i | (1 << bit))));
            }
        }
    }
    edges
}

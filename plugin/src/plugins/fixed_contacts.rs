//! The contact points of a hydrodynamic body against fixed geometry, found by the plugin itself
//! at the body's own start pose.
//!
//! Rapier's solver contacts were not a sound base for the full-mass solve
//! ([`crate::model::contact`]): for a capsule lying on a box Rapier 0.35 (and parry's capsule–box
//! manifold it uses) hands an empty manifold on ≈ 15 % of the steps and, now and then, a point
//! whose far side is stale. Here parry's robust single-contact queries are asked, every step
//! afresh (no contact cache, so the result depends on the poses only), for each of the body's
//! convex pieces against every fixed collider near it: one contact per probe of the piece (a
//! capsule's two end spheres, a box's eight corners) and the piece's deepest contact. A flat
//! seabed under a lying hull so always gives its two points, a rock under its middle one more.
//! Points, normals and separations are taken at the start of the step, with a prediction
//! distance of what the body could close within it, so that a fast body meets a wall in the
//! step it would pass it (speculative contacts).
//!
//! What counts as fixed: an enabled, non-sensor collider without a rigid body or on a
//! `RigidBody::Fixed`. Collision and solver groups are honoured; friction is combined as Rapier
//! combines it (the higher-priority rule of the two, Average by default).

use bevy::prelude::*;
use bevy_rapier3d::parry::bounding_volume::{Aabb, BoundingVolume};
use bevy_rapier3d::parry::math::Pose;
use bevy_rapier3d::parry::query::{Contact, contact};
use bevy_rapier3d::parry::shape::{Ball, Shape};
use bevy_rapier3d::prelude::*;
use bevy_rapier3d::rapier::prelude::{CoefficientCombineRule, Collider as RapierCollider};
use nalgebra::Vector3;

use crate::frames::{bevy_to_ned, ned_to_bevy};
use crate::model::contact::ContactPoint;
use crate::model::dynamics::VehicleState;
use crate::model::kinematics::world_velocity;

/// Prediction distance beyond what the body can close within a step [m].
const PREDICTION_MARGIN: f64 = 0.01;

/// A fixed collider and its bounding box this step.
pub struct Obstacle<'a> {
    collider: &'a RapierCollider,
    aabb: Aabb,
}

/// The fixed colliders of Rapier's world (the module docs say which).
pub fn obstacles<'a>(ctx: &'a RapierContext) -> Vec<Obstacle<'a>> {
    let bodies = &ctx.rigidbody_set.bodies;
    ctx.colliders
        .colliders
        .iter()
        .map(|(_, c)| c)
        .filter(|c| c.is_enabled() && !c.is_sensor())
        .filter(|c| {
            c.parent()
                .is_none_or(|h| bodies.get(h).is_some_and(|b| b.is_fixed()))
        })
        .map(|collider| Obstacle {
            collider,
            aabb: collider.compute_aabb(),
        })
        .collect()
}

/// One of the body's convex pieces: a collider's shape (or a compound's child), its pose in
/// Rapier's world at the start of the step, and the collider it belongs to.
struct Piece<'a> {
    shape: &'a dyn Shape,
    pose: Pose,
    collider: &'a RapierCollider,
}

/// The contact points of the hydrodynamic body `entity` against `obstacles`, at its start state
/// `start`, for a step of `dt` [s] that ends freely at `free`; a point's `r_a` is relative to
/// the centre of mass `r_g` [m, body axes]; `origin` is Rapier's world origin [m, NED]. Every
/// point has `a = 0`, `b = None`.
pub fn contact_points(
    ctx: &RapierContext,
    entity: Entity,
    (start, free): (&VehicleState, &VehicleState),
    r_g: &Vector3<f64>,
    origin: &Vector3<f64>,
    obstacles: &[Obstacle],
    dt: f64,
) -> Vec<ContactPoint> {
    let mut points = Vec::new();
    if obstacles.is_empty() {
        return points;
    }
    let pieces = pieces(ctx, entity, start, origin);
    let com = start.position - origin + start.attitude.transform_vector(r_g);
    let prediction = prediction(start, free, r_g, &pieces, &com, dt);
    for piece in &pieces {
        let reach = piece
            .shape
            .compute_aabb(&piece.pose)
            .loosened(prediction as f32);
        for obstacle in obstacles {
            if !reach.intersects(&obstacle.aabb) || !interacts(piece.collider, obstacle.collider) {
                continue;
            }
            let friction = combined_friction(piece.collider, obstacle.collider);
            for c in piece_contacts(piece, obstacle.collider, prediction as f32) {
                let normal = bevy_to_ned(c.normal1);
                let at = bevy_to_ned(c.point1);
                if !(normal.iter().all(|x| x.is_finite()) && at.iter().all(|x| x.is_finite())) {
                    continue;
                }
                points.push(ContactPoint {
                    a: 0,
                    b: None,
                    normal,
                    r_a: at - com,
                    r_b: Vector3::zeros(),
                    obstacle_velocity: Vector3::zeros(),
                    separation: f64::from(c.dist),
                    friction,
                });
            }
        }
    }
    points
}

/// The contacts of one piece with one obstacle within `prediction` [m], in Rapier's world:
/// one per probe of the piece (a capsule's two end spheres, a box's eight corners), and the
/// deepest contact of the whole piece unless a probe already touches within [`SAME_POINT`]
/// of it. A flat face under a lying capsule so always gives two points, and a rock under its
/// middle or an edge across it one more. (parry's and Rapier's contact manifolds for a capsule
/// parallel to a box's face come back empty on ≈ 15 % of the steps.)
fn piece_contacts(piece: &Piece, other: &RapierCollider, prediction: f32) -> Vec<Contact> {
    let mut found: Vec<Contact> = probes(piece.shape)
        .into_iter()
        .filter_map(|(at, radius)| {
            let pose = piece.pose * Pose::from_translation(at);
            contact(
                &pose,
                &Ball::new(radius),
                other.position(),
                other.shape(),
                prediction,
            )
            .ok()
            .flatten()
        })
        .collect();
    let deepest = contact(
        &piece.pose,
        piece.shape,
        other.position(),
        other.shape(),
        prediction,
    );
    if let Ok(Some(d)) = deepest
        && found
            .iter()
            .all(|c| c.point1.distance(d.point1) > SAME_POINT)
    {
        found.push(d);
    }
    found
}

/// Closer than this [m], two contact points are the same.
const SAME_POINT: f32 = 0.01;

/// A piece's probes: points in its own frame and the radius of the sphere about each.
fn probes(shape: &dyn Shape) -> Vec<(Vec3, f32)> {
    if let Some(c) = shape.as_capsule() {
        vec![(c.segment.a, c.radius), (c.segment.b, c.radius)]
    } else if let Some(b) = shape.as_cuboid() {
        let h = b.half_extents;
        (0..8)
            .map(|i| {
                let s = |bit: i32, v: f32| if i & bit == 0 { v } else { -v };
                (Vec3::new(s(1, h.x), s(2, h.y), s(4, h.z)), 0.0)
            })
            .collect()
    } else {
        Vec::new()
    }
}

/// The body's convex pieces at its start pose: each of its Rapier colliders, a compound cut
/// into its children.
fn pieces<'a>(
    ctx: &'a RapierContext,
    entity: Entity,
    start: &VehicleState,
    origin: &Vector3<f64>,
) -> Vec<Piece<'a>> {
    let Some(body) = ctx
        .rigidbody_set
        .entity2body()
        .get(&entity)
        .and_then(|h| ctx.rigidbody_set.bodies.get(*h))
    else {
        return Vec::new();
    };
    let at = Pose::from_parts(
        ned_to_bevy(&(start.position - origin)),
        crate::frames::attitude_to_bevy(&start.attitude),
    );
    let mut out = Vec::new();
    for handle in body.colliders() {
        let Some(collider) = ctx.colliders.colliders.get(*handle) else {
            continue;
        };
        if !collider.is_enabled() || collider.is_sensor() {
            continue;
        }
        let pose = at * collider.position_wrt_parent().copied().unwrap_or_default();
        match collider.shape().as_compound() {
            Some(compound) => out.extend(compound.shapes().iter().map(|(p, s)| Piece {
                shape: s.as_ref(),
                pose: pose * *p,
                collider,
            })),
            None => out.push(Piece {
                shape: collider.shape(),
                pose,
                collider,
            }),
        }
    }
    out
}

/// How far a point of the body can move towards an obstacle within the step [m], with a
/// margin: `dt (|v_G| + |ω| r)` for the larger of the start and free-end velocities, r the
/// farthest corner of the pieces' boxes from the centre of mass `com` [m, NED, world].
fn prediction(
    start: &VehicleState,
    free: &VehicleState,
    r_g: &Vector3<f64>,
    pieces: &[Piece],
    com: &Vector3<f64>,
    dt: f64,
) -> f64 {
    let reach = pieces
        .iter()
        .map(|p| {
            let aabb = p.shape.compute_aabb(&p.pose);
            let (lo, hi) = (bevy_to_ned(aabb.mins), bevy_to_ned(aabb.maxs));
            (lo - com).abs().sup(&(hi - com).abs()).norm()
        })
        .fold(0.0, f64::max);
    let speed = |s: &VehicleState| {
        let (v, w) = world_velocity(&s.attitude, r_g, &s.nu);
        v.norm() + w.norm() * reach
    };
    dt * speed(start).max(speed(free)) + PREDICTION_MARGIN
}

/// Whether Rapier would let the two colliders touch and push each other.
fn interacts(a: &RapierCollider, b: &RapierCollider) -> bool {
    a.collision_groups().test(b.collision_groups()) && a.solver_groups().test(b.solver_groups())
}

/// The friction coefficient of a contact between `a` and `b`, combined as Rapier does: by the
/// higher-priority of the two rules (Average < Min < Multiply < Max < ClampedSum <
/// GeometricMean).
fn combined_friction(a: &RapierCollider, b: &RapierCollider) -> f64 {
    let (fa, fb) = (f64::from(a.friction()), f64::from(b.friction()));
    match a.friction_combine_rule().max(b.friction_combine_rule()) {
        CoefficientCombineRule::Average => 0.5 * (fa + fb),
        CoefficientCombineRule::Min => fa.min(fb).abs(),
        CoefficientCombineRule::Multiply => fa * fb,
        CoefficientCombineRule::Max => fa.max(fb),
        CoefficientCombineRule::ClampedSum => (fa + fb).clamp(0.0, 1.0),
        CoefficientCombineRule::GeometricMean => (fa.max(0.0) * fb.max(0.0)).sqrt(),
    }
}

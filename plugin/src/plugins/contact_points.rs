//! The contact points of hydrodynamic bodies, with fixed geometry and with each other, found by
//! the plugin itself at the bodies' own start poses.
//!
//! Rapier's solver contacts were not a sound base for the full-mass solve
//! ([`crate::model::contact`]): for a capsule lying on a box Rapier 0.35 (and parry's capsule–box
//! manifold it uses) hands an empty manifold on ≈ 15 % of the steps and, now and then, a point
//! whose far side is stale. Here parry's robust single-contact queries are asked, every step
//! afresh (no contact cache, so the result depends on the poses only), for each pair of convex
//! pieces near each other: one contact per probe of a body's piece (a capsule's two end
//! spheres, a box's eight corners; for a pair of bodies, both ways) and the pair's deepest
//! contact, points closer than `SAME_POINT` taken once. A flat seabed under a lying hull so
//! always gives its two points, a rock under its middle one more. Points, normals and
//! separations are taken at the start of the step, with a prediction distance of what the
//! bodies could close within it, so that a fast body meets a wall in the step it would pass it
//! (speculative contacts).
//!
//! What counts as fixed: an enabled, non-sensor collider without a rigid body or on a
//! `RigidBody::Fixed`. Pairs of hydrodynamic bodies are found by sweeping their boxes (loosened
//! by the prediction) along one axis. Collision and solver groups are honoured; friction is
//! combined as Rapier combines it (the higher-priority rule of the two, Average by default).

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

/// Prediction distance beyond what the body can close within a step \[m\].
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
        .map(Obstacle::new)
        .collect()
}

impl<'a> Obstacle<'a> {
    /// A collider that does not move under the contacts, at its place now.
    pub fn new(collider: &'a RapierCollider) -> Self {
        Self {
            collider,
            aabb: collider.compute_aabb(),
        }
    }
}

/// One of a body's convex pieces: a collider's shape (or a compound's child), its pose in
/// Rapier's world at the start of the step, and the collider it belongs to.
struct Piece<'a> {
    shape: &'a dyn Shape,
    pose: Pose,
    collider: &'a RapierCollider,
}

/// A hydrodynamic body at the start of a step: a box around it that holds wherever it may go
/// within the step, and its convex pieces once [`BodyShape::with_pieces`] found them (only
/// for a body whose box meets an obstacle's or another body's).
pub struct BodyShape<'a> {
    pieces: Vec<Piece<'a>>,
    /// The box around the body's bounding sphere, loosened by `prediction`.
    aabb: Aabb,
    /// Centre of mass at the start [m, NED, relative to the world origin].
    com: Vector3<f64>,
    /// How far a point of the body can move within the step, with a margin \[m\].
    prediction: f64,
}

/// A body's bounding sphere in its own frame: centre from the body origin (Bevy axes) \[m\] and
/// radius \[m\].
#[derive(Clone, Copy, Debug)]
pub struct Bound {
    centre: Vec3,
    radius: f32,
}

/// The bounding sphere of the hydrodynamic body `entity`'s colliders (`parked`: Rapier left the
/// hydrodynamic bodies out of its step, [`crate::components::RapierParked`]); `None` if Rapier
/// knows no collider of it.
pub fn bound(ctx: &RapierContext, entity: Entity, parked: bool) -> Option<Bound> {
    bound_of(colliders(ctx, entity, parked))
}

/// The bounding sphere of a body's `colliders` (placed on it by their `position_wrt_parent`);
/// `None` for none.
pub fn bound_of<'a>(colliders: impl Iterator<Item = &'a RapierCollider>) -> Option<Bound> {
    let mut sphere: Option<(Vec3, f32)> = None;
    for collider in colliders {
        let local = collider.shape().compute_local_bounding_sphere();
        let at = collider.position_wrt_parent().copied().unwrap_or_default();
        let (c, r) = (at.transform_point(local.center), local.radius);
        sphere = Some(match sphere {
            None => (c, r),
            // the smallest sphere about the first centre holding both
            Some((c0, r0)) => (c0, r0.max(c0.distance(c) + r)),
        });
    }
    sphere.map(|(centre, radius)| Bound { centre, radius })
}

/// A hydrodynamic body bounded by `bound` at its start state `start`, for a step of `dt` \[s\]
/// that ends freely at `free`, with its centre of mass at `r_g` [m, body axes]; `origin` is
/// Rapier's world origin [m, NED]. Cheap: no contact geometry (the pieces come with
/// [`BodyShape::with_pieces`]).
pub fn body_shape<'a>(
    bound: &Bound,
    (start, free): (&VehicleState, &VehicleState),
    r_g: &Vector3<f64>,
    origin: &Vector3<f64>,
    dt: f64,
) -> BodyShape<'a> {
    let centre = start_pose(start, origin).transform_point(bound.centre);
    let com = start.position - origin + start.attitude.transform_vector(r_g);
    let reach = bevy_to_ned(centre).metric_distance(&com) + f64::from(bound.radius);
    let speed = |s: &VehicleState| {
        let (v, w) = world_velocity(&s.attitude, r_g, &s.nu);
        v.norm() + w.norm() * reach
    };
    let prediction = dt * speed(start).max(speed(free)) + PREDICTION_MARGIN;
    let half = Vec3::splat(bound.radius + prediction as f32);
    BodyShape {
        pieces: Vec::new(),
        aabb: Aabb::new(centre - half, centre + half),
        com,
        prediction,
    }
}

impl<'a> BodyShape<'a> {
    /// Whether its box meets any of `obstacles`'.
    pub fn near_any(&self, obstacles: &[Obstacle]) -> bool {
        obstacles.iter().any(|o| self.aabb.intersects(&o.aabb))
    }

    /// Finds the body's convex pieces, from its `colliders` at its start state `start`
    /// (`origin`: Rapier's world origin [m, NED]); needed before [`fixed_points`] and
    /// [`pair_points`].
    pub fn with_pieces(
        &mut self,
        colliders: impl Iterator<Item = &'a RapierCollider>,
        start: &VehicleState,
        origin: &Vector3<f64>,
    ) {
        self.pieces = pieces(colliders, start, origin);
    }
}

/// The contact points of the bodies `shapes` (`None`: a body left out) with `obstacles` and with
/// each other, at their start poses. Only a body whose box meets an obstacle's or another
/// body's is given its pieces, by `give_pieces` (its index, its shape:
/// [`BodyShape::with_pieces`]); the points come in a fixed order (each body against the
/// obstacles, in index order, then the pairs in [`overlapping_pairs`]' order).
pub fn find_points<'a>(
    shapes: &mut [Option<BodyShape<'a>>],
    obstacles: &[Obstacle<'a>],
    mut give_pieces: impl FnMut(usize, &mut BodyShape<'a>),
) -> Vec<ContactPoint> {
    let pairs = overlapping_pairs(shapes);
    let mut near: Vec<bool> = shapes
        .iter()
        .map(|s| s.as_ref().is_some_and(|s| s.near_any(obstacles)))
        .collect();
    for &(i, j) in &pairs {
        near[i] = true;
        near[j] = true;
    }
    for (i, shape) in shapes.iter_mut().enumerate() {
        if let (Some(shape), true) = (shape, near[i]) {
            give_pieces(i, shape);
        }
    }
    let mut points = Vec::new();
    for (i, shape) in shapes.iter().enumerate() {
        if let (Some(shape), true) = (shape, near[i]) {
            points.extend(fixed_points(shape, i, obstacles));
        }
    }
    for (i, j) in pairs {
        if let (Some(a), Some(b)) = (&shapes[i], &shapes[j]) {
            points.extend(pair_points((a, i), (b, j)));
        }
    }
    points
}

/// The contact points of body `a` (index `ia` in the solve) against `obstacles`.
pub fn fixed_points(body: &BodyShape, ia: usize, obstacles: &[Obstacle]) -> Vec<ContactPoint> {
    let mut points = Vec::new();
    for obstacle in obstacles {
        if !body.aabb.intersects(&obstacle.aabb) {
            continue;
        }
        let other = obstacle.collider;
        for piece in &body.pieces {
            if !interacts(piece.collider, other) {
                continue;
            }
            let found = contacts(
                (piece.shape, &piece.pose),
                (other.shape(), other.position()),
                false,
                body.prediction as f32,
            );
            let friction = combined_friction(piece.collider, other);
            points.extend(
                found
                    .iter()
                    .filter_map(|t| t.point(ia, None, (&body.com, &Vector3::zeros()), friction)),
            );
        }
    }
    points
}

/// The contact points between bodies `a` and `b` (indices `ia`, `ib` in the solve).
pub fn pair_points(
    (a, ia): (&BodyShape, usize),
    (b, ib): (&BodyShape, usize),
) -> Vec<ContactPoint> {
    let mut points = Vec::new();
    let prediction = (a.prediction + b.prediction) as f32;
    for pa in &a.pieces {
        for pb in &b.pieces {
            if !interacts(pa.collider, pb.collider) {
                continue;
            }
            let found = contacts((pa.shape, &pa.pose), (pb.shape, &pb.pose), true, prediction);
            let friction = combined_friction(pa.collider, pb.collider);
            points.extend(
                found
                    .iter()
                    .filter_map(|t| t.point(ia, Some(ib), (&a.com, &b.com), friction)),
            );
        }
    }
    points
}

/// The pairs of bodies whose loosened boxes overlap, each once, `(i, j)` with i < j, in a
/// deterministic order (sweep and prune along world x).
pub fn overlapping_pairs(shapes: &[Option<BodyShape>]) -> Vec<(usize, usize)> {
    // sorted by lower x, then index: a total order, so any sort gives the one same order; the
    // sort moves a small integer key per box, then the boxes are laid side by side in order
    let mut keys: Vec<(u32, usize)> = shapes
        .iter()
        .enumerate()
        .filter_map(|(i, s)| s.as_ref().map(|s| (sweep_key(s.aabb.mins.x), i)))
        .collect();
    keys.sort_unstable();
    let boxes: Vec<(Aabb, usize)> = keys
        .iter()
        .filter_map(|&(_, i)| shapes[i].as_ref().map(|s| (s.aabb, i)))
        .collect();
    let mut pairs = Vec::new();
    for (k, (a, i)) in boxes.iter().enumerate() {
        for (b, j) in &boxes[k + 1..] {
            if b.mins.x > a.maxs.x {
                break;
            }
            if a.intersects(b) {
                pairs.push(((*i).min(*j), (*i).max(*j)));
            }
        }
    }
    pairs.sort_unstable();
    pairs
}

/// The bits of `x` flipped so that they compare as unsigned integers in the order of
/// `f32::total_cmp`: a negative x has every bit flipped (more negative is smaller), any other
/// its sign bit set.
fn sweep_key(x: f32) -> u32 {
    let bits = x.to_bits();
    if bits >> 31 == 1 {
        !bits
    } else {
        bits | 1 << 31
    }
}

/// One contact between two shapes in Rapier's world: the point on each and the unit normal
/// from the first to the second, the signed distance along it \[m\].
struct Touching {
    on_a: Vec3,
    on_b: Vec3,
    normal: Vec3,
    dist: f32,
}

impl From<Contact> for Touching {
    fn from(c: Contact) -> Self {
        Self {
            on_a: c.point1,
            on_b: c.point2,
            normal: c.normal1,
            dist: c.dist,
        }
    }
}

impl Touching {
    /// The same contact seen from the other shape.
    fn reversed(self) -> Self {
        Self {
            on_a: self.on_b,
            on_b: self.on_a,
            normal: -self.normal,
            dist: self.dist,
        }
    }

    /// As a contact point of the solve: between bodies `a` and `b` (or an obstacle), at the
    /// middle of the two points, relative to the centres of mass `coms` [m, NED, world].
    fn point(
        &self,
        a: usize,
        b: Option<usize>,
        (com_a, com_b): (&Vector3<f64>, &Vector3<f64>),
        friction: f64,
    ) -> Option<ContactPoint> {
        let normal = bevy_to_ned(self.normal);
        let at = bevy_to_ned(0.5 * (self.on_a + self.on_b));
        let finite = normal.iter().chain(at.iter()).all(|x| x.is_finite());
        finite.then(|| ContactPoint {
            a,
            b,
            normal,
            r_a: at - com_a,
            r_b: if b.is_some() {
                at - com_b
            } else {
                Vector3::zeros()
            },
            obstacle_velocity: Vector3::zeros(),
            separation: f64::from(self.dist),
            friction,
        })
    }
}

/// The contacts of shape `a` with shape `b` within `prediction` \[m\], in Rapier's world: one per
/// probe of `a` (and of `b` too if `both`), and the deepest contact of the two, each point once
/// (closer than [`SAME_POINT`] to one already found, it is the same). A flat face under a lying
/// capsule so always gives two points, and a rock under its middle or an edge across it one
/// more.
fn contacts(
    a: (&dyn Shape, &Pose),
    b: (&dyn Shape, &Pose),
    both: bool,
    prediction: f32,
) -> Vec<Touching> {
    let mut found: Vec<Touching> = probe_contacts(a, b, prediction)
        .map(Touching::from)
        .collect();
    if both {
        found.extend(probe_contacts(b, a, prediction).map(|c| Touching::from(c).reversed()));
    }
    found.extend(deepest(a, b, prediction).map(Touching::from));
    let mut kept: Vec<Touching> = Vec::with_capacity(found.len());
    for t in found {
        let mid = 0.5 * (t.on_a + t.on_b);
        if kept
            .iter()
            .all(|k| (0.5 * (k.on_a + k.on_b)).distance(mid) > SAME_POINT)
        {
            kept.push(t);
        }
    }
    kept
}

/// The contacts of `a`'s probes with `b` within `prediction` \[m\].
fn probe_contacts<'a>(
    (a, pose_a): (&dyn Shape, &'a Pose),
    (b, pose_b): (&'a dyn Shape, &'a Pose),
    prediction: f32,
) -> impl Iterator<Item = Contact> + 'a {
    probes(a).into_iter().filter_map(move |(at, r)| {
        let centre = *pose_a * Pose::from_translation(at);
        contact(&centre, &Ball::new(r), pose_b, b, prediction)
            .ok()
            .flatten()
    })
}

/// The deepest contact of shape `a` with shape `b` within `prediction` \[m\]. For a capsule,
/// the contact of the sphere about the point of its axis deepest in (or nearest to) `b`, found
/// by a golden-section search along the axis: the signed distance of a point to a convex shape
/// is convex along a line, and a sphere's contact is a point projection, exact in f32 even
/// against a seabed box 40 km across (parry's GJK/EPA contact of a capsule lying on such a box
/// comes back now and then with a normal tilted sideways). Other shapes: parry's contact query.
fn deepest(
    (a, pose_a): (&dyn Shape, &Pose),
    (b, pose_b): (&dyn Shape, &Pose),
    prediction: f32,
) -> Option<Contact> {
    let Some(capsule) = a.as_capsule() else {
        return contact(pose_a, a, pose_b, b, prediction).ok().flatten();
    };
    let seg = &capsule.segment;
    let at = |t: f32| pose_a.transform_point(seg.a.lerp(seg.b, t));
    let signed = |t: f32| {
        let p = at(t);
        let projection = b.project_point(pose_b, p, false);
        let d = p.distance(projection.point);
        if projection.is_inside { -d } else { d }
    };
    let ratio = 0.5 * (5f32.sqrt() - 1.0);
    let (mut lo, mut hi) = (0.0f32, 1.0f32);
    for _ in 0..GOLDEN_STEPS {
        let (x1, x2) = (hi - ratio * (hi - lo), lo + ratio * (hi - lo));
        if signed(x1) <= signed(x2) {
            hi = x2;
        } else {
            lo = x1;
        }
    }
    let centre = Pose::from_translation(at(0.5 * (lo + hi)));
    contact(&centre, &Ball::new(capsule.radius), pose_b, b, prediction)
        .ok()
        .flatten()
}

/// Steps of the golden-section search along a capsule's axis (the bracket shrinks to
/// 0.618³⁰ ≈ 5·10⁻⁷ of the axis).
const GOLDEN_STEPS: usize = 30;

/// Closer than this \[m\], two contact points are the same.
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

/// The enabled, non-sensor Rapier colliders of the body `entity`. While the hydrodynamic
/// bodies are `parked` (their Rapier bodies disabled, and so their colliders; no collider is
/// disabled in the world then), every collider of theirs counts as enabled.
pub(crate) fn colliders<'a>(
    ctx: &'a RapierContext,
    entity: Entity,
    parked: bool,
) -> impl Iterator<Item = &'a RapierCollider> + 'a {
    let body = ctx
        .rigidbody_set
        .entity2body()
        .get(&entity)
        .and_then(|h| ctx.rigidbody_set.bodies.get(*h));
    body.into_iter()
        .flat_map(|b| b.colliders().iter())
        .filter_map(|h| ctx.colliders.colliders.get(*h))
        .filter(move |c| (parked || c.is_enabled()) && !c.is_sensor())
}

/// The pose of the body origin at the start of the step in Rapier's world.
fn start_pose(start: &VehicleState, origin: &Vector3<f64>) -> Pose {
    Pose::from_parts(
        ned_to_bevy(&(start.position - origin)),
        crate::frames::attitude_to_bevy(&start.attitude),
    )
}

/// The body's convex pieces at its start pose: each of its Rapier colliders, a compound cut
/// into its children.
fn pieces<'a>(
    colliders: impl Iterator<Item = &'a RapierCollider>,
    start: &VehicleState,
    origin: &Vector3<f64>,
) -> Vec<Piece<'a>> {
    let at = start_pose(start, origin);
    let mut out = Vec::new();
    for collider in colliders {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::sensors::SplitMix64;

    /// The keys compare as `f32::total_cmp` does, signed zeros, infinities, subnormals and
    /// NaNs included.
    #[test]
    fn sweep_keys_order_as_total_cmp() {
        let xs = [
            f32::NEG_INFINITY,
            f32::MIN,
            -1.5,
            -f32::MIN_POSITIVE,
            -1e-45,
            -0.0,
            0.0,
            1e-45,
            f32::MIN_POSITIVE,
            2.0,
            f32::MAX,
            f32::INFINITY,
            f32::NAN,
            -f32::NAN,
        ];
        for a in xs {
            for b in xs {
                assert_eq!(sweep_key(a).cmp(&sweep_key(b)), a.total_cmp(&b), "{a} {b}");
            }
        }
    }

    /// A box of half-size `h` around `c`.
    fn shape(c: Vec3, h: f32) -> BodyShape<'static> {
        BodyShape {
            pieces: Vec::new(),
            aabb: Aabb::new(c - Vec3::splat(h), c + Vec3::splat(h)),
            com: Vector3::zeros(),
            prediction: 0.0,
        }
    }

    /// The sweep finds exactly the pairs that a test of every pair finds, in index order:
    /// random boxes (many on the same x, as in a grid), some bodies without a shape, their
    /// number changing.
    #[test]
    fn the_sweep_finds_every_overlapping_pair_and_no_other() {
        let mut rng = SplitMix64::new(11);
        for round in 0..20 {
            let shapes: Vec<Option<BodyShape>> = (0..150 + 10 * round)
                .map(|_| {
                    let mut at = || (rng.uniform() * 20.0).floor() as f32;
                    let c = Vec3::new(at(), at() * 0.5, at() * 0.5);
                    let h = 0.2 + rng.uniform() as f32;
                    (rng.uniform() > 0.1).then(|| shape(c, h))
                })
                .collect();
            let mut all = Vec::new();
            for i in 0..shapes.len() {
                for j in i + 1..shapes.len() {
                    if let (Some(a), Some(b)) = (&shapes[i], &shapes[j])
                        && a.aabb.intersects(&b.aabb)
                    {
                        all.push((i, j));
                    }
                }
            }
            assert!(!all.is_empty(), "round {round} has no pair to find");
            assert_eq!(overlapping_pairs(&shapes), all, "round {round}");
        }
    }
}

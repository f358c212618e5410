//! Basins: where the arena's vehicles meet fixed geometry and each other.
//!
//! A basin is what one Bevy world holds: its fixed colliders (a scenario's seabed, boxes, any
//! shape parry knows), its vehicles, and its floating origin. Vehicles in one basin may touch
//! each other; vehicles in different basins never do (a training arena's episodes are a basin
//! each, or open water). The contacts are the plugin's: the points from parry at the bodies'
//! start poses (`plugins::contact_points::find_points`, the same pieces, probes and prediction),
//! the full-mass solve and the end state (`plugins::contacts::Solved`), the end-of-step
//! divergence rule, all in the f32 frame a Bevy world would hold them in: Rapier's colliders
//! built from the same `Collider`s (the hull's, the seabed's), placed as bevy_rapier places them,
//! and moved with the basin's origin as the plugin's floating origin moves a world. So a vehicle
//! on the seabed here and through Bevy + Rapier ends each step with the same bits
//! (`tests/tests/arena.rs`).
//!
//! A DVL's beam meets the basin's fixed colliders, cast as Rapier's query pipeline casts it.
//! It does not see the basin's other vehicles (through Bevy it sees them where Rapier moved
//! them, which the arena does not step): a scenario with a DVL and a fleet is refused.

use std::sync::Arc;

use bevy::prelude::{GlobalTransform, Transform};
use bevy_hydrodynamics::ContactForces;
use bevy_hydrodynamics::FloatingOrigin;
use bevy_hydrodynamics::frames::state_to_bevy;
use bevy_hydrodynamics::model::sensors::DvlSpec;
use bevy_hydrodynamics::model::{ActuatorState, Environment, VehicleModel, VehicleState};
use bevy_hydrodynamics::plugins::contact_points::{self, Bound, Obstacle};
use bevy_hydrodynamics::plugins::contacts::{ContactMember, Solved};
use bevy_hydrodynamics::plugins::sensors::dvl_beam;
use bevy_hydrodynamics::spawn::hull_collider;
use bevy_rapier3d::parry::math::Pose;
use bevy_rapier3d::parry::query::Ray;
use bevy_rapier3d::prelude::Collider;
use bevy_rapier3d::rapier::prelude::{Collider as RapierCollider, ColliderBuilder};

/// The subdivisions of a scaled shape that becomes a convex polyhedron (bevy_rapier's
/// `RapierConfiguration::scaled_shape_subdivision` by default).
const SCALED_SHAPE_SUBDIVISION: u32 = 10;

/// A body of water with its own fixed geometry and floating origin (module docs).
#[derive(Clone, Default)]
pub(super) struct Basin {
    /// Where its Rapier-like world's origin lies (as a Bevy world's [`FloatingOrigin`]).
    pub origin: FloatingOrigin,
    /// Its fixed colliders at their place in its world now, with their `Transform` now and at
    /// the start.
    obstacles: Vec<Fixed>,
    /// Its vehicles, by index in the arena.
    pub members: Vec<usize>,
}

/// A fixed collider of a basin.
#[derive(Clone)]
struct Fixed {
    collider: RapierCollider,
    transform: Transform,
    initial: Transform,
}

impl Fixed {
    /// `collider` at `transform`, as bevy_rapier builds a collider on a `RigidBody::Fixed`
    /// (its shape scaled by the `GlobalTransform`'s scale, its pose from it; Rapier's default
    /// friction, restitution and groups).
    fn new(collider: &Collider, transform: Transform) -> Self {
        let mut scaled = collider.clone();
        let scale = GlobalTransform::from(transform).compute_transform().scale;
        scaled.set_scale(scale, SCALED_SHAPE_SUBDIVISION);
        let mut fixed = Self {
            collider: ColliderBuilder::new(scaled.raw.clone()).build(),
            transform,
            initial: transform,
        };
        fixed.place(transform);
        fixed
    }

    /// Moves it to `transform`, as bevy_rapier hands a fixed body's changed `Transform` to
    /// Rapier.
    fn place(&mut self, transform: Transform) {
        self.transform = transform;
        let t = GlobalTransform::from(transform).compute_transform();
        self.collider
            .set_position(Pose::from_parts(t.translation, t.rotation));
    }
}

/// A vehicle's shape for the contacts: its hull's collider as Rapier holds it, and the sphere
/// around it.
pub(super) struct Geometry {
    colliders: Vec<RapierCollider>,
    bound: Option<Bound>,
}

impl Geometry {
    /// The geometry of `model`'s hull ([`hull_collider`], as `hydro_body_bundle` gives it).
    pub fn of(model: &VehicleModel) -> Self {
        let colliders = vec![ColliderBuilder::new(hull_collider(model).raw.clone()).build()];
        let bound = contact_points::bound_of(colliders.iter());
        Self { colliders, bound }
    }
}

/// A vehicle's part in its basin: which basin, its shape, where it started the step, and what
/// the contacts did to it over the last.
pub(super) struct Placed {
    pub basin: usize,
    pub geometry: Arc<Geometry>,
    pub start: VehicleState,
    pub forces: ContactForces,
}

/// What a basin's contact step reads of its vehicles, by index in the arena.
pub(super) struct Vehicles<'a> {
    pub models: &'a [Arc<VehicleModel>],
    pub environments: &'a [Environment],
    pub states: &'a [VehicleState],
    pub actuators: &'a [ActuatorState],
    pub placed: &'a [Option<Box<Placed>>],
    pub held: &'a [bool],
    pub diverged: &'a [Option<super::ArenaDivergence>],
    pub kinds: &'a [&'static str],
}

impl Vehicles<'_> {
    /// Whether vehicle `i` took this step (not held, not diverged).
    fn stepped(&self, i: usize) -> bool {
        !self.held[i] && self.diverged[i].is_none()
    }

    /// Vehicle `i`'s actuators' acting states.
    fn acting(&self, i: usize) -> &[f64] {
        &self.actuators[i].acting
    }
}

/// A vehicle's end of the step under the contacts, and what they did.
pub(super) type Ended = (usize, VehicleState, ContactForces);

impl Basin {
    /// Adds a fixed collider at `transform` (Bevy axes, the basin's world origin at the NED
    /// origin, as a Bevy world spawns it).
    pub fn add(&mut self, collider: &Collider, transform: Transform) {
        self.obstacles.push(Fixed::new(collider, transform));
    }

    /// Whether its vehicles can touch anything (a fixed collider, or each other).
    pub fn has_contacts(&self) -> bool {
        !self.obstacles.is_empty() || self.members.len() > 1
    }

    /// Back to its start: the origin at the NED origin, its colliders where they were added.
    pub fn reset(&mut self) {
        self.origin = FloatingOrigin::default();
        for o in &mut self.obstacles {
            let initial = o.initial;
            o.place(initial);
        }
    }

    /// The plugin's floating origin, at the start of a step: where its vehicles' mean position
    /// `mean` [m, NED] lies far from the origin, the origin moves to it and its colliders back.
    pub fn recentre(&mut self, mean: &nalgebra::Vector3<f64>) {
        if let Some(moved) = self.origin.recentre(mean) {
            for o in &mut self.obstacles {
                let mut t = o.transform;
                t.translation -= moved;
                o.place(t);
            }
        }
    }

    /// What a DVL `spec` on a vehicle at `state` reads of the basin's fixed colliders: the
    /// altitude its beam meets one at \[m\], as Rapier's query pipeline casts it; `None` beyond
    /// its reach.
    pub fn altitude(&self, state: &VehicleState, spec: &DvlSpec) -> Option<f64> {
        let (translation, rotation, ..) =
            state_to_bevy(state, &nalgebra::Vector3::zeros(), &self.origin.ned());
        let transform = Transform::from_translation(translation).with_rotation(rotation);
        let (origin, down, reach) = dvl_beam(&transform, spec);
        let ray = Ray::new(origin, down);
        let mut best: Option<f32> = None;
        for o in &self.obstacles {
            let within = best.unwrap_or(reach);
            if let Some(t) = o
                .collider
                .shape()
                .cast_ray(o.collider.position(), &ray, within, true)
                && best.is_none_or(|b| t < b)
            {
                best = Some(t);
            }
        }
        best.filter(|t| *t < reach).map(f64::from)
    }

    /// The contacts of its vehicles over a step of `dt` \[s\] that ended freely at their
    /// `states`: the end and the contacts' report of each vehicle they moved (the others keep
    /// their free end to the bit).
    pub fn contacts(&self, v: &Vehicles, dt: f64) -> Vec<Ended> {
        let origin = self.origin.ned();
        let mut members: Vec<ContactMember> = Vec::new();
        let mut index: Vec<usize> = Vec::new();
        let mut shapes = Vec::new();
        for &i in &self.members {
            let Some(placed) = v.placed[i].as_deref().filter(|_| v.stepped(i)) else {
                continue;
            };
            let model = &v.models[i];
            let member = ContactMember {
                model: model.clone(),
                rapier: model.contact_mass_at(
                    v.acting(i),
                    v.environments[i].density,
                    Some(v.kinds),
                ),
                start: placed.start,
                free: v.states[i],
            };
            let ends = (&member.start, &member.free);
            let r_g = &member.rapier.r_g;
            let shape = placed
                .geometry
                .bound
                .map(|b| contact_points::body_shape(&b, ends, r_g, &origin, dt));
            shapes.push(shape);
            members.push(member);
            index.push(i);
        }
        let obstacles: Vec<Obstacle> = (self.obstacles.iter())
            .map(|o| Obstacle::new(&o.collider))
            .collect();
        let points = contact_points::find_points(&mut shapes, &obstacles, |k, shape| {
            if let Some(placed) = v.placed[index[k]].as_deref() {
                let colliders = placed.geometry.colliders.iter();
                shape.with_pieces(colliders, &members[k].start, &origin);
            }
        });
        if points.is_empty() {
            return Vec::new();
        }
        let acting = |k: usize| Some(v.acting(index[k]));
        let water = |k: usize| &v.environments[index[k]];
        let solved = Solved::new(&members, &points, (acting, water), v.kinds, dt);
        (members.iter().enumerate())
            .filter_map(|(k, m)| {
                let (state, forces) = solved.end(k, m, dt)?;
                Some((index[k], state, forces))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bevy::prelude::Vec3;

    /// A fixed collider is scaled by its transform's scale, as bevy_rapier scales one.
    #[test]
    fn a_fixed_collider_takes_its_transforms_scale() {
        let cube = Collider::cuboid(1.0, 1.0, 1.0);
        let at = Transform::from_xyz(5.0, -3.0, 0.0).with_scale(Vec3::new(2.0, 1.0, 3.0));
        let aabb = Fixed::new(&cube, at).collider.compute_aabb();
        assert_eq!(aabb.mins, Vec3::new(3.0, -4.0, -3.0));
        assert_eq!(aabb.maxs, Vec3::new(7.0, -2.0, 3.0));
    }
}

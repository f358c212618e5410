//! After Rapier's step: the contacts of hydrodynamic bodies, and the hand-back of the plugin's
//! f64 state to Rapier.
//!
//! The plugin integrates every body's state itself ([`EarthPose`], the explicit midpoint rule).
//! Its contacts with fixed geometry (the seabed, walls, rocks) and with other hydrodynamic
//! bodies it resolves itself too, with the full mass matrix M = M_RB + M_A
//! ([`crate::model::contact`]): the points come from parry at the bodies' start poses
//! ([`super::contact_points`]), the impulses from one projected Gauss–Seidel solve with each
//! body's 6×6 inverse mass, and a body's step then ends at its solved velocity
//! ([`contact::end_state`]). A contact that stops the body stops its entrained water too, so a
//! vehicle resting on the seabed presses with its whole net weight, a surge impact takes the
//! impulse of m − X_u̇ (not of the heave mass), friction acts with the full normal force, and
//! no contact adds kinetic energy. A body with no contact in reach, or whose speculative
//! points it does not reach within the step, keeps the free end exactly: free flight does not
//! depend on contacts at all.
//!
//! A body that touches a Rapier body without hydrodynamics that can move (dynamic or
//! kinematic) takes Rapier's end pose and velocity for that step instead, with every
//! hydrodynamic body Rapier moved with it (f32, near the [`FloatingOrigin`]): Rapier resolves
//! that step's contacts on the contact mass of [`RapierMass`] (the
//! heave mass with the entrained water and the inertia with the added rotational inertia);
//! along the body's x axis that scalar mass overstates the surge mass (REMUS: 66 kg against
//! m − X_u̇ = 31.4 kg).
//!
//! The impulse of either path is reported in [`ContactForces`]. Then every body's `Transform`
//! and `Velocity` are set from the f64 state, and Rapier starts the next step from there.

use bevy::ecs::entity::EntityHashMap;
use bevy::prelude::*;
use bevy_rapier3d::prelude::*;
use nalgebra::{Matrix6, Vector3, Vector6};
use std::sync::Arc;

use super::contact_points::{self, BodyShape};
use super::systems::{each_body, effect_list};
use crate::components::*;
use crate::frames::{bevy_to_ned, state_from_bevy};
use crate::model::contact::{self, ContactBody, ContactPoint, ContactSolution};
use crate::model::dynamics::{Actuation, Dynamics, VehicleState};
use crate::model::integrator::enabled_kinds;
use crate::model::kinematics::world_velocity;
use crate::model::math::{ang, lin, stack};
use crate::model::{ContactMass, Environment, VehicleModel};
use crate::rapier::hand_over::write_bevy;
use crate::rapier::stepping::world_inertia;

/// What the hand-back reads and writes of each body.
type FollowQuery<'a> = (
    Entity,
    (&'a HydroBody, &'a RapierMass),
    &'a ActuatorStates,
    &'a mut EarthPose,
    &'a mut Transform,
    &'a mut Velocity,
    &'a mut ContactForces,
    Option<Ref<'a, Collider>>,
);

/// The bounding spheres of the bodies' colliders, measured when Rapier first knows a body's
/// colliders and again whenever its `Collider` changes.
type Bounds = EntityHashMap<contact_points::Bound>;

/// One body of a step's contacts, wherever it is held (a Bevy world, an arena): where it
/// started, where it ends without contacts.
#[derive(Clone, Debug)]
pub struct ContactMember {
    /// Its model.
    pub model: Arc<VehicleModel>,
    /// The rigid body Rapier carries for it now ([`RapierMass`]): its centre of mass is the
    /// point every conversion of the step uses.
    pub rapier: ContactMass,
    /// Its state at the start of the step.
    pub start: VehicleState,
    /// Its state at the end of the plugin's step, without contacts.
    pub free: VehicleState,
}

/// After Rapier's step: a body touching a movable body that is not hydrodynamic takes Rapier's
/// state; the others the plugin's full-mass contact solve against fixed geometry and each
/// other, or the free end of the plugin's step; every body's state is handed back to
/// `Transform` and `Velocity`.
pub fn follow(
    (env, effects): (Res<WaterEnvironment>, Res<HydroEffects>),
    origin: Res<FloatingOrigin>,
    (context, parked): (ReadRapierContext, Res<RapierParked>),
    time: Res<Time>,
    mode: Option<Res<TimestepMode>>,
    mut bounds: Local<Bounds>,
    mut bodies: Query<FollowQuery, Without<Diverged>>,
) {
    let origin = origin.ned();
    let kinds = enabled_kinds(&effect_list(&effects));
    let dt = crate::rapier::timestep::step_length(mode.as_deref(), &time);
    // the room for every body at once (not grown by doubling as they come), in the order of
    // their entities' indices (the order they were spawned in, whatever components each has
    // and whoever left): the contact points' order, and each pair's first body, follow it
    let mut ordered: Vec<(Entity, ContactMember)> = Vec::with_capacity(bodies.iter().len());
    for (entity, (body, held), _, pose, ..) in bodies.iter() {
        if let (Some(start), Some(free)) = (pose.state, pose.free_end) {
            let member = ContactMember {
                model: body.model.clone(),
                rapier: held.of(&body.model),
                start,
                free,
            };
            ordered.push((entity, member));
        }
    }
    ordered.sort_unstable_by_key(|(e, _)| (e.index_u32(), e.generation().to_bits()));
    let (entities, members): (Vec<Entity>, Vec<ContactMember>) = ordered.into_iter().unzip();
    let index: EntityHashMap<usize> = entities.iter().enumerate().map(|(i, e)| (*e, i)).collect();
    let context = context.single().ok();
    let (rapier, solved) = match &context {
        Some(ctx) => {
            let rapier = rapier_stepped(ctx, &entities, &index);
            refresh(&mut bounds, ctx, &bodies, &index, parked.0);
            let points = contact_points_of(
                ctx,
                (&members, &entities, &bounds),
                &rapier,
                (&origin, dt),
                parked.0,
            );
            let solution = (!points.is_empty()).then(|| {
                let acting = |i: usize| bodies.get(entities[i]).ok().map(|b| &b.2.acting[..]);
                Solved::new(&members, &points, (acting, |_| &env.0), &kinds, dt)
            });
            (rapier, solution)
        }
        None => (vec![None; members.len()], None),
    };
    each_body(
        &mut bodies,
        |(entity, _, _, mut pose, mut transform, mut velocity, mut forces, _)| {
            let Some(&i) = index.get(&entity) else {
                return;
            };
            let m = &members[i];
            let contact = solved.as_ref().and_then(|s| s.end(i, m, dt));
            let (state, report) = match (&rapier[i], contact) {
                (Some(touch), _) => rapier_contact(m, dt, &transform, &velocity, &origin, touch),
                (None, Some(end)) => end,
                (None, None) => (m.free, ContactForces::default()),
            };
            forces.set_if_neq(report);
            pose.state = Some(state);
            pose.free_end = None;
            pose.written = Some(write_bevy(
                &state,
                &m.rapier.r_g,
                &origin,
                &mut transform,
                &mut velocity,
            ));
        },
    );
}

/// The contact points of the bodies the plugin solves (those `rapier` leaves to the plugin)
/// with fixed geometry and with each other, at their start poses.
fn contact_points_of(
    ctx: &RapierContext,
    (members, entities, bounds): (&[ContactMember], &[Entity], &Bounds),
    rapier: &[Option<Touch>],
    (origin, dt): (&Vector3<f64>, f64),
    parked: bool,
) -> Vec<ContactPoint> {
    let mut shapes: Vec<Option<BodyShape>> = members
        .iter()
        .zip(entities)
        .zip(rapier)
        .map(|((m, entity), r)| {
            let bound = bounds.get(entity).copied();
            let ends = (&m.start, &m.free);
            bound
                .filter(|_| r.is_none())
                .map(|b| contact_points::body_shape(&b, ends, &m.rapier.r_g, origin, dt))
        })
        .collect();
    let obstacles = contact_points::obstacles(ctx);
    contact_points::find_points(&mut shapes, &obstacles, |i, shape| {
        let colliders = contact_points::colliders(ctx, entities[i], parked);
        shape.with_pieces(colliders, &members[i].start, origin);
    })
}

/// Measures the bounds of the bodies not seen before or whose `Collider` changed, and forgets
/// those of bodies gone (once they are as many as the bodies).
fn refresh(
    bounds: &mut Bounds,
    ctx: &RapierContext,
    bodies: &Query<FollowQuery, Without<Diverged>>,
    index: &EntityHashMap<usize>,
    parked: bool,
) {
    for (entity, .., collider) in bodies.iter() {
        if (!bounds.contains_key(&entity) || collider.is_some_and(|c| c.is_changed()))
            && let Some(bound) = contact_points::bound(ctx, entity, parked)
        {
            bounds.insert(entity, bound);
        }
    }
    if bounds.len() > 2 * index.len() {
        bounds.retain(|e, _| index.contains_key(e));
    }
}

/// A body of the contact solve: its inverse mass in earth axes about the centre of mass at the
/// start pose (with the actuators' acting states `acting` of the enabled `kinds`, where it
/// takes part; none: a body without contacts, left out) in its water `env`, and its free end
/// velocity.
fn contact_body(
    m: &ContactMember,
    acting: Option<&[f64]>,
    env: &Environment,
    kinds: &[&'static str],
) -> ContactBody {
    let model = &m.model;
    let r_g = &m.rapier.r_g;
    let (v, w) = world_velocity(&m.free.attitude, r_g, &m.free.nu);
    let inverse_mass = acting
        .and_then(|acting| {
            let dynamics = Dynamics {
                vehicle: model,
                effects: &[],
                actuation: Actuation::with_kinds(model, acting, env, Some(kinds)),
                environment: env,
                tau_external: Vector6::zeros(),
            };
            let mass = dynamics.mass_matrix(&m.start.body());
            contact::earth_inverse_mass(&mass, r_g, &m.start.attitude)
        })
        .unwrap_or_else(Matrix6::zeros);
    ContactBody {
        inverse_mass,
        velocity: stack(&v, &w),
    }
}

/// The contact solve of a step ([`contact::solve_islands`] with each body's full 6×6 mass), with
/// each body's normal impulse \[N s\] and pushing points.
pub struct Solved {
    solution: ContactSolution,
    bodies: Vec<ContactBody>,
    normal: Vec<(f64, usize)>,
}

impl Solved {
    /// Solves the contact `points` of `members` (a step of `dt` \[s\]; the enabled actuator
    /// `kinds`), each body that takes part with its actuators' acting states and its water
    /// (`acting_of`, `water_of`: by member index).
    pub fn new<'a>(
        members: &[ContactMember],
        points: &[ContactPoint],
        (acting_of, water_of): (
            impl Fn(usize) -> Option<&'a [f64]>,
            impl Fn(usize) -> &'a Environment,
        ),
        kinds: &[&'static str],
        dt: f64,
    ) -> Self {
        let mut involved = vec![false; members.len()];
        for c in points {
            involved[c.a] = true;
            if let Some(b) = c.b {
                involved[b] = true;
            }
        }
        let bodies: Vec<ContactBody> = members
            .iter()
            .zip(&involved)
            .enumerate()
            .map(|(i, (m, involved))| {
                let acting = involved.then(|| acting_of(i)).flatten();
                contact_body(m, acting, water_of(i), kinds)
            })
            .collect();
        let solution = contact::solve_islands(&bodies, points, dt);
        let mut normal = vec![(0.0, 0); bodies.len()];
        for (c, l) in points.iter().zip(&solution.normal_impulse) {
            for i in std::iter::once(c.a).chain(c.b) {
                normal[i].0 += l;
                normal[i].1 += usize::from(*l > 0.0);
            }
        }
        Self {
            solution,
            bodies,
            normal,
        }
    }

    /// Where member `i` (`m`) ends the step of `dt` \[s\] under the contacts
    /// ([`contact::end_state`]), and what they did to it; `None` where they did nothing to it
    /// (it keeps its free end to the bit).
    pub fn end(
        &self,
        i: usize,
        m: &ContactMember,
        dt: f64,
    ) -> Option<(VehicleState, ContactForces)> {
        let s = &self.solution;
        if s.is_idle(i) {
            return None;
        }
        let dv = &s.velocity_change[i];
        let state = contact::end_state(&m.start, &m.free, &m.rapier.r_g, dv, &s.correction[i], dt);
        let report = ContactForces {
            force: lin(&s.impulse[i]) / dt,
            torque: ang(&s.impulse[i]) / dt,
            normal: self.normal[i].0 / dt,
            points: self.normal[i].1,
            work: s.work(&self.bodies, i),
            by_rapier: false,
        };
        Some((state, report))
    }
}

/// Which bodies take Rapier's step: those with Rapier solver contacts with a movable body that
/// is not one of `members` (a dynamic or kinematic body without hydrodynamics), and, through
/// Rapier's contacts, every member touching one of those (Rapier moved them together).
fn rapier_stepped(
    ctx: &RapierContext,
    entities: &[Entity],
    index: &EntityHashMap<usize>,
) -> Vec<Option<Touch>> {
    if !any_other_movable(ctx, index) {
        return vec![None; entities.len()];
    }
    let touches: Vec<(Touch, Vec<usize>)> =
        entities.iter().map(|e| touch(ctx, *e, index)).collect();
    let mut rapier: Vec<Option<Touch>> = touches
        .iter()
        .map(|(t, _)| (t.points > 0).then_some(*t))
        .collect();
    let mut queue: Vec<usize> = (0..entities.len())
        .filter(|i| rapier[*i].is_some())
        .collect();
    while let Some(i) = queue.pop() {
        for &j in &touches[i].1 {
            if rapier[j].is_none() {
                rapier[j] = Some(touches[j].0);
                queue.push(j);
            }
        }
    }
    rapier
}

/// Whether Rapier's world holds a body that can move (dynamic or kinematic) and is not one of
/// the hydrodynamic bodies in `index`: without one, no body takes Rapier's step, and the
/// per-body search of [`touch`] is skipped.
fn any_other_movable(ctx: &RapierContext, index: &EntityHashMap<usize>) -> bool {
    ctx.rigidbody_set.bodies.iter().any(|(_, b)| {
        // a body Rapier holds for no entity (its user data not one) counts as another
        let entity = Entity::try_from_bits(b.user_data as u64);
        !b.is_fixed() && entity.is_none_or(|e| !index.contains_key(&e))
    })
}

/// Rapier's contacts of one body with bodies that can move, in the step.
#[derive(Clone, Copy, Debug, Default)]
struct Touch {
    /// Solver contact points.
    points: usize,
    /// Mean of their normals, unit, from the body to the other side (earth axes).
    normal: Vector3<f64>,
}

/// The solver contacts Rapier found this step between `entity` and movable bodies that are
/// not hydrodynamic (dynamic or kinematic; fixed geometry and the hydrodynamic bodies in `index`
/// are the plugin's), and the hydrodynamic bodies it had solver contacts with.
fn touch(ctx: &RapierContext, entity: Entity, index: &EntityHashMap<usize>) -> (Touch, Vec<usize>) {
    let (mut t, mut neighbours) = (Touch::default(), Vec::new());
    let set = &ctx.rigidbody_set.bodies;
    for pair in ctx.contact_pairs_with(entity) {
        for manifold in pair.manifolds() {
            let n = manifold.num_solver_contacts();
            if n == 0 {
                continue;
            }
            let first = manifold.rigid_body1() == Some(entity);
            let (other, handle) = if first {
                (manifold.rigid_body2(), manifold.raw.data.rigid_body2)
            } else {
                (manifold.rigid_body1(), manifold.raw.data.rigid_body1)
            };
            if let Some(j) = other.and_then(|e| index.get(&e)) {
                neighbours.push(*j);
                continue;
            }
            if handle.and_then(|h| set.get(h)).is_none_or(|b| b.is_fixed()) {
                continue;
            }
            let sign = if first { 1.0 } else { -1.0 };
            t.points += n;
            t.normal += sign * n as f64 * bevy_to_ned(manifold.normal());
        }
    }
    t.normal = t.normal.try_normalize(0.0).unwrap_or_default();
    (t, neighbours)
}

/// A body's state after a step in contact with a movable body: Rapier's end pose and velocity
/// (`transform`, `velocity` after its write-back), and the impulse its contacts gave the body
/// about the centre of mass, `P = (m_c Δv_G, I_c,world Δω)` against the free end of the step
/// [N s, N m s] (earth axes), with the kinetic energy it changed on the contact mass.
fn rapier_contact(
    member: &ContactMember,
    dt: f64,
    transform: &Transform,
    velocity: &Velocity,
    origin: &Vector3<f64>,
    touch: &Touch,
) -> (VehicleState, ContactForces) {
    let body = &member.rapier;
    let r_g = &body.r_g;
    let rigid = state_from_bevy(transform, velocity, r_g, origin);
    let (v, w) = world_velocity(&rigid.attitude, r_g, &rigid.nu);
    let (v_free, w_free) = world_velocity(&member.free.attitude, r_g, &member.free.nu);
    let mass = body.mass;
    let inertia = world_inertia(&member.start.attitude, &body.inertia);
    let impulse: Vector6<f64> = stack(&(mass * (v - v_free)), &(inertia * (w - w_free)));
    let energy = |v: &Vector3<f64>, w: &Vector3<f64>| {
        0.5 * (mass * v.norm_squared() + w.dot(&(inertia * w)))
    };
    let report = ContactForces {
        force: lin(&impulse) / dt,
        torque: ang(&impulse) / dt,
        normal: -lin(&impulse).dot(&touch.normal) / dt,
        points: touch.points,
        work: energy(&v, &w) - energy(&v_free, &w_free),
        by_rapier: true,
    };
    (rigid, report)
}

//! After Rapier's step: the contacts of hydrodynamic bodies, solved with the full mass matrix
//! ([`crate::model::contact`]), and the hand-back of the plugin's f64 state to Rapier.
//!
//! Rapier finds the contacts at the start of its step, from the pose the plugin gave it (its
//! solver contacts: points on each body, the normal, the friction). Its own solution for a
//! hydrodynamic body used the rigid mass only and is dropped: the body's end state is the free
//! end of the plugin's step plus what [`contact::solve`] makes of those contacts. A body with no
//! contact keeps the free end exactly, so free flight does not depend on Rapier at all. Then
//! every body's `Transform` and `Velocity` are set from the f64 state, and Rapier starts the
//! next step from there.
//!
//! The other side of a contact is another hydrodynamic body (both solved together), or an
//! obstacle that does not move under the contact: fixed and kinematic bodies, and, as an
//! approximation, dynamic bodies without hydrodynamics (Rapier moves those with its own
//! impulse; the vehicle meets them as it would a kinematic body).

use bevy::ecs::entity::EntityHashMap;
use bevy::prelude::*;
use bevy_rapier3d::plugin::ContactManifoldView;
use bevy_rapier3d::prelude::*;
use nalgebra::{UnitQuaternion, Vector3, Vector6};

use super::systems::write_bevy;
use crate::components::*;
use crate::frames::bevy_to_ned;
use crate::model::contact::{self, ContactBody, ContactPoint};
use crate::model::dynamics::{Actuation, Dynamics, VehicleState};
use crate::model::kinematics::{body_velocity, world_velocity};
use crate::model::math::{ang, lin, stack};
use crate::model::stepping::world_inertia;

/// Largest offset across the normal between the two sides of a contact point [m].
const MAX_TANGENTIAL_OFFSET: f64 = 0.01;

/// What the hand-back reads and writes of each body.
type FollowQuery<'a> = (
    Entity,
    &'a HydroBody,
    &'a ActuatorStates,
    &'a mut EarthPose,
    &'a mut Transform,
    &'a mut Velocity,
    &'a mut ContactForces,
);

/// One body of the solve: its start and free end.
struct Participant {
    entity: Entity,
    start: VehicleState,
    end: VehicleState,
    /// Centre of mass at the start, relative to the world origin [m, NED].
    com: Vector3<f64>,
    body: ContactBody,
    points: usize,
    /// Whether Rapier found solver contacts for the body this step.
    touched: bool,
}

/// After Rapier's step: contacts, then every body's state handed back to Rapier.
pub fn follow(
    env: Res<WaterEnvironment>,
    settings: Res<HydroSettings>,
    origin: Res<FloatingOrigin>,
    context: ReadRapierContext,
    time: Res<Time>,
    mode: Option<Res<TimestepMode>>,
    mut bodies: Query<FollowQuery, Without<Diverged>>,
) {
    let origin = origin.ned();
    let dt = super::systems::step_length(mode.as_deref(), &time);
    let mut solve_bodies = Vec::new();
    let mut index = EntityHashMap::default();
    for (entity, body, actuators, pose, ..) in &bodies {
        let (Some(start), Some(end)) = (pose.state, pose.free_end) else {
            continue;
        };
        let model = &body.model;
        let dynamics = Dynamics {
            vehicle: model,
            effects: &[],
            actuation: Actuation::new(model, &actuators.acting, &env),
            environment: &env,
            tau_external: Vector6::zeros(),
        };
        let m = dynamics.mass_matrix(&start.body());
        let Some(inverse_mass) = contact::earth_inverse_mass(&m, &model.r_g, &start.attitude)
        else {
            continue;
        };
        let (v, w) = world_velocity(&end.attitude, &model.r_g, &end.nu);
        index.insert(entity, solve_bodies.len());
        solve_bodies.push(Participant {
            entity,
            start,
            end,
            com: start.position - origin + start.attitude.transform_vector(&model.r_g),
            body: ContactBody {
                inverse_mass,
                velocity: stack(&v, &w),
            },
            points: 0,
            touched: false,
        });
    }
    let points = match context.single() {
        Ok(ctx) => gather(&ctx, &mut solve_bodies, &index),
        Err(_) => Vec::new(),
    };
    let full_mass = settings.contacts == ContactModel::FullMass;
    let solution = (full_mass && !points.is_empty()).then(|| {
        let list: Vec<ContactBody> = solve_bodies.iter().map(|p| p.body).collect();
        contact::solve(&list, &points, dt)
    });
    for (entity, body, _, mut pose, mut transform, mut velocity, mut forces) in &mut bodies {
        let Some(&i) = index.get(&entity) else {
            continue;
        };
        let p = &solve_bodies[i];
        let model = &body.model;
        let state = match &solution {
            _ if p.touched && !full_mass => {
                // Rapier's contact response, on the rigid mass: its end pose and velocity
                let rigid =
                    crate::frames::state_from_bevy(&transform, &velocity, &model.r_g, &origin);
                let (v_free, w_free) = world_velocity(&p.end.attitude, &model.r_g, &p.end.nu);
                let (v, w) = world_velocity(&rigid.attitude, &model.r_g, &rigid.nu);
                forces.set_if_neq(ContactForces {
                    force: model.mass() * (v - v_free) / dt,
                    torque: world_inertia(&rigid.attitude, &model.inertia_cg()) * (w - w_free) / dt,
                    normal: f64::NAN,
                    points: 0,
                });
                rigid
            }
            Some(s) if p.points > 0 => {
                let normal: f64 = points
                    .iter()
                    .zip(&s.normal_impulse)
                    .filter(|(c, _)| c.a == i || c.b == Some(i))
                    .map(|(_, l)| l)
                    .sum();
                forces.set_if_neq(ContactForces {
                    force: lin(&s.impulse[i]) / dt,
                    torque: ang(&s.impulse[i]) / dt,
                    normal: normal / dt,
                    points: p.points,
                });
                with_contacts(p, &model.r_g, &s.velocity_change[i], &s.correction[i], dt)
            }
            _ => {
                forces.set_if_neq(ContactForces::default());
                p.end
            }
        };
        debug_assert_eq!(p.entity, entity);
        pose.state = Some(state);
        pose.free_end = None;
        pose.written = Some(write_bevy(
            &state,
            &model.r_g,
            &origin,
            &mut transform,
            &mut velocity,
        ));
    }
}

/// The end state of a body with contacts: the free end's centre-of-mass velocity changed by
/// `dv`, and the pose moved from the start by that end velocity over the step (symplectic Euler,
/// as a rigid-body engine integrates contacts, and as the speculative contact rows assume:
/// a gap d closed by v_n dt ≤ d) plus the penetration `correction`. (The free step's midpoint
/// displacement, dt v_mid, would leave a body at rest on the seabed with a velocity of ½ g' dt
/// into it, where g' is its free acceleration.)
fn with_contacts(
    p: &Participant,
    r_g: &Vector3<f64>,
    dv: &Vector6<f64>,
    correction: &Vector6<f64>,
    dt: f64,
) -> VehicleState {
    let (start, end) = (&p.start, &p.end);
    let (v, w) = world_velocity(&end.attitude, r_g, &end.nu);
    let (v, w) = (v + lin(dv), w + ang(dv));
    let com = start.position + start.attitude.transform_vector(r_g) + dt * v + lin(correction);
    let attitude = UnitQuaternion::from_scaled_axis(dt * w + ang(correction)) * start.attitude;
    VehicleState {
        position: com - attitude.transform_vector(r_g),
        attitude,
        nu: body_velocity(&attitude, r_g, &v, &w),
    }
}

/// The contact points of the bodies in `index`, from Rapier's solver contacts, at the bodies'
/// start poses.
fn gather(
    ctx: &RapierContext,
    bodies: &mut [Participant],
    index: &EntityHashMap<usize>,
) -> Vec<ContactPoint> {
    let mut points = Vec::new();
    for i in 0..bodies.len() {
        let entity = bodies[i].entity;
        for pair in ctx.contact_pairs_with(entity) {
            for manifold in pair.manifolds() {
                manifold_points(ctx, &manifold, i, bodies, index, &mut points);
            }
        }
    }
    points
}

/// A body-side anchor (Bevy axes, about the centre of mass, body-local) at the body's start
/// pose [m, NED, relative to the world origin].
fn anchor_at(p: &Participant, anchor: Vec3) -> Vector3<f64> {
    p.com + p.start.attitude.transform_vector(&bevy_to_ned(anchor))
}

/// The points of one manifold touching body `i`.
fn manifold_points(
    ctx: &RapierContext,
    manifold: &ContactManifoldView,
    i: usize,
    bodies: &mut [Participant],
    index: &EntityHashMap<usize>,
    points: &mut Vec<ContactPoint>,
) {
    let me = bodies[i].entity;
    let first = manifold.rigid_body1() == Some(me);
    let other = if first {
        manifold.rigid_body2()
    } else {
        manifold.rigid_body1()
    };
    let other_index = other.and_then(|e| index.get(&e).copied());
    // a pair of two solved bodies is taken once, from its first body
    if other_index.is_some() && !first {
        return;
    }
    let dominance = manifold.relative_dominance();
    // a body that dominates the other is not moved by the contact
    if (first && dominance > 0) || (!first && dominance < 0) {
        return;
    }
    let data = &manifold.raw.data;
    let sign = if first { 1.0 } else { -1.0 };
    let normal = sign * bevy_to_ned(manifold.normal());
    let set = &ctx.rigidbody_set.bodies;
    let other_handle = if first {
        data.rigid_body2
    } else {
        data.rigid_body1
    };
    for sc in manifold.solver_contacts() {
        bodies[i].touched = true;
        if let Some(j) = other_index {
            bodies[j].touched = true;
        }
        let raw = sc.raw;
        let (mine, theirs) = if first {
            (raw.anchor1, raw.anchor2)
        } else {
            (raw.anchor2, raw.anchor1)
        };
        let p_me = anchor_at(&bodies[i], mine);
        let rapier_points = data.solver_contact_world_points(raw, set);
        let (p_other, obstacle_velocity) = match other_index {
            Some(j) => (anchor_at(&bodies[j], theirs), Vector3::zeros()),
            None => {
                let p = bevy_to_ned(if first {
                    rapier_points.1
                } else {
                    rapier_points.0
                });
                let v = other_handle
                    .and_then(|h| set.get(h))
                    .filter(|rb| !rb.is_fixed())
                    .map_or(Vector3::zeros(), |rb| {
                        bevy_to_ned(rb.velocity_at_point(crate::frames::ned_to_bevy(&p)))
                    });
                (p, v)
            }
        };
        // a point whose two sides are not across the normal from each other is not a contact
        // (Rapier 0.35 can hand one with a stale far side: one 22 m off a REMUS resting on the
        // seabed, which sank the vehicle through it)
        let gap = p_other - p_me;
        if (gap - normal * gap.dot(&normal)).norm() > MAX_TANGENTIAL_OFFSET {
            continue;
        }
        let point = 0.5 * (p_me + p_other);
        points.push(ContactPoint {
            a: i,
            b: other_index,
            normal,
            r_a: point - bodies[i].com,
            r_b: other_index.map_or(Vector3::zeros(), |j| point - bodies[j].com),
            obstacle_velocity,
            separation: (p_other - p_me).dot(&normal),
            friction: sc.friction() as f64,
        });
        bodies[i].points += 1;
        if let Some(j) = other_index {
            bodies[j].points += 1;
        }
    }
}

//! After Rapier's step: the contacts of hydrodynamic bodies, and the hand-back of the plugin's
//! f64 state to Rapier.
//!
//! The plugin integrates every body's state itself ([`EarthPose`], the explicit midpoint rule).
//! Its contacts with fixed geometry (the seabed, walls, rocks) it resolves itself too, with the
//! full mass matrix M = M_RB + M_A ([`crate::model::contact`]): the points come from parry at
//! the body's start pose ([`super::fixed_contacts`]), the impulses from a projected
//! Gauss–Seidel solve with the body's 6×6 inverse mass, and the step then ends at the solved
//! velocity ([`contact::end_state`]). A contact that stops the body stops its entrained water
//! too, so a vehicle resting on the seabed presses with its whole net weight, a surge impact
//! takes the impulse of m − X_u̇ (not of the heave mass), friction acts with the full normal
//! force, and no contact adds kinetic energy. A body with no fixed contact in reach, or whose
//! speculative points it does not reach within the step, keeps the free end exactly: free
//! flight does not depend on contacts at all.
//!
//! A body that touches a body that can move (another vehicle, a dynamic or kinematic body)
//! takes Rapier's end pose and velocity for that step instead (f32, near the
//! [`FloatingOrigin`]): Rapier resolves that step's contacts, fixed ones included, on the
//! contact mass of [`crate::model::VehicleModel::contact_mass`] (the heave mass with the
//! entrained water and the inertia with the added rotational inertia); along the body's x axis
//! that scalar mass overstates the surge mass (REMUS: 66 kg against m − X_u̇ = 31.4 kg).
//!
//! The impulse of either path is reported in [`ContactForces`]. Then every body's `Transform`
//! and `Velocity` are set from the f64 state, and Rapier starts the next step from there.

use bevy::prelude::*;
use bevy_rapier3d::prelude::*;
use nalgebra::{Vector3, Vector6};

use super::fixed_contacts::{self, Obstacle};
use super::systems::write_bevy;
use crate::components::*;
use crate::frames::{bevy_to_ned, state_from_bevy};
use crate::model::VehicleModel;
use crate::model::contact::{self, ContactBody};
use crate::model::dynamics::{Actuation, Dynamics, VehicleState};
use crate::model::kinematics::world_velocity;
use crate::model::math::{ang, lin, stack};
use crate::model::stepping::world_inertia;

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

/// One step of a body: where it started, where it ends without contacts, how long it is [s].
#[derive(Clone, Copy)]
struct Step {
    start: VehicleState,
    free: VehicleState,
    dt: f64,
}

/// After Rapier's step: a body touching a movable body takes Rapier's state, one touching
/// fixed geometry the plugin's full-mass contact solve, the others the free end of the
/// plugin's step; every body's state is handed back to `Transform` and `Velocity`.
pub fn follow(
    env: Res<WaterEnvironment>,
    origin: Res<FloatingOrigin>,
    context: ReadRapierContext,
    time: Res<Time>,
    mode: Option<Res<TimestepMode>>,
    mut bodies: Query<FollowQuery, Without<Diverged>>,
) {
    let origin = origin.ned();
    let dt = super::systems::step_length(mode.as_deref(), &time);
    let context = context.single().ok();
    let obstacles = context
        .as_ref()
        .map_or_else(Vec::new, |c| fixed_contacts::obstacles(c));
    for (entity, body, actuators, mut pose, mut transform, mut velocity, mut forces) in &mut bodies
    {
        let (Some(start), Some(free)) = (pose.state, pose.free_end) else {
            continue;
        };
        let model = &body.model;
        let step = Step { start, free, dt };
        let touch = context
            .as_ref()
            .map_or(Touch::default(), |c| touch(c, entity));
        let (state, report) = match &context {
            Some(_) if touch.points > 0 => {
                rapier_contact(model, &step, &transform, &velocity, &origin, &touch)
            }
            Some(ctx) => {
                let dynamics = Dynamics {
                    vehicle: model,
                    effects: &[],
                    actuation: Actuation::new(model, &actuators.acting, &env),
                    environment: &env,
                    tau_external: Vector6::zeros(),
                };
                let found = Found {
                    ctx,
                    entity,
                    origin: &origin,
                    obstacles: &obstacles,
                };
                fixed_contact(&dynamics, &step, &found)
            }
            None => (free, ContactForces::default()),
        };
        forces.set_if_neq(report);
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

/// Where a body's fixed contacts are looked for.
struct Found<'a, 'b> {
    ctx: &'a RapierContext<'b>,
    entity: Entity,
    origin: &'a Vector3<f64>,
    obstacles: &'a [Obstacle<'b>],
}

/// A step against fixed geometry, solved with the full mass matrix at the start pose: the end
/// state and what the contacts did. No point, or none the body reaches: the free end, exactly.
fn fixed_contact(dynamics: &Dynamics, step: &Step, found: &Found) -> (VehicleState, ContactForces) {
    let model = dynamics.vehicle;
    let Step { start, free, dt } = *step;
    let points = fixed_contacts::contact_points(
        found.ctx,
        found.entity,
        (&start, &free),
        &model.r_g,
        found.origin,
        found.obstacles,
        dt,
    );
    if points.is_empty() {
        return (free, ContactForces::default());
    }
    let m = dynamics.mass_matrix(&start.body());
    let Some(inverse_mass) = contact::earth_inverse_mass(&m, &model.r_g, &start.attitude) else {
        return (free, ContactForces::default());
    };
    let (v, w) = world_velocity(&free.attitude, &model.r_g, &free.nu);
    let bodies = [ContactBody {
        inverse_mass,
        velocity: stack(&v, &w),
    }];
    let s = contact::solve(&bodies, &points, dt);
    if s.is_idle() {
        return (free, ContactForces::default());
    }
    let state = contact::end_state(
        &start,
        &free,
        &model.r_g,
        &s.velocity_change[0],
        &s.correction[0],
        dt,
    );
    let report = ContactForces {
        force: lin(&s.impulse[0]) / dt,
        torque: ang(&s.impulse[0]) / dt,
        normal: s.normal_impulse.iter().sum::<f64>() / dt,
        points: s.normal_impulse.iter().filter(|l| **l > 0.0).count(),
        work: s.work(&bodies, 0),
        by_rapier: false,
    };
    (state, report)
}

/// Rapier's contacts of one body with bodies that can move, in the step.
#[derive(Clone, Copy, Debug, Default)]
struct Touch {
    /// Solver contact points.
    points: usize,
    /// Mean of their normals, unit, from the body to the other side (earth axes).
    normal: Vector3<f64>,
}

/// The solver contacts Rapier found this step between `entity` and bodies that can move
/// (dynamic or kinematic; fixed geometry is the plugin's, [`fixed_contact`]).
fn touch(ctx: &RapierContext, entity: Entity) -> Touch {
    let mut t = Touch::default();
    let set = &ctx.rigidbody_set.bodies;
    for pair in ctx.contact_pairs_with(entity) {
        for manifold in pair.manifolds() {
            let n = manifold.num_solver_contacts();
            if n == 0 {
                continue;
            }
            let first = manifold.rigid_body1() == Some(entity);
            let data = &manifold.raw.data;
            let other = if first {
                data.rigid_body2
            } else {
                data.rigid_body1
            };
            if other.and_then(|h| set.get(h)).is_none_or(|b| b.is_fixed()) {
                continue;
            }
            let sign = if first { 1.0 } else { -1.0 };
            t.points += n;
            t.normal += sign * n as f64 * bevy_to_ned(manifold.normal());
        }
    }
    t.normal = t.normal.try_normalize(0.0).unwrap_or_default();
    t
}

/// A body's state after a step in contact with a movable body: Rapier's end pose and velocity
/// (`transform`, `velocity` after its write-back), and the impulse its contacts gave the body
/// about the centre of mass, `P = (m_c Δv_G, I_c,world Δω)` against the free end of the step
/// [N s, N m s] (earth axes), with the kinetic energy it changed on the contact mass.
fn rapier_contact(
    model: &VehicleModel,
    step: &Step,
    transform: &Transform,
    velocity: &Velocity,
    origin: &Vector3<f64>,
    touch: &Touch,
) -> (VehicleState, ContactForces) {
    let r_g = &model.r_g;
    let rigid = state_from_bevy(transform, velocity, r_g, origin);
    let (v, w) = world_velocity(&rigid.attitude, r_g, &rigid.nu);
    let (v_free, w_free) = world_velocity(&step.free.attitude, r_g, &step.free.nu);
    let (mass, inertia) = model.contact_mass();
    let inertia = world_inertia(&step.start.attitude, &inertia);
    let impulse: Vector6<f64> = stack(&(mass * (v - v_free)), &(inertia * (w - w_free)));
    let energy = |v: &Vector3<f64>, w: &Vector3<f64>| {
        0.5 * (mass * v.norm_squared() + w.dot(&(inertia * w)))
    };
    let report = ContactForces {
        force: lin(&impulse) / step.dt,
        torque: ang(&impulse) / step.dt,
        normal: -lin(&impulse).dot(&touch.normal) / step.dt,
        points: touch.points,
        work: energy(&v, &w) - energy(&v_free, &w_free),
        by_rapier: true,
    };
    (rigid, report)
}

//! After Rapier's step: the contacts of hydrodynamic bodies, and the hand-back of the plugin's
//! f64 state to Rapier.
//!
//! The plugin integrates every body's state itself ([`EarthPose`], the explicit midpoint rule);
//! Rapier starts each step from that state and resolves contacts. A body that Rapier found no
//! contact for keeps the free end of the plugin's step exactly, so free flight does not depend
//! on Rapier at all. A body in contact takes Rapier's end pose and velocity for that step (f32,
//! near the [`FloatingOrigin`], so as precise 100 km out as at home), with the contact
//! impulse Rapier applied reported in [`ContactForces`]. Then every body's `Transform` and
//! `Velocity` are set from the f64 state, and Rapier starts the next step from there.
//!
//! Rapier's body carries the contact mass of [`crate::model::VehicleModel::contact_mass`]:
//! the mass of the heave direction (body and entrained water) and the inertia with the added
//! rotational inertia, so that a vehicle resting on the seabed presses on it with its whole net
//! weight. Rapier knows one scalar mass only; along the body's x axis the contact mass is the
//! heave one too (REMUS: 66 kg against m − X_u̇ = 31.4 kg), so a surge collision's impulse and
//! the friction needed to hold a surge push are overstated by that ratio. Resolving the contacts
//! with the full 6×6 M ([`crate::model::contact`]) is the next step (see ARCHITECTURE.md).

use bevy::prelude::*;
use bevy_rapier3d::prelude::*;
use nalgebra::{Vector3, Vector6};

use super::systems::write_bevy;
use crate::components::*;
use crate::frames::{bevy_to_ned, state_from_bevy};
use crate::model::VehicleModel;
use crate::model::dynamics::VehicleState;
use crate::model::kinematics::world_velocity;
use crate::model::math::{ang, lin, stack};
use crate::model::stepping::world_inertia;

/// What the hand-back reads and writes of each body.
type FollowQuery<'a> = (
    Entity,
    &'a HydroBody,
    &'a mut EarthPose,
    &'a mut Transform,
    &'a mut Velocity,
    &'a mut ContactForces,
);

/// After Rapier's step: a body in contact takes Rapier's state, the others the free end of the
/// plugin's step; every body's state is handed back to `Transform` and `Velocity`.
pub fn follow(
    origin: Res<FloatingOrigin>,
    context: ReadRapierContext,
    time: Res<Time>,
    mode: Option<Res<TimestepMode>>,
    mut bodies: Query<FollowQuery, Without<Diverged>>,
) {
    let origin = origin.ned();
    let dt = super::systems::step_length(mode.as_deref(), &time);
    let context = context.single().ok();
    for (entity, body, mut pose, mut transform, mut velocity, mut forces) in &mut bodies {
        let (Some(start), Some(end)) = (pose.state, pose.free_end) else {
            continue;
        };
        let model = &body.model;
        let touch = context
            .as_ref()
            .map_or(Touch::default(), |c| touch(c, entity));
        let state = if touch.points > 0 {
            let (state, impulse) =
                rapier_contact(model, &start, &end, &transform, &velocity, &origin);
            forces.set_if_neq(ContactForces {
                force: lin(&impulse) / dt,
                torque: ang(&impulse) / dt,
                normal: -lin(&impulse).dot(&touch.normal) / dt,
                points: touch.points,
            });
            state
        } else {
            forces.set_if_neq(ContactForces::default());
            end
        };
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

/// Rapier's contacts of one body in the step.
#[derive(Clone, Copy, Debug, Default)]
struct Touch {
    /// Solver contact points.
    points: usize,
    /// Mean of their normals, unit, from the body to the other side (earth axes).
    normal: Vector3<f64>,
}

/// The solver contacts Rapier found for `entity` this step.
fn touch(ctx: &RapierContext, entity: Entity) -> Touch {
    let mut t = Touch::default();
    for pair in ctx.contact_pairs_with(entity) {
        for manifold in pair.manifolds() {
            let n = manifold.num_solver_contacts();
            if n == 0 {
                continue;
            }
            let sign = if manifold.rigid_body1() == Some(entity) {
                1.0
            } else {
                -1.0
            };
            t.points += n;
            t.normal += sign * n as f64 * bevy_to_ned(manifold.normal());
        }
    }
    t.normal = t.normal.try_normalize(0.0).unwrap_or_default();
    t
}

/// A body's state after a step in contact: Rapier's end pose and velocity (`transform`,
/// `velocity` after its write-back), and the impulse its contacts gave the body about the
/// centre of mass, `P = (m_c Δv_G, I_c,world Δω)` against the free end of the step [N s,
/// N m s] (earth axes).
fn rapier_contact(
    model: &VehicleModel,
    start: &VehicleState,
    end: &VehicleState,
    transform: &Transform,
    velocity: &Velocity,
    origin: &Vector3<f64>,
) -> (VehicleState, Vector6<f64>) {
    let r_g = &model.r_g;
    let rigid = state_from_bevy(transform, velocity, r_g, origin);
    let (v, w) = world_velocity(&rigid.attitude, r_g, &rigid.nu);
    let (v_free, w_free) = world_velocity(&end.attitude, r_g, &end.nu);
    let (mass, inertia) = model.contact_mass();
    let impulse = stack(
        &(mass * (v - v_free)),
        &(world_inertia(&start.attitude, &inertia) * (w - w_free)),
    );
    (rigid, impulse)
}

//! Parking: Rapier leaves the vehicles out of its step while it has nothing to resolve for them.

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use bevy_rapier3d::prelude::*;

use crate::components::*;
use crate::rapier::hand_over::hand_over_late;
use crate::rapier::wrench::{ApplyInputs, ApplyQuery};

/// Apply, first: whether Rapier leaves the hydrodynamic bodies out of this step
/// ([`RapierParked`]: [`ParkInRapier`] allows it and the world holds nothing of
/// [`NeedsRapier`]), so that [`apply`](crate::rapier::wrench::apply) computes no forces for parked bodies.
pub fn decide_parking(
    needs: NeedsRapier,
    allowed: Res<ParkInRapier>,
    mut parked: ResMut<RapierParked>,
) {
    parked.set_if_neq(RapierParked(allowed.0 && !needs.any()));
}

/// What makes Rapier step the hydrodynamic bodies ([`prepare_rapier_bodies`]).
#[derive(SystemParam)]
pub struct NeedsRapier<'w, 's> {
    others: Query<'w, 's, &'static RigidBody, Without<HydroBody>>,
    diverged: Query<'w, 's, (), (With<HydroBody>, With<Diverged>)>,
    disabled_colliders: Query<'w, 's, (), With<ColliderDisabled>>,
    disabled_bodies: Query<'w, 's, (), (With<HydroBody>, With<RigidBodyDisabled>)>,
    impulse_joints: Query<'w, 's, (), With<ImpulseJoint>>,
    multibody_joints: Query<'w, 's, (), With<MultibodyJoint>>,
    dvls: Query<'w, 's, (), With<crate::plugins::sensors::Dvl>>,
    vehicles: Query<'w, 's, (), With<HydroBody>>,
}

impl NeedsRapier<'_, '_> {
    /// Whether the world holds a movable body without hydrodynamics, a diverged vehicle, a
    /// joint, a disabled collider or a disabled hydrodynamic body, or a DVL beside another
    /// vehicle (its ray cast must see the other vehicles' colliders, which a parked body's are
    /// not).
    pub(crate) fn any(&self) -> bool {
        let dvl_beside_another = !self.dvls.is_empty() && self.vehicles.iter().nth(1).is_some();
        self.others.iter().any(|b| *b != RigidBody::Fixed)
            || !self.diverged.is_empty()
            || !self.disabled_colliders.is_empty()
            || !self.disabled_bodies.is_empty()
            || !self.impulse_joints.is_empty()
            || !self.multibody_joints.is_empty()
            || dvl_beside_another
    }
}

/// After Rapier has created the bodies and before it steps them: every hydrodynamic body's
/// Rapier body gets two settings.
///
/// - Its gyroscopic step is off: Rapier applies an explicit ω × Iω step of its own to every
///   dynamic body, and the model's C_RB already holds that term.
/// - It is disabled (parked, [`RapierParked`]) when Rapier has nothing to resolve for it: the
///   plugin integrates every body itself and solves its contacts with fixed geometry and with
///   other hydrodynamic bodies ([`crate::plugins::contacts`]), so Rapier's integration, broad phase and
///   solver are needed only while the world holds a movable body without hydrodynamics (or a
///   diverged vehicle, which Rapier moves on) or a joint, or while a DVL beside another vehicle
///   casts its ray ([`NeedsRapier`]). Any of these, a `ColliderDisabled`, a hydrodynamic body
///   with `RigidBodyDisabled` (whose colliders the plugin must then tell apart), or
///   [`ParkInRapier`]`(false)` enables them all again, in the step it appears. bevy_rapier
///   keeps a disabled body's pose in sync with its `Transform`, so it resumes from the
///   plugin's state. The state of every body is the same, bit for bit, parked or not (Rapier's
///   end state is replaced by the plugin's). While parked, Rapier's scene queries (ray casts,
///   shape casts, intersections) do not see the vehicles: an app that casts against them sets
///   [`ParkInRapier`]`(false)`.
pub fn prepare_rapier_bodies(
    bodies: Query<
        (
            &RapierRigidBodyHandle,
            &RapierContextEntityLink,
            Has<RigidBodyDisabled>,
        ),
        With<HydroBody>,
    >,
    needs: NeedsRapier,
    (allowed, mut parked): (Res<ParkInRapier>, ResMut<RapierParked>),
    mut sets: Query<&mut RapierRigidBodySet>,
    late: (Commands, ApplyInputs, Query<ApplyQuery, Without<Diverged>>),
) {
    let park = parked.0 && allowed.0 && !needs.any();
    if parked.0 && !park {
        // something that needs Rapier came after Apply, which computed no forces
        hand_over_late(late, &mut sets);
    }
    parked.set_if_neq(RapierParked(park));
    for (handle, link, user_disabled) in &bodies {
        let Ok(mut set) = sets.get_mut(link.0) else {
            continue;
        };
        let Some(rb) = set.bodies.get(handle.0) else {
            continue;
        };
        let gyroscopic = rb.gyroscopic_forces_enabled();
        // a body its user disabled stays as bevy_rapier keeps it (and nothing is parked)
        let enabled = rb.is_enabled() || user_disabled;
        if (gyroscopic || enabled == park)
            && let Some(rb) = set.bodies.get_mut(handle.0)
        {
            rb.enable_gyroscopic_forces(false);
            if enabled == park {
                rb.set_enabled(!park);
            }
        }
    }
}

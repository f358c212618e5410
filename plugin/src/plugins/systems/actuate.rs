//! Actuate: the allocation and the actuators' dynamics over the step.

use bevy::prelude::*;
use bevy_rapier3d::prelude::*;

use crate::components::*;
use crate::model::ContactMass;
use crate::model::dynamics::{VehicleState, current_body};
use crate::model::integrator;
use crate::plugins::systems::{each_body, effect_list};
use crate::rapier::hand_over::write_bevy;
use crate::rapier::timestep::rapier_step;
use crate::spawn::rapier_mass_properties;

/// What the Actuate step reads and writes of each body.
type ActuateQuery<'a> = (
    &'a HydroBody,
    &'a mut EarthPose,
    &'a mut Controls,
    &'a mut ActuatorStates,
    Option<&'a mut Allocation>,
    RapierBody<'a>,
);

/// What the Actuate step keeps of Rapier's body where the actuators change the vehicle's mass.
type RapierBody<'a> = (
    &'a mut RapierMass,
    Option<&'a mut AdditionalMassProperties>,
    &'a mut Transform,
    &'a mut Velocity,
);

/// Actuate: an enabled [`Allocation`] writes the thrusters' commands; then every actuator of
/// an enabled kind moves over the step towards its (clamped) command
/// ([`integrator::actuate`], exactly as the model alone does; the enabled kinds found once,
/// [`integrator::actuate_kinds`]); where they change the vehicle's mass, Rapier's body follows
/// ([`RapierMass`]).
pub fn actuate(
    (env, effects, origin): (
        Res<WaterEnvironment>,
        Res<HydroEffects>,
        Res<FloatingOrigin>,
    ),
    mode: Option<Res<TimestepMode>>,
    time: Res<Time>,
    mut bodies: Query<ActuateQuery, Without<Diverged>>,
) {
    let (dt, _) = rapier_step(mode.as_deref(), &time);
    let kinds = integrator::enabled_kinds(&effect_list(&effects));
    each_body(
        &mut bodies,
        |(body, mut pose, mut controls, mut actuators, allocation, rapier)| {
            let model = &body.model;
            let Some(start) = pose.state else { return };
            if model.actuators.actuators.is_empty() {
                return;
            }
            if let Some((max, why)) = model.actuators.step_too_long(dt) {
                bevy::log::warn_once!(
                    "the fixed step of {dt} s is too long for `{}`: {why}, so it should be at most {max:.6} s",
                    model.spec.name
                );
            }
            if let (Some(mut wanted), Some(allocator)) = (allocation, &model.allocator)
                && wanted.enabled
            {
                if controls.values.len() < model.actuators.channels.len() {
                    *controls = Controls::for_model(model);
                }
                let body = start.body();
                let nu_r = body.nu - current_body(&body.attitude, &env);
                let result = allocator.command(
                    &model.actuators,
                    &wanted.tau,
                    env.density,
                    &nu_r,
                    &mut controls.values,
                );
                wanted.unmet = result.unmet;
                wanted.saturated = result.saturated;
            }
            let input = start.body();
            integrator::actuate_kinds(
                model,
                &kinds,
                &mut actuators.0,
                &controls.values,
                &input,
                &env,
                dt,
            );
            if model.actuators.changes_mass() {
                let now = model.contact_mass_at(&actuators.acting, env.density, Some(&kinds));
                follow_mass(&now, &start, &origin.ned(), &mut pose, rapier);
            }
        },
    );
}

/// Hands Rapier the body's contact mass `now` where it changed (tank water, a shifted
/// battery): its `AdditionalMassProperties`, and the `Velocity` of the new centre of mass from
/// the step's start `start` (Rapier keeps a body's velocity at its centre of mass when that
/// moves, which would move the origin).
fn follow_mass(
    now: &ContactMass,
    start: &VehicleState,
    origin: &nalgebra::Vector3<f64>,
    pose: &mut EarthPose,
    (mut held, props, mut transform, mut velocity): (
        Mut<RapierMass>,
        Option<Mut<AdditionalMassProperties>>,
        Mut<Transform>,
        Mut<Velocity>,
    ),
) {
    // a body spawned without them keeps what Rapier gave it, and the file's centre of mass
    let Some(mut props) = props else { return };
    if held.0.as_ref() == Some(now) {
        return;
    }
    held.0 = Some(*now);
    *props = AdditionalMassProperties::MassProperties(rapier_mass_properties(now));
    pose.written = Some(write_bevy(
        start,
        &now.r_g,
        origin,
        &mut transform,
        &mut velocity,
    ));
}

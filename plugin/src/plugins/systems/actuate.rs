//! Actuate: the allocation and the actuators' dynamics over the step.

use bevy::prelude::*;
use bevy_rapier3d::prelude::*;

use crate::components::*;
use crate::model::dynamics::current_body;
use crate::model::integrator;
use crate::plugins::systems::{each_body, effect_list};
use crate::rapier::timestep::rapier_step;

/// What the Actuate step reads and writes of each body.
type ActuateQuery<'a> = (
    &'a HydroBody,
    &'a EarthPose,
    &'a mut Controls,
    &'a mut ActuatorStates,
    Option<&'a mut Allocation>,
);

/// Actuate: an enabled [`Allocation`] writes the thrusters' commands; then every actuator of
/// an enabled kind moves over the step towards its (clamped) command
/// ([`integrator::actuate`], exactly as the model alone does; the enabled kinds found once,
/// [`integrator::actuate_kinds`]).
pub fn actuate(
    env: Res<WaterEnvironment>,
    effects: Res<HydroEffects>,
    mode: Option<Res<TimestepMode>>,
    time: Res<Time>,
    mut bodies: Query<ActuateQuery, Without<Diverged>>,
) {
    let (dt, _) = rapier_step(mode.as_deref(), &time);
    let kinds = integrator::enabled_kinds(&effect_list(&effects));
    each_body(
        &mut bodies,
        |(body, pose, mut controls, mut actuators, allocation)| {
            let model = &body.model;
            let Some(pose) = pose.state else { return };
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
                let body = pose.body();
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
            let input = pose.body();
            integrator::actuate_kinds(
                model,
                &kinds,
                &mut actuators.0,
                &controls.values,
                &input,
                &env,
                dt,
            );
        },
    );
}

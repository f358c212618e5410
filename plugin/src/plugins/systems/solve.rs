//! Solve: ν̇ from the model and every registered effect, the state advanced over the step.

use bevy::prelude::*;
use bevy_rapier3d::prelude::*;

use crate::components::*;
use crate::model::diagnosis;
use crate::model::dynamics::{Actuation, Dynamics};
use crate::model::effects::acting_effects;
use crate::model::integrator::enabled_kinds;
use crate::plugins::systems::divergence::{Found, body_name, divergence};
use crate::plugins::systems::{each_body, effect_list};
use crate::rapier::timestep::{Contexts, body_stepping};
use crate::rapier::wrench::{WRENCH_BOUND, wrench, wrench_bound};

/// What the Solve step reads and writes of each body.
type SolveQuery<'a> = (
    Entity,
    (&'a HydroBody, &'a RapierMass),
    (
        &'a mut EarthPose,
        &'a ActuatorStates,
        &'a ExternalGeneralizedForce,
    ),
    &'a mut HydroState,
    Option<&'a Name>,
    (
        Option<&'a RapierContextEntityLink>,
        Option<&'a AdditionalSolverIterations>,
    ),
);

/// Solve: ν̇ = M⁻¹(Σ τ − C_RB ν + M_A ν̇_c), and the whole state advanced over the step by
/// [`HydroIntegrator`]'s integrator ([`Dynamics::step`]: by default the explicit midpoint rule)
/// to the free end of the step (contacts come after Rapier's step); marks bodies whose state
/// is no longer finite or physical, or whose wrench for Rapier (`wrench`) would not be finite
/// in f32 (only a body past `wrench_bound`'s `WRENCH_BOUND` = 1e30 has it computed here).
#[allow(clippy::too_many_arguments)]
pub fn solve(
    mut commands: Commands,
    env: Res<WaterEnvironment>,
    effects: Res<HydroEffects>,
    settings: Res<HydroSettings>,
    scheme: Res<HydroIntegrator>,
    count: Res<HydroStepCount>,
    mode: Option<Res<TimestepMode>>,
    time: Res<Time>,
    contexts: Contexts,
    mut bodies: Query<SolveQuery, Without<Diverged>>,
) {
    let list = effect_list(&effects);
    let kinds = enabled_kinds(&list);
    let found = Found::default();
    each_body(
        &mut bodies,
        |(entity, (body, held), (mut pose, actuators, tau_ext), mut state, name, (link, extra))| {
            let stepping = body_stepping(mode.as_deref(), &time, contexts.of(link), extra);
            let model = &body.model;
            let Some(start) = pose.state else { return };
            let input = start.body();
            let acting = acting_effects(&list, model);
            let dynamics = Dynamics {
                vehicle: model,
                effects: &acting,
                actuation: Actuation::of_step(model, &actuators.0, &env, Some(&kinds)),
                environment: &env,
                tau_external: tau_ext.0,
            };
            let (end, step) = dynamics.step(&start, stepping.dt, scheme.0);
            if let Some(reason) = divergence(&start, &end, &step, &settings) {
                let culprit = diagnosis::culprit(&dynamics, &input, &step.nu_mid);
                found.push(
                    entity,
                    body_name(name, body),
                    format!("{reason}; {culprit}"),
                );
                return;
            }
            // the wrench Rapier would take, checked here for every body, parked or not
            let rapier = held.of(model);
            if wrench_bound(&rapier, (&start, &end), stepping.dt) >= WRENCH_BOUND
                && let Err(reason) = wrench(&rapier, (&start, &end), &stepping, &step.nu_dot)
            {
                found.push(entity, body_name(name, body), reason);
                return;
            }
            state.nu_dot = step.nu_dot;
            state.nu_mid = step.nu_mid;
            pose.free_end = Some(end);
        },
    );
    found.mark(&mut commands, bodies.iter().map(|b| b.0), count.0);
}

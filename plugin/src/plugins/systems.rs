//! The systems of the four chained steps: read state, (effects), solve, apply.

use bevy::prelude::*;
use bevy_rapier3d::prelude::*;
use nalgebra::{Vector3, Vector6};

use crate::components::*;
use crate::frames::{attitude_from_bevy, model_state, ned_to_bevy};
use crate::model::Effect;
use crate::model::dynamics::{Actuation, BodyState, Dynamics, StepAcceleration, current_body};
use crate::model::integrator;
use crate::model::kinematics::step_com_acceleration;
use crate::model::math::{ang, lin};

/// Counts fixed steps (first system of [`crate::HydroSystems::ReadState`]).
pub fn count_step(mut count: ResMut<HydroStepCount>) {
    count.0 += 1;
}

/// ReadState: pose from `Transform` (the body origin; not `GlobalTransform`, which is stale
/// between frames) and velocity from Rapier (world, at the centre of mass) → η, ν, ν_r.
pub fn read_state(
    env: Res<WaterEnvironment>,
    mut bodies: Query<(&HydroBody, &Transform, &Velocity, &mut HydroState), Without<Diverged>>,
) {
    for (body, transform, velocity, mut state) in &mut bodies {
        let (attitude, eta, nu) = model_state(&body.model.r_g, transform, velocity);
        state.eta = eta;
        state.nu = nu;
        state.nu_r = nu - current_body(&attitude, &env);
    }
}

/// The step length Rapier integrates with [s].
fn physics_dt(mode: Option<&TimestepMode>, time: &Time) -> f64 {
    match mode {
        Some(TimestepMode::Fixed { dt, .. }) | Some(TimestepMode::Interpolated { dt, .. }) => {
            *dt as f64
        }
        _ => time.delta_secs_f64(),
    }
}

/// Why a state counts as diverged, if it does.
fn divergence(
    nu: &Vector6<f64>,
    nu_dot: &Vector6<f64>,
    settings: &HydroSettings,
) -> Option<String> {
    if !nu.iter().chain(nu_dot.iter()).all(|x| x.is_finite()) {
        return Some(format!(
            "non-finite state: nu = {:?}, nu_dot = {:?}",
            nu.as_slice(),
            nu_dot.as_slice()
        ));
    }
    let (speed, spin) = (lin(nu).norm(), ang(nu).norm());
    if speed > settings.max_speed {
        return Some(format!(
            "speed {speed:.3} m/s exceeds the limit {} m/s",
            settings.max_speed
        ));
    }
    if spin > settings.max_angular_speed {
        return Some(format!(
            "angular speed {spin:.3} rad/s exceeds the limit {} rad/s",
            settings.max_angular_speed
        ));
    }
    None
}

/// The effects as a list of references.
fn effect_list(effects: &HydroEffects) -> Vec<&dyn Effect> {
    effects.0.iter().map(|e| e.as_ref()).collect()
}

/// What the Actuate step reads and writes of each body.
type ActuateQuery<'a> = (
    &'a HydroBody,
    &'a Transform,
    &'a HydroState,
    &'a mut Controls,
    &'a mut ActuatorStates,
    Option<&'a mut Allocation>,
);

/// Actuate: an enabled [`Allocation`] writes the thrusters' commands; then every actuator of
/// an enabled kind moves over the step towards its (clamped) command
/// ([`integrator::actuate`], exactly as the model alone does).
pub fn actuate(
    env: Res<WaterEnvironment>,
    effects: Res<HydroEffects>,
    mode: Option<Res<TimestepMode>>,
    time: Res<Time>,
    mut bodies: Query<ActuateQuery, Without<Diverged>>,
) {
    let dt = physics_dt(mode.as_deref(), &time);
    let list = effect_list(&effects);
    for (body, transform, state, mut controls, mut actuators, allocation) in &mut bodies {
        let model = &body.model;
        if model.actuators.actuators.is_empty() {
            continue;
        }
        if let (Some(mut wanted), Some(allocator)) = (allocation, &model.allocator)
            && wanted.enabled
        {
            if controls.values.len() < model.actuators.channels.len() {
                *controls = Controls::for_model(model);
            }
            let result = allocator.command(
                &model.actuators,
                &wanted.tau,
                env.density,
                &mut controls.values,
            );
            wanted.unmet = result.unmet;
            wanted.saturated = result.saturated;
        }
        let input = BodyState {
            attitude: attitude_from_bevy(transform.rotation),
            depth: state.eta[2],
            nu: state.nu,
        };
        integrator::actuate(
            model,
            &list,
            &mut actuators.0,
            &controls.values,
            &input,
            &env,
            dt,
        );
    }
}

/// What the Solve step reads and writes of each body.
type SolveQuery<'a> = (
    Entity,
    &'a HydroBody,
    &'a Transform,
    &'a ActuatorStates,
    &'a ExternalGeneralizedForce,
    &'a mut HydroState,
    Option<&'a Name>,
);

/// Solve: ν̇ = M⁻¹(Σ τ − C_RB ν + M_A ν̇_c) by the explicit midpoint rule over the step; marks
/// bodies whose state is no longer finite or physical.
#[allow(clippy::too_many_arguments)]
pub fn solve(
    mut commands: Commands,
    env: Res<WaterEnvironment>,
    effects: Res<HydroEffects>,
    settings: Res<HydroSettings>,
    count: Res<HydroStepCount>,
    mode: Option<Res<TimestepMode>>,
    time: Res<Time>,
    contexts: Query<&RapierContextSimulation>,
    mut bodies: Query<SolveQuery, Without<Diverged>>,
) {
    let dt = physics_dt(mode.as_deref(), &time);
    let substeps = contexts
        .iter()
        .next()
        .map_or(1, |c| c.integration_parameters.num_solver_iterations);
    let list = effect_list(&effects);
    for (entity, body, transform, actuators, tau_ext, mut state, name) in &mut bodies {
        let model = &body.model;
        let input = BodyState {
            attitude: attitude_from_bevy(transform.rotation),
            depth: state.eta[2],
            nu: state.nu,
        };
        let dynamics = Dynamics {
            vehicle: model,
            effects: &list,
            actuation: Actuation::new(model, &actuators.acting, &env),
            environment: &env,
            tau_external: tau_ext.0,
        };
        let step = dynamics.step_acceleration(&input, dt, substeps);
        if let Some(reason) = divergence(&state.nu, &step.nu_dot, &settings) {
            let who = name
                .map(|n| n.to_string())
                .unwrap_or_else(|| model.spec.name.clone());
            error!("vehicle `{who}` diverged at step {}: {reason}", count.0);
            commands.entity(entity).insert((
                Diverged {
                    step: count.0,
                    reason,
                },
                ExternalForce::default(),
            ));
            continue;
        }
        state.nu_dot = step.nu_dot;
        state.nu_mid = step.nu_mid;
    }
}

/// Apply: the world force and torque about the centre of mass that make Rapier's rigid body
/// (mass m, inertia I_G, gyroscopic term off) reach exactly ν̇ in its step:
/// `F = m a_G`, `T = I_G,world α`.
pub fn apply(
    mode: Option<Res<TimestepMode>>,
    time: Res<Time>,
    mut bodies: Query<(&HydroBody, &Transform, &HydroState, &mut ExternalForce), Without<Diverged>>,
) {
    let dt = physics_dt(mode.as_deref(), &time);
    for (body, transform, state, mut force) in &mut bodies {
        let model = &body.model;
        let attitude = attitude_from_bevy(transform.rotation);
        let step = StepAcceleration {
            nu_dot: state.nu_dot,
            nu_mid: state.nu_mid,
        };
        let (a, alpha) = step_com_acceleration(&attitude, &model.r_g, &step, dt);
        let r = attitude.to_rotation_matrix();
        let inertia_world = r.matrix() * model.inertia_cg() * r.matrix().transpose();
        let torque: Vector3<f64> = inertia_world * alpha;
        let new = ExternalForce {
            force: ned_to_bevy(&(model.mass() * a)),
            torque: ned_to_bevy(&torque),
        };
        if *force != new {
            *force = new;
        }
    }
}

/// Rapier applies an explicit ω × Iω step of its own to every dynamic body; the model's C_RB
/// already holds that term, so it is switched off for hydrodynamic bodies (runs after Rapier
/// has created the bodies and before it steps them).
pub fn disable_gyroscopic_forces(
    bodies: Query<(&RapierRigidBodyHandle, &RapierContextEntityLink), With<HydroBody>>,
    mut sets: Query<&mut RapierRigidBodySet>,
) {
    for (handle, link) in &bodies {
        let Ok(mut set) = sets.get_mut(link.0) else {
            continue;
        };
        let needs = set
            .bodies
            .get(handle.0)
            .is_some_and(|rb| rb.gyroscopic_forces_enabled());
        if needs && let Some(rb) = set.bodies.get_mut(handle.0) {
            rb.enable_gyroscopic_forces(false);
        }
    }
}

/// Warns once at start-up when Rapier is not on a fixed step.
pub fn warn_if_not_fixed(mode: Option<Res<TimestepMode>>) {
    if let Some(mode) = mode
        && !matches!(*mode, TimestepMode::Fixed { .. })
    {
        warn!(
            "bevy_hydrodynamics: Rapier's TimestepMode is {mode:?}; use TimestepMode::Fixed with the hydrodynamics in the fixed schedule for exact, deterministic steps"
        );
    }
}

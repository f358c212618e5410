//! The systems of the chained steps: read state, (sense, control), actuate, (effects), solve,
//! apply; the contacts and the hand-back to Rapier after its step are in [`super::contacts`].

use std::sync::{Mutex, PoisonError};

use bevy::ecs::batching::BatchingStrategy;
use bevy::ecs::query::{IterQueryData, QueryFilter, QueryItem};
use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use bevy_rapier3d::prelude::*;
use bevy_rapier3d::rapier::dynamics::IntegrationParameters;
use nalgebra::Vector3;

use crate::components::*;
use crate::frames::{ned_to_bevy, state_from_bevy, state_to_bevy};
use crate::model::Effect;
use crate::model::dynamics::{Actuation, Dynamics, StepAcceleration, VehicleState, current_body};
use crate::model::kinematics::world_velocity;
use crate::model::math::{ang, lin};
use crate::model::stepping::{RapierStepping, rapier_torque};
use crate::model::{diagnosis, integrator};

/// From how many bodies a per-body step runs on Bevy's compute task pool
/// ([`Query::par_iter_mut`]) rather than in one loop on the schedule's thread. Measured on two
/// cores (`benches/fleet.rs`, README "Performance"): each parallel step costs ≈ 15–20 µs of
/// task hand-off, and the two cores together do the work only ≈ 1.5 times as fast as one, so
/// 100 REMUS ran 18 % slower in parallel and 1000 7–10 % faster; the break-even is near 250.
pub const PARALLEL_FROM: usize = 256;

/// Batches of bodies per thread of the pool in a parallel step: several, so that a thread that
/// wakes late, or whose core is busy with another process, holds up the step by one small batch
/// while the others take the rest, not by half the bodies.
const BATCHES_PER_THREAD: usize = 8;

/// Runs `f` on every body of `bodies`: in parallel on the compute task pool from
/// [`PARALLEL_FROM`] bodies (with bevy_ecs's `multi_threaded` feature and more than one
/// thread in the pool; else in turn). `f` reads and writes only its own body's components and
/// shared read-only data, so each body's result, bit for bit, is the same whatever the thread
/// count or the order the bodies are taken in; what needs an order (divergences) goes through
/// [`Found`].
pub(crate) fn each_body<'a, 's, D: IterQueryData, F: QueryFilter>(
    bodies: &'a mut Query<'_, 's, D, F>,
    f: impl Fn(QueryItem<'a, 's, D>) + Send + Sync + Clone,
) {
    let n = bodies.iter().size_hint().1.unwrap_or(usize::MAX);
    if n < PARALLEL_FROM {
        bodies.iter_mut().for_each(f);
    } else {
        bodies
            .par_iter_mut()
            .batching_strategy(BatchingStrategy::new().batches_per_thread(BATCHES_PER_THREAD))
            .for_each(f);
    }
}

/// The divergences a per-body loop found (entity, name, reason), which may come from several
/// threads in any order; [`Found::mark`] marks them in the query's own order, the order a
/// serial loop finds them in, so that the commands, the log and so the world are the same
/// whatever the thread count.
#[derive(Default)]
struct Found(Mutex<Vec<(Entity, String, String)>>);

impl Found {
    fn push(&self, entity: Entity, who: String, reason: String) {
        self.0
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .push((entity, who, reason));
    }

    /// Marks the bodies found ([`mark_diverged`]) in the order of `order` (the query's
    /// entities).
    fn mark(self, commands: &mut Commands, order: impl Iterator<Item = Entity>, step: u64) {
        let mut found = self.0.into_inner().unwrap_or_else(PoisonError::into_inner);
        if found.is_empty() {
            return;
        }
        for entity in order {
            if let Some(k) = found.iter().position(|d| d.0 == entity) {
                let (_, who, reason) = found.swap_remove(k);
                mark_diverged(commands, entity, &who, step, reason);
            }
        }
    }
}

/// Counts fixed steps (first system of [`crate::HydroSystems::ReadState`]).
pub fn count_step(mut count: ResMut<HydroStepCount>) {
    count.0 += 1;
}

/// ReadState: the f64 state of [`EarthPose`] → η, ν, ν_r in [`HydroState`]. A new exact pose
/// is placed in Rapier's world (`Transform` and `Velocity`); a body whose `Transform` or
/// `Velocity` someone else changed since the plugin wrote them (a teleport), or that came
/// without a pose, is read from them.
pub fn read_state(
    env: Res<WaterEnvironment>,
    origin: Res<FloatingOrigin>,
    mut bodies: Query<ReadQuery, Without<Diverged>>,
) {
    let origin = origin.ned();
    each_body(
        &mut bodies,
        |(body, mut pose, mut transform, mut velocity, mut state)| {
            let r_g = &body.model.r_g;
            let now = (
                transform.translation,
                transform.rotation,
                velocity.linear,
                velocity.angular,
            );
            let s = match (pose.state, pose.written) {
                (Some(s), Some(w)) if w == now => s,
                (Some(s), None) => {
                    pose.written =
                        Some(write_bevy(&s, r_g, &origin, &mut transform, &mut velocity));
                    s
                }
                _ => {
                    pose.written = Some(now);
                    state_from_bevy(&transform, &velocity, r_g, &origin)
                }
            };
            pose.state = Some(s);
            state.eta = s.eta();
            state.nu = s.nu;
            state.nu_r = s.nu - current_body(&s.attitude, &env);
        },
    );
}

/// What ReadState reads and writes of each body.
type ReadQuery<'a> = (
    &'a HydroBody,
    &'a mut EarthPose,
    &'a mut Transform,
    &'a mut Velocity,
    &'a mut HydroState,
);

/// Writes `state` to `Transform` and `Velocity` (where they differ) and returns what was
/// written.
pub(crate) fn write_bevy(
    state: &VehicleState,
    r_g: &Vector3<f64>,
    origin: &Vector3<f64>,
    transform: &mut Mut<Transform>,
    velocity: &mut Mut<Velocity>,
) -> (Vec3, Quat, Vec3, Vec3) {
    let w = state_to_bevy(state, r_g, origin);
    let new_t = Transform {
        translation: w.0,
        rotation: w.1,
        scale: transform.scale,
    };
    transform.set_if_neq(new_t);
    velocity.set_if_neq(Velocity {
        linear: w.2,
        angular: w.3,
    });
    w
}

/// The step Rapier integrates per update [s] and its pipeline steps per update, as
/// bevy_rapier 0.36 computes them (`RapierContextSimulation::step_simulation`, in f32).
/// `Interpolated` runs a varying number of steps per update and cannot be served exactly
/// ([`timestep_support`]): this is one of them, dt·time_scale.
fn rapier_step(mode: Option<&TimestepMode>, time: &Time) -> (f64, usize) {
    match mode {
        Some(TimestepMode::Fixed { dt, substeps }) => (*dt as f64, *substeps),
        Some(TimestepMode::Variable {
            max_dt,
            time_scale,
            substeps,
        }) => (
            (time.delta_secs() * time_scale).min(*max_dt) as f64,
            *substeps,
        ),
        Some(TimestepMode::Interpolated {
            dt,
            time_scale,
            substeps,
        }) => ((dt * time_scale) as f64, *substeps),
        None => (time.delta_secs_f64(), 1),
    }
}

/// The step Rapier integrates this update [s] ([`rapier_step`]'s).
pub(crate) fn step_length(mode: Option<&TimestepMode>, time: &Time) -> f64 {
    rapier_step(mode, time).0
}

/// How Rapier steps one body this update: the timestep mode's step and pipeline steps, and the
/// solver substeps of the body's own context (`num_solver_iterations`) plus its
/// `AdditionalSolverIterations`. (A body in contact with a dynamic body that has more
/// additional iterations shares that body's count in Rapier; that is not seen here.)
fn body_stepping(
    mode: Option<&TimestepMode>,
    time: &Time,
    context: Option<&RapierContextSimulation>,
    extra: Option<&AdditionalSolverIterations>,
) -> RapierStepping {
    let (dt, pipeline_steps) = rapier_step(mode, time);
    let solver = context.map_or(
        IntegrationParameters::default().num_solver_iterations,
        |c| c.integration_parameters.num_solver_iterations,
    );
    RapierStepping {
        dt,
        pipeline_steps,
        solver_substeps: solver + extra.map_or(0, |e| e.0),
    }
}

/// The Rapier contexts: the one a body links to, or the default one (a body not yet created in
/// Rapier joins it in this step).
#[derive(SystemParam)]
pub struct Contexts<'w, 's> {
    all: Query<'w, 's, &'static RapierContextSimulation>,
    default: Query<'w, 's, &'static RapierContextSimulation, With<DefaultRapierContext>>,
}

impl Contexts<'_, '_> {
    fn of(&self, link: Option<&RapierContextEntityLink>) -> Option<&RapierContextSimulation> {
        link.and_then(|l| self.all.get(l.0).ok())
            .or_else(|| self.default.iter().next())
    }
}

/// Why a step counts as diverged, if it does: a state or acceleration that is not finite, or a
/// speed past the limits at the start of the step or at its end (checked before Rapier takes
/// the step, so the last step of a run is checked too).
fn divergence(
    start: &VehicleState,
    end: &VehicleState,
    step: &StepAcceleration,
    settings: &HydroSettings,
) -> Option<String> {
    let (nu, nu_dot, nu_mid) = (&start.nu, &step.nu_dot, &step.nu_mid);
    let finite = [
        nu.as_slice(),
        nu_dot.as_slice(),
        nu_mid.as_slice(),
        end.nu.as_slice(),
        end.position.as_slice(),
        end.attitude.coords.as_slice(),
    ]
    .iter()
    .all(|xs| all_finite(xs));
    if !finite {
        return Some(format!(
            "non-finite state: nu = {:?}, nu_dot = {:?}",
            nu.as_slice(),
            nu_dot.as_slice()
        ));
    }
    for (state, when) in [(nu, ""), (&end.nu, " at the end of the step")] {
        let (speed, spin) = (lin(state).norm(), ang(state).norm());
        if speed > settings.max_speed {
            return Some(format!(
                "speed {} m/s{when} exceeds the limit {} m/s",
                figure(speed),
                settings.max_speed
            ));
        }
        if spin > settings.max_angular_speed {
            return Some(format!(
                "angular speed {} rad/s{when} exceeds the limit {} rad/s",
                figure(spin),
                settings.max_angular_speed
            ));
        }
    }
    None
}

/// Whether every one of `xs` is finite, without a branch per value: `x · 0` is ±0 for a finite
/// x and NaN for ±∞ and NaN, so the sum of them all is zero exactly when every x is finite.
fn all_finite(xs: &[f64]) -> bool {
    xs.iter().fold(0.0, |sum, x| sum + x * 0.0) == 0.0
}

/// A figure for a message: three decimals, or three significant digits past a million.
fn figure(x: f64) -> String {
    if x.abs() < 1e6 {
        format!("{x:.3}")
    } else {
        format!("{x:.3e}")
    }
}

/// Marks a body diverged at `step` and takes its force off.
fn mark_diverged(commands: &mut Commands, entity: Entity, who: &str, step: u64, reason: String) {
    error!(
        "vehicle `{}` diverged at step {step}: {reason}",
        who.escape_debug()
    );
    commands
        .entity(entity)
        .insert((Diverged { step, reason }, ExternalForce::default()));
}

/// The name a divergence report gives a body: its `Name`, else its vehicle's.
fn body_name(name: Option<&Name>, body: &HydroBody) -> String {
    name.map(|n| n.to_string())
        .unwrap_or_else(|| body.model.spec.name.clone())
}

/// The effects as a list of references.
fn effect_list(effects: &HydroEffects) -> Vec<&dyn Effect> {
    effects.0.iter().map(|e| e.as_ref()).collect()
}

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
                let result = allocator.command(
                    &model.actuators,
                    &wanted.tau,
                    env.density,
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

/// What the Solve step reads and writes of each body.
type SolveQuery<'a> = (
    Entity,
    &'a HydroBody,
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
    let found = Found::default();
    each_body(
        &mut bodies,
        |(entity, body, (mut pose, actuators, tau_ext), mut state, name, (link, extra))| {
            let stepping = body_stepping(mode.as_deref(), &time, contexts.of(link), extra);
            let model = &body.model;
            let Some(start) = pose.state else { return };
            let input = start.body();
            let dynamics = Dynamics {
                vehicle: model,
                effects: &list,
                actuation: Actuation::new(model, &actuators.acting, &env),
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
            if wrench_bound(model, (&start, &end), stepping.dt) >= WRENCH_BOUND
                && let Err(reason) = wrench(model, (&start, &end), &stepping, &step.nu_dot)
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

/// What the Apply step reads and writes of each body.
type ApplyQuery<'a> = (
    (Entity, Option<&'a Name>),
    &'a HydroBody,
    &'a EarthPose,
    &'a HydroState,
    &'a mut ExternalForce,
    (
        Option<&'a RapierContextEntityLink>,
        Option<&'a AdditionalSolverIterations>,
    ),
    Option<&'a RapierRigidBodyHandle>,
);

/// The world force and torque about the centre of mass, in Bevy's axes and f32, that make
/// Rapier's rigid body (the contact mass and inertia of
/// [`crate::model::VehicleModel::contact_mass`], gyroscopic term off), which starts the step at
/// `start`, reach the velocity of the step's free end `end`: `F = m Δv_G/dt`, and the torque
/// of [`rapier_torque`]. Why not, when it is not finite in f32 (with ν̇ `nu_dot` for the
/// message).
fn wrench(
    model: &crate::model::VehicleModel,
    (start, end): (&VehicleState, &VehicleState),
    stepping: &RapierStepping,
    nu_dot: &nalgebra::Vector6<f64>,
) -> Result<ExternalForce, String> {
    let (v0, omega) = world_velocity(&start.attitude, &model.r_g, &start.nu);
    let (v1, omega1) = world_velocity(&end.attitude, &model.r_g, &end.nu);
    let (a, alpha) = ((v1 - v0) / stepping.dt, (omega1 - omega) / stepping.dt);
    let (mass, inertia) = model.contact_mass();
    let torque = rapier_torque(&start.attitude, &omega, &alpha, &inertia, stepping);
    let new = ExternalForce {
        force: ned_to_bevy(&(mass * a)),
        torque: ned_to_bevy(&torque),
    };
    if new.force.is_finite() && new.torque.is_finite() {
        Ok(new)
    } else {
        Err(format!(
            "the wrench handed to Rapier is not finite in f32: force {}, torque {} (ν̇ = {:?})",
            new.force,
            new.torque,
            nu_dot.as_slice()
        ))
    }
}

/// What [`apply`] needs besides the bodies: the step, the timestep mode, the Rapier contexts.
#[derive(SystemParam)]
pub struct ApplyInputs<'w, 's> {
    count: Res<'w, HydroStepCount>,
    mode: Option<Res<'w, TimestepMode>>,
    time: Res<'w, Time>,
    contexts: Contexts<'w, 's>,
}

impl ApplyInputs<'_, '_> {
    /// One body's [`wrench`] (none before it has a state and a free end).
    fn wrench(
        &self,
        item: &QueryItem<'_, '_, ApplyQuery>,
    ) -> Option<Result<ExternalForce, String>> {
        let (_, body, pose, state, _, (link, extra), _) = item;
        let stepping = body_stepping(
            self.mode.as_deref(),
            &self.time,
            self.contexts.of(*link),
            *extra,
        );
        let (start, end) = (pose.state.as_ref()?, pose.free_end.as_ref()?);
        Some(wrench(&body.model, (start, end), &stepping, &state.nu_dot))
    }
}

/// Beyond this [N, N m] a body's [`wrench_bound`] sends it through the exact [`wrench`] in
/// [`solve`]: far below f32's largest value (3.4e38), so a body under it has a wrench finite
/// in f32.
const WRENCH_BOUND: f64 = 1e30;

/// An upper bound on every component of [`wrench`]'s force [N] and torque [N m] over a step of
/// `dt` [s], from norms alone (rotations keep them): |F| ≤ m (|v_G,0| + |v_G,1|)/dt with
/// |v_G| ≤ |v| + |ω| |r_G|, and |T| ≤ ‖I‖_F (|ω_0| + |ω_1|)/dt (the Frobenius norm bounds the
/// inertia's largest eigenvalue, and so that of the inverse of the mean of its inverses that
/// [`rapier_torque`] takes for several pipeline steps).
fn wrench_bound(
    model: &crate::model::VehicleModel,
    (start, end): (&VehicleState, &VehicleState),
    dt: f64,
) -> f64 {
    let (mass, inertia) = model.contact_mass();
    let r_g = model.r_g.norm();
    let speed = |s: &VehicleState| lin(&s.nu).norm() + ang(&s.nu).norm() * r_g;
    let spin = |s: &VehicleState| ang(&s.nu).norm();
    let force = mass * (speed(start) + speed(end)) / dt;
    let torque = inertia.norm() * (spin(start) + spin(end)) / dt;
    force.max(torque)
}

/// Apply: each body's wrench (`wrench`) into Rapier's `ExternalForce`, which makes Rapier's
/// rigid body reach the plugin's free end of the step (for one pipeline step,
/// `T = I_G,world α`; for several, the torque whose angular accelerations over Rapier's
/// pipeline steps, each with the world inertia refreshed, add up to α dt). Nothing while the
/// bodies are parked ([`RapierParked`], decided just before by [`decide_parking`]): Rapier does
/// not integrate them, and `ExternalForce` keeps what it last handed over (should the world
/// come to need Rapier later in the same step, [`prepare_rapier_bodies`] hands the forces over
/// itself). A wrench that would not be finite in f32 was caught in [`solve`], parked or not.
pub fn apply(
    mut commands: Commands,
    inputs: ApplyInputs,
    parked: Res<RapierParked>,
    mut bodies: Query<ApplyQuery, Without<Diverged>>,
) {
    if parked.0 {
        return;
    }
    let found = Found::default();
    each_body(&mut bodies, |mut item| match inputs.wrench(&item) {
        Some(Ok(new)) => {
            item.4.set_if_neq(new);
        }
        Some(Err(reason)) => found.push(item.0.0, body_name(item.0.1, item.1), reason),
        None => {}
    });
    found.mark(&mut commands, bodies.iter().map(|b| b.0.0), inputs.count.0);
}

/// Apply, first: whether Rapier leaves the hydrodynamic bodies out of this step
/// ([`RapierParked`]: [`ParkInRapier`] allows it and the world holds nothing of
/// [`NeedsRapier`]), so that [`apply`] computes no forces for parked bodies.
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
    dvls: Query<'w, 's, (), With<super::sensors::Dvl>>,
    vehicles: Query<'w, 's, (), With<HydroBody>>,
}

impl NeedsRapier<'_, '_> {
    /// Whether the world holds a movable body without hydrodynamics, a diverged vehicle, a
    /// joint, a disabled collider or a disabled hydrodynamic body, or a DVL beside another
    /// vehicle (its ray cast must see the other vehicles' colliders, which a parked body's are
    /// not).
    fn any(&self) -> bool {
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
///   other hydrodynamic bodies ([`super::contacts`]), so Rapier's integration, broad phase and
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

/// [`apply`]'s forces, computed after Rapier's sync (the bodies were to be parked, and then
/// something that needs Rapier came), written to `ExternalForce` and handed to Rapier's bodies
/// directly, as bevy_rapier hands over a changed `ExternalForce`; a body whose wrench is not
/// finite gets none and is marked diverged, as in [`apply`].
fn hand_over_late(
    (mut commands, inputs, mut bodies): (
        Commands,
        ApplyInputs,
        Query<ApplyQuery, Without<Diverged>>,
    ),
    sets: &mut Query<&mut RapierRigidBodySet>,
) {
    let found = Found::default();
    for mut item in &mut bodies {
        let new = match inputs.wrench(&item) {
            Some(Ok(new)) => new,
            Some(Err(reason)) => {
                found.push(item.0.0, body_name(item.0.1, item.1), reason);
                ExternalForce::default()
            }
            None => continue,
        };
        item.4.set_if_neq(new);
        let (Some(handle), Some(link)) = (item.6, item.5.0) else {
            continue;
        };
        if let Ok(mut set) = sets.get_mut(link.0)
            && let Some(rb) = set.bodies.get_mut(handle.0)
        {
            rb.reset_forces(true);
            rb.reset_torques(true);
            rb.add_force(new.force, true);
            rb.add_torque(new.torque, true);
        }
    }
    found.mark(&mut commands, bodies.iter().map(|b| b.0.0), inputs.count.0);
}

/// Whether the hydrodynamics can hand Rapier exact forces in this timestep mode: `Fixed` (any
/// number of substeps) and `Variable` (its clamped, scaled step) can; `Interpolated` cannot,
/// since Rapier then runs 0, 1 or several steps per update with the force computed for one.
pub fn timestep_support(mode: &TimestepMode) -> Result<(), String> {
    match mode {
        TimestepMode::Fixed { .. } | TimestepMode::Variable { .. } => Ok(()),
        TimestepMode::Interpolated { .. } => Err(format!(
            "bevy_hydrodynamics: Rapier's TimestepMode is {mode:?}, which runs a varying number of physics steps per update, each with the force the hydrodynamics computed for one step of dt·time_scale: the motion is not the model's. Use TimestepMode::Fixed {{ dt, substeps }} with Rapier and the hydrodynamics in the fixed schedule (RapierPhysicsPlugin::in_fixed_schedule(), Time::<Fixed> at the same dt)"
        )),
    }
}

/// At start-up: an error for a timestep mode the hydrodynamics cannot serve exactly
/// ([`timestep_support`]), a warning for a variable step (exact, but not reproducible).
pub fn warn_if_not_fixed(mode: Option<Res<TimestepMode>>) {
    let Some(mode) = mode else { return };
    if let Err(message) = timestep_support(&mode) {
        error!("{message}");
    } else if !matches!(*mode, TimestepMode::Fixed { .. }) {
        warn!(
            "bevy_hydrodynamics: Rapier's TimestepMode is {mode:?}; use TimestepMode::Fixed with the hydrodynamics in the fixed schedule for deterministic steps"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::math::rzyx;
    use crate::model::sensors::SplitMix64;
    use nalgebra::Vector6;

    /// `all_finite` agrees with `is_finite` on every value, the extremes included, wherever in
    /// the list a non-finite one sits.
    #[test]
    fn all_finite_agrees_with_is_finite() {
        let finite = [
            0.0,
            -0.0,
            1.0,
            -2.5,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
        ];
        assert!(all_finite(&finite));
        assert!(all_finite(&[]));
        for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -f64::NAN] {
            for at in 0..=finite.len() {
                let mut xs = finite.to_vec();
                xs.insert(at, bad);
                assert!(!all_finite(&xs), "{bad} at {at} in {xs:?}");
            }
        }
    }

    /// The bound holds every component of the force and torque handed to Rapier: REMUS, the
    /// open-frame ROV and the sphere, random attitudes and velocities up to 100 m/s and
    /// 10 rad/s, one to four pipeline steps.
    #[test]
    fn the_wrench_bound_holds_the_wrench() {
        let assets = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/vehicles");
        let mut rng = SplitMix64::new(7);
        let mut draw = |scale: f64| scale * (2.0 * rng.uniform() - 1.0);
        for file in ["remus100.ron", "rrc_rov.ron", "sphere.ron"] {
            let model = crate::files::load_vehicle(&assets.join(file), &[]).expect(file);
            for k in 0..200 {
                let mut state = || {
                    let attitude = rzyx(draw(3.0), draw(1.5), draw(3.0));
                    let nu = Vector6::from_fn(|i, _| draw(if i < 3 { 100.0 } else { 10.0 }));
                    VehicleState::new(Vector3::zeros(), attitude, nu)
                };
                let (start, end) = (state(), state());
                let stepping = RapierStepping {
                    dt: 0.001 + draw(0.01).abs(),
                    pipeline_steps: 1 + k % 4,
                    solver_substeps: 4,
                };
                let w = wrench(&model, (&start, &end), &stepping, &Vector6::zeros()).expect(file);
                let bound = wrench_bound(&model, (&start, &end), stepping.dt);
                let largest = w
                    .force
                    .abs()
                    .max_element()
                    .max(w.torque.abs().max_element());
                assert!(
                    f64::from(largest) <= bound * (1.0 + 1e-6),
                    "{file}: {largest} > {bound}"
                );
            }
        }
    }
}

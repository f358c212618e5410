//! The model alone, integrated without Bevy or Rapier the way Rapier 0.35 integrates a free
//! rigid body: the step's force is held and split over the pipeline steps and their solver
//! substeps ([`super::stepping`]; one pipeline step of
//! `IntegrationParameters::num_solver_iterations` = 4 substeps by default); in each, symplectic
//! Euler about the centre of mass (velocities first, then the pose with the new velocities), the
//! rotation by Rapier's linearized exponential map. The Bevy + Rapier path must reproduce it.

use nalgebra::{UnitQuaternion, Vector3, Vector6};

use super::actuators::{ActuatorContext, ActuatorState};
use super::dynamics::{Actuation, BodyState, Dynamics, current_body};
use super::effects::Effect;
use super::environment::Environment;
use super::kinematics::{body_velocity, step_com_acceleration, world_velocity};
use super::math::euler_zyx;
use super::stepping::{RapierStepping, rapier_torque, rotate, world_inertia};
use super::vehicle::VehicleModel;

/// Pose and velocity of a rigid body in earth (NED) axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidState {
    /// Centre of mass position [m].
    pub com: Vector3<f64>,
    /// Body-to-earth rotation.
    pub attitude: UnitQuaternion<f64>,
    /// Velocity of the centre of mass [m/s].
    pub v_com: Vector3<f64>,
    /// Angular velocity [rad/s].
    pub omega: Vector3<f64>,
}

impl RigidState {
    /// A state from the origin's position, the attitude and ν.
    pub fn from_origin(
        vehicle: &VehicleModel,
        origin: Vector3<f64>,
        attitude: UnitQuaternion<f64>,
        nu: &Vector6<f64>,
    ) -> Self {
        let (v_com, omega) = world_velocity(&attitude, &vehicle.r_g, nu);
        Self {
            com: origin + attitude.transform_vector(&vehicle.r_g),
            attitude,
            v_com,
            omega,
        }
    }

    /// Position of the body origin (NED) [m].
    pub fn origin(&self, vehicle: &VehicleModel) -> Vector3<f64> {
        self.com - self.attitude.transform_vector(&vehicle.r_g)
    }

    /// Body velocity ν at the origin.
    pub fn nu(&self, vehicle: &VehicleModel) -> Vector6<f64> {
        body_velocity(&self.attitude, &vehicle.r_g, &self.v_com, &self.omega)
    }

    /// η = (x, y, z, φ, θ, ψ) of the origin [m, rad].
    pub fn eta(&self, vehicle: &VehicleModel) -> Vector6<f64> {
        let p = self.origin(vehicle);
        let (phi, theta, psi) = euler_zyx(&self.attitude);
        Vector6::new(p.x, p.y, p.z, phi, theta, psi)
    }
}

/// The enabled actuator kinds of an effect list: those whose
/// [`ActuatorForces`](super::effects::ActuatorForces) effect is in it.
pub fn enabled_kinds(effects: &[&dyn Effect]) -> Vec<&'static str> {
    effects.iter().filter_map(|e| e.actuator_kind()).collect()
}

/// Moves the actuators over a step of `dt` [s] towards `commands` (one per channel), the kinds
/// of `effects` only, and records their reported figures (thrust, …) at the step's start.
pub fn actuate(
    vehicle: &VehicleModel,
    effects: &[&dyn Effect],
    actuators: &mut ActuatorState,
    commands: &[f64],
    body: &BodyState,
    env: &Environment,
    dt: f64,
) {
    let set = &vehicle.actuators;
    let kinds = enabled_kinds(effects);
    set.actuate(commands, actuators, dt, |k| kinds.contains(&k));
    if set.output_names().is_empty() {
        return;
    }
    let nu_r = body.nu - current_body(&body.attitude, env);
    let submerged = vehicle
        .slices
        .submersion(&body.attitude, body.depth, env.surface)
        .fraction;
    let ctx = ActuatorContext {
        attitude: &body.attitude,
        nu_r: &nu_r,
        environment: env,
        submerged,
    };
    let mut outputs = std::mem::take(&mut actuators.outputs);
    set.outputs(&actuators.acting, &ctx, &mut outputs);
    actuators.outputs = outputs;
}

/// Advances the state by one step of `dt` [s] in `substeps` equal parts (one Rapier pipeline
/// step), the actuators with it towards `commands` (one per channel), and returns the body
/// acceleration used.
#[allow(clippy::too_many_arguments)]
pub fn step(
    vehicle: &VehicleModel,
    effects: &[&dyn Effect],
    state: &mut RigidState,
    actuators: &mut ActuatorState,
    commands: &[f64],
    env: &Environment,
    dt: f64,
    substeps: usize,
) -> Vector6<f64> {
    let stepping = RapierStepping::single(dt, substeps);
    step_as_rapier(vehicle, effects, state, actuators, commands, env, &stepping)
}

/// Advances the state by one step as Rapier runs it ([`RapierStepping`]: pipeline steps, each
/// of solver substeps) and returns the body acceleration used. The force is held; the torque is
/// the one the plugin hands Rapier ([`rapier_torque`]), turned into an angular acceleration with
/// the world inertia at the start of each pipeline step, as Rapier does. The actuators move
/// over the whole step towards `commands`.
pub fn step_as_rapier(
    vehicle: &VehicleModel,
    effects: &[&dyn Effect],
    state: &mut RigidState,
    actuators: &mut ActuatorState,
    commands: &[f64],
    env: &Environment,
    stepping: &RapierStepping,
) -> Vector6<f64> {
    let nu = state.nu(vehicle);
    let body = BodyState {
        attitude: state.attitude,
        depth: state.origin(vehicle).z,
        nu,
    };
    let dt = stepping.dt;
    actuate(vehicle, effects, actuators, commands, &body, env, dt);
    let dynamics = Dynamics {
        vehicle,
        effects,
        actuation: Actuation::new(vehicle, &actuators.acting, env),
        environment: env,
        tau_external: Vector6::zeros(),
    };
    let step = dynamics.step_acceleration(&body, dt, stepping.total_substeps());
    let (a, alpha) = step_com_acceleration(&state.attitude, &vehicle.r_g, &step, dt);
    let inertia = vehicle.inertia_cg();
    let torque = rapier_torque(&state.attitude, &state.omega, &alpha, &inertia, stepping);
    let h = stepping.substep();
    for _ in 0..stepping.pipeline() {
        let alpha_j = if stepping.pipeline() == 1 {
            alpha
        } else {
            world_inertia(&state.attitude, &inertia)
                .try_inverse()
                .expect("invertible inertia")
                * torque
        };
        for _ in 0..stepping.solver() {
            state.v_com += h * a;
            state.omega += h * alpha_j;
            state.attitude = rotate(&state.attitude, &state.omega, h);
            state.com += h * state.v_com;
        }
    }
    step.nu_dot
}

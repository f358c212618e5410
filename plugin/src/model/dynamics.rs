//! The Solve step: `ν̇ = M⁻¹ (Σ τ − C_RB(ν) ν + M_A ν̇_c)`.

use nalgebra::{UnitQuaternion, Vector3, Vector6};

use super::coriolis::c_rb;
use super::effects::{Effect, EffectContext};
use super::environment::Environment;
use super::math::{ang, lin, stack};
use super::vehicle::{ControlInputs, VehicleModel};

/// Everything the Solve step needs about one vehicle at the start of a step.
#[derive(Clone, Copy, Debug)]
pub struct BodyState {
    /// Body-to-earth rotation.
    pub attitude: UnitQuaternion<f64>,
    /// Depth of the body origin [m].
    pub depth: f64,
    /// Body velocity at the origin ν [m/s, rad/s].
    pub nu: Vector6<f64>,
}

/// The ocean current in body axes, ν_c = [Rᵀ v_c, 0] [m/s].
pub fn current_body(attitude: &UnitQuaternion<f64>, env: &Environment) -> Vector6<f64> {
    stack(
        &attitude.inverse_transform_vector(&env.current_ned()),
        &Vector3::zeros(),
    )
}

/// One vehicle's equations of motion over a step: everything that stays fixed while ν̇ is
/// evaluated.
#[derive(Clone, Copy)]
pub struct Dynamics<'a> {
    /// The vehicle.
    pub vehicle: &'a VehicleModel,
    /// The effects whose forces are summed.
    pub effects: &'a [&'a dyn Effect],
    /// Actuator commands, already clamped to the vehicle's limits.
    pub controls: &'a ControlInputs,
    /// The water.
    pub environment: &'a Environment,
    /// Extra generalized force held over the step [N, N·m].
    pub tau_external: Vector6<f64>,
}

/// The acceleration of one step and the velocity it was evaluated at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepAcceleration {
    /// ν̇ [m/s², rad/s²] at the step's midpoint.
    pub nu_dot: Vector6<f64>,
    /// ν at the step's midpoint, ν + ½ dt ν̇(ν) [m/s, rad/s].
    pub nu_mid: Vector6<f64>,
}

impl Dynamics<'_> {
    /// Body acceleration ν̇ [m/s², rad/s²] of Fossen's (2011, eq. 10.1 with current)
    ///
    /// `M_RB ν̇ + C_RB(ν) ν + M_A ν̇_r + [hydrodynamics](ν_r) + g(η) = τ`,
    ///
    /// with the current constant in the earth frame, so `ν̇_c = [−ω × v_c^b, 0]` and
    /// `M ν̇ = Σ τ_effects + τ_external − C_RB(ν) ν + M_A ν̇_c`.
    pub fn acceleration(&self, state: &BodyState) -> Vector6<f64> {
        let (vehicle, env) = (self.vehicle, self.environment);
        let nu = &state.nu;
        let nu_c = current_body(&state.attitude, env);
        let nu_r = nu - nu_c;
        let ctx = EffectContext {
            vehicle,
            attitude: &state.attitude,
            depth: state.depth,
            nu,
            nu_r: &nu_r,
            controls: self.controls,
            environment: env,
        };
        let tau: Vector6<f64> = self
            .effects
            .iter()
            .map(|e| e.tau(&ctx))
            .sum::<Vector6<f64>>()
            + self.tau_external;
        let nu_c_dot = stack(&(-ang(nu).cross(&lin(&nu_c))), &Vector3::zeros());
        vehicle.m_inv * (tau - c_rb(&vehicle.m_rb, nu) * nu + vehicle.m_a * nu_c_dot)
    }

    /// The acceleration to hold over one step of `dt` [s]: the explicit midpoint rule on the
    /// velocity equation with the pose held for the step, `ν̇(ν + ½ dt ν̇(ν))`. Second order in
    /// dt for velocity-dependent forces (plain Euler is first order: 2·10⁻⁴ relative error in
    /// the tanh surge test at dt = 0.01 s; this is limited by Rapier's f32, 2·10⁻⁶).
    pub fn step_acceleration(&self, state: &BodyState, dt: f64) -> StepAcceleration {
        let a1 = self.acceleration(state);
        let mid = BodyState {
            nu: state.nu + 0.5 * dt * a1,
            ..*state
        };
        StepAcceleration {
            nu_dot: self.acceleration(&mid),
            nu_mid: mid.nu,
        }
    }
}

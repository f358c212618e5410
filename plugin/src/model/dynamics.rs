//! The Solve step: `ν̇ = M⁻¹ (Σ τ − C_RB(ν) ν + M_A ν̇_c)`.

use nalgebra::{Matrix6, Quaternion, UnitQuaternion, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::actuators::{ActuatorState, FinDeflections, InternalMotion};
use super::coriolis::{c_rb_times, file_c_rb_times};
use super::effects::{Effect, EffectContext};
use super::environment::Environment;
use super::math::{ang, euler_zyx, lin, stack};
use super::vehicle::{MassMatrices, VehicleModel};
use super::waterline::Submersion;

/// How the state is advanced over a step.
///
/// | | evaluations of the model per step | error over a run |
/// |---|---|---|
/// | `Midpoint` (the default) | 2 | O(dt²) |
/// | `SemiImplicitEuler` | 1 | O(dt) |
/// | `Rk4` | 4 | O(dt⁴) |
///
/// The validation against the seeds and Prestero's equations holds for `Midpoint`.
/// `SemiImplicitEuler` is for arenas that trade accuracy for speed: with the model's two
/// evaluations halved, a step of 1000 REMUS costs about 17 % fewer instructions
/// (`docs/performance.md`). Its error is measured in `tests/tests/integrators.rs`: REMUS in pure surge
/// from rest, u(10 s) against the closed form, is 1.9·10⁻⁴ off at dt = 0.01 s where
/// `Midpoint` is 3.4·10⁻⁸ off, and halving dt halves it (`Midpoint`'s it quarters); the
/// steady turning circle is the same to 1.5·10⁻⁶ (both hold still where ν̇ = 0); an undamped
/// roll keeps its amplitude.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Integrator {
    /// The explicit midpoint rule (RK2) on the whole state: [`Dynamics::midpoint_step`].
    #[default]
    Midpoint,
    /// Semi-implicit (symplectic) Euler: [`Dynamics::semi_implicit_euler_step`].
    SemiImplicitEuler,
    /// The classical fourth-order Runge–Kutta method on the whole state, four evaluations of
    /// the model per step ([`Dynamics::rk4_step`]): for validation runs that compare with
    /// MATLAB's or scipy's and want the integration error out of the way.
    Rk4,
}

/// Everything the Solve step needs about one vehicle at the start of a step.
#[derive(Clone, Copy, Debug)]
pub struct BodyState {
    /// Body-to-earth rotation.
    pub attitude: UnitQuaternion<f64>,
    /// Depth of the body origin \[m\].
    pub depth: f64,
    /// Body velocity at the origin ν [m/s, rad/s].
    pub nu: Vector6<f64>,
}

/// The ocean current in body axes, ν_c = [Rᵀ v_c, 0] \[m/s\].
pub fn current_body(attitude: &UnitQuaternion<f64>, env: &Environment) -> Vector6<f64> {
    stack(
        &attitude.inverse_transform_vector(&env.current_ned()),
        &Vector3::zeros(),
    )
}

/// What the actuators do over one step, fixed while ν̇ is evaluated.
#[derive(Clone, Debug, Default)]
pub struct Actuation<'a> {
    /// Each actuator's state at the middle of the step.
    pub acting: &'a [f64],
    /// The control surfaces' deflections.
    pub deflections: FinDeflections,
    /// M_RB and (M_RB + M_A)⁻¹ with the actuators' masses, where they change it (boxed: two
    /// 6 × 6 matrices inline made every move of the actuation a 600-byte copy, and most
    /// vehicles have none).
    pub mass: Option<Box<MassMatrices>>,
    /// What the parts moving inside the hull and the water taken in do over the step
    /// ([`InternalMotion`]), where an actuator changes the mass.
    pub internal: Option<&'a InternalMotion>,
}

impl<'a> Actuation<'a> {
    /// The actuation at the acting states `acting` (one per actuator of `vehicle`) in `env`,
    /// every actuator kind taking part.
    pub fn new(vehicle: &VehicleModel, acting: &'a [f64], env: &Environment) -> Self {
        Self::with_kinds(vehicle, acting, env, None)
    }

    /// [`Self::new`] with only the actuator kinds `kinds` adding their masses (`None`: all).
    /// The rule for a kind left out (its plugin disabled, its `ActuatorForces` effect not in
    /// the list): it adds no force, no weight and no mass; its state, such as the tank's water,
    /// is kept for when it is enabled again.
    #[inline]
    pub fn with_kinds(
        vehicle: &VehicleModel,
        acting: &'a [f64],
        env: &Environment,
        kinds: Option<&[&'static str]>,
    ) -> Self {
        Self::built(vehicle, acting, env, kinds, None)
    }

    /// The actuation of `actuators` over the step they were moved through
    /// ([`ActuatorSet::actuate`](super::actuators::ActuatorSet::actuate)): at their acting
    /// states, with what their moving parts do ([`InternalMotion`]); only the kinds `kinds`
    /// adding their masses (`None`: all).
    #[inline]
    pub fn of_step(
        vehicle: &VehicleModel,
        actuators: &'a ActuatorState,
        env: &Environment,
        kinds: Option<&[&'static str]>,
    ) -> Self {
        let internal = (vehicle.actuators.changes_mass()).then_some(&actuators.internal);
        Self::built(vehicle, &actuators.acting, env, kinds, internal)
    }

    /// The actuation, built in one place (it holds two 6 × 6 matrices: a copy of it costs
    /// more than some of the forces).
    #[inline(always)]
    fn built(
        vehicle: &VehicleModel,
        acting: &'a [f64],
        env: &Environment,
        kinds: Option<&[&'static str]>,
        internal: Option<&'a InternalMotion>,
    ) -> Self {
        let set = &vehicle.actuators;
        let masses = if set.changes_mass() {
            set.point_masses_of(acting, env.density, kinds)
        } else {
            Vec::new()
        };
        // at their reference state the actuators leave the file's mass matrices as they are
        let mass = (!masses.is_empty())
            .then(|| vehicle.mass_matrices(&masses))
            .flatten()
            .map(Box::new);
        Self {
            acting,
            deflections: set.deflections(acting),
            mass,
            internal,
        }
    }
}

/// The force of the added mass the body takes up as it enters the water [N, N·m]:
/// `−max(ḟ, 0) M_A ν_r`, with ḟ = ∇fᵀν the rate of change of the submerged fraction.
///
/// Von Kármán's (1929, NACA TN 321) impact model: the force on an entering body is the rate of
/// change of the entrained water's momentum, `−d(f M_A ν_r)/dt`; the `−f M_A ν̇_r` half is in
/// the mass matrix, this is the other half. On entry the body shares its momentum with the
/// water it sets moving (an inelastic collision: it loses ½ḟ ν_rᵀM_Aν_r of kinetic energy per
/// second). On exit nothing is returned: the water the body carried stays behind with its
/// energy (in the real flow it runs off the body and radiates waves), so leaving the water
/// neither speeds the body up nor slows it down. Either way `dE/dt = −½|ḟ| ν_rᵀM_Aν_r ≤ 0` for
/// E = ½ν_rᵀ(M_RB + f M_A)ν_r: no surface crossing makes energy. (A conservative Lagrangian with
/// M(η) would hand the entrained water's energy back on exit: a sphere rising at 1 m/s would
/// leave at √(1 + a/m) m/s.)
fn water_entry_force(
    vehicle: &VehicleModel,
    state: &BodyState,
    env: &Environment,
    nu_r: &Vector6<f64>,
) -> Vector6<f64> {
    let grad = vehicle
        .slices
        .fraction_gradient(&state.attitude, state.depth, env.surface);
    let f_dot = grad.dot(&state.nu);
    -f_dot.max(0.0) * (vehicle.m_a * nu_r)
}

/// One vehicle's equations of motion over a step: everything that stays fixed while ν̇ is
/// evaluated.
#[derive(Clone)]
pub struct Dynamics<'a> {
    /// The vehicle.
    pub vehicle: &'a VehicleModel,
    /// The effects whose forces are summed.
    pub effects: &'a [&'a dyn Effect],
    /// What the actuators do over the step.
    pub actuation: Actuation<'a>,
    /// The water.
    pub environment: &'a Environment,
    /// Extra generalized force held over the step [N, N·m].
    pub tau_external: Vector6<f64>,
}

/// The acceleration of one step and the velocity it was evaluated at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepAcceleration {
    /// ν̇ [m/s², rad/s²] that advanced ν over the step: at the step's midpoint for
    /// [`Integrator::Midpoint`], at its start for [`Integrator::SemiImplicitEuler`].
    pub nu_dot: Vector6<f64>,
    /// ν where `nu_dot` was evaluated [m/s, rad/s]: the midpoint's ν + ½ dt ν̇(ν), or the
    /// start's ν.
    pub nu_mid: Vector6<f64>,
}

impl Dynamics<'_> {
    /// Body acceleration ν̇ [m/s², rad/s²] of Fossen's (2011, eq. 10.1 with current)
    ///
    /// `M_RB ν̇ + C_RB(ν) ν + M_A ν̇_r + [hydrodynamics](ν_r) + g(η) = τ`,
    ///
    /// τ including what the actuators' moving parts and intakes do ([`InternalMotion`]),
    ///
    /// with the current constant in the earth frame, so `ν̇_c = [−ω × v_c^b, 0]` and
    /// `M ν̇ = Σ τ_effects + τ_external − C_RB(ν) ν + M_A ν̇_c`. At the waterline M_A is
    /// scaled by the submerged volume fraction f and by the water's density relative to the
    /// file's, `M = M_RB + f (ρ/ρ_ref) M_A`, and the added mass taken
    /// up on entry takes its momentum from the body (von Kármán's impact model, see
    /// `water_entry_force`).
    pub fn acceleration(&self, state: &BodyState) -> Vector6<f64> {
        self.acceleration_in(state, &current_body(&state.attitude, self.environment))
    }

    /// What the effects see at `state`, with ν_r and the submersion worked out.
    pub fn context<'b>(
        &'b self,
        state: &'b BodyState,
        nu_r: &'b Vector6<f64>,
        submersion: &'b Submersion,
    ) -> EffectContext<'b> {
        EffectContext {
            vehicle: self.vehicle,
            attitude: &state.attitude,
            depth: state.depth,
            nu: &state.nu,
            nu_r,
            deflections: &self.actuation.deflections,
            actuators: self.actuation.acting,
            environment: self.environment,
            submersion,
        }
    }

    /// [`Self::acceleration`] with the current in body axes ν_c \[m/s\] given.
    fn acceleration_in(&self, state: &BodyState, nu_c: &Vector6<f64>) -> Vector6<f64> {
        let (vehicle, env) = (self.vehicle, self.environment);
        let nu = &state.nu;
        let nu_r = nu - nu_c;
        let submersion = vehicle
            .slices
            .submersion(&state.attitude, state.depth, env.surface);
        let ctx = self.context(state, &nu_r, &submersion);
        let tau: Vector6<f64> = self
            .effects
            .iter()
            .map(|e| e.tau(&ctx))
            .sum::<Vector6<f64>>()
            + self.tau_external;
        let nu_c_dot = stack(&(-ang(nu).cross(&lin(nu_c))), &Vector3::zeros());
        // added mass scales with the wetted fraction f (module docs of `waterline`) and with
        // ρ/ρ_ref: s = f ρ/ρ_ref
        let f = submersion.fraction;
        let s = ctx.wetted();
        let (m_rb, m_inv, coriolis) = match &self.actuation.mass {
            Some(m) => (&m.m_rb, &m.m_inv, c_rb_times(&m.m_rb, nu)),
            // the file's M_RB, symmetric by construction
            None => (
                &vehicle.m_rb,
                &vehicle.m_inv,
                file_c_rb_times(&vehicle.m_rb, nu),
            ),
        };
        let mut rhs = tau - coriolis + s * (vehicle.m_a * nu_c_dot);
        if let Some(internal) = self.actuation.internal {
            rhs += internal.tau(nu, &nu_r, env.density);
        }
        if f > 0.0 && f < 1.0 {
            rhs += vehicle.density_ratio(env) * water_entry_force(vehicle, state, env, &nu_r);
        }
        if s == 1.0 {
            m_inv * rhs
        } else {
            let m = m_rb + s * vehicle.m_a;
            m.lu().solve(&rhs).unwrap_or_else(|| m_inv * rhs)
        }
    }

    /// The mass matrix M = M_RB + s M_A at `state` [kg, kg·m, kg·m²], body axes about the
    /// origin, with s the wetted factor and the actuators' masses, as [`Self::acceleration`]
    /// solves with it (the contacts are solved with it too, `plugins::contacts`).
    pub fn mass_matrix(&self, state: &BodyState) -> Matrix6<f64> {
        let (vehicle, env) = (self.vehicle, self.environment);
        let submersion = vehicle
            .slices
            .submersion(&state.attitude, state.depth, env.surface);
        let s = submersion.fraction * vehicle.density_ratio(env);
        let m_rb = self
            .actuation
            .mass
            .as_ref()
            .map_or(&vehicle.m_rb, |m| &m.m_rb);
        m_rb + s * vehicle.m_a
    }

    /// One step of `dt` \[s\] of the explicit midpoint rule (RK2) on the whole state, η and ν
    /// together: `k1 = f(η, ν)`; the midpoint `η + ½dt η̇`, `ν + ½dt k1`; `k2 = f(midpoint)`;
    /// `ν' = ν + dt k2`, the position `p + dt R(q_mid) ν1,mid`, the attitude
    /// `q ⊗ exp(dt ν2,mid)` (Fossen 2011 eq 2.40 with the body rates held at the midpoint's).
    /// Every pose-dependent force (restoring, the waterline, the current in body axes) is
    /// evaluated at the midpoint's pose, so the step is second order in dt for all of them.
    /// Returns the state at the end of the step and the acceleration used.
    pub fn midpoint_step(&self, state: &VehicleState, dt: f64) -> (VehicleState, StepAcceleration) {
        let half = 0.5 * dt;
        let k1 = self.acceleration(&state.body());
        let mid = VehicleState {
            position: state.position + half * state.attitude.transform_vector(&lin(&state.nu)),
            attitude: turned(&state.attitude, &ang(&state.nu), half),
            nu: state.nu + half * k1,
        };
        let k2 = self.acceleration(&mid.body());
        let end = VehicleState {
            position: state.position + dt * mid.attitude.transform_vector(&lin(&mid.nu)),
            attitude: turned(&state.attitude, &ang(&mid.nu), dt),
            nu: state.nu + dt * k2,
        };
        (
            end,
            StepAcceleration {
                nu_dot: k2,
                nu_mid: mid.nu,
            },
        )
    }

    /// One step of `dt` \[s\] by `integrator`: [`Self::midpoint_step`],
    /// [`Self::semi_implicit_euler_step`] or [`Self::rk4_step`], from the state after the
    /// impulse of the actuators' moving parts at the step's start ([`Self::start_impulse`]);
    /// the acceleration returned includes that jump, so that `ν' = ν + dt ν̇` still holds.
    pub fn step(
        &self,
        state: &VehicleState,
        dt: f64,
        integrator: Integrator,
    ) -> (VehicleState, StepAcceleration) {
        let jump = self.start_impulse(state);
        let jumped = jump.map(|dnu| VehicleState {
            nu: state.nu + dnu,
            ..*state
        });
        let start = jumped.as_ref().unwrap_or(state);
        let (end, mut acceleration) = match integrator {
            Integrator::Midpoint => self.midpoint_step(start, dt),
            Integrator::SemiImplicitEuler => self.semi_implicit_euler_step(start, dt),
            Integrator::Rk4 => self.rk4_step(start, dt),
        };
        if let Some(dnu) = jump
            && dt > 0.0
        {
            acceleration.nu_dot += dnu / dt;
        }
        (end, acceleration)
    }

    /// The jump of ν [m/s, rad/s] at the step's start where the actuators' moving parts change
    /// their momentum relative to the hull (a mass starts or stops sliding): `Δν = M⁻¹ J`, J the
    /// impulse of [`InternalMotion`], M the step's mass matrix ([`Self::mass_matrix`], with the
    /// actuators' masses at the step's middle: the change of M over half a step times the
    /// jump is second order). None where nothing changes.
    pub fn start_impulse(&self, state: &VehicleState) -> Option<Vector6<f64>> {
        let impulse = self.actuation.internal?.impulse;
        if impulse == Vector6::zeros() || !impulse.iter().all(|x| x.is_finite()) {
            return None;
        }
        self.mass_matrix(&state.body()).lu().solve(&impulse)
    }

    /// One step of `dt` \[s\] of the classical Runge–Kutta method (RK4) on the whole state,
    /// η and ν together: the rates of (p, q, ν) are `ṗ = R(q) ν1`, `q̇ = ½ q ⊗ (0, ν2)` (Fossen
    /// 2011 eq 2.83, the quaternion as a 4-vector) and `ν̇ = f(η, ν)`; four stages at the
    /// start, twice at the middle and at the end (Hairer, Nørsett & Wanner 1993, table 1.2),
    /// the quaternion normalised at each stage (which keeps the fourth order). Every
    /// pose-dependent force is evaluated at each stage's pose. Returns the state at the end and
    /// the acceleration applied, `ν̇ = (k1 + 2 k2 + 2 k3 + k4)/6`, with the first midpoint's ν.
    pub fn rk4_step(&self, state: &VehicleState, dt: f64) -> (VehicleState, StepAcceleration) {
        let rates = |s: &VehicleState| {
            let q_dot = 0.5 * (s.attitude.quaternion() * Quaternion::from_imag(ang(&s.nu)));
            let p_dot = s.attitude.transform_vector(&lin(&s.nu));
            (p_dot, q_dot, self.acceleration(&s.body()))
        };
        let advance = |(p_dot, q_dot, nu_dot): &(Vector3<f64>, Quaternion<f64>, Vector6<f64>),
                       h: f64| VehicleState {
            position: state.position + h * p_dot,
            attitude: UnitQuaternion::new_normalize(state.attitude.quaternion() + q_dot * h),
            nu: state.nu + h * nu_dot,
        };
        let half = 0.5 * dt;
        let k1 = rates(state);
        let s2 = advance(&k1, half);
        let k2 = rates(&s2);
        let k3 = rates(&advance(&k2, half));
        let k4 = rates(&advance(&k3, dt));
        let mean = (
            (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0) / 6.0,
            (k1.1 + k2.1 * 2.0 + k3.1 * 2.0 + k4.1) / 6.0,
            (k1.2 + 2.0 * k2.2 + 2.0 * k3.2 + k4.2) / 6.0,
        );
        (
            advance(&mean, dt),
            StepAcceleration {
                nu_dot: mean.2,
                nu_mid: s2.nu,
            },
        )
    }

    /// One step of `dt` \[s\] of semi-implicit (symplectic) Euler, one evaluation of the model:
    /// `ν' = ν + dt f(η, ν)`, then the pose moved by the new velocity, the position
    /// `p + dt R(q) ν1'` and the attitude `q ⊗ exp(dt ν2')` (Fossen 2011 eq 2.40 with the end's
    /// body rates; the order of Fossen's PythonVehicleSimulator, `mainLoop.simulate`: ν from
    /// the vehicle's dynamics, then `attitudeEuler` with that ν). First order in dt, where
    /// [`Self::midpoint_step`] is second; taking the pose forward with the new ν keeps an
    /// undamped oscillation (roll or pitch on its restoring moment) bounded for ω dt < 2,
    /// where explicit Euler would grow it every step.
    pub fn semi_implicit_euler_step(
        &self,
        state: &VehicleState,
        dt: f64,
    ) -> (VehicleState, StepAcceleration) {
        let k1 = self.acceleration(&state.body());
        let nu = state.nu + dt * k1;
        let end = VehicleState {
            position: state.position + dt * state.attitude.transform_vector(&lin(&nu)),
            attitude: turned(&state.attitude, &ang(&nu), dt),
            nu,
        };
        (
            end,
            StepAcceleration {
                nu_dot: k1,
                nu_mid: state.nu,
            },
        )
    }
}

/// The attitude `q ⊗ exp(h ω)` after turning at body rates `omega` \[rad/s\] for `h` \[s\].
pub fn turned(q: &UnitQuaternion<f64>, omega: &Vector3<f64>, h: f64) -> UnitQuaternion<f64> {
    q * UnitQuaternion::from_scaled_axis(h * omega)
}

/// A vehicle's whole state in the model's terms: where its origin is, how it is turned, how it
/// moves.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct VehicleState {
    /// Body-origin position (north, east, depth) \[m\].
    pub position: Vector3<f64>,
    /// Body-to-earth rotation.
    pub attitude: UnitQuaternion<f64>,
    /// Body velocity ν at the origin [m/s, rad/s].
    pub nu: Vector6<f64>,
}

impl VehicleState {
    /// The state of an origin at `position` \[m\], turned by `attitude`, moving at `nu`.
    pub fn new(position: Vector3<f64>, attitude: UnitQuaternion<f64>, nu: Vector6<f64>) -> Self {
        Self {
            position,
            attitude,
            nu,
        }
    }

    /// What the effects see of this state.
    pub fn body(&self) -> BodyState {
        BodyState {
            attitude: self.attitude,
            depth: self.position.z,
            nu: self.nu,
        }
    }

    /// η = (x, y, z, φ, θ, ψ) of the origin [m, rad].
    pub fn eta(&self) -> Vector6<f64> {
        let (phi, theta, psi) = euler_zyx(&self.attitude);
        let p = &self.position;
        Vector6::new(p.x, p.y, p.z, phi, theta, psi)
    }
}

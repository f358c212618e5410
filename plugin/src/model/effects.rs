//! Physical effects: each adds a generalized force τ (body axes, about the body origin) to the
//! right-hand side of `M ν̇ + C_RB(ν) ν = Σ τ`. The Bevy plugins register these; the
//! model-alone integrator uses the same ones, so both paths integrate identical equations.

use nalgebra::{UnitQuaternion, Vector6};

use super::actuators::{
    ActuatorContext, ActuatorKind, BallastSpec, ControlSurfaceSpec, FinDeflections, MovingMassSpec,
    OscillatingFinSpec, ThrusterSpec,
};
use super::coefficients::PresteroCoefficients;
use super::coriolis::c_a;
use super::damping::damping_force;
use super::environment::Environment;
use super::restoring::restoring_force;
use super::vehicle::{Hydrodynamics, PhysicalHydrodynamics, VehicleModel};
use super::waterline::Submersion;

/// What an effect may look at when it computes its force.
#[derive(Clone, Copy, Debug)]
pub struct EffectContext<'a> {
    /// The vehicle.
    pub vehicle: &'a VehicleModel,
    /// Body-to-earth (FRD → NED) rotation.
    pub attitude: &'a UnitQuaternion<f64>,
    /// Depth of the body origin, earth z \[m\].
    pub depth: f64,
    /// Body velocity ν [m/s, rad/s].
    pub nu: &'a Vector6<f64>,
    /// Velocity relative to the water ν_r = ν − ν_c [m/s, rad/s].
    pub nu_r: &'a Vector6<f64>,
    /// Fin deflections δr, δs over the step (the control surfaces' acting state).
    pub deflections: &'a FinDeflections,
    /// Each actuator's state at the middle of the step (see [`super::actuators`]).
    pub actuators: &'a [f64],
    /// The water.
    pub environment: &'a Environment,
    /// How much of the hull is under the surface, and the centroid of that part.
    pub submersion: &'a Submersion,
}

impl EffectContext<'_> {
    /// The factor every hydrodynamic force and the added mass carry \[-\]: the submerged fraction
    /// times ρ/ρ_ref (forces and added mass are the water's density times geometry).
    pub fn wetted(&self) -> f64 {
        self.submersion.fraction * self.vehicle.density_ratio(self.environment)
    }
}

/// One physical effect's contribution to τ.
pub trait Effect: Send + Sync + 'static {
    /// Short name, for diagnostics.
    fn name(&self) -> &'static str;
    /// The generalized force [N, N·m] in body axes about the body origin.
    fn tau(&self, ctx: &EffectContext) -> Vector6<f64>;
    /// The actuator kind whose forces this effect sums, if it is one: its actuators' states
    /// are stepped only while the effect is registered.
    fn actuator_kind(&self) -> Option<&'static str> {
        None
    }
    /// Whether [`Self::tau`] can be other than zero for `vehicle` whatever its state: false for
    /// a model the vehicle does not have (the added-mass Coriolis of a coefficient table) or an
    /// actuator kind it does not carry. An evaluation may then leave the effect out: its zeros
    /// change no bit of the sum, which starts from +0 (`hydro_scenario::arena` does, once per
    /// vehicle kind). An effect that gives a force must leave this true.
    fn acts_on(&self, _vehicle: &VehicleModel) -> bool {
        true
    }
}

/// Weight and buoyancy, `−g(η)`: W = m g and the buoyancy ρ g ∇ of the water the vehicle is in
/// ([`VehicleModel::buoyancy`]) times the submerged volume fraction, acting at the file's r_B
/// moved by the shift of the submerged volume's centroid.
#[derive(Clone, Copy, Debug, Default)]
pub struct Restoring;

impl Effect for Restoring {
    fn name(&self) -> &'static str {
        "restoring"
    }
    fn tau(&self, ctx: &EffectContext) -> Vector6<f64> {
        let v = ctx.vehicle;
        let weight = v.mass() * ctx.environment.gravity;
        let sub = ctx.submersion;
        let r_b = v.r_b + (sub.centroid - v.slices.centroid);
        restoring_force(
            ctx.attitude,
            weight,
            sub.fraction * v.buoyancy(ctx.environment),
            &v.r_g,
            &r_b,
        )
    }
}

/// Prestero's coefficient model (drag, lift, added-mass cross terms, fin lift), for vehicles
/// whose hydrodynamics are [`Hydrodynamics::Coefficients`].
#[derive(Clone, Copy, Debug, Default)]
pub struct CoefficientModel;

impl Effect for CoefficientModel {
    fn name(&self) -> &'static str {
        "coefficient model"
    }
    fn acts_on(&self, vehicle: &VehicleModel) -> bool {
        matches!(vehicle.hydrodynamics, Hydrodynamics::Coefficients(_))
    }
    fn tau(&self, ctx: &EffectContext) -> Vector6<f64> {
        match &ctx.vehicle.hydrodynamics {
            Hydrodynamics::Coefficients(c) => {
                ctx.wetted() * PresteroCoefficients::tau(c, ctx.nu_r, ctx.deflections)
            }
            _ => Vector6::zeros(),
        }
    }
}

/// Added-mass Coriolis and Munk moment `−C_A(ν_r) ν_r`, for physical-model and geometry
/// vehicles (a coefficient table holds it in its cross terms).
#[derive(Clone, Copy, Debug, Default)]
pub struct AddedMassCoriolis;

impl Effect for AddedMassCoriolis {
    fn name(&self) -> &'static str {
        "added-mass Coriolis"
    }
    fn acts_on(&self, vehicle: &VehicleModel) -> bool {
        matches!(
            vehicle.hydrodynamics,
            Hydrodynamics::Physical(_) | Hydrodynamics::Surfaces(_)
        )
    }
    fn tau(&self, ctx: &EffectContext) -> Vector6<f64> {
        match &ctx.vehicle.hydrodynamics {
            Hydrodynamics::Physical(_) | Hydrodynamics::Surfaces(_) => {
                -ctx.wetted() * c_a(&ctx.vehicle.m_a, ctx.nu_r) * ctx.nu_r
            }
            _ => Vector6::zeros(),
        }
    }
}

/// Linear and quadratic damping `−D(ν_r) ν_r` of physical-model vehicles, and the hull drag
/// (axial and strip crossflow) of geometry vehicles at run time.
#[derive(Clone, Copy, Debug, Default)]
pub struct Damping;

impl Effect for Damping {
    fn name(&self) -> &'static str {
        "damping"
    }
    fn acts_on(&self, vehicle: &VehicleModel) -> bool {
        matches!(
            vehicle.hydrodynamics,
            Hydrodynamics::Physical(_) | Hydrodynamics::Surfaces(_)
        )
    }
    fn tau(&self, ctx: &EffectContext) -> Vector6<f64> {
        match &ctx.vehicle.hydrodynamics {
            Hydrodynamics::Physical(PhysicalHydrodynamics {
                linear_damping,
                quadratic_damping,
                ..
            }) => ctx.wetted() * damping_force(linear_damping, quadratic_damping, ctx.nu_r),
            Hydrodynamics::Surfaces(s) => {
                ctx.wetted() * s.hull_drag(ctx.nu_r, ctx.environment.kinematic_viscosity)
            }
            _ => Vector6::zeros(),
        }
    }
}

/// Lift of a geometry vehicle at run time: Hoerner's body lift and every fin as a lifting
/// surface in its local flow, with stall ([`crate::model::geometry::SurfaceModel::lift`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct Lift;

impl Effect for Lift {
    fn name(&self) -> &'static str {
        "lift"
    }
    fn acts_on(&self, vehicle: &VehicleModel) -> bool {
        matches!(vehicle.hydrodynamics, Hydrodynamics::Surfaces(_))
    }
    fn tau(&self, ctx: &EffectContext) -> Vector6<f64> {
        match &ctx.vehicle.hydrodynamics {
            Hydrodynamics::Surfaces(s) => ctx.wetted() * s.lift(ctx.nu_r, ctx.deflections),
            _ => Vector6::zeros(),
        }
    }
}

/// The forces of every actuator of one kind ([`super::actuators`]): thrust and reaction torque
/// of thrusters, the weight or buoyancy of ballast, the weight moment of a moving mass. Fin
/// servos have none of their own (their deflection enters the hydrodynamic model).
#[derive(Clone, Copy, Debug)]
pub struct ActuatorForces {
    /// The kind (`Actuator::kind`).
    pub kind: &'static str,
}

impl Effect for ActuatorForces {
    fn name(&self) -> &'static str {
        self.kind
    }
    fn tau(&self, ctx: &EffectContext) -> Vector6<f64> {
        let actuators = &ctx.vehicle.actuators;
        let Some(list) = actuators.of_kind(self.kind) else {
            return Vector6::zeros();
        };
        let actx = ActuatorContext {
            attitude: ctx.attitude,
            nu_r: ctx.nu_r,
            environment: ctx.environment,
            submerged: ctx.submersion.fraction,
            depth: ctx.depth,
        };
        actuators.tau_of(list, ctx.actuators, &actx)
    }
    fn actuator_kind(&self) -> Option<&'static str> {
        Some(self.kind)
    }
    fn acts_on(&self, vehicle: &VehicleModel) -> bool {
        vehicle.actuators.kind_exerts_force(self.kind)
    }
}

/// The labels of the actuator kinds built in, each with its plugin.
pub const ACTUATOR_KINDS: [&str; 5] = [
    ThrusterSpec::KIND,
    ControlSurfaceSpec::KIND,
    BallastSpec::KIND,
    MovingMassSpec::KIND,
    OscillatingFinSpec::KIND,
];

impl ActuatorForces {
    /// The forces of the actuators of kind `K`.
    pub fn of<K: ActuatorKind>() -> Self {
        Self { kind: K::KIND }
    }
}

/// The effects of `list` that act on `vehicle` ([`Effect::acts_on`]), in the list's order,
/// on the stack for up to 16: the list an evaluation of that vehicle needs. The forces it sums
/// are the same bits as the whole list's (the others give zeros, and a sum that starts from +0
/// never holds −0, so adding them changes nothing).
pub fn acting_effects<'a>(
    list: &[&'a dyn Effect],
    vehicle: &VehicleModel,
) -> smallvec::SmallVec<[&'a dyn Effect; 16]> {
    list.iter()
        .copied()
        .filter(|e| e.acts_on(vehicle))
        .collect()
}

/// Every built-in effect, in the order the plugins register them.
pub fn all_effects() -> Vec<std::sync::Arc<dyn Effect>> {
    let mut effects: Vec<std::sync::Arc<dyn Effect>> = vec![
        std::sync::Arc::new(Restoring),
        std::sync::Arc::new(CoefficientModel),
        std::sync::Arc::new(AddedMassCoriolis),
        std::sync::Arc::new(Damping),
        std::sync::Arc::new(Lift),
    ];
    for kind in ACTUATOR_KINDS {
        effects.push(std::sync::Arc::new(ActuatorForces { kind }));
    }
    effects
}

//! A vehicle as its file describes it: the rigid body, the buoyancy, the hydrodynamics (one
//! model of three), the hull, the actuators. Data only, with what the file's numbers mean; the
//! checks are the vehicle's (`super::vehicle`) and its physical limits'
//! (`super::physical_limits`), which both read these types.

use serde::{Deserialize, Serialize};

use super::actuators::{ActuatorSpec, AllocationSpec};
use super::coefficients::PresteroCoefficients;
use super::geometry::{EndShape, GeometrySpec, HullShape, SurfaceModel};

/// Rigid-body mass properties, about the body origin (for REMUS the centre of buoyancy).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RigidBodySpec {
    /// Dry mass m \[kg\]; the weight is W = m·g with g from the environment.
    pub mass: f64,
    /// Centre of gravity r_G = (x_g, y_g, z_g) in body axes, relative to the origin \[m\].
    pub r_g: [f64; 3],
    /// Moments of inertia (I_xx, I_yy, I_zz) about the body origin, body axes \[kg·m²\].
    pub inertia: [f64; 3],
    /// Products of inertia (I_xy, I_xz, I_yz) about the body origin \[kg·m²\].
    #[serde(default)]
    pub products_of_inertia: [f64; 3],
}

/// Standard gravity g₀ \[m/s²\] at which a file's buoyant force is given (and the default of
/// [`super::Environment::gravity`]).
pub const STANDARD_GRAVITY: f64 = 9.81;

/// Sea water, ρ = 1030 kg/m³: the density a file's buoyancy, added mass and coefficients are
/// given at unless it says otherwise (Prestero's value for REMUS, and
/// [`super::Environment::density`]'s default).
pub const SEA_WATER_DENSITY: f64 = 1030.0;

/// Buoyancy: the weight of the displaced water and where it acts.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BuoyancySpec {
    /// Buoyant force B = ρ_ref g₀ ∇ \[N\] of the whole vehicle under water, at the vehicle's
    /// reference density ([`VehicleSpec::reference_density`]) and standard gravity g₀ =
    /// 9.81 m/s². It fixes the displaced volume ∇; in water of density ρ under gravity g the
    /// buoyancy is ρ g ∇ ([`VehicleModel::buoyancy`](super::vehicle::VehicleModel::buoyancy)).
    pub force: f64,
    /// Centre of buoyancy r_B in body axes, relative to the origin \[m\].
    pub r_b: [f64; 3],
    /// The file claims neutral buoyancy: checked at load, `force` must equal m g₀ to
    /// [`super::physical_limits::NEUTRAL_TOLERANCE`] (an override that changes B or m drops
    /// the claim).
    #[serde(default)]
    pub neutral: bool,
}

/// Fossen matrix-form hydrodynamics: `M_A ν̇_r + C_A(ν_r) ν_r + D(ν_r) ν_r`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PhysicalHydrodynamics {
    /// Added-mass matrix M_A, rows of six, Fossen's sign convention (M_A = −∂τ/∂ν̇, so a
    /// sphere has +½ρV on the translational diagonal) [kg, kg·m, kg·m²]. Six rows of six,
    /// written `[(..), ..]`; must be symmetric and positive semi-definite.
    pub added_mass: Vec<[f64; 6]>,
    /// Linear damping D_L diagonal (≥ 0): τ = −D_L ν_r [kg/s, kg·m²/s].
    #[serde(default)]
    pub linear_damping: [f64; 6],
    /// Quadratic damping D_Q diagonal (≥ 0): τ = −D_Q |ν_r| ν_r [kg/m, kg·m²].
    #[serde(default)]
    pub quadratic_damping: [f64; 6],
}

/// How a vehicle's hydrodynamic forces are described: one model or the other, never both, so
/// no term is counted twice.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub enum Hydrodynamics {
    /// Prestero's dimensional coefficient table (its cross terms hold C_A and fin lift).
    Coefficients(Box<PresteroCoefficients>),
    /// Fossen's matrix form (C_A computed from M_A).
    Physical(PhysicalHydrodynamics),
    /// Hull and fin geometry: simulated by its run-time physical model, or turned into
    /// Prestero's coefficient table when the vehicle is loaded ([`GeometrySpec::model`]).
    Geometry(Box<GeometrySpec>),
    /// A geometry's run-time physical model (what `Geometry(model: Surfaces)` resolves to; not
    /// written in files).
    #[serde(skip)]
    Surfaces(Box<SurfaceModel>),
}

/// Overall hull dimensions: the collision shape (a capsule) and, for a vehicle not described
/// by its geometry, the shape whose submerged part gives the buoyancy at the waterline (a
/// cylinder with hemispherical ends).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HullSpec {
    /// Overall length \[m\] (at least the diameter).
    pub length: f64,
    /// Maximum diameter \[m\].
    pub diameter: f64,
    /// Distance of the body origin aft of the nose \[m\]; by default half the length.
    #[serde(default)]
    pub origin_from_nose: Option<f64>,
    /// For an open-frame vehicle (an ROV): its width and height \[m\]; the collider is then a
    /// box `length × width × height` centred on the hull.
    #[serde(default)]
    pub open_frame: Option<(f64, f64)>,
}

impl HullSpec {
    /// The capsule this describes, as a hull shape.
    pub fn capsule(&self) -> HullShape {
        HullShape::Cylinder {
            length: self.length,
            diameter: self.diameter,
            nose: EndShape::Hemisphere,
            tail: EndShape::Hemisphere,
        }
    }

    /// The body origin's distance aft of the nose \[m\].
    pub fn origin(&self) -> f64 {
        self.origin_from_nose.unwrap_or(0.5 * self.length)
    }
}

/// A vehicle as its RON file describes it (written `Vehicle(...)`).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields, rename = "Vehicle")]
pub struct VehicleSpec {
    /// Display name.
    pub name: String,
    /// Mass, CG and inertia.
    pub rigid_body: RigidBodySpec,
    /// Buoyant force and centre of buoyancy.
    pub buoyancy: BuoyancySpec,
    /// The hydrodynamic model.
    pub hydrodynamics: Hydrodynamics,
    /// Propellers, thrusters, fin servos, buoyancy engines, moving masses
    /// ([`super::actuators`]); each declares a command channel named after it.
    #[serde(default)]
    pub actuators: Vec<ActuatorSpec>,
    /// Thrust allocation: a desired τ on these DOFs → thruster commands.
    #[serde(default)]
    pub allocation: Option<AllocationSpec>,
    /// Hull dimensions for the collider.
    pub hull: HullSpec,
    /// Water density ρ_ref \[kg/m³\] that `buoyancy.force`, the added mass and the hydrodynamic
    /// coefficients are given at; in water of density ρ they all scale by ρ/ρ_ref. By default
    /// a geometry's `water_density` (the density its coefficients are derived for), else sea
    /// water, 1030 kg/m³.
    #[serde(default)]
    pub reference_density: Option<f64>,
}

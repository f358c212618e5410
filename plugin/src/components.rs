//! Components and resources of the plugin.

use std::sync::Arc;

use bevy::prelude::*;
use nalgebra::Vector6;

use crate::model::{ControlInputs, Environment, VehicleModel};

/// A hydrodynamic body: its model. Put it on an entity with a Rapier `RigidBody::Dynamic`
/// (see [`crate::spawn::hydro_body_bundle`], which adds the rest).
#[derive(Component, Clone, Debug)]
#[require(Controls, HydroState, ExternalGeneralizedForce)]
pub struct HydroBody {
    /// The vehicle's checked model.
    pub model: Arc<VehicleModel>,
}

/// The vehicle's actuator commands: rudder δr [rad], stern planes δs [rad], propeller n [-].
/// Clamped to the vehicle's limits before use.
#[derive(Component, Clone, Copy, Debug, Default, Deref, DerefMut, PartialEq)]
pub struct Controls(pub ControlInputs);

/// An extra generalized force τ [N, N·m] in body axes about the body origin, held for each
/// step (for user effects, thrusters written elsewhere, disturbances).
#[derive(Component, Clone, Copy, Debug, Default, Deref, DerefMut, PartialEq)]
pub struct ExternalGeneralizedForce(pub Vector6<f64>);

/// The body's state as the model sees it, refreshed every fixed step (read-only for users).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct HydroState {
    /// η = (x north, y east, z depth [m], φ, θ, ψ [rad]) of the body origin.
    pub eta: Vector6<f64>,
    /// ν = (u, v, w [m/s], p, q, r [rad/s]) at the body origin, body axes.
    pub nu: Vector6<f64>,
    /// ν_r = ν − ν_c, relative to the water.
    pub nu_r: Vector6<f64>,
    /// ν̇ applied in the last step [m/s², rad/s²] (evaluated at `nu_mid`).
    pub nu_dot: Vector6<f64>,
    /// ν at the middle of the last step, where ν̇ was evaluated (the midpoint rule) [m/s, rad/s].
    pub nu_mid: Vector6<f64>,
}

/// Marks a body whose simulation diverged; it gets no more hydrodynamic forces.
#[derive(Component, Clone, Debug, PartialEq)]
pub struct Diverged {
    /// Fixed step (counted from 1) at which it was detected.
    pub step: u64,
    /// What was wrong.
    pub reason: String,
}

/// The water: density, gravity and current.
#[derive(Resource, Clone, Copy, Debug, Default, Deref, DerefMut, PartialEq)]
pub struct WaterEnvironment(pub Environment);

/// Limits beyond which a body counts as diverged.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct HydroSettings {
    /// Largest linear speed |ν1| [m/s].
    pub max_speed: f64,
    /// Largest angular speed |ν2| [rad/s].
    pub max_angular_speed: f64,
}

impl Default for HydroSettings {
    fn default() -> Self {
        Self {
            max_speed: 50.0,
            max_angular_speed: 50.0,
        }
    }
}

/// Number of hydrodynamic fixed steps run so far.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HydroStepCount(pub u64);

/// The effects the Solve step sums, one per effect plugin.
#[derive(Resource, Default, Clone)]
pub struct HydroEffects(pub Vec<Arc<dyn crate::model::Effect>>);

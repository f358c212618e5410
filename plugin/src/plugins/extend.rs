//! The doors a user's crate extends the step through: an [`Effect`] registered here is summed by
//! the solve in every step, an [`ActuatorKind`] registered here can be named by a vehicle file
//! and is stepped and summed, exactly as the built-in effects and kinds are (they come in the
//! same way), and a [`SensorKind`] or a [`ControllerKind`] registered here can be carried by a
//! scenario.

use std::sync::Arc;

use bevy::prelude::*;

use crate::components::HydroEffects;
use crate::model::Effect;
use crate::model::actuators::{ActuatorKind, register_actuator_kind};
use crate::model::effects::ActuatorForces;
use crate::plugins::controller_kinds::{ControllerKind, register_controller_kind};
use crate::plugins::sensor_suite::{SensorKind, register_sensor_kind};

/// Registering parts of the hydrodynamic step with an [`App`].
pub trait HydroAppExt {
    /// Adds `effect` to the forces the Solve step sums for every hydrodynamic body (after
    /// those registered before it; the order of a sum of floats decides its last bits). An
    /// effect meant for some vehicles only returns zero for the others (its context has the
    /// vehicle's model: test its name or a field).
    ///
    /// ```no_run
    /// use bevy::prelude::*;
    /// use bevy_hydrodynamics::model::{Effect, EffectContext};
    /// use bevy_hydrodynamics::nalgebra::Vector6;
    /// use bevy_hydrodynamics::prelude::*;
    ///
    /// /// A constant push forward \[N\], in body axes.
    /// struct Push(f64);
    /// impl Effect for Push {
    ///     fn name(&self) -> &'static str { "push" }
    ///     fn tau(&self, _: &EffectContext) -> Vector6<f64> { Vector6::new(self.0, 0.0, 0.0, 0.0, 0.0, 0.0) }
    /// }
    /// App::new().add_plugins(HydroPlugins::default()).add_hydro_effect(Push(2.0));
    /// ```
    fn add_hydro_effect(&mut self, effect: impl Effect) -> &mut Self;

    /// Registers the actuator kind `K`, so that vehicle files can list `K::NAME(…)`, and adds
    /// its [`ActuatorForces`] effect: the Actuate step moves the state of its actuators and the
    /// Solve step sums their forces. The scenario crate's `custom_actuator` example adds one.
    ///
    /// # Panics
    ///
    /// When another type has registered `K::NAME` or `K::KIND` (two crates' kinds under one
    /// name): a file could not say which it means.
    fn add_actuator_kind<K: ActuatorKind>(&mut self) -> &mut Self;

    /// Registers the sensor kind `K`, so that a scenario's sensors can list it
    /// (`others: [K::NAME(…)]`). Its measuring system is the caller's to add, in
    /// [`HydroSystems::Sense`](crate::HydroSystems::Sense).
    ///
    /// # Panics
    ///
    /// When another type has registered `K::NAME`.
    fn add_sensor_kind<K: SensorKind>(&mut self) -> &mut Self;

    /// Registers the controller kind `K`, so that a scenario can list it
    /// (`controllers: [K::NAME(…)]`). Its system, which writes the vehicle's commands, is the
    /// caller's to add, in [`HydroSystems::Control`](crate::HydroSystems::Control).
    ///
    /// # Panics
    ///
    /// When another type has registered `K::NAME`.
    fn add_controller_kind<K: ControllerKind>(&mut self) -> &mut Self;
}

impl HydroAppExt for App {
    fn add_hydro_effect(&mut self, effect: impl Effect) -> &mut Self {
        self.init_resource::<HydroEffects>();
        self.world_mut()
            .resource_mut::<HydroEffects>()
            .0
            .push(Arc::new(effect));
        self
    }

    fn add_actuator_kind<K: ActuatorKind>(&mut self) -> &mut Self {
        if let Err(clash) = register_actuator_kind::<K>() {
            panic!("{clash}");
        }
        self.add_hydro_effect(ActuatorForces::of::<K>())
    }

    fn add_sensor_kind<K: SensorKind>(&mut self) -> &mut Self {
        if let Err(clash) = register_sensor_kind::<K>() {
            panic!("{clash}");
        }
        self
    }

    fn add_controller_kind<K: ControllerKind>(&mut self) -> &mut Self {
        if let Err(clash) = register_controller_kind::<K>() {
            panic!("{clash}");
        }
        self
    }
}

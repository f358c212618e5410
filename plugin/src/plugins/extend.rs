//! The door a user's crate extends the step through: an [`Effect`] registered here is summed by
//! the solve in every step, exactly as the built-in effects are (they come in the same way).

use std::sync::Arc;

use bevy::prelude::*;

use crate::components::HydroEffects;
use crate::model::Effect;

/// Registering parts of the hydrodynamic step with an [`App`].
pub trait HydroAppExt {
    /// Adds `effect` to the forces the Solve step sums for every hydrodynamic body (after
    /// those registered before it; the order of a sum of floats decides its last bits).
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
}

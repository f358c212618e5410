//! The Bevy plugins.

use bevy::app::PluginGroupBuilder;
use bevy::ecs::intern::Interned;
use bevy::ecs::schedule::ScheduleLabel;
use bevy::prelude::*;

pub mod core;
pub mod effect_plugins;
pub mod systems;

pub use self::core::{HydroCorePlugin, HydroSystems};
pub use effect_plugins::*;

/// Every hydrodynamic plugin: the core and one plugin per effect.
///
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_hydrodynamics::prelude::*;
/// App::new().add_plugins(HydroPlugins::default().build().disable::<PropellerPlugin>());
/// ```
#[derive(Debug, Clone)]
pub struct HydroPlugins {
    /// The schedule the hydrodynamics run in; must be Rapier's (default `FixedUpdate`).
    pub schedule: Interned<dyn ScheduleLabel>,
}

impl Default for HydroPlugins {
    fn default() -> Self {
        Self {
            schedule: FixedUpdate.intern(),
        }
    }
}

impl HydroPlugins {
    /// Runs the hydrodynamics in `schedule` (Rapier must run there too).
    pub fn in_schedule(schedule: impl ScheduleLabel) -> Self {
        Self {
            schedule: schedule.intern(),
        }
    }
}

impl PluginGroup for HydroPlugins {
    fn build(self) -> PluginGroupBuilder {
        PluginGroupBuilder::start::<Self>()
            .add(HydroCorePlugin {
                schedule: self.schedule,
            })
            .add(RestoringPlugin)
            .add(CoefficientModelPlugin)
            .add(AddedMassCoriolisPlugin)
            .add(DampingPlugin)
            .add(LiftPlugin)
            .add(PropellerPlugin)
    }
}

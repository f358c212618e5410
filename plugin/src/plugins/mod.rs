//! The Bevy plugins.

use bevy::app::PluginGroupBuilder;
use bevy::ecs::intern::Interned;
use bevy::ecs::schedule::ScheduleLabel;
use bevy::prelude::*;

/// Defines a plugin that registers one [`crate::model::Effect`] with the Solve step, through
/// the door a user's effect takes ([`HydroAppExt::add_hydro_effect`]).
macro_rules! effect_plugin {
    ($(#[doc = $doc:literal])* $plugin:ident => $effect:expr) => {
        $(#[doc = $doc])*
        #[derive(Debug, Clone, Copy, Default)]
        pub struct $plugin;

        impl bevy::prelude::Plugin for $plugin {
            fn build(&self, app: &mut bevy::prelude::App) {
                crate::plugins::HydroAppExt::add_hydro_effect(app, $effect);
            }
        }
    };
}

pub mod actuator_plugins;
pub mod contact_points;
pub mod contacts;
pub mod control;
pub mod controller_kinds;
pub mod core;
pub mod effect_plugins;
pub mod extend;
pub mod floating_origin;
pub mod sensor_suite;
pub mod sensors;
pub mod systems;

pub use self::core::{HydroCorePlugin, HydroSystems};
pub use actuator_plugins::*;
pub use control::{Autopilot, AutopilotPlugin};
pub use controller_kinds::{Controller, ControllerKind, ControllerSpec, register_controller_kind};
pub use effect_plugins::*;
pub use extend::HydroAppExt;
pub use sensor_suite::{
    Sensor, SensorField, SensorKind, SensorSpec, SensorStream, SensorsSpec, insert_sensors,
    register_sensor_kind,
};
pub use sensors::{
    Compass, CompassPlugin, DepthSensor, DepthSensorPlugin, Dvl, DvlPlugin, Gps, GpsPlugin, Imu,
    ImuPlugin,
};

/// Every hydrodynamic plugin: the core, one plugin per effect, one per actuator kind, one per
/// sensor and the autopilots.
///
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_hydrodynamics::prelude::*;
/// App::new().add_plugins(HydroPlugins::default().build().disable::<ThrusterPlugin>());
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
            .add(ThrusterPlugin)
            .add(ControlSurfacePlugin)
            .add(BallastPlugin)
            .add(MovingMassPlugin)
            .add(FinPropulsionPlugin)
            .add(DepthSensorPlugin {
                schedule: self.schedule,
            })
            .add(CompassPlugin {
                schedule: self.schedule,
            })
            .add(ImuPlugin {
                schedule: self.schedule,
            })
            .add(DvlPlugin {
                schedule: self.schedule,
            })
            .add(GpsPlugin {
                schedule: self.schedule,
            })
            .add(AutopilotPlugin {
                schedule: self.schedule,
            })
    }
}

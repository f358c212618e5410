//! Sensors in Bevy: each a component holding the pure sensor and its last reading, and a plugin
//! whose system measures in [`HydroSystems::Sense`](crate::HydroSystems::Sense) from the state
//! just read. The [`crate::Autopilot`] reads a sensor's reading instead of the truth when the
//! vehicle carries it.

use bevy::ecs::intern::Interned;
use bevy::ecs::schedule::ScheduleLabel;
use bevy::prelude::*;

use crate::components::{Diverged, HydroState};
use crate::model::sensors;
use crate::plugins::HydroSystems;

/// A pressure depth sensor on the body and its last reading [m].
#[derive(Component, Clone, Debug)]
pub struct DepthSensor {
    /// The sensor.
    pub sensor: sensors::DepthSensor,
    /// The last measured depth [m]; `None` before the first step.
    pub reading: Option<f64>,
}

/// A compass on the body and its last reading [rad].
#[derive(Component, Clone, Debug)]
pub struct Compass {
    /// The sensor.
    pub sensor: sensors::Compass,
    /// The last measured heading [rad]; `None` before the first step.
    pub reading: Option<f64>,
}

impl DepthSensor {
    /// A depth sensor with this noise [m] and seed.
    pub fn new(noise: sensors::NoiseSpec, seed: u64) -> Self {
        Self {
            sensor: sensors::DepthSensor::new(noise, seed),
            reading: None,
        }
    }
}

impl Compass {
    /// A compass with this noise [rad] and seed.
    pub fn new(noise: sensors::NoiseSpec, seed: u64) -> Self {
        Self {
            sensor: sensors::Compass::new(noise, seed),
            reading: None,
        }
    }
}

/// Defines a sensor plugin running its system in `HydroSystems::Sense`.
macro_rules! sensor_plugin {
    ($(#[doc = $doc:literal])* $plugin:ident => $system:ident) => {
        $(#[doc = $doc])*
        #[derive(Debug, Clone)]
        pub struct $plugin {
            /// The schedule the hydrodynamics run in.
            pub schedule: Interned<dyn ScheduleLabel>,
        }

        impl Default for $plugin {
            fn default() -> Self {
                Self {
                    schedule: FixedUpdate.intern(),
                }
            }
        }

        impl Plugin for $plugin {
            fn build(&self, app: &mut App) {
                app.add_systems(self.schedule, $system.in_set(HydroSystems::Sense));
            }
        }
    };
}

sensor_plugin! {
    /// Measures every [`DepthSensor`]. Part of [`crate::HydroPlugins`].
    DepthSensorPlugin => measure_depth
}
sensor_plugin! {
    /// Measures every [`Compass`]. Part of [`crate::HydroPlugins`].
    CompassPlugin => measure_heading
}

/// Sense: depth sensors read the body origin's depth.
pub fn measure_depth(mut bodies: Query<(&HydroState, &mut DepthSensor), Without<Diverged>>) {
    for (state, mut s) in &mut bodies {
        let z = s.sensor.measure(state.eta[2]);
        s.reading = Some(z);
    }
}

/// Sense: compasses read the heading.
pub fn measure_heading(mut bodies: Query<(&HydroState, &mut Compass), Without<Diverged>>) {
    for (state, mut s) in &mut bodies {
        let psi = s.sensor.measure(state.eta[5]);
        s.reading = Some(psi);
    }
}

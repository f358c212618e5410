//! One plugin per actuator kind ([`crate::model::actuators`]): each comes through the door a
//! user's kind takes, [`HydroAppExt::add_actuator_kind`], which registers the kind's
//! [`ActuatorForces`](crate::model::effects::ActuatorForces) effect; that effect both sums its
//! actuators' forces and lets the Actuate step move their state. Leaving one out
//! (`.disable::<BallastPlugin>()`) keeps that kind's actuators at their initial state, with no
//! force (a file naming the kind is still read: the built-in kinds are always registered).

use bevy::prelude::*;

use crate::model::actuators::{
    BallastSpec, ControlSurfaceSpec, MovingMassSpec, OscillatingFinSpec, ThrusterSpec,
};
use crate::plugins::HydroAppExt;

/// Defines the plugin of one built-in actuator kind.
macro_rules! actuator_plugin {
    ($(#[doc = $doc:literal])* $plugin:ident => $spec:ty) => {
        $(#[doc = $doc])*
        #[derive(Debug, Clone, Copy, Default)]
        pub struct $plugin;

        impl Plugin for $plugin {
            fn build(&self, app: &mut App) {
                app.add_actuator_kind::<$spec>();
            }
        }
    };
}

actuator_plugin! {
    /// Propellers and thrusters: shaft-speed dynamics, `T = K_T ρ D⁴ |n| n`, reaction torque
    /// (Fossen 2011 ch. 9).
    ThrusterPlugin => ThrusterSpec
}
actuator_plugin! {
    /// Fin servos: the rudder and stern-plane deflections follow their commands at a rate limit.
    ControlSurfacePlugin => ControlSurfaceSpec
}
actuator_plugin! {
    /// Buoyancy engines: an internal tank or an external bladder pumped at a limited rate.
    BallastPlugin => BallastSpec
}
actuator_plugin! {
    /// Moving masses: an internal mass sliding along a body axis (trim and heel).
    MovingMassPlugin => MovingMassSpec
}
actuator_plugin! {
    /// Fin propulsion: oscillating fins whose thrust `T_av(f) + T_osc(f) sin φ` acts along
    /// their inclined direction (seed 000, the mini CyberSeal).
    FinPropulsionPlugin => OscillatingFinSpec
}

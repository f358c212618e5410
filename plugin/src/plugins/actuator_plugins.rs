//! One plugin per actuator kind ([`crate::model::actuators`]): each registers the kind's
//! [`ActuatorForces`] effect, which both sums its actuators' forces and lets the Actuate step
//! move their state. Leaving one out (`.disable::<BallastPlugin>()`) keeps that kind's
//! actuators at their initial state, with no force.

use crate::model::effects::ActuatorForces;

effect_plugin! {
    /// Propellers and thrusters: shaft-speed dynamics, `T = K_T ρ D⁴ |n| n`, reaction torque
    /// (Fossen 2011 ch. 9).
    ThrusterPlugin => ActuatorForces { kind: "thruster" }
}
effect_plugin! {
    /// Fin servos: the rudder and stern-plane deflections follow their commands at a rate limit.
    ControlSurfacePlugin => ActuatorForces { kind: "control surface" }
}
effect_plugin! {
    /// Buoyancy engines: an internal tank or an external bladder pumped at a limited rate.
    BallastPlugin => ActuatorForces { kind: "ballast" }
}
effect_plugin! {
    /// Moving masses: an internal mass sliding along a body axis (trim and heel).
    MovingMassPlugin => ActuatorForces { kind: "moving mass" }
}
effect_plugin! {
    /// Fin propulsion: oscillating fins whose thrust `T_av(f) + T_osc(f) sin φ` acts along
    /// their inclined direction (seed 000, the mini CyberSeal).
    FinPropulsionPlugin => ActuatorForces { kind: "oscillating fin" }
}

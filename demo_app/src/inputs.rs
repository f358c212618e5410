//! What the next physics step is given: one command per channel of the vehicle, and a desired
//! τ when its thrust allocation drives the thrusters. The keyboard ([`crate::flight_keys`])
//! steers these; the simulation writes them into the vehicle.

use bevy_hydrodynamics::model::{ActuatorState, VehicleModel};
use bevy_hydrodynamics::nalgebra::Vector6;

/// What the next step is given: one command per channel, and the desired τ when the thrust
/// allocation drives the thrusters (it then overwrites their channels).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Inputs {
    /// One command per channel of the vehicle, in its unit.
    pub commands: Vec<f64>,
    /// Desired τ for the allocation [N, N·m], body axes about the origin; `None`: the
    /// allocation is left as it is (off unless it was switched on).
    pub tau: Option<Vector6<f64>>,
}

/// The inputs held from a vehicle's start: its actuators' commands, and no force yet for a
/// vehicle flown through its allocation.
pub fn held_at_start(model: &VehicleModel, actuators: &ActuatorState) -> Inputs {
    Inputs {
        commands: actuators.commands.clone(),
        tau: model.allocator.as_ref().map(|_| Vector6::zeros()),
    }
}

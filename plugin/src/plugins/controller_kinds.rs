//! The door a controller comes through, the built-in autopilot's and a user's alike.
//!
//! A [`Controller`] is checked against the vehicle it flies, put on the body (its component),
//! and read into telemetry through this trait alone. The scenario crate spawns and records the
//! built-in autopilot (`autopilot: (…)` in a scenario) through it, and a user's kind, written
//! `controllers: [Name(…)]` in a scenario, is read through the registry of
//! [`ControllerKind`]s ([`register_controller_kind`], or
//! [`HydroAppExt::add_controller_kind`](crate::HydroAppExt::add_controller_kind) in an app).
//! The controller's system, which writes [`Controls`](crate::Controls) (or an
//! [`Allocation`](crate::Allocation)'s τ) in [`crate::HydroSystems::Control`], is the user's
//! plugin's. A command past its channel's range is clamped by the actuators, as every command
//! is.

use std::fmt;

use bevy::ecs::world::EntityRef;
use bevy::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::model::VehicleModel;
use crate::model::kind_registry::{KindClash, Kinds, named_spec_of_kinds};

/// A controller a vehicle can carry: how it is checked against the vehicle, put on its body
/// and read into telemetry.
pub trait Controller: Send + Sync + fmt::Debug {
    /// Checks it against the vehicle it flies (a channel it drives exists, a gain is finite):
    /// (field, message), the field relative to the controller (`channel`).
    fn validate(&self, _vehicle: &VehicleModel) -> Result<(), (String, String)> {
        Ok(())
    }
    /// Gives the body `entity` (a vehicle of `vehicle`) the controller's component.
    fn insert(&self, entity: &mut EntityCommands, vehicle: &VehicleModel);
    /// Names of its telemetry columns (`speed_hold.error`); units in the controller's docs.
    fn columns(&self) -> Vec<String> {
        Vec::new()
    }
    /// Its state on `body`, exactly one value per column appended to `out` (`NaN` for a loop
    /// that is off), whatever the body holds: the telemetry's later columns follow them.
    fn read(&self, _body: EntityRef, _out: &mut Vec<f64>) {}
}

/// A controller a scenario names, `controllers: [NAME(…)]`: a [`Controller`] whose spec a
/// file holds.
///
/// `scenario/examples/custom_actuator` adds one (a speed hold) and flies it from a scenario.
pub trait ControllerKind:
    Controller + Serialize + DeserializeOwned + Clone + PartialEq + Send + Sync + 'static
{
    /// The name a scenario writes it under: `SpeedHold` in `controllers: [SpeedHold(…)]`.
    const NAME: &'static str;
}

named_spec_of_kinds!(
    /// A controller as a scenario writes it, of any registered [`ControllerKind`].
    ControllerSpec(AnyController: Controller),
    ControllerKind,
    KINDS
);

impl ControllerSpec {
    /// The controller.
    pub fn controller(&self) -> &dyn Controller {
        &*self.0
    }
}

/// The registered controller kinds (the built-in autopilot has a field of its own).
static KINDS: Kinds<dyn AnyController> = Kinds::new("controller", "ControllerSpec", Vec::new);

/// Registers the controller kind `K`, so that a scenario can carry it (`controllers:
/// [K::NAME(…)]`). Registering it again is harmless; another type under its name is refused.
pub fn register_controller_kind<K: ControllerKind>() -> Result<(), KindClash> {
    KINDS.register(entry::<K>())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With no controller kind registered (the plugin's own tests register none), a file
    /// naming one says who registers kinds, rather than serde's "there are no variants".
    #[test]
    fn a_kind_nobody_registered_is_refused_with_how_to_register_one() {
        let err =
            ron::from_str::<ControllerSpec>("SpeedHold(kp: 1.0)").expect_err("none registered");
        let message = err.to_string();
        assert!(
            message.contains("unknown controller kind `SpeedHold`")
                && message.contains("register_controller_kind"),
            "{message}"
        );
    }
}

//! The actuator kinds a vehicle file can name. Every kind, built in or a user's, is an
//! [`ActuatorKind`] registered here under the name a file writes it with, and
//! [`ActuatorSpec`] reads `Name(…)` by looking that name up: no kind is matched by name
//! anywhere else.
//!
//! The five built-in kinds are registered before anything is read. A user's kind is registered
//! by [`register_actuator_kind`] (or, in an app, by
//! [`HydroAppExt::add_actuator_kind`](crate::HydroAppExt::add_actuator_kind), which the
//! built-in kinds' plugins call too) before the first file that names it is read.

use std::any::Any;
use std::fmt;
use std::sync::Arc;

use serde::Serialize;
use serde::de::DeserializeOwned;

use super::{
    Actuator, BallastSpec, ControlSurfaceSpec, MovingMassSpec, OscillatingFinSpec, ThrusterSpec,
    VehicleScale,
};
pub use crate::model::kind_registry::KindClash;
use crate::model::kind_registry::{Entry, Kinds, spec_of_kinds};
use crate::model::spec_error::SpecError;

/// A kind of actuator as a vehicle file writes it: the spec's fields are what the file holds
/// inside `NAME(…)`, and [`Self::build`] checks them and makes the [`Actuator`].
///
/// ```
/// use std::sync::Arc;
/// use bevy_hydrodynamics::model::actuators::{
///     Actuator, ActuatorKind, ActuatorSpec, ChannelSpec, Response, VehicleScale, register_actuator_kind,
/// };
/// use bevy_hydrodynamics::model::SpecError;
///
/// /// A light that does nothing but follow its command (a toy kind).
/// #[derive(serde::Serialize, serde::Deserialize, Clone, Debug, PartialEq)]
/// struct LampSpec { name: String }
///
/// #[derive(Debug)]
/// struct Lamp { name: String, response: Response }
///
/// impl Actuator for Lamp {
///     fn kind(&self) -> &'static str { LampSpec::KIND }
///     fn name(&self) -> &str { &self.name }
///     fn channels(&self) -> Vec<ChannelSpec> { vec![ChannelSpec::new(&self.name, (0.0, 1.0), "-")] }
///     fn state_names(&self) -> &'static [&'static str] { &["level"] }
///     fn response(&self, _: usize) -> &Response { &self.response }
/// }
///
/// impl ActuatorKind for LampSpec {
///     const NAME: &'static str = "Lamp";
///     const KIND: &'static str = "lamp";
///     fn build(&self, _field: &str, _: &VehicleScale) -> Result<Arc<dyn Actuator>, SpecError> {
///         Ok(Arc::new(Lamp { name: self.name.clone(), response: Response::default() }))
///     }
/// }
///
/// register_actuator_kind::<LampSpec>().expect("no other kind is called Lamp");
/// let file = r#"Lamp(name: "headlight")"#; // as a vehicle file's `actuators` list writes it
/// let spec: ActuatorSpec = bevy_hydrodynamics::files::ron_options().from_str(file).expect("a Lamp");
/// assert_eq!(spec.get::<LampSpec>().map(|s| s.name.as_str()), Some("headlight"));
/// ```
pub trait ActuatorKind:
    Serialize + DeserializeOwned + Clone + fmt::Debug + PartialEq + Send + Sync + 'static
{
    /// The name a vehicle file writes it under: `Thruster` in `Thruster(name: "propeller", …)`.
    const NAME: &'static str;
    /// The label its actuators report ([`Actuator::kind`]); the kind's
    /// [`ActuatorForces`](crate::model::effects::ActuatorForces) effect sums the forces of the
    /// actuators with this label, and leaving that effect out disables them.
    const KIND: &'static str;
    /// Checks the spec and builds its actuator. `field` is the spec's place in the file
    /// (`actuators[2].Thruster`), for the errors.
    fn build(&self, field: &str, scale: &VehicleScale) -> Result<Arc<dyn Actuator>, SpecError>;
}

/// The spec of a kind, with its type erased.
trait AnySpec: erased_serde::Serialize + fmt::Debug + Send + Sync {
    fn name(&self) -> &'static str;
    fn kind(&self) -> &'static str;
    fn build(&self, field: &str, scale: &VehicleScale) -> Result<Arc<dyn Actuator>, SpecError>;
    fn clone_box(&self) -> Box<dyn AnySpec>;
    fn as_any(&self) -> &dyn Any;
    fn same(&self, other: &dyn AnySpec) -> bool;
}

erased_serde::serialize_trait_object!(AnySpec);

impl<K: ActuatorKind> AnySpec for K {
    fn name(&self) -> &'static str {
        K::NAME
    }
    fn kind(&self) -> &'static str {
        K::KIND
    }
    fn build(&self, field: &str, scale: &VehicleScale) -> Result<Arc<dyn Actuator>, SpecError> {
        ActuatorKind::build(self, field, scale)
    }
    fn clone_box(&self) -> Box<dyn AnySpec> {
        Box::new(self.clone())
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn same(&self, other: &dyn AnySpec) -> bool {
        other.as_any().downcast_ref::<K>() == Some(self)
    }
}

/// An actuator as a vehicle file writes it, of any registered kind:
/// `Thruster(name: "propeller", ...)`.
pub struct ActuatorSpec(Box<dyn AnySpec>);

impl ActuatorSpec {
    /// The spec of an actuator of kind `K` (registered or not: only reading a file needs the
    /// kind registered).
    pub fn new<K: ActuatorKind>(spec: K) -> Self {
        Self(Box::new(spec))
    }

    /// The name its kind is written under (`Thruster`).
    pub fn name(&self) -> &'static str {
        self.0.name()
    }

    /// Its kind's label ([`ActuatorKind::KIND`]).
    pub fn kind(&self) -> &'static str {
        self.0.kind()
    }

    /// Its spec, if it is of kind `K`.
    pub fn get<K: ActuatorKind>(&self) -> Option<&K> {
        self.0.as_any().downcast_ref::<K>()
    }

    /// Checks the spec (`field` is its place in the file, `actuators[i]`) and builds it. An
    /// actuator reporting a label other than its kind's is refused (its forces would be summed
    /// by no effect).
    pub fn build(&self, field: &str, scale: &VehicleScale) -> Result<Arc<dyn Actuator>, SpecError> {
        let field = format!("{field}.{}", self.name());
        let actuator = self.0.build(&field, scale)?;
        if actuator.kind() != self.kind() {
            return Err(super::spec_error(
                field,
                format!(
                    "its actuator reports the kind `{}`, while the kind {} is registered as `{}`",
                    actuator.kind(),
                    self.name(),
                    self.kind()
                ),
            ));
        }
        Ok(actuator)
    }
}

spec_of_kinds!(ActuatorSpec, KINDS);

/// The kind `K`'s entry in the registry.
fn entry<K: ActuatorKind>() -> Entry<dyn AnySpec> {
    Entry::new::<K>(K::NAME, K::KIND, |d| {
        erased_serde::deserialize::<K>(d).map(|k| Box::new(k) as Box<dyn AnySpec>)
    })
}

/// The built-in kinds, in the order their plugins come.
fn built_in() -> [Entry<dyn AnySpec>; 5] {
    [
        entry::<ThrusterSpec>(),
        entry::<ControlSurfaceSpec>(),
        entry::<BallastSpec>(),
        entry::<MovingMassSpec>(),
        entry::<OscillatingFinSpec>(),
    ]
}

static KINDS: Kinds<dyn AnySpec> = Kinds::new("actuator", "ActuatorSpec", || built_in().into());

/// Registers the kind `K`, so that a vehicle file can name it (`K::NAME(…)`). Registering it
/// again is harmless; another type under its name or label is refused.
pub fn register_actuator_kind<K: ActuatorKind>() -> Result<(), KindClash> {
    KINDS.register(entry::<K>())
}

/// Every registered kind as (name in files, label), the built-in ones first.
pub fn actuator_kinds() -> Vec<(&'static str, &'static str)> {
    KINDS
        .read()
        .entries()
        .iter()
        .map(|e| (e.name, e.label))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::effects::ACTUATOR_KINDS;

    #[test]
    fn a_second_type_under_a_built_in_name_is_refused_and_the_same_type_again_is_not() {
        #[derive(Serialize, serde::Deserialize, Clone, Debug, PartialEq)]
        struct Impostor;
        impl ActuatorKind for Impostor {
            const NAME: &'static str = "Thruster";
            const KIND: &'static str = "impostor";
            fn build(&self, f: &str, _: &VehicleScale) -> Result<Arc<dyn Actuator>, SpecError> {
                Err(super::super::spec_error(f, "never built"))
            }
        }
        let clash = register_actuator_kind::<Impostor>().expect_err("the name is taken");
        assert_eq!(clash.registered, std::any::type_name::<ThrusterSpec>());
        assert!(clash.to_string().contains("Impostor"), "{clash}");
        assert_eq!(register_actuator_kind::<ThrusterSpec>(), Ok(()));
        assert_eq!(actuator_kinds()[0], ("Thruster", "thruster"));
        assert_eq!(actuator_kinds().len(), ACTUATOR_KINDS.len());
    }

    #[test]
    fn an_unknown_kind_is_refused_with_the_registered_names() {
        let err = crate::files::ron_options()
            .from_str::<ActuatorSpec>(r#"Thrustr(name: "p")"#)
            .expect_err("no such kind");
        let text = err.to_string();
        assert!(
            text.contains("Thrustr") && text.contains("OscillatingFin"),
            "{text}"
        );
    }
}

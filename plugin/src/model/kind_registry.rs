//! Kinds a file names, registered by name: what lets a user's crate add an actuator kind
//! ([`crate::model::actuators::kinds`]), a sensor ([`crate::plugins::sensor_suite`]) or a
//! controller ([`crate::plugins::controller_kinds`]) that a file writes `Name(…)`, read exactly as the built-in ones are. A registry maps each name to
//! the function that reads that kind's spec, its type erased (`erased_serde`), so that the
//! file's own deserializer (RON with its line numbers, or the JSON tree overrides go through,
//! with its field paths) reads the spec's fields.

use std::any::TypeId;
use std::fmt;
use std::sync::{OnceLock, PoisonError, RwLock, RwLockReadGuard};

use serde::Deserializer;
use serde::de::{self, DeserializeSeed, EnumAccess, VariantAccess, Visitor};

/// Reads one kind's spec, its type erased to `B`.
pub(crate) type ReadSpec<B> =
    fn(&mut dyn erased_serde::Deserializer) -> Result<Box<B>, erased_serde::Error>;

/// One registered kind.
pub(crate) struct Entry<B: ?Sized> {
    /// The name files write it under.
    pub name: &'static str,
    /// Its label (an actuator kind's [`crate::model::actuators::ActuatorKind::KIND`]; a
    /// sensor's name again).
    pub label: &'static str,
    type_id: TypeId,
    type_name: &'static str,
    read: ReadSpec<B>,
}

impl<B: ?Sized> Clone for Entry<B> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<B: ?Sized> Copy for Entry<B> {}

impl<B: ?Sized> Entry<B> {
    /// The kind of type `K`, read by `read`.
    pub fn new<K: 'static>(name: &'static str, label: &'static str, read: ReadSpec<B>) -> Self {
        Self {
            name,
            label,
            type_id: TypeId::of::<K>(),
            type_name: std::any::type_name::<K>(),
            read,
        }
    }
}

/// Two types asked for the same name (or label) of a kind.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "the {what} kind {name} (label `{label}`) of {refused} was not registered: {registered} has that name or label"
)]
pub struct KindClash {
    /// What kinds the registry holds (`actuator`, `sensor`).
    pub what: &'static str,
    /// The name asked for.
    pub name: &'static str,
    /// The label asked for.
    pub label: &'static str,
    /// The type that has it.
    pub registered: &'static str,
    /// The type refused.
    pub refused: &'static str,
}

/// The kinds, and their names for the message about an unknown one.
pub(crate) struct Registry<B: ?Sized> {
    entries: Vec<Entry<B>>,
    names: &'static [&'static str],
}

impl<B: ?Sized> Registry<B> {
    fn add(&mut self, what: &'static str, entry: Entry<B>) -> Result<(), KindClash> {
        let taken = |e: &&Entry<B>| e.name == entry.name || e.label == entry.label;
        if let Some(old) = self.entries.iter().find(taken) {
            if old.type_id == entry.type_id {
                return Ok(());
            }
            return Err(KindClash {
                what,
                name: entry.name,
                label: entry.label,
                registered: old.type_name,
                refused: entry.type_name,
            });
        }
        self.entries.push(entry);
        // a few bytes per kind, once: serde's message about an unknown name takes 'static names
        self.names = Vec::leak(self.entries.iter().map(|e| e.name).collect());
        Ok(())
    }

    /// Every kind, in the order registered.
    pub fn entries(&self) -> &[Entry<B>] {
        &self.entries
    }
}

/// A registry of one sort of kinds, built in ones first, for a `static`.
pub(crate) struct Kinds<B: ?Sized + 'static> {
    what: &'static str,
    type_name: &'static str,
    built_in: fn() -> Vec<Entry<B>>,
    registry: OnceLock<RwLock<Registry<B>>>,
}

impl<B: ?Sized + 'static> Kinds<B> {
    /// Kinds of `what` (`actuator`), read as the enum-like type `type_name` (`ActuatorSpec`,
    /// for the messages), starting with `built_in`.
    pub const fn new(
        what: &'static str,
        type_name: &'static str,
        built_in: fn() -> Vec<Entry<B>>,
    ) -> Self {
        Self {
            what,
            type_name,
            built_in,
            registry: OnceLock::new(),
        }
    }

    fn lock(&self) -> &RwLock<Registry<B>> {
        self.registry.get_or_init(|| {
            let mut registry = Registry {
                entries: Vec::new(),
                names: &[],
            };
            for entry in (self.built_in)() {
                // the built-in kinds' names and labels differ from each other (tested)
                let _ = registry.add(self.what, entry);
            }
            RwLock::new(registry)
        })
    }

    /// The registry, to read.
    pub fn read(&self) -> RwLockReadGuard<'_, Registry<B>> {
        self.lock().read().unwrap_or_else(PoisonError::into_inner)
    }

    /// Registers a kind; the same type again is harmless, another type under its name or label
    /// is refused.
    pub fn register(&self, entry: Entry<B>) -> Result<(), KindClash> {
        self.lock()
            .write()
            .unwrap_or_else(PoisonError::into_inner)
            .add(self.what, entry)
    }

    /// Reads `Name(…)`: the name through the registry, the contents as that kind's spec.
    pub fn deserialize<'de, D: Deserializer<'de>>(
        &'static self,
        deserializer: D,
    ) -> Result<Box<B>, D::Error> {
        deserializer.deserialize_enum(self.type_name, &[], KindVisitor(self))
    }
}

struct KindVisitor<B: ?Sized + 'static>(&'static Kinds<B>);

impl<'de, B: ?Sized + 'static> Visitor<'de> for KindVisitor<B> {
    type Value = Box<B>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a registered {} kind, `Name(…)`", self.0.what)
    }

    fn visit_enum<A: EnumAccess<'de>>(self, data: A) -> Result<Box<B>, A::Error> {
        let (entry, contents) = data.variant_seed(KindName(self.0))?;
        contents.newtype_variant_seed(KindContents(entry))
    }
}

/// The kind's name, looked up.
struct KindName<B: ?Sized + 'static>(&'static Kinds<B>);

impl<'de, B: ?Sized + 'static> DeserializeSeed<'de> for KindName<B> {
    type Value = Entry<B>;
    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> Result<Entry<B>, D::Error> {
        deserializer.deserialize_identifier(self)
    }
}

impl<B: ?Sized + 'static> Visitor<'_> for KindName<B> {
    type Value = Entry<B>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "the name of a {} kind", self.0.what)
    }

    fn visit_str<E: de::Error>(self, name: &str) -> Result<Entry<B>, E> {
        let registry = self.0.read();
        match registry.entries.iter().find(|e| e.name == name) {
            Some(entry) => Ok(*entry),
            // serde would say "there are no variants": say who registers them
            None if registry.names.is_empty() => Err(E::custom(format_args!(
                "unknown {what} kind `{name}`: no {what} kind is registered in this program \
                 (`hydro-headless` knows only the built-in ones; a program of your own registers \
                 its kinds with `register_{what}_kind::<K>()` before it reads the file)",
                what = self.0.what
            ))),
            None => Err(E::unknown_variant(name, registry.names)),
        }
    }
}

/// The kind's spec, read with its type erased.
struct KindContents<B: ?Sized>(Entry<B>);

impl<'de, B: ?Sized> DeserializeSeed<'de> for KindContents<B> {
    type Value = Box<B>;
    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> Result<Box<B>, D::Error> {
        let mut erased = <dyn erased_serde::Deserializer>::erase(deserializer);
        (self.0.read)(&mut erased).map_err(de::Error::custom)
    }
}

/// The impls a spec of registered kinds (`pub struct $spec(Box<dyn $any>)`, `$any` having
/// `name`, `clone_box` and `same`) shares: `Clone`, `PartialEq`, `Debug` (`Name(…)`), and serde
/// as a newtype variant `Name(spec)` (RON `Name(field: …)`, JSON `{"Name": {…}}`), read through
/// the registry `$kinds`.
macro_rules! spec_of_kinds {
    ($spec:ident, $kinds:ident) => {
        impl Clone for $spec {
            fn clone(&self) -> Self {
                Self(self.0.clone_box())
            }
        }

        impl PartialEq for $spec {
            fn eq(&self, other: &Self) -> bool {
                self.0.same(other.0.as_ref())
            }
        }

        impl std::fmt::Debug for $spec {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.debug_tuple(self.0.name()).field(&self.0).finish()
            }
        }

        impl serde::Serialize for $spec {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                let name = self.0.name();
                serializer.serialize_newtype_variant(stringify!($spec), 0, name, self.0.as_ref())
            }
        }

        impl<'de> serde::Deserialize<'de> for $spec {
            fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                $kinds.deserialize(deserializer).map($spec)
            }
        }
    };
}

pub(crate) use spec_of_kinds;

/// A spec of registered kinds for a trait whose kinds carry only a `NAME` (a sensor, a
/// controller): the type-erased trait `$any` over `$base`, implemented for every `$kind`; the
/// spec `pub struct $spec(Box<dyn $any>)` with `new`, `name`, `get` and [`spec_of_kinds`]'s
/// impls, read through the registry `$kinds`; and `fn entry<K: $kind>()`, the registry's
/// entry of `K`.
macro_rules! named_spec_of_kinds {
    ($(#[$doc:meta])* $spec:ident($any:ident: $base:ident), $kind:ident, $kinds:ident) => {
        /// The spec of a registered kind, its type erased.
        trait $any: $base + erased_serde::Serialize {
            fn name(&self) -> &'static str;
            fn clone_box(&self) -> Box<dyn $any>;
            fn as_any(&self) -> &dyn std::any::Any;
            fn same(&self, other: &dyn $any) -> bool;
        }

        erased_serde::serialize_trait_object!($any);

        impl<K: $kind> $any for K {
            fn name(&self) -> &'static str {
                K::NAME
            }
            fn clone_box(&self) -> Box<dyn $any> {
                Box::new(self.clone())
            }
            fn as_any(&self) -> &dyn std::any::Any {
                self
            }
            fn same(&self, other: &dyn $any) -> bool {
                other.as_any().downcast_ref::<K>() == Some(self)
            }
        }

        $(#[$doc])*
        pub struct $spec(Box<dyn $any>);

        impl $spec {
            /// The spec of kind `K`.
            pub fn new<K: $kind>(spec: K) -> Self {
                Self(Box::new(spec))
            }

            /// The name its kind is written under.
            pub fn name(&self) -> &'static str {
                self.0.name()
            }

            /// Its spec, if it is of kind `K`.
            pub fn get<K: $kind>(&self) -> Option<&K> {
                self.0.as_any().downcast_ref::<K>()
            }
        }

        $crate::model::kind_registry::spec_of_kinds!($spec, $kinds);

        /// The registry's entry of kind `K`.
        fn entry<K: $kind>() -> $crate::model::kind_registry::Entry<dyn $any> {
            $crate::model::kind_registry::Entry::new::<K>(K::NAME, K::NAME, |d| {
                erased_serde::deserialize::<K>(d).map(|k| Box::new(k) as Box<dyn $any>)
            })
        }
    };
}

pub(crate) use named_spec_of_kinds;

//! The sensors' telemetry columns: one group per sensor the scenario gives the vehicle, each
//! value its last reading, `NaN` while it has none (a DVL without bottom lock, a GPS under
//! water). Each sensor names its columns and reads its values itself
//! ([`bevy_hydrodynamics::Sensor`]), the user's sensors as the built-in ones.

use bevy::prelude::*;
use bevy_hydrodynamics::prelude::*;

/// The sensor columns for a suite ([`SensorsSpec::columns`]).
pub fn columns(suite: &SensorsSpec) -> Vec<String> {
    suite.columns()
}

/// The entity's readings in the order of [`columns`]; `NaN`s when the entity is gone.
pub fn values(suite: &SensorsSpec, world: &World, entity: Entity) -> Vec<f64> {
    match world.get_entity(entity) {
        Ok(body) => suite.readings(body),
        Err(_) => vec![f64::NAN; suite.columns().len()],
    }
}

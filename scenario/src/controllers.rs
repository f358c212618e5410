//! A scenario's controllers, through the plugin's door ([`Controller`]): the built-in autopilot
//! (`autopilot: (…)`, [`LoadedAutopilot`]) first, then the user's kinds (`controllers: […]`).
//! The runner spawns each on the vehicle's body and records its telemetry columns through that
//! trait alone, so a user's controller is spawned and recorded exactly as the autopilot is.

use bevy::ecs::world::EntityRef;
use bevy::prelude::*;
use bevy_hydrodynamics::model::VehicleModel;
use bevy_hydrodynamics::prelude::*;

use crate::scenario::{LoadedAutopilot, LoadedScenario};
use crate::telemetry::{AUTOPILOT_COLUMNS, autopilot_values};

/// The built-in autopilot of a scenario: its loops at rest and its mission on the body; its
/// set-points follow the scenario's schedule, which the runner writes before each step
/// ([`crate::simulation::apply_inputs`]).
impl Controller for LoadedAutopilot {
    fn insert(&self, entity: &mut EntityCommands, _vehicle: &VehicleModel) {
        entity.insert(Autopilot {
            pilot: self.pilot.clone(),
            mission: self.mission.clone(),
            ..Autopilot::default()
        });
    }

    fn columns(&self) -> Vec<String> {
        AUTOPILOT_COLUMNS.split(',').map(str::to_string).collect()
    }

    fn read(&self, body: EntityRef, out: &mut Vec<f64>) {
        match body.get::<Autopilot>() {
            Some(a) => out.extend(autopilot_values(a)),
            None => out.extend(AUTOPILOT_COLUMNS.split(',').map(|_| f64::NAN)),
        }
    }
}

impl LoadedScenario {
    /// The vehicle's controllers: the autopilot, if the scenario has one, its policy, if it has
    /// one, then the user's, in the file's order.
    pub fn controllers(&self) -> impl Iterator<Item = &dyn Controller> {
        let autopilot = self.autopilot.iter().map(|a| a as &dyn Controller);
        let policy = self.policy.iter().map(|p| p as &dyn Controller);
        let users = self.scenario.controllers.iter().map(|c| c.controller());
        autopilot.chain(policy).chain(users)
    }
}

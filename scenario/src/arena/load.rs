//! Arenas of a scenario's vehicle (copies, each alone) and of a fleet (one basin).

use std::sync::Arc;

use bevy_hydrodynamics::HydroSettings;
use bevy_hydrodynamics::model::VehicleState;

use super::crew::Crewed;
use super::{Arena, ArenaRefusal, Crew};
use crate::fleet::LoadedFleet;
use crate::scenario::{LoadedScenario, Scenario};
use crate::simulation::seabed;

impl Arena {
    /// An arena of `copies` copies of a scenario's vehicle, each at the scenario's start, in
    /// its water, with its integrator, step and divergence limits, and its crew (schedules,
    /// sensors, autopilot: [`Crew::of_scenario`]; take channels from its input schedule with
    /// [`Self::control`]); with a seabed, each copy in a basin of its own on its seabed (the
    /// copies never touch each other). Refused, naming the field, for what the arena does not
    /// serve: a user's controllers or sensor kinds.
    pub fn from_scenario(loaded: &LoadedScenario, copies: usize) -> Result<Self, ArenaRefusal> {
        let (s, file) = (&loaded.scenario, loaded.path.display().to_string());
        refuse_unserved(s, &file)?;
        let crew = Arc::new(crew_of(loaded, &file)?);
        let mut arena = Self::of_scenario(s);
        let at = &s.initial.position;
        let bottom = s.seabed.map(|depth| seabed(depth, (at[0], at[1])));
        for _ in 0..copies {
            let basin = bottom.as_ref().map(|(collider, transform)| {
                let basin = arena.add_basin();
                arena.add_fixed(basin, collider, *transform);
                basin
            });
            arena.seat(basin, loaded, crew.clone())?;
        }
        Ok(arena)
    }

    /// An arena of a fleet: every vehicle in one basin, on the fleet's seabed if it has one,
    /// touching each other there as in the fleet's Bevy world, each with its own crew. Refused,
    /// naming the field, for what the arena does not serve: a user's controllers or sensor
    /// kinds, and a DVL (through Bevy its beam sees the other vehicles where Rapier moves them,
    /// which the arena does not step).
    pub fn from_fleet(fleet: &LoadedFleet) -> Result<Self, ArenaRefusal> {
        // a member's controllers and sensors are the fleet's
        let (s, file) = (&fleet.scenario, fleet.path.display().to_string());
        refuse_unserved(s, &file)?;
        if s.sensors.as_ref().is_some_and(|x| x.dvl.is_some()) && fleet.members.len() > 1 {
            return Err(ArenaRefusal {
                file,
                field: "sensors.dvl".to_string(),
                message: "a DVL beside other vehicles sees them where Rapier moves them: the arena core does not run it (Simulation does)".to_string(),
            });
        }
        let mut arena = Self::of_scenario(s);
        let basin = arena.add_basin();
        if let Some(depth) = s.seabed {
            let at = &s.initial.position;
            let (collider, transform) = seabed(depth, (at[0], at[1]));
            arena.add_fixed(basin, &collider, transform);
        }
        for m in &fleet.members {
            let crew = Arc::new(crew_of(&m.loaded, &file)?);
            arena.seat(Some(basin), &m.loaded, crew)?;
        }
        Ok(arena)
    }

    /// An empty arena in a scenario's water, with its integrator, step and divergence limits.
    fn of_scenario(s: &Scenario) -> Self {
        let mut arena = Self::new(s.environment, s.integrator, s.dt);
        arena.settings = HydroSettings {
            max_speed: s.divergence.max_speed,
            max_angular_speed: s.divergence.max_angular_speed,
        };
        arena
    }

    /// Adds a scenario's vehicle at its start (in `basin`, or open water), its commands and
    /// allocation the schedule's at t = 0, flown by a fresh start of `crew`.
    fn seat(
        &mut self,
        basin: Option<usize>,
        loaded: &LoadedScenario,
        crew: Arc<Crew>,
    ) -> Result<usize, ArenaRefusal> {
        let init = loaded.scenario.initial_state();
        let start = VehicleState::new(init.position, init.attitude, init.nu);
        let (model, actuators) = (loaded.vehicle.clone(), loaded.initial_actuators.clone());
        let i = match basin {
            Some(b) => self.push_into(b, model, start, actuators)?,
            None => self.push(model, start, actuators)?,
        };
        self.commands[i].copy_from_slice(loaded.schedule.at(0.0));
        self.allocations[i].tau = loaded.schedule.allocation_at(0.0);
        self.crews[i] = Some(Box::new(Crewed::start(crew, Vec::new())));
        Ok(i)
    }
}

/// Refuses what the arena does not serve, naming the field: a user's controllers, a policy.
fn refuse_unserved(s: &Scenario, file: &str) -> Result<(), ArenaRefusal> {
    let refuse = |field: &str, what: &str| {
        Err(ArenaRefusal {
            file: file.to_string(),
            field: field.to_string(),
            message: format!("{what}: the arena core does not run it (Simulation does)"),
        })
    };
    if !s.controllers.is_empty() {
        return refuse(
            "controllers",
            "a user's controllers (their systems live in a Bevy app)",
        );
    }
    if s.policy.is_some() {
        return refuse(
            "policy",
            "a policy pilot (its caller acts: TaskEnvs steps a policy's actions)",
        );
    }
    Ok(())
}

/// A scenario's crew, or the field the arena cannot carry it for (a user's sensor kind).
fn crew_of(loaded: &LoadedScenario, file: &str) -> Result<Crew, ArenaRefusal> {
    Crew::of_scenario(loaded).map_err(|(field, what)| ArenaRefusal {
        file: file.to_string(),
        field,
        message: format!("{what}: the arena core does not run it (Simulation does)"),
    })
}

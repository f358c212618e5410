//! A scenario's vehicles in one Bevy app, stepped one fixed step at a time: one vehicle, or a
//! fleet's every vehicle, through the same code. [`crate::run`] runs one to its end and records
//! it; the demo, Python and the tests step one themselves.
//!
//! The rules every front end shares live here, once: how a vehicle is spawned
//! ([`spawn_vehicle`]), how the inputs are written ([`write_commands`], [`write_tau`]: a command
//! past its channel's range is clamped by the actuators, and [`ActuatorStates`] says which
//! were), and what happens on a divergence (the plugin finds it; [`Simulation::step_each`]
//! stops giving that vehicle inputs, and [`Simulation::remove_diverged`] takes its body out of
//! the world).

use std::sync::Arc;

use bevy::ecs::system::EntityCommands;
use bevy::prelude::*;
use bevy_hydrodynamics::nalgebra::Vector6;
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::{Collider, RigidBody};

use crate::app::{after_removals, headless_app_with, step_fixed};
use crate::fleet::{LoadedFleet, LoadedMember};
use crate::record::{DivergenceReport, Row};
use crate::scenario::{Cursor, LoadedScenario, Scenario};
use crate::telemetry::vehicle_row;

/// One vehicle of a [`Simulation`].
pub struct Member {
    /// Its name: the fleet's for a fleet's vehicle, its vehicle file's for a one-vehicle run.
    pub name: String,
    /// Its entity (despawned once [`Simulation::remove_diverged`] took it out).
    pub entity: Entity,
    /// Its scenario.
    pub loaded: LoadedScenario,
    /// Where its schedules stand.
    cursors: Cursors,
    /// Why it was stopped, if it was.
    pub diverged: Option<DivergenceReport>,
    /// Whether its body has left the world.
    removed: bool,
}

impl Member {
    /// Whether its body is still in the world (it may have diverged in the last step).
    pub fn in_world(&self) -> bool {
        !self.removed
    }
}

/// A scenario's app with its vehicles, ready to step: one vehicle ([`Self::new`]) or a fleet's
/// ([`Self::fleet`]), every vehicle in one world, where they collide with each other and the
/// seabed through Rapier.
pub struct Simulation {
    /// The Bevy app.
    pub app: App,
    /// The vehicles, in the fleet's order (one for a one-vehicle scenario).
    pub members: Vec<Member>,
    /// Steps run so far.
    pub step: u64,
    /// The scenario (a fleet's without its `fleet`).
    pub scenario: Scenario,
}

impl Simulation {
    /// Builds the app, spawns the scenario's vehicle and runs start-up (no step yet).
    pub fn new(loaded: LoadedScenario) -> Self {
        Self::with_plugins(loaded, HydroPlugins::default().build())
    }

    /// [`Self::new`] with a chosen set of hydrodynamic plugins.
    pub fn with_plugins(loaded: LoadedScenario, plugins: bevy::app::PluginGroupBuilder) -> Self {
        let scenario = loaded.scenario.clone();
        let name = loaded.vehicle.spec.name.clone();
        Self::of_members(scenario, vec![LoadedMember { name, loaded }], plugins)
    }

    /// Builds the app, spawns every vehicle of the fleet (in its order) and runs start-up.
    pub fn fleet(fleet: LoadedFleet) -> Self {
        Self::of_members(
            fleet.scenario,
            fleet.members,
            HydroPlugins::default().build(),
        )
    }

    fn of_members(
        scenario: Scenario,
        members: Vec<LoadedMember>,
        plugins: bevy::app::PluginGroupBuilder,
    ) -> Self {
        let (app, members) = scenario_app(&scenario, plugins, |world| {
            let member = |m: LoadedMember| Member {
                entity: spawn_vehicle(world, &m.loaded),
                name: m.name,
                loaded: m.loaded,
                cursors: Cursors::default(),
                diverged: None,
                removed: false,
            };
            members.into_iter().map(member).collect()
        });
        Self {
            app,
            members,
            step: 0,
            scenario,
        }
    }

    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.step as f64 * self.scenario.dt
    }

    /// The first (for a one-vehicle scenario, the) vehicle's entity.
    pub fn vehicle(&self) -> Entity {
        self.members[0].entity
    }

    /// The first (for a one-vehicle scenario, the) vehicle's scenario.
    pub fn loaded(&self) -> &LoadedScenario {
        &self.members[0].loaded
    }

    /// The first vehicle's state now and the inputs in force ([`Self::row_of`]).
    pub fn row(&self) -> Row {
        self.row_of(0)
    }

    /// Vehicle `i`'s state now and the inputs in force. Panics if its body has left the world
    /// ([`Member::in_world`]).
    pub fn row_of(&self, i: usize) -> Row {
        let m = &self.members[i];
        vehicle_row(self.app.world(), m.entity, &m.loaded, self.time())
    }

    /// The first vehicle's channels whose command was clamped in the last step
    /// ([`Self::clamped_of`]).
    pub fn clamped(&self) -> Vec<usize> {
        self.clamped_of(0)
    }

    /// Vehicle `i`'s channels whose command was clamped in the last step.
    pub fn clamped_of(&self, i: usize) -> Vec<usize> {
        clamped_channels(self.app.world(), self.members[i].entity)
    }

    /// How many vehicles have not diverged.
    pub fn running(&self) -> usize {
        self.members.iter().filter(|m| m.diverged.is_none()).count()
    }

    /// Sets the scheduled inputs of every running vehicle and runs one fixed step. Returns the
    /// first divergence the step found, if any ([`Self::step_each`]).
    pub fn step(&mut self) -> Option<DivergenceReport> {
        self.step_each(|_, _| {})
    }

    /// [`Self::step`] with the first vehicle's scheduled commands changed by `change` first
    /// (one per channel, in the vehicle's channel order; an engaged autopilot still overrides
    /// the channels it flies).
    pub fn step_with(&mut self, change: impl FnOnce(&mut [f64])) -> Option<DivergenceReport> {
        let mut change = Some(change);
        self.step_each(|i, commands| {
            if i == 0
                && let Some(change) = change.take()
            {
                change(commands);
            }
        })
    }

    /// Runs one fixed step with each running vehicle's scheduled commands changed by
    /// `change(i, commands)` first (one per channel of vehicle `i`, in its channel order).
    /// A vehicle the plugin finds diverged in the step (at its start, its free end, or past
    /// the limits after Rapier's) is stopped: it gets no more inputs and its
    /// [`Member::diverged`] says why; its body stays where it is until
    /// [`Self::remove_diverged`]. Returns the first such divergence, if any.
    pub fn step_each(
        &mut self,
        mut change: impl FnMut(usize, &mut [f64]),
    ) -> Option<DivergenceReport> {
        let t = self.time();
        let world = self.app.world_mut();
        for (i, m) in self.members.iter_mut().enumerate() {
            if m.diverged.is_none() {
                let change = |c: &mut [f64]| change(i, c);
                apply_inputs(world, m.entity, &m.loaded, &mut m.cursors, t, change);
            }
        }
        step_fixed(&mut self.app);
        self.step += 1;
        let (world, dt) = (self.app.world(), self.scenario.dt);
        let mut first = None;
        for m in self.members.iter_mut().filter(|m| m.diverged.is_none()) {
            if let Some(d) = world.get::<Diverged>(m.entity) {
                let report = divergence_report(&m.name, d.step, dt, d.reason.clone());
                first.get_or_insert_with(|| report.clone());
                m.diverged = Some(report);
            }
        }
        first
    }

    /// Takes the bodies of the vehicles that diverged out of the world (and out of Rapier's
    /// sets), so that they touch no other vehicle. Their [`Member::diverged`] stays.
    pub fn remove_diverged(&mut self) {
        let mut removed = false;
        for m in &mut self.members {
            if m.diverged.is_some() && !m.removed {
                self.app.world_mut().despawn(m.entity);
                m.removed = true;
                removed = true;
            }
        }
        if removed {
            after_removals(&mut self.app);
        }
    }
}

/// Spawns a vehicle of `model` at `initial` with its actuators at `actuators`, as every front
/// end spawns one (the runner, the demo): its body ([`hydro_body_bundle`]), its actuators'
/// state, and an [`Allocation`] (off until a desired τ is written, [`write_tau`]) when its file
/// has a thrust allocation.
pub fn spawn_body<'a>(
    commands: &'a mut Commands,
    model: Arc<VehicleModel>,
    initial: &InitialState,
    actuators: ActuatorState,
) -> EntityCommands<'a> {
    let has_allocation = model.allocator.is_some();
    let mut vehicle = commands.spawn(hydro_body_bundle(model, initial));
    vehicle.insert(ActuatorStates(actuators));
    if has_allocation {
        vehicle.insert(Allocation::default());
    }
    vehicle
}

/// Spawns a scenario's vehicle into `world` ([`spawn_body`]) with its controllers (the autopilot,
/// the user's: [`LoadedScenario::controllers`]) and its sensors if it has them.
pub fn spawn_vehicle(world: &mut World, loaded: &LoadedScenario) -> Entity {
    let s = &loaded.scenario;
    let mut commands = world.commands();
    let (model, actuators) = (loaded.vehicle.clone(), loaded.initial_actuators.clone());
    let mut vehicle = spawn_body(&mut commands, model, &s.initial_state(), actuators);
    for c in loaded.controllers() {
        c.insert(&mut vehicle, &loaded.vehicle);
    }
    if let Some(sensors) = &s.sensors {
        insert_sensors(&mut vehicle, sensors);
    }
    let id = vehicle.id();
    world.flush();
    id
}

/// The channels of `vehicle` whose command was clamped in the last step.
pub fn clamped_channels(world: &World, vehicle: Entity) -> Vec<usize> {
    world
        .get::<ActuatorStates>(vehicle)
        .map(|a| (0..a.clamped.len()).filter(|&i| a.clamped[i]).collect())
        .unwrap_or_default()
}

/// Where a vehicle's input and set-point schedules stand.
pub type Cursors = (Cursor, Cursor);

/// Writes the inputs `loaded` schedules at time `t` \[s\] into `vehicle`'s components (the
/// commands changed by `change` first; an engaged autopilot still overrides the channels it
/// flies), ready for the next step.
pub fn apply_inputs(
    world: &mut World,
    vehicle: Entity,
    loaded: &LoadedScenario,
    cursors: &mut Cursors,
    t: f64,
    change: impl FnOnce(&mut [f64]),
) {
    let (commands, tau) = loaded.schedule.at_cursor(t, &mut cursors.0);
    if let Some(mut c) = world.get_mut::<Controls>(vehicle) {
        write_commands(&mut c, commands, change);
    }
    if let Some(pilot) = &loaded.autopilot
        && let Some(mut a) = world.get_mut::<Autopilot>(vehicle)
    {
        a.setpoints = pilot.schedule.at_cursor(t, &mut cursors.1);
    }
    if let Some(tau) = tau
        && let Some(mut a) = world.get_mut::<Allocation>(vehicle)
    {
        write_tau(&mut a, tau);
    }
}

/// Writes one step's commands into a vehicle's [`Controls`], one per channel in its unit,
/// changed by `change` first (Python's or a player's). The rule is the plugin's, the same for
/// every front end: a value past its channel's range is clamped by the actuators, and
/// [`ActuatorStates`] says which were (the summary counts them).
pub fn write_commands(controls: &mut Controls, commands: &[f64], change: impl FnOnce(&mut [f64])) {
    controls.values.clear();
    controls.values.extend_from_slice(commands);
    change(&mut controls.values);
}

/// Writes a desired τ [N, N·m] (body axes about the origin) into a vehicle's [`Allocation`],
/// which switches the allocation on: from then on it drives the thrusters.
pub fn write_tau(allocation: &mut Allocation, tau: Vector6<f64>) {
    allocation.tau = tau;
    allocation.enabled = true;
}

/// A divergence of `vehicle` (its name) at `step` of `dt` \[s\].
pub fn divergence_report(vehicle: &str, step: u64, dt: f64, reason: String) -> DivergenceReport {
    DivergenceReport {
        vehicle: vehicle.to_string(),
        step,
        t: step as f64 * dt,
        reason,
    }
}

/// The app of scenario `s` with `plugins`: its divergence limits, what `spawn` puts in the
/// world (the vehicles), then its seabed, start-up run (no step yet).
pub fn scenario_app<T>(
    s: &Scenario,
    plugins: bevy::app::PluginGroupBuilder,
    spawn: impl FnOnce(&mut World) -> T,
) -> (App, T) {
    let mut app = headless_app_with(s.dt, s.environment, plugins);
    app.insert_resource(HydroSettings {
        max_speed: s.divergence.max_speed,
        max_angular_speed: s.divergence.max_angular_speed,
    });
    app.insert_resource(HydroIntegrator(s.integrator));
    let spawned = spawn(app.world_mut());
    if let Some(depth) = s.seabed {
        let start = s.initial.position;
        spawn_seabed(app.world_mut(), depth, (start[0], start[1]));
    }
    app.update();
    (app, spawned)
}

/// Half the side of the square seabed \[m\].
const SEABED_HALF_SIZE: f32 = 20_000.0;

/// A flat seabed at `depth` \[m\]: a fixed box 2 m thick, its top at that depth, centred under
/// `(north, east)` \[m\] (the start; the floating origin moves it with the world).
pub fn spawn_seabed(world: &mut World, depth: f64, (north, east): (f64, f64)) {
    let (collider, transform) = seabed(depth, (north, east));
    world.spawn((Name::new("seabed"), RigidBody::Fixed, collider, transform));
}

/// The collider and place of [`spawn_seabed`]'s seabed (Bevy axes, the world origin at the
/// NED origin), which an arena's basin holds too.
pub fn seabed(depth: f64, (north, east): (f64, f64)) -> (Collider, Transform) {
    let top = -(depth as f32);
    (
        Collider::cuboid(SEABED_HALF_SIZE, 1.0, SEABED_HALF_SIZE),
        Transform::from_xyz(east as f32, top - 1.0, -north as f32),
    )
}

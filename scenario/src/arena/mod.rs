//! The arena core: many vehicles stepped without a Bevy world, in flat arrays.
//!
//! An [`Arena`] holds each vehicle's model (shared: vehicles of several files in one arena),
//! state, actuator state, commands and last acceleration in arrays of their own, and steps
//! them with the plugin's own pure functions, in the order and with the numbers the Bevy
//! plugin's Actuate and Solve systems use for a body out of contact
//! (the thrust allocation's `Allocator::command`, [`integrator::actuate_kinds`],
//! [`Actuation::of_step`], [`Dynamics::step`], the divergence check of
//! `plugins::systems::divergence`): a vehicle in free flight stepped here and through
//! Bevy + Rapier ends every step with the same bits (`tests/tests/arena.rs`). The step's length
//! is the one Rapier runs, the scenario's dt rounded to f32 (as `TimestepMode::Fixed` holds it).
//!
//! The vehicles are independent: a step runs them across every core of rayon's pool, each
//! vehicle's arithmetic the same on any thread, so the bits do not depend on the number of
//! threads. The step allocates nothing per vehicle whose actuators leave its mass as it is
//! (REMUS, the ROV, the X4: the enabled actuator kinds are found once for the arena, the
//! effect list once per step); a vehicle with a tank or a sliding mass still collects its point masses in a short
//! `Vec` each step, as the plugin does.
//!
//! A vehicle may carry a crew ([`Crew`]): the scenario's schedules (inputs, allocation τ,
//! set-points), its sensors with their noise and its autopilot, run at the start of each step
//! as the runner and the plugin's Sense and Control systems run them, with the same
//! components' code (`SensorSet`, `Autopilot::fly`): the same bits as Bevy there too.
//! Each vehicle has its own water ([`Arena::environment_mut`]: a current per training
//! episode).
//!
//! Contacts: a vehicle placed in a basin ([`Arena::push_into`]) meets the basin's fixed
//! colliders (a scenario's seabed, [`Arena::add_fixed`]) and the basin's other vehicles with
//! the plugin's contact points and full-mass solve, in the f32 frame a Bevy world holds them
//! in (`basin`): on the seabed too, the same bits as Bevy. A vehicle pushed with [`Arena::push`]
//! is in open water and touches nothing; its step costs nothing for contacts.
//!
//! Not here: a user's controllers and sensor kinds (their systems live in a Bevy app), which
//! [`Arena::from_scenario`] and [`Arena::from_fleet`] refuse, naming the field, and a DVL in a
//! fleet (refused too: through Bevy its beam sees the other vehicles where Rapier moves them).
//! Nor bodies only Rapier would move (a movable body without hydrodynamics, a joint), which a
//! scenario cannot hold. Where the two paths part: a vehicle that diverges leaves the basin at
//! once, where Bevy keeps its Rapier body to the end of that step (a neighbour touching it then
//! takes Rapier's state); a DVL over fixed geometry other than a flat seabed reads, on a step
//! when the floating origin moves, the colliders where they now are, where Bevy's beam meets
//! them where they were before the move.

use std::sync::Arc;

use bevy_hydrodynamics::HydroSettings;
use bevy_hydrodynamics::model::actuators::kind_enabled;
use bevy_hydrodynamics::model::dynamics::{Actuation, Dynamics, current_body};
use bevy_hydrodynamics::model::integrator::{self, enabled_kinds};
use bevy_hydrodynamics::model::{
    ActuatorState, Effect, Environment, Integrator, StepAcceleration, VehicleModel, VehicleState,
    all_effects,
};
use bevy_hydrodynamics::plugins::systems::divergence;
use nalgebra::Vector6;
use rayon::prelude::*;
use smallvec::SmallVec;

mod basin;
mod crew;
mod load;

use basin::{Basin, Ended, Geometry, Placed, Vehicles};
use bevy::prelude::Transform;
use bevy_hydrodynamics::ContactForces;
use bevy_rapier3d::prelude::Collider;
pub use crew::Crew;
use crew::{Crewed, control_step};

/// The fewest vehicles a job of rayon's takes in a step.
const MIN_PER_JOB: usize = 16;

/// From how many vehicles a step runs across rayon's pool: fewer step on the calling thread
/// (one vehicle alone would cost a hand-over to the pool larger than its step).
pub const PARALLEL_FROM: usize = 2 * MIN_PER_JOB;

/// Why an arena cannot run a scenario: the field that holds what it does not serve yet.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: `{field}`: {message}")]
pub struct ArenaRefusal {
    /// The scenario file.
    pub file: String,
    /// The field.
    pub field: String,
    /// What the arena lacks.
    pub message: String,
}

/// A vehicle the arena stopped: the step at which its state diverged, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct ArenaDivergence {
    /// The arena's step count when it diverged (the step that would have been the next).
    pub step: u64,
    /// What was wrong (the plugin's message, with the culprit).
    pub reason: String,
}

/// One vehicle's part of the arena, borrowed for a step.
struct Slot<'a> {
    model: &'a VehicleModel,
    environment: &'a Environment,
    crew: Option<&'a mut Crewed>,
    /// The steps it took since it (re)started.
    clock: &'a mut u64,
    /// Its effects' index in the step's effect lists.
    effect_set: usize,
    held: bool,
    enabled: &'a [bool],
    state: &'a mut VehicleState,
    actuators: &'a mut ActuatorState,
    commands: &'a mut [f64],
    allocation: &'a mut Allocated,
    acceleration: &'a mut Vector6<f64>,
    diverged: &'a mut Option<ArenaDivergence>,
}

/// A vehicle's thrust allocation in the arena: the desired τ once one is given (then the
/// allocation drives its thrusters, as the plugin's `Allocation` once enabled), and what the
/// last step's thrusts could not meet.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Allocated {
    /// The desired generalized force [N, N·m], body axes about the origin; `None`: off.
    pub tau: Option<Vector6<f64>>,
    /// What the thrusts and their torques miss of it on the commanded DOFs [N, N·m].
    pub unmet: Vector6<f64>,
    /// Whether a thruster saturated.
    pub saturated: bool,
}

/// Many vehicles in one body of water, stepped together without a Bevy world (module docs).
pub struct Arena {
    /// The water a vehicle pushed from now on starts in.
    environment: Environment,
    effects: Vec<Arc<dyn Effect>>,
    integrator: Integrator,
    settings: HydroSettings,
    /// Whether the actuators' reported figures are worked out each step.
    outputs: bool,
    /// The step as given \[s\]: the clock (`steps × dt`, as the runner's).
    nominal_dt: f64,
    /// The step integrated \[s\]: `nominal_dt` rounded to f32, the one Rapier runs.
    dt: f64,
    /// The step the controllers see \[s\]: `nominal_dt` as Bevy's `Time<Fixed>` holds it.
    control_dt: f64,
    steps: u64,
    /// Which of `effects` act on a kind of vehicle ([`Effect::acts_on`]), one mask per kind
    /// of vehicle the arena has held: an evaluation leaves the others out (their zeros change
    /// no bit of the sum).
    effect_sets: Vec<Vec<bool>>,
    /// Per vehicle, its mask's index in `effect_sets`.
    effect_set: Vec<usize>,
    /// The actuator kinds whose forces `effects` hold ([`enabled_kinds`]), found once.
    kinds: Vec<&'static str>,
    models: Vec<Arc<VehicleModel>>,
    environments: Vec<Environment>,
    crews: Vec<Option<Box<Crewed>>>,
    /// The steps each vehicle took since it (re)started: its own clock, which its crew's
    /// schedules read.
    clocks: Vec<u64>,
    /// Vehicles left out of the steps until released ([`Self::hold`]).
    held: Vec<bool>,
    /// Per vehicle, whether each of its actuators' kinds is enabled (an effect of the list
    /// holds its forces).
    enabled: Vec<Vec<bool>>,
    states: Vec<VehicleState>,
    actuators: Vec<ActuatorState>,
    commands: Vec<Vec<f64>>,
    allocations: Vec<Allocated>,
    accelerations: Vec<Vector6<f64>>,
    diverged: Vec<Option<ArenaDivergence>>,
    /// The basins, and per vehicle its part in one (`None`: open water, touching nothing).
    basins: Vec<Basin>,
    placed: Vec<Option<Box<Placed>>>,
}

impl Arena {
    /// An empty arena in `environment`, every built-in effect acting, stepped by `integrator`
    /// at `dt` \[s\] (rounded to f32, as Rapier's fixed step holds it), with the default
    /// divergence limits.
    pub fn new(environment: Environment, integrator: Integrator, dt: f64) -> Self {
        let effects = all_effects();
        let list: Vec<&dyn Effect> = effects.iter().map(|e| e.as_ref()).collect();
        let kinds = enabled_kinds(&list);
        Self {
            environment,
            effects,
            effect_sets: Vec::new(),
            effect_set: Vec::new(),
            kinds,
            integrator,
            settings: HydroSettings::default(),
            outputs: false,
            nominal_dt: dt,
            dt: dt as f32 as f64,
            control_dt: control_step(dt),
            steps: 0,
            models: Vec::new(),
            environments: Vec::new(),
            crews: Vec::new(),
            clocks: Vec::new(),
            held: Vec::new(),
            enabled: Vec::new(),
            states: Vec::new(),
            actuators: Vec::new(),
            commands: Vec::new(),
            allocations: Vec::new(),
            accelerations: Vec::new(),
            diverged: Vec::new(),
            basins: Vec::new(),
            placed: Vec::new(),
        }
    }

    /// Adds a vehicle at `state` with its actuators at `actuators` (commands: the
    /// actuators'), and returns its index; refused where `actuators` is not shaped for the
    /// vehicle's actuators (one command per channel, one value per state variable).
    pub fn push(
        &mut self,
        model: Arc<VehicleModel>,
        state: VehicleState,
        actuators: ActuatorState,
    ) -> Result<usize, ArenaRefusal> {
        check_shape(&model, &actuators)?;
        let set = &model.actuators;
        let set_index = self.effect_set_of(&model);
        self.effect_set.push(set_index);
        self.commands.push(actuators.commands.clone());
        self.allocations.push(Allocated::default());
        self.environments.push(self.environment);
        self.crews.push(None);
        self.clocks.push(0);
        self.held.push(false);
        self.enabled
            .push(set.enabled_mask(|k| kind_enabled(&self.kinds, k)));
        self.models.push(model);
        self.states.push(state);
        self.actuators.push(actuators);
        self.accelerations.push(Vector6::zeros());
        self.diverged.push(None);
        self.placed.push(None);
        Ok(self.states.len() - 1)
    }

    /// A new basin, empty: a body of water of its own, whose vehicles touch its fixed colliders
    /// and each other, never another basin's ([`Self::add_fixed`], [`Self::push_into`]).
    pub fn add_basin(&mut self) -> usize {
        self.basins.push(Basin::default());
        self.basins.len() - 1
    }

    /// Adds a fixed collider to basin `basin` at `transform` (Bevy axes, world origin at the
    /// NED origin: what a Bevy world would spawn with `RigidBody::Fixed`, such as
    /// `simulation::seabed`'s).
    ///
    /// # Panics
    /// Where `basin` is not one of [`Self::add_basin`]'s.
    pub fn add_fixed(&mut self, basin: usize, collider: &Collider, transform: Transform) {
        self.basins[basin].add(collider, transform);
    }

    /// Adds a vehicle as [`Self::push`] does, in basin `basin` (its hull meets the basin's
    /// fixed colliders and vehicles).
    ///
    /// # Panics
    /// Where `basin` is not one of [`Self::add_basin`]'s.
    pub fn push_into(
        &mut self,
        basin: usize,
        model: Arc<VehicleModel>,
        state: VehicleState,
        actuators: ActuatorState,
    ) -> Result<usize, ArenaRefusal> {
        let geometry = self.geometry_for(&model);
        let i = self.push(model, state, actuators)?;
        self.basins[basin].members.push(i);
        self.placed[i] = Some(Box::new(Placed {
            basin,
            geometry,
            start: state,
            forces: ContactForces::default(),
        }));
        Ok(i)
    }

    /// The geometry of `model`'s hull, shared with the last vehicle placed in a basin where it
    /// has the same model (copies of a scenario's vehicle share one).
    fn geometry_for(&self, model: &Arc<VehicleModel>) -> Arc<Geometry> {
        let last =
            (self.placed.iter().enumerate().rev()).find_map(|(j, p)| p.as_deref().map(|p| (j, p)));
        match last {
            Some((j, p)) if Arc::ptr_eq(&self.models[j], model) => p.geometry.clone(),
            _ => Arc::new(Geometry::of(model)),
        }
    }

    /// What the contacts did to vehicle `i` over the last step (`None`: it is in open water).
    pub fn contact_forces(&self, i: usize) -> Option<&ContactForces> {
        self.placed[i].as_deref().map(|p| &p.forces)
    }

    /// Has each step work out the actuators' reported figures (`ActuatorState::outputs`: a
    /// thruster's thrust, a tank's net buoyancy), as the Bevy plugin does for its telemetry;
    /// off by default, where they stay as they were (they change nothing in the motion).
    pub fn with_outputs(mut self, outputs: bool) -> Self {
        self.outputs = outputs;
        self
    }

    /// How many vehicles it holds.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// Whether it holds none.
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// The step integrated \[s\]: the one given, rounded to f32 (the one Rapier would run).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Time since the start \[s\]: steps × the step as given (the runner's clock, which a
    /// scenario's schedule is read against).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.nominal_dt
    }

    /// Every vehicle's state, in order.
    pub fn states(&self) -> &[VehicleState] {
        &self.states
    }

    /// Vehicle `i`'s actuators.
    pub fn actuators(&self, i: usize) -> &ActuatorState {
        &self.actuators[i]
    }

    /// Vehicle `i`'s body acceleration over the last step [m/s², rad/s²].
    pub fn acceleration(&self, i: usize) -> &Vector6<f64> {
        &self.accelerations[i]
    }

    /// Vehicle `i`'s commands, one per channel of its vehicle, in their order: what the last
    /// step acted on (its crew's schedule and autopilot included).
    pub fn commands(&self, i: usize) -> &[f64] {
        &self.commands[i]
    }

    /// Vehicle `i`'s commands, one per channel of its vehicle, in their order: what the next
    /// steps act on.
    pub fn commands_mut(&mut self, i: usize) -> &mut [f64] {
        &mut self.commands[i]
    }

    /// Vehicle `i`'s thrust allocation: set its `tau` to have the allocation drive its
    /// thrusters (a vehicle whose file has an `allocation`; others ignore it).
    pub fn allocation_mut(&mut self, i: usize) -> &mut Allocated {
        &mut self.allocations[i]
    }

    /// Why vehicle `i` stopped, if it diverged (it keeps the state it had before).
    pub fn diverged(&self, i: usize) -> Option<&ArenaDivergence> {
        self.diverged[i].as_ref()
    }

    /// Vehicle `i`'s water.
    pub fn environment(&self, i: usize) -> &Environment {
        &self.environments[i]
    }

    /// Vehicle `i`'s water (its current, density, …): change it for that vehicle alone.
    pub fn environment_mut(&mut self, i: usize) -> &mut Environment {
        &mut self.environments[i]
    }

    /// Gives vehicle `i` the crew `plan` (freshly started: its sensors before their first
    /// reading, its autopilot at rest, its schedules from their start), the caller commanding
    /// the channels `controlled` (indices of the vehicle's channels) past its input schedule.
    pub fn crew(&mut self, i: usize, plan: Arc<Crew>, controlled: Vec<usize>) {
        self.crews[i] = Some(Box::new(Crewed::start(plan, controlled)));
    }

    /// Leaves vehicle `i`'s channels `controlled` to the caller's [`Self::commands_mut`]:
    /// its input schedule writes only the others (a vehicle without a crew: all are the
    /// caller's already). An engaged autopilot loop still flies its own channel.
    pub fn control(&mut self, i: usize, controlled: &[usize]) {
        if let Some(c) = &mut self.crews[i] {
            c.control(controlled);
        }
    }

    /// Vehicle `i`'s autopilot, if its crew has one: its set-points to change (a crew with a
    /// set-point schedule writes them anew each step).
    pub fn autopilot_mut(&mut self, i: usize) -> Option<&mut bevy_hydrodynamics::Autopilot> {
        self.crews[i].as_mut()?.autopilot.as_deref_mut()
    }

    /// Vehicle `i`'s sensors, if its crew has any, to reseed (a training episode's noise of
    /// its own) until its next restart.
    pub fn sensors_mut(
        &mut self,
        i: usize,
    ) -> Option<&mut bevy_hydrodynamics::plugins::sensor_suite::SensorSet> {
        self.crews[i].as_mut()?.sensors.as_deref_mut()
    }

    /// Vehicle `i`'s sensors, if its crew has any.
    pub fn sensors(
        &self,
        i: usize,
    ) -> Option<&bevy_hydrodynamics::plugins::sensor_suite::SensorSet> {
        self.crews[i].as_ref()?.sensors.as_deref()
    }

    /// Starts vehicle `i` again: `model` (a randomised copy, or the same), `state` and
    /// `actuators` (refused where they are not shaped for `model`'s actuators), its crew
    /// afresh from its plan, no acceleration, no divergence, its allocation off until its
    /// schedule or autopilot gives τ again. Its water stays as it is; a basin it is alone in
    /// starts afresh too (its origin and fixed colliders where they were at its start).
    pub fn restart(
        &mut self,
        i: usize,
        model: Arc<VehicleModel>,
        state: VehicleState,
        actuators: ActuatorState,
    ) -> Result<(), ArenaRefusal> {
        check_shape(&model, &actuators)?;
        if let Some(placed) = self.placed[i].as_deref_mut() {
            if !Arc::ptr_eq(&self.models[i], &model) {
                placed.geometry = Arc::new(Geometry::of(&model));
            }
            placed.start = state;
            placed.forces = ContactForces::default();
            let basin = &mut self.basins[placed.basin];
            if basin.members.len() == 1 {
                basin.reset();
            }
        }
        self.enabled[i] = model
            .actuators
            .enabled_mask(|k| kind_enabled(&self.kinds, k));
        self.commands[i].clear();
        self.commands[i].extend_from_slice(&actuators.commands);
        self.effect_set[i] = self.effect_set_of(&model);
        self.models[i] = model;
        self.states[i] = state;
        self.actuators[i] = actuators;
        self.allocations[i] = Allocated::default();
        self.accelerations[i] = Vector6::zeros();
        self.diverged[i] = None;
        self.clocks[i] = 0;
        if let Some(c) = &mut self.crews[i] {
            let controlled = std::mem::take(&mut c.controlled);
            **c = Crewed::start(c.plan.clone(), controlled);
        }
        Ok(())
    }

    /// Leaves vehicle `i` out of the steps while `held` (its state, crew and clock stand
    /// still), as a training environment does with one that just restarted. Held, it takes no
    /// part in its basin's contacts: the basin's other vehicles pass through it.
    pub fn hold(&mut self, i: usize, held: bool) {
        self.held[i] = held;
    }

    /// Vehicle `i`'s own time \[s\]: the steps it took since it started (or restarted) ×
    /// the step as given; what its crew's schedules are read at.
    pub fn time_of(&self, i: usize) -> f64 {
        self.steps_of(i) as f64 * self.nominal_dt
    }

    /// The steps vehicle `i` took since it started (or restarted): its own clock.
    pub fn steps_of(&self, i: usize) -> u64 {
        self.clocks[i]
    }

    /// The index in `effect_sets` of the effects that act on `model`, added where no vehicle
    /// of its kind was held before.
    fn effect_set_of(&mut self, model: &VehicleModel) -> usize {
        let mask: Vec<bool> = self.effects.iter().map(|e| e.acts_on(model)).collect();
        match self.effect_sets.iter().position(|m| *m == mask) {
            Some(i) => i,
            None => {
                self.effect_sets.push(mask);
                self.effect_sets.len() - 1
            }
        }
    }

    /// One step of every vehicle that has not diverged and is not held, across rayon's pool
    /// (fewer than [`PARALLEL_FROM`] vehicles on the calling thread: the same arithmetic):
    /// the basins' origins follow their vehicles, each vehicle steps freely, then the basins'
    /// contacts end the steps of the vehicles that touch something.
    pub fn step(&mut self) {
        self.prepare_basins();
        self.free_steps();
        self.contacts();
        self.steps += 1;
    }

    /// Every vehicle's step without contacts (the plugin's Sense, Control, Actuate and Solve).
    fn free_steps(&mut self) {
        // each kind of vehicle's effects (a list per kind, not per vehicle, on the stack)
        let lists: EffectLists = (self.effect_sets.iter())
            .map(|mask| {
                let acting = self.effects.iter().zip(mask).filter(|(_, on)| **on);
                acting.map(|(e, _)| e.as_ref()).collect()
            })
            .collect();
        let context = StepContext {
            effect_lists: &lists,
            kinds: &self.kinds,
            nominal_dt: self.nominal_dt,
            control_dt: self.control_dt,
            integrator: self.integrator,
            settings: &self.settings,
            dt: self.dt,
            step: self.steps,
            outputs: self.outputs,
        };
        // one zip of every per-vehicle array, by rayon's iterators or std's
        macro_rules! each_slot {
            ($iter:ident, $iter_mut:ident) => {
                self.models
                    .$iter()
                    .zip(self.environments.$iter())
                    .zip(self.crews.$iter_mut())
                    .zip(self.clocks.$iter_mut().zip(self.held.$iter()))
                    .zip(self.enabled.$iter().zip(self.effect_set.$iter()))
                    .zip(self.states.$iter_mut())
                    .zip(self.actuators.$iter_mut())
                    .zip(self.commands.$iter_mut())
                    .zip(self.allocations.$iter_mut())
                    .zip(self.accelerations.$iter_mut())
                    .zip(self.diverged.$iter_mut())
                    .map(Slot::of_row)
            };
        }
        if self.states.len() < PARALLEL_FROM {
            each_slot!(iter, iter_mut).for_each(|slot| context.advance(slot));
        } else {
            // a few vehicles a job
            (each_slot!(par_iter, par_iter_mut))
                .with_min_len(MIN_PER_JOB)
                .for_each(|slot| context.advance(slot));
        }
    }

    /// The start of a step in each basin whose vehicles can touch something: ReadState's
    /// floating origin (the mean position of its vehicles that have not diverged), each
    /// vehicle's start kept for its contacts, and what its DVL's beam meets (its crew's Sense
    /// reads it). Vehicles in open water are not visited.
    fn prepare_basins(&mut self) {
        for basin in self.basins.iter_mut().filter(|b| b.has_contacts()) {
            let alive = (basin.members.iter()).filter(|&&i| self.diverged[i].is_none());
            let (sum, n) = alive.fold((nalgebra::Vector3::zeros(), 0.0), |(sum, n), &i| {
                (sum + self.states[i].position, n + 1.0)
            });
            if n > 0.0 {
                basin.recentre(&(sum / n));
            }
            for &i in &basin.members {
                let (Some(placed), state) = (self.placed[i].as_deref_mut(), &self.states[i]) else {
                    continue;
                };
                if self.diverged[i].is_some() {
                    // it keeps what its last step's contacts did
                    continue;
                }
                placed.start = *state;
                placed.forces = ContactForces::default();
                if let Some(crew) = self.crews[i].as_deref_mut() {
                    crew.altitude = crew.dvl().and_then(|spec| basin.altitude(state, &spec));
                }
            }
        }
    }

    /// The contacts of every basin's vehicles over the step just taken (across rayon's pool
    /// from [`PARALLEL_FROM`] basins), then their end-of-step check.
    fn contacts(&mut self) {
        let vehicles = Vehicles {
            models: &self.models,
            environments: &self.environments,
            states: &self.states,
            actuators: &self.actuators,
            placed: &self.placed,
            held: &self.held,
            diverged: &self.diverged,
            kinds: &self.kinds,
        };
        let touching = self.basins.iter().filter(|b| b.has_contacts());
        let ended: Vec<Ended> = if self.basins.len() < PARALLEL_FROM {
            touching
                .flat_map(|b| b.contacts(&vehicles, self.dt))
                .collect()
        } else {
            let all: Vec<&Basin> = touching.collect();
            (all.par_iter())
                .with_min_len(MIN_PER_JOB)
                .flat_map_iter(|b| b.contacts(&vehicles, self.dt))
                .collect()
        };
        for (i, state, forces) in ended {
            let Some(placed) = self.placed[i].as_deref_mut() else {
                continue;
            };
            match divergence::end_of_step(&state, &self.settings) {
                Some(reason) => {
                    self.diverged[i] = Some(ArenaDivergence {
                        step: self.steps,
                        reason,
                    });
                    self.states[i] = placed.start;
                }
                None => self.states[i] = state,
            }
            placed.forces = forces;
        }
    }
}

/// Each kind of vehicle's effects in a step, on the stack for a few kinds.
type EffectLists<'a> = SmallVec<[SmallVec<[&'a dyn Effect; 16]>; 4]>;

/// One row of the arena's zipped per-vehicle arrays.
type Row<'a> = (
    (
        (
            (
                (
                    (
                        (
                            (
                                (
                                    (&'a Arc<VehicleModel>, &'a Environment),
                                    &'a mut Option<Box<Crewed>>,
                                ),
                                (&'a mut u64, &'a bool),
                            ),
                            (&'a Vec<bool>, &'a usize),
                        ),
                        &'a mut VehicleState,
                    ),
                    &'a mut ActuatorState,
                ),
                &'a mut Vec<f64>,
            ),
            &'a mut Allocated,
        ),
        &'a mut Vector6<f64>,
    ),
    &'a mut Option<ArenaDivergence>,
);

impl<'a> Slot<'a> {
    /// A vehicle's slot from its row of the zipped arrays.
    fn of_row(row: Row<'a>) -> Self {
        let (
            (
                (
                    (((((((model, environment), crew), clock), kind), state), actuators), commands),
                    allocation,
                ),
                acceleration,
            ),
            diverged,
        ) = row;
        let ((clock, held), (enabled, effect_set)) = (clock, kind);
        Slot {
            model,
            environment,
            clock,
            held: *held,
            effect_set: *effect_set,
            crew: crew.as_deref_mut(),
            enabled,
            state,
            actuators,
            commands,
            allocation,
            acceleration,
            diverged,
        }
    }
}

/// What every vehicle of a step shares.
struct StepContext<'a, 'e> {
    /// Each kind of vehicle's effects ([`Arena::effect_sets`]).
    effect_lists: &'a EffectLists<'e>,
    kinds: &'a [&'static str],
    /// The step as given \[s\] (the vehicles' clocks').
    nominal_dt: f64,
    /// The step the controllers see \[s\].
    control_dt: f64,
    integrator: Integrator,
    settings: &'a HydroSettings,
    dt: f64,
    step: u64,
    outputs: bool,
}

impl StepContext<'_, '_> {
    /// One vehicle's step: its crew (the schedules, the plugin's Sense and Control), the
    /// plugin's Actuate (the actuators towards the commands), then its Solve (ν̇ and the state
    /// over the step, the divergence check), as for a Bevy body out of contact.
    fn advance(&self, slot: Slot) {
        if slot.diverged.is_some() || slot.held {
            return;
        }
        let (env, model) = (slot.environment, slot.model);
        let start = *slot.state;
        if let Some(crew) = slot.crew {
            let t = *slot.clock as f64 * self.nominal_dt;
            crew.schedule(t, slot.commands, slot.allocation);
            let steps = (self.dt, self.control_dt);
            let nu_dot = &*slot.acceleration;
            let (commands, allocation) = (&mut *slot.commands, &mut *slot.allocation);
            crew.sense_and_control((&start, nu_dot), env, steps, (commands, allocation));
        }
        if let (Some(tau), Some(allocator)) = (slot.allocation.tau, &model.allocator) {
            let nu_r = start.nu - current_body(&start.attitude, env);
            let result =
                allocator.command(&model.actuators, &tau, env.density, &nu_r, slot.commands);
            slot.allocation.unmet = result.unmet;
            slot.allocation.saturated = result.saturated;
        }
        if self.outputs {
            integrator::actuate_kinds(
                model,
                self.kinds,
                slot.actuators,
                slot.commands,
                &start.body(),
                env,
                self.dt,
            );
        } else {
            // the same moves without the reported figures (thrust, net buoyancy, …), the
            // enabled kinds looked up by index
            let mask = slot.enabled;
            model
                .actuators
                .actuate_where(slot.commands, slot.actuators, self.dt, |i, _| mask[i]);
        }
        let dynamics = Dynamics {
            vehicle: model,
            effects: &self.effect_lists[slot.effect_set],
            actuation: Actuation::of_step(model, slot.actuators, env, Some(self.kinds)),
            environment: env,
            tau_external: Vector6::zeros(),
        };
        let (end, step): (VehicleState, StepAcceleration) =
            dynamics.step(&start, self.dt, self.integrator);
        if let Some(reason) = divergence::divergence(&start, &end, &step, self.settings) {
            let culprit = bevy_hydrodynamics::model::diagnosis::culprit(
                &dynamics,
                &start.body(),
                &step.nu_mid,
            );
            *slot.diverged = Some(ArenaDivergence {
                step: self.step,
                reason: format!("{reason}; {culprit}"),
            });
            return;
        }
        *slot.acceleration = step.nu_dot;
        *slot.state = end;
        *slot.clock += 1;
    }
}

/// Refuses an actuator state not shaped for `model`'s actuators (one command per channel, one
/// value per state variable).
fn check_shape(model: &VehicleModel, actuators: &ActuatorState) -> Result<(), ArenaRefusal> {
    let set = &model.actuators;
    let (channels, states) = (set.channels.len(), set.state_names().len());
    let fits = [
        (actuators.commands.len(), channels, "commands"),
        (actuators.clamped.len(), channels, "clamped"),
        (actuators.state.len(), states, "state"),
        (actuators.acting.len(), states, "acting"),
        (actuators.outputs.len(), set.output_names().len(), "outputs"),
    ];
    match fits.iter().find(|(g, w, _)| g != w) {
        Some((given, wanted, field)) => Err(ArenaRefusal {
            file: model.spec.name.clone(),
            field: format!("actuators.{field}"),
            message: format!(
                "{given} values where the vehicle's actuators have {wanted}: not this vehicle's actuator state"
            ),
        }),
        None => Ok(()),
    }
}

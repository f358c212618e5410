//! The Rust side of a Python simulation, one vehicle (`Simulator`, each of a
//! `VectorSimulator`'s) or a fleet's (`FleetSimulator`), with the channels Python controls of
//! each vehicle, free of any Python type (so that it can be stepped with the GIL released). The
//! vehicles fly in the arena core ([`Arena`]: no Bevy world; a fleet in one basin, a seabed
//! under it) where the arena serves the scenario, with the same bits as through Bevy
//! (`tests/tests/arena.rs`), and in a scenario crate [`Simulation`] (a Bevy world with Rapier)
//! otherwise: a user's controllers or sensor kinds, a DVL in a fleet ([`Engine`]). One rule for
//! all: a vehicle that diverges leaves the world (it touches no other vehicle), its state reads
//! NaN from then on, and the others go on.

use std::path::PathBuf;

use bevy::app::App;
use bevy_hydrodynamics::model::VehicleModel;
use bevy_hydrodynamics::nalgebra::Vector6;
use hydro_scenario::arena::Arena;
use hydro_scenario::fleet::{self, Loaded, LoadedFleet};
use hydro_scenario::record::DivergenceReport;
use hydro_scenario::scenario::{self, LoadedScenario, SensorsSpec};
use hydro_scenario::sensor_telemetry;
use hydro_scenario::simulation::{Simulation, divergence_report};

/// Length of a state: η (6) and ν (6).
pub const STATE_LEN: usize = 12;

/// What a [`Core`] was loaded from: a scenario of one vehicle, or a fleet's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Holds {
    /// One vehicle (`Simulator`).
    One,
    /// A fleet (`FleetSimulator`).
    Fleet,
}

/// Which engine steps a scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EngineChoice {
    /// The arena core where it serves the scenario, Bevy otherwise.
    Auto,
    /// The arena core; a scenario it does not serve is refused, naming the field.
    Arena,
    /// A Bevy world with Rapier.
    Bevy,
}

impl EngineChoice {
    /// The choice of its name (`auto`, `arena`, `bevy`).
    pub fn from_name(name: &str) -> Result<Self, String> {
        match name {
            "auto" => Ok(Self::Auto),
            "arena" => Ok(Self::Arena),
            "bevy" => Ok(Self::Bevy),
            _ => Err(format!(
                "engine `{name}`: the engines are auto, arena and bevy"
            )),
        }
    }
}

/// What steps the vehicles.
pub enum Engine {
    /// A Bevy world with Rapier (a user's controllers or sensor kinds, a DVL in a fleet).
    Bevy(Box<Simulation>),
    /// The arena core.
    Arena {
        /// The arena.
        arena: Box<Arena>,
        /// Each vehicle's name and scenario, in the arena's order.
        members: Vec<(String, LoadedScenario)>,
        /// Why each vehicle diverged, once it did.
        diverged: Vec<Option<DivergenceReport>>,
    },
}

/// A loaded simulation and what Python controls of each vehicle.
pub struct Core {
    /// What steps it.
    pub engine: Engine,
    /// The engine asked for.
    choice: EngineChoice,
    /// One vehicle or a fleet.
    holds: Holds,
    /// The scenario file.
    path: PathBuf,
    /// The constructor's overrides.
    base: Vec<String>,
    /// The channel names the constructor asked for (`None`: every channel of each vehicle).
    requested: Option<Vec<String>>,
    /// For each vehicle, the indices of its controlled channels.
    controlled: Vec<Vec<usize>>,
    /// Where each vehicle's values start in a flat action; the last entry is its length.
    offsets: Vec<usize>,
    /// Each vehicle's controlled channels' names.
    names: Vec<Vec<String>>,
    /// Every controlled channel's (lower, upper) limits, flat in the order of an action.
    limits: (Vec<f64>, Vec<f64>),
}

// SAFETY: a headless `App` is `!Send`/`!Sync` only for its runner (`run_once` or the schedule
// runner's closure over plain settings, never called here) and a sub-app's extract closure
// (none in a headless app); its `World` is `Send + Sync` apart from `!Send` data, which
// `Core::load_on` refuses (`no_non_send_data`). A `Core` is only stepped through `&mut` (one
// thread at a time) and read through `&` without interior mutation.
unsafe impl Send for Core {}
// SAFETY: as above; `&Core` only reads the world.
unsafe impl Sync for Core {}

/// Refuses a world holding `!Send` data, which another thread must not touch.
fn no_non_send_data(app: &App) -> Result<(), String> {
    let n = app.world().storages().non_sends.len();
    if n == 0 {
        return Ok(());
    }
    Err(format!(
        "the simulation's world holds {n} !Send resources and cannot be stepped from Python's threads"
    ))
}

/// The indices of the channels `names` among `vehicle`'s (`None`: every channel).
fn controlled_channels(
    vehicle: &VehicleModel,
    names: Option<&[String]>,
) -> Result<Vec<usize>, String> {
    let set = &vehicle.actuators;
    match names {
        None => Ok((0..set.channels.len()).collect()),
        Some(names) => names
            .iter()
            .map(|n| set.channel(n).ok_or_else(|| vehicle.unknown_channel(n)))
            .collect(),
    }
}

/// Checks an action's values: each must be a number. A value outside its channel's range is
/// not an error: the actuators clamp it, as they do every command from any front end (the
/// rule is the plugin's, `plugins::control` and `model::actuators`; `ActuatorStates::clamped`
/// says which were, and the runner's summary counts them).
fn check_values(action: &[f64], names: &[String]) -> Result<(), String> {
    for (i, &a) in action.iter().enumerate() {
        if !a.is_finite() {
            return Err(format!(
                "action[{i}] = {a} for `{}` is not a finite number",
                names[i]
            ));
        }
    }
    Ok(())
}

/// What Python is told of a divergence.
fn diverged_message(d: &DivergenceReport) -> String {
    format!(
        "vehicle `{}` diverged at step {} (t = {} s): {}",
        d.vehicle, d.step, d.t, d.reason
    )
}

/// Writes η, ν into `out` (length [`STATE_LEN`]).
pub fn write_state(eta: &Vector6<f64>, nu: &Vector6<f64>, out: &mut [f64]) {
    out[..6].copy_from_slice(eta.as_slice());
    out[6..STATE_LEN].copy_from_slice(nu.as_slice());
}

/// The names of a sensor suite's readings (none without a suite).
fn sensor_names(suite: Option<&SensorsSpec>) -> Vec<String> {
    suite.map(sensor_telemetry::columns).unwrap_or_default()
}

impl Core {
    /// Loads the scenario of one vehicle, or of a fleet (`holds`), with `overrides`, on the
    /// engine `choice` asks for; `controlled` names the channels Python commands on every
    /// vehicle (`None`: each vehicle's every channel).
    pub fn load_on(
        holds: Holds,
        choice: EngineChoice,
        path: PathBuf,
        overrides: Vec<String>,
        controlled: Option<Vec<String>>,
    ) -> Result<Self, String> {
        let engine = match holds {
            Holds::One => {
                let loaded = scenario::load(&path, &overrides).map_err(|e| e.to_string())?;
                one_vehicle(loaded, choice)?
            }
            Holds::Fleet => match fleet::load_any(&path, &overrides).map_err(|e| e.to_string())? {
                Loaded::Fleet(f) => fleet_engine(*f, choice)?,
                Loaded::One(_) => {
                    return Err(format!(
                        "{}: the scenario holds one vehicle (it has no `fleet`); step it with Simulator",
                        path.display()
                    ));
                }
            },
        };
        if let Engine::Bevy(sim) = &engine {
            no_non_send_data(&sim.app)?;
        }
        let mut core = Self {
            engine,
            choice,
            holds,
            path,
            base: overrides,
            requested: controlled,
            controlled: Vec::new(),
            offsets: vec![0],
            names: Vec::new(),
            limits: (Vec::new(), Vec::new()),
        };
        core.take_channels()?;
        if let Engine::Arena { arena, .. } = &mut core.engine {
            // the controlled channels are Python's; the schedule gives the others
            for (i, channels) in core.controlled.iter().enumerate() {
                arena.control(i, channels);
            }
        }
        Ok(core)
    }

    /// Finds each vehicle's controlled channels, their place in a flat action and limits.
    fn take_channels(&mut self) -> Result<(), String> {
        let fleet = self.holds == Holds::Fleet;
        for i in 0..self.vehicle_count() {
            let (name, loaded) = self.member(i);
            let (name, vehicle) = (name.to_string(), loaded.vehicle.clone());
            let channels =
                controlled_channels(&vehicle, self.requested.as_deref()).map_err(|e| {
                    if fleet {
                        format!("vehicle `{name}`: {e}")
                    } else {
                        e
                    }
                })?;
            self.offsets
                .push(self.offsets[self.offsets.len() - 1] + channels.len());
            let mut names = Vec::with_capacity(channels.len());
            for &k in &channels {
                let c = &vehicle.actuators.channels[k];
                names.push(c.name.clone());
                self.limits.0.push(c.min);
                self.limits.1.push(c.max);
            }
            self.names.push(names);
            self.controlled.push(channels);
        }
        Ok(())
    }

    /// Reloads the scenario with the constructor's overrides and `extra`, controlling the same
    /// channels by name (an override may put them at other places among a vehicle's); refused
    /// when the overrides change which vehicles or channels an action and a state mean.
    pub fn reset(&mut self, extra: &[String]) -> Result<(), String> {
        let mut overrides = self.base.clone();
        overrides.extend_from_slice(extra);
        // one vehicle: the same channels by name (an override may put them elsewhere)
        let requested = match self.holds {
            Holds::One => Some(self.names[0].clone()),
            Holds::Fleet => self.requested.clone(),
        };
        let fresh = Self::load_on(
            self.holds,
            self.choice,
            self.path.clone(),
            overrides,
            requested,
        )?;
        if let Some(change) = self.layout_change(&fresh) {
            let what = match self.holds {
                Holds::One => "the vehicle's channels",
                Holds::Fleet => "the fleet's vehicles or channels",
            };
            return Err(format!(
                "the overrides {extra:?} change {what} ({change}); make a new simulator"
            ));
        }
        // all but the constructor's overrides anew (a vehicle override may change a limit)
        let base = std::mem::take(&mut self.base);
        *self = Self { base, ..fresh };
        Ok(())
    }

    /// How `fresh` lays out its actions and states otherwise than this simulation, if it does:
    /// a vehicle's name or its controlled channels' names (and so their number) at the same
    /// place, or the number of vehicles. The caller's arrays would still fit a layout with the
    /// same counts, but their rows and columns would mean other vehicles and channels.
    fn layout_change(&self, fresh: &Self) -> Option<String> {
        let (old, new) = (self.vehicle_count(), fresh.vehicle_count());
        if old != new {
            return Some(format!("{new} vehicles, not {old}"));
        }
        let names = self.names.iter().zip(&fresh.names);
        names.enumerate().find_map(|(i, (ca, cb))| {
            let (a, b) = (self.member(i).0, fresh.member(i).0);
            (a != b && self.holds == Holds::Fleet)
                .then(|| format!("vehicle {i} is `{b}`, not `{a}`"))
                .or_else(|| {
                    (ca != cb).then(|| format!("vehicle {i} (`{a}`) controls {cb:?}, not {ca:?}"))
                })
        })
    }

    /// The number of vehicles.
    pub fn vehicle_count(&self) -> usize {
        match &self.engine {
            Engine::Bevy(sim) => sim.members.len(),
            Engine::Arena { members, .. } => members.len(),
        }
    }

    /// Vehicle `i`'s name and scenario.
    pub fn member(&self, i: usize) -> (&str, &LoadedScenario) {
        match &self.engine {
            Engine::Bevy(sim) => (&sim.members[i].name, &sim.members[i].loaded),
            Engine::Arena { members, .. } => (&members[i].0, &members[i].1),
        }
    }

    /// Whether the arena core steps it (else a Bevy world).
    pub fn on_arena(&self) -> bool {
        matches!(self.engine, Engine::Arena { .. })
    }

    /// The name of what steps it, as Python's `engine` reads it: `"arena"` or `"bevy"`.
    pub fn engine_name(&self) -> &'static str {
        if self.on_arena() { "arena" } else { "bevy" }
    }

    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        match &self.engine {
            Engine::Bevy(sim) => sim.time(),
            Engine::Arena { arena, .. } => arena.time(),
        }
    }

    /// Where each vehicle's values start in a flat action; the last entry is its length.
    pub fn offsets(&self) -> &[usize] {
        &self.offsets
    }

    /// Each vehicle's controlled channels' names.
    pub fn channel_names(&self) -> &[Vec<String>] {
        &self.names
    }

    /// Every controlled channel's (lower, upper) limits, flat in the order of an action.
    pub fn limits(&self) -> &(Vec<f64>, Vec<f64>) {
        &self.limits
    }

    /// The number of controlled channels every vehicle has, if they all have the same.
    pub fn common_width(&self) -> Option<usize> {
        let w = self.controlled.first().map_or(0, Vec::len);
        self.controlled.iter().all(|c| c.len() == w).then_some(w)
    }

    /// Checks a flat action: each vehicle's values in turn, finite ([`check_values`]).
    pub fn check_action(&self, action: &[f64]) -> Result<(), String> {
        let total = self.offsets[self.vehicle_count()];
        if action.len() != total {
            return Err(match self.holds {
                Holds::One => format!(
                    "an action has {} values; this simulation controls {total} channels ({})",
                    action.len(),
                    self.names[0].join(", ")
                ),
                Holds::Fleet => format!(
                    "an action has {} values; this fleet controls {total} channels over {} vehicles",
                    action.len(),
                    self.vehicle_count()
                ),
            });
        }
        for (i, names) in self.names.iter().enumerate() {
            let own = &action[self.offsets[i]..self.offsets[i + 1]];
            check_values(own, names).map_err(|e| match self.holds {
                Holds::One => e,
                Holds::Fleet => format!("vehicle {i} (`{}`): {e}", self.member(i).0),
            })?;
        }
        Ok(())
    }

    /// Runs `repeat` steps (fewer once every vehicle has diverged) with the flat `action` on
    /// each running vehicle's controlled channels. A vehicle that diverges leaves the world
    /// (the others go on); returns which vehicles have diverged.
    pub fn step(&mut self, action: &[f64], repeat: usize) -> Vec<bool> {
        let (controlled, offsets) = (&self.controlled, &self.offsets);
        match &mut self.engine {
            Engine::Bevy(sim) => {
                for _ in 0..repeat {
                    if sim.running() == 0 {
                        break;
                    }
                    sim.step_each(|i, commands| {
                        let values = &action[offsets[i]..offsets[i + 1]];
                        for (&k, &a) in controlled[i].iter().zip(values) {
                            commands[k] = a;
                        }
                    });
                    sim.remove_diverged();
                }
                sim.members.iter().map(|m| m.diverged.is_some()).collect()
            }
            Engine::Arena {
                arena,
                members,
                diverged,
            } => {
                for _ in 0..repeat {
                    if diverged.iter().all(Option::is_some) {
                        break;
                    }
                    // each step, as Simulation writes them (an autopilot loop that flew one
                    // of them and let go leaves it to the action again)
                    for (i, channels) in controlled.iter().enumerate() {
                        let values = &action[offsets[i]..offsets[i + 1]];
                        let commands = arena.commands_mut(i);
                        for (&k, &a) in channels.iter().zip(values) {
                            commands[k] = a;
                        }
                    }
                    arena.step();
                    for (i, (name, loaded)) in members.iter().enumerate() {
                        if let (None, Some(d)) = (&diverged[i], arena.diverged(i)) {
                            // Bevy counts the fixed steps from 1
                            let dt = loaded.scenario.dt;
                            let report = divergence_report(name, d.step + 1, dt, d.reason.clone());
                            diverged[i] = Some(report);
                        }
                    }
                }
                diverged.iter().map(Option::is_some).collect()
            }
        }
    }

    /// [`Self::step`] for one vehicle: the divergence as an error, also on every step after
    /// it (until a reset).
    pub fn step_alone(&mut self, action: &[f64], repeat: usize) -> Result<(), String> {
        if let Some(d) = self.diverged_of(0) {
            return Err(format!("{d}; reset() the simulation"));
        }
        self.step(action, repeat);
        self.diverged_of(0).map_or(Ok(()), Err)
    }

    /// Why vehicle `i` diverged, if it did.
    pub fn diverged_of(&self, i: usize) -> Option<String> {
        let report = match &self.engine {
            Engine::Bevy(sim) => sim.members[i].diverged.as_ref(),
            Engine::Arena { diverged, .. } => diverged[i].as_ref(),
        };
        report.map(diverged_message)
    }

    /// Why each vehicle diverged (`None`: it did not).
    pub fn diverged(&self) -> Vec<Option<String>> {
        (0..self.vehicle_count())
            .map(|i| self.diverged_of(i))
            .collect()
    }

    /// Writes vehicle `i`'s η, ν into `out` (length [`STATE_LEN`]); NaN once it diverged.
    pub fn state(&self, i: usize, out: &mut [f64]) {
        if self.diverged_of(i).is_some() {
            out[..STATE_LEN].fill(f64::NAN);
            return;
        }
        match &self.engine {
            Engine::Bevy(sim) => {
                let row = sim.row_of(i);
                write_state(&row.eta, &row.nu, out)
            }
            Engine::Arena { arena, .. } => {
                let s = &arena.states()[i];
                write_state(&s.eta(), &s.nu, out)
            }
        }
    }

    /// Vehicle `i`'s sensor readings (NaN: none, or it diverged).
    pub fn sensors(&self, i: usize) -> Vec<f64> {
        let (_, loaded) = self.member(i);
        let Some(suite) = &loaded.scenario.sensors else {
            return Vec::new();
        };
        let width = sensor_telemetry::columns(suite).len();
        if self.diverged_of(i).is_some() {
            return vec![f64::NAN; width];
        }
        match &self.engine {
            Engine::Bevy(sim) => {
                sensor_telemetry::values(suite, sim.app.world(), sim.members[i].entity)
            }
            Engine::Arena { arena, .. } => {
                let mut out = vec![f64::NAN; width];
                if let Some(s) = arena.sensors(i) {
                    s.read(&mut out);
                }
                out
            }
        }
    }

    /// Vehicle `i`'s sensor readings' names.
    pub fn sensor_columns(&self, i: usize) -> Vec<String> {
        sensor_names(self.member(i).1.scenario.sensors.as_ref())
    }

    /// The names of the vehicles, in order.
    pub fn vehicle_names(&self) -> Vec<String> {
        (0..self.vehicle_count())
            .map(|i| self.member(i).0.to_string())
            .collect()
    }

    /// The fixed step \[s\].
    pub fn dt(&self) -> f64 {
        match &self.engine {
            Engine::Bevy(sim) => sim.scenario.dt,
            Engine::Arena { members, .. } => members[0].1.scenario.dt,
        }
    }
}

/// The engine of a one-vehicle scenario: the arena where `choice` allows and it serves the
/// scenario, a Bevy world otherwise; `Arena` asked for and refused: the arena's reason.
fn one_vehicle(loaded: LoadedScenario, choice: EngineChoice) -> Result<Engine, String> {
    if choice == EngineChoice::Bevy {
        return Ok(Engine::Bevy(Box::new(Simulation::new(loaded))));
    }
    match Arena::from_scenario(&loaded, 1) {
        Ok(arena) => Ok(Engine::Arena {
            arena: Box::new(arena),
            members: vec![(loaded.vehicle.spec.name.clone(), loaded)],
            diverged: vec![None],
        }),
        Err(e) if choice == EngineChoice::Arena => Err(e.to_string()),
        Err(_) => Ok(Engine::Bevy(Box::new(Simulation::new(loaded)))),
    }
}

/// The engine of a fleet: the arena (every vehicle in one basin) where `choice` allows and it
/// serves the fleet, a Bevy world otherwise; `Arena` asked for and refused: the arena's reason.
fn fleet_engine(fleet: LoadedFleet, choice: EngineChoice) -> Result<Engine, String> {
    if choice == EngineChoice::Bevy {
        return Ok(Engine::Bevy(Box::new(Simulation::fleet(fleet))));
    }
    match Arena::from_fleet(&fleet) {
        Ok(arena) => Ok(Engine::Arena {
            arena: Box::new(arena),
            diverged: vec![None; fleet.members.len()],
            members: (fleet.members.into_iter())
                .map(|m| (m.name, m.loaded))
                .collect(),
        }),
        Err(e) if choice == EngineChoice::Arena => Err(e.to_string()),
        Err(_) => Ok(Engine::Bevy(Box::new(Simulation::fleet(fleet)))),
    }
}

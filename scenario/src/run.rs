//! Running a loaded scenario step by step.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use bevy::prelude::*;
use bevy_hydrodynamics::nalgebra::Vector6;
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::{Collider, RigidBody};

use crate::app::{headless_app_with, step_fixed};
use crate::atomic::write_atomically;
use crate::record::{CsvWriter, DivergenceReport, Interrupted, Row, Summary, SummaryBuilder};
use crate::scenario::{Cursor, LoadedScenario};
pub use crate::telemetry::{telemetry_header, vehicle_row};

/// A scenario's app, ready to step.
pub struct Simulation {
    /// The Bevy app.
    pub app: App,
    /// The vehicle's entity.
    pub vehicle: Entity,
    /// What is being run.
    pub loaded: LoadedScenario,
    /// Steps run so far.
    pub step: u64,
    /// Where the input and set-point schedules stand.
    cursors: Cursors,
}

/// Spawns a scenario's vehicle into `world`: its body, its actuators at their initial state,
/// its allocation and autopilot if it has them, its sensors (queued: they are inserted at the
/// next `app.update()`).
pub fn spawn_vehicle(world: &mut World, loaded: &LoadedScenario) -> Entity {
    let s = &loaded.scenario;
    let vehicle = world
        .spawn(hydro_body_bundle(
            loaded.vehicle.clone(),
            &s.initial_state(),
        ))
        .insert(ActuatorStates(loaded.initial_actuators.clone()))
        .id();
    if loaded.vehicle.allocator.is_some() {
        world.entity_mut(vehicle).insert(Allocation::default());
    }
    if let Some(a) = &loaded.autopilot {
        world.entity_mut(vehicle).insert(Autopilot {
            pilot: a.pilot.clone(),
            mission: a.mission.clone(),
            ..Autopilot::default()
        });
    }
    if let Some(sensors) = &s.sensors {
        insert_sensors(&mut world.commands().entity(vehicle), sensors);
    }
    vehicle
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

impl Simulation {
    /// Builds the app, spawns the vehicle and runs start-up (no step yet).
    pub fn new(loaded: LoadedScenario) -> Self {
        Self::with_plugins(loaded, HydroPlugins::default().build())
    }

    /// [`Self::new`] with a chosen set of hydrodynamic plugins.
    pub fn with_plugins(loaded: LoadedScenario, plugins: bevy::app::PluginGroupBuilder) -> Self {
        let (app, vehicle) = scenario_app(&loaded.scenario, plugins, |world| {
            spawn_vehicle(world, &loaded)
        });
        Self {
            app,
            vehicle,
            loaded,
            step: 0,
            cursors: Default::default(),
        }
    }

    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.step as f64 * self.loaded.scenario.dt
    }

    /// The current state and the inputs in force now.
    pub fn row(&self) -> Row {
        vehicle_row(self.app.world(), self.vehicle, &self.loaded, self.time())
    }

    /// Channels whose command was clamped in the last step.
    pub fn clamped(&self) -> Vec<usize> {
        clamped_channels(self.app.world(), self.vehicle)
    }

    /// Sets the scheduled inputs and runs one fixed step. Returns the divergence, if any.
    pub fn step(&mut self) -> Option<DivergenceReport> {
        self.step_with(|_| {})
    }

    /// [`Self::step`] with the scheduled commands changed by `commands` first (one per
    /// channel, in the vehicle's channel order; an engaged autopilot still overrides the
    /// channels it flies).
    pub fn step_with(&mut self, change: impl FnOnce(&mut [f64])) -> Option<DivergenceReport> {
        let t = self.time();
        apply_inputs(
            self.app.world_mut(),
            self.vehicle,
            &self.loaded,
            &mut self.cursors,
            t,
            change,
        );
        step_fixed(&mut self.app);
        self.step += 1;
        self.app
            .world()
            .get::<Diverged>(self.vehicle)
            .map(|d| self.report(d.step, d.reason.clone()))
    }

    /// A divergence of this run's vehicle at `step`.
    pub fn report(&self, step: u64, reason: String) -> DivergenceReport {
        divergence_report(
            &self.loaded.vehicle.spec.name,
            step,
            self.loaded.scenario.dt,
            reason,
        )
    }
}

/// The app of scenario `s` with `plugins`: its divergence limits, what `spawn` puts in the
/// world (the vehicles), then its seabed, start-up run (no step yet).
pub fn scenario_app<T>(
    s: &crate::scenario::Scenario,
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
    let top = -(depth as f32);
    world.spawn((
        Name::new("seabed"),
        RigidBody::Fixed,
        Collider::cuboid(SEABED_HALF_SIZE, 1.0, SEABED_HALF_SIZE),
        Transform::from_xyz(east as f32, top - 1.0, -north as f32),
    ));
}

/// What a finished (or stopped) run produced.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// The summary (also written to `summary.json`).
    pub summary: Summary,
}

/// Why a run could not write its output.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {source}")]
pub struct OutputError {
    /// The file.
    pub path: std::path::PathBuf,
    /// The I/O error.
    pub source: std::io::Error,
}

/// Runs the whole scenario, calling `on_row` for every recorded row, and returns the summary.
/// Stops at the first divergence, having recorded everything up to it.
pub fn run_with(
    loaded: LoadedScenario,
    on_row: impl FnMut(&Row) -> std::io::Result<()>,
) -> std::io::Result<Summary> {
    run_until(loaded, on_row, &AtomicBool::new(false))
}

/// One vehicle's recording over a run: its summary so far and its last row, which rows are
/// due (`record.every`, the first and the last).
pub struct Track {
    /// The summary so far.
    pub summary: SummaryBuilder,
    last: Row,
    every: u64,
    total: u64,
}

impl Track {
    /// Starts with the state at t = 0 (`first`), which is recorded.
    pub fn start(
        loaded: &LoadedScenario,
        first: Row,
        on_row: &mut impl FnMut(&Row) -> std::io::Result<()>,
    ) -> std::io::Result<Self> {
        let mut summary = SummaryBuilder::default();
        summary.setpoints = loaded.autopilot.as_ref().map(|a| a.schedule.clone());
        summary.add(&first);
        on_row(&first)?;
        Ok(Self {
            summary,
            last: first,
            every: loaded.scenario.record.every as u64,
            total: loaded.scenario.steps(),
        })
    }

    /// The state after `step` (which the plugin found sound: a diverged step is reported by
    /// the simulation's step instead), counted into the summary with the channels `clamped` in
    /// the step, and recorded if due.
    pub fn after_step(
        &mut self,
        step: u64,
        row: Row,
        clamped: &[usize],
        loaded: &LoadedScenario,
        on_row: &mut impl FnMut(&Row) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        for &i in clamped {
            let name = &loaded.vehicle.actuators.channels[i].name;
            *self.summary.clamped.entry(name.clone()).or_default() += 1;
        }
        self.summary.add(&row);
        if step.is_multiple_of(self.every) || step == self.total {
            on_row(&row)?;
        }
        self.last = row;
        Ok(())
    }

    /// A signal stopped the run before `step` (at `t` \[s\]): the last state is recorded
    /// whatever `record.every` says, and the summary says where it stopped.
    pub fn interrupt(
        &mut self,
        step: u64,
        t: f64,
        on_row: &mut impl FnMut(&Row) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        if !step.is_multiple_of(self.every) {
            on_row(&self.last)?;
        }
        self.summary.interrupted = Some(Interrupted { step, t });
        Ok(())
    }
}

/// [`run_with`] that also stops, before the next step, once `stop` is set (a signal): the
/// summary then says the run was interrupted and after which step.
pub fn run_until(
    loaded: LoadedScenario,
    mut on_row: impl FnMut(&Row) -> std::io::Result<()>,
    stop: &AtomicBool,
) -> std::io::Result<Summary> {
    let total = loaded.scenario.steps();
    let mut sim = Simulation::new(loaded);
    let mut track = Track::start(&sim.loaded, sim.row(), &mut on_row)?;
    let mut diverged = None;
    while sim.step < total {
        if stop.load(Ordering::Relaxed) {
            track.interrupt(sim.step, sim.time(), &mut on_row)?;
            break;
        }
        diverged = sim.step();
        if diverged.is_some() {
            break;
        }
        let (row, clamped) = (sim.row(), sim.clamped());
        track.after_step(sim.step, row, &clamped, &sim.loaded, &mut on_row)?;
    }
    Ok(track
        .summary
        .finish(&sim.loaded.vehicle.spec.name, sim.step, diverged))
}

/// Runs the scenario and writes `out_dir/telemetry.csv` and `out_dir/summary.json`.
pub fn run_to_dir(loaded: LoadedScenario, out_dir: &Path) -> Result<RunOutcome, OutputError> {
    run_to_dir_until(loaded, out_dir, &AtomicBool::new(false))
}

/// An [`OutputError`] about `path`.
pub(crate) fn io_error(path: &Path) -> impl Fn(std::io::Error) -> OutputError + use<> {
    let path = path.to_path_buf();
    move |source| OutputError {
        path: path.clone(),
        source,
    }
}

/// Removes the file `path` left by an earlier run, if there is one.
pub(crate) fn remove_old(path: &Path) -> Result<(), OutputError> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(io_error(path)(e)),
        _ => Ok(()),
    }
}

/// The telemetry of one vehicle being written to `dir/telemetry.csv`.
pub(crate) struct TelemetryFile {
    /// The CSV, its header written.
    pub csv: CsvWriter<BufWriter<File>>,
    /// `dir/telemetry.csv`.
    pub csv_path: std::path::PathBuf,
    /// `dir/summary.json`, removed (so that the folder never mixes two runs).
    pub json_path: std::path::PathBuf,
}

impl TelemetryFile {
    /// Creates `dir`, removes a previous `summary.json` and starts the CSV with its header.
    pub fn create(dir: &Path, loaded: &LoadedScenario) -> Result<Self, OutputError> {
        std::fs::create_dir_all(dir).map_err(io_error(dir))?;
        let json_path = dir.join("summary.json");
        remove_old(&json_path)?;
        let csv_path = dir.join("telemetry.csv");
        let file = File::create(&csv_path).map_err(io_error(&csv_path))?;
        let csv = CsvWriter::new(BufWriter::new(file), &telemetry_header(loaded))
            .map_err(io_error(&csv_path))?;
        Ok(Self {
            csv,
            csv_path,
            json_path,
        })
    }
}

/// Writes `value` as pretty JSON (and a newline) to `path`, whole ([`write_atomically`]).
pub(crate) fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<(), OutputError> {
    let json = serde_json::to_string_pretty(value).map_err(|e| io_error(path)(e.into()))?;
    write_atomically(path, |f| f.write_all((json + "\n").as_bytes())).map_err(io_error(path))
}

/// [`run_to_dir`] that stops once `stop` is set ([`run_until`]). A folder never mixes two
/// runs: the previous `summary.json` is removed before the new CSV is started, and the new
/// one is written whole ([`write_atomically`]) once the run has ended, interrupted or not.
pub fn run_to_dir_until(
    loaded: LoadedScenario,
    out_dir: &Path,
    stop: &AtomicBool,
) -> Result<RunOutcome, OutputError> {
    let mut out = TelemetryFile::create(out_dir, &loaded)?;
    let io = io_error(&out.csv_path);
    let summary = run_until(loaded, |row| out.csv.write(row), stop).map_err(&io)?;
    out.csv.flush().map_err(&io)?;
    write_json(&out.json_path, &summary)?;
    Ok(RunOutcome { summary })
}

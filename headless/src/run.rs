//! Running a loaded scenario step by step.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use bevy::prelude::*;
use bevy_hydrodynamics::frames::model_state;
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::{Collider, RigidBody, Velocity};

use crate::app::{headless_app_with, step_fixed};
use crate::record::{
    AUTOPILOT_COLUMNS, CsvWriter, DivergenceReport, Interrupted, Row, Summary, SummaryBuilder,
    csv_header,
};
use crate::scenario::{Cursor, LoadedScenario};
use crate::sensor_telemetry;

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
    cursors: (Cursor, Cursor),
}

impl Simulation {
    /// Builds the app, spawns the vehicle and runs start-up (no step yet).
    pub fn new(loaded: LoadedScenario) -> Self {
        Self::with_plugins(loaded, HydroPlugins::default().build())
    }

    /// [`Self::new`] with a chosen set of hydrodynamic plugins.
    pub fn with_plugins(loaded: LoadedScenario, plugins: bevy::app::PluginGroupBuilder) -> Self {
        let s = &loaded.scenario;
        let mut app = headless_app_with(s.dt, s.environment, plugins);
        app.insert_resource(HydroSettings {
            max_speed: s.divergence.max_speed,
            max_angular_speed: s.divergence.max_angular_speed,
        });
        let vehicle = app
            .world_mut()
            .spawn(hydro_body_bundle(
                loaded.vehicle.clone(),
                &s.initial_state(),
            ))
            .insert(ActuatorStates(loaded.initial_actuators.clone()))
            .id();
        if loaded.vehicle.allocator.is_some() {
            app.world_mut()
                .entity_mut(vehicle)
                .insert(Allocation::default());
        }
        if let Some(a) = &loaded.autopilot {
            app.world_mut().entity_mut(vehicle).insert(Autopilot {
                pilot: a.pilot.clone(),
                mission: a.mission.clone(),
                ..Autopilot::default()
            });
        }
        if let Some(depth) = s.seabed {
            spawn_seabed(app.world_mut(), depth);
        }
        if let Some(sensors) = &s.sensors {
            insert_sensors(&mut app.world_mut().commands().entity(vehicle), sensors);
        }
        app.update();
        Self {
            app,
            vehicle,
            loaded,
            step: 0,
            cursors: Default::default(),
        }
    }

    /// Simulated time [s].
    pub fn time(&self) -> f64 {
        self.step as f64 * self.loaded.scenario.dt
    }

    /// The current state and the inputs in force now.
    pub fn row(&self) -> Row {
        let world = self.app.world();
        let model = &self.loaded.vehicle;
        let transform = world
            .get::<Transform>(self.vehicle)
            .copied()
            .unwrap_or_default();
        let velocity = world
            .get::<Velocity>(self.vehicle)
            .copied()
            .unwrap_or_default();
        let (_, eta, nu) = model_state(&model.r_g, &transform, &velocity);
        let (mut commands, mut actuators) = (Vec::new(), Vec::new());
        if let Some(a) = world.get::<ActuatorStates>(self.vehicle) {
            commands.extend(&a.commands);
            actuators.extend(&a.state);
            actuators.extend(&a.outputs);
        }
        Row {
            t: self.time(),
            eta,
            nu,
            commands,
            actuators,
            autopilot: self.autopilot_row(),
        }
    }

    /// The closed loop's telemetry ([`AUTOPILOT_COLUMNS`] with an autopilot, then
    /// the sensors' readings ([`sensor_telemetry::columns`]) with sensors).
    fn autopilot_row(&self) -> Vec<f64> {
        let world = self.app.world();
        let mut out = Vec::new();
        if let Some(a) = world.get::<Autopilot>(self.vehicle) {
            out.extend(Self::autopilot_values(a));
        }
        if let Some(suite) = &self.loaded.scenario.sensors {
            out.extend(sensor_telemetry::values(suite, world, self.vehicle));
        }
        out
    }

    /// [`AUTOPILOT_COLUMNS`]' values.
    fn autopilot_values(a: &Autopilot) -> Vec<f64> {
        let or_nan = |v: Option<f64>| v.unwrap_or(f64::NAN);
        let s = &a.setpoints;
        vec![
            or_nan(s.depth),
            or_nan(s.heading),
            or_nan(s.speed),
            or_nan(a.pilot.pitch_command()),
            or_nan(a.pilot.heading_reference()),
            or_nan(a.guidance.map(|g| g.cross_track)),
            or_nan(a.guidance.map(|g| g.target as f64)),
        ]
    }

    /// Channels whose command was clamped in the last step.
    pub fn clamped(&self) -> Vec<usize> {
        self.app
            .world()
            .get::<ActuatorStates>(self.vehicle)
            .map(|a| (0..a.clamped.len()).filter(|&i| a.clamped[i]).collect())
            .unwrap_or_default()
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
        let world = self.app.world_mut();
        let (commands, tau) = self.loaded.schedule.at_cursor(t, &mut self.cursors.0);
        if let Some(mut c) = world.get_mut::<Controls>(self.vehicle) {
            c.values.clear();
            c.values.extend_from_slice(commands);
            change(&mut c.values);
        }
        if let Some(loaded) = &self.loaded.autopilot
            && let Some(mut a) = world.get_mut::<Autopilot>(self.vehicle)
        {
            a.setpoints = loaded.schedule.at_cursor(t, &mut self.cursors.1);
        }
        if let Some(tau) = tau
            && let Some(mut a) = world.get_mut::<Allocation>(self.vehicle)
        {
            a.tau = tau;
            a.enabled = true;
        }
        step_fixed(&mut self.app);
        self.step += 1;
        self.app
            .world()
            .get::<Diverged>(self.vehicle)
            .map(|d| self.report(d.step, d.reason.clone()))
    }

    /// A divergence of this run's vehicle at `step`.
    pub fn report(&self, step: u64, reason: String) -> DivergenceReport {
        DivergenceReport {
            vehicle: self.loaded.vehicle.spec.name.clone(),
            step,
            t: step as f64 * self.loaded.scenario.dt,
            reason,
        }
    }
}

/// Half the side of the square seabed [m].
const SEABED_HALF_SIZE: f32 = 20_000.0;

/// A flat seabed at `depth` [m]: a fixed box 2 m thick, its top at that depth.
fn spawn_seabed(world: &mut World, depth: f64) {
    let top = -(depth as f32);
    world.spawn((
        Name::new("seabed"),
        RigidBody::Fixed,
        Collider::cuboid(SEABED_HALF_SIZE, 1.0, SEABED_HALF_SIZE),
        Transform::from_xyz(0.0, top - 1.0, 0.0),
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

/// [`run_with`] that also stops, before the next step, once `stop` is set (a signal): the
/// summary then says the run was interrupted and after which step.
pub fn run_until(
    loaded: LoadedScenario,
    mut on_row: impl FnMut(&Row) -> std::io::Result<()>,
    stop: &AtomicBool,
) -> std::io::Result<Summary> {
    let every = loaded.scenario.record.every as u64;
    let total = loaded.scenario.steps();
    let mut sim = Simulation::new(loaded);
    let mut summary = SummaryBuilder::default();
    summary.setpoints = sim.loaded.autopilot.as_ref().map(|a| a.schedule.clone());
    let first = sim.row();
    summary.add(&first);
    on_row(&first)?;
    let mut diverged = None;
    let mut last = first;
    while sim.step < total {
        if stop.load(Ordering::Relaxed) {
            // the last state is recorded whatever `record.every` says
            if !sim.step.is_multiple_of(every) {
                on_row(&last)?;
            }
            summary.interrupted = Some(Interrupted {
                step: sim.step,
                t: sim.time(),
            });
            break;
        }
        diverged = sim.step();
        if diverged.is_some() {
            break;
        }
        let row = sim.row();
        if let Some(reason) = sim.loaded.scenario.divergence.check(&row.eta, &row.nu) {
            diverged = Some(sim.report(sim.step, format!("after Rapier's step: {reason}")));
            break;
        }
        for i in sim.clamped() {
            let name = &sim.loaded.vehicle.actuators.channels[i].name;
            *summary.clamped.entry(name.clone()).or_default() += 1;
        }
        summary.add(&row);
        if sim.step.is_multiple_of(every) || sim.step == total {
            on_row(&row)?;
        }
        last = row;
    }
    Ok(summary.finish(&sim.loaded.vehicle.spec.name, sim.step, diverged))
}

/// Writes `bytes` to `path` through a temporary file in the same folder, synced and renamed
/// over it: `path` is then either absent, the old file, or the whole new one, never a part
/// (a full disk leaves no temporary file behind either).
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut File) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
    let mut builder = tempfile::Builder::new();
    builder.prefix(".summary-").suffix(".tmp");
    // readable like any output file (a temporary file is created owner-only)
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o644));
    let mut tmp = builder.tempfile_in(dir.unwrap_or(Path::new(".")))?;
    write(tmp.as_file_mut())?;
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// Runs the scenario and writes `out_dir/telemetry.csv` and `out_dir/summary.json`.
pub fn run_to_dir(loaded: LoadedScenario, out_dir: &Path) -> Result<RunOutcome, OutputError> {
    run_to_dir_until(loaded, out_dir, &AtomicBool::new(false))
}

/// [`run_to_dir`] that stops once `stop` is set ([`run_until`]). A folder never mixes two
/// runs: the previous `summary.json` is removed before the new CSV is started, and the new
/// one is written whole ([`write_atomically`]) once the run has ended, interrupted or not.
pub fn run_to_dir_until(
    loaded: LoadedScenario,
    out_dir: &Path,
    stop: &AtomicBool,
) -> Result<RunOutcome, OutputError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| OutputError {
            path: path.clone(),
            source,
        }
    };
    std::fs::create_dir_all(out_dir).map_err(io(out_dir))?;
    let json_path = out_dir.join("summary.json");
    match std::fs::remove_file(&json_path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io(&json_path)(e)),
        _ => {}
    }
    let csv_path = out_dir.join("telemetry.csv");
    let file = File::create(&csv_path).map_err(io(&csv_path))?;
    let mut header = csv_header(&loaded.vehicle);
    if loaded.autopilot.is_some() {
        header = format!("{header},{AUTOPILOT_COLUMNS}");
    }
    if let Some(suite) = &loaded.scenario.sensors {
        header = format!("{header},{}", sensor_telemetry::columns(suite).join(","));
    }
    let mut csv = CsvWriter::new(BufWriter::new(file), &header).map_err(io(&csv_path))?;
    let summary = run_until(loaded, |row| csv.write(row), stop).map_err(io(&csv_path))?;
    csv.flush().map_err(io(&csv_path))?;
    let json = serde_json::to_string_pretty(&summary).map_err(|e| OutputError {
        path: json_path.clone(),
        source: e.into(),
    })?;
    write_atomically(&json_path, |f| f.write_all((json + "\n").as_bytes()))
        .map_err(io(&json_path))?;
    Ok(RunOutcome { summary })
}

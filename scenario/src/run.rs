//! Running a scenario to its end, one vehicle or a fleet's, through one loop, recording it:
//!
//! ```text
//! OUT/telemetry.csv                   one vehicle: its time series
//! OUT/summary.json                    and its figures
//! OUT/fleet.json                      a fleet: every vehicle, its files, the divergences
//! OUT/vehicles/<name>/telemetry.csv   the same columns as a one-vehicle run
//! OUT/vehicles/<name>/summary.json    the same figures as a one-vehicle run
//! ```
//!
//! A vehicle that diverges is stopped (its body taken out of the world, its telemetry ending
//! with its last good row, its summary saying why); a fleet's others run on to the end, and the
//! CLI then exits with 3.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use serde::Serialize;

use crate::atomic::write_atomically;
use crate::fleet::LoadedFleet;
use crate::record::{CsvWriter, DivergenceReport, Interrupted, Row, Summary, SummaryBuilder};
use crate::scenario::LoadedScenario;
use crate::simulation::Simulation;
use crate::telemetry::telemetry_header;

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
    let ran = run_members(Simulation::new(loaded), &mut |_, row| on_row(row), stop);
    let mut ran = ran.map_err(|(_, e)| e)?;
    Ok(ran.summaries.remove(0))
}

/// What [`run_members`] leaves: the simulation where it stopped, each vehicle's summary and
/// the steps it ran, and where a signal stopped the run, if one did.
struct Ran {
    sim: Simulation,
    summaries: Vec<Summary>,
    steps: Vec<u64>,
    interrupted: Option<Interrupted>,
}

/// A row that could not be written: the vehicle's index, and why.
type RowError = (usize, std::io::Error);

/// The one runner loop, for one vehicle or a fleet's: steps `sim` to its scenario's end, or
/// until no vehicle runs, or before the next step once `stop` is set (the last state of each
/// running vehicle is then recorded whatever `record.every` says). Vehicle `i`'s rows a file
/// would record (`record.every`, the first and the last) go to `on_row(i, row)`. A vehicle
/// that diverges is stopped: its rows end with its last sound one, its summary says why, its
/// body leaves the world; the others run on.
fn run_members(
    mut sim: Simulation,
    on_row: &mut dyn FnMut(usize, &Row) -> std::io::Result<()>,
    stop: &AtomicBool,
) -> Result<Ran, RowError> {
    let total = sim.scenario.steps();
    let n = sim.members.len();
    let mut tracks = Vec::with_capacity(n);
    for i in 0..n {
        let track = Track::start(&sim.members[i].loaded, sim.row_of(i), &mut |r| on_row(i, r));
        tracks.push(track.map_err(|e| (i, e))?);
    }
    let mut steps = vec![0; n];
    let mut interrupted = None;
    while sim.step < total && sim.running() > 0 {
        if stop.load(Ordering::Relaxed) {
            let (step, t) = (sim.step, sim.time());
            for i in (0..n).filter(|&i| sim.members[i].diverged.is_none()) {
                let mut write = |r: &Row| on_row(i, r);
                tracks[i]
                    .interrupt(step, t, &mut write)
                    .map_err(|e| (i, e))?;
            }
            interrupted = Some(Interrupted { step, t });
            break;
        }
        sim.step();
        for (i, m) in sim.members.iter().enumerate() {
            if !m.in_world() {
                continue;
            }
            steps[i] = sim.step;
            if m.diverged.is_none() {
                let (row, clamped) = (sim.row_of(i), sim.clamped_of(i));
                let mut write = |r: &Row| on_row(i, r);
                tracks[i]
                    .after_step(sim.step, row, &clamped, &m.loaded, &mut write)
                    .map_err(|e| (i, e))?;
            }
        }
        sim.remove_diverged();
    }
    let summaries = tracks
        .into_iter()
        .zip(&sim.members)
        .zip(&steps)
        .map(|((t, m), &s)| t.summary.finish(&m.name, s, m.diverged.clone()))
        .collect();
    Ok(Ran {
        sim,
        summaries,
        steps,
        interrupted,
    })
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

/// One vehicle's entry in `fleet.json`.
#[derive(Serialize, Clone, Debug, PartialEq)]
pub struct FleetEntry {
    /// Its name in the fleet.
    pub name: String,
    /// The name its vehicle file gives.
    pub vehicle: String,
    /// Its telemetry, relative to the output folder (none from a run that writes no files,
    /// [`run_fleet_with`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub telemetry: Option<String>,
    /// Its summary, relative to the output folder (none from a run that writes no files).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub summary: Option<String>,
    /// Steps it ran (up to its divergence).
    pub steps: u64,
    /// Whether it diverged (its summary says where and why).
    pub diverged: bool,
}

/// What a fleet run wrote to `fleet.json`.
#[derive(Serialize, Clone, Debug, PartialEq)]
pub struct FleetReport {
    /// The scenario file.
    pub scenario: String,
    /// Steps run.
    pub steps: u64,
    /// Simulated time reached \[s\].
    pub duration: f64,
    /// Every vehicle, in the fleet's order.
    pub vehicles: Vec<FleetEntry>,
    /// The divergences, in the fleet's order.
    pub diverged: Vec<DivergenceReport>,
    /// Present when a signal stopped the run before its end.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub interrupted: Option<Interrupted>,
}

/// What a fleet run produced.
#[derive(Clone, Debug)]
pub struct FleetOutcome {
    /// `fleet.json`'s content.
    pub report: FleetReport,
    /// Each vehicle's summary, in the fleet's order.
    pub summaries: Vec<Summary>,
}

/// Where one vehicle's rows go: its telemetry file, or nowhere (a fleet run that keeps no
/// telemetry, such as a sweep's run without it).
struct Sink(Option<TelemetryFile>);

impl Sink {
    /// Writes `row` to the file, if there is one.
    fn write(&mut self, row: &Row) -> std::io::Result<()> {
        match &mut self.0 {
            Some(file) => file.csv.write(row),
            None => Ok(()),
        }
    }

    /// `source` as an [`OutputError`] about the file (there is none without a file); called
    /// only when writing failed, so that a step copies no path.
    fn error(&self, source: std::io::Error) -> OutputError {
        io_error(self.0.as_ref().map_or(Path::new(""), |f| &f.csv_path))(source)
    }
}

/// The folder of member `name`'s files, relative to the output folder.
fn folder(name: &str) -> String {
    format!("vehicles/{name}")
}

/// Runs a fleet and writes `out_dir/fleet.json` and, for each vehicle,
/// `out_dir/vehicles/<name>/telemetry.csv` and `summary.json` (its `vehicle` is the member's
/// name). Stops before the next step once `stop` is set.
pub fn run_fleet_to_dir(
    fleet: LoadedFleet,
    out_dir: &Path,
    stop: &AtomicBool,
) -> Result<FleetOutcome, OutputError> {
    std::fs::create_dir_all(out_dir).map_err(io_error(out_dir))?;
    let report_path = out_dir.join("fleet.json");
    remove_old(&report_path)?;
    let mut out = Vec::with_capacity(fleet.members.len());
    for m in &fleet.members {
        let dir = out_dir.join(folder(&m.name));
        out.push(Sink(Some(TelemetryFile::create(&dir, &m.loaded)?)));
    }
    let outcome = run_fleet(fleet, &mut out, stop, &mut |_, _| {})?;
    for (sink, summary) in out.iter().zip(&outcome.summaries) {
        if let Some(file) = &sink.0 {
            write_json(&file.json_path, summary)?;
        }
    }
    write_json(&report_path, &outcome.report)?;
    Ok(outcome)
}

/// Runs a fleet keeping no telemetry: only the report and each vehicle's summary (as
/// [`run_fleet_to_dir`] returns them). Stops before the next step once `stop` is set.
pub fn run_fleet_with(fleet: LoadedFleet, stop: &AtomicBool) -> Result<FleetOutcome, OutputError> {
    run_fleet_observed(fleet, stop, &mut |_, _| {})
}

/// [`run_fleet_with`] that hands every row a file would record (`record.every`, the first and
/// the last) to `observe`, with the index of its vehicle in the fleet.
pub fn run_fleet_observed(
    fleet: LoadedFleet,
    stop: &AtomicBool,
    observe: &mut dyn FnMut(usize, &Row),
) -> Result<FleetOutcome, OutputError> {
    let mut out: Vec<Sink> = fleet.members.iter().map(|_| Sink(None)).collect();
    run_fleet(fleet, &mut out, stop, observe)
}

/// Runs a fleet ([`run_members`]), each vehicle's rows going to its sink in `out` (flushed at
/// the end) and to `observe`.
fn run_fleet(
    fleet: LoadedFleet,
    out: &mut [Sink],
    stop: &AtomicBool,
    observe: &mut dyn FnMut(usize, &Row),
) -> Result<FleetOutcome, OutputError> {
    let scenario_file = fleet.path.display().to_string();
    let mut on_row = |i: usize, r: &Row| {
        observe(i, r);
        out[i].write(r)
    };
    let ran = run_members(Simulation::fleet(fleet), &mut on_row, stop);
    let ran = ran.map_err(|(i, e)| out[i].error(e))?;
    let mut entries = Vec::with_capacity(out.len());
    for (i, sink) in out.iter_mut().enumerate() {
        if let Some(file) = &mut sink.0 {
            file.csv.flush().map_err(io_error(&file.csv_path))?;
        }
        let written = sink.0.is_some();
        let m = &ran.sim.members[i];
        entries.push(FleetEntry {
            name: m.name.clone(),
            vehicle: m.loaded.vehicle.spec.name.clone(),
            telemetry: written.then(|| format!("{}/telemetry.csv", folder(&m.name))),
            summary: written.then(|| format!("{}/summary.json", folder(&m.name))),
            steps: ran.steps[i],
            diverged: m.diverged.is_some(),
        });
    }
    let report = FleetReport {
        scenario: scenario_file,
        steps: ran.sim.step,
        duration: ran.sim.time(),
        vehicles: entries,
        diverged: ran
            .sim
            .members
            .iter()
            .filter_map(|m| m.diverged.clone())
            .collect(),
        interrupted: ran.interrupted,
    };
    Ok(FleetOutcome {
        report,
        summaries: ran.summaries,
    })
}

//! Many vehicles in one world: a scenario's `fleet` (vehicles one by one, grids, random spreads
//! from a seed) loaded and checked (names unique, no two hulls overlapping at the start),
//! stepped together in one Bevy app, where they collide with each other and the seabed through
//! Rapier, and recorded one folder per vehicle:
//!
//! ```text
//! OUT/fleet.json                      every vehicle, its files, the divergences
//! OUT/vehicles/<name>/telemetry.csv   the same columns as a one-vehicle run
//! OUT/vehicles/<name>/summary.json    the same figures as a one-vehicle run
//! ```
//!
//! A vehicle that diverges is stopped (its body taken out of the world, its telemetry ending
//! with its last good row, its summary saying why); the others run on to the end, and the CLI
//! then exits with 3.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use bevy::prelude::*;
use bevy_hydrodynamics::files::{self, FileError};
use bevy_hydrodynamics::frames::{attitude_to_bevy, ned_to_bevy};
use bevy_hydrodynamics::model::SpecError;
use bevy_hydrodynamics::model::sensors::noise::SplitMix64;
use bevy_hydrodynamics::prelude::*;
use bevy_hydrodynamics::spawn::hull_collider;
use bevy_rapier3d::parry::bounding_volume::BoundingVolume;
use bevy_rapier3d::parry::math::Pose;
use serde::Serialize;

use crate::app::{after_removals, step_fixed};
use crate::record::{DivergenceReport, Interrupted, Row, Summary};
use crate::run::{
    Cursors, OutputError, TelemetryFile, Track, apply_inputs, clamped_channels, divergence_report,
    io_error, remove_old, scenario_app, spawn_vehicle, vehicle_row, write_json,
};
pub use crate::scenario::{FleetSpec, GridSpec, MAX_VEHICLES, MemberSpec, SpreadSpec};
use crate::scenario::{
    InitialSpec, LoadedScenario, Scenario, VehicleCache, bad, parse_scenario, resolve,
    split_overrides,
};

/// The grid (rows, columns) of the benchmarks' fleet of `n` vehicles (`benches/fleet.rs`,
/// `examples/fleet_steps.rs`): 1 × 1, 10 × 10 for 100, and 25 × 40 (1000) for any other `n`.
pub fn bench_grid_shape(n: usize) -> (u32, u32) {
    match n {
        1 => (1, 1),
        100 => (10, 10),
        _ => (25, 40),
    }
}

/// The overrides that make `assets/scenarios/remus_fleet.ron` the fleet of the benchmarks
/// (`benches/fleet.rs`, `examples/fleet_steps.rs`): `rows` × `columns` REMUS 20 m apart, all
/// turning the same circle, so that they never touch (the scenario's pair left out), run long.
pub fn bench_grid_overrides(rows: u32, columns: u32) -> Vec<String> {
    vec![
        "fleet.vehicles=[]".to_string(),
        format!("fleet.grids[0].count=[{rows},{columns}]"),
        "fleet.grids[0].spacing=[20.0,20.0]".to_string(),
        "duration=100000".to_string(),
    ]
}

/// A member of a fleet before its vehicle is loaded.
struct Planned {
    name: String,
    /// Where the file gives it (`fleet.vehicles[2]`, `fleet.grids[0].each`).
    at: String,
    /// The field that places it (`fleet.vehicles[2].initial.position`, `fleet.grids[0].spacing`).
    placed_by: String,
    spec: MemberSpec,
}

impl Planned {
    /// A vehicle of the pattern at `field` (`fleet.grids[0]`): `each` named `{name}_{index}`,
    /// starting at `initial`, placed by the pattern's field `placed_by`.
    fn of_pattern(
        each: &MemberSpec,
        field: &str,
        index: String,
        placed_by: &str,
        initial: InitialSpec,
    ) -> Self {
        Self {
            name: format!("{}_{index}", each.name),
            at: format!("{field}.each"),
            placed_by: format!("{field}.{placed_by}"),
            spec: MemberSpec {
                initial: Some(initial),
                ..each.clone()
            },
        }
    }
}

/// Checks that `values` are finite, naming `field`.
fn finite(field: &str, values: &[f64]) -> Result<(), SpecError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(bad(
            &format!("{field}[{i}]"),
            format!("{} is not a finite number", values[i]),
        )),
        None => Ok(()),
    }
}

impl FleetSpec {
    /// Every vehicle of the fleet, patterns expanded, in file order: `vehicles`, then `grids`,
    /// then `spreads`.
    fn expand(&self, base: &Scenario) -> Result<Vec<Planned>, SpecError> {
        let initial = |m: &MemberSpec| m.initial.clone().unwrap_or_else(|| base.initial.clone());
        let mut total = self.vehicles.len() as u64;
        for g in &self.grids {
            total += g.count.0 as u64 * g.count.1 as u64;
        }
        for s in &self.spreads {
            total += s.count as u64;
        }
        if total == 0 || total > MAX_VEHICLES as u64 {
            return Err(bad(
                "fleet",
                format!(
                    "{total} vehicles: a fleet holds from 1 to {MAX_VEHICLES} (in `vehicles`, `grids` and `spreads`)"
                ),
            ));
        }
        let mut out = Vec::new();
        for (i, m) in self.vehicles.iter().enumerate() {
            out.push(Planned {
                name: m.name.clone(),
                at: format!("fleet.vehicles[{i}]"),
                placed_by: format!("fleet.vehicles[{i}].initial.position"),
                spec: MemberSpec {
                    initial: Some(initial(m)),
                    ..m.clone()
                },
            });
        }
        for (k, g) in self.grids.iter().enumerate() {
            let field = format!("fleet.grids[{k}]");
            finite(&format!("{field}.spacing"), &[g.spacing.0, g.spacing.1])?;
            let first = initial(&g.each);
            for i in 0..g.count.0 {
                for j in 0..g.count.1 {
                    let mut init = first.clone();
                    init.position[0] += i as f64 * g.spacing.0;
                    init.position[1] += j as f64 * g.spacing.1;
                    out.push(Planned::of_pattern(
                        &g.each,
                        &field,
                        format!("{i}_{j}"),
                        "spacing",
                        init,
                    ));
                }
            }
        }
        for (k, s) in self.spreads.iter().enumerate() {
            let field = format!("fleet.spreads[{k}]");
            finite(&format!("{field}.min"), &s.min)?;
            finite(&format!("{field}.max"), &s.max)?;
            if let Some(i) = (0..3).find(|&i| s.min[i] > s.max[i]) {
                return Err(bad(
                    &format!("{field}.max[{i}]"),
                    format!("{} m is below min[{i}] = {} m", s.max[i], s.min[i]),
                ));
            }
            if let Some((lo, hi)) = s.yaw {
                finite(&format!("{field}.yaw"), &[lo, hi])?;
            }
            let mut rng = SplitMix64::new(s.seed);
            let first = initial(&s.each);
            for n in 0..s.count {
                let mut init = first.clone();
                for i in 0..3 {
                    init.position[i] = s.min[i] + rng.uniform() * (s.max[i] - s.min[i]);
                }
                if let Some((lo, hi)) = s.yaw {
                    init.attitude[2] = lo + rng.uniform() * (hi - lo);
                }
                out.push(Planned::of_pattern(
                    &s.each,
                    &field,
                    n.to_string(),
                    "seed",
                    init,
                ));
            }
        }
        check_names(&out)?;
        Ok(out)
    }
}

/// Names are valid folder names and unique.
fn check_names(planned: &[Planned]) -> Result<(), SpecError> {
    let mut seen: BTreeMap<&str, &str> = BTreeMap::new();
    for p in planned {
        let ok = !p.name.is_empty()
            && p.name.len() <= 100
            && !p.name.starts_with('.')
            && p.name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c));
        if !ok {
            return Err(bad(
                &format!("{}.name", p.at),
                format!(
                    "`{}`: a vehicle's name is 1 to 100 letters, digits, `_`, `-` or `.` (not first); it names its output folder",
                    p.name.escape_debug()
                ),
            ));
        }
        if let Some(first) = seen.insert(&p.name, &p.at) {
            return Err(bad(
                &format!("{}.name", p.at),
                format!(
                    "`{}` is already the name of a vehicle (at {first}): vehicle names must be unique",
                    p.name
                ),
            ));
        }
    }
    Ok(())
}

/// A member's scenario: the fleet's scenario with what the member gives over it.
fn member_scenario(base: &Scenario, m: &MemberSpec) -> Scenario {
    let mut s = base.clone();
    if let Some(v) = &m.vehicle {
        s.vehicle = v.clone();
    }
    s.vehicle_overrides
        .extend(m.vehicle_overrides.iter().cloned());
    if let Some(i) = &m.initial {
        s.initial = i.clone();
    }
    if let Some(i) = &m.inputs {
        s.inputs = i.clone();
    }
    if let Some(a) = &m.autopilot {
        s.autopilot = Some(a.clone());
    }
    s
}

/// One vehicle of a loaded fleet.
#[derive(Clone, Debug)]
pub struct LoadedMember {
    /// Its name in the fleet.
    pub name: String,
    /// Its scenario, resolved (the fleet's with the member's changes; no `fleet`).
    pub loaded: LoadedScenario,
}

/// A fleet scenario, loaded and checked.
#[derive(Clone, Debug)]
pub struct LoadedFleet {
    /// The scenario file.
    pub path: PathBuf,
    /// What it says (after overrides), `fleet` taken out.
    pub scenario: Scenario,
    /// The vehicles, in file order.
    pub members: Vec<LoadedMember>,
}

/// A scenario of one vehicle or of a fleet.
#[derive(Clone, Debug)]
pub enum Loaded {
    /// No `fleet`: one vehicle.
    One(Box<LoadedScenario>),
    /// A `fleet`.
    Fleet(Box<LoadedFleet>),
}

/// Loads a scenario of one vehicle ([`crate::scenario::load`]) or of a fleet. `overrides`
/// as there: a path starting with `vehicle.` goes to every vehicle's file.
pub fn load_any(path: &Path, overrides: &[String]) -> Result<Loaded, FileError> {
    let text = files::read_text(path)?;
    let (for_vehicle, for_scenario) = split_overrides(overrides);
    let mut scenario = parse_scenario(path, &text, &for_scenario)?;
    let invalid = |e| FileError::invalid(path, &text, e);
    scenario.validate().map_err(invalid)?;
    let mut cache = VehicleCache::new();
    let Some(fleet) = scenario.fleet.take() else {
        let one = resolve(path, &text, scenario, &for_vehicle, &mut cache, &|e| e)?;
        return Ok(Loaded::One(Box::new(one)));
    };
    let planned = fleet.expand(&scenario).map_err(invalid)?;
    let mut members = Vec::with_capacity(planned.len());
    for p in &planned {
        let own = |e: SpecError| {
            let field = if ["initial", "inputs", "autopilot"]
                .iter()
                .any(|f| e.field.starts_with(f))
            {
                format!("{}.{}", p.at, e.field)
            } else {
                e.field
            };
            SpecError {
                field,
                message: format!("vehicle `{}`: {}", p.name, e.message),
            }
        };
        let s = member_scenario(&scenario, &p.spec);
        s.validate().map_err(|e| invalid(own(e)))?;
        let loaded = resolve(path, &text, s, &for_vehicle, &mut cache, &own)?;
        members.push(LoadedMember {
            name: p.name.clone(),
            loaded,
        });
    }
    if let Some((a, b)) = first_overlap(&members) {
        let at = |m: &LoadedMember| {
            let [n, e, d] = m.loaded.scenario.initial.position;
            format!("`{}` at ({n}, {e}, {d}) m", m.name)
        };
        return Err(invalid(bad(
            &planned[b].placed_by,
            format!(
                "vehicle {} starts inside vehicle {}: their hulls overlap at t = 0; place them apart",
                at(&members[b]),
                at(&members[a])
            ),
        )));
    }
    Ok(Loaded::Fleet(Box::new(LoadedFleet {
        path: path.to_path_buf(),
        scenario,
        members,
    })))
}

/// The first two members (a before b in the fleet) whose hull colliders overlap at their
/// initial poses, if any: a sweep along north over their bounding boxes, then Parry's exact
/// test.
fn first_overlap(members: &[LoadedMember]) -> Option<(usize, usize)> {
    let placed: Vec<_> = members
        .iter()
        .map(|m| {
            let init = m.loaded.scenario.initial_state();
            let pose = Pose::from_parts(
                ned_to_bevy(&init.position),
                attitude_to_bevy(&init.attitude),
            );
            let collider = hull_collider(&m.loaded.vehicle);
            let aabb = collider.raw.compute_aabb(&pose);
            (collider, pose, aabb)
        })
        .collect();
    let mut order: Vec<usize> = (0..placed.len()).collect();
    order.sort_by(|&a, &b| placed[a].2.mins.x.total_cmp(&placed[b].2.mins.x));
    let mut active: Vec<usize> = Vec::new();
    let mut found: Option<(usize, usize)> = None;
    for &k in &order {
        let (ck, pk, bk) = &placed[k];
        active.retain(|&a| placed[a].2.maxs.x >= bk.mins.x);
        for &a in &active {
            let (ca, pa, ba) = &placed[a];
            let touching = ba.intersects(bk)
                && bevy_rapier3d::parry::query::intersection_test(pa, &*ca.raw, pk, &*ck.raw)
                    .unwrap_or(true);
            let pair = (a.min(k), a.max(k));
            if touching && found.is_none_or(|f| (pair.1, pair.0) < (f.1, f.0)) {
                found = Some(pair);
            }
        }
        active.push(k);
    }
    found
}

/// One vehicle of a running fleet.
pub struct FleetMember {
    /// Its name.
    pub name: String,
    /// Its entity (despawned once it diverged).
    pub entity: Entity,
    /// Its scenario.
    pub loaded: LoadedScenario,
    /// Where its schedules stand.
    cursors: Cursors,
    /// Why it was stopped, if it was.
    pub diverged: Option<DivergenceReport>,
}

/// A fleet's app, ready to step: every vehicle in one world.
pub struct FleetSimulation {
    /// The Bevy app.
    pub app: App,
    /// The vehicles, in the fleet's order.
    pub members: Vec<FleetMember>,
    /// Steps run so far.
    pub step: u64,
    /// The fleet's scenario.
    pub scenario: Scenario,
}

impl FleetSimulation {
    /// Builds the app, spawns every vehicle (in the fleet's order) and the seabed, and runs
    /// start-up (no step yet).
    pub fn new(fleet: LoadedFleet) -> Self {
        let plugins = HydroPlugins::default().build();
        let (app, members) = scenario_app(&fleet.scenario, plugins, |world| {
            fleet
                .members
                .into_iter()
                .map(|m| FleetMember {
                    entity: spawn_vehicle(world, &m.loaded),
                    name: m.name,
                    loaded: m.loaded,
                    cursors: Cursors::default(),
                    diverged: None,
                })
                .collect()
        });
        Self {
            app,
            members,
            step: 0,
            scenario: fleet.scenario,
        }
    }

    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.step as f64 * self.scenario.dt
    }

    /// Member `i`'s telemetry row now.
    pub fn row(&self, i: usize) -> Row {
        let m = &self.members[i];
        vehicle_row(self.app.world(), m.entity, &m.loaded, self.time())
    }

    /// Sets every running vehicle's scheduled inputs and runs one fixed step for all.
    pub fn step(&mut self) {
        self.step_with(|_, _| {});
    }

    /// [`Self::step`] with each running member's scheduled commands changed by
    /// `change(i, commands)` first (one per channel of member `i`, in its vehicle's channel
    /// order; an engaged autopilot still overrides the channels it flies).
    pub fn step_with(&mut self, mut change: impl FnMut(usize, &mut [f64])) {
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
    }

    /// Why member `i` counts as diverged after the last step, as the plugin found it (it
    /// then no longer drives the vehicle), if it does.
    pub fn plugin_divergence(&self, i: usize) -> Option<DivergenceReport> {
        let m = &self.members[i];
        let d = self.app.world().get::<Diverged>(m.entity)?;
        Some(divergence_report(
            &m.name,
            d.step,
            self.scenario.dt,
            d.reason.clone(),
        ))
    }

    /// Stops member `i`: its body leaves the world (call [`after_removals`] before the next
    /// step), `report` says why.
    pub fn stop(&mut self, i: usize, report: DivergenceReport) {
        let m = &mut self.members[i];
        self.app.world_mut().despawn(m.entity);
        m.diverged = Some(report);
    }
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

/// After a fleet step: each running vehicle's divergence (as the plugin found it: at the step's
/// start and end, or past the limits after Rapier's step), or else its state counted into its
/// summary and recorded if due.
/// Returns the vehicles to stop, in the fleet's order. (Taking the vehicles on both cores,
/// with rayon or Bevy's compute pool, made a run of 1000 no faster.)
fn record_step(
    sim: &FleetSimulation,
    tracks: &mut [Track],
    out: &mut [Sink],
    steps: &mut [u64],
    observe: &mut dyn FnMut(usize, &Row),
) -> Result<Vec<Option<DivergenceReport>>, OutputError> {
    let mut reports = vec![None; sim.members.len()];
    for (i, m) in sim.members.iter().enumerate() {
        if m.diverged.is_some() {
            continue;
        }
        steps[i] = sim.step;
        reports[i] = match sim.plugin_divergence(i) {
            Some(r) => Some(r),
            None => {
                let clamped = clamped_channels(sim.app.world(), m.entity);
                let sink = &mut out[i];
                let mut write = |r: &Row| {
                    observe(i, r);
                    sink.write(r)
                };
                tracks[i]
                    .after_step(sim.step, sim.row(i), &clamped, &m.loaded, &mut write)
                    .map_err(|e| sink.error(e))?;
                None
            }
        };
    }
    Ok(reports)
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

/// Runs a fleet, each vehicle's rows going to its sink in `out` (flushed at the end).
fn run_fleet(
    fleet: LoadedFleet,
    out: &mut [Sink],
    stop: &AtomicBool,
    observe: &mut dyn FnMut(usize, &Row),
) -> Result<FleetOutcome, OutputError> {
    let scenario_file = fleet.path.display().to_string();
    let total = fleet.scenario.steps();
    let mut sim = FleetSimulation::new(fleet);
    let n = sim.members.len();
    let mut tracks = Vec::with_capacity(n);
    for (i, sink) in out.iter_mut().enumerate() {
        let mut write = |r: &Row| {
            observe(i, r);
            sink.write(r)
        };
        let track = Track::start(&sim.members[i].loaded, sim.row(i), &mut write);
        tracks.push(track.map_err(|e| sink.error(e))?);
    }
    let mut steps = vec![0; n];
    let mut interrupted = None;
    while sim.step < total {
        if stop.load(Ordering::Relaxed) {
            let (step, t) = (sim.step, sim.time());
            for i in (0..n).filter(|&i| sim.members[i].diverged.is_none()) {
                let sink = &mut out[i];
                let mut write = |r: &Row| {
                    observe(i, r);
                    sink.write(r)
                };
                tracks[i]
                    .interrupt(step, t, &mut write)
                    .map_err(|e| sink.error(e))?;
            }
            interrupted = Some(Interrupted { step, t });
            break;
        }
        sim.step();
        let reports = record_step(&sim, &mut tracks, out, &mut steps, observe)?;
        let mut removed = false;
        for (i, report) in reports.into_iter().enumerate() {
            if let Some(r) = report {
                sim.stop(i, r);
                removed = true;
            }
        }
        if removed {
            after_removals(&mut sim.app);
        }
    }
    let mut summaries = Vec::with_capacity(n);
    let mut entries = Vec::with_capacity(n);
    for (i, sink) in out.iter_mut().enumerate() {
        if let Some(file) = &mut sink.0 {
            file.csv.flush().map_err(io_error(&file.csv_path))?;
        }
        let written = sink.0.is_some();
        let m = &sim.members[i];
        let summary = tracks[i]
            .summary
            .finish(&m.name, steps[i], m.diverged.clone());
        entries.push(FleetEntry {
            name: m.name.clone(),
            vehicle: m.loaded.vehicle.spec.name.clone(),
            telemetry: written.then(|| format!("{}/telemetry.csv", folder(&m.name))),
            summary: written.then(|| format!("{}/summary.json", folder(&m.name))),
            steps: steps[i],
            diverged: m.diverged.is_some(),
        });
        summaries.push(summary);
    }
    let report = FleetReport {
        scenario: scenario_file,
        steps: sim.step,
        duration: sim.time(),
        vehicles: entries,
        diverged: sim
            .members
            .iter()
            .filter_map(|m| m.diverged.clone())
            .collect(),
        interrupted,
    };
    Ok(FleetOutcome { report, summaries })
}

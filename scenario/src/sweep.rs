//! Parameter sweeps: a base scenario, axes over any `--set` path (lists, ranges, seeded random
//! draws), combined as a grid or zipped, run in parallel on every core (rayon), calling back as
//! each run ends (the command line draws a progress bar). Each run's result is written to
//! `DIR/runs/NNNNNN/result.json` (through a temporary file and a rename, so a killed sweep leaves only whole results) and the table of
//! every run, `DIR/results.csv`, is built from them in run order: the same bytes whatever the
//! number of threads. A sweep run again skips the runs whose result is there with the same
//! overrides (resumable). A run that fails to load or diverges is a row with its reason.
//!
//! The base scenario may hold a fleet ([`crate::fleet`]): each run is then the whole fleet in one
//! world, and the table has one row per vehicle of each run (the summary's `vehicle` column
//! names it), each with that vehicle's status and figures.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use bevy_hydrodynamics::model::sensors::SplitMix64;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::atomic::write_bytes_atomically;
use crate::fleet::{self, Loaded, LoadedFleet};
use crate::record::Summary;
use crate::run::{FleetOutcome, run_fleet_to_dir, run_fleet_with, run_to_dir, run_with};

/// The most runs one sweep may hold.
pub const MAX_RUNS: usize = 1_000_000;

/// A sweep file: `Sweep(scenario: "…", axes: [(path: "…", values: List([…]))])`.
#[derive(Deserialize, Serialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields, rename = "Sweep")]
pub struct SweepSpec {
    /// The base scenario, relative to the sweep file's folder.
    pub scenario: String,
    /// Overrides applied to every run first (`PATH=VALUE`, as `--set`).
    #[serde(default)]
    pub set: Vec<String>,
    /// The swept parameters.
    pub axes: Vec<Axis>,
    /// How the axes combine (default: every combination).
    #[serde(default)]
    pub combine: Combine,
    /// Whether each run writes its `telemetry.csv` and `summary.json` beside its result.
    #[serde(default)]
    pub telemetry: bool,
}

/// One swept parameter: a `--set` path (`inputs[0].commands.rudder`,
/// `vehicle.buoyancy.force`) and its values.
#[derive(Deserialize, Serialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// The path, as `--set` takes it.
    pub path: String,
    /// Its values.
    pub values: Values,
}

/// The values of an axis.
#[derive(Deserialize, Serialize, Clone, Debug, PartialEq)]
pub enum Values {
    /// These numbers.
    List(Vec<f64>),
    /// `count` numbers evenly spaced from `from` to `to`, both included.
    Range {
        /// First value.
        from: f64,
        /// Last value.
        to: f64,
        /// How many (≥ 1; 1 gives `from`).
        count: usize,
    },
    /// `count` draws, uniform in [min, max), from SplitMix64 seeded with `seed`.
    Random {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
        /// How many.
        count: usize,
        /// The generator's seed.
        seed: u64,
    },
    /// These override values as written (any RON value: `"(0, 0, 1)"`, `"Some(2.0)"`).
    Text(Vec<String>),
}

/// How a sweep's axes combine into runs.
#[derive(Deserialize, Serialize, Clone, Copy, Debug, PartialEq, Default)]
pub enum Combine {
    /// Every combination (the last axis varies fastest).
    #[default]
    Grid,
    /// The k-th value of every axis together (all axes as long).
    Zip,
}

/// Why a sweep cannot start.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The sweep file cannot be read.
    #[error("{path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The sweep file is not a valid sweep.
    #[error("{path}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong (with the field, and the line where known).
        message: String,
    },
    /// The output cannot be written.
    #[error("cannot write {path}: {source}")]
    Output {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// One run of a sweep and what came of it (`runs/NNNNNN/result.json`).
#[derive(Deserialize, Serialize, Clone, Debug, PartialEq)]
pub struct RunResult {
    /// Index in the sweep (from 0).
    pub run: usize,
    /// Each axis's value, as passed to `--set`.
    pub parameters: Vec<String>,
    /// Every override the run was loaded with (the sweep's `set`, then the axes).
    pub overrides: Vec<String>,
    /// `ok`, `diverged`, `bad input` or `output error`.
    pub status: String,
    /// Why, when not `ok`.
    pub reason: Option<String>,
    /// The run's summary (also for a diverged run: up to the divergence); none for a fleet,
    /// whose summaries are its `vehicles`'.
    pub summary: Option<Value>,
    /// A fleet's vehicles, in the fleet's order (absent for a scenario of one vehicle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicles: Option<Vec<VehicleResult>>,
}

/// What came of one vehicle of a fleet run.
#[derive(Deserialize, Serialize, Clone, Debug, PartialEq)]
pub struct VehicleResult {
    /// Its name in the fleet.
    pub name: String,
    /// `ok` or `diverged`.
    pub status: String,
    /// Why, when not `ok`.
    pub reason: Option<String>,
    /// Its summary (up to its divergence).
    pub summary: Option<Value>,
}

impl VehicleResult {
    /// The result of the vehicle whose summary is `s`.
    fn of(s: &Summary) -> Self {
        let (status, reason) = status_of(s);
        Self {
            name: s.vehicle.clone(),
            status,
            reason,
            summary: serde_json::to_value(s).ok(),
        }
    }
}

/// A run's status and reason from its summary: `ok`, or `diverged` with where and why.
fn status_of(s: &Summary) -> (String, Option<String>) {
    match &s.diverged {
        Some(d) => (
            "diverged".into(),
            Some(format!("step {} (t = {} s): {}", d.step, d.t, d.reason)),
        ),
        None => ("ok".into(), None),
    }
}

impl Values {
    /// The values as override text, each f64 in its shortest round-trip form.
    fn texts(&self) -> Vec<String> {
        let num = |v: f64| v.to_string();
        match self {
            Values::List(v) => v.iter().copied().map(num).collect(),
            Values::Range { from, to, count } => (0..*count)
                .map(|k| match count {
                    1 => *from,
                    n => from + (to - from) * k as f64 / (n - 1) as f64,
                })
                .map(num)
                .collect(),
            Values::Random {
                min,
                max,
                count,
                seed,
            } => {
                let mut rng = SplitMix64::new(*seed);
                (0..*count)
                    .map(|_| {
                        min + (max - min) * (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
                    })
                    .map(num)
                    .collect()
            }
            Values::Text(v) => v.clone(),
        }
    }

    /// What is wrong with these values, if anything.
    fn check(&self) -> Option<String> {
        let finite = |xs: &[f64]| xs.iter().all(|x| x.is_finite());
        match self {
            Values::List(v) if v.is_empty() => Some("the list is empty".into()),
            Values::Text(v) if v.is_empty() => Some("the list is empty".into()),
            Values::List(v) if !finite(v) => Some(format!("{v:?}: every value must be finite")),
            Values::Range { count: 0, .. } | Values::Random { count: 0, .. } => {
                Some("count must be at least 1".into())
            }
            Values::Range { from, to, .. } if !finite(&[*from, *to]) => {
                Some("from and to must be finite".into())
            }
            Values::Random { min, max, .. } if !(finite(&[*min, *max]) && min <= max) => {
                Some(format!("({min}, {max}): need finite bounds with min ≤ max"))
            }
            _ => None,
        }
    }
}

/// A loaded sweep: its file, spec, base scenario and the runs' axis values.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The sweep file.
    pub path: PathBuf,
    /// What it says.
    pub spec: SweepSpec,
    /// The base scenario's path.
    pub scenario: PathBuf,
    /// Each run's axis values (override text), in run order.
    pub runs: Vec<Vec<String>>,
}

impl Sweep {
    /// Reads, checks and expands a sweep file; each axis's path is tried on the base scenario
    /// with its first value, so a path that does not exist stops the sweep before any run.
    pub fn load(path: &Path) -> Result<Self, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|source| SweepError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let invalid = |message: String| SweepError::Invalid {
            path: path.to_path_buf(),
            message,
        };
        let spec: SweepSpec = ron::from_str(&text)
            .map_err(|e| invalid(format!("line {}: {}", e.span.start.line, e.code)))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let scenario = dir.join(&spec.scenario);
        let runs = expand(&spec).map_err(invalid)?;
        for (i, axis) in spec.axes.iter().enumerate() {
            let mut o = spec.set.clone();
            o.push(format!("{}={}", axis.path, runs[0][i]));
            fleet::load_any(&scenario, &o)
                .map_err(|e| invalid(format!("field `axes[{i}].path`: {e}")))?;
        }
        Ok(Self {
            path: path.to_path_buf(),
            spec,
            scenario,
            runs,
        })
    }

    /// The overrides of run `k`: the sweep's `set`, then each axis's value.
    pub fn overrides(&self, k: usize) -> Vec<String> {
        let mut o = self.spec.set.clone();
        for (axis, v) in self.spec.axes.iter().zip(&self.runs[k]) {
            o.push(format!("{}={v}", axis.path));
        }
        o
    }
}

/// The runs' axis values, or what is wrong with the axes (naming the field).
fn expand(spec: &SweepSpec) -> Result<Vec<Vec<String>>, String> {
    if spec.axes.is_empty() {
        return Err("field `axes`: a sweep needs at least one axis".into());
    }
    let mut columns = Vec::new();
    for (i, axis) in spec.axes.iter().enumerate() {
        if let Some(why) = axis.values.check() {
            return Err(format!("field `axes[{i}].values`: {why}"));
        }
        columns.push(axis.values.texts());
    }
    let lens: Vec<usize> = columns.iter().map(Vec::len).collect();
    let total = match spec.combine {
        Combine::Grid => lens.iter().try_fold(1usize, |a, n| a.checked_mul(*n)),
        Combine::Zip if lens.iter().all(|n| *n == lens[0]) => Some(lens[0]),
        Combine::Zip => {
            return Err(format!(
                "field `combine`: Zip needs axes of one length; they have {lens:?} values"
            ));
        }
    };
    match total {
        Some(n) if n <= MAX_RUNS => Ok((0..n).map(|k| pick(&columns, spec.combine, k)).collect()),
        _ => Err(format!(
            "field `axes`: {lens:?} values make more than {MAX_RUNS} runs"
        )),
    }
}

/// Run `k`'s value of each axis.
fn pick(columns: &[Vec<String>], combine: Combine, k: usize) -> Vec<String> {
    match combine {
        Combine::Zip => columns.iter().map(|c| c[k].clone()).collect(),
        Combine::Grid => {
            let mut rest = k;
            let mut out: Vec<String> = columns
                .iter()
                .rev()
                .map(|c| {
                    let v = c[rest % c.len()].clone();
                    rest /= c.len();
                    v
                })
                .collect();
            out.reverse();
            out
        }
    }
}

/// What a sweep did.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct SweepOutcome {
    /// Runs in the sweep.
    pub runs: usize,
    /// Runs skipped because their result was already there.
    pub skipped: usize,
    /// Runs that ended `ok`.
    pub ok: usize,
}

/// Runs the sweep into `out` on `threads` threads (0: every core), calling `done` as each run
/// ends (from the thread that ran it: a progress bar's tick); writes `out/results.csv`.
pub fn run_sweep(
    sweep: &Sweep,
    out: &Path,
    threads: usize,
    done: &(dyn Fn() + Sync),
) -> Result<SweepOutcome, SweepError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| SweepError::Output {
            path: path.clone(),
            source,
        }
    };
    std::fs::create_dir_all(out.join("runs")).map_err(io(out))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| io(out)(std::io::Error::other(e)))?;
    let results: Vec<(RunResult, bool)> = pool.install(|| {
        (0..sweep.runs.len())
            .into_par_iter()
            .map(|k| {
                let r = run_or_resume(sweep, out, k);
                done();
                r
            })
            .collect::<Result<_, _>>()
    })?;
    let table = results_csv(sweep, results.iter().map(|(r, _)| r));
    let path = out.join("results.csv");
    write_bytes_atomically(&path, table.as_bytes()).map_err(io(&path))?;
    Ok(SweepOutcome {
        runs: results.len(),
        skipped: results.iter().filter(|(_, skipped)| *skipped).count(),
        ok: results.iter().filter(|(r, _)| r.status == "ok").count(),
    })
}

/// Run `k`'s folder in the output folder `out`.
fn run_dir(out: &Path, k: usize) -> PathBuf {
    out.join("runs").join(format!("{k:06}"))
}

/// Run `k`'s result already written in `out`, if it has the overrides the sweep gives it now.
pub fn previous_result(sweep: &Sweep, out: &Path, k: usize) -> Option<RunResult> {
    let text = std::fs::read_to_string(run_dir(out, k).join("result.json")).ok()?;
    serde_json::from_str::<RunResult>(&text)
        .ok()
        .filter(|r| r.overrides == sweep.overrides(k))
}

/// Writes a run's result to `out/runs/NNNNNN/result.json` (atomically).
pub fn save_result(out: &Path, result: &RunResult) -> Result<(), SweepError> {
    let dir = run_dir(out, result.run);
    let path = dir.join("result.json");
    let output = |source| SweepError::Output {
        path: path.clone(),
        source,
    };
    std::fs::create_dir_all(&dir).map_err(output)?;
    let json = serde_json::to_string_pretty(result).map_err(|e| output(e.into()))?;
    write_bytes_atomically(&path, (json + "\n").as_bytes()).map_err(output)
}

/// Run `k`'s result: the one already written with the same overrides, or a fresh run's.
/// The flag says whether it was already there.
fn run_or_resume(sweep: &Sweep, out: &Path, k: usize) -> Result<(RunResult, bool), SweepError> {
    if let Some(r) = previous_result(sweep, out, k) {
        return Ok((r, true));
    }
    let result = run_one(sweep, &run_dir(out, k), k, sweep.overrides(k));
    save_result(out, &result)?;
    Ok((result, false))
}

/// Loads and runs run `k` of the sweep (its telemetry, when the sweep keeps it, into `dir`).
pub fn run_one(sweep: &Sweep, dir: &Path, k: usize, overrides: Vec<String>) -> RunResult {
    let mut result = RunResult {
        run: k,
        parameters: sweep.runs[k].clone(),
        overrides,
        status: "ok".into(),
        reason: None,
        summary: None,
        vehicles: None,
    };
    let loaded = match fleet::load_any(&sweep.scenario, &result.overrides) {
        Ok(Loaded::One(l)) => *l,
        Ok(Loaded::Fleet(f)) => return run_fleet_one(sweep, dir, *f, result),
        Err(e) => {
            result.status = "bad input".into();
            result.reason = Some(e.to_string());
            return result;
        }
    };
    let summary = if sweep.spec.telemetry {
        run_to_dir(loaded, dir)
            .map(|o| o.summary)
            .map_err(|e| e.to_string())
    } else {
        run_with(loaded, |_| Ok(())).map_err(|e| e.to_string())
    };
    match summary {
        Ok(s) => {
            (result.status, result.reason) = status_of(&s);
            result.summary = serde_json::to_value(&s).ok();
        }
        Err(e) => {
            result.status = "output error".into();
            result.reason = Some(e);
        }
    }
    result
}

/// Runs a fleet run of the sweep (its telemetry, when the sweep keeps it, into `dir` as
/// `hydro-headless run` writes a fleet's) into `result`: `diverged` when any vehicle
/// diverged, each vehicle's result in `vehicles`.
fn run_fleet_one(
    sweep: &Sweep,
    dir: &Path,
    fleet: LoadedFleet,
    mut result: RunResult,
) -> RunResult {
    let never = AtomicBool::new(false);
    let outcome: Result<FleetOutcome, _> = if sweep.spec.telemetry {
        run_fleet_to_dir(fleet, dir, &never)
    } else {
        run_fleet_with(fleet, &never)
    };
    match outcome {
        Ok(o) => {
            let vehicles: Vec<VehicleResult> = o.summaries.iter().map(VehicleResult::of).collect();
            let diverged: Vec<&str> = vehicles
                .iter()
                .filter(|v| v.status != "ok")
                .map(|v| v.name.as_str())
                .collect();
            if !diverged.is_empty() {
                result.status = "diverged".into();
                result.reason = Some(format!(
                    "{} of {} vehicles diverged: {}",
                    diverged.len(),
                    vehicles.len(),
                    diverged.join(", ")
                ));
            }
            result.vehicles = Some(vehicles);
        }
        Err(e) => {
            result.status = "output error".into();
            result.reason = Some(e.to_string());
        }
    }
    result
}

/// The summary's scalar fields, nested objects and arrays flattened to dotted names
/// (`cross_track.rms`, `setpoint_changes[0].rise_time`), in the summary's order.
fn flatten(prefix: &str, v: &Value, out: &mut Vec<(String, String)>) {
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                let name = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&name, x, out);
            }
        }
        Value::Array(xs) => {
            for (i, x) in xs.iter().enumerate() {
                flatten(&format!("{prefix}[{i}]"), x, out);
            }
        }
        Value::Null => out.push((prefix.to_string(), String::new())),
        Value::String(s) => out.push((prefix.to_string(), s.clone())),
        other => out.push((prefix.to_string(), other.to_string())),
    }
}

/// A CSV field, quoted when it holds a comma, a quote or a line break (RFC 4180).
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One line of the results table: a run, or one vehicle of a fleet run.
struct Line<'a> {
    run: &'a RunResult,
    status: &'a str,
    reason: Option<&'a str>,
    fields: Vec<(String, String)>,
}

impl<'a> Line<'a> {
    fn new(
        run: &'a RunResult,
        status: &'a str,
        reason: Option<&'a str>,
        summary: Option<&Value>,
    ) -> Self {
        let mut fields = Vec::new();
        if let Some(Value::Object(s)) = summary {
            // the divergence is in `status` and `reason` already
            let mut s = s.clone();
            s.remove("diverged");
            flatten("", &Value::Object(s), &mut fields);
        }
        Self {
            run,
            status,
            reason,
            fields,
        }
    }

    /// A run's lines: one, or one per vehicle of a fleet run (its own status and summary).
    fn of(r: &'a RunResult) -> Vec<Self> {
        match &r.vehicles {
            Some(vehicles) if !vehicles.is_empty() => vehicles
                .iter()
                .map(|v| Line::new(r, &v.status, v.reason.as_deref(), v.summary.as_ref()))
                .collect(),
            _ => vec![Line::new(
                r,
                &r.status,
                r.reason.as_deref(),
                r.summary.as_ref(),
            )],
        }
    }
}

/// The results table: `run`, each axis's path, `status`, `reason`, then every summary field
/// any run has but `diverged` (in the order first met), empty where a run lacks it. A fleet
/// run gives one line per vehicle, in the fleet's order, with the vehicle's own status, reason
/// and summary (its `vehicle` field is the vehicle's name in the fleet).
pub fn results_csv<'a>(sweep: &Sweep, results: impl Iterator<Item = &'a RunResult>) -> String {
    let rows: Vec<Line> = results.flat_map(Line::of).collect();
    let mut names: Vec<String> = Vec::new();
    for line in &rows {
        for (name, _) in &line.fields {
            if !names.contains(name) {
                names.push(name.clone());
            }
        }
    }
    let mut header = vec!["run".to_string()];
    header.extend(sweep.spec.axes.iter().map(|a| a.path.clone()));
    header.extend(["status".to_string(), "reason".to_string()]);
    header.extend(names.iter().cloned());
    let mut lines = vec![
        header
            .iter()
            .map(|h| csv_field(h))
            .collect::<Vec<_>>()
            .join(","),
    ];
    for line in &rows {
        let mut cols = vec![line.run.run.to_string()];
        cols.extend(line.run.parameters.iter().cloned());
        cols.push(line.status.to_string());
        cols.push(line.reason.unwrap_or_default().to_string());
        for name in &names {
            let v = line
                .fields
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, v)| v.clone());
            cols.push(v.unwrap_or_default());
        }
        lines.push(
            cols.iter()
                .map(|c| csv_field(c))
                .collect::<Vec<_>>()
                .join(","),
        );
    }
    lines.join("\n") + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(axes: Vec<Axis>, combine: Combine) -> SweepSpec {
        SweepSpec {
            scenario: "s.ron".into(),
            set: vec![],
            axes,
            combine,
            telemetry: false,
        }
    }

    fn axis(path: &str, values: Values) -> Axis {
        Axis {
            path: path.into(),
            values,
        }
    }

    #[test]
    fn a_grid_varies_the_last_axis_fastest_and_zip_pairs() {
        let a = axis("a", Values::List(vec![1.0, 2.0]));
        let b = axis("b", Values::Text(vec!["x".into(), "y".into(), "z".into()]));
        let runs = expand(&spec(vec![a.clone(), b.clone()], Combine::Grid)).expect("grid");
        let flat: Vec<String> = runs.iter().map(|r| r.join(" ")).collect();
        assert_eq!(flat, ["1 x", "1 y", "1 z", "2 x", "2 y", "2 z"]);
        let e = expand(&spec(vec![a.clone(), b], Combine::Zip)).expect_err("unequal");
        assert!(e.contains("combine") && e.contains("[2, 3]"), "{e}");
        let c = axis(
            "c",
            Values::Range {
                from: 0.0,
                to: 1.0,
                count: 2,
            },
        );
        let runs = expand(&spec(vec![a, c], Combine::Zip)).expect("zip");
        assert_eq!(runs, [vec!["1", "0"], vec!["2", "1"]]);
    }

    #[test]
    fn ranges_include_both_ends_and_random_draws_repeat_with_the_seed() {
        let r = Values::Range {
            from: 0.1,
            to: 0.5,
            count: 5,
        }
        .texts();
        assert_eq!(r.first().map(String::as_str), Some("0.1"));
        assert_eq!(r.last().map(String::as_str), Some("0.5"));
        let draw = |seed| {
            Values::Random {
                min: -1.0,
                max: 1.0,
                count: 100,
                seed,
            }
            .texts()
        };
        assert_eq!(draw(3), draw(3));
        assert_ne!(draw(3), draw(4));
        let xs: Vec<f64> = draw(3).iter().filter_map(|s| s.parse().ok()).collect();
        assert!(xs.iter().all(|x| (-1.0..1.0).contains(x)));
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        assert!(
            mean.abs() < 0.2,
            "mean of 100 uniform draws on [−1, 1): {mean}"
        );
    }

    #[test]
    fn empty_or_absurd_axes_are_refused_with_their_field() {
        for (values, says) in [
            (Values::List(vec![]), "empty"),
            (Values::List(vec![f64::NAN]), "finite"),
            (
                Values::Range {
                    from: 0.0,
                    to: 1.0,
                    count: 0,
                },
                "at least 1",
            ),
            (
                Values::Random {
                    min: 1.0,
                    max: 0.0,
                    count: 3,
                    seed: 0,
                },
                "min ≤ max",
            ),
        ] {
            let e = expand(&spec(vec![axis("a", values)], Combine::Grid)).expect_err("bad");
            assert!(e.contains("axes[0].values") && e.contains(says), "{e}");
        }
        assert!(
            expand(&spec(vec![], Combine::Grid))
                .expect_err("no axes")
                .contains("axes")
        );
        let big = Values::Range {
            from: 0.0,
            to: 1.0,
            count: 1001,
        };
        let three = vec![
            axis("a", big.clone()),
            axis("b", big.clone()),
            axis("c", big),
        ];
        assert!(
            expand(&spec(three, Combine::Grid))
                .expect_err("too many")
                .contains("more than")
        );
    }

    #[test]
    fn csv_fields_with_commas_or_quotes_are_quoted() {
        assert_eq!(csv_field("plain"), "plain");
        assert_eq!(csv_field("a, b"), "\"a, b\"");
        assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
    }
}

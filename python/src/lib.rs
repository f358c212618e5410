//! Python bindings of bevy_hydrodynamics: the module `bevy_hydro._hydro`.
//!
//! - `Simulator(scenario, overrides=[], controlled=None, engine="auto")`: a scenario as
//!   `hydro-headless` runs it (the same bits), stepped from Python with commands for the
//!   `controlled` channels (default: all), the other channels following the scenario's
//!   schedule; in the arena core where it serves the scenario, else in a Bevy world.
//! - `VectorSimulator(scenario, n, ...)`: `n` of them stepped in parallel on every core
//!   (rayon) with the GIL released, reading actions from and writing states into numpy arrays
//!   the caller owns (no per-step allocation).
//! - `FleetSimulator(scenario, overrides=[], controlled=None, engine="auto")`: a fleet
//!   scenario, every vehicle in one body of water (touching each other and the seabed: one
//!   basin of the arena core, or a Bevy world), stepped with each vehicle's commands, the GIL
//!   released.
//! - `TaskEnvs(env_id, scenario, num_envs, ...)`: a training task's sub-environments on one
//!   arena (no Bevy world), with their observations, rewards, randomisation and autoreset in
//!   Rust: what the gymnasium environments step.
//!
//! Bad input raises `ValueError` with the runner's message (file, field, line); a step of a
//! diverged simulation raises `DivergedError`. No panic crosses into Python: pyo3 turns one
//! into `PanicException`, and the code here validates shapes and values first.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use numpy::{
    PyArray1, PyReadonlyArray1, PyReadonlyArray2, PyReadwriteArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

mod core;
mod fleet;
mod policy;
mod tasks;

use hydro_scenario::check::{CheckError, Table, expectations, prepare, run_checks};
use hydro_scenario::sweep::{RunResult, Sweep, previous_result, results_csv, run_one, save_result};

use crate::core::{Core, EngineChoice, Holds, STATE_LEN};

pyo3::create_exception!(
    _hydro,
    DivergedError,
    PyRuntimeError,
    "The simulation diverged (non-finite state or a speed beyond the scenario's limits)."
);

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// One scenario stepped from Python.
#[pyclass(name = "Simulator", module = "bevy_hydro._hydro")]
struct Simulator {
    core: Core,
}

#[pymethods]
impl Simulator {
    #[new]
    #[pyo3(signature = (scenario, overrides = Vec::new(), controlled = None, engine = "auto"))]
    fn new(
        scenario: PathBuf,
        overrides: Vec<String>,
        controlled: Option<Vec<String>>,
        engine: &str,
    ) -> PyResult<Self> {
        let choice = EngineChoice::from_name(engine).map_err(value_error)?;
        let core = Core::load_on(Holds::One, choice, scenario, overrides, controlled)
            .map_err(value_error)?;
        Ok(Self { core })
    }

    /// What steps it: `"arena"` (the arena core, no Bevy world) or `"bevy"` (a Bevy world with
    /// Rapier: a scenario the arena does not serve, or `engine="bevy"`).
    #[getter]
    fn engine(&self) -> &'static str {
        self.core.engine_name()
    }

    /// Starts again from the scenario's initial state, with `overrides` added to the
    /// constructor's (domain randomisation: `["vehicle.buoyancy.force=301"]`).
    #[pyo3(signature = (overrides = Vec::new()))]
    fn reset(&mut self, overrides: Vec<String>) -> PyResult<()> {
        self.core.reset(&overrides).map_err(value_error)
    }

    /// Runs `repeat` fixed steps with these commands (one per controlled channel, in its
    /// unit, within its range), the GIL released. Raises `DivergedError` if the run diverges
    /// (and on every step after, until `reset`); returns False otherwise.
    #[pyo3(signature = (action, repeat = 1))]
    fn step(
        &mut self,
        py: Python<'_>,
        action: PyReadonlyArray1<'_, f64>,
        repeat: usize,
    ) -> PyResult<bool> {
        let action = action.as_slice().map_err(value_error)?.to_vec();
        self.core.check_action(&action).map_err(value_error)?;
        let core = &mut self.core;
        py.detach(move || core.step_alone(&action, repeat))
            .map(|()| false)
            .map_err(DivergedError::new_err)
    }

    /// η and ν now: (x, y, z, φ, θ, ψ, u, v, w, p, q, r) [m, rad, m/s, rad/s], earth NED and
    /// body FRD.
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let mut out = [0.0; STATE_LEN];
        self.core.state(0, &mut out);
        PyArray1::from_slice(py, &out)
    }

    /// The sensors' last readings, in the order of `sensor_columns` (NaN: none).
    fn sensors<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.core.sensors(0))
    }

    /// The controlled channels' names.
    #[getter]
    fn channels(&self) -> Vec<String> {
        self.core.channel_names()[0].clone()
    }

    /// Each controlled channel's lower limit, in its unit.
    #[getter]
    fn low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.core.limits().0)
    }

    /// Each controlled channel's upper limit, in its unit.
    #[getter]
    fn high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.core.limits().1)
    }

    /// The sensor readings' names.
    #[getter]
    fn sensor_columns(&self) -> Vec<String> {
        self.core.sensor_columns(0)
    }

    /// The fixed step \[s\].
    #[getter]
    fn dt(&self) -> f64 {
        self.core.dt()
    }

    /// Simulated time \[s\].
    #[getter]
    fn time(&self) -> f64 {
        self.core.time()
    }

    /// Why the run diverged, if it did.
    #[getter]
    fn diverged(&self) -> Option<String> {
        self.core.diverged_of(0)
    }
}

impl VectorSimulator {
    /// Simulation `index`, or a `ValueError` naming the range.
    fn core(&self, index: usize) -> PyResult<&Core> {
        let n = self.cores.len();
        self.cores
            .get(index)
            .ok_or_else(|| value_error(format!("index {index} out of range for {n} simulations")))
    }
}

/// Lower and upper limits of the controlled channels, as numpy arrays.
pub(crate) type Limits<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// `n` simulations of one scenario stepped in parallel.
#[pyclass(name = "VectorSimulator", module = "bevy_hydro._hydro")]
struct VectorSimulator {
    cores: Vec<Core>,
    pool: rayon::ThreadPool,
}

#[pymethods]
impl VectorSimulator {
    #[new]
    #[pyo3(signature = (
        scenario, n, overrides = Vec::new(), controlled = None, threads = 0, engine = "auto"
    ))]
    fn new(
        scenario: PathBuf,
        n: usize,
        overrides: Vec<String>,
        controlled: Option<Vec<String>>,
        threads: usize,
        engine: &str,
    ) -> PyResult<Self> {
        if n == 0 {
            return Err(value_error("n must be at least 1"));
        }
        let choice = EngineChoice::from_name(engine).map_err(value_error)?;
        let cores = (0..n)
            .map(|_| {
                let (path, over) = (scenario.clone(), overrides.clone());
                Core::load_on(Holds::One, choice, path, over, controlled.clone())
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(value_error)?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(Self { cores, pool })
    }

    /// Resets simulation `index` with `overrides` added to the constructor's.
    #[pyo3(signature = (index, overrides = Vec::new()))]
    fn reset(&mut self, index: usize, overrides: Vec<String>) -> PyResult<()> {
        self.core(index)?;
        let core = &mut self.cores[index];
        core.reset(&overrides).map_err(value_error)
    }

    /// Steps every simulation `repeat` times with its row of `actions` (n × channels), in
    /// parallel with the GIL released, and writes each state into its row of `states`
    /// (n × 12). A diverged simulation is not stepped; returns which have diverged.
    #[pyo3(signature = (actions, states, repeat = 1))]
    fn step(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArray2<'_, f64>,
        mut states: PyReadwriteArray2<'_, f64>,
        repeat: usize,
    ) -> PyResult<Vec<bool>> {
        let n = self.cores.len();
        let channels = self.cores[0].channel_names()[0].len();
        let shape = actions.shape().to_vec();
        if shape != [n, channels] {
            return Err(value_error(format!(
                "actions has shape {shape:?}; expected [{n}, {channels}] (simulations × channels)"
            )));
        }
        let out_shape = states.shape().to_vec();
        if out_shape != [n, STATE_LEN] {
            return Err(value_error(format!(
                "states has shape {out_shape:?}; expected [{n}, {STATE_LEN}]"
            )));
        }
        let actions = actions.as_slice().map_err(value_error)?;
        for (k, row) in actions.chunks(channels).enumerate() {
            self.cores[k]
                .check_action(row)
                .map_err(|e| value_error(format!("simulation {k}: {e}")))?;
        }
        let states = states.as_slice_mut().map_err(value_error)?;
        let (cores, pool) = (&mut self.cores, &self.pool);
        Ok(py.detach(move || {
            use rayon::prelude::*;
            pool.install(|| {
                cores
                    .par_iter_mut()
                    .zip(actions.par_chunks(channels))
                    .zip(states.par_chunks_mut(STATE_LEN))
                    .map(|((core, action), out)| {
                        let diverged = core.step(action, repeat)[0];
                        core.state(0, out);
                        diverged
                    })
                    .collect()
            })
        }))
    }

    /// Simulation `index`'s η and ν now (as `Simulator.state`).
    fn state<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let core = self.core(index)?;
        let mut out = [0.0; STATE_LEN];
        core.state(0, &mut out);
        Ok(PyArray1::from_slice(py, &out))
    }

    /// Simulation `index`'s sensor readings (NaN: none).
    fn sensors<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let core = self.core(index)?;
        Ok(PyArray1::from_vec(py, core.sensors(0)))
    }

    /// Writes every simulation's sensor readings into its row of `out` (n × sensors; NaN:
    /// no reading), without allocating.
    fn sensors_into(&self, mut out: PyReadwriteArray2<'_, f64>) -> PyResult<()> {
        let n = self.cores.len();
        let width = self.cores[0].sensor_columns(0).len();
        let shape = out.shape().to_vec();
        if shape != [n, width] {
            return Err(value_error(format!(
                "out has shape {shape:?}; expected [{n}, {width}] (simulations × sensor readings)"
            )));
        }
        let out = out.as_slice_mut().map_err(value_error)?;
        for (core, row) in self.cores.iter().zip(out.chunks_mut(width.max(1))) {
            row.copy_from_slice(&core.sensors(0));
        }
        Ok(())
    }

    /// The sensor readings' names.
    #[getter]
    fn sensor_columns(&self) -> Vec<String> {
        self.cores[0].sensor_columns(0)
    }

    /// The controlled channels' names.
    #[getter]
    fn channels(&self) -> Vec<String> {
        self.cores[0].channel_names()[0].clone()
    }

    /// Each controlled channel's lower limit, in its unit.
    #[getter]
    fn low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.cores[0].limits().0)
    }

    /// Each controlled channel's upper limit, in its unit.
    #[getter]
    fn high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.cores[0].limits().1)
    }

    /// Simulation `index`'s controlled channels' lower and upper limits, in their units: what
    /// `low` and `high` give for simulation 0, and what a reset whose overrides change a
    /// channel's range changed them to.
    fn limits<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Limits<'py>> {
        let (low, high) = self.core(index)?.limits();
        Ok((
            PyArray1::from_slice(py, low),
            PyArray1::from_slice(py, high),
        ))
    }

    /// Why each simulation diverged (`None`: it did not).
    #[getter]
    fn diverged(&self) -> Vec<Option<String>> {
        self.cores.iter().map(|c| c.diverged_of(0)).collect()
    }

    /// The number of simulations.
    fn __len__(&self) -> usize {
        self.cores.len()
    }

    /// What steps them: `"arena"` or `"bevy"` (as `Simulator.engine`).
    #[getter]
    fn engine(&self) -> &'static str {
        self.cores[0].engine_name()
    }
}

/// The number of runs in a sweep file (refused as `hydro-headless sweep` refuses it).
#[pyfunction]
fn sweep_size(sweep: PathBuf) -> PyResult<usize> {
    let s = Sweep::load(&sweep).map_err(value_error)?;
    Ok(s.runs.len())
}

/// Runs run `k` of a sweep file (no telemetry) with the GIL released; its result as the JSON
/// `hydro-headless sweep` writes to `runs/NNNNNN/result.json`.
#[pyfunction]
fn sweep_run(py: Python<'_>, sweep: PathBuf, k: usize) -> PyResult<String> {
    let s = Sweep::load(&sweep).map_err(value_error)?;
    if k >= s.runs.len() {
        return Err(value_error(format!(
            "run {k} out of range for {} runs",
            s.runs.len()
        )));
    }
    let mut s = s;
    s.spec.telemetry = false;
    let result = py.detach(|| run_one(&s, std::path::Path::new("."), k, s.overrides(k)));
    serde_json::to_string(&result).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// Each run's result JSON already in the output folder `out` with the overrides the sweep
/// gives it now (as `hydro-headless sweep` resumes), None for a run still to do.
#[pyfunction]
fn sweep_previous(sweep: PathBuf, out: PathBuf) -> PyResult<Vec<Option<String>>> {
    let s = Sweep::load(&sweep).map_err(value_error)?;
    (0..s.runs.len())
        .map(|k| {
            previous_result(&s, &out, k)
                .map(|r| serde_json::to_string(&r))
                .transpose()
                .map_err(|e| PyRuntimeError::new_err(e.to_string()))
        })
        .collect()
}

/// Writes a run's result JSON to `out/runs/NNNNNN/result.json` as `hydro-headless sweep` does.
#[pyfunction]
fn sweep_save(out: PathBuf, result: String) -> PyResult<()> {
    let r: RunResult = serde_json::from_str(&result).map_err(value_error)?;
    save_result(&out, &r).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// The results table (`results.csv`) of a sweep from its runs' result JSON, in run order.
#[pyfunction]
fn sweep_table(sweep: PathBuf, results: Vec<String>) -> PyResult<String> {
    let s = Sweep::load(&sweep).map_err(value_error)?;
    let mut parsed = results
        .iter()
        .map(|r| serde_json::from_str::<RunResult>(r).map_err(value_error))
        .collect::<PyResult<Vec<_>>>()?;
    parsed.sort_by_key(|r| r.run);
    Ok(results_csv(&s, parsed.iter()))
}

/// Runs the scenario file `path` and evaluates its expectations (`expect: [...]`) with the GIL
/// released: (the report as JSON, the table `hydro-headless test` prints). A malformed file, or
/// one without expectations, is a ValueError naming the file, the field and the line.
#[pyfunction]
fn check_scenario(py: Python<'_>, path: PathBuf) -> PyResult<(String, String)> {
    let prepared = prepare(&path, &[]).map_err(value_error)?;
    if expectations(&prepared.loaded).is_empty() {
        return Err(value_error(
            CheckError::NoExpectations(path.clone()).to_string(),
        ));
    }
    let report = py
        .detach(|| run_checks(prepared, &AtomicBool::new(false)))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let json =
        serde_json::to_string(&report).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok((json, Table(std::slice::from_ref(&report)).to_string()))
}

/// The repository's `assets/` folder at build time (the package is built from the repository).
#[pyfunction]
fn build_assets_dir() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/../assets").to_string()
}

mod embedded {
    include!(concat!(env!("OUT_DIR"), "/assets.rs"));
}

/// The `assets/` files the wheel carries: (path inside `assets/`, bytes), so that an installed
/// package finds its scenarios once the clone it was built from is gone.
#[pyfunction]
fn embedded_assets() -> Vec<(&'static str, &'static [u8])> {
    embedded::EMBEDDED_ASSETS.to_vec()
}

/// The module.
#[pymodule]
fn _hydro(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Simulator>()?;
    m.add_class::<VectorSimulator>()?;
    m.add_class::<fleet::FleetSimulator>()?;
    m.add_class::<tasks::PyTaskEnvs>()?;
    m.add_class::<policy::PyOnnxPolicy>()?;
    m.add("DivergedError", m.py().get_type::<DivergedError>())?;
    m.add("STATE_LEN", STATE_LEN)?;
    m.add_function(wrap_pyfunction!(build_assets_dir, m)?)?;
    m.add_function(wrap_pyfunction!(embedded_assets, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_size, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_table, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_previous, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_save, m)?)?;
    m.add_function(wrap_pyfunction!(check_scenario, m)?)?;
    Ok(())
}

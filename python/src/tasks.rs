//! `TaskEnvs`: the training tasks' sub-environments on one arena
//! (`hydro_scenario::tasks::envs`), stepped from Python with the GIL released: what the
//! gymnasium environments of `bevy_hydro.envs` and `bevy_hydro.vector` are made of.

use std::path::PathBuf;

use hydro_scenario::policy::Contract;
use hydro_scenario::tasks::TaskKind;
use hydro_scenario::tasks::envs::{Autoreset, StepOut, TaskEnvs, check_actions};
use numpy::{
    PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyReadonlyArray1, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyRuntimeError, PyTypeError};
use pyo3::prelude::*;

use crate::core::{STATE_LEN, write_state};
use crate::{Limits, value_error};

/// What a step gives Python: observations, rewards, terminated, truncated, and under the
/// same-step autoreset the finished episodes' last observations and which finished.
type StepResult<'py> = (
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Option<(Bound<'py, PyArray2<f32>>, Bound<'py, PyArray1<bool>>)>,
);

/// The sub-environments of one training task on one arena.
#[pyclass(name = "TaskEnvs", module = "bevy_hydro._hydro")]
pub struct PyTaskEnvs {
    envs: TaskEnvs,
    pool: rayon::ThreadPool,
    /// The actions of a step as f64, `n × width` (reused).
    actions: Vec<f64>,
    /// Where a step's same-step figures go under the other modes (reused).
    spare: (Vec<f32>, Vec<bool>),
}

impl PyTaskEnvs {
    /// Sub-environment `index`, or a `ValueError` naming the range.
    fn index(&self, index: usize) -> PyResult<usize> {
        let n = self.envs.len();
        (index < n)
            .then_some(index)
            .ok_or_else(|| value_error(format!("index {index} out of range for {n} environments")))
    }

    /// The actions into `self.actions`: a float32 or float64 array of shape `n × width` (or
    /// `width` for one environment), each value finite and in [−1, 1].
    fn take_actions(&mut self, actions: &Bound<'_, PyAny>) -> PyResult<()> {
        let (n, w) = (self.envs.len(), self.envs.width());
        let array = actions.cast::<PyUntypedArray>().map_err(|_| {
            PyTypeError::new_err(format!(
                "actions must be a numpy array of float32 or float64, not {}",
                actions
                    .get_type()
                    .name()
                    .map_or("?".into(), |s| s.to_string())
            ))
        })?;
        let shape = array.shape().to_vec();
        let fits = shape == [n, w] || (n == 1 && shape == [w]);
        if !fits {
            let channels = self.envs.kind().channels().join(", ");
            return Err(value_error(format!(
                "actions of shape {shape:?}; expected [{n}, {w}] (environments × channels: {channels})"
            )));
        }
        let dtype = array.dtype();
        self.actions.clear();
        if let Ok(a) = actions.cast::<PyArrayDyn<f32>>() {
            let a = a.readonly();
            self.actions.extend(a.as_array().iter().map(|&x| x as f64));
        } else if let Ok(a) = actions.cast::<PyArrayDyn<f64>>() {
            let a = a.readonly();
            self.actions.extend(a.as_array().iter().copied());
        } else {
            return Err(PyTypeError::new_err(format!(
                "actions of dtype {}; the environment takes float32 or float64 values in [-1, 1]",
                dtype.str().map_or("?".into(), |s| s.to_string())
            )));
        }
        check_actions(&mut self.actions, n, w).map_err(value_error)
    }
}

#[pymethods]
impl PyTaskEnvs {
    #[new]
    #[pyo3(signature = (
        env_id, scenario, num_envs = 1, randomize = true, integrator = "Midpoint",
        autoreset_mode = "next_step", threads = 0, overrides = Vec::new(), max_steps = None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        env_id: &str,
        scenario: PathBuf,
        num_envs: usize,
        randomize: bool,
        integrator: &str,
        autoreset_mode: &str,
        threads: usize,
        overrides: Vec<String>,
        max_steps: Option<u32>,
    ) -> PyResult<Self> {
        let kind = TaskKind::from_id(env_id).map_err(value_error)?;
        let mode = Autoreset::from_name(autoreset_mode).map_err(value_error)?;
        let mut overrides = overrides;
        if integrator != "Midpoint" {
            overrides.insert(0, format!("integrator={integrator}"));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let envs = py
            .detach(|| {
                pool.install(|| {
                    TaskEnvs::new(kind, &scenario, num_envs, overrides, randomize, mode)
                })
            })
            .map_err(value_error)?;
        let envs = match max_steps {
            Some(0) => return Err(value_error("max_steps must be at least 1")),
            Some(steps) => envs.with_max_steps(steps),
            None => envs,
        };
        let actions = Vec::with_capacity(envs.len() * envs.width());
        let m = envs.kind().observation_len();
        let spare = (vec![0.0; envs.len() * m], vec![false; envs.len()]);
        Ok(Self {
            envs,
            pool,
            actions,
            spare,
        })
    }

    /// Starts new episodes (those `mask` selects; all without one), each sub-environment `i`
    /// from seed `seed + i` when a seed is given, after adding `overrides` to the constructor's
    /// for every episode from now on; returns the observations (n × observation_len). The GIL
    /// is released.
    #[pyo3(signature = (seed = None, mask = None, overrides = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
        mask: Option<PyReadonlyArray1<'_, bool>>,
        overrides: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let (n, m) = (self.envs.len(), self.envs.kind().observation_len());
        let mask = mask
            .map(|a| a.as_slice().map(<[bool]>::to_vec))
            .transpose()
            .map_err(value_error)?;
        if overrides.is_some() && mask.is_some() {
            return Err(value_error(
                "overrides hold for every environment: reset them all (no mask) to give them",
            ));
        }
        let obs = PyArray2::<f32>::zeros(py, [n, m], false);
        // SAFETY: a fresh, contiguous array no one else holds yet
        let out = unsafe { obs.as_slice_mut() }.map_err(value_error)?;
        let (envs, pool) = (&mut self.envs, &self.pool);
        py.detach(|| {
            pool.install(|| match &overrides {
                Some(extra) => envs.reset_overriding(extra, seed, out),
                None => envs.reset(seed, mask.as_deref(), out),
            })
        })
        .map_err(value_error)?;
        Ok(obs)
    }

    /// One environment step of every sub-environment with `actions` (n × channels, float32 or
    /// float64 in [−1, 1]; a 1-D array of the channels for one environment), the GIL
    /// released: (observations, rewards, terminated, truncated, final) where final is, under
    /// the same-step autoreset, (the finished episodes' last observations, which finished),
    /// and None otherwise.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<StepResult<'py>> {
        self.take_actions(actions)?;
        let (n, m) = (self.envs.len(), self.envs.kind().observation_len());
        let same = self.envs.mode() == Autoreset::SameStep;
        let obs = PyArray2::<f32>::zeros(py, [n, m], false);
        let rewards = PyArray1::<f64>::zeros(py, n, false);
        let terminated = PyArray1::<bool>::zeros(py, n, false);
        let truncated = PyArray1::<bool>::zeros(py, n, false);
        let final_obs = PyArray2::<f32>::zeros(py, [if same { n } else { 0 }, m], false);
        let finished = PyArray1::<bool>::zeros(py, if same { n } else { 0 }, false);
        let (spare_obs, spare_finished) = &mut self.spare;
        // SAFETY: fresh, contiguous arrays no one else holds yet, each borrowed once
        let out = unsafe {
            StepOut {
                obs: obs.as_slice_mut().map_err(value_error)?,
                rewards: rewards.as_slice_mut().map_err(value_error)?,
                terminated: terminated.as_slice_mut().map_err(value_error)?,
                truncated: truncated.as_slice_mut().map_err(value_error)?,
                final_obs: if same {
                    final_obs.as_slice_mut().map_err(value_error)?
                } else {
                    spare_obs
                },
                finished: if same {
                    finished.as_slice_mut().map_err(value_error)?
                } else {
                    spare_finished
                },
            }
        };
        let (envs, pool, actions) = (&mut self.envs, &self.pool, &self.actions);
        py.detach(|| pool.install(|| envs.step(actions, out)))
            .map_err(value_error)?;
        let last = same.then_some((final_obs, finished));
        Ok((obs, rewards, terminated, truncated, last))
    }

    /// Sub-environment `index`'s η and ν now: (x, y, z, φ, θ, ψ, u, v, w, p, q, r)
    /// [m, rad, m/s, rad/s], earth NED and body FRD.
    fn state<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = &self.envs.arena().states()[self.index(index)?];
        let mut out = [0.0; STATE_LEN];
        write_state(&s.eta(), &s.nu, &mut out);
        Ok(PyArray1::from_slice(py, &out))
    }

    /// Sub-environment `index`'s sensor readings (NaN: none yet), in the scenario's column
    /// order.
    fn sensors<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let sensors = self.envs.arena().sensors(self.index(index)?);
        let mut out = vec![0.0; sensors.map_or(0, |s| s.width())];
        if let Some(s) = sensors {
            s.read(&mut out);
        }
        Ok(PyArray1::from_vec(py, out))
    }

    /// Sub-environment `index`'s controlled channels' (lower, upper) limits in their units.
    fn limits<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Limits<'py>> {
        let (low, high) = self.envs.limits(self.index(index)?);
        Ok((
            PyArray1::from_slice(py, low),
            PyArray1::from_slice(py, high),
        ))
    }

    /// What sub-environment `index`'s episode was drawn with, as scenario overrides
    /// (`vehicle.rigid_body.mass=…`, `environment.current=[…]`, `sensors.seed=…`): a
    /// `Simulator` of the scenario with them flies the episode to the bit.
    fn episode_overrides(&self, index: usize) -> PyResult<Vec<String>> {
        Ok(self.envs.episode_overrides(self.index(index)?))
    }

    /// Sub-environment `index`'s episode goal as a scenario override's value of `policy.goal`
    /// (JSON, `{"Depth":{"target":13.2}}`), every number to the bit.
    fn episode_goal(&self, index: usize) -> PyResult<String> {
        Ok(self.envs.episode(self.index(index)?).goal().to_json())
    }

    /// What a policy trained here is trained on, as JSON (`hydro_scenario::policy::Contract`):
    /// the environment, the observation's names, scaling and sensors, the channels and their
    /// ranges, the control period and step. `bevy_hydro.onnx` writes it into the ONNX file.
    #[getter]
    fn contract(&self) -> String {
        Contract::of_envs(&self.envs).to_json()
    }

    /// Environment steps sub-environment `index` took in its episode.
    fn episode_steps(&self, index: usize) -> PyResult<u32> {
        Ok(self.envs.episode_steps(self.index(index)?))
    }

    /// Why sub-environment `index`'s vehicle diverged in its episode, if it did.
    fn diverged(&self, index: usize) -> PyResult<Option<String>> {
        Ok(self.envs.diverged(self.index(index)?))
    }

    /// The task's id (`RemusDepth-v0`).
    #[getter]
    fn env_id(&self) -> &'static str {
        self.envs.kind().id()
    }

    /// The controlled channels' names, in an action's order.
    #[getter]
    fn channels(&self) -> Vec<&'static str> {
        self.envs.kind().channels().to_vec()
    }

    /// The observation's values' names, in order.
    #[getter]
    fn observation_names(&self) -> Vec<&'static str> {
        self.envs.kind().observation_names().to_vec()
    }

    /// Physics steps per environment step.
    #[getter]
    fn frame_skip(&self) -> u32 {
        self.envs.kind().frame_skip()
    }

    /// Environment steps before an episode is truncated.
    #[getter]
    fn max_steps(&self) -> u32 {
        self.envs.max_steps()
    }

    /// The fixed physics step \[s\].
    #[getter]
    fn dt(&self) -> f64 {
        self.envs.dt()
    }

    /// The number of sub-environments.
    fn __len__(&self) -> usize {
        self.envs.len()
    }
}

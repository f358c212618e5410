//! `OnnxPolicy`: an exported policy read and run by the Rust side (tract), as a Bevy app's
//! `PolicyPilot` runs it: Python evaluates the exact inference the game flies.

use std::path::PathBuf;

use hydro_scenario::policy::OnnxPolicy;
use numpy::{PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::value_error;

/// A policy's ONNX file loaded by tract, its contract checked.
#[pyclass(name = "OnnxPolicy", module = "bevy_hydro._hydro", frozen)]
pub struct PyOnnxPolicy {
    policy: OnnxPolicy,
}

#[pymethods]
impl PyOnnxPolicy {
    /// Loads `path` (a ValueError naming the file and the contract's field for a corrupt
    /// file, a missing or misfit contract, a graph of another size).
    #[new]
    fn new(path: PathBuf) -> PyResult<Self> {
        let policy = OnnxPolicy::load(&path).map_err(value_error)?;
        Ok(Self { policy })
    }

    /// The actions of `obs` (float32, `n × observation size`), `n × channels` float32, as
    /// the graph computes them (not clipped), one observation at a time as the pilot runs it.
    fn act<'py>(
        &self,
        py: Python<'py>,
        obs: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let (n, m) = (obs.shape()[0], obs.shape()[1]);
        let task = self.policy.task();
        if m != task.observation_len() {
            return Err(value_error(format!(
                "observations of {m} values; {} observes {}",
                task.id(),
                task.observation_len()
            )));
        }
        let w = task.channels().len();
        let rows = obs.as_array().as_standard_layout().to_owned();
        let flat = rows.as_slice().unwrap_or_default();
        let mut out = vec![0.0f32; n * w];
        let policy = &self.policy;
        py.detach(|| {
            for (o, a) in flat
                .chunks_exact(m.max(1))
                .zip(out.chunks_exact_mut(w.max(1)))
            {
                policy.act(o, a)?;
            }
            Ok::<_, hydro_scenario::policy::PolicyError>(())
        })
        .map_err(value_error)?;
        let array = numpy::ndarray::Array2::from_shape_vec((n, w), out).map_err(value_error)?;
        Ok(PyArray2::from_owned_array(py, array))
    }

    /// Its contract, as JSON.
    #[getter]
    fn contract(&self) -> String {
        self.policy.contract().to_json()
    }

    /// The file it was read from.
    #[getter]
    fn path(&self) -> PathBuf {
        self.policy.path().to_path_buf()
    }
}

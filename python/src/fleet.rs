//! `FleetSimulator`: a fleet scenario (many vehicles in one body of water, touching each other
//! and the seabed) stepped from Python, for multi-vehicle arenas: on the arena core (one
//! basin) where it serves the fleet, in a Bevy world otherwise.

use std::path::PathBuf;

use numpy::{PyArray1, PyReadonlyArrayDyn, PyReadwriteArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::core::{Core, EngineChoice, Holds, STATE_LEN};
use crate::value_error;

/// A fleet scenario stepped from Python: every vehicle in one world.
#[pyclass(name = "FleetSimulator", module = "bevy_hydro._hydro")]
pub struct FleetSimulator {
    core: Core,
}

impl FleetSimulator {
    /// Vehicle `index`, or a `ValueError` naming the range.
    fn vehicle(&self, index: usize) -> PyResult<usize> {
        let n = self.core.vehicle_count();
        (index < n)
            .then_some(index)
            .ok_or_else(|| value_error(format!("index {index} out of range for {n} vehicles")))
    }

    /// The action as one flat slice, after checking its shape (1-D with every vehicle's
    /// values in turn, or vehicles × channels when every vehicle has as many channels) and
    /// its values.
    fn flat_action<'a>(&self, action: &'a PyReadonlyArrayDyn<'_, f64>) -> PyResult<&'a [f64]> {
        let (n, total) = (
            self.core.vehicle_count(),
            self.core.offsets()[self.core.vehicle_count()],
        );
        let shape = action.shape().to_vec();
        let fits = match (shape.as_slice(), self.core.common_width()) {
            ([len], _) => *len == total,
            ([rows, width], Some(w)) => *rows == n && *width == w,
            _ => false,
        };
        if !fits {
            let expected = match self.core.common_width() {
                Some(w) => format!("[{total}] or [{n}, {w}] (vehicles × channels)"),
                None => format!("[{total}] (each vehicle's channels in turn; see offsets)"),
            };
            return Err(value_error(format!(
                "actions has shape {shape:?}; expected {expected}"
            )));
        }
        let flat = action.as_slice().map_err(value_error)?;
        self.core.check_action(flat).map_err(value_error)?;
        Ok(flat)
    }
}

#[pymethods]
impl FleetSimulator {
    #[new]
    #[pyo3(signature = (scenario, overrides = Vec::new(), controlled = None, engine = "auto"))]
    fn new(
        scenario: PathBuf,
        overrides: Vec<String>,
        controlled: Option<Vec<String>>,
        engine: &str,
    ) -> PyResult<Self> {
        let choice = EngineChoice::from_name(engine).map_err(value_error)?;
        let core = Core::load_on(Holds::Fleet, choice, scenario, overrides, controlled)
            .map_err(value_error)?;
        Ok(Self { core })
    }

    /// What steps the fleet: `"arena"` (the arena core, every vehicle in one basin: the
    /// default where it serves the fleet) or `"bevy"` (a Bevy world with Rapier: a user's
    /// controllers or sensor kinds, a DVL, or `engine="bevy"`), with the same bits.
    #[getter]
    fn engine(&self) -> &'static str {
        self.core.engine_name()
    }

    /// Starts the whole fleet again from the scenario's initial states, with `overrides`
    /// added to the constructor's; they may not change the vehicles or their channels.
    #[pyo3(signature = (overrides = Vec::new()))]
    fn reset(&mut self, overrides: Vec<String>) -> PyResult<()> {
        self.core.reset(&overrides).map_err(value_error)
    }

    /// Runs `repeat` fixed steps of the whole fleet, the GIL released, with `actions` (each
    /// vehicle's controlled channels in turn, flat or vehicles × channels; in their units,
    /// within their ranges), and writes each vehicle's state into its row of `states`
    /// (vehicles × 12). A vehicle that diverges leaves the world and its row is NaN from then
    /// on; the others go on. Returns which vehicles have diverged.
    #[pyo3(signature = (actions, states, repeat = 1))]
    fn step(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArrayDyn<'_, f64>,
        mut states: PyReadwriteArray2<'_, f64>,
        repeat: usize,
    ) -> PyResult<Vec<bool>> {
        let n = self.core.vehicle_count();
        let action = self.flat_action(&actions)?;
        let out_shape = states.shape().to_vec();
        if out_shape != [n, STATE_LEN] {
            return Err(value_error(format!(
                "states has shape {out_shape:?}; expected [{n}, {STATE_LEN}] (vehicles × state)"
            )));
        }
        let states = states.as_slice_mut().map_err(value_error)?;
        let core = &mut self.core;
        Ok(py.detach(move || {
            let diverged = core.step(action, repeat);
            for (i, out) in states.chunks_mut(STATE_LEN).enumerate() {
                core.state(i, out);
            }
            diverged
        }))
    }

    /// Vehicle `index`'s η and ν now (as `Simulator.state`; NaN once it diverged).
    fn state<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let i = self.vehicle(index)?;
        let mut out = [0.0; STATE_LEN];
        self.core.state(i, &mut out);
        Ok(PyArray1::from_slice(py, &out))
    }

    /// Vehicle `index`'s sensor readings, in the order of `sensor_columns(index)` (NaN: none).
    fn sensors<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let i = self.vehicle(index)?;
        Ok(PyArray1::from_vec(py, self.core.sensors(i)))
    }

    /// Vehicle `index`'s sensor readings' names.
    fn sensor_columns(&self, index: usize) -> PyResult<Vec<String>> {
        Ok(self.core.sensor_columns(self.vehicle(index)?))
    }

    /// The vehicles' names, in the fleet's order.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.core.vehicle_names()
    }

    /// Each vehicle's controlled channels' names.
    #[getter]
    fn channels(&self) -> Vec<Vec<String>> {
        self.core.channel_names().to_vec()
    }

    /// Where each vehicle's values start in a flat action; the last entry is its length.
    #[getter]
    fn offsets(&self) -> Vec<usize> {
        self.core.offsets().to_vec()
    }

    /// Every controlled channel's lower limit, flat in the order of an action.
    #[getter]
    fn low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.core.limits().0)
    }

    /// Every controlled channel's upper limit, flat in the order of an action.
    #[getter]
    fn high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.core.limits().1)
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

    /// Why each vehicle diverged (`None`: it did not).
    #[getter]
    fn diverged(&self) -> Vec<Option<String>> {
        self.core.diverged()
    }

    /// The number of vehicles.
    fn __len__(&self) -> usize {
        self.core.vehicle_count()
    }
}

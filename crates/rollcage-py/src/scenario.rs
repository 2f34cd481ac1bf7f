//! Scenario files (TOML, `docs/scenarios.md`) through the `rollcage-scenario` crate.

use std::path::Path;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rollcage_scenario::{builtin, Prepared};

use crate::arrays::new_array;
use crate::batch::PyBatch;
use crate::errors::batch_err;
use crate::guard;
use crate::params::PyVehicleParams;
use crate::terrain::PyTerrain;

/// A scenario file parsed, checked and built (the scenario crate's `Prepared`): its
/// terrain, vehicles (parameters, start, driver) and timing. `run()` runs it as the
/// `rollcage run` command does; `batch()` puts its vehicles in a `Batch` to drive them
/// yourself.
#[pyclass(name = "Scenario", module = "rollcage", frozen)]
pub struct PyScenario {
    prepared: Prepared,
    /// The terrain as one Python object: `terrain` and every `batch()` share it.
    terrain: Py<PyTerrain>,
}

/// Loads a scenario: `source` is a path to a TOML file (paths inside resolve against
/// its folder) or the name of a built-in scenario (`builtin_scenarios()`). Raises
/// `ValueError` with file, line, column and field on a bad file.
#[pyfunction]
pub(crate) fn load_scenario(py: Python<'_>, source: &str) -> PyResult<PyScenario> {
    let path = Path::new(source);
    let prepared = py.detach(|| {
        guard(|| {
            let r = if path.exists() {
                rollcage_scenario::load_file(path)
            } else if let Some((name, text)) = builtin::BUILTIN.iter().find(|(n, _)| *n == source) {
                rollcage_scenario::load_str(text, name, Some(Path::new(builtin::SCENARIO_DIR)))
            } else {
                return Err(PyValueError::new_err(format!(
                    "{source}: no such file, nor a built-in scenario ({})",
                    builtin::BUILTIN
                        .iter()
                        .map(|b| b.0)
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            };
            r.map_err(|e| PyValueError::new_err(e.to_string()))
        })
    })?;
    let terrain = Py::new(
        py,
        PyTerrain {
            inner: std::sync::Arc::new(prepared.terrain.clone()),
        },
    )?;
    Ok(PyScenario { prepared, terrain })
}

/// Names of the built-in scenarios (the repository's `scenarios/`).
#[pyfunction]
pub(crate) fn builtin_scenarios() -> Vec<&'static str> {
    builtin::BUILTIN.iter().map(|b| b.0).collect()
}

#[pymethods]
impl PyScenario {
    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.prepared.scenario.name
    }

    /// Its description.
    #[getter]
    fn description(&self) -> &str {
        &self.prepared.scenario.description
    }

    /// Simulated time (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.prepared.scenario.duration
    }

    /// Fixed step (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.prepared.scenario.dt
    }

    /// Steps the run takes: round(duration / dt).
    #[getter]
    fn steps(&self) -> u64 {
        self.prepared.steps
    }

    /// The terrain.
    #[getter]
    fn terrain(&self, py: Python<'_>) -> Py<PyTerrain> {
        self.terrain.clone_ref(py)
    }

    /// World (x_min, y_min, x_max, y_max) (m) of the terrain's finite part, for plots.
    #[getter]
    fn extent(&self) -> Option<(f64, f64, f64, f64)> {
        self.prepared.extent.map(|e| (e[0], e[1], e[2], e[3]))
    }

    /// The vehicles, in file order: dicts with name, params (`VehicleParams`), start
    /// (x m, y m, yaw rad, lift m), speed (m/s) and driver (its kind, e.g. "braking").
    fn vehicles<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.prepared
            .vehicles
            .iter()
            .map(|v| {
                let d = PyDict::new(py);
                d.set_item("name", &v.name)?;
                d.set_item(
                    "params",
                    PyVehicleParams {
                        inner: v.params.clone(),
                    },
                )?;
                d.set_item("start", (v.start[0], v.start[1], v.start[2], v.start[3]))?;
                d.set_item("speed", v.speed)?;
                let driver = serde_json::to_value(&v.driver)
                    .ok()
                    .and_then(|j| j.as_object().and_then(|o| o.keys().next().cloned()))
                    .unwrap_or_default();
                d.set_item("driver", driver)?;
                Ok(d)
            })
            .collect()
    }

    /// A `Batch` on this terrain with one model and one vehicle per scenario vehicle (row
    /// i = vehicle i), at rest on the ground at its start and moving at its start speed.
    /// The scenario's drivers are not attached: set controls yourself.
    #[pyo3(signature = (threads = 1))]
    fn batch(&self, py: Python<'_>, threads: i128) -> PyResult<PyBatch> {
        let threads = crate::arrays::count(threads, "threads", usize::MAX as u128)?;
        let mut b = PyBatch::build(
            self.terrain.clone_ref(py),
            threads,
            self.prepared.scenario.dt,
        )?;
        for v in &self.prepared.vehicles {
            let model = rollcage::VehicleModel::new(v.params.clone())
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
            let state =
                crate::batch::start_state(&model, &self.prepared.terrain, &v.start, v.speed);
            let m = b.inner.add_model(model).map_err(|e| batch_err(e, ""))?;
            b.push_model(m);
            b.inner.add(m, state).map_err(|e| batch_err(e, ""))?;
        }
        Ok(b)
    }

    /// Runs the scenario as `rollcage run` does (its drivers, its telemetry rate) and
    /// returns one dict per vehicle: name, summary (dict of the summary's fields, SI
    /// units, angles in degrees), t (M,) s, position_w (M, 3) m, velocity_w (M, 3) m/s,
    /// rotation_wb (M, 4) [x, y, z, w], controls (M, 4) [throttle, brake, steer,
    /// handbrake]. The GIL is released while it runs.
    fn run<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let result = py.detach(|| {
            guard(|| {
                rollcage_scenario::run::run(&self.prepared, &mut |_, _| {})
                    .map_err(|e| PyValueError::new_err(e.to_string()))
            })
        })?;
        let json = py.import("json")?;
        result
            .vehicles
            .iter()
            .map(|v| {
                let d = PyDict::new(py);
                d.set_item("name", &v.name)?;
                let s = serde_json::to_string(&v.summary)
                    .map_err(|e| PyValueError::new_err(e.to_string()))?;
                d.set_item("summary", json.call_method1("loads", (s,))?)?;
                let m = v.samples.len();
                let col = |f: &dyn Fn(&rollcage_scenario::run::Sample) -> Vec<f64>| {
                    v.samples.iter().flat_map(f).collect::<Vec<f64>>()
                };
                d.set_item("t", new_array(py, &[m], &col(&|s| vec![s.t]))?)?;
                d.set_item(
                    "position_w",
                    new_array(
                        py,
                        &[m, 3],
                        &col(&|s| s.state.position_w.to_array().to_vec()),
                    )?,
                )?;
                d.set_item(
                    "velocity_w",
                    new_array(
                        py,
                        &[m, 3],
                        &col(&|s| s.state.velocity_w.to_array().to_vec()),
                    )?,
                )?;
                d.set_item(
                    "rotation_wb",
                    new_array(
                        py,
                        &[m, 4],
                        &col(&|s| s.state.rotation_wb.to_array().to_vec()),
                    )?,
                )?;
                d.set_item(
                    "controls",
                    new_array(
                        py,
                        &[m, 4],
                        &col(&|s| {
                            let c = s.controls;
                            vec![c.throttle, c.brake, c.steer, c.handbrake]
                        }),
                    )?,
                )?;
                Ok(d)
            })
            .collect()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, vehicles={}, duration={} s, dt={} s)",
            self.prepared.scenario.name,
            self.prepared.vehicles.len(),
            self.prepared.scenario.duration,
            self.prepared.scenario.dt
        )
    }
}

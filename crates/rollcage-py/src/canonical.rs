//! The canonical runs (`scenes::CANONICAL_RUNS`) through the binding's batch, so the
//! Python tests can pin the golden hashes of `crates/rollcage/tests/golden.json`.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rollcage::scenes::{self, CanonicalRun, CANONICAL_RUNS};
use rollcage::{Batch, VehicleModel, VehicleParams};

use crate::arrays::new_array;
use crate::batch::start_state;
use crate::errors::{batch_err, value_err};
use crate::guard;

fn by_name(name: &str) -> PyResult<&'static CanonicalRun> {
    CANONICAL_RUNS
        .iter()
        .find(|r| r.name == name)
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "unknown canonical run {name:?}; runs: {}",
                CANONICAL_RUNS.map(|r| r.name).join(", ")
            ))
        })
}

/// The canonical runs, each a dict: name, scene (for `Terrain.scene`), preset (for
/// `VehicleParams(preset)`), spawn (x m, y m, yaw rad, lift m), initial_speed (m/s along
/// the heading), dt (s), steps.
#[pyfunction]
pub(crate) fn canonical_runs(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    CANONICAL_RUNS
        .iter()
        .map(|r| {
            let d = PyDict::new(py);
            d.set_item("name", r.name)?;
            d.set_item("scene", r.scene)?;
            d.set_item("preset", r.preset)?;
            d.set_item("spawn", (r.spawn[0], r.spawn[1], r.spawn[2], r.spawn[3]))?;
            d.set_item("initial_speed", r.initial_speed)?;
            d.set_item("dt", r.dt)?;
            d.set_item("steps", r.steps)?;
            Ok(d)
        })
        .collect()
}

/// The control schedule of canonical run `name`, (steps, 5) float64: per step
/// [throttle, brake, steer, handbrake, reverse (0/1)], exactly the values the core's run
/// uses (computed with the core's libm, so Python's math cannot differ in the last bit).
#[pyfunction]
pub(crate) fn canonical_controls<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    let run = by_name(name)?;
    let mut v = Vec::with_capacity(run.steps as usize * 5);
    for k in 0..run.steps {
        let c = (run.controls)(k);
        v.extend_from_slice(&[
            c.throttle,
            c.brake,
            c.steer,
            c.handbrake,
            if c.reverse { 1.0 } else { 0.0 },
        ]);
    }
    new_array(py, &[run.steps as usize, 5], &v)
}

/// Runs canonical run `name` through a `Batch` (add the preset's model, spawn with
/// place-on-ground and the initial speed, set each step's controls, step once) on
/// `threads` threads, and returns the final state's bit hash.
#[pyfunction]
#[pyo3(signature = (name, threads = 1))]
pub(crate) fn run_canonical(py: Python<'_>, name: &str, threads: usize) -> PyResult<u64> {
    let run = by_name(name)?;
    py.detach(|| {
        guard(|| {
            let terrain = std::sync::Arc::new(
                scenes::by_name(run.scene).ok_or_else(|| value_err("canonical scene missing"))?,
            );
            let mut batch = Batch::new(terrain.clone());
            batch
                .set_threads(threads)
                .map_err(|e| batch_err(e, "threads"))?;
            let params = VehicleParams::preset(run.preset)
                .ok_or_else(|| value_err("canonical preset missing"))?;
            let model = VehicleModel::new(params).map_err(value_err)?;
            let state = start_state(&model, &terrain, &run.spawn, run.initial_speed);
            let m = batch.add_model(model).map_err(|e| batch_err(e, ""))?;
            let id = batch.add(m, state).map_err(|e| batch_err(e, ""))?;
            for k in 0..run.steps {
                batch
                    .set_controls(id, (run.controls)(k))
                    .map_err(|e| batch_err(e, "controls"))?;
                batch.step(run.dt, 1).map_err(|e| batch_err(e, "dt"))?;
            }
            Ok(batch.state(id).map_err(|e| batch_err(e, ""))?.bit_hash())
        })
    })
}

/// The final state's bit hash of canonical run `name` run natively by the core
/// (`CanonicalRun::run`, no batch), for comparison.
#[pyfunction]
pub(crate) fn native_canonical_hash(py: Python<'_>, name: &str) -> PyResult<u64> {
    let run = by_name(name)?;
    py.detach(|| guard(|| Ok(run.run().bit_hash())))
}

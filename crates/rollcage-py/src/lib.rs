//! `rollcage._rollcage`: the native half of the `rollcage` Python package.
//!
//! Marshalling only: every class here wraps a core type (`VehicleParams`, `Terrain`,
//! `FrictionMap`, `Batch`) or a scenario-crate type, converts numpy arrays to and from
//! the core's row-major `(N, width)` slices and core errors to Python exceptions. The
//! physics lives in `crates/rollcage`; the gymnasium environments are Python
//! (`python/rollcage/envs.py`) over [`batch::PyBatch`], with the Drive task's per-step
//! work (controls, step, state read, reward, flags, observation) native in
//! [`drive_task`], where numpy's per-call cost made one env 20 times slower than its
//! physics.
//!
//! Errors: wrong shapes -> `ValueError`, wrong types/dtypes -> `TypeError`, both naming
//! the argument and the expected shape; NaN controls and invalid parameters ->
//! `ValueError` with the core's message; stale vehicle ids -> `KeyError`. Calls into the
//! core run under [`guard`], so even a core panic (a bug) surfaces as `RuntimeError`
//! instead of crossing into the interpreter.

use pyo3::prelude::*;

mod arrays;
mod batch;
mod canonical;
mod drive_task;
mod errors;
mod params;
mod scenario;
mod terrain;

pub(crate) use errors::guard;

/// The native module `rollcage._rollcage`. Import `rollcage` instead.
#[pymodule]
fn _rollcage(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<params::PyVehicleParams>()?;
    m.add_class::<terrain::PyTerrain>()?;
    m.add_class::<terrain::PyFrictionMap>()?;
    m.add_class::<batch::PyBatch>()?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_function(wrap_pyfunction!(scenario::load_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::builtin_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(canonical::canonical_runs, m)?)?;
    m.add_function(wrap_pyfunction!(canonical::canonical_controls, m)?)?;
    m.add_function(wrap_pyfunction!(canonical::run_canonical, m)?)?;
    m.add_function(wrap_pyfunction!(canonical::native_canonical_hash, m)?)?;
    m.add_class::<drive_task::DriveTaskCore>()?;
    m.add("MAX_TIME_STEP", rollcage::MAX_TIME_STEP)?;
    m.add("MIN_TIME_STEP", rollcage::MIN_TIME_STEP)?;
    m.add("MAX_LINEAR_SPEED", rollcage::MAX_LINEAR_SPEED)?;
    m.add("MAX_ANGULAR_SPEED", rollcage::MAX_ANGULAR_SPEED)?;
    m.add("WHEEL_NAMES", rollcage::WHEEL_NAMES.to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

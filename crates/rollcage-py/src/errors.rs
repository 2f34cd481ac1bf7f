//! Core errors -> Python exceptions, and the panic guard.

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::exceptions::{PyIndexError, PyKeyError, PyRuntimeError, PyValueError};
use pyo3::PyErr;
use pyo3::PyResult;
use rollcage::BatchError;

/// Runs `f`, turning a panic into `RuntimeError` so no Rust panic reaches Python as an
/// uncatchable `PanicException` (the core returns errors; a panic would be a bug).
pub(crate) fn guard<R>(f: impl FnOnce() -> PyResult<R>) -> PyResult<R> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!(
                "internal error in rollcage (please report): {msg}"
            )))
        }
    }
}

/// `ValueError` carrying a core error's message.
pub(crate) fn value_err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A batch error as the matching Python exception; `arg` names the argument it concerns.
pub(crate) fn batch_err(e: BatchError, arg: &str) -> PyErr {
    match e {
        BatchError::StaleId(_) => PyKeyError::new_err(e.to_string()),
        BatchError::UnknownModel(_) => {
            PyIndexError::new_err(format!("{e}: add one first with Batch.add_model(params)"))
        }
        BatchError::Threads(_) => PyRuntimeError::new_err(e.to_string()),
        _ if arg.is_empty() => PyValueError::new_err(e.to_string()),
        _ => PyValueError::new_err(format!("`{arg}`: {e}")),
    }
}

//! The one exception policy of the binding: core errors are bad input (`ValueError`); a Rust
//! panic is caught and becomes `TrunkKinematicsError`, never an abort.

use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    trunk_kinematics,
    TrunkKinematicsError,
    PyRuntimeError,
    "An internal failure of trunk-kinematics (a bug: please report it). Bad input raises ValueError instead."
);

/// Map a core error to a Python exception. Every core error is a problem with the input.
pub fn to_py(err: trunk_kinematics::Error) -> PyErr {
    PyValueError::new_err(err.to_string())
}

fn panic_message(payload: Box<dyn std::any::Any + Send>) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Run core code with the GIL held, mapping errors and catching panics.
pub fn guard<T>(f: impl FnOnce() -> Result<T, trunk_kinematics::Error>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(result) => result.map_err(to_py),
        Err(payload) => Err(TrunkKinematicsError::new_err(format!(
            "internal error: {}",
            panic_message(payload)
        ))),
    }
}

/// Run core code with the GIL released (for work long enough to be worth it), mapping errors
/// and catching panics.
pub fn detached<T: Send>(
    py: Python<'_>,
    f: impl FnOnce() -> Result<T, trunk_kinematics::Error> + Send,
) -> PyResult<T> {
    py.detach(|| catch_unwind(AssertUnwindSafe(f)))
        .map_err(|payload| {
            TrunkKinematicsError::new_err(format!("internal error: {}", panic_message(payload)))
        })?
        .map_err(to_py)
}

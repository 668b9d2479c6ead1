//! The one exception policy of the binding, applied here and nowhere else:
//!
//! - a file that cannot be read or written (core [`Error::Io`]) raises `OSError`, as the
//!   subclass Python itself would use for that failure: `FileNotFoundError` for a missing file,
//!   `PermissionError`, `IsADirectoryError`, ... (pyo3's mapping of [`std::io::ErrorKind`]);
//! - every other core error is a problem with the input and raises `ValueError`, with the
//!   core's message naming the argument (and link, or file with line and column);
//! - a Rust panic is caught and becomes `TrunkKinematicsError` (a `RuntimeError`: a bug),
//!   never an abort.
//!
//! Validation done in the binding itself (shapes, dtypes, argument types) raises `ValueError`
//! too, made by [`invalid`]: the extractors of [`crate::convert`] (`f64_array`, `float_arg`,
//! `integer_arg`, `str_arg`, `choice_arg`, `bool_arg`, `path_arg`, ...) take every argument as
//! a Python object and convert it there, so that a str for `tol` or a negative `max_iter` is a
//! `ValueError`, not pyo3's `TypeError`/`OverflowError`. Only a wrong keyword or number of
//! arguments raises `TypeError`, from Python's own call machinery.

use std::ops::ControlFlow;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use trunk_kinematics::Error;

pyo3::create_exception!(
    trunk_kinematics,
    TrunkKinematicsError,
    PyRuntimeError,
    "An internal failure (a bug). Bad input raises ``ValueError``; unreadable or unwritable\nrobot files raise ``OSError``; only a wrong keyword or number of arguments raises\n``TypeError``."
);

/// A bad argument found by the binding itself: `ValueError` with `message`, which starts with
/// the argument's name.
pub fn invalid(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// Map a core error to a Python exception: `OSError` (or the subclass for its kind) for
/// [`Error::Io`], `ValueError` for everything else.
pub fn to_py(err: Error) -> PyErr {
    match &err {
        Error::Io { kind, .. } => PyErr::from(std::io::Error::new(*kind, err.to_string())),
        Error::OutOfMemory { .. } => pyo3::exceptions::PyMemoryError::new_err(err.to_string()),
        _ => invalid(err.to_string()),
    }
}

fn panic_message(payload: Box<dyn std::any::Any + Send>) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Run core code with the GIL held, mapping errors and catching panics.
pub fn guard<T>(f: impl FnOnce() -> Result<T, Error>) -> PyResult<T> {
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
    f: impl FnOnce() -> Result<T, Error> + Send,
) -> PyResult<T> {
    py.detach(|| catch_unwind(AssertUnwindSafe(f)))
        .map_err(|payload| {
            TrunkKinematicsError::new_err(format!("internal error: {}", panic_message(payload)))
        })?
        .map_err(to_py)
}

/// Ctrl-C during long core work: the core calls back between pieces of its work (small enough
/// for an interruption to be prompt) on the thread that released the GIL, and [`Signals::check`] takes the
/// GIL back there to run Python's signal handlers, at most every [`Signals::EVERY`]; an
/// exception from a handler (`KeyboardInterrupt`) stops the work, and [`Signals::result`]
/// raises it once the core has returned.
pub struct Signals {
    last: Instant,
    raised: Option<PyErr>,
}

impl Default for Signals {
    fn default() -> Signals {
        Signals::new()
    }
}

impl Signals {
    /// The longest wait between two checks for signals (and the shortest: the GIL is not taken
    /// back more often).
    pub const EVERY: Duration = Duration::from_millis(20);

    /// No check yet; the first comes [`Signals::EVERY`] after this.
    pub fn new() -> Signals {
        Signals {
            last: Instant::now(),
            raised: None,
        }
    }

    /// Between two pieces of the core's work: `Break` once a signal handler has raised.
    pub fn check(&mut self) -> ControlFlow<()> {
        if self.raised.is_some() {
            return ControlFlow::Break(());
        }
        if self.last.elapsed() < Self::EVERY {
            return ControlFlow::Continue(());
        }
        self.last = Instant::now();
        match Python::attach(|py| py.check_signals()) {
            Ok(()) => ControlFlow::Continue(()),
            Err(e) => {
                self.raised = Some(e);
                ControlFlow::Break(())
            }
        }
    }

    /// The exception a signal handler raised during the work, if any.
    pub fn result(self) -> PyResult<()> {
        self.raised.map_or(Ok(()), Err)
    }
}

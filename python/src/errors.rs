//! Library errors as Python exceptions, and the guard that keeps panics on
//! the Rust side.

use std::panic::{AssertUnwindSafe, catch_unwind};

use glider::app::{AppError, IoError};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

/// A file that cannot be read is an `OSError` (`FileNotFoundError` when it
/// is missing); every other input error a `ValueError`; the message is the
/// CLI's.
pub fn io_error(e: IoError) -> PyErr {
    match &e {
        IoError::Read { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(e.to_string())
        }
        IoError::Read { .. } | IoError::Write { .. } => PyOSError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// A file error as [`io_error`] says; other bad input a `ValueError`; a
/// failure past the input a `RuntimeError`.
pub fn app_error(e: AppError) -> PyErr {
    match e {
        AppError::Io(io) => io_error(io),
        e if e.is_output() => PyRuntimeError::new_err(e.to_string()),
        e => PyValueError::new_err(e.to_string()),
    }
}

/// A `ValueError` with this message.
pub fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// Runs `f` without the GIL, so other Python threads run meanwhile; a
/// panic in it becomes a `RuntimeError` instead of unwinding into Python.
pub fn detached<T: Send>(py: Python<'_>, what: &str, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    py.detach(|| catch_unwind(AssertUnwindSafe(f)))
        .map_err(|p| {
            let why = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            PyRuntimeError::new_err(format!("{what}: internal error (please report it): {why}"))
        })
}

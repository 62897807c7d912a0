//! Errors across the boundary: one line, as the CLI prints them.

use pyo3::PyErr;
use pyo3::exceptions::{PyRuntimeError, PyValueError};

/// The cause chain of `e` on one line, as the CLI prints it.
pub use nswrist_sim::one_line;

/// A library error as a `ValueError` (bad input).
pub fn value_error(e: &(dyn std::error::Error + 'static)) -> PyErr {
    PyValueError::new_err(one_line(e))
}

/// A library error with a context in front (`context: error`), as a `ValueError`.
pub fn value_error_in(context: &str, e: &(dyn std::error::Error + 'static)) -> PyErr {
    PyValueError::new_err(format!("{context}: {}", one_line(e)))
}

/// A bad-input message as a `ValueError`.
pub fn bad(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// A check that ran and failed (the CLI's exit code 1), as a `RuntimeError`.
pub fn failed(message: impl Into<String>) -> PyErr {
    PyRuntimeError::new_err(message.into())
}

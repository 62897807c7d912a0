//! Errors across the boundary: one line, as the CLI prints them.

use pyo3::PyErr;
use pyo3::exceptions::{PyRuntimeError, PyValueError};

/// The cause chain of `e` on one line, each cause once (a layer's message may already
/// quote the error it wraps): the rule of the CLI's `one_line`, on `std::error::Error`
/// rather than on an `anyhow::Error`, so the same error prints the same text.
pub fn one_line(e: &(dyn std::error::Error + 'static)) -> String {
    let mut line = String::new();
    let mut cause = Some(e);
    while let Some(c) = cause {
        let text = c.to_string();
        if !line.contains(&text) {
            if !line.is_empty() {
                line.push_str(": ");
            }
            line.push_str(&text);
        }
        cause = c.source();
    }
    line.replace('\n', " ")
}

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

//! `nswrist._nswrist`: the compiled half of the Python package `nswrist` (PyO3, abi3 for
//! CPython ≥ 3.9), with NumPy arrays in and out.
//!
//! It holds no algorithm: every number comes from the library crates (`nswrist-kinematics`
//! for eqs. 5–11, `nswrist-model` for the chain form of eq. 17, `nswrist-sim`,
//! `nswrist-plan`, `nswrist-calib`, `nswrist-validate`, `nswrist-design`), called as the `nswrist` CLI calls
//! them, so a Python result equals the CLI's bit for bit. The pure-Python front end
//! (`python/nswrist/__init__.py`) adds `Run`, keyword overrides and JSON-to-dict
//! conversions; `python/nswrist/__init__.pyi` types both halves.
//!
//! # Invariants
//! - Bad input raises `ValueError` with the CLI's one-line message (the error's cause chain
//!   joined by `: `, see [`errors::one_line`]); a check that ran and failed (a refused
//!   calibration) raises `RuntimeError`, the CLI's exit code 1. Nothing panics across the
//!   boundary: no `unwrap` on input, and PyO3 turns any panic into an exception.
//! - The GIL is released (`Python::detach`) around every loop over samples, run or
//!   trial, so Python threads and Dask workers run in parallel.
//! - Same input, same bytes: the bindings add no randomness and no thread-dependent
//!   order.
//!
//! # Building without libpython at link time
//! PyO3 ≥ 0.28 deprecates its `extension-module` feature: maturin (and setuptools-rust)
//! set `PYO3_BUILD_EXTENSION_MODULE`, which tells PyO3's build script not to link
//! libpython, as an extension module must not. Under plain `cargo`, this crate is a
//! `cdylib` with `test = false` and `doctest = false`, so `cargo test --workspace` builds
//! no test binary of it and nothing that needs libpython is linked for a test; `cargo
//! clippy --all-targets` only type-checks it. Its tests are the pytest suite in `tests/`.
#![deny(missing_docs)]

mod array;
mod calibrate;
mod design;
mod errors;
mod kinematics;
mod plan;
mod simulate;
mod validate;

use pyo3::prelude::*;

/// The compiled module `nswrist._nswrist`; `nswrist` re-exports it.
#[pymodule]
fn _nswrist(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<kinematics::Geometry>()?;
    m.add_class::<kinematics::Estimator>()?;
    m.add_function(wrap_pyfunction!(kinematics::ik, m)?)?;
    m.add_function(wrap_pyfunction!(kinematics::jacobian, m)?)?;
    m.add_function(wrap_pyfunction!(kinematics::to_chain, m)?)?;
    m.add_function(wrap_pyfunction!(kinematics::from_chain, m)?)?;
    m.add_class::<simulate::RunRecord>()?;
    m.add_function(wrap_pyfunction!(simulate::run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::write_run, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::builtin_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate::calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(validate::validate_partial, m)?)?;
    m.add_function(wrap_pyfunction!(validate::report_of, m)?)?;
    m.add_function(wrap_pyfunction!(validate::write_report_files, m)?)?;
    m.add_function(wrap_pyfunction!(design::workspace_partial, m)?)?;
    m.add_function(wrap_pyfunction!(design::workspace_result, m)?)?;
    m.add_function(wrap_pyfunction!(design::design_json, m)?)?;
    Ok(())
}

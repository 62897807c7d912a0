//! The Monte Carlo validation (`nswrist validate`), its shards, merge and report files.

use std::path::PathBuf;

use nswrist_report::OutputSet;
use nswrist_validate::{Config, Partial};
use pyo3::prelude::*;

use crate::errors::{bad, value_error};
use crate::simulate::load_located;

/// Run the validation, or one shard `(index, count)` of it; returns the partial result
/// as JSON (private: `nswrist.validate` is the front end).
#[pyfunction]
#[pyo3(signature = (samples, seed, shard, scenario, quick))]
pub fn validate_partial(
    py: Python<'_>,
    samples: u64,
    seed: u64,
    shard: Option<(u64, u64)>,
    scenario: &str,
    quick: bool,
) -> PyResult<String> {
    let mut cfg = Config::with_mode(samples, seed, quick).map_err(|e| value_error(&e))?;
    cfg.base = load_located(scenario, &[])?.0;
    if let Some((i, n)) = shard {
        cfg.shard =
            nswrist_validate::parse_shard(&format!("{i}/{n}")).map_err(|e| value_error(&e))?;
    }
    let progress = |_: &str, _: u64, _: u64| {};
    let partial = py
        .detach(|| nswrist_validate::run(&cfg, &progress))
        .map_err(|e| value_error(&e))?;
    serde_json::to_string(&partial).map_err(|e| value_error(&e))
}

/// The partials (JSON texts) merged, refused unless every shard is there: the checks of
/// `nswrist validate merge`, each partial named by its position.
fn merged(parts: &[String]) -> PyResult<Partial> {
    if parts.is_empty() {
        return Err(bad("partials: give at least one partial result"));
    }
    let parts: Vec<(String, Partial)> = parts
        .iter()
        .enumerate()
        .map(|(k, text)| {
            let origin = format!("partials[{k}]");
            let p = Partial::from_json(&origin, text).map_err(|e| value_error(&e))?;
            Ok((origin, p))
        })
        .collect::<PyResult<_>>()?;
    nswrist_validate::merge(&parts).map_err(|e| value_error(&e))
}

/// The report.json text of the merged partials (JSON texts).
#[pyfunction]
pub fn report_of(py: Python<'_>, parts: Vec<String>) -> PyResult<String> {
    let partial = merged(&parts)?;
    let report = py.detach(|| nswrist_validate::report(&partial));
    let mut json = serde_json::to_string_pretty(&report).map_err(|e| value_error(&e))?;
    json.push('\n');
    Ok(json)
}

/// Write report.json, report.md and the figures of the merged partials into `out`, the
/// files `nswrist validate` writes; returns the file names, in the CLI's order.
#[pyfunction]
pub fn write_report_files(
    py: Python<'_>,
    parts: Vec<String>,
    out: PathBuf,
) -> PyResult<Vec<String>> {
    let partial = merged(&parts)?;
    let files = py.detach(|| nswrist_report::validation_files(&partial).map(|(_, f)| f));
    let files = files.map_err(|e| value_error(&e))?;
    let names: Vec<String> = files.iter().map(|(n, _)| n.clone()).collect();
    // As the CLI writes them: all together, never through a symlink.
    let written = py.detach(|| {
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let mut set = OutputSet::create(&out, &names)?;
        for (name, bytes) in &files {
            set.put(name, bytes)?;
        }
        set.commit()
    });
    written.map_err(|e| crate::simulate::write_error(&e.into()))?;
    Ok(names)
}

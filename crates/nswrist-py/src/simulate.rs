//! Scenario runs: the trace as NumPy columns, the summary and the resolved scenario, and
//! the files of `nswrist simulate --out DIR`, written by the same `nswrist_report`
//! writer as the CLI's.

use std::path::PathBuf;

use nswrist_report::{ReportError, RunOutput};
use nswrist_sim::{
    BUILTIN, RunSummary, Scenario, ScenarioSource, Simulation, TraceColumns, TraceRow,
};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{bad, value_error, value_error_in};
use crate::kinematics::Geometry;

/// A scenario by built-in name or file path, with overrides applied: the CLI's
/// `--scenario` rule, with its messages.
pub fn load_located(
    spec: &str,
    overrides: &[(String, String)],
) -> PyResult<(Scenario, ScenarioSource)> {
    Scenario::load(spec, overrides).map_err(|e| value_error(&e))
}

/// A scenario given as a table (a dict with the TOML file's structure, passed as JSON).
fn from_table(json: &str, overrides: &[(String, String)]) -> PyResult<(Scenario, ScenarioSource)> {
    let table: toml::Table = serde_json::from_str(json)
        .map_err(|e| value_error_in("scenario dict: not a TOML table", &e))?;
    let text = toml::to_string(&table)
        .map_err(|e| value_error_in("scenario dict: not a TOML table", &e))?;
    Scenario::parse(&text, "<dict>", overrides).map_err(|e| value_error(&e))
}

/// The built-in scenarios: (name, description, TOML text).
#[pyfunction]
pub fn builtin_scenarios() -> Vec<(&'static str, &'static str, &'static str)> {
    BUILTIN.iter().map(|b| (b.name, b.about, b.toml)).collect()
}

/// What a run's files need beside its trace: the resolved scenario, the summary and
/// the trace's columns (private: held by `nswrist.Run` for `Run.write`).
#[derive(Debug)]
#[pyclass(frozen, module = "nswrist._nswrist")]
pub struct RunRecord {
    scenario: Scenario,
    summary: RunSummary,
    columns: TraceColumns,
}

/// A float column of trace.csv: its name, how to read it from a row and how to set it.
type Field = (&'static str, fn(&TraceRow) -> f64, fn(&mut TraceRow, f64));

/// Every float column of trace.csv (`stage` and the [`COUNTS`] are integers, the
/// fault flags [`FLAGS`] booleans).
const FIELDS: [Field; 21] = [
    ("t", |r| r.t, |r, x| r.t = x),
    ("alpha", |r| r.euler[0], |r, x| r.euler[0] = x),
    ("beta", |r| r.euler[1], |r, x| r.euler[1] = x),
    ("gamma", |r| r.euler[2], |r, x| r.euler[2] = x),
    ("z1", |r| r.z[0], |r, x| r.z[0] = x),
    ("z2", |r| r.z[1], |r, x| r.z[1] = x),
    ("z3", |r| r.z[2], |r, x| r.z[2] = x),
    ("v1", |r| r.v[0], |r, x| r.v[0] = x),
    ("v2", |r| r.v[1], |r, x| r.v[1] = x),
    ("u1", |r| r.u[0], |r, x| r.u[0] = x),
    ("u2", |r| r.u[1], |r, x| r.u[1] = x),
    ("disturbance", |r| r.disturbance, |r, x| r.disturbance = x),
    ("d1", |r| r.lengths[0], |r, x| r.lengths[0] = x),
    ("d2", |r| r.lengths[1], |r, x| r.lengths[1] = x),
    ("d1_dot", |r| r.limb_rates[0], |r, x| r.limb_rates[0] = x),
    ("d2_dot", |r| r.limb_rates[1], |r, x| r.limb_rates[1] = x),
    ("alpha_est", |r| r.estimate[0], |r, x| r.estimate[0] = x),
    ("beta_est", |r| r.estimate[1], |r, x| r.estimate[1] = x),
    ("gamma_est", |r| r.estimate[2], |r, x| r.estimate[2] = x),
    (
        "uncertainty",
        |r| r.estimation.uncertainty,
        |r, x| r.estimation.uncertainty = x,
    ),
    (
        "drive_residual",
        |r| r.drive.residual,
        |r, x| r.drive.residual = x,
    ),
];

/// A flag column of trace.csv (0 or 1 there, a NumPy bool here): its name, how to read
/// it from a row and how to set it.
type Flag = (&'static str, fn(&TraceRow) -> bool, fn(&mut TraceRow, bool));

/// The estimator's fault flags among the `estimation` columns, and the drive-fault
/// guard's.
const FLAGS: [Flag; 4] = [
    (
        "reading_missing",
        |r| r.estimation.reading_missing,
        |r, x| r.estimation.reading_missing = x,
    ),
    (
        "outlier_rejected",
        |r| r.estimation.outlier_rejected,
        |r, x| r.estimation.outlier_rejected = x,
    ),
    (
        "estimate_lost",
        |r| r.estimation.estimate_lost,
        |r, x| r.estimation.estimate_lost = x,
    ),
    ("drive_fault", |r| r.drive.fault, |r, x| r.drive.fault = x),
];

/// A count column of trace.csv (an int64 array here): its name, its range, how to read
/// it from a row and how to set it (the value within the range).
type Count = (
    &'static str,
    core::ops::RangeInclusive<i64>,
    fn(&TraceRow) -> i64,
    fn(&mut TraceRow, i64),
);

/// The count columns: samples without a correction, and the limb the guard judged
/// failed.
const COUNTS: [Count; 2] = [
    (
        "prediction_only",
        0..=u32::MAX as i64,
        |r| i64::from(r.estimation.prediction_only),
        |r, x| r.estimation.prediction_only = x as u32,
    ),
    (
        "failed_limb",
        0..=2,
        |r| i64::from(r.drive.limb),
        |r, x| r.drive.limb = x as u8,
    ),
];

fn flag(name: &str) -> Option<&'static Flag> {
    FLAGS.iter().find(|f| f.0 == name)
}

fn count(name: &str) -> Option<&'static Count> {
    COUNTS.iter().find(|c| c.0 == name)
}

fn field(name: &str) -> PyResult<&'static Field> {
    FIELDS
        .iter()
        .find(|f| f.0 == name)
        .ok_or_else(|| bad(format!("trace column {name} is unknown to this build")))
}

/// A writer error as Python sees it: `OSError` when the file system failed, else
/// `ValueError` (an unsafe target, a bad trace rate).
pub fn write_error(e: &ReportError) -> PyErr {
    if e.is_io() {
        PyOSError::new_err(nswrist_sim::one_line(e))
    } else {
        value_error(e)
    }
}

/// Run a scenario (private: `nswrist.simulate` is the front end). Exactly one of `spec`
/// (a built-in name or a path) and `table_json` is given. With `out`, the run's files go
/// there as `nswrist simulate --out` writes them. Returns (trace columns as a dict of
/// arrays, summary.json text, resolved scenario TOML, the run's record).
#[pyfunction]
#[pyo3(signature = (
    spec, table_json, overrides, geometry = None, true_geometry = None, out = None,
    trace_rate = None,
))]
#[allow(clippy::too_many_arguments)]
pub fn run_scenario<'py>(
    py: Python<'py>,
    spec: Option<&str>,
    table_json: Option<&str>,
    overrides: Vec<(String, String)>,
    geometry: Option<PyRef<'py, Geometry>>,
    true_geometry: Option<PyRef<'py, Geometry>>,
    out: Option<PathBuf>,
    trace_rate: Option<f64>,
) -> PyResult<(Bound<'py, PyDict>, String, String, RunRecord)> {
    let (mut scenario, source) = match (spec, table_json) {
        (Some(s), None) => load_located(s, &overrides)?,
        (None, Some(t)) => from_table(t, &overrides)?,
        _ => return Err(bad("scenario: give a name, a path or a dict")),
    };
    if let Some(g) = geometry {
        scenario.geometry = Some(g.inner.clone());
    }
    if let Some(g) = true_geometry {
        scenario.true_geometry = Some(g.inner.clone());
    }
    let sim = Simulation::new(&scenario, nswrist_sim::Record::Summary)
        .map_err(|e| value_error(&source.locate(e)))?;
    let resolved = sim.resolved_scenario().clone();
    let resolved_toml = resolved.to_toml_string().map_err(|e| value_error(&e))?;
    let columns = sim.columns();
    let mut files = match &out {
        Some(dir) => {
            Some(RunOutput::for_simulation(dir, &sim, trace_rate).map_err(|e| write_error(&e))?)
        }
        None => None,
    };
    let (rows, summary) = py.detach(|| {
        let mut rows: Vec<TraceRow> = Vec::with_capacity(sim.samples() + 1);
        let summary = sim.try_run_with(|row| {
            rows.push(*row);
            match files.as_mut() {
                Some(f) => f.push(row),
                None => Ok(()),
            }
        });
        (rows, summary)
    });
    let summary =
        summary.map_err(|e| PyOSError::new_err(format!("cannot write trace.csv: {e}")))?;
    if let Some(files) = files {
        py.detach(|| files.finish(&summary))
            .map_err(|e| write_error(&e))?;
    }
    let mut json = serde_json::to_string_pretty(&summary).map_err(|e| value_error(&e))?;
    json.push('\n');

    let trace = PyDict::new(py);
    for name in columns.names() {
        if name == "stage" {
            let stage: Vec<i64> = rows.iter().map(|r| i64::from(r.stage)).collect();
            trace.set_item(name, PyArray1::from_vec(py, stage))?;
            continue;
        }
        if let Some((_, _, get, _)) = count(name) {
            let values: Vec<i64> = rows.iter().map(get).collect();
            trace.set_item(name, PyArray1::from_vec(py, values))?;
            continue;
        }
        if let Some((_, get, _)) = flag(name) {
            let flags: Vec<bool> = rows.iter().map(get).collect();
            trace.set_item(name, PyArray1::from_vec(py, flags))?;
            continue;
        }
        let get = field(name)?.1;
        let column: Vec<f64> = rows.iter().map(get).collect();
        trace.set_item(name, PyArray1::from_vec(py, column))?;
    }
    let record = RunRecord {
        scenario: resolved,
        summary,
        columns,
    };
    Ok((trace, json, resolved_toml, record))
}

/// Write the files of a run (private: `nswrist.Run.write` is the front end) from its
/// record and its trace columns, as `nswrist simulate --out DIR` writes them. Returns the
/// file names, in the CLI's order.
#[pyfunction]
#[pyo3(signature = (record, trace, out, trace_rate = None))]
pub fn write_run(
    py: Python<'_>,
    record: PyRef<'_, RunRecord>,
    trace: &Bound<'_, PyDict>,
    out: PathBuf,
    trace_rate: Option<f64>,
) -> PyResult<Vec<&'static str>> {
    let mut floats: Vec<(&'static Field, Vec<f64>)> = Vec::new();
    let mut flags: Vec<(&'static Flag, Vec<bool>)> = Vec::new();
    let mut stage: Option<Vec<u8>> = None;
    let mut counts: Vec<(&'static Count, Vec<i64>)> = Vec::new();
    let mut rows: Option<usize> = None;
    for name in record.columns.names() {
        let column = trace
            .get_item(name)?
            .ok_or_else(|| bad(format!("trace: the column `{name}` is missing")))?;
        let len = if name == "stage" {
            let a: PyReadonlyArray1<'_, i64> = column
                .extract()
                .map_err(|_| bad("trace: `stage` must be a one-dimensional int64 array"))?;
            let values = a
                .as_array()
                .iter()
                .map(|&s| u8::try_from(s))
                .collect::<Result<Vec<u8>, _>>()
                .map_err(|_| bad("trace: a `stage` is outside 0..=255"))?;
            let len = values.len();
            stage = Some(values);
            len
        } else if let Some(c) = count(name) {
            let a: PyReadonlyArray1<'_, i64> = column.extract().map_err(|_| {
                bad(format!(
                    "trace: `{name}` must be a one-dimensional int64 array"
                ))
            })?;
            let values = a.as_array().to_vec();
            let range = &c.1;
            if let Some(v) = values.iter().find(|v| !range.contains(v)) {
                return Err(bad(format!(
                    "trace: a `{name}` of {v} is outside {}..={}",
                    range.start(),
                    range.end()
                )));
            }
            let len = values.len();
            counts.push((c, values));
            len
        } else if let Some(f) = flag(name) {
            let a: PyReadonlyArray1<'_, bool> = column.extract().map_err(|_| {
                bad(format!(
                    "trace: `{name}` must be a one-dimensional bool array"
                ))
            })?;
            let values = a.as_array().to_vec();
            let len = values.len();
            flags.push((f, values));
            len
        } else {
            let a: PyReadonlyArray1<'_, f64> = column.extract().map_err(|_| {
                bad(format!(
                    "trace: `{name}` must be a one-dimensional float64 array"
                ))
            })?;
            let values = a.as_array().to_vec();
            let len = values.len();
            floats.push((field(name)?, values));
            len
        };
        match rows {
            Some(n) if n != len => {
                return Err(bad(format!(
                    "trace: `{name}` has {len} rows, the columns before it {n}"
                )));
            }
            _ => rows = Some(len),
        }
    }
    let rows = rows.unwrap_or(0);
    let mut files = RunOutput::new(&out, &record.scenario, record.columns, trace_rate)
        .map_err(|e| write_error(&e))?;
    let names = files.names().to_vec();
    let summary = &record.summary;
    py.detach(|| {
        for k in 0..rows {
            let mut row = TraceRow::default();
            for ((_, _, set), values) in &floats {
                set(&mut row, values[k]);
            }
            if let Some(s) = &stage {
                row.stage = s[k];
            }
            for ((_, _, set), values) in &flags {
                set(&mut row, values[k]);
            }
            for ((_, _, _, set), values) in &counts {
                set(&mut row, values[k]);
            }
            files.push(&row).map_err(|e| {
                ReportError::Output(nswrist_report::OutputError::Io {
                    path: out.join(nswrist_report::RUN_FILES[0]),
                    source: e,
                })
            })?;
        }
        files.finish(summary)
    })
    .map_err(|e| write_error(&e))?;
    Ok(names)
}

//! Scenario runs: the trace as NumPy columns, the summary and the resolved scenario.

use nswrist_sim::{BUILTIN, Scenario, ScenarioSource, Simulation, TraceRow};
use numpy::PyArray1;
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
    BUILTIN.to_vec()
}

/// Run a scenario (private: `nswrist.simulate` is the front end). Exactly one of `spec`
/// (a built-in name or a path) and `table_json` is given. Returns (trace columns as a
/// dict of arrays, summary.json text, resolved scenario TOML).
#[pyfunction]
#[pyo3(signature = (spec, table_json, overrides, geometry = None, true_geometry = None))]
pub fn run_scenario<'py>(
    py: Python<'py>,
    spec: Option<&str>,
    table_json: Option<&str>,
    overrides: Vec<(String, String)>,
    geometry: Option<PyRef<'py, Geometry>>,
    true_geometry: Option<PyRef<'py, Geometry>>,
) -> PyResult<(Bound<'py, PyDict>, String, String)> {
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
    let resolved = sim
        .resolved_scenario()
        .to_toml_string()
        .map_err(|e| value_error(&e))?;
    let columns = sim.columns();
    let (rows, summary) = py.detach(|| {
        let mut rows: Vec<TraceRow> = Vec::with_capacity(sim.samples() + 1);
        let summary = sim.run_with(|row| {
            rows.push(*row);
            Ok::<(), std::convert::Infallible>(())
        });
        (rows, summary)
    });
    let summary = match summary {
        Ok(s) => s,
        Err(never) => match never {},
    };
    let mut json = serde_json::to_string_pretty(&summary).map_err(|e| value_error(&e))?;
    json.push('\n');

    let trace = PyDict::new(py);
    for name in columns.names() {
        if name == "stage" {
            let stage: Vec<i64> = rows.iter().map(|r| i64::from(r.stage)).collect();
            trace.set_item(name, PyArray1::from_vec(py, stage))?;
            continue;
        }
        let pick: fn(&TraceRow) -> f64 = match name {
            "t" => |r| r.t,
            "alpha" => |r| r.euler[0],
            "beta" => |r| r.euler[1],
            "gamma" => |r| r.euler[2],
            "z1" => |r| r.z[0],
            "z2" => |r| r.z[1],
            "z3" => |r| r.z[2],
            "v1" => |r| r.v[0],
            "v2" => |r| r.v[1],
            "u1" => |r| r.u[0],
            "u2" => |r| r.u[1],
            "disturbance" => |r| r.disturbance,
            "d1" => |r| r.lengths[0],
            "d2" => |r| r.lengths[1],
            "d1_dot" => |r| r.limb_rates[0],
            "d2_dot" => |r| r.limb_rates[1],
            "alpha_est" => |r| r.estimate[0],
            "beta_est" => |r| r.estimate[1],
            "gamma_est" => |r| r.estimate[2],
            other => {
                return Err(bad(format!(
                    "trace column {other} is unknown to this build"
                )));
            }
        };
        let column: Vec<f64> = rows.iter().map(pick).collect();
        trace.set_item(name, PyArray1::from_vec(py, column))?;
    }
    Ok((trace, json, resolved))
}

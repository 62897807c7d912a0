//! Rest-to-rest planning (`nswrist plan`): the plan sampled as NumPy columns.

use nswrist_geometry::Euler;
use nswrist_plan::{Objective, PlanLimits, PlanRequest, verify};
use numpy::{AllowTypeChange, PyArrayLikeDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::array::{Records, json_loads, to_numpy};
use crate::errors::{bad, value_error};
use crate::kinematics::{Geometry, geometry_or_default};

fn pose(a: &PyArrayLikeDyn<'_, f64, AllowTypeChange>, name: &'static str) -> PyResult<Euler> {
    let r = Records::read(a, 3, name)?;
    if !r.single {
        return Err(bad(format!("{name}: expected one orientation, shape (3,)")));
    }
    r.check_finite()?;
    Ok(Euler::from_array(r.row(0)))
}

/// Plan a feasible rest-to-rest motion between two orientations, as `nswrist plan`.
///
/// Returns a dict: the columns of plan.csv as arrays (`t` s, `alpha`, `beta`, `gamma`
/// rad, `v1`, `v2` rad/s, `d1`, `d2` m, `d1_dot`, `d2_dot` m/s, `v1_dot`, `v2_dot`
/// rad/s²) under "columns", and the fields of plan.json (durations s, energy rad²/s,
/// peaks, limits).
#[pyfunction]
#[pyo3(signature = (
    start, goal, time = None, objective = "energy", rate = 1000.0, geometry = None,
    c = PlanLimits::default().c, v1_max = PlanLimits::default().v1_max,
    v2_max = PlanLimits::default().v2_max, a1_max = PlanLimits::default().a1_max,
    a2_max = PlanLimits::default().a2_max, margin = PlanLimits::default().margin,
    stroke = None, limb_speed_max = None,
))]
#[allow(clippy::too_many_arguments)]
pub fn plan<'py>(
    py: Python<'py>,
    start: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    goal: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    time: Option<f64>,
    objective: &str,
    rate: f64,
    geometry: Option<PyRef<'py, Geometry>>,
    c: f64,
    v1_max: f64,
    v2_max: f64,
    a1_max: f64,
    a2_max: f64,
    margin: f64,
    stroke: Option<(f64, f64)>,
    limb_speed_max: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let objective = match objective {
        "feasible" => Objective::Feasible,
        "energy" => Objective::Energy,
        "time" => Objective::Time,
        other => {
            return Err(bad(format!(
                "objective: `{other}` is not one of feasible, energy, time"
            )));
        }
    };
    let from = pose(&start, "start")?;
    let to = pose(&goal, "goal")?;
    let request = PlanRequest {
        start: from,
        goal: to,
        time,
        objective,
        rate,
        limits: PlanLimits {
            c,
            v1_max,
            v2_max,
            a1_max,
            a2_max,
            margin,
        },
        stroke: stroke.map(|(lo, hi)| [lo, hi]),
        limb_speed_max,
    };
    // The checks and messages of `nswrist plan`.
    request.check().map_err(|e| value_error(&e))?;
    let g = geometry_or_default(geometry);
    let limits = request.limits;
    let solved = py.detach(|| request.solve(&g));
    let plan = solved.map_err(|e| value_error(&e))?;
    let duration = plan.duration();
    // Rows at k/rate up to the first at or past T, and the secant limb rates to hold
    // until the next row: the CLI's plan.csv.
    let (columns, checks) = py.detach(|| {
        let mut columns: [Vec<f64>; 12] = Default::default();
        for row in plan.table(&g, rate) {
            for (c, x) in columns.iter_mut().zip(row) {
                c.push(x);
            }
        }
        let checks = verify(&plan);
        (columns, (checks.replay.max_error, checks.limit_ratio))
    });
    let p = plan.peaks();
    let summary = serde_json::json!({
        "from": from.to_array(),
        "to": to.to_array(),
        "objective": objective.name(),
        "duration": duration,
        "energy": plan.energy(),
        "shortest_duration": plan.shortest_duration(),
        "lower_bound_duration": plan.lower_bound_duration(),
        "iterations": plan.iterations(),
        "replay_residual": checks.0,
        "limit_ratio": checks.1,
        "sweeps": plan.sweeps().len(),
        "limits": limits,
        "max_abs_alpha": p.alpha,
        "max_abs_beta": p.beta,
        "max_abs_v1": p.v1,
        "max_abs_v2": p.v2,
        "max_abs_a1": p.a1,
        "max_abs_a2": p.a2,
        "rows": columns[0].len(),
    });
    let out = json_loads(py, &summary.to_string())?.cast_into::<PyDict>()?;
    let table = PyDict::new(py);
    let names = [
        "t", "alpha", "beta", "gamma", "v1", "v2", "d1", "d2", "d1_dot", "d2_dot", "v1_dot",
        "v2_dot",
    ];
    for (name, column) in names.into_iter().zip(columns) {
        let len = column.len();
        table.set_item(name, to_numpy(py, column, &[len])?)?;
    }
    out.set_item("columns", table)?;
    Ok(out)
}

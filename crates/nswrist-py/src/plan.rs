//! Rest-to-rest planning (`nswrist plan`): the plan sampled as NumPy columns.

use nswrist_geometry::{Euler, Sig};
use nswrist_plan::{LimbLimits, Objective, PlanLimits, Planner, limit_ratio, replay};
use numpy::{AllowTypeChange, PyArrayLikeDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::array::{Records, json_loads, to_numpy};
use crate::errors::{bad, value_error};
use crate::kinematics::{Geometry, geometry_or_default};

/// The most rows a plan is sampled to (the CLI's limit).
const MAX_ROWS: f64 = 1e7;
/// RK4 steps per second of the replay check (the CLI's).
const REPLAY_RATE: f64 = 4000.0;
/// Samples per second of the limit check (the CLI's).
const RESAMPLE_RATE: f64 = 20_000.0;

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
    if !(rate.is_finite() && rate > 0.0) {
        return Err(bad(format!(
            "--rate: {rate} must be a positive number of rows per second"
        )));
    }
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
    let asked = match (time, objective) {
        (Some(t), _) => t,
        (None, Objective::Time) => 1.0,
        (None, _) => {
            return Err(bad(format!(
                "--time is required for --objective {}",
                objective.name()
            )));
        }
    };
    if !(asked.is_finite() && asked > 0.0) {
        return Err(bad(format!(
            "--time: {} must be a positive number of seconds",
            Sig(asked)
        )));
    }
    let from = pose(&start, "start")?;
    let to = pose(&goal, "goal")?;
    let g = geometry_or_default(geometry);
    let limits = PlanLimits {
        c,
        v1_max,
        v2_max,
        a1_max,
        a2_max,
        margin,
    };
    let mut planner = Planner::new(limits).map_err(|e| value_error(&e))?;
    match (stroke, limb_speed_max) {
        (Some((lo, hi)), Some(speed)) => {
            planner = planner
                .with_limbs(LimbLimits::new(&g, [lo, hi], speed).map_err(|e| value_error(&e))?);
        }
        (None, None) => {}
        _ => return Err(bad("--stroke and --limb-speed-max go together")),
    }
    let solved = py.detach(|| planner.solve(&from, &to, asked, objective));
    let plan = solved.map_err(|e| value_error(&e))?;
    let duration = plan.duration();
    if duration * rate > MAX_ROWS {
        return Err(bad(format!(
            "--time x --rate = {} rows is more than 1e7",
            Sig(duration * rate)
        )));
    }
    // Rows at k/rate up to the first at or past T, and the secant limb rates to hold
    // until the next row: the CLI's plan.csv.
    let (columns, checks) = py.detach(|| {
        let mut columns: [Vec<f64>; 12] = Default::default();
        for row in plan.table(&g, rate) {
            for (c, x) in columns.iter_mut().zip(row) {
                c.push(x);
            }
        }
        let steps = ((duration * REPLAY_RATE).ceil() as usize).max(2000);
        let dense = ((duration * RESAMPLE_RATE).ceil() as usize).max(20_000);
        (
            columns,
            (replay(&plan, steps).max_error, limit_ratio(&plan, dense)),
        )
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

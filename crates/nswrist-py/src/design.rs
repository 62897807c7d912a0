//! Workspace analysis and optimal design (`nswrist workspace`, `nswrist design`).

use std::path::PathBuf;

use nswrist_design::{
    DesignSpec, JointBounds, Objective, ParetoFigure, Sampling, Symmetry, WorkspaceMap,
    WorkspacePartial, WorkspaceRequest,
};
use nswrist_report::{OutputSet, WORKSPACE_MAP_FILE};
use pyo3::prelude::*;

use crate::array::to_numpy;
use crate::errors::{bad, value_error, value_error_in};
use crate::kinematics::{Geometry, geometry_or_default};

/// One shard `(index, count)` of the analysis (the whole of it without a shard), as the
/// JSON of `nswrist workspace --shard I/N` (private: `nswrist.workspace` is the front end).
#[pyfunction]
#[pyo3(signature = (geometry, c, grid, samples, seed, stroke, thresholds, shard))]
#[allow(clippy::too_many_arguments)]
pub fn workspace_partial(
    py: Python<'_>,
    geometry: Option<PyRef<'_, Geometry>>,
    c: f64,
    grid: (u64, u64, u64),
    samples: Option<u64>,
    seed: u64,
    stroke: (f64, f64),
    thresholds: Vec<f64>,
    shard: Option<(u64, u64)>,
) -> PyResult<String> {
    let g = geometry_or_default(geometry);
    let request = WorkspaceRequest {
        grid: [grid.0, grid.1, grid.2],
        samples,
        seed,
        thresholds,
        shard: shard.map(|(index, count)| format!("{index}/{count}")),
        ..WorkspaceRequest::new(c, [stroke.0, stroke.1])
    };
    let spec = request.spec().map_err(|e| value_error(&e))?;
    let shard = request.shard().map_err(|e| value_error(&e))?;
    let part = py.detach(|| nswrist_design::analyse_shard(&g, &spec, shard));
    serde_json::to_string(&part).map_err(|e| value_error(&e))
}

/// A map's name and its NumPy array.
type NamedArray<'py> = (String, Bound<'py, PyAny>);

fn merged(parts: &[String]) -> PyResult<WorkspaceMap> {
    if parts.is_empty() {
        return Err(bad("partials: give at least one partial result"));
    }
    let parts: Vec<WorkspacePartial> = parts
        .iter()
        .enumerate()
        .map(|(k, text)| {
            serde_json::from_str(text).map_err(|e| {
                value_error_in(
                    &format!("partials[{k}]: not a partial workspace result"),
                    &e,
                )
            })
        })
        .collect::<PyResult<_>>()?;
    nswrist_design::merge(&parts).map_err(|e| value_error(&e))
}

/// The merged partials' report (report.json's text), poses (n, 3) and maps, each of
/// shape (γ, β, α) on a grid or (n,) for a sample: condition, fk_condition, det, d1, d2,
/// speed, clearance. With `out`, also the files `nswrist workspace --out` writes, there.
#[pyfunction]
#[pyo3(signature = (parts, out=None))]
pub fn workspace_result<'py>(
    py: Python<'py>,
    parts: Vec<String>,
    out: Option<PathBuf>,
) -> PyResult<(String, Vec<NamedArray<'py>>)> {
    let map = merged(&parts)?;
    let (report, files) = py
        .detach(|| nswrist_report::workspace_files(&map))
        .map_err(|e| crate::simulate::write_error(&e))?;
    let mut json = serde_json::to_string_pretty(&report).map_err(|e| value_error(&e))?;
    json.push('\n');
    if let Some(out) = out {
        // As the CLI writes them: all together, never through a symlink.
        let written = py.detach(|| -> Result<(), nswrist_report::ReportError> {
            let mut names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
            names.insert(1, WORKSPACE_MAP_FILE);
            let mut set = OutputSet::create(&out, &names)?;
            for (name, bytes) in &files {
                set.put(name, bytes)?;
            }
            let mut csv = set.file(WORKSPACE_MAP_FILE)?;
            nswrist_report::write_map_csv(&map, &mut csv).map_err(|e| csv.error(e))?;
            set.stage(csv);
            Ok(set.commit()?)
        });
        written.map_err(|e| crate::simulate::write_error(&e))?;
    }
    let shape: Vec<usize> = match map.spec.sampling() {
        Sampling::Grid { alpha, beta, gamma } => {
            vec![gamma as usize, beta as usize, alpha as usize]
        }
        Sampling::Random { count, .. } => vec![count as usize],
    };
    let n = map.figures.len();
    let poses: Vec<f64> = (0..n as u64)
        .flat_map(|k| map.spec.pose(k).to_array())
        .collect();
    let column = |f: &dyn Fn(&nswrist_design::PoseFigures) -> f64| -> Vec<f64> {
        map.figures.iter().map(f).collect()
    };
    let mut arrays = vec![("poses".to_string(), to_numpy(py, poses, &[n, 3])?)];
    let maps: [(&str, Vec<f64>); 7] = [
        ("condition", column(&|f| f.condition)),
        ("fk_condition", column(&|f| f.fk_condition)),
        ("det", column(&|f| f.det)),
        ("d1", column(&|f| f.lengths[0])),
        ("d2", column(&|f| f.lengths[1])),
        ("speed", column(&|f| f.speed)),
        ("clearance", column(&|f| f.clearance)),
    ];
    for (name, data) in maps {
        arrays.push((name.to_string(), to_numpy(py, data, &shape)?));
    }
    Ok((json, arrays))
}

/// The design as the JSON `nswrist design --json` prints, and the geometry TOML it writes
/// (private: `nswrist.design` is the front end).
#[pyfunction]
#[pyo3(signature = (c, stroke, bounds, symmetry, min_separation, min_clearance, max_home_condition, target, objective, weights, seed, particles, iterations, polish, search_grid, check_grid, pareto, pareto_points))]
#[allow(clippy::too_many_arguments)]
pub fn design_json(
    py: Python<'_>,
    c: f64,
    stroke: (f64, f64),
    bounds: [(f64, f64); 5],
    symmetry: &str,
    min_separation: f64,
    min_clearance: f64,
    max_home_condition: f64,
    target: f64,
    objective: &str,
    weights: (f64, f64, f64),
    seed: u64,
    particles: u64,
    iterations: u64,
    polish: u64,
    search_grid: (u64, u64, u64),
    check_grid: (u64, u64, u64),
    pareto: Option<String>,
    pareto_points: u64,
) -> PyResult<(String, String)> {
    let pair = |p: (f64, f64)| [p.0, p.1];
    let grid = |(alpha, beta, gamma): (u64, u64, u64)| Sampling::Grid { alpha, beta, gamma };
    let spec = DesignSpec {
        bounds: JointBounds {
            base_radius: pair(bounds[0]),
            base_height: pair(bounds[1]),
            platform_radius: pair(bounds[2]),
            platform_height: pair(bounds[3]),
            angle: pair(bounds[4]),
        },
        symmetry: match symmetry {
            "mirror" => Symmetry::Mirror,
            "none" => Symmetry::None,
            other => {
                return Err(bad(format!(
                    "symmetry: expected \"mirror\" or \"none\", got {other:?}"
                )));
            }
        },
        min_separation,
        min_clearance,
        max_home_condition,
        target_condition: target,
        objective: match objective {
            "condition" => Objective::Condition,
            "mix" => Objective::Mix {
                condition: weights.0,
                stroke: weights.1,
                speed: weights.2,
            },
            other => {
                return Err(bad(format!(
                    "objective: expected \"condition\" or \"mix\", got {other:?}"
                )));
            }
        },
        seed,
        particles,
        iterations,
        polish_iterations: polish,
        search_grid: grid(search_grid),
        check_grid: grid(check_grid),
        ..DesignSpec::new(c, [stroke.0, stroke.1])
    };
    let pareto = match pareto.as_deref() {
        None => None,
        Some("stroke") => Some((ParetoFigure::Stroke, pareto_points)),
        Some("speed") => Some((ParetoFigure::Speed, pareto_points)),
        Some(other) => {
            return Err(bad(format!(
                "pareto: expected \"stroke\" or \"speed\", got {other:?}"
            )));
        }
    };
    let d = py
        .detach(|| nswrist_design::design(&spec, pareto))
        .map_err(|e| value_error(&e))?;
    let g =
        nswrist_geometry::Geometry::try_from(d.geometry.clone()).map_err(|e| value_error(&e))?;
    let json = serde_json::to_string(&d).map_err(|e| value_error(&e))?;
    Ok((json, nswrist_sim::geometry_to_toml_string(&g)))
}

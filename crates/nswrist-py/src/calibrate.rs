//! Kinematic calibration (`nswrist calibrate`) from NumPy arrays.

use nswrist_calib::{CalibOptions, CalibReport, Measurement, calibrate as fit};
use nswrist_geometry::{Euler, Sig};
use numpy::{AllowTypeChange, PyArrayLikeDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::array::{Records, json_loads};
use crate::errors::{bad, failed, one_line};
use crate::kinematics::{Geometry, geometry_or_default};

/// Fit the joints and encoder offsets to measured poses and readings, as
/// `nswrist calibrate`: `poses` (n, 3) of (α, β, γ) in rad, `readings` (n, 2) in m.
///
/// Returns the CLI's `--json` report as a dict (corrections and std in m, residuals in
/// m, singular values, rank, identified) with the fitted Geometry under "geometry".
/// Raises ValueError for bad data, and RuntimeError when the fit fails or the data do
/// not identify every parameter (unless `force=True`, which returns the fit anyway).
#[pyfunction]
#[pyo3(signature = (poses, readings, geometry = None, max_std = 1e-4, force = false))]
pub fn calibrate<'py>(
    py: Python<'py>,
    poses: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    readings: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    geometry: Option<PyRef<'py, Geometry>>,
    max_std: f64,
    force: bool,
) -> PyResult<Bound<'py, PyDict>> {
    if !(max_std.is_finite() && max_std > 0.0) {
        return Err(bad(format!(
            "--max-std = {} is invalid: it must be finite and > 0 (metres)",
            Sig(max_std)
        )));
    }
    let nominal = geometry_or_default(geometry);
    let p = Records::read(&poses, 3, "poses")?;
    let r = Records::read(&readings, 2, "readings")?;
    if p.n != r.n {
        return Err(bad(format!(
            "poses and readings: {} poses but {} pairs of readings",
            p.n, r.n
        )));
    }
    p.check_finite()?;
    r.check_finite()?;
    let data: Vec<Measurement> = (0..p.n)
        .map(|k| Measurement {
            euler: Euler::from_array(p.row(k)),
            readings: r.row(k),
        })
        .collect();
    let options = CalibOptions {
        max_std,
        ..CalibOptions::default()
    };
    let result = py.detach(|| fit(&nominal, &data, &options));
    let fit = result.map_err(|e| {
        let text = match e.row() {
            Some(_) => e.located(|row| format!("poses[{row}]")),
            None => one_line(&e),
        };
        if e.is_bad_input() {
            bad(text)
        } else {
            failed(text)
        }
    })?;
    let report = CalibReport::new(&fit, &nominal, data.len());
    let report = serde_json::to_string(&report).map_err(|e| failed(e.to_string()))?;
    let refusal = fit.clone().identified().err().map(|e| one_line(&e));
    if let (Some(why), false) = (&refusal, force) {
        return Err(failed(format!(
            "calibration refused: {why} (force=True returns the fit anyway)"
        )));
    }
    let out = json_loads(py, &report)?.cast_into::<PyDict>()?;
    out.set_item(
        "geometry",
        Geometry {
            inner: fit.geometry.clone(),
        },
    )?;
    Ok(out)
}

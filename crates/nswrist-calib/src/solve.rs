//! Levenberg–Marquardt on the stacked residuals, and the identifiability report.

use faer::Mat;
use nswrist_geometry::Geometry;
use serde::Serialize;

use crate::CalibError;
use crate::model::{
    Joints, Measurement, PARAMETER_NAMES, PARAMETERS, geometry, jacobian, parameters, residuals,
};

/// The fewest measured poses accepted: each limb has 7 parameters and one residual per
/// pose, so 8 poses leave one degree of freedom per limb for the residual variance.
pub const MIN_POSES: usize = 8;

/// The share of a weak direction's squared norm that its named parameters must cover.
const NAMED_SHARE: f64 = 0.9;

/// Tuning of [`calibrate`]. Validated by [`calibrate`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CalibOptions {
    /// The most Levenberg–Marquardt iterations, in 1..=1000. Default 100.
    pub max_iterations: usize,
    /// Converged when an accepted step has every |Δp_j| at most this, m; finite, > 0.
    /// Default 1e-12 m.
    pub step_tolerance: f64,
    /// Poses with |α| or |β| above this are refused, rad; in (0, π/2). Default 1.5 rad.
    pub workspace_bound: f64,
    /// Warn about every singular direction with σ_max/σ_k above this; finite, > 1.
    /// Default 1e3 (see the crate docs for the measured spectra that set it).
    pub max_condition: f64,
    /// The farthest any parameter may move from the nominal geometry, m; in (0, 0.1].
    /// Default 0.05 m.
    pub max_correction: f64,
    /// Refuse a reading more than this from the nominal geometry's prediction, m;
    /// finite, > 0. Default 0.05 m.
    pub max_nominal_residual: f64,
}

impl Default for CalibOptions {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            step_tolerance: 1e-12,
            workspace_bound: 1.5,
            max_condition: 1e3,
            max_correction: 0.05,
            max_nominal_residual: 0.05,
        }
    }
}

impl CalibOptions {
    /// Check every field.
    ///
    /// # Errors
    /// [`CalibError::InvalidOption`] naming the first field out of range.
    pub fn validate(&self) -> Result<(), CalibError> {
        let bad = |option, value, expected| {
            Err(CalibError::InvalidOption {
                option,
                value,
                expected,
            })
        };
        if !(1..=1000).contains(&self.max_iterations) {
            // Exact for any realistic count; only used in the message.
            return bad("max_iterations", self.max_iterations as f64, "in 1..=1000");
        }
        if !(self.step_tolerance.is_finite() && self.step_tolerance > 0.0) {
            return bad(
                "step_tolerance",
                self.step_tolerance,
                "finite and > 0 (metres)",
            );
        }
        if !(self.workspace_bound > 0.0 && self.workspace_bound < std::f64::consts::FRAC_PI_2) {
            return bad(
                "workspace_bound",
                self.workspace_bound,
                "in (0, π/2) (radians)",
            );
        }
        if !(self.max_condition.is_finite() && self.max_condition > 1.0) {
            return bad("max_condition", self.max_condition, "finite and > 1");
        }
        if !(self.max_correction > 0.0 && self.max_correction <= 0.1) {
            return bad(
                "max_correction",
                self.max_correction,
                "in (0, 0.1] (metres)",
            );
        }
        if !(self.max_nominal_residual.is_finite() && self.max_nominal_residual > 0.0) {
            return bad(
                "max_nominal_residual",
                self.max_nominal_residual,
                "finite and > 0 (metres)",
            );
        }
        Ok(())
    }
}

/// One parameter of a weak direction and its component in the right singular vector.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Component {
    /// The parameter, as in [`PARAMETER_NAMES`].
    pub parameter: &'static str,
    /// Its component v_jk of the unit right singular vector (signed).
    pub weight: f64,
}

/// A combination of parameters the data cannot separate: a right singular vector v_k of
/// the Jacobian whose singular value is small, σ_k < σ_max / `max_condition`.
///
/// [`calibrate`] takes no step along such a direction (truncated SVD): the parameters
/// keep their nominal values along it, and its `std` says how little the data know.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WeakDirection {
    /// σ_k (dimensionless, it scales with √(2N)).
    pub singular_value: f64,
    /// σ_max / σ_k.
    pub condition: f64,
    /// The standard deviation of the fit along v_k, s/σ_k, m.
    pub std: f64,
    /// The largest components of v_k, largest first, covering at least 90 % of it.
    pub components: Vec<Component>,
}

impl std::fmt::Display for WeakDirection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "the data cannot separate ")?;
        for (n, c) in self.components.iter().enumerate() {
            let sep = if n == 0 { "" } else { ", " };
            write!(f, "{sep}{} ({:+.2})", c.parameter, c.weight)?;
        }
        write!(
            f,
            ": singular value {:.3e}, {:.3e} times below the largest (std along it {:.3e} m); \
             measure poses spread over more of the workspace",
            self.singular_value, self.condition, self.std
        )
    }
}

/// How well each parameter is identified, from the SVD J = U Σ Vᵀ at the solution.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Identifiability {
    /// σ_1 ≥ … ≥ σ_14 of the stacked Jacobian (dimensionless).
    pub singular_values: Vec<f64>,
    /// σ_1 / σ_14 (infinite when rank-deficient).
    pub condition: f64,
    /// The residual standard deviation s = √(SSR / (2N − 14)), m.
    pub sigma: f64,
    /// The standard deviation of each parameter (order of [`PARAMETER_NAMES`]), m:
    /// √diag(s² V Σ⁻² Vᵀ) (infinite along an exactly null direction).
    pub std: Vec<f64>,
    /// The weak directions, weakest first; empty when every parameter is well identified.
    pub warnings: Vec<WeakDirection>,
}

/// The result of [`calibrate`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Calibration {
    /// The fitted geometry, offsets included.
    pub geometry: Geometry,
    /// The fitted parameter vector (order of [`PARAMETER_NAMES`]), m.
    pub parameters: Vec<f64>,
    /// Levenberg–Marquardt iterations used.
    pub iterations: usize,
    /// √(SSR / 2N) at the solution, m.
    pub rms_residual: f64,
    /// √(SSR / 2N) at the nominal geometry, m.
    pub rms_residual_nominal: f64,
    /// The identifiability report.
    pub identifiability: Identifiability,
}

fn sum_squares(r: &[f64]) -> f64 {
    r.iter().map(|x| x * x).sum()
}

fn rms(r: &[f64]) -> f64 {
    (sum_squares(r) / r.len().max(1) as f64).sqrt()
}

/// Check the measurements against the options and the nominal geometry.
fn validate_data(
    nominal: &Geometry,
    data: &[Measurement],
    options: &CalibOptions,
) -> Result<(), CalibError> {
    if data.len() < MIN_POSES {
        return Err(CalibError::TooFewPoses {
            found: data.len(),
            min: MIN_POSES,
        });
    }
    let joints = Joints::new(&parameters(nominal));
    let bound = options.workspace_bound;
    for (row, m) in data.iter().enumerate() {
        let q = m.euler;
        for (field, v) in [
            ("alpha", q.alpha),
            ("beta", q.beta),
            ("gamma", q.gamma),
            ("d1", m.readings[0]),
            ("d2", m.readings[1]),
        ] {
            if !v.is_finite() {
                return Err(CalibError::NonFinite { row, field });
            }
        }
        if q.alpha.abs() > bound || q.beta.abs() > bound {
            return Err(CalibError::OutsideWorkspace {
                row,
                alpha: q.alpha,
                beta: q.beta,
                bound,
            });
        }
        let rot = q.rotation();
        for i in 0..2 {
            let residual = joints.residual(&rot, m.readings[i], i).0;
            if residual.abs() > options.max_nominal_residual {
                return Err(CalibError::ImplausibleReading {
                    row,
                    limb: i + 1,
                    residual,
                    max: options.max_nominal_residual,
                });
            }
        }
    }
    Ok(())
}

/// The thin SVD of the stacked Jacobian at `p`.
fn svd(
    p: &[f64; PARAMETERS],
    data: &[Measurement],
) -> Result<faer::linalg::solvers::Svd<f64>, CalibError> {
    let rows = jacobian(p, data).map_err(|(row, limb)| CalibError::DegenerateLimb { row, limb })?;
    let j = Mat::from_fn(rows.len(), PARAMETERS, |r, c| rows[r][c]);
    j.thin_svd().map_err(|_| CalibError::Decomposition)
}

/// Fit the 14 parameters (A_1, A_2, B_1, B_2, o_1, o_2) to measured poses and readings,
/// starting from `nominal`, by Levenberg–Marquardt with the analytic Jacobian and a thin
/// SVD of the stacked Jacobian (faer) at every iteration; then report identifiability.
///
/// See the [crate docs](crate) for the model, the step and the covariance.
///
/// # Errors
/// - before the fit: [`CalibError::InvalidOption`], [`CalibError::TooFewPoses`],
///   [`CalibError::NonFinite`], [`CalibError::OutsideWorkspace`],
///   [`CalibError::ImplausibleReading`], each naming the row or option;
/// - during it: [`CalibError::Diverged`], [`CalibError::NotConverged`],
///   [`CalibError::DegenerateLimb`], [`CalibError::Decomposition`];
/// - after it: [`CalibError::Geometry`] when the fitted layout is invalid.
pub fn calibrate(
    nominal: &Geometry,
    data: &[Measurement],
    options: &CalibOptions,
) -> Result<Calibration, CalibError> {
    options.validate()?;
    validate_data(nominal, data, options)?;
    let p0 = parameters(nominal);
    let mut p = p0;
    let mut r = residuals(&p, data);
    let rms_residual_nominal = rms(&r);
    let mut cost = sum_squares(&r);
    let mut lambda: Option<f64> = None;
    let mut iterations = 0;
    let mut converged = false;
    while iterations < options.max_iterations {
        iterations += 1;
        let svd = svd(&p, data)?;
        let (u, s, v) = (svd.U(), svd.S().column_vector(), svd.V());
        let s_max = s[0];
        // g = Uᵀ r, the residual in the singular basis.
        let g: Vec<f64> = (0..PARAMETERS)
            .map(|k| (0..r.len()).map(|row| u[(row, k)] * r[row]).sum())
            .collect();
        let mut lam = *lambda.get_or_insert(1e-6 * s_max * s_max);
        let mut accepted = None;
        // Raise λ until the step lowers the cost (at most 1e12 times the start).
        for _ in 0..40 {
            // Δp = −Σ_k v_k σ_k g_k / (σ_k² + λ), over the identifiable directions only
            // (σ_k ≥ σ_max / max_condition): the data say nothing along the others, so
            // the fit leaves them at the nominal geometry instead of fitting noise.
            let mut step = [0.0; PARAMETERS];
            for k in 0..PARAMETERS {
                if s[k] * options.max_condition < s_max {
                    continue;
                }
                let w = s[k] * g[k] / (s[k] * s[k] + lam);
                for (j, x) in step.iter_mut().enumerate() {
                    *x -= v[(j, k)] * w;
                }
            }
            let mut trial = p;
            for (x, d) in trial.iter_mut().zip(&step) {
                *x += d;
            }
            let r_trial = residuals(&trial, data);
            let c_trial = sum_squares(&r_trial);
            if c_trial.is_finite() && c_trial <= cost {
                accepted = Some((trial, r_trial, c_trial, step));
                break;
            }
            lam *= 10.0;
        }
        let Some((trial, r_trial, c_trial, step)) = accepted else {
            // No step lowers the cost: a minimum to round-off if the gradient Jᵀr = VΣg
            // vanishes against |J|·|r|.
            let grad: f64 = (0..PARAMETERS)
                .map(|k| (s[k] * g[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            let scale: f64 = (0..PARAMETERS).map(|k| s[k] * s[k]).sum::<f64>().sqrt() * cost.sqrt();
            converged = grad <= 1e-8 * scale;
            break;
        };
        lambda = Some((lam / 10.0).max(1e-12 * s_max * s_max));
        for (j, (&x, &x0)) in trial.iter().zip(&p0).enumerate() {
            let change = (x - x0).abs();
            if change > options.max_correction {
                return Err(CalibError::Diverged {
                    parameter: PARAMETER_NAMES[j],
                    change,
                    max: options.max_correction,
                });
            }
        }
        p = trial;
        r = r_trial;
        let decrease = cost - c_trial;
        cost = c_trial;
        let largest = step.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        // Converged: the step is below the tolerance, or the cost no longer falls by a
        // meaningful fraction (a flat valley along a weak direction, at noise level).
        if largest <= options.step_tolerance || decrease <= 1e-10 * cost {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(CalibError::NotConverged {
            iterations,
            rms: rms(&r),
        });
    }
    let identifiability = identifiability(&p, data, cost, options)?;
    Ok(Calibration {
        geometry: geometry(&p)?,
        parameters: p.to_vec(),
        iterations,
        rms_residual: rms(&r),
        rms_residual_nominal,
        identifiability,
    })
}

/// The SVD report at the solution `p` with residual sum of squares `ssr`.
fn identifiability(
    p: &[f64; PARAMETERS],
    data: &[Measurement],
    ssr: f64,
    options: &CalibOptions,
) -> Result<Identifiability, CalibError> {
    let svd = svd(p, data)?;
    let (s, v) = (svd.S().column_vector(), svd.V());
    let singular_values: Vec<f64> = (0..PARAMETERS).map(|k| s[k]).collect();
    let s_max = singular_values[0];
    let s_min = singular_values[PARAMETERS - 1];
    let condition = if s_min > 0.0 {
        s_max / s_min
    } else {
        f64::INFINITY
    };
    let dof = (2 * data.len()).saturating_sub(PARAMETERS).max(1);
    let sigma = (ssr / dof as f64).sqrt();
    // cov = s² V Σ⁻² Vᵀ: std_j = s √(Σ_k v_jk² / σ_k²).
    let std = (0..PARAMETERS)
        .map(|j| {
            let var: f64 = (0..PARAMETERS)
                .map(|k| {
                    let w = v[(j, k)];
                    if w == 0.0 { 0.0 } else { w * w / (s[k] * s[k]) }
                })
                .sum();
            sigma * var.sqrt()
        })
        .collect();
    let mut warnings = Vec::new();
    for k in (0..PARAMETERS).rev() {
        let ratio = if s[k] > 0.0 {
            s_max / s[k]
        } else {
            f64::INFINITY
        };
        if ratio <= options.max_condition {
            continue;
        }
        let mut order: Vec<usize> = (0..PARAMETERS).collect();
        order.sort_by(|&a, &b| v[(b, k)].abs().total_cmp(&v[(a, k)].abs()));
        let mut covered = 0.0;
        let mut components = Vec::new();
        for j in order {
            if covered >= NAMED_SHARE {
                break;
            }
            covered += v[(j, k)] * v[(j, k)];
            components.push(Component {
                parameter: PARAMETER_NAMES[j],
                weight: v[(j, k)],
            });
        }
        warnings.push(WeakDirection {
            singular_value: s[k],
            condition: ratio,
            std: if s[k] > 0.0 {
                sigma / s[k]
            } else {
                f64::INFINITY
            },
            components,
        });
    }
    Ok(Identifiability {
        singular_values,
        condition,
        sigma,
        std,
        warnings,
    })
}

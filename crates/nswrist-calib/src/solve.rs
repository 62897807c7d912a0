//! Levenberg–Marquardt on the stacked residuals, and the identifiability report.

use faer::linalg::solvers::{SolveLstsq, Svd};
use faer::{Mat, MatRef};
use nswrist_geometry::{Geometry, Sig};
use serde::Serialize;

use crate::CalibError;
use crate::model::{
    Joints, Measurement, PARAMETER_NAMES, PARAMETERS, geometry, jacobian, parameters, residuals,
};

/// The fewest measured poses accepted: each limb has 7 parameters and one residual per
/// pose, so 8 poses leave one degree of freedom per limb for the residual variance.
pub const MIN_POSES: usize = 8;

/// The most measured poses a fit takes: its dense Jacobian (2 rows a pose, 14 columns)
/// and QR then stay within about 50 MB.
pub const MAX_POSES: usize = 100_000;

/// The share of a weak direction's squared norm that its named parameters must cover.
const NAMED_SHARE: f64 = 0.9;

/// Tuning of [`calibrate`]. Validated by [`calibrate`].
///
/// ```
/// use nswrist_calib::{CalibError, CalibOptions, Noise, PoseBox, calibrate, synthetic_data};
/// use nswrist_geometry::Geometry;
/// let g = Geometry::default();
/// let data = synthetic_data(&g, &PoseBox::WORKSPACE, 40, Noise::ISSUE, 1, 0);
/// // Poses reach 1 rad; a bound of 0.5 rad refuses the first row beyond it.
/// let narrow = CalibOptions { workspace_bound: 0.5, ..CalibOptions::default() };
/// let e = calibrate(&g, &data, &narrow).unwrap_err();
/// assert!(matches!(e, CalibError::OutsideWorkspace { bound: 0.5, .. }), "{e}");
/// let first = data.iter().position(|m| m.euler.alpha.abs().max(m.euler.beta.abs()) > 0.5);
/// assert_eq!(e.row(), first);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CalibOptions {
    /// The most Levenberg–Marquardt iterations, in 1..=1000. Default 100.
    pub max_iterations: usize,
    /// Converged when an accepted step has every |Δp_j| at most this, m; finite, > 0.
    /// Default 1e-12 m.
    pub step_tolerance: f64,
    /// Poses with |α| or |β| above this are refused, rad; in (0, π/2). Default 1.5 rad.
    pub workspace_bound: f64,
    /// The truncation κ: singular directions with σ_max/σ_k above this are not estimated
    /// (held at nominal) and count against the rank; finite, > 1. Default 1e3 (see the
    /// crate docs for the measured spectra that set it).
    pub max_condition: f64,
    /// The farthest any parameter may move from the nominal geometry, m; in (0, 0.1].
    /// Default 0.05 m.
    pub max_correction: f64,
    /// Refuse a reading more than this from the nominal geometry's prediction, m;
    /// finite, > 0. Default 0.05 m.
    pub max_nominal_residual: f64,
    /// A parameter whose standard deviation exceeds this is not identified, m; finite,
    /// > 0. Default 1e-4 m.
    pub max_std: f64,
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
            max_std: 1e-4,
        }
    }
}

impl CalibOptions {
    /// Check every field.
    ///
    /// # Errors
    /// [`CalibError::InvalidOption`] naming the first field out of range.
    ///
    /// ```
    /// use nswrist_calib::{CalibError, CalibOptions};
    /// assert!(CalibOptions::default().validate().is_ok());
    /// // κ = 1 would hold every direction but the strongest at nominal.
    /// let options = CalibOptions { max_condition: 1.0, ..CalibOptions::default() };
    /// let Err(CalibError::InvalidOption { option, value, .. }) = options.validate() else {
    ///     panic!("κ = 1 accepted");
    /// };
    /// assert_eq!((option, value), ("max_condition", 1.0));
    /// ```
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
        if !(self.max_std.is_finite() && self.max_std > 0.0) {
            return bad("max_std", self.max_std, "finite and > 0 (metres)");
        }
        Ok(())
    }
}

/// One parameter of a weak direction and its component in the right singular vector.
///
/// ```
/// use nswrist_calib::{CalibOptions, Noise, PoseBox, calibrate, perturbed_geometry, synthetic_data};
/// use nswrist_geometry::Geometry;
/// let nominal = Geometry::default();
/// let truth = perturbed_geometry(&nominal, 4e-3, 1e-3, 11, 0).unwrap();
/// // A ±0.05 rad patch: the limbs barely turn, so some combinations blur.
/// let patch = PoseBox { centre: [0.3, 0.2, 0.1], half_width: [0.05; 3] };
/// let data = synthetic_data(&truth, &patch, 300, Noise::ISSUE, 11, 1);
/// let id = calibrate(&nominal, &data, &CalibOptions::default()).unwrap().identifiability;
/// // The named components of the weakest direction cover ≥ 90 % of the unit vector.
/// let share: f64 = id.warnings[0].components.iter().map(|c| c.weight * c.weight).sum();
/// assert!((0.9..=1.0 + 1e-12).contains(&share), "{share}");
/// ```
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
///
/// ```
/// use nswrist_calib::{CalibOptions, Noise, PoseBox, calibrate, perturbed_geometry, synthetic_data};
/// use nswrist_geometry::Geometry;
/// let nominal = Geometry::default();
/// let truth = perturbed_geometry(&nominal, 4e-3, 1e-3, 11, 0).unwrap();
/// // A ±0.05 rad patch: the limbs barely turn, so some combinations blur.
/// let patch = PoseBox { centre: [0.3, 0.2, 0.1], half_width: [0.05; 3] };
/// let data = synthetic_data(&truth, &patch, 300, Noise::ISSUE, 11, 1);
/// let id = calibrate(&nominal, &data, &CalibOptions::default()).unwrap().identifiability;
/// assert_eq!(id.warnings.len(), 14 - id.rank);
/// let weakest = &id.warnings[0];
/// // Weak means σ_max/σ_k beyond κ = 1e3, and the message says what to do.
/// assert!(weakest.condition > 1e3 && weakest.std > 1e-3, "{weakest}");
/// assert!(weakest.to_string().contains("spread over more of the workspace"));
/// ```
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WeakDirection {
    /// σ_k (dimensionless, it scales with √(2N)).
    pub singular_value: f64,
    /// σ_max / σ_k.
    pub condition: f64,
    /// The standard deviation the data leave along v_k, s/σ_k, m.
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
            ": singular value {}, {} times below the largest (std along it {} m); \
             held at nominal; measure poses spread over more of the workspace",
            Sig(self.singular_value),
            Sig(self.condition),
            Sig(self.std)
        )
    }
}

/// A parameter the data do not identify: its std exceeds
/// [`CalibOptions::max_std`].
///
/// ```
/// use nswrist_calib::{CalibOptions, Noise, PoseBox, calibrate, synthetic_data};
/// use nswrist_geometry::Geometry;
/// let g = Geometry::default();
/// let data = synthetic_data(&g, &PoseBox::WORKSPACE, 40, Noise::ISSUE, 1, 0);
/// // Ask for 1 µm: the noise of 40 poses leaves every parameter above it.
/// let strict = CalibOptions { max_std: 1e-6, ..CalibOptions::default() };
/// let id = calibrate(&g, &data, &strict).unwrap().identifiability;
/// let worst = id.unidentified.iter().find(|u| u.parameter == "length_offsets[0]").unwrap();
/// assert!(worst.std > 1e-6 && worst.to_string().starts_with("length_offsets[0] (std "));
/// ```
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Unidentified {
    /// The parameter, as in [`PARAMETER_NAMES`].
    pub parameter: &'static str,
    /// Its standard deviation, m (infinite along an exactly null direction).
    pub std: f64,
}

impl std::fmt::Display for Unidentified {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} (std {} m)", self.parameter, Sig(self.std))
    }
}

/// How well each parameter is identified, from the SVD J = U Σ Vᵀ at the solution.
///
/// ```
/// use nswrist_calib::{CalibOptions, Noise, PoseBox, calibrate, synthetic_data};
/// use nswrist_geometry::Geometry;
/// let g = Geometry::default();
/// let data = synthetic_data(&g, &PoseBox::WORKSPACE, 100, Noise::ISSUE, 1, 0);
/// let id = calibrate(&g, &data, &CalibOptions::default()).unwrap().identifiability;
/// // std_j = √cov_jj, and the condition is σ_1/σ_14.
/// assert!((id.std[12] - id.covariance[12][12].sqrt()).abs() < 1e-18);
/// assert_eq!(id.condition, id.singular_values[0] / id.singular_values[13]);
/// assert_eq!((id.rank, id.dof), (14, 2 * 100 - 14));
/// ```
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Identifiability {
    /// σ_1 ≥ … ≥ σ_14 of the stacked Jacobian (dimensionless).
    pub singular_values: Vec<f64>,
    /// σ_1 / σ_14 (infinite when σ_14 = 0).
    pub condition: f64,
    /// The numerical rank: the number of singular values with σ_k ≥ σ_1/κ (κ =
    /// [`CalibOptions::max_condition`]) and σ_k > σ_1·2N·ε, i.e. the parameter
    /// combinations the fit estimated; the other 14 − rank were held at nominal.
    pub rank: usize,
    /// The residual degrees of freedom 2N − rank.
    pub dof: usize,
    /// The residual standard deviation s = √(SSR / (2N − rank)), m.
    pub sigma: f64,
    /// The covariance of the parameters (order of [`PARAMETER_NAMES`]), m²:
    /// s² V Σ⁻² Vᵀ over the directions with σ_k > 0.
    pub covariance: Vec<[f64; PARAMETERS]>,
    /// The standard deviation of each parameter (order of [`PARAMETER_NAMES`]), m:
    /// √diag(covariance) (infinite along an exactly null direction).
    pub std: Vec<f64>,
    /// The limit the std were held to ([`CalibOptions::max_std`]), m.
    pub max_std: f64,
    /// The parameters whose std exceeds `max_std`, in parameter order.
    pub unidentified: Vec<Unidentified>,
    /// The weak directions (held at nominal), weakest first; there are 14 − rank.
    pub warnings: Vec<WeakDirection>,
}

impl Identifiability {
    /// Every parameter identified: full rank and every std at most `max_std`.
    ///
    /// ```
    /// use nswrist_calib::{CalibOptions, Noise, PoseBox, calibrate, synthetic_data};
    /// use nswrist_geometry::Geometry;
    /// let g = Geometry::default();
    /// let data = synthetic_data(&g, &PoseBox::WORKSPACE, 300, Noise::ISSUE, 1, 0);
    /// let fit = |n| calibrate(&g, &data[..n], &CalibOptions::default()).unwrap();
    /// // 300 spread poses identify the wrist; 8 leave the offsets' std near a millimetre.
    /// assert!(fit(300).identifiability.is_identified());
    /// assert!(!fit(8).identifiability.is_identified());
    /// ```
    pub fn is_identified(&self) -> bool {
        self.rank == PARAMETERS && self.unidentified.is_empty()
    }
}

/// The result of [`calibrate`].
///
/// ```
/// use nswrist_calib::{CalibOptions, Noise, PoseBox, calibrate, synthetic_data};
/// use nswrist_geometry::Geometry;
/// let nominal = Geometry::default();
/// let truth = Geometry::default().with_length_offsets([1e-3, -1.2e-3]).unwrap();
/// let exact = Noise { reading_std: 0.0, angle_std: 0.0 };
/// let data = synthetic_data(&truth, &PoseBox::WORKSPACE, 40, exact, 1, 0);
/// let fit = calibrate(&nominal, &data, &CalibOptions::default()).unwrap();
/// // At nominal each residual is its limb's offset: rms = √((o_1² + o_2²)/2).
/// let expected = ((1e-3f64.powi(2) + 1.2e-3f64.powi(2)) / 2.0).sqrt();
/// assert!((fit.rms_residual_nominal - expected).abs() < 1e-12);
/// assert!(fit.rms_residual < 1e-12 && fit.parameters.len() == 14);
/// ```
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

impl Calibration {
    /// The calibration if every parameter is identified
    /// ([`Identifiability::is_identified`]), so that a caller cannot use a fit the data do
    /// not support by accident.
    ///
    /// # Errors
    /// [`CalibError::NotIdentifiable`] with the rank and the parameters whose std exceeds
    /// the limit.
    ///
    /// ```
    /// use nswrist_calib::{CalibError, CalibOptions, Noise, PoseBox, calibrate, synthetic_data};
    /// use nswrist_geometry::Geometry;
    /// let g = Geometry::default();
    /// // Poses turning about x alone cannot show every joint coordinate.
    /// let alpha_only = PoseBox { centre: [0.0; 3], half_width: [1.0, 0.0, 0.0] };
    /// let data = synthetic_data(&g, &alpha_only, 50, Noise::ISSUE, 3, 1);
    /// let fit = calibrate(&g, &data, &CalibOptions::default()).unwrap();
    /// let Err(CalibError::NotIdentifiable { rank, .. }) = fit.identified() else {
    ///     panic!("a one-axis sweep passed as identified");
    /// };
    /// assert!(rank < 14);
    /// ```
    pub fn identified(self) -> Result<Self, CalibError> {
        let id = &self.identifiability;
        if id.is_identified() {
            Ok(self)
        } else {
            Err(CalibError::NotIdentifiable {
                rank: id.rank,
                unidentified: id.unidentified.clone(),
                max_std: id.max_std,
            })
        }
    }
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
    if data.len() > MAX_POSES {
        return Err(CalibError::TooManyPoses {
            found: data.len(),
            max: MAX_POSES,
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

/// The stacked Jacobian at `p`, 2N × 14 (faer).
fn stacked_jacobian(p: &[f64; PARAMETERS], data: &[Measurement]) -> Result<Mat<f64>, CalibError> {
    let rows = jacobian(p, data).map_err(|(row, limb)| CalibError::DegenerateLimb { row, limb })?;
    Ok(Mat::from_fn(rows.len(), PARAMETERS, |r, c| rows[r][c]))
}

/// The stacked least-squares problem min ‖J Δp + r‖² reduced by one Householder QR of
/// the augmented 2N × 15 matrix [J r] = Q [R c; 0 ρ]: then ‖J Δp + r‖² = ‖R Δp + c‖² + ρ²,
/// and J has the singular values and right singular vectors of the 14 × 14 R.
#[derive(Debug)]
pub(crate) struct Reduced {
    /// R, upper triangular, 14 × 14.
    r: Mat<f64>,
    /// c = the first 14 entries of Qᵀ r, 14 × 1.
    c: Mat<f64>,
}

/// The SVD of the triangle, R = U Σ Vᵀ: Σ and V are those of J (faer).
#[derive(Debug)]
pub(crate) struct Spectrum(Svd<f64>);

impl Spectrum {
    /// σ_1 ≥ … ≥ σ_14 of J.
    pub(crate) fn singular_values(&self) -> Vec<f64> {
        let s = self.0.S().column_vector();
        (0..PARAMETERS).map(|k| s[k]).collect()
    }

    /// The right singular vectors of J, as columns.
    fn v(&self) -> MatRef<'_, f64> {
        self.0.V()
    }

    /// The estimated subspace for `rank`: `None` at full rank, else the first `rank`
    /// right singular vectors.
    pub(crate) fn basis(&self, rank: usize) -> Option<Mat<f64>> {
        (rank < PARAMETERS).then(|| self.v().subcols(0, rank).to_owned())
    }
}

impl Reduced {
    /// Factor [J r] (faer QR).
    pub(crate) fn new(j: MatRef<'_, f64>, r: &[f64]) -> Self {
        let m = j.nrows();
        let augmented = Mat::from_fn(m, PARAMETERS + 1, |row, col| {
            if col < PARAMETERS {
                j[(row, col)]
            } else {
                r[row]
            }
        });
        let qr = augmented.qr();
        // The thin R has min(m, 15) rows: m ≥ 16 (MIN_POSES), so 15.
        let full = qr.thin_R();
        let upper = Mat::from_fn(PARAMETERS, PARAMETERS, |a, b| {
            if a <= b { full[(a, b)] } else { 0.0 }
        });
        let c = Mat::from_fn(PARAMETERS, 1, |a, _| full[(a, PARAMETERS)]);
        Self { r: upper, c }
    }

    /// The SVD of R (faer).
    pub(crate) fn spectrum(&self) -> Result<Spectrum, CalibError> {
        self.r
            .thin_svd()
            .map(Spectrum)
            .map_err(|_| CalibError::Decomposition)
    }

    /// The gradient Qᵀ Jᵀ r = Qᵀ Rᵀ c in the estimated subspace, relative to ‖J‖·‖r‖
    /// (`cost` = ‖r‖²).
    fn relative_gradient(&self, basis: Option<MatRef<'_, f64>>, cost: f64) -> f64 {
        let g = self.r.transpose() * &self.c;
        let g = match basis {
            Some(q) => q.transpose() * &g,
            None => g,
        };
        g.norm_l2() / (self.r.norm_l2() * cost.sqrt())
    }

    /// One Levenberg–Marquardt step by QR: the minimiser of ‖J Q y + r‖² + λ‖y‖²,
    /// Δp = Q y, i.e. of ‖R Q y + c‖² + λ‖y‖², from a Householder QR of the stacked
    /// (14 + q) × q matrix [R Q; √λ I] against [−c; 0]. Q (14 × q, orthonormal columns)
    /// spans the estimated directions; `None` means all of them (Q = I).
    pub(crate) fn step(&self, basis: Option<MatRef<'_, f64>>, lambda: f64) -> [f64; PARAMETERS] {
        let rq = match basis {
            Some(q) => &self.r * q,
            None => self.r.clone(),
        };
        let q = rq.ncols();
        let damping = lambda.sqrt();
        let stacked = Mat::from_fn(PARAMETERS + q, q, |row, col| {
            if row < PARAMETERS {
                rq[(row, col)]
            } else if row - PARAMETERS == col {
                damping
            } else {
                0.0
            }
        });
        let rhs = Mat::from_fn(PARAMETERS + q, 1, |row, _| {
            if row < PARAMETERS {
                -self.c[(row, 0)]
            } else {
                0.0
            }
        });
        let y = stacked.qr().solve_lstsq(&rhs);
        let dp = match basis {
            Some(basis) => basis * &y,
            None => y,
        };
        std::array::from_fn(|k| dp[(k, 0)])
    }
}

/// The number of singular directions the fit estimates: σ_k ≥ σ_1/κ, and above the
/// round-off floor σ_1·m·ε of a numerically zero singular value (m rows).
fn numerical_rank(s: &[f64], rows: usize, max_condition: f64) -> usize {
    let s_max = s.first().copied().unwrap_or(0.0);
    let floor = (s_max / max_condition).max(s_max * rows as f64 * f64::EPSILON);
    s.iter().filter(|&&x| x > 0.0 && x >= floor).count()
}

/// Fit the 14 parameters (A_1, A_2, B_1, B_2, o_1, o_2) to measured poses and readings,
/// starting from `nominal`, by Levenberg–Marquardt with the analytic Jacobian: at each
/// iterate one QR of the stacked Jacobian and each damped step by QR of its 14 × 14
/// triangle; the estimated directions, the identifiability report and the covariance
/// come from the SVD of that triangle (all dense linear algebra in faer).
///
/// See the [crate docs](crate) for the model, the step and the covariance. The result
/// may leave parameters unidentified ([`Identifiability::is_identified`]); use
/// [`Calibration::identified`] to refuse such a fit.
///
/// # Errors
/// - before the fit: [`CalibError::InvalidOption`], [`CalibError::TooFewPoses`],
///   [`CalibError::NonFinite`], [`CalibError::OutsideWorkspace`],
///   [`CalibError::ImplausibleReading`], each naming the row or option;
/// - during it: [`CalibError::Diverged`], [`CalibError::NotConverged`],
///   [`CalibError::DegenerateLimb`], [`CalibError::Decomposition`];
/// - after it: [`CalibError::Geometry`] when the fitted layout is invalid.
///
/// ```
/// use nswrist_calib::{CalibOptions, Noise, PoseBox, calibrate, perturbed_geometry, synthetic_data};
/// use nswrist_geometry::Geometry;
/// let nominal = Geometry::default();
/// let truth = perturbed_geometry(&nominal, 4e-3, 1e-3, 5, 0).unwrap();
/// let exact = Noise { reading_std: 0.0, angle_std: 0.0 };
/// let data = synthetic_data(&truth, &PoseBox::WORKSPACE, 40, exact, 5, 1);
/// let fit = calibrate(&nominal, &data, &CalibOptions::default()).unwrap().identified().unwrap();
/// // Joints up to 4 mm off, fitted from exact data to round-off.
/// let true_offsets = truth.length_offsets();
/// let fitted = fit.geometry.length_offsets();
/// assert!((0..2).all(|i| (fitted[i] - true_offsets[i]).abs() < 1e-10));
/// assert!((fit.geometry.base_joint(0) - truth.base_joint(0)).norm() < 1e-10);
/// ```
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
    let rows = r.len();
    let rms_residual_nominal = rms(&r);
    let mut cost = sum_squares(&r);
    let mut iterations = 0;
    // The estimated subspace comes from the SVD where a pass starts (J changes little
    // over a fit); if the SVD at the pass's solution has another rank, the fit goes on
    // from there in the new subspace.
    let mut spectrum = Reduced::new(stacked_jacobian(&p, data)?.as_ref(), &r).spectrum()?;
    let mut rank = numerical_rank(&spectrum.singular_values(), rows, options.max_condition);
    let mut pass = 0;
    loop {
        pass += 1;
        let basis = spectrum.basis(rank);
        let basis = basis.as_ref().map(Mat::as_ref);
        let s_max = spectrum.singular_values()[0];
        let mut lambda = 1e-6 * s_max * s_max;
        let mut converged = false;
        while iterations < options.max_iterations {
            iterations += 1;
            let reduced = Reduced::new(stacked_jacobian(&p, data)?.as_ref(), &r);
            let gradient = reduced.relative_gradient(basis, cost);
            // Stationary to round-off already: no step can lower the cost measurably.
            if gradient <= 1e-10 {
                converged = true;
                break;
            }
            let mut lam = lambda;
            let mut accepted = None;
            // Raise λ until the step lowers the cost (at most 1e12 times the start).
            for _ in 0..40 {
                let step = reduced.step(basis, lam);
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
                // No step lowers the cost: a minimum to round-off if the gradient is small.
                converged = gradient <= 1e-8;
                break;
            };
            lambda = (lam / 10.0).max(1e-12 * s_max * s_max);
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
            // Converged: the step is below the tolerance, or the cost no longer falls by
            // a meaningful fraction (a flat valley along a weak direction, at noise level).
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
        spectrum = Reduced::new(stacked_jacobian(&p, data)?.as_ref(), &r).spectrum()?;
        let final_rank = numerical_rank(&spectrum.singular_values(), rows, options.max_condition);
        if final_rank == rank || pass == 3 {
            break;
        }
        rank = final_rank;
    }
    let identifiability = identifiability(&spectrum, rows, cost, options);
    Ok(Calibration {
        geometry: geometry(&p)?,
        parameters: p.to_vec(),
        iterations,
        rms_residual: rms(&r),
        rms_residual_nominal,
        identifiability,
    })
}

/// The report from the factors of the stacked Jacobian (`rows` rows) at the solution,
/// with residual sum of squares `ssr`.
fn identifiability(
    spectrum: &Spectrum,
    rows: usize,
    ssr: f64,
    options: &CalibOptions,
) -> Identifiability {
    let v = spectrum.v();
    let s = spectrum.singular_values();
    let s_max = s[0];
    let s_min = s[PARAMETERS - 1];
    let condition = if s_min > 0.0 {
        s_max / s_min
    } else {
        f64::INFINITY
    };
    let rank = numerical_rank(&s, rows, options.max_condition);
    // Only the `rank` estimated combinations use up degrees of freedom.
    let dof = rows - rank;
    let sigma = (ssr / dof as f64).sqrt();
    // cov = s² V Σ⁻² Vᵀ = W Wᵀ with W = s V Σ⁻¹, over the directions with σ_k > 0.
    let w = Mat::from_fn(PARAMETERS, PARAMETERS, |j, k| {
        if s[k] > 0.0 {
            sigma * v[(j, k)] / s[k]
        } else {
            0.0
        }
    });
    let cov = &w * w.transpose();
    let covariance: Vec<[f64; PARAMETERS]> = (0..PARAMETERS)
        .map(|i| std::array::from_fn(|j| cov[(i, j)]))
        .collect();
    let std: Vec<f64> = (0..PARAMETERS)
        .map(|j| {
            let null = (0..PARAMETERS).any(|k| s[k] == 0.0 && v[(j, k)] != 0.0);
            if null {
                f64::INFINITY
            } else {
                cov[(j, j)].max(0.0).sqrt()
            }
        })
        .collect();
    let unidentified = std
        .iter()
        .enumerate()
        .filter(|(_, x)| x.is_nan() || **x > options.max_std)
        .map(|(j, &x)| Unidentified {
            parameter: PARAMETER_NAMES[j],
            std: x,
        })
        .collect();
    let mut warnings = Vec::new();
    for k in (rank..PARAMETERS).rev() {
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
            condition: if s[k] > 0.0 {
                s_max / s[k]
            } else {
                f64::INFINITY
            },
            std: if s[k] > 0.0 {
                sigma / s[k]
            } else {
                f64::INFINITY
            },
            components,
        });
    }
    Identifiability {
        singular_values: s,
        condition,
        rank,
        dof,
        sigma,
        covariance,
        std,
        max_std: options.max_std,
        unidentified,
        warnings,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Noise, PoseBox, perturbed_geometry, synthetic_data};

    /// The step of the previous implementation, from the SVD: Δp = −Σ_k v_k σ_k g_k /
    /// (σ_k² + λ) over the estimated directions, g = Uᵀ r (the normal equations
    /// (JᵀJ + λI)Δp = −Jᵀr solved in the singular basis).
    fn lm_step_svd(j: MatRef<'_, f64>, r: &[f64], rank: usize, lambda: f64) -> [f64; PARAMETERS] {
        let svd = j.thin_svd().unwrap();
        let (u, s, v) = (svd.U(), svd.S().column_vector(), svd.V());
        let mut step = [0.0; PARAMETERS];
        for k in 0..rank {
            let g: f64 = (0..r.len()).map(|row| u[(row, k)] * r[row]).sum();
            let w = s[k] * g / (s[k] * s[k] + lambda);
            for (jj, x) in step.iter_mut().enumerate() {
                *x -= v[(jj, k)] * w;
            }
        }
        step
    }

    /// The normal equations (JᵀJ + λI)Δp = −Jᵀr, solved by Cholesky-free Gaussian
    /// elimination (nalgebra LU): a third, independent method.
    fn lm_step_normal(j: MatRef<'_, f64>, r: &[f64], lambda: f64) -> [f64; PARAMETERS] {
        let jn = nalgebra::DMatrix::from_fn(j.nrows(), j.ncols(), |a, b| j[(a, b)]);
        let rn = nalgebra::DVector::from_column_slice(r);
        let a = jn.transpose() * &jn + nalgebra::DMatrix::identity(PARAMETERS, PARAMETERS) * lambda;
        let b = -(jn.transpose() * rn);
        let x = a.lu().solve(&b).unwrap();
        std::array::from_fn(|k| x[k])
    }

    fn problem(poses: &PoseBox, count: usize) -> (Mat<f64>, Vec<f64>) {
        let nominal = Geometry::default();
        let truth = perturbed_geometry(&nominal, 4e-3, 1e-3, 21, 0).unwrap();
        let data = synthetic_data(&truth, poses, count, Noise::ISSUE, 21, 1);
        let p = parameters(&nominal);
        (stacked_jacobian(&p, &data).unwrap(), residuals(&p, &data))
    }

    fn max_rel_diff(a: &[f64; PARAMETERS], b: &[f64; PARAMETERS]) -> f64 {
        let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        a.iter()
            .zip(b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
            / scale
    }

    #[test]
    fn the_qr_step_equals_the_svd_and_normal_equation_steps_on_a_well_conditioned_problem() {
        let (j, r) = problem(&PoseBox::WORKSPACE, 60);
        let reduced = Reduced::new(j.as_ref(), &r);
        let s = reduced.spectrum().unwrap().singular_values();
        // The triangle has the singular values of J.
        let direct = j.thin_svd().unwrap();
        for (k, x) in s.iter().enumerate() {
            assert!((x / direct.S().column_vector()[k] - 1.0).abs() < 1e-12);
        }
        assert!(s[0] / s[PARAMETERS - 1] < 300.0, "{s:?}");
        let s2 = s[0] * s[0];
        for lambda in [0.0, 1e-8 * s2, 1e-6 * s2, 1e-2 * s2, s2] {
            let qr = reduced.step(None, lambda);
            let svd = lm_step_svd(j.as_ref(), &r, PARAMETERS, lambda);
            let normal = lm_step_normal(j.as_ref(), &r, lambda);
            // cond ≈ 130: the normal equations lose cond² ε ≈ 4e-12; QR and SVD ≈ cond ε.
            assert!(
                max_rel_diff(&qr, &svd) < 1e-12,
                "λ = {lambda}: {qr:?} vs {svd:?}"
            );
            assert!(
                max_rel_diff(&qr, &normal) < 1e-9,
                "λ = {lambda}: {qr:?} vs {normal:?}"
            );
        }
    }

    #[test]
    fn the_qr_step_in_the_estimated_subspace_equals_the_truncated_svd_step() {
        // A small patch: several singular values fall below σ_1/1e3.
        let patch = PoseBox {
            centre: [0.3, 0.2, 0.1],
            half_width: [0.05; 3],
        };
        let (j, r) = problem(&patch, 100);
        let reduced = Reduced::new(j.as_ref(), &r);
        let spectrum = reduced.spectrum().unwrap();
        let s = spectrum.singular_values();
        let rank = numerical_rank(&s, j.nrows(), 1e3);
        assert!(rank < PARAMETERS, "{s:?}");
        let basis = spectrum.basis(rank).unwrap();
        for lambda in [0.0, 1e-6 * s[0] * s[0], 1e-2 * s[0] * s[0]] {
            let qr = reduced.step(Some(basis.as_ref()), lambda);
            let truncated = lm_step_svd(j.as_ref(), &r, rank, lambda);
            assert!(
                max_rel_diff(&qr, &truncated) < 1e-10,
                "λ = {lambda}: {qr:?} vs {truncated:?}"
            );
        }
    }

    #[test]
    fn the_covariance_is_the_inverse_of_the_normal_matrix_times_s2() {
        let nominal = Geometry::default();
        let truth = perturbed_geometry(&nominal, 4e-3, 1e-3, 4, 0).unwrap();
        let data = synthetic_data(&truth, &PoseBox::WORKSPACE, 50, Noise::ISSUE, 4, 1);
        let fit = calibrate(&nominal, &data, &CalibOptions::default()).unwrap();
        let id = &fit.identifiability;
        assert_eq!((id.rank, id.dof), (PARAMETERS, 100 - PARAMETERS));
        let p: [f64; PARAMETERS] = std::array::from_fn(|k| fit.parameters[k]);
        // s² = SSR/(2N − 14) and cov = s²(JᵀJ)⁻¹, by nalgebra's inverse.
        let ssr = sum_squares(&residuals(&p, &data));
        let s2 = ssr / (2 * data.len() - PARAMETERS) as f64;
        assert!((id.sigma * id.sigma / s2 - 1.0).abs() < 1e-12);
        let j = stacked_jacobian(&p, &data).unwrap();
        let jn = nalgebra::DMatrix::from_fn(j.nrows(), j.ncols(), |a, b| j[(a, b)]);
        let inv = (jn.transpose() * jn).try_inverse().unwrap() * s2;
        for a in 0..PARAMETERS {
            for b in 0..PARAMETERS {
                let scale = (inv[(a, a)] * inv[(b, b)]).sqrt();
                assert!(
                    (id.covariance[a][b] - inv[(a, b)]).abs() < 1e-9 * scale,
                    "{a},{b}"
                );
            }
            assert!((id.std[a] - inv[(a, a)].sqrt()).abs() < 1e-9 * id.std[a]);
        }
    }
}

//! Incremental (sensorless) forward kinematics: the orientation from a known start and
//! the stream of limb lengths (eqs. 6–7 as corrected by the errata).

use core::fmt;
#[cfg(feature = "std")]
use core::str::FromStr;

#[cfg(not(feature = "std"))]
use num_traits::Float as _;

use nalgebra::{Matrix2, Matrix3, Rotation3, Vector2, Vector3};
use nswrist_geometry::{Euler, Geometry};

use crate::KinematicsError;
use crate::ik::length_range;
use crate::jacobian::MAX_CONDITION;
use crate::linalg::{So3Coefficients, orthonormalized, solve2};

/// The largest `max_iterations` accepted by [`Estimator::new`].
pub const MAX_ITERATIONS_LIMIT: usize = 1000;

/// How the vertical part of the per-sample increment is modelled.
///
/// The true increment over one sample, R(k) = exp(\[Ω\]×) R(k−1), has a horizontal part
/// fixed by the two lengths and a small vertical part from the Magnus expansion of
/// Ṙ = \[ω\]× R with ω_z = 0: Ω_z = −(T³/12) (ω × ω̇)_z + O(T⁵).
///
/// ```
/// use nswrist_kinematics::FkMethod;
/// assert_eq!("magnus".parse::<FkMethod>().unwrap(), FkMethod::Magnus);
/// assert_eq!(FkMethod::Screw.to_string(), "screw");
/// assert!("euler".parse::<FkMethod>().is_err());
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "lowercase")
)]
pub enum FkMethod {
    /// The paper's screw reading: φ = (φx, φy, 0). Drift ∝ T² along a smooth motion.
    ///
    /// Reference: eqs. 6–7.
    Screw,
    /// Adds the vertical Magnus term φz = −(φ(k−1) × φ(k))_z / 12, where φ(k−1) is the
    /// previous accepted increment. Drift ∝ T³; same cost per step. The default.
    ///
    /// The term assumes ω varies smoothly across samples. Under held limb rates, which
    /// jump at every sample, it is no better than screw: on the simulator's `robot-smc`
    /// the largest estimate error was 4.0e-7 rad with magnus and 1.0e-7 rad with screw.
    ///
    /// Reference: eqs. 6–7 and the errata (Incremental FK).
    #[default]
    Magnus,
}

impl FkMethod {
    /// Both methods, in the order of their names' listing.
    pub const ALL: [Self; 2] = [Self::Screw, Self::Magnus];

    /// The name parsed by [`FromStr`] and written by [`Display`](fmt::Display).
    ///
    /// ```
    /// use nswrist_kinematics::FkMethod;
    /// assert_eq!(FkMethod::Magnus.name(), "magnus");
    /// assert_eq!(" Screw ".parse::<FkMethod>().unwrap(), FkMethod::Screw);
    /// ```
    pub const fn name(self) -> &'static str {
        match self {
            Self::Screw => "screw",
            Self::Magnus => "magnus",
        }
    }
}

impl fmt::Display for FkMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(feature = "std")]
impl FromStr for FkMethod {
    type Err = KinematicsError;

    /// `screw` or `magnus`, ASCII case-insensitive, surrounding blanks ignored.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim();
        Self::ALL
            .into_iter()
            .find(|m| t.eq_ignore_ascii_case(m.name()))
            .ok_or_else(|| KinematicsError::UnknownMethod { found: s.into() })
    }
}

/// Tuning of the Newton solve in [`Estimator::update`]. Validated by [`Estimator::new`].
///
/// ```
/// use nswrist_kinematics::EstimatorOptions;
/// let o = EstimatorOptions { max_increment: 0.05, ..EstimatorOptions::default() };
/// assert_eq!(o.max_iterations, 20);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorOptions {
    /// The most Newton iterations per sample, in 1..=[`MAX_ITERATIONS_LIMIT`]. Default 20.
    pub max_iterations: usize,
    /// Accept when every |d_i(φ) − d_i| is at most this, m; finite and > 0.
    /// The tolerance used is never below 16 ε d_i (the round-off floor of eq. 5).
    /// Default 1e-14 m: at most about 4e-13 rad of orientation with the default geometry,
    /// whose Newton matrix has 1/σ_min from 6.4 rad/m (home) to about 40 rad/m over
    /// |α|, |β|, |γ| ≤ 1 (1e-13 m would allow up to 4e-12 rad).
    pub length_tolerance: f64,
    /// The largest rotation |φ| accepted in one sample, rad; finite, in (0, π/2).
    /// The method is local: Newton starts near the previous increment. Default 0.1 rad.
    pub max_increment: f64,
}

impl Default for EstimatorOptions {
    fn default() -> Self {
        Self {
            max_iterations: 20,
            length_tolerance: 1e-14,
            max_increment: 0.1,
        }
    }
}

impl EstimatorOptions {
    /// Check every field.
    ///
    /// # Errors
    /// [`KinematicsError::InvalidOption`] naming the first field out of range.
    ///
    /// ```
    /// use nswrist_kinematics::{EstimatorOptions, KinematicsError};
    /// assert!(EstimatorOptions::default().validate().is_ok());
    /// // A 2 rad step a sample is not an increment.
    /// let wide = EstimatorOptions { max_increment: 2.0, ..EstimatorOptions::default() };
    /// assert!(matches!(
    ///     wide.validate(),
    ///     Err(KinematicsError::InvalidOption { option: "max_increment", .. })
    /// ));
    /// ```
    pub fn validate(&self) -> Result<(), KinematicsError> {
        if !(1..=MAX_ITERATIONS_LIMIT).contains(&self.max_iterations) {
            return Err(KinematicsError::InvalidOption {
                option: "max_iterations",
                // Exact for any realistic count; only used in the message.
                value: self.max_iterations as f64,
                expected: "in 1..=1000",
            });
        }
        if !(self.length_tolerance.is_finite() && self.length_tolerance > 0.0) {
            return Err(KinematicsError::InvalidOption {
                option: "length_tolerance",
                value: self.length_tolerance,
                expected: "finite and > 0 (metres)",
            });
        }
        if !(self.max_increment > 0.0 && self.max_increment < core::f64::consts::FRAC_PI_2) {
            return Err(KinematicsError::InvalidOption {
                option: "max_increment",
                value: self.max_increment,
                expected: "in (0, π/2) (radians)",
            });
        }
        Ok(())
    }
}

/// What one accepted [`Estimator::update`] did.
///
/// ```
/// use nalgebra::{Rotation3, Vector3};
/// use nswrist_geometry::Geometry;
/// use nswrist_kinematics::{limb_lengths, Estimator, EstimatorOptions, FkMethod};
/// let g = Geometry::default();
/// let mut est = Estimator::new(g.clone(), Rotation3::identity(), FkMethod::Screw,
///     EstimatorOptions::default()).unwrap();
/// // One 1 ms sample of a 1 rad/s turn about x_b.
/// let step = est.update(&limb_lengths(&g, &Rotation3::new(Vector3::x() * 1e-3))).unwrap();
/// assert!((step.increment.x - 1e-3).abs() < 1e-12 && step.increment.z == 0.0);
/// assert!(step.residual <= 1e-14);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FkStep {
    /// Newton iterations used (0 when the predictor already met the tolerance).
    pub iterations: usize,
    /// The largest |d_i(φ) − d_i| at the accepted increment, m.
    pub residual: f64,
    /// The accepted increment φ (axis · angle, base frame), rad:
    /// R(k) = exp(\[φ\]×) R(k−1). φz is 0 for [`FkMethod::Screw`].
    pub increment: Vector3<f64>,
}

/// Sensorless incremental forward kinematics of the wrist.
///
/// It holds the current orientation R(k−1) and the last increment. Each
/// [`update`](Self::update) takes one sample of the two limb lengths and finds the
/// horizontal increment φ = (φx, φy) with
///
/// ```text
///     | exp([φ̃]×) R(k−1) B_i − A_i | = d_i(k),  i = 1, 2,     R(k) = exp([φ̃]×) R(k−1),
/// ```
///
/// φ̃ = (φx, φy, φz(φ)), φz = 0 ([`FkMethod::Screw`]) or the Magnus term
/// ([`FkMethod::Magnus`]). The increment multiplies on the left because the constraint
/// k_bᵀ ω = 0 acts on ω in the base frame (errata).
///
/// Newton's method on this 2×2 system uses the analytic Jacobian
/// ∂d_i/∂φ̃ = (A_i × p_i)ᵀ J_l(φ̃) / d_i, p_i = exp(\[φ̃\]×) R(k−1) B_i, with J_l the left
/// Jacobian of SO(3), chained with ∂φ̃/∂φ (which carries ∂φz/∂φ for Magnus), and starts
/// from the previous increment: on a smooth motion sampled at 1 kHz one iteration is
/// usually enough.
///
/// On any error the estimator is left exactly as it was: the last good estimate is kept.
/// No heap allocation in [`update`](Self::update), on success or on error.
///
/// ```
/// use nalgebra::{Rotation3, Vector3};
/// use nswrist_geometry::Geometry;
/// use nswrist_kinematics::{limb_lengths, orientation_error, Estimator, EstimatorOptions, FkMethod};
///
/// let geometry = Geometry::default();
/// let mut est = Estimator::new(
///     geometry.clone(), Rotation3::identity(), FkMethod::Screw, EstimatorOptions::default(),
/// ).unwrap();
/// // A 0.01 rad tilt about the horizontal axis (1, 1, 0)/√2 …
/// let truth = Rotation3::new(Vector3::new(1.0, 1.0, 0.0).normalize() * 0.01);
/// let step = est.update(&limb_lengths(&geometry, &truth)).unwrap();
/// // … is recovered from the two lengths alone, to far below a nanoradian.
/// assert!(orientation_error(est.rotation(), &truth) < 1e-12);
/// assert!(step.iterations <= 4);
/// ```
///
/// Reference: eqs. 6–7, errata (Incremental FK).
#[derive(Clone, Debug, PartialEq)]
pub struct Estimator {
    geometry: Geometry,
    method: FkMethod,
    options: EstimatorOptions,
    /// Per-limb (min, max) reachable length, m.
    ranges: [(f64, f64); 2],
    /// The current estimate R(k).
    rotation: Rotation3<f64>,
    /// The last accepted increment φ̃(k), rad (zero after `new` and `reset`).
    increment: Vector3<f64>,
    last_iterations: usize,
    max_iterations_used: usize,
}

/// One evaluation of the length equations at a trial horizontal increment.
struct Trial {
    /// φ̃ = (φx, φy, φz(φx, φy)), rad.
    phi: Vector3<f64>,
    coefficients: So3Coefficients,
    /// p_i = exp(\[φ̃\]×) R(k−1) B_i, base frame, m.
    p: [Vector3<f64>; 2],
    /// |p_i − A_i|, m.
    lengths: Vector2<f64>,
    /// |p_i − A_i| − d_i, m.
    residual: Vector2<f64>,
}

impl Estimator {
    /// Start at the known orientation `initial`.
    ///
    /// # Errors
    /// [`KinematicsError::InvalidOption`] for an option out of range and
    /// [`KinematicsError::InvalidRotation`] when `initial` is not finite or not
    /// orthonormal to 1e-9.
    ///
    /// ```
    /// use nalgebra::{Matrix3, Rotation3};
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, KinematicsError};
    /// let start = Euler::new(1.0, 0.5, 0.1).rotation(); // the paper's start (eq. 25)
    /// let est = Estimator::new(Geometry::default(), start, FkMethod::Magnus,
    ///     EstimatorOptions::default()).unwrap();
    /// assert_eq!(est.rotation(), &start);
    /// // A scaled matrix is no rotation.
    /// let bad = Rotation3::from_matrix_unchecked(Matrix3::identity() * 1.1);
    /// assert!(matches!(
    ///     Estimator::new(Geometry::default(), bad, FkMethod::Screw, EstimatorOptions::default()),
    ///     Err(KinematicsError::InvalidRotation { .. })
    /// ));
    /// ```
    pub fn new(
        geometry: Geometry,
        initial: Rotation3<f64>,
        method: FkMethod,
        options: EstimatorOptions,
    ) -> Result<Self, KinematicsError> {
        options.validate()?;
        let m = initial.matrix();
        let deviation = (m.transpose() * m - Matrix3::identity()).abs().max();
        if m.iter().any(|x| !x.is_finite()) || deviation > 1e-9 {
            return Err(KinematicsError::InvalidRotation {
                deviation: if deviation.is_finite() {
                    deviation
                } else {
                    f64::NAN
                },
            });
        }
        let ranges = [length_range(&geometry, 0), length_range(&geometry, 1)];
        Ok(Self {
            geometry,
            method,
            options,
            ranges,
            rotation: initial,
            increment: Vector3::zeros(),
            last_iterations: 0,
            max_iterations_used: 0,
        })
    }

    /// Take one sample of the limb **readings** (m), and advance the estimate.
    ///
    /// The lengths solved for are d_i = reading_i + o_i, with o_i the
    /// [length offsets](Geometry::length_offsets) of the estimator's own geometry (zero
    /// unless the geometry file sets them, e.g. after `nswrist calibrate`). So a reading is
    /// what the encoder says, while [`limb_lengths`](crate::limb_lengths) stays the true
    /// geometric length |R·B_i − A_i|.
    ///
    /// # Errors
    /// All leave the estimator unchanged:
    /// - [`KinematicsError::NonFiniteLength`] for a NaN or infinite length;
    /// - [`KinematicsError::Unreachable`] for a length no orientation gives;
    /// - [`KinematicsError::IncrementTooLarge`] when no orientation within
    ///   `max_increment` of the current one fits (a Newton iterate beyond twice the bound
    ///   is refused early, as divergence);
    /// - [`KinematicsError::SingularJacobian`] when the 2×2 Newton matrix has a condition
    ///   number above [`MAX_CONDITION`];
    /// - [`KinematicsError::NotConverged`] after `max_iterations` iterations.
    ///
    /// ```
    /// use nalgebra::Rotation3;
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_kinematics::{limb_lengths, Estimator, EstimatorOptions, FkMethod};
    /// let g = Geometry::default();
    /// let start = Euler::new(0.3, -0.2, 0.1).rotation();
    /// let mut est =
    ///     Estimator::new(g.clone(), start, FkMethod::Magnus, EstimatorOptions::default())
    ///         .unwrap();
    /// // Follow 100 samples of a slow horizontal turn from its lengths alone.
    /// let mut truth = start;
    /// for _ in 0..100 {
    ///     truth = Rotation3::new(nalgebra::Vector3::new(1e-3, -5e-4, 0.0)) * truth;
    ///     est.update(&limb_lengths(&g, &truth)).unwrap();
    /// }
    /// assert!(nswrist_kinematics::orientation_error(est.rotation(), &truth) < 1e-9);
    /// // A NaN reading is refused, and the estimate is kept.
    /// let before = *est.rotation();
    /// assert!(est.update(&nalgebra::Vector2::new(f64::NAN, 0.3)).is_err());
    /// assert_eq!(est.rotation(), &before);
    /// ```
    ///
    /// Reference: eqs. 6–7 (errata).
    pub fn update(&mut self, readings: &Vector2<f64>) -> Result<FkStep, KinematicsError> {
        let [o1, o2] = self.geometry.length_offsets();
        let lengths = readings + Vector2::new(o1, o2);
        let (trial, iterations) = self.solve(&lengths)?;
        let rotation = trial
            .coefficients
            .exp_apply_matrix(&trial.phi, self.rotation.matrix());
        self.rotation = Rotation3::from_matrix_unchecked(orthonormalized(&rotation));
        self.increment = trial.phi;
        self.last_iterations = iterations;
        self.max_iterations_used = self.max_iterations_used.max(iterations);
        Ok(FkStep {
            iterations,
            residual: trial.residual.abs().max(),
            increment: trial.phi,
        })
    }

    /// The current estimate ᵇR_p.
    ///
    /// ```
    /// use nalgebra::Rotation3;
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_kinematics::{limb_lengths, Estimator, EstimatorOptions, FkMethod};
    /// let g = Geometry::default();
    /// let start = Euler::new(0.3, -0.2, 0.1).rotation();
    /// let mut est =
    ///     Estimator::new(g.clone(), start, FkMethod::Magnus, EstimatorOptions::default())
    ///         .unwrap();
    /// let truth = Rotation3::new(nalgebra::Vector3::new(0.0, 2e-3, 0.0)) * start;
    /// est.update(&limb_lengths(&g, &truth)).unwrap();
    /// assert!((est.rotation().matrix() - truth.matrix()).amax() < 1e-12);
    /// ```
    pub fn rotation(&self) -> &Rotation3<f64> {
        &self.rotation
    }

    /// The current estimate as fixed XYZ Euler angles (eq. 8, + root).
    ///
    /// # Errors
    /// [`KinematicsError::Geometry`] wrapping gimbal lock (|β| = π/2).
    ///
    /// ```
    /// use nalgebra::Rotation3;
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_kinematics::{limb_lengths, Estimator, EstimatorOptions, FkMethod};
    /// let g = Geometry::default();
    /// let start = Euler::new(0.3, -0.2, 0.1).rotation();
    /// let mut est =
    ///     Estimator::new(g.clone(), start, FkMethod::Magnus, EstimatorOptions::default())
    ///         .unwrap();
    /// let q = est.euler().unwrap();
    /// assert!((q.alpha - 0.3).abs() < 1e-15 && (q.beta + 0.2).abs() < 1e-15);
    /// ```
    pub fn euler(&self) -> Result<Euler, KinematicsError> {
        Ok(Euler::from_rotation(&self.rotation)?)
    }

    /// The last accepted increment φ̃, rad (zero after [`new`](Self::new) and
    /// [`reset`](Self::reset)).
    ///
    /// ```
    /// use nalgebra::Rotation3;
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_kinematics::{limb_lengths, Estimator, EstimatorOptions, FkMethod};
    /// let g = Geometry::default();
    /// let start = Euler::new(0.3, -0.2, 0.1).rotation();
    /// let mut est =
    ///     Estimator::new(g.clone(), start, FkMethod::Magnus, EstimatorOptions::default())
    ///         .unwrap();
    /// assert_eq!(est.last_increment(), nalgebra::Vector3::zeros());
    /// let truth = Rotation3::new(nalgebra::Vector3::new(1e-3, 0.0, 0.0)) * start;
    /// est.update(&limb_lengths(&g, &truth)).unwrap();
    /// assert!((est.last_increment().x - 1e-3).abs() < 1e-9);
    /// ```
    pub fn last_increment(&self) -> Vector3<f64> {
        self.increment
    }

    /// Newton iterations used by the last accepted update.
    ///
    /// ```
    /// use nalgebra::Rotation3;
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_kinematics::{limb_lengths, Estimator, EstimatorOptions, FkMethod};
    /// let g = Geometry::default();
    /// let start = Euler::new(0.3, -0.2, 0.1).rotation();
    /// let mut est =
    ///     Estimator::new(g.clone(), start, FkMethod::Magnus, EstimatorOptions::default())
    ///         .unwrap();
    /// // The same lengths again: the predictor (the last increment, zero) already fits.
    /// est.update(&limb_lengths(&g, &start)).unwrap();
    /// assert_eq!(est.last_iterations(), 0);
    /// ```
    pub fn last_iterations(&self) -> usize {
        self.last_iterations
    }

    /// The most Newton iterations any accepted update has used since [`new`](Self::new)
    /// (kept across [`reset`](Self::reset)).
    ///
    /// ```
    /// use nalgebra::Rotation3;
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_kinematics::{limb_lengths, Estimator, EstimatorOptions, FkMethod};
    /// let g = Geometry::default();
    /// let start = Euler::new(0.3, -0.2, 0.1).rotation();
    /// let mut est =
    ///     Estimator::new(g.clone(), start, FkMethod::Magnus, EstimatorOptions::default())
    ///         .unwrap();
    /// let truth = Rotation3::new(nalgebra::Vector3::new(0.02, 0.0, 0.0)) * start;
    /// est.update(&limb_lengths(&g, &truth)).unwrap();
    /// let most = est.max_iterations_used();
    /// assert!(most >= 1 && most <= EstimatorOptions::default().max_iterations);
    /// est.reset(start);
    /// assert_eq!(est.max_iterations_used(), most);
    /// ```
    pub fn max_iterations_used(&self) -> usize {
        self.max_iterations_used
    }

    /// Restart from a known orientation, forgetting the last increment.
    ///
    /// `rotation` is taken as given: it must be a proper rotation (see
    /// [`Estimator::new`], which checks it).
    ///
    /// ```
    /// use nalgebra::Rotation3;
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_kinematics::{limb_lengths, Estimator, EstimatorOptions, FkMethod};
    /// let g = Geometry::default();
    /// let start = Euler::new(0.3, -0.2, 0.1).rotation();
    /// let mut est =
    ///     Estimator::new(g.clone(), start, FkMethod::Magnus, EstimatorOptions::default())
    ///         .unwrap();
    /// let elsewhere = Euler::new(-0.5, 0.4, 1.0).rotation();
    /// est.reset(elsewhere);
    /// assert_eq!(est.rotation(), &elsewhere);
    /// assert_eq!(est.last_increment(), nalgebra::Vector3::zeros());
    /// ```
    pub fn reset(&mut self, rotation: Rotation3<f64>) {
        self.rotation = rotation;
        self.increment = Vector3::zeros();
        self.last_iterations = 0;
    }

    /// Restart from `rotation` with `increment` (rad, base frame) taken as the last
    /// accepted increment: Newton's first guess of the next one, and for
    /// [`FkMethod::Magnus`] the φ(k−1) of its vertical term. For callers that move the
    /// estimate between updates (a filter that corrects it) and know how it moves.
    ///
    /// `rotation` is taken as given, as in [`reset`](Self::reset).
    ///
    /// ```
    /// use nalgebra::{Rotation3, Vector3};
    /// use nswrist_geometry::Geometry;
    /// use nswrist_kinematics::{limb_lengths, Estimator, EstimatorOptions, FkMethod};
    /// let g = Geometry::default();
    /// let mut e = Estimator::new(g.clone(), Rotation3::identity(), FkMethod::Screw,
    ///     EstimatorOptions::default()).unwrap();
    /// let step = Vector3::new(1e-3, -2e-3, 0.0);
    /// // The guess is the increment itself: Newton accepts it at once.
    /// e.restart(Rotation3::identity(), step);
    /// let fk = e.update(&limb_lengths(&g, &Rotation3::new(step))).unwrap();
    /// assert!(fk.iterations <= 1);
    /// ```
    pub fn restart(&mut self, rotation: Rotation3<f64>, increment: Vector3<f64>) {
        self.rotation = rotation;
        self.increment = increment;
    }

    /// The geometry the lengths refer to.
    ///
    /// ```
    /// use nalgebra::Rotation3;
    /// use nswrist_geometry::Geometry;
    /// use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod};
    /// let g = Geometry::default().with_length_offsets([1e-3, 0.0]).unwrap();
    /// let est = Estimator::new(g.clone(), Rotation3::identity(), FkMethod::Screw,
    ///     EstimatorOptions::default()).unwrap();
    /// assert_eq!(est.geometry(), &g);
    /// assert_eq!(est.geometry().length_offsets(), [1e-3, 0.0]);
    /// ```
    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }

    /// The increment model in use.
    ///
    /// ```
    /// use nalgebra::Rotation3;
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_kinematics::{limb_lengths, Estimator, EstimatorOptions, FkMethod};
    /// let g = Geometry::default();
    /// let start = Euler::new(0.3, -0.2, 0.1).rotation();
    /// let mut est =
    ///     Estimator::new(g.clone(), start, FkMethod::Magnus, EstimatorOptions::default())
    ///         .unwrap();
    /// assert_eq!(est.method(), FkMethod::Magnus);
    /// ```
    pub fn method(&self) -> FkMethod {
        self.method
    }

    /// The validated options.
    ///
    /// ```
    /// use nalgebra::Rotation3;
    /// use nswrist_geometry::Geometry;
    /// use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod};
    /// let tight = EstimatorOptions { max_increment: 0.02, ..EstimatorOptions::default() };
    /// let est = Estimator::new(Geometry::default(), Rotation3::identity(), FkMethod::Screw,
    ///     tight).unwrap();
    /// assert_eq!(est.options().max_increment, 0.02);
    /// assert_eq!(est.options(), &tight);
    /// ```
    pub fn options(&self) -> &EstimatorOptions {
        &self.options
    }

    /// φ̃ from the horizontal unknowns: φz = −(φ(k−1) × φ)_z / 12 for Magnus.
    #[inline]
    fn full_increment(&self, h: &Vector2<f64>) -> Vector3<f64> {
        let z = match self.method {
            FkMethod::Screw => 0.0,
            FkMethod::Magnus => -(self.increment.x * h.y - self.increment.y * h.x) * (1.0 / 12.0),
        };
        Vector3::new(h.x, h.y, z)
    }

    /// ∂φz/∂(φx, φy): zero for Screw, (φy(k−1), −φx(k−1)) / 12 for Magnus.
    #[inline]
    fn vertical_gradient(&self) -> Vector2<f64> {
        match self.method {
            FkMethod::Screw => Vector2::zeros(),
            FkMethod::Magnus => Vector2::new(self.increment.y, -self.increment.x) * (1.0 / 12.0),
        }
    }

    /// Evaluate the length equations at horizontal increment `h`; `q` = R(k−1) B_i.
    #[inline]
    fn trial(&self, q: &[Vector3<f64>; 2], h: &Vector2<f64>, target: &Vector2<f64>) -> Trial {
        let phi = self.full_increment(h);
        let coefficients = So3Coefficients::new(&phi);
        let [a1, a2] = self.geometry.base_joints();
        let p = [
            coefficients.exp_apply(&phi, &q[0]),
            coefficients.exp_apply(&phi, &q[1]),
        ];
        let lengths = Vector2::new((p[0] - a1).norm(), (p[1] - a2).norm());
        Trial {
            phi,
            coefficients,
            p,
            lengths,
            residual: lengths - target,
        }
    }

    /// The analytic Newton matrix ∂(d₁, d₂)/∂(φx, φy) at a trial:
    /// row i = (A_i × p_i)ᵀ J_l(φ̃) ∂φ̃/∂φ / d_i(φ̃).
    #[inline]
    fn newton_matrix(&self, trial: &Trial) -> Matrix2<f64> {
        let m = self.vertical_gradient();
        let mut j = Matrix2::zeros();
        for i in 0..2 {
            let n = self.geometry.base_joint(i).cross(&trial.p[i]);
            let g = trial
                .coefficients
                .left_jacobian_transpose_apply(&trial.phi, &n)
                / trial.lengths[i];
            j[(i, 0)] = g.x + g.z * m.x;
            j[(i, 1)] = g.y + g.z * m.y;
        }
        j
    }

    /// Newton from the previous increment; returns the accepted trial and the iterations.
    fn solve(&self, target: &Vector2<f64>) -> Result<(Trial, usize), KinematicsError> {
        for i in 0..2 {
            let length = target[i];
            if !length.is_finite() {
                return Err(KinematicsError::NonFiniteLength { limb: i + 1 });
            }
            let (min, max) = self.ranges[i];
            if !(min..=max).contains(&length) {
                return Err(KinematicsError::Unreachable {
                    limb: i + 1,
                    length,
                    min,
                    max,
                });
            }
        }
        let floor = 16.0 * f64::EPSILON;
        let tolerance = Vector2::new(
            self.options.length_tolerance.max(floor * target[0]),
            self.options.length_tolerance.max(floor * target[1]),
        );
        let [b1, b2] = self.geometry.platform_joints();
        let q = [self.rotation * b1, self.rotation * b2];
        let max = self.options.max_increment;

        let mut h = self.increment.xy();
        let mut iterations = 0;
        loop {
            let trial = self.trial(&q, &h, target);
            let residual = trial.residual.abs().max();
            if !residual.is_finite() {
                return Err(KinematicsError::NotConverged {
                    iterations,
                    residual: f64::NAN,
                });
            }
            if trial.residual[0].abs() <= tolerance[0] && trial.residual[1].abs() <= tolerance[1] {
                let angle = trial.phi.norm();
                if angle > max {
                    return Err(KinematicsError::IncrementTooLarge { angle, max });
                }
                return Ok((trial, iterations));
            }
            if iterations == self.options.max_iterations {
                return Err(KinematicsError::NotConverged {
                    iterations,
                    residual,
                });
            }
            let step = solve2(&self.newton_matrix(&trial), &-trial.residual, MAX_CONDITION)
                .map_err(|condition| KinematicsError::SingularJacobian { condition })?;
            h += step;
            iterations += 1;
            let angle = self.full_increment(&h).norm();
            if angle.is_nan() || angle > 2.0 * max {
                return Err(KinematicsError::IncrementTooLarge { angle, max });
            }
        }
    }
}

/// The angle, rad, of the rotation R_a R_bᵀ between two orientations: the error measure
/// of the estimator, |log(R_est R_trueᵀ)|.
///
/// Uses atan2(‖vee(M − Mᵀ)‖/2, (tr M − 1)/2), accurate for tiny angles (unlike the
/// arccosine of the trace, which loses half the digits there).
///
/// ```
/// use nalgebra::{Rotation3, Vector3};
/// use nswrist_kinematics::orientation_error;
/// let a = Rotation3::new(Vector3::new(0.0, 0.3, 0.0));
/// let b = Rotation3::new(Vector3::new(0.0, 0.3 + 1e-12, 0.0));
/// // 1e-12 rad apart, resolved to round-off (the arccosine would say 0 or ~1e-8).
/// assert!((orientation_error(&a, &b) - 1e-12).abs() < 1e-15);
/// ```
pub fn orientation_error(a: &Rotation3<f64>, b: &Rotation3<f64>) -> f64 {
    let m = a.matrix() * b.matrix().transpose();
    let s = Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    )
    .norm()
        * 0.5;
    let c = (m.trace() - 1.0) * 0.5;
    s.atan2(c)
}

/// The squared chordal distance ‖R_a − R_b‖_F² between two orientations, a strictly
/// increasing function of their angle θ = [`orientation_error`] on [0, π]:
/// ‖R_a − R_b‖_F² = 2 (3 − tr(R_a R_bᵀ)) = 4 (1 − cos θ) = 8 sin²(θ/2).
///
/// For a running maximum of the angle: 18 flops and no product or trigonometry, and
/// as accurate as the angle for tiny θ (the entries are subtracted, not the trace).
/// [`angle_from_chordal_squared`] turns the maximum back into an angle once.
///
/// ```
/// use nalgebra::{Rotation3, Vector3};
/// use nswrist_kinematics::{angle_from_chordal_squared, chordal_distance_squared};
/// let a = Rotation3::new(Vector3::new(0.0, 0.3, 0.0));
/// let b = Rotation3::new(Vector3::new(0.0, 0.3 + 1e-7, 0.0));
/// let angle = angle_from_chordal_squared(chordal_distance_squared(&a, &b));
/// assert!((angle - 1e-7).abs() < 1e-15);
/// ```
#[inline]
pub fn chordal_distance_squared(a: &Rotation3<f64>, b: &Rotation3<f64>) -> f64 {
    (a.matrix() - b.matrix()).norm_squared()
}

/// The angle θ, rad, whose squared chordal distance is `chord2`: θ = 2 asin(√(chord2 / 8)),
/// the inverse of [`chordal_distance_squared`] (clamped to π above its range, 8).
///
/// ```
/// use nswrist_kinematics::angle_from_chordal_squared;
/// // A half turn is the largest chord: ‖R_a − R_b‖²_F = 8.
/// assert_eq!(angle_from_chordal_squared(8.0), std::f64::consts::PI);
/// assert_eq!(angle_from_chordal_squared(9.0), std::f64::consts::PI);
/// // 8 sin²(θ/2) for θ = 0.5 rad.
/// let chord2 = 8.0 * (0.25f64).sin().powi(2);
/// assert!((angle_from_chordal_squared(chord2) - 0.5).abs() < 1e-15);
/// ```
#[inline]
pub fn angle_from_chordal_squared(chord2: f64) -> f64 {
    2.0 * (chord2 * 0.125).sqrt().min(1.0).asin()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::limb_lengths;
    use proptest::prelude::*;

    fn estimator(method: FkMethod, previous: Vector3<f64>) -> Estimator {
        let r = Euler::new(0.3, -0.4, 0.5).rotation();
        let mut e =
            Estimator::new(Geometry::default(), r, method, EstimatorOptions::default()).unwrap();
        e.increment = previous;
        e
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 128,
            rng_seed: proptest::test_runner::RngSeed::Fixed(44),
            ..ProptestConfig::default()
        })]
        #[test]
        fn newton_matrix_matches_finite_difference(
            hx in -0.05..0.05f64, hy in -0.05..0.05f64,
            px in -0.05..0.05f64, py in -0.05..0.05f64,
            magnus in any::<bool>(),
        ) {
            let method = if magnus { FkMethod::Magnus } else { FkMethod::Screw };
            let e = estimator(method, Vector3::new(px, py, 0.0));
            let [b1, b2] = e.geometry.platform_joints();
            let q = [e.rotation * b1, e.rotation * b2];
            let target = Vector2::new(0.35, 0.36);
            let h = Vector2::new(hx, hy);
            let analytic = e.newton_matrix(&e.trial(&q, &h, &target));
            let step = 1e-6;
            for j in 0..2 {
                let dh = Vector2::ith(j, step);
                let fd = (e.trial(&q, &(h + dh), &target).residual
                    - e.trial(&q, &(h - dh), &target).residual) / (2.0 * step);
                // Truncation ~h²·0.2 m ≈ 2e-13, round-off ~ε·0.35/h ≈ 4e-11 (m/rad).
                prop_assert!((analytic.column(j) - fd).abs().max() < 2e-10,
                    "column {j}: {} vs {fd}", analytic.column(j));
            }
        }
    }

    #[test]
    fn magnus_term_enters_the_jacobian() {
        // With a large previous increment the vertical term matters to the Jacobian:
        // dropping ∂φz/∂φ would disagree with the difference by ~|φ(k−1)|/12 relative.
        let e = estimator(FkMethod::Magnus, Vector3::new(0.08, -0.06, 0.0));
        let s = estimator(FkMethod::Screw, Vector3::new(0.08, -0.06, 0.0));
        let [b1, b2] = e.geometry.platform_joints();
        let q = [e.rotation * b1, e.rotation * b2];
        let target = Vector2::new(0.35, 0.36);
        let h = Vector2::new(0.02, 0.01);
        let with = e.newton_matrix(&e.trial(&q, &h, &target));
        let without = s.newton_matrix(&s.trial(&q, &h, &target));
        assert!((with - without).abs().max() > 1e-4);
    }

    #[test]
    fn method_names_round_trip() {
        for m in FkMethod::ALL {
            assert_eq!(m.to_string().parse::<FkMethod>().unwrap(), m);
        }
        assert_eq!(" Screw ".parse::<FkMethod>().unwrap(), FkMethod::Screw);
        let e = "rk4".parse::<FkMethod>().unwrap_err();
        assert_eq!(
            e,
            KinematicsError::UnknownMethod {
                found: "rk4".into()
            }
        );
        let msg = e.to_string();
        assert!(msg.contains("`screw`") && msg.contains("`magnus`"), "{msg}");
    }

    #[test]
    fn options_are_validated_by_name() {
        let base = EstimatorOptions::default();
        assert!(base.validate().is_ok());
        let cases = [
            (
                EstimatorOptions {
                    max_iterations: 0,
                    ..base
                },
                "max_iterations",
            ),
            (
                EstimatorOptions {
                    max_iterations: 1001,
                    ..base
                },
                "max_iterations",
            ),
            (
                EstimatorOptions {
                    length_tolerance: 0.0,
                    ..base
                },
                "length_tolerance",
            ),
            (
                EstimatorOptions {
                    length_tolerance: -1e-9,
                    ..base
                },
                "length_tolerance",
            ),
            (
                EstimatorOptions {
                    length_tolerance: f64::NAN,
                    ..base
                },
                "length_tolerance",
            ),
            (
                EstimatorOptions {
                    length_tolerance: f64::INFINITY,
                    ..base
                },
                "length_tolerance",
            ),
            (
                EstimatorOptions {
                    max_increment: 0.0,
                    ..base
                },
                "max_increment",
            ),
            (
                EstimatorOptions {
                    max_increment: 1.6,
                    ..base
                },
                "max_increment",
            ),
            (
                EstimatorOptions {
                    max_increment: f64::NAN,
                    ..base
                },
                "max_increment",
            ),
        ];
        for (options, name) in cases {
            let got = Estimator::new(
                Geometry::default(),
                Rotation3::identity(),
                FkMethod::Screw,
                options,
            );
            match got {
                Err(KinematicsError::InvalidOption { option, .. }) => assert_eq!(option, name),
                other => panic!("{options:?}: expected InvalidOption({name}), got {other:?}"),
            }
        }
    }

    #[test]
    fn initial_rotation_is_validated() {
        let g = Geometry::default();
        let o = EstimatorOptions::default();
        let skewed = Rotation3::from_matrix_unchecked(Matrix3::new(
            1.0, 0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0,
        ));
        let nan = Rotation3::from_matrix_unchecked(Matrix3::from_element(f64::NAN));
        for r in [skewed, nan] {
            assert!(matches!(
                Estimator::new(g.clone(), r, FkMethod::Magnus, o),
                Err(KinematicsError::InvalidRotation { .. })
            ));
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256,
            rng_seed: proptest::test_runner::RngSeed::Fixed(45),
            ..ProptestConfig::default()
        })]
        /// The chordal measure against the independent angle of R_a R_bᵀ (atan2 of the
        /// skew part and the trace): the same angle, from tiny to near π.
        #[test]
        fn chordal_distance_gives_the_orientation_error(
            a in -3.0..3.0f64, b in -1.5..1.5f64, g in -3.0..3.0f64,
            x in -1.0..1.0f64, y in -1.0..1.0f64, z in -1.0..1.0f64,
            angle in prop_oneof![1e-12..1e-6f64, 1e-6..1e-2f64, 1e-2..3.1f64],
        ) {
            let axis = Vector3::new(x, y, z);
            prop_assume!(axis.norm() > 1e-3);
            let base = Euler::new(a, b, g).rotation();
            let other = Rotation3::new(axis.normalize() * angle) * base;
            let reference = orientation_error(&other, &base);
            let chord2 = chordal_distance_squared(&other, &base);
            // 8 sin²(θ/2) in closed form, then back to the angle.
            let closed = 8.0 * (0.5 * reference).sin().powi(2);
            prop_assert!((chord2 - closed).abs() <= 1e-15 * (1.0 + closed) + 8.0 * f64::EPSILON * angle);
            let back = angle_from_chordal_squared(chord2);
            // Both are round-off limited by the entries (~1e-16 absolute); the arcsine
            // amplifies that by 1/cos(θ/2) towards π.
            let tol = 2e-15 / (0.5 * reference).cos();
            prop_assert!((back - reference).abs() < tol, "{back} vs {reference}");
        }
    }

    #[test]
    fn chordal_angle_is_monotone_and_clamped() {
        let base = Rotation3::identity();
        let mut last = -1.0;
        for k in 0..=314 {
            let angle = k as f64 * 0.01;
            let c = chordal_distance_squared(&Rotation3::new(Vector3::new(0.0, 0.0, angle)), &base);
            assert!(c > last, "{angle}");
            last = c;
        }
        assert_eq!(angle_from_chordal_squared(0.0), 0.0);
        assert_eq!(angle_from_chordal_squared(8.0), core::f64::consts::PI);
        assert_eq!(angle_from_chordal_squared(9.0), core::f64::consts::PI);
    }

    #[test]
    fn orientation_error_is_accurate_small_and_large() {
        let base = Euler::new(0.2, 0.3, -0.1).rotation();
        for angle in [1e-14, 1e-9, 1e-3, 0.5, 3.0] {
            let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
            let other = Rotation3::new(axis * angle) * base;
            let got = orientation_error(&other, &base);
            assert!(
                (got - angle).abs() < 1e-15 + 1e-14 * angle,
                "{got} vs {angle}"
            );
        }
    }

    #[test]
    fn orthonormalization_shrinks_the_error_quadratically() {
        let r = Euler::new(0.3, 0.2, 0.1).rotation().into_inner() * (1.0 + 1e-8);
        let before = (r.transpose() * r - Matrix3::identity()).abs().max();
        let fixed = orthonormalized(&r);
        let after = (fixed.transpose() * fixed - Matrix3::identity())
            .abs()
            .max();
        assert!(before > 1e-8 && after < 1e-15, "{before} → {after}");
    }

    #[test]
    fn readings_are_lengths_minus_the_offsets_of_the_geometry() {
        let g = Geometry::default();
        let offset = g.clone().with_length_offsets([2e-3, -1e-3]).unwrap();
        let options = EstimatorOptions::default();
        let r0 = Rotation3::identity();
        let mut plain = Estimator::new(g.clone(), r0, FkMethod::Magnus, options).unwrap();
        let mut shifted = Estimator::new(offset, r0, FkMethod::Magnus, options).unwrap();
        for k in 1..=50 {
            let truth = Euler::new(0.004 * f64::from(k), -0.002 * f64::from(k), 0.0).rotation();
            let d = limb_lengths(&g, &truth);
            plain.update(&d).unwrap();
            shifted.update(&(d - Vector2::new(2e-3, -1e-3))).unwrap();
        }
        assert!(orientation_error(plain.rotation(), shifted.rotation()) < 1e-12);
        // Fed the true lengths as readings, the offset estimator sees lengths 2 mm and
        // -1 mm off and so a different orientation.
        let mut wrong = Estimator::new(
            g.clone().with_length_offsets([2e-3, -1e-3]).unwrap(),
            r0,
            FkMethod::Magnus,
            options,
        )
        .unwrap();
        wrong.update(&limb_lengths(&g, &r0)).unwrap();
        assert!(orientation_error(wrong.rotation(), &r0) > 1e-3);
    }

    #[test]
    fn reset_forgets_the_increment() {
        let g = Geometry::default();
        let mut e = Estimator::new(
            g.clone(),
            Rotation3::identity(),
            FkMethod::Magnus,
            EstimatorOptions::default(),
        )
        .unwrap();
        let truth = Rotation3::new(Vector3::new(0.01, 0.0, 0.0));
        e.update(&limb_lengths(&g, &truth)).unwrap();
        assert!(e.last_increment().norm() > 0.0);
        let used = e.max_iterations_used();
        let home = Euler::new(0.1, 0.0, 0.0).rotation();
        e.reset(home);
        assert_eq!(e.rotation(), &home);
        assert_eq!(e.last_increment(), Vector3::zeros());
        assert_eq!(e.max_iterations_used(), used);
        assert!((e.euler().unwrap().alpha - 0.1).abs() < 1e-15);
    }

    /// `last_iterations` is the count of the step just accepted: at least one Newton
    /// iteration from rest to a moved pose (the zero predictor misses it by far more
    /// than the tolerance), none when the same lengths come again after a reset.
    #[test]
    fn last_iterations_is_the_count_of_the_last_step() {
        let g = Geometry::default();
        let start = Euler::new(0.3, -0.2, 0.1).rotation();
        let mut e = Estimator::new(
            g.clone(),
            start,
            FkMethod::Magnus,
            EstimatorOptions::default(),
        )
        .unwrap();
        let truth = Rotation3::new(Vector3::new(0.02, -0.01, 0.0)) * start;
        let step = e.update(&limb_lengths(&g, &truth)).unwrap();
        assert!(step.iterations >= 1);
        assert_eq!(e.last_iterations(), step.iterations);
        e.reset(truth);
        let again = e.update(&limb_lengths(&g, &truth)).unwrap();
        assert_eq!((again.iterations, e.last_iterations()), (0, 0));
    }

    /// `method` is the one given to `new`, for both: with Screw the accepted increment
    /// has no vertical part (eqs. 6–7), with Magnus it has, after a second step.
    #[test]
    fn method_is_the_one_given() {
        let g = Geometry::default();
        let start = Euler::new(0.3, -0.2, 0.1).rotation();
        for method in [FkMethod::Screw, FkMethod::Magnus] {
            let mut e =
                Estimator::new(g.clone(), start, method, EstimatorOptions::default()).unwrap();
            assert_eq!(e.method(), method);
            let first = Rotation3::new(Vector3::new(0.02, 0.0, 0.0)) * start;
            let second = Rotation3::new(Vector3::new(0.0, 0.02, 0.0)) * first;
            e.update(&limb_lengths(&g, &first)).unwrap();
            let step = e.update(&limb_lengths(&g, &second)).unwrap();
            assert_eq!(step.increment.z == 0.0, method == FkMethod::Screw);
        }
    }

    /// One Magnus step under `max_increment` from (0.3, −0.2, 0.1) on the default wrist to
    /// the lengths of that pose turned by `turn` (base frame, rad).
    fn first_step_within(
        turn: Vector3<f64>,
        max_increment: f64,
    ) -> Result<FkStep, KinematicsError> {
        let g = Geometry::default();
        let start = Euler::new(0.3, -0.2, 0.1).rotation();
        let lengths = limb_lengths(&g, &(Rotation3::new(turn) * start));
        let options = EstimatorOptions {
            max_increment,
            ..EstimatorOptions::default()
        };
        Estimator::new(g, start, FkMethod::Magnus, options)?.update(&lengths)
    }

    /// `max_increment` bounds the accepted |φ| inclusively: a step of exactly the bound
    /// is accepted (the bound set to the |φ| an unbounded run accepts, the same solve),
    /// and one between the bound and twice it (so the in-loop guard lets it through) is
    /// refused once converged.
    #[test]
    fn the_increment_bound_is_inclusive_and_checked_at_convergence() {
        let turn = Vector3::new(0.03, -0.02, 0.0);
        let with_bound = |max_increment| first_step_within(turn, max_increment);
        let angle = with_bound(0.1).unwrap().increment.norm();
        assert!((angle - 0.03f64.hypot(0.02)).abs() < 1e-9);
        assert_eq!(with_bound(angle).unwrap().increment.norm(), angle);
        let tight = 0.75 * angle;
        assert!(matches!(
            with_bound(tight),
            Err(KinematicsError::IncrementTooLarge { angle: a, max }) if a == angle && max == tight
        ));
    }

    /// A Newton iterate beyond twice `max_increment` is refused early, as divergence:
    /// the refusal names that iterate's angle (above 2·max), not the converged |φ| that
    /// a run with a wide bound accepts.
    #[test]
    fn an_iterate_beyond_twice_the_bound_is_refused_before_converging() {
        let turn = Vector3::new(0.4, -0.3, 0.0);
        let with_bound = |max_increment| first_step_within(turn, max_increment);
        let converged = with_bound(1.5).unwrap().increment.norm();
        let max = 0.1;
        match with_bound(max) {
            Err(KinematicsError::IncrementTooLarge { angle, max: m }) => {
                assert_eq!(m, max);
                assert!(angle > 2.0 * max, "{angle}");
                assert!((angle - converged).abs() > 1e-9, "{angle} vs {converged}");
            }
            other => panic!("{other:?}"),
        }
    }

    /// An iterate of exactly twice the bound is not refused early: the guard is strict.
    /// The first Newton iterate's angle a1 is what a tiny bound's refusal names; under a
    /// bound of a1/2 (2·max = a1 exactly) the solve goes on, so its refusal names another
    /// angle (a later iterate's, or the converged one, above the bound).
    #[test]
    fn an_iterate_of_exactly_twice_the_bound_goes_on() {
        let turn = Vector3::new(0.4, -0.3, 0.0);
        let refused_at = |max_increment| match first_step_within(turn, max_increment) {
            Err(KinematicsError::IncrementTooLarge { angle, .. }) => angle,
            other => panic!("{other:?}"),
        };
        let first = refused_at(1e-6);
        assert!(first > 0.1, "{first}");
        let half = first / 2.0;
        assert_eq!(2.0 * half, first);
        let later = refused_at(half);
        assert_ne!(later, first);
    }
}

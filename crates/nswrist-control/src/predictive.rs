//! The predictive estimator: an error-state Kalman filter on SO(3) that predicts the
//! pose from the limb rates the cycle commanded and corrects it with the two length
//! readings.
//!
//! # Model
//! Nominal state: the rotation R̂ and a horizontal angular-velocity bias b̂ = (b_x, b_y)
//! (base frame, rad/s), the part of the platform's motion that the commanded limb rates
//! do not explain: the disturbance of the paper on β̇ (ω_d = d·(−sin γ, cos γ, 0), eqs.
//! 13 and 15), a stuck limb, a drive that differs from its model. Error state
//! x = (δθ, δb) ∈ ℝ⁵ with R = exp(\[δθ\]×)·R̂: δθ in the base frame, where the roller's
//! constraint k_bᵀω = 0 acts, so the motion and its noise are horizontal.
//!
//! Prediction over one sample, with the commanded limb rates through the model of the
//! drives ([`LimbDrive`]: delay, rate limit, lag), giving the travel Δd of the limbs:
//! ```text
//! R̂⁻ = the rotation one incremental-FK step (eqs. 6–7) from R̂ at the lengths
//!      d(R̂) + Δd + D⁻¹N_h(R̂)·b̂·Ts   (eqs. 5, 9–10: the bias moves the limbs too),
//! b̂⁻ = b̂,
//! F = [[I₃, Ts·E], [0, I₂]],  E = [[1, 0], [0, 1], [0, 0]],
//! Q = diag(σ_ω²Ts², σ_ω²Ts², (10⁻³σ_ωTs)², σ_ḃ²Ts², σ_ḃ²Ts²),
//! ```
//! σ_ω = `rate_std` (white unmodelled horizontal rate), σ_ḃ = `bias_rate` (the bias as a
//! random walk: a disturbance changing at up to σ_ḃ rad/s²); the vertical entry is the
//! order of the Magnus term a horizontal step leaves out. F drops the O(|φ|) terms of the
//! error's own motion (the increment φ ≈ 1e-3 rad a sample), which σ_ω covers.
//!
//! Measurement: the readings plus the geometry's offsets, z = d(R) + v, v ~ N(0, σ_d²I)
//! with σ_d = `length_std`, and by eq. 9 (d_i ḋ_i = c_i e_i (a_i × b_i)ᵀ ω)
//! H = [D⁻¹N_{1:2}(R̂⁻), 0₂ₓ₂]. Innovation y = z − d(R̂⁻), S = HP⁻Hᵀ + σ_d²I; the
//! readings are refused as an outlier when the normalised innovation squared yᵀS⁻¹y
//! passes `gate` (χ² with 2 degrees of freedom: 13.8 is a 0.1 % false-alarm rate;
//! Bar-Shalom, Li & Kirubarajan, *Estimation with Applications to Tracking and
//! Navigation*, 2001, §5.4.2, the validation gate). After `max_rejections` refusals in a
//! row the model, not the reading, is taken to be wrong (a stuck limb, a drive unlike its
//! model): the horizontal variances of δθ are widened by a², a = |H_h⁻¹y| the angle the
//! innovation implies through the horizontal block of H (the motion missed is horizontal,
//! by the roller's constraint), those of δb by (a / (max_rejections·Ts))², the rate that
//! built it up, and the readings are taken (re-acquisition). The pose is first carried
//! from the last corrected one through the refused readings and this one by the
//! incremental FK (eqs. 6–7), as the plain estimator would have: the readings, not the
//! failed model, say which path the platform took, and on a nonholonomic wrist the path
//! sets γ (the roller's constraint is not integrable), which no correction of the end
//! pose by the two lengths recovers. Up to [`REPLAYED`] refused readings are kept for
//! this; with more, or a missing reading among them, only the widened correction is made.
//! K = P⁻HᵀS⁻¹, δx = K·y, R̂ = exp(\[δθ\]×)·R̂⁻, b̂ += δb, and the Joseph
//! form P = (I − KH)P⁻(I − KH)ᵀ + Kσ_d²Kᵀ; the reset Jacobian of the error is I to
//! first order in δθ (Solà, *Quaternion kinematics for the error-state Kalman filter*,
//! 2017, §7.2, eq. 285 with its O(δθ) term dropped; §5–7 for the filter as a whole).
//!
//! Delays: with readings `sensor_delay` = n samples old the filter runs at the time of
//! the readings and keeps the limb motions since in a ring buffer; the present pose is the
//! filter's pose predicted through them (its covariance through n steps of F and Q). With
//! a drive delay of m samples, the pose the controller reads is the present one predicted
//! through the m motions the delay line already holds: the pose at which the command of
//! this sample takes effect (a Smith predictor).
//!
//! The estimate is *lost* when √trace P_δθ of the present pose passes `lost_bound`; the
//! cycle then commands zero rates.

#[cfg(not(feature = "std"))]
use num_traits::Float as _;

use nalgebra::{Matrix2, Rotation3, SMatrix, SVector, Vector2, Vector3};
use nswrist_geometry::Geometry;
use nswrist_kinematics::{
    Estimator, EstimatorOptions, FkMethod, Jacobian, KinematicsError, orthonormalized,
};
use serde::{Deserialize, Serialize};

use crate::ControlError;
use crate::drive::{DriveParams, LimbDrive, LimbMotion, MAX_DELAY};

/// The 5×5 covariance of the error state (δθ, δb).
///
/// ```
/// use nswrist_control::{Covariance, Predictive, PredictiveParams, START_STD};
/// use nswrist_geometry::{Euler, Geometry};
/// let r0 = Euler::new(0.3, 0.2, 0.1).rotation();
/// let f = Predictive::new(Geometry::default(), r0, PredictiveParams::default(), 1e-3).unwrap();
/// // At the start: the known pose to 1 µrad, the bias to the disturbance's 0.2 rad/s.
/// let p: &Covariance = f.covariance();
/// let s2 = START_STD * START_STD;
/// let b2 = 0.2 * 0.2;
/// assert_eq!(*p, Covariance::from_diagonal(&[s2, s2, s2, b2, b2].into()));
/// ```
pub type Covariance = SMatrix<f64, 5, 5>;
type Vector5 = SVector<f64, 5>;
type Observation = SMatrix<f64, 2, 5>;
type Gain = SMatrix<f64, 5, 2>;

/// The standard deviation of the start's angle, rad: the cycle starts at a known pose.
pub const START_STD: f64 = 1e-6;

/// The most refused readings a re-acquisition carries the pose through (a
/// `max_rejections` up to this plus one); a fixed array, so the filter stays
/// allocation-free.
pub const REPLAYED: usize = 15;

/// The parameters of the [`Predictive`] estimator (the `[estimator]` table of a scenario,
/// `estimator.*` in the C ABI). The defaults suit the paper's run: encoders of 1 µm,
/// a disturbance of up to 0.2 rad/s on β̇ changing at up to 1 rad/s², ideal drives.
///
/// ```
/// use nswrist_control::PredictiveParams;
/// let p = PredictiveParams { length_std: 1e-5, ..PredictiveParams::default() };
/// assert!(p.validate().is_ok());
/// assert_eq!(p.gate, 13.8);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PredictiveParams {
    /// The standard deviation σ_d of each length reading, m; finite and > 0.
    pub length_std: f64,
    /// The white horizontal angular velocity that neither the commands nor the bias
    /// explain, σ_ω, rad/s; finite and ≥ 0.
    pub rate_std: f64,
    /// The standard deviation of the bias at the start, rad/s (the disturbance's bound);
    /// finite and ≥ 0.
    pub bias_std: f64,
    /// How fast the bias may change, σ_ḃ, rad/s²; finite and ≥ 0.
    pub bias_rate: f64,
    /// The χ² (2 degrees of freedom) above which readings are refused; finite and > 0.
    pub gate: f64,
    /// Refusals in a row after which the readings are taken anyway (re-acquisition);
    /// 1 ..= 1000.
    pub max_rejections: u32,
    /// The predicted standard deviation of the angle beyond which the estimate is lost,
    /// rad; in (0, 1].
    pub lost_bound: f64,
    /// How many samples old the readings are, 0 ..= 32.
    pub sensor_delay: usize,
    /// The drive model: the lag of the limb rates, s (0: none).
    pub actuator_lag: f64,
    /// The drive model: the delay of a command, samples, 0 ..= 32.
    pub actuator_delay: usize,
    /// The drive model: the rate limit of the command, m/s² (0: none).
    pub actuator_rate_limit: f64,
}

impl Default for PredictiveParams {
    fn default() -> Self {
        Self {
            length_std: 1e-6,
            rate_std: 1e-3,
            bias_std: 0.2,
            bias_rate: 1.0,
            gate: 13.8,
            max_rejections: 3,
            lost_bound: 0.05,
            sensor_delay: 0,
            actuator_lag: 0.0,
            actuator_delay: 0,
            actuator_rate_limit: 0.0,
        }
    }
}

/// A predictive estimator's table as a file gives it (the `[estimator]` table of a
/// scenario): each field of [`PredictiveParams`] the table names, the others absent.
/// [`PredictiveTable::over`] fills the absent ones from a complete set, such as the
/// defaults or the plant's own devices.
///
/// ```
/// use nswrist_control::{PredictiveParams, PredictiveTable};
/// // A table that tightens the gate and models readings two samples late.
/// let table = PredictiveTable { gate: Some(9.2), sensor_delay: Some(2), ..PredictiveTable::default() };
/// let p = table.over(&PredictiveParams::default());
/// assert_eq!((p.gate, p.sensor_delay, p.rate_std), (9.2, 2, 1e-3));
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PredictiveTable {
    /// σ_d of a reading, m ([`PredictiveParams::length_std`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length_std: Option<f64>,
    /// σ_ω, rad/s ([`PredictiveParams::rate_std`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rate_std: Option<f64>,
    /// The bias's standard deviation at the start, rad/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bias_std: Option<f64>,
    /// σ_ḃ, rad/s².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bias_rate: Option<f64>,
    /// The χ² gate (2 degrees of freedom).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gate: Option<f64>,
    /// Refusals in a row before re-acquiring.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_rejections: Option<u32>,
    /// The predicted standard deviation at which the estimate is lost, rad.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lost_bound: Option<f64>,
    /// The readings' delay the filter assumes, samples.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensor_delay: Option<usize>,
    /// The drives' lag the filter assumes, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actuator_lag: Option<f64>,
    /// The drives' delay the filter assumes, samples.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actuator_delay: Option<usize>,
    /// The drives' rate limit the filter assumes, m/s².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actuator_rate_limit: Option<f64>,
}

impl PredictiveTable {
    /// The parameters this table gives, with `base`'s value for every field it leaves
    /// out. Not validated ([`PredictiveParams::validate`] is).
    ///
    /// ```
    /// use nswrist_control::{PredictiveParams, PredictiveTable};
    /// let base = PredictiveParams { actuator_lag: 5e-3, ..PredictiveParams::default() };
    /// // An empty table is the base itself; a given value wins over the base's.
    /// assert_eq!(PredictiveTable::default().over(&base), base);
    /// let table = PredictiveTable { actuator_lag: Some(0.0), ..PredictiveTable::default() };
    /// assert_eq!(table.over(&base).actuator_lag, 0.0);
    /// ```
    pub fn over(&self, base: &PredictiveParams) -> PredictiveParams {
        PredictiveParams {
            length_std: self.length_std.unwrap_or(base.length_std),
            rate_std: self.rate_std.unwrap_or(base.rate_std),
            bias_std: self.bias_std.unwrap_or(base.bias_std),
            bias_rate: self.bias_rate.unwrap_or(base.bias_rate),
            gate: self.gate.unwrap_or(base.gate),
            max_rejections: self.max_rejections.unwrap_or(base.max_rejections),
            lost_bound: self.lost_bound.unwrap_or(base.lost_bound),
            sensor_delay: self.sensor_delay.unwrap_or(base.sensor_delay),
            actuator_lag: self.actuator_lag.unwrap_or(base.actuator_lag),
            actuator_delay: self.actuator_delay.unwrap_or(base.actuator_delay),
            actuator_rate_limit: self.actuator_rate_limit.unwrap_or(base.actuator_rate_limit),
        }
    }
}

impl From<PredictiveParams> for PredictiveTable {
    /// The table that gives every field, as `p` has it.
    ///
    /// ```
    /// use nswrist_control::{PredictiveParams, PredictiveTable};
    /// let p = PredictiveParams { sensor_delay: 3, ..PredictiveParams::default() };
    /// let table = PredictiveTable::from(p);
    /// assert_eq!((table.sensor_delay, table.gate), (Some(3), Some(13.8)));
    /// // Over any base it gives `p` back.
    /// assert_eq!(table.over(&PredictiveParams { gate: 1.0, ..p }), p);
    /// ```
    fn from(p: PredictiveParams) -> Self {
        Self {
            length_std: Some(p.length_std),
            rate_std: Some(p.rate_std),
            bias_std: Some(p.bias_std),
            bias_rate: Some(p.bias_rate),
            gate: Some(p.gate),
            max_rejections: Some(p.max_rejections),
            lost_bound: Some(p.lost_bound),
            sensor_delay: Some(p.sensor_delay),
            actuator_lag: Some(p.actuator_lag),
            actuator_delay: Some(p.actuator_delay),
            actuator_rate_limit: Some(p.actuator_rate_limit),
        }
    }
}

impl PredictiveParams {
    /// The model of the drives.
    ///
    /// ```
    /// use nswrist_control::{DriveParams, PredictiveParams};
    /// // Drives with a 5 ms lag behind two samples of delay.
    /// let p = PredictiveParams { actuator_lag: 5e-3, actuator_delay: 2, ..PredictiveParams::default() };
    /// assert_eq!(p.drive(), DriveParams { lag: 5e-3, delay: 2, rate_limit: 0.0 });
    /// assert!(PredictiveParams::default().drive().is_ideal());
    /// ```
    pub fn drive(&self) -> DriveParams {
        DriveParams {
            lag: self.actuator_lag,
            delay: self.actuator_delay,
            rate_limit: self.actuator_rate_limit,
        }
    }

    /// Check every field.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] naming the field (the drive's fields as
    /// `actuator_lag`, `actuator_delay`, `actuator_rate_limit`).
    ///
    /// ```
    /// use nswrist_control::PredictiveParams;
    /// let p = PredictiveParams::default();
    /// assert!(p.validate().is_ok());
    /// let e = PredictiveParams { gate: 0.0, ..p }.validate().unwrap_err();
    /// assert_eq!(e.parameter(), Some("gate"));
    /// // The drive's fields keep the names of this table.
    /// let e = PredictiveParams { actuator_delay: 40, ..p }.validate().unwrap_err();
    /// assert_eq!(e.parameter(), Some("actuator_delay"));
    /// ```
    pub fn validate(&self) -> Result<(), ControlError> {
        let bad = |parameter, value, reason| {
            Err(ControlError::InvalidParameter {
                parameter,
                value,
                reason,
            })
        };
        if !(self.length_std.is_finite() && self.length_std > 0.0) {
            return bad(
                "length_std",
                self.length_std,
                "must be finite and positive (m)",
            );
        }
        for (name, v) in [
            ("rate_std", self.rate_std),
            ("bias_std", self.bias_std),
            ("bias_rate", self.bias_rate),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, v, "must be finite and not negative");
            }
        }
        if !(self.gate.is_finite() && self.gate > 0.0) {
            return bad(
                "gate",
                self.gate,
                "must be finite and positive (chi-square, 2 dof)",
            );
        }
        if !(1..=1000).contains(&self.max_rejections) {
            return bad(
                "max_rejections",
                f64::from(self.max_rejections),
                "must be in 1..=1000",
            );
        }
        if !(self.lost_bound > 0.0 && self.lost_bound <= 1.0) {
            return bad("lost_bound", self.lost_bound, "must be in (0, 1] (rad)");
        }
        if self.sensor_delay > MAX_DELAY {
            // Exact for any delay that fits the message.
            return bad(
                "sensor_delay",
                self.sensor_delay as f64,
                "must be at most 32 samples",
            );
        }
        self.drive().validate().map_err(|e| match e {
            ControlError::InvalidParameter {
                parameter,
                value,
                reason,
            } => ControlError::InvalidParameter {
                parameter: match parameter {
                    "lag" => "actuator_lag",
                    "delay" => "actuator_delay",
                    _ => "actuator_rate_limit",
                },
                value,
                reason,
            },
            other => other,
        })
    }
}

/// What one sample of an estimator did: the fault flags of the cycle's status.
///
/// ```
/// use nalgebra::Vector2;
/// use nswrist_control::{Predictive, PredictiveParams};
/// use nswrist_geometry::{Euler, Geometry};
/// let r0 = Euler::new(0.3, 0.2, 0.1).rotation();
/// let mut f = Predictive::new(Geometry::default(), r0, PredictiveParams::default(), 1e-3).unwrap();
/// // Two samples without readings: predictions only, less certain each time.
/// f.commanded(&Vector2::zeros());
/// let first = f.update(&Vector2::new(f64::NAN, f64::NAN)).unwrap();
/// f.commanded(&Vector2::zeros());
/// let second = f.update(&Vector2::new(f64::NAN, f64::NAN)).unwrap();
/// assert!(second.reading_missing && second.prediction_only == 2);
/// assert!(second.uncertainty > first.uncertainty && !second.estimate_lost);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EstimatorStatus {
    /// This sample's readings were missing (a NaN reading): the estimate is a prediction.
    pub reading_missing: bool,
    /// The innovation test refused this sample's readings as an outlier.
    pub outlier_rejected: bool,
    /// The readings were taken after `max_rejections` refusals in a row, with the
    /// uncertainty widened and the pose carried through the refused readings (the model
    /// had failed, not the sensor).
    pub reacquired: bool,
    /// Samples in a row, this one included, whose readings did not correct the estimate
    /// (missing or refused); 0 when this sample's did.
    pub prediction_only: u32,
    /// The predicted uncertainty passed the bound: the cycle commands zero rates.
    pub estimate_lost: bool,
    /// The predicted standard deviation of the estimate's angle, √trace P_δθ, rad; 0 for
    /// the incremental FK, which carries none.
    pub uncertainty: f64,
}

/// A ring of the limb motions since the filter's time, oldest first.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Motions {
    items: [LimbMotion; MAX_DELAY + 1],
    head: usize,
    len: usize,
}

impl Motions {
    fn new() -> Self {
        Self {
            items: [LimbMotion::default(); MAX_DELAY + 1],
            head: 0,
            len: 0,
        }
    }

    fn push(&mut self, m: LimbMotion) {
        let tail = (self.head + self.len) % self.items.len();
        self.items[tail] = m;
        if self.len < self.items.len() {
            self.len += 1;
        } else {
            self.head = (self.head + 1) % self.items.len();
        }
    }

    fn pop(&mut self) -> Option<LimbMotion> {
        if self.len == 0 {
            return None;
        }
        let m = self.items[self.head];
        self.head = (self.head + 1) % self.items.len();
        self.len -= 1;
        Some(m)
    }

    fn get(&self, i: usize) -> LimbMotion {
        self.items[(self.head + i) % self.items.len()]
    }
}

/// The predictive estimator of the wrist's pose (the model and its sources: the module
/// documentation of `predictive.rs`, shown on [`PredictiveParams`]'s crate page).
///
/// Each sample: [`update`](Self::update) with the readings (NaN for missing), which
/// predicts the filter to the readings' time and corrects it, then predicts the present
/// pose and the pose the controller reads; then [`commanded`](Self::commanded) with the
/// limb rates the cycle holds until the next sample. No allocation; the delay buffers are
/// fixed arrays of [`MAX_DELAY`].
///
/// ```
/// use nalgebra::Vector2;
/// use nswrist_control::{Predictive, PredictiveParams};
/// use nswrist_geometry::{Euler, Geometry};
/// use nswrist_kinematics::{limb_lengths, orientation_error};
/// let (g, ts) = (Geometry::default(), 1e-3);
/// let r0 = Euler::new(0.3, 0.2, 0.1).rotation();
/// let mut f = Predictive::new(g.clone(), r0, PredictiveParams::default(), ts).unwrap();
/// // At rest, a 1 mm outlier in one reading is refused by the innovation test …
/// let mut d = limb_lengths(&g, &r0);
/// f.commanded(&Vector2::zeros());
/// d[0] += 1e-3;
/// let status = f.update(&d).unwrap();
/// assert!(status.outlier_rejected);
/// // … and the estimate stays at the pose.
/// assert!(orientation_error(f.rotation(), &r0) < 1e-9);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Predictive {
    /// The one-sample motion: an incremental-FK step to the predicted lengths.
    fk: Estimator,
    params: PredictiveParams,
    sample_time: f64,
    /// R̂ at the readings' time (k − sensor_delay).
    filtered: Rotation3<f64>,
    bias: Vector2<f64>,
    p: Covariance,
    q: Vector5,
    /// The limb motions of the samples since the filter's time.
    since: Motions,
    /// The model of the drives, fed the commands.
    drive: LimbDrive,
    /// The last one-sample increment, Newton's first guess of the next.
    increment: Vector3<f64>,
    present: Rotation3<f64>,
    control: Rotation3<f64>,
    /// Samples taken (`update` calls).
    samples: u64,
    rejections_in_a_row: u32,
    prediction_only: u32,
    /// The refusals in a row, for a re-acquisition to carry the pose through; `None`
    /// without refusals, or once a missing reading or more than [`REPLAYED`] broke the
    /// chain.
    refused: Option<Refused>,
}

/// The readings refused in a row, oldest first, and where they started.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Refused {
    /// The filter's pose before the first of them.
    anchor: Rotation3<f64>,
    readings: [Vector2<f64>; REPLAYED],
    len: usize,
}

impl Predictive {
    /// The filter at the known start `initial`, sampled every `sample_time` seconds, on the
    /// `geometry` the cycle knows (its length offsets are added to the readings).
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] naming a parameter out of range, and
    /// `initial` not a rotation (the incremental FK's check).
    ///
    /// ```
    /// use nswrist_control::{Predictive, PredictiveParams};
    /// use nswrist_geometry::{Euler, Geometry};
    /// let (g, r0) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1).rotation());
    /// let f = Predictive::new(g.clone(), r0, PredictiveParams::default(), 1e-3).unwrap();
    /// assert_eq!(f.rotation(), &r0); // the known start
    /// let noiseless = PredictiveParams { length_std: 0.0, ..PredictiveParams::default() };
    /// let e = Predictive::new(g, r0, noiseless, 1e-3).unwrap_err();
    /// assert_eq!(e.parameter(), Some("length_std"));
    /// ```
    pub fn new(
        geometry: Geometry,
        initial: Rotation3<f64>,
        params: PredictiveParams,
        sample_time: f64,
    ) -> Result<Self, ControlError> {
        params.validate()?;
        let sample_time = crate::error::positive("sample_time", sample_time)?;
        let fk = Estimator::new(
            geometry,
            initial,
            FkMethod::Screw,
            EstimatorOptions::default(),
        )
        .map_err(|_| ControlError::InvalidParameter {
            parameter: "initial",
            value: f64::NAN,
            reason: "must be a finite rotation",
        })?;
        let drive = LimbDrive::new(params.drive(), sample_time)?;
        let (w, b) = (
            params.rate_std * sample_time,
            params.bias_rate * sample_time,
        );
        let mut p = Covariance::zeros();
        for i in 0..3 {
            p[(i, i)] = START_STD * START_STD;
        }
        for i in 3..5 {
            p[(i, i)] = params.bias_std * params.bias_std;
        }
        Ok(Self {
            fk,
            params,
            sample_time,
            filtered: initial,
            bias: Vector2::zeros(),
            p,
            q: Vector5::new(w * w, w * w, 1e-6 * w * w, b * b, b * b),
            since: Motions::new(),
            drive,
            increment: Vector3::zeros(),
            present: initial,
            control: initial,
            samples: 0,
            rejections_in_a_row: 0,
            prediction_only: 0,
            refused: None,
        })
    }

    /// The present estimate ᵇR̂_p (at the time of this sample).
    ///
    /// ```
    /// use nswrist_kinematics::orientation_error;
    /// # use nswrist_control::{Predictive, PredictiveParams};
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # use nswrist_kinematics::limb_lengths;
    /// # let (g, ts) = (Geometry::default(), 1e-3);
    /// # let r0 = Euler::new(0.3, 0.2, 0.1).rotation();
    /// # let mut f = Predictive::new(g.clone(), r0, PredictiveParams::default(), ts).unwrap();
    /// # let d0 = limb_lengths(&g, &r0);
    /// // At rest for 100 samples with exact readings: the estimate stays at the pose.
    /// for _ in 0..100 {
    ///     f.commanded(&nalgebra::Vector2::zeros());
    ///     f.update(&d0).unwrap();
    /// }
    /// assert!(orientation_error(f.rotation(), &r0) < 1e-9);
    /// ```
    pub fn rotation(&self) -> &Rotation3<f64> {
        &self.present
    }

    /// The pose the controller reads: the present one predicted through the drive's
    /// delay (the present one without a delay).
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// # use nswrist_control::{Predictive, PredictiveParams};
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # let (g, ts) = (Geometry::default(), 1e-3);
    /// # let r0 = Euler::new(0.3, 0.2, 0.1).rotation();
    /// # let mut f = Predictive::new(g.clone(), r0, PredictiveParams::default(), ts).unwrap();
    /// // Ideal drives: the controller reads the present pose.
    /// f.commanded(&Vector2::new(0.01, -0.01));
    /// f.update(&Vector2::new(f64::NAN, f64::NAN)).unwrap();
    /// assert_eq!(f.control_rotation(), f.rotation());
    /// ```
    pub fn control_rotation(&self) -> &Rotation3<f64> {
        &self.control
    }

    /// The filter's pose, at the readings' time (`sensor_delay` samples ago).
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_control::{Predictive, PredictiveParams};
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_kinematics::limb_lengths;
    /// let (g, r0) = (Geometry::default(), Euler::new(0.3, 0.2, 0.1).rotation());
    /// // Readings one sample old: the filter lags the present pose by one command.
    /// let params = PredictiveParams { sensor_delay: 1, ..PredictiveParams::default() };
    /// let mut f = Predictive::new(g.clone(), r0, params, 1e-3).unwrap();
    /// let rate = Vector2::new(0.01, 0.01);
    /// f.commanded(&rate);
    /// f.update(&limb_lengths(&g, &r0)).unwrap();
    /// assert_eq!(f.filtered_rotation(), &r0);
    /// let moved = limb_lengths(&g, f.rotation()) - limb_lengths(&g, &r0);
    /// assert!((moved - rate * 1e-3).amax() < 1e-9);
    /// ```
    pub fn filtered_rotation(&self) -> &Rotation3<f64> {
        &self.filtered
    }

    /// The horizontal angular-velocity bias b̂ (base frame), rad/s.
    ///
    /// ```
    /// use nalgebra::{Rotation3, Vector2, Vector3};
    /// # use nswrist_control::{Predictive, PredictiveParams};
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # use nswrist_kinematics::limb_lengths;
    /// # let (g, ts) = (Geometry::default(), 1e-3);
    /// # let r0 = Euler::new(0.3, 0.2, 0.1).rotation();
    /// # let mut f = Predictive::new(g.clone(), r0, PredictiveParams::default(), ts).unwrap();
    /// // Commanded to rest, the platform turns at 0.05 rad/s about y_b (a disturbance).
    /// let mut r = r0;
    /// for _ in 0..2000 {
    ///     f.commanded(&Vector2::zeros());
    ///     r = Rotation3::new(Vector3::new(0.0, 0.05 * ts, 0.0)) * r;
    ///     f.update(&limb_lengths(&g, &r)).unwrap();
    /// }
    /// // After 2 s the bias has learnt the unexplained motion.
    /// assert!((f.bias() - Vector2::new(0.0, 0.05)).amax() < 1e-5);
    /// ```
    pub fn bias(&self) -> Vector2<f64> {
        self.bias
    }

    /// The covariance of (δθ, δb) at the filter's time (rad², rad²/s, rad²/s²).
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// # use nswrist_control::{Predictive, PredictiveParams};
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # use nswrist_kinematics::limb_lengths;
    /// # let (g, ts) = (Geometry::default(), 1e-3);
    /// # let r0 = Euler::new(0.3, 0.2, 0.1).rotation();
    /// # let mut f = Predictive::new(g.clone(), r0, PredictiveParams::default(), ts).unwrap();
    /// # let d0 = limb_lengths(&g, &r0);
    /// let angle_variance = |f: &Predictive| f.covariance().fixed_view::<3, 3>(0, 0).trace();
    /// // A sample without readings widens the angle's variance; one with readings narrows it.
    /// f.commanded(&Vector2::zeros());
    /// f.update(&Vector2::new(f64::NAN, f64::NAN)).unwrap();
    /// let predicted = angle_variance(&f);
    /// f.commanded(&Vector2::zeros());
    /// f.update(&d0).unwrap();
    /// assert!(angle_variance(&f) < predicted);
    /// ```
    pub fn covariance(&self) -> &Covariance {
        &self.p
    }

    /// The parameters.
    ///
    /// ```
    /// # use nswrist_control::{Predictive, PredictiveParams};
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # let (g, ts) = (Geometry::default(), 1e-3);
    /// # let r0 = Euler::new(0.3, 0.2, 0.1).rotation();
    /// # let f = Predictive::new(g.clone(), r0, PredictiveParams::default(), ts).unwrap();
    /// // The χ² gate of 13.8: a 0.1 % false-alarm rate with 2 degrees of freedom.
    /// assert_eq!(f.params().gate, 13.8);
    /// assert_eq!(f.params(), &PredictiveParams::default());
    /// ```
    pub fn params(&self) -> &PredictiveParams {
        &self.params
    }

    /// The geometry the lengths refer to.
    ///
    /// ```
    /// # use nswrist_control::{Predictive, PredictiveParams};
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # use nswrist_kinematics::limb_lengths;
    /// # let (g, ts) = (Geometry::default(), 1e-3);
    /// # let r0 = Euler::new(0.3, 0.2, 0.1).rotation();
    /// # let f = Predictive::new(g.clone(), r0, PredictiveParams::default(), ts).unwrap();
    /// # let d0 = limb_lengths(&g, &r0);
    /// assert_eq!(f.geometry(), &g);
    /// // At the start, its lengths at the estimate are the ideal readings.
    /// assert_eq!(limb_lengths(f.geometry(), f.rotation()), d0);
    /// ```
    pub fn geometry(&self) -> &Geometry {
        self.fk.geometry()
    }

    /// Take the limb rates (m/s) the cycle holds from this sample to the next: the drive
    /// model turns them into the limbs' motion, which the next [`update`](Self::update)
    /// predicts with.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// # use nswrist_control::{Predictive, PredictiveParams};
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # use nswrist_kinematics::limb_lengths;
    /// # let (g, ts) = (Geometry::default(), 1e-3);
    /// # let r0 = Euler::new(0.3, 0.2, 0.1).rotation();
    /// # let mut f = Predictive::new(g.clone(), r0, PredictiveParams::default(), ts).unwrap();
    /// # let d0 = limb_lengths(&g, &r0);
    /// // Limbs commanded at ±10 mm/s and no reading: the filter predicts through the drives.
    /// let rate = Vector2::new(0.01, -0.01);
    /// f.commanded(&rate);
    /// f.update(&Vector2::new(f64::NAN, f64::NAN)).unwrap();
    /// let moved = limb_lengths(&g, f.rotation()) - d0;
    /// assert!((moved - rate * ts).amax() < 1e-9);
    /// ```
    #[inline]
    pub fn commanded(&mut self, rates: &Vector2<f64>) {
        let motion = self.drive.advance(rates);
        self.since.push(motion);
    }

    /// Take this sample's readings (m, the geometry's offsets not added; NaN, or any
    /// non-finite value, in either for missing): predict the filter to the readings' time, correct it unless the readings
    /// are missing or refused, then predict the present pose and the controller's.
    ///
    /// # Errors
    /// [`KinematicsError`] when a prediction cannot be made (the predicted lengths out of
    /// reach, a singular pose, a step beyond the FK's `max_increment`). A failed prediction of the filter leaves it as it was; one of the present
    /// or the controller's pose leaves those as they were.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// # use nswrist_control::{Predictive, PredictiveParams};
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # use nswrist_kinematics::limb_lengths;
    /// # let (g, ts) = (Geometry::default(), 1e-3);
    /// # let r0 = Euler::new(0.3, 0.2, 0.1).rotation();
    /// # let mut f = Predictive::new(g.clone(), r0, PredictiveParams::default(), ts).unwrap();
    /// # let d0 = limb_lengths(&g, &r0);
    /// // The limbs moved as commanded: the readings agree with the prediction.
    /// let rate = Vector2::new(0.01, -0.01);
    /// f.commanded(&rate);
    /// let status = f.update(&(d0 + rate * ts)).unwrap();
    /// assert!(!status.outlier_rejected && !status.reading_missing);
    /// assert_eq!(status.prediction_only, 0);
    /// // The estimate's lengths are the readings, within the encoders' 1 µm.
    /// assert!((limb_lengths(&g, f.rotation()) - (d0 + rate * ts)).amax() < 1e-6);
    /// ```
    pub fn update(&mut self, readings: &Vector2<f64>) -> Result<EstimatorStatus, KinematicsError> {
        self.samples += 1;
        let delay = self.params.sensor_delay;
        let missing = !(readings[0].is_finite() && readings[1].is_finite());
        let mut status = EstimatorStatus {
            reading_missing: missing,
            ..EstimatorStatus::default()
        };
        // Until `delay` samples have passed, the readings are of the start itself.
        if self.samples > delay as u64 {
            let before = self.filtered;
            let motion = self.since.get(0);
            let (prior, increment) = advance(
                &mut self.fk,
                self.increment,
                self.sample_time,
                &self.filtered,
                &motion,
                self.bias,
            )?;
            self.since.pop();
            self.increment = increment;
            self.propagate();
            self.filtered = prior;
            if missing {
                self.prediction_only += 1;
                // The path through a missing reading is not known: no replay.
                self.refused = None;
            } else {
                self.correct(readings, &before, &mut status);
            }
        }
        status.prediction_only = self.prediction_only;
        // The present pose: the motions since the readings' time.
        let mut present = self.filtered;
        let mut p = self.p;
        for i in 0..self.since.len {
            let m = self.since.get(i);
            present = advance(
                &mut self.fk,
                self.increment,
                self.sample_time,
                &present,
                &m,
                self.bias,
            )?
            .0;
            p = self.propagated(&p);
        }
        self.present = present;
        let mut control = present;
        let mut committed = [LimbMotion::default(); MAX_DELAY];
        let n = self
            .drive
            .committed(self.params.actuator_delay, &mut committed);
        for m in committed.iter().take(n) {
            control = advance(
                &mut self.fk,
                self.increment,
                self.sample_time,
                &control,
                m,
                self.bias,
            )?
            .0;
        }
        self.control = control;
        status.uncertainty = (p[(0, 0)] + p[(1, 1)] + p[(2, 2)]).max(0.0).sqrt();
        // A NaN uncertainty is lost too.
        status.estimate_lost =
            status.uncertainty.is_nan() || status.uncertainty > self.params.lost_bound;
        Ok(status)
    }

    /// F P Fᵀ + Q.
    fn propagated(&self, p: &Covariance) -> Covariance {
        let ts = self.sample_time;
        // F = I + Ts·(E in rows 0..2, columns 3..4): F P Fᵀ by blocks, written out.
        let mut f = Covariance::identity();
        f[(0, 3)] = ts;
        f[(1, 4)] = ts;
        let mut out = f * p * f.transpose();
        for i in 0..5 {
            out[(i, i)] += self.q[i];
        }
        out
    }

    fn propagate(&mut self) {
        self.p = self.propagated(&self.p);
    }

    /// The Kalman correction with the readings, or their refusal; `before` is the
    /// filter's pose before this sample's prediction.
    fn correct(
        &mut self,
        readings: &Vector2<f64>,
        before: &Rotation3<f64>,
        status: &mut EstimatorStatus,
    ) {
        let g = self.fk.geometry();
        let [o1, o2] = g.length_offsets();
        let offsets = Vector2::new(o1, o2);
        let j = Jacobian::at(g, &self.filtered);
        let mut y = readings + offsets - j.lengths();
        let mut h = Observation::zeros();
        h.fixed_view_mut::<2, 3>(0, 0)
            .copy_from(&length_jacobian(&j));
        let r = self.params.length_std * self.params.length_std;
        let innovation_covariance =
            |h: &Observation, p: &Covariance| h * p * h.transpose() + Matrix2::identity() * r;
        let mut s = innovation_covariance(&h, &self.p);
        let Some(mut s_inv) = inverse2(&s) else {
            self.refuse(status);
            return;
        };
        let nis = (y.transpose() * s_inv * y)[(0, 0)];
        // A NaN innovation is refused too.
        if nis.is_nan() || nis > self.params.gate {
            if self.rejections_in_a_row + 1 < self.params.max_rejections {
                if self.rejections_in_a_row == 0 {
                    self.refused = Some(Refused {
                        anchor: *before,
                        readings: [Vector2::zeros(); REPLAYED],
                        len: 0,
                    });
                }
                self.refused = self.refused.and_then(|mut r| {
                    let slot = r.readings.get_mut(r.len)?;
                    *slot = *readings;
                    r.len += 1;
                    Some(r)
                });
                self.rejections_in_a_row += 1;
                self.refuse(status);
                return;
            }
            // The model has failed, not the sensor: the motion it missed is horizontal
            // (the roller's constraint), the angle the innovation implies through the
            // horizontal block of H, and it built up over the refused samples.
            let horizontal = h.fixed_view::<2, 2>(0, 0).into_owned();
            let angle = horizontal
                .try_inverse()
                .map_or(f64::INFINITY, |inverse| (inverse * y).norm());
            let rate = angle / (f64::from(self.params.max_rejections) * self.sample_time);
            for i in 0..2 {
                self.p[(i, i)] += angle * angle;
                self.p[(i + 3, i + 3)] += rate * rate;
            }
            // The path the readings describe, from the last corrected pose (see the
            // module's model); the innovation left is that of the replayed pose.
            if let Some(replayed) = self.replay(readings) {
                self.filtered = replayed;
                let j = Jacobian::at(self.fk.geometry(), &self.filtered);
                y = readings + offsets - j.lengths();
                h.fixed_view_mut::<2, 3>(0, 0)
                    .copy_from(&length_jacobian(&j));
            }
            s = innovation_covariance(&h, &self.p);
            match inverse2(&s) {
                Some(inv) => s_inv = inv,
                None => {
                    self.refuse(status);
                    return;
                }
            }
            status.reacquired = true;
        }
        self.rejections_in_a_row = 0;
        self.prediction_only = 0;
        self.refused = None;
        let k: Gain = self.p * h.transpose() * s_inv;
        let dx = k * y;
        let dtheta = Vector3::new(dx[0], dx[1], dx[2]);
        let corrected = Rotation3::new(dtheta) * self.filtered;
        self.filtered = Rotation3::from_matrix_unchecked(orthonormalized(corrected.matrix()));
        self.bias += Vector2::new(dx[3], dx[4]);
        let a = Covariance::identity() - k * h;
        let p = a * self.p * a.transpose() + k * k.transpose() * r;
        self.p = (p + p.transpose()) * 0.5;
    }

    /// The pose the incremental FK reaches from the refusals' anchor through their readings
    /// and `readings`, or `None` when the chain was broken or a step is refused.
    fn replay(&mut self, readings: &Vector2<f64>) -> Option<Rotation3<f64>> {
        let refused = self.refused?;
        self.fk.restart(refused.anchor, self.increment);
        for reading in refused.readings.iter().take(refused.len).chain([readings]) {
            self.fk.update(reading).ok()?;
        }
        Some(*self.fk.rotation())
    }

    fn refuse(&mut self, status: &mut EstimatorStatus) {
        status.outlier_rejected = true;
        self.prediction_only += 1;
    }
}

/// ∂d/∂δθ at a pose, for R = exp(\[δθ\]×)·R̂ (δθ in the base frame): row i is
/// (A_i × R̂B_i)ᵀ / d_i, eq. 9 (d_i ḋ_i = c_i e_i (a_i × b_i)ᵀ ω) divided by d_i. The
/// filter's H is this with two zero columns for the bias.
///
/// ```
/// use nalgebra::{Rotation3, Vector3};
/// use nswrist_control::length_jacobian;
/// use nswrist_geometry::{Euler, Geometry};
/// use nswrist_kinematics::{Jacobian, limb_lengths};
/// let (g, r) = (Geometry::default(), Euler::new(0.3, -0.2, 0.4).rotation());
/// let h = length_jacobian(&Jacobian::at(&g, &r));
/// // A small turn about x_b changes the lengths by H·δθ.
/// let dtheta = Vector3::new(1e-7, 0.0, 0.0);
/// let moved = limb_lengths(&g, &(Rotation3::new(dtheta) * r)) - limb_lengths(&g, &r);
/// assert!((moved - h * dtheta).amax() < 1e-14);
/// ```
pub fn length_jacobian(j: &Jacobian) -> SMatrix<f64, 2, 3> {
    let mut h = SMatrix::<f64, 2, 3>::zeros();
    for i in 0..2 {
        for c in 0..3 {
            h[(i, c)] = j.n()[(i, c)] / j.lengths()[i];
        }
    }
    h
}

/// The pose one sample after `r` under the limb motion `m` and the horizontal bias
/// `bias` (rad/s), by one step of the incremental FK `fk` to the lengths that motion
/// gives, Newton started from `guess`; and the increment.
fn advance(
    fk: &mut Estimator,
    guess: Vector3<f64>,
    ts: f64,
    r: &Rotation3<f64>,
    m: &LimbMotion,
    bias: Vector2<f64>,
) -> Result<(Rotation3<f64>, Vector3<f64>), KinematicsError> {
    let j = Jacobian::at(fk.geometry(), r);
    let omega = Vector3::new(bias.x, bias.y, 0.0);
    let lengths = j.lengths() + m.travel(ts) + j.limb_rates(&omega) * ts;
    let [o1, o2] = fk.geometry().length_offsets();
    fk.restart(*r, guess);
    let step = fk.update(&(lengths - Vector2::new(o1, o2)))?;
    Ok((*fk.rotation(), step.increment))
}

/// The inverse of a symmetric positive 2×2 matrix, or `None` when it is not.
fn inverse2(s: &Matrix2<f64>) -> Option<Matrix2<f64>> {
    let det = s[(0, 0)] * s[(1, 1)] - s[(0, 1)] * s[(1, 0)];
    if !(det > 0.0 && det.is_finite()) {
        return None;
    }
    Some(Matrix2::new(s[(1, 1)], -s[(0, 1)], -s[(1, 0)], s[(0, 0)]) / det)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn motion(k: usize) -> LimbMotion {
        LimbMotion::held(Vector2::new(k as f64, -(k as f64)))
    }

    /// The 2×2 inverse against nalgebra's LU inverse, and `None` for a singular or
    /// non-finite matrix.
    #[test]
    fn inverse2_inverts_symmetric_positive_matrices_only() {
        let s = Matrix2::new(2.5e-12, 0.8e-12, 0.8e-12, 1.1e-12);
        let inv = inverse2(&s).unwrap();
        let lu = s.try_inverse().unwrap();
        assert!((inv - lu).amax() < 1e-12 * lu.amax(), "{inv} vs {lu}");
        assert!((inv * s - Matrix2::identity()).amax() < 1e-15);
        for bad in [
            Matrix2::new(1.0, 2.0, 2.0, 4.0),
            Matrix2::new(0.0, 0.0, 0.0, 0.0),
            Matrix2::new(1.0, 0.0, 0.0, -1.0),
            Matrix2::new(f64::NAN, 0.0, 0.0, 1.0),
            Matrix2::new(f64::INFINITY, 0.0, 0.0, 1.0),
            Matrix2::new(1e200, 0.0, 0.0, 1e200),
        ] {
            assert_eq!(inverse2(&bad), None, "{bad}");
        }
    }

    /// The ring keeps the newest `MAX_DELAY + 1` motions, oldest first, across the wrap of
    /// its head; past its capacity a push drops the oldest.
    #[test]
    fn the_ring_of_motions_keeps_the_newest_in_order() {
        let capacity = MAX_DELAY + 1;
        let mut ring = Motions::new();
        assert_eq!(ring.pop(), None);
        // Push and pop in step, so the head wraps twice with three motions held.
        for k in 0..3 {
            ring.push(motion(k));
        }
        for k in 3..(2 * capacity + 5) {
            ring.push(motion(k));
            assert_eq!(ring.pop(), Some(motion(k - 3)), "{k}");
            for i in 0..3 {
                assert_eq!(ring.get(i), motion(k - 2 + i), "{k}: {i}");
            }
        }
        // Seven more than it holds: the first seven of them are gone.
        let mut full = Motions { len: 0, ..ring };
        for k in 0..capacity + 7 {
            full.push(motion(100 + k));
        }
        assert_eq!(full.len, capacity);
        for i in 0..capacity {
            assert_eq!(full.get(i), motion(107 + i), "{i}");
        }
        for i in 0..capacity {
            assert_eq!(full.pop(), Some(motion(107 + i)), "{i}");
        }
        assert_eq!(full.pop(), None);
    }
}

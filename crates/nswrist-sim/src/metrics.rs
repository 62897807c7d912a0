//! Figures of merit of a run, accumulated while it runs (no pass over the trace).

use nswrist_kinematics::angle_from_chordal_squared;
use serde::Serialize;

/// The moment a controller entered a stage.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StageEntry {
    /// The stage number (1 to 4 for the hierarchical law).
    pub stage: u8,
    /// Entry time, s.
    pub t: f64,
}

/// Metrics of one run.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Metrics {
    /// The first time after which every |error| of (α, β, γ) stays within the band
    /// `convergence.tolerance` (the sample after the last one outside it), s; `None` when
    /// the run ends outside the band.
    pub time_to_converge: Option<f64>,
    /// max |α| over the run, rad.
    pub max_abs_alpha: f64,
    /// max |β| over the run, rad.
    pub max_abs_beta: f64,
    /// ∫ (|v1| + |v2|) dt over the applied inputs, rad.
    pub control_effort: f64,
    /// Sign changes of v2 per second.
    pub chattering: f64,
    /// Robot plant: the largest angle between estimate and truth, rad.
    pub max_estimate_error: Option<f64>,
    /// Robot plant: the root mean square of that angle over the samples, rad.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rms_estimate_error: Option<f64>,
    /// Robot plant with the predictive filter or imperfect devices: what the estimator
    /// did over the run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimation: Option<EstimationMetrics>,
    /// Robot plant: time during which an actuator limit acted, s.
    pub saturation_time: Option<f64>,
    /// Robot plant: shortest and longest true limb length seen, m.
    pub limb_length_range: Option<[f64; 2]>,
    /// Stage entry times, in order.
    pub stages: Vec<StageEntry>,
}

/// What the estimator did over a run (robot plant, with the predictive filter or
/// imperfect devices).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct EstimationMetrics {
    /// Samples whose readings were missing.
    pub readings_missing: u64,
    /// Samples whose readings the innovation test refused.
    pub outliers_rejected: u64,
    /// Re-acquisitions: readings taken after refusals in a row.
    pub reacquisitions: u64,
    /// The longest run of samples without a correction.
    pub longest_prediction_only: u32,
    /// Samples with the estimate lost (zero rates commanded).
    pub estimate_lost: u64,
    /// The largest predicted standard deviation of the estimate, rad (0 for the
    /// incremental FK).
    pub max_uncertainty: f64,
}

/// Streaming accumulator behind [`Metrics`].
#[derive(Clone, Debug)]
pub(crate) struct MetricsAccumulator {
    pub metrics: Metrics,
    last_outside: Option<f64>,
    ended_outside: bool,
    last_v2_sign: i8,
    sign_changes: u64,
    last_stage: u8,
    sample_time: f64,
    band: f64,
    /// Robot plant: the largest squared chordal distance between estimate and truth,
    /// turned into `max_estimate_error` by `finish` (one arcsine a run, not an atan2
    /// a sample).
    max_estimate_chord2: f64,
    /// Σ θ² of the estimate errors, rad², over `robot_samples`.
    estimate_square_sum: f64,
    robot_samples: u64,
}

impl MetricsAccumulator {
    /// `band` is the convergence tolerance, rad.
    /// `estimation`: the run reports [`EstimationMetrics`].
    pub fn new(sample_time: f64, band: f64, robot: bool, estimation: bool) -> Self {
        let mut metrics = Metrics::default();
        if robot {
            metrics.max_estimate_error = Some(0.0);
            metrics.rms_estimate_error = Some(0.0);
            metrics.saturation_time = Some(0.0);
            metrics.limb_length_range = Some([f64::INFINITY, f64::NEG_INFINITY]);
        }
        if estimation {
            metrics.estimation = Some(EstimationMetrics::default());
        }
        metrics.stages.reserve(16);
        Self {
            metrics,
            last_outside: None,
            ended_outside: false,
            last_v2_sign: 0,
            sign_changes: 0,
            last_stage: 0,
            sample_time,
            band,
            max_estimate_chord2: 0.0,
            estimate_square_sum: 0.0,
            robot_samples: 0,
        }
    }

    /// Record the finite state at sample time `t` with its largest |error|.
    #[inline]
    pub fn observe_state(&mut self, t: f64, euler: &[f64; 3], max_error: f64) {
        let m = &mut self.metrics;
        m.max_abs_alpha = larger(m.max_abs_alpha, euler[0].abs());
        m.max_abs_beta = larger(m.max_abs_beta, euler[1].abs());
        self.ended_outside = !within_band(max_error, self.band);
        if self.ended_outside {
            self.last_outside = Some(t);
        }
    }

    /// Record the inputs applied over one sample.
    #[inline]
    pub fn observe_inputs(&mut self, v: [f64; 2]) {
        self.metrics.control_effort += (v[0].abs() + v[1].abs()) * self.sample_time;
        // The sign of v2 (0 for 0 and NaN), without `signum`'s NaN handling.
        let s = i8::from(v[1] > 0.0) - i8::from(v[1] < 0.0);
        // Without branches (v2 chatters in sliding mode): a change is a nonzero sign
        // opposite to the last nonzero one, so their product is −1.
        self.sign_changes += u64::from(s * self.last_v2_sign < 0);
        self.last_v2_sign = if s == 0 { self.last_v2_sign } else { s };
    }

    #[inline]
    pub fn observe_stage(&mut self, t: f64, stage: u8) {
        if stage != self.last_stage {
            self.enter_stage(t, stage);
        }
    }

    #[cold]
    fn enter_stage(&mut self, t: f64, stage: u8) {
        self.metrics.stages.push(StageEntry { stage, t });
        self.last_stage = stage;
    }

    /// Record one robot sample: `estimate_chord2` is the squared chordal distance
    /// ‖R̂ − R‖_F² between estimate and truth
    /// ([`chordal_distance_squared`](nswrist_kinematics::chordal_distance_squared)), a
    /// strictly increasing function of their angle.
    pub fn observe_robot(&mut self, estimate_chord2: f64, saturated: bool, lengths: [f64; 2]) {
        // `max` drops a NaN, as the maximum of the angles did.
        self.max_estimate_chord2 = self.max_estimate_chord2.max(estimate_chord2);
        let angle = angle_from_chordal_squared(estimate_chord2);
        self.estimate_square_sum += angle * angle;
        self.robot_samples += 1;
        let m = &mut self.metrics;
        if saturated {
            if let Some(s) = &mut m.saturation_time {
                *s += self.sample_time;
            }
        }
        if let Some(r) = &mut m.limb_length_range {
            r[0] = r[0].min(lengths[0].min(lengths[1]));
            r[1] = r[1].max(lengths[0].max(lengths[1]));
        }
    }

    /// Record what the estimator did at one robot sample.
    pub fn observe_estimator(&mut self, s: &nswrist_control::EstimatorStatus) {
        if let Some(e) = &mut self.metrics.estimation {
            e.readings_missing += u64::from(s.reading_missing);
            e.outliers_rejected += u64::from(s.outlier_rejected);
            e.reacquisitions += u64::from(s.reacquired);
            e.longest_prediction_only = e.longest_prediction_only.max(s.prediction_only);
            e.estimate_lost += u64::from(s.estimate_lost);
            e.max_uncertainty = larger(e.max_uncertainty, s.uncertainty);
        }
    }

    /// Close the accounting at the end time `t_end` of the run.
    pub fn finish(mut self, t_end: f64) -> Metrics {
        if let Some(e) = &mut self.metrics.max_estimate_error {
            *e = angle_from_chordal_squared(self.max_estimate_chord2);
        }
        if let Some(e) = &mut self.metrics.rms_estimate_error {
            if self.robot_samples > 0 {
                *e = (self.estimate_square_sum / self.robot_samples as f64).sqrt();
            }
        }
        self.metrics.time_to_converge = if self.ended_outside {
            None
        } else {
            Some(self.last_outside.map_or(0.0, |t| t + self.sample_time))
        };
        self.metrics.chattering = if t_end > 0.0 {
            self.sign_changes as f64 / t_end
        } else {
            0.0
        };
        self.metrics
    }
}

/// The larger of `a` and `b`, which are not NaN: one `maxsd`, where `f64::max` adds a
/// NaN test. (A NaN `b` leaves `a`, as `max` would.)
#[inline(always)]
pub(crate) fn larger(a: f64, b: f64) -> f64 {
    if b > a { b } else { a }
}

/// The one definition of "converged" at a sample: every |error| strictly below the band.
/// `time_to_converge` and the stop rule both use it, so a run cannot report both.
pub(crate) fn within_band(max_error: f64, band: f64) -> bool {
    max_error < band
}

/// The largest |error| of (α, β, γ) from `goal`, rad.
#[inline(always)]
pub(crate) fn goal_error(goal: &nswrist_geometry::Euler, q: &nswrist_geometry::Euler) -> f64 {
    // q is finite here (both callers test it first).
    larger(
        larger((q.alpha - goal.alpha).abs(), (q.beta - goal.beta).abs()),
        (q.gamma - goal.gamma).abs(),
    )
}

/// Whether |α| or |β| exceeds `limit`.
#[inline(always)]
pub(crate) fn outside(q: &nswrist_geometry::Euler, limit: f64) -> bool {
    q.alpha.abs() > limit || q.beta.abs() > limit
}

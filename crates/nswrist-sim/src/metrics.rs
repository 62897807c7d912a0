//! Figures of merit of a run, accumulated while it runs (no pass over the trace).

use nswrist_geometry::Sig;
use nswrist_kinematics::angle_from_chordal_squared;
use serde::Serialize;

use crate::SimError;
use crate::scenario::{Mode, Scenario};

/// The moment a controller entered a stage.
///
/// ```
/// use nswrist_sim::{Record, Scenario, Simulation, StageEntry};
/// let mut s = Scenario::builtin("paper-smc").unwrap();
/// s.duration = 1.0;
/// let (summary, _) = Simulation::new(&s, Record::Summary).unwrap().run();
/// // The Theorem's law starts in S1 and leaves it once z2 reaches z2* = 0.2.
/// let stages = &summary.metrics.stages;
/// assert_eq!(stages[0], StageEntry { stage: 1, t: 0.0 });
/// assert!(stages.len() >= 2 && stages[1].stage == 2 && stages[1].t > 0.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StageEntry {
    /// The stage number (1 to 4 for the hierarchical law).
    pub stage: u8,
    /// Entry time, s.
    pub t: f64,
}

/// Metrics of one run.
///
/// ```
/// use nswrist_sim::{Record, Scenario, Simulation};
/// let mut s = Scenario::builtin("paper-discontinuous").unwrap();
/// s.duration = 0.5;
/// let (summary, _) = Simulation::new(&s, Record::Summary).unwrap().run();
/// let m = &summary.metrics;
/// // u1 = −k·α held (k = 0.5): α only decays, so max |α| is the start's, and
/// // ∫|v1| dt = Σ Ts·k·α_n telescopes to α(0) − α(T).
/// let alpha_end = (1.0 - 0.5e-3f64).powi(500);
/// assert_eq!(m.max_abs_alpha, 1.0);
/// assert!(m.control_effort > 1.0 - alpha_end);
/// // Still 0.78 rad from the goal, and the chain plant has no estimate.
/// assert_eq!((m.time_to_converge, m.max_estimate_error), (None, None));
/// ```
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
    /// Robot plant with the drive-fault guard (`actuator.guard`): time during which it
    /// held the drives, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drive_fault_time: Option<f64>,
    /// Robot plant: shortest and longest true limb length seen, m.
    pub limb_length_range: Option<[f64; 2]>,
    /// Stage entry times, in order.
    pub stages: Vec<StageEntry>,
    /// The figures of the last `convergence.steady_window` seconds, when it is set.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steady: Option<SteadyFigures>,
}

/// Figures of the steady state: the samples of the last `convergence.steady_window`
/// seconds of the run (sample times t ≥ t_last − window), what chattering costs and what
/// accuracy it buys.
///
/// ```
/// use nswrist_sim::{Record, Scenario, Simulation};
/// let set = [("duration", "0.2"), ("convergence.steady_window", "0.05")];
/// let set = set.map(|(k, v)| (k.to_string(), v.to_string()));
/// let s = Scenario::load("paper-discontinuous", &set).unwrap().0;
/// let (summary, _) = Simulation::new(&s, Record::Summary).unwrap().run();
/// let f = summary.metrics.steady.unwrap();
/// // v1 = −k·α with α ≈ e^(−k t): it never changes sign, and its variation per second
/// // is |v̇1| = k²·α, here at the window's centre t ≈ 0.175 s.
/// assert_eq!(f.sign_changes_v1, 0.0);
/// let expected = 0.25 * (-0.5f64 * 0.175).exp();
/// assert!((f.variation_v1 / expected - 1.0).abs() < 1e-3, "{}", f.variation_v1);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct SteadyFigures {
    /// The first sample time of the window, s.
    pub from: f64,
    /// max over the window of the largest |error| of (α, β, γ), rad.
    pub max_error: f64,
    /// max |sin β − sin β_d| over the window: the sliding variable e2 of the
    /// sliding-mode laws' last stage (S4).
    pub max_abs_e2: f64,
    /// Total variation of v1 per second: Σ|v1(k+1) − v1(k)| / (window length), rad/s².
    pub variation_v1: f64,
    /// Total variation of v2 per second, rad/s².
    pub variation_v2: f64,
    /// Sign changes of v1 per second.
    pub sign_changes_v1: f64,
    /// Sign changes of v2 per second.
    pub sign_changes_v2: f64,
    /// The largest step of v2 from one sample to the next, rad/s.
    pub max_step_v2: f64,
}

/// `convergence.steady_window`, if set: positive and finite, and on the sample grid
/// (`mode = "sampled"`).
///
/// # Errors
/// [`SimError`] naming `convergence.steady_window`.
pub(crate) fn check_steady_window(s: &Scenario) -> Result<(), SimError> {
    let Some(window) = s.convergence.steady_window else {
        return Ok(());
    };
    if !(window.is_finite() && window > 0.0) {
        return Err(SimError::InvalidParameter {
            parameter: "convergence.steady_window".into(),
            value: window,
            reason: "must be finite and positive",
        });
    }
    if s.mode == Mode::Continuous {
        return Err(SimError::InvalidSetting {
            parameter: "convergence.steady_window".into(),
            value: Sig(window).to_string(),
            reason: "the steady figures are taken on the sample grid; mode = \"continuous\" does not report them".into(),
        });
    }
    Ok(())
}

/// Streaming accumulator behind [`SteadyFigures`].
#[derive(Clone, Copy, Debug)]
struct SteadyAccumulator {
    figures: SteadyFigures,
    /// Samples at or after this time are in the window (half a sample early, for
    /// round-off in k·Ts).
    threshold: f64,
    sin_beta_goal: f64,
    inside: bool,
    last_v: Option<[f64; 2]>,
    last_signs: [i8; 2],
    variation: [f64; 2],
    sign_changes: [u64; 2],
    pairs: u64,
}

// Both observers are out of line: the sample loop of a run without a window then pays one
// test of an `Option` for each (the instruction gate measures the loop).
impl SteadyAccumulator {
    #[inline(never)]
    fn observe_state(&mut self, t: f64, euler: &[f64; 3], max_error: f64) {
        self.inside = t >= self.threshold;
        if self.inside {
            let f = &mut self.figures;
            f.max_error = larger(f.max_error, max_error);
            f.max_abs_e2 = larger(f.max_abs_e2, (euler[1].sin() - self.sin_beta_goal).abs());
        }
    }

    #[inline(never)]
    fn observe_inputs(&mut self, v: [f64; 2]) {
        if !self.inside {
            return;
        }
        if let Some(last) = self.last_v {
            self.pairs += 1;
            for ((total, now), before) in self.variation.iter_mut().zip(v).zip(last) {
                *total += (now - before).abs();
            }
            let step = (v[1] - last[1]).abs();
            self.figures.max_step_v2 = larger(self.figures.max_step_v2, step);
        }
        for ((changes, last), x) in self
            .sign_changes
            .iter_mut()
            .zip(&mut self.last_signs)
            .zip(v)
        {
            // As for the whole run's chattering: a change is a nonzero sign opposite to
            // the last nonzero one.
            let s = i8::from(x > 0.0) - i8::from(x < 0.0);
            *changes += u64::from(s * *last < 0);
            if s != 0 {
                *last = s;
            }
        }
        self.last_v = Some(v);
    }

    fn finish(mut self, ts: f64) -> SteadyFigures {
        let length = self.pairs as f64 * ts;
        let per_second = |x: f64| if length > 0.0 { x / length } else { 0.0 };
        let f = &mut self.figures;
        f.variation_v1 = per_second(self.variation[0]);
        f.variation_v2 = per_second(self.variation[1]);
        f.sign_changes_v1 = per_second(self.sign_changes[0] as f64);
        f.sign_changes_v2 = per_second(self.sign_changes[1] as f64);
        self.figures
    }
}

/// What the estimator did over a run (robot plant, with the predictive filter or
/// imperfect devices).
///
/// ```
/// use nswrist_sim::{Record, Scenario, Simulation};
/// let set = [("duration", "0.05"), ("sensor.fk", "predictive")];
/// let set = set.map(|(k, v)| (k.to_string(), v.to_string()));
/// let s = Scenario::load("robot-smc", &set).unwrap().0;
/// let (summary, _) = Simulation::new(&s, Record::Summary).unwrap().run();
/// let e = summary.metrics.estimation.unwrap();
/// // Perfect sensors: every reading taken, none refused; the filter's own std is tiny.
/// assert_eq!((e.readings_missing, e.outliers_rejected, e.estimate_lost), (0, 0, 0));
/// assert!(e.max_uncertainty > 0.0 && e.max_uncertainty < 1e-4, "{}", e.max_uncertainty);
/// ```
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
    steady: Option<SteadyAccumulator>,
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
            steady: None,
            estimate_square_sum: 0.0,
            robot_samples: 0,
        }
    }

    /// The accumulator of a run of the validated `scenario` with `samples` samples after
    /// t = 0, with the steady figures when `convergence.steady_window` is set
    /// ([`check_steady_window`] has checked it).
    pub fn for_scenario(s: &Scenario, samples: usize, robot: bool, estimation: bool) -> Self {
        let m = Self::new(s.sample_time, s.convergence.tolerance, robot, estimation);
        match s.convergence.steady_window {
            Some(window) => {
                let t_last = samples as f64 * s.sample_time;
                m.with_steady(window, t_last, s.goal.to_euler().beta.sin())
            }
            None => m,
        }
    }

    /// Also take the [`SteadyFigures`] over the last `window` seconds of a run whose last
    /// sample is at `t_last` (s), toward a goal with sin β_d = `sin_beta_goal`.
    fn with_steady(mut self, window: f64, t_last: f64, sin_beta_goal: f64) -> Self {
        let from = (t_last - window).max(0.0);
        // The first sample at or after `from`: a quotient a few ulp above a whole number
        // ((0.2 − 0.05)/1e-3 = 150.00000000000003) is that sample, not the next.
        let k = from / self.sample_time;
        let k = if (k - k.round()).abs() <= 1e-9 * k.max(1.0) {
            k.round()
        } else {
            k.ceil()
        };
        let from = k * self.sample_time;
        self.steady = Some(SteadyAccumulator {
            figures: SteadyFigures {
                from,
                ..SteadyFigures::default()
            },
            threshold: from - 0.5 * self.sample_time,
            sin_beta_goal,
            inside: false,
            last_v: None,
            last_signs: [0; 2],
            variation: [0.0; 2],
            sign_changes: [0; 2],
            pairs: 0,
        });
        self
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
        if let Some(steady) = &mut self.steady {
            steady.observe_state(t, euler, max_error);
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
        if let Some(steady) = &mut self.steady {
            steady.observe_inputs(v);
        }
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

    /// Report the drive-fault guard's figures ([`Metrics::drive_fault_time`]) when `on`.
    pub fn with_drive_guard(mut self, on: bool) -> Self {
        if on {
            self.metrics.drive_fault_time = Some(0.0);
        }
        self
    }

    /// Record what the drive-fault guard did at one robot sample.
    pub fn observe_drive(&mut self, s: &nswrist_control::DriveStatus) {
        if let (true, Some(t)) = (s.fault, &mut self.metrics.drive_fault_time) {
            *t += self.sample_time;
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
        self.metrics.steady = self.steady.map(|s| s.finish(self.sample_time));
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The window by hand: 10 samples at Ts = 0.5 s, the last 2 s are t = 3, 3.5, 4, 4.5
    /// (t_last = 4.5 s); v2 alternates ±1 there (3 steps of 2 in 1.5 s), v1 ramps.
    #[test]
    fn steady_figures_by_hand() {
        let ts = 0.5;
        let mut m =
            MetricsAccumulator::new(ts, 0.01, false, false).with_steady(1.6, 4.5, 0.5f64.sin());
        for k in 0..10 {
            let t = k as f64 * ts;
            let beta = if k < 6 { 1.0 } else { 0.5 + 0.01 * k as f64 };
            m.observe_state(t, &[0.0, beta, 0.0], 0.1 * k as f64);
            let v2 = if k % 2 == 0 { 1.0 } else { -1.0 };
            m.observe_inputs([0.25 * k as f64, v2]);
        }
        let f = m.finish(4.5).steady.unwrap();
        // 4.5 − 1.6 = 2.9, on the grid 3.0.
        assert_eq!(f.from, 3.0);
        assert_eq!(f.max_error, 0.9);
        assert!((f.max_abs_e2 - (0.59f64.sin() - 0.5f64.sin())).abs() < 1e-15);
        assert_eq!(f.variation_v2, 3.0 * 2.0 / 1.5);
        assert_eq!(f.variation_v1, 3.0 * 0.25 / 1.5);
        assert_eq!(f.sign_changes_v2, 3.0 / 1.5);
        assert_eq!(f.sign_changes_v1, 0.0);
        assert_eq!(f.max_step_v2, 2.0);
    }

    /// A window whose start falls on a sample in exact arithmetic starts there, although
    /// (0.2 − 0.05)/1e-3 = 150.00000000000003 in floating point; one just past a sample
    /// starts at the next.
    #[test]
    fn the_window_starts_at_the_sample_it_falls_on() {
        let from = |window: f64, t_last: f64| {
            let m =
                MetricsAccumulator::new(1e-3, 0.01, false, false).with_steady(window, t_last, 0.0);
            m.finish(t_last).steady.unwrap().from
        };
        assert!(((0.2f64 - 0.05) / 1e-3).ceil() == 151.0);
        assert!(
            (from(0.05, 0.2) - 0.150).abs() < 1e-15,
            "{}",
            from(0.05, 0.2)
        );
        assert!(
            (from(0.0496, 0.2) - 0.151).abs() < 1e-15,
            "{}",
            from(0.0496, 0.2)
        );
        assert!(
            (from(2.0, 20.0) - 18.0).abs() < 1e-12,
            "{}",
            from(2.0, 20.0)
        );
    }

    /// Without a window the metrics carry no steady figures (and the summary no key).
    #[test]
    fn no_window_no_figures() {
        let mut m = MetricsAccumulator::new(0.1, 0.01, false, false);
        m.observe_state(0.0, &[0.0; 3], 0.0);
        m.observe_inputs([1.0, -1.0]);
        let metrics = m.finish(0.1);
        assert!(metrics.steady.is_none());
        let json = serde_json::to_string(&metrics).unwrap();
        assert!(!json.contains("steady"), "{json}");
    }
}

//! `faults`: the faults a real wrist meets, survived by the paper's law on the robot plant
//! with the predictive estimator (`sensor.fk = "predictive"`) and the drive-fault guard
//! ([`DRIVE_GUARD`], which must hold the drives in no run without a drive fault): bursts
//! of 20 missing readings, one outlier of 1 mm in 1,000 readings, and a limb stuck for
//! 50 ms. Under each, from random starts, the loop converges and the estimate error stays
//! within a stated bound: from the filter's first correction on, [`FaultCase::bound`];
//! before it, while the filter dead-reckons on the start and the commands alone, the
//! disturbance's bound times the time, plus [`ESTIMATE_ERROR`].
//!
//! # Setup
//! As `robot-loop`: a start drawn until the paper's law is feasible from it (eq. 24), a
//! random disturbance below 0.8·min(k3, k4), 1 µm quantisation and 1e-7 m reading noise;
//! the robot plant with one RK4 step a sample (as `robot-smc`). Trial i runs scenario
//! i mod 3 ([`FaultCase::ALL`]).

use serde_json::json;

use nswrist_geometry::{Euler, Sig};
use nswrist_kinematics::orientation_error;
use nswrist_sim::{EstimatorKind, PlantKind, SensorSpec};

use super::regulation::{
    CONVERGENCE_FIGURE, RegulationAcc, SMC_BAND_FLOOR, draw_disturbance, draw_paper_start,
    fail_with_scenario, paper_law_scenario, regulate_observed,
    smc_params,
};
use super::robot_loop::{ESTIMATE_ERROR, NOISE_STD, QUANTIZATION};
use super::sampling::bounds_of;
use super::smc_theorem::DISTURBANCE_SHARE;
use crate::check::{AtMost, Check, Plot, power_line};
use crate::stats::Stat;
use crate::trial::{self, Stream};
use crate::{Config, Section, accumulator};

/// The length of a burst of missing readings, samples.
pub const BURST: usize = 20;
/// The probability that a burst starts at a sample (one burst every 0.5 s on average at
/// 1 ms, about 4% of the readings missing).
pub const BURST_RATE: f64 = 2e-3;
/// The probability that a reading of one limb is an outlier.
pub const OUTLIER_RATE: f64 = 1e-3;
/// The size of an outlier, m.
pub const OUTLIER_SIZE: f64 = 1e-3;
/// How long a limb sticks, s.
pub const STUCK_FOR: f64 = 0.05;
/// The limb sticks at a time drawn in [0.5, this] s: inside the reaching phase of the
/// paper's law, which converges in about 8 s.
pub const STUCK_LATEST: f64 = 5.0;

/// The drive-fault guard's tolerance, m a sample (`actuator.guard`, on in every case, as
/// on a real robot): ten quanta of the 1 µm encoders, where the residual of a run without
/// a drive fault stays within 1.5e-6 m (trial 2120 of seed 2 at 10⁵ samples). Without it a
/// limb stuck while the law holds α near the bound lets the free limb alone turn α out of
/// the workspace (that trial: α from −0.991 past −1 in 20 ms).
pub const DRIVE_GUARD: f64 = 1e-5;

/// The shortest run of a fault trial, s: a limb stuck in the reaching phase sets the
/// paper's law back by a few seconds (as `multi-pass`'s [`MIN_DURATION`]).
///
/// [`MIN_DURATION`]: super::multi_pass::MIN_DURATION
pub const FAULT_DURATION: f64 = 30.0;

/// The largest estimate error of a run under missing bursts from the filter's first
/// correction on, rad: the filter dead-reckons a burst on its bias estimate, and a burst
/// starting as the last one ends doubles the gap (1.8e-3 rad seen at 10⁵ samples, seeds
/// 1, 2, 3 and 2026); a sixth of the incremental FK's error under the same bursts (it
/// holds the last pose: 3.5e-2 and 4.9e-2 rad in two trials measured).
pub const BURST_ERROR: AtMost = AtMost(5e-3);
/// The largest estimate error of a run with outliers from the estimator's first
/// correction on, rad (issue 27: below 1e-4 rad where the incremental FK's jumps; 1.7e-5
/// rad seen at 10⁵ samples).
pub const OUTLIER_ERROR: AtMost = AtMost(1e-4);
/// The largest estimate error of a run with a stuck limb from the first correction on,
/// rad: the filter refuses the readings that contradict its model of the drives for
/// `max_rejections` − 1 samples before it re-acquires, so its error reaches the motion
/// of about three samples at the platform's reaching speed (≈ 1 rad/s; 4.5e-3 rad seen
/// at 10⁵ samples). The incremental FK, which reads the limbs only, does better here
/// (about 1e-5 rad).
pub const STUCK_ERROR: AtMost = AtMost(5e-3);

/// The three fault scenarios.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaultCase {
    /// Bursts of [`BURST`] missing readings.
    Bursts,
    /// Single outliers of [`OUTLIER_SIZE`].
    Outliers,
    /// A limb stuck for [`STUCK_FOR`].
    Stuck,
}

impl FaultCase {
    /// In trial order.
    pub const ALL: [Self; 3] = [Self::Bursts, Self::Outliers, Self::Stuck];

    /// The name in the report.
    pub fn name(self) -> &'static str {
        match self {
            Self::Bursts => "bursts",
            Self::Outliers => "outliers",
            Self::Stuck => "stuck_limb",
        }
    }

    /// The estimate-error bound.
    pub fn bound(self) -> AtMost {
        match self {
            Self::Bursts => BURST_ERROR,
            Self::Outliers => OUTLIER_ERROR,
            Self::Stuck => STUCK_ERROR,
        }
    }
}

/// The check.
#[derive(Clone, Copy, Debug)]
pub struct Faults;

accumulator! {
    /// The runs of one fault scenario.
    pub struct FaultRuns {
        /// The runs.
        pub run: RegulationAcc,
        /// Largest estimate error of each run, rad.
        pub estimate_error: Stat,
        /// RMS estimate error of each run, rad.
        pub rms_estimate_error: Stat,
        /// Runs whose estimate error passed the bound.
        pub over_bound: u64,
        /// Readings missing, per run.
        pub readings_missing: Stat,
        /// Readings refused by the innovation test, per run.
        pub outliers_rejected: Stat,
        /// The longest run of samples without a correction, per run.
        pub longest_prediction_only: Stat,
        /// Largest estimate error of each run before its first correction, rad.
        pub unobserved_error: Stat,
        /// Time the drive-fault guard held the drives, per run, s.
        pub drive_fault_time: Stat,
    }
}

/// The estimate error of one run, split at the estimator's first correction after the
/// start.
#[derive(Clone, Copy, Debug, Default)]
struct ErrorWatch {
    /// Whether a reading after the start has corrected the estimate.
    corrected_once: bool,
    /// The largest error from the first correction on, rad (NaN once one was NaN).
    settled: f64,
    /// The largest error before it, rad.
    unobserved: f64,
    /// The largest excess of the error before it over the dead reckoning's D·t, rad.
    unobserved_excess: f64,
}

impl ErrorWatch {
    /// Take the error `e` (rad) of the sample at `t` (s), whose reading `corrected` the
    /// estimate or not, under a disturbance bounded by `disturbance_bound` (rad/s).
    fn observe(&mut self, t: f64, e: f64, corrected: bool, disturbance_bound: f64) {
        // A NaN error must fail, so it stays once seen (`max` would drop it).
        let keep_max = |old: f64, new: f64| {
            if new.is_nan() || old.is_nan() {
                f64::NAN
            } else {
                old.max(new)
            }
        };
        self.corrected_once |= t > 0.0 && corrected;
        if self.corrected_once {
            self.settled = keep_max(self.settled, e);
        } else {
            self.unobserved = keep_max(self.unobserved, e);
            self.unobserved_excess = keep_max(self.unobserved_excess, e - disturbance_bound * t);
        }
    }
}

accumulator! {
    /// The three scenarios.
    pub struct FaultsAcc {
        /// By [`FaultCase::ALL`].
        pub scenarios: [FaultRuns; 3],
    }
}

/// Trial `index` of the check under `estimator` with the drive-fault guard's tolerance
/// `guard` (m; the check runs the predictive filter and [`DRIVE_GUARD`]; another
/// estimator, or `guard = 0`, shows what each buys).
pub fn fault_trial(
    cfg: &Config,
    index: u64,
    d: &mut Stream,
    estimator: EstimatorKind,
    guard: f64,
) -> FaultsAcc {
    let which = (index % 3) as usize;
    let fault = FaultCase::ALL[which];
    let mut acc = FaultsAcc::default();
    let runs = &mut acc.scenarios[which];
    runs.run = RegulationAcc::one();
    let p = smc_params(&cfg.base);
    let goal = cfg.base.goal.to_euler();
    let Some((start, z)) = draw_paper_start(d, &p, &goal) else {
        runs.run.infeasible = 1;
        return acc;
    };
    let disturbance = draw_disturbance(d, DISTURBANCE_SHARE * p.k3.min(p.k4));
    let seed = trial::seed(d);
    let (mut s, mut criterion) = paper_law_scenario(cfg, Faults::NAME, start, &p, z);
    s.name = format!("{}-{}", Faults::NAME, fault.name().replace('_', "-"));
    s.plant = PlantKind::Robot;
    s.substeps = 1;
    s.integrator = None;
    s.disturbance = disturbance;
    s.duration = s.duration.max(FAULT_DURATION);
    s.sensor = SensorSpec {
        fk: estimator,
        quantization: QUANTIZATION,
        noise_std: NOISE_STD,
        seed,
        ..SensorSpec::default()
    };
    if estimator == EstimatorKind::Predictive {
        // The filter's process noise covers the disturbance drawn (its bound and rate).
        let (bound, rate) = bounds_of(&s.disturbance);
        let defaults = nswrist_control::PredictiveParams::default();
        s.estimator.bias_std = Some(bound.max(defaults.bias_std));
        s.estimator.bias_rate = Some(rate.max(defaults.bias_rate));
    }
    s.actuator.guard = guard;
    match fault {
        FaultCase::Bursts => {
            s.sensor.dropout = BURST_RATE;
            s.sensor.dropout_burst = BURST;
        }
        FaultCase::Outliers => {
            s.sensor.outlier_rate = OUTLIER_RATE;
            s.sensor.outlier_size = OUTLIER_SIZE;
        }
        FaultCase::Stuck => {
            s.fault.stuck_limb = if trial::coin(d) { 1 } else { 2 };
            s.fault.stuck_from = trial::uniform(d, 0.5, STUCK_LATEST);
            s.fault.stuck_until = s.fault.stuck_from + STUCK_FOR;
        }
    }
    // As robot-loop: the estimate error's bound widens the band.
    let margin = ESTIMATE_ERROR.0;
    criterion.alpha += margin;
    criterion.beta = criterion.beta.map(|b| b + margin);
    criterion.gamma += margin;
    s.convergence.tolerance += margin;
    // The estimate is judged from the estimator's first correction on. Before it the
    // filter has only the start and the commands, so a burst or an outlier at the first
    // readings leaves the unknown disturbance's motion, up to |d|·t, whatever the filter
    // (|d(0)|·20 Ts = 1.2e-2 rad for a burst from sample 1 in trial 1359 of seed 2 at 10⁵
    // samples; |d(0)|·Ts = 1.1e-4 rad for an outlier in trial 1261 of seed 2026). That
    // part is judged against the dead reckoning's bound, D·t + ESTIMATE_ERROR.
    let (disturbance_bound, _) = bounds_of(&s.disturbance);
    let mut watch = ErrorWatch::default();
    let summary = regulate_observed(&mut runs.run, index, &s, criterion, |row| {
        let e = orientation_error(
            &Euler::from_array(row.estimate).rotation(),
            &Euler::from_array(row.euler).rotation(),
        );
        let corrected = !(row.estimation.reading_missing || row.estimation.outlier_rejected);
        watch.observe(row.t, e, corrected, disturbance_bound);
    });
    let Some(summary) = summary else {
        return acc;
    };
    let m = &summary.metrics;
    // A run never corrected has no settled error to judge, and fails.
    let error = if watch.corrected_once { watch.settled } else { f64::NAN };
    runs.unobserved_error.push(watch.unobserved);
    if watch.unobserved_excess > ESTIMATE_ERROR.0 || watch.unobserved_excess.is_nan() {
        runs.over_bound += 1;
        let why = format!(
            "{}: start {}: estimate error before the first correction {} rad above the dead \
            reckoning's |d|·t + {ESTIMATE_ERROR} rad by {} rad",
            fault.name(),
            crate::check::angles(start),
            Sig(watch.unobserved),
            Sig(watch.unobserved_excess - ESTIMATE_ERROR.0)
        );
        fail_with_scenario(&mut runs.run.first_failure, index, &s, why, &[]);
    }
    runs.estimate_error.push(error);
    if let Some(t) = m.drive_fault_time {
        runs.drive_fault_time.push(t);
    }
    runs.rms_estimate_error
        .push(m.rms_estimate_error.unwrap_or(f64::NAN));
    if let Some(e) = &m.estimation {
        runs.readings_missing.push(e.readings_missing as f64);
        runs.outliers_rejected.push(e.outliers_rejected as f64);
        runs.longest_prediction_only
            .push(f64::from(e.longest_prediction_only));
    }
    if !fault.bound().admits(error) {
        runs.over_bound += 1;
        let why = format!(
            "{}: start {}: estimate error {} rad above {} rad",
            fault.name(),
            crate::check::angles(start),
            Sig(error),
            fault.bound()
        );
        fail_with_scenario(
            &mut runs.run.first_failure,
            index,
            &s,
            why,
            &[format!(
                "the check requires: max_estimate_error <= {} rad in summary.json",
                fault.bound()
            )],
        );
    }
    acc
}

impl Check for Faults {
    type Acc = FaultsAcc;
    const NAME: &'static str = "faults";

    /// One run per 100 samples and scenario, at least 3 each (1 each below 100 samples).
    fn trials(&self, cfg: &Config) -> u64 {
        3 * if cfg.samples < 100 {
            1
        } else {
            (cfg.samples / 100).max(3)
        }
    }

    fn trial(&self, cfg: &Config, index: u64, d: &mut Stream) -> FaultsAcc {
        fault_trial(cfg, index, d, EstimatorKind::Predictive, DRIVE_GUARD)
    }

    fn judge(&self, a: &FaultsAcc) -> Section {
        let mut figures = json!({});
        let mut passed = true;
        let mut ran = 0;
        let mut first = crate::stats::FirstFailure::default();
        for (fault, r) in FaultCase::ALL.iter().zip(&a.scenarios) {
            let mut fig = r.run.figures();
            fig["max_estimate_error"] = r.estimate_error.to_json();
            fig["rms_estimate_error"] = r.rms_estimate_error.to_json();
            fig["over_bound"] = json!(r.over_bound);
            fig["readings_missing"] = r.readings_missing.to_json();
            fig["outliers_rejected"] = r.outliers_rejected.to_json();
            fig["longest_prediction_only"] = r.longest_prediction_only.to_json();
            fig["unobserved_error"] = r.unobserved_error.to_json();
            fig["drive_fault_time"] = r.drive_fault_time.to_json();
            figures[fault.name()] = fig;
            // The guard must not hold the drives where no drive failed.
            let false_alarm = *fault != FaultCase::Stuck && r.drive_fault_time.max > 0.0;
            passed &= r.run.all_converged()
                && !false_alarm
                && r.over_bound == 0
                && fault.bound().admits_all(&r.estimate_error);
            ran += r.run.ran();
            crate::stats::Merge::merge(&mut first, &r.run.first_failure);
        }
        Section {
            name: Self::NAME,
            passed,
            judged: true,
            trials: a.scenarios.iter().map(|r| r.run.trials).sum(),
            figures,
            thresholds: vec![
                format!(
                    "robot plant, paper's law, sensor.fk = predictive, {} m quantisation, {} m \
                    noise; robot-loop draws; trial i runs scenario i mod 3",
                    Sig(QUANTIZATION),
                    Sig(NOISE_STD)
                ),
                format!(
                    "bursts: {BURST} missing samples starting at a rate of {} per sample; \
                    outliers: {} m on one limb at a rate of {} per reading; stuck limb: limb 1 \
                    or 2 at rest for {} s from a time in [0.5, {STUCK_LATEST}] s; the \
                    drive-fault guard on at actuator.guard = {} m",
                    Sig(BURST_RATE),
                    Sig(OUTLIER_SIZE),
                    Sig(OUTLIER_RATE),
                    Sig(STUCK_FOR),
                    Sig(DRIVE_GUARD)
                ),
                format!(
                    "100% of the runs converge within max(base duration, {FAULT_DURATION} s) \
                    (final |errors| <= max({}, 2 epsilon) + {ESTIMATE_ERROR}); the filter's \
                    bias_std and bias_rate cover the disturbance drawn",
                    Sig(SMC_BAND_FLOOR)
                ),
                format!(
                    "largest estimate error from the first corrected reading on <= \
                    {BURST_ERROR} rad (bursts), {OUTLIER_ERROR} rad (outliers), {STUCK_ERROR} rad \
                    (stuck limb); before it (dead reckoning on the start and the commands) \
                    <= |d|·t + {ESTIMATE_ERROR} rad, |d| the disturbance's bound"
                ),
                "the drive-fault guard holds the drives in no run of bursts or outliers \
                (drive_fault_time max 0)"
                    .to_string(),
                format!(
                    "{}; runs: 3 x max(samples / 100, 3) (3 x 1 below 100 samples)",
                    power_line(ran, "runs")
                ),
            ],
            ..Section::failure(&first)
        }
    }

    fn plots(&self, a: &FaultsAcc) -> Vec<Plot> {
        let mut all = a.scenarios[0].run.time_histogram.clone();
        for r in &a.scenarios[1..] {
            all.merge(&r.run.time_histogram);
        }
        vec![Plot::Histogram {
            figure: CONVERGENCE_FIGURE,
            label: "faults (predictive)",
            histogram: all,
        }]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::Merge;

    /// The outlier scenario of one trial: with the predictive filter the estimate error
    /// stays within its bound; with the incremental FK (which takes every reading) the
    /// same trial's error passes it, and the section fails naming the estimate error.
    #[test]
    fn the_incremental_fk_fails_the_outlier_scenario() {
        let cfg = Config::new(24, 1).unwrap();
        let outliers = 1; // trial 1 runs FaultCase::ALL[1]
        assert_eq!(FaultCase::ALL[outliers as usize], FaultCase::Outliers);
        let (id, _) = crate::checks::find(Faults::NAME).unwrap();
        let run = |estimator| {
            let mut rng = crate::trial::stream(cfg.seed, id, outliers);
            fault_trial(&cfg, outliers, &mut rng, estimator, DRIVE_GUARD)
        };
        let filter = run(EstimatorKind::Predictive);
        let f = &filter.scenarios[1];
        assert_eq!((f.run.ran(), f.run.converged, f.over_bound), (1, 1, 0));
        assert!(OUTLIER_ERROR.admits(f.estimate_error.max), "{:?}", f.estimate_error);
        assert!(f.outliers_rejected.max > 0.0, "{:?}", f.outliers_rejected);

        let fk = run(EstimatorKind::Magnus);
        let r = &fk.scenarios[1];
        assert_eq!(r.over_bound, 1, "{:?}", r.estimate_error);
        assert!(r.estimate_error.max > 10.0 * f.estimate_error.max);
        // With the other scenarios passing, the FK's outliers alone fail the section.
        let mut all = FaultsAcc::default();
        for i in [0u64, 2] {
            let mut rng = crate::trial::stream(cfg.seed, id, i);
            all.merge(&Faults.trial(&cfg, i, &mut rng));
        }
        let mut good = all.clone();
        good.merge(&filter);
        let section = Faults.judge(&good);
        assert!(section.passed, "{:?} {:?}", section.first_failure, section.figures);
        all.merge(&fk);
        let section = Faults.judge(&all);
        assert!(!section.passed);
        let why = section.first_failure.unwrap();
        assert!(why.contains("outliers") && why.contains("estimate error"), "{why}");
        assert!(section.first_failure_scenario.unwrap().contains("fk = \"magnus\""));
    }

    /// The error before the first correction is judged against the dead reckoning's
    /// |d|·t, after it against the case's bound; a NaN stays.
    #[test]
    fn the_error_watch_splits_at_the_first_correction() {
        let mut w = ErrorWatch::default();
        // The start's reading at t = 0 does not count as a correction.
        w.observe(0.0, 0.0, true, 0.5);
        w.observe(0.001, 4e-4, false, 0.5);
        w.observe(0.002, 1e-3, false, 0.5);
        assert!(!w.corrected_once);
        assert_eq!(w.unobserved, 1e-3);
        assert!(w.unobserved_excess.abs() < 1e-18, "{}", w.unobserved_excess);
        // 2.6e-3 rad at 3 ms is 1.1e-3 rad beyond the dead reckoning's 0.5 rad/s · 3 ms.
        w.observe(0.003, 2.6e-3, false, 0.5);
        assert!((w.unobserved_excess - 1.1e-3).abs() < 1e-15, "{}", w.unobserved_excess);
        w.observe(0.004, 2e-5, true, 0.5);
        w.observe(0.005, 7e-3, false, 0.5);
        assert!(w.corrected_once);
        assert_eq!((w.settled, w.unobserved), (7e-3, 2.6e-3));
        w.observe(0.006, f64::NAN, true, 0.5);
        w.observe(0.007, 0.0, true, 0.5);
        assert!(w.settled.is_nan());
    }

    /// Trial `index` of seed 2 at 10⁵ samples, of scenario `case`, with the guard at
    /// `guard` m.
    fn trial_of_seed_2(index: u64, case: FaultCase, guard: f64) -> FaultRuns {
        let cfg = Config::new(100_000, 2).unwrap();
        let which = (index % 3) as usize;
        assert_eq!(FaultCase::ALL[which], case);
        let (id, _) = crate::checks::find(Faults::NAME).unwrap();
        let mut rng = crate::trial::stream(cfg.seed, id, index);
        fault_trial(&cfg, index, &mut rng, EstimatorKind::Predictive, guard).scenarios[which]
            .clone()
    }

    /// Trial 1359 of seed 2 at 10⁵ samples: a burst from sample 1, before the filter
    /// has seen a reading after the start, leaves |d(0)|·20 Ts = 1.2e-2 rad, above
    /// [`BURST_ERROR`], whatever the filter; it stays within the dead reckoning's bound,
    /// and from the first correction on the error is within [`BURST_ERROR`].
    #[test]
    fn a_burst_before_the_first_correction_is_judged_as_dead_reckoning() {
        let r = trial_of_seed_2(1359, FaultCase::Bursts, DRIVE_GUARD);
        assert_eq!((r.run.ran(), r.run.converged, r.over_bound), (1, 1, 0));
        assert!(r.unobserved_error.max > 1e-2, "{:?}", r.unobserved_error);
        assert!(BURST_ERROR.admits(r.estimate_error.max), "{:?}", r.estimate_error);
    }

    /// Trial 2120 of seed 2 at 10⁵ samples: limb 1 sticks while the law holds α at
    /// −0.991, 9 mrad from the bound. Without the drive-fault guard the free limb alone
    /// turns α past −1 in 20 ms (the filter takes the stuck limb into its bias, so its
    /// status cannot flag it); with it the other limb is held until limb 1 moves again,
    /// and the run converges.
    #[test]
    fn the_drive_guard_keeps_a_stuck_limb_inside_the_workspace() {
        let run = |guard| trial_of_seed_2(2120, FaultCase::Stuck, guard);
        let unguarded = run(0.0);
        assert_eq!((unguarded.run.ran(), unguarded.run.converged), (1, 0));
        assert_eq!(unguarded.run.left_workspace, 1);
        let guarded = run(DRIVE_GUARD);
        assert_eq!((guarded.run.ran(), guarded.run.converged), (1, 1));
        assert_eq!(guarded.over_bound, 0);
        // It held for the 50 ms the limb was stuck, to a sample or two.
        let held = guarded.drive_fault_time.max;
        assert!((held - STUCK_FOR).abs() <= 2e-3, "{held}");
    }

    /// A run of bursts or outliers where the guard held the drives fails the section: a
    /// false alarm; in the stuck-limb scenario holding is what the guard is for.
    #[test]
    fn a_guard_holding_without_a_drive_fault_fails() {
        let cfg = Config::new(300, 1).unwrap();
        let (id, _) = crate::checks::find(Faults::NAME).unwrap();
        let mut acc = FaultsAcc::default();
        for index in 0..3 {
            let mut rng = crate::trial::stream(cfg.seed, id, index);
            let a = fault_trial(&cfg, index, &mut rng, EstimatorKind::Predictive, DRIVE_GUARD);
            acc.merge(&a);
        }
        assert!(Faults.judge(&acc).passed);
        let mut stuck = acc.clone();
        stuck.scenarios[2].drive_fault_time.push(0.05);
        assert!(Faults.judge(&stuck).passed);
        for case in [0, 1] {
            let mut alarm = acc.clone();
            alarm.scenarios[case].drive_fault_time.push(1e-3);
            assert!(!Faults.judge(&alarm).passed, "{:?}", FaultCase::ALL[case]);
        }
    }
}

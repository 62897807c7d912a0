//! `calibration`: random miscalibrated wrists, their kinematic calibration from noisy
//! poses judged against the truth in units of its own standard deviations, and the closed
//! loop before and after.

use serde_json::json;

use nswrist_geometry::{Geometry, Sig};
use nswrist_sim::{Scenario, Simulation};

use super::regulation::{geometry_of, scenario_repro, share};
use crate::check::{AtMost, Check, power_line};
use crate::stats::{FirstFailure, Repro, Stat};
use crate::trial::{self, Stream};
use crate::{Config, Sabotage, Section, accumulator};

/// The most standard deviations a fitted parameter may lie from the truth.
pub const CALIBRATION_MAX_SIGMAS: AtMost = AtMost(5.0);

/// The most a fitted parameter's standard deviation may be, in residual standard
/// deviations σ: the design's noise amplification std_j / σ = √diag((JᵀJ)⁻¹)_j, which
/// does not depend on the noise level. (The default `max_std` of 1e-4 m is a limit in
/// metres for a user's data: the noisiest draws here, 2e-5 m readings with 2e-4 rad
/// angles, give σ ≈ 3.3e-5 m, and a well-posed fit can pass it.) 300 designs of the
/// trial gave at most 3.7.
pub const CALIBRATION_MAX_STD_PER_SIGMA: AtMost = AtMost(5.0);

/// The largest final error of the calibrated closed loop, rad.
pub const CALIBRATION_CLOSED_LOOP: AtMost = AtMost(2e-3);

/// The check.
#[derive(Clone, Copy, Debug)]
pub struct Calibration;

impl Check for Calibration {
    type Acc = CalibrationAcc;
    const NAME: &'static str = "calibration";

    fn trials(&self, cfg: &Config) -> u64 {
        (cfg.samples / 100).max(2)
    }

    fn trial(&self, cfg: &Config, index: u64, d: &mut Stream) -> CalibrationAcc {
        one_wrist(
            &geometry_of(&cfg.base),
            index,
            d,
            cfg.sabotaged(Sabotage::CalibrationSkipped),
        )
    }

    fn judge(&self, ca: &CalibrationAcc) -> Section {
        Section {
            name: Self::NAME,
            passed: ca.trials > 0
                && ca.failed_fits == 0
                && ca.unidentified == 0
                && ca.max_normalized_error.count == ca.trials
                && CALIBRATION_MAX_SIGMAS.admits(ca.max_normalized_error.max)
                && ca.closed_loop_after.count == ca.trials
                && CALIBRATION_CLOSED_LOOP.admits(ca.closed_loop_after.max),
            judged: true,
            trials: ca.trials,
            figures: json!({
                "failed_fits": ca.failed_fits,
                "fits_with_warnings": ca.warned,
                "unidentified_fits": ca.unidentified,
                "std_per_sigma": ca.std_per_sigma.to_json(),
                "fits_above_default_max_std": ca.above_default_max_std,
                "max_normalized_error": ca.max_normalized_error.to_json(),
                "max_abs_error_m": ca.max_abs_error.to_json(),
                "rms_residual_before_m": ca.rms_before.to_json(),
                "rms_residual_after_m": ca.rms_after.to_json(),
                "closed_loop_error_nominal": ca.closed_loop_before.to_json(),
                "closed_loop_error_calibrated": ca.closed_loop_after.to_json(),
                "estimate_error_nominal": ca.estimate_error_before.to_json(),
                "estimate_error_calibrated": ca.estimate_error_after.to_json(),
                "ten_times_closer_share": share(ca.ten_times_closer, ca.trials),
            }),
            thresholds: vec![
                "joints +-4 mm and offsets +-1 mm off; 300 poses; reading noise 2e-6..2e-5 m, angle noise 2e-5..2e-4 rad".into(),
                format!("every fit identified: full rank, every standard deviation within {CALIBRATION_MAX_STD_PER_SIGMA} residual standard deviations"),
                format!("every parameter within {CALIBRATION_MAX_SIGMAS} of its own standard deviations of the truth"),
                format!("robot-smc-miscalibrated with the fitted geometry ends within {CALIBRATION_CLOSED_LOOP} rad of the goal"),
                format!("{}; wrists: samples / 100", power_line(ca.trials, "wrists")),
            ],
            ..Section::failure(&ca.first_failure)
        }
    }
}

accumulator! {
    /// `calibration`: random miscalibrated wrists, 300 noisy poses each, the fit against the
    /// truth in units of its own standard deviations, and the closed loop before and after.
    pub struct CalibrationAcc {
        /// Wrists drawn.
        pub trials: u64,
        /// Fits that failed.
        pub failed_fits: u64,
        /// Fits with a weak-direction warning (none expected: the poses are spread).
        pub warned: u64,
        /// Fits not identified: rank short of 14, or a std above
        /// [`CALIBRATION_MAX_STD_PER_SIGMA`] residual standard deviations.
        pub unidentified: u64,
        /// max over parameters of std / σ (the design's noise amplification).
        pub std_per_sigma: Stat,
        /// Fits with a std above the default `max_std` (reported, not judged: it is a limit
        /// in metres, and the noise here reaches it).
        pub above_default_max_std: u64,
        /// max over parameters of |fit − true| / std.
        pub max_normalized_error: Stat,
        /// max over parameters of |fit − true|, m.
        pub max_abs_error: Stat,
        /// rms residual at the nominal geometry, m.
        pub rms_before: Stat,
        /// rms residual after the fit, m.
        pub rms_after: Stat,
        /// Closed loop (robot-smc-miscalibrated): final max |error| with the nominal geometry, rad.
        pub closed_loop_before: Stat,
        /// The same with the calibrated geometry, rad.
        pub closed_loop_after: Stat,
        /// Closed loop: largest estimate error with the nominal geometry, rad.
        pub estimate_error_before: Stat,
        /// The same with the calibrated geometry, rad.
        pub estimate_error_after: Stat,
        /// Trials whose calibrated run ended at least 10× closer to the goal.
        pub ten_times_closer: u64,
        /// The first failing trial.
        pub first_failure: FirstFailure,
    }
}

/// One `calibration` trial: joints ±4 mm and offsets ±1 mm off the nominal layout, reading
/// noise in [2e-6, 2e-5] m and angle noise in [2e-5, 2e-4] rad, 300 poses over the
/// workspace; then `robot-smc-miscalibrated` on that wrist with the nominal and with the
/// fitted geometry.
/// With `skip_fit` (a unit test's fault) the fit's result is replaced by the nominal
/// layout it started from.
fn one_wrist(nominal: &Geometry, index: u64, d: &mut Stream, skip_fit: bool) -> CalibrationAcc {
    use nswrist_calib::{
        CalibOptions, Noise, PoseBox, TRIAL_JOINT_ERROR, TRIAL_OFFSET_ERROR, TRIAL_POSES,
        calibrate, parameters, perturbed_geometry, synthetic_data,
    };
    let mut acc = CalibrationAcc {
        trials: 1,
        ..CalibrationAcc::default()
    };
    let seed = trial::seed(d);
    let noise = Noise {
        reading_std: trial::uniform(d, 2e-6, 2e-5),
        angle_std: trial::uniform(d, 2e-5, 2e-4),
    };
    // The trial's inputs as values: nothing but this crate's trial draws the wrist.
    let inputs = Repro::Inputs(format!(
        "# {} trial {index}: the wrist is nswrist_calib::perturbed_geometry(the base scenario's layout, TRIAL_JOINT_ERROR, TRIAL_OFFSET_ERROR, seed, 0),\n\
         # its data synthetic_data(truth, PoseBox::WORKSPACE, TRIAL_POSES, noise, seed, 1), fitted by calibrate from that layout;\n\
         # then robot-smc-miscalibrated with that truth as true_geometry, believing that layout and then the fitted geometry\n\
         seed = {seed}\nreading_std = {}\nangle_std = {}\n",
        Calibration::NAME, noise.reading_std, noise.angle_std
    ));
    let nominal = nominal.clone();
    let truth = match perturbed_geometry(&nominal, TRIAL_JOINT_ERROR, TRIAL_OFFSET_ERROR, seed, 0) {
        Ok(g) => g,
        Err(e) => {
            acc.failed_fits = 1;
            acc.first_failure
                .set_with(index, format!("perturbed geometry: {e}"), inputs);
            return acc;
        }
    };
    let data = synthetic_data(&truth, &PoseBox::WORKSPACE, TRIAL_POSES, noise, seed, 1);
    let mut fit = match calibrate(&nominal, &data, &CalibOptions::default()) {
        Ok(f) => f,
        Err(e) => {
            acc.failed_fits = 1;
            acc.first_failure
                .set_with(index, format!("fit failed: {e}"), inputs);
            return acc;
        }
    };
    if skip_fit {
        fit.parameters = parameters(&nominal).to_vec();
        fit.geometry = nominal.clone();
    }
    let true_p = parameters(&truth);
    let (mut worst_n, mut worst_abs) = (0.0f64, 0.0f64);
    for ((f, t), s) in fit
        .parameters
        .iter()
        .zip(&true_p)
        .zip(&fit.identifiability.std)
    {
        worst_abs = worst_abs.max((f - t).abs());
        worst_n = worst_n.max((f - t).abs() / s);
    }
    acc.max_normalized_error.push(worst_n);
    acc.max_abs_error.push(worst_abs);
    acc.rms_before.push(fit.rms_residual_nominal);
    acc.rms_after.push(fit.rms_residual);
    if !fit.identifiability.warnings.is_empty() {
        acc.warned = 1;
    }
    let id = &fit.identifiability;
    let std_per_sigma = id.std.iter().fold(0.0f64, |m, s| m.max(s / id.sigma));
    acc.std_per_sigma.push(std_per_sigma);
    if !id.unidentified.is_empty() {
        acc.above_default_max_std = 1;
    }
    if id.rank != nswrist_calib::PARAMETERS || !CALIBRATION_MAX_STD_PER_SIGMA.admits(std_per_sigma)
    {
        acc.unidentified = 1;
        let why = format!(
            "fit not identified: rank {} of {}, largest std {} residual standard deviations",
            id.rank,
            nswrist_calib::PARAMETERS,
            Sig(std_per_sigma)
        );
        acc.first_failure.set_with(index, why, inputs.clone());
    }
    let Ok(base) = Scenario::builtin("robot-smc-miscalibrated") else {
        return acc;
    };
    let mut closed = [f64::NAN; 2];
    let mut estimate = [f64::NAN; 2];
    let mut calibrated = base.clone();
    for (i, believed) in [nominal, fit.geometry.clone()].into_iter().enumerate() {
        let mut s = base.clone();
        s.name = Calibration::NAME.into();
        s.true_geometry = Some(truth.clone());
        s.geometry = Some(believed);
        calibrated.clone_from(&s);
        match Simulation::new(&s, nswrist_sim::Record::Summary) {
            Ok(sim) => {
                let run = sim.run().0;
                closed[i] = run
                    .final_state
                    .error
                    .iter()
                    .fold(0.0f64, |m, e| m.max(e.abs()));
                estimate[i] = run.metrics.max_estimate_error.unwrap_or(f64::NAN);
            }
            Err(e) => {
                let why = format!("closed loop refused: {e}");
                acc.first_failure.set_with(index, why, inputs.clone());
            }
        }
    }
    acc.closed_loop_before.push(closed[0]);
    acc.closed_loop_after.push(closed[1]);
    acc.estimate_error_before.push(estimate[0]);
    acc.estimate_error_after.push(estimate[1]);
    if closed[1] * 10.0 <= closed[0] {
        acc.ten_times_closer = 1;
    }
    let loop_ok = CALIBRATION_CLOSED_LOOP.admits(closed[1]);
    if !CALIBRATION_MAX_SIGMAS.admits(worst_n) || !loop_ok {
        let why = format!(
            "worst parameter {} std off ({} m); closed loop {} -> {} rad",
            Sig(worst_n),
            Sig(worst_abs),
            Sig(closed[0]),
            Sig(closed[1])
        );
        // A closed loop that misses reruns as a scenario: the fitted geometry believed.
        let note = format!(
            "the check requires the calibrated closed loop's final max |error| <= {CALIBRATION_CLOSED_LOOP} rad"
        );
        let repro = if loop_ok {
            None
        } else {
            scenario_repro(index, &calibrated, &why, &[note])
        };
        acc.first_failure
            .set_with(index, why, repro.unwrap_or(inputs));
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A calibration that returns the nominal layout it started from is thousands of its
    /// standard deviations from the truth and leaves the closed loop miscalibrated: the
    /// check fails; the fit passes it.
    #[test]
    fn a_skipped_fit_fails_calibration() {
        let cfg = Config::new(1, 1).unwrap();
        let bad = crate::checks::fails_under(Calibration::NAME, &cfg, crate::Sabotage::CalibrationSkipped);
        let worst = bad.figures["max_normalized_error"]["max"].as_f64().unwrap();
        assert!(worst > 100.0 * CALIBRATION_MAX_SIGMAS.0, "{worst}");
    }
}

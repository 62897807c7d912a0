//! `robot-loop`: the paper's law closing the loop through the sensorless FK on the robot
//! plant, with quantised, noisy limb readings.

use serde_json::json;

use nswrist_geometry::Sig;
use nswrist_sim::{EstimatorKind, PlantKind, SensorSpec};

use super::regulation::{
    RegulationAcc, SMC_BAND_FLOOR, draw_disturbance, draw_paper_start,
    paper_law_scenario, regulate, smc_params, stroke_ok,
};
use super::smc_theorem::DISTURBANCE_SHARE;
use crate::check::{AtMost, Check, Plot, power_line};
use crate::stats::Stat;
use crate::trial::{self, Stream};
use crate::{Config, Section, accumulator};

/// The margin the convergence band gets on top of the chain plant's for a loop closed
/// through an estimate, rad (the robot-loop, margins and faults checks).
pub const ESTIMATE_ERROR: AtMost = AtMost(1e-3);
/// The largest estimate error of the sensorless FK over a run, rad: 1.2e-5 rad seen at
/// 2000 samples (seeds 1, 2, 3, 2026) and 1.5e-5 rad at 10⁵ (seed 2026), from 1 µm
/// quantisation and 1e-7 m noise through cond(D⁻¹N) ≈ 10; within 10× of that.
pub const FK_ESTIMATE_ERROR: AtMost = AtMost(1e-4);
/// Limb-length quantisation of the sensor, m.
pub const QUANTIZATION: f64 = 1e-6;
/// Standard deviation of the limb reading noise, m.
pub const NOISE_STD: f64 = 1e-7;

/// The check.
#[derive(Clone, Copy, Debug)]
pub struct RobotLoop;

accumulator! {
    /// The runs, the estimate errors and the limb lengths.
    pub struct RobotAcc {
        /// The runs.
        pub run: RegulationAcc,
        /// Largest estimate error of each run, rad.
        pub estimate_error: Stat,
        /// Shortest limb length of each run, m.
        pub limb_min: Stat,
        /// Longest limb length of each run, m.
        pub limb_max: Stat,
        /// Runs whose limbs left the stroke.
        pub outside_stroke: u64,
    }
}

impl Check for RobotLoop {
    const NAME: &'static str = "robot-loop";
    type Acc = RobotAcc;

    fn trials(&self, cfg: &Config) -> u64 {
        (cfg.samples / 20).max(4)
    }

    /// A start drawn as for `smc-theorem` until the paper's law is feasible from it, run
    /// on the robot plant with magnus FK, 1 µm quantisation and 1e-7 m reading noise.
    fn trial(&self, cfg: &Config, index: u64, d: &mut Stream) -> RobotAcc {
        let p = smc_params(&cfg.base);
        let goal = cfg.base.goal.to_euler();
        let mut acc = RobotAcc {
            run: RegulationAcc::one(),
            ..RobotAcc::default()
        };
        // Draw until the start is feasible for the paper's law: every trial runs the loop.
        let Some((start, z)) = draw_paper_start(d, &p, &goal) else {
            acc.run.infeasible = 1;
            return acc;
        };
        let disturbance = draw_disturbance(d, DISTURBANCE_SHARE * p.k3.min(p.k4));
        let seed = trial::seed(d);
        let (mut s, mut criterion) = paper_law_scenario(cfg, Self::NAME, start, &p, z);
        s.plant = PlantKind::Robot;
        s.disturbance = disturbance;
        s.sensor = SensorSpec {
            fk: EstimatorKind::Magnus,
            quantization: QUANTIZATION,
            noise_std: NOISE_STD,
            seed,
            ..SensorSpec::default()
        };
        // The estimate error (≈1e-5 rad from 1 µm steps) adds to the ε-band.
        let margin = ESTIMATE_ERROR.0;
        criterion.alpha += margin;
        criterion.beta = criterion.beta.map(|b| b + margin);
        criterion.gamma += margin;
        s.convergence.tolerance += margin;
        if let Some((summary, _)) = regulate(&mut acc.run, index, &s, criterion, None) {
            let m = &summary.metrics;
            // A run without an estimate error must fail, so it counts as NaN.
            acc.estimate_error
                .push(m.max_estimate_error.unwrap_or(f64::NAN));
            if let Some([lo, hi]) = m.limb_length_range {
                acc.limb_min.push(lo);
                acc.limb_max.push(hi);
            }
            if !stroke_ok(&s, &summary) {
                acc.outside_stroke += 1;
            }
        }
        acc
    }

    fn judge(&self, a: &RobotAcc) -> Section {
        let r = &a.run;
        let mut fig = r.figures();
        fig["max_estimate_error"] = a.estimate_error.to_json();
        fig["limb_min"] = a.limb_min.to_json();
        fig["limb_max"] = a.limb_max.to_json();
        fig["outside_stroke"] = json!(a.outside_stroke);
        Section {
            name: Self::NAME,
            passed: r.all_converged()
                && a.outside_stroke == 0
                && FK_ESTIMATE_ERROR.admits_all(&a.estimate_error),
            judged: true,
            trials: r.trials,
            figures: fig,
            thresholds: vec![
                format!(
                    "robot plant, magnus FK, {} m quantisation, {} m noise; smc-theorem draws",
                    Sig(QUANTIZATION),
                    Sig(NOISE_STD)
                ),
                format!(
                    "100% of the feasible starts converge (final |errors| <= max({}, 2 epsilon) + {ESTIMATE_ERROR})",
                    Sig(SMC_BAND_FLOOR)
                ),
                format!("estimate error <= {FK_ESTIMATE_ERROR} rad; every limb inside its stroke"),
                format!("{}; runs: samples / 20", power_line(r.ran(), "runs")),
            ],
            ..Section::failure(&r.first_failure)
        }
    }

    fn plots(&self, a: &RobotAcc) -> Vec<Plot> {
        vec![a.run.convergence_plot("robot loop")]
    }
}

//! `multi-pass`: the multi-pass sliding-mode law (beyond the paper) from random starts
//! with |γ| up to 1, where the single pass of eq. 24 is often infeasible.

use nswrist_sim::ControllerSpec;

use super::regulation::{
    RegulationAcc, draw_disturbance, draw_start, multi_pass_params, regulate,
    smc_params, smc_scenario,
};
use super::smc_theorem::DISTURBANCE_SHARE;
use crate::check::{Check, Plot};
use crate::trial::Stream;
use crate::{Config, Sabotage, Section};

/// The shortest run of a multi-pass trial, s.
pub const MIN_DURATION: f64 = 30.0;

/// The check.
#[derive(Clone, Copy, Debug)]
pub struct MultiPass;

impl Check for MultiPass {
    type Acc = RegulationAcc;
    const NAME: &'static str = "multi-pass";

    fn trials(&self, cfg: &Config) -> u64 {
        cfg.samples.max(4)
    }

    /// A random start with |α|, |β| ≤ 0.95c, |γ| ≤ 1, a random disturbance below
    /// 0.8 min(k3, k4).
    fn trial(&self, cfg: &Config, index: u64, d: &mut Stream) -> RegulationAcc {
        let p = smc_params(&cfg.base);
        let start = draw_start(d, p.c.value(), 1.0);
        let disturbance = draw_disturbance(d, DISTURBANCE_SHARE * p.k3.min(p.k4));
        let mut acc = RegulationAcc::one();
        let params = multi_pass_params(&p);
        let mut law = ControllerSpec::MultiPassSmc(params);
        if cfg.sabotaged(Sabotage::OnePassOnly) {
            law = ControllerSpec::HierarchicalSmc(nswrist_control::SmcParams {
                z2_star: nswrist_control::Z2Star::Value(super::regulation::paper_z2(&p)),
                ..p
            });
        }
        let (mut s, criterion) = smc_scenario(cfg, Self::NAME, start, law, &p);
        s.disturbance = disturbance;
        s.duration = s.duration.max(MIN_DURATION);
        regulate(&mut acc, index, &s, criterion, None);
        acc
    }

    fn judge(&self, m: &RegulationAcc) -> Section {
        Section {
            name: Self::NAME,
            passed: m.ran() > 0 && m.converged == m.trials && m.left_workspace == 0,
            judged: true,
            trials: m.trials,
            figures: m.figures(),
            thresholds: vec![
                format!(
                    "starts |alpha|, |beta| <= 0.95c, |gamma| <= 1; disturbances below {DISTURBANCE_SHARE} min(k3, k4)"
                ),
                "100% converge within |alpha|, |beta| <= c".into(),
            ],
            ..Section::failure(&m.first_failure)
        }
    }

    fn plots(&self, m: &RegulationAcc) -> Vec<Plot> {
        vec![m.convergence_plot("multi-pass SMC")]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One pass of the paper's law where the starts (|γ| up to 1) need several: some
    /// starts are refused by eq. 24 or leave the bound, and the check fails; the passes
    /// converge from the same starts.
    #[test]
    fn one_pass_where_several_are_needed_fails_multi_pass() {
        let cfg = Config::new(8, 1).unwrap();
        let bad = crate::checks::fails_under(MultiPass::NAME, &cfg, crate::Sabotage::OnePassOnly);
        assert!(bad.first_failure.is_some());
    }
}

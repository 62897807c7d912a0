//! `discontinuous`: the discontinuous σ-process law (corrected eq. 20) from random
//! starts inside its domain: α and γ converge, β's residual is bounded.

use serde_json::json;

use nswrist_control::DiscontinuousParams;
use nswrist_geometry::Euler;
use nswrist_model::{ChainGoal, ChainState};
use nswrist_sim::{ControllerSpec, ConvergenceSpec, DisturbanceSpec};

use super::regulation::{
    Criterion, RegulationAcc, regulate, regulation_scenario,
};
use crate::check::{AtMost, Check, Plot};
use crate::ode::rk4_step;
use crate::stats::{Histogram, Stat};
use crate::trial::{self, Stream};
use crate::{Config, Section, accumulator};

/// The largest |β| the σ-process's nominal transient may reach, rad: starts that need
/// more are outside the law's domain (counted as infeasible).
pub const DISCONTINUOUS_MAX_BETA: f64 = 1.2;
/// The final |α| and |γ| errors every run must end below, rad.
pub const FINAL_ERROR: AtMost = AtMost(1e-3);
/// The bound on β's residual over the last [`RESIDUAL_WINDOW`] s, rad.
///
/// Once α has converged the σ-process is the linear loop of the corrected eq. 20,
/// ẇ2 = k(w2 − w3), ẇ3 = −K1 w2 − K2 w3 + d (w3 = sin β; the disturbance enters as
/// cos β·d ≤ d), whose gain from d to w3 is G(s) = (s − k)/((s − p1)(s − p2)). With the
/// default k = 0.5, p = (−1, −2): |G(jω)|² = (ω² + 0.25)/((2 − ω²)² + 9ω²), largest at
/// ω = 1.19 rad/s, 0.357 ([`residual_gain`]); so a sine of amplitude ≤ 0.2 leaves
/// |sin β| ≤ 0.0714, |β| ≤ 0.0714 rad once the transient (slowest pole e^(−t)) has died.
/// Measured largest residual (`validate`, discontinuous alone, seeds 1 / 2026): 0.0710 /
/// 0.0703 rad at 2000 samples, 0.07126 / 0.07129 rad at 10⁵. The bound is 1.4× that, a
/// margin for the nonlinear terms the linear loop leaves out.
pub const BETA_RESIDUAL: AtMost = AtMost(0.1);
/// The largest disturbance amplitude a trial draws, rad/s.
pub const DISTURBANCE_AMPLITUDE: f64 = 0.2;
/// The window of β's residual at the end of a run, s.
pub const RESIDUAL_WINDOW: f64 = 5.0;

/// The check.
#[derive(Clone, Copy, Debug)]
pub struct Discontinuous;

accumulator! {
    /// The runs and β's residual.
    pub struct DiscontinuousAcc {
        /// The runs.
        pub run: RegulationAcc,
        /// max |β| over the last 5 s, rad.
        pub beta_residual: Stat,
        /// Its histogram (0–0.2 rad).
        pub beta_histogram: Histogram = Histogram::new(0.0, 0.2, 40),
    }
}

/// max over t ≥ 0 of |z2d + w3(t)| for the nominal σ-process loop (no disturbance):
/// ẇ2 = k(w2 − w3), ẇ3 = −K1 w2 − K2 w3 (corrected eq. 20 with the pole-placement gains)
/// from w2 = e3/e1, w3 = e2, by RK4 over 20 / |p_slow| s.
pub fn sigma_transient_peak(p: &DiscontinuousParams, z2d: f64, e: &ChainState) -> f64 {
    if e.z1 == 0.0 {
        return f64::INFINITY;
    }
    let k = p.k;
    let k2 = k - (p.poles[0] + p.poles[1]);
    let k1 = -p.poles[0] * p.poles[1] / k - k2;
    let f = |_t: f64, w: &[f64; 2]| [k * (w[0] - w[1]), -k1 * w[0] - k2 * w[1]];
    let slow = p.poles[0].abs().min(p.poles[1].abs()).max(1e-3);
    let fast = p.poles[0].abs().max(p.poles[1].abs()).max(k);
    let h = 0.05 / fast;
    let steps = (20.0 / slow / h).ceil() as usize;
    let mut w = [e.z3 / e.z1, e.z2];
    let mut peak = (z2d + w[1]).abs();
    for _ in 0..steps {
        w = rk4_step(f, 0.0, &w, h);
        peak = peak.max((z2d + w[1]).abs());
    }
    peak
}

/// sup over ω in `frequencies` (rad/s) of |G(jω)|, the gain from a disturbance on β̇ to
/// w3 = sin β of the σ-process's linear (w2, w3) loop, G(s) = (s − k)/((s − p1)(s − p2)),
/// on a grid of 10⁵ points.
pub fn residual_gain(p: &DiscontinuousParams, frequencies: std::ops::RangeInclusive<f64>) -> f64 {
    let (lo, hi) = (*frequencies.start(), *frequencies.end());
    let n = 100_000;
    (0..=n)
        .map(|i| {
            let w = lo + (hi - lo) * i as f64 / n as f64;
            // |jω − a|² = ω² + a² for real a.
            let num = w * w + p.k * p.k;
            let den = (w * w + p.poles[0] * p.poles[0]) * (w * w + p.poles[1] * p.poles[1]);
            (num / den).sqrt()
        })
        .fold(0.0, f64::max)
}

impl Check for Discontinuous {
    type Acc = DiscontinuousAcc;
    const NAME: &'static str = "discontinuous";

    fn trials(&self, cfg: &Config) -> u64 {
        cfg.samples.max(4)
    }

    /// A random start with 0.05 ≤ |α| ≤ 0.95, |β| ≤ 0.95, |γ| ≤ 0.5 inside the law's
    /// domain ([`sigma_transient_peak`] below sin [`DISCONTINUOUS_MAX_BETA`]), a sine
    /// disturbance of amplitude ≤ 0.2 on v2.
    fn trial(&self, cfg: &Config, index: u64, d: &mut Stream) -> DiscontinuousAcc {
        let alpha = trial::uniform(d, 0.05, 0.95) * if trial::coin(d) { 1.0 } else { -1.0 };
        let start = [alpha, trial::symmetric(d, 0.95), trial::symmetric(d, 0.5)];
        let disturbance = DisturbanceSpec::Sine {
            amplitude: trial::uniform(d, 0.0, DISTURBANCE_AMPLITUDE),
            frequency: trial::uniform(d, 0.2, 3.0),
            phase: trial::uniform(d, 0.0, std::f64::consts::TAU),
        };
        let mut acc = DiscontinuousAcc {
            run: RegulationAcc::one(),
            ..DiscontinuousAcc::default()
        };
        let params = match &cfg.base.controller {
            ControllerSpec::Discontinuous(p) => *p,
            _ => DiscontinuousParams::default(),
        };
        // The σ-process's domain: its nominal transient must keep |β| ≤ 1.2 rad.
        let goal = cfg.base.goal.to_euler();
        let peak = ChainGoal::new(&goal).ok().and_then(|g| {
            let e = g.error(&ChainState::from_euler(&Euler::from_array(start)).ok()?);
            Some(sigma_transient_peak(&params, g.chain().z2, &e))
        });
        if peak.is_none_or(|p| p >= DISCONTINUOUS_MAX_BETA.sin()) {
            acc.run.infeasible = 1;
            return acc;
        }
        let mut s = regulation_scenario(cfg, Self::NAME, start, ControllerSpec::Discontinuous(params));
        s.disturbance = disturbance;
        s.workspace_bound = Some(nswrist_sim::DEFAULT_WORKSPACE_BOUND);
        s.convergence = ConvergenceSpec {
            stop: false,
            ..ConvergenceSpec::default()
        };
        let criterion = Criterion {
            alpha: FINAL_ERROR.0,
            beta: None,
            gamma: FINAL_ERROR.0,
        };
        let from = s.duration - RESIDUAL_WINDOW;
        if let Some((_, Some(r))) = regulate(&mut acc.run, index, &s, criterion, Some(from)) {
            acc.beta_residual.push(r);
            acc.beta_histogram.push(r);
        }
        acc
    }

    fn judge(&self, a: &DiscontinuousAcc) -> Section {
        let d = &a.run;
        let mut fig = d.figures();
        fig["beta_residual"] = a.beta_residual.to_json();
        fig["beta_residual_median"] = json!(a.beta_histogram.quantile(0.5));
        fig["beta_residual_p95"] = json!(a.beta_histogram.quantile(0.95));
        fig["beta_residual_histogram"] = json!(a.beta_histogram);
        Section {
            name: Self::NAME,
            passed: d.all_converged()
                && BETA_RESIDUAL.admits_all(&a.beta_residual),
            judged: true,
            trials: d.trials,
            figures: fig,
            thresholds: vec![
                format!(
                    "starts 0.05 <= |alpha| <= 0.95, |beta| <= 0.95, |gamma| <= 0.5 whose nominal transient keeps |beta| < {DISCONTINUOUS_MAX_BETA} (else infeasible); sine disturbance <= 0.2"
                ),
                format!("|alpha|, |gamma| end below {FINAL_ERROR} in 100% of the runs"),
                format!(
                    "beta's residual over the last {RESIDUAL_WINDOW} s is bounded (<= {BETA_RESIDUAL} rad); its distribution is reported"
                ),
            ],
            ..Section::failure(&d.first_failure)
        }
    }

    fn plots(&self, a: &DiscontinuousAcc) -> Vec<Plot> {
        vec![a.run.convergence_plot("discontinuous")]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bound's derivation: the loop's worst gain over the drawn frequencies (0.2 to 3
    /// rad/s) is 0.357 at the default gains, so the steady residual is at most
    /// asin(0.2 · 0.357) = 0.0714 rad, under the bound with a margin of 1.4; a run of the
    /// paper's frequency 1 rad/s has gain √1.25/√10 = 0.354.
    #[test]
    fn the_residual_bound_follows_from_the_loop_gain() {
        let p = DiscontinuousParams::default();
        assert_eq!((p.k, p.poles), (0.5, [-1.0, -2.0]));
        let g = residual_gain(&p, 0.2..=3.0);
        assert!((g - 0.356822).abs() < 1e-5, "{g}");
        assert!((residual_gain(&p, 1.0..=1.0) - (1.25f64 / 10.0).sqrt()).abs() < 1e-15);
        let steady = (DISTURBANCE_AMPLITUDE * g).asin();
        assert!(BETA_RESIDUAL.admits(1.35 * steady) && !BETA_RESIDUAL.admits(1.45 * steady));
    }
}

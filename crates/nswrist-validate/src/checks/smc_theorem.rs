//! `smc-theorem`: the paper's sliding-mode law (the Theorem, eq. 24) from random starts
//! under bounded disturbances, and the (α, γ) start map at β = 0.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use nswrist_control::{auto_z2_star, check_single_pass};
use nswrist_geometry::{Euler, Sig};
use nswrist_sim::DisturbanceSpec;

use super::regulation::{
    RegulationAcc, SMC_BAND_FLOOR, draw_disturbance, draw_start, paper_z2,
    paper_z2_for, paper_law_scenario, regulate, share, smc_params,
};
use crate::check::{AtMost, CellValue, Check, Figure, Plot, angles};
use crate::stats::{FirstFailure, Stat};
use crate::trial::Stream;
use crate::{Config, Fault, Section, accumulator};

/// The share of min(k3, k4) the drawn disturbances stay below.
pub const DISTURBANCE_SHARE: f64 = 0.8;

/// The largest |γ| of a random start, rad (α and β are drawn within 0.95c).
pub const START_GAMMA: f64 = 0.5;

/// How far, in standard deviations, the count of starts where eq. 24 is feasible may lie
/// from its expectation under the draw.
///
/// Given each start's α0 (β0 does not enter eq. 24), γ0 is uniform on
/// [−[`START_GAMMA`], [`START_GAMMA`]], so start i is feasible with the probability p_i of
/// [`feasible_probability`] (an interval of γ0 per sign of z2*), independently of the
/// others: the count has mean Σp_i and variance Σp_i(1 − p_i). With the paper's gains
/// (c = 1, |z2*| = 0.2, goal home) p(α0) = 0.4(1 + |α0|), so the expected share is
/// 0.4 · (1 + 0.95/2) = 0.59, and σ ≤ 0.011 of the share at 2000 starts, ≤ 1.6e-3 at 10⁵.
/// Measured (`validate`, smc-theorem alone, seeds 1 / 2026): feasible shares 0.6005 /
/// 0.5900 against expectations 0.5939 / 0.5900 at 2000 starts (+0.61σ / +0.0001σ), 0.58941 /
/// 0.58880 against 0.59006 / 0.58949 at 10⁵ (−0.43σ / −0.46σ). The bound is 5σ: a correct
/// run fails it with probability 6e-7, and a rule that moves the feasible share by 5σ
/// (0.055 at 2000 starts, 8e-3 at 10⁵) fails it.
pub const FEASIBLE_SHARE_SIGMAS: AtMost = AtMost(5.0);

/// The figure of the start map.
pub const MAP_FIGURE: Figure = Figure {
    file: "start-map.svg",
    title: "Paper's law (|z2*| = 0.2), beta(0) = 0, d = 0.2 sin t. Grey: eq. 24 infeasible; red: failed; colour: time to converge (purple 0 s, green 6 s, yellow >= 12 s)",
    x_label: "alpha(0) [rad]",
    y_label: "gamma(0) [rad]",
};

/// The check: trials `0..samples` are random starts, the next `map_side²` the cells of
/// the start map.
#[derive(Clone, Copy, Debug)]
pub struct SmcTheorem;

/// One cell of the (α, γ) start map at β = 0 for the paper's law.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapCell {
    /// Start α, rad.
    pub alpha: f64,
    /// Start γ, rad.
    pub gamma: f64,
    /// Whether some sign of z2* satisfies eq. 24.
    pub feasible: bool,
    /// Whether the run converged within the bounds.
    pub converged: bool,
    /// Time to the 0.01 rad band, s.
    pub time: Option<f64>,
}

accumulator! {
    /// The random runs and the start map.
    pub struct SmcAcc {
        /// The random runs.
        pub run: RegulationAcc,
        /// Starts feasible for the automatic z2*.
        pub feasible_auto: u64,
        /// Random starts where eq. 24 computed in this check ([`single_pass_stays_inside`])
        /// and `check_single_pass` disagree, over both signs of z2*.
        pub feasibility_disagreements: u64,
        /// Each random start's probability of being feasible given its α0
        /// ([`feasible_probability`]).
        pub feasible_probability: Stat,
        /// Each random start's p(1 − p), the variance of its feasibility.
        pub feasible_variance: Stat,
        /// Cells per side of the map.
        pub map_side: Option<u64>,
        /// The map cells run so far, by cell index (row-major, γ the slow index).
        pub map: BTreeMap<u64, MapCell>,
    }
}

fn map_side(cfg: &Config) -> u64 {
    cfg.map_side.max(2) as u64
}

impl Check for SmcTheorem {
    type Acc = SmcAcc;
    const NAME: &'static str = "smc-theorem";

    fn trials(&self, cfg: &Config) -> u64 {
        cfg.samples + map_side(cfg).pow(2)
    }

    fn trial(&self, cfg: &Config, index: u64, d: &mut Stream) -> SmcAcc {
        if index < cfg.samples {
            random_start(cfg, index, d)
        } else {
            let side = map_side(cfg);
            let cell = index - cfg.samples;
            let mut acc = SmcAcc {
                map_side: Some(side),
                ..SmcAcc::default()
            };
            let (c, failure) = map_cell(cfg, side, cell, index);
            acc.map.insert(cell, c);
            // A failed cell is a failing trial of the check, after the random starts.
            acc.run.first_failure = failure;
            acc
        }
    }

    fn judge(&self, a: &SmcAcc) -> Section {
        let s = &a.run;
        let cells: Vec<&MapCell> = a.map.values().collect();
        let mut fig = s.figures();
        fig["feasible_share_paper_z2"] = serde_json::json!(share(s.ran(), s.trials));
        fig["feasible_share_auto_z2"] = serde_json::json!(share(a.feasible_auto, s.trials));
        fig["map_cells"] = serde_json::json!(cells.len());
        fig["map_feasible_share"] = serde_json::json!(share(
            cells.iter().filter(|c| c.feasible).count() as u64,
            cells.len() as u64
        ));
        fig["map_converged"] = serde_json::json!(cells.iter().filter(|c| c.converged).count());
        let map_ok = cells.iter().all(|c| !c.feasible || c.converged);
        let sigmas = feasible_deviation_sigmas(a);
        fig["feasibility_disagreements"] = serde_json::json!(a.feasibility_disagreements);
        fig["expected_feasible_share"] = serde_json::json!(
            a.feasible_probability.sum.value() / a.feasible_probability.count.max(1) as f64
        );
        fig["feasible_deviation_sigmas"] = serde_json::json!(sigmas);
        Section {
            name: Self::NAME,
            passed: s.all_converged()
                && s.left_workspace == 0
                && map_ok
                && a.feasibility_disagreements == 0
                && a.feasible_probability.count == s.trials
                && FEASIBLE_SHARE_SIGMAS.admits(sigmas.abs()),
            judged: true,
            trials: s.trials,
            figures: fig,
            thresholds: vec![
                format!(
                    "starts |alpha|, |beta| <= 0.95c, |gamma| <= 0.5; disturbances below {DISTURBANCE_SHARE} min(k3, k4)"
                ),
                format!(
                    "100% of the starts where eq. 24 is feasible converge (final |errors| <= max({}, 2 epsilon)), and every feasible cell of the start map",
                    Sig(SMC_BAND_FLOOR)
                ),
                "|alpha|, |beta| <= c throughout".into(),
                "eq. 24 recomputed from the Euler angles (alpha ends at alpha_d + e1(0) - e3(0)/z2*; |alpha|, |beta| <= c on the way) agrees with check_single_pass for both signs of z2* at every random start".into(),
                format!(
                    "the feasible starts' count within {FEASIBLE_SHARE_SIGMAS} standard deviations of its expectation under the draw (sum of each start's probability given its alpha)"
                ),
            ],
            ..Section::failure(&s.first_failure)
        }
    }

    fn plots(&self, a: &SmcAcc) -> Vec<Plot> {
        let side = a.map_side.unwrap_or(2).max(2);
        let (amax, gmax) = a.map.values().fold((1e-9f64, 1e-9f64), |(x, y), c| {
            (x.max(c.alpha.abs()), y.max(c.gamma.abs()))
        });
        vec![
            a.run.convergence_plot("hierarchical SMC (smc-theorem)"),
            Plot::Grid {
                figure: MAP_FIGURE,
                dx: 2.0 * amax / (side - 1) as f64,
                dy: 2.0 * gmax / (side - 1) as f64,
                cells: a
                    .map
                    .values()
                    .map(|c| {
                        let v = match (c.feasible, c.converged) {
                            (false, _) => CellValue::Infeasible,
                            (true, false) => CellValue::Failed,
                            (true, true) => CellValue::Value(c.time.unwrap_or(20.0)),
                        };
                        (c.alpha, c.gamma, v)
                    })
                    .collect(),
            },
        ]
    }
}

/// The paper's law (|z2*| of the base scenario, the feasible sign) from a random start
/// with |α|, |β| ≤ 0.95c, |γ| ≤ 0.5 under a random disturbance below 0.8 min(k3, k4).
fn random_start(cfg: &Config, index: u64, d: &mut Stream) -> SmcAcc {
    let p = smc_params(&cfg.base);
    let start = draw_start(d, p.c.value(), START_GAMMA);
    let disturbance = draw_disturbance(d, DISTURBANCE_SHARE * p.k3.min(p.k4));
    let goal = cfg.base.goal.to_euler();
    let mut acc = SmcAcc {
        run: RegulationAcc::one(),
        ..SmcAcc::default()
    };
    let q0 = Euler::from_array(start);
    if auto_z2_star(&p, &goal, &q0).is_ok() {
        acc.feasible_auto = 1;
    }
    // eq. 24 by this check's own formula against the code under test, for both signs.
    let magnitude = paper_z2(&p);
    for z in [magnitude, -magnitude] {
        let ours = single_pass_stays_inside(p.c.value(), z, goal.to_array(), start);
        let tested = check_single_pass(p.c, z, &goal, &q0).is_ok();
        if ours != tested {
            acc.feasibility_disagreements += 1;
            acc.run.first_failure.set(
                index,
                format!(
                    "eq. 24 from {} to {} with z2* = {}: this check says {}, check_single_pass {}",
                    angles(start),
                    angles(goal.to_array()),
                    Sig(z),
                    if ours { "feasible" } else { "infeasible" },
                    if tested { "feasible" } else { "infeasible" }
                ),
            );
        }
    }
    let prob = feasible_probability(p.c.value(), magnitude, goal.to_array(), start[0], START_GAMMA);
    acc.feasible_probability.push(prob);
    acc.feasible_variance.push(prob * (1.0 - prob));
    let Some(mut z) = paper_z2_for(&p, &goal, &q0) else {
        acc.run.infeasible = 1;
        return acc;
    };
    if cfg.fault == Some(Fault::WrongZ2Sign) {
        z = -z;
    }
    let (mut s, criterion) = paper_law_scenario(cfg, SmcTheorem::NAME, start, &p, z);
    s.disturbance = disturbance;
    regulate(&mut acc.run, index, &s, criterion, None);
    acc
}

/// Cell `index` of a `side`×`side` map over α ∈ [−0.95c, 0.95c], γ ∈ [−1, 1], β = 0,
/// with the paper's law and d(t) = 0.2 sin t, run as trial `trial` of the check: the cell
/// and, if its run failed, that failure.
pub fn map_cell(cfg: &Config, side: u64, index: u64, trial: u64) -> (MapCell, FirstFailure) {
    let p = smc_params(&cfg.base);
    let lerp = |i: u64, a: f64| -a + 2.0 * a * i as f64 / (side - 1) as f64;
    let alpha = lerp(index % side, 0.95 * p.c.value());
    let gamma = lerp(index / side, 1.0);
    let goal = cfg.base.goal.to_euler();
    let q0 = Euler::new(alpha, 0.0, gamma);
    let Some(z) = paper_z2_for(&p, &goal, &q0) else {
        let cell = MapCell {
            alpha,
            gamma,
            feasible: false,
            converged: false,
            time: None,
        };
        return (cell, FirstFailure::default());
    };
    let (mut s, criterion) = paper_law_scenario(cfg, SmcTheorem::NAME, [alpha, 0.0, gamma], &p, z);
    s.disturbance = DisturbanceSpec::Sine {
        amplitude: 0.2,
        frequency: 1.0,
        phase: 0.0,
    };
    let mut acc = RegulationAcc::default();
    regulate(&mut acc, trial, &s, criterion, None);
    let cell = MapCell {
        alpha,
        gamma,
        feasible: true,
        converged: acc.converged == 1,
        time: (acc.time_to_converge.count == 1).then_some(acc.time_to_converge.min),
    };
    (cell, acc.first_failure)
}

/// How many standard deviations the count of feasible random starts lies from its
/// expectation Σp_i ([`FEASIBLE_SHARE_SIGMAS`]): 0 when both agree to 1e-9 with no
/// variance (every p_i 0 or 1), infinite when they do not.
fn feasible_deviation_sigmas(a: &SmcAcc) -> f64 {
    let deviation = a.run.ran() as f64 - a.feasible_probability.sum.value();
    let sd = a.feasible_variance.sum.value().sqrt();
    if deviation.abs() <= 1e-9 {
        0.0
    } else {
        deviation / sd
    }
}

/// Whether the Theorem's single pass with z2* = `z2` keeps |α|, |β| ≤ `c` from `start`
/// to `goal` (Euler angles, rad): eq. 24 written from the stages, apart from
/// `check_single_pass`.
///
/// S1 (u1 = 0) turns β alone, monotonically, to sin β1 = sin β_d + z2*; S2 holds β1 while
/// α moves monotonically and γ follows γ = γ0 + sin β1 (α − α0) (eq. 16, γ̇ = sin β α̇),
/// until the error e3 = γ − γ_d − sin β_d (α − α_d) vanishes, at
/// α_end = α0 − (γ0 − γ_d − sin β_d (α0 − α_d)) / z2*, which is eq. 24's
/// α_d + e1(0) − e3(0)/z2*; S3 turns β back to β_d, S4 takes α to α_d. Every stage is
/// monotone, so the motion stays inside iff the start, the goal, β1 and α_end do; the law
/// also needs 0 < |z2*| ≤ sin c.
pub fn single_pass_stays_inside(c: f64, z2: f64, goal: [f64; 3], start: [f64; 3]) -> bool {
    let inside = |x: f64| x.abs() <= c;
    let [alpha_d, beta_d, gamma_d] = goal;
    let [alpha0, beta0, gamma0] = start;
    let law_valid = z2 != 0.0 && z2.abs() <= c.sin();
    if !law_valid || ![alpha0, beta0, alpha_d, beta_d].into_iter().all(inside) {
        return false;
    }
    let sin_beta1 = beta_d.sin() + z2;
    if sin_beta1.abs() > 1.0 || !inside(sin_beta1.asin()) {
        return false;
    }
    let e3 = gamma0 - gamma_d - beta_d.sin() * (alpha0 - alpha_d);
    inside(alpha0 - e3 / z2)
}

/// The probability that eq. 24 is feasible for one sign of ±`z2` ([`paper_z2_for`]) from
/// a start with α = `alpha0` and γ uniform on [−`gamma`, `gamma`] (β inside the bound does
/// not enter), to `goal`, under the bound `c`.
///
/// For one sign s, α_end = α0 − e3/s ∈ [−c, c] holds for e3 between s(α0 − c) and
/// s(α0 + c), and e3 = γ0 − γ_d − sin β_d (α0 − α_d) is γ0 shifted: an interval of γ0
/// (empty unless |sin β_d + s| ≤ sin c). The probability is the length of the union of the
/// two signs' intervals within [−γ, γ] over 2γ.
pub fn feasible_probability(c: f64, z2: f64, goal: [f64; 3], alpha0: f64, gamma: f64) -> f64 {
    let [alpha_d, beta_d, gamma_d] = goal;
    let z = z2.abs();
    if !(z > 0.0 && z <= c.sin() && alpha_d.abs() <= c && beta_d.abs() <= c && alpha0.abs() <= c)
        || gamma <= 0.0
    {
        return 0.0;
    }
    let shift = gamma_d + beta_d.sin() * (alpha0 - alpha_d);
    let interval = |s: f64| -> Option<(f64, f64)> {
        if (beta_d.sin() + s).abs() > c.sin() {
            return None;
        }
        let (a, b) = (s * (alpha0 - c), s * (alpha0 + c));
        let (lo, hi) = ((shift + a.min(b)).max(-gamma), (shift + a.max(b)).min(gamma));
        (hi > lo).then_some((lo, hi))
    };
    let length = |i: Option<(f64, f64)>| i.map_or(0.0, |(lo, hi)| hi - lo);
    let (plus, minus) = (interval(z), interval(-z));
    let overlap = match (plus, minus) {
        (Some((a0, a1)), Some((b0, b1))) => (a1.min(b1) - a0.max(b0)).max(0.0),
        _ => 0.0,
    };
    ((length(plus) + length(minus) - overlap) / (2.0 * gamma)).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The errata's example (start (0, 0, 0.9), c = 1) has no single pass; the paper's
    /// start (1, 0.5, 0.1) has one with z2* = +0.2 (α ends at 1 − 0.1/0.2 = 0.5) and not
    /// with −0.2 (α would end at 1.5); a goal off home shifts e3 by sin β_d (α0 − α_d).
    #[test]
    fn the_stage_formula_matches_hand_values_and_check_single_pass() {
        assert!(!single_pass_stays_inside(1.0, 0.2, [0.0; 3], [0.0, 0.0, 0.9]));
        assert!(!single_pass_stays_inside(1.0, -0.2, [0.0; 3], [0.0, 0.0, 0.9]));
        assert!(single_pass_stays_inside(1.0, 0.2, [0.0; 3], [1.0, 0.5, 0.1]));
        assert!(!single_pass_stays_inside(1.0, -0.2, [0.0; 3], [1.0, 0.5, 0.1]));
        // Goal (0.3, 0.5, 0): e3 = 0.1 − sin 0.5 · 0.7 = −0.2356; with z2* = −0.2 α ends
        // at 1 − 1.178 = −0.178, inside; β1 = asin(sin 0.5 − 0.2) = 0.284, inside.
        assert!(single_pass_stays_inside(1.0, -0.2, [0.3, 0.5, 0.0], [1.0, 0.5, 0.1]));
        // With z2* = +0.2, sin β1 = 0.679 (β1 = 0.747 < 1) but α ends at 2.18: outside.
        assert!(!single_pass_stays_inside(1.0, 0.2, [0.3, 0.5, 0.0], [1.0, 0.5, 0.1]));
        // β1 beyond c: sin 0.9 + 0.2 = 0.983 > sin 1.
        assert!(!single_pass_stays_inside(1.0, 0.2, [0.0, 0.9, 0.0], [0.0, 0.9, 0.0]));
        let c = nswrist_geometry::WorkspaceBound::PAPER;
        let mut rng = crate::trial::stream(3, 2, 0);
        for _ in 0..2000 {
            let start = draw_start(&mut rng, 1.0, 1.0);
            let goal = draw_start(&mut rng, 1.0, 1.0);
            for z in [0.2, -0.2, 0.7, -0.05] {
                let tested = check_single_pass(c, z, &Euler::from_array(goal), &Euler::from_array(start));
                assert_eq!(single_pass_stays_inside(1.0, z, goal, start), tested.is_ok(), "{start:?} {goal:?} {z}");
            }
        }
    }

    /// Home goal, c = 1, |z2*| = 0.2, |γ0| ≤ 0.5: each sign's interval of γ0 is 0.4 wide
    /// and they overlap by 0.4(1 − |α0|), so p(α0) = 0.4(1 + |α0|); and a Monte Carlo over
    /// γ0 of the stage formula agrees with the probability off home too.
    #[test]
    fn the_feasible_probability_is_the_share_of_gamma_that_passes() {
        for a in [-0.95, -0.3, 0.0, 0.6, 0.95] {
            let p = feasible_probability(1.0, 0.2, [0.0; 3], a, 0.5);
            assert!((p - 0.4 * (1.0 + f64::abs(a))).abs() < 1e-15, "{a}: {p}");
        }
        let goal = [0.3, -0.4, 0.2];
        let mut rng = crate::trial::stream(4, 2, 0);
        for a in [-0.9, -0.2, 0.5] {
            let n = 40_000;
            let hits = (0..n)
                .filter(|_| {
                    let g = crate::trial::symmetric(&mut rng, 0.5);
                    [0.2, -0.2].iter().any(|&z| single_pass_stays_inside(1.0, z, goal, [a, 0.1, g]))
                })
                .count();
            let p = feasible_probability(1.0, 0.2, goal, a, 0.5);
            let sd = (p * (1.0 - p) / n as f64).sqrt();
            assert!((hits as f64 / n as f64 - p).abs() <= 5.0 * sd, "{a}: {hits} of {n}, p {p}");
            assert!(p > 0.0 && p < 1.0, "{p}");
        }
    }

    /// One disagreement fails the section; a feasible count 5σ or more from its
    /// expectation is read as such.
    #[test]
    fn the_judge_reads_the_feasible_share_and_the_disagreements() {
        use crate::stats::Merge;
        let cfg = Config::new(6, 1).unwrap();
        let mut acc = SmcAcc::default();
        for i in 0..6 {
            let mut rng = crate::trial::stream(1, 2, i);
            acc.merge(&random_start(&cfg, i, &mut rng));
        }
        assert_eq!((acc.feasibility_disagreements, acc.feasible_probability.count), (0, 6));
        let section = SmcTheorem.judge(&acc);
        assert!(section.passed, "{:?}", section.figures);
        let mut wrong = acc.clone();
        wrong.feasibility_disagreements = 1;
        assert!(!SmcTheorem.judge(&wrong).passed);
        // 1000 starts of p = 0.59: σ = 15.55; 590 feasible is on the mark, 668 is 5.02σ off.
        let mut many = SmcAcc::default();
        for _ in 0..1000 {
            many.feasible_probability.push(0.59);
            many.feasible_variance.push(0.59 * 0.41);
        }
        many.run.trials = 1000;
        many.run.infeasible = 410;
        assert_eq!(feasible_deviation_sigmas(&many), 0.0);
        many.run.infeasible = 1000 - 668;
        let off = feasible_deviation_sigmas(&many);
        assert!((off - 78.0 / 15.554).abs() < 1e-3 && !FEASIBLE_SHARE_SIGMAS.admits(off), "{off}");
        many.run.infeasible = 1000 - 512;
        assert!(!FEASIBLE_SHARE_SIGMAS.admits(feasible_deviation_sigmas(&many).abs()));
    }
}

//! `planning`: the objectives of the planner (beyond the paper) compared on random start
//! and goal pairs by [`nswrist_plan::planning_trial`], which replays every plan through the
//! Euler kinematics (eq. 16) by an independent RK4 and resamples every limit densely.

use serde_json::json;

use nswrist_geometry::{Euler, Sig};
use nswrist_plan::{LIMIT_TOLERANCE, PlanLimits, PlanningOutcome, planning_trial};

use super::regulation::share;
use crate::check::{AtMost, Check, angles, power_line};
use crate::stats::{FirstFailure, Repro, Stat, comment};
use crate::trial::{self, Stream};
use crate::{Config, Sabotage, Section, accumulator};

/// energy / feasible energy of the energy plan at the feasible plan's duration.
pub const ENERGY_RATIO: AtMost = AtMost(1.0);

/// time plan's duration / the feasible plan's shortest duration T* under the same limits.
pub const TIME_OVER_SHORTEST: AtMost = AtMost(1.0);

/// Worst replay error of the energy and the time plan, rad.
pub const REPLAY_ERROR: AtMost = AtMost(1e-9);

/// Worst limit ratio of the three plans on the dense resampling
/// ([`nswrist_plan::limit_ratio`]): 1 plus the rounding slack of a limit met with equality.
pub const LIMIT_RATIO: AtMost = AtMost(1.0 + LIMIT_TOLERANCE);

/// The stretch of the odd trials: their feasible and energy plans run in 1.5 T*, the even
/// ones in T* itself.
pub const STRETCH: f64 = 1.5;

/// Trials in quick mode: three pairs at each stretch.
const QUICK_TRIALS: u64 = 6;

/// The most pairs of `planning` and of `tracking`, reached at 20 000 samples: a pair costs
/// three planner searches (about 0.1 s of one core for `planning`), so 10⁵ samples' share
/// of 5000 would take most of the run. 1000 pairs that all pass reveal a failure rate of
/// 0.3% per pair with probability 95% ([`crate::check::detectable_rate`]).
pub const MAX_PAIRS: u64 = 1000;

/// The check.
#[derive(Clone, Copy, Debug)]
pub struct Planning;

accumulator! {
    /// `planning`: the three objectives on random pairs, each plan replayed and resampled.
    pub struct PlanningAcc {
        /// Pairs drawn.
        pub trials: u64,
        /// Pairs that `planning_trial` solved (every objective gave a plan).
        pub solved: u64,
        /// Pairs that met every judgement.
        pub passed: u64,
        /// Energy plans within [`ENERGY_RATIO`] of the feasible plan's energy.
        pub energy_not_above_feasible: u64,
        /// Time plans within [`TIME_OVER_SHORTEST`] of T*.
        pub time_not_above_shortest: u64,
        /// Time plans shorter than their own lower bound (an inconsistency).
        pub time_below_lower_bound: u64,
        /// Pairs whose energy and time plans both replay within [`REPLAY_ERROR`].
        pub replays_within: u64,
        /// Pairs whose three plans keep every limit within [`LIMIT_RATIO`].
        pub limits_within: u64,
        /// energy / feasible energy, every pair.
        pub energy_ratio: Stat,
        /// energy / feasible energy, pairs planned in T*.
        pub energy_ratio_at_shortest: Stat,
        /// energy / feasible energy, pairs planned in [`STRETCH`] · T*.
        pub energy_ratio_stretched: Stat,
        /// time plan's duration / its lower bound.
        pub time_ratio_to_lower_bound: Stat,
        /// time plan's duration / T*.
        pub time_over_shortest: Stat,
        /// T*, s.
        pub shortest: Stat,
        /// Worst replay error of the pair's energy and time plans, rad.
        pub replay_error: Stat,
        /// Worst limit ratio of the pair's three plans.
        pub limit_ratio: Stat,
        /// Optimiser iterations of the energy plan.
        pub energy_iterations: Stat,
        /// Optimiser iterations of the time plan.
        pub time_iterations: Stat,
        /// The first failing trial.
        pub first_failure: FirstFailure,
    }
}

/// Trials: samples / 20 (100 at 2000 samples), at least [`QUICK_TRIALS`] and at most
/// [`MAX_PAIRS`] (reached at 20 000 samples); [`QUICK_TRIALS`] in quick mode. A pair
/// solves three plans (tens of ms each in release), so this keeps the check to seconds at
/// the default count and to about two minutes at 10⁵ samples, while the power stated in
/// the section ([`power_line`]) grows from 3% to 0.3% per pair.
fn pairs(cfg: &Config) -> u64 {
    if cfg.quick {
        QUICK_TRIALS
    } else {
        (cfg.samples / 20).clamp(QUICK_TRIALS, MAX_PAIRS)
    }
}

/// The stretch of trial `index`: T* for even trials, [`STRETCH`] · T* for odd ones.
fn stretch_of(index: u64) -> f64 {
    if index % 2 == 0 { 1.0 } else { STRETCH }
}

/// `template` with each `{}` replaced by the next of `values` (six significant digits).
fn fill(template: &str, values: &[f64]) -> String {
    let mut parts = template.split("{}");
    let mut out = parts.next().unwrap_or_default().to_string();
    for (part, v) in parts.zip(values) {
        out.push_str(&Sig(*v).to_string());
        out.push_str(part);
    }
    out
}

/// Fold one outcome: which judgements it meets, and why it fails if it does.
fn fold(acc: &mut PlanningAcc, index: u64, pair: ([f64; 3], [f64; 3]), o: &PlanningOutcome) {
    acc.solved = 1;
    let stretch = stretch_of(index);
    acc.energy_ratio.push(o.energy_ratio);
    if stretch == 1.0 {
        acc.energy_ratio_at_shortest.push(o.energy_ratio);
    } else {
        acc.energy_ratio_stretched.push(o.energy_ratio);
    }
    let time_over = o.time_duration / o.feasible_shortest;
    acc.time_ratio_to_lower_bound.push(o.time_ratio);
    acc.time_over_shortest.push(time_over);
    acc.shortest.push(o.feasible_shortest);
    let replay = o.energy_replay.max(o.time_replay);
    acc.replay_error.push(replay);
    // NaN in any ratio must fail: `max` would drop it, so keep it explicitly.
    let ratios = [
        o.energy_limit_ratio,
        o.time_limit_ratio,
        o.feasible_limit_ratio,
    ];
    let limit = if ratios.iter().any(|r| r.is_nan()) {
        f64::NAN
    } else {
        ratios.iter().copied().fold(0.0f64, f64::max)
    };
    acc.limit_ratio.push(limit);
    acc.energy_iterations.push(o.iterations[0] as f64);
    acc.time_iterations.push(o.iterations[1] as f64);

    let energy_ok = ENERGY_RATIO.admits(o.energy_ratio) && o.energy <= o.feasible_energy;
    let time_ok = TIME_OVER_SHORTEST.admits(time_over) && o.time_duration <= o.feasible_shortest;
    let above_bound = o.time_duration >= o.lower_bound;
    let replay_ok = REPLAY_ERROR.admits(o.energy_replay) && REPLAY_ERROR.admits(o.time_replay);
    let limits_ok = ratios.iter().all(|r| LIMIT_RATIO.admits(*r));
    acc.energy_not_above_feasible = u64::from(energy_ok);
    acc.time_not_above_shortest = u64::from(time_ok);
    acc.time_below_lower_bound = u64::from(!above_bound);
    acc.replays_within = u64::from(replay_ok);
    acc.limits_within = u64::from(limits_ok);
    if energy_ok && time_ok && above_bound && replay_ok && limits_ok {
        acc.passed = 1;
        return;
    }
    // Each judgement, and what its failure says: a template whose `{}` take the values.
    let judgements: [(bool, &str, &[f64]); 5] = [
        (
            energy_ok,
            "energy {} above the feasible plan's {} (ratio {})",
            &[o.energy, o.feasible_energy, o.energy_ratio],
        ),
        (
            time_ok,
            "time plan {} s longer than T* = {} s",
            &[o.time_duration, o.feasible_shortest],
        ),
        (
            above_bound,
            "time plan {} s below its lower bound {} s",
            &[o.time_duration, o.lower_bound],
        ),
        (
            replay_ok,
            "replay error {} rad (energy), {} rad (time)",
            &[o.energy_replay, o.time_replay],
        ),
        (limits_ok, "limit ratio {} (energy), {} (time), {} (feasible)", &ratios),
    ];
    let why: Vec<String> = judgements
        .iter()
        .filter(|(ok, _, _)| !ok)
        .map(|(_, template, values)| fill(template, values))
        .collect();
    let why = format!(
        "{} -> {} at {stretch} T*: {}",
        angles(pair.0),
        angles(pair.1),
        why.join("; ")
    );
    let inputs = planning_inputs(index, pair, Some(o.duration), &why);
    acc.first_failure.set_with(index, why, inputs);
}

/// The `nswrist plan` invocation from `from` to `to` with the `objective`, in `time` s if
/// given, with a flag for each of `limits` that is not the command's default.
pub fn plan_command(
    from: [f64; 3],
    to: [f64; 3],
    objective: &str,
    time: Option<f64>,
    limits: &PlanLimits,
) -> String {
    let q = |v: [f64; 3]| format!("{},{},{}", v[0], v[1], v[2]);
    let mut cmd = format!(
        "nswrist plan --from={} --to={} --objective {objective}",
        q(from),
        q(to)
    );
    if let Some(t) = time {
        cmd.push_str(&format!(" --time {t}"));
    }
    let d = PlanLimits::default();
    for (flag, value, default) in [
        ("c", limits.c, d.c),
        ("v1-max", limits.v1_max, d.v1_max),
        ("v2-max", limits.v2_max, d.v2_max),
        ("a1-max", limits.a1_max, d.a1_max),
        ("a2-max", limits.a2_max, d.a2_max),
        ("margin", limits.margin, d.margin),
    ] {
        if value != default {
            cmd.push_str(&format!(" --{flag} {value}"));
        }
    }
    cmd
}

/// The `nswrist plan` runs of a failed pair: the three objectives under the default
/// limits, the feasible and energy plans in `duration` s when it is known.
fn planning_inputs(index: u64, pair: ([f64; 3], [f64; 3]), duration: Option<f64>, why: &str) -> Repro {
    let limits = PlanLimits::default();
    let mut text = format!(
        "{}# the three objectives of the pair (the check also replays each plan by RK4 and resamples its limits)\n",
        comment(&format!("{} trial {index}: {why}", Planning::NAME))
    );
    text.push_str(&plan_command(pair.0, pair.1, "time", None, &limits));
    text.push('\n');
    match duration {
        Some(t) => {
            for objective in ["feasible", "energy"] {
                text.push_str(&plan_command(pair.0, pair.1, objective, Some(t), &limits));
                text.push('\n');
            }
        }
        None => text.push_str("# the feasible and energy plans run in T* (even trials) or 1.5 T* (odd), T* being the shortest duration of the feasible plan\n"),
    }
    Repro::Inputs(text)
}

impl Check for Planning {
    type Acc = PlanningAcc;
    const NAME: &'static str = "planning";

    fn trials(&self, cfg: &Config) -> u64 {
        pairs(cfg)
    }

    fn trial(&self, cfg: &Config, index: u64, d: &mut Stream) -> PlanningAcc {
        let mut acc = PlanningAcc {
            trials: 1,
            ..PlanningAcc::default()
        };
        let draw = |d: &mut Stream| {
            [
                trial::symmetric(d, 0.95),
                trial::symmetric(d, 0.95),
                trial::symmetric(d, 1.0),
            ]
        };
        let (a, b) = (draw(d), draw(d));
        let stretch = stretch_of(index);
        match planning_trial(
            &Euler::from_array(a),
            &Euler::from_array(b),
            PlanLimits::default(),
            stretch,
        ) {
            Ok(mut o) => {
                if cfg.sabotaged(Sabotage::EnergyPlanOffConstraint) {
                    o.energy_replay += 1e-8;
                }
                fold(&mut acc, index, (a, b), &o);
            }
            Err(e) => {
                let why = format!(
                    "{} -> {} at {stretch} T*: not planned: {e}",
                    angles(a),
                    angles(b)
                );
                let inputs = planning_inputs(index, (a, b), None, &why);
                acc.first_failure.set_with(index, why, inputs);
            }
        }
        acc
    }

    fn judge(&self, p: &PlanningAcc) -> Section {
        let n = p.trials;
        Section {
            name: Self::NAME,
            passed: n > 0
                && p.solved == n
                && p.passed == n
                && p.energy_not_above_feasible == n
                && p.time_not_above_shortest == n
                && p.time_below_lower_bound == 0
                && p.replays_within == n
                && p.limits_within == n,
            judged: true,
            trials: n,
            figures: json!({
                "solved": p.solved,
                "passed": p.passed,
                "passed_share": share(p.passed, n),
                "energy_not_above_feasible": p.energy_not_above_feasible,
                "time_not_above_shortest": p.time_not_above_shortest,
                "time_below_lower_bound": p.time_below_lower_bound,
                "replays_within": p.replays_within,
                "replays_within_share": share(p.replays_within, n),
                "limits_within": p.limits_within,
                "energy_ratio": p.energy_ratio.to_json(),
                "energy_ratio_at_shortest": p.energy_ratio_at_shortest.to_json(),
                "energy_ratio_stretched": p.energy_ratio_stretched.to_json(),
                "time_ratio_to_lower_bound": p.time_ratio_to_lower_bound.to_json(),
                "time_over_shortest": p.time_over_shortest.to_json(),
                "shortest_time": p.shortest.to_json(),
                "replay_error": p.replay_error.to_json(),
                "limit_ratio": p.limit_ratio.to_json(),
                "energy_iterations": p.energy_iterations.to_json(),
                "time_iterations": p.time_iterations.to_json(),
            }),
            thresholds: vec![
                format!(
                    "start and goal |alpha|, |beta| <= 0.95, |gamma| <= 1; default limits; feasible and energy plans in T* (even trials) or {STRETCH} T* (odd)"
                ),
                format!(
                    "every energy plan's energy / the feasible plan's at its duration <= {ENERGY_RATIO}"
                ),
                format!(
                    "every time plan's duration / T* <= {TIME_OVER_SHORTEST}, and no shorter than its lower bound"
                ),
                format!(
                    "100% of the energy and time plans replay through eq. 16 (RK4 at twice the steps of nswrist plan) within {REPLAY_ERROR} rad"
                ),
                format!(
                    "every limit of the three plans on a dense resampling: ratio <= 1 + {}",
                    Sig(LIMIT_RATIO.0 - 1.0)
                ),
                format!(
                    "{}; pairs: samples / 20, at most {MAX_PAIRS}",
                    power_line(n, "pairs")
                ),
            ],
            ..Section::failure(&p.first_failure)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::Merge;

    /// An energy plan 1e-8 rad off eq. 16 (10× [`REPLAY_ERROR`]) fails the check, naming
    /// the replay error; the planner's own plan of the same pair passes. (One pair each:
    /// a pair is three planner searches.)
    #[test]
    fn a_plan_off_the_constraint_fails_planning() {
        let cfg = Config::new(1, 1).unwrap();
        let (id, _) = crate::checks::find(Planning::NAME).unwrap();
        let section = |cfg: &Config| {
            Planning.judge(&Planning.trial(cfg, 0, &mut crate::trial::stream(1, id, 0)))
        };
        let good = section(&cfg);
        assert!(good.passed, "{:?}", good.figures);
        let mut broken = cfg.clone();
        broken.sabotage = Some(crate::Sabotage::EnergyPlanOffConstraint);
        let bad = section(&broken);
        assert!(!bad.passed, "{:?}", bad.figures);
        assert!(bad.first_failure.unwrap().contains("replay error"));
    }

    /// Trials that failed at 10⁵ samples: with a time plan a few ulps longer than T*
    /// (printed as 6.64179 s, 8.74667 s and 7.55395 s both), and (seed 3, trial 700) with
    /// an energy plan whose replay at the CLI's step had 1.08e-9 rad of RK4 error.
    #[test]
    fn trials_that_failed_at_1e5_samples_pass() {
        let (id, _) = super::super::find(Planning::NAME).unwrap();
        for (seed, index) in [(1, 418), (2, 212), (3, 567), (3, 700)] {
            let cfg = Config::new(100_000, seed).unwrap();
            let acc = Planning.trial(&cfg, index, &mut trial::stream(seed, id, index));
            assert_eq!(acc.passed, 1, "seed {seed} trial {index}: {:?}", acc.first_failure);
        }
    }

    fn outcome() -> PlanningOutcome {
        PlanningOutcome {
            feasible_shortest: 2.0,
            duration: 2.0,
            feasible_energy: 1.0,
            energy: 0.8,
            energy_ratio: 0.8,
            time_duration: 1.5,
            lower_bound: 1.2,
            time_ratio: 1.25,
            energy_replay: 1e-12,
            time_replay: 1e-12,
            energy_limit_ratio: 1.0,
            time_limit_ratio: 1.0,
            feasible_limit_ratio: 0.9,
            iterations: [10, 20],
        }
    }

    fn judged(o: &PlanningOutcome) -> (bool, Option<String>) {
        let mut acc = PlanningAcc {
            trials: 1,
            ..PlanningAcc::default()
        };
        fold(&mut acc, 0, ([0.1, 0.2, 0.3], [0.0; 3]), o);
        let s = Planning.judge(&acc);
        assert_eq!(s.passed, o.passes(REPLAY_ERROR.0), "{o:?}");
        (s.passed, s.first_failure)
    }

    #[test]
    fn each_judgement_can_fail_the_section() {
        assert_eq!(judged(&outcome()), (true, None));
        let breaks: [fn(&mut PlanningOutcome); 6] = [
            |o| {
                o.energy = 1.0 + 1e-12;
                o.energy_ratio = o.energy;
            },
            |o| o.time_duration = 2.0 + 1e-12,
            |o| o.time_duration = 1.0,
            |o| o.time_replay = 2e-9,
            |o| o.feasible_limit_ratio = 1.0 + 1e-6,
            |o| o.energy_limit_ratio = f64::NAN,
        ];
        for b in breaks {
            let mut o = outcome();
            b(&mut o);
            let (passed, why) = judged(&o);
            assert!(!passed, "{o:?}");
            assert!(
                why.is_some_and(|w| w.contains("(0.1, 0.2, 0.3)")),
                "{o:?}"
            );
        }
    }

    #[test]
    fn a_failing_pair_names_its_figures_and_the_plan_commands() {
        let mut o = outcome();
        o.time_duration = 1.0;
        o.time_replay = 2e-9;
        let mut acc = PlanningAcc {
            trials: 1,
            ..PlanningAcc::default()
        };
        fold(&mut acc, 0, ([0.1, -0.2, 0.3], [0.0; 3]), &o);
        let s = Planning.judge(&acc);
        let why = s.first_failure.unwrap();
        let expected = format!(
            "time plan {} s below its lower bound {} s; replay error {} rad (energy), {} rad (time)",
            Sig(1.0),
            Sig(1.2),
            Sig(1e-12),
            Sig(2e-9)
        );
        assert!(why.ends_with(&expected), "{why}");
        let inputs = s.first_failure_inputs.unwrap();
        for cmd in [
            "\nnswrist plan --from=0.1,-0.2,0.3 --to=0,0,0 --objective time\n",
            "\nnswrist plan --from=0.1,-0.2,0.3 --to=0,0,0 --objective energy --time 2\n",
        ] {
            assert!(inputs.contains(cmd), "{inputs}");
        }
        assert!(s.first_failure_scenario.is_none());
        assert_eq!(fill("a {} b {}", &[1.5, 2.0]), "a 1.5 b 2");
    }

    #[test]
    fn an_unsolved_pair_fails_and_merges_exactly() {
        let mut a = Planning.trial(&Config::new(20, 1).unwrap(), 0, &mut trial::stream(1, 0, 0));
        let unsolved = PlanningAcc {
            trials: 1,
            ..PlanningAcc::default()
        };
        assert!(!Planning.judge(&unsolved).passed);
        let mut b = unsolved.clone();
        b.merge(&a);
        a.merge(&unsolved);
        assert_eq!(a, b);
        assert!(!Planning.judge(&a).passed);
    }
}

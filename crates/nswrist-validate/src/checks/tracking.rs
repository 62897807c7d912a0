//! `tracking`: planned motions (beyond the paper) between random start/goal pairs,
//! tracked under a disturbance and compared with the multi-pass regulator; and the
//! built-in `plan-track` against the paper's regulator `paper-smc`.

use serde::{Deserialize, Serialize};
use serde_json::json;

use nswrist_geometry::{Euler, Sig};
use nswrist_sim::{ControllerSpec, Pose, Scenario, Simulation, StopReason};

use super::planning::{MAX_PAIRS, plan_command};
use super::regulation::{
    fail_with_scenario, multi_pass_params, regulation_scenario, share, smc_params,
};
use crate::check::{AtMost, Check, angles, power_line};
use crate::stats::{FirstFailure, Repro, Stat, comment};
use crate::trial::{self, Stream};
use crate::{Config, Sabotage, Section, accumulator};

/// The fixed plan time the check tries first, s.
pub const TRACKING_TIME: f64 = 6.0;

/// The most sign changes of v2 per second a tracked run may show.
pub const TRACKING_MAX_SIGN_CHANGES: AtMost = AtMost(2.0);

/// The largest |error| at the planned time T of a tracked run, rad.
pub const TRACKED_ERROR: AtMost = AtMost(1e-3);

/// The check: trials `0..n` are random pairs, trial `n` the `plan-track` run.
#[derive(Clone, Copy, Debug)]
pub struct Tracking;

/// The built-in `plan-track` run (planned in 6 s, tracked under 0.2 sin t) against the
/// paper's sliding-mode regulator `paper-smc`, both from (1, 0.5, 0.1) to home.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanVsRegulator {
    /// plan-track: max |error| at the planned time T, rad.
    pub tracking_error_at_t: f64,
    /// plan-track: time to the 0.01 rad band, s.
    pub tracking_time: Option<f64>,
    /// plan-track: sign changes of v2 per second.
    pub tracking_chattering: f64,
    /// paper-smc: time to the 0.01 rad band, s.
    pub regulator_time: Option<f64>,
    /// paper-smc: sign changes of v2 per second.
    pub regulator_chattering: f64,
}

fn plan_vs_regulator() -> Result<PlanVsRegulator, nswrist_sim::SimError> {
    let run = |name: &str| -> Result<nswrist_sim::RunSummary, nswrist_sim::SimError> {
        Ok(Simulation::new(&Scenario::builtin(name)?, nswrist_sim::Record::Summary)?.run().0)
    };
    let (track, reg) = (run("plan-track")?, run("paper-smc")?);
    Ok(PlanVsRegulator {
        tracking_error_at_t: track
            .final_state
            .error
            .iter()
            .fold(0.0f64, |m, e| m.max(e.abs())),
        tracking_time: track.metrics.time_to_converge,
        tracking_chattering: track.metrics.chattering,
        regulator_time: reg.metrics.time_to_converge,
        regulator_chattering: reg.metrics.chattering,
    })
}

/// Random pairs: samples / 20 (100 at 2000 samples), at least 4 and at most
/// [`MAX_PAIRS`], as many as the `planning` check draws. Each pair plans a motion (one
/// path search here, one more inside the simulation) and runs the tracked loop and a 30 s
/// regulator, so it costs many regulation trials: the regulation checks carry the
/// `--samples` count, this one a twentieth of it, and the power stated in the section.
fn random_pairs(cfg: &Config) -> u64 {
    (cfg.samples / 20).clamp(4, MAX_PAIRS)
}

impl Check for Tracking {
    type Acc = TrackingAcc;
    const NAME: &'static str = "tracking";

    fn trials(&self, cfg: &Config) -> u64 {
        random_pairs(cfg) + 1
    }

    fn trial(&self, cfg: &Config, index: u64, d: &mut Stream) -> TrackingAcc {
        if index < random_pairs(cfg) {
            return random_pair(cfg, index, d);
        }
        let mut acc = TrackingAcc::default();
        match plan_vs_regulator() {
            Ok(v) => acc.plan_vs_regulator = Some(v),
            Err(e) => acc.first_failure.set_with(
                index,
                format!("plan-track against paper-smc: {e}"),
                Repro::Inputs(
                    "nswrist simulate --scenario plan-track\nnswrist simulate --scenario paper-smc\n"
                        .into(),
                ),
            ),
        }
        acc
    }

    fn judge(&self, tr: &TrackingAcc) -> Section {
        let pvr = tr.plan_vs_regulator.as_ref();
        let plan_beats_paper = pvr.is_some_and(|v| {
            TRACKED_ERROR.admits(v.tracking_error_at_t)
                && TRACKING_MAX_SIGN_CHANGES.admits(v.tracking_chattering)
                && v.tracking_time
                    .zip(v.regulator_time)
                    .is_some_and(|(a, b)| a < b)
        });
        Section {
            name: Self::NAME,
            passed: tr.trials > 0
                && tr.found == tr.trials
                && tr.passed == tr.trials
                && tr.left_workspace == 0
                && plan_beats_paper,
            judged: true,
            trials: tr.trials,
            figures: json!({
                "plans_found_share": share(tr.found, tr.trials),
                "plans_found_within_6s_share": share(tr.found_in_time, tr.trials),
                "tracked_within_1e-3": tr.passed,
                "left_workspace": tr.left_workspace,
                "error_at_T": tr.error_at_t.to_json(),
                "shortest_time": tr.shortest_time.to_json(),
                "plan_time": tr.plan_time.to_json(),
                "extra_v2_sign_changes": tr.extra_sign_changes.to_json(),
                "tracking_effort": tr.effort.to_json(),
                "tracking_chattering": tr.chattering.to_json(),
                "regulator_time_to_converge": tr.regulator_time.to_json(),
                "regulator_effort": tr.regulator_effort.to_json(),
                "regulator_chattering": tr.regulator_chattering.to_json(),
                "faster_than_regulator_share": share(tr.faster_than_regulator, tr.found),
                "plan_track_vs_paper_smc": pvr,
            }),
            thresholds: vec![
                format!(
                    "start and goal |alpha|, |beta| <= 0.95, |gamma| <= 1; plan in {TRACKING_TIME} s, else in 1.5 x the shortest time; chain plant, d = 0.2 sin t"
                ),
                format!(
                    "every pair is planned (a pair without a plan fails), and tracked to <= {TRACKED_ERROR} rad at T inside the bounds, v2 changing sign at most {TRACKING_MAX_SIGN_CHANGES} times a second"
                ),
                "regulator for comparison: multi-pass SMC on the same pair".into(),
                format!(
                    "plan-track ({TRACKING_TIME} s plan from the paper's start) reaches the 0.01 rad band before paper-smc, within {TRACKED_ERROR} rad at T and without chattering"
                ),
                format!(
                    "{}; pairs: samples / 20, at most {MAX_PAIRS}",
                    power_line(tr.trials, "pairs")
                ),
            ],
            ..Section::failure(&tr.first_failure)
        }
    }
}

accumulator! {
    /// `tracking`: plans between random start/goal pairs, tracked under the disturbance, and
    /// compared with the multi-pass regulator on the same pairs.
    pub struct TrackingAcc {
        /// Pairs drawn.
        pub trials: u64,
        /// Pairs with a plan within [`TRACKING_TIME`].
        pub found_in_time: u64,
        /// Pairs with any plan (the shortest time exists).
        pub found: u64,
        /// Tracked runs within 1e-3 rad of the goal at T, inside the bounds, v2 smooth
        /// (at most [`TRACKING_MAX_SIGN_CHANGES`] sign changes per second).
        pub passed: u64,
        /// Runs that left the bounds.
        pub left_workspace: u64,
        /// max |error| at T, rad.
        pub error_at_t: Stat,
        /// Shortest plan time, s.
        pub shortest_time: Stat,
        /// Plan time used, s.
        pub plan_time: Stat,
        /// Sign changes of v2 of the run minus those of the reference v2r.
        pub extra_sign_changes: Stat,
        /// Tracking: ∫(|v1| + |v2|) dt, rad.
        pub effort: Stat,
        /// Tracking: sign changes of v2 per second.
        pub chattering: Stat,
        /// Regulator (multi-pass SMC) on the same pair: time to the 0.01 rad band, s.
        pub regulator_time: Stat,
        /// Regulator: effort, rad.
        pub regulator_effort: Stat,
        /// Regulator: sign changes of v2 per second.
        pub regulator_chattering: Stat,
        /// Pairs where the tracked plan reached the goal band before the regulator.
        pub faster_than_regulator: u64,
        /// The built-in `plan-track` against `paper-smc` (the last trial).
        pub plan_vs_regulator: Option<PlanVsRegulator>,
        /// The first failing trial.
        pub first_failure: FirstFailure,
    }
}

/// Sign changes of the reference v2r sampled at the scenario's sample period.
fn reference_sign_changes(plan: &nswrist_plan::Plan, ts: f64) -> u64 {
    let n = (plan.duration() / ts).round() as u64;
    let (mut last, mut changes) = (0.0f64, 0);
    for k in 0..=n {
        let v2 = plan.sample(k as f64 * ts).v.v2;
        if v2.abs() > 1e-9 {
            if last != 0.0 && v2.signum() != last {
                changes += 1;
            }
            last = v2.signum();
        }
    }
    changes
}

/// One `tracking` trial: start and goal uniform in |α|, |β| ≤ 0.95, |γ| ≤ 1; plan in
/// [`TRACKING_TIME`] s if feasible, else in 1.5 × the shortest time; track it on the chain
/// plant under d = 0.2 sin t; then the multi-pass regulator on the same pair.
fn random_pair(cfg: &Config, index: u64, d: &mut Stream) -> TrackingAcc {
    let mut acc = TrackingAcc {
        trials: 1,
        ..TrackingAcc::default()
    };
    // The built-in scenario and its plan table exist in every build; were one missing,
    // the pair fails rather than passing unplanned.
    let Some((base, spec)) = Scenario::builtin("plan-track")
        .ok()
        .and_then(|b| b.plan.map(|spec| (b, spec)))
    else {
        acc.first_failure
            .set(index, "the built-in plan-track scenario or its [plan] table is missing".into());
        return acc;
    };
    let draw = |d: &mut Stream| {
        [
            trial::symmetric(d, 0.95),
            trial::symmetric(d, 0.95),
            trial::symmetric(d, 1.0),
        ]
    };
    let (a, b) = (draw(d), draw(d));
    let (qa, qb) = (Euler::from_array(a), Euler::from_array(b));
    let planner = match nswrist_plan::Planner::new(spec.limits()) {
        Ok(p) => p,
        Err(e) => {
            acc.first_failure
                .set(index, format!("plan-track's [plan] limits refused: {e}"));
            return acc;
        }
    };
    // The `nswrist plan` run of the pair under plan-track's limits.
    let plan_inputs = |why: &str, time: f64| {
        Repro::Inputs(format!(
            "{}{}\n",
            comment(&format!("{} trial {index}: {why}", Tracking::NAME)),
            plan_command(a, b, "feasible", Some(time), &spec.limits())
        ))
    };
    // One path search gives the shortest time and the plan (the simulation, building its
    // tracking law from the scenario's [plan] table, searches once more).
    let path = match planner.path(&qa, &qb) {
        Ok(p) => p,
        Err(e) => {
            let why = format!("no plan {} -> {}: {e}", angles(a), angles(b));
            let inputs = plan_inputs(&why, TRACKING_TIME);
            acc.first_failure.set_with(index, why, inputs);
            return acc;
        }
    };
    let shortest = path.shortest_duration();
    acc.found = 1;
    acc.shortest_time.push(shortest);
    let t_plan = if shortest <= TRACKING_TIME {
        acc.found_in_time = 1;
        TRACKING_TIME
    } else {
        (1.5 * shortest).max(3.0)
    };
    acc.plan_time.push(t_plan);
    let Ok(plan) = path.plan(t_plan) else {
        let why = format!(
            "plan {} -> {} in {} s refused",
            angles(a),
            angles(b),
            Sig(t_plan)
        );
        let inputs = plan_inputs(&why, t_plan);
        acc.first_failure.set_with(index, why, inputs);
        return acc;
    };
    let mut s = base.clone();
    s.name = Tracking::NAME.into();
    s.initial = Pose { euler: a };
    s.goal = Pose { euler: b };
    s.duration = t_plan;
    s.plan = Some(nswrist_plan::PlanSpec {
        duration: t_plan,
        ..spec
    });
    if let (true, ControllerSpec::Tracking(p)) = (
        cfg.sabotaged(Sabotage::TrackingWithoutIntegral),
        &mut s.controller,
    ) {
        p.ki = 0.0;
    }
    let run = match Simulation::new(&s, nswrist_sim::Record::Summary) {
        Ok(sim) => sim.run().0,
        Err(e) => {
            let why = format!("{} -> {}: {e}", angles(a), angles(b));
            fail_with_scenario(&mut acc.first_failure, index, &s, why, &[]);
            return acc;
        }
    };
    let error = run
        .final_state
        .error
        .iter()
        .fold(0.0f64, |m, e| m.max(e.abs()));
    acc.error_at_t.push(error);
    let m = &run.metrics;
    let changes = (m.chattering * run.t_end).round();
    let extra = changes - reference_sign_changes(&plan, s.sample_time) as f64;
    acc.extra_sign_changes.push(extra);
    acc.effort.push(m.control_effort);
    acc.chattering.push(m.chattering);
    let inside = run.stop_reason != StopReason::LeftWorkspace;
    if !inside {
        acc.left_workspace = 1;
    }
    // Smooth, not sliding: the v2 of a tracked run changes sign only where the reference
    // or the disturbance it rejects does, a few times a second at most (the sliding-mode
    // law switches about 850 times a second).
    if TRACKED_ERROR.admits(error)
        && inside
        && TRACKING_MAX_SIGN_CHANGES.admits(m.chattering)
        && run.stop_reason == StopReason::DurationReached
    {
        acc.passed = 1;
    } else {
        let why = format!(
            "{} -> {} in {} s: {} with error {} at T, {extra} extra v2 sign changes",
            angles(a),
            angles(b),
            Sig(t_plan),
            run.stop_reason.as_str(),
            Sig(error)
        );
        let judged = format!(
            "the check requires: max |error| at T <= {TRACKED_ERROR} rad, at most {TRACKING_MAX_SIGN_CHANGES} v2 sign changes per second, a run to the duration inside the bounds"
        );
        fail_with_scenario(&mut acc.first_failure, index, &s, why, &[judged]);
    }
    // The regulator on the same pair, same disturbance.
    let p = smc_params(&cfg.base);
    let law = ControllerSpec::MultiPassSmc(multi_pass_params(&p));
    let mut r = regulation_scenario(cfg, Tracking::NAME, a, law);
    r.goal = Pose { euler: b };
    r.disturbance = base.disturbance.clone();
    r.duration = 30.0;
    if let Ok(sim) = Simulation::new(&r, nswrist_sim::Record::Summary) {
        let reg = sim.run().0;
        let t_reg = reg.metrics.time_to_converge.unwrap_or(f64::INFINITY);
        acc.regulator_time.push(t_reg);
        acc.regulator_effort.push(reg.metrics.control_effort);
        acc.regulator_chattering.push(reg.metrics.chattering);
        if m.time_to_converge.unwrap_or(f64::INFINITY) < t_reg {
            acc.faster_than_regulator = 1;
        }
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without its integral action the tracking law leaves an error of about |d|/k2 under
    /// the 0.2 rad/s disturbance, above [`TRACKED_ERROR`]: the check fails naming the
    /// error at T; with it every pair is tracked.
    #[test]
    fn tracking_without_integral_action_fails_tracking() {
        let cfg = Config::new(1, 1).unwrap();
        let bad = crate::checks::fails_under(Tracking::NAME, &cfg, crate::Sabotage::TrackingWithoutIntegral);
        assert!(bad.first_failure.unwrap().contains("at T"));
    }
}

//! The planned-motion scenarios end to end: the issue-6 acceptance on both plants, the
//! `[plan]` table and its refusals.
#![allow(clippy::unwrap_used)]

use nswrist_plan::Plan;
use nswrist_sim::{BUILTIN, RunSummary, Scenario, SimError, Simulation, StopReason, Trace};

mod common;

fn scenario(name: &str, overrides: &[(&str, &str)]) -> Scenario {
    common::builtin_with(name, overrides).unwrap()
}

fn run(name: &str, overrides: &[(&str, &str)]) -> (RunSummary, Trace) {
    Simulation::new(&scenario(name, overrides), nswrist_sim::Record::Trace)
        .unwrap()
        .run()
}

/// The plan the scenario's controller tracks.
fn plan_of(s: &Scenario) -> Plan {
    s.plan
        .unwrap()
        .plan(&s.initial.to_euler(), &s.goal.to_euler())
        .unwrap()
}

fn sign_changes(xs: impl Iterator<Item = f64>) -> usize {
    let mut last = 0.0;
    let mut n = 0;
    for x in xs.filter(|x| *x != 0.0) {
        if last != 0.0 && x.signum() != last {
            n += 1;
        }
        last = x.signum();
    }
    n
}

fn max_abs(e: [f64; 3]) -> f64 {
    e.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Issue 6: within 1e-3 rad of the goal at T = 6 s under 0.2·sin t, v2 changing sign no
/// more often than the planned v2r, and converged sooner than the paper's sliding mode.
#[test]
fn plan_track_reaches_the_goal_at_the_planned_time_without_chattering() {
    let s = scenario("plan-track", &[]);
    let plan = plan_of(&s);
    let (run, trace) = run("plan-track", &[]);
    assert_eq!(run.stop_reason, StopReason::DurationReached);
    assert!((run.t_end - plan.duration()).abs() < 1e-12);
    let end = max_abs(run.final_state.error);
    assert!(end <= 1e-3, "error at T: {end}");
    let applied = sign_changes(trace.rows.iter().map(|r| r.v[1]));
    let planned = sign_changes(trace.rows.iter().map(|r| plan.sample(r.t).v.v2));
    assert!(
        applied <= planned,
        "v2 changes sign {applied} times, v2r {planned}"
    );
    assert!(run.metrics.max_abs_alpha <= 1.0 && run.metrics.max_abs_beta <= 1.0);

    let (smc, _) = run_paper_smc();
    let (ours, theirs) = (
        run.metrics.time_to_converge.unwrap(),
        smc.metrics.time_to_converge.unwrap(),
    );
    assert!(ours < theirs, "tracking {ours} s, paper-smc {theirs} s");
    assert!(run.metrics.chattering * 100.0 < smc.metrics.chattering);
}

fn run_paper_smc() -> (RunSummary, Trace) {
    run("paper-smc", &[])
}

#[test]
fn robot_plan_track_reaches_the_goal_through_the_limbs() {
    let (run, _) = run("robot-plan-track", &[]);
    assert_eq!(run.stop_reason, StopReason::DurationReached);
    let end = max_abs(run.final_state.error);
    assert!(end <= 1e-3, "error at T: {end}");
    assert!(run.metrics.max_estimate_error.unwrap() < 1e-6);
    assert!(run.metrics.max_abs_alpha <= 1.0 + 1e-6);
    assert_eq!(run.metrics.saturation_time, Some(0.0));
}

#[test]
fn the_goal_is_held_after_the_plan() {
    let (_, trace) = run("plan-track", &[("duration", "10.0")]);
    let late = trace
        .rows
        .iter()
        .filter(|r| r.t >= 6.0)
        .map(|r| max_abs(r.euler))
        .fold(0.0, f64::max);
    assert!(late <= 1e-3, "{late}");
}

fn refusal(name: &str, overrides: &[(&str, &str)]) -> SimError {
    match common::builtin_with(name, overrides) {
        Err(e) => e,
        Ok(s) => Simulation::new(&s, nswrist_sim::Record::Summary).unwrap_err(),
    }
}

#[test]
fn plans_that_cannot_be_run_are_refused_before_the_run() {
    // |v1| ≤ 1 rad/s and Δα = 1 rad need 15/8 s.
    let e = refusal("plan-track", &[("plan.duration", "1.0")]);
    // A planning failure is the plan's, not the controller's.
    assert!(matches!(e, SimError::Plan(_)), "{e}");
    assert!(e.to_string().starts_with("plan: "), "{e}");
    assert!(
        e.to_string()
            .contains("shortest feasible duration is 1.875"),
        "{e}"
    );
    let e = refusal("plan-track", &[("plan.v2_max", "0")]);
    assert!(e.to_string().contains("v2_max"), "{e}");
    let e = refusal("plan-track", &[("plan.speed", "1")]);
    assert!(e.to_string().contains("speed"), "{e}");
    let e = refusal("plan-track", &[("controller.k2", "5000")]);
    assert!(e.to_string().contains("k2"), "{e}");
    // A plan beside a regulator, or a tracker without a plan.
    let e = refusal("paper-smc", &[("plan.duration", "6.0")]);
    assert!(
        matches!(e, SimError::InvalidSetting { ref parameter, .. } if parameter == "plan"),
        "{e}"
    );
    let text = BUILTIN
        .iter()
        .find(|b| b.name == "plan-track")
        .unwrap()
        .toml;
    let (head, tail) = text.split_once("[plan]").unwrap();
    let without = format!("{head}{}", &tail[tail.find("[controller]").unwrap()..]);
    let s = Scenario::from_toml_str(&without, "no-plan.toml", &[]).unwrap();
    let e = Simulation::new(&s, nswrist_sim::Record::Summary).unwrap_err();
    // Blamed on the key that asked for tracking, and without a NaN.
    assert!(
        matches!(e, SimError::InvalidSetting { ref parameter, .. } if parameter == "controller.kind"),
        "{e}"
    );
    assert!(!e.to_string().contains("NaN"), "{e}");
}

#[test]
fn a_bad_tracking_key_is_located() {
    let text = BUILTIN
        .iter()
        .find(|b| b.name == "plan-track")
        .unwrap()
        .toml;
    let text = text.replace("k3 = 20.0", "k3 = 20.0\nk4 = 1.0");
    let e = Scenario::from_toml_str(&text, "bad.toml", &[]).unwrap_err();
    let SimError::Scenario { key, line, .. } = &e else {
        panic!("{e}")
    };
    assert_eq!(key.as_deref(), Some("controller.k4"), "{e}");
    assert!(line.is_some(), "{e}");
}

#[test]
fn a_tracking_scenario_round_trips() {
    let s = scenario("robot-plan-track", &[]);
    let sim = Simulation::new(&s, nswrist_sim::Record::Summary).unwrap();
    let text = sim.resolved_scenario().to_toml_string().unwrap();
    let back = Scenario::from_toml_str(&text, "resolved", &[]).unwrap();
    assert_eq!(&back, sim.resolved_scenario());
    assert!(text.contains("[plan]"), "{text}");
}

/// Seeded random start/goal pairs in the workspace (γ within ±1.5 rad), planned with a
/// 50 % slack over the shortest duration, tracked on both plants under 0.2·sin t: every
/// run stays in the workspace (the plan's margin absorbs the tracking error, even when a
/// via point sits at α = ±(c − margin)) and ends within 1e-3 rad of its goal.
#[test]
fn random_plans_are_tracked_on_both_plants() {
    let text = BUILTIN
        .iter()
        .find(|b| b.name == "plan-track")
        .unwrap()
        .toml;
    let mut state: u64 = 12345;
    let mut uniform = |lo: f64, hi: f64| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
    };
    let planner = nswrist_plan::Planner::new(nswrist_plan::PlanLimits::default()).unwrap();
    for plant in ["chain", "robot"] {
        for _ in 0..12 {
            let a = [uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-1.5, 1.5)];
            let b = [uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-1.5, 1.5)];
            let shortest = planner
                .shortest_duration(
                    &nswrist_geometry::Euler::from_array(a),
                    &nswrist_geometry::Euler::from_array(b),
                )
                .unwrap();
            let t = (1.5 * shortest).max(3.0);
            let overrides: Vec<(String, String)> = vec![
                (
                    "initial.euler".into(),
                    format!("[{}, {}, {}]", a[0], a[1], a[2]),
                ),
                (
                    "goal.euler".into(),
                    format!("[{}, {}, {}]", b[0], b[1], b[2]),
                ),
                ("plan.duration".into(), t.to_string()),
                ("duration".into(), t.to_string()),
                ("plant".into(), plant.into()),
            ];
            let s = Scenario::from_toml_str(text, "random", &overrides).unwrap();
            let (run, _) = Simulation::new(&s, nswrist_sim::Record::Summary)
                .unwrap()
                .run();
            assert_eq!(
                run.stop_reason,
                StopReason::DurationReached,
                "{plant} {a:?} -> {b:?}: {:?}",
                run.stop_detail
            );
            let e = max_abs(run.final_state.error);
            assert!(e <= 1e-3, "{plant} {a:?} -> {b:?} in {t} s: {e}");
        }
    }
}

/// The controller is built once per run, in both modes: a tracking run plans its motion
/// once, sampled or continuous, with a trace or without (the continuous mode's second
/// law, for the rows, is a copy).
#[test]
fn a_tracking_run_plans_once_in_either_mode() {
    for mode in ["sampled", "continuous"] {
        for record in [nswrist_sim::Record::Trace, nswrist_sim::Record::Summary] {
            let s = scenario("plan-track", &[("mode", mode)]);
            let before = nswrist_sim::plans_made_on_this_thread();
            let (summary, _) = Simulation::new(&s, record).unwrap().run();
            let plans = nswrist_sim::plans_made_on_this_thread() - before;
            assert_eq!(plans, 1, "{mode} {record:?}");
            assert_eq!(
                summary.stop_reason,
                nswrist_sim::StopReason::DurationReached
            );
        }
    }
    // A law without a plan makes none.
    let before = nswrist_sim::plans_made_on_this_thread();
    Simulation::new(&scenario("paper-smc", &[]), nswrist_sim::Record::Summary).unwrap();
    assert_eq!(nswrist_sim::plans_made_on_this_thread(), before);
}

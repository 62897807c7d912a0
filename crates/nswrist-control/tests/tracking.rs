//! The tracking controller on the chain-form harness: a planned rest-to-rest motion under
//! the paper's disturbance, without chattering.
#![allow(clippy::unwrap_used)]

mod common;

use common::{PAPER_START, TS, none, paper_disturbance, run};
use nswrist_control::{Controller, Tracking, TrackingParams};
use nswrist_geometry::Euler;
use nswrist_plan::{Plan, PlanLimits, Planner};

fn plan(from: Euler, to: Euler, t: f64) -> Plan {
    Planner::new(PlanLimits::default())
        .unwrap()
        .plan(&from, &to, t)
        .unwrap()
}

/// Sign changes of a sequence, zeros skipped (as the simulator's chattering metric).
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

fn max_err(a: &Euler, b: &Euler) -> f64 {
    (a.alpha - b.alpha)
        .abs()
        .max((a.beta - b.beta).abs())
        .max((a.gamma - b.gamma).abs())
}

/// Worst |error| to the reference over the trace, the |error| to the goal at T, and the
/// sign changes of the applied v2 and of the reference v2r.
struct Outcome {
    worst_tracking: f64,
    at_t: f64,
    after_t: f64,
    v2_changes: usize,
    v2r_changes: usize,
}

fn track(
    p: &Plan,
    q0: Euler,
    t_end: f64,
    params: TrackingParams,
    d: &dyn Fn(f64) -> f64,
) -> Outcome {
    let mut c = Tracking::new(*p, params, TS).unwrap();
    let (trace, _) = run(&mut c, q0, t_end + TS, d).unwrap();
    let goal = p.sample(p.duration()).euler;
    let v2 = trace
        .iter()
        .map(|s| s.u.to_euler_input(s.q.beta).unwrap().v2);
    let v2r = trace.iter().map(|s| p.sample(s.t).v.v2);
    let at_t = trace.iter().find(|s| s.t >= p.duration() - 1e-9).unwrap();
    Outcome {
        worst_tracking: trace
            .iter()
            .map(|s| max_err(&s.q, &p.sample(s.t).euler))
            .fold(0.0, f64::max),
        at_t: max_err(&at_t.q, &goal),
        after_t: trace
            .iter()
            .filter(|s| s.t >= p.duration())
            .map(|s| max_err(&s.q, &goal))
            .fold(0.0, f64::max),
        v2_changes: sign_changes(v2),
        v2r_changes: sign_changes(v2r),
    }
}

/// The acceptance on the chain form: the paper's start to home in T = 6 s under
/// d = 0.2·sin t, within 1e-3 rad at T, v2 changing sign no more often than v2r.
#[test]
fn paper_start_is_tracked_to_the_goal_in_the_planned_time_without_chattering() {
    let p = plan(PAPER_START, Euler::ZERO, 6.0);
    let o = track(
        &p,
        PAPER_START,
        6.0,
        TrackingParams::default(),
        &paper_disturbance,
    );
    assert!(o.at_t <= 1e-3, "error at T: {}", o.at_t);
    assert!(
        o.worst_tracking <= 3e-4,
        "worst tracking error {}",
        o.worst_tracking
    );
    assert!(
        o.v2_changes <= o.v2r_changes,
        "{} sign changes of v2, {} of v2r",
        o.v2_changes,
        o.v2r_changes
    );
    assert_eq!(o.v2r_changes, 1);
    // Without the disturbance only the zero-order hold is left, and the mid-sample
    // feedforward makes it third order.
    let clean = track(&p, PAPER_START, 6.0, TrackingParams::default(), &none);
    assert!(
        clean.at_t <= 1e-8 && clean.worst_tracking <= 1e-6,
        "{} {}",
        clean.at_t,
        clean.worst_tracking
    );
}

#[test]
fn the_goal_is_held_after_the_plan_ends() {
    let p = plan(PAPER_START, Euler::ZERO, 6.0);
    let o = track(
        &p,
        PAPER_START,
        12.0,
        TrackingParams::default(),
        &paper_disturbance,
    );
    assert!(o.after_t <= 3e-4, "{}", o.after_t);
}

/// Without the integral term the same run tracks ten times worse (the residual of s is
/// then D/k2 instead of D·ω/|ki − ω² + j·k2·ω|).
#[test]
fn the_integral_term_is_what_rejects_the_disturbance() {
    let p = plan(PAPER_START, Euler::ZERO, 6.0);
    let with = track(
        &p,
        PAPER_START,
        6.0,
        TrackingParams::default(),
        &paper_disturbance,
    );
    let without = track(
        &p,
        PAPER_START,
        6.0,
        TrackingParams {
            ki: 0.0,
            ..TrackingParams::default()
        },
        &paper_disturbance,
    );
    assert!(without.worst_tracking >= 2e-3, "{}", without.worst_tracking);
    assert!(without.worst_tracking >= 10.0 * with.worst_tracking);
}

/// A pure change of β needs α to go out and back: u1r passes through zero mid-plan.
#[test]
fn a_plan_through_rest_is_tracked_across_the_junction() {
    let start = Euler::new(0.0, 0.5, 0.0);
    let p = plan(start, Euler::ZERO, 6.0);
    assert_eq!(p.sweeps().len(), 2);
    let o = track(
        &p,
        start,
        6.0,
        TrackingParams::default(),
        &paper_disturbance,
    );
    assert!(
        o.at_t <= 1e-3 && o.worst_tracking <= 5e-4,
        "{} {}",
        o.at_t,
        o.worst_tracking
    );
}

/// Started 0.05 rad off the plan in every angle, the errors shrink fiftyfold by T:
/// e3 by about exp(−k3·∫u1r² dt) = exp(−20 · 0.238).
#[test]
fn an_initial_error_is_removed_while_the_reference_moves() {
    let p = plan(PAPER_START, Euler::ZERO, 6.0);
    let q0 = Euler::new(0.95, 0.45, 0.15);
    let o = track(&p, q0, 6.0, TrackingParams::default(), &paper_disturbance);
    assert!(o.at_t <= 1e-3, "{}", o.at_t);
}

#[test]
fn bad_gains_are_refused_naming_the_parameter() {
    let p = plan(PAPER_START, Euler::ZERO, 6.0);
    let d = TrackingParams::default();
    for (params, name) in [
        (TrackingParams { k1: 0.0, ..d }, "k1"),
        (TrackingParams { k2: f64::NAN, ..d }, "k2"),
        (TrackingParams { k2: 2000.0, ..d }, "k2"),
        (TrackingParams { k3: -1.0, ..d }, "k3"),
        (TrackingParams { k3: 1e5, ..d }, "k3"),
        (TrackingParams { ki: -1.0, ..d }, "ki"),
        (TrackingParams { ki: 2e6, ..d }, "ki"),
        (
            TrackingParams {
                integral_limit: 0.0,
                ..d
            },
            "integral_limit",
        ),
    ] {
        match Tracking::new(p, params, TS) {
            Err(e) => assert_eq!(e.parameter(), Some(name), "{e}"),
            Ok(_) => panic!("{name}: expected a refusal"),
        }
    }
    let mut c = Tracking::new(p, d, TS).unwrap();
    assert!(c.start(0.0, &Euler::new(0.0, 1.6, 0.0)).is_err());
    assert_eq!(c.name(), "tracking");
}

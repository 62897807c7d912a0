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

/// `surface()` and the status report s = e2 + k3·u1r·e3 of the last sample, computed here
/// from the reference, off the plan where s ≠ 0.
#[test]
fn surface_is_the_backstepping_variable_of_the_last_sample() {
    use nswrist_model::{ChainReference, ChainState};
    let p = plan(Euler::ZERO, Euler::new(0.3, 0.1, 0.2), 4.0);
    let params = TrackingParams::default();
    let mut c = Tracking::new(p, params, TS).unwrap();
    c.start(0.0, &Euler::ZERO).unwrap();
    // The sample where α moves fastest on the plan.
    let t = (1..40)
        .map(|i| f64::from(i) * 0.1)
        .max_by(|a, b| p.at(*a).u.u1.abs().total_cmp(&p.at(*b).u.u1.abs()))
        .unwrap();
    let on = p.sample(t).euler;
    let q = Euler::new(on.alpha + 0.01, on.beta - 0.02, on.gamma + 0.03);
    c.control(t, &q).unwrap();
    let r = p.at(t);
    assert!(r.u.u1.abs() > 1e-3, "u1r = {}", r.u.u1);
    let z = ChainState::from_euler(&q).unwrap();
    let want = (z.z2 - r.z.z2) + params.k3 * r.u.u1 * (z.z3 - r.z.z3);
    assert!(
        want.abs() > 1e-3 && (want.abs() - 1.0).abs() > 1e-3,
        "{want}"
    );
    assert!(
        (c.surface() - want).abs() < 1e-12,
        "{} vs {want}",
        c.surface()
    );
    assert_eq!(c.status().sliding, Some(c.surface()));
}

/// The reference is read at t − t0: a controller started at t0 = 5 gives at t = 5 + τ the
/// input one started at 0 gives at τ (the feed forward at mid-sample included).
#[test]
fn the_reference_clock_starts_at_t0() {
    let p = plan(Euler::ZERO, Euler::new(0.3, 0.1, 0.2), 4.0);
    let q0 = Euler::new(0.01, -0.01, 0.02);
    let mut a = Tracking::new(p, TrackingParams::default(), TS).unwrap();
    let mut b = Tracking::new(p, TrackingParams::default(), TS).unwrap();
    a.start(0.0, &q0).unwrap();
    b.start(5.0, &q0).unwrap();
    for tau in [0.5, 1.0, 2.0] {
        let q = p.sample(tau).euler;
        let ua = a.control(tau, &q).unwrap();
        let ub = b.control(5.0 + tau, &q).unwrap();
        assert!(
            (ua.u1 - ub.u1).abs() < 1e-12 && (ua.u2 - ub.u2).abs() < 1e-12,
            "{tau}: {ua:?} vs {ub:?}"
        );
    }
    // On the plan the feed forward is the plan's own input: α moves.
    let u = a.control(2.0, &p.sample(2.0).euler).unwrap();
    assert!(u.u1.abs() > 1e-3, "{u:?}");
}

/// The law makes V = (e3² + s²)/2 decrease as the type's docs state (ki = 0, no
/// disturbance): V̇ = −k3·u1r²·e3² − k2·s² − k1·z2·e1·e3, with V̇ computed here from the
/// chain dynamics ż = (u1, u2, z2·u1) under the controller's input. A tiny sample period
/// makes the mid-sample feed forward the reference at t.
#[test]
fn the_law_gives_the_documented_lyapunov_derivative() {
    use nswrist_model::{ChainReference, ChainState};
    let p = plan(Euler::ZERO, Euler::new(0.3, 0.1, 0.2), 4.0);
    let k = TrackingParams {
        ki: 0.0,
        ..TrackingParams::default()
    };
    let mut c = Tracking::new(p, k, 1e-9).unwrap();
    c.start(0.0, &Euler::ZERO).unwrap();
    for t in [1.0, 2.0, 2.7] {
        let on = p.sample(t).euler;
        let q = Euler::new(on.alpha + 0.02, on.beta - 0.03, on.gamma + 0.01);
        let u = c.control(t, &q).unwrap();
        let r = p.at(t);
        let z = ChainState::from_euler(&q).unwrap();
        let (e1, e2, e3) = (z.z1 - r.z.z1, z.z2 - r.z.z2, z.z3 - r.z.z3);
        let (u1r, u2r, u1r_dot) = (r.u.u1, r.u.u2, r.u_dot.u1);
        let s = e2 + k.k3 * u1r * e3;
        let e3_dot = z.z2 * u.u1 - r.z.z2 * u1r;
        let s_dot = (u.u2 - u2r) + k.k3 * (u1r_dot * e3 + u1r * e3_dot);
        let v_dot = e3 * e3_dot + s * s_dot;
        let want = -k.k3 * u1r * u1r * e3 * e3 - k.k2 * s * s - k.k1 * z.z2 * e1 * e3;
        assert!(u1r.abs() > 1e-3, "{t}: u1r = {u1r}");
        assert!(
            (v_dot - want).abs() < 1e-6 * want.abs().max(1e-3),
            "{t}: {v_dot} vs {want}"
        );
    }
}

/// Anti-windup: |ki·∫s dt| stays within integral_limit. At rest after the plan, with a
/// constant e2 and e1 = e3 = 0, u2 = −k2·e2 − ki·∫s: the first sample has no integral,
/// and after 2 s the integral term sits at the limit.
#[test]
fn the_integral_term_saturates_at_its_limit() {
    let p = plan(Euler::ZERO, Euler::new(0.3, 0.1, 0.2), 4.0);
    let k = TrackingParams::default();
    let mut c = Tracking::new(p, k, TS).unwrap();
    let goal = p.sample(p.duration()).euler;
    let q = Euler::new(goal.alpha, goal.beta + 0.01, goal.gamma);
    let e2 = q.beta.sin() - goal.beta.sin();
    // The plan's clock starts at 0; it has ended by t0.
    c.start(0.0, &q).unwrap();
    let t0 = p.duration() + 1.0;
    let u = c.control(t0, &q).unwrap();
    assert!(
        (u.u2 - -k.k2 * e2).abs() < 1e-12,
        "{} vs {}",
        u.u2,
        -k.k2 * e2
    );
    let n = (2.0 / TS).round() as usize;
    let mut u = u;
    for i in 1..=n {
        u = c.control(t0 + i as f64 * TS, &q).unwrap();
    }
    let want = -k.k2 * e2 - k.integral_limit;
    assert!((u.u2 - want).abs() < 1e-12, "{} vs {want}", u.u2);
}

/// The continuous-time law against its formula, written out here from the reference at
/// t − t0 (no mid-sample hold): u1 = u1r − k1·e1, s = e2 + k3·u1r·e3,
/// u2 = u2r − k3·(u̇1r·e3 + u1r·ė3) − u1r·e3 − k2·s − ki·∫s, with ∫s = w held within
/// ±limit/ki, and ẇ = s except where the bound holds it (s pushing further out) or ki = 0.
/// The formula repeats the law's operations in its order, so the bits are compared.
#[test]
fn the_continuous_law_is_its_formula_with_the_anti_windup_of_the_sampled_one() {
    use nswrist_control::LawStates;
    use nswrist_model::{ChainReference, ChainState, ChartPoint};
    let p = plan(Euler::new(0.3, 0.2, 0.1), Euler::new(-0.2, 0.1, 0.3), 4.0);
    let params = TrackingParams {
        ki: 2.0,
        integral_limit: 0.5,
        ..TrackingParams::default()
    };
    let bound = params.integral_limit / params.ki;
    let (t0, t) = (0.5, 1.7);
    // Two poses whose sliding variables have opposite signs, so that both sides of the
    // anti-windup are reached.
    let poses = [Euler::new(0.25, 0.18, 0.12), Euler::new(0.25, -0.3, -0.2)];
    let formula = |params: TrackingParams, q: &Euler, w0: f64| {
        let r = p.at(t - t0);
        let (z, zr, ur) = (ChainState::from_euler(q).unwrap(), r.z, r.u);
        let (e1, e2, e3) = (z.z1 - zr.z1, z.z2 - zr.z2, z.z3 - zr.z3);
        let u1 = ur.u1 - params.k1 * e1;
        let s = e2 + params.k3 * ur.u1 * e3;
        let e3_dot = z.z2 * u1 - zr.z2 * ur.u1;
        let integral = if params.ki > 0.0 {
            w0.clamp(-bound, bound)
        } else {
            0.0
        };
        let u2 = ur.u2
            - params.k3 * (r.u_dot.u1 * e3 + ur.u1 * e3_dot)
            - ur.u1 * e3
            - params.k2 * s
            - params.ki * integral;
        (u1, u2, s)
    };
    let signs = poses.map(|q| formula(params, &q, 0.0).2.signum());
    assert_eq!(signs, [1.0, -1.0], "the poses must give s of both signs");
    for q in &poses {
        let point = ChartPoint::new(q).unwrap();
        let s = formula(params, q, 0.0).2;
        // Inside the bound; at it with s pushing out (held) and pulling in (free).
        for (w0, held) in [
            (0.1 * bound, false),
            (3.0 * bound * s.signum(), true),
            (-3.0 * bound * s.signum(), false),
        ] {
            let mut c = Tracking::new(p, params, TS).unwrap();
            assert_eq!(c.continuous_states(), Some(1));
            c.start(t0, q).unwrap();
            let mut rate = [f64::NAN];
            let u = c
                .control_continuous(t, &point, LawStates::new(&[w0], &mut rate))
                .unwrap();
            let (u1, u2, s) = formula(params, q, w0);
            // The same operations in the same order: the same bits.
            assert_eq!((u.u1, u.u2), (u1, u2), "w0 {w0}");
            assert_eq!(rate[0], if held { 0.0 } else { s }, "w0 {w0}");
            assert_eq!(c.surface(), s);
        }
    }
    let q = poses[0];
    let point = ChartPoint::new(&q).unwrap();
    // Without the integral term: no ∫s in the law, and w does not move.
    let plain = TrackingParams { ki: 0.0, ..params };
    let mut c = Tracking::new(p, plain, TS).unwrap();
    c.start(t0, &q).unwrap();
    let mut rate = [f64::NAN];
    let u = c
        .control_continuous(t, &point, LawStates::new(&[0.3], &mut rate))
        .unwrap();
    let (_, u2, _) = formula(plain, &q, 0.3);
    assert_eq!((u.u2, rate[0]), (u2, 0.0));
    // Not started: the first call starts the law at its own t (the reference from 0).
    let mut c = Tracking::new(p, params, TS).unwrap();
    assert!(!c.is_started());
    let mut rate = [0.0];
    let u = c
        .control_continuous(t, &point, LawStates::new(&[0.0], &mut rate))
        .unwrap();
    assert!(c.is_started());
    let mut d = Tracking::new(p, params, TS).unwrap();
    d.start(t, &q).unwrap();
    let mut rate_d = [0.0];
    let v = d
        .control_continuous(t, &point, LawStates::new(&[0.0], &mut rate_d))
        .unwrap();
    assert_eq!((u.u1, u.u2, rate[0]), (v.u1, v.u2, rate_d[0]));
}

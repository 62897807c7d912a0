//! The reference against the chain-form equations, its boundary conditions, its limits and
//! its time scaling.
#![allow(clippy::unwrap_used)]

use nswrist_geometry::Euler;
use nswrist_plan::{Plan, PlanError, PlanLimits, Planner, Reference};
use proptest::prelude::*;

fn planner() -> Planner {
    Planner::new(PlanLimits::default()).unwrap()
}

/// The paper's start (one sweep), a pure change of β (two sweeps, α out and back) and a
/// large change of γ (four sweeps).
fn cases() -> Vec<(Euler, Euler)> {
    vec![
        (Euler::new(1.0, 0.5, 0.1), Euler::ZERO),
        (Euler::new(0.0, 0.5, 0.0), Euler::ZERO),
        (Euler::new(0.0, 0.0, 3.0), Euler::ZERO),
        (Euler::new(-0.3, 0.2, -0.4), Euler::new(0.6, -0.7, 1.2)),
    ]
}

/// Times away from the sweep junctions (where the third derivative of σ jumps).
fn interior_times(plan: &Plan, n: usize) -> Vec<f64> {
    let mut out = Vec::new();
    for s in plan.sweeps() {
        for i in 1..n {
            out.push(s.t0 + s.duration * i as f64 / n as f64);
        }
    }
    out
}

fn central(plan: &Plan, t: f64, h: f64, f: impl Fn(&Reference) -> f64) -> f64 {
    (f(&plan.sample(t + h)) - f(&plan.sample(t - h))) / (2.0 * h)
}

#[test]
fn reference_obeys_the_chain_form_by_finite_differences() {
    for (a, b) in cases() {
        let plan = planner()
            .plan(
                &a,
                &b,
                8.0 * planner().shortest_duration(&a, &b).unwrap().max(1.0),
            )
            .unwrap();
        let h = 1e-5;
        for t in interior_times(&plan, 40) {
            let r = plan.sample(t);
            let checks = [
                ("z1' = u1", central(&plan, t, h, |r| r.z.z1), r.u.u1),
                ("z2' = u2", central(&plan, t, h, |r| r.z.z2), r.u.u2),
                (
                    "z3' = z2 u1",
                    central(&plan, t, h, |r| r.z.z3),
                    r.z.z2 * r.u.u1,
                ),
                ("u1' = u1_dot", central(&plan, t, h, |r| r.u.u1), r.u_dot.u1),
                ("u2' = u2_dot", central(&plan, t, h, |r| r.u.u2), r.u_dot.u2),
                (
                    "alpha' = v1",
                    central(&plan, t, h, |r| r.euler.alpha),
                    r.v.v1,
                ),
                ("beta' = v2", central(&plan, t, h, |r| r.euler.beta), r.v.v2),
                (
                    "gamma' = sin(beta) v1",
                    central(&plan, t, h, |r| r.euler.gamma),
                    r.euler.beta.sin() * r.v.v1,
                ),
                ("v2' = v2_dot", central(&plan, t, h, |r| r.v.v2), r.v_dot.v2),
            ];
            for (what, fd, analytic) in checks {
                assert!(
                    (fd - analytic).abs() < 1e-7,
                    "{a:?} -> {b:?} at t = {t}: {what}: {fd} vs {analytic}"
                );
            }
        }
    }
}

#[test]
fn velocities_and_accelerations_are_continuous_across_junctions_and_ends() {
    for (a, b) in cases() {
        let plan = planner().plan(&a, &b, 20.0).unwrap();
        let mut joints: Vec<f64> = plan.sweeps().iter().map(|s| s.t0).collect();
        joints.push(plan.duration());
        for t in joints {
            let (l, r) = (plan.sample(t - 1e-7), plan.sample(t + 1e-7));
            for (x, y) in [
                (l.u.u1, r.u.u1),
                (l.u.u2, r.u.u2),
                (l.u_dot.u1, r.u_dot.u1),
                (l.u_dot.u2, r.u_dot.u2),
                (l.z.z2, r.z.z2),
                (l.z.z3, r.z.z3),
            ] {
                assert!(
                    (x - y).abs() < 1e-5,
                    "{a:?} -> {b:?} at t = {t}: {x} vs {y}"
                );
            }
            // At every junction the motion is at rest.
            assert!(l.u.u1.abs() < 1e-9 && l.u.u2.abs() < 1e-9, "{l:?}");
        }
    }
}

#[test]
fn plan_starts_and_ends_at_rest_on_the_given_orientations() {
    for (a, b) in cases() {
        let plan = planner().plan(&a, &b, 20.0).unwrap();
        let (s, e) = (plan.sample(0.0), plan.sample(plan.duration()));
        for (r, q) in [(s, a), (e, b)] {
            assert!((r.euler.alpha - q.alpha).abs() < 1e-15);
            assert!((r.euler.beta - q.beta).abs() < 1e-15);
            assert!((r.euler.gamma - q.gamma).abs() < 1e-15);
            assert_eq!(
                (r.u.u1, r.u.u2, r.u_dot.u1, r.u_dot.u2),
                (0.0, 0.0, 0.0, 0.0)
            );
        }
        // Just inside the ends the sweep formulas agree with the rest states.
        let near = plan.sample(plan.duration() - 1e-6);
        assert!((near.euler.gamma - b.gamma).abs() < 1e-12);
    }
}

/// Dense check of |α|, |β| ≤ c and the rate limits, returning the peaks of |v1|, |v2|.
fn dense_peaks(plan: &Plan, c: f64) -> (f64, f64) {
    let (mut v1, mut v2) = (0.0f64, 0.0f64);
    let n = 20_000;
    for i in 0..=n {
        let r = plan.sample(plan.duration() * i as f64 / n as f64);
        assert!(r.euler.alpha.abs() <= c + 1e-12, "{r:?}");
        assert!(r.euler.beta.abs() <= c + 1e-12, "{r:?}");
        v1 = v1.max(r.v.v1.abs());
        v2 = v2.max(r.v.v2.abs());
    }
    (v1, v2)
}

#[test]
fn the_shortest_duration_is_feasible_and_tight_and_anything_shorter_is_refused() {
    let limits = PlanLimits {
        v1_max: 0.8,
        v2_max: 0.5,
        ..PlanLimits::default()
    };
    let p = Planner::new(limits).unwrap();
    for (a, b) in cases() {
        let t_min = p.shortest_duration(&a, &b).unwrap();
        let plan = p.plan(&a, &b, t_min).unwrap();
        assert!((plan.shortest_duration() - t_min).abs() < 1e-6 * t_min);
        let (v1, v2) = dense_peaks(&plan, limits.c);
        assert!(
            v1 <= limits.v1_max * (1.0 + 1e-9) && v2 <= limits.v2_max * (1.0 + 1e-9),
            "{v1} {v2}"
        );
        // Tight: one of the two limits is reached (to the sampling of the check).
        assert!(
            v1 / limits.v1_max > 0.999 || v2 / limits.v2_max > 0.999,
            "{v1} {v2}"
        );
        match p.plan(&a, &b, 0.9 * t_min) {
            Err(PlanError::TooShort {
                duration, shortest, ..
            }) => {
                assert_eq!(duration, 0.9 * t_min);
                assert!((shortest - plan.shortest_duration()).abs() < 1e-12);
            }
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn rates_scale_like_one_over_the_duration() {
    let (a, b) = (Euler::new(1.0, 0.5, 0.1), Euler::ZERO);
    let p1 = planner().plan(&a, &b, 4.0).unwrap();
    let p2 = planner().plan(&a, &b, 8.0).unwrap();
    let (r1, r2) = (p1.sample(1.3), p2.sample(2.6));
    assert!((r1.euler.gamma - r2.euler.gamma).abs() < 1e-14);
    assert!((r1.v.v2 - 2.0 * r2.v.v2).abs() < 1e-14);
    assert!((r1.u_dot.u1 - 4.0 * r2.u_dot.u1).abs() < 1e-13);
    // Paper start: one sweep, Δα = −1, so max |v1| = 15/8 / T.
    assert!((p2.peaks().v1 - 1.875 / 8.0).abs() < 1e-12);
}

#[test]
fn the_paper_start_never_pushes_alpha_past_c() {
    let plan = planner()
        .plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0)
        .unwrap();
    assert_eq!(plan.sweeps().len(), 1);
    for i in 0..=6000 {
        let r = plan.sample(i as f64 * 1e-3);
        assert!(r.euler.alpha <= 1.0 && r.euler.alpha >= 0.0, "{r:?}");
    }
    assert_eq!(plan.peaks().alpha, 1.0);
}

#[test]
fn bad_input_is_refused_naming_the_parameter() {
    for (c, parameter) in [(0.0, "c"), (1.6, "c"), (f64::NAN, "c")] {
        let e = Planner::new(PlanLimits {
            c,
            ..PlanLimits::default()
        })
        .unwrap_err();
        assert!(matches!(e, PlanError::InvalidParameter { parameter: p, .. } if p == parameter));
    }
    for v in [0.0, -1.0, f64::INFINITY] {
        let e = Planner::new(PlanLimits {
            v2_max: v,
            ..PlanLimits::default()
        })
        .unwrap_err();
        assert!(matches!(
            e,
            PlanError::InvalidParameter {
                parameter: "v2_max",
                ..
            }
        ));
    }
    let p = planner();
    let e = p
        .plan(&Euler::ZERO, &Euler::new(0.0, 1.2, 0.0), 5.0)
        .unwrap_err();
    assert!(
        matches!(e, PlanError::OutsideWorkspace { which: "goal", .. }),
        "{e}"
    );
    let e = p
        .plan(&Euler::new(f64::NAN, 0.0, 0.0), &Euler::ZERO, 5.0)
        .unwrap_err();
    assert!(
        matches!(e, PlanError::OutsideWorkspace { which: "start", .. }),
        "{e}"
    );
    for t in [0.0, -1.0, f64::NAN] {
        let e = p
            .plan(&Euler::ZERO, &Euler::new(0.1, 0.0, 0.0), t)
            .unwrap_err();
        assert!(matches!(
            e,
            PlanError::InvalidParameter {
                parameter: "duration",
                ..
            }
        ));
    }
    // γ can change by at most a few rad with |β| ≤ 0.1: asking for 30 rad is refused.
    let narrow = Planner::new(PlanLimits {
        c: 0.1,
        ..PlanLimits::default()
    })
    .unwrap();
    let e = narrow
        .plan(&Euler::ZERO, &Euler::new(0.0, 0.0, 30.0), 100.0)
        .unwrap_err();
    assert!(matches!(e, PlanError::NoPath { .. }), "{e}");
    assert!(e.to_string().contains("gamma changes by 30"), "{e}");
}

#[test]
fn start_equal_to_goal_is_a_plan_at_rest() {
    let q = Euler::new(0.2, -0.1, 0.3);
    let plan = planner().plan(&q, &q, 2.0).unwrap();
    assert!(plan.sweeps().is_empty());
    assert_eq!(plan.shortest_duration(), 0.0);
    let r = plan.sample(1.0);
    assert_eq!(r.u.u1, 0.0);
    assert!((r.euler.gamma - 0.3).abs() < 1e-15);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Any start and goal in the workspace: a plan that stays in it, meets the limits, ends
    /// on the goal and obeys ż3 = z2·u1.
    #[test]
    fn random_pairs_in_the_workspace_get_feasible_plans(
        a0 in -1.0..1.0f64, b0 in -1.0..1.0f64, g0 in -1.5..1.5f64,
        a1 in -1.0..1.0f64, b1 in -1.0..1.0f64, g1 in -1.5..1.5f64,
        slack in 1.0..2.0f64, at in 0.0..1.0f64,
    ) {
        let (a, b) = (Euler::new(a0, b0, g0), Euler::new(a1, b1, g1));
        let p = planner();
        let t_min = p.shortest_duration(&a, &b).unwrap();
        let plan = p.plan(&a, &b, t_min * slack).unwrap();
        let (v1, v2) = dense_peaks(&plan, 1.0);
        prop_assert!(v1 <= 1.0 + 1e-9 && v2 <= 1.0 + 1e-9);
        let end = plan.sample(plan.duration());
        prop_assert!((end.euler.gamma - g1).abs() < 1e-12 && (end.euler.beta - b1).abs() < 1e-12);
        let t = at * plan.duration();
        let h = 1e-6;
        let fd = central(&plan, t, h, |r| r.z.z3);
        let r = plan.sample(t);
        prop_assert!((fd - r.z.z2 * r.u.u1).abs() < 1e-6, "{} vs {}", fd, r.z.z2 * r.u.u1);
    }
}

//! Multi-pass hierarchical sliding mode for starts no single z2* can handle.

mod common;

use common::{TS, paper_disturbance, run, run_with};
use nswrist_control::{
    ControlError, Controller, HierarchicalSmc, MultiPassParams, MultiPassSmc, SmcParams, Z2Star,
    auto_z2_star,
};
use nswrist_geometry::Euler;

fn mp(goal: Euler) -> MultiPassSmc {
    MultiPassSmc::new(goal, MultiPassParams::default(), TS).expect("valid parameters")
}

/// Runs to `t_end`; returns (max |α|,|β|, final error, time of the last sample not yet
/// within |Δα|,|Δβ| ≤ 2e-3, |Δγ| ≤ 2ε, sweeps).
fn summary(goal: Euler, q0: Euler, t_end: f64, d: &dyn Fn(f64) -> f64) -> (f64, f64, f64, u32) {
    let mut c = mp(goal);
    let mut max_ab = 0.0f64;
    let mut last_bad = 0.0;
    let end = run_with(&mut c, q0, t_end, TS, d, |s| {
        max_ab = max_ab.max(s.q.alpha.abs()).max(s.q.beta.abs());
        let ok = (s.q.alpha - goal.alpha).abs() <= 2e-3
            && (s.q.beta - goal.beta).abs() <= 2e-3
            && (s.q.gamma - goal.gamma).abs() <= 2e-3;
        if !ok {
            last_bad = s.t;
        }
    })
    .unwrap_or_else(|e| panic!("start {q0:?}: {e}"));
    let err = (end.alpha - goal.alpha)
        .abs()
        .max((end.beta - goal.beta).abs())
        .max((end.gamma - goal.gamma).abs());
    (max_ab, err, last_bad, c.sweeps())
}

#[test]
fn errata_start_that_no_single_pass_reaches() {
    let q0 = Euler::new(0.0, 0.0, 0.9);
    assert!(matches!(
        auto_z2_star(&SmcParams::default(), &Euler::ZERO, &q0),
        Err(ControlError::NoSinglePass { .. })
    ));
    let mut single = HierarchicalSmc::new(
        Euler::ZERO,
        SmcParams {
            z2_star: Z2Star::Auto,
            ..Default::default()
        },
        TS,
    )
    .unwrap();
    assert!(single.start(0.0, &q0).is_err());

    let mut c = mp(Euler::ZERO);
    let (trace, end) = run(&mut c, q0, 20.0, &paper_disturbance).unwrap();
    let max_ab = common::max_alpha_beta(&trace);
    println!(
        "multi-pass from {q0:?}: {} sweep(s), max |a|,|b| {max_ab:.4}, end {end:?}",
        c.sweeps()
    );
    assert!(c.sweeps() >= 1);
    assert!(max_ab <= 1.0, "left the workspace: {max_ab}");
    assert!(
        end.alpha.abs() <= 2e-3 && end.beta.abs() <= 2e-3 && end.gamma.abs() <= 2e-3,
        "{end:?}"
    );
}

#[test]
fn grid_of_starts_reaches_the_goal_inside_the_bound() {
    let vals = [-0.95, -0.5, 0.0, 0.5, 0.95];
    let gammas = [-1.0, -0.5, 0.0, 0.5, 1.0];
    let (mut n, mut single_pass_fails, mut worst_ab, mut worst_err, mut slowest, mut most_sweeps) =
        (0, 0, 0.0f64, 0.0f64, 0.0f64, 0);
    for goal in [Euler::ZERO, Euler::new(0.3, -0.2, 0.4)] {
        for &a in &vals {
            for &b in &vals {
                for &g in &gammas {
                    let q0 = Euler::new(a, b, g);
                    let auto = SmcParams {
                        z2_star: Z2Star::Auto,
                        ..Default::default()
                    };
                    if matches!(
                        auto_z2_star(&auto, &goal, &q0),
                        Err(ControlError::NoSinglePass { .. })
                    ) {
                        single_pass_fails += 1;
                    }
                    let (max_ab, err, last_bad, sweeps) =
                        summary(goal, q0, 20.0, &paper_disturbance);
                    assert!(
                        max_ab <= 1.0,
                        "start {q0:?} goal {goal:?}: max |a|,|b| = {max_ab}"
                    );
                    assert!(err <= 2e-3, "start {q0:?} goal {goal:?}: final error {err}");
                    n += 1;
                    worst_ab = worst_ab.max(max_ab);
                    worst_err = worst_err.max(err);
                    slowest = slowest.max(last_bad);
                    most_sweeps = most_sweeps.max(sweeps);
                }
            }
        }
    }
    println!(
        "multi-pass grid: {n} starts, {single_pass_fails} without a single-pass z2*, all converged; \
         worst max |a|,|b| {worst_ab:.4}, worst final error {worst_err:.2e}, slowest {slowest:.2} s, most sweeps {most_sweeps}"
    );
    assert!(single_pass_fails > 0);
}

#[test]
fn margin_is_validated() {
    for margin in [0.0, 1.0, f64::NAN] {
        assert!(matches!(
            MultiPassSmc::new(
                Euler::ZERO,
                MultiPassParams {
                    margin,
                    ..Default::default()
                },
                TS
            ),
            Err(ControlError::InvalidParameter {
                parameter: "margin",
                ..
            })
        ));
    }
    assert_eq!(mp(Euler::ZERO).name(), "multi-pass-smc");
}

#[test]
fn a_small_cap_takes_several_alternating_sweeps() {
    // |z2*| ≤ 0.2: one sweep across [−0.95, 0.95] removes at most 0.38 from |e3|.
    let mut params = MultiPassParams::default();
    params.gains.z2_star = Z2Star::Value(0.2);
    let mut c = MultiPassSmc::new(Euler::ZERO, params, TS).unwrap();
    let q0 = Euler::new(0.0, 0.0, 0.9);
    let (trace, end) = run(&mut c, q0, 30.0, &paper_disturbance).unwrap();
    let max_ab = common::max_alpha_beta(&trace);
    // β alternates between about ±asin 0.2 from one sweep to the next.
    let (bmin, bmax) = trace.iter().fold((0.0f64, 0.0f64), |(lo, hi), s| {
        (lo.min(s.q.beta), hi.max(s.q.beta))
    });
    println!(
        "cap 0.2 from {q0:?}: {} sweeps, beta in [{bmin:.3}, {bmax:.3}], max |a|,|b| {max_ab:.4}, end {end:?}",
        c.sweeps()
    );
    assert!(c.sweeps() >= 2);
    assert!(bmin < -0.19 && bmax > 0.19 && bmax.max(-bmin) < 0.21);
    assert!(max_ab <= 1.0);
    assert!(
        end.alpha.abs() <= 2e-3 && end.beta.abs() <= 2e-3 && end.gamma.abs() <= 2e-3,
        "{end:?}"
    );
}

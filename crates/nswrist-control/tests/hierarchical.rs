//! The hierarchical sliding-mode controller of the Theorem (eqs. 21–24, errata).

mod common;

use common::{PAPER_START, TS, first_time_in_stage, max_alpha_beta, none, paper_disturbance, run};
use nswrist_control::{
    ControlError, Controller, HierarchicalSmc, SmcParams, Stage, Z2Star, auto_z2_star,
    check_single_pass,
};
use nswrist_geometry::{Euler, WorkspaceBound};

fn smc(goal: Euler, z2_star: Z2Star) -> HierarchicalSmc {
    HierarchicalSmc::new(
        goal,
        SmcParams {
            z2_star,
            ..SmcParams::default()
        },
        TS,
    )
    .expect("valid parameters")
}

#[test]
fn stage_s2_follows_the_corrected_closed_form() {
    let (k1, z2s) = (20.0f64, 0.2f64);
    // Start on z2 = z2*: S1 is (almost) empty.
    let q0 = Euler::new(1.0, z2s.asin(), 0.1);
    let mut c = smc(Euler::ZERO, Z2Star::Value(z2s));
    let (trace, _) = run(&mut c, q0, 8.0, &none).unwrap();
    let t2 = first_time_in_stage(&trace, 2).unwrap();
    let t3 = first_time_in_stage(&trace, 3).unwrap();
    assert!(t2 < 0.01, "S2 starts at {t2}");
    let (mut worst_corrected, mut worst_printed) = (0.0f64, 0.0f64);
    for s in trace.iter().filter(|s| s.status.stage == Some(2)) {
        let tau = s.t - t2;
        let corrected = 0.1 * (-k1 * z2s * z2s * tau).exp();
        let printed = 0.1 * (-k1 * z2s * tau).exp();
        worst_corrected = worst_corrected.max((s.q.gamma - corrected).abs() / corrected);
        worst_printed = worst_printed.max((s.q.gamma - printed).abs() / corrected);
    }
    println!(
        "S2: {t2:.3}..{t3:.3} s, worst relative error corrected {worst_corrected:.2e}, printed {worst_printed:.2e}"
    );
    assert!(
        worst_corrected < 1e-2,
        "corrected closed form off by {worst_corrected}"
    );
    assert!(
        worst_printed > 0.9,
        "printed closed form only off by {worst_printed}"
    );
    // S2 lasts ln(z3(0)/ε)/(k1 z2*²) = ln(100)/0.8 = 5.76 s (the printed rate: 1.15 s).
    assert!(
        (t3 - t2 - 100f64.ln() / 0.8).abs() < 0.05,
        "S2 lasted {}",
        t3 - t2
    );
    // z1 ends at z1(0) − z3(0)/z2* = 0.5 (up to the ε left in z3: ε/z2* = 5e-3).
    let alpha_end_s2 = trace.iter().find(|s| s.t >= t3).unwrap().q.alpha;
    assert!(
        (alpha_end_s2 - 0.5).abs() < 6e-3,
        "alpha at end of S2 {alpha_end_s2}"
    );
}

#[test]
fn paper_run_with_disturbance() {
    let c_bound = 1.0;
    let mut c = smc(Euler::ZERO, Z2Star::Value(0.2));
    let (trace, end) = run(&mut c, PAPER_START, 20.0, &paper_disturbance).unwrap();
    // β reaches asin 0.2 ± 0.01 within 0.5 s.
    let t_beta = trace
        .iter()
        .find(|s| (s.q.beta - 0.2f64.asin()).abs() < 0.01)
        .map(|s| s.t)
        .unwrap();
    assert!(t_beta < 0.5, "beta reached asin 0.2 at {t_beta}");
    let stages: Vec<f64> = (2..=4)
        .map(|k| first_time_in_stage(&trace, k).unwrap())
        .collect();
    println!(
        "paper SMC run: beta at asin 0.2 after {t_beta:.3} s, S2/S3/S4 from {stages:.3?} s, end {end:?}"
    );
    assert!(end.alpha.abs() <= 2e-3 && end.beta.abs() <= 2e-3, "{end:?}");
    assert!(end.gamma.abs() <= 2e-3, "gamma {}", end.gamma);
    let max_ab = max_alpha_beta(&trace);
    assert!(max_ab <= c_bound, "left the workspace: {max_ab}");
    // Stages never go back, and the status carries the sliding variable.
    assert!(
        trace
            .windows(2)
            .all(|w| w[0].status.stage <= w[1].status.stage)
    );
    assert!(trace.iter().all(|s| s.status.sliding.is_some()));
    assert_eq!(c.stage(), Stage::S4);
}

#[test]
fn non_zero_goal_and_back() {
    let goal = Euler::new(0.3, -0.2, 0.4);
    // With z2* = +0.2 the excursion of α would be 1.8 rad: refused, naming eq. 24.
    let mut fixed = smc(goal, Z2Star::Value(0.2));
    match fixed.start(0.0, &PAPER_START) {
        Err(ControlError::Infeasible {
            quantity, value, ..
        }) => {
            assert!(quantity.contains("eq. 24"), "{quantity}");
            assert!(value > 1.0);
        }
        other => panic!("expected Infeasible, got {other:?}"),
    }
    // z2* = −0.2 works, and so does auto; then auto back to zero (needs |z2*| > 0.31).
    for (z2, start, goal) in [
        (Z2Star::Value(-0.2), PAPER_START, goal),
        (Z2Star::Auto, PAPER_START, goal),
        (Z2Star::Auto, goal, Euler::ZERO),
    ] {
        let mut c = smc(goal, z2);
        let (trace, end) = run(&mut c, start, 20.0, &paper_disturbance).unwrap();
        println!(
            "{z2:?} {start:?} -> {goal:?}: z2* {:?}, end {end:?}",
            c.z2_star()
        );
        assert!((end.alpha - goal.alpha).abs() <= 2e-3, "{end:?}");
        assert!((end.beta - goal.beta).abs() <= 2e-3, "{end:?}");
        assert!((end.gamma - goal.gamma).abs() <= 3e-3, "{end:?}");
        assert!(max_alpha_beta(&trace) <= 1.0);
    }
}

/// Time to reach the ε-band |e3| < ε (entry into S3) and to converge (first time from which
/// |α|, |β| ≤ 2e-3 and |γ| ≤ 2ε hold to the end of the run), disturbance on.
fn timings(z2: Z2Star) -> (f64, f64, f64, Option<f64>) {
    let mut c = smc(Euler::ZERO, z2);
    let (trace, _) = run(&mut c, PAPER_START, 20.0, &paper_disturbance).expect("the run succeeds");
    let band = first_time_in_stage(&trace, 3).expect("S3 is reached");
    let converged = |s: &common::Sample| {
        s.q.alpha.abs() <= 2e-3 && s.q.beta.abs() <= 2e-3 && s.q.gamma.abs() <= 2e-3
    };
    let last_bad = trace
        .iter()
        .rposition(|s| !converged(s))
        .expect("the start is not converged");
    let conv = trace[last_bad + 1].t;
    (band, conv, max_alpha_beta(&trace), c.z2_star())
}

#[test]
fn auto_z2_star_is_at_least_twice_as_fast_as_the_papers() {
    let (band_paper, conv_paper, max_paper, _) = timings(Z2Star::Value(0.2));
    let (band_auto, conv_auto, max_auto, z2_auto) = timings(Z2Star::Auto);
    println!(
        "paper z2* = 0.2: eps-band at {band_paper:.3} s, converged at {conv_paper:.3} s, max |a|,|b| {max_paper:.3}\n\
         auto  z2* = {z2_auto:?}: eps-band at {band_auto:.3} s, converged at {conv_auto:.3} s, max |a|,|b| {max_auto:.3}\n\
         speed-up: eps-band x{:.2}, convergence x{:.2}",
        band_paper / band_auto,
        conv_paper / conv_auto
    );
    assert!(band_paper / band_auto >= 2.0);
    assert!(conv_paper / conv_auto >= 1.5);
    assert!(max_auto <= 1.0);
}

#[test]
fn feasibility_helper_names_what_fails() {
    let c = WorkspaceBound::new(1.0).unwrap();
    let plan = check_single_pass(c, 0.2, &Euler::ZERO, &PAPER_START).unwrap();
    assert!((plan.alpha_final - 0.5).abs() < 1e-12 && (plan.sin_beta_s2 - 0.2).abs() < 1e-15);
    let quantity = |r: Result<_, ControlError>| match r {
        Err(ControlError::Infeasible { quantity, .. }) => quantity,
        other => panic!("expected Infeasible, got {other:?}"),
    };
    // Eq. 24: z2* = 0.05 sends α to 1 − 2 = −1 (just at c), 0.04 beyond it.
    assert!(check_single_pass(c, 0.05, &Euler::ZERO, &PAPER_START).is_ok());
    assert!(quantity(check_single_pass(c, 0.04, &Euler::ZERO, &PAPER_START)).contains("eq. 24"));
    // The absolute β during S2: goal β = −0.5 and z2* = −0.5 need sin β = −0.979 < −sin 1.
    let goal = Euler::new(0.0, -0.5, 0.0);
    assert!(
        quantity(check_single_pass(c, -0.5, &goal, &PAPER_START)).contains("sin(beta) during S2")
    );
    assert_eq!(
        quantity(check_single_pass(
            c,
            0.2,
            &Euler::ZERO,
            &Euler::new(1.1, 0.0, 0.1)
        )),
        "start alpha"
    );
    assert_eq!(
        quantity(check_single_pass(
            c,
            0.2,
            &Euler::new(0.0, 1.2, 0.0),
            &PAPER_START
        )),
        "goal beta"
    );
    assert!(matches!(
        check_single_pass(c, 0.9, &Euler::ZERO, &PAPER_START),
        Err(ControlError::InvalidParameter {
            parameter: "z2_star",
            ..
        })
    ));
    // The errata's start (0, 0, 0.9) at c = 1: no single z2* exists.
    assert!(matches!(
        auto_z2_star(
            &SmcParams::default(),
            &Euler::ZERO,
            &Euler::new(0.0, 0.0, 0.9)
        ),
        Err(ControlError::NoSinglePass { .. })
    ));
    for z2 in [-0.84, -0.5, -0.2, 0.2, 0.5, 0.84] {
        assert!(check_single_pass(c, z2, &Euler::ZERO, &Euler::new(0.0, 0.0, 0.9)).is_err());
    }
    // start() runs the same check.
    let mut ctl = smc(Euler::ZERO, Z2Star::Value(0.04));
    assert!(ctl.start(0.0, &PAPER_START).is_err());
}

/// c is a `WorkspaceBound`: one outside (0, π/2) cannot be built, and a file that gives
/// one is refused at parsing, naming the key.
#[test]
fn a_bound_outside_the_open_quarter_turn_is_refused_at_parsing() {
    for c in ["0.0", "1.6", "-1.0", "nan"] {
        let e = toml::from_str::<SmcParams>(&format!("c = {c}\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("`c`"), "{c}: {e}");
    }
    let p: SmcParams = toml::from_str("c = 0.8\n").unwrap();
    assert_eq!(p.c.value(), 0.8);
}

#[test]
fn invalid_parameters_are_refused_by_name() {
    let d = SmcParams::default();
    let cases: [(SmcParams, f64, &str); 10] = [
        (
            SmcParams {
                z2_star: Z2Star::Value(0.0),
                ..d
            },
            TS,
            "z2_star",
        ),
        (
            SmcParams {
                z2_star: Z2Star::Value(0.85),
                ..d
            },
            TS,
            "z2_star",
        ),
        (
            SmcParams {
                z2_star: Z2Star::Value(f64::NAN),
                ..d
            },
            TS,
            "z2_star",
        ),
        (SmcParams { k1: -1.0, ..d }, TS, "k1"),
        (SmcParams { k2: 0.0, ..d }, TS, "k2"),
        (
            SmcParams {
                k3: f64::INFINITY,
                ..d
            },
            TS,
            "k3",
        ),
        (SmcParams { k4: -0.1, ..d }, TS, "k4"),
        (SmcParams { epsilon: 0.0, ..d }, TS, "epsilon"),
        (d, -1e-3, "sample_time"),
        (d, 0.1, "k1"), // k1·sin²c·Ts = 1.42 ≥ 1
    ];
    for (p, ts, name) in cases {
        match HierarchicalSmc::new(Euler::ZERO, p, ts) {
            Err(e) => assert_eq!(e.parameter(), Some(name), "{e}"),
            Ok(_) => panic!("{name}: expected a refusal"),
        }
    }
    // The key and the value the user gave, then the derived product.
    let e = HierarchicalSmc::new(Euler::ZERO, d, 0.1).unwrap_err();
    assert_eq!(
        e.to_string(),
        "`k1` = 20: k1*sin^2(c)*sample_time = 1.41615 must be below 1 at sample_time = 0.1 s \
         (the sampled S2 decay)"
    );
    let e = HierarchicalSmc::new(Euler::ZERO, SmcParams { k2: 1e308, ..d }, TS).unwrap_err();
    assert!(e.to_string().starts_with("`k2` = 1e+308: "), "{e}");
    assert!(matches!(
        HierarchicalSmc::new(Euler::new(1.2, 0.0, 0.0), d, TS),
        Err(ControlError::Infeasible {
            quantity: "goal alpha",
            ..
        })
    ));
}

#[test]
fn params_deserialise_with_number_or_auto() {
    use serde::Deserialize;
    use serde::de::IntoDeserializer;
    use serde::de::value::{Error, MapDeserializer};
    let z = |s: &str| Z2Star::deserialize(IntoDeserializer::<Error>::into_deserializer(s));
    assert_eq!(z("auto").unwrap(), Z2Star::Auto);
    assert!(z("fast").is_err());
    let n = Z2Star::deserialize(IntoDeserializer::<Error>::into_deserializer(1i64)).unwrap();
    assert_eq!(n, Z2Star::Value(1.0));
    // A table with defaults filled in, and unknown keys refused.
    let p = SmcParams::deserialize(MapDeserializer::<_, Error>::new(
        [("z2_star", 0.3), ("k1", 10.0)].into_iter(),
    ))
    .unwrap();
    assert_eq!(
        p,
        SmcParams {
            z2_star: Z2Star::Value(0.3),
            k1: 10.0,
            ..SmcParams::default()
        }
    );
    assert!(
        SmcParams::deserialize(MapDeserializer::<_, Error>::new([("k5", 1.0)].into_iter()))
            .is_err()
    );
}

#[test]
fn start_in_the_epsilon_band_goes_straight_to_s3() {
    let mut c = smc(Euler::ZERO, Z2Star::Value(0.2));
    let (trace, end) = run(&mut c, Euler::new(0.4, 0.3, 5e-4), 10.0, &none).unwrap();
    assert_eq!(trace[0].status.stage, Some(3));
    assert!(
        end.alpha.abs() < 1e-6 && end.beta.abs() < 2e-3 && end.gamma.abs() < 2e-3,
        "{end:?}"
    );
}

//! The chattering-free laws in closed loop: the implicit discretization of the sign law
//! (`ImplicitSmc`) and the super-twisting algorithm (`SuperTwistingSmc`), against the
//! Theorem's explicit law on the paper's run and on starts at the edge of the workspace.
#![allow(clippy::unwrap_used)]

mod common;

use common::{
    PAPER_START, Sample, TS, first_time_in_stage, hold_step, max_alpha_beta, none,
    paper_disturbance, run, run_with,
};
use nswrist_control::{
    ControlError, Controller, HierarchicalSmc, ImplicitSmc, SmcParams, SuperTwistingParams,
    SuperTwistingSmc, Z2Star,
};
use nswrist_geometry::Euler;
use proptest::prelude::*;

fn implicit(params: SmcParams) -> ImplicitSmc {
    ImplicitSmc::new(Euler::ZERO, params, TS).unwrap()
}

fn twisting(params: SuperTwistingParams) -> SuperTwistingSmc {
    SuperTwistingSmc::new(Euler::ZERO, params, TS).unwrap()
}

/// Over t ≥ `from`: max |β|, the largest step of v2 between samples, and the largest
/// |v2 + d(t − Ts/2)| (how far v2 is from minus the disturbance of the last sample).
fn tail(trace: &[Sample], from: f64) -> (f64, f64, f64) {
    let tail: Vec<&Sample> = trace.iter().filter(|s| s.t >= from).collect();
    let v2 = |s: &Sample| s.u.u2 / s.q.beta.cos();
    let beta = tail.iter().map(|s| s.q.beta.abs()).fold(0.0, f64::max);
    let step = tail
        .windows(2)
        .map(|w| (v2(w[1]) - v2(w[0])).abs())
        .fold(0.0, f64::max);
    let cancel = tail
        .iter()
        .map(|s| (v2(s) + paper_disturbance(s.t - TS / 2.0)).abs())
        .fold(0.0, f64::max);
    (beta, step, cancel)
}

/// The implicit law on the paper's run: the same stages and convergence as the explicit
/// law, β within D·Ts of its goal instead of chattering by k·Ts, and v2 equal to minus
/// the disturbance half a sample earlier, to O(Ts²).
#[test]
fn implicit_paper_run_cancels_the_disturbance_without_chattering() {
    let (trace, end) = run(
        &mut implicit(SmcParams::default()),
        PAPER_START,
        20.0,
        &paper_disturbance,
    )
    .unwrap();
    let stages: Vec<u8> = (1..=4)
        .map(|k| first_time_in_stage(&trace, k).map_or(0, |_| k))
        .collect();
    assert_eq!(stages, [1, 2, 3, 4]);
    assert!(max_alpha_beta(&trace) <= 1.0);
    assert!(end.alpha.abs() < 1e-6 && end.gamma.abs() < 2e-3, "{end:?}");
    let (beta, step, cancel) = tail(&trace, 10.0);
    println!("implicit: max |beta| {beta:.3e}, max step of v2 {step:.3e}, |v2 + d| {cancel:.3e}");
    // |β| ≤ |∫ d over one sample| ≤ D·Ts = 2e-4.
    assert!(beta <= 0.2 * TS * 1.01, "beta {beta}");
    // v2 moves as the disturbance does: |ḋ|·Ts ≤ 2e-4 a sample, not the sign law's 2.
    assert!(step <= 0.2 * TS * 1.5, "step {step}");
    assert!(cancel <= 1e-6, "v2 + d = {cancel}");
    // The explicit law on the same run chatters by 2·k4 and leaves β within (k4 + D)·Ts.
    let (trace, _) = run(
        &mut HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), TS).unwrap(),
        PAPER_START,
        20.0,
        &paper_disturbance,
    )
    .unwrap();
    let (beta_sign, step_sign, _) = tail(&trace, 10.0);
    assert!(
        step_sign > 1.9 && beta_sign > 4.0 * beta,
        "{step_sign} {beta_sign}"
    );
}

/// Without disturbance the implicit step lands on the surface: once reached, s = 0 to
/// round-off at every sample, and S2 is the Theorem's sampled decay exactly:
/// z2 = z2* constant, so e3(k+1) = e3(k)·(1 − k1·z2*²·Ts) (u1 held over the sample).
#[test]
fn implicit_lands_on_the_surface_and_s2_is_the_exact_decay() {
    let (k1, z2s) = (20.0, 0.2);
    let mut c = implicit(SmcParams::default());
    let (trace, _) = run(&mut c, PAPER_START, 8.0, &none).unwrap();
    let s2: Vec<&Sample> = trace.iter().filter(|s| s.status.stage == Some(2)).collect();
    assert!(s2.len() > 1000, "{}", s2.len());
    for s in &s2[1..] {
        let sliding = s.status.sliding.unwrap();
        assert!(sliding.abs() < 1e-15, "t {}: s = {sliding:e}", s.t);
    }
    let rate = 1.0 - k1 * z2s * z2s * TS;
    let g0 = s2[1].q.gamma;
    let worst = s2[1..]
        .iter()
        .enumerate()
        .map(|(n, s)| ((s.q.gamma - g0 * rate.powi(n as i32)) / g0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "relative error {worst:e}");
}

/// The super-twisting law on the paper's run: the Theorem's stages, convergence, and a
/// continuous v2 after reaching (steps of order κ·Ts), whose integral cancels ρ.
#[test]
fn twisting_paper_run_is_continuous_after_reaching() {
    let mut c = twisting(SuperTwistingParams::default());
    let kappa = c.twisting_gains()[1].kappa;
    let (trace, end) = run(&mut c, PAPER_START, 20.0, &paper_disturbance).unwrap();
    for k in 1..=4 {
        assert!(first_time_in_stage(&trace, k).is_some(), "stage {k}");
    }
    assert!(max_alpha_beta(&trace) <= 1.0);
    assert!(end.alpha.abs() < 1e-6 && end.gamma.abs() < 2e-3, "{end:?}");
    let (beta, step, cancel) = tail(&trace, 12.0);
    println!(
        "twisting: max |beta| {beta:.3e}, max step of v2 {step:.3e} = {:.2} kappa Ts, |v2 + d| {cancel:.3e}",
        step / (kappa * TS)
    );
    assert!(beta < 1e-5, "beta {beta}");
    assert!(step <= 8.0 * kappa * TS, "step {step}");
    assert!(cancel < 0.02, "v2 + d = {cancel}");
    // u2 is continuous at the change of surface S2 → S3: the restart of w keeps it.
    let i = trace
        .iter()
        .position(|s| s.status.stage == Some(3))
        .unwrap();
    let jump = (trace[i].u.u2 - trace[i - 1].u.u2).abs();
    assert!(jump < 1e-12, "u2 jumps by {jump} at S3");
}

/// The guard: the super-twisting law passes each stage's surface by at most one sample of
/// the explicit law's travel, (k + D)·Ts in sin β. (Without the guard the paper's run
/// passes the S1 surface by 2.3e-3 at every Ts from 4 to 0.25 ms; measured.)
#[test]
fn twisting_overshoot_is_one_sample_of_travel() {
    for ts in [1e-3, 2.5e-4] {
        let mut c = SuperTwistingSmc::new(Euler::ZERO, SuperTwistingParams::default(), ts).unwrap();
        let (mut over, mut last, mut side) = (0.0f64, 0u8, 0.0);
        run_with(&mut c, PAPER_START, 12.0, ts, &paper_disturbance, |s| {
            let (stage, sliding) = (s.status.stage.unwrap(), s.status.sliding.unwrap());
            // The side each surface is approached from: S1's at the start, S3's at its entry.
            if last == 0 || (stage == 3 && last != 3) {
                side = sliding.signum();
            }
            over = over.max(-side * sliding);
            last = stage;
        })
        .unwrap();
        println!("twisting at {ts}: overshoot {over:.3e}");
        assert!(over > 0.0 && over <= 1.2 * ts, "overshoot {over} at {ts}");
    }
}

/// The sampled accuracy of the super-twisting law: max |s| in S4 falls as Ts² (Levant
/// 1993); the explicit law's only as Ts.
#[test]
fn twisting_accuracy_is_second_order_in_the_sample_period() {
    let s4_size = |ts: f64, twist: bool| {
        let params = SmcParams {
            epsilon: 0.1 * ts,
            ..SmcParams::default()
        };
        let mut c: Box<dyn Controller> = if twist {
            Box::new(
                SuperTwistingSmc::new(
                    Euler::ZERO,
                    SuperTwistingParams {
                        gains: params,
                        ..SuperTwistingParams::default()
                    },
                    ts,
                )
                .unwrap(),
            )
        } else {
            Box::new(HierarchicalSmc::new(Euler::ZERO, params, ts).unwrap())
        };
        let mut worst = 0.0f64;
        run_with(c.as_mut(), PAPER_START, 24.0, ts, &paper_disturbance, |s| {
            if s.t >= 18.0 {
                assert_eq!(s.status.stage, Some(4), "t {}", s.t);
                worst = worst.max(s.status.sliding.unwrap().abs());
            }
        })
        .unwrap();
        worst
    };
    let (coarse, fine) = (s4_size(2e-3, true), s4_size(1e-3, true));
    let order = (coarse / fine).log2();
    println!("twisting: max |s| {coarse:.3e} at 2 ms, {fine:.3e} at 1 ms: order {order:.2}");
    assert!(order > 1.7, "order {order}");
    let (coarse, fine) = (s4_size(2e-3, false), s4_size(1e-3, false));
    let order = (coarse / fine).log2();
    assert!((order - 1.0).abs() < 0.3, "sign law order {order}");
}

/// The workspace at its edge: z2* with |z2d + z2*| = sin c exactly (which eq. 24 admits),
/// from β near −c, a disturbance near the bound. β passes asin(sin c) = c by at most one
/// sample of travel, as the explicit law.
#[test]
fn workspace_edge_is_kept_within_one_sample() {
    let c = 1.0f64;
    let z2s = c.sin();
    let start = Euler::new(0.9, -0.95, 0.5);
    let d = |t: f64| 0.8 * (3.0 * t).sin();
    let gains = SmcParams {
        z2_star: Z2Star::Value(z2s),
        ..SmcParams::default()
    };
    let one_sample = (1.0 / c.cos() + 0.8) * TS;
    let mut laws: Vec<(&str, Box<dyn Controller>)> = vec![
        (
            "explicit",
            Box::new(HierarchicalSmc::new(Euler::ZERO, gains, TS).unwrap()),
        ),
        ("implicit", Box::new(implicit(gains))),
        (
            "twisting",
            Box::new(twisting(SuperTwistingParams {
                gains,
                disturbance_bound: 0.8,
                disturbance_rate_bound: 2.4,
            })),
        ),
    ];
    for (name, law) in &mut laws {
        let mut max_beta = 0.0f64;
        run_with(law.as_mut(), start, 6.0, TS, &d, |s| {
            max_beta = max_beta.max(s.q.beta.abs());
        })
        .unwrap();
        println!("{name}: max |beta| - c = {:.3e}", max_beta - c);
        assert!(max_beta <= c + one_sample, "{name}: {max_beta}");
    }
}

/// The super-twisting gains are refused by name outside their conditions.
#[test]
fn twisting_parameters_are_refused_by_name() {
    let refused = |p: SuperTwistingParams| SuperTwistingSmc::new(Euler::ZERO, p, TS).unwrap_err();
    let e = refused(SuperTwistingParams {
        disturbance_bound: 1.0,
        ..SuperTwistingParams::default()
    });
    assert_eq!(e.parameter(), Some("disturbance_bound"), "{e}");
    let e = refused(SuperTwistingParams {
        disturbance_bound: 0.0,
        ..SuperTwistingParams::default()
    });
    assert_eq!(e.parameter(), Some("disturbance_bound"), "{e}");
    let e = refused(SuperTwistingParams {
        disturbance_rate_bound: f64::NAN,
        ..SuperTwistingParams::default()
    });
    assert_eq!(e.parameter(), Some("disturbance_rate_bound"), "{e}");
    // κ·Ts ≥ k: the integral would cross the whole input range in one sample.
    let e = refused(SuperTwistingParams {
        disturbance_rate_bound: 600.0,
        ..SuperTwistingParams::default()
    });
    assert!(
        matches!(
            e,
            ControlError::TooFastForSampleTime {
                parameter: "disturbance_rate_bound",
                ..
            }
        ),
        "{e}"
    );
    // The gains of the Theorem's law are checked as for it.
    let e = refused(SuperTwistingParams {
        gains: SmcParams {
            k3: -1.0,
            ..SmcParams::default()
        },
        ..SuperTwistingParams::default()
    });
    assert_eq!(e.parameter(), Some("k3"), "{e}");
}

/// A disturbance at 0.8·k, fast, and the laws still converge from random starts where
/// the explicit law does, inside the workspace.
fn converges(
    law: &mut dyn Controller,
    start: Euler,
    d: &dyn Fn(f64) -> f64,
) -> Result<Euler, ControlError> {
    let mut max_ab = 0.0f64;
    let end = run_with(law, start, 20.0, TS, d, |s| {
        max_ab = max_ab.max(s.q.alpha.abs().max(s.q.beta.abs()));
    })?;
    assert!(
        max_ab <= 1.0 + (1.0 / 1f64.cos() + 1.0) * TS,
        "max |alpha|, |beta| {max_ab}"
    );
    Ok(end)
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 24,
        rng_seed: proptest::test_runner::RngSeed::Fixed(26),
        ..ProptestConfig::default()
    })]

    /// Random starts, gains and disturbances within the bound: both laws converge (to
    /// 2e-3 rad) wherever the auto z2* exists, without leaving the workspace.
    #[test]
    fn both_laws_converge_under_bounded_disturbances(
        alpha in -0.95f64..0.95,
        beta in -0.95f64..0.95,
        gamma in -0.5f64..0.5,
        k in 1.0f64..2.0,
        share in 0.0f64..0.8,
        omega in 0.2f64..3.0,
        phase in 0.0f64..std::f64::consts::TAU,
    ) {
        let start = Euler::new(alpha, beta, gamma);
        let gains = SmcParams { z2_star: Z2Star::Auto, k3: k, k4: k, ..SmcParams::default() };
        let amplitude = share * k;
        let d = move |t: f64| amplitude * (omega * t + phase).sin();
        let mut laws: [Box<dyn Controller>; 2] = [
            Box::new(ImplicitSmc::new(Euler::ZERO, gains, TS).unwrap()),
            Box::new(SuperTwistingSmc::new(Euler::ZERO, SuperTwistingParams {
                gains,
                disturbance_bound: 0.8 * k,
                disturbance_rate_bound: 0.8 * k * 3.0,
            }, TS).unwrap()),
        ];
        for law in &mut laws {
            match converges(law.as_mut(), start, &d) {
                Ok(end) => prop_assert!(
                    end.alpha.abs().max(end.beta.abs()).max(end.gamma.abs()) <= 2e-3,
                    "{} from {start:?}: {end:?}", law.name()
                ),
                Err(ControlError::NoSinglePass { .. }) => {}
                Err(e) => prop_assert!(false, "{}: {e}", law.name()),
            }
        }
    }
}

/// The held sample of the harness at the state, for the doc claim that the implicit law
/// needs no iteration: one call, and the next state is on the surface.
#[test]
fn one_call_one_sample() {
    let mut c = implicit(SmcParams::default());
    let q = Euler::new(0.3, 0.2f64.asin() - 3e-4, 0.05);
    let u = c.control(0.0, &q).unwrap();
    let next = hold_step(&q, u.to_euler_input(q.beta).unwrap(), 0.0, TS, &none);
    assert!((next.beta.sin() - 0.2).abs() < 1e-15);
}

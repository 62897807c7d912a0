//! The σ-process controller on the corrected eq. 20.

mod common;

use common::{PAPER_START, TS, none, paper_disturbance, run};
use nswrist_control::{ControlError, Controller, Discontinuous, DiscontinuousParams};
use nswrist_geometry::Euler;

fn paper() -> Discontinuous {
    Discontinuous::new(Euler::ZERO, DiscontinuousParams::default(), TS).expect("valid parameters")
}

#[test]
fn gains_place_the_poles_of_the_corrected_subsystem() {
    let k = 0.5;
    let [k1, k2] = paper().gains();
    // Closed loop of ẇ2 = k(w2 − w3), ẇ3 = −K1 w2 − K2 w3: [[k, −k], [−K1, −K2]].
    let (trace, det) = (k - k2, -k * k2 - k * k1);
    assert!((trace - (-3.0)).abs() < 1e-12, "trace {trace}");
    assert!((det - 2.0).abs() < 1e-12, "det {det}");
    assert_eq!([k1, k2], [-7.5, 3.5]);
}

#[test]
fn w2_decays_at_the_slowest_placed_pole() {
    // On the real plant w2 = e3/e1 decays like exp(p1·t) = exp(−t). The printed eq. 20
    // (ẇ2 = k·w1 − k·w2, w3 absent) would predict w2 driven by w1 = e1 ~ exp(−k·t), i.e. a
    // log-slope of −k = −0.5.
    let (trace, _) = run(&mut paper(), PAPER_START, 12.0, &none).unwrap();
    let w2_at = |t: f64| {
        let s = trace.iter().find(|s| s.t >= t).unwrap();
        (s.q.gamma / s.q.alpha).abs()
    };
    let slope = (w2_at(11.0).ln() - w2_at(7.0).ln()) / 4.0;
    println!("discontinuous: log-slope of |w2| over 7..11 s = {slope:.4} 1/s");
    assert!((slope - -1.0).abs() < 0.05, "slope {slope}");
    assert!((slope - -0.5).abs() > 0.4);
}

#[test]
fn paper_run_alpha_gamma_converge_beta_oscillates() {
    let (trace, end) = run(&mut paper(), PAPER_START, 20.0, &paper_disturbance).unwrap();
    assert!(end.alpha.abs() < 1e-3, "alpha {}", end.alpha);
    assert!(end.gamma.abs() < 1e-3, "gamma {}", end.gamma);
    // β does not converge: it keeps a bounded oscillation driven by the disturbance.
    let tail = trace.iter().filter(|s| s.t > 12.0);
    let (lo, hi) = tail.fold((f64::MAX, f64::MIN), |(lo, hi), s| {
        (lo.min(s.q.beta), hi.max(s.q.beta))
    });
    let amplitude = (hi - lo) / 2.0;
    println!(
        "discontinuous: beta oscillation over t > 12 s: [{lo:.4}, {hi:.4}], amplitude {amplitude:.4} rad"
    );
    assert!(
        amplitude > 0.05 && amplitude < 0.09,
        "amplitude {amplitude}"
    );
    assert!(hi > 0.05 && lo < -0.05);
}

#[test]
fn without_disturbance_everything_converges() {
    let (_, end) = run(&mut paper(), PAPER_START, 20.0, &none).unwrap();
    assert!(
        end.alpha.abs() < 1e-3 && end.beta.abs() < 1e-3 && end.gamma.abs() < 1e-3,
        "{end:?}"
    );
}

#[test]
fn non_zero_goal_and_back() {
    let goal = Euler::new(0.3, -0.2, 0.4);
    let mut to_goal = Discontinuous::new(goal, DiscontinuousParams::default(), TS).unwrap();
    let (_, end) = run(&mut to_goal, PAPER_START, 20.0, &none).unwrap();
    for (x, xd) in [(end.alpha, 0.3), (end.beta, -0.2), (end.gamma, 0.4)] {
        assert!((x - xd).abs() < 1e-3, "{end:?}");
    }
    // Back to zero from the goal: e3/e1 = 0.4/0.3 = 1.33, so w2 could only decay after
    // sin β = e2 had passed 1.33. The σ-process cannot do it; start() says so.
    let mut back = paper();
    match back.start(0.0, &goal) {
        Err(ControlError::Infeasible { value, limit, .. }) => {
            assert!((value - 0.4 / 0.3).abs() < 1e-12 && limit == 1.0);
        }
        other => panic!("expected Infeasible, got {other:?}"),
    }
    // A nearby feasible return (γ smaller) does converge.
    let (_, end) = run(&mut paper(), Euler::new(0.3, -0.2, 0.1), 20.0, &none).unwrap();
    assert!(
        end.alpha.abs() < 1e-3 && end.beta.abs() < 1e-3 && end.gamma.abs() < 1e-3,
        "{end:?}"
    );
}

#[test]
fn e1_zero_at_start_is_refused_unless_at_goal() {
    let mut c = paper();
    assert_eq!(
        c.start(0.0, &Euler::new(0.0, 0.3, 0.2)),
        Err(ControlError::SigmaUndefinedAtStart { e1: 0.0 })
    );
    // Also through control() without start():
    let mut c = paper();
    assert!(matches!(
        c.control(0.0, &Euler::new(0.0, 0.3, 0.2)),
        Err(ControlError::SigmaUndefinedAtStart { .. })
    ));
    // Already at the goal: nothing to do, u = 0.
    let mut c = paper();
    c.start(0.0, &Euler::ZERO).unwrap();
    let u = c.control(0.0, &Euler::ZERO).unwrap();
    assert_eq!((u.u1, u.u2), (0.0, 0.0));
}

#[test]
fn tiny_e1_does_not_divide() {
    // |e1| below the floor with e3 ≠ 0: the w2 term is dropped, the input stays finite.
    let mut c = paper();
    c.start(0.0, &PAPER_START).unwrap();
    let u = c.control(1.0, &Euler::new(1e-14, 0.1, 1e-3)).unwrap();
    assert!(u.u1.is_finite() && u.u2.is_finite() && u.u2.abs() < 1.0);
    assert!(c.is_frozen());
    assert_eq!(c.status().stage, Some(2));
}

#[test]
fn invalid_parameters_are_refused_by_name() {
    let goal = Euler::ZERO;
    let cases: [(DiscontinuousParams, f64, &str); 7] = [
        (
            DiscontinuousParams {
                k: 0.0,
                ..Default::default()
            },
            TS,
            "k",
        ),
        (
            DiscontinuousParams {
                k: f64::NAN,
                ..Default::default()
            },
            TS,
            "k",
        ),
        (
            DiscontinuousParams {
                poles: [1.0, -2.0],
                ..Default::default()
            },
            TS,
            "poles[0]",
        ),
        (
            DiscontinuousParams {
                poles: [-1.0, f64::INFINITY],
                ..Default::default()
            },
            TS,
            "poles[1]",
        ),
        (
            DiscontinuousParams {
                poles: [-1.0, -1.0],
                ..Default::default()
            },
            TS,
            "poles",
        ),
        (DiscontinuousParams::default(), 0.0, "sample_time"),
        (
            DiscontinuousParams {
                poles: [-1.0, -2000.0],
                ..Default::default()
            },
            TS,
            "poles[1]",
        ),
    ];
    for (p, ts, name) in cases {
        match Discontinuous::new(goal, p, ts) {
            Err(e) => assert_eq!(e.parameter(), Some(name), "{e}"),
            Ok(_) => panic!("{name}: expected a refusal"),
        }
    }
}

#[test]
fn object_safe_and_named() {
    let c: Box<dyn Controller + Send> = Box::new(paper());
    assert_eq!(c.name(), "discontinuous");
}

/// The σ-process has a continuous-time form without states of its own (memoryless), so
/// a continuous run integrates none for it; the switching laws have none at all.
#[test]
fn the_sigma_process_is_memoryless_in_continuous_time() {
    use nswrist_control::{ControllerSpec, names};
    assert_eq!(paper().continuous_states(), Some(0));
    let smc = ControllerSpec::default_for(names::HIERARCHICAL_SMC).unwrap();
    let law: nswrist_control::Law<nswrist_plan::Plan> = smc.build(Euler::ZERO, 1e-3, None).unwrap();
    assert_eq!(law.continuous_states(), None);
}

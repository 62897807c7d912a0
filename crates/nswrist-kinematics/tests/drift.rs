//! The orders of the two forward-kinematics methods, and the "Done when" numbers, on a
//! smooth nonholonomic motion whose truth is a fine RK4 of the Euler kinematics (eq. 16).
// Tests may unwrap; clippy's `allow-unwrap-in-tests` does not reach the helper
// functions of an integration test, hence the attribute.
#![allow(clippy::unwrap_used)]

mod common;

use common::{FINE_STEP, run, truth, truth_with_step};
use nswrist_kinematics::FkMethod;
use nswrist_kinematics::orientation_error;

/// Final errors at sample periods T, T/2, T/4 over 10 s.
fn errors(method: FkMethod, periods: [f64; 3]) -> [f64; 3] {
    let truth = truth(10.0);
    periods.map(|t| {
        let stride = (t / FINE_STEP).round() as usize;
        run(&truth, stride, method).unwrap().final_error
    })
}

#[test]
fn the_truth_is_exact_to_round_off() {
    // Halving the RK4 step changes the final orientation by round-off only, so the
    // errors measured below (down to ~4e-13 rad) are the estimator's.
    let fine = truth(10.0);
    let finer = truth_with_step(10.0, FINE_STEP / 2.0);
    let a = fine.last().unwrap().rotation();
    let b = finer.last().unwrap().rotation();
    let diff = orientation_error(&a, &b);
    println!("truth: h vs h/2 differ by {diff:e} rad");
    assert!(diff < 1e-13, "{diff:e}");
}

#[test]
fn screw_drift_is_second_order() {
    // Errors ~1e-6 to 1e-5 rad here, far above round-off (~1e-13).
    let e = errors(FkMethod::Screw, [0.02, 0.01, 0.005]);
    let ratios = [e[0] / e[1], e[1] / e[2]];
    println!("screw: errors {e:?}, ratios {ratios:?}");
    for r in ratios {
        assert!(
            (3.0..5.0).contains(&r),
            "screw ratios {ratios:?} (errors {e:?})"
        );
    }
}

#[test]
fn magnus_drift_is_third_order() {
    let e = errors(FkMethod::Magnus, [0.02, 0.01, 0.005]);
    let ratios = [e[0] / e[1], e[1] / e[2]];
    println!("magnus: errors {e:?}, ratios {ratios:?}");
    for r in ratios {
        assert!(
            (6.0..10.0).contains(&r),
            "magnus ratios {ratios:?} (errors {e:?})"
        );
    }
}

#[test]
fn ten_seconds_at_one_kilohertz() {
    // Done when: screw within 1e-7 rad, magnus within 1e-9 rad of the truth at the end.
    let truth = truth(10.0);
    let stride = (1e-3 / FINE_STEP).round() as usize;
    let screw = run(&truth, stride, FkMethod::Screw).unwrap();
    let magnus = run(&truth, stride, FkMethod::Magnus).unwrap();
    println!("1 kHz, 10 s: screw {screw:?}");
    println!("1 kHz, 10 s: magnus {magnus:?}");
    assert!(screw.final_error < 1e-7, "{screw:?}");
    assert!(magnus.final_error < 1e-9, "{magnus:?}");
    // Magnus gains well over an order of magnitude at the same cost.
    assert!(magnus.final_error < screw.final_error / 30.0);
    // Newton from the previous increment: one or two iterations per step.
    for r in [screw, magnus] {
        assert!(r.max_iterations <= 2, "{r:?}");
        assert!(r.mean_iterations <= 1.5, "{r:?}");
    }
}

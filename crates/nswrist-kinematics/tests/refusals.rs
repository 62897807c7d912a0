//! Every refusal of the estimator is a typed error, and after each one the estimator is
//! exactly as it was: the last good estimate is kept and it still works.
// Tests may unwrap; clippy's `allow-unwrap-in-tests` does not reach the helper
// functions of an integration test, hence the attribute.
#![allow(clippy::unwrap_used)]

use nalgebra::{Rotation3, Vector2, Vector3};
use nswrist_geometry::{Euler, Geometry, GeometryError};
use nswrist_kinematics::{
    Estimator, EstimatorOptions, FkMethod, Jacobian, KinematicsError, MAX_CONDITION, limb_lengths,
    orientation_error,
};

const START: Euler = Euler::new(0.3, -0.2, 0.4);

fn estimator(method: FkMethod, options: EstimatorOptions) -> Estimator {
    Estimator::new(Geometry::default(), START.rotation(), method, options).unwrap()
}

/// An estimator that has already taken two good steps (so it has a previous increment).
fn warmed_up(method: FkMethod) -> (Estimator, Rotation3<f64>) {
    let geometry = Geometry::default();
    let mut est = estimator(method, EstimatorOptions::default());
    let mut truth = START.rotation();
    for _ in 0..2 {
        truth = Rotation3::new(Vector3::new(1e-3, -5e-4, 0.0)) * truth;
        est.update(&limb_lengths(&geometry, &truth)).unwrap();
    }
    (est, truth)
}

/// `lengths` must be refused with an error matching `check`, leaving `est` unchanged;
/// a good sample afterwards is still tracked.
fn assert_refused(
    est: &mut Estimator,
    truth: &Rotation3<f64>,
    lengths: Vector2<f64>,
    check: impl FnOnce(&KinematicsError) -> bool,
) {
    let before = est.clone();
    let err = est.update(&lengths).unwrap_err();
    assert!(check(&err), "unexpected error {err:?}");
    assert_eq!(*est, before, "the estimator changed on {err:?}");
    // The message names what went wrong; the estimator is still usable.
    assert!(!err.to_string().is_empty());
    let next = Rotation3::new(Vector3::new(1e-3, -5e-4, 0.0)) * truth;
    let lengths = limb_lengths(est.geometry(), &next);
    est.update(&lengths).unwrap();
    assert!(orientation_error(est.rotation(), &next) < 1e-11);
}

#[test]
fn non_finite_lengths_are_refused() {
    for method in FkMethod::ALL {
        let (mut est, truth) = warmed_up(method);
        let d = limb_lengths(est.geometry(), &truth);
        for (bad, limb) in [
            (Vector2::new(f64::NAN, d[1]), 1),
            (Vector2::new(d[0], f64::INFINITY), 2),
            (Vector2::new(f64::NEG_INFINITY, f64::NAN), 1),
        ] {
            let (mut e, t) = (est.clone(), truth);
            assert_refused(&mut e, &t, bad, |err| {
                *err == KinematicsError::NonFiniteLength { limb }
            });
        }
        // The original is untouched too.
        est.update(&d).unwrap();
    }
}

#[test]
fn lengths_no_orientation_gives_are_refused() {
    let (mut est, truth) = warmed_up(FkMethod::Magnus);
    let d = limb_lengths(est.geometry(), &truth);
    let g = Geometry::default();
    let max = g.base_joint(1).norm() + g.platform_joint(1).norm();
    let min = (g.base_joint(0).norm() - g.platform_joint(0).norm()).abs();
    assert_refused(
        &mut est,
        &truth,
        Vector2::new(d[0], max + 1e-6),
        |err| matches!(err, KinematicsError::Unreachable { limb: 2, max: m, .. } if (m - max).abs() < 1e-15),
    );
    let (mut est, truth) = warmed_up(FkMethod::Magnus);
    assert_refused(
        &mut est,
        &truth,
        Vector2::new(min - 1e-6, d[1]),
        |err| matches!(err, KinematicsError::Unreachable { limb: 1, min: m, .. } if (m - min).abs() < 1e-15),
    );
    let (mut est, truth) = warmed_up(FkMethod::Screw);
    assert_refused(&mut est, &truth, Vector2::new(0.0, -1.0), |err| {
        matches!(err, KinematicsError::Unreachable { limb: 1, .. })
    });
}

#[test]
fn a_jump_in_the_readings_is_refused() {
    for method in FkMethod::ALL {
        // A 5 cm jump of limb 1 in one sample: no orientation within 0.1 rad reaches it.
        let (mut est, truth) = warmed_up(method);
        let d = limb_lengths(est.geometry(), &truth);
        assert_refused(
            &mut est,
            &truth,
            d + Vector2::new(0.05, 0.0),
            |err| matches!(err, KinematicsError::IncrementTooLarge { angle, max } if *angle > *max && *max == 0.1),
        );
        // Reachable lengths of a pose 0.3 rad away are refused too: the method is local.
        let (mut est, truth) = warmed_up(method);
        let far = Rotation3::new(Vector3::new(0.0, 0.3, 0.0)) * truth;
        let lengths = limb_lengths(est.geometry(), &far);
        assert_refused(&mut est, &truth, lengths, |err| {
            matches!(err, KinematicsError::IncrementTooLarge { .. })
        });
    }
}

#[test]
fn a_larger_bound_accepts_what_the_default_refuses() {
    // The 0.3 rad step above is refused by the bound, not by the solver.
    let options = EstimatorOptions {
        max_increment: 0.5,
        ..EstimatorOptions::default()
    };
    let mut est = estimator(FkMethod::Screw, options);
    let far = Rotation3::new(Vector3::new(0.0, 0.3, 0.0)) * START.rotation();
    let lengths = limb_lengths(est.geometry(), &far);
    let step = est.update(&lengths).unwrap();
    assert!(orientation_error(est.rotation(), &far) < 1e-12, "{step:?}");
}

#[test]
fn non_convergence_is_refused() {
    // One Newton iteration from zero on a 0.05 rad step leaves an error ~|φ|² ≈ 1e-3 rad.
    let options = EstimatorOptions {
        max_iterations: 1,
        length_tolerance: 1e-15,
        ..EstimatorOptions::default()
    };
    let mut est = estimator(FkMethod::Magnus, options);
    let truth = START.rotation();
    let big = Rotation3::new(Vector3::new(0.03, 0.04, 0.0)) * truth;
    let before = est.clone();
    let lengths = limb_lengths(est.geometry(), &big);
    let err = est.update(&lengths).unwrap_err();
    match err {
        KinematicsError::NotConverged {
            iterations,
            residual,
        } => {
            assert_eq!(iterations, 1);
            assert!(residual > 1e-6 && residual < 1e-2, "residual {residual:e}");
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
    assert_eq!(est, before);
    // With the default options the same step converges, in a few iterations.
    let mut ok = estimator(FkMethod::Magnus, EstimatorOptions::default());
    let step = ok.update(&lengths).unwrap();
    assert!(step.iterations >= 2 && step.iterations <= 5, "{step:?}");
}

/// A pose where the horizontal block of N is singular, by bisection in α on β = γ = 0
/// (det < 0 at α = 1.5 as at home, > 0 at α = 1.75 for the default geometry).
fn singular_pose(g: &Geometry) -> Rotation3<f64> {
    let det = |a: f64| {
        let n = Jacobian::at(g, &Euler::new(a, 0.0, 0.0).rotation()).n();
        n[(0, 0)] * n[(1, 1)] - n[(0, 1)] * n[(1, 0)]
    };
    let (mut lo, mut hi) = (1.5, 1.75);
    assert!(det(lo) < 0.0 && det(hi) > 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if det(mid) < 0.0 { lo = mid } else { hi = mid }
    }
    Euler::new(lo, 0.0, 0.0).rotation()
}

#[test]
fn a_singular_newton_matrix_is_refused() {
    let g = Geometry::default();
    let singular = singular_pose(&g);
    let mut est = Estimator::new(
        g.clone(),
        singular,
        FkMethod::Screw,
        EstimatorOptions::default(),
    )
    .unwrap();
    let before = est.clone();
    let near = Rotation3::new(Vector3::new(1e-3, 1e-3, 0.0)) * singular;
    let err = est.update(&limb_lengths(&g, &near)).unwrap_err();
    assert!(
        matches!(err, KinematicsError::SingularJacobian { condition } if condition > MAX_CONDITION),
        "{err:?}"
    );
    assert_eq!(est, before);
}

#[test]
fn invalid_options_name_the_option() {
    let bad = EstimatorOptions {
        max_increment: -0.1,
        ..EstimatorOptions::default()
    };
    let err = Estimator::new(
        Geometry::default(),
        Rotation3::identity(),
        FkMethod::Screw,
        bad,
    )
    .unwrap_err();
    assert!(matches!(
        err,
        KinematicsError::InvalidOption {
            option: "max_increment",
            ..
        }
    ));
    assert!(err.to_string().contains("`max_increment`"), "{err}");
}

/// max_increment lies in the open interval (0, π/2): both ends are refused, the largest
/// value below π/2 is accepted.
#[test]
fn max_increment_interval_is_open() {
    let with = |max_increment: f64| EstimatorOptions {
        max_increment,
        ..EstimatorOptions::default()
    };
    let half_pi = std::f64::consts::FRAC_PI_2;
    for bad in [0.0, half_pi, f64::NAN] {
        let err = with(bad).validate().unwrap_err();
        assert!(
            matches!(
                err,
                KinematicsError::InvalidOption {
                    option: "max_increment",
                    ..
                }
            ),
            "{bad}: {err:?}"
        );
    }
    with(f64::from_bits(half_pi.to_bits() - 1))
        .validate()
        .unwrap();
    with(f64::MIN_POSITIVE).validate().unwrap();
}

#[test]
fn gimbal_lock_comes_up_from_the_geometry_layer() {
    let r = Euler::new(0.0, std::f64::consts::FRAC_PI_2, 0.0).rotation();
    let est = Estimator::new(
        Geometry::default(),
        r,
        FkMethod::Screw,
        EstimatorOptions::default(),
    )
    .unwrap();
    assert!(matches!(
        est.euler(),
        Err(KinematicsError::Geometry(GeometryError::GimbalLock { .. }))
    ));
}

//! IK then FK round trips over the workspace |α|, |β|, |γ| ≤ 1 rad.
// Tests may unwrap; clippy's `allow-unwrap-in-tests` does not reach the helper
// functions of an integration test, hence the attribute.
#![allow(clippy::unwrap_used)]

use nalgebra::{Rotation3, Vector3};
use nswrist_geometry::{Euler, Geometry};
use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths, orientation_error};
use proptest::prelude::*;

fn pose() -> impl Strategy<Value = Euler> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(a, b, g)| Euler::new(a, b, g))
}

/// A horizontal increment (axis in the base xy plane) of at most 0.05 rad.
fn horizontal_increment() -> impl Strategy<Value = Vector3<f64>> {
    (0.0..std::f64::consts::TAU, 0.0..0.05f64)
        .prop_map(|(dir, angle)| Vector3::new(dir.cos(), dir.sin(), 0.0) * angle)
}

fn method() -> impl Strategy<Value = FkMethod> {
    prop_oneof![Just(FkMethod::Screw), Just(FkMethod::Magnus)]
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 256,
        rng_seed: proptest::test_runner::RngSeed::Fixed(50),
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::WithSource("proptest-regressions"),
        )),
        ..ProptestConfig::default()
    })]

    #[test]
    fn fk_recovers_a_horizontal_increment(
        previous in pose(), phi in horizontal_increment(), method in method()
    ) {
        // From a fresh start the Magnus term is zero (no previous increment), so both
        // methods model a purely horizontal increment exactly.
        let geometry = Geometry::default();
        let start = previous.rotation();
        let truth = Rotation3::new(phi) * start;
        let mut est = Estimator::new(geometry.clone(), start, method, EstimatorOptions::default())
            .unwrap();
        let step = est.update(&limb_lengths(&geometry, &truth)).unwrap();
        let error = orientation_error(est.rotation(), &truth);
        prop_assert!(error < 1e-12, "error {error:e} after {step:?}");
        prop_assert!((step.increment - phi).norm() < 1e-12);
        prop_assert_eq!(step.increment.z, 0.0);
        prop_assert!(step.residual <= 1e-14);
        // Newton from zero on a ≤ 0.05 rad increment: quadratic, a handful of iterations.
        prop_assert!(step.iterations <= 5, "{step:?}");
        prop_assert_eq!(est.max_iterations_used(), step.iterations);
    }

    #[test]
    fn fk_tracks_a_sequence_of_horizontal_increments(
        start in pose(), phis in proptest::collection::vec(horizontal_increment(), 1..8)
    ) {
        // Screw models every horizontal increment exactly, so a chain of them is followed
        // with no drift at all, whatever its length.
        let geometry = Geometry::default();
        let mut truth = start.rotation();
        let mut est = Estimator::new(
            geometry.clone(), truth, FkMethod::Screw, EstimatorOptions::default(),
        ).unwrap();
        for phi in &phis {
            truth = Rotation3::new(*phi) * truth;
            est.update(&limb_lengths(&geometry, &truth)).unwrap();
        }
        let error = orientation_error(est.rotation(), &truth);
        prop_assert!(error < 1e-12 * phis.len() as f64, "error {error:e}");
    }
}

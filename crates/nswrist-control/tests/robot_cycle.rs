//! `RobotCycle::step` allocates nothing per sample, for every rate command and FK method.
#![allow(clippy::unwrap_used)]

use nswrist_control::{
    Actuators, Controller, HierarchicalSmc, RateCommand, RobotCycle, SmcParams, Stage,
};
use nswrist_geometry::{Euler, Geometry};
use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths};

// `allocation_counter` is the global allocator of this test binary and counts per thread:
// the harness's own threads never enter a count.

#[test]
fn a_sample_of_the_robot_cycle_allocates_nothing() {
    let (geometry, q0, ts) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1), 1e-3);
    let r0 = q0.rotation();
    for command in [RateCommand::Secant, RateCommand::Tangent] {
        for method in FkMethod::ALL {
            let estimator =
                Estimator::new(geometry.clone(), r0, method, EstimatorOptions::default()).unwrap();
            let mut controller =
                HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), ts).unwrap();
            controller.start(0.0, &q0).unwrap();
            let actuators = Actuators::new([0.15, 0.60], 1.0).unwrap();
            let mut robot = RobotCycle::new(estimator, controller, command, actuators, ts).unwrap();
            let mut readings = limb_lengths(&geometry, &r0);
            let counted = allocation_counter::measure(|| {
                // 8 s: through S1, S2 and into S3 of the Theorem.
                for k in 0..8000 {
                    let c = robot.step(k as f64 * ts, &readings).unwrap();
                    readings += c.rates * ts;
                }
            });
            assert_eq!(counted.count_total, 0, "{command:?}, {method:?}");
            // The counter counts: a Vec allocates once.
            let counted = allocation_counter::measure(|| {
                std::hint::black_box(vec![1u8; 16]);
            });
            assert_eq!(counted.count_total, 1);
            assert!(robot.controller().stage().number() >= Stage::S3.number());
            assert_eq!(robot.samples(), 8000);
        }
    }
}

/// The first sample reads the known start (no FK update: any readings give the start's
/// estimate), later ones follow the readings; a failed FK keeps the last good estimate
/// and reports the estimator, without calling the controller.
/// The drive-fault guard's path allocates nothing either, through a stuck limb (held,
/// probed, cleared).
#[test]
fn a_guarded_sample_allocates_nothing() {
    let (geometry, q0, ts) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1), 1e-3);
    let r0 = q0.rotation();
    let estimator = Estimator::new(
        geometry.clone(),
        r0,
        FkMethod::Magnus,
        EstimatorOptions::default(),
    )
    .unwrap();
    let mut controller = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), ts).unwrap();
    controller.start(0.0, &q0).unwrap();
    let actuators = Actuators::new([0.15, 0.60], 1.0).unwrap();
    let mut robot = RobotCycle::new(estimator, controller, RateCommand::Secant, actuators, ts)
        .unwrap()
        .with_drive_guard(nswrist_control::DriveGuardParams::default())
        .unwrap();
    let mut readings = limb_lengths(&geometry, &r0);
    let mut held = 0;
    let counted = allocation_counter::measure(|| {
        for k in 0..2000 {
            let c = robot.step(k as f64 * ts, &readings).unwrap();
            held += usize::from(c.drive.fault);
            let mut travel = c.rates * ts;
            // Limb 1 stuck from 1.0 s to 1.05 s.
            if (1000..1050).contains(&k) {
                travel[0] = 0.0;
            }
            readings += travel;
        }
    });
    assert_eq!(counted.count_total, 0);
    assert!((48..=50).contains(&held), "{held}");
}

#[test]
fn the_first_sample_is_the_start_and_failures_name_their_block() {
    let (geometry, q0, ts) = (Geometry::default(), Euler::new(0.3, 0.2, 0.1), 1e-3);
    let estimator = Estimator::new(
        geometry.clone(),
        q0.rotation(),
        FkMethod::Magnus,
        EstimatorOptions::default(),
    )
    .unwrap();
    let controller = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), ts).unwrap();
    let actuators = Actuators::new([0.15, 0.60], 1.0).unwrap();
    let mut robot =
        RobotCycle::new(estimator, controller, RateCommand::Secant, actuators, ts).unwrap();
    let far = nalgebra::Vector2::new(0.55, 0.1);
    let first = robot.step(0.0, &far).unwrap();
    assert_eq!(
        first.estimate,
        Euler::from_rotation(&q0.rotation()).unwrap()
    );
    assert!(!robot.controller().is_started() || first.status.stage.is_some());
    let e = robot.step(ts, &far).unwrap_err();
    assert!(
        matches!(e, nswrist_control::CycleError::Estimator(_)),
        "{e:?}"
    );
    assert_eq!(robot.estimator().euler().unwrap(), first.estimate);
    let bad = RobotCycle::new(
        robot.estimator().clone(),
        *robot.controller(),
        RateCommand::Secant,
        actuators,
        0.0,
    );
    assert!(bad.is_err());
}

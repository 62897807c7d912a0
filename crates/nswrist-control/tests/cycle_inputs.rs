//! `RobotCycle` at the edges of its inputs: one limb's reading missing, and the drive
//! guard refused where the readings are late.
#![allow(clippy::unwrap_used)]

use nswrist_control::{
    Actuators, DriveGuardParams, HierarchicalSmc, Predictive, PredictiveParams, RateCommand,
    RobotCycle, SmcParams,
};
use nswrist_geometry::{Euler, Geometry};
use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths};

const TS: f64 = 1e-3;

fn law() -> HierarchicalSmc {
    HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), TS).unwrap()
}

fn actuators() -> Actuators {
    Actuators::new([0.15, 0.6], 1.0).unwrap()
}

/// Either limb's reading missing is a missing sample for the incremental FK: the estimate
/// holds and the status says so, where taking the other reading alone would fail.
#[test]
fn one_missing_reading_is_a_missing_sample() {
    let (g, q0) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1));
    let d0 = limb_lengths(&g, &q0.rotation());
    for limb in 0..2 {
        let fk = Estimator::new(
            g.clone(),
            q0.rotation(),
            FkMethod::Magnus,
            EstimatorOptions::default(),
        )
        .unwrap();
        let mut cycle = RobotCycle::new(fk, law(), RateCommand::Secant, actuators(), TS).unwrap();
        cycle.step(0.0, &d0).unwrap();
        let mut readings = d0;
        readings[limb] = f64::NAN;
        for k in 1..=2 {
            let c = cycle.step(k as f64 * TS, &readings).unwrap();
            assert!(c.estimator.reading_missing, "limb {limb}");
            assert_eq!(c.estimator.prediction_only, k);
            assert!(c.rates.iter().all(|r| r.is_finite()));
        }
        assert_eq!(cycle.estimator().rotation(), &q0.rotation());
    }
}

/// The guard compares each reading with the sample just past: a filter whose readings
/// are late is refused by name, one whose readings are not is taken.
#[test]
fn the_guard_needs_readings_of_this_sample() {
    let (g, r0) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1).rotation());
    let build = |sensor_delay| {
        let params = PredictiveParams {
            sensor_delay,
            ..PredictiveParams::default()
        };
        let filter = Predictive::new(g.clone(), r0, params, TS).unwrap();
        RobotCycle::new(filter, law(), RateCommand::Secant, actuators(), TS)
            .unwrap()
            .with_drive_guard(DriveGuardParams::default())
    };
    assert!(build(0).is_ok());
    for delay in [1, 2] {
        let e = build(delay).err().unwrap();
        assert_eq!(e.parameter(), Some("sensor_delay"), "{e}");
    }
    // The guard's own parameters are checked too.
    let fk = Estimator::new(g.clone(), r0, FkMethod::Magnus, EstimatorOptions::default()).unwrap();
    let bad = DriveGuardParams {
        tolerance: -1.0,
        ..DriveGuardParams::default()
    };
    let e = RobotCycle::new(fk, law(), RateCommand::Secant, actuators(), TS)
        .unwrap()
        .with_drive_guard(bad)
        .err()
        .unwrap();
    assert_eq!(e.parameter(), Some("tolerance"));
}

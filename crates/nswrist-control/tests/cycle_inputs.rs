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

/// The incremental FK (Magnus) at the start `q0`.
fn fk(g: &Geometry, q0: &Euler) -> Estimator {
    Estimator::new(
        g.clone(),
        q0.rotation(),
        FkMethod::Magnus,
        EstimatorOptions::default(),
    )
    .unwrap()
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
        let mut cycle =
            RobotCycle::new(fk(&g, &q0), law(), RateCommand::Secant, actuators(), TS).unwrap();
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
    let fk = fk(&g, &Euler::new(1.0, 0.5, 0.1));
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

/// The stroke limit acts on the true lengths: the readings plus the encoders' zero offsets
/// when they are there, the estimate's lengths when they are missing. A limb whose
/// stroke ends half a step away stops there in either case.
#[test]
fn the_stroke_limit_reads_the_lengths_with_their_offsets_or_the_estimate() {
    let q0 = Euler::new(1.0, 0.5, 0.1);
    let offsets = [0.01, -0.02];
    let g = Geometry::default().with_length_offsets(offsets).unwrap();
    let lengths = limb_lengths(&g, &q0.rotation());
    let readings = lengths - nalgebra::Vector2::new(offsets[0], offsets[1]);
    // The command at the start without a stroke in the way.
    let cycle = |stroke: [f64; 2]| {
        let actuators = Actuators::new(stroke, 1.0).unwrap();
        RobotCycle::new(fk(&g, &q0), law(), RateCommand::Secant, actuators, TS).unwrap()
    };
    let free = cycle([0.15, 0.6]).step(0.0, &readings).unwrap().rates;
    // At the paper's start both limbs extend: the stroke's upper end half a step ahead of
    // the longer limb.
    assert!(free[0] > 0.0 && free[1] > 0.0, "{free}");
    let j = usize::from(lengths[1] > lengths[0]);
    let top = lengths[j] + 0.5 * free[j] * TS;
    let mut c = cycle([0.15, top]);
    let first = c.step(0.0, &readings).unwrap();
    assert!(first.saturation.stroke);
    let reached = lengths + first.rates * TS;
    assert!((reached[j] - top).abs() < 1e-12, "{j}: {reached} vs {top}");
    assert_eq!(first.rates[1 - j], free[1 - j]);
    // The next readings missing: the limit reads the estimate's lengths, which the
    // incremental FK holds at the start, and cuts the same way.
    let second = c.step(TS, &nalgebra::Vector2::repeat(f64::NAN)).unwrap();
    assert!(second.estimator.reading_missing && second.saturation.stroke);
    assert!(
        second.rates.iter().all(|r| r.is_finite()),
        "{}",
        second.rates
    );
}

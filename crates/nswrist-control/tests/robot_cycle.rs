//! The robot-side cycle of `examples/robot_cycle.rs` allocates nothing per sample.
#![allow(clippy::unwrap_used)]

// `main` and the error payloads are the example's, unused here.
#[allow(dead_code)]
#[path = "../examples/robot_cycle.rs"]
mod robot_cycle;

use nswrist_control::{Controller, HierarchicalSmc, RateCommand, SmcParams};
use nswrist_geometry::{Euler, Geometry};
use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths};
use robot_cycle::RobotCycle;

// `allocation_counter` is the global allocator of this test binary and counts per thread:
// the harness's own threads never enter a count.

#[test]
fn a_sample_of_the_robot_cycle_allocates_nothing() {
    let (geometry, q0, ts) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1), 1e-3);
    let r0 = q0.rotation();
    for command in [RateCommand::Exact, RateCommand::Jacobian] {
        for method in FkMethod::ALL {
            let estimator =
                Estimator::new(geometry.clone(), r0, method, EstimatorOptions::default()).unwrap();
            let mut controller =
                HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), ts).unwrap();
            controller.start(0.0, &q0).unwrap();
            let mut robot = RobotCycle {
                geometry: geometry.clone(),
                estimator,
                controller,
                command,
                ts,
            };
            let mut readings = limb_lengths(&geometry, &r0);
            let counted = allocation_counter::measure(|| {
                // 8 s: through S1, S2 and into S3 of the Theorem.
                for k in 0..8000 {
                    let rates = robot.step(k, &readings).unwrap();
                    readings += rates * ts;
                }
            });
            assert_eq!(counted.count_total, 0, "{command:?}, {method:?}");
            // The counter counts: a Vec allocates once.
            let counted = allocation_counter::measure(|| {
                std::hint::black_box(vec![1u8; 16]);
            });
            assert_eq!(counted.count_total, 1);
            assert!(robot.controller.stage().number() >= 3);
        }
    }
}

//! `Controller::control_at` (sin β and cos β given by a `ChartPoint`) computes the same
//! bits as `Controller::control` for every law, sample after sample of a closed-loop run
//! through all its stages, and refuses the same starts.
#![allow(clippy::unwrap_used)]

mod common;

use common::{PAPER_START, TS, hold_step, paper_disturbance};
use nswrist_control::{
    BoundaryLayerParams, BoundaryLayerSmc, Controller, Discontinuous, DiscontinuousParams,
    HierarchicalSmc, ImplicitSmc, MultiPassParams, MultiPassSmc, SmcParams, SuperTwistingParams,
    SuperTwistingSmc, Tracking, TrackingParams,
};
use nswrist_geometry::Euler;
use nswrist_model::ChartPoint;
use nswrist_plan::{PlanLimits, Planner};

/// Run two copies of a law side by side, one through each entry point, on the loop that
/// `control` drives; every output and status must be equal.
fn same_bits(make: impl Fn() -> Box<dyn Controller>, start: Euler, seconds: f64) -> Vec<u8> {
    let (mut by_euler, mut by_point) = (make(), make());
    let mut q = start;
    let mut stages = Vec::new();
    for k in 0..(seconds / TS) as usize {
        let t = k as f64 * TS;
        let u = by_euler.control(t, &q).unwrap();
        let p = ChartPoint::new(&q).unwrap();
        let w = by_point.control_at(t, &p).unwrap();
        assert_eq!(u, w, "t {t}");
        assert_eq!(by_euler.status(), by_point.status(), "t {t}");
        assert_eq!(u.to_euler_input_at(&p), u.to_euler_input(q.beta).unwrap());
        if let Some(s) = by_point.status().stage {
            if stages.last() != Some(&s) {
                stages.push(s);
            }
        }
        q = hold_step(&q, u.to_euler_input_at(&p), t, TS, &paper_disturbance);
    }
    stages
}

#[test]
fn hierarchical_smc() {
    let make = || -> Box<dyn Controller> {
        Box::new(HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), TS).unwrap())
    };
    assert_eq!(same_bits(make, PAPER_START, 20.0), [1, 2, 3, 4]);
}

#[test]
fn boundary_layer_smc() {
    let make = || -> Box<dyn Controller> {
        Box::new(BoundaryLayerSmc::new(Euler::ZERO, BoundaryLayerParams::default(), TS).unwrap())
    };
    assert_eq!(same_bits(make, PAPER_START, 20.0), [1, 2, 3, 4]);
}

#[test]
fn implicit_smc() {
    let make = || -> Box<dyn Controller> {
        Box::new(ImplicitSmc::new(Euler::ZERO, SmcParams::default(), TS).unwrap())
    };
    assert_eq!(same_bits(make, PAPER_START, 20.0), [1, 2, 3, 4]);
}

#[test]
fn super_twisting_smc() {
    let make = || -> Box<dyn Controller> {
        Box::new(SuperTwistingSmc::new(Euler::ZERO, SuperTwistingParams::default(), TS).unwrap())
    };
    assert_eq!(same_bits(make, PAPER_START, 20.0), [1, 2, 3, 4]);
}

#[test]
fn multi_pass_smc() {
    let make = || -> Box<dyn Controller> {
        Box::new(MultiPassSmc::new(Euler::ZERO, MultiPassParams::default(), TS).unwrap())
    };
    let stages = same_bits(make, Euler::new(0.9, 0.1, 1.2), 40.0);
    assert!(stages.len() >= 4, "{stages:?}");
}

#[test]
fn discontinuous() {
    let make = || -> Box<dyn Controller> {
        Box::new(Discontinuous::new(Euler::ZERO, DiscontinuousParams::default(), TS).unwrap())
    };
    same_bits(make, PAPER_START, 20.0);
}

#[test]
fn tracking() {
    let goal = Euler::new(0.2, -0.1, 0.3);
    let plan = Planner::new(PlanLimits::default())
        .unwrap()
        .plan(&PAPER_START, &goal, 6.0)
        .unwrap();
    let make = || -> Box<dyn Controller> {
        Box::new(Tracking::new(plan, TrackingParams::default(), TS).unwrap())
    };
    same_bits(make, PAPER_START, 6.0);
}

/// A start the law refuses is refused by both entry points with the same error.
#[test]
fn refusals_are_the_same() {
    let outside = Euler::new(1.2, 0.1, 0.0);
    let mut a = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), TS).unwrap();
    let mut b = a;
    let p = ChartPoint::new(&outside).unwrap();
    assert_eq!(
        a.control(0.0, &outside).unwrap_err(),
        b.control_at(0.0, &p).unwrap_err()
    );
}

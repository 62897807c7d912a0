//! The robot-side cycle from the four core crates alone (they build without std):
//! limb-length readings → incremental FK → controller → limb-rate command.
//!
//! `cargo run -p nswrist-control --example robot_cycle` runs the paper's sliding mode from
//! (1, 0.5, 0.1) with ideal actuators (each reading is the last one plus rate · Ts).
use nalgebra::{Rotation3, Vector2};
use nswrist_control::{ControlError, Controller, HierarchicalSmc, RateCommand, SmcParams};
use nswrist_geometry::{Euler, EulerSinCos, Geometry};
use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, KinematicsError};
use nswrist_model::ChartPoint;

/// One robot: what it knows (geometry, estimate) and what it runs (controller, command).
#[derive(Debug)]
pub struct RobotCycle<C> {
    pub geometry: Geometry,
    pub estimator: Estimator,
    pub controller: C,
    pub command: RateCommand,
    pub ts: f64,
}

/// Why a sample failed.
#[derive(Debug)]
pub enum CycleError {
    Estimator(KinematicsError),
    Controller(ControlError),
}

impl<C: Controller> RobotCycle<C> {
    /// Sample `k` (t = k·Ts): readings in, limb rates to hold until the next sample out.
    /// The first sample uses the known start; later ones advance the FK first.
    pub fn step(&mut self, k: usize, readings: &Vector2<f64>) -> Result<Vector2<f64>, CycleError> {
        if k > 0 {
            self.estimator
                .update(readings)
                .map_err(CycleError::Estimator)?;
        }
        let q = self.estimator.euler().map_err(CycleError::Estimator)?;
        let r: Rotation3<f64> = *self.estimator.rotation();
        // sin β̂ and cos β̂ read off the rotation, for the controller and the command.
        let trig = EulerSinCos::from_rotation(&r).ok();
        let point = match &trig {
            Some(trig) => ChartPoint::with_trig(&q, trig.sin[1], trig.cos[1]),
            None => ChartPoint::new(&q),
        }
        .map_err(|e| CycleError::Controller(e.into()))?;
        let u = self
            .controller
            .control_at(k as f64 * self.ts, &point)
            .map_err(CycleError::Controller)?;
        let v = u.to_euler_input_at(&point);
        Ok(self
            .command
            .limb_rates_at(&self.geometry, &r, trig.as_ref(), &q, v, self.ts))
    }
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (geometry, q0, ts) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1), 1e-3);
    let r0 = q0.rotation();
    let estimator = Estimator::new(
        geometry.clone(),
        r0,
        FkMethod::Magnus,
        EstimatorOptions::default(),
    )?;
    let mut controller = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), ts)?;
    controller.start(0.0, &q0)?;
    let mut robot = RobotCycle {
        geometry: geometry.clone(),
        estimator,
        controller,
        command: RateCommand::Exact,
        ts,
    };
    let mut readings = nswrist_kinematics::limb_lengths(&geometry, &r0);
    for k in 0..=10_000 {
        let rates = robot.step(k, &readings).map_err(|e| format!("{e:?}"))?;
        readings += rates * ts;
    }
    let q = robot.estimator.euler()?;
    println!(
        "after 10 s: alpha {:.4}, beta {:.4}, gamma {:.4} rad",
        q.alpha, q.beta, q.gamma
    );
    Ok(())
}

//! Shared harness of the integration tests: a smooth nonholonomic motion whose true
//! orientation is known to ~1e-14 rad, and a runner that feeds its IK lengths to an
//! [`Estimator`].
#![allow(dead_code)]

use nalgebra::Rotation3;
use nswrist_geometry::{Euler, Geometry};
use nswrist_kinematics::{
    Estimator, EstimatorOptions, FkMethod, KinematicsError, limb_lengths, orientation_error,
};

/// The fine RK4 step of the truth, s. Every sample period used is a multiple of it.
pub const FINE_STEP: f64 = 1e-4;

/// The inputs of the Euler kinematics (eq. 16), rad/s.
pub fn inputs(t: f64) -> (f64, f64) {
    (0.3 * (0.7 * t).sin(), 0.2 * (1.1 * t).cos())
}

/// The start of the motion. β ≠ 0 so that γ̇ = sin β · v1 ≠ 0.
pub const START: Euler = Euler::new(0.2, 0.3, -0.1);

/// α̇ = v1, β̇ = v2, γ̇ = sin β · v1 (eq. 16): every ω = E q̇ it produces is horizontal.
fn rate(t: f64, q: [f64; 3]) -> [f64; 3] {
    let (v1, v2) = inputs(t);
    [v1, v2, q[1].sin() * v1]
}

/// The true Euler angles at t = k · FINE_STEP, k = 0..=steps, by classical RK4.
/// Local error ~h⁵ q⁽⁵⁾ ≈ 1e-21, so the truth is exact to round-off (~1e-14).
pub fn truth(duration: f64) -> Vec<Euler> {
    truth_with_step(duration, FINE_STEP)
}

/// As [`truth`], with RK4 step `h`, s.
pub fn truth_with_step(duration: f64, h: f64) -> Vec<Euler> {
    let steps = (duration / h).round() as usize;
    let mut q = START.to_array();
    let mut out = Vec::with_capacity(steps + 1);
    out.push(START);
    for k in 0..steps {
        let t = k as f64 * h;
        let add =
            |a: [f64; 3], b: [f64; 3], s: f64| [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]];
        let k1 = rate(t, q);
        let k2 = rate(t + 0.5 * h, add(q, k1, 0.5 * h));
        let k3 = rate(t + 0.5 * h, add(q, k2, 0.5 * h));
        let k4 = rate(t + h, add(q, k3, h));
        for i in 0..3 {
            q[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        out.push(Euler::from_array(q));
    }
    out
}

/// What a run of the estimator along the truth gave.
#[derive(Debug, Clone, Copy)]
pub struct Run {
    /// Angle of R_est R_trueᵀ at the end, rad.
    pub final_error: f64,
    /// The largest such angle over the run, rad.
    pub max_error: f64,
    /// The most Newton iterations in one step.
    pub max_iterations: usize,
    /// The mean Newton iterations per step.
    pub mean_iterations: f64,
}

/// Feed the IK lengths of `truth`, sampled every `stride` fine steps, to an estimator
/// started at the true initial orientation.
pub fn run(truth: &[Euler], stride: usize, method: FkMethod) -> Result<Run, KinematicsError> {
    let geometry = Geometry::default();
    let mut est = Estimator::new(
        geometry.clone(),
        truth[0].rotation(),
        method,
        EstimatorOptions::default(),
    )?;
    let mut max_error: f64 = 0.0;
    let mut total = 0usize;
    let mut samples = 0usize;
    let mut last: Rotation3<f64> = truth[0].rotation();
    for q in truth.iter().step_by(stride).skip(1) {
        last = q.rotation();
        let step = est.update(&limb_lengths(&geometry, &last))?;
        total += step.iterations;
        samples += 1;
        max_error = max_error.max(orientation_error(est.rotation(), &last));
    }
    Ok(Run {
        final_error: orientation_error(est.rotation(), &last),
        max_error,
        max_iterations: est.max_iterations_used(),
        mean_iterations: total as f64 / samples as f64,
    })
}

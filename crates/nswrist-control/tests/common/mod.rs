//! Shared chain-form test harness: zero-order hold of the Euler inputs at Ts, RK4 of the
//! Euler kinematics α̇ = v1, β̇ = v2 + d(t), γ̇ = sin β·v1 with 4 substeps per sample.
#![allow(dead_code)]

use nswrist_control::{ControlError, Controller, ControllerStatus};
use nswrist_geometry::Euler;
use nswrist_model::{ChainInput, EulerInput};

/// The paper's sample period, s.
pub const TS: f64 = 1e-3;
/// The paper's start (eq. 25).
pub const PAPER_START: Euler = Euler::new(1.0, 0.5, 0.1);

/// The project's disturbance on v2: 0.2·sin(1 rad/s · t) (errata).
pub fn paper_disturbance(t: f64) -> f64 {
    0.2 * t.sin()
}

/// No disturbance.
pub fn none(_t: f64) -> f64 {
    0.0
}

/// One recorded sample: the state at t, the input applied over [t, t + Ts) and the
/// controller's status after computing it.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    pub t: f64,
    pub q: Euler,
    pub u: ChainInput,
    pub status: ControllerStatus,
}

fn rates(q: &Euler, v: EulerInput, d: f64) -> [f64; 3] {
    [v.v1, v.v2 + d, q.beta.sin() * v.v1]
}

fn add(q: &Euler, k: &[f64; 3], s: f64) -> Euler {
    Euler::new(q.alpha + s * k[0], q.beta + s * k[1], q.gamma + s * k[2])
}

/// Advance q over one sample with v held.
pub fn hold_step(q: &Euler, v: EulerInput, t: f64, ts: f64, d: &dyn Fn(f64) -> f64) -> Euler {
    const SUB: usize = 4;
    let h = ts / SUB as f64;
    let mut q = *q;
    for i in 0..SUB {
        let t0 = t + i as f64 * h;
        let k1 = rates(&q, v, d(t0));
        let k2 = rates(&add(&q, &k1, h / 2.0), v, d(t0 + h / 2.0));
        let k3 = rates(&add(&q, &k2, h / 2.0), v, d(t0 + h / 2.0));
        let k4 = rates(&add(&q, &k3, h), v, d(t0 + h));
        q = Euler::new(
            q.alpha + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
            q.beta + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
            q.gamma + h / 6.0 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
        );
    }
    q
}

/// Run `ctrl` from `q0` for `t_end` seconds, calling `visit` on every sample.
/// Returns the final state.
pub fn run_with(
    ctrl: &mut dyn Controller,
    q0: Euler,
    t_end: f64,
    ts: f64,
    d: &dyn Fn(f64) -> f64,
    mut visit: impl FnMut(&Sample),
) -> Result<Euler, ControlError> {
    ctrl.start(0.0, &q0)?;
    let n = (t_end / ts).round() as usize;
    let mut q = q0;
    for i in 0..n {
        let t = i as f64 * ts;
        let u = ctrl.control(t, &q)?;
        visit(&Sample {
            t,
            q,
            u,
            status: ctrl.status(),
        });
        let v = u.to_euler_input(q.beta)?;
        q = hold_step(&q, v, t, ts, d);
    }
    Ok(q)
}

/// Run and record every sample.
pub fn run(
    ctrl: &mut dyn Controller,
    q0: Euler,
    t_end: f64,
    d: &dyn Fn(f64) -> f64,
) -> Result<(Vec<Sample>, Euler), ControlError> {
    let mut out = Vec::with_capacity((t_end / TS) as usize + 1);
    let end = run_with(ctrl, q0, t_end, TS, d, |s| out.push(*s))?;
    Ok((out, end))
}

/// max |α|, |β| over a trace.
pub fn max_alpha_beta(trace: &[Sample]) -> f64 {
    trace
        .iter()
        .map(|s| s.q.alpha.abs().max(s.q.beta.abs()))
        .fold(0.0, f64::max)
}

/// The first time the stage reaches `stage` (or later).
pub fn first_time_in_stage(trace: &[Sample], stage: u8) -> Option<f64> {
    trace
        .iter()
        .find(|s| s.status.stage.is_some_and(|x| x >= stage))
        .map(|s| s.t)
}

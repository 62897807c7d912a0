//! The two plants, integrated between samples with the inputs held (zero-order hold):
//! the chain plant by its exact held-input flow ([`ExactHold`], the default) or by the
//! fixed-step classical RK4 of `nswrist-model` ([`nswrist_model::rk4_step`]), the robot
//! plant by RK4.

mod chain;
mod robot;

pub use chain::{ChainPlant, ExactHold, TRIG_RESYNC};
pub use robot::RobotPlant;
pub(crate) use robot::SampledDisturbance;

use crate::disturbance::Disturbance;
use crate::scenario::MAX_SUBSTEPS;

/// d(t) at the RK4 stage times of one sample: t + j·h/2 for j = 0 ..= 2·substeps.
#[inline]
fn stage_disturbances(
    disturbance: &Disturbance,
    t: f64,
    h: f64,
    substeps: usize,
    out: &mut [f64; 2 * MAX_SUBSTEPS + 1],
) -> usize {
    let n = 2 * substeps.min(MAX_SUBSTEPS) + 1;
    disturbance.fill(t, 0.5 * h, &mut out[..n]);
    n
}

//! The chain plant: the paper's Euler kinematics with the inputs held.

use nalgebra::Vector3;
use nswrist_geometry::Euler;
use nswrist_model::rk4_step;

use super::stage_disturbances;
use crate::disturbance::Disturbance;
use crate::scenario::MAX_SUBSTEPS;

/// The paper's model: Euler kinematics (eq. 16) with the disturbance on v2,
/// α̇ = v1, β̇ = v2 + d(t), γ̇ = sin β · v1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainPlant {
    /// The true orientation.
    pub q: Euler,
}

impl ChainPlant {
    #[inline]
    fn rate(q: &Vector3<f64>, v: [f64; 2], d: f64) -> Vector3<f64> {
        Vector3::new(v[0], v[1] + d, q[1].sin() * v[0])
    }

    /// Advance by `substeps` (at most [`MAX_SUBSTEPS`]) RK4 steps of `h` seconds from
    /// time `t` with `v` = (v1, v2) held.
    pub fn advance(
        &mut self,
        t: f64,
        h: f64,
        substeps: usize,
        v: [f64; 2],
        disturbance: &Disturbance,
    ) {
        let mut q = Vector3::from(self.q.to_array());
        let mut d = [0.0; 2 * MAX_SUBSTEPS + 1];
        let substeps = stage_disturbances(disturbance, t, h, substeps, &mut d) / 2;
        for j in 0..substeps {
            // The stage times are t + (2j + half_steps)·h/2; d was tabulated there.
            q = rk4_step(q, 0.0, h, |stage, q| {
                Self::rate(q, v, d[2 * j + stage.half_steps])
            });
        }
        self.q = Euler::new(q[0], q[1], q[2]);
    }
}

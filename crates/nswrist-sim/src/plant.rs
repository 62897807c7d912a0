//! The two plants, integrated between samples by the fixed-step classical RK4 of
//! `nswrist-model` ([`nswrist_model::rk4_step`]) with the inputs held (zero-order hold).

use nalgebra::{Matrix3, Rotation3, Vector2, Vector3};
use nswrist_geometry::{Euler, Geometry};
use nswrist_kinematics::{Jacobian, limb_lengths, orthonormalized};
use nswrist_model::{rk4_step, try_rk4_step};

use crate::SimError;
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

/// The real wrist: the platform turns by the ω that the held limb rates produce,
/// N(R) ω = D λ̇ (eq. 10), plus the disturbance on v2, ω_d = d(t)·(−sin γ, cos γ, 0)
/// (that is E·G·(0, d), eqs. 13 and 15).
///
/// The state is the rotation matrix itself, integrated as Ṙ = \[ω\]×R, so no Euler
/// singularity or trigonometry enters the RK4 stages.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotPlant {
    /// The true geometry of the wrist.
    pub geometry: Geometry,
    /// The true orientation.
    pub rotation: Rotation3<f64>,
}

impl RobotPlant {
    /// Ṙ at the stage state `r`, whose limb lengths are `lengths`, m.
    fn rate(
        geometry: &Geometry,
        r: &Matrix3<f64>,
        lengths: Vector2<f64>,
        limb_rates: &Vector2<f64>,
        d: f64,
    ) -> Result<Matrix3<f64>, SimError> {
        let rot = Rotation3::from_matrix_unchecked(*r);
        let mut omega =
            Jacobian::with_lengths(geometry, &rot, lengths).angular_velocity(limb_rates)?;
        if d != 0.0 {
            // cos β · (cos γ, sin γ) = (r11, r21), and cos β > 0 in the workspace.
            // A plain square root: no overflow is possible for entries of a rotation.
            let h = (r[(0, 0)] * r[(0, 0)] + r[(1, 0)] * r[(1, 0)]).sqrt();
            if h > 0.0 {
                omega += Vector3::new(-r[(1, 0)], r[(0, 0)], 0.0) * (d / h);
            }
        }
        // [ω]×R column by column, using ω_z = 0 (eq. 10, third row): 12 products, not 27.
        let (wx, wy) = (omega.x, omega.y);
        let mut rate = Matrix3::zeros();
        for j in 0..3 {
            let c = r.column(j);
            rate[(0, j)] = wy * c[2];
            rate[(1, j)] = -wx * c[2];
            rate[(2, j)] = wx * c[1] - wy * c[0];
        }
        Ok(rate)
    }

    /// Advance by `substeps` (at most [`MAX_SUBSTEPS`]) RK4 steps of `h` seconds from
    /// time `t` with the limb rates (m/s) held, then restore orthonormality.
    ///
    /// # Errors
    /// A singular Jacobian on the way, as [`SimError::Kinematics`].
    pub fn advance(
        &mut self,
        t: f64,
        h: f64,
        substeps: usize,
        limb_rates: &Vector2<f64>,
        disturbance: &Disturbance,
    ) -> Result<(), SimError> {
        let g = &self.geometry;
        let mut r = self.rotation.into_inner();
        let mut d = [0.0; 2 * MAX_SUBSTEPS + 1];
        let substeps = stage_disturbances(disturbance, t, h, substeps, &mut d) / 2;
        // With the rates held, the limb lengths are exactly d(τ) = d(0) + ḋ·τ: the stages
        // take them from there rather than from eq. 5 (which would cost two square roots
        // a stage). The ODE is the same on its exact solution, and RK4 keeps its order.
        let start = limb_lengths(g, &self.rotation);
        let at = |tau: f64| start + limb_rates * tau;
        for j in 0..substeps {
            let tau = j as f64 * h;
            r = try_rk4_step(r, tau, h, |stage, r| {
                Self::rate(
                    g,
                    r,
                    at(stage.time),
                    limb_rates,
                    d[2 * j + stage.half_steps],
                )
            })?;
        }
        r = orthonormalized(&r);
        self.rotation = Rotation3::from_matrix_unchecked(r);
        Ok(())
    }
}

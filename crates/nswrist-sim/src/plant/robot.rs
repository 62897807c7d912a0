//! The robot plant: the real wrist's rotation driven by the held limb rates.

use nalgebra::{Matrix3, Rotation3, Vector2, Vector3};
use nswrist_geometry::Geometry;
use nswrist_kinematics::{Jacobian, limb_lengths, orthonormalized};
use nswrist_model::try_rk4_step;

use super::stage_disturbances;
use crate::SimError;
use crate::disturbance::Disturbance;
use crate::scenario::MAX_SUBSTEPS;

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

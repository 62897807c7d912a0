//! Euler kinematics of the nonholonomic wrist (eqs. 12–16).

use nalgebra::{Matrix3, Matrix3x2, RowVector3, Vector2, Vector3};
use nswrist_geometry::Euler;
#[cfg(not(feature = "std"))]
use num_traits::Float as _;
use serde::{Deserialize, Serialize};

/// The two free inputs (v1, v2) of the Euler kinematics (eq. 16), rad/s.
///
/// α̇ = v1, β̇ = v2, γ̇ = sin β · v1.
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_model::{EulerInput, euler_rates};
/// // At β = 30° a roll at 1 rad/s drags γ at sin 30° = 0.5 rad/s.
/// let q = Euler::new(0.0, std::f64::consts::FRAC_PI_6, 0.0);
/// let qdot = euler_rates(&q, EulerInput::new(1.0, 0.0));
/// assert!((qdot[2] - 0.5).abs() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EulerInput {
    /// α̇, rad/s.
    pub v1: f64,
    /// β̇, rad/s.
    pub v2: f64,
}

impl EulerInput {
    /// Inputs (v1, v2) in rad/s.
    ///
    /// ```
    /// use nswrist_model::EulerInput;
    /// let v = EulerInput::new(0.2, -1.0);
    /// assert_eq!((v.v1, v.v2), (0.2, -1.0));
    /// ```
    pub const fn new(v1: f64, v2: f64) -> Self {
        Self { v1, v2 }
    }

    /// As a column vector [v1, v2]ᵀ.
    ///
    /// ```
    /// use nswrist_model::EulerInput;
    /// assert_eq!(EulerInput::new(0.2, -1.0).to_vector(), nalgebra::Vector2::new(0.2, -1.0));
    /// ```
    pub fn to_vector(self) -> Vector2<f64> {
        Vector2::new(self.v1, self.v2)
    }
}

/// The matrix E of ω = E·[α̇, β̇, γ̇]ᵀ (eqs. 12–13), ω in the base frame.
///
/// ```text
///     ⎡ cβ cγ  −sγ  0 ⎤
/// E = ⎢ cβ sγ   cγ  0 ⎥
///     ⎣ −sβ     0   1 ⎦
/// ```
///
/// ```
/// use nalgebra::{Rotation3, Vector3};
/// use nswrist_geometry::Euler;
/// use nswrist_model::angular_velocity_matrix;
/// // Against a central difference of eq. 1: Ṙ·Rᵀ = [ω]× for q̇ = (0.3, −0.2, 0.5).
/// let (q, qdot, h) = (Euler::new(0.4, 0.3, -0.6), Vector3::new(0.3, -0.2, 0.5), 1e-6);
/// let at = |s: f64| Euler::new(q.alpha + s * qdot.x, q.beta + s * qdot.y, q.gamma + s * qdot.z)
///     .rotation();
/// let rdot = (at(h).matrix() - at(-h).matrix()) / (2.0 * h);
/// let w = rdot * q.rotation().matrix().transpose();
/// let numeric = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
/// assert!((angular_velocity_matrix(&q) * qdot - numeric).amax() < 1e-9);
/// ```
///
/// Reference: eq. 13.
pub fn angular_velocity_matrix(q: &Euler) -> Matrix3<f64> {
    let (sb, cb) = q.beta.sin_cos();
    let (sg, cg) = q.gamma.sin_cos();
    #[rustfmt::skip]
    let e = Matrix3::new(
        cb * cg, -sg, 0.0,
        cb * sg,  cg, 0.0,
        -sb,     0.0, 1.0,
    );
    e
}

/// The nonholonomic constraint k_bᵀ ω = 0 as a row acting on the Euler rates:
/// [−sin β, 0, 1] (the third row of E).
///
/// ```
/// use nalgebra::Vector3;
/// use nswrist_geometry::Euler;
/// use nswrist_model::{angular_velocity_matrix, constraint_row};
/// let q = Euler::new(0.4, 0.3, -0.6);
/// // The row is k_bᵀ E: the z component of ω for any Euler rates.
/// let qdot = Vector3::new(0.3, -0.2, 0.5);
/// let wz = (angular_velocity_matrix(&q) * qdot).z;
/// assert!(((constraint_row(&q) * qdot)[0] - wz).abs() < 1e-15);
/// ```
///
/// Reference: eq. 14.
pub fn constraint_row(q: &Euler) -> RowVector3<f64> {
    RowVector3::new(-q.beta.sin(), 0.0, 1.0)
}

/// A basis G of the null space of [`constraint_row`]: q̇ = G·v for every admissible q̇.
///
/// ```text
///     ⎡ 1    0 ⎤
/// G = ⎢ 0    1 ⎥
///     ⎣ sβ   0 ⎦
/// ```
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_model::{constraint_row, null_space};
/// let q = Euler::new(0.4, 0.3, -0.6);
/// // Every column is admissible: the constraint row annihilates G.
/// assert!((constraint_row(&q) * null_space(&q)).amax() < 1e-16);
/// ```
///
/// Reference: eq. 15.
pub fn null_space(q: &Euler) -> Matrix3x2<f64> {
    let sb = q.beta.sin();
    #[rustfmt::skip]
    let g = Matrix3x2::new(
        1.0, 0.0,
        0.0, 1.0,
        sb,  0.0,
    );
    g
}

/// The Euler rates [α̇, β̇, γ̇] = G·v = [v1, v2, sin β · v1], rad/s.
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_model::{EulerInput, euler_rates, null_space};
/// let (q, v) = (Euler::new(0.4, 0.3, -0.6), EulerInput::new(0.5, -1.0));
/// assert!((euler_rates(&q, v) - null_space(&q) * v.to_vector()).amax() < 1e-16);
/// ```
///
/// Reference: eq. 16.
pub fn euler_rates(q: &Euler, v: EulerInput) -> Vector3<f64> {
    Vector3::new(v.v1, v.v2, q.beta.sin() * v.v1)
}

/// The angular velocity of the platform in the base frame, ω = E·G·v, rad/s.
///
/// Its z component is zero: that is the constraint.
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_model::{angular_velocity, EulerInput};
/// let w = angular_velocity(&Euler::new(0.3, -0.2, 0.4), EulerInput::new(0.5, -1.0));
/// assert!(w.z.abs() < 1e-15);
/// ```
///
/// Reference: eqs. 12, 15.
pub fn angular_velocity(q: &Euler, v: EulerInput) -> Vector3<f64> {
    angular_velocity_matrix(q) * euler_rates(q, v)
}

/// The exact motion of eq. 16 over `dt` seconds with v held: the arc
///
/// α(dt) = α + v1·dt, β(dt) = β + v2·dt,
/// γ(dt) = γ + v1·∫₀^dt sin(β + v2 s) ds = γ + v1·dt·sin(β + v2·dt/2)·sinc(v2·dt/2),
///
/// with sinc x = sin x / x, which stays exact as v2 → 0.
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_model::{EulerInput, flow};
/// // v2 = 0: β fixed, so γ̇ = sin β · v1 is constant.
/// let q = flow(&Euler::new(0.0, 0.5, 0.0), EulerInput::new(1.0, 0.0), 2.0);
/// assert!((q.gamma - 2.0 * 0.5f64.sin()).abs() < 1e-15);
/// ```
///
/// Reference: eq. 16, integrated in closed form.
pub fn flow(q: &Euler, v: EulerInput, dt: f64) -> Euler {
    let half = 0.5 * v.v2 * dt;
    let sinc = if half.abs() < 1e-4 {
        // Taylor: the next term, x⁴/120, is below 1e-18.
        1.0 - half * half / 6.0
    } else {
        half.sin() / half
    };
    Euler::new(
        q.alpha + v.v1 * dt,
        q.beta + v.v2 * dt,
        q.gamma + v.v1 * dt * (q.beta + half).sin() * sinc,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// ω from a central finite difference of eq. 1: Ṙ Rᵀ = [ω]×.
    fn omega_by_finite_difference(q: &Euler, rates: &Vector3<f64>) -> Vector3<f64> {
        let h = 1e-6;
        let at = |s: f64| {
            Euler::new(
                q.alpha + s * rates.x,
                q.beta + s * rates.y,
                q.gamma + s * rates.z,
            )
            .rotation()
            .into_inner()
        };
        let r_dot = (at(h) - at(-h)) / (2.0 * h);
        let w = r_dot * q.rotation().into_inner().transpose();
        Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)])
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256,
            rng_seed: proptest::test_runner::RngSeed::Fixed(52),
            ..ProptestConfig::default()
        })]
        #[test]
        fn e_matches_finite_difference_of_eq1(
            a in -3.0..3.0f64, b in -1.5..1.5f64, g in -3.0..3.0f64,
            da in -2.0..2.0f64, db in -2.0..2.0f64, dg in -2.0..2.0f64,
        ) {
            let q = Euler::new(a, b, g);
            let rates = Vector3::new(da, db, dg);
            let fd = omega_by_finite_difference(&q, &rates);
            let e = angular_velocity_matrix(&q) * rates;
            prop_assert!((fd - e).norm() < 1e-8, "fd {fd} vs E q̇ {e}");
        }

        #[test]
        fn g_spans_the_null_space_of_the_constraint(
            a in -3.0..3.0f64, b in -1.5..1.5f64, g in -3.0..3.0f64,
            v1 in -2.0..2.0f64, v2 in -2.0..2.0f64,
        ) {
            let q = Euler::new(a, b, g);
            let gm = null_space(&q);
            // Both columns satisfy the constraint ...
            prop_assert!((constraint_row(&q) * gm).norm() < 1e-15);
            // ... and are independent (rank 2), so they span the 2-D null space.
            let top = gm.fixed_rows::<2>(0).determinant();
            prop_assert!((top - 1.0).abs() < 1e-15);
            // The constraint row is the third row of E (k_bᵀ ω).
            let e = angular_velocity_matrix(&q);
            prop_assert!((e.row(2) - constraint_row(&q)).norm() < 1e-15);
            // ω = E G v has no base z component, and eq. 16 is G v.
            let v = EulerInput::new(v1, v2);
            prop_assert!(angular_velocity(&q, v).z.abs() < 1e-14);
            prop_assert!((euler_rates(&q, v) - gm * v.to_vector()).norm() < 1e-15);
        }
    }

    #[test]
    fn a_rate_outside_the_null_space_turns_about_base_z() {
        // Pure γ̇ at β = 0 violates the constraint: ω has a z component.
        let q = Euler::new(0.1, 0.0, 0.2);
        let w = angular_velocity_matrix(&q) * Vector3::new(0.0, 0.0, 1.0);
        assert!((w.z - 1.0).abs() < 1e-15);
        assert!((constraint_row(&q) * Vector3::new(0.0, 0.0, 1.0))[0] > 0.5);
    }

    #[test]
    fn flow_matches_the_cosine_form_and_a_fine_rk4() {
        let q = Euler::new(0.3, -0.4, 0.2);
        for v in [
            EulerInput::new(0.7, 0.5),
            EulerInput::new(-0.3, 1e-9),
            EulerInput::new(0.2, 0.0),
        ] {
            let dt = 0.8;
            let got = flow(&q, v, dt);
            if v.v2.abs() > 1e-3 {
                // γ = γ0 − (v1 / v2)(cos(β0 + v2 dt) − cos β0).
                let want = q.gamma - v.v1 / v.v2 * ((q.beta + v.v2 * dt).cos() - q.beta.cos());
                assert!((got.gamma - want).abs() < 1e-14, "{} vs {want}", got.gamma);
            }
            // An independent check: RK4 of eq. 16 with 1000 steps.
            let n = 1000;
            let h = dt / n as f64;
            let mut x = Vector3::new(q.alpha, q.beta, q.gamma);
            let f = |x: &Vector3<f64>| euler_rates(&Euler::new(x[0], x[1], x[2]), v);
            for _ in 0..n {
                let k1 = f(&x);
                let k2 = f(&(x + k1 * (h / 2.0)));
                let k3 = f(&(x + k2 * (h / 2.0)));
                let k4 = f(&(x + k3 * h));
                x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
            }
            let err = (Vector3::new(got.alpha, got.beta, got.gamma) - x).amax();
            assert!(err < 1e-13, "flow vs rk4: {err}");
        }
    }
}

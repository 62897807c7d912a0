//! The Jacobian N and D of eqs. 9–11: limb rates from angular velocity and back.

use nalgebra::{Matrix2, Matrix3, Rotation3, Vector2, Vector3};
use nswrist_geometry::Geometry;

use crate::KinematicsError;
use crate::linalg::condition2;

/// Above this 2-norm condition number a 2×2 solve (the horizontal block of D⁻¹N in
/// [`Jacobian::angular_velocity`], the Newton matrix in [`Estimator::update`](crate::Estimator::update))
/// is refused as singular.
///
/// With the default length tolerance of 1e-14 m it bounds the angle error of a solve
/// near 1e-6 rad.
/// The default geometry stays under about 45 over |α|, |β|, |γ| ≤ 1 rad.
pub const MAX_CONDITION: f64 = 1e8;

/// The Jacobian of the wrist at one orientation (eqs. 9–11).
///
/// N ω = D λ̇, with
///
/// ```text
///     ┌ c₁e₁ (a₁ × b₁)ᵀ ┐   ┌ (A₁ × R B₁)ᵀ ┐
/// N = │ c₂e₂ (a₂ × b₂)ᵀ │ = │ (A₂ × R B₂)ᵀ │ ,  D = diag(d₁, d₂, 1),  λ̇ = (ḋ₁, ḋ₂, 0)ᵀ,
///     └       k_bᵀ      ┘   └    (0 0 1)   ┘
/// ```
///
/// where b_i is expressed in the base frame at the current pose, b_i = R ᵖb_i (errata).
/// Row 3 is the nonholonomic constraint k_bᵀ ω = 0. ω is in the base frame, rad/s;
/// rows 1–2 of N are in m², lengths in m.
///
/// No heap allocation, on success or on error.
///
/// ```
/// use nalgebra::{Rotation3, Vector3};
/// use nswrist_geometry::Geometry;
/// use nswrist_kinematics::Jacobian;
///
/// let j = Jacobian::at(&Geometry::default(), &Rotation3::identity());
/// // At home a tilt about x_b at 1 rad/s lengthens limb 1 and shortens limb 2 at
/// // (A_i × B_i)ₓ / d_i = ±(0.2·0.05 + 0.3·0.15)·sin 45° / 0.3536 ≈ ±0.110 m/s.
/// let rates = j.limb_rates(&Vector3::new(1.0, 0.0, 0.0));
/// assert!((rates[0] - 0.110).abs() < 1e-3 && (rates[1] + rates[0]).abs() < 1e-15);
/// // …and the condition number of D⁻¹N is modest there.
/// assert!(j.condition() < 10.0);
/// ```
///
/// Reference: eqs. 9–11.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jacobian {
    /// N of eq. 11; rows 1–2 in m², row 3 dimensionless.
    n: Matrix3<f64>,
    /// (d₁, d₂), m.
    lengths: Vector2<f64>,
}

impl Jacobian {
    /// N and D at orientation `rotation`.
    ///
    /// Row i of N is (A_i × R B_i)ᵀ = c_i e_i (a_i × b_i)ᵀ with b_i in the base frame;
    /// d_i = |R B_i − A_i| (eq. 5).
    ///
    /// ```
    /// use nalgebra::{Rotation3, Vector3};
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_kinematics::{Jacobian, limb_lengths};
    /// let (g, r) = (Geometry::default(), Euler::new(0.3, -0.2, 0.4).rotation());
    /// let j = Jacobian::at(&g, &r);
    /// // Eq. 9 against a central difference of eq. 5 along a turn about x_b.
    /// let h = 1e-6;
    /// let turn = |s: f64| limb_lengths(&g, &(Rotation3::new(Vector3::x() * s) * r));
    /// let numeric = (turn(h) - turn(-h)) / (2.0 * h);
    /// assert!((j.limb_rates(&Vector3::x()) - numeric).amax() < 1e-9);
    /// ```
    ///
    /// Reference: eqs. 5 and 11.
    #[inline]
    pub fn at(geometry: &Geometry, rotation: &Rotation3<f64>) -> Self {
        let (n, limbs) = Self::rows(geometry, rotation);
        Self {
            n,
            lengths: Vector2::new(limbs[0].norm(), limbs[1].norm()),
        }
    }

    /// N at `rotation`, with D from limb lengths the caller already knows there, m.
    ///
    /// For callers that carry the lengths along, such as a plant driven by held limb
    /// rates, whose lengths are exactly d_i(τ) = d_i(0) + ḋ_i·τ: eq. 5 is not evaluated,
    /// which saves its two square roots. The caller answers for `lengths` being
    /// |R·B_i − A_i|; [`Jacobian::at`] computes them.
    ///
    /// ```
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_kinematics::{Jacobian, limb_lengths};
    /// let (g, r) = (Geometry::default(), Euler::new(0.3, -0.2, 0.4).rotation());
    /// let known = limb_lengths(&g, &r);
    /// assert_eq!(Jacobian::with_lengths(&g, &r, known), Jacobian::at(&g, &r));
    /// ```
    ///
    /// Reference: eq. 11.
    #[inline]
    pub fn with_lengths(
        geometry: &Geometry,
        rotation: &Rotation3<f64>,
        lengths: Vector2<f64>,
    ) -> Self {
        Self {
            n: Self::rows(geometry, rotation).0,
            lengths,
        }
    }

    /// N (eq. 11) and the limb vectors R·B_i − A_i.
    #[inline]
    fn rows(geometry: &Geometry, rotation: &Rotation3<f64>) -> (Matrix3<f64>, [Vector3<f64>; 2]) {
        let mut n = Matrix3::zeros();
        let mut limbs = [Vector3::zeros(); 2];
        for (i, limb) in limbs.iter_mut().enumerate() {
            let a = geometry.base_joint(i);
            let p = rotation * geometry.platform_joint(i);
            *limb = p - a;
            n.row_mut(i).copy_from(&a.cross(&p).transpose());
        }
        n[(2, 2)] = 1.0;
        (n, limbs)
    }

    /// N of eq. 11 (rows 1–2 in m²), by value as every accessor of the type (a 3×3
    /// matrix is `Copy`).
    ///
    /// ```
    /// use nalgebra::Rotation3;
    /// use nswrist_geometry::Geometry;
    /// use nswrist_kinematics::Jacobian;
    /// let g = Geometry::default();
    /// let n = Jacobian::at(&g, &Rotation3::identity()).n();
    /// // Row 1 is (A_1 × B_1)ᵀ at home; row 3 is k_bᵀ, the roller's constraint.
    /// let row1 = g.base_joint(0).cross(&g.platform_joint(0));
    /// assert!((n.row(0).transpose() - row1).amax() < 1e-15);
    /// assert_eq!(n.row(2), nalgebra::RowVector3::new(0.0, 0.0, 1.0));
    /// ```
    pub fn n(&self) -> Matrix3<f64> {
        self.n
    }

    /// D = diag(d₁, d₂, 1) of eq. 10 (m, m, 1).
    ///
    /// ```
    /// use nalgebra::Rotation3;
    /// use nswrist_geometry::Geometry;
    /// use nswrist_kinematics::Jacobian;
    /// let j = Jacobian::at(&Geometry::default(), &Rotation3::identity());
    /// let d = j.d();
    /// assert_eq!((d[(0, 0)], d[(1, 1)], d[(2, 2)]), (j.lengths()[0], j.lengths()[1], 1.0));
    /// ```
    pub fn d(&self) -> Matrix3<f64> {
        Matrix3::from_diagonal(&Vector3::new(self.lengths[0], self.lengths[1], 1.0))
    }

    /// The limb lengths (d₁, d₂) at this pose, m.
    ///
    /// ```
    /// use nalgebra::Rotation3;
    /// use nswrist_geometry::Geometry;
    /// use nswrist_kinematics::Jacobian;
    /// // Both default limbs are √(0.05² + 0.35²) m at home.
    /// let d = Jacobian::at(&Geometry::default(), &Rotation3::identity()).lengths();
    /// assert!((d[0] - 0.05f64.hypot(0.35)).abs() < 1e-15 && (d[1] - d[0]).abs() < 1e-15);
    /// ```
    pub fn lengths(&self) -> Vector2<f64> {
        self.lengths
    }

    /// The limb rates ḋ_i = (N ω)_i / d_i in m/s, for ω in the base frame in rad/s.
    ///
    /// This holds for any ω; an admissible ω has ω_z = 0.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_kinematics::Jacobian;
    /// let j = Jacobian::at(&Geometry::default(), &Euler::new(0.3, -0.2, 0.4).rotation());
    /// // A spin about z_b is forbidden by the roller, but N still maps it.
    /// let spin = j.limb_rates(&Vector3::new(0.0, 0.0, 1.0));
    /// assert!(spin.amax() > 0.0);
    /// ```
    ///
    /// Reference: eq. 9, d_i ḋ_i = c_i e_i (a_i × b_i)ᵀ ω.
    #[inline]
    pub fn limb_rates(&self, omega: &Vector3<f64>) -> Vector2<f64> {
        Vector2::new(
            self.n.row(0).transpose().dot(omega) / self.lengths[0],
            self.n.row(1).transpose().dot(omega) / self.lengths[1],
        )
    }

    /// The angular velocity ω (base frame, rad/s) that produces `limb_rates` (m/s) under
    /// the nonholonomic constraint: the solution of N ω = D λ̇ (eq. 10).
    ///
    /// Row 3 gives ω_z = 0, so rows 1–2 reduce to a 2×2 system in (ω_x, ω_y), solved
    /// in closed form after scaling by D⁻¹.
    ///
    /// # Errors
    /// [`KinematicsError::NonFiniteRate`] for a NaN or infinite rate, and
    /// [`KinematicsError::SingularJacobian`] when the 2×2 block of D⁻¹N has a condition
    /// number above [`MAX_CONDITION`].
    ///
    /// ```
    /// use nalgebra::{Vector2, Vector3};
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_kinematics::Jacobian;
    /// let j = Jacobian::at(&Geometry::default(), &Euler::new(0.3, -0.2, 0.4).rotation());
    /// // The inverse of limb_rates on admissible ω (ω_z = 0).
    /// let w = Vector3::new(0.4, -0.7, 0.0);
    /// let back = j.angular_velocity(&j.limb_rates(&w)).unwrap();
    /// assert!((back - w).amax() < 1e-14);
    /// assert!(j.angular_velocity(&Vector2::new(f64::NAN, 0.0)).is_err());
    /// ```
    ///
    /// Reference: eq. 10.
    #[inline]
    pub fn angular_velocity(
        &self,
        limb_rates: &Vector2<f64>,
    ) -> Result<Vector3<f64>, KinematicsError> {
        if let Some(i) = limb_rates.iter().position(|r| !r.is_finite()) {
            return Err(KinematicsError::NonFiniteRate { limb: i + 1 });
        }
        let w = self.horizontal().angular_velocity(limb_rates)?;
        Ok(Vector3::new(w.x, w.y, 0.0))
    }

    /// The horizontal block of eq. 10: rows 1–2, columns 1–2 of N, with D.
    ///
    /// ```
    /// use nalgebra::{Rotation3, Vector2};
    /// use nswrist_geometry::Geometry;
    /// use nswrist_kinematics::Jacobian;
    /// let j = Jacobian::at(&Geometry::default(), &Rotation3::identity());
    /// let rates = Vector2::new(0.01, 0.02);
    /// let w = j.horizontal().angular_velocity(&rates).unwrap();
    /// assert_eq!(w, j.angular_velocity(&rates).unwrap().xy());
    /// ```
    #[inline]
    pub fn horizontal(&self) -> HorizontalBlock {
        HorizontalBlock {
            n: self.n.fixed_view::<2, 2>(0, 0).into_owned(),
            lengths: self.lengths,
        }
    }

    /// The 2-norm condition number of D⁻¹N, a measure of distance to a singularity
    /// (infinite at one). Computed by nalgebra's fixed-size 3×3 SVD.
    ///
    /// ```
    /// use nalgebra::Rotation3;
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_kinematics::Jacobian;
    /// let g = Geometry::default();
    /// let home = Jacobian::at(&g, &Rotation3::identity()).condition();
    /// // The default wrist is singular near (0.7, −0.8, 2.09) inside its workspace:
    /// // 6.4 at home, 4.1e3 at these rounded angles.
    /// let near = Jacobian::at(&g, &Euler::new(0.7, -0.8, 2.09).rotation()).condition();
    /// assert!(home < 10.0 && near > 1e3, "{home} {near}");
    /// ```
    ///
    /// Reference: eqs. 10–11.
    pub fn condition(&self) -> f64 {
        let scaled = Matrix3::from_diagonal(&Vector3::new(
            1.0 / self.lengths[0],
            1.0 / self.lengths[1],
            1.0,
        )) * self.n;
        let sv = scaled.singular_values();
        let (max, min) = (sv.max(), sv.min());
        if min > 0.0 {
            max / min
        } else if max.is_finite() {
            f64::INFINITY
        } else {
            f64::NAN
        }
    }
}

/// Rows 1–2, columns 1–2 of N (eq. 11) with the limb lengths: all that eq. 10 needs
/// once row 3 has given ω_z = 0, N_h (ω_x, ω_y)ᵀ = D_h λ̇.
///
/// For callers that evaluate the wrist many times a sample (a plant's integration
/// stages), built from the platform joints in the base frame without the whole N.
/// No heap allocation.
///
/// ```
/// use nalgebra::{Rotation3, Vector2};
/// use nswrist_geometry::{Euler, Geometry};
/// use nswrist_kinematics::{HorizontalBlock, Jacobian, limb_lengths};
///
/// let g = Geometry::default();
/// let r = Euler::new(0.3, -0.2, 0.4).rotation();
/// let joints = g.platform_joints().map(|b| r * b);
/// let block = HorizontalBlock::from_joints(&g, &joints, limb_lengths(&g, &r));
/// assert_eq!(block, Jacobian::at(&g, &r).horizontal());
/// let rates = Vector2::new(0.05, -0.02);
/// let w = block.angular_velocity(&rates).unwrap();
/// let full = Jacobian::at(&g, &r).angular_velocity(&rates).unwrap();
/// assert_eq!((w.x, w.y), (full.x, full.y));
/// ```
///
/// Reference: eqs. 10–11.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HorizontalBlock {
    /// Rows 1–2, columns 1–2 of N, m².
    n: Matrix2<f64>,
    /// (d₁, d₂), m.
    lengths: Vector2<f64>,
}

impl HorizontalBlock {
    /// The block from the platform joints in the base frame, p_i = R·B_i (m), and the
    /// limb lengths there, m (the caller answers for d_i = |p_i − A_i|).
    ///
    /// Row i is the horizontal part of A_i × p_i (eq. 11, with b_i in the base frame).
    ///
    /// ```
    /// use nalgebra::Rotation3;
    /// use nswrist_geometry::Geometry;
    /// use nswrist_kinematics::{HorizontalBlock, Jacobian, limb_lengths};
    /// let (g, r) = (Geometry::default(), Rotation3::identity());
    /// let block = HorizontalBlock::from_joints(&g, g.platform_joints(), limb_lengths(&g, &r));
    /// assert_eq!(block, Jacobian::at(&g, &r).horizontal());
    /// ```
    #[inline]
    pub fn from_joints(
        geometry: &Geometry,
        joints: &[Vector3<f64>; 2],
        lengths: Vector2<f64>,
    ) -> Self {
        let [a1, a2] = geometry.base_joints();
        let row =
            |a: &Vector3<f64>, p: &Vector3<f64>| (a.y * p.z - a.z * p.y, a.z * p.x - a.x * p.z);
        let (r1, r2) = (row(a1, &joints[0]), row(a2, &joints[1]));
        Self {
            n: Matrix2::new(r1.0, r1.1, r2.0, r2.1),
            lengths,
        }
    }

    /// (ω_x, ω_y), rad/s, from finite limb rates, m/s (eq. 10 with ω_z = 0).
    ///
    /// # Errors
    /// [`KinematicsError::SingularJacobian`] when the block of D⁻¹N has a condition
    /// number above [`MAX_CONDITION`] (or is not finite). A NaN rate gives a NaN ω:
    /// [`Jacobian::angular_velocity`] refuses non-finite rates by name.
    ///
    /// ```
    /// use nalgebra::{Rotation3, Vector2, Vector3};
    /// use nswrist_geometry::Geometry;
    /// use nswrist_kinematics::Jacobian;
    /// let j = Jacobian::at(&Geometry::default(), &Rotation3::identity());
    /// // At home the limbs move oppositely for a tilt about x_b, alike for one about y_b.
    /// let w = j.horizontal().angular_velocity(&j.limb_rates(&Vector3::y())).unwrap();
    /// assert!((w - Vector2::new(0.0, 1.0)).amax() < 1e-14);
    /// ```
    #[inline]
    pub fn angular_velocity(
        &self,
        limb_rates: &Vector2<f64>,
    ) -> Result<Vector2<f64>, KinematicsError> {
        // The refusal is judged on the scaled block D⁻¹N (the measure of eq. 10), but the
        // solve uses N itself with right-hand side D·ḋ: the same ω without a division by
        // the lengths on the data path, which the simulator's RK4 stages wait on.
        if self.exceeds_condition(MAX_CONDITION) {
            return Err(KinematicsError::SingularJacobian {
                condition: condition2(&self.scaled()),
            });
        }
        let n = &self.n;
        let r = limb_rates.component_mul(&self.lengths);
        // One division, not two: the stages wait on it.
        let inv = 1.0 / (n[(0, 0)] * n[(1, 1)] - n[(0, 1)] * n[(1, 0)]);
        Ok(Vector2::new(
            (n[(1, 1)] * r[0] - n[(0, 1)] * r[1]) * inv,
            (n[(0, 0)] * r[1] - n[(1, 0)] * r[0]) * inv,
        ))
    }

    /// The 2-norm condition number of the block of D⁻¹N: the map (ω_x, ω_y) ↦ (ḋ₁, ḋ₂),
    /// which is also the incremental FK's Newton matrix ∂(d₁, d₂)/∂(φx, φy) at φ = 0
    /// (eqs. 6–7 with the errata's left increment). Infinite at a singularity.
    ///
    /// ```
    /// use nalgebra::Rotation3;
    /// use nswrist_geometry::Geometry;
    /// use nswrist_kinematics::Jacobian;
    /// let block = Jacobian::at(&Geometry::default(), &Rotation3::identity()).horizontal();
    /// // At home the two rows are orthogonal and of equal norm.
    /// assert!((block.condition() - 1.0).abs() < 1e-12);
    /// ```
    ///
    /// Reference: eqs. 6–7, 10–11.
    pub fn condition(&self) -> f64 {
        condition2(&self.scaled())
    }

    /// D⁻¹N restricted to the block: the map (ω_x, ω_y) ↦ (ḋ₁, ḋ₂) when ω_z = 0.
    fn scaled(&self) -> Matrix2<f64> {
        Matrix2::new(
            self.n[(0, 0)] / self.lengths[0],
            self.n[(0, 1)] / self.lengths[0],
            self.n[(1, 0)] / self.lengths[1],
            self.n[(1, 1)] / self.lengths[1],
        )
    }

    /// Whether cond₂ of D⁻¹N's block exceeds `max` (or is not finite), by the
    /// division-free test cond + 1/cond = ‖M‖_F²/|det M| with every division
    /// cleared: rows n_i / d_i give ‖·‖_F² = |n₁|²/d₁² + |n₂|²/d₂² and
    /// |det| = |det n| / (d₁d₂), so multiply through by d₁²d₂².
    #[inline]
    fn exceeds_condition(&self, max: f64) -> bool {
        let n = &self.n;
        let (d1, d2) = (self.lengths[0], self.lengths[1]);
        let r1 = n[(0, 0)] * n[(0, 0)] + n[(0, 1)] * n[(0, 1)];
        let r2 = n[(1, 0)] * n[(1, 0)] + n[(1, 1)] * n[(1, 1)];
        let det = (n[(0, 0)] * n[(1, 1)] - n[(0, 1)] * n[(1, 0)]).abs();
        let f = r1 * d2 * d2 + r2 * d1 * d1;
        // Written so that NaN refuses.
        !(f.is_finite() && f <= (max + 1.0 / max) * det * d1 * d2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn with_lengths_given_the_ik_lengths_is_at() {
        let g = Geometry::default();
        let r = nswrist_geometry::Euler::new(0.3, -0.2, 0.4).rotation();
        let j = Jacobian::at(&g, &r);
        assert_eq!(
            Jacobian::with_lengths(&g, &r, crate::limb_lengths(&g, &r)),
            j
        );
    }

    #[test]
    fn the_division_free_condition_test_agrees_with_the_block() {
        let g = Geometry::default();
        for q in [
            nswrist_geometry::Euler::new(0.3, -0.2, 0.4),
            nswrist_geometry::Euler::new(1.4, 0.0, 0.0),
            nswrist_geometry::Euler::new(-0.9, 0.95, -1.0),
        ] {
            let j = Jacobian::at(&g, &q.rotation());
            let cond = condition2(&j.horizontal().scaled());
            // Bounds a hair either side of the block's own condition as well: the test's
            // threshold is max + 1/max exactly, not within 1 of it.
            for max in [
                2.0,
                5.0,
                10.0,
                30.0,
                1e3,
                cond * (1.0 - 1e-6),
                cond * (1.0 + 1e-6),
            ] {
                assert_eq!(
                    j.horizontal().exceeds_condition(max),
                    cond > max,
                    "{q:?} {cond} {max}"
                );
                assert_eq!(
                    j.horizontal().exceeds_condition(max),
                    crate::linalg::exceeds_condition(&j.horizontal().scaled(), max)
                );
            }
        }
    }
    use crate::limb_lengths;
    use nswrist_geometry::Euler;
    use proptest::prelude::*;

    fn pose() -> impl Strategy<Value = Euler> {
        (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(a, b, g)| Euler::new(a, b, g))
    }

    fn unit_ball() -> impl Strategy<Value = Vector3<f64>> {
        (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y, z)| Vector3::new(x, y, z))
    }

    /// d_i ḋ_i along ω by a central difference of eq. 5 over R(h) = exp(h \[ω\]×) R.
    fn fd_d_ddot(geo: &Geometry, r: &Rotation3<f64>, omega: &Vector3<f64>) -> Vector2<f64> {
        let h = 1e-5;
        let plus = limb_lengths(geo, &(Rotation3::new(omega * h) * r));
        let minus = limb_lengths(geo, &(Rotation3::new(-omega * h) * r));
        let d = limb_lengths(geo, r);
        (plus - minus).component_mul(&d) / (2.0 * h)
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256,
            rng_seed: proptest::test_runner::RngSeed::Fixed(49),
            ..ProptestConfig::default()
        })]
        #[test]
        fn n_matches_central_difference_of_ik(q in pose(), omega in unit_ball()) {
            // Any ω, not only horizontal ones: eq. 9 is plain rigid-body kinematics.
            let geo = Geometry::default();
            let r = q.rotation();
            let j = Jacobian::at(&geo, &r);
            let analytic = (j.n() * omega).xy();
            let fd = fd_d_ddot(&geo, &r, &omega);
            // Truncation h²/6 · |d³(d²/2)/dh³| ≲ 1e-12, round-off ε·d²/h ≈ 3e-12 (m²/s).
            prop_assert!((analytic - fd).abs().max() < 1e-10, "{analytic} vs {fd}");
            // ḋ_i = (Nω)_i / d_i agrees with the same difference.
            let rates = j.limb_rates(&omega).component_mul(&j.lengths());
            prop_assert!((rates - fd).abs().max() < 1e-10);
        }

        #[test]
        fn angular_velocity_inverts_limb_rates(q in pose(), w in unit_ball()) {
            let geo = Geometry::default();
            let j = Jacobian::at(&geo, &q.rotation());
            let omega = Vector3::new(w.x, w.y, 0.0);
            let back = j.angular_velocity(&j.limb_rates(&omega)).unwrap();
            // cond ≤ 45 in the workspace: ~45 ε relative.
            prop_assert!((back - omega).norm() < 1e-13, "{back} vs {omega}");
            prop_assert_eq!(back.z, 0.0);
            // And N ω = D λ̇ with λ̇ = (ḋ₁, ḋ₂, 0).
            let rates = j.limb_rates(&omega);
            let lambda = Vector3::new(rates[0], rates[1], 0.0);
            prop_assert!((j.n() * back - j.d() * lambda).norm() < 1e-15);
        }
    }

    /// ∂(d₁, d₂)/∂(φx, φy) at φ = 0 by central differences of eq. 5 over the left
    /// increment exp([φ]×) R of the incremental FK (errata): no Jacobian code involved.
    fn fd_newton_matrix(geo: &Geometry, r: &Rotation3<f64>) -> nalgebra::Matrix2<f64> {
        let h = 1e-5;
        let mut m = nalgebra::Matrix2::zeros();
        for (j, axis) in [Vector3::x(), Vector3::y()].into_iter().enumerate() {
            let plus = limb_lengths(geo, &(Rotation3::new(axis * h) * r));
            let minus = limb_lengths(geo, &(Rotation3::new(axis * -h) * r));
            m.set_column(j, &((plus - minus) / (2.0 * h)));
        }
        m
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256,
            rng_seed: proptest::test_runner::RngSeed::Fixed(11),
            ..ProptestConfig::default()
        })]
        /// `HorizontalBlock::condition` against the singular values (nalgebra's SVD) of the
        /// differenced FK Newton matrix, over the whole workspace |α|, |β| ≤ 1, every γ.
        #[test]
        fn block_condition_is_the_svd_ratio_of_the_differenced_newton_matrix(
            a in -1.0..1.0f64, b in -1.0..1.0f64, g in -std::f64::consts::PI..std::f64::consts::PI
        ) {
            let geo = Geometry::default();
            let r = Euler::new(a, b, g).rotation();
            let sv = fd_newton_matrix(&geo, &r).singular_values();
            let want = sv.max() / sv.min();
            let got = Jacobian::at(&geo, &r).horizontal().condition();
            // Entries good to ~1e-11 m (truncation h², round-off ε d/h); the ratio's
            // relative error is then about cond · 1e-10, so compare where it is modest.
            if want < 1e3 {
                prop_assert!((got - want).abs() <= 1e-8 * want * want, "{got} vs {want}");
            } else {
                prop_assert!(got > 0.5e3, "{got} vs {want}");
            }
        }
    }

    #[test]
    fn block_condition_is_infinite_at_a_singular_block_and_large_near_the_singular_set() {
        // Near (0.7, −0.8, 2π/3) the default wrist's D⁻¹N is singular (design notes).
        let geo = Geometry::default();
        let r = Euler::new(0.7, -0.8, 2.0 * std::f64::consts::FRAC_PI_3).rotation();
        assert!(Jacobian::at(&geo, &r).horizontal().condition() > 1e4);
        // Two equal rows: rank 1.
        let block = HorizontalBlock {
            n: nalgebra::Matrix2::new(0.1, 0.2, 0.1, 0.2),
            lengths: Vector2::new(0.3, 0.3),
        };
        assert_eq!(block.condition(), f64::INFINITY);
    }

    #[test]
    fn printed_platform_frame_b_fails_the_difference() {
        // Reading b_i in the platform frame (row (A_i × B_i)ᵀ, no R) agrees at home only.
        let geo = Geometry::default();
        let r = Euler::new(0.4, -0.3, 0.6).rotation();
        let omega = Vector3::new(0.3, -0.8, 0.0);
        let fd = fd_d_ddot(&geo, &r, &omega);
        let printed = Vector2::new(
            geo.base_joint(0).cross(&geo.platform_joint(0)).dot(&omega),
            geo.base_joint(1).cross(&geo.platform_joint(1)).dot(&omega),
        );
        let corrected = (Jacobian::at(&geo, &r).n() * omega).xy();
        assert!((corrected - fd).abs().max() < 1e-10);
        assert!((printed - fd).abs().max() > 1e-3, "{printed} vs {fd}");
    }

    #[test]
    fn condition_over_workspace_is_as_designed() {
        // Design notes: cond(D⁻¹N) stays under about 45 over |α|, |β|, |γ| ≤ 1.
        let geo = Geometry::default();
        let n = 12;
        let grid = |k: i32| -1.0 + 2.0 * f64::from(k) / f64::from(n);
        let mut worst: f64 = 0.0;
        for i in 0..=n {
            for j in 0..=n {
                for k in 0..=n {
                    let r = Euler::new(grid(i), grid(j), grid(k)).rotation();
                    worst = worst.max(Jacobian::at(&geo, &r).condition());
                }
            }
        }
        assert!(worst > 1.0 && worst < 45.0, "worst condition {worst}");
    }

    #[test]
    fn condition_matches_closed_form_at_home() {
        // At home the two limb rows are (±s, ∓s, 0)/d and (−s, −s, 0)/d: orthogonal and of
        // equal norm, so D⁻¹N = diag-like with singular values √2 s/d, √2 s/d and 1.
        let geo = Geometry::default();
        let j = Jacobian::at(&geo, &Rotation3::identity());
        let row = j.n().row(0).norm() / j.lengths()[0];
        let expected = if row > 1.0 { row } else { 1.0 / row };
        assert!((j.condition() - expected).abs() < 1e-12 * expected);
    }

    #[test]
    fn non_finite_rates_are_refused() {
        let j = Jacobian::at(&Geometry::default(), &Rotation3::identity());
        assert_eq!(
            j.angular_velocity(&Vector2::new(0.1, f64::NAN)),
            Err(KinematicsError::NonFiniteRate { limb: 2 })
        );
        assert_eq!(
            j.angular_velocity(&Vector2::new(f64::INFINITY, 0.0)),
            Err(KinematicsError::NonFiniteRate { limb: 1 })
        );
    }

    #[test]
    fn singular_pose_is_refused() {
        let geo = Geometry::default();
        let r = crate::test_support::singular_rotation(&geo);
        let j = Jacobian::at(&geo, &r);
        assert!(j.condition() > 1e10, "condition {}", j.condition());
        match j.angular_velocity(&Vector2::new(0.01, 0.0)) {
            Err(KinematicsError::SingularJacobian { condition }) => {
                assert!(condition > MAX_CONDITION)
            }
            other => panic!("expected SingularJacobian, got {other:?}"),
        }
    }
}

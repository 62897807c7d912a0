//! Fixed XYZ Euler angles (eq. 1), their extraction from a rotation (eq. 8) and the
//! workspace bound |α|, |β| ≤ c (eq. 21).

use nalgebra::{Matrix3, Rotation3};

#[cfg(not(feature = "std"))]
use num_traits::Float as _;

use crate::GeometryError;

/// Below this cos β, Euler extraction (eq. 8) refuses: α and γ lose meaning at β = ±π/2.
pub const GIMBAL_LOCK_COS_BETA: f64 = 1e-9;

/// Fixed XYZ Euler angles in radians: R = Rz(γ)·Ry(β)·Rx(α) (eq. 1).
///
/// α rotates about x_b, β about y_b, γ about z_b, all axes of the fixed base frame.
///
/// ```
/// use nswrist_geometry::Euler;
/// let q = Euler::new(0.3, -0.2, 0.4);
/// let back = Euler::from_rotation(&q.rotation()).unwrap();
/// assert!((back.beta - -0.2).abs() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Euler {
    /// Rotation about the base x axis, rad.
    pub alpha: f64,
    /// Rotation about the base y axis, rad.
    pub beta: f64,
    /// Rotation about the base z axis, rad.
    pub gamma: f64,
}

impl Euler {
    /// The home orientation, R = I.
    pub const ZERO: Self = Self::new(0.0, 0.0, 0.0);

    /// Angles (α, β, γ) in radians.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// // The paper's start (eq. 25): α = 1 rad, β = 0.5 rad, γ = 0.1 rad.
    /// let q = Euler::new(1.0, 0.5, 0.1);
    /// assert_eq!((q.alpha, q.beta, q.gamma), (1.0, 0.5, 0.1));
    /// ```
    pub const fn new(alpha: f64, beta: f64, gamma: f64) -> Self {
        Self { alpha, beta, gamma }
    }

    /// From `[α, β, γ]`.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// assert_eq!(Euler::from_array([1.0, 0.5, 0.1]), Euler::new(1.0, 0.5, 0.1));
    /// ```
    pub const fn from_array(a: [f64; 3]) -> Self {
        Self::new(a[0], a[1], a[2])
    }

    /// As `[α, β, γ]`.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// assert_eq!(Euler::new(1.0, 0.5, 0.1).to_array(), [1.0, 0.5, 0.1]);
    /// ```
    pub const fn to_array(self) -> [f64; 3] {
        [self.alpha, self.beta, self.gamma]
    }

    /// True when all three angles are finite.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// assert!(Euler::new(1.0, 0.5, 0.1).is_finite());
    /// assert!(!Euler::new(1.0, f64::NAN, 0.1).is_finite());
    /// ```
    pub fn is_finite(&self) -> bool {
        self.alpha.is_finite() && self.beta.is_finite() && self.gamma.is_finite()
    }

    /// The rotation matrix ᵇR_p of eq. 1, written out term by term.
    ///
    /// ```
    /// use nalgebra::{Rotation3, Vector3};
    /// use nswrist_geometry::Euler;
    /// let (a, b, g) = (0.3, -0.2, 0.4);
    /// // Rz(γ)·Ry(β)·Rx(α), composed by nalgebra about the fixed base axes.
    /// let composed = Rotation3::from_axis_angle(&Vector3::z_axis(), g)
    ///     * Rotation3::from_axis_angle(&Vector3::y_axis(), b)
    ///     * Rotation3::from_axis_angle(&Vector3::x_axis(), a);
    /// let r = Euler::new(a, b, g).rotation();
    /// assert!((r.matrix() - composed.matrix()).amax() < 1e-15);
    /// ```
    ///
    /// Reference: eq. 1.
    pub fn rotation(&self) -> Rotation3<f64> {
        EulerSinCos::of(self).rotation()
    }

    /// Extract the angles from a rotation, taking the + root for cos β (eq. 8 and the
    /// errata: |β| < π/2 in the whole workspace).
    ///
    /// β = atan2(−r31, +√(r11² + r21²)), γ = atan2(r21, r11), α = atan2(r32, r33).
    /// (Dividing both atan2 arguments by cos β > 0, as eq. 8 prints, changes nothing.)
    /// Where the second argument is positive (always for β; for α and γ inside
    /// ±π/2, the workspace) the arctangent of the quotient is taken instead, about half
    /// the cost of `atan2`, and within 2 ulp of it (test
    /// `quotient_arctangent_is_atan2_to_two_ulp`).
    ///
    /// # Errors
    /// [`GeometryError::GimbalLock`] when cos β ≤ [`GIMBAL_LOCK_COS_BETA`], and
    /// [`GeometryError::NonFinite`] for a matrix with NaN or infinite entries.
    ///
    /// ```
    /// use nswrist_geometry::{Euler, GeometryError};
    /// let q = Euler::new(1.0, 0.5, 0.1);
    /// let back = Euler::from_rotation(&q.rotation()).unwrap();
    /// assert!((back.alpha - 1.0).abs() < 1e-15 && (back.gamma - 0.1).abs() < 1e-15);
    /// // At β = π/2 α and γ are one rotation: refused.
    /// let locked = Euler::new(0.2, std::f64::consts::FRAC_PI_2, 0.1).rotation();
    /// assert!(matches!(
    ///     Euler::from_rotation(&locked),
    ///     Err(GeometryError::GimbalLock { .. })
    /// ));
    /// ```
    ///
    /// Reference: eq. 8.
    pub fn from_rotation(r: &Rotation3<f64>) -> Result<Self, GeometryError> {
        let m = r.matrix();
        let cos_beta = checked_cos_beta(m)?;
        Ok(Self::of_entries(m, cos_beta))
    }

    /// [`Euler::from_rotation`] and [`EulerSinCos::from_rotation`] of `r` at once, the
    /// same bits as each, with one check and one square root between them (the robot
    /// loop wants both of its estimate).
    ///
    /// # Errors
    /// As [`Euler::from_rotation`].
    ///
    /// ```
    /// use nswrist_geometry::{Euler, EulerSinCos};
    /// let r = Euler::new(0.3, -0.2, 0.4).rotation();
    /// let (q, sc) = Euler::from_rotation_with_trig(&r).unwrap();
    /// assert_eq!(q, Euler::from_rotation(&r).unwrap());
    /// assert_eq!(sc, EulerSinCos::from_rotation(&r).unwrap());
    /// ```
    pub fn from_rotation_with_trig(
        r: &Rotation3<f64>,
    ) -> Result<(Self, EulerSinCos), GeometryError> {
        let m = r.matrix();
        let cos_beta = checked_cos_beta(m)?;
        Ok((
            Self::of_entries(m, cos_beta),
            EulerSinCos::of_entries(m, cos_beta),
        ))
    }

    /// Eq. 8's arctangents of the entries, given cos β.
    #[inline]
    fn of_entries(m: &Matrix3<f64>, cos_beta: f64) -> Self {
        Self {
            alpha: angle_of(m[(2, 1)], m[(2, 2)]),
            beta: (-m[(2, 0)] / cos_beta).atan(),
            gamma: angle_of(m[(1, 0)], m[(0, 0)]),
        }
    }
}

/// The sines and cosines of fixed XYZ Euler angles (α, β, γ): what eq. 1 is built from.
///
/// A rotation gives them without trigonometry, by the entries that eq. 8 takes its
/// arctangents of: cos β = √(r11² + r21²) (+ root), sin β = −r31,
/// (cos γ, sin γ) = (r11, r21) / cos β and (cos α, sin α) = (r33, r32) / cos β. Callers
/// that move an orientation by small Euler increments (angle addition) and rebuild the
/// rotation skip the three arctangents and three `sin_cos` of the round trip through
/// [`Euler`].
///
/// ```
/// use nswrist_geometry::{Euler, EulerSinCos};
/// let q = Euler::new(0.3, -0.2, 0.4);
/// let sc = EulerSinCos::from_rotation(&q.rotation()).unwrap();
/// assert!((sc.sin[2] - 0.4f64.sin()).abs() < 1e-16);
/// assert!((sc.rotation().matrix() - q.rotation().matrix()).amax() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EulerSinCos {
    /// (sin α, sin β, sin γ).
    pub sin: [f64; 3],
    /// (cos α, cos β, cos γ).
    pub cos: [f64; 3],
}

impl EulerSinCos {
    /// The sines and cosines of `q`'s angles.
    ///
    /// ```
    /// use nswrist_geometry::{Euler, EulerSinCos};
    /// let sc = EulerSinCos::of(&Euler::new(0.0, std::f64::consts::FRAC_PI_6, 0.0));
    /// assert!((sc.sin[1] - 0.5).abs() < 1e-15 && sc.cos[0] == 1.0);
    /// ```
    pub fn of(q: &Euler) -> Self {
        let (sa, ca) = q.alpha.sin_cos();
        let (sb, cb) = q.beta.sin_cos();
        let (sg, cg) = q.gamma.sin_cos();
        Self {
            sin: [sa, sb, sg],
            cos: [ca, cb, cg],
        }
    }

    /// (sin α, cos α).
    ///
    /// ```
    /// use nswrist_geometry::{Euler, EulerSinCos};
    /// let (s, c) = EulerSinCos::of(&Euler::new(1.0, 0.5, 0.1)).alpha();
    /// assert_eq!((s, c), 1.0f64.sin_cos());
    /// ```
    #[inline]
    pub fn alpha(&self) -> (f64, f64) {
        (self.sin[0], self.cos[0])
    }

    /// (sin β, cos β): what a chart point at this orientation needs.
    ///
    /// ```
    /// use nswrist_geometry::{Euler, EulerSinCos};
    /// let (s, c) = EulerSinCos::of(&Euler::new(1.0, 0.5, 0.1)).beta();
    /// assert_eq!((s, c), 0.5f64.sin_cos());
    /// ```
    #[inline]
    pub fn beta(&self) -> (f64, f64) {
        (self.sin[1], self.cos[1])
    }

    /// (sin γ, cos γ).
    ///
    /// ```
    /// use nswrist_geometry::{Euler, EulerSinCos};
    /// let (s, c) = EulerSinCos::of(&Euler::new(1.0, 0.5, 0.1)).gamma();
    /// assert_eq!((s, c), 0.1f64.sin_cos());
    /// ```
    #[inline]
    pub fn gamma(&self) -> (f64, f64) {
        (self.sin[2], self.cos[2])
    }

    /// Those of the angles [`Euler::from_rotation`] extracts from `r` (eq. 8, + root),
    /// read off its entries: one square root and one division.
    ///
    /// # Errors
    /// As [`Euler::from_rotation`]: [`GeometryError::GimbalLock`] when
    /// cos β ≤ [`GIMBAL_LOCK_COS_BETA`], [`GeometryError::NonFinite`] for NaN or infinite
    /// entries.
    ///
    /// ```
    /// use nswrist_geometry::{Euler, EulerSinCos};
    /// let q = Euler::new(1.0, 0.5, 0.1);
    /// let sc = EulerSinCos::from_rotation(&q.rotation()).unwrap();
    /// let direct = EulerSinCos::of(&q);
    /// for i in 0..3 {
    ///     assert!((sc.sin[i] - direct.sin[i]).abs() < 1e-15);
    ///     assert!((sc.cos[i] - direct.cos[i]).abs() < 1e-15);
    /// }
    /// ```
    ///
    /// Reference: eqs. 1 and 8.
    pub fn from_rotation(r: &Rotation3<f64>) -> Result<Self, GeometryError> {
        let m = r.matrix();
        let cos_beta = checked_cos_beta(m)?;
        Ok(Self::of_entries(m, cos_beta))
    }

    /// The entries over cos β.
    #[inline]
    fn of_entries(m: &Matrix3<f64>, cos_beta: f64) -> Self {
        let inv = 1.0 / cos_beta;
        Self {
            sin: [m[(2, 1)] * inv, -m[(2, 0)], m[(1, 0)] * inv],
            cos: [m[(2, 2)] * inv, cos_beta, m[(0, 0)] * inv],
        }
    }

    /// The rotation ᵇR_p of eq. 1, written out term by term.
    ///
    /// ```
    /// use nswrist_geometry::{Euler, EulerSinCos};
    /// let q = Euler::new(1.0, 0.5, 0.1);
    /// // The same bits as Euler::rotation, which is built from these.
    /// assert_eq!(EulerSinCos::of(&q).rotation(), q.rotation());
    /// ```
    ///
    /// Reference: eq. 1.
    pub fn rotation(&self) -> Rotation3<f64> {
        let [sa, sb, sg] = self.sin;
        let [ca, cb, cg] = self.cos;
        #[rustfmt::skip]
        let m = Matrix3::new(
            cb * cg, sa * sb * cg - ca * sg, ca * sb * cg + sa * sg,
            cb * sg, sa * sb * sg + ca * cg, ca * sb * sg - sa * cg,
            -sb,     sa * cb,                ca * cb,
        );
        Rotation3::from_matrix_unchecked(m)
    }
}

/// atan2(y, x) for finite y, x: by atan(y / x) when x > 0, where that is the same angle,
/// in (−π/2, π/2), at about half the cost; by `atan2` elsewhere.
#[inline]
fn angle_of(y: f64, x: f64) -> f64 {
    if x > 0.0 { (y / x).atan() } else { y.atan2(x) }
}

/// cos β = +√(r11² + r21²) of a finite rotation matrix away from gimbal lock (eq. 8).
fn checked_cos_beta(m: &Matrix3<f64>) -> Result<f64, GeometryError> {
    if m.iter().any(|x| !x.is_finite()) {
        return Err(GeometryError::NonFinite {
            field: crate::Field::key("rotation"),
        });
    }
    // A plain square root: entries of a rotation cannot overflow, and `hypot` costs
    // several times more in the simulator's sample loop.
    let cos_beta = (m[(0, 0)] * m[(0, 0)] + m[(1, 0)] * m[(1, 0)]).sqrt();
    if cos_beta <= GIMBAL_LOCK_COS_BETA {
        return Err(GeometryError::GimbalLock { cos_beta });
    }
    Ok(cos_beta)
}

/// The workspace bound c of eq. 21: |α|, |β| ≤ c with 0 < c < π/2.
///
/// A `WorkspaceBound` that exists is valid.
///
/// ```
/// use nswrist_geometry::{Euler, WorkspaceBound};
/// let c = WorkspaceBound::new(1.0).unwrap();
/// assert!(c.contains(&Euler::new(1.0, 0.5, 3.0)));
/// assert!(WorkspaceBound::new(2.0).is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct WorkspaceBound(f64);

impl WorkspaceBound {
    /// The paper's c = 1 rad (Section VI).
    ///
    /// ```
    /// use nswrist_geometry::WorkspaceBound;
    /// assert_eq!(WorkspaceBound::PAPER, WorkspaceBound::new(1.0).unwrap());
    /// ```
    pub const PAPER: Self = Self(1.0);

    /// Validate c ∈ (0, π/2), in radians.
    ///
    /// # Errors
    /// [`GeometryError::InvalidBound`] naming `c`.
    ///
    /// ```
    /// use nswrist_geometry::{GeometryError, WorkspaceBound};
    /// // The paper's c = 1 rad (Section VI).
    /// assert_eq!(WorkspaceBound::new(1.0).unwrap().value(), 1.0);
    /// // c = π/2 would allow gimbal lock.
    /// assert!(matches!(
    ///     WorkspaceBound::new(std::f64::consts::FRAC_PI_2),
    ///     Err(GeometryError::InvalidBound { parameter: "c", .. })
    /// ));
    /// ```
    pub fn new(c: f64) -> Result<Self, GeometryError> {
        if c.is_finite() && c > 0.0 && c < core::f64::consts::FRAC_PI_2 {
            Ok(Self(c))
        } else {
            Err(GeometryError::InvalidBound {
                parameter: "c",
                value: c,
            })
        }
    }

    /// The bound c in radians.
    ///
    /// ```
    /// use nswrist_geometry::WorkspaceBound;
    /// assert_eq!(WorkspaceBound::new(0.8).unwrap().value(), 0.8);
    /// ```
    pub const fn value(self) -> f64 {
        self.0
    }

    /// True when |α| ≤ c and |β| ≤ c (γ is unbounded).
    ///
    /// ```
    /// use nswrist_geometry::{Euler, WorkspaceBound};
    /// let c = WorkspaceBound::new(1.0).unwrap();
    /// // On the bound is inside (the paper's start has α = c); γ is free.
    /// assert!(c.contains(&Euler::new(1.0, -1.0, 3.0)));
    /// assert!(!c.contains(&Euler::new(0.0, 1.01, 0.0)));
    /// ```
    pub fn contains(self, q: &Euler) -> bool {
        q.alpha.abs() <= self.0 && q.beta.abs() <= self.0
    }
}

#[cfg(feature = "serde")]
impl<'de> serde::Deserialize<'de> for WorkspaceBound {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let c = <f64 as serde::Deserialize>::deserialize(d)?;
        Self::new(c).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use proptest::prelude::*;

    #[test]
    fn the_bound_keeps_its_value() {
        assert_eq!(WorkspaceBound::new(0.7).unwrap().value(), 0.7);
    }

    #[cfg(feature = "serde")]
    #[test]
    fn a_bound_deserialises_through_its_check() {
        use serde::Deserialize as _;
        use serde::de::IntoDeserializer as _;
        use serde::de::value::{Error, F64Deserializer};
        let read = |c: f64| {
            let d: F64Deserializer<Error> = c.into_deserializer();
            WorkspaceBound::deserialize(d)
        };
        assert_eq!(read(0.7).unwrap().value(), 0.7);
        assert!(read(2.0).is_err());
        assert!(read(f64::NAN).is_err());
    }

    #[test]
    fn arrays_keep_the_order_alpha_beta_gamma() {
        let q = Euler::new(0.1, -0.2, 0.3);
        assert_eq!(q.to_array(), [0.1, -0.2, 0.3]);
        assert_eq!(Euler::from_array(q.to_array()), q);
    }

    #[test]
    fn one_non_finite_angle_makes_the_orientation_non_finite() {
        assert!(Euler::new(0.1, -0.2, 0.3).is_finite());
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(!Euler::new(bad, 0.0, 0.0).is_finite());
            assert!(!Euler::new(0.0, bad, 0.0).is_finite());
            assert!(!Euler::new(0.0, 0.0, bad).is_finite());
        }
    }

    /// An independent composition of eq. 1 from elementary rotations.
    fn composed(q: &Euler) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&Vector3::z_axis(), q.gamma)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), q.beta)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), q.alpha)
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256,
            rng_seed: proptest::test_runner::RngSeed::Fixed(41),
            ..ProptestConfig::default()
        })]
        #[test]
        fn eq1_matches_composed_elementary_rotations(
            a in -3.0..3.0f64, b in -1.5..1.5f64, g in -3.0..3.0f64
        ) {
            let q = Euler::new(a, b, g);
            let diff = (q.rotation().matrix() - composed(&q).matrix()).abs().max();
            prop_assert!(diff < 1e-15, "diff {diff}");
        }

        #[test]
        fn eq8_inverts_eq1(a in -3.1..3.1f64, b in -1.57..1.57f64, g in -3.1..3.1f64) {
            let q = Euler::new(a, b, g);
            let back = Euler::from_rotation(&q.rotation()).unwrap();
            // atan2-based recovery is well conditioned away from gimbal lock.
            let tol = 1e-13 / b.cos();
            prop_assert!((back.alpha - a).abs() < tol);
            prop_assert!((back.beta - b).abs() < 1e-13);
            prop_assert!((back.gamma - g).abs() < tol);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256,
            rng_seed: proptest::test_runner::RngSeed::Fixed(42),
            ..ProptestConfig::default()
        })]
        /// The sines and cosines read off a rotation are those of the angles eq. 8
        /// extracts (libm's sin and cos of the atan2 results: an independent path), and
        /// rebuild the same rotation.
        #[test]
        fn sin_cos_from_rotation_match_the_extracted_angles(
            a in -3.1..3.1f64, b in -1.5..1.5f64, g in -3.1..3.1f64
        ) {
            let r = Euler::new(a, b, g).rotation();
            let sc = EulerSinCos::from_rotation(&r).unwrap();
            let by_angles = EulerSinCos::of(&Euler::from_rotation(&r).unwrap());
            let tol = 1e-15 / b.cos();
            for i in 0..3 {
                prop_assert!((sc.sin[i] - by_angles.sin[i]).abs() < tol, "sin {i}");
                prop_assert!((sc.cos[i] - by_angles.cos[i]).abs() < tol, "cos {i}");
            }
            prop_assert!((sc.rotation().matrix() - r.matrix()).amax() < 4.0 * tol);
        }
    }

    #[test]
    fn sin_cos_from_rotation_refuses_as_the_angles_do() {
        let lock = Euler::new(0.3, std::f64::consts::FRAC_PI_2, 0.2).rotation();
        assert!(matches!(
            EulerSinCos::from_rotation(&lock),
            Err(GeometryError::GimbalLock { .. })
        ));
        let nan = Euler::new(f64::NAN, 0.0, 0.0).rotation();
        assert!(matches!(
            EulerSinCos::from_rotation(&nan),
            Err(GeometryError::NonFinite { .. })
        ));
    }

    /// Distance in units in the last place (same sign, finite).
    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 4096,
            rng_seed: proptest::test_runner::RngSeed::Fixed(43),
            ..ProptestConfig::default()
        })]
        /// The quotient path against libm's atan2 (the independent check): at most 2 ulp
        /// apart, over every direction and over moduli from tiny to huge.
        #[test]
        fn quotient_arctangent_is_atan2_to_two_ulp(
            angle in -3.2..3.2f64, scale in prop_oneof![1e-300..1e-3f64, 1e-3..1e3f64, 1e3..1e300f64]
        ) {
            let (y, x) = (scale * angle.sin(), scale * angle.cos());
            let (got, reference) = (angle_of(y, x), y.atan2(x));
            prop_assert!(ulps(got, reference) <= 2 || (got - reference).abs() < 1e-300,
                "{got} vs {reference}");
        }
    }

    #[test]
    fn quotient_arctangent_keeps_the_quadrants_and_axes() {
        // x = ±0 must take atan2: y / 0 is NaN at y = 0, and y / −0 flips the sign of
        // the ±π/2 atan2 gives.
        for (y, x) in [
            (0.0, 0.0),
            (-0.0, 0.0),
            (0.0, -0.0),
            (1.0, -0.0),
            (-1.0, -0.0),
            (0.0, 1.0),
            (-0.0, 1.0),
            (1.0, 0.0),
            (-1.0, 0.0),
            (0.0, -1.0),
            (-0.0, -1.0),
            (1.0, -1e-300),
            (-1.0, -1e-300),
            (1.0, 1e-300),
            (-1.0, 1e-300),
            (1e-300, 1.0),
            (3.0, -4.0),
            (-3.0, -4.0),
            (3.0, 4.0),
            (-3.0, 4.0),
        ] {
            let (got, reference) = (angle_of(y, x), y.atan2(x));
            assert!(
                ulps(got, reference) <= 1,
                "({y}, {x}): {got} vs {reference}"
            );
        }
    }

    /// A rotation of +90° about x written with r33 = −0 (as a user's matrix may be): eq. 8
    /// gives α = atan2(r32, r33) = atan2(1, −0) = +π/2, the angle the matrix rotates by.
    #[test]
    fn a_negative_zero_entry_keeps_the_angle() {
        let m = Matrix3::new(1.0, 0.0, 0.0, 0.0, -0.0, -1.0, 0.0, 1.0, -0.0);
        let r = Rotation3::from_matrix_unchecked(m);
        let q = Euler::from_rotation(&r).unwrap();
        assert_eq!(q.alpha, std::f64::consts::FRAC_PI_2);
        assert_eq!((q.beta, q.gamma), (0.0, 0.0));
        // The independent check: Eq. 1 of the angles read off is the matrix itself.
        assert!((q.rotation().matrix() - m).abs().max() < 1e-15);
    }

    #[test]
    fn gimbal_lock_is_an_error_not_nan() {
        for b in [std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2] {
            let r = Euler::new(0.3, b, 0.2).rotation();
            assert!(matches!(
                Euler::from_rotation(&r),
                Err(GeometryError::GimbalLock { .. })
            ));
        }
    }

    #[test]
    fn negative_root_of_eq8_would_give_a_different_pose() {
        // The − root picks β' = π − β, outside the workspace: the + root is the only
        // choice that reproduces the pose in |β| < π/2.
        let q = Euler::new(0.2, 0.4, -0.1);
        let m = q.rotation().into_inner();
        let minus_root = (-m[(2, 0)]).atan2(-(m[(0, 0)].hypot(m[(1, 0)])));
        assert!(minus_root.abs() > std::f64::consts::FRAC_PI_2);
        assert!((Euler::from_rotation(&q.rotation()).unwrap().beta - 0.4).abs() < 1e-15);
    }

    #[test]
    fn non_finite_rotation_is_refused() {
        let r = Euler::new(f64::NAN, 0.0, 0.0).rotation();
        assert!(matches!(
            Euler::from_rotation(&r),
            Err(GeometryError::NonFinite { .. })
        ));
    }

    #[test]
    fn bound_refuses_outside_open_interval() {
        for c in [0.0, -0.1, std::f64::consts::FRAC_PI_2, 2.0, f64::NAN] {
            assert!(matches!(
                WorkspaceBound::new(c),
                Err(GeometryError::InvalidBound { parameter: "c", .. })
            ));
        }
        let c = WorkspaceBound::new(1.0).unwrap();
        assert!(!c.contains(&Euler::new(0.0, 1.0001, 0.0)));
    }
}

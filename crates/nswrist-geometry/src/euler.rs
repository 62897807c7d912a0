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
    pub const fn new(alpha: f64, beta: f64, gamma: f64) -> Self {
        Self { alpha, beta, gamma }
    }

    /// From `[α, β, γ]`.
    pub const fn from_array(a: [f64; 3]) -> Self {
        Self::new(a[0], a[1], a[2])
    }

    /// As `[α, β, γ]`.
    pub const fn to_array(self) -> [f64; 3] {
        [self.alpha, self.beta, self.gamma]
    }

    /// True when all three angles are finite.
    pub fn is_finite(&self) -> bool {
        self.alpha.is_finite() && self.beta.is_finite() && self.gamma.is_finite()
    }

    /// The rotation matrix ᵇR_p of eq. 1, written out term by term.
    ///
    /// Reference: eq. 1.
    pub fn rotation(&self) -> Rotation3<f64> {
        let (sa, ca) = self.alpha.sin_cos();
        let (sb, cb) = self.beta.sin_cos();
        let (sg, cg) = self.gamma.sin_cos();
        #[rustfmt::skip]
        let m = Matrix3::new(
            cb * cg, sa * sb * cg - ca * sg, ca * sb * cg + sa * sg,
            cb * sg, sa * sb * sg + ca * cg, ca * sb * sg - sa * cg,
            -sb,     sa * cb,                ca * cb,
        );
        Rotation3::from_matrix_unchecked(m)
    }

    /// Extract the angles from a rotation, taking the + root for cos β (eq. 8 and the
    /// errata: |β| < π/2 in the whole workspace).
    ///
    /// β = atan2(−r31, +√(r11² + r21²)), γ = atan2(r21, r11), α = atan2(r32, r33).
    /// (Dividing both atan2 arguments by cos β > 0, as eq. 8 prints, changes nothing.)
    ///
    /// # Errors
    /// [`GeometryError::GimbalLock`] when cos β ≤ [`GIMBAL_LOCK_COS_BETA`], and
    /// [`GeometryError::NonFinite`] for a matrix with NaN or infinite entries.
    ///
    /// Reference: eq. 8.
    pub fn from_rotation(r: &Rotation3<f64>) -> Result<Self, GeometryError> {
        let m = r.matrix();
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
        Ok(Self {
            alpha: m[(2, 1)].atan2(m[(2, 2)]),
            beta: (-m[(2, 0)]).atan2(cos_beta),
            gamma: m[(1, 0)].atan2(m[(0, 0)]),
        })
    }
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
    /// Validate c ∈ (0, π/2), in radians.
    ///
    /// # Errors
    /// [`GeometryError::InvalidBound`] naming `c`.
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
    pub const fn value(self) -> f64 {
        self.0
    }

    /// True when |α| ≤ c and |β| ≤ c (γ is unbounded).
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

//! The joint layout of the two SPU limbs and its validation.

use nalgebra::{Matrix3, Rotation3, Vector3};
#[cfg(not(feature = "std"))]
use num_traits::Float as _;

use crate::GeometryError;
use crate::error::Field;

/// The smallest distance, in metres, of a joint from O and between the two joints of one body.
pub const MIN_JOINT_DISTANCE: f64 = 1e-4;

/// The largest condition number of D⁻¹N (eqs. 10–11) accepted at the home orientation.
pub const MAX_HOME_CONDITION: f64 = 1e6;

/// The largest |o_i| accepted for a limb-length offset, m: an encoder zero that is off by
/// more than 10 cm is a wrong file, not a calibration.
pub const MAX_LENGTH_OFFSET: f64 = 0.1;

/// A validated joint layout of the nS-2SPU wrist, in metres.
///
/// - `A_i` (base joint of limb i) is fixed in the base frame.
/// - `B_i` (platform joint of limb i) is fixed in the platform frame, so in the base
///   frame it is R·B_i.
/// - The limb length is d_i = |R·B_i − A_i| (eq. 5).
///
/// In the paper's notation c_i = |A_i|, a_i = A_i / c_i, e_i = |B_i|, b_i = B_i / e_i.
///
/// A `Geometry` that exists is valid: finite, every joint away from O, the two joints of
/// each body apart, both limbs of non-zero length and D⁻¹N well conditioned at home.
///
/// It also carries the limb-length offsets o_i of the encoders (m, default 0, each
/// |o_i| < [`MAX_LENGTH_OFFSET`]): the true length of limb i is its reading plus o_i.
/// The offsets never enter d_i = |R·B_i − A_i|; only code that turns *readings* into
/// lengths (the estimator of the kinematics crate) adds them.
///
/// ```
/// use nswrist_geometry::Geometry;
/// let g = Geometry::default();
/// // At home both limbs are √(0.05² + 0.35²) ≈ 0.3536 m long.
/// let d = (g.platform_joint(0) - g.base_joint(0)).norm();
/// assert!((d - 0.3536).abs() < 1e-4);
/// ```
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "GeometrySpec", into = "GeometrySpec")
)]
pub struct Geometry {
    base_joints: [Vector3<f64>; 2],
    platform_joints: [Vector3<f64>; 2],
    /// o_1, o_2: true length = reading + o_i, m.
    length_offsets: [f64; 2],
}

/// The plain-data form of a [`Geometry`], lengths in metres: what a geometry file holds
/// (the simulator reads and writes it as TOML).
///
/// ```toml
/// base_joints = [[0.1414, 0.1414, -0.3], [0.1414, -0.1414, -0.3]]
/// platform_joints = [[0.106, 0.106, 0.05], [0.106, -0.106, 0.05]]
/// length_offsets = [0.001, -0.0005]   # optional, default [0, 0]
/// ```
///
/// It becomes a [`Geometry`] by `try_from`, which validates it:
///
/// ```
/// use nswrist_geometry::{Geometry, GeometrySpec};
/// let spec = GeometrySpec {
///     base_joints: [[0.1414, 0.1414, -0.3], [0.1414, -0.1414, -0.3]],
///     platform_joints: [[0.106, 0.106, 0.05], [0.106, -0.106, 0.05]],
///     length_offsets: [0.001, -0.0005],
/// };
/// let g = Geometry::try_from(spec.clone()).unwrap();
/// assert_eq!(g.length_offsets(), [0.001, -0.0005]);
/// assert_eq!(GeometrySpec::from(g), spec);
/// ```
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct GeometrySpec {
    /// A_1 and A_2 in the base frame, m.
    pub base_joints: [[f64; 3]; 2],
    /// B_1 and B_2 in the platform frame, m.
    pub platform_joints: [[f64; 3]; 2],
    /// o_1, o_2: true limb length = reading + o_i, m. Optional in a file (default
    /// [0, 0]) and not written when both are zero.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "is_zero_pair")
    )]
    pub length_offsets: [f64; 2],
}

#[cfg(feature = "serde")]
fn is_zero_pair(o: &[f64; 2]) -> bool {
    o[0] == 0.0 && o[1] == 0.0
}

impl Default for Geometry {
    /// The project's default layout (design notes): φ1 = +45°, φ2 = −45°,
    /// A_i = (0.20 cos φ_i, 0.20 sin φ_i, −0.30), B_i = (0.15 cos φ_i, 0.15 sin φ_i, +0.05).
    fn default() -> Self {
        let joint = |r: f64, phi: f64, z: f64| Vector3::new(r * phi.cos(), r * phi.sin(), z);
        let phi = core::f64::consts::FRAC_PI_4;
        Self {
            base_joints: [joint(0.20, phi, -0.30), joint(0.20, -phi, -0.30)],
            platform_joints: [joint(0.15, phi, 0.05), joint(0.15, -phi, 0.05)],
            length_offsets: [0.0; 2],
        }
    }
}

impl Geometry {
    /// Validate a layout: `base` are A_1, A_2 (base frame), `platform` are B_1, B_2
    /// (platform frame), all in metres. The length offsets are zero; see
    /// [`Geometry::with_length_offsets`].
    ///
    /// # Errors
    /// [`GeometryError::NonFinite`], [`GeometryError::JointAtCentre`],
    /// [`GeometryError::CoincidentJoints`], [`GeometryError::DegenerateLimb`] or
    /// [`GeometryError::SingularAtHome`], each naming the field at fault.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nswrist_geometry::{Geometry, GeometryError};
    /// let base = [Vector3::new(0.14, 0.14, -0.3), Vector3::new(0.14, -0.14, -0.3)];
    /// let platform = [Vector3::new(0.1, 0.1, 0.05), Vector3::new(0.1, -0.1, 0.05)];
    /// assert!(Geometry::new(base, platform).is_ok());
    /// // Both platform joints at one point: the limbs would act alike.
    /// let same = [platform[0], platform[0]];
    /// assert!(matches!(
    ///     Geometry::new(base, same),
    ///     Err(GeometryError::CoincidentJoints { field: "platform_joints", .. })
    /// ));
    /// ```
    pub fn new(
        base: [Vector3<f64>; 2],
        platform: [Vector3<f64>; 2],
    ) -> Result<Self, GeometryError> {
        for (name, joints) in [("base_joints", &base), ("platform_joints", &platform)] {
            for (i, p) in joints.iter().enumerate() {
                if let Some(j) = p.iter().position(|x| !x.is_finite()) {
                    return Err(GeometryError::NonFinite {
                        field: Field::coordinate(name, i, j),
                    });
                }
                let radius = p.norm();
                if radius < MIN_JOINT_DISTANCE {
                    return Err(GeometryError::JointAtCentre {
                        field: Field::element(name, i),
                        radius,
                        min: MIN_JOINT_DISTANCE,
                    });
                }
            }
            let distance = (joints[0] - joints[1]).norm();
            if distance < MIN_JOINT_DISTANCE {
                return Err(GeometryError::CoincidentJoints {
                    field: name,
                    distance,
                    min: MIN_JOINT_DISTANCE,
                });
            }
        }
        for i in 0..2 {
            let length = (platform[i] - base[i]).norm();
            if length < MIN_JOINT_DISTANCE {
                return Err(GeometryError::DegenerateLimb {
                    limb: i + 1,
                    length,
                });
            }
        }
        let geometry = Self {
            base_joints: base,
            platform_joints: platform,
            length_offsets: [0.0; 2],
        };
        let condition = geometry.home_condition();
        if condition.is_nan() || condition > MAX_HOME_CONDITION {
            return Err(GeometryError::SingularAtHome {
                condition,
                max: MAX_HOME_CONDITION,
            });
        }
        Ok(geometry)
    }

    /// The same layout with limb-length offsets `offsets` = [o_1, o_2], m: the true length
    /// of limb i is its reading plus o_i.
    ///
    /// ```
    /// use nswrist_geometry::Geometry;
    /// let g = Geometry::default().with_length_offsets([1e-3, -2e-3]).unwrap();
    /// assert_eq!(g.length_offsets(), [1e-3, -2e-3]);
    /// assert!(Geometry::default().with_length_offsets([0.0, 0.2]).is_err());
    /// ```
    ///
    /// # Errors
    /// [`GeometryError::NonFinite`] or [`GeometryError::OffsetTooLarge`] naming
    /// `length_offsets[i]` (|o_i| must be below [`MAX_LENGTH_OFFSET`]).
    pub fn with_length_offsets(mut self, offsets: [f64; 2]) -> Result<Self, GeometryError> {
        for (i, &o) in offsets.iter().enumerate() {
            if !o.is_finite() {
                return Err(GeometryError::NonFinite {
                    field: Field::element("length_offsets", i),
                });
            }
            if o.abs() >= MAX_LENGTH_OFFSET {
                return Err(GeometryError::OffsetTooLarge {
                    field: Field::element("length_offsets", i),
                    value: o,
                    max: MAX_LENGTH_OFFSET,
                });
            }
        }
        self.length_offsets = offsets;
        Ok(self)
    }

    /// Base joint A_i (i = 0 or 1) in the base frame, m.
    ///
    /// ```
    /// use nswrist_geometry::Geometry;
    /// // The default A_1 is 0.2 m out at +45°, 0.3 m below O.
    /// let a = Geometry::default().base_joint(0);
    /// assert!((a.xy().norm() - 0.2).abs() < 1e-15 && a.z == -0.3);
    /// ```
    ///
    /// # Panics
    /// If `i > 1`.
    pub fn base_joint(&self, i: usize) -> Vector3<f64> {
        self.base_joints[i]
    }

    /// Platform joint B_i (i = 0 or 1) in the platform frame, m.
    ///
    /// ```
    /// use nswrist_geometry::Geometry;
    /// // The default B_2 is 0.15 m out at −45°, 0.05 m above O.
    /// let b = Geometry::default().platform_joint(1);
    /// assert!((b.xy().norm() - 0.15).abs() < 1e-15 && b.y < 0.0 && b.z == 0.05);
    /// ```
    ///
    /// # Panics
    /// If `i > 1`.
    pub fn platform_joint(&self, i: usize) -> Vector3<f64> {
        self.platform_joints[i]
    }

    /// Both base joints A_1, A_2, m.
    ///
    /// ```
    /// use nswrist_geometry::Geometry;
    /// let g = Geometry::default();
    /// assert_eq!(g.base_joints()[1], g.base_joint(1));
    /// ```
    pub fn base_joints(&self) -> &[Vector3<f64>; 2] {
        &self.base_joints
    }

    /// Both platform joints B_1, B_2 (platform frame), m.
    ///
    /// ```
    /// use nswrist_geometry::{Euler, Geometry};
    /// let g = Geometry::default();
    /// // In the base frame B_i moves with the platform: R·B_i.
    /// let r = Euler::new(0.0, 0.0, 0.5).rotation();
    /// let moved = r * g.platform_joints()[0];
    /// assert!((moved.z - 0.05).abs() < 1e-15); // a turn about z_b keeps the height
    /// ```
    pub fn platform_joints(&self) -> &[Vector3<f64>; 2] {
        &self.platform_joints
    }

    /// The limb-length offsets [o_1, o_2], m: true length = reading + o_i.
    ///
    /// ```
    /// use nswrist_geometry::Geometry;
    /// assert_eq!(Geometry::default().length_offsets(), [0.0, 0.0]);
    /// ```
    pub fn length_offsets(&self) -> [f64; 2] {
        self.length_offsets
    }

    /// The 2-norm condition number of D⁻¹N at R = I, used to refuse singular layouts.
    ///
    /// Row i of N is (A_i × B_i)ᵀ = c_i e_i (a_i × b_i)ᵀ (eq. 11), the third row k_bᵀ.
    /// The kinematics crate owns the general Jacobian; this is the home case only.
    fn home_condition(&self) -> f64 {
        let r = Rotation3::identity();
        let mut m = Matrix3::zeros();
        for i in 0..2 {
            let b = r * self.platform_joints[i];
            let d = (b - self.base_joints[i]).norm();
            let row = self.base_joints[i].cross(&b) / d;
            m.row_mut(i).copy_from(&row.transpose());
        }
        m[(2, 2)] = 1.0;
        let sv = m.singular_values();
        let (max, min) = (sv.max(), sv.min());
        if min > 0.0 { max / min } else { f64::INFINITY }
    }
}

impl TryFrom<GeometrySpec> for Geometry {
    type Error = GeometryError;

    fn try_from(spec: GeometrySpec) -> Result<Self, Self::Error> {
        let v = |a: [f64; 3]| Vector3::from(a);
        Self::new(
            [v(spec.base_joints[0]), v(spec.base_joints[1])],
            [v(spec.platform_joints[0]), v(spec.platform_joints[1])],
        )?
        .with_length_offsets(spec.length_offsets)
    }
}

impl From<Geometry> for GeometrySpec {
    fn from(g: Geometry) -> Self {
        let a = |p: Vector3<f64>| [p.x, p.y, p.z];
        Self {
            base_joints: [a(g.base_joints[0]), a(g.base_joints[1])],
            platform_joints: [a(g.platform_joints[0]), a(g.platform_joints[1])],
            length_offsets: g.length_offsets,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(edit: impl FnOnce(&mut GeometrySpec)) -> Result<Geometry, GeometryError> {
        let mut spec = GeometrySpec::from(Geometry::default());
        edit(&mut spec);
        Geometry::try_from(spec)
    }

    /// cond(D⁻¹N) at home from a second method: rows i = 1, 2 are the central differences
    /// of the limb lengths |exp([hω]×) B_i − A_i| along ω = e_x, e_y, e_z (ḋ_i = N_i ω, eq.
    /// 9), row 3 is k_bᵀ; the condition number comes from the eigenvalues of MᵀM.
    #[test]
    fn home_condition_matches_finite_differences_of_the_limb_lengths() {
        let mut spec = GeometrySpec::from(Geometry::default());
        spec.platform_joints[1] = [0.12, -0.09, 0.07];
        spec.base_joints[0] = [0.18, 0.11, -0.28];
        for g in [Geometry::default(), Geometry::try_from(spec).unwrap()] {
            let h = 1e-6;
            let mut m = Matrix3::zeros();
            for i in 0..2 {
                for (j, axis) in [Vector3::x_axis(), Vector3::y_axis(), Vector3::z_axis()]
                    .iter()
                    .enumerate()
                {
                    let length = |angle: f64| {
                        (Rotation3::from_axis_angle(axis, angle) * g.platform_joint(i)
                            - g.base_joint(i))
                        .norm()
                    };
                    m[(i, j)] = (length(h) - length(-h)) / (2.0 * h);
                }
            }
            m[(2, 2)] = 1.0;
            let eig = (m.transpose() * m).symmetric_eigenvalues();
            let want = (eig.max() / eig.min()).sqrt();
            let got = g.home_condition();
            assert!((got - want).abs() < 1e-6 * want, "{got} vs {want}");
        }
    }

    #[cfg(feature = "serde")]
    #[test]
    fn zero_offsets_are_the_only_ones_left_out_of_a_file() {
        assert!(is_zero_pair(&[0.0, 0.0]));
        assert!(!is_zero_pair(&[1e-6, 0.0]));
        assert!(!is_zero_pair(&[0.0, -1e-6]));
    }

    #[test]
    fn default_matches_design_notes() {
        let g = Geometry::default();
        let h = (0.05f64.powi(2) + 0.35f64.powi(2)).sqrt();
        for i in 0..2 {
            assert!(((g.platform_joint(i) - g.base_joint(i)).norm() - h).abs() < 1e-15);
            assert!((g.base_joint(i).xy().norm() - 0.20).abs() < 1e-15);
            assert!((g.platform_joint(i).xy().norm() - 0.15).abs() < 1e-15);
        }
        // x_b bisects ∠A1 O A2.
        assert!((g.base_joint(0).y + g.base_joint(1).y).abs() < 1e-15);
    }

    #[test]
    fn refuses_non_finite() {
        let e = with(|s| s.platform_joints[1][2] = f64::NAN).unwrap_err();
        assert!(
            matches!(e, GeometryError::NonFinite { field } if field == Field::coordinate("platform_joints", 1, 2)),
            "{e}"
        );
        assert_eq!(
            e.to_string(),
            "`platform_joints[1][2]` is not a finite number"
        );
    }

    #[test]
    fn refuses_joint_at_centre() {
        let e = with(|s| s.base_joints[0] = [0.0, 0.0, 0.0]).unwrap_err();
        assert!(
            matches!(e, GeometryError::JointAtCentre { field, .. } if field == Field::element("base_joints", 0))
        );
    }

    #[test]
    fn refuses_coincident_joints() {
        let e = with(|s| s.platform_joints[1] = s.platform_joints[0]).unwrap_err();
        assert!(matches!(
            e,
            GeometryError::CoincidentJoints {
                field: "platform_joints",
                ..
            }
        ));
    }

    #[test]
    fn refuses_zero_length_limb() {
        let e = with(|s| s.platform_joints[1] = s.base_joints[1]).unwrap_err();
        assert!(matches!(e, GeometryError::DegenerateLimb { limb: 2, .. }));
    }

    #[test]
    fn refuses_layout_singular_at_home() {
        // Both limbs in one vertical plane through O: A_i × B_i are parallel, so the two
        // limb rows of N are dependent.
        let e = with(|s| {
            s.base_joints = [[0.2, 0.0, -0.3], [-0.2, 0.0, -0.3]];
            s.platform_joints = [[0.15, 0.0, 0.05], [-0.15, 0.0, 0.05]];
        })
        .unwrap_err();
        assert!(matches!(e, GeometryError::SingularAtHome { .. }), "{e}");
    }

    #[test]
    fn length_offsets_default_and_are_validated() {
        assert_eq!(Geometry::default().length_offsets(), [0.0, 0.0]);
        let g = with(|s| s.length_offsets = [0.001, -0.0025]).unwrap();
        assert_eq!(g.length_offsets(), [0.001, -0.0025]);
        assert_eq!(
            Geometry::try_from(GeometrySpec::from(g.clone())).unwrap(),
            g
        );
        let e = with(|s| s.length_offsets = [0.0, 0.1]).unwrap_err();
        assert!(
            matches!(e, GeometryError::OffsetTooLarge { field, .. } if field == Field::element("length_offsets", 1)),
            "{e}"
        );
        assert!(e.to_string().contains("`length_offsets[1]` = 0.1 m"), "{e}");
        let e = with(|s| s.length_offsets = [f64::INFINITY, 0.0]).unwrap_err();
        assert_eq!(e.to_string(), "`length_offsets[0]` is not a finite number");
    }
}

//! The decision variables of a design: the four joints in cylindrical coordinates within
//! bounds, with an optional mirror symmetry.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use nswrist_geometry::{Geometry, GeometryError};

use crate::DesignError;
use crate::error::interval;

/// Whether the two limbs mirror each other.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Symmetry {
    /// Joint 2 of each body is joint 1 mirrored in the x–z plane (y → −y), as in the
    /// default layout: 6 variables (r, φ, z of A_1 and of B_1).
    #[default]
    Mirror,
    /// Every joint free: 12 variables.
    None,
}

/// The box the joints may be chosen in, cylindrical coordinates about the base z axis:
/// a joint is (r cos φ, r sin φ, z). Lengths in m, angles in rad.
///
/// ```
/// use nswrist_design::JointBounds;
/// let b = JointBounds::default();
/// assert!(b.validate().is_ok());
/// // The default layout (r = 0.2 m, z = −0.3 m for A; 0.15 m, 0.05 m for B) is inside.
/// assert!(b.base_radius[0] <= 0.2 && 0.2 <= b.base_radius[1]);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointBounds {
    /// Radius of the base joints A_i, m.
    pub base_radius: [f64; 2],
    /// Height of the base joints, m.
    pub base_height: [f64; 2],
    /// Radius of the platform joints B_i (platform frame), m.
    pub platform_radius: [f64; 2],
    /// Height of the platform joints (platform frame), m.
    pub platform_height: [f64; 2],
    /// Angle φ of joint 1 of each body, rad; with [`Symmetry::Mirror`] joint 2 is at −φ,
    /// without it joint 2's angle spans [−max, −min].
    pub angle: [f64; 2],
}

impl Default for JointBounds {
    /// Base joints within 0.05–0.40 m of the axis at heights −0.40–+0.10 m, platform
    /// joints within 0.02–0.30 m at −0.10–+0.30 m, joint 1 at φ ∈ [0, π].
    fn default() -> Self {
        Self {
            base_radius: [0.05, 0.40],
            base_height: [-0.40, 0.10],
            platform_radius: [0.02, 0.30],
            platform_height: [-0.10, 0.30],
            angle: [0.0, std::f64::consts::PI],
        }
    }
}

impl JointBounds {
    /// Check every pair: finite, min < max, radii ≥ 0, heights within ±10 m, angles
    /// within [−π, π].
    ///
    /// # Errors
    /// [`DesignError`] naming `bounds.<field>`.
    pub fn validate(&self) -> Result<(), DesignError> {
        let pi = std::f64::consts::PI;
        let radius = "a radius in [0, 10] m";
        let height = "a height in [-10, 10] m";
        let pairs = [
            ("bounds.base_radius", self.base_radius, 0.0, 10.0, radius),
            ("bounds.base_height", self.base_height, -10.0, 10.0, height),
            (
                "bounds.platform_radius",
                self.platform_radius,
                0.0,
                10.0,
                radius,
            ),
            (
                "bounds.platform_height",
                self.platform_height,
                -10.0,
                10.0,
                height,
            ),
            (
                "bounds.angle",
                self.angle,
                -pi,
                pi,
                "an angle in [-pi, pi] rad",
            ),
        ];
        for (name, r, lo, hi, expected) in pairs {
            interval(name, r)?;
            for x in r {
                if !(lo..=hi).contains(&x) {
                    return Err(DesignError::OutOfRange {
                        parameter: name,
                        value: x,
                        expected,
                    });
                }
            }
        }
        Ok(())
    }
}

/// A point of the design space: the variables scaled to [0, 1] within the bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Layout<'a> {
    pub bounds: &'a JointBounds,
    pub symmetry: Symmetry,
}

impl Layout<'_> {
    /// Number of variables.
    pub fn dimension(&self) -> usize {
        match self.symmetry {
            Symmetry::Mirror => 6,
            Symmetry::None => 12,
        }
    }

    /// The joints (A_1, A_2, B_1, B_2) of scaled variables `x` ∈ [0, 1]ⁿ.
    pub fn joints(&self, x: &[f64]) -> [Vector3<f64>; 4] {
        let b = self.bounds;
        let lerp = |r: [f64; 2], t: f64| r[0] + (r[1] - r[0]) * t.clamp(0.0, 1.0);
        let joint = |radius: [f64; 2], height: [f64; 2], angle: [f64; 2], v: &[f64]| {
            let (r, phi, z) = (lerp(radius, v[0]), lerp(angle, v[1]), lerp(height, v[2]));
            Vector3::new(r * phi.cos(), r * phi.sin(), z)
        };
        let mirror = |p: Vector3<f64>| Vector3::new(p.x, -p.y, p.z);
        let second = [-b.angle[1], -b.angle[0]];
        match self.symmetry {
            Symmetry::Mirror => {
                let a = joint(b.base_radius, b.base_height, b.angle, &x[0..3]);
                let p = joint(b.platform_radius, b.platform_height, b.angle, &x[3..6]);
                [a, mirror(a), p, mirror(p)]
            }
            Symmetry::None => [
                joint(b.base_radius, b.base_height, b.angle, &x[0..3]),
                joint(b.base_radius, b.base_height, second, &x[3..6]),
                joint(b.platform_radius, b.platform_height, b.angle, &x[6..9]),
                joint(b.platform_radius, b.platform_height, second, &x[9..12]),
            ],
        }
    }

    /// The geometry of `x`, if the geometry layer accepts it.
    pub fn geometry(&self, x: &[f64]) -> Result<Geometry, GeometryError> {
        let [a1, a2, b1, b2] = self.joints(x);
        Geometry::new([a1, a2], [b1, b2])
    }

    /// The scaled variables of `g`'s joints, clamped into the box (the default layout
    /// starts a search this way).
    pub fn scaled(&self, g: &Geometry) -> Vec<f64> {
        let b = self.bounds;
        let unlerp = |r: [f64; 2], v: f64| ((v - r[0]) / (r[1] - r[0])).clamp(0.0, 1.0);
        let cyl = |p: Vector3<f64>, radius, height, angle| {
            [
                unlerp(radius, p.xy().norm()),
                unlerp(angle, p.y.atan2(p.x)),
                unlerp(height, p.z),
            ]
        };
        let second = [-b.angle[1], -b.angle[0]];
        let [a1, a2] = *g.base_joints();
        let [p1, p2] = *g.platform_joints();
        let mut out = Vec::with_capacity(self.dimension());
        out.extend(cyl(a1, b.base_radius, b.base_height, b.angle));
        if self.symmetry == Symmetry::None {
            out.extend(cyl(a2, b.base_radius, b.base_height, second));
        }
        out.extend(cyl(p1, b.platform_radius, b.platform_height, b.angle));
        if self.symmetry == Symmetry::None {
            out.extend(cyl(p2, b.platform_radius, b.platform_height, second));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_layout_round_trips_through_the_variables() {
        let b = JointBounds::default();
        for symmetry in [Symmetry::Mirror, Symmetry::None] {
            let layout = Layout {
                bounds: &b,
                symmetry,
            };
            let g = Geometry::default();
            let x = layout.scaled(&g);
            assert_eq!(x.len(), layout.dimension());
            let back = layout.geometry(&x).unwrap();
            for i in 0..2 {
                assert!((back.base_joint(i) - g.base_joint(i)).norm() < 1e-15);
                assert!((back.platform_joint(i) - g.platform_joint(i)).norm() < 1e-15);
            }
        }
    }

    #[test]
    fn bad_bounds_are_named() {
        let b = JointBounds {
            platform_height: [0.3, 0.1],
            ..JointBounds::default()
        };
        let e = b.validate().unwrap_err();
        assert!(e.to_string().starts_with("`bounds.platform_height`"), "{e}");
        let b = JointBounds {
            angle: [0.0, 4.0],
            ..JointBounds::default()
        };
        assert_eq!(
            b.validate().unwrap_err().to_string(),
            "`bounds.angle` = 4: expected an angle in [-pi, pi] rad"
        );
        let b = JointBounds {
            base_radius: [-1.0, 0.2],
            ..JointBounds::default()
        };
        assert_eq!(
            b.validate().unwrap_err().to_string(),
            "`bounds.base_radius` = -1: expected a radius in [0, 10] m"
        );
    }
}

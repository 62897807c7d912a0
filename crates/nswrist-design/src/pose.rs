//! The figures of one pose: conditioning, FK Newton matrix, limb lengths, speed, clearance.

use nalgebra::{Rotation3, Vector3};
use nswrist_geometry::Geometry;
use nswrist_kinematics::Jacobian;
use serde::{Deserialize, Serialize};

/// What the workspace maps hold at one pose.
///
/// With H the horizontal block of D⁻¹N (rows (A_i × R·B_i)_{x,y} / d_i, eqs. 10–11), the
/// map from an admissible angular velocity (ω_z = 0) to the limb rates:
///
/// ```
/// use nswrist_design::PoseFigures;
/// use nswrist_geometry::{Euler, Geometry};
/// let f = PoseFigures::at(&Geometry::default(), &Euler::ZERO.rotation());
/// // At home both limbs are 0.3536 m and D⁻¹N is well conditioned.
/// assert!((f.lengths[0] - 0.3536).abs() < 1e-4);
/// assert!(f.condition < 10.0 && f.fk_condition < 10.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoseFigures {
    /// cond₂(D⁻¹N), the 3×3 matrix of eq. 10 (infinite at a singularity).
    #[serde(with = "crate::float_text")]
    pub condition: f64,
    /// cond₂ of the incremental FK's Newton matrix ∂(d₁, d₂)/∂(φx, φy) at φ = 0, which is
    /// H (eqs. 6–7 with the errata's left increment).
    #[serde(with = "crate::float_text")]
    pub fk_condition: f64,
    /// det H, m² (H maps (ω_x, ω_y) in rad/s to the limb rates in m/s): its sign change
    /// marks the singular set.
    #[serde(with = "crate::float_text")]
    pub det: f64,
    /// The limb lengths d₁, d₂, m (eq. 5).
    #[serde(with = "crate::float_text::pair")]
    pub lengths: [f64; 2],
    /// The limb speed needed for a unit rotation rate: max_i max_{|ω| = 1, ω_z = 0} |ḋ_i|
    /// = max_i |H_i|, m/s per rad/s (eq. 9).
    #[serde(with = "crate::float_text")]
    pub speed: f64,
    /// The least distance from O (the sphere's centre) to either limb's segment A_i–R·B_i, m.
    #[serde(with = "crate::float_text")]
    pub clearance: f64,
}

impl PoseFigures {
    /// The figures of `geometry` at `rotation`. No heap allocation.
    ///
    /// Reference: eqs. 5, 9–11; FK Newton matrix of eqs. 6–7 (errata).
    pub fn at(geometry: &Geometry, rotation: &Rotation3<f64>) -> Self {
        let jacobian = Jacobian::at(geometry, rotation);
        let n = jacobian.n();
        let d = jacobian.lengths();
        // H = rows 1–2, columns 1–2 of D⁻¹N.
        let h = [
            [n[(0, 0)] / d[0], n[(0, 1)] / d[0]],
            [n[(1, 0)] / d[1], n[(1, 1)] / d[1]],
        ];
        let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
        let r1 = h[0][0] * h[0][0] + h[0][1] * h[0][1];
        let r2 = h[1][0] * h[1][0] + h[1][1] * h[1][1];
        let mut clearance = f64::INFINITY;
        for i in 0..2 {
            let a = geometry.base_joint(i);
            let p = rotation * geometry.platform_joint(i);
            clearance = clearance.min(segment_distance(&a, &p));
        }
        Self {
            condition: jacobian.condition(),
            fk_condition: jacobian.horizontal().condition(),
            det,
            lengths: [d[0], d[1]],
            speed: r1.max(r2).sqrt(),
            clearance,
        }
    }

    /// How far the limbs stay inside `stroke` = [min, max] (m): the least of d_i − min and
    /// max − d_i; negative when a limb is outside.
    pub fn stroke_margin(&self, stroke: [f64; 2]) -> f64 {
        let [lo, hi] = stroke;
        self.lengths
            .iter()
            .fold(f64::INFINITY, |m, &d| m.min(d - lo).min(hi - d))
    }
}

/// The distance from O to the segment a–p.
fn segment_distance(a: &Vector3<f64>, p: &Vector3<f64>) -> f64 {
    let u = p - a;
    let t = (-a.dot(&u) / u.norm_squared()).clamp(0.0, 1.0);
    (a + u * t).norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Matrix3};
    use nswrist_geometry::Euler;
    use nswrist_kinematics::limb_lengths;
    use proptest::prelude::*;

    /// The limb lengths after a left increment exp([φ]×) R, φ horizontal.
    fn lengths_after(g: &Geometry, r: &Rotation3<f64>, phi: Vector3<f64>) -> [f64; 2] {
        let d = limb_lengths(g, &(Rotation3::new(phi) * r));
        [d[0], d[1]]
    }

    /// ∂(d₁, d₂)/∂(φx, φy) by central differences of eq. 5 (no Jacobian code).
    fn fd_block(g: &Geometry, r: &Rotation3<f64>) -> Matrix2<f64> {
        let h = 1e-6;
        let mut m = Matrix2::zeros();
        for (j, axis) in [Vector3::x(), Vector3::y()].into_iter().enumerate() {
            let plus = lengths_after(g, r, axis * h);
            let minus = lengths_after(g, r, axis * -h);
            for (i, (p, q)) in plus.iter().zip(minus).enumerate() {
                m[(i, j)] = (p - q) / (2.0 * h);
            }
        }
        m
    }

    fn cond(sv: &[f64]) -> f64 {
        let max = sv.iter().copied().fold(0.0, f64::max);
        let min = sv.iter().copied().fold(f64::INFINITY, f64::min);
        max / min
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 128, rng_seed: proptest::test_runner::RngSeed::Fixed(28), ..ProptestConfig::default() })]
        /// cond(D⁻¹N) against the singular values of a finite-difference Jacobian (rows 1–2
        /// by central differences of eq. 5 along ω = e_x, e_y, e_z, row 3 the constraint);
        /// the FK Newton condition against the SVD of the differenced 2×2 block; the speed
        /// against the largest row norm of that block; det against its determinant.
        #[test]
        fn figures_match_finite_differences(
            a in -1.0..1.0f64, b in -1.0..1.0f64, y in -3.1..3.1f64
        ) {
            let g = Geometry::default();
            let r = Euler::new(a, b, y).rotation();
            let f = PoseFigures::at(&g, &r);
            let h = 1e-6;
            let mut m = Matrix3::zeros();
            for (j, axis) in [Vector3::x(), Vector3::y(), Vector3::z()].into_iter().enumerate() {
                let plus = lengths_after(&g, &r, axis * h);
                let minus = lengths_after(&g, &r, axis * -h);
                for (i, (p, q)) in plus.iter().zip(minus).enumerate() {
                    m[(i, j)] = (p - q) / (2.0 * h);
                }
            }
            m[(2, 2)] = 1.0;
            let want = cond(m.singular_values().as_slice());
            // Differences are good to ~1e-10 absolute; the relative error of a condition
            // number grows with it, so compare where it is modest.
            if want < 1e3 {
                prop_assert!((f.condition - want).abs() < 1e-6 * want * want, "{} vs {want}", f.condition);
            }
            let block = fd_block(&g, &r);
            let want_fk = cond(block.singular_values().as_slice());
            if want_fk < 1e3 {
                prop_assert!((f.fk_condition - want_fk).abs() < 1e-6 * want_fk * want_fk, "{} vs {want_fk}", f.fk_condition);
            }
            prop_assert!((f.det - block.determinant()).abs() < 1e-8);
            let speed = block.row(0).norm().max(block.row(1).norm());
            prop_assert!((f.speed - speed).abs() < 1e-8);
            let d = limb_lengths(&g, &r);
            prop_assert_eq!(f.lengths, [d[0], d[1]]);
        }
    }

    #[test]
    fn clearance_is_the_distance_to_the_segment() {
        // A segment from (1, 0, −1) to (1, 0, 1) passes O at distance 1; one from
        // (1, 0, 0) to (2, 0, 0) ends nearest at its first point.
        assert!(
            (segment_distance(&Vector3::new(1.0, 0.0, -1.0), &Vector3::new(1.0, 0.0, 1.0)) - 1.0)
                .abs()
                < 1e-15
        );
        assert!(
            (segment_distance(&Vector3::new(1.0, 0.0, 0.0), &Vector3::new(2.0, 0.0, 0.0)) - 1.0)
                .abs()
                < 1e-15
        );
        let f = PoseFigures::at(&Geometry::default(), &Rotation3::identity());
        assert!(f.clearance > 0.1 && f.clearance < 0.2, "{}", f.clearance);
    }

    #[test]
    fn stroke_margin_is_negative_outside() {
        let f = PoseFigures::at(&Geometry::default(), &Rotation3::identity());
        assert!((f.stroke_margin([0.15, 0.6]) - (f.lengths[0] - 0.15)).abs() < 1e-15);
        assert!(f.stroke_margin([0.4, 0.6]) < 0.0);
    }
}

//! Inverse kinematics: limb lengths from an orientation (eq. 5).

use nalgebra::{Rotation3, Vector2};
use nswrist_geometry::Geometry;

/// The two limb lengths (d_1, d_2) at orientation `rotation`, in metres.
///
/// d_i = | ᵇR_p · B_i − A_i |, with A_i = c_i a_i in the base frame and B_i = e_i ᵖb_i in
/// the platform frame. The solution is unique.
///
/// No heap allocation.
///
/// ```
/// use nalgebra::Rotation3;
/// use nswrist_geometry::Geometry;
/// use nswrist_kinematics::limb_lengths;
///
/// let d = limb_lengths(&Geometry::default(), &Rotation3::identity());
/// // At home both limbs are √(0.05² + 0.35²) ≈ 0.3536 m long.
/// assert!((d[0] - 0.3536).abs() < 1e-4 && (d[1] - 0.3536).abs() < 1e-4);
/// ```
///
/// Reference: eq. 5 (from eqs. 2–4).
#[inline]
pub fn limb_lengths(geometry: &Geometry, rotation: &Rotation3<f64>) -> Vector2<f64> {
    let [a1, a2] = geometry.base_joints();
    let [b1, b2] = geometry.platform_joints();
    Vector2::new((rotation * b1 - a1).norm(), (rotation * b2 - a2).norm())
}

/// The range of lengths any orientation gives limb `i` (0 or 1), in metres:
/// [ | |A_i| − |B_i| |, |A_i| + |B_i| ] (triangle inequality in O A_i B_i, eq. 2).
pub(crate) fn length_range(geometry: &Geometry, i: usize) -> (f64, f64) {
    let c = geometry.base_joint(i).norm();
    let e = geometry.platform_joint(i).norm();
    ((c - e).abs(), c + e)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use nswrist_geometry::Euler;
    use proptest::prelude::*;

    /// Eq. 4 written out with the paper's scalars and unit vectors:
    /// d_i² = e_i² + c_i² − 2 c_i e_i a_iᵀ R b_i, with R composed from elementary
    /// rotations (not eq. 1), so that nothing is shared with [`limb_lengths`].
    fn eq4_expanded(g: &Geometry, q: &Euler, i: usize) -> f64 {
        let r = Rotation3::from_axis_angle(&Vector3::z_axis(), q.gamma)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), q.beta)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), q.alpha);
        let (big_a, big_b) = (g.base_joint(i), g.platform_joint(i));
        let (c, e) = (big_a.norm(), big_b.norm());
        let (a, b) = (big_a / c, big_b / e);
        (e * e + c * c - 2.0 * c * e * a.dot(&(r * b))).sqrt()
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256,
            rng_seed: proptest::test_runner::RngSeed::Fixed(46),
            ..ProptestConfig::default()
        })]
        #[test]
        fn eq5_matches_expanded_eq4(
            a in -1.0..1.0f64, b in -1.0..1.0f64, g in -std::f64::consts::PI..std::f64::consts::PI
        ) {
            let geo = Geometry::default();
            let q = Euler::new(a, b, g);
            let d = limb_lengths(&geo, &q.rotation());
            for i in 0..2 {
                let expected = eq4_expanded(&geo, &q, i);
                prop_assert!((d[i] - expected).abs() < 1e-12, "limb {i}: {} vs {expected}", d[i]);
            }
        }
    }

    #[test]
    fn lengths_stay_in_design_band_over_workspace() {
        // Design notes: over |α|, |β|, |γ| ≤ 1 the lengths stay within about 0.20–0.52 m,
        // and always inside the triangle-inequality range.
        let geo = Geometry::default();
        let ranges = [length_range(&geo, 0), length_range(&geo, 1)];
        let n = 10;
        let grid = |k: i32| -1.0 + 2.0 * f64::from(k) / f64::from(n);
        for i in 0..=n {
            for j in 0..=n {
                for k in 0..=n {
                    let r = Euler::new(grid(i), grid(j), grid(k)).rotation();
                    let d = limb_lengths(&geo, &r);
                    for l in 0..2 {
                        assert!(d[l] > 0.20 && d[l] < 0.52, "{d}");
                        assert!(d[l] >= ranges[l].0 && d[l] <= ranges[l].1);
                    }
                }
            }
        }
    }

    #[test]
    fn range_ends_are_reached_when_joints_align() {
        // B_1 turned onto the ray through A_1 (d = |c − e|) and opposite to it (d = c + e).
        let geo = Geometry::default();
        let (a, b) = (geo.base_joint(0), geo.platform_joint(0));
        let (min, max) = length_range(&geo, 0);
        let towards = Rotation3::rotation_between(&b, &a).unwrap();
        let away = Rotation3::rotation_between(&b, &-a).unwrap();
        assert!((limb_lengths(&geo, &towards)[0] - min).abs() < 1e-15);
        assert!((limb_lengths(&geo, &away)[0] - max).abs() < 1e-15);
    }
}

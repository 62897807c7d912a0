//! Small fixed-size helpers: the SO(3) exponential and its left Jacobian, and a 2×2 solve
//! with a condition check. Everything is on the stack.

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
#[cfg(not(feature = "std"))]
use num_traits::Float as _;

// The reciprocals of the series' denominators, rounded once.
const R6: f64 = 1.0 / 6.0;
const R12: f64 = 1.0 / 12.0;
const R20: f64 = 1.0 / 20.0;
const R30: f64 = 1.0 / 30.0;
const R42: f64 = 1.0 / 42.0;
const R56: f64 = 1.0 / 56.0;
const R72: f64 = 1.0 / 72.0;

/// One Newton step towards the polar factor (the nearest rotation), R ← R (3I − RᵀR) / 2.
///
/// It removes the round-off that products and integrated sums of rotations accumulate:
/// a matrix with RᵀR = I + E comes back with an error O(|E|²). The project's one
/// re-orthonormalisation, used by the estimator after each increment and by the
/// simulator's robot plant after each sample.
///
/// ```
/// use nalgebra::{Matrix3, Rotation3, Vector3};
/// use nswrist_kinematics::orthonormalized;
/// let r = Rotation3::new(Vector3::new(0.3, -0.2, 0.1)).into_inner() * (1.0 + 1e-6);
/// let fixed = orthonormalized(&r);
/// assert!((fixed.transpose() * fixed - Matrix3::identity()).amax() < 1e-11);
/// ```
#[inline]
pub fn orthonormalized(r: &Matrix3<f64>) -> Matrix3<f64> {
    let gram = r.tr_mul(r);
    r * (Matrix3::identity() * 3.0 - gram) * 0.5
}

/// Below this θ² (θ < 0.01 rad) the coefficients use their Taylor series, whose first
/// dropped term is below θ⁸/9! ≈ 3e-22.
const TAYLOR_THETA_SQUARED: f64 = 1e-4;

/// The scalar coefficients of exp(\[φ\]×) and of the left Jacobian J_l(φ), θ = |φ|:
/// a = sin θ / θ, b = (1 − cos θ) / θ², c = (θ − sin θ) / θ³.
///
/// exp(\[φ\]×) = I + a \[φ\]× + b \[φ\]×², J_l(φ) = I + b \[φ\]× + c \[φ\]×².
#[derive(Clone, Copy, Debug)]
pub(crate) struct So3Coefficients {
    pub a: f64,
    pub b: f64,
    pub c: f64,
}

impl So3Coefficients {
    /// The coefficients at φ (rad). Small angles (the usual case) need no sin or cos.
    #[inline]
    pub fn new(phi: &Vector3<f64>) -> Self {
        let t2 = phi.norm_squared();
        if t2 < TAYLOR_THETA_SQUARED {
            // Products with the rounded reciprocals, not divisions (a division waits
            // 13-20 cycles): a relative change of an ulp in terms of at most θ²/6.
            Self {
                a: 1.0 - t2 * R6 * (1.0 - t2 * R20 * (1.0 - t2 * R42)),
                b: 0.5 * (1.0 - t2 * R12 * (1.0 - t2 * R30 * (1.0 - t2 * R56))),
                c: (1.0 - t2 * R20 * (1.0 - t2 * R42 * (1.0 - t2 * R72))) * R6,
            }
        } else {
            // Half-angle forms: sin θ = 2 s c and 1 − cos θ = 2 s² with (s, c) at θ/2, so b
            // has no cancellation. c = (1 − a)/θ² loses a few digits, but only c θ² enters
            // J_l, so the absolute error stays at a few ulp.
            let t = t2.sqrt();
            let (s, co) = (0.5 * t).sin_cos();
            let a = 2.0 * s * co / t;
            Self {
                a,
                b: 2.0 * s * s / t2,
                c: (1.0 - a) / t2,
            }
        }
    }

    /// exp(\[φ\]×) · v (Rodrigues).
    #[inline]
    pub fn exp_apply(&self, phi: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
        let pv = phi.cross(v);
        v + pv * self.a + phi.cross(&pv) * self.b
    }

    /// exp(\[φ\]×) · M, column by column (Rodrigues): 2 cross products a column rather
    /// than two 3×3 products.
    #[inline]
    pub fn exp_apply_matrix(&self, phi: &Vector3<f64>, m: &Matrix3<f64>) -> Matrix3<f64> {
        let mut out = Matrix3::zeros();
        for j in 0..3 {
            let c: Vector3<f64> = m.column(j).into_owned();
            out.set_column(j, &self.exp_apply(phi, &c));
        }
        out
    }

    /// exp(\[φ\]×) as a matrix (Rodrigues).
    #[cfg(test)]
    pub fn exp_matrix(&self, phi: &Vector3<f64>) -> Matrix3<f64> {
        let k = phi.cross_matrix();
        Matrix3::identity() + k * self.a + k * k * self.b
    }

    /// J_l(φ)ᵀ · v = v − b φ × v + c φ × (φ × v).
    #[inline]
    pub fn left_jacobian_transpose_apply(
        &self,
        phi: &Vector3<f64>,
        v: &Vector3<f64>,
    ) -> Vector3<f64> {
        let pv = phi.cross(v);
        v - pv * self.b + phi.cross(&pv) * self.c
    }
}

/// Up to this |x|, rad, [`sin_cos_sinc`] sums its series (exact to round-off); above, it
/// calls libm.
pub const SERIES_LIMIT: f64 = 1.0 / 32.0;

/// (sin x, cos x, sin x / x), x in rad. For |x| ≤ [`SERIES_LIMIT`] (the angles one
/// sample turns through: rates times Ts) by their Taylor series, whose first dropped
/// terms are below x¹⁰/11! ≈ 2.3e-23 relative (sinc) and x¹⁰/10! ≈ 2.5e-22 (cos), at a
/// fraction of libm's cost; else by libm.
///
/// ```
/// use nswrist_kinematics::sin_cos_sinc;
/// let (s, c, sinc) = sin_cos_sinc(1e-3);
/// assert!((s - 1e-3f64.sin()).abs() < 1e-19 && (c - 1e-3f64.cos()).abs() < 2e-16);
/// assert!((sinc - s / 1e-3).abs() < 2e-16);
/// ```
#[inline]
pub fn sin_cos_sinc(x: f64) -> (f64, f64, f64) {
    if x.abs() <= SERIES_LIMIT {
        let x2 = x * x;
        let sinc = sinc_series(x2);
        (x * sinc, cos_series(x2), sinc)
    } else {
        let (s, c) = x.sin_cos();
        (s, c, s / x)
    }
}

/// sin x / x to x⁸/9! from x² (Horner, with the rounded reciprocals `R6`, ..., not
/// divisions). Up to [`SERIES_LIMIT`] the x⁸ term is at most 2.4e-18, 0.02 ulp: it keeps
/// the sum correctly rounded where it is, and its own factor (1 − x²/72) is below
/// round-off.
#[inline(always)]
fn sinc_series(x2: f64) -> f64 {
    1.0 - x2 * R6 * (1.0 - x2 * R20 * (1.0 - x2 * R42 * (1.0 - x2 * R72)))
}

/// cos x to x⁸/8! from x² (Horner, as [`sinc_series`]).
#[inline(always)]
fn cos_series(x2: f64) -> f64 {
    1.0 - 0.5 * x2 * (1.0 - x2 * R12 * (1.0 - x2 * R30 * (1.0 - x2 * R56)))
}

/// The 2-norm condition number σ_max / σ_min of a 2×2 matrix, in closed form
/// (σ₁² + σ₂² = ‖M‖_F², σ₁σ₂ = |det M|). Infinite when singular, NaN when not finite.
#[inline]
pub(crate) fn condition2(m: &Matrix2<f64>) -> f64 {
    let f = m.norm_squared();
    let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    let det = det.abs();
    if det == 0.0 {
        return if f.is_finite() {
            f64::INFINITY
        } else {
            f64::NAN
        };
    }
    // σ₁ + σ₂ = √(F + 2|det|), σ₁ − σ₂ = √(F − 2|det|); σ₁/σ₂ = σ₁² / |det|.
    let sigma1 = 0.5 * ((f + 2.0 * det).sqrt() + (f - 2.0 * det).max(0.0).sqrt());
    sigma1 * sigma1 / det
}

/// Whether cond₂(M) of a 2×2 M exceeds `max_condition` (≥ 1), or M is not finite, without
/// a square root or a division: with σ₁σ₂ = |det M| and σ₁² + σ₂² = ‖M‖_F²,
/// cond + 1/cond = ‖M‖_F² / |det M|, and x + 1/x grows for x ≥ 1, so
/// cond > κ ⟺ ‖M‖_F² > (κ + 1/κ)·|det M|.
#[inline]
pub(crate) fn exceeds_condition(m: &Matrix2<f64>, max_condition: f64) -> bool {
    let f = m.norm_squared();
    let det = (m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)]).abs();
    // Written so that NaN refuses.
    !(f.is_finite() && f <= (max_condition + 1.0 / max_condition) * det)
}

/// Solve M x = r for a 2×2 M by the adjugate, refusing (with the condition number) when
/// cond(M) exceeds `max_condition` or is not a number.
#[inline]
pub(crate) fn solve2(
    m: &Matrix2<f64>,
    r: &Vector2<f64>,
    max_condition: f64,
) -> Result<Vector2<f64>, f64> {
    if exceeds_condition(m, max_condition) {
        return Err(condition2(m));
    }
    let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    Ok(Vector2::new(
        (m[(1, 1)] * r[0] - m[(0, 1)] * r[1]) / det,
        (m[(0, 0)] * r[1] - m[(1, 0)] * r[0]) / det,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;
    use proptest::prelude::*;

    fn vec3() -> impl Strategy<Value = Vector3<f64>> {
        (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y, z)| Vector3::new(x, y, z))
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256,
            rng_seed: proptest::test_runner::RngSeed::Fixed(47),
            ..ProptestConfig::default()
        })]
        #[test]
        fn exp_matches_nalgebra_on_both_branches(
            dir in vec3(), scale in prop_oneof![1e-9..1e-3f64, 1e-3..0.02f64, 0.02..2.0f64]
        ) {
            prop_assume!(dir.norm() > 1e-3);
            let phi = dir.normalize() * scale;
            let k = So3Coefficients::new(&phi);
            let reference = Rotation3::new(phi);
            let diff = (k.exp_matrix(&phi) - reference.matrix()).abs().max();
            prop_assert!(diff < 2e-16 * 4.0, "diff {diff} at θ = {scale}");
            let v = Vector3::new(0.1, -0.2, 0.3);
            prop_assert!((k.exp_apply(&phi, &v) - reference * v).norm() < 1e-16 * 4.0);
            let m = Rotation3::new(Vector3::new(0.4, -0.7, 1.1)).into_inner();
            let diff = (k.exp_apply_matrix(&phi, &m) - reference.matrix() * m).abs().max();
            prop_assert!(diff < 2e-16 * 4.0, "exp(φ)·M: diff {diff} at θ = {scale}");
        }

        #[test]
        fn left_jacobian_matches_finite_difference(
            dir in vec3(), scale in prop_oneof![1e-6..0.01f64, 0.01..1.5f64], delta in vec3()
        ) {
            // exp(φ + h δ) ≈ exp(h J_l(φ) δ) exp(φ), so
            // d/dh exp([φ + h δ]×) v = (J_l δ) × (exp([φ]×) v).
            prop_assume!(dir.norm() > 1e-3);
            let phi = dir.normalize() * scale;
            let v = Vector3::new(0.15, 0.1, 0.05);
            let h = 1e-6;
            let at = |x: &Vector3<f64>| So3Coefficients::new(x).exp_apply(x, &v);
            let fd = (at(&(phi + delta * h)) - at(&(phi - delta * h))) / (2.0 * h);
            let k = So3Coefficients::new(&phi);
            // J_l δ from J_lᵀ: (J_l δ)_j = δ · (J_lᵀ e_j).
            let jl_delta = Vector3::from_fn(|j, _| {
                delta.dot(&k.left_jacobian_transpose_apply(&phi, &Vector3::ith(j, 1.0)))
            });
            let analytic = jl_delta.cross(&k.exp_apply(&phi, &v));
            // Central difference: truncation ~h²·|v| ≈ 1e-13, round-off ~ε|v|/h ≈ 4e-11.
            prop_assert!((fd - analytic).norm() < 2e-10, "{fd} vs {analytic}");
        }
    }

    #[test]
    fn taylor_and_closed_form_agree_at_the_switch() {
        let below = Vector3::new(0.0099999, 0.0, 0.0);
        let above = Vector3::new(0.0100001, 0.0, 0.0);
        for phi in [below, above] {
            let k = So3Coefficients::new(&phi);
            let t: f64 = phi.norm();
            assert!((k.a - t.sin() / t).abs() < 1e-16);
            assert!((k.b - 2.0 * (0.5 * t).sin().powi(2) / (t * t)).abs() < 1e-14);
            assert!((k.c - (t - t.sin()) / t.powi(3)).abs() < 1e-9);
        }
    }

    #[test]
    fn condition2_matches_svd() {
        for m in [
            Matrix2::new(1.0, 2.0, 3.0, 4.0),
            Matrix2::new(0.0389, -0.0389, -0.0389, -0.0389),
            Matrix2::new(1.0, 1.0, 1.0, 1.0 + 1e-6),
            Matrix2::new(-2.0, 0.5, 0.1, 3.0),
        ] {
            let sv = m.singular_values();
            let expected = sv.max() / sv.min();
            let got = condition2(&m);
            assert!(
                (got - expected).abs() <= 1e-7 * expected,
                "{got} vs {expected}"
            );
        }
        assert_eq!(condition2(&Matrix2::new(1.0, 2.0, 2.0, 4.0)), f64::INFINITY);
        assert!(condition2(&Matrix2::new(f64::NAN, 0.0, 0.0, 1.0)).is_nan());
    }

    #[test]
    fn the_cheap_condition_test_agrees_with_the_svd() {
        for m in [
            Matrix2::new(1.0, 2.0, 3.0, 4.0),
            Matrix2::new(0.0389, -0.0389, -0.0389, -0.0389),
            Matrix2::new(1.0, 1.0, 1.0, 1.0 + 1e-6),
            Matrix2::new(-2.0, 0.5, 0.1, 3.0),
            Matrix2::new(1.0, 0.0, 0.0, 1e-9),
        ] {
            let sv = m.singular_values();
            let cond = sv.max() / sv.min();
            for max in [1.5, 10.0, 1e3, 1e8] {
                assert_eq!(exceeds_condition(&m, max), cond > max, "{m:?} {cond} {max}");
            }
        }
        assert!(exceeds_condition(
            &Matrix2::new(f64::NAN, 0.0, 0.0, 1.0),
            1e8
        ));
        assert!(exceeds_condition(&Matrix2::new(1.0, 2.0, 2.0, 4.0), 1e8));
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256,
            rng_seed: proptest::test_runner::RngSeed::Fixed(48),
            ..ProptestConfig::default()
        })]
        /// The series against libm, the independent check.
        #[test]
        fn series_sin_cos_sinc_are_libm_to_round_off(x in -SERIES_LIMIT..SERIES_LIMIT) {
            let (s, c, sinc) = sin_cos_sinc(x);
            prop_assert!((s - x.sin()).abs() <= 2.0 * f64::EPSILON * x.abs());
            prop_assert!((c - x.cos()).abs() <= f64::EPSILON);
            if x != 0.0 {
                prop_assert!((sinc - x.sin() / x).abs() <= 2.0 * f64::EPSILON);
            }
        }

        #[test]
        fn sin_cos_sinc_beyond_the_series_is_libm(x in prop_oneof![-10.0..-SERIES_LIMIT, SERIES_LIMIT..10.0]) {
            prop_assume!(x.abs() > SERIES_LIMIT);
            let (s, c) = x.sin_cos();
            prop_assert_eq!(sin_cos_sinc(x), (s, c, s / x));
        }
    }

    /// Near the series limit the sums are correctly rounded: the same bits as the true
    /// values (60-digit Taylor sums in Python's `decimal`, parsed here, which rounds to
    /// nearest). Each x⁸ term moves its sum by about one ulp there, so this catches what
    /// the tolerance of libm's comparison above cannot.
    #[test]
    fn the_series_are_correctly_rounded_near_their_limit() {
        let cases = [
            (
                1.0 / 32.0,
                "0.999837247530434519666595880239",
                "0.999511758485136369241229325396",
            ),
            (
                0.03,
                "0.999850006749855358961979295286",
                "0.999550033748987516305460401427",
            ),
        ];
        for (x, sinc, cos) in cases {
            let (sinc, cos): (f64, f64) = (sinc.parse().unwrap(), cos.parse().unwrap());
            for x in [x, -x] {
                let (_, c, s) = sin_cos_sinc(x);
                assert_eq!(
                    (s.to_bits(), c.to_bits()),
                    (sinc.to_bits(), cos.to_bits()),
                    "{x}"
                );
            }
        }
    }

    #[test]
    fn sin_cos_sinc_at_zero() {
        assert_eq!(sin_cos_sinc(0.0), (0.0, 1.0, 1.0));
    }

    #[test]
    fn solve2_solves_and_refuses() {
        let m = Matrix2::new(1.0, 2.0, 3.0, 4.0);
        let x = Vector2::new(0.3, -0.7);
        let got = solve2(&m, &(m * x), 1e8).unwrap();
        assert!((got - x).norm() < 1e-15);
        assert!(solve2(&Matrix2::new(1.0, 2.0, 2.0, 4.0), &x, 1e8).is_err());
        assert!(solve2(&Matrix2::new(f64::NAN, 0.0, 0.0, 1.0), &x, 1e8).is_err());
    }
}

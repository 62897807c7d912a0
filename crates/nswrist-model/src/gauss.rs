//! Gauss–Legendre quadrature: the γ part of the exact-hold flow of eq. 16.
//!
//! Between two samples the inputs are held, so α and β move in closed form and only
//! γ(h) − γ(0) = v1·∫₀ʰ sin β(τ) dτ needs a quadrature. The n-point Gauss–Legendre rule
//! is exact for polynomials of degree 2n − 1, and on a smooth integrand its error is
//!
//! ```text
//! ∫ₐᵇ f − Σ wᵢ f(xᵢ) = (b − a)^(2n+1) (n!)⁴ / ((2n + 1) ((2n)!)³) · f⁽²ⁿ⁾(ξ)
//! ```
//!
//! (Abramowitz & Stegun 25.4.30), which [`GaussLegendre::error_factor`] returns.

use num_traits::Float;

use crate::ModelError;

/// The most points a [`GaussLegendre`] rule takes.
pub const MAX_GAUSS_POINTS: usize = 16;

/// An n-point Gauss–Legendre rule on [−1, 1]: nodes (ascending) and weights.
///
/// The nodes are the roots of the Legendre polynomial Pₙ, found by Newton's method from
/// the Tricomi estimate cos(π(i − ¼)/(n + ½)) to the last bit; the weights are
/// 2 / ((1 − x²) Pₙ′(x)²). No table is copied from elsewhere: the tests check exactness
/// for every monomial up to degree 2n − 1 and the error formula above.
///
/// ```
/// use nswrist_model::GaussLegendre;
/// // The γ integral of eq. 16 over the paper's sample (1 ms) with β̇ = 1 rad/s from
/// // β = 0.5: ∫₀ʰ sin(β + τ) dτ = 2 sin(β + h/2) sin(h/2), to round-off with 3 points.
/// let (beta, h) = (0.5f64, 1e-3f64);
/// let exact = 2.0 * (beta + 0.5 * h).sin() * (0.5 * h).sin();
/// let gauss = GaussLegendre::new(3).unwrap().integrate(0.0, h, |t| (beta + t).sin());
/// assert!((gauss - exact).abs() < 1e-18);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaussLegendre {
    n: usize,
    nodes: [f64; MAX_GAUSS_POINTS],
    weights: [f64; MAX_GAUSS_POINTS],
}

/// (Pₙ(x), Pₙ′(x)) by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    for k in 2..=n {
        let k = k as f64;
        let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        (p0, p1) = (p1, p2);
    }
    let n = n as f64;
    // Pₙ′ = n (x Pₙ − Pₙ₋₁) / (x² − 1), fine inside (−1, 1) where the roots are.
    (p1, n * (x * p1 - p0) / (x * x - 1.0))
}

impl GaussLegendre {
    /// The rule with `n` points, 1 ≤ n ≤ [`MAX_GAUSS_POINTS`].
    ///
    /// # Errors
    /// [`ModelError::OutOfRange`] (`points`) outside that range.
    ///
    /// ```
    /// use nswrist_model::{GaussLegendre, MAX_GAUSS_POINTS, ModelError};
    /// assert_eq!(GaussLegendre::new(MAX_GAUSS_POINTS).unwrap().points(), 16);
    /// assert!(matches!(
    ///     GaussLegendre::new(0),
    ///     Err(ModelError::OutOfRange { field: "points", .. })
    /// ));
    /// assert!(GaussLegendre::new(MAX_GAUSS_POINTS + 1).is_err());
    /// ```
    pub fn new(n: usize) -> Result<Self, ModelError> {
        if !(1..=MAX_GAUSS_POINTS).contains(&n) {
            return Err(ModelError::OutOfRange {
                field: "points",
                value: n as f64,
                range: "1 to 16",
            });
        }
        #[cfg(feature = "std")]
        {
            // Every run's exact-hold flow builds its rules: with `std`, each is computed
            // once per process (by the same code, so to the same bits) and copied.
            static RULES: [std::sync::OnceLock<GaussLegendre>; MAX_GAUSS_POINTS] =
                [const { std::sync::OnceLock::new() }; MAX_GAUSS_POINTS];
            Ok(*RULES[n - 1].get_or_init(|| Self::compute(n)))
        }
        #[cfg(not(feature = "std"))]
        Ok(Self::compute(n))
    }

    /// The n-point rule, 1 ≤ n ≤ [`MAX_GAUSS_POINTS`], by Newton's method.
    fn compute(n: usize) -> Self {
        let mut nodes = [0.0; MAX_GAUSS_POINTS];
        let mut weights = [0.0; MAX_GAUSS_POINTS];
        let pi = core::f64::consts::PI;
        // Roots come in ± pairs; compute the positive half and mirror it.
        for i in 0..n.div_ceil(2) {
            let mut x = Float::cos(pi * (i as f64 + 0.75) / (n as f64 + 0.5));
            for _ in 0..100 {
                let (p, dp) = legendre(n, x);
                let dx = p / dp;
                x -= dx;
                if Float::abs(dx) <= 1e-17 {
                    break;
                }
            }
            let (_, dp) = legendre(n, x);
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            // i counts from the largest root down.
            nodes[n - 1 - i] = x;
            nodes[i] = -x;
            weights[n - 1 - i] = w;
            weights[i] = w;
        }
        if n % 2 == 1 {
            nodes[n / 2] = 0.0;
        }
        Self { n, nodes, weights }
    }

    /// The number of points n.
    ///
    /// ```
    /// use nswrist_model::GaussLegendre;
    /// let g = GaussLegendre::new(5).unwrap();
    /// assert_eq!((g.points(), g.nodes().len(), g.weights().len()), (5, 5, 5));
    /// ```
    pub fn points(&self) -> usize {
        self.n
    }

    /// The nodes on [−1, 1], ascending.
    ///
    /// ```
    /// use nswrist_model::GaussLegendre;
    /// // The 2-point rule's nodes are the roots ±1/√3 of P₂(x) = (3x² − 1)/2.
    /// let x = GaussLegendre::new(2).unwrap().nodes().to_vec();
    /// let root = 1.0 / 3f64.sqrt();
    /// assert!((x[0] + root).abs() < 1e-15 && (x[1] - root).abs() < 1e-15);
    /// ```
    pub fn nodes(&self) -> &[f64] {
        &self.nodes[..self.n]
    }

    /// The weights (they add up to 2).
    ///
    /// ```
    /// use nswrist_model::GaussLegendre;
    /// // The 3-point rule: 5/9, 8/9, 5/9.
    /// let w = GaussLegendre::new(3).unwrap().weights().to_vec();
    /// assert!((w[1] - 8.0 / 9.0).abs() < 1e-15 && (w[0] - 5.0 / 9.0).abs() < 1e-15);
    /// assert!((w.iter().sum::<f64>() - 2.0).abs() < 1e-15);
    /// ```
    pub fn weights(&self) -> &[f64] {
        &self.weights[..self.n]
    }

    /// ∫ₐᵇ f(x) dx by this rule.
    ///
    /// ```
    /// use nswrist_model::GaussLegendre;
    /// // n points integrate degree 2n − 1 exactly, not degree 2n.
    /// let g = GaussLegendre::new(3).unwrap();
    /// assert!((g.integrate(0.0, 1.0, |x| x.powi(5)) - 1.0 / 6.0).abs() < 1e-15);
    /// assert!((g.integrate(0.0, 1.0, |x| x.powi(6)) - 1.0 / 7.0).abs() > 1e-5);
    /// ```
    pub fn integrate(&self, a: f64, b: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        let mut sum = 0.0;
        for (x, w) in self.nodes().iter().zip(self.weights()) {
            sum += w * f(mid + half * x);
        }
        sum * half
    }

    /// (n!)⁴ / ((2n + 1)((2n)!)³): the error of the n-point rule over an interval of
    /// length L is this times L^(2n+1) · f⁽²ⁿ⁾(ξ) for some ξ in it.
    ///
    /// ```
    /// use nswrist_model::GaussLegendre;
    /// // n = 1 is the midpoint rule, whose error is L³/24 · f″(ξ).
    /// assert!((GaussLegendre::error_factor(1) - 1.0 / 24.0).abs() < 1e-17);
    /// // ∫₀ᴸ sin(β + rτ) dτ with |f⁽⁴⁾| ≤ r⁴: the 2-point error is within the bound.
    /// let (beta, r, l) = (0.5f64, 3.0f64, 0.5f64);
    /// let exact = (beta.cos() - (beta + r * l).cos()) / r;
    /// let two = GaussLegendre::new(2).unwrap();
    /// let err = (two.integrate(0.0, l, |t| (beta + r * t).sin()) - exact).abs();
    /// let bound = GaussLegendre::error_factor(2) * l.powi(5) * r.powi(4);
    /// assert!(err <= bound && err > 0.1 * bound);
    /// ```
    pub fn error_factor(n: usize) -> f64 {
        let mut factorial_n = 1.0;
        let mut factorial_2n = 1.0;
        for k in 1..=2 * n {
            factorial_2n *= k as f64;
            if k == n {
                factorial_n = factorial_2n;
            }
        }
        let f2 = factorial_n * factorial_n;
        f2 * f2 / ((2 * n + 1) as f64 * factorial_2n * factorial_2n * factorial_2n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_rules() {
        let g = GaussLegendre::new(2).unwrap();
        let r = 1.0 / 3.0f64.sqrt();
        assert!((g.nodes()[0] + r).abs() < 2.3e-16 && (g.nodes()[1] - r).abs() < 2.3e-16);
        assert!(g.weights().iter().all(|w| (w - 1.0).abs() < 4.5e-16));
        let g = GaussLegendre::new(3).unwrap();
        let r = 0.6f64.sqrt();
        assert!((g.nodes()[2] - r).abs() < 2.3e-16 && g.nodes()[1] == 0.0);
        assert!((g.weights()[1] - 8.0 / 9.0).abs() < 3.4e-16);
        assert!((g.weights()[0] - 5.0 / 9.0).abs() < 3.4e-16);
    }

    /// The nodes are symmetric to the bit, and an odd rule's middle node is +0 exactly
    /// (the root of P_n at 0, not Newton's approximation of it).
    #[test]
    fn nodes_are_exactly_symmetric_with_zero_in_the_middle() {
        for n in 1..=MAX_GAUSS_POINTS {
            let g = GaussLegendre::compute(n);
            let (x, w) = (g.nodes(), g.weights());
            for i in 0..n {
                assert_eq!(x[i], -x[n - 1 - i], "n {n} node {i}");
                assert_eq!(w[i], w[n - 1 - i], "n {n} weight {i}");
            }
            if n % 2 == 1 {
                assert_eq!(
                    x[n / 2].to_bits(),
                    0.0f64.to_bits(),
                    "n {n}: {:e}",
                    x[n / 2]
                );
            }
        }
    }

    /// The rules `new` hands out (cached with `std`) are the ones `compute` makes, bit
    /// for bit, whatever the order of first use.
    #[test]
    fn cached_rules_are_the_computed_ones() {
        for n in (1..=MAX_GAUSS_POINTS).rev() {
            assert_eq!(
                GaussLegendre::new(n).unwrap(),
                GaussLegendre::compute(n),
                "n {n}"
            );
        }
    }

    /// Exact for every monomial of degree ≤ 2n − 1, not for degree 2n.
    #[test]
    fn exact_to_degree_2n_minus_1() {
        for n in 1..=MAX_GAUSS_POINTS {
            let g = GaussLegendre::new(n).unwrap();
            assert!(
                (g.weights().iter().sum::<f64>() - 2.0).abs() < 1e-14,
                "n {n}"
            );
            for deg in 0..2 * n {
                let got = g.integrate(0.0, 1.0, |x| x.powi(deg as i32));
                let want = 1.0 / (deg as f64 + 1.0);
                assert!(
                    (got - want).abs() < 1e-14,
                    "n {n} degree {deg}: {got} {want}"
                );
            }
            let deg = 2 * n;
            let got = g.integrate(-1.0, 1.0, |x| x.powi(deg as i32));
            let want = 2.0 / (deg as f64 + 1.0);
            assert!(
                (got - want).abs() > 1e-9 * want,
                "n {n} should not be exact"
            );
        }
    }

    /// The error formula: ∫₀ᴸ sin(β0 + r τ) dτ for growing n, against the closed form and
    /// against the bound L^(2n+1) r^(2n) · error_factor(n).
    #[test]
    fn error_follows_the_formula() {
        let (b0, r, l) = (0.4f64, 3.0f64, 0.5f64);
        let exact = ((b0).cos() - (b0 + r * l).cos()) / r;
        for n in 1..=6 {
            let g = GaussLegendre::new(n).unwrap();
            let err = (g.integrate(0.0, l, |t| (b0 + r * t).sin()) - exact).abs();
            let bound =
                l.powi(2 * n as i32 + 1) * r.powi(2 * n as i32) * GaussLegendre::error_factor(n);
            assert!(
                err <= bound * (1.0 + 1e-9) + 1e-16,
                "n {n}: {err:e} > {bound:e}"
            );
            // Not a loose bound: within a factor 10 of it while above round-off.
            if bound > 1e-12 {
                assert!(err > 0.1 * bound, "n {n}: {err:e} vs {bound:e}");
            }
        }
    }

    #[test]
    fn refuses_zero_and_too_many_points() {
        assert!(GaussLegendre::new(0).is_err());
        assert!(GaussLegendre::new(MAX_GAUSS_POINTS + 1).is_err());
    }
}

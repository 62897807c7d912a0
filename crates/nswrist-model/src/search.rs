//! Golden-section search on an interval: the project's one, for the peaks of a plan's
//! rates (`nswrist-plan`) and of the continuous mode's dense output (`nswrist-sim`).

/// 1/φ = (√5 − 1)/2, as `0.5 * (5f64.sqrt() - 1.0)` rounds it (tested).
const INV_PHI: f64 = 0.618_033_988_749_894_9;

/// `iterations` steps of golden-section search on [lo, hi]: the inner points
/// x1 = hi − (hi − lo)/φ and x2 = lo + (hi − lo)/φ, and [lo, x2] is kept when
/// `keep_lower(f(x1), f(x2))`, else [x1, hi]. Returns the last [lo, hi].
///
/// With `keep_lower = |f1, f2| f1 >= f2` it closes in on a maximum of a unimodal f,
/// with `f1 <= f2` on a minimum; each step shrinks the interval by 1/φ ≈ 0.618, so 80
/// steps reach round-off of any interval. A point with the bits of one of the last
/// step's reuses its value: f is pure, so the result is that of evaluating f at both
/// points at every step, with fewer calls. Allocates nothing.
///
/// ```
/// use nswrist_model::golden_section;
/// let (lo, hi) = golden_section(0.0, 2.0, 60, |x| 1.0 - (x - 0.7) * (x - 0.7), |a, b| a >= b);
/// assert!((0.5 * (lo + hi) - 0.7).abs() < 1e-7);
/// ```
///
/// Reference: J. Kiefer, "Sequential minimax search for a maximum", Proc. AMS 4 (1953).
pub fn golden_section(
    mut lo: f64,
    mut hi: f64,
    iterations: usize,
    f: impl Fn(f64) -> f64,
    keep_lower: impl Fn(f64, f64) -> bool,
) -> (f64, f64) {
    let mut known: [Option<(f64, f64)>; 2] = [None; 2];
    let value = |x: f64, known: &[Option<(f64, f64)>; 2]| {
        known
            .iter()
            .flatten()
            .find(|(k, _)| k.to_bits() == x.to_bits())
            .map_or_else(|| f(x), |&(_, v)| v)
    };
    for _ in 0..iterations {
        let (x1, x2) = (hi - INV_PHI * (hi - lo), lo + INV_PHI * (hi - lo));
        let (f1, f2) = (value(x1, &known), value(x2, &known));
        known = [Some((x1, f1)), Some((x2, f2))];
        if keep_lower(f1, f2) {
            hi = x2;
        } else {
            lo = x1;
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use core::cell::Cell;

    use super::*;

    #[cfg(feature = "std")]
    #[test]
    fn the_ratio_is_the_square_root_expression() {
        assert_eq!(INV_PHI, 0.5 * (5f64.sqrt() - 1.0));
    }

    /// A maximum and a minimum to round-off; the interval shrinks by 1/φ a step; the
    /// reuse of a known point's value changes nothing but the number of calls.
    #[test]
    fn finds_extrema_and_reuses_values() {
        let g = |x: f64| 1.0 - (x - 0.7) * (x - 0.7);
        let (lo, hi) = golden_section(0.0, 2.0, 80, g, |a, b| a >= b);
        assert!((0.5 * (lo + hi) - 0.7).abs() < 1e-7, "{lo} {hi}");
        assert!(hi - lo < 1e-15, "{lo} {hi}");
        let (lo, hi) = golden_section(-1.0, 3.0, 80, |x| (x - 2.5).abs(), |a, b| a <= b);
        assert!((0.5 * (lo + hi) - 2.5).abs() < 1e-14, "{lo} {hi}");
        let (lo, hi) = golden_section(0.0, 1.0, 10, |x| x, |a, b| a >= b);
        let width = INV_PHI.powi(10);
        assert!((hi - lo - width).abs() < 1e-12 && hi == 1.0, "{lo} {hi}");
        let calls = Cell::new(0);
        let counted = |x: f64| {
            calls.set(calls.get() + 1);
            g(x)
        };
        let reused = golden_section(0.0, 2.0, 40, counted, |a, b| a >= b);
        assert_eq!(reused, golden_section(0.0, 2.0, 40, g, |a, b| a >= b));
        assert!(calls.get() < 80, "{}", calls.get());
    }
}

//! Gauss–Legendre rules: the point count and the error constant by exact values.

use nswrist_model::GaussLegendre;

#[test]
fn a_rule_has_the_points_asked_for() {
    for n in [1, 2, 5] {
        let g = GaussLegendre::new(n).unwrap();
        assert_eq!(g.points(), n);
        assert_eq!(g.nodes().len(), n);
    }
}

/// The classic constants: the midpoint rule's error is L³/24·f'', the 2-point rule's
/// L⁵/4320·f⁗; and for f = x^(2n) on [0, 1] (f^(2n) = (2n)! everywhere) the error of the
/// n-point rule is error_factor(n)·(2n)! exactly.
#[test]
fn error_factor_by_exact_values() {
    assert!((GaussLegendre::error_factor(1) - 1.0 / 24.0).abs() < 1e-17);
    assert!((GaussLegendre::error_factor(2) - 1.0 / 4320.0).abs() < 1e-18);
    let mut factorial = 1.0;
    for n in 1..=5usize {
        factorial *= ((2 * n - 1) * 2 * n) as f64;
        let g = GaussLegendre::new(n).unwrap();
        let p = 2 * n as i32;
        let err = 1.0 / f64::from(p + 1) - g.integrate(0.0, 1.0, |x| x.powi(p));
        let want = GaussLegendre::error_factor(n) * factorial;
        assert!(
            (err - want).abs() < 1e-12 * want.max(1e-3),
            "n {n}: {err:e} vs {want:e}"
        );
    }
}

//! A deterministic Nelder–Mead simplex search (Nelder & Mead 1965, with the adaptive
//! coefficients of Gao & Han 2012), restarted from its best vertex until a restart no
//! longer improves.
//!
//! Derivative-free on purpose: the time objective is a maximum of peaks (not smooth), and
//! an infeasible shape is +∞ (an extreme barrier), so the best vertex is always feasible
//! and never worse than the start.

/// The most unknowns.
const MAX_DIM: usize = 17;
/// Relative spread of the simplex values at which a run stops.
const F_TOL: f64 = 1e-8;
/// Simplex size at which a run stops.
const X_TOL: f64 = 1e-9;
/// Restarts from the best vertex at most.
const RESTARTS: usize = 6;

/// The search's settings.
pub(crate) struct NelderMead {
    max_iterations: usize,
}

/// Where a search ended.
pub(crate) struct Report {
    /// The best point (first `n` entries used).
    pub x: [f64; MAX_DIM],
    /// Simplex iterations over all restarts.
    pub iterations: usize,
}

impl NelderMead {
    pub(crate) const fn new(max_iterations: usize) -> Self {
        Self { max_iterations }
    }

    /// Minimise `f` from `x0` with initial steps `step` (one per unknown, non-zero).
    /// The best value found is never above f(x0).
    pub(crate) fn minimise(&self, x0: &[f64], step: &[f64], f: impl Fn(&[f64]) -> f64) -> Report {
        let n = x0.len().min(MAX_DIM);
        let mut best = [0.0; MAX_DIM];
        best[..n].copy_from_slice(&x0[..n]);
        let value = |x: &[f64; MAX_DIM]| {
            let v = f(&x[..n]);
            if v.is_nan() { f64::INFINITY } else { v }
        };
        let mut f_best = value(&best);
        let mut iterations = 0;
        if n == 0 {
            return Report {
                x: best,
                iterations,
            };
        }
        let nf = n as f64;
        let (alpha, gamma, rho, sigma) = (1.0, 1.0 + 2.0 / nf, 0.75 - 0.5 / nf, 1.0 - 1.0 / nf);
        let mut scale = 1.0;
        for _ in 0..=RESTARTS {
            let mut pts = [[0.0; MAX_DIM]; MAX_DIM + 1];
            let mut vals = [f64::INFINITY; MAX_DIM + 1];
            pts[0] = best;
            vals[0] = f_best;
            for i in 0..n {
                pts[i + 1] = best;
                pts[i + 1][i] += scale * step[i];
                vals[i + 1] = value(&pts[i + 1]);
            }
            let start = f_best;
            while iterations < self.max_iterations {
                // Order: best first (stable sort keeps the result deterministic).
                let mut idx = [0usize; MAX_DIM + 1];
                for (i, v) in idx.iter_mut().enumerate().take(n + 1) {
                    *v = i;
                }
                idx[..=n].sort_by(|&a, &b| vals[a].total_cmp(&vals[b]));
                let (p2, v2) = (idx.map(|i| pts[i]), idx.map(|i| vals[i]));
                pts = p2;
                vals = v2;
                let spread = vals[n] - vals[0];
                let size = (1..=n)
                    .map(|i| {
                        (0..n)
                            .map(|k| (pts[i][k] - pts[0][k]).abs())
                            .fold(0.0, f64::max)
                    })
                    .fold(0.0, f64::max);
                if vals[n].is_finite() && spread <= F_TOL * vals[0].abs().max(1e-300)
                    || size <= X_TOL
                {
                    break;
                }
                iterations += 1;
                let mut centroid = [0.0; MAX_DIM];
                for p in &pts[..n] {
                    for k in 0..n {
                        centroid[k] += p[k] / nf;
                    }
                }
                let along = |t: f64| {
                    let mut x = [0.0; MAX_DIM];
                    for k in 0..n {
                        x[k] = centroid[k] + t * (pts[n][k] - centroid[k]);
                    }
                    x
                };
                let xr = along(-alpha);
                let fr = value(&xr);
                if fr < vals[0] {
                    let xe = along(-alpha * gamma);
                    let fe = value(&xe);
                    if fe < fr {
                        (pts[n], vals[n]) = (xe, fe);
                    } else {
                        (pts[n], vals[n]) = (xr, fr);
                    }
                } else if fr < vals[n - 1] {
                    (pts[n], vals[n]) = (xr, fr);
                } else {
                    let (xc, fc) = if fr < vals[n] {
                        let x = along(-alpha * rho);
                        (x, value(&x))
                    } else {
                        let x = along(rho);
                        (x, value(&x))
                    };
                    if fc < vals[n].min(fr) {
                        (pts[n], vals[n]) = (xc, fc);
                    } else {
                        // Shrink towards the best vertex.
                        let best = pts[0];
                        for (p, v) in pts[1..=n].iter_mut().zip(&mut vals[1..=n]) {
                            for (pk, bk) in p[..n].iter_mut().zip(&best[..n]) {
                                *pk = bk + sigma * (*pk - bk);
                            }
                            *v = value(p);
                        }
                    }
                }
            }
            let i = (0..=n)
                .min_by(|&a, &b| vals[a].total_cmp(&vals[b]))
                .unwrap_or(0);
            if vals[i] < f_best {
                best = pts[i];
                f_best = vals[i];
            }
            let gain = start - f_best;
            if iterations >= self.max_iterations || gain <= F_TOL * f_best.abs() {
                break;
            }
            scale *= 0.5;
        }
        Report {
            x: best,
            iterations,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_minimum_of_the_rosenbrock_function() {
        let f = |x: &[f64]| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2);
        let r = NelderMead::new(5000).minimise(&[-1.2, 1.0], &[0.1, 0.1], f);
        assert!(
            (r.x[0] - 1.0).abs() < 1e-4 && (r.x[1] - 1.0).abs() < 1e-4,
            "{:?}",
            &r.x[..2]
        );
    }

    #[test]
    fn an_infinite_barrier_keeps_the_search_feasible() {
        // Minimise x + y over x² + y² ≤ 1: optimum −√2 at (−1/√2, −1/√2).
        let f = |x: &[f64]| {
            if x[0] * x[0] + x[1] * x[1] > 1.0 {
                f64::INFINITY
            } else {
                x[0] + x[1]
            }
        };
        let r = NelderMead::new(5000).minimise(&[0.0, 0.0], &[0.1, 0.1], f);
        let v = r.x[0] + r.x[1];
        assert!(r.x[0] * r.x[0] + r.x[1] * r.x[1] <= 1.0);
        assert!(v < -1.41 && v >= -2f64.sqrt(), "{v}");
    }

    #[test]
    fn a_quadratic_in_five_unknowns() {
        let f = |x: &[f64]| {
            x.iter()
                .enumerate()
                .map(|(i, v)| (i as f64 + 1.0) * (v - 0.3).powi(2))
                .sum()
        };
        let r = NelderMead::new(20000).minimise(&[0.0; 5], &[0.2; 5], f);
        for v in &r.x[..5] {
            assert!((v - 0.3).abs() < 1e-4, "{v}");
        }
    }
}

//! Adaptive Dormand–Prince 5(4) with its continuous extension: the integrator of the
//! continuous-time closed loop (controller inside the right-hand side).
//!
//! Dormand & Prince (1980), the tableau and the order-4 dense output of Hairer, Nørsett &
//! Wanner, *Solving Ordinary Differential Equations I*, §II.4–II.6 (`DOPRI5`). Steps are
//! taken one at a time ([`DormandPrince::step`]) so that a caller can sample the solution
//! on its own grid ([`DormandPrince::dense`]) while it streams, without storing it.

use nalgebra::SVector;
use num_traits::Float;

const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    // The 5th-order weights (first same as last: the 7th stage is f at the new point).
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// 5th-order minus 4th-order weights: the error estimate.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
/// The dense-output coefficients of Hairer's `CONTD5`.
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// The work of an integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OdeStats {
    /// Right-hand-side evaluations.
    pub rhs: usize,
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
}

/// Why an adaptive integration stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OdeFailure<E> {
    /// The right-hand side refused a state.
    Rhs(E),
    /// The step fell below round-off of t (a discontinuity or a stiff region).
    StepTooSmall {
        /// The time reached, s.
        t: f64,
    },
    /// A stage or the error estimate was not finite.
    NonFinite {
        /// The time reached, s.
        t: f64,
    },
}

/// Dormand–Prince 5(4) on ẋ = f(t, x), x ∈ ℝᴺ, one accepted step at a time.
///
/// Error per step: ‖e‖ = RMS of eᵢ / (atol + rtol·max(|xᵢ|, |x̃ᵢ|)) ≤ 1; step factor
/// 0.9·‖e‖^(−1/5) within [0.2, 10] (no growth right after a rejection).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DormandPrince<const N: usize> {
    rtol: f64,
    atol: f64,
    t: f64,
    x: SVector<f64, N>,
    /// f(t, x) (first same as last).
    f: SVector<f64, N>,
    h: f64,
    /// The last accepted step [t_old, t] and its interpolant.
    t_old: f64,
    h_old: f64,
    cont: [SVector<f64, N>; 5],
    stats: OdeStats,
}

impl<const N: usize> DormandPrince<N> {
    /// Start at (t0, x0) with tolerances `rtol`, `atol` (both positive); the first step
    /// size is chosen as in Hairer's `HINIT`, capped by `h_max`.
    ///
    /// # Errors
    /// The right-hand side's error at (t0, x0), or [`OdeFailure::NonFinite`].
    pub fn new<E>(
        t0: f64,
        x0: SVector<f64, N>,
        rtol: f64,
        atol: f64,
        h_max: f64,
        f: &mut impl FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
    ) -> Result<Self, OdeFailure<E>> {
        let f0 = f(t0, &x0).map_err(OdeFailure::Rhs)?;
        let scale = |x: &SVector<f64, N>, i: usize| atol + rtol * Float::abs(x[i]);
        let norm = |v: &SVector<f64, N>, x: &SVector<f64, N>| {
            let mut s = 0.0;
            for i in 0..N {
                let r = v[i] / scale(x, i);
                s += r * r;
            }
            Float::sqrt(s / N as f64)
        };
        let (d0, d1) = (norm(&x0, &x0), norm(&f0, &x0));
        let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h0 = h0.min(h_max);
        let x1 = x0 + f0 * h0;
        let f1 = f(t0 + h0, &x1).map_err(OdeFailure::Rhs)?;
        let d2 = norm(&(f1 - f0), &x0) / h0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            Float::powf(0.01 / d1.max(d2), 0.2)
        };
        let h = (100.0 * h0).min(h1).min(h_max);
        if !h.is_finite() || !f0.iter().all(|v| v.is_finite()) {
            return Err(OdeFailure::NonFinite { t: t0 });
        }
        Ok(Self {
            rtol,
            atol,
            t: t0,
            x: x0,
            f: f0,
            h,
            t_old: t0,
            h_old: 0.0,
            cont: [
                x0,
                SVector::zeros(),
                SVector::zeros(),
                SVector::zeros(),
                SVector::zeros(),
            ],
            stats: OdeStats {
                rhs: 2,
                ..OdeStats::default()
            },
        })
    }

    /// The time reached, s.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// The state at [`Self::t`].
    pub fn x(&self) -> &SVector<f64, N> {
        &self.x
    }

    /// The rate f(t, x) at [`Self::t`] (the last stage of the last accepted step, which
    /// the next step reuses).
    pub fn rate(&self) -> &SVector<f64, N> {
        &self.f
    }

    /// The work so far.
    pub fn stats(&self) -> OdeStats {
        self.stats
    }

    /// The interpolant of the last accepted step at `t` in [t_old, t] (order 4); the
    /// current state if no step has been taken.
    pub fn dense(&self, t: f64) -> SVector<f64, N> {
        if self.h_old == 0.0 {
            return self.x;
        }
        let theta = (t - self.t_old) / self.h_old;
        let theta1 = 1.0 - theta;
        let c = &self.cont;
        c[0] + (c[1] + (c[2] + (c[3] + c[4] * theta1) * theta) * theta1) * theta
    }

    /// Take one accepted step, no longer than `h_max` and not past `t_stop`.
    ///
    /// # Errors
    /// The right-hand side's error, a step below round-off, or a non-finite stage.
    pub fn step<E>(
        &mut self,
        t_stop: f64,
        h_max: f64,
        f: &mut impl FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
    ) -> Result<(), OdeFailure<E>> {
        let mut rejected_last = false;
        loop {
            let mut h = self.h.min(h_max);
            if self.t + h >= t_stop {
                h = t_stop - self.t;
            }
            if h <= 16.0 * f64::EPSILON * Float::abs(self.t).max(1e-300) {
                return Err(OdeFailure::StepTooSmall { t: self.t });
            }
            let mut k = [SVector::<f64, N>::zeros(); 7];
            k[0] = self.f;
            let mut x_new = self.x;
            for s in 1..7 {
                let mut xs = self.x;
                for (j, kj) in k.iter().enumerate().take(s) {
                    let a = A[s][j];
                    if a != 0.0 {
                        xs += kj * (h * a);
                    }
                }
                if s == 6 {
                    x_new = xs;
                }
                k[s] = f(self.t + C[s] * h, &xs).map_err(OdeFailure::Rhs)?;
            }
            self.stats.rhs += 6;
            let mut err = 0.0;
            for i in 0..N {
                let mut e = 0.0;
                for (s, ks) in k.iter().enumerate() {
                    e += E[s] * ks[i];
                }
                let sc = self.atol + self.rtol * Float::abs(self.x[i]).max(Float::abs(x_new[i]));
                let r = h * e / sc;
                err += r * r;
            }
            let err = Float::sqrt(err / N as f64);
            if !err.is_finite() {
                return Err(OdeFailure::NonFinite { t: self.t });
            }
            let factor = (0.9 * Float::powf(err.max(1e-10), -0.2)).clamp(0.2, 10.0);
            if err <= 1.0 {
                let diff = x_new - self.x;
                let bspl = k[0] * h - diff;
                self.cont = [
                    self.x,
                    diff,
                    bspl,
                    diff - k[6] * h - bspl,
                    (k[0] * D[0]
                        + k[2] * D[2]
                        + k[3] * D[3]
                        + k[4] * D[4]
                        + k[5] * D[5]
                        + k[6] * D[6])
                        * h,
                ];
                self.t_old = self.t;
                self.h_old = h;
                self.t += h;
                self.x = x_new;
                self.f = k[6];
                self.stats.accepted += 1;
                self.h = if rejected_last {
                    h * factor.min(1.0)
                } else {
                    h * factor
                };
                return Ok(());
            }
            self.stats.rejected += 1;
            rejected_last = true;
            self.h = h * factor.min(1.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{Vector1, Vector2};

    use super::*;

    /// Steps (accepted and rejected) allowed to one test run.
    const STEP_BUDGET: usize = 20_000;

    /// The tableau's order conditions up to order 5 for the 5th-order weights, 4 for the
    /// embedded ones, and the row sums c = A·1.
    #[test]
    fn tableau_order_conditions() {
        let b = A[6];
        let bs: Vec<f64> = (0..7)
            .map(|i| if i < 6 { b[i] } else { 0.0 } - E[i])
            .collect();
        for (s, row) in A.iter().enumerate() {
            assert!((row.iter().sum::<f64>() - C[s]).abs() < 1e-15, "row {s}");
        }
        let bsum: f64 = b.iter().sum();
        assert!((bsum - 1.0).abs() < 1e-15);
        assert!((bs.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        for q in 1..5 {
            let five: f64 = (0..6).map(|i| b[i] * C[i].powi(q)).sum();
            assert!((five - 1.0 / (q as f64 + 1.0)).abs() < 1e-14, "b c^{q}");
            if q < 4 {
                let four: f64 = (0..7).map(|i| bs[i] * C[i].powi(q)).sum();
                assert!((four - 1.0 / (q as f64 + 1.0)).abs() < 1e-14, "b* c^{q}");
            }
        }
    }

    fn run<const N: usize>(
        x0: SVector<f64, N>,
        t_end: f64,
        rtol: f64,
        mut f: impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
        mut sample: impl FnMut(f64, SVector<f64, N>),
        grid: f64,
    ) -> OdeStats {
        let mut g = |t: f64, x: &SVector<f64, N>| Ok::<_, ()>(f(t, x));
        let mut ode = DormandPrince::new(0.0, x0, rtol, rtol * 1e-3, 1.0, &mut g).unwrap();
        let mut k = 1;
        let mut calls = 0;
        while ode.t() < t_end {
            // A 5th-order method needs about T·rtol^(-1/5) steps (a few thousand here);
            // a broken tableau needs orders of magnitude more, and fails here, not slowly.
            let st = ode.stats();
            calls += 1;
            assert!(
                calls < STEP_BUDGET && st.accepted + st.rejected < STEP_BUDGET,
                "t = {}: {st:?}",
                ode.t()
            );
            ode.step(t_end, 1.0, &mut g).unwrap();
            while (k as f64) * grid <= ode.t() + 1e-12 {
                sample(k as f64 * grid, ode.dense(k as f64 * grid));
                k += 1;
            }
        }
        ode.stats()
    }

    /// A damped rotation (closed form): the error follows rtol, dense output included.
    #[test]
    fn error_follows_the_tolerance_with_dense_output() {
        let (a, w) = (-0.3f64, 2.0f64);
        let exact = |t: f64| {
            let (s, c) = (w * t).sin_cos();
            Vector2::new(c, s) * (a * t).exp()
        };
        for rtol in [1e-6, 1e-9, 1e-12] {
            let mut worst = 0.0f64;
            let stats = run(
                Vector2::new(1.0, 0.0),
                10.0,
                rtol,
                |_, x| Vector2::new(a * x[0] - w * x[1], w * x[0] + a * x[1]),
                |t, x| worst = worst.max((x - exact(t)).norm()),
                0.01,
            );
            assert!(worst < 30.0 * rtol, "rtol {rtol:e}: {worst:e}, {stats:?}");
            assert!(
                worst > 1e-3 * rtol || rtol < 1e-10,
                "rtol {rtol:e}: {worst:e} suspiciously small"
            );
            assert_eq!(stats.rhs, 2 + 6 * (stats.accepted + stats.rejected));
            // The safety factor keeps rejections rare on a smooth problem.
            assert!(4 * stats.rejected < stats.accepted, "{stats:?}");
        }
    }

    #[test]
    fn a_time_dependent_rhs_and_a_jump_in_it() {
        // ẋ = cos t: x = sin t.
        let mut worst = 0.0f64;
        run(
            Vector1::new(0.0),
            5.0,
            1e-10,
            |t, _| Vector1::new(t.cos()),
            |t, x| worst = worst.max((x[0] - t.sin()).abs()),
            0.1,
        );
        assert!(worst < 1e-8, "{worst:e}");
        // ẋ = sign(1 − t)·1 with x(0) = 0: the step shrinks at t = 1 and rejections show.
        let stats = run(
            Vector1::new(0.0),
            2.0,
            1e-10,
            |t, _| Vector1::new(if t < 1.0 { 1.0 } else { -1.0 }),
            |_, _| {},
            0.5,
        );
        assert!(stats.rejected > 0, "{stats:?}");
    }

    fn rotation(x: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(-0.3 * x[0] - 2.0 * x[1], 2.0 * x[0] - 0.3 * x[1])
    }

    /// A step never passes `t_stop`: it ends on it when the natural step is longer.
    #[test]
    fn a_step_ends_on_t_stop() {
        let mut g = |_: f64, x: &Vector2<f64>| Ok::<_, ()>(rotation(x));
        let mut ode =
            DormandPrince::new(0.0, Vector2::new(1.0, 0.0), 1e-6, 1e-9, 1.0, &mut g).unwrap();
        ode.step(1e-4, 1.0, &mut g).unwrap();
        assert_eq!(ode.t(), 1e-4);
        ode.step(1.0, 1.0, &mut g).unwrap();
        assert!(ode.t() > 1e-4 && ode.t() <= 1.0, "{}", ode.t());
    }

    /// Steps to `t_end` on a linear system, returning the stats and the end state.
    fn linear_run<const N: usize>(
        x0: SVector<f64, N>,
        atol: f64,
        f: impl Fn(&SVector<f64, N>) -> SVector<f64, N>,
    ) -> (OdeStats, SVector<f64, N>) {
        let mut g = |_: f64, x: &SVector<f64, N>| Ok::<_, ()>(f(x));
        let mut ode = DormandPrince::new(0.0, x0, 1e-8, atol, 1.0, &mut g).unwrap();
        for _ in 0..STEP_BUDGET {
            if ode.t() >= 10.0 {
                break;
            }
            ode.step(10.0, 1.0, &mut g).unwrap();
        }
        assert_eq!(ode.t(), 10.0);
        (ode.stats(), *ode.x())
    }

    /// The error control is relative: scaling a linear problem and atol by a power of 2
    /// scales every number exactly, so the steps are the same and the end state scales.
    #[test]
    fn the_error_control_is_scale_invariant() {
        let s = 2f64.powi(20);
        let x0 = Vector2::new(1.0, 0.0);
        let (a, xa) = linear_run(x0, 1e-11, rotation);
        let (b, xb) = linear_run(x0 * s, 1e-11 * s, rotation);
        assert_eq!(a, b);
        assert_eq!(xa * s, xb);
    }

    /// The error norm is the RMS over the components: a system of two identical copies
    /// takes the steps of one copy.
    #[test]
    fn the_error_norm_is_a_mean_over_components() {
        let (one, x1) = linear_run(Vector1::new(1.0), 1e-11, |x| x * -0.7);
        let (two, x2) = linear_run(Vector2::new(1.0, 1.0), 1e-11, |x| x * -0.7);
        assert_eq!(one, two);
        assert_eq!((x1[0], x1[0]), (x2[0], x2[1]));
    }

    /// After a step that needed a rejection the next step is no longer than it (the
    /// step-size control of Hairer, Nørsett & Wanner, §II.4): at the jump of
    /// ẋ = sign(1 − t) rejections occur.
    #[test]
    fn no_growth_right_after_a_rejection() {
        let mut g =
            |t: f64, _: &Vector1<f64>| Ok::<_, ()>(Vector1::new(if t < 1.0 { 1.0 } else { -1.0 }));
        let mut ode =
            DormandPrince::new(0.0, Vector1::new(0.0), 1e-10, 1e-13, 1.0, &mut g).unwrap();
        let mut checked = 0;
        for _ in 0..STEP_BUDGET {
            if ode.t() >= 2.0 {
                break;
            }
            let before = ode.stats().rejected;
            ode.step(2.0, 1.0, &mut g).unwrap();
            if ode.stats().rejected > before {
                assert!(
                    ode.h <= ode.h_old,
                    "t = {}: {} after {}",
                    ode.t(),
                    ode.h,
                    ode.h_old
                );
                checked += 1;
            }
        }
        assert!(checked > 0);
    }
}

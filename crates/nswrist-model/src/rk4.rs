//! The project's one fixed-step integrator: classical fourth-order Runge–Kutta.

use core::convert::Infallible;
use core::ops::{Add, Mul};

/// Where the right-hand side is evaluated within one RK4 step of length h from t0.
///
/// Classical RK4 evaluates at three distinct times: the start, the middle (twice) and the
/// end. `half_steps` (0, 1 or 2) says which, so a caller that tabulated an input at
/// t0, t0 + h/2 and t0 + h (e.g. a disturbance sampled once per stage time) can index its
/// table without comparing floats.
///
/// ```
/// use nalgebra::Vector1;
/// use nswrist_model::rk4_step_staged;
/// // A disturbance on β̇ tabulated once a stage time, d(t) = 0.2 sin t: RK4 on
/// // β̇ = d(t) is Simpson's rule, with error h⁵/2880·max|d⁗| per step.
/// let (t0, h) = (1.0f64, 0.1f64);
/// let table = [0.0, 0.5, 1.0].map(|s: f64| 0.2 * (t0 + s * h).sin());
/// let beta = rk4_step_staged(Vector1::new(0.5), t0, h, |stage, _| {
///     Vector1::new(table[stage.half_steps])
/// });
/// let exact = 0.5 + 0.2 * (t0.cos() - (t0 + h).cos());
/// assert!((beta[0] - exact).abs() < 0.2 * h.powi(5) / 2880.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RkStage {
    /// The stage time t0 + half_steps·h/2, s (computed as t0 + h/2 and t0 + h).
    pub time: f64,
    /// 0 at the start, 1 in the middle, 2 at the end of the step.
    pub half_steps: usize,
}

/// One classical RK4 step of length `h` from `(t0, x)` for ẋ = f(t, x):
///
/// ```text
/// k1 = f(t0, x)
/// k2 = f(t0 + h/2, x + (h/2)·k1)
/// k3 = f(t0 + h/2, x + (h/2)·k2)
/// k4 = f(t0 + h,   x + h·k3)
/// x(t0 + h) ≈ x + (k1 + 2·k2 + 2·k3 + k4)·(h/6)
/// ```
///
/// `S` is any state with `+` and `·f64`: nalgebra's fixed-size `SVector` and `SMatrix`
/// qualify, so nothing allocates. Local error O(h⁵), global O(h⁴).
///
/// ```
/// use nalgebra::Vector1;
/// use nswrist_model::rk4_step;
/// // ẋ = x from x(0) = 1: one step of 0.1 against e^0.1.
/// let x = rk4_step(Vector1::new(1.0), 0.0, 0.1, |_, x| *x);
/// assert!((x[0] - 0.1f64.exp()).abs() < 1e-7);
/// ```
///
/// Reference: the classical method of Kutta (1901); no equation of the paper.
pub fn rk4_step<S, F>(x: S, t0: f64, h: f64, mut f: F) -> S
where
    S: Copy + Add<Output = S> + Mul<f64, Output = S>,
    F: FnMut(f64, &S) -> S,
{
    rk4_step_staged(x, t0, h, |stage, x| f(stage.time, x))
}

/// [`rk4_step`] with the right-hand side told the stage ([`RkStage`]) as well as its
/// time, for an input tabulated at the stage times. The same arithmetic, so the same
/// bits as [`rk4_step`] on the same times.
///
/// ```
/// use nalgebra::Vector1;
/// use nswrist_model::{rk4_step, rk4_step_staged};
/// // ẋ = −2x: the stage's time is the one rk4_step gives.
/// let plain = rk4_step(Vector1::new(1.0), 0.0, 0.1, |_, x| *x * -2.0);
/// let staged = rk4_step_staged(Vector1::new(1.0), 0.0, 0.1, |_, x| *x * -2.0);
/// assert_eq!(plain, staged);
/// assert!((plain[0] - (-0.2f64).exp()).abs() < 0.2f64.powi(5) / 120.0);
/// ```
pub fn rk4_step_staged<S, F>(x: S, t0: f64, h: f64, mut f: F) -> S
where
    S: Copy + Add<Output = S> + Mul<f64, Output = S>,
    F: FnMut(RkStage, &S) -> S,
{
    let result: Result<S, Infallible> = try_rk4_step_staged(x, t0, h, |s, x| Ok(f(s, x)));
    match result {
        Ok(x) => x,
        Err(never) => match never {},
    }
}

/// [`rk4_step_staged`] with a fallible right-hand side: the first error of a stage is
/// returned and the remaining stages are not evaluated.
///
/// # Errors
/// The error of `f`, unchanged.
///
/// ```
/// use nalgebra::Vector3;
/// use nswrist_geometry::Euler;
/// use nswrist_model::{ChainState, ModelError, try_rk4_step_staged};
/// // Eq. 16 through the chain form, which refuses |β| ≥ π/2 (eq. 17): from β = 1.5 a
/// // 0.1 s step at β̇ = 1 rad/s leaves the chart at its end stage.
/// let rhs = |_, x: &Vector3<f64>| {
///     let z = ChainState::from_euler(&Euler::new(x[0], x[1], x[2]))?;
///     Ok::<_, ModelError>(Vector3::new(0.2, 1.0, z.z2 * 0.2))
/// };
/// let inside = try_rk4_step_staged(Vector3::new(0.0, 0.5, 0.0), 0.0, 0.1, rhs).unwrap();
/// assert!((inside[1] - 0.6).abs() < 1e-15);
/// let refused = try_rk4_step_staged(Vector3::new(0.0, 1.5, 0.0), 0.0, 0.1, rhs);
/// assert!(matches!(refused, Err(ModelError::BetaOutOfChart { field: "beta", .. })));
/// ```
pub fn try_rk4_step_staged<S, F, E>(x: S, t0: f64, h: f64, mut f: F) -> Result<S, E>
where
    S: Copy + Add<Output = S> + Mul<f64, Output = S>,
    F: FnMut(RkStage, &S) -> Result<S, E>,
{
    let half = 0.5 * h;
    let start = RkStage {
        time: t0,
        half_steps: 0,
    };
    let middle = RkStage {
        time: t0 + half,
        half_steps: 1,
    };
    let end = RkStage {
        time: t0 + h,
        half_steps: 2,
    };
    let k1 = f(start, &x)?;
    let k2 = f(middle, &(x + k1 * half))?;
    let k3 = f(middle, &(x + k2 * half))?;
    let k4 = f(end, &(x + k3 * h))?;
    Ok(x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0))
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix2, Vector1, Vector2};

    use super::*;

    /// n steps of `h` from `(t0, x0)`.
    fn integrate<S, F>(mut x: S, t0: f64, h: f64, n: usize, mut f: F) -> S
    where
        S: Copy + Add<Output = S> + Mul<f64, Output = S>,
        F: FnMut(f64, &S) -> S,
    {
        for j in 0..n {
            x = rk4_step(x, t0 + j as f64 * h, h, &mut f);
        }
        x
    }

    /// ẋ = A x with A a rotation generator plus damping: closed form e^{At} x0.
    #[test]
    fn linear_system_matches_closed_form_at_fourth_order() {
        let (a, w) = (-0.3f64, 2.0f64);
        let m = Matrix2::new(a, -w, w, a);
        let x0 = Vector2::new(1.0, 0.5);
        let t_end = 2.0f64;
        let exact = {
            let (s, c) = (w * t_end).sin_cos();
            Matrix2::new(c, -s, s, c) * x0 * (a * t_end).exp()
        };
        let err = |n: usize| (integrate(x0, 0.0, t_end / n as f64, n, |_, x| m * x) - exact).norm();
        let (e1, e2) = (err(50), err(100));
        let order = (e1 / e2).log2();
        assert!(
            (order - 4.0).abs() < 0.1,
            "order {order}, errors {e1:e}, {e2:e}"
        );
        assert!(e2 < 1e-6, "{e2:e}");
    }

    /// ẋ = cos t: stage times matter; x(t) = sin t exactly. Fourth order in h.
    #[test]
    fn time_dependent_rhs_sees_the_stage_times() {
        let err = |n: usize| {
            let h = 3.0 / n as f64;
            (integrate(Vector1::new(0.0), 0.5, h, n, |t, _| Vector1::new(t.cos()))[0]
                - (3.5f64.sin() - 0.5f64.sin()))
            .abs()
        };
        let (e1, e2) = (err(40), err(80));
        assert!(((e1 / e2).log2() - 4.0).abs() < 0.15, "{e1:e} {e2:e}");
    }

    #[test]
    fn stages_are_start_middle_middle_end() {
        let mut seen = [(0.0, 0usize); 4];
        let mut n = 0;
        let _ = rk4_step_staged(Vector1::new(0.0), 1.0, 0.5, |s, _| {
            seen[n] = (s.time, s.half_steps);
            n += 1;
            Vector1::new(0.0)
        });
        assert_eq!(seen, [(1.0, 0), (1.25, 1), (1.25, 1), (1.5, 2)]);
    }

    #[test]
    fn fallible_rhs_stops_at_the_first_error() {
        let mut calls = 0;
        let r: Result<Vector1<f64>, usize> =
            try_rk4_step_staged(Vector1::new(0.0), 0.0, 1.0, |s, _| {
                calls += 1;
                if s.half_steps == 1 {
                    Err(calls)
                } else {
                    Ok(Vector1::new(1.0))
                }
            });
        assert_eq!(r, Err(2));
        assert_eq!(calls, 2);
    }
}

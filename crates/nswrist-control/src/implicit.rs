//! The hierarchical sliding mode with the implicit (backward-Euler) discretization of its
//! sign law: no numerical chattering, the explicit law's O(Ts) accuracy.

use nswrist_geometry::Euler;

use crate::smc::{Hierarchy, Switch, hierarchy_controller};
use crate::{ControlError, SmcParams};

/// The implicit discretization of u2 = −k·sign(s) over one sample: the u2 in
/// −k·Sgn(s_{k+1}) (Sgn the set-valued sign), which is a projection in closed form.
///
/// `surface_beta` is the absolute β on the stage's surface (asin(z2d + z2*) or β_d), `beta`
/// and `cos_beta` the current β and cos β (the law reads them off the chain state,
/// asin z2 and √(1 − z2²)), `k` the stage's gain (1/s), `ts` the sample period (s). The rate v2* = (surface_beta − β)/Ts would land on the surface at the next
/// sample; the result is u2 = clamp(cos β·v2*, −k, k).
///
/// See [`ImplicitSmc`] for the derivation.
#[inline]
pub(crate) fn implicit_u2(surface_beta: f64, beta: f64, cos_beta: f64, k: f64, ts: f64) -> f64 {
    let v2_star = (surface_beta - beta) / ts;
    // min/max rather than clamp: no panic path, and a NaN state gives NaN, which the
    // caller's chart checks have already refused.
    (cos_beta * v2_star).max(-k).min(k)
}

/// The hierarchical sliding mode of the Theorem with each sign term replaced by its
/// implicit (backward-Euler) discretization (Acary & Brogliato 2010; Huber, Acary &
/// Brogliato 2016).
///
/// The stages, their latched transitions (with the restart of
/// [`RESTART_BAND`](crate::RESTART_BAND)), u1, the feasibility test (eq. 24,
/// [`check_single_pass`](crate::check_single_pass)), the workspace bound and `auto` z2*
/// are those of [`HierarchicalSmc`](crate::HierarchicalSmc). Only u2 differs.
///
/// # Derivation
///
/// In every stage u2 drives one sliding variable s = sin β − z_t to zero, where z_t is the
/// absolute sin β the stage aims at: z_t = z2d + z2* in S1–S2 (s = e2 − z2*) and z_t = z2d
/// in S3–S4 (s = e2). The loop holds v2 = u2 / cos β_k over the sample (eq. 17), and under
/// that exact hold (eq. 16) β(t_k + τ) = β_k + v2·τ + ∫ d, so without disturbance the
/// chain form's one-sample map of s is
///
/// ```text
/// s_{k+1} = sin(β_k + v2·Ts) − z_t,      v2 = u2 / cos β_k.
/// ```
///
/// The explicit law u2 = −k·sign(s_k) overshoots the surface by up to k·Ts every sample
/// (the chattering band). The implicit law evaluates the set-valued sign at the *next*
/// sample:
///
/// ```text
/// u2 ∈ −k·Sgn(s_{k+1}),      Sgn(x) = {sign x} for x ≠ 0,  Sgn(0) = [−1, 1].
/// ```
///
/// s_{k+1} is strictly increasing in u2 on the interval where β_{k+1} stays between β_k
/// and asin z_t (inside (−π/2, π/2), since |z_t| ≤ sin c < 1). Let v2* = (asin z_t − β_k)/Ts,
/// the rate that lands exactly on the surface. Then the inclusion has exactly one solution,
///
/// ```text
/// u2 = clamp(cos β_k·v2*, −k, k)
/// ```
///
/// the projection onto [−k, k] of the input that reaches the surface in one sample:
/// - if |cos β_k·v2*| ≤ k, then s_{k+1} = 0 and u2 ∈ −k·[−1, 1];
/// - if cos β_k·v2* > k, then u2 = k gives v2 = k/cos β_k < v2*, so β_{k+1} < asin z_t,
///   s_{k+1} < 0 and −k·Sgn(s_{k+1}) = {k}; the case < −k is symmetric;
/// - any other u2 contradicts the sign of the s_{k+1} it produces (monotonicity).
///
/// No iteration is needed: the one-sample map is inverted in closed form (the surface's
/// arcsine once, latched at the start; per sample β = asin z2 and cos β = √(1 − z2²) of the
/// chain state, in which every law of the crate works, and one division).
///
/// # Properties
/// - |u2| ≤ k, as the explicit law. Without disturbance the surface is reached in finite
///   time at the full gain, then s_{k+1} = 0 exactly (to round-off): β moves
///   monotonically to asin z_t and never passes it, so the Theorem's workspace argument
///   holds as for the explicit law.
/// - Under a disturbance |d| ≤ D < k, s_{k+1} = sin(asin z_t + ∫_{t_k}^{t_{k+1}} d) − z_t
///   ≈ cos β·∫ d, so |s| ≤ D·Ts (to first order): the steady error is O(Ts), as the
///   explicit law's, with the constant D instead of k + D. The next sample's v2* is
///   −(1/Ts)∫ d ≈ −d(t_k − Ts/2): v2 settles to minus the disturbance, half a sample
///   late, with no oscillation. Its variation is the disturbance's own.
/// - "s = 0" counts as reached inside k·Ts or at a sign change, as for the explicit law
///   (the implicit law lands within D·Ts < k·Ts).
/// - On the robot plant the secant rate command ends every sample where the chain
///   model would at the estimate ([`RateCommand`](crate::RateCommand)), so the same map
///   holds there, at the estimate.
///
/// ```
/// use nswrist_control::{Controller, ImplicitSmc, SmcParams};
/// use nswrist_geometry::Euler;
/// let ts = 1e-3;
/// let mut c = ImplicitSmc::new(Euler::ZERO, SmcParams::default(), ts).unwrap();
/// // In S1 near the surface sin β = z2* = 0.2, the step lands on it exactly.
/// let q = Euler::new(1.0, 0.2f64.asin() + 2e-4, 0.1);
/// let u = c.control(0.0, &q).unwrap();
/// let beta_next = q.beta + u.u2 / q.beta.cos() * ts;
/// assert!((beta_next.sin() - 0.2).abs() < 1e-15);
/// ```
///
/// Reference: eqs. 16, 17, 21–24; V. Acary & B. Brogliato, "Implicit Euler numerical
/// scheme and chattering-free implementation of sliding mode systems", Systems & Control
/// Letters 59 (2010); O. Huber, V. Acary & B. Brogliato, "Lyapunov stability and
/// performance analysis of the implicit discrete sliding mode control", IEEE Trans.
/// Automatic Control 61 (2016).
#[derive(Clone, Copy, Debug)]
pub struct ImplicitSmc(Hierarchy);

impl ImplicitSmc {
    /// A controller to the absolute orientation `goal`, run at sample period `ts` (s),
    /// with the gains of the Theorem's law.
    ///
    /// # Errors
    /// As [`HierarchicalSmc::new`](crate::HierarchicalSmc::new).
    ///
    /// ```
    /// use nswrist_control::{ImplicitSmc, SmcParams};
    /// use nswrist_geometry::Euler;
    /// assert!(ImplicitSmc::new(Euler::ZERO, SmcParams::default(), 1e-3).is_ok());
    /// // z2* = 0.9 would need sin β beyond sin c = 0.841 in S2.
    /// let high = SmcParams { z2_star: nswrist_control::Z2Star::Value(0.9), ..SmcParams::default() };
    /// let e = ImplicitSmc::new(Euler::ZERO, high, 1e-3).unwrap_err();
    /// assert_eq!(e.parameter(), Some("z2_star"));
    /// ```
    pub fn new(goal: Euler, params: SmcParams, ts: f64) -> Result<Self, ControlError> {
        let hierarchy = Hierarchy::new(goal, &params, Switch::Implicit { ts }, ts)?;
        Ok(Self(hierarchy))
    }
}

hierarchy_controller!(ImplicitSmc, crate::names::IMPLICIT_SMC, control_z_smooth);

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// β after one held sample without disturbance.
    fn next_beta(beta: f64, u2: f64, ts: f64) -> f64 {
        beta + u2 / beta.cos() * ts
    }

    /// Unsaturated: the step lands on the surface (s_{k+1} = 0 to round-off).
    #[test]
    fn lands_on_the_surface_when_unsaturated() {
        let (k, ts) = (1.0, 1e-3);
        let target = 0.3f64.asin();
        for beta in [target - 5e-4, target + 9e-4, target] {
            let u2 = implicit_u2(target, beta, beta.cos(), k, ts);
            assert!(u2.abs() < k);
            let s_next = next_beta(beta, u2, ts).sin() - 0.3;
            assert!(s_next.abs() < 1e-15, "{beta}: {s_next:e}");
        }
    }

    /// Saturated: the full gain toward the surface, without crossing it.
    #[test]
    fn saturates_at_the_gain_toward_the_surface() {
        let (k, ts) = (1.0, 1e-3);
        let target = 0.2f64.asin();
        let u2 = implicit_u2(target, 0.5, 0.5f64.cos(), k, ts);
        assert_eq!(u2, -k);
        let u2 = implicit_u2(target, -0.5, 0.5f64.cos(), k, ts);
        assert_eq!(u2, k);
        assert!(next_beta(-0.5, u2, ts) < target);
    }

    /// The one-sample map the derivation inverts, checked against the closed form by
    /// a second method: bisection of u2 ↦ s_{k+1} for the u2 with s_{k+1} = 0.
    #[test]
    fn the_projection_agrees_with_bisection_of_the_one_sample_map() {
        let (k, ts) = (2.0, 4e-3);
        let level = -0.35;
        for beta in [-0.36, -0.3574, -0.355, -0.34] {
            let s_next = |u2: f64| next_beta(beta, u2, ts).sin() - level;
            let (mut lo, mut hi) = (-k, k);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if s_next(mid) < 0.0 {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            let by_bisection = 0.5 * (lo + hi);
            let u2 = implicit_u2(level.asin(), beta, beta.cos(), k, ts);
            assert!(
                (u2 - by_bisection).abs() < 1e-12,
                "{beta}: {u2} vs {by_bisection}"
            );
        }
    }

    proptest! {
        #![proptest_config(crate::test_support::fixed_cases(26))]

        /// For every state and gains the projection solves u2 ∈ −k·Sgn(s_{k+1}):
        /// |u2| ≤ k; unsaturated, s_{k+1} = 0; saturated, s_{k+1} keeps the sign of s_k
        /// (no crossing) and u2 = −k·sign(s_k).
        #[test]
        fn solves_the_implicit_inclusion(
            beta in -1.2f64..1.2,
            level in -0.9f64..0.9,
            k in 0.1f64..10.0,
            ts in 1e-4f64..1e-2,
        ) {
            let target = level.asin();
            let u2 = implicit_u2(target, beta, beta.cos(), k, ts);
            prop_assert!(u2.abs() <= k);
            let s = beta.sin() - level;
            let s_next = next_beta(beta, u2, ts).sin() - level;
            if u2.abs() < k {
                prop_assert!(s_next.abs() <= 1e-13, "s_next {:e}", s_next);
            } else {
                prop_assert_eq!(u2, -k * s.signum());
                prop_assert!(s_next * s >= 0.0, "crossed: {} -> {}", s, s_next);
                prop_assert!(s_next.abs() < s.abs());
            }
        }
    }
}

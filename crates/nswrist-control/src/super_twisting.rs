//! The hierarchical sliding mode with the super-twisting algorithm on each stage's sliding
//! variable: a continuous u2, O(Ts²) sampled accuracy in s.

use nswrist_geometry::Euler;
#[cfg(not(feature = "std"))]
use num_traits::Float as _;

use crate::error::sampled;
use crate::smc::{Gains, Hierarchy, Switch, hierarchy_controller, sign};
use crate::{ControlError, SmcParams};

/// Parameters of [`SuperTwistingSmc`]: the gains of [`SmcParams`] and the bounds of the
/// disturbance the super-twisting gains are chosen for.
///
/// In a file the keys are flat, as for [`SmcParams`], plus `disturbance_bound` and
/// `disturbance_rate_bound`. Defaults: the paper's gains and the bounds of its
/// disturbance 0.2·sin(1 rad/s·t): |d| ≤ 0.2 rad/s, |ḋ| ≤ 0.2 rad/s².
///
/// ```
/// use nswrist_control::{SuperTwistingParams, SuperTwistingSmc};
/// use nswrist_geometry::Euler;
/// let p = SuperTwistingParams::default();
/// assert_eq!((p.disturbance_bound, p.disturbance_rate_bound), (0.2, 0.2));
/// // A disturbance as large as the input bound k3 = 1 cannot be rejected.
/// let strong = SuperTwistingParams { disturbance_bound: 1.0, ..p };
/// let e = SuperTwistingSmc::new(Euler::ZERO, strong, 1e-3).unwrap_err();
/// assert_eq!(e.parameter(), Some("disturbance_bound"));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SuperTwistingParams {
    /// The gains of the Theorem's law (flat keys in a file); k3, k4 bound |u2|.
    pub gains: SmcParams,
    /// D: the bound of |d(t)| on β̇, rad/s; positive and below k3 and k4.
    pub disturbance_bound: f64,
    /// Ḋ: the bound of |ḋ(t)|, rad/s² (amplitude × frequency for a sine); not negative.
    pub disturbance_rate_bound: f64,
}

impl Default for SuperTwistingParams {
    fn default() -> Self {
        Self {
            gains: SmcParams::default(),
            disturbance_bound: 0.2,
            disturbance_rate_bound: 0.2,
        }
    }
}

/// The super-twisting gains of one pair of stages (S1–S2 with k3, S3–S4 with k4).
///
/// ```
/// use nswrist_control::TwistingGains;
/// // A wider workspace costs gain: tan c grows towards π/2 (k = 1, D = Ḋ = 0.2).
/// let (narrow, wide) = (TwistingGains::new(1.0, 0.5, 0.2, 0.2), TwistingGains::new(1.0, 1.4, 0.2, 0.2));
/// assert!(wide.lipschitz > 3.0 * narrow.lipschitz);
/// // Either way λ²/κ = 6: the setting λ = √(12L), κ = 2L.
/// for g in [narrow, wide] {
///     assert!((g.lambda * g.lambda / g.kappa - 6.0).abs() < 1e-12);
/// }
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwistingGains {
    /// L, the bound of |d/dt (cos β·d)| while |u2| ≤ k and |β| ≤ c, 1/s².
    pub lipschitz: f64,
    /// λ = √(12·L), the gain of −λ·√|s|·sign(s), 1/s.
    pub lambda: f64,
    /// κ = 2·L, the rate of the integral state w, 1/s².
    pub kappa: f64,
}

impl TwistingGains {
    /// The gains for the input bound `k` (1/s), the workspace bound `c` (rad) and the
    /// disturbance bounds `d_max` (rad/s) and `d_rate_max` (rad/s²):
    /// L = Ḋ + D·(k·tan c + D·sin c), κ = 2L, λ = √(12L).
    ///
    /// ```
    /// use nswrist_control::TwistingGains;
    /// // The paper's law and disturbance: k = 1, c = 1, D = Ḋ = 0.2.
    /// let g = TwistingGains::new(1.0, 1.0, 0.2, 0.2);
    /// assert!((g.lipschitz - 0.545).abs() < 1e-3);
    /// // Levant's sufficient condition κ > L, λ² ≥ 4L(κ + L)/(κ − L), with equality:
    /// let bound = 4.0 * g.lipschitz * (g.kappa + g.lipschitz) / (g.kappa - g.lipschitz);
    /// assert!(g.kappa > g.lipschitz && (g.lambda * g.lambda - bound).abs() < 1e-12);
    /// ```
    pub fn new(k: f64, c: f64, d_max: f64, d_rate_max: f64) -> Self {
        let lipschitz = d_rate_max + d_max * (k * c.tan() + d_max * c.sin());
        Self {
            lipschitz,
            lambda: (12.0 * lipschitz).sqrt(),
            kappa: 2.0 * lipschitz,
        }
    }
}

/// What [`Twist`] needs of the law: the gains of both stage pairs, the sample period and
/// the guard band k·Ts of each.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TwistGains {
    gains: [TwistingGains; 2],
    ts: f64,
    band: [f64; 2],
}

/// The super-twisting state: the integral w, the last applied u2, the side of the surface
/// the stage started on (±1, 0 on it) and the guard's β.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Twist {
    w: f64,
    u2: f64,
    side: f64,
    guard_beta: f64,
}

impl Twist {
    /// At the start of a run in stage pair `pair` (0: S1–S2, 1: S3–S4) with sliding
    /// variable `s` on the surface sin β = `level`: w = 0, no estimate of the disturbance.
    pub(crate) fn start(g: &TwistGains, pair: usize, s: f64, level: f64) -> Self {
        let mut t = Self::default();
        t.enter(g, pair, s, level);
        t.w = 0.0;
        t
    }

    /// The surface changed (S1–S2 → S3): restart w so that u2 is continuous,
    /// w = u2_prev + λ·√|s|·sign(s), with `s` the new stage's sliding variable on
    /// sin β = `level`.
    pub(crate) fn restart(&mut self, g: &TwistGains, pair: usize, s: f64, level: f64) {
        self.enter(g, pair, s, level);
    }

    fn enter(&mut self, g: &TwistGains, pair: usize, s: f64, level: f64) {
        self.w = self.u2 + g.gains[pair].lambda * s.abs().sqrt() * sign(s);
        self.side = sign(s);
        // The guard keeps sin β within k·Ts past the surface, on the side opposite the
        // start: asin(level − side·band), clamped into the arcsine's domain.
        self.guard_beta = (level - self.side * g.band[pair]).clamp(-1.0, 1.0).asin();
    }

    /// One sample: u2 = −λ·√|s|·sign(s) + w, limited to |u2| ≤ `k` and by the guard, then
    /// w ← w − κ·Ts·sign(s) unless the limit holds u2 and the step would push further
    /// into it (conditional integration).
    pub(crate) fn step(
        &mut self,
        g: &TwistGains,
        pair: usize,
        s: f64,
        k: f64,
        beta: f64,
        cos_beta: f64,
    ) -> f64 {
        let TwistingGains { lambda, kappa, .. } = g.gains[pair];
        let raw = -lambda * s.abs().sqrt() * sign(s) + self.w;
        // The guard: the u2 that would put sin β exactly at the guard's level at the next
        // sample (without disturbance) bounds u2 on the side of the crossing.
        let guard = cos_beta * (self.guard_beta - beta) / g.ts;
        let (mut lo, mut hi) = (-k, k);
        if self.side > 0.0 {
            lo = guard.max(-k).min(k);
        } else if self.side < 0.0 {
            hi = guard.min(k).max(-k);
        }
        let u2 = raw.max(lo).min(hi);
        let w_next = self.w - kappa * g.ts * sign(s);
        let deeper = (raw > hi && w_next > self.w) || (raw < lo && w_next < self.w);
        if !deeper {
            self.w = w_next;
        }
        self.u2 = u2;
        u2
    }
}

/// The hierarchical sliding mode of the Theorem with the super-twisting algorithm
/// (Levant 1993) in place of each sign term.
///
/// The stages, their latched transitions (with the restart of
/// [`RESTART_BAND`](crate::RESTART_BAND)), u1, the feasibility test (eq. 24,
/// [`check_single_pass`](crate::check_single_pass)), the workspace bound and `auto` z2*
/// are those of [`HierarchicalSmc`](crate::HierarchicalSmc). Only u2 differs.
///
/// # The law
/// Each stage's sliding variable (s = e2 − z2* in S1–S2, s = e2 in S3–S4) has relative
/// degree one in u2: with z2 = sin β and β̇ = v2 + d, v2 = u2 / cos β (eq. 17),
///
/// ```text
/// ṡ = ż2 = cos β·β̇ = u2 + ρ,      ρ = cos β·d.
/// ```
///
/// The super-twisting algorithm, with w its integral state,
///
/// ```text
/// u2 = −λ·√|s|·sign(s) + w,       ẇ = −κ·sign(s),
/// ```
///
/// gives ṡ = −λ·√|s|·sign(s) + ξ, ξ̇ = −κ·sign(s) + ρ̇ with ξ = w + ρ: a continuous u2
/// whose integral cancels ρ, and finite-time convergence to s = ṡ = 0 whenever
/// |ρ̇| ≤ L, κ > L and λ² ≥ 4L·(κ + L)/(κ − L) (Levant 1993, 1998). With a zero-order
/// hold of period Ts the accuracy is |s| = O(Ts²), |ṡ| = O(Ts) (Levant 1993); this
/// crate steps w by forward Euler, w ← w − κ·Ts·sign(s_k).
///
/// # Gains from the disturbance's bounds
/// ρ̇ = cos β·ḋ − sin β·β̇·d, and with |u2| ≤ k (below), |β| ≤ c and |d| ≤ D,
/// |β̇| ≤ k/cos c + D, so
///
/// ```text
/// |ρ̇| ≤ L = Ḋ + D·(k·tan c + D·sin c),      κ = 2L,  λ = √(12·L)
/// ```
///
/// for each pair of stages with its own k (k3 in S1–S2, k4 in S3–S4; [`TwistingGains`]),
/// which meets the sufficient condition with equality (λ² = 4L·3L/L). The larger λ²/κ
/// (6, against 2 for Levant's often used λ = 1.5√L, κ = 1.1L, whose convergence Seeber &
/// Horn 2017 proved) damps the reaching. Measured on the paper's run (ε = 1e-3, Ts = 4 to
/// 0.25 ms, without the guard below): Levant's setting passes the S1 surface by 1.25e-2
/// in sin β and ends γ at 1.25–1.29e-3, above ε, because S4 starts while e2 still swings
/// and its u1 = −k2·e1 moves e3 by ∫ e2·u1; this setting passes it by 2.3e-3 and ends γ
/// at 0.89–1.0e-3.
///
/// # Input bound, windup, continuity and the workspace
/// - |u2| ≤ k, as the explicit law: the bound on β̇, hence L, needs it, and the reaching
///   outside the super-twisting region is then at least the explicit law's, k − D.
/// - While u2 is held at a limit (the bound or the guard), w is held too: the step of w
///   is skipped when it would push u2 further into the limit (conditional integration),
///   so w never winds up beyond what the unlimited law would use, |w| ≤ k + λ·√|s|.
/// - w starts at 0 (no estimate of ρ yet). When the sliding variable changes (S1–S2 →
///   S3), w restarts at u2_prev + λ·√|s|·sign(s), so u2 is continuous across the change;
///   S1 → S2 and S3 → S4 keep s, w and u2.
/// - The Theorem's workspace argument needs β to move monotonically to the stage's
///   surface. A super-twisting transient may overshoot it, so a guard bounds u2 on the
///   side of the crossing: the predicted sin β at the next sample (without disturbance)
///   stays within k·Ts past the surface on the side away from the stage's start, which is
///   the explicit law's own one-sample overshoot. Then β stays between its start and
///   asin(z_t ± k·Ts) plus the disturbance's integral over a sample, as for the explicit
///   law, and [`check_single_pass`](crate::check_single_pass) keeps its meaning. In the
///   sliding regime (|s| = O(Ts²) ≪ k·Ts) the guard is inactive. Measured: without it the
///   paper's run passes the S1 surface by 2.3e-3 whatever Ts; with it by 2.5e-3, 9.3e-4
///   and 2.3e-4 at Ts = 4, 1 and 0.25 ms (at most (k + D)·Ts, tested); over random
///   starts and disturbances near the bound it acts for a few samples (at most 55) at
///   the first crossing in about one run in four.
///
/// "s = 0" counts as reached inside k·Ts or at a sign change, as for the explicit law.
///
/// ```
/// use nswrist_control::{Controller, SuperTwistingParams, SuperTwistingSmc};
/// use nswrist_geometry::Euler;
/// let mut c = SuperTwistingSmc::new(Euler::ZERO, SuperTwistingParams::default(), 1e-3).unwrap();
/// // The first input: −λ·√|s0| with w = 0, capped at k3 = 1.
/// let u = c.control(0.0, &Euler::new(1.0, 0.5, 0.1)).unwrap();
/// assert_eq!(u.u2, -1.0);
/// // From a start close to the surface sin β = 0.2 the input is continuous: λ·√|s|.
/// let mut c = SuperTwistingSmc::new(Euler::ZERO, SuperTwistingParams::default(), 1e-3).unwrap();
/// let s0: f64 = 1e-4;
/// let u = c.control(0.0, &Euler::new(1.0, (0.2 + s0).asin(), 0.1)).unwrap();
/// let lambda = c.twisting_gains()[0].lambda;
/// assert!((u.u2 + lambda * s0.sqrt()).abs() < 1e-12);
/// ```
///
/// Reference: eqs. 17, 21–24; A. Levant, "Sliding order and sliding accuracy in sliding
/// mode control", Int. J. Control 58 (1993); A. Levant, "Robust exact differentiation
/// via sliding mode technique", Automatica 34 (1998); R. Seeber & M. Horn, "Stability
/// proof for a well-established super-twisting parameter setting", Automatica 84 (2017).
#[derive(Clone, Copy, Debug)]
pub struct SuperTwistingSmc(Hierarchy, [TwistingGains; 2]);

impl SuperTwistingSmc {
    /// A controller to the absolute orientation `goal`, run at sample period `ts` (s).
    ///
    /// # Errors
    /// As [`HierarchicalSmc::new`](crate::HierarchicalSmc::new), and
    /// [`ControlError::InvalidParameter`] for `disturbance_bound` not in (0, min(k3, k4))
    /// or `disturbance_rate_bound` negative or not finite;
    /// [`ControlError::TooFastForSampleTime`] (`disturbance_rate_bound`) when κ·Ts ≥ k for
    /// either pair of stages (the integral would move by the whole input bound in one
    /// sample).
    ///
    /// ```
    /// use nswrist_control::{ControlError, SuperTwistingParams, SuperTwistingSmc};
    /// use nswrist_geometry::Euler;
    /// assert!(SuperTwistingSmc::new(Euler::ZERO, SuperTwistingParams::default(), 1e-3).is_ok());
    /// // |ḋ| ≤ 1000 rad/s² gives κ·Ts = 2.0 > k3 = 1: w would cross the bound in a sample.
    /// let jerky = SuperTwistingParams { disturbance_rate_bound: 1000.0, ..Default::default() };
    /// let e = SuperTwistingSmc::new(Euler::ZERO, jerky, 1e-3).unwrap_err();
    /// assert!(matches!(
    ///     e,
    ///     ControlError::TooFastForSampleTime { parameter: "disturbance_rate_bound", .. }
    /// ));
    /// ```
    pub fn new(goal: Euler, params: SuperTwistingParams, ts: f64) -> Result<Self, ControlError> {
        let p = &params.gains;
        let gains = Gains::new(p)?;
        let ts = gains.check_sampled(ts)?;
        let d = params.disturbance_bound;
        if !(d.is_finite() && d > 0.0 && d < gains.k3.min(gains.k4)) {
            return Err(ControlError::InvalidParameter {
                parameter: "disturbance_bound",
                value: d,
                reason: "must lie in (0, min(k3, k4)): the input bound k must exceed the disturbance",
            });
        }
        let rate = params.disturbance_rate_bound;
        if !(rate.is_finite() && rate >= 0.0) {
            return Err(ControlError::InvalidParameter {
                parameter: "disturbance_rate_bound",
                value: rate,
                reason: "must be finite and not negative",
            });
        }
        let c = gains.c.value();
        let pairs = [
            TwistingGains::new(gains.k3, c, d, rate),
            TwistingGains::new(gains.k4, c, d, rate),
        ];
        for (g, k, product) in [
            (&pairs[0], gains.k3, "kappa*sample_time/k3"),
            (&pairs[1], gains.k4, "kappa*sample_time/k4"),
        ] {
            sampled(
                "disturbance_rate_bound",
                rate,
                g.kappa / k,
                ts,
                product,
                "the super-twisting integral would move by the whole input bound in one sample",
            )?;
        }
        let switch = Switch::SuperTwisting(TwistGains {
            gains: pairs,
            ts,
            band: [gains.k3 * ts, gains.k4 * ts],
        });
        Ok(Self(Hierarchy::new(goal, p, switch, ts)?, pairs))
    }

    /// The super-twisting gains of S1–S2 (with k3) and of S3–S4 (with k4).
    ///
    /// ```
    /// use nswrist_control::{SuperTwistingParams, SuperTwistingSmc, TwistingGains};
    /// use nswrist_geometry::Euler;
    /// let c = SuperTwistingSmc::new(Euler::ZERO, SuperTwistingParams::default(), 1e-3).unwrap();
    /// // The paper's k3 = k4 = 1 and c = 1 with D = Ḋ = 0.2: both pairs alike.
    /// let want = TwistingGains::new(1.0, 1.0, 0.2, 0.2);
    /// assert_eq!(c.twisting_gains(), [want, want]);
    /// assert!(want.kappa * 1e-3 < 1.0); // κ·Ts below k
    /// ```
    pub fn twisting_gains(&self) -> [TwistingGains; 2] {
        self.1
    }
}

hierarchy_controller!(
    SuperTwistingSmc,
    crate::names::SUPER_TWISTING_SMC,
    control_z_smooth
);

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn gains(k: f64) -> TwistGains {
        let g = TwistingGains::new(k, 1.0, 0.2, 0.2);
        TwistGains {
            gains: [g, g],
            ts: 1e-3,
            band: [k * 1e-3; 2],
        }
    }

    /// Gains with exact λ = 2, κ = 1, so that ±λ·√|s| at s = ±0.25 is exactly ±1.
    fn exact_gains() -> TwistGains {
        let g = TwistingGains {
            lipschitz: 0.5,
            lambda: 2.0,
            kappa: 1.0,
        };
        TwistGains {
            gains: [g, g],
            ts: 1e-3,
            band: [1e-3; 2],
        }
    }

    /// A state with w and the guard's side, and β's guard level where `beta` = 0 gives
    /// guard = `guard` (cos β = 1, Ts = 1e-3).
    fn twist(w: f64, side: f64, guard: f64) -> Twist {
        Twist {
            w,
            u2: 0.0,
            side,
            guard_beta: guard * 1e-3,
        }
    }

    /// One step by its formula: u2 = −λ·√|s|·sign(s) + w limited to ±k (and by the guard
    /// on the side the stage started on), w ← w − κ·Ts·sign(s) unless u2 is limited and
    /// that would push it further in; a restart keeps u2 continuous.
    #[test]
    fn one_step_is_its_formula_with_the_guard_and_the_conditional_integration() {
        let g = exact_gains();
        let step = |t: &mut Twist, s: f64, k: f64| t.step(&g, 0, s, k, 0.0, 1.0);
        // Free: u2 = −2·0.5 + 0.3 = −0.7, w ← 0.3 − 1e-3.
        let mut t = twist(0.3, 0.0, 0.0);
        assert_eq!(step(&mut t, 0.25, 1.5), -0.7);
        assert_eq!(t.w, 0.3 - 1e-3);
        // On the surface (side 0) the guard does not bind, above or below the raw u2.
        for guard in [0.9, -0.9] {
            let mut t = twist(0.3, 0.0, guard);
            assert_eq!(step(&mut t, 0.25, 1.5), -0.7, "guard {guard}");
        }
        // Started above: u2 ≥ the guard; below: u2 ≤ it.
        assert_eq!(step(&mut twist(0.3, 1.0, -0.2), 0.25, 1.5), -0.2);
        assert_eq!(step(&mut twist(0.3, -1.0, -0.9), 0.25, 1.5), -0.9);
        // Limited at +k with w rising (s < 0): w is held; with w falling it integrates.
        let mut t = twist(3.0, 0.0, 0.0);
        assert_eq!(step(&mut t, -0.25, 1.5), 1.5);
        assert_eq!(t.w, 3.0);
        let mut t = twist(3.0, 0.0, 0.0);
        assert_eq!(step(&mut t, 0.25, 1.5), 1.5);
        assert_eq!(t.w, 3.0 - 1e-3);
        // Limited at −k with w falling (s > 0): held; rising: integrates.
        let mut t = twist(-3.0, 0.0, 0.0);
        assert_eq!(step(&mut t, 0.25, 1.5), -1.5);
        assert_eq!(t.w, -3.0);
        let mut t = twist(-3.0, 0.0, 0.0);
        assert_eq!(step(&mut t, -0.25, 1.5), -1.5);
        assert_eq!(t.w, -3.0 + 1e-3);
        // Exactly at the limit is not beyond it: w integrates.
        let mut t = twist(0.5, 0.0, 0.0);
        assert_eq!(step(&mut t, -0.25, 1.5), 1.5);
        assert_eq!(t.w, 0.5 + 1e-3);
        let mut t = twist(-0.5, 0.0, 0.0);
        assert_eq!(step(&mut t, 0.25, 1.5), -1.5);
        assert_eq!(t.w, -0.5 - 1e-3);
        // On the surface (s = 0): u2 = w, and w stays.
        let mut t = twist(0.4, 0.0, 0.0);
        assert_eq!(step(&mut t, 0.0, 1.5), 0.4);
        assert_eq!(t.w, 0.4);
        t.restart(&g, 0, 0.0, 0.0);
        assert_eq!(t.w, 0.4);
        // A restart keeps u2: w = u2_prev + λ·√|s|·sign(s), so the next raw u2 is u2_prev.
        let mut t = twist(0.0, 0.0, 0.0);
        step(&mut t, 0.25, 1.5);
        let before = t.u2;
        t.restart(&g, 1, 0.25, 0.0);
        assert_eq!(t.w, before + 1.0);
        let mut free = Twist { side: 0.0, ..t };
        assert_eq!(step(&mut free, 0.25, 1.5), before);
    }

    /// L by hand for the paper: 0.2 + 0.2·(tan 1 + 0.2·sin 1).
    #[test]
    fn lipschitz_bound_by_hand() {
        let g = TwistingGains::new(1.0, 1.0, 0.2, 0.2);
        let want = 0.2 + 0.2 * (1f64.tan() + 0.2 * 1f64.sin());
        assert!((g.lipschitz - want).abs() < 1e-15);
        assert_eq!(g.kappa, 2.0 * want);
        assert!((g.lambda - (12.0 * want).sqrt()).abs() < 1e-15);
    }

    /// The bound L against finite differences of ρ = cos β·d along the fastest motion the
    /// bounds allow: β̇ = k/cos β + d at |β| near c, d = D·sin(ω t) with D·ω = Ḋ.
    #[test]
    fn lipschitz_bound_holds_along_the_fastest_motion() {
        let (k, c, d_max, omega) = (1.0, 1.0, 0.2, 1.0);
        let g = TwistingGains::new(k, c, d_max, d_max * omega);
        let mut worst = 0.0f64;
        let h = 1e-6;
        // Integrate β with the largest |u2| = k toward +c and read |dρ/dt| by central
        // differences; the phase puts |ḋ| and |d| near their peaks at the edge.
        for phase in [0.0, 0.7, 1.5, 2.3, 3.1] {
            let mut beta: f64 = 0.9;
            let mut t = 0.0;
            while beta < c {
                let d = |t: f64| d_max * (omega * t + phase).sin();
                let rho = |t: f64, b: f64| b.cos() * d(t);
                let rate = |t: f64, b: f64| k / b.cos() + d(t);
                let b_ahead = beta + rate(t, beta) * h;
                let b_behind = beta - rate(t, beta) * h;
                let drho = (rho(t + h, b_ahead) - rho(t - h, b_behind)) / (2.0 * h);
                worst = worst.max(drho.abs());
                beta += rate(t, beta) * 1e-4;
                t += 1e-4;
            }
        }
        assert!(worst <= g.lipschitz, "{worst} > {}", g.lipschitz);
        // And it is not loose by more than the peaks' misalignment (a factor below 2).
        assert!(worst > 0.5 * g.lipschitz, "{worst} vs {}", g.lipschitz);
    }

    /// A start below the surface sin β = z2* = 0.2 (s = e2 − z2* = −0.1, not e2 ± z2*):
    /// the guard bounds u2 from above only, far above, so the first input is +λ·√0.1 with
    /// w = 0, below k3 = 1. Taken for a start above the surface, the guard would hold u2
    /// at k3 instead.
    #[test]
    fn a_start_below_the_surface_guards_the_crossing_above() {
        use crate::Controller;
        let mut c =
            SuperTwistingSmc::new(Euler::ZERO, SuperTwistingParams::default(), 1e-3).unwrap();
        let u = c
            .control(0.0, &Euler::new(1.0, 0.1f64.asin(), 0.1))
            .unwrap();
        let lambda = c.twisting_gains()[0].lambda;
        let want = lambda * 0.1f64.sqrt();
        assert!(want < 1.0, "{want}");
        assert!((u.u2 - want).abs() < 1e-12, "{} vs {want}", u.u2);
    }

    /// A restart keeps u2: the input is continuous when the sliding variable changes.
    #[test]
    fn restart_is_continuous() {
        let g = gains(1.0);
        let mut t = Twist::start(&g, 0, 0.3, 0.2);
        let mut u_prev = 0.0;
        for _ in 0..50 {
            u_prev = t.step(&g, 0, 1e-6, 1.0, 0.2, 0.98);
        }
        t.restart(&g, 1, 0.2, 0.0);
        // The first sample of the new stage at the same state gives the same u2.
        let u = t.step(&g, 1, 0.2, 1.0, 0.2f64.asin(), 0.2f64.asin().cos());
        assert!((u - u_prev).abs() < 1e-12, "{u} vs {u_prev}");
    }

    /// Held at the input bound, w does not wind up further; it moves as soon as the step
    /// leads out of the bound.
    #[test]
    fn the_integral_is_held_while_the_bound_holds_u2() {
        let g = gains(1.0);
        // Far above the surface: raw u2 = −λ·√s + w < −k.
        let mut t = Twist::start(&g, 0, 0.5, 0.2);
        let w0 = t.w;
        for _ in 0..100 {
            assert_eq!(t.step(&g, 0, 0.5, 1.0, 0.73, 0.74), -1.0);
        }
        assert_eq!(t.w, w0);
        // Below the surface with w negative, u2 capped at −k and the step (+κ·Ts)
        // unwinds: w moves.
        t.w = -3.0;
        t.side = -1.0;
        t.guard_beta = 1.0;
        let u = t.step(&g, 0, -1e-4, 1.0, 0.2, 0.98);
        assert_eq!(u, -1.0);
        assert!(t.w > -3.0);
    }

    proptest! {
        #![proptest_config(crate::test_support::fixed_cases(26))]

        /// Over random states, integrals and gains: |u2| ≤ k; the guard keeps the
        /// predicted sin β at the next sample within k·Ts past the surface whenever the
        /// bound allows it; w moves by κ·Ts or not at all.
        #[test]
        fn bounded_guarded_and_integrating_by_one_step(
            k in 0.2f64..5.0,
            d_share in 0.05f64..0.95,
            omega in 0.0f64..5.0,
            level in -0.8f64..0.8,
            s0 in -0.5f64..0.5,
            ds in -0.05f64..0.05,
            w in -6.0f64..6.0,
            ts in 1e-4f64..4e-3,
        ) {
            let d_max = d_share * k;
            let tg = TwistingGains::new(k, 1.0, d_max, d_max * omega);
            let g = TwistGains { gains: [tg, tg], ts, band: [k * ts; 2] };
            let mut t = Twist::start(&g, 0, s0, level);
            t.w = w;
            // The state now: s = s0 + ds, inside the chart.
            let z2 = (level + s0 + ds).clamp(-0.95, 0.95);
            let s = z2 - level;
            let beta = z2.asin();
            let u2 = t.step(&g, 0, s, k, beta, beta.cos());
            prop_assert!(u2.abs() <= k);
            let dw = (t.w - w).abs();
            prop_assert!(dw == 0.0 || (dw - tg.kappa * ts).abs() <= 1e-12 * (1.0 + w.abs()));
            let next = (beta + u2 / beta.cos() * ts).sin() - level;
            let band = k * ts;
            let side = sign(s0);
            // Where the bound leaves room for the guard, the crossing stays within k·Ts.
            let guard_target = (level - side * band).clamp(-1.0, 1.0).asin();
            let guard_u2 = beta.cos() * (guard_target - beta) / ts;
            if side != 0.0 && guard_u2.abs() <= k {
                prop_assert!(side * next >= -band * (1.0 + 1e-9) - 1e-15, "next {next}");
            }
        }
    }
}

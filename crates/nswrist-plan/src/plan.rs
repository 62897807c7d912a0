//! A planned motion and its closed-form evaluation.

use nswrist_geometry::Euler;
use nswrist_model::{ChainInput, ChainState, EulerInput};
use serde::Serialize;

use crate::PlanLimits;

/// The most sweeps (monotone runs of α) one plan holds; a [`Plan`] stores them inline so
/// it is `Copy` and evaluating it never allocates.
pub const MAX_SWEEPS: usize = 8;

/// The quintic time scaling σ(τ) = 10τ³ − 15τ⁴ + 6τ⁵ and its first three derivatives.
///
/// σ(0) = 0, σ(1) = 1, and σ', σ'' vanish at both ends: a sweep starts and ends at rest
/// with zero acceleration, so sweeps join with continuous velocities and accelerations.
/// max σ' = σ'(½) = 15/8.
pub(crate) fn quintic(tau: f64) -> [f64; 4] {
    let t = tau;
    let t2 = t * t;
    let t3 = t2 * t;
    [
        t3 * (10.0 + t * (-15.0 + 6.0 * t)),
        30.0 * t2 * (1.0 - t) * (1.0 - t),
        60.0 * t * (1.0 + t * (-3.0 + 2.0 * t)),
        60.0 + t * (-360.0 + 360.0 * t),
    ]
}

/// The peak of σ', 15/8.
pub(crate) const QUINTIC_PEAK_RATE: f64 = 1.875;

/// One monotone sweep of α from `alpha0` to `alpha0 + delta`, during which
/// γ = g(x), x = (α − alpha0)/delta ∈ [0, 1], with g a cubic, so that
/// sin β = dγ/dα = g'(x)/delta.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Sweep {
    /// Start time of the sweep, s.
    pub t0: f64,
    /// Duration of the sweep, s.
    pub duration: f64,
    /// α at the start of the sweep, rad.
    pub alpha0: f64,
    /// The change of α over the sweep, rad (never zero).
    pub delta: f64,
    /// g(x) = c0 + c1·x + c2·x² + c3·x³, rad.
    pub coeffs: [f64; 4],
}

impl Sweep {
    /// The cubic Hermite sweep from (α0, z2_0, γ0) to (α0 + Δ, z2_1, γ1):
    /// g(0) = γ0, g(1) = γ1, g'(0) = Δ·z2_0, g'(1) = Δ·z2_1.
    pub(crate) fn hermite(alpha0: f64, delta: f64, from: (f64, f64), to: (f64, f64)) -> Self {
        let (p0, s0) = from;
        let (p1, s1) = to;
        let (m0, m1) = (delta * s0, delta * s1);
        Self {
            t0: 0.0,
            duration: 1.0,
            alpha0,
            delta,
            coeffs: [
                p0,
                m0,
                3.0 * (p1 - p0) - 2.0 * m0 - m1,
                2.0 * (p0 - p1) + m0 + m1,
            ],
        }
    }

    /// g, g', g'', g''' at x.
    fn g(&self, x: f64) -> [f64; 4] {
        let [c0, c1, c2, c3] = self.coeffs;
        [
            c0 + x * (c1 + x * (c2 + x * c3)),
            c1 + x * (2.0 * c2 + x * 3.0 * c3),
            2.0 * c2 + 6.0 * c3 * x,
            6.0 * c3,
        ]
    }

    /// sin β along the sweep as a function of x: g'(x)/Δ, a quadratic.
    pub(crate) fn z2_at(&self, x: f64) -> f64 {
        self.g(x)[1] / self.delta
    }

    /// max |sin β| over the sweep, in closed form (a quadratic on [0, 1]).
    pub(crate) fn peak_z2(&self) -> f64 {
        let [_, _, c2, c3] = self.coeffs;
        let mut peak = self.z2_at(0.0).abs().max(self.z2_at(1.0).abs());
        if c3 != 0.0 {
            let x = -c2 / (3.0 * c3);
            if x > 0.0 && x < 1.0 {
                peak = peak.max(self.z2_at(x).abs());
            }
        }
        peak
    }

    /// |v2|·(duration) at normalised time τ: |g''(σ)·σ'| / (|Δ|·cos β), the rate of β of the
    /// sweep run in unit time.
    pub(crate) fn unit_v2(&self, tau: f64) -> f64 {
        let [x, xd, _, _] = quintic(tau);
        let [_, g1, g2, _] = self.g(x);
        let z2 = g1 / self.delta;
        let cb = (1.0 - z2 * z2).max(0.0).sqrt();
        (g2 * xd / self.delta).abs() / cb
    }

    /// The peak of [`Self::unit_v2`] over τ ∈ [0, 1]: a grid of `n` points refined by
    /// golden-section search around the largest.
    pub(crate) fn peak_unit_v2(&self, n: usize) -> f64 {
        let n = n.max(4);
        let (mut best, mut arg) = (0.0f64, 0usize);
        for i in 0..=n {
            let v = self.unit_v2(i as f64 / n as f64);
            if v > best {
                best = v;
                arg = i;
            }
        }
        let h = 1.0 / n as f64;
        let (mut a, mut b) = (
            (arg as f64 - 1.0).max(0.0) * h,
            (arg as f64 + 1.0).min(n as f64) * h,
        );
        let phi = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..40 {
            let (x1, x2) = (b - phi * (b - a), a + phi * (b - a));
            if self.unit_v2(x1) >= self.unit_v2(x2) {
                b = x2;
            } else {
                a = x1;
            }
        }
        best.max(self.unit_v2(0.5 * (a + b)))
    }

    /// The shortest duration of this sweep under the limits, s: the peaks of a unit-time
    /// sweep divided by the limits (every rate scales like 1/duration).
    pub(crate) fn shortest(&self, limits: &PlanLimits, n: usize) -> f64 {
        let v1 = self.delta.abs() * QUINTIC_PEAK_RATE / limits.v1_max;
        let v2 = self.peak_unit_v2(n) / limits.v2_max;
        v1.max(v2)
    }

    /// The reference at local normalised time τ ∈ [0, 1].
    fn at(&self, tau: f64) -> (ChainState, ChainInput, ChainInput) {
        let [x, s1, s2, _] = quintic(tau);
        let xd = s1 / self.duration;
        let xdd = s2 / (self.duration * self.duration);
        let [g0, g1, g2, g3] = self.g(x);
        let d = self.delta;
        let z = ChainState::new(self.alpha0 + d * x, g1 / d, g0);
        let u = ChainInput::new(d * xd, g2 * xd / d);
        let u_dot = ChainInput::new(d * xdd, (g3 * xd * xd + g2 * xdd) / d);
        (z, u, u_dot)
    }
}

/// The reference at one instant: state, inputs and their rates, in both coordinates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Reference {
    /// The time, s.
    pub t: f64,
    /// z_r = (α, sin β, γ).
    pub z: ChainState,
    /// u_r: u1 in rad/s, u2 in 1/s. Obeys ż = (u1, u2, z2·u1) (eq. 18).
    pub u: ChainInput,
    /// u̇_r: rad/s², 1/s².
    pub u_dot: ChainInput,
    /// (α, β, γ), rad.
    pub euler: Euler,
    /// v_r = (α̇, β̇), rad/s.
    pub v: EulerInput,
    /// v̇_r, rad/s².
    pub v_dot: EulerInput,
}

impl Reference {
    fn new(t: f64, z: ChainState, u: ChainInput, u_dot: ChainInput) -> Self {
        // |z2| ≤ sin c < 1 on every plan, so cos β > 0.
        let cb = (1.0 - z.z2 * z.z2).max(f64::MIN_POSITIVE).sqrt();
        let beta = z.z2.asin();
        let v2 = u.u2 / cb;
        Self {
            t,
            z,
            u,
            u_dot,
            euler: Euler::new(z.z1, beta, z.z3),
            v: EulerInput::new(u.u1, v2),
            // d/dt (u2 / cos β) = u̇2 / cos β + v2²·tan β.
            v_dot: EulerInput::new(u_dot.u1, u_dot.u2 / cb + v2 * v2 * z.z2 / cb),
        }
    }

    fn at_rest(t: f64, z: ChainState) -> Self {
        Self::new(t, z, ChainInput::ZERO, ChainInput::ZERO)
    }
}

/// The largest values along a plan (sampled densely at construction).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PlanPeaks {
    /// max |α|, rad.
    pub alpha: f64,
    /// max |β|, rad.
    pub beta: f64,
    /// max |v1|, rad/s.
    pub v1: f64,
    /// max |v2|, rad/s.
    pub v2: f64,
}

/// A feasible rest-to-rest reference from a start to a goal orientation.
///
/// Built by [`Planner::plan`](crate::Planner::plan); evaluated in closed form by
/// [`Plan::sample`] (no allocation, no search beyond the ≤ [`MAX_SWEEPS`] sweeps).
/// Before t = 0 it rests at the start, after t = [`Plan::duration`] at the goal.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Plan {
    pub(crate) start: ChainState,
    pub(crate) goal: ChainState,
    pub(crate) duration: f64,
    pub(crate) shortest: f64,
    pub(crate) limits: PlanLimits,
    pub(crate) sweeps: [Sweep; MAX_SWEEPS],
    pub(crate) count: usize,
    pub(crate) peaks: PlanPeaks,
}

impl Plan {
    /// The planned duration T, s.
    pub const fn duration(&self) -> f64 {
        self.duration
    }

    /// The shortest duration of this path under the limits, s (≤ [`Self::duration`]).
    pub const fn shortest_duration(&self) -> f64 {
        self.shortest
    }

    /// The limits the plan respects.
    pub const fn limits(&self) -> &PlanLimits {
        &self.limits
    }

    /// The sweeps of α, in time order (empty when start = goal).
    pub fn sweeps(&self) -> &[Sweep] {
        &self.sweeps[..self.count]
    }

    /// The start in chain coordinates.
    pub const fn start(&self) -> ChainState {
        self.start
    }

    /// The goal in chain coordinates.
    pub const fn goal(&self) -> ChainState {
        self.goal
    }

    /// The largest |α|, |β|, |v1|, |v2| along the plan.
    pub const fn peaks(&self) -> &PlanPeaks {
        &self.peaks
    }

    /// The reference at time `t` (s); at rest at the start for t ≤ 0 and at the goal for
    /// t ≥ T. Closed form: O([`MAX_SWEEPS`]), no allocation.
    pub fn sample(&self, t: f64) -> Reference {
        if self.count == 0 || t.is_nan() || t <= 0.0 {
            return Reference::at_rest(t, self.start);
        }
        if t >= self.duration {
            return Reference::at_rest(t, self.goal);
        }
        let sweeps = self.sweeps();
        let k = sweeps.iter().rposition(|s| s.t0 <= t).unwrap_or_default();
        let s = &sweeps[k];
        let tau = ((t - s.t0) / s.duration).clamp(0.0, 1.0);
        let (z, u, u_dot) = s.at(tau);
        Reference::new(t, z, u, u_dot)
    }

    /// Dense-sampled peaks of a time-scaled plan (`n` points per sweep).
    pub(crate) fn measure(&mut self, n: usize) {
        let mut p = PlanPeaks {
            alpha: self.start.z1.abs().max(self.goal.z1.abs()),
            beta: self.start.z2.asin().abs().max(self.goal.z2.asin().abs()),
            v1: 0.0,
            v2: 0.0,
        };
        for s in self.sweeps() {
            p.alpha = p.alpha.max(s.alpha0.abs()).max((s.alpha0 + s.delta).abs());
            p.beta = p.beta.max(s.peak_z2().asin());
            p.v1 = p.v1.max(s.delta.abs() * QUINTIC_PEAK_RATE / s.duration);
            p.v2 = p.v2.max(s.peak_unit_v2(n) / s.duration);
        }
        self.peaks = p;
    }
}

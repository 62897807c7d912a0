//! One sweep of α: the path γ = g(α) and its time scaling, evaluated in closed form.

use nswrist_model::{ChainInput, ChainState, GaussLegendre, golden_section};
use serde::Serialize;

use crate::PlanLimits;
use crate::plan::Reference;

/// Coefficients of the path polynomial g of a [`Sweep`] (degree ≤ 11).
pub const PATH_LEN: usize = 12;
/// Coefficients of the speed polynomial P of a [`Sweep`] (degree ≤ 8).
pub const SPEED_LEN: usize = 9;

/// ∫ₐᵇ f by the `points`-point Gauss–Legendre rule of [`GaussLegendre`]: exact for
/// polynomials of degree ≤ 2·points − 1 (`points` ≤ 16).
fn gauss_legendre(points: usize, a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
    GaussLegendre::new(points).map_or(f64::NAN, |rule| rule.integrate(a, b, f))
}

/// ∫ₐᵇ f by the 4-point Gauss–Legendre rule: exact for polynomials of degree ≤ 7.
pub(crate) fn gauss4(a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
    gauss_legendre(4, a, b, f)
}

/// ∫ₐᵇ f by the 8-point Gauss–Legendre rule: exact for polynomials of degree ≤ 15.
pub(crate) fn gauss(a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
    gauss_legendre(8, a, b, f)
}

/// A polynomial (monomial coefficients, lowest first) and its first three derivatives at x.
pub(crate) fn poly<const N: usize>(c: &[f64; N], x: f64) -> [f64; 4] {
    let (mut p, mut d1, mut d2, mut d3) = (0.0, 0.0, 0.0, 0.0);
    // Skip the zero leading coefficients (a cubic path stored in 12 slots).
    let len = c.iter().rposition(|&ck| ck != 0.0).map_or(0, |k| k + 1);
    for &ck in c[..len].iter().rev() {
        d3 = d3 * x + d2;
        d2 = d2 * x + d1;
        d1 = d1 * x + p;
        p = p * x + ck;
    }
    // d2, d3 hold p''/2 and p'''/6.
    [p, d1, 2.0 * d2, 6.0 * d3]
}

/// The ramp ψ(s) = s²(2 − s)² and ψ'(s): ψ(0) = ψ'(0) = 0, ψ(1) = 1, ψ'(1) = 0.
pub(crate) fn psi(s: f64) -> [f64; 2] {
    let q = 2.0 - s;
    [s * s * q * q, 4.0 * s * q * (1.0 - s)]
}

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
/// The peak of |σ''|, 10/√3 (at τ = ½ ∓ √3/6).
pub(crate) const QUINTIC_PEAK_ACCEL: f64 = 5.773_502_691_896_258;

/// One sweep of α from `alpha0` towards `alpha0 + delta`, during which
/// α = α0 + Δ·x and γ = g(x), so that sin β = dγ/dα = g'(x)/Δ and γ̇ = sin β·α̇ holds
/// identically, whatever the time scaling x(τ) (eq. 16).
///
/// The time scaling, with τ = (t − t0)/duration ∈ [0, 1]:
/// ```text
/// dx/dτ = W(τ)·P(τ),   x(0) = 0,   x(1) = ∫₀¹ W·P dτ = 1,
/// W(τ) = ψ(τ/r) on [0, r),  1 on [r, 1 − r],  ψ((1 − τ)/r) on (1 − r, 1],
/// ψ(s) = s²(2 − s)².
/// ```
/// W and W' vanish at both ends, so the sweep starts and ends at rest with zero
/// acceleration. With r = ½ and P ≡ 15/8 this is the quintic σ(τ) of the feasible planner
/// (ψ(2τ) = 16τ²(1 − τ)² on [0, ½]).
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_plan::{PlanLimits, Planner};
/// # let planner = Planner::new(PlanLimits::default()).unwrap();
/// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
/// let s = plan.sweeps()[0];
/// // The cubic Hermite g of the feasible plan: g(0) = γ_start, g(1) = γ_goal and
/// // g'(0)/Δ = sin β_start (eq. 16: dγ/dα = sin β).
/// assert!((s.coeffs[0] - 0.1).abs() < 1e-15 && s.coeffs.iter().sum::<f64>().abs() < 1e-15);
/// assert!((s.coeffs[1] / s.delta - 0.5f64.sin()).abs() < 1e-15);
/// // The quintic time scaling: r = ½ and P ≡ 15/8.
/// assert_eq!((s.ramp, s.speed[0]), (0.5, 1.875));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Sweep {
    /// Start time of the sweep, s.
    pub t0: f64,
    /// Duration of the sweep, s.
    pub duration: f64,
    /// α at the start of the sweep, rad.
    pub alpha0: f64,
    /// The change of α over the sweep, rad (never zero).
    pub delta: f64,
    /// g(x) = Σ cₖ·xᵏ, rad.
    pub coeffs: [f64; PATH_LEN],
    /// The ramp width r ∈ (0, ½] of the window W, as a fraction of the sweep.
    pub ramp: f64,
    /// P(τ) = Σ pₖ·τᵏ, normalised so that ∫₀¹ W·P dτ = 1.
    pub speed: [f64; SPEED_LEN],
}

impl Default for Sweep {
    fn default() -> Self {
        let mut speed = [0.0; SPEED_LEN];
        speed[0] = QUINTIC_PEAK_RATE;
        Self {
            t0: 0.0,
            duration: 1.0,
            alpha0: 0.0,
            delta: 1.0,
            coeffs: [0.0; PATH_LEN],
            ramp: 0.5,
            speed,
        }
    }
}

impl Sweep {
    /// The cubic Hermite sweep from (α0, z2_0, γ0) to (α0 + Δ, z2_1, γ1) with the quintic
    /// time scaling: g(0) = γ0, g(1) = γ1, g'(0) = Δ·z2_0, g'(1) = Δ·z2_1.
    pub(crate) fn hermite(alpha0: f64, delta: f64, from: (f64, f64), to: (f64, f64)) -> Self {
        let (p0, s0) = from;
        let (p1, s1) = to;
        let (m0, m1) = (delta * s0, delta * s1);
        let mut coeffs = [0.0; PATH_LEN];
        coeffs[..4].copy_from_slice(&[
            p0,
            m0,
            3.0 * (p1 - p0) - 2.0 * m0 - m1,
            2.0 * (p0 - p1) + m0 + m1,
        ]);
        Self {
            alpha0,
            delta,
            coeffs,
            ..Self::default()
        }
    }

    /// g, g', g'', g''' at x.
    pub(crate) fn g(&self, x: f64) -> [f64; 4] {
        poly(&self.coeffs, x)
    }

    /// sin β along the sweep as a function of x: g'(x)/Δ.
    pub(crate) fn z2_at(&self, x: f64) -> f64 {
        self.g(x)[1] / self.delta
    }

    /// The window W(τ) and W'(τ).
    fn window(&self, tau: f64) -> [f64; 2] {
        let r = self.ramp;
        if tau < r {
            let [w, dw] = psi(tau / r);
            [w, dw / r]
        } else if tau > 1.0 - r {
            let [w, dw] = psi((1.0 - tau) / r);
            [w, -dw / r]
        } else {
            [1.0, 0.0]
        }
    }

    /// dx/dτ = W·P (before any normalisation).
    fn raw_rate(&self, tau: f64) -> f64 {
        self.window(tau)[0] * poly(&self.speed, tau)[0]
    }

    /// ∫ₐᵇ W·P dτ within one piece of W, exact to rounding: W·P is a polynomial of degree
    /// 4 + deg P there, so the 4-point rule serves deg P ≤ 3 and the 8-point one the rest.
    fn rate_between(&self, a: f64, b: f64) -> f64 {
        let f = |t: f64| self.raw_rate(t);
        if self.speed[4..].iter().all(|&p| p == 0.0) {
            gauss4(a, b, f)
        } else {
            gauss(a, b, f)
        }
    }

    /// ∫₀¹ W·P dτ, exact to rounding.
    pub(crate) fn rate_integral(&self) -> f64 {
        let r = self.ramp;
        self.rate_between(0.0, r) + self.rate_between(r, 1.0 - r) + self.rate_between(1.0 - r, 1.0)
    }

    /// x(r) = ∫₀ʳ W·P dτ, where the middle piece of W starts: computed once by the loops
    /// that sample a sweep many times ([`Self::unit_peaks`], [`Self::unit_energy`]) and
    /// handed to [`Self::scaling_with`], which then gives the bits of [`Self::scaling`].
    fn head(&self) -> f64 {
        self.rate_between(0.0, self.ramp)
    }

    /// x(τ), dx/dτ, d²x/dτ², in closed form (exact quadrature of the polynomial pieces).
    pub(crate) fn scaling(&self, tau: f64) -> [f64; 3] {
        let r = self.ramp;
        let head = if tau > r && tau <= 1.0 - r {
            self.head()
        } else {
            0.0
        };
        self.scaling_with(tau, head)
    }

    /// [`Self::scaling`] given `head` = [`Self::head`] (read only on the middle piece).
    fn scaling_with(&self, tau: f64, head: f64) -> [f64; 3] {
        let r = self.ramp;
        let x = if tau <= r {
            self.rate_between(0.0, tau)
        } else if tau <= 1.0 - r {
            head + self.rate_between(r, tau)
        } else {
            1.0 - self.rate_between(tau, 1.0)
        };
        let [w, dw] = self.window(tau);
        let [p, dp, _, _] = poly(&self.speed, tau);
        [x, w * p, dw * p + w * dp]
    }

    /// The reference at local normalised time τ ∈ [0, 1].
    pub(crate) fn at(&self, tau: f64) -> (ChainState, ChainInput, ChainInput) {
        self.at_scaled(self.scaling(tau))
    }

    /// [`Self::at`] given `head` = [`Self::head`].
    fn at_with(&self, tau: f64, head: f64) -> (ChainState, ChainInput, ChainInput) {
        self.at_scaled(self.scaling_with(tau, head))
    }

    /// The reference from the time scaling [x, dx/dτ, d²x/dτ²] at some τ.
    fn at_scaled(&self, [x, s1, s2]: [f64; 3]) -> (ChainState, ChainInput, ChainInput) {
        let xd = s1 / self.duration;
        let xdd = s2 / (self.duration * self.duration);
        let [g0, g1, g2, g3] = self.g(x);
        let d = self.delta;
        let z = ChainState::new(self.alpha0 + d * x, g1 / d, g0);
        let u = ChainInput::new(d * xd, g2 * xd / d);
        let u_dot = ChainInput::new(d * xdd, (g3 * xd * xd + g2 * xdd) / d);
        (z, u, u_dot)
    }

    /// The reference of this sweep run in unit time, at τ.
    pub(crate) fn unit(&self, tau: f64) -> Reference {
        let unit = Self {
            duration: 1.0,
            ..*self
        };
        let (z, u, u_dot) = unit.at(tau);
        Reference::new(tau, z, u, u_dot)
    }

    /// [`Self::unit`] given `head` = [`Self::head`].
    fn unit_with(&self, tau: f64, head: f64) -> Reference {
        let unit = Self {
            duration: 1.0,
            ..*self
        };
        let (z, u, u_dot) = unit.at_with(tau, head);
        Reference::new(tau, z, u, u_dot)
    }

    /// ∫₀¹ (v1² + v2²) dτ of the sweep run in unit time; the energy at duration T is this
    /// over T. Composite 8-point Gauss–Legendre on each smooth piece of W.
    pub(crate) fn unit_energy(&self, panels: usize) -> f64 {
        let r = self.ramp;
        let head = self.head();
        let f = |t: f64| {
            let v = self.unit_with(t, head).v;
            v.v1 * v.v1 + v.v2 * v.v2
        };
        let mut sum = 0.0;
        for (a, b) in [(0.0, r), (r, 1.0 - r), (1.0 - r, 1.0)] {
            if b <= a {
                continue;
            }
            let h = (b - a) / panels as f64;
            for i in 0..panels {
                let lo = a + h * i as f64;
                sum += gauss(lo, lo + h, f);
            }
        }
        sum
    }

    /// max |sin β| over x ∈ [0, 1] of a cubic (feasible) sweep, in closed form.
    pub(crate) fn peak_z2(&self) -> f64 {
        let [_, _, c2, c3, ..] = self.coeffs;
        let mut peak = self.z2_at(0.0).abs().max(self.z2_at(1.0).abs());
        if c3 != 0.0 {
            let x = -c2 / (3.0 * c3);
            if x > 0.0 && x < 1.0 {
                peak = peak.max(self.z2_at(x).abs());
            }
        }
        peak
    }

    /// |v2|·(duration) at normalised time τ of a quintic (feasible) sweep:
    /// |g''(σ)·σ'| / (|Δ|·cos β).
    pub(crate) fn unit_v2(&self, tau: f64) -> f64 {
        let [x, xd, _, _] = quintic(tau);
        let [_, g1, g2, _] = self.g(x);
        let z2 = g1 / self.delta;
        let cb = (1.0 - z2 * z2).max(0.0).sqrt();
        (g2 * xd / self.delta).abs() / cb
    }

    /// |v̇2|·(duration)² at normalised time τ of a quintic (feasible) sweep:
    /// v̇2 = u̇2/cos β + v2²·tan β with u2 = g''·σ'/Δ, u̇2 = (g'''·σ'² + g''·σ'')/Δ.
    pub(crate) fn unit_a2(&self, tau: f64) -> f64 {
        let [x, xd, xdd, _] = quintic(tau);
        let [_, g1, g2, g3] = self.g(x);
        let d = self.delta;
        let z2 = g1 / d;
        let cb = (1.0 - z2 * z2).max(0.0).sqrt();
        let u2 = g2 * xd / d;
        let u2_dot = (g3 * xd * xd + g2 * xdd) / d;
        let v2 = u2 / cb;
        (u2_dot / cb + v2 * v2 * z2 / cb).abs()
    }

    /// The shortest duration of a feasible (cubic, quintic) sweep under the limits, s: the
    /// peaks of a unit-time sweep over the limits (rates scale like 1/duration,
    /// accelerations like 1/duration²).
    pub(crate) fn shortest(&self, limits: &PlanLimits, n: usize) -> f64 {
        let v1 = self.delta.abs() * QUINTIC_PEAK_RATE / limits.v1_max;
        let v2 = peak_of(n, 0.0, 1.0, |t| self.unit_v2(t)) / limits.v2_max;
        let a1 = (self.delta.abs() * QUINTIC_PEAK_ACCEL / limits.a1_max).sqrt();
        let a2 = peak_of(n, 0.0, 1.0, |t| self.unit_a2(t)) / limits.a2_max;
        v1.max(v2).max(a1).max(a2.sqrt())
    }

    /// The peaks of the sweep run in unit time (|α|, |β|, |v1|, |v2|, |v̇1|, |v̇2|), by a grid
    /// of `n` intervals on each piece of W, refined by golden section around every grid
    /// local maximum that may be the largest ([`Peaks`], `precise`) or by the vertex of the
    /// parabola through the three samples around the largest sample (cheap, for the
    /// search). NaN when any sample is NaN.
    pub(crate) fn unit_peaks(&self, n: usize, precise: bool) -> [f64; 6] {
        let n = n.max(4);
        let quantities = |q: &Reference| {
            [
                q.euler.alpha.abs(),
                q.euler.beta.abs(),
                q.v.v1.abs(),
                q.v.v2.abs(),
                q.v_dot.v1.abs(),
                q.v_dot.v2.abs(),
            ]
        };
        let r = self.ramp;
        let head = self.head();
        let mut out = [0.0f64; 6];
        for (a, b) in [(0.0, r), (r, 1.0 - r), (1.0 - r, 1.0)] {
            if b <= a {
                continue;
            }
            let h = (b - a) / n as f64;
            // (the largest sample, its index, the samples either side).
            let mut best = [(f64::NEG_INFINITY, 0usize, f64::NAN, f64::NAN); 6];
            let mut prev = [f64::NAN; 6];
            let mut just_set = [false; 6];
            let mut peaks = [Peaks::default(); 6];
            for i in 0..=n {
                let q = quantities(&self.unit_with(a + h * i as f64, head));
                for k in 0..6 {
                    if q[k].is_nan() {
                        return [f64::NAN; 6];
                    }
                    if just_set[k] {
                        best[k].3 = q[k];
                        just_set[k] = false;
                    }
                    if q[k] > best[k].0 {
                        best[k] = (q[k], i, prev[k], f64::NAN);
                        just_set[k] = true;
                    }
                    if precise {
                        peaks[k].push(i, q[k], i == n);
                    }
                    prev[k] = q[k];
                }
            }
            for k in 0..6 {
                let (v, _, left, right) = best[k];
                let peak = if precise {
                    peaks[k].refine(a, h, n, |t| quantities(&self.unit_with(t, head))[k])
                } else if left.is_finite() && right.is_finite() {
                    // The vertex of the parabola through (−1, left), (0, v), (1, right).
                    let curv = left - 2.0 * v + right;
                    if curv < 0.0 {
                        v - 0.125 * (right - left) * (right - left) / curv
                    } else {
                        v
                    }
                } else {
                    v
                };
                out[k] = out[k].max(peak);
            }
        }
        out
    }
}

/// The local maxima of a grid sampling (f(a + i·h), i = 0..=n) that may hold the largest
/// value of f, for golden-section refinement ([`Peaks::refine`]).
///
/// A smooth f peaks between two samples by at most h²·|f''|/8 above the larger of them,
/// and that peak lies within one interval of a grid local maximum (a sample not below
/// either neighbour). So the largest value of f is found by refining every grid local
/// maximum within that excess of the largest sample: refining the largest sample alone
/// misses a second peak that the grid happens to sample lower (the `planning` failure at
/// seed 2026: a limit exceeded by 4.2e-8 between samples). The window [`PEAK_WINDOW`] is
/// far wider than the excess at the planner's 2048 samples per piece, and the
/// [`PEAK_CANDIDATES`] largest local maxima inside it are refined.
#[derive(Clone, Copy, Debug)]
struct Peaks {
    /// The largest grid local maxima (value, index), unordered.
    found: [(f64, usize); PEAK_CANDIDATES],
    len: usize,
    /// The last two samples, oldest first.
    last: [f64; 2],
    best: f64,
}

/// Grid local maxima refined per quantity and piece (at most).
const PEAK_CANDIDATES: usize = 4;

/// The relative distance below the largest sample within which a grid local maximum is
/// refined: 1e-3, against an excess between samples of h²·|f''|/(8·f) ≈ 3e-8·|f''|/f at
/// 2048 samples.
const PEAK_WINDOW: f64 = 1e-3;

impl Default for Peaks {
    fn default() -> Self {
        Self {
            found: [(f64::NEG_INFINITY, 0); PEAK_CANDIDATES],
            len: 0,
            last: [f64::NEG_INFINITY; 2],
            best: f64::NEG_INFINITY,
        }
    }
}

impl Peaks {
    /// Sample `i` (the last one when `end`) has value `v`.
    fn push(&mut self, i: usize, v: f64, end: bool) {
        let [before, prev] = self.last;
        self.best = self.best.max(v);
        // The previous sample is a local maximum when not below either neighbour.
        if i > 0 && prev >= before && prev >= v {
            self.keep(prev, i - 1);
        }
        if end && v >= prev {
            self.keep(v, i);
        }
        self.last = [prev, v];
    }

    /// Keep (v, i) if it is among the largest local maxima so far.
    fn keep(&mut self, v: f64, i: usize) {
        if self.len < PEAK_CANDIDATES {
            self.found[self.len] = (v, i);
            self.len += 1;
            return;
        }
        let (k, smallest) =
            self.found
                .iter()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |(k, m), (j, &(x, _))| {
                        if x < m { (j, x) } else { (k, m) }
                    },
                );
        if v > smallest {
            self.found[k] = (v, i);
        }
    }

    /// The largest value of f: the largest sample, or the golden-section maximum around a
    /// candidate within [`PEAK_WINDOW`] of it, whichever is larger.
    fn refine(&self, a: f64, h: f64, n: usize, f: impl Fn(f64) -> f64) -> f64 {
        let mut peak = self.best;
        for &(v, i) in &self.found[..self.len] {
            if v < self.best * (1.0 - PEAK_WINDOW) {
                continue;
            }
            let lo = a + (i as f64 - 1.0).max(0.0) * h;
            let hi = a + (i as f64 + 1.0).min(n as f64) * h;
            peak = peak.max(golden_max(lo, hi, &f));
        }
        peak
    }
}

/// The largest value of f on [lo, hi] by golden-section search (f unimodal there).
fn golden_max(lo: f64, hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    let (lo, hi) = golden_section(lo, hi, 40, &f, |f1, f2| f1 >= f2);
    f(0.5 * (lo + hi))
}

/// The peak of f ≥ 0 over [a, b]: a grid of `n` intervals refined by golden-section search
/// around every grid local maximum that may be the largest ([`Peaks`]); NaN when any
/// sample is NaN.
pub(crate) fn peak_of(n: usize, a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
    let n = n.max(4);
    let h = (b - a) / n as f64;
    let mut peaks = Peaks::default();
    for i in 0..=n {
        let v = f(a + h * i as f64);
        if v.is_nan() {
            return f64::NAN;
        }
        peaks.push(i, v, i == n);
    }
    peaks.refine(a, h, n, f).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn golden_section_gives_the_bits_of_evaluating_both_points_every_step() {
        // The search as written before its values were reused.
        let naive = |mut lo: f64, mut hi: f64, f: &dyn Fn(f64) -> f64| {
            let phi = 0.5 * (5f64.sqrt() - 1.0);
            for _ in 0..60 {
                let (x1, x2) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
                if f(x1) <= f(x2) {
                    hi = x2;
                } else {
                    lo = x1;
                }
            }
            (lo, hi)
        };
        let calls = std::cell::Cell::new(0);
        let f = |x: f64| {
            calls.set(calls.get() + 1);
            (x - 0.3).abs().sqrt() + 0.1 * (7.0 * x).sin()
        };
        for (lo, hi) in [(-2.0, 3.0), (0.0, 1.0), (-1e-3, 5e-4), (0.3, 0.3)] {
            for max in [false, true] {
                let g = |x: f64| if max { -f(x) } else { f(x) };
                calls.set(0);
                let reused = golden_section(lo, hi, 60, g, |f1, f2| f1 <= f2);
                let saved = 120 - calls.get();
                let plain = naive(lo, hi, &g);
                assert_eq!(reused.0.to_bits(), plain.0.to_bits(), "{lo} {hi} {max}");
                assert_eq!(reused.1.to_bits(), plain.1.to_bits(), "{lo} {hi} {max}");
                assert!(saved > 0 || lo == hi, "{lo} {hi}: nothing reused");
            }
        }
    }

    #[test]
    fn a_second_peak_the_grid_samples_lower_is_found() {
        // Two peaks of heights 1 and 1 + 1e-7; the grid (9 intervals) samples the higher
        // one half an interval off its crest, 1.2e-4 below the lower one's sample at its
        // crest.
        let f = |x: f64| {
            let bump = |c: f64, top: f64| top * (-((x - c) / 5.0).powi(2)).exp();
            bump(2.0 / 9.0, 1.0).max(bump(0.5, 1.0 + 1e-7))
        };
        let found = peak_of(9, 0.0, 1.0, f);
        assert!((found - (1.0 + 1e-7)).abs() < 1e-12, "{found}");
        // Refining the largest sample alone finds the lower peak.
        let h = 1.0 / 9.0;
        let i = (0..=9)
            .max_by(|&a, &b| f(a as f64 * h).total_cmp(&f(b as f64 * h)))
            .unwrap();
        assert_eq!(i, 2, "the grid's largest sample is at the lower peak");
        let alone = golden_max((i - 1) as f64 * h, (i + 1) as f64 * h, f);
        assert!((alone - 1.0).abs() < 1e-12, "{alone}");
    }

    #[test]
    fn peaks_at_the_ends_and_plateaus() {
        assert_eq!(peak_of(8, 0.0, 1.0, |x| x), 1.0);
        assert_eq!(peak_of(8, 0.0, 1.0, |x| 1.0 - x), 1.0);
        assert_eq!(peak_of(8, 0.0, 1.0, |_| 0.25), 0.25);
        let found = peak_of(8, 0.0, 1.0, |x| 1.0 - (x - 0.3).powi(2));
        assert!((found - 1.0).abs() < 1e-15, "{found}");
        assert!(peak_of(8, 0.0, 1.0, |x| if x > 0.5 { f64::NAN } else { x }).is_nan());
    }

    #[test]
    fn gauss_is_exact_to_degree_fifteen() {
        for k in 0..=15 {
            let exact = (2f64.powi(k + 1) - 0.5f64.powi(k + 1)) / f64::from(k + 1);
            let got = gauss(0.5, 2.0, |x| x.powi(k));
            assert!(
                (got - exact).abs() <= 1e-13 * exact,
                "x^{k}: {got} vs {exact}"
            );
        }
    }

    #[test]
    fn gauss4_is_exact_to_degree_seven() {
        for k in 0..=7 {
            let exact = (2f64.powi(k + 1) - 0.5f64.powi(k + 1)) / f64::from(k + 1);
            let got = gauss4(0.5, 2.0, |x| x.powi(k));
            assert!(
                (got - exact).abs() <= 1e-14 * exact,
                "x^{k}: {got} vs {exact}"
            );
        }
    }

    #[test]
    fn poly_derivatives_match_finite_differences() {
        let c = [0.3, -1.2, 0.7, 2.0, -0.4, 0.1];
        let h = 1e-4;
        for x in [-0.7, 0.2, 0.9] {
            let [p, d1, d2, d3] = poly(&c, x);
            let f = |x: f64| poly(&c, x);
            assert!((d1 - (f(x + h)[0] - f(x - h)[0]) / (2.0 * h)).abs() < 1e-7);
            assert!((d2 - (f(x + h)[1] - f(x - h)[1]) / (2.0 * h)).abs() < 1e-7);
            assert!((d3 - (f(x + h)[2] - f(x - h)[2]) / (2.0 * h)).abs() < 1e-7);
            let direct: f64 = c
                .iter()
                .enumerate()
                .map(|(k, ck)| ck * x.powi(k as i32))
                .sum();
            assert!((p - direct).abs() < 1e-15);
        }
    }

    #[test]
    fn the_default_window_is_the_quintic() {
        let s = Sweep::default();
        assert!((s.rate_integral() - 1.0).abs() < 1e-15);
        for i in 0..=50 {
            let tau = f64::from(i) / 50.0;
            let [x, xd, xdd] = s.scaling(tau);
            let [q, qd, qdd, _] = quintic(tau);
            assert!((x - q).abs() < 1e-14 && (xd - qd).abs() < 1e-13 && (xdd - qdd).abs() < 1e-12);
        }
    }

    #[test]
    fn a_short_ramp_scaling_integrates_its_rate() {
        // Degree 2 (the 4-point rule) and degree 6 (the 8-point rule).
        for coeffs in [
            &[1.0, 0.4, -0.3][..],
            &[1.0, 0.4, -0.3, 0.2, 0.5, -0.6, 0.3][..],
        ] {
            let mut s = Sweep {
                ramp: 0.07,
                ..Sweep::default()
            };
            s.speed = [0.0; SPEED_LEN];
            s.speed[..coeffs.len()].copy_from_slice(coeffs);
            let n = s.rate_integral();
            for p in &mut s.speed {
                *p /= n;
            }
            // Truncation h²·x'''/6 with x''' ~ 8/r² stays below 1e-9.
            let h = 1e-6;
            for i in 0..200 {
                // Off the joints of the pieces, where the third derivative jumps.
                let tau = (f64::from(i) + 0.5) / 200.0;
                let [_, xd, xdd] = s.scaling(tau);
                let fd1 = (s.scaling(tau + h)[0] - s.scaling(tau - h)[0]) / (2.0 * h);
                let fd2 = (s.scaling(tau + h)[1] - s.scaling(tau - h)[1]) / (2.0 * h);
                assert!((xd - fd1).abs() < 1e-8, "{tau}: {xd} {fd1}");
                assert!((xdd - fd2).abs() < 1e-5, "{tau}: {xdd} {fd2}");
            }
            let [x1, xd1, xdd1] = s.scaling(1.0);
            assert!((x1 - 1.0).abs() < 1e-15 && xd1 == 0.0 && xdd1 == 0.0);
            let [x0, xd0, xdd0] = s.scaling(0.0);
            assert!(x0 == 0.0 && xd0 == 0.0 && xdd0 == 0.0);
        }
    }
}

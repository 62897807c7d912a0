//! The exact flow of eq. 16 over one sample with the inputs held and a disturbance on β̇
//! that is a constant plus a sum of sinusoids.
//!
//! With v = (v1, v2) held over [t, t + h] and β̇ = v2 + d(t + τ),
//!
//! ```text
//! α(τ) = α0 + v1·τ
//! β(τ) = β0 + v2·τ + D(τ),   D(τ) = ∫₀^τ d(t + s) ds
//! γ(h) = γ0 + v1·∫₀ʰ sin β(τ) dτ
//! ```
//!
//! For d(t) = c + Σ aⱼ sin(ωⱼ t + φⱼ), with θⱼ = ωⱼ t + φⱼ,
//!
//! ```text
//! D(τ) = c·τ + Σ [cos θⱼ · aⱼ(1 − cos ωⱼτ)/ωⱼ + sin θⱼ · aⱼ sin(ωⱼτ)/ωⱼ]
//! ```
//!
//! (aⱼτ·sin θⱼ for ωⱼ = 0). The τ-dependent factors depend only on h and the rule's
//! nodes, so they are tabulated once. The γ integral is taken by the n-point Gauss–Legendre rule with the
//! smallest n whose error bound (see [`GaussLegendre::error_factor`]) is below 2⁻⁵⁶ of
//! |v1|·h, taking ν = |v2| + |c| + Σ|aⱼ| + max|ωⱼ| as the rate of the integrand
//! (|f⁽ᵐ⁾| ≲ νᵐ for f = sin β). At the paper's Ts = 1 ms, |v2| ≈ 1 rad/s this is n = 3.
//! Beyond what 8 points serve, the sample is split into equal parts of 8 points each.
//!
//! **The integrand without a `sin` per node.** With δ(τ) = β(τ) − β0 = v2·τ + D(τ),
//!
//! ```text
//! sin β(τ) = sin β0 + (cos β0 · S(δ) − sin β0 · V(δ)),   S = sin δ, V = 1 − cos δ,
//! ```
//!
//! and while |δ| ≤ 1/64 over the sample (|v2| + |c| + Σ|aⱼ| ≤ 1/(64h)) S and V are their
//! Taylor polynomials through δ⁷ and δ⁸, whose remainders (< 2e-22) are far below an ulp.
//! sin β0 and cos β0 come from the caller's [`ChartPoint`], which the closed loop
//! computes once a sample for the controller anyway, so such a sample evaluates no
//! transcendental function for β. Faster turns take one `sin` per node.
//!
//! **The disturbance phases** (sin θⱼ, cos θⱼ) at sample k (t = k·h) come from
//! [`HeldFlow::phases`]: an exact `sin_cos` for the first sample of each block of
//! [`PHASE_BLOCK`] (cached in a [`PhaseCache`]) turned by a tabulated `sin_cos(ωⱼ·i·h)`,
//! within a few ulp of `sin_cos(ωⱼ·k·h + φⱼ)` and without drift (tested).

use nswrist_geometry::Euler;
use num_traits::Float;

use crate::{ChartPoint, EulerInput, GaussLegendre, ModelError};

/// The most sinusoids a [`HeldFlow`] disturbance takes.
pub const MAX_HELD_SINUSOIDS: usize = 8;

/// Samples per block of [`HeldFlow::phases`]: one exact `sin_cos` per sinusoid a block.
pub const PHASE_BLOCK: usize = 64;

/// The largest |δ| = |β(τ) − β0| over a sample for which the Taylor integrand is used.
const TAYLOR_TURN: f64 = 1.0 / 64.0;

/// One sinusoid a sin(ω t + φ) of a disturbance on β̇: amplitude a (rad/s), angular
/// frequency ω (rad/s) and phase φ (rad).
///
/// ```
/// use nswrist_model::Sinusoid;
/// // The paper's disturbance, 0.2 sin t (Section VI).
/// let d = Sinusoid::new(0.2, 1.0, 0.0);
/// assert_eq!(d.at(std::f64::consts::FRAC_PI_2), 0.2);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sinusoid {
    /// a, rad/s.
    pub amplitude: f64,
    /// ω, rad/s.
    pub frequency: f64,
    /// φ, rad.
    pub phase: f64,
}

impl Sinusoid {
    /// a sin(ω t + φ).
    ///
    /// ```
    /// use nswrist_model::Sinusoid;
    /// let d = Sinusoid::new(0.05, 37.0, 2.0);
    /// assert_eq!((d.amplitude, d.frequency, d.phase), (0.05, 37.0, 2.0));
    /// ```
    pub const fn new(amplitude: f64, frequency: f64, phase: f64) -> Self {
        Self {
            amplitude,
            frequency,
            phase,
        }
    }

    /// Its value at time `t` (s), rad/s.
    ///
    /// ```
    /// use nswrist_model::Sinusoid;
    /// // At its phase's zero crossing, and bounded by its amplitude.
    /// let d = Sinusoid::new(0.2, 2.0, 0.5);
    /// assert!(d.at(-0.25).abs() < 1e-17);
    /// assert!((0..1000).all(|i| d.at(i as f64 * 0.01).abs() <= 0.2));
    /// ```
    pub fn at(&self, t: f64) -> f64 {
        self.amplitude * Float::sin(self.frequency * t + self.phase)
    }
}

/// The disturbance phases (sin θⱼ, cos θⱼ) of the sinusoids at one time.
///
/// ```
/// use nswrist_model::{PhaseCache, PhaseTable, Phases, Sinusoid};
/// // The paper's disturbance 0.2 sin(1 rad/s · t) at 1 kHz: a point on the unit circle.
/// let table = PhaseTable::new(1e-3, &[Sinusoid::new(0.2, 1.0, 0.0)]).unwrap();
/// let phases: Phases = table.phases(5000, &mut PhaseCache::default());
/// let (s, c) = phases[0];
/// assert!((s * s + c * c - 1.0).abs() < 1e-15 && (s - 5f64.sin()).abs() < 1e-14);
/// ```
pub type Phases = [(f64, f64); MAX_HELD_SINUSOIDS];

/// The exact phases at the start of the last block [`HeldFlow::phases`] was asked for.
///
/// One cache per stream of samples; a warm cache gives the bits of a cold one.
///
/// ```
/// use nswrist_model::{PhaseCache, PhaseTable, Sinusoid};
/// let table = PhaseTable::new(1e-3, &[Sinusoid::new(0.2, 1.0, 0.0), Sinusoid::new(0.05, 37.0, 2.0)]).unwrap();
/// let mut warm = PhaseCache::default();
/// for k in 0..200 {
///     assert_eq!(table.phases(k, &mut warm), table.phases(k, &mut PhaseCache::default()));
/// }
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseCache {
    block: u64,
    base: Phases,
}

impl Default for PhaseCache {
    fn default() -> Self {
        Self {
            block: u64::MAX,
            base: [(0.0, 1.0); MAX_HELD_SINUSOIDS],
        }
    }
}

/// The largest rule tabulated; beyond it a sample is split.
const MAX_RULE: usize = 8;
/// Nodes of the rules 1 ..= MAX_RULE, one after the other.
const TABULATED: usize = MAX_RULE * (MAX_RULE + 1) / 2;

/// The target of the quadrature error, relative to |v1|·h: a quarter of an ulp of 1.
const QUADRATURE_TARGET: f64 = 1.0 / (1u64 << 56) as f64;

/// Which rule a sample used (for tests and diagnostics).
///
/// ```
/// use nswrist_model::{HeldFlow, HeldRule};
/// // A 0.5 s sample with β turning at 1000 rad/s needs more than 8 points: it is split.
/// let flow = HeldFlow::new(0.5, 0.0, &[]).unwrap();
/// let HeldRule { points, parts } = flow.rule(1e3);
/// assert!(points == 8 && parts > 1);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct HeldRule {
    /// Gauss–Legendre points per part.
    pub points: usize,
    /// Equal parts of the sample (1 unless more than 8 points would be needed).
    pub parts: usize,
}

/// The held-input flow over one sample of length h, tabulated for one disturbance.
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_model::{EulerInput, HeldFlow, Sinusoid};
/// // The paper's disturbance d(t) = 0.2 sin t on β̇ (Section VI) over a 1 ms sample:
/// // β gains v2·h + 0.2 (cos t − cos(t + h)) exactly.
/// let (h, t) = (1e-3, 2.0f64);
/// let flow = HeldFlow::new(h, 0.0, &[Sinusoid::new(0.2, 1.0, 0.0)]).unwrap();
/// let q = flow.advance(&Euler::new(1.0, 0.5, 0.1), t, EulerInput::new(-0.5, 1.0));
/// let beta = 0.5 + 1.0 * h + 0.2 * (t.cos() - (t + h).cos());
/// assert!((q.beta - beta).abs() < 1e-15 && (q.alpha - (1.0 - 0.5 * h)).abs() < 1e-15);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct HeldFlow {
    h: f64,
    offset: f64,
    sinusoids: [Sinusoid; MAX_HELD_SINUSOIDS],
    count: usize,
    /// |c| + Σ|aⱼ| + max|ωⱼ|: the part of ν that does not depend on v2.
    rate_floor: f64,
    /// The largest |v2| each rule 1 ..= MAX_RULE serves to round-off.
    v2_limit: [f64; MAX_RULE],
    /// Per tabulated node: τ, h/2·weight, and per sinusoid (A, B) of D(τ) above.
    tau: [f64; TABULATED],
    weight: [f64; TABULATED],
    coef: [[(f64, f64); MAX_HELD_SINUSOIDS]; TABULATED],
    /// (A, B) at τ = h.
    end: [(f64, f64); MAX_HELD_SINUSOIDS],
    rule8: GaussLegendre,
    /// The largest |v2| for which |δ| ≤ TAYLOR_TURN over a sample.
    taylor_v2_limit: f64,
    /// The disturbance phases sample by sample.
    table: PhaseTable,
}

/// The phases (sin θⱼ, cos θⱼ), θⱼ = ωⱼ·k·h + φⱼ, of up to [`MAX_HELD_SINUSOIDS`]
/// sinusoids at sample k of period h, without a `sin_cos` a sample: one exact `sin_cos`
/// per sinusoid at the first sample of each block of [`PHASE_BLOCK`] (kept in a
/// [`PhaseCache`]), turned by a tabulated sin_cos(ωⱼ·i·h). The chain plant's exact flow
/// ([`HeldFlow`]) and the robot plant's disturbance both take their phases from one.
///
/// ```
/// use nswrist_model::{PhaseCache, PhaseTable, Sinusoid};
/// let table = PhaseTable::new(1e-3, &[Sinusoid::new(0.2, 1.0, 0.3)]).unwrap();
/// let mut cache = PhaseCache::default();
/// let (s, c) = table.phases(1234, &mut cache)[0];
/// let exact = (1.0f64 * 1.234 + 0.3).sin_cos();
/// assert!((s - exact.0).abs() < 1e-15 && (c - exact.1).abs() < 1e-15);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseTable {
    h: f64,
    sinusoids: [Sinusoid; MAX_HELD_SINUSOIDS],
    count: usize,
    /// Per sinusoid, sin_cos(ωⱼ·i·h) for i in 0..PHASE_BLOCK.
    turn: [[(f64, f64); PHASE_BLOCK]; MAX_HELD_SINUSOIDS],
}

impl PhaseTable {
    /// Tabulate for samples of `h` seconds and `sinusoids` = [(a, ω, φ), …].
    ///
    /// # Errors
    /// [`ModelError::NonFinite`] (`h`, `sinusoids`) for a non-finite value or h ≤ 0;
    /// [`ModelError::OutOfRange`] (`sinusoids`) for more than [`MAX_HELD_SINUSOIDS`].
    ///
    /// ```
    /// use nswrist_model::{ModelError, PhaseTable, Sinusoid};
    /// assert!(PhaseTable::new(1e-3, &[Sinusoid::new(0.2, 1.0, 0.0)]).is_ok());
    /// let zero_period = PhaseTable::new(0.0, &[Sinusoid::new(0.2, 1.0, 0.0)]);
    /// assert!(matches!(zero_period, Err(ModelError::NonFinite { field: "h" })));
    /// let nine = PhaseTable::new(1e-3, &[Sinusoid::new(0.2, 1.0, 0.0); 9]);
    /// assert!(matches!(nine, Err(ModelError::OutOfRange { field: "sinusoids", .. })));
    /// ```
    pub fn new(h: f64, sinusoids: &[Sinusoid]) -> Result<Self, ModelError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(ModelError::NonFinite { field: "h" });
        }
        if sinusoids.len() > MAX_HELD_SINUSOIDS {
            return Err(ModelError::OutOfRange {
                field: "sinusoids",
                value: sinusoids.len() as f64,
                range: "0 to 8",
            });
        }
        let mut list = [Sinusoid::default(); MAX_HELD_SINUSOIDS];
        for (slot, &sinusoid) in list.iter_mut().zip(sinusoids) {
            let Sinusoid {
                amplitude: a,
                frequency: w,
                phase: p,
            } = sinusoid;
            if !(a.is_finite() && w.is_finite() && p.is_finite()) {
                return Err(ModelError::NonFinite { field: "sinusoids" });
            }
            *slot = sinusoid;
        }
        let mut turn = [[(0.0, 1.0); PHASE_BLOCK]; MAX_HELD_SINUSOIDS];
        for (table, &Sinusoid { frequency: w, .. }) in turn.iter_mut().zip(&list[..sinusoids.len()])
        {
            for (i, entry) in table.iter_mut().enumerate() {
                *entry = Float::sin_cos(w * (i as f64 * h));
            }
        }
        Ok(Self {
            h,
            sinusoids: list,
            count: sinusoids.len(),
            turn,
        })
    }

    /// The sinusoids (a, ω, φ).
    ///
    /// ```
    /// use nswrist_model::{PhaseTable, Sinusoid};
    /// let table = PhaseTable::new(1e-3, &[Sinusoid::new(0.2, 1.0, 0.3)]).unwrap();
    /// assert_eq!(table.sinusoids(), &[Sinusoid::new(0.2, 1.0, 0.3)]);
    /// ```
    pub fn sinusoids(&self) -> &[Sinusoid] {
        &self.sinusoids[..self.count]
    }

    /// The phases (sin θⱼ, cos θⱼ) at the start of sample `k` (t = k·h), entries beyond
    /// the sinusoids unused: a few ulp from `sin_cos(ωⱼ·k·h + φⱼ)`, whatever k, since
    /// nothing accumulates from block to block.
    ///
    /// ```
    /// use nswrist_model::{PhaseCache, PhaseTable, Sinusoid};
    /// // 0.2 sin(t + 0.3) at 1 kHz, a million samples (1000 s) in: no drift.
    /// let table = PhaseTable::new(1e-3, &[Sinusoid::new(0.2, 1.0, 0.3)]).unwrap();
    /// let (s, c) = table.phases(1_000_000, &mut PhaseCache::default())[0];
    /// let exact = (1.0f64 * (1_000_000.0 * 1e-3) + 0.3).sin_cos();
    /// assert!((s - exact.0).abs() < 1e-12 && (c - exact.1).abs() < 1e-12);
    /// ```
    #[inline]
    pub fn phases(&self, k: u64, cache: &mut PhaseCache) -> Phases {
        self.phases_of::<MAX_HELD_SINUSOIDS>(k, cache)
    }

    /// [`PhaseTable::phases`] of the first `M` sinusoids (`M` ≥ their count, or the
    /// entries beyond `M` are dropped).
    ///
    /// ```
    /// use nswrist_model::{PhaseCache, PhaseTable, Sinusoid};
    /// let table = PhaseTable::new(1e-3, &[Sinusoid::new(0.2, 1.0, 0.3)]).unwrap();
    /// let mut cache = PhaseCache::default();
    /// let one: [(f64, f64); 1] = table.phases_of(777, &mut cache);
    /// assert_eq!(one[0], table.phases(777, &mut cache)[0]);
    /// ```
    #[inline]
    pub fn phases_of<const M: usize>(&self, k: u64, cache: &mut PhaseCache) -> [(f64, f64); M] {
        let block = k / PHASE_BLOCK as u64;
        if cache.block != block {
            let t0 = (block * PHASE_BLOCK as u64) as f64 * self.h;
            for (
                b,
                &Sinusoid {
                    frequency: w,
                    phase: p,
                    ..
                },
            ) in cache.base.iter_mut().zip(&self.sinusoids[..self.count])
            {
                *b = Float::sin_cos(w * t0 + p);
            }
            cache.block = block;
        }
        let i = (k % PHASE_BLOCK as u64) as usize;
        let mut phases = [(0.0, 1.0); M];
        for ((ph, &(s, c)), table) in phases.iter_mut().zip(&cache.base).zip(&self.turn) {
            let (si, ci) = table[i];
            *ph = (s * ci + c * si, c * ci - s * si);
        }
        phases
    }
}

/// sin δ and 1 − cos δ by their Taylor polynomials, for |δ| ≤ 1/64 (remainders δ⁹/9!
/// and δ¹⁰/10!, below 2e-22).
#[inline]
fn small_turn(d: f64) -> (f64, f64) {
    let x = d * d;
    let sin = d * (1.0 + x * (-1.0 / 6.0 + x * (1.0 / 120.0 + x * (-1.0 / 5040.0))));
    let versine = x * (0.5 + x * (-1.0 / 24.0 + x * (1.0 / 720.0 + x * (-1.0 / 40320.0))));
    (sin, versine)
}

/// aⱼ(1 − cos ωτ)/ω and aⱼ sin(ωτ)/ω, without cancellation, and their limits at ω = 0.
fn factors(a: f64, w: f64, tau: f64) -> (f64, f64) {
    if w == 0.0 {
        return (0.0, a * tau);
    }
    let s = Float::sin(0.5 * w * tau);
    (a * 2.0 * s * s / w, a * Float::sin(w * tau) / w)
}

const fn first_node(n: usize) -> usize {
    n * (n - 1) / 2
}

/// 0 + f(k₀) + f(k₀ + 1) + … over the N nodes of the N-point rule (k₀ = its first),
/// added in that order.
#[inline(always)]
fn fixed_sum<const N: usize>(f: impl Fn(usize) -> f64) -> f64 {
    let mut sum = 0.0;
    for i in 0..N {
        sum += f(first_node(N) + i);
    }
    sum
}

impl HeldFlow {
    /// Tabulate the flow for samples of `h` seconds under d(t) = `offset` +
    /// Σ a sin(ω t + φ) over `sinusoids` = [(a, ω, φ), …].
    ///
    /// # Errors
    /// [`ModelError::NonFinite`] (`h`, `offset`, `sinusoids`) for a non-finite value or
    /// h ≤ 0; [`ModelError::OutOfRange`] (`sinusoids`) for more than
    /// [`MAX_HELD_SINUSOIDS`].
    ///
    /// ```
    /// use nswrist_model::{HeldFlow, ModelError, Sinusoid};
    /// assert!(HeldFlow::new(1e-3, 0.0, &[Sinusoid::new(0.2, 1.0, 0.0)]).is_ok());
    /// let bad_offset = HeldFlow::new(1e-3, f64::NAN, &[]);
    /// assert!(matches!(bad_offset, Err(ModelError::NonFinite { field: "offset" })));
    /// let bad_h = HeldFlow::new(-1e-3, 0.0, &[]);
    /// assert!(matches!(bad_h, Err(ModelError::NonFinite { field: "h" })));
    /// ```
    pub fn new(h: f64, offset: f64, sinusoids: &[Sinusoid]) -> Result<Self, ModelError> {
        // The table checks h and the sinusoids.
        let table = PhaseTable::new(h, sinusoids)?;
        if !offset.is_finite() {
            return Err(ModelError::NonFinite { field: "offset" });
        }
        let list = table.sinusoids;
        let (mut amplitude, mut frequency) = (Float::abs(offset), 0.0f64);
        for &Sinusoid {
            amplitude: a,
            frequency: w,
            ..
        } in table.sinusoids()
        {
            amplitude += Float::abs(a);
            frequency = frequency.max(Float::abs(w));
        }
        let rate_floor = amplitude + frequency;
        let mut v2_limit = [0.0; MAX_RULE];
        let mut tau = [0.0; TABULATED];
        let mut weight = [0.0; TABULATED];
        let mut coef = [[(0.0, 0.0); MAX_HELD_SINUSOIDS]; TABULATED];
        for n in 1..=MAX_RULE {
            // error ≤ |v1| h · C_n (ν h)^(2n) ≤ target · |v1| h  ⇔  ν h ≤ x_max.
            let x_max = Float::powf(
                QUADRATURE_TARGET / GaussLegendre::error_factor(n),
                1.0 / (2 * n) as f64,
            );
            v2_limit[n - 1] = x_max / h - rate_floor;
            let rule = GaussLegendre::new(n)?;
            for (i, (x, w)) in rule.nodes().iter().zip(rule.weights()).enumerate() {
                let k = first_node(n) + i;
                tau[k] = 0.5 * h * (1.0 + x);
                weight[k] = 0.5 * h * w;
                for (
                    c,
                    &Sinusoid {
                        amplitude: a,
                        frequency: w,
                        ..
                    },
                ) in coef[k].iter_mut().zip(&list[..sinusoids.len()])
                {
                    *c = factors(a, w, tau[k]);
                }
            }
        }
        let mut end = [(0.0, 0.0); MAX_HELD_SINUSOIDS];
        for (
            c,
            &Sinusoid {
                amplitude: a,
                frequency: w,
                ..
            },
        ) in end.iter_mut().zip(&list[..sinusoids.len()])
        {
            *c = factors(a, w, h);
        }
        Ok(Self {
            h,
            offset,
            sinusoids: list,
            count: sinusoids.len(),
            rate_floor,
            v2_limit,
            tau,
            weight,
            coef,
            end,
            rule8: GaussLegendre::new(MAX_RULE)?,
            taylor_v2_limit: TAYLOR_TURN / h - amplitude,
            table,
        })
    }

    /// The sample length h, s.
    ///
    /// ```
    /// use nswrist_model::HeldFlow;
    /// assert_eq!(HeldFlow::new(1e-3, 0.0, &[]).unwrap().h(), 1e-3);
    /// ```
    pub fn h(&self) -> f64 {
        self.h
    }

    /// The rule a sample with this v2 uses.
    ///
    /// ```
    /// use nswrist_model::{HeldFlow, HeldRule, Sinusoid};
    /// // At the paper's Ts = 1 ms and |v2| = 1 rad/s, 3 points reach round-off.
    /// let flow = HeldFlow::new(1e-3, 0.0, &[Sinusoid::new(0.2, 1.0, 0.0)]).unwrap();
    /// assert_eq!(flow.rule(1.0), HeldRule { points: 3, parts: 1 });
    /// assert!(flow.rule(100.0).points > 3);
    /// ```
    #[inline]
    pub fn rule(&self, v2: f64) -> HeldRule {
        let a = Float::abs(v2);
        match self.v2_limit.iter().position(|&limit| a <= limit) {
            Some(i) => HeldRule {
                points: i + 1,
                parts: 1,
            },
            None => {
                let x_max = (self.v2_limit[MAX_RULE - 1] + self.rate_floor) * self.h;
                let x = (a + self.rate_floor) * self.h;
                // A NaN or infinite v2 gives one part: the result is then non-finite anyway.
                let parts = (x / x_max).ceil();
                let parts = if parts.is_finite() {
                    parts.clamp(1.0, 1e6) as usize
                } else {
                    1
                };
                HeldRule {
                    points: MAX_RULE,
                    parts,
                }
            }
        }
    }

    /// The number of sinusoids of the disturbance.
    ///
    /// ```
    /// use nswrist_model::{HeldFlow, Sinusoid};
    /// let flow = HeldFlow::new(1e-3, 0.05, &[Sinusoid::new(0.2, 1.0, 0.0), Sinusoid::new(0.05, 5.0, 2.0)]).unwrap();
    /// assert_eq!(flow.sinusoids(), 2);
    /// ```
    pub fn sinusoids(&self) -> usize {
        self.count
    }

    /// The phases (sin θⱼ, cos θⱼ), θⱼ = ωⱼ·t + φⱼ, at the start of sample `k`
    /// (t = k·h), entries beyond [`HeldFlow::sinusoids`] unused: those of its
    /// [`PhaseTable`].
    ///
    /// ```
    /// use nswrist_model::{HeldFlow, PhaseCache, Sinusoid};
    /// let flow = HeldFlow::new(1e-3, 0.0, &[Sinusoid::new(0.2, 1.0, 0.3)]).unwrap();
    /// let (s, c) = flow.phases(1234, &mut PhaseCache::default())[0];
    /// let exact = (1.0f64 * 1.234 + 0.3).sin_cos();
    /// assert!((s - exact.0).abs() < 1e-15 && (c - exact.1).abs() < 1e-15);
    /// ```
    #[inline]
    pub fn phases(&self, k: u64, cache: &mut PhaseCache) -> Phases {
        self.table.phases(k, cache)
    }

    #[inline]
    fn phases_of<const M: usize>(&self, k: u64, cache: &mut PhaseCache) -> [(f64, f64); M] {
        self.table.phases_of::<M>(k, cache)
    }

    /// The state after one sample from `q` at time `t` with `v` held, the phases and
    /// sin β0, cos β0 computed here (any β0).
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_model::{EulerInput, HeldFlow, flow};
    /// // A constant disturbance c on β̇ is the arc of eq. 16 with v2 + c.
    /// let (q, v, c) = (Euler::new(1.0, 0.5, 0.1), EulerInput::new(-0.5, 1.0), 0.05);
    /// let held = HeldFlow::new(1e-3, c, &[]).unwrap().advance(&q, 0.0, v);
    /// let arc = flow(&q, EulerInput::new(v.v1, v.v2 + c), 1e-3);
    /// assert!((held.beta - arc.beta).abs() < 1e-15 && (held.gamma - arc.gamma).abs() < 1e-16);
    /// ```
    #[inline]
    pub fn advance(&self, q: &Euler, t: f64, v: EulerInput) -> Euler {
        let mut phases = [(0.0, 1.0); MAX_HELD_SINUSOIDS];
        for (
            ph,
            &Sinusoid {
                frequency: w,
                phase: p,
                ..
            },
        ) in phases.iter_mut().zip(&self.sinusoids[..self.count])
        {
            *ph = Float::sin_cos(w * t + p);
        }
        // The unused entries add exact zeros (their coefficients are 0).
        self.advance_with(q, Float::sin_cos(q.beta), &phases, || t, v)
    }

    /// The state after one sample from the point `p` at sample `k` (t = k·h) with `v`
    /// held, and its (sin β, cos β): the closed loop's form of [`HeldFlow::advance`],
    /// with sin β0 and cos β0 from `p` and the phases from [`HeldFlow::phases`].
    ///
    /// The pair is propagated from p's by the same small turn δ(h) as the nodes,
    /// sin(β0 + δ) = sin β0 + (cos β0·S − sin β0·V), cos(β0 + δ) = cos β0 − (sin β0·S +
    /// cos β0·V): about an ulp a sample, so a caller that feeds it back must recompute it
    /// exactly now and then ([`ChartPoint::new`]). A sample too fast for the Taylor
    /// integrand returns `sin_cos` of the new β.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_model::{ChartPoint, EulerInput, HeldFlow, PhaseCache, Sinusoid};
    /// let flow = HeldFlow::new(1e-3, 0.0, &[Sinusoid::new(0.2, 1.0, 0.0)]).unwrap();
    /// let (q, v, k) = (Euler::new(1.0, 0.5, 0.1), EulerInput::new(-0.5, 1.0), 2000);
    /// let p = ChartPoint::new(&q).unwrap();
    /// let (next, (sin, cos)) = flow.advance_at(&p, k, &mut PhaseCache::default(), v);
    /// // The same state as `advance` at t = k·h, and the pair of the new β.
    /// let direct = flow.advance(&q, k as f64 * 1e-3, v);
    /// assert!((next.beta - direct.beta).abs() < 4e-16);
    /// assert!((next.gamma - direct.gamma).abs() < 4e-16);
    /// assert!((sin - next.beta.sin()).abs() < 1e-15 && (cos - next.beta.cos()).abs() < 1e-15);
    /// ```
    #[inline]
    pub fn advance_at(
        &self,
        p: &ChartPoint,
        k: u64,
        cache: &mut PhaseCache,
        v: EulerInput,
    ) -> (Euler, (f64, f64)) {
        // No disturbance and one sinusoid (the built-in scenarios) get loops of a fixed
        // length; beyond them, the unused entries add exact zeros.
        let (sin0, cos0) = (p.sin_beta(), p.cos_beta());
        // Only a split sample needs t: not converted from k otherwise.
        let t = || k as f64 * self.h;
        let q = match self.count {
            0 => self.advance_with::<0>(p.euler(), (sin0, cos0), &[], t, v),
            1 => {
                let phases = self.phases_of::<1>(k, cache);
                self.advance_with(p.euler(), (sin0, cos0), &phases, t, v)
            }
            _ => {
                let phases = self.phases_of::<MAX_HELD_SINUSOIDS>(k, cache);
                self.advance_with(p.euler(), (sin0, cos0), &phases, t, v)
            }
        };
        let trig = if Float::abs(v.v2) <= self.taylor_v2_limit {
            let (s, versine) = small_turn(q.beta - p.euler().beta);
            (
                sin0 + (cos0 * s - sin0 * versine),
                cos0 - (sin0 * s + cos0 * versine),
            )
        } else {
            Float::sin_cos(q.beta)
        };
        (q, trig)
    }

    #[inline]
    fn advance_with<const M: usize>(
        &self,
        q: &Euler,
        (sin0, cos0): (f64, f64),
        phases: &[(f64, f64); M],
        t: impl FnOnce() -> f64,
        v: EulerInput,
    ) -> Euler {
        // D(τ), the disturbance's integral.
        let d_integral = |tau: f64, coef: &[(f64, f64); MAX_HELD_SINUSOIDS]| {
            let mut d = self.offset * tau;
            for (&(s, c), &(a, b)) in phases.iter().zip(coef) {
                d += c * a + s * b;
            }
            d
        };
        let rule = self.rule(v.v2);
        let integral = if rule.parts == 1 {
            let nodes = first_node(rule.points)..first_node(rule.points) + rule.points;
            if Float::abs(v.v2) <= self.taylor_v2_limit {
                // Σ w·sin β0 = h·sin β0 is added last, to the small correction. The
                // common rules get loops of a fixed length, without bounds checks.
                let node = |k: usize| {
                    let tau = self.tau[k];
                    let (sin_d, versine) = small_turn(v.v2 * tau + d_integral(tau, &self.coef[k]));
                    self.weight[k] * (cos0 * sin_d - sin0 * versine)
                };
                let correction = match rule.points {
                    1 => fixed_sum::<1>(node),
                    2 => fixed_sum::<2>(node),
                    3 => fixed_sum::<3>(node),
                    4 => fixed_sum::<4>(node),
                    _ => nodes.map(node).fold(0.0, |sum, x| sum + x),
                };
                self.h * sin0 + correction
            } else {
                let mut sum = 0.0;
                for k in nodes {
                    let tau = self.tau[k];
                    let beta = q.beta + v.v2 * tau + d_integral(tau, &self.coef[k]);
                    sum += self.weight[k] * Float::sin(beta);
                }
                sum
            }
        } else {
            self.split_integral(q.beta, t(), v.v2, rule.parts)
        };
        Euler::new(
            q.alpha + v.v1 * self.h,
            q.beta + v.v2 * self.h + d_integral(self.h, &self.end),
            q.gamma + v.v1 * integral,
        )
    }

    /// ∫₀ʰ sin β by `parts` equal parts of 8 points, D(τ) evaluated afresh at each node.
    #[cold]
    fn split_integral(&self, beta0: f64, t: f64, v2: f64, parts: usize) -> f64 {
        let step = self.h / parts as f64;
        let mut sum = 0.0;
        for j in 0..parts {
            let start = j as f64 * step;
            sum += self.rule8.integrate(start, start + step, |tau| {
                let mut d = self.offset * tau;
                for &Sinusoid {
                    amplitude: a,
                    frequency: w,
                    phase: p,
                } in &self.sinusoids[..self.count]
                {
                    let (f, g) = factors(a, w, tau);
                    let (s, c) = Float::sin_cos(w * t + p);
                    d += c * f + s * g;
                }
                Float::sin(beta0 + v2 * tau + d)
            });
        }
        sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A reference by composite 16-point Gauss–Legendre over 64 parts, D(τ) by its own
    /// 16-point quadrature of d (independent of the closed form above).
    fn reference(q: &Euler, t: f64, h: f64, v: EulerInput, offset: f64, s: &[Sinusoid]) -> Euler {
        let g = GaussLegendre::new(16).unwrap();
        let d = |t: f64| {
            offset
                + s.iter()
                    .map(|c| c.amplitude * (c.frequency * t + c.phase).sin())
                    .sum::<f64>()
        };
        let big_d = |tau: f64| {
            let parts = 16;
            (0..parts)
                .map(|j| {
                    let a = tau * j as f64 / parts as f64;
                    let b = tau * (j + 1) as f64 / parts as f64;
                    g.integrate(t + a, t + b, d)
                })
                .sum::<f64>()
        };
        let beta = |tau: f64| q.beta + v.v2 * tau + big_d(tau);
        let parts = 64;
        let integral: f64 = (0..parts)
            .map(|j| {
                let a = h * j as f64 / parts as f64;
                let b = h * (j + 1) as f64 / parts as f64;
                g.integrate(a, b, |tau| beta(tau).sin())
            })
            .sum();
        Euler::new(q.alpha + v.v1 * h, beta(h), q.gamma + v.v1 * integral)
    }

    fn diff(a: &Euler, b: &Euler) -> f64 {
        (a.alpha - b.alpha)
            .abs()
            .max((a.beta - b.beta).abs())
            .max((a.gamma - b.gamma).abs())
    }

    #[test]
    fn no_disturbance_matches_the_closed_arc() {
        let q = Euler::new(0.3, -0.4, 0.2);
        for (h, v) in [
            (1e-3, EulerInput::new(0.7, 1.3)),
            (0.2, EulerInput::new(-2.0, 4.0)),
            (1.0, EulerInput::new(1.0, 30.0)),
        ] {
            let f = HeldFlow::new(h, 0.0, &[]).unwrap();
            let got = f.advance(&q, 5.0, v);
            let want = crate::flow(&q, v, h);
            assert!(
                diff(&got, &want) < 4e-16 * (1.0 + v.v1.abs() * h),
                "h {h}: {:e}",
                diff(&got, &want)
            );
        }
    }

    #[test]
    fn sinusoids_and_offset_match_an_independent_quadrature() {
        let q = Euler::new(0.3, 0.5, -0.1);
        let s = [
            Sinusoid::new(0.2, 1.0, 0.3),
            Sinusoid::new(0.05, 5.0, 2.0),
            Sinusoid::new(0.01, 0.0, 1.0),
            Sinusoid::new(0.03, -3.0, 0.0),
        ];
        for &(h, v2) in &[
            (1e-3, 1.0),
            (1e-3, 100.0),
            (0.05, 3.0),
            (0.5, 8.0),
            (2.0, 20.0),
        ] {
            let v = EulerInput::new(0.9, v2);
            let f = HeldFlow::new(h, 0.07, &s).unwrap();
            for t in [0.0, 1.7, 123.4] {
                let got = f.advance(&q, t, v);
                let want = reference(&q, t, h, v, 0.07, &s);
                let scale = 1.0 + (v2.abs() + 1.0) * h;
                assert!(
                    diff(&got, &want) < 2e-15 * scale,
                    "h {h} v2 {v2} t {t} rule {:?}: {:e}",
                    f.rule(v2),
                    diff(&got, &want)
                );
            }
        }
    }

    /// The rule is the smallest that reaches round-off: one point fewer is measurably
    /// worse than round-off where the bound says so.
    #[test]
    fn rule_choice_and_the_error_of_one_point_fewer() {
        let f = HeldFlow::new(1e-3, 0.0, &[Sinusoid::new(0.2, 1.0, 0.0)]).unwrap();
        assert_eq!(
            f.rule(1.0),
            HeldRule {
                points: 3,
                parts: 1
            }
        );
        assert_eq!(f.rule(0.0).parts, 1);
        // A long sample with a fast β needs more points, then parts.
        let f = HeldFlow::new(0.5, 0.0, &[]).unwrap();
        assert!(f.rule(4.0).points > 3);
        let split = f.rule(1e3);
        assert!(split.points == 8 && split.parts > 1, "{split:?}");
        // Gauss–Legendre on sin(β0 + rτ) over one sample: the bound and the error of
        // n = 1, 2, 3 at h = 1 ms, r = 2.2 rad/s (the paper's sample).
        let (b0, r, h) = (0.5f64, 2.2f64, 1e-3f64);
        // 2 sin(β0 + rh/2) sin(rh/2) / r: the cosine difference would cancel.
        let exact = 2.0 * (b0 + 0.5 * r * h).sin() * (0.5 * r * h).sin() / r;
        let err = |n: usize| {
            (GaussLegendre::new(n)
                .unwrap()
                .integrate(0.0, h, |t| (b0 + r * t).sin())
                - exact)
                .abs()
                / h
        };
        assert!(err(1) > 1e-9, "{:e}", err(1));
        assert!(err(2) > 1e-16, "{:e}", err(2));
        assert!(err(3) < 2.3e-16, "{:e}", err(3));
    }

    /// The phases by block and table agree with `sin_cos(ω·k·h + φ)` to a few ulp of 1
    /// plus the rounding of that argument itself (ulp(θ)), at every k of the first blocks
    /// and far out, with a cache that is warm, cold, or left at another block.
    #[test]
    fn phases_by_block_match_the_direct_sin_cos() {
        let s = [
            Sinusoid::new(0.2, 1.0, 0.0),
            Sinusoid::new(0.05, 37.0, 2.0),
            Sinusoid::new(0.01, -3.0, 0.5),
            Sinusoid::new(0.3, 0.0, 1.0),
        ];
        let h = 1e-3;
        let f = HeldFlow::new(h, 0.0, &s).unwrap();
        assert_eq!(f.sinusoids(), 4);
        let mut warm = PhaseCache::default();
        let far = (0..200u64).map(|i| 1_000_003 * i + i * i);
        for k in (0..3 * PHASE_BLOCK as u64 + 5).chain(far) {
            let got = f.phases(k, &mut warm);
            let cold = f.phases(k, &mut PhaseCache::default());
            assert_eq!(got, cold, "k {k}: a warm cache gives other bits");
            for (
                j,
                &Sinusoid {
                    frequency: w,
                    phase: p,
                    ..
                },
            ) in s.iter().enumerate()
            {
                let theta = w * (k as f64 * h) + p;
                let (sin, cos) = theta.sin_cos();
                let tol = 4.0 * f64::EPSILON + 2.0 * theta.abs() * f64::EPSILON;
                let (gs, gc) = got[j];
                assert!(
                    (gs - sin).abs() <= tol && (gc - cos).abs() <= tol,
                    "k {k} j {j}: {:e} {:e} > {tol:e}",
                    (gs - sin).abs(),
                    (gc - cos).abs()
                );
            }
        }
    }

    /// `advance_at` (sin β0, cos β0 from the point, phases by block) is `advance` up to
    /// round-off over a long run of samples, and both are within round-off of the
    /// independent quadrature.
    #[test]
    fn advance_at_matches_advance_and_the_reference() {
        let s = [Sinusoid::new(0.2, 1.0, 0.0)];
        let h = 1e-3;
        let f = HeldFlow::new(h, 0.05, &s).unwrap();
        let mut cache = PhaseCache::default();
        let mut q = Euler::new(1.0, 0.5, 0.1);
        let mut trig = q.beta.sin_cos();
        let mut worst_trig = 0.0f64;
        for k in 0..3000u64 {
            let t = k as f64 * h;
            let v = EulerInput::new(-0.4 * q.alpha, 1.5 * (0.7 * t).cos() - q.beta);
            // The pair fed back as the closed loop does, never resynchronised here.
            let p = ChartPoint::with_trig(&q, trig.0, trig.1).unwrap();
            let (at, next) = f.advance_at(&p, k, &mut cache, v);
            let (sin, cos) = at.beta.sin_cos();
            worst_trig = worst_trig
                .max((next.0 - sin).abs())
                .max((next.1 - cos).abs());
            trig = next;
            let direct = f.advance(&q, t, v);
            assert!(
                diff(&at, &direct) <= 4e-16,
                "k {k}: {:e}",
                diff(&at, &direct)
            );
            if k % 97 == 0 {
                let want = reference(&q, t, h, v, 0.05, &s);
                assert!(diff(&at, &want) <= 4e-16, "k {k}: {:e}", diff(&at, &want));
            }
            q = at;
        }
        // 3000 samples of propagation drift by much less than 3000 ulp.
        assert!(worst_trig < 300.0 * f64::EPSILON, "{worst_trig:e}");
        assert!(worst_trig > 0.0);
    }

    /// The Taylor integrand is used up to |v2| = 1/(64h) − (|c| + Σ|a|) and is as exact
    /// as a `sin` per node on both sides of that limit.
    #[test]
    fn taylor_integrand_is_as_exact_as_a_sine_per_node() {
        let (h, offset, s) = (1e-3, 0.1, [Sinusoid::new(0.2, 1.0, 0.3)]);
        let f = HeldFlow::new(h, offset, &s).unwrap();
        let limit = 1.0 / (64.0 * h) - 0.3;
        assert!((f.taylor_v2_limit - limit).abs() < 1e-12);
        let q = Euler::new(0.2, -0.3, 0.4);
        for v2 in [0.0, 1.0, -3.0, limit * 0.999, limit * 1.001, -limit * 1.5] {
            let v = EulerInput::new(0.8, v2);
            for t in [0.0, 2.5] {
                let got = f.advance(&q, t, v);
                let want = reference(&q, t, h, v, offset, &s);
                assert!(
                    diff(&got, &want) <= 3e-16,
                    "v2 {v2} t {t}: {:e}",
                    diff(&got, &want)
                );
            }
        }
        // sin δ and 1 − cos δ against the library at the edge of their range.
        for d in [-TAYLOR_TURN, -1e-3, 0.0, 3e-8, 1e-3, TAYLOR_TURN] {
            let (sin, versine) = small_turn(d);
            assert!((sin - d.sin()).abs() <= f64::EPSILON * d.abs(), "{d}");
            let exact = 2.0 * (0.5 * d).sin().powi(2);
            assert!((versine - exact).abs() <= 2.0 * f64::EPSILON * exact, "{d}");
        }
    }

    /// Beyond the 8-point rule's |v2| a sample is split into equal parts: as many as
    /// x / x_max rounded up, x = (|v2| + floor)·h, and the split sample (with its own
    /// time, for the disturbance) is within round-off of the independent quadrature.
    #[test]
    fn a_split_sample_has_the_parts_of_its_turn_and_matches_the_reference() {
        let s = [Sinusoid::new(0.2, 1.0, 0.3), Sinusoid::new(0.05, 5.0, 2.0)];
        let (h, offset) = (1e-3, 0.07);
        let f = HeldFlow::new(h, offset, &s).unwrap();
        let reach = f.v2_limit[MAX_RULE - 1] + f.rate_floor;
        // x / x_max = 2.02: three parts.
        let v2 = 2.02 * reach - f.rate_floor;
        assert_eq!(
            f.rule(v2),
            HeldRule {
                points: MAX_RULE,
                parts: 3
            }
        );
        assert_eq!(f.rule(-v2).parts, 3);
        assert_eq!(f.rule(0.99 * reach - f.rate_floor).parts, 1);
        let q = Euler::new(0.3, 0.5, -0.1);
        let v = EulerInput::new(0.9, v2);
        let mut cache = PhaseCache::default();
        for k in [0u64, 1700, 123_400] {
            let t = k as f64 * h;
            let got = f.advance(&q, t, v);
            let want = reference(&q, t, h, v, offset, &s);
            let scale = 1.0 + (v2.abs() + 1.0) * h;
            assert!(
                diff(&got, &want) < 2e-15 * scale,
                "t {t}: {:e}",
                diff(&got, &want)
            );
            // The sample-indexed form takes its time from k.
            let p = ChartPoint::new(&q).unwrap();
            let (at, _) = f.advance_at(&p, k, &mut cache, v);
            assert!(diff(&at, &got) <= 4e-16, "k {k}: {:e}", diff(&at, &got));
        }
    }

    /// Rules of more than 4 points, summed by the general loop, on the Taylor integrand:
    /// every |v2| of a grid that takes them is within round-off of the reference. They
    /// need a disturbance fast against the sample (ω·h ≈ 0.1): the rule's reach grows
    /// with ω, the Taylor limit (1/64 rad a sample) does not.
    #[test]
    fn rules_beyond_four_points_on_the_taylor_integrand_match_the_reference() {
        let (h, offset, s) = (1e-3, 0.05, [Sinusoid::new(0.2, 100.0, 0.3)]);
        let f = HeldFlow::new(h, offset, &s).unwrap();
        let q = Euler::new(0.2, -0.3, 0.4);
        let mut checked = 0;
        for i in 0..=200 {
            let v2 = f.taylor_v2_limit * f64::from(i) / 200.0;
            if f.rule(v2).points <= 4 {
                continue;
            }
            let v = EulerInput::new(0.8, v2);
            let got = f.advance(&q, 1.3, v);
            let want = reference(&q, 1.3, h, v, offset, &s);
            assert!(
                diff(&got, &want) <= 3e-16,
                "v2 {v2}: {:e}",
                diff(&got, &want)
            );
            checked += 1;
        }
        assert!(checked > 10, "{checked}");
    }

    /// The node tables hold the rules 1 ..= MAX_RULE one after the other, and nothing
    /// more.
    #[test]
    fn the_tables_hold_exactly_the_rules() {
        assert_eq!(TABULATED, first_node(MAX_RULE) + MAX_RULE);
        assert_eq!((first_node(1), first_node(2), first_node(3)), (0, 1, 3));
    }

    #[test]
    fn refuses_bad_input() {
        assert!(HeldFlow::new(0.0, 0.0, &[]).is_err());
        assert!(HeldFlow::new(1e-3, f64::NAN, &[]).is_err());
        assert!(HeldFlow::new(1e-3, 0.0, &[Sinusoid::new(1.0, f64::INFINITY, 0.0)]).is_err());
        assert!(HeldFlow::new(1e-3, 0.0, &[Sinusoid::new(0.0, 0.0, 0.0); 9]).is_err());
    }
}

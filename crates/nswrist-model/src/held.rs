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
//! nodes, so they are tabulated once; a sample costs one `sin_cos` per sinusoid and one
//! `sin` per node. The γ integral is taken by the n-point Gauss–Legendre rule with the
//! smallest n whose error bound (see [`GaussLegendre::error_factor`]) is below 2⁻⁵⁶ of
//! |v1|·h, taking ν = |v2| + |c| + Σ|aⱼ| + max|ωⱼ| as the rate of the integrand
//! (|f⁽ᵐ⁾| ≲ νᵐ for f = sin β). At the paper's Ts = 1 ms, |v2| ≈ 1 rad/s this is n = 3.
//! Beyond what 8 points serve, the sample is split into equal parts of 8 points each.

use nswrist_geometry::Euler;
use num_traits::Float;

use crate::{EulerInput, GaussLegendre, ModelError};

/// The most sinusoids a [`HeldFlow`] disturbance takes.
pub const MAX_HELD_SINUSOIDS: usize = 8;

/// The largest rule tabulated; beyond it a sample is split.
const MAX_RULE: usize = 8;
/// Nodes of the rules 1 ..= MAX_RULE, one after the other.
const TABULATED: usize = MAX_RULE * (MAX_RULE + 1) / 2;

/// The target of the quadrature error, relative to |v1|·h: a quarter of an ulp of 1.
const QUADRATURE_TARGET: f64 = 1.0 / (1u64 << 56) as f64;

/// Which rule a sample used (for tests and diagnostics).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct HeldRule {
    /// Gauss–Legendre points per part.
    pub points: usize,
    /// Equal parts of the sample (1 unless more than 8 points would be needed).
    pub parts: usize,
}

/// The held-input flow over one sample of length h, tabulated for one disturbance.
#[derive(Clone, Debug, PartialEq)]
pub struct HeldFlow {
    h: f64,
    offset: f64,
    sinusoids: [(f64, f64, f64); MAX_HELD_SINUSOIDS],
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
}

/// aⱼ(1 − cos ωτ)/ω and aⱼ sin(ωτ)/ω, without cancellation, and their limits at ω = 0.
fn factors(a: f64, w: f64, tau: f64) -> (f64, f64) {
    if w == 0.0 {
        return (0.0, a * tau);
    }
    let s = Float::sin(0.5 * w * tau);
    (a * 2.0 * s * s / w, a * Float::sin(w * tau) / w)
}

fn first_node(n: usize) -> usize {
    n * (n - 1) / 2
}

impl HeldFlow {
    /// Tabulate the flow for samples of `h` seconds under d(t) = `offset` +
    /// Σ a sin(ω t + φ) over `sinusoids` = [(a, ω, φ), …].
    ///
    /// # Errors
    /// [`ModelError::NonFinite`] (`h`, `offset`, `sinusoids`) for a non-finite value or
    /// h ≤ 0; [`ModelError::OutOfRange`] (`sinusoids`) for more than
    /// [`MAX_HELD_SINUSOIDS`].
    pub fn new(h: f64, offset: f64, sinusoids: &[(f64, f64, f64)]) -> Result<Self, ModelError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(ModelError::NonFinite { field: "h" });
        }
        if !offset.is_finite() {
            return Err(ModelError::NonFinite { field: "offset" });
        }
        if sinusoids.len() > MAX_HELD_SINUSOIDS {
            return Err(ModelError::OutOfRange {
                field: "sinusoids",
                value: sinusoids.len() as f64,
                range: "0 to 8",
            });
        }
        let mut list = [(0.0, 0.0, 0.0); MAX_HELD_SINUSOIDS];
        let (mut amplitude, mut frequency) = (Float::abs(offset), 0.0f64);
        for (slot, &(a, w, p)) in list.iter_mut().zip(sinusoids) {
            if !(a.is_finite() && w.is_finite() && p.is_finite()) {
                return Err(ModelError::NonFinite { field: "sinusoids" });
            }
            *slot = (a, w, p);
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
                for (c, &(a, w, _)) in coef[k].iter_mut().zip(&list[..sinusoids.len()]) {
                    *c = factors(a, w, tau[k]);
                }
            }
        }
        let mut end = [(0.0, 0.0); MAX_HELD_SINUSOIDS];
        for (c, &(a, w, _)) in end.iter_mut().zip(&list[..sinusoids.len()]) {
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
        })
    }

    /// The sample length h, s.
    pub fn h(&self) -> f64 {
        self.h
    }

    /// The rule a sample with this v2 uses.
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

    /// The state after one sample from `q` at time `t` with `v` held.
    #[inline]
    pub fn advance(&self, q: &Euler, t: f64, v: EulerInput) -> Euler {
        let mut phase = [(0.0, 0.0); MAX_HELD_SINUSOIDS];
        for (ph, &(_, w, p)) in phase.iter_mut().zip(&self.sinusoids[..self.count]) {
            *ph = Float::sin_cos(w * t + p);
        }
        let phase = &phase[..self.count];
        let d_integral = |tau: f64, coef: &[(f64, f64)]| {
            let mut d = self.offset * tau;
            for (&(s, c), &(a, b)) in phase.iter().zip(coef) {
                d += c * a + s * b;
            }
            d
        };
        let beta_at = |tau: f64, coef: &[(f64, f64)]| q.beta + v.v2 * tau + d_integral(tau, coef);
        let rule = self.rule(v.v2);
        let integral = if rule.parts == 1 {
            let k0 = first_node(rule.points);
            let mut sum = 0.0;
            for k in k0..k0 + rule.points {
                sum += self.weight[k] * Float::sin(beta_at(self.tau[k], &self.coef[k]));
            }
            sum
        } else {
            self.split_integral(q.beta, t, v.v2, rule.parts)
        };
        Euler::new(
            q.alpha + v.v1 * self.h,
            beta_at(self.h, &self.end),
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
                for &(a, w, p) in &self.sinusoids[..self.count] {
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
    fn reference(
        q: &Euler,
        t: f64,
        h: f64,
        v: EulerInput,
        offset: f64,
        s: &[(f64, f64, f64)],
    ) -> Euler {
        let g = GaussLegendre::new(16).unwrap();
        let d = |t: f64| {
            offset
                + s.iter()
                    .map(|&(a, w, p)| a * (w * t + p).sin())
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
            (0.2, 1.0, 0.3),
            (0.05, 5.0, 2.0),
            (0.01, 0.0, 1.0),
            (0.03, -3.0, 0.0),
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
        let f = HeldFlow::new(1e-3, 0.0, &[(0.2, 1.0, 0.0)]).unwrap();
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

    #[test]
    fn refuses_bad_input() {
        assert!(HeldFlow::new(0.0, 0.0, &[]).is_err());
        assert!(HeldFlow::new(1e-3, f64::NAN, &[]).is_err());
        assert!(HeldFlow::new(1e-3, 0.0, &[(1.0, f64::INFINITY, 0.0)]).is_err());
        assert!(HeldFlow::new(1e-3, 0.0, &[(0.0, 0.0, 0.0); 9]).is_err());
    }
}

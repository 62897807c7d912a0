//! The chain form (eqs. 17–18) and the maps to and from the Euler kinematics.

use nswrist_geometry::Euler;
#[cfg(not(feature = "std"))]
use num_traits::Float as _;
use serde::{Deserialize, Serialize};

use crate::{EulerInput, ModelError};

/// A state of the chain form (eq. 18): z = (α, sin β, γ).
///
/// The same type carries the error coordinates of [`ChainGoal`](crate::ChainGoal), which
/// obey the same chain form.
///
/// ```
/// use nswrist_model::ChainState;
/// // The paper's start (eq. 25) in chain coordinates: (1, sin 0.5, 0.1).
/// let z = ChainState::new(1.0, 0.5f64.sin(), 0.1);
/// assert!((z.to_euler().unwrap().beta - 0.5).abs() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ChainState {
    /// z1 = α, rad.
    pub z1: f64,
    /// z2 = sin β, dimensionless, in (−1, 1).
    pub z2: f64,
    /// z3 = γ, rad.
    pub z3: f64,
}

/// The inputs of the chain form: u1 = v1 (rad/s), u2 = cos β · v2 (1/s).
///
/// ```
/// use nswrist_model::{ChainInput, EulerInput};
/// // At β = π/3, cos β = 1/2: u2 is half of v2.
/// let u = ChainInput::from_euler_input(EulerInput::new(0.2, 1.0), std::f64::consts::FRAC_PI_3)
///     .unwrap();
/// assert!((u.u1 - 0.2).abs() < 1e-16 && (u.u2 - 0.5).abs() < 1e-15);
/// ```
///
/// Reference: eq. 17.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ChainInput {
    /// u1 = v1 = α̇, rad/s.
    pub u1: f64,
    /// u2 = cos β · v2 = ż2, 1/s.
    pub u2: f64,
}

impl ChainInput {
    /// Inputs (u1, u2).
    ///
    /// ```
    /// use nswrist_model::ChainInput;
    /// let u = ChainInput::new(0.2, -0.3); // u1 rad/s, u2 1/s
    /// assert_eq!((u.u1, u.u2), (0.2, -0.3));
    /// ```
    pub const fn new(u1: f64, u2: f64) -> Self {
        Self { u1, u2 }
    }

    /// No motion.
    pub const ZERO: Self = Self::new(0.0, 0.0);

    /// u1 = v1, u2 = cos β · v2 at the angle `beta` (rad).
    ///
    /// # Errors
    /// [`ModelError::BetaOutOfChart`] (field `beta`) when |β| ≥ π/2 or β is not finite.
    ///
    /// ```
    /// use nswrist_model::{ChainInput, EulerInput, ModelError};
    /// let v = EulerInput::new(0.1, 0.4);
    /// let u = ChainInput::from_euler_input(v, 0.5).unwrap();
    /// assert!((u.u2 - 0.5f64.cos() * 0.4).abs() < 1e-16);
    /// assert!(matches!(
    ///     ChainInput::from_euler_input(v, 1.6),
    ///     Err(ModelError::BetaOutOfChart { field: "beta", .. })
    /// ));
    /// ```
    ///
    /// Reference: eq. 17.
    pub fn from_euler_input(v: EulerInput, beta: f64) -> Result<Self, ModelError> {
        let cb = cos_beta_checked(beta)?;
        Ok(Self::new(v.v1, cb * v.v2))
    }

    /// Back to the Euler inputs: v1 = u1, v2 = u2 / cos β at the angle `beta` (rad).
    ///
    /// # Errors
    /// [`ModelError::BetaOutOfChart`] (field `beta`) when |β| ≥ π/2 or β is not finite.
    ///
    /// ```
    /// use nswrist_model::{ChainInput, EulerInput};
    /// // The round trip through eq. 17.
    /// let v = EulerInput::new(0.1, 0.4);
    /// let back = ChainInput::from_euler_input(v, 0.5).unwrap().to_euler_input(0.5).unwrap();
    /// assert!((back.v2 - 0.4).abs() < 1e-15 && back.v1 == 0.1);
    /// ```
    ///
    /// Reference: eq. 17 inverted.
    pub fn to_euler_input(self, beta: f64) -> Result<EulerInput, ModelError> {
        let cb = cos_beta_checked(beta)?;
        Ok(EulerInput::new(self.u1, self.u2 / cb))
    }
}

/// cos β, refusing |β| ≥ π/2 (where cos β ≤ 0 or u2 / cos β blows up) and NaN.
fn cos_beta_checked(beta: f64) -> Result<f64, ModelError> {
    beta_in_chart(beta)?;
    Ok(beta.cos())
}

/// Refuse |β| ≥ π/2 and NaN. Inside, cos β > 0: the largest `f64` below
/// `FRAC_PI_2` has cos ≈ 2.8e-16 (tested), so the chart needs no cosine to check.
fn beta_in_chart(beta: f64) -> Result<(), ModelError> {
    if beta.abs() < core::f64::consts::FRAC_PI_2 {
        Ok(())
    } else {
        // NaN fails the comparison too; ±inf is caught here as well.
        Err(ModelError::BetaOutOfChart {
            field: "beta",
            value: beta,
        })
    }
}

impl ChainState {
    /// The state (z1, z2, z3).
    ///
    /// ```
    /// use nswrist_model::ChainState;
    /// assert_eq!(ChainState::new(0.0, 0.0, 0.0), ChainState::ZERO);
    /// ```
    pub const fn new(z1: f64, z2: f64, z3: f64) -> Self {
        Self { z1, z2, z3 }
    }

    /// The origin z = 0 (the home orientation).
    pub const ZERO: Self = Self::new(0.0, 0.0, 0.0);

    /// z = (α, sin β, γ).
    ///
    /// # Errors
    /// [`ModelError::NonFinite`] naming the angle, or [`ModelError::BetaOutOfChart`]
    /// (field `beta`) when |β| ≥ π/2.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_model::ChainState;
    /// let z = ChainState::from_euler(&Euler::new(1.0, 0.5, 0.1)).unwrap();
    /// assert!((z.z2 - 0.4794).abs() < 1e-4); // sin 0.5
    /// ```
    ///
    /// Reference: eq. 17.
    pub fn from_euler(q: &Euler) -> Result<Self, ModelError> {
        finite("alpha", q.alpha)?;
        finite("beta", q.beta)?;
        finite("gamma", q.gamma)?;
        beta_in_chart(q.beta)?;
        Ok(Self::new(q.alpha, q.beta.sin(), q.gamma))
    }

    /// Back to (α, β, γ) = (z1, asin z2, z3).
    ///
    /// # Errors
    /// [`ModelError::NonFinite`] naming the coordinate, or [`ModelError::Z2OutOfChart`]
    /// (field `z2`) when |z2| ≥ 1.
    ///
    /// ```
    /// use nswrist_model::{ChainState, ModelError};
    /// let q = ChainState::new(1.0, 0.5, 0.1).to_euler().unwrap();
    /// assert!((q.beta - std::f64::consts::FRAC_PI_6).abs() < 1e-15); // asin 0.5
    /// assert!(matches!(
    ///     ChainState::new(0.0, 1.0, 0.0).to_euler(),
    ///     Err(ModelError::Z2OutOfChart { field: "z2", .. })
    /// ));
    /// ```
    ///
    /// Reference: eq. 17 inverted.
    pub fn to_euler(&self) -> Result<Euler, ModelError> {
        finite("z1", self.z1)?;
        finite("z2", self.z2)?;
        finite("z3", self.z3)?;
        if self.z2.abs() >= 1.0 {
            return Err(ModelError::Z2OutOfChart {
                field: "z2",
                value: self.z2,
            });
        }
        Ok(Euler::new(self.z1, self.z2.asin(), self.z3))
    }

    /// The chain-form vector field ż = (u1, u2, z2·u1).
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_model::{ChainInput, ChainState, EulerInput, euler_rates};
    /// // Against eq. 16 through eq. 17: ż3 = γ̇ = sin β·v1.
    /// let q = Euler::new(0.3, 0.5, 0.1);
    /// let (v1, v2) = (0.2, 0.7);
    /// let z = ChainState::from_euler(&q).unwrap();
    /// let zdot = z.derivative(ChainInput::new(v1, 0.5f64.cos() * v2));
    /// let qdot = euler_rates(&q, EulerInput::new(v1, v2));
    /// assert!((zdot.z3 - qdot[2]).abs() < 1e-16 && zdot.z1 == qdot[0]);
    /// ```
    ///
    /// Reference: eq. 18.
    pub fn derivative(&self, u: ChainInput) -> Self {
        Self::new(u.u1, u.u2, self.z2 * u.u1)
    }

    /// As `[z1, z2, z3]`.
    ///
    /// ```
    /// use nswrist_model::ChainState;
    /// assert_eq!(ChainState::new(1.0, 0.5, 0.1).to_array(), [1.0, 0.5, 0.1]);
    /// ```
    pub const fn to_array(self) -> [f64; 3] {
        [self.z1, self.z2, self.z3]
    }

    /// The largest of |z1|, |z2|, |z3|.
    ///
    /// ```
    /// use nswrist_model::ChainState;
    /// assert_eq!(ChainState::new(0.1, -0.7, 0.3).max_abs(), 0.7);
    /// ```
    pub fn max_abs(&self) -> f64 {
        self.z1.abs().max(self.z2.abs()).max(self.z3.abs())
    }
}

/// The largest |sin²β + cos²β − 1| that [`ChartPoint::with_trig`] accepts.
pub const TRIG_CONSISTENCY: f64 = 1e-12;

/// An orientation inside the chart of the chain form (finite angles, |β| < π/2) with
/// sin β and cos β computed once: the chain state's z2 = sin β, the input map's
/// v2 = u2 / cos β (eq. 17) and the exact flow's γ quadrature all read the same pair, so
/// a sample of the closed loop takes one `sin_cos` of β instead of one per use.
///
/// A `ChartPoint` that exists is inside the chart, so cos β > 0.
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_model::{ChainInput, ChainState, ChartPoint};
/// let q = Euler::new(1.0, 0.5, 0.1);
/// let p = ChartPoint::new(&q).unwrap();
/// assert_eq!(p.chain_state(), ChainState::from_euler(&q).unwrap());
/// let u = ChainInput::new(0.2, 0.3);
/// assert_eq!(u.to_euler_input_at(&p), u.to_euler_input(q.beta).unwrap());
/// assert!(ChartPoint::new(&Euler::new(0.0, 1.6, 0.0)).is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChartPoint {
    euler: Euler,
    sin_beta: f64,
    cos_beta: f64,
}

impl ChartPoint {
    /// The point at `q`, with its sin β and cos β.
    ///
    /// # Errors
    /// As [`ChainState::from_euler`]: [`ModelError::NonFinite`] naming the angle, or
    /// [`ModelError::BetaOutOfChart`] (field `beta`) when |β| ≥ π/2.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_model::ChartPoint;
    /// let p = ChartPoint::new(&Euler::new(1.0, 0.5, 0.1)).unwrap();
    /// assert_eq!((p.sin_beta(), p.cos_beta()), 0.5f64.sin_cos());
    /// ```
    pub fn new(q: &Euler) -> Result<Self, ModelError> {
        finite("alpha", q.alpha)?;
        finite("beta", q.beta)?;
        finite("gamma", q.gamma)?;
        beta_in_chart(q.beta)?;
        let (sin_beta, cos_beta) = q.beta.sin_cos();
        Ok(Self {
            euler: *q,
            sin_beta,
            cos_beta,
        })
    }

    /// The point at `q` with a sin β and cos β the caller already has, for instance
    /// propagated from the last sample by [`HeldFlow::advance_at`](crate::HeldFlow::advance_at)
    /// (the closed loop recomputes them exactly every few samples). They are checked
    /// to be finite, cos β > 0 and sin²β + cos²β = 1 within [`TRIG_CONSISTENCY`];
    /// that they belong to this β (to round-off) is the caller's promise.
    ///
    /// # Errors
    /// As [`ChartPoint::new`], and [`ModelError::OutOfRange`] naming `cos_beta` or
    /// `sin_beta` for a pair that fails the checks.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_model::{ChartPoint, ModelError};
    /// let q = Euler::new(1.0, 0.5, 0.1);
    /// let (sin_beta, cos_beta) = q.beta.sin_cos();
    /// let p = ChartPoint::with_trig(&q, sin_beta, cos_beta).unwrap();
    /// assert_eq!(p, ChartPoint::new(&q).unwrap());
    /// // A pair off the unit circle is refused, naming sin_beta.
    /// assert!(matches!(
    ///     ChartPoint::with_trig(&q, sin_beta + 1e-9, cos_beta),
    ///     Err(ModelError::OutOfRange { field: "sin_beta", .. })
    /// ));
    /// ```
    #[inline]
    pub fn with_trig(q: &Euler, sin_beta: f64, cos_beta: f64) -> Result<Self, ModelError> {
        finite("alpha", q.alpha)?;
        finite("beta", q.beta)?;
        finite("gamma", q.gamma)?;
        beta_in_chart(q.beta)?;
        // NaN fails both comparisons.
        if !(cos_beta > 0.0 && cos_beta <= 1.0 + TRIG_CONSISTENCY) {
            return Err(ModelError::OutOfRange {
                field: "cos_beta",
                value: cos_beta,
                range: "(0, 1]",
            });
        }
        let unit = (sin_beta * sin_beta + cos_beta * cos_beta - 1.0).abs();
        // NaN fails `<=`: refused too.
        if unit.is_nan() || unit > TRIG_CONSISTENCY {
            return Err(ModelError::OutOfRange {
                field: "sin_beta",
                value: sin_beta,
                range: "sin^2 + cos^2 = 1 within 1e-12",
            });
        }
        Ok(Self {
            euler: *q,
            sin_beta,
            cos_beta,
        })
    }

    /// The orientation (α, β, γ).
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_model::ChartPoint;
    /// let q = Euler::new(1.0, 0.5, 0.1);
    /// assert_eq!(ChartPoint::new(&q).unwrap().euler(), &q);
    /// ```
    pub const fn euler(&self) -> &Euler {
        &self.euler
    }

    /// sin β.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_model::ChartPoint;
    /// let p = ChartPoint::new(&Euler::new(0.0, std::f64::consts::FRAC_PI_6, 0.0)).unwrap();
    /// assert!((p.sin_beta() - 0.5).abs() < 1e-15);
    /// ```
    pub const fn sin_beta(&self) -> f64 {
        self.sin_beta
    }

    /// cos β, positive.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_model::ChartPoint;
    /// let p = ChartPoint::new(&Euler::new(0.0, -1.5, 0.0)).unwrap();
    /// assert!(p.cos_beta() > 0.0 && (p.cos_beta() - 1.5f64.cos()).abs() < 1e-16);
    /// ```
    pub const fn cos_beta(&self) -> f64 {
        self.cos_beta
    }

    /// z = (α, sin β, γ), the same bits as [`ChainState::from_euler`].
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_model::{ChainState, ChartPoint};
    /// let q = Euler::new(-0.4, 0.9, 2.0);
    /// let z = ChartPoint::new(&q).unwrap().chain_state();
    /// assert_eq!(z, ChainState::from_euler(&q).unwrap());
    /// ```
    ///
    /// Reference: eq. 17.
    pub const fn chain_state(&self) -> ChainState {
        ChainState::new(self.euler.alpha, self.sin_beta, self.euler.gamma)
    }
}

impl ChainInput {
    /// [`ChainInput::to_euler_input`] at a point already in the chart: v1 = u1,
    /// v2 = u2 / cos β. It cannot fail.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_model::{ChainInput, ChartPoint};
    /// let p = ChartPoint::new(&Euler::new(0.0, std::f64::consts::FRAC_PI_3, 0.0)).unwrap();
    /// let v = ChainInput::new(0.2, 0.5).to_euler_input_at(&p);
    /// assert!((v.v2 - 1.0).abs() < 1e-15); // 0.5 / cos 60°
    /// ```
    ///
    /// Reference: eq. 17 inverted.
    pub fn to_euler_input_at(self, p: &ChartPoint) -> EulerInput {
        EulerInput::new(self.u1, self.u2 / p.cos_beta)
    }
}

fn finite(field: &'static str, x: f64) -> Result<(), ModelError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(ModelError::NonFinite { field })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::euler_rates;
    use proptest::prelude::*;

    /// The shared sin β and cos β are the bits of `sin` and `cos` one at a time, so
    /// code that moves to `ChartPoint` computes exactly what it did before.
    #[test]
    fn chart_point_matches_the_separate_maps() {
        for i in 0..2001 {
            let beta = 0.9999 * core::f64::consts::FRAC_PI_2 * (f64::from(i) / 1000.0 - 1.0);
            let q = Euler::new(0.3 - beta, beta, 0.7 * beta);
            let p = ChartPoint::new(&q).unwrap();
            assert_eq!(p.chain_state(), ChainState::from_euler(&q).unwrap());
            assert_eq!(p.sin_beta().to_bits(), beta.sin().to_bits());
            assert_eq!(p.cos_beta().to_bits(), beta.cos().to_bits());
            assert!(p.cos_beta() > 0.0);
            let u = ChainInput::new(0.25 * beta, -1.5 + beta);
            assert_eq!(u.to_euler_input_at(&p), u.to_euler_input(beta).unwrap());
            assert_eq!(*p.euler(), q);
        }
    }

    #[test]
    fn chart_point_with_trig_checks_the_pair() {
        let q = Euler::new(0.1, 0.4, -0.2);
        let (s, c) = 0.4f64.sin_cos();
        let p = ChartPoint::with_trig(&q, s, c).unwrap();
        assert_eq!(p, ChartPoint::new(&q).unwrap());
        // A pair off by 1e-15 (propagated) is taken as given.
        let p = ChartPoint::with_trig(&q, s + 1e-15, c - 1e-15).unwrap();
        assert_eq!(p.sin_beta(), s + 1e-15);
        for (s2, c2, field) in [
            (s, -c, "cos_beta"),
            (s, 0.0, "cos_beta"),
            (s, f64::NAN, "cos_beta"),
            (f64::NAN, c, "sin_beta"),
            (s + 1e-9, c, "sin_beta"),
            (1.0, 1.0, "sin_beta"),
        ] {
            match ChartPoint::with_trig(&q, s2, c2) {
                Err(ModelError::OutOfRange { field: f, .. }) => assert_eq!(f, field),
                other => panic!("({s2}, {c2}): {other:?}"),
            }
        }
        assert!(matches!(
            ChartPoint::with_trig(&Euler::new(0.0, 2.0, 0.0), s, c),
            Err(ModelError::BetaOutOfChart { .. })
        ));
    }

    #[test]
    fn chart_point_refuses_what_from_euler_refuses() {
        for q in [
            Euler::new(f64::NAN, 0.1, 0.0),
            Euler::new(0.0, f64::INFINITY, 0.0),
            Euler::new(0.0, 0.1, f64::NAN),
            Euler::new(0.0, core::f64::consts::FRAC_PI_2, 0.0),
            Euler::new(0.0, -2.0, 0.0),
        ] {
            assert_eq!(
                ChartPoint::new(&q).unwrap_err(),
                ChainState::from_euler(&q).unwrap_err()
            );
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256,
            rng_seed: proptest::test_runner::RngSeed::Fixed(51),
            ..ProptestConfig::default()
        })]
        #[test]
        fn state_map_round_trips(a in -3.0..3.0f64, b in -1.55..1.55f64, g in -3.0..3.0f64) {
            let q = Euler::new(a, b, g);
            let back = ChainState::from_euler(&q).unwrap().to_euler().unwrap();
            prop_assert!((back.alpha - a).abs() < 1e-15);
            prop_assert!((back.beta - b).abs() < 1e-12);
            prop_assert!((back.gamma - g).abs() < 1e-15);
        }

        #[test]
        fn input_map_round_trips(b in -1.55..1.55f64, v1 in -5.0..5.0f64, v2 in -5.0..5.0f64) {
            let v = EulerInput::new(v1, v2);
            let u = ChainInput::from_euler_input(v, b).unwrap();
            prop_assert_eq!(u.u1, v1);
            let back = u.to_euler_input(b).unwrap();
            prop_assert!((back.v2 - v2).abs() <= 1e-14 * v2.abs().max(1.0));
        }

        /// Along any admissible motion q̇ = G v, the chain coordinates move by eq. 18.
        #[test]
        fn chain_form_matches_finite_difference_of_the_map(
            a in -3.0..3.0f64, b in -1.4..1.4f64, g in -3.0..3.0f64,
            v1 in -2.0..2.0f64, v2 in -2.0..2.0f64,
        ) {
            let q = Euler::new(a, b, g);
            let v = EulerInput::new(v1, v2);
            let qd = euler_rates(&q, v);
            let h = 1e-6;
            let at = |s: f64| ChainState::from_euler(&Euler::new(
                a + s * qd.x, b + s * qd.y, g + s * qd.z)).unwrap();
            let (p, m) = (at(h), at(-h));
            let fd = [(p.z1 - m.z1) / (2.0 * h), (p.z2 - m.z2) / (2.0 * h), (p.z3 - m.z3) / (2.0 * h)];
            let u = ChainInput::from_euler_input(v, b).unwrap();
            let zd = ChainState::from_euler(&q).unwrap().derivative(u).to_array();
            for i in 0..3 {
                prop_assert!((fd[i] - zd[i]).abs() < 1e-8, "component {i}: {} vs {}", fd[i], zd[i]);
            }
        }
    }

    #[test]
    fn out_of_chart_values_are_refused_naming_the_field() {
        let half_pi = std::f64::consts::FRAC_PI_2;
        for b in [half_pi, -half_pi, 2.0] {
            assert_eq!(
                ChainState::from_euler(&Euler::new(0.0, b, 0.0)),
                Err(ModelError::BetaOutOfChart {
                    field: "beta",
                    value: b
                })
            );
            assert!(matches!(
                ChainInput::ZERO.to_euler_input(b),
                Err(ModelError::BetaOutOfChart { field: "beta", .. })
            ));
            assert!(matches!(
                ChainInput::from_euler_input(EulerInput::default(), b),
                Err(ModelError::BetaOutOfChart { field: "beta", .. })
            ));
        }
        for z2 in [1.0, -1.0, 1.5] {
            assert!(matches!(
                ChainState::new(0.0, z2, 0.0).to_euler(),
                Err(ModelError::Z2OutOfChart { field: "z2", .. })
            ));
        }
        assert_eq!(
            ChainState::from_euler(&Euler::new(0.0, 0.0, f64::NAN)),
            Err(ModelError::NonFinite { field: "gamma" })
        );
        // The input maps have no finiteness check of their own: NaN and ±inf fail the chart.
        for b in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(ChainInput::ZERO.to_euler_input(b).is_err());
            assert!(ChainInput::from_euler_input(EulerInput::default(), b).is_err());
        }
    }

    /// The chart test `|β| < FRAC_PI_2` alone guarantees cos β > 0, so the input maps never
    /// divide by zero or flip sign: the largest admissible β, and its negative, have a
    /// positive cosine, and the map at the edge agrees with the cosine computed directly.
    #[test]
    fn cosine_is_positive_at_the_edge_of_the_chart() {
        let edge = std::f64::consts::FRAC_PI_2.next_down();
        for b in [edge, -edge] {
            let cb = b.cos();
            assert!(cb > 0.0 && cb < 1e-15, "cos({b}) = {cb}");
            let v = ChainInput::new(0.0, cb).to_euler_input(b).unwrap();
            assert_eq!(v.v2, 1.0);
            assert!(ChainState::from_euler(&Euler::new(0.0, b, 0.0)).is_ok());
        }
    }
}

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
    /// Reference: eq. 18.
    pub fn derivative(&self, u: ChainInput) -> Self {
        Self::new(u.u1, u.u2, self.z2 * u.u1)
    }

    /// As `[z1, z2, z3]`.
    pub const fn to_array(self) -> [f64; 3] {
        [self.z1, self.z2, self.z3]
    }

    /// The largest of |z1|, |z2|, |z3|.
    pub fn max_abs(&self) -> f64 {
        self.z1.abs().max(self.z2.abs()).max(self.z3.abs())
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

    proptest! {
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

//! Error coordinates for regulation to a non-zero goal (Remark 1).

use nswrist_geometry::Euler;
use serde::{Deserialize, Serialize};

use crate::{ChainState, ModelError};

/// A goal z_d of the chain form and the error coordinates about it.
///
/// ```text
/// e1 = z1 − z1d
/// e2 = z2 − z2d
/// e3 = z3 − z3d − z2d·(z1 − z1d)
/// ```
///
/// The error coordinates are again in chain form with the same inputs:
/// ė1 = u1, ė2 = u2, ė3 = (z2 − z2d)·u1 = e2·u1. So every chain-form controller that
/// regulates to zero regulates to z_d when fed e instead of z. They are returned as a
/// [`ChainState`] for that reason.
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_model::{ChainGoal, ChainState};
/// let goal = ChainGoal::new(&Euler::new(0.3, -0.2, 0.4)).unwrap();
/// let at_goal = ChainState::from_euler(&Euler::new(0.3, -0.2, 0.4)).unwrap();
/// assert!(goal.error(&at_goal).max_abs() < 1e-16);
/// ```
///
/// Reference: Remark 1 (the technique of the paper's ref. \[9\]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ChainGoal {
    zd: ChainState,
}

impl ChainGoal {
    /// The goal of an absolute orientation.
    ///
    /// # Errors
    /// As [`ChainState::from_euler`]: a non-finite angle or |β| ≥ π/2.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_model::ChainGoal;
    /// assert!(ChainGoal::new(&Euler::new(0.3, -0.2, 0.4)).is_ok());
    /// assert!(ChainGoal::new(&Euler::new(0.0, 1.6, 0.0)).is_err()); // beyond the chart
    /// ```
    pub fn new(goal: &Euler) -> Result<Self, ModelError> {
        Ok(Self {
            zd: ChainState::from_euler(goal)?,
        })
    }

    /// The goal z = 0 (home).
    pub const ORIGIN: Self = Self {
        zd: ChainState::ZERO,
    };

    /// The goal in chain coordinates.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_model::ChainGoal;
    /// let zd = ChainGoal::new(&Euler::new(0.3, -0.2, 0.4)).unwrap().chain();
    /// assert_eq!((zd.z1, zd.z2, zd.z3), (0.3, (-0.2f64).sin(), 0.4));
    /// ```
    pub const fn chain(&self) -> ChainState {
        self.zd
    }

    /// Error coordinates e of the absolute chain state z.
    ///
    /// ```
    /// use nswrist_model::{ChainGoal, ChainInput, ChainState};
    /// // The error obeys the chain form with the same inputs: ė3 = e2·u1. Check it by
    /// // a central difference along the chain flow.
    /// let goal = ChainGoal::new(&nswrist_geometry::Euler::new(0.3, -0.2, 0.4)).unwrap();
    /// let (z, u, h) = (ChainState::new(0.8, 0.1, -0.5), ChainInput::new(0.7, -0.4), 1e-6);
    /// let moved = |s: f64| {
    ///     let d = z.derivative(u);
    ///     goal.error(&ChainState::new(z.z1 + s * d.z1, z.z2 + s * d.z2, z.z3 + s * d.z3))
    /// };
    /// let e3_rate = (moved(h).z3 - moved(-h).z3) / (2.0 * h);
    /// assert!((e3_rate - goal.error(&z).z2 * u.u1).abs() < 1e-9);
    /// ```
    pub fn error(&self, z: &ChainState) -> ChainState {
        let e1 = z.z1 - self.zd.z1;
        ChainState::new(e1, z.z2 - self.zd.z2, z.z3 - self.zd.z3 - self.zd.z2 * e1)
    }

    /// The absolute chain state z of the error coordinates e (inverse of [`Self::error`]).
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_model::{ChainGoal, ChainState};
    /// let goal = ChainGoal::new(&Euler::new(0.3, -0.2, 0.4)).unwrap();
    /// let z = ChainState::new(0.8, 0.1, -0.5);
    /// let back = goal.absolute(&goal.error(&z));
    /// assert!((back.z3 - z.z3).abs() < 1e-16 && back.z1 == z.z1);
    /// ```
    pub fn absolute(&self, e: &ChainState) -> ChainState {
        ChainState::new(
            e.z1 + self.zd.z1,
            e.z2 + self.zd.z2,
            e.z3 + self.zd.z3 + self.zd.z2 * e.z1,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ChainInput;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256,
            rng_seed: proptest::test_runner::RngSeed::Fixed(53),
            ..ProptestConfig::default()
        })]
        #[test]
        fn error_coordinates_round_trip(
            a in -1.5..1.5f64, b in -1.5..1.5f64, g in -3.0..3.0f64,
            z1 in -1.5..1.5f64, z2 in -0.99..0.99f64, z3 in -3.0..3.0f64,
        ) {
            let goal = ChainGoal::new(&Euler::new(a, b, g)).unwrap();
            let z = ChainState::new(z1, z2, z3);
            let back = goal.absolute(&goal.error(&z));
            prop_assert!((back.z1 - z1).abs() < 1e-14);
            prop_assert!((back.z2 - z2).abs() < 1e-14);
            prop_assert!((back.z3 - z3).abs() < 1e-14);
        }

        /// ė along the chain form of z equals the chain form of e: (u1, u2, e2·u1).
        #[test]
        fn error_coordinates_are_in_chain_form(
            a in -1.5..1.5f64, b in -1.5..1.5f64, g in -3.0..3.0f64,
            z1 in -1.5..1.5f64, z2 in -0.99..0.99f64, z3 in -3.0..3.0f64,
            u1 in -2.0..2.0f64, u2 in -2.0..2.0f64,
        ) {
            let goal = ChainGoal::new(&Euler::new(a, b, g)).unwrap();
            let z = ChainState::new(z1, z2, z3);
            let u = ChainInput::new(u1, u2);
            let zd = z.derivative(u);
            let h = 1e-6;
            let at = |s: f64| goal.error(&ChainState::new(z1 + s * zd.z1, z2 + s * zd.z2, z3 + s * zd.z3));
            let (p, m) = (at(h), at(-h));
            let fd = [(p.z1 - m.z1) / (2.0 * h), (p.z2 - m.z2) / (2.0 * h), (p.z3 - m.z3) / (2.0 * h)];
            let e = goal.error(&z);
            let chain = e.derivative(u).to_array();
            for i in 0..3 {
                prop_assert!((fd[i] - chain[i]).abs() < 1e-8, "component {i}: {} vs {}", fd[i], chain[i]);
            }
        }
    }

    #[test]
    fn naive_differences_are_not_in_chain_form() {
        // Without the −z2d·(z1 − z1d) term, ė3 = z2·u1 ≠ e2·u1 when z2d ≠ 0.
        let goal = ChainGoal::new(&Euler::new(0.3, -0.2, 0.4)).unwrap();
        let z = ChainState::new(1.0, 0.4, 0.1);
        let u = ChainInput::new(1.0, 0.0);
        let naive_rate = z.derivative(u).z3; // d/dt (z3 − z3d)
        let e = goal.error(&z);
        assert!((naive_rate - e.derivative(u).z3).abs() > 0.19);
    }
}

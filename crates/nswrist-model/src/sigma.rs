//! The σ-process coordinates (eq. 19) and their closed-loop dynamics (eq. 20, corrected).

use serde::{Deserialize, Serialize};

use crate::{ChainState, ModelError};

/// σ-process coordinates w = (z1, z3/z1, z2) of a chain-form state.
///
/// ```
/// use nswrist_model::{ChainState, SigmaState};
/// let z = ChainState::new(2.0, 0.3, 0.5);
/// let w = SigmaState::from_chain(&z).unwrap();
/// assert_eq!(w.to_chain(), z);
/// ```
///
/// Reference: eq. 19.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SigmaState {
    /// w1 = z1, rad.
    pub w1: f64,
    /// w2 = z3 / z1, dimensionless.
    pub w2: f64,
    /// w3 = z2, dimensionless.
    pub w3: f64,
}

impl SigmaState {
    /// w1 = z1, w2 = z3/z1, w3 = z2.
    ///
    /// # Errors
    /// [`ModelError::SigmaSingular`] (field `z1`) when z1 = 0 or z3/z1 is not finite
    /// (z1 so small that the quotient overflows), [`ModelError::NonFinite`] for NaN input.
    ///
    /// ```
    /// use nswrist_model::{ChainState, SigmaState};
    /// let w = SigmaState::from_chain(&ChainState::new(2.0, 0.3, 0.5)).unwrap();
    /// assert_eq!((w.w1, w.w2, w.w3), (2.0, 0.25, 0.3));
    /// assert!(SigmaState::from_chain(&ChainState::new(0.0, 0.3, 0.5)).is_err());
    /// ```
    ///
    /// Reference: eq. 19.
    pub fn from_chain(z: &ChainState) -> Result<Self, ModelError> {
        for (field, x) in [("z1", z.z1), ("z2", z.z2), ("z3", z.z3)] {
            if !x.is_finite() {
                return Err(ModelError::NonFinite { field });
            }
        }
        let w2 = z.z3 / z.z1;
        if z.z1 == 0.0 || !w2.is_finite() {
            return Err(ModelError::SigmaSingular {
                field: "z1",
                value: z.z1,
            });
        }
        Ok(Self {
            w1: z.z1,
            w2,
            w3: z.z2,
        })
    }

    /// Back to the chain form: z = (w1, w3, w1·w2).
    ///
    /// ```
    /// use nswrist_model::{ChainState, SigmaState};
    /// let w = SigmaState { w1: 2.0, w2: 0.25, w3: 0.3 };
    /// assert_eq!(w.to_chain(), ChainState::new(2.0, 0.3, 0.5));
    /// ```
    pub fn to_chain(&self) -> ChainState {
        ChainState::new(self.w1, self.w3, self.w1 * self.w2)
    }

    /// The σ-process dynamics under u1 = −k·z1 (k in 1/s) and a free u2 (1/s),
    /// **as corrected in the errata**:
    ///
    /// ```text
    /// ẇ1 = −k·w1
    /// ẇ2 =  k·w2 − k·w3      (the paper prints k·w1 − k·w2, which is wrong)
    /// ẇ3 =  u2
    /// ```
    ///
    /// Derivation: ẇ2 = ż3/z1 − z3·ż1/z1² = (z2·u1 − w2·u1)/z1 = −k·z2 + k·w2.
    ///
    /// ```
    /// use nswrist_model::{ChainInput, ChainState, SigmaState};
    /// // Against the chain form by the chain rule, ẇ2 = d(z3/z1)/dt; the printed
    /// // k·w1 − k·w2 (errata) would give a different number here.
    /// let (k, u2, z) = (2.0, 0.4, ChainState::new(0.8, 0.3, -0.2));
    /// let zdot = z.derivative(ChainInput::new(-k * z.z1, u2));
    /// let w2_rate = zdot.z3 / z.z1 - z.z3 * zdot.z1 / (z.z1 * z.z1);
    /// let w = SigmaState::from_chain(&z).unwrap();
    /// let wdot = w.derivative(k, u2);
    /// assert!((wdot.w2 - w2_rate).abs() < 1e-15);
    /// assert!((k * w.w1 - k * w.w2 - w2_rate).abs() > 0.1);
    /// ```
    ///
    /// Reference: eq. 20 (corrected).
    pub fn derivative(&self, k: f64, u2: f64) -> Self {
        Self {
            w1: -k * self.w1,
            w2: k * self.w2 - k * self.w3,
            w3: u2,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ChainInput;

    /// RK4 of the chain form under u1 = −k z1 and u2 = 0.3 cos t.
    fn trajectory(k: f64, z0: ChainState, dt: f64, n: usize) -> Vec<(f64, ChainState)> {
        let input = |t: f64, z: &ChainState| ChainInput::new(-k * z.z1, 0.3 * t.cos());
        let f = |t: f64, z: &ChainState| z.derivative(input(t, z));
        let add = |z: &ChainState, d: &ChainState, s: f64| {
            ChainState::new(z.z1 + s * d.z1, z.z2 + s * d.z2, z.z3 + s * d.z3)
        };
        let mut out = vec![(0.0, z0)];
        let mut z = z0;
        for i in 0..n {
            let t = i as f64 * dt;
            let k1 = f(t, &z);
            let k2 = f(t + dt / 2.0, &add(&z, &k1, dt / 2.0));
            let k3 = f(t + dt / 2.0, &add(&z, &k2, dt / 2.0));
            let k4 = f(t + dt, &add(&z, &k3, dt));
            z = ChainState::new(
                z.z1 + dt / 6.0 * (k1.z1 + 2.0 * k2.z1 + 2.0 * k3.z1 + k4.z1),
                z.z2 + dt / 6.0 * (k1.z2 + 2.0 * k2.z2 + 2.0 * k3.z2 + k4.z2),
                z.z3 + dt / 6.0 * (k1.z3 + 2.0 * k2.z3 + 2.0 * k3.z3 + k4.z3),
            );
            out.push((t + dt, z));
        }
        out
    }

    #[test]
    fn corrected_eq20_matches_numerical_derivative_and_printed_one_does_not() {
        let k = 0.5;
        let dt = 1e-3;
        let traj = trajectory(k, ChainState::new(1.0, 0.5, 0.1), dt, 3000);
        let w: Vec<SigmaState> = traj
            .iter()
            .map(|(_, z)| SigmaState::from_chain(z).unwrap())
            .collect();
        let (mut worst_corrected, mut worst_printed) = (0.0f64, 0.0f64);
        for i in 1..w.len() - 1 {
            let fd = (w[i + 1].w2 - w[i - 1].w2) / (2.0 * dt);
            let u2 = 0.3 * traj[i].0.cos();
            let corrected = w[i].derivative(k, u2).w2;
            let printed = k * w[i].w1 - k * w[i].w2;
            worst_corrected = worst_corrected.max((fd - corrected).abs());
            worst_printed = worst_printed.max((fd - printed).abs());
            // ẇ1 and ẇ3 as well.
            let fd1 = (w[i + 1].w1 - w[i - 1].w1) / (2.0 * dt);
            let fd3 = (w[i + 1].w3 - w[i - 1].w3) / (2.0 * dt);
            assert!((fd1 - w[i].derivative(k, u2).w1).abs() < 1e-6);
            assert!((fd3 - u2).abs() < 1e-6);
        }
        assert!(
            worst_corrected < 1e-6,
            "corrected eq. 20 off by {worst_corrected}"
        );
        assert!(
            worst_printed > 0.3,
            "printed eq. 20 off by only {worst_printed}"
        );
    }

    #[test]
    fn round_trip_and_singularity() {
        let z = ChainState::new(-0.7, 0.2, 0.35);
        let back = SigmaState::from_chain(&z).unwrap().to_chain();
        assert!((back.z3 - z.z3).abs() < 1e-16 && back.z1 == z.z1 && back.z2 == z.z2);
        assert_eq!(
            SigmaState::from_chain(&ChainState::new(0.0, 0.1, 0.0)),
            Err(ModelError::SigmaSingular {
                field: "z1",
                value: 0.0
            })
        );
        assert!(matches!(
            SigmaState::from_chain(&ChainState::new(1e-320, 0.1, 1.0)),
            Err(ModelError::SigmaSingular { field: "z1", .. })
        ));
    }
}

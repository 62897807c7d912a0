//! From the chain-form controller's Euler inputs to the limb-rate command of the robot.

use nalgebra::{Rotation3, Vector2};
use nswrist_geometry::{Euler, Geometry};
use nswrist_kinematics::{Jacobian, limb_lengths};
use nswrist_model::{EulerInput, angular_velocity, flow};
use serde::{Deserialize, Serialize};

/// How the robot turns the held inputs v = (v1, v2) into the limb rates held over a sample
/// (`[actuator] command` in a scenario file: `exact` or `jacobian`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RateCommand {
    /// The secant over one sample: ḋ = (IK(q̂ ⊕ arc) − IK(q̂)) / Ts, where the arc is the
    /// exact motion of eq. 16 with v held ([`nswrist_model::flow`]) and IK is eq. 5. The
    /// limbs then end each sample where the chain model would put them.
    #[default]
    Exact,
    /// The tangent: ḋ = D⁻¹N·ω with ω = E·G·v at the estimate (eqs. 9–15). It differs
    /// from the secant by O(Ts), so the robot drifts from the chain model by O(Ts).
    Jacobian,
}

impl RateCommand {
    /// The limb rates ḋ (m/s) to hold over the next sample of `ts` seconds, from the
    /// estimate (its rotation and its Euler angles, the same pose) and the inputs `v`, on
    /// the `geometry` the controller knows. No allocation.
    ///
    /// ```
    /// use nswrist_control::RateCommand;
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_model::EulerInput;
    /// let (g, q) = (Geometry::default(), Euler::new(0.2, 0.1, 0.0));
    /// let v = EulerInput::new(0.1, -0.2);
    /// let exact = RateCommand::Exact.limb_rates(&g, &q.rotation(), &q, v, 1e-3);
    /// let tangent = RateCommand::Jacobian.limb_rates(&g, &q.rotation(), &q, v, 1e-3);
    /// // Secant and tangent agree to O(Ts).
    /// assert!((exact - tangent).amax() < 1e-3 * 0.1);
    /// ```
    ///
    /// Reference: eqs. 5, 9–16.
    pub fn limb_rates(
        &self,
        geometry: &Geometry,
        rotation: &Rotation3<f64>,
        euler: &Euler,
        v: EulerInput,
        ts: f64,
    ) -> Vector2<f64> {
        match self {
            Self::Exact => {
                let target = flow(euler, v, ts).rotation();
                (limb_lengths(geometry, &target) - limb_lengths(geometry, rotation)) / ts
            }
            Self::Jacobian => {
                Jacobian::at(geometry, rotation).limb_rates(&angular_velocity(euler, v))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The secant moves the limbs to the IK of the held arc's end; the tangent is the
    /// derivative of the limb lengths along it at the start (central difference).
    #[test]
    fn secant_reaches_the_arc_end_and_tangent_is_the_derivative() {
        let g = Geometry::default();
        let q = Euler::new(0.3, -0.2, 0.4);
        let v = EulerInput::new(0.5, -0.3);
        let ts = 1e-3;
        let r = q.rotation();
        let exact = RateCommand::Exact.limb_rates(&g, &r, &q, v, ts);
        let end = limb_lengths(&g, &r) + exact * ts;
        let arc_end = limb_lengths(&g, &flow(&q, v, ts).rotation());
        assert!(
            (end - arc_end).amax() < 1e-15,
            "{:e}",
            (end - arc_end).amax()
        );
        let h = 1e-5;
        let fd = (limb_lengths(&g, &flow(&q, v, h).rotation())
            - limb_lengths(&g, &flow(&q, v, -h).rotation()))
            / (2.0 * h);
        let tangent = RateCommand::Jacobian.limb_rates(&g, &r, &q, v, ts);
        assert!((tangent - fd).amax() < 1e-9, "{:e}", (tangent - fd).amax());
        // And they differ by O(Ts): halving Ts halves the gap.
        let gap = |ts: f64| (RateCommand::Exact.limb_rates(&g, &r, &q, v, ts) - tangent).amax();
        let ratio = gap(2e-3) / gap(1e-3);
        assert!((ratio - 2.0).abs() < 0.05, "{ratio}");
    }
}

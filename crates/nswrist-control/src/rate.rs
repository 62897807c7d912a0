//! From the chain-form controller's Euler inputs to the limb-rate command of the robot.

use nalgebra::{Rotation3, Vector2};
use nswrist_geometry::{Euler, EulerSinCos, Geometry};
use nswrist_kinematics::{Jacobian, limb_lengths, sin_cos_sinc};
use nswrist_model::{EulerInput, angular_velocity, flow};
use serde::{Deserialize, Serialize};

/// How the robot turns the held inputs v = (v1, v2) into the limb rates held over a sample
/// (`[actuator] command` in a scenario file: `exact` or `jacobian`).
///
/// ```
/// use nswrist_control::RateCommand;
/// use nswrist_geometry::{Euler, Geometry};
/// use nswrist_kinematics::limb_lengths;
/// use nswrist_model::{EulerInput, flow};
/// let (g, q, ts) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1), 1e-3);
/// // v of S1 at the paper's start: v1 = 0, v2 = −k3 / cos β = −1.14 rad/s.
/// let v = EulerInput::new(0.0, -1.14);
/// // The secant ends the sample where the exact hold of eq. 16 puts the limbs …
/// let exact = RateCommand::Secant.limb_rates(&g, &q.rotation(), &q, v, ts);
/// let end = limb_lengths(&g, &flow(&q, v, ts).rotation());
/// assert!((limb_lengths(&g, &q.rotation()) + exact * ts - end).amax() < 1e-15);
/// // … the midpoint tangent within O(Ts³).
/// let tangent = RateCommand::Tangent.limb_rates(&g, &q.rotation(), &q, v, ts);
/// assert!((limb_lengths(&g, &q.rotation()) + tangent * ts - end).amax() < 1e-9);
/// ```
///
/// In a scenario, `actuator.command = "secant"` or `"tangent"`; the names of earlier
/// versions, `"exact"` and `"jacobian"`, are read as aliases.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RateCommand {
    /// The secant over one sample: ḋ = (IK(q̂ ⊕ arc) − IK(q̂)) / Ts, where the arc is the
    /// exact motion of eq. 16 with v held ([`nswrist_model::flow`]) and IK is eq. 5. The
    /// limbs then end each sample where the chain model would put them.
    #[default]
    #[serde(alias = "exact")]
    Secant,
    /// The tangent: ḋ = D⁻¹N·ω with ω = E·G·v (eqs. 9–15), at the middle of the held arc
    /// of eq. 16 (the pose [`nswrist_model::flow`] reaches in Ts/2): by the midpoint rule
    /// it differs from the secant by O(Ts²), so over a sample the limbs end O(Ts³) from
    /// where the chain model puts them. At the start of the arc it would differ by O(Ts),
    /// and from the paper's start α = c one sample of it crosses the bound by 2e-6 rad.
    #[serde(alias = "jacobian")]
    Tangent,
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
    /// let exact = RateCommand::Secant.limb_rates(&g, &q.rotation(), &q, v, 1e-3);
    /// let tangent = RateCommand::Tangent.limb_rates(&g, &q.rotation(), &q, v, 1e-3);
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
        let trig = match self {
            Self::Secant => EulerSinCos::from_rotation(rotation).ok(),
            Self::Tangent => None,
        };
        self.limb_rates_at(geometry, rotation, trig.as_ref(), euler, v, ts)
    }

    /// [`RateCommand::limb_rates`] with the sines and cosines of the estimate's angles
    /// already read off its rotation (`trig` = [`EulerSinCos::from_rotation`]`(rotation)`,
    /// as the closed loop has them for the controller); the same bits. `None` (an
    /// undefined chart) takes the round trip through the angles, which fails as the
    /// estimate did.
    ///
    /// ```
    /// use nswrist_control::RateCommand;
    /// use nswrist_geometry::{Euler, EulerSinCos, Geometry};
    /// use nswrist_model::EulerInput;
    /// let (g, q) = (Geometry::default(), Euler::new(0.3, -0.2, 0.4));
    /// let (r, v) = (q.rotation(), EulerInput::new(0.5, -0.3));
    /// let trig = EulerSinCos::from_rotation(&r).unwrap();
    /// let at = RateCommand::Secant.limb_rates_at(&g, &r, Some(&trig), &q, v, 1e-3);
    /// // The same bits as the round trip through the angles, and a physical speed.
    /// assert_eq!(at, RateCommand::Secant.limb_rates(&g, &r, &q, v, 1e-3));
    /// assert!(at.amax() > 0.0 && at.amax() < 1.0);
    /// ```
    pub fn limb_rates_at(
        &self,
        geometry: &Geometry,
        rotation: &Rotation3<f64>,
        trig: Option<&EulerSinCos>,
        euler: &Euler,
        v: EulerInput,
        ts: f64,
    ) -> Vector2<f64> {
        match self {
            Self::Secant => {
                let target = trig
                    .map(|start| held_arc_end(start, v, ts))
                    .unwrap_or_else(|| flow(euler, v, ts).rotation());
                (limb_lengths(geometry, &target) - limb_lengths(geometry, rotation)) / ts
            }
            Self::Tangent => {
                let middle = flow(euler, v, 0.5 * ts);
                Jacobian::at(geometry, &middle.rotation()).limb_rates(&angular_velocity(&middle, v))
            }
        }
    }
}

/// The end of the held arc of eq. 16 from `rotation`: the rotation of
/// [`flow`]`(q, v, ts)` with q the Euler angles of `rotation`, built by angle addition
/// from the sines and cosines that `rotation` holds ([`EulerSinCos::from_rotation`]) and
/// those of the small increments, so without the three arctangents and three `sin_cos`
/// of the round trip through the angles. `None` where the angles are undefined
/// (gimbal lock, non-finite entries): the caller then takes the round trip, which fails
/// the same way the estimate did.
///
/// The increments are those of [`flow`]: Δα = v1·Ts, Δβ = v2·Ts and
/// Δγ = v1·Ts·sin(β + Δβ/2)·sinc(Δβ/2), the closed form of ∫ sin β(t)·v1 dt.
///
/// Reference: eqs. 1 and 16.
#[inline]
fn held_arc_end(start: &EulerSinCos, v: EulerInput, ts: f64) -> Rotation3<f64> {
    let (da, db) = (v.v1 * ts, v.v2 * ts);
    let half = 0.5 * db;
    let (s_half, c_half, sinc_half) = sin_cos_sinc(half);
    let (sb, cb) = start.beta();
    // sin(β + Δβ/2) by angle addition.
    let dg = da * (sb * c_half + cb * s_half) * sinc_half;
    let (sa, ca, _) = sin_cos_sinc(da);
    let (sg, cg, _) = sin_cos_sinc(dg);
    // Δβ's from its half angle's: sin 2x = 2 s c, cos 2x = 1 − 2 s².
    let turns = [
        (sa, ca),
        (2.0 * s_half * c_half, 1.0 - 2.0 * s_half * s_half),
        (sg, cg),
    ];
    let mut end = *start;
    for (i, (sd, cd)) in turns.into_iter().enumerate() {
        let (s, c) = (start.sin[i], start.cos[i]);
        end.sin[i] = s * cd + c * sd;
        end.cos[i] = c * cd - s * sd;
    }
    end.rotation()
}

#[cfg(test)]
mod tests {
    use super::*;

    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256,
            rng_seed: proptest::test_runner::RngSeed::Fixed(54),
            ..ProptestConfig::default()
        })]
        /// The arc end by angle addition against the round trip through the angles
        /// (atan2 of eq. 8, eq. 16 in closed form, sin_cos of eq. 1): the same rotation,
        /// on both sides of the series limit.
        #[test]
        fn held_arc_end_is_the_flow_of_the_angles(
            a in -1.5..1.5f64, b in -1.4..1.4f64, g in -3.1..3.1f64,
            v1 in -40.0..40.0f64, v2 in -40.0..40.0f64,
            ts in prop_oneof![1e-4..1e-3f64, 1e-3..0.2f64],
        ) {
            let r = Euler::new(a, b, g).rotation();
            let q = Euler::from_rotation(&r).unwrap();
            let v = EulerInput::new(v1, v2);
            let reference = flow(&q, v, ts).rotation();
            let got = held_arc_end(&EulerSinCos::from_rotation(&r).unwrap(), v, ts);
            let diff = (got.matrix() - reference.matrix()).amax();
            // Both sides round the turned angles: a few ulp of |v|·Ts on top of the
            // 1e-15 of a sample's small turn (a 6 rad turn at Ts = 0.16 s needs it).
            let turned = 2.0 * f64::EPSILON * (v1.abs() + v2.abs()) * ts;
            prop_assert!(diff < (1e-15 + turned) / b.cos(), "{diff:e}");
        }
    }

    /// Where the angles are undefined there is no arc end by angle addition: both
    /// forms take the round trip through the angles.
    #[test]
    fn the_arc_end_is_refused_where_the_angles_are_undefined() {
        let q = Euler::new(0.3, core::f64::consts::FRAC_PI_2, 0.2);
        let lock = q.rotation();
        assert!(EulerSinCos::from_rotation(&lock).is_err());
        let (g, v) = (Geometry::default(), EulerInput::new(0.1, 0.1));
        let by_trip =
            (limb_lengths(&g, &flow(&q, v, 1e-3).rotation()) - limb_lengths(&g, &lock)) / 1e-3;
        let exact = RateCommand::Secant;
        assert_eq!(exact.limb_rates(&g, &lock, &q, v, 1e-3), by_trip);
        assert_eq!(exact.limb_rates_at(&g, &lock, None, &q, v, 1e-3), by_trip);
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256,
            rng_seed: proptest::test_runner::RngSeed::Fixed(55),
            ..ProptestConfig::default()
        })]
        /// The form with the sines and cosines handed in gives the same bits, for both
        /// commands.
        #[test]
        fn limb_rates_at_is_limb_rates(
            a in -1.2..1.2f64, b in -1.2..1.2f64, g in -3.1..3.1f64,
            v1 in -5.0..5.0f64, v2 in -5.0..5.0f64,
        ) {
            let geometry = Geometry::default();
            let r = Euler::new(a, b, g).rotation();
            let q = Euler::from_rotation(&r).unwrap();
            let trig = EulerSinCos::from_rotation(&r).unwrap();
            let v = EulerInput::new(v1, v2);
            for command in [RateCommand::Secant, RateCommand::Tangent] {
                let plain = command.limb_rates(&geometry, &r, &q, v, 1e-3);
                let at = command.limb_rates_at(&geometry, &r, Some(&trig), &q, v, 1e-3);
                prop_assert_eq!(plain.map(f64::to_bits), at.map(f64::to_bits));
            }
        }
    }

    /// The secant moves the limbs to the IK of the held arc's end; the tangent is the
    /// derivative of the limb lengths along it at its middle (central difference).
    #[test]
    fn secant_reaches_the_arc_end_and_tangent_is_the_derivative() {
        let g = Geometry::default();
        let q = Euler::new(0.3, -0.2, 0.4);
        let v = EulerInput::new(0.5, -0.3);
        let ts = 1e-3;
        let r = q.rotation();
        let exact = RateCommand::Secant.limb_rates(&g, &r, &q, v, ts);
        let end = limb_lengths(&g, &r) + exact * ts;
        let arc_end = limb_lengths(&g, &flow(&q, v, ts).rotation());
        assert!(
            (end - arc_end).amax() < 1e-15,
            "{:e}",
            (end - arc_end).amax()
        );
        let h = 1e-5;
        let mid = 0.5 * ts;
        let fd = (limb_lengths(&g, &flow(&q, v, mid + h).rotation())
            - limb_lengths(&g, &flow(&q, v, mid - h).rotation()))
            / (2.0 * h);
        let tangent = RateCommand::Tangent.limb_rates(&g, &r, &q, v, ts);
        assert!((tangent - fd).amax() < 1e-9, "{:e}", (tangent - fd).amax());
        // And they differ by O(Ts²) (the midpoint rule): halving Ts quarters the gap.
        let gap = |ts: f64| {
            (RateCommand::Secant.limb_rates(&g, &r, &q, v, ts)
                - RateCommand::Tangent.limb_rates(&g, &r, &q, v, ts))
            .amax()
        };
        let ratio = gap(2e-3) / gap(1e-3);
        assert!((ratio - 4.0).abs() < 0.1, "{ratio}");
        // At the start of the arc the tangent would differ by O(Ts).
        let at_start = Jacobian::at(&g, &r).limb_rates(&angular_velocity(&q, v));
        assert!((exact - at_start).amax() > 100.0 * gap(ts));
    }
}

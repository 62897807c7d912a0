//! The discontinuous (σ-process) controller of Section V-A, on the corrected eq. 20.

use nswrist_geometry::Euler;
use nswrist_model::{ChainGoal, ChainInput, ChainState, SigmaState};
use serde::{Deserialize, Serialize};

use crate::error::{positive, sampled};
use crate::{ControlError, Controller, ControllerStatus};

/// Below this |e1| (rad) the σ-coordinate w2 = e3/e1 is treated as undefined.
///
/// e1 decays as exp(−k·t) and never reaches 0 in exact arithmetic, and in sampled use
/// e3 = w2·e1 decays at least as fast, so w2 stays bounded. Only once |e1| is down at
/// round-off level (1e-12 rad, after about 55 s at k = 0.5 from e1 = 1) is the
/// quotient noise; the controller then drops the w2 term ("frozen", stage 2).
pub const E1_FLOOR: f64 = 1e-12;

/// Parameters of [`Discontinuous`], as in a scenario file (keys `k`, `poles`).
///
/// Defaults: the paper's k = 0.5 and this project's poles (−1, −2) (errata).
///
/// ```
/// use nswrist_control::{Discontinuous, DiscontinuousParams};
/// use nswrist_geometry::Euler;
/// let p = DiscontinuousParams::default();
/// assert_eq!((p.k, p.poles), (0.5, [-1.0, -2.0]));
/// // A double pole is refused by name: the gains need two distinct ones.
/// let double = DiscontinuousParams { poles: [-1.0, -1.0], ..p };
/// let e = Discontinuous::new(Euler::ZERO, double, 1e-3).unwrap_err();
/// assert_eq!(e.parameter(), Some("poles"));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DiscontinuousParams {
    /// Gain of u1 = −k·e1, 1/s.
    pub k: f64,
    /// Closed-loop poles (1/s) of the (w2, w3) subsystem: negative, real, distinct.
    pub poles: [f64; 2],
}

impl Default for DiscontinuousParams {
    fn default() -> Self {
        Self {
            k: 0.5,
            poles: [-1.0, -2.0],
        }
    }
}

/// The σ-process controller, regulating to a goal through the error coordinates e:
///
/// ```text
/// u1 = −k·e1
/// u2 = −K1·w2 − K2·w3,   w2 = e3/e1, w3 = e2
/// K2 = k − (p1 + p2),    K1 = −p1·p2/k − K2
/// ```
///
/// Under u1 = −k·e1 the corrected eq. 20 gives ẇ2 = k·(w2 − w3), ẇ3 = u2: the matrix
/// [[k, −k], [−K1, −K2]] has trace k − K2 = p1 + p2 and determinant −k·(K1 + K2) = p1·p2.
///
/// **Domain.** e1(0) ≠ 0 ([`ControlError::SigmaUndefinedAtStart`] otherwise: the
/// controller refuses rather than moving α off the goal first, because e1 then never
/// crosses zero and the run would depend on an arbitrary kick). And |z2d + e3(0)/e1(0)| < 1:
/// w2 can only decay once w3 = e2 has passed w2(0), which needs sin β = z2d + e2 beyond
/// z2d + w2(0) — a necessary condition checked at [`Controller::start`].
///
/// **Guarantee.** With no disturbance, e → 0 exponentially (e1 at rate k, w at the poles).
/// Not robust: a disturbance on β̇ stays in β (the paper's Fig. 2).
///
/// ```
/// use nswrist_control::{Controller, Discontinuous, DiscontinuousParams};
/// use nswrist_geometry::Euler;
/// use nswrist_model::flow;
/// let ts = 1e-3;
/// let mut c = Discontinuous::new(Euler::ZERO, DiscontinuousParams::default(), ts).unwrap();
/// // The paper's start (1, 0.5, 0.1), no disturbance, the exact hold of eq. 16, 20 s.
/// let mut q = Euler::new(1.0, 0.5, 0.1);
/// for k in 0..20_000 {
///     let u = c.control(k as f64 * ts, &q).unwrap();
///     q = flow(&q, u.to_euler_input(q.beta).unwrap(), ts);
/// }
/// // e1 decays as exp(−k·t) = exp(−10); β and γ at the poles −1, −2.
/// assert!((q.alpha - (-10.0f64).exp()).abs() < 1e-5);
/// assert!(q.beta.abs() < 1e-3 && q.gamma.abs() < 1e-3);
/// ```
///
/// Reference: eqs. 19–20 (corrected), Section V-A.
#[derive(Clone, Copy, Debug)]
pub struct Discontinuous {
    goal: ChainGoal,
    k: f64,
    gains: [f64; 2],
    frozen: bool,
    started: bool,
}

impl Discontinuous {
    /// A controller to the absolute orientation `goal`, run at sample period `ts` (s).
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] for k or Ts not positive and finite, poles not
    /// negative, finite and distinct, k·Ts ≥ 1 or |p|·Ts ≥ 1; a model error for a goal with
    /// |β| ≥ π/2.
    ///
    /// ```
    /// use nswrist_control::{ControlError, Discontinuous, DiscontinuousParams};
    /// use nswrist_geometry::Euler;
    /// // The paper's k = 0.5 at Ts = 1 ms; k = 2000 would decay e1 in less than a sample.
    /// assert!(Discontinuous::new(Euler::ZERO, DiscontinuousParams::default(), 1e-3).is_ok());
    /// let fast = DiscontinuousParams { k: 2000.0, ..DiscontinuousParams::default() };
    /// assert!(matches!(
    ///     Discontinuous::new(Euler::ZERO, fast, 1e-3),
    ///     Err(ControlError::TooFastForSampleTime { parameter: "k", .. })
    /// ));
    /// ```
    pub fn new(goal: Euler, params: DiscontinuousParams, ts: f64) -> Result<Self, ControlError> {
        let k = positive("k", params.k)?;
        let ts = positive("sample_time", ts)?;
        let [p1, p2] = params.poles;
        for (parameter, p) in [("poles[0]", p1), ("poles[1]", p2)] {
            if !(p.is_finite() && p < 0.0) {
                return Err(ControlError::InvalidParameter {
                    parameter,
                    value: p,
                    reason: "a pole must be negative, real and finite",
                });
            }
            sampled(
                parameter,
                p,
                -p,
                ts,
                "|pole|*sample_time",
                "the sampled (w2, w3) loop",
            )?;
        }
        if p1 == p2 {
            return Err(ControlError::InvalidParameter {
                parameter: "poles",
                value: p1,
                reason: "the two poles must be distinct",
            });
        }
        sampled("k", k, k, ts, "k*sample_time", "the sampled decay of e1")?;
        let k2 = k - (p1 + p2);
        let k1 = -p1 * p2 / k - k2;
        Ok(Self {
            goal: ChainGoal::new(&goal)?,
            k,
            gains: [k1, k2],
            frozen: false,
            started: false,
        })
    }

    /// The state-feedback gains [K1, K2] of u2 = −K1·w2 − K2·w3.
    ///
    /// ```
    /// use nswrist_control::{Discontinuous, DiscontinuousParams};
    /// use nswrist_geometry::Euler;
    /// let c = Discontinuous::new(Euler::ZERO, DiscontinuousParams::default(), 1e-3).unwrap();
    /// let [k1, k2] = c.gains();
    /// // The (w2, w3) matrix [[k, −k], [−K1, −K2]] has the poles −1, −2:
    /// // trace k − K2 = p1 + p2 = −3, determinant −k·(K1 + K2) = p1·p2 = 2.
    /// let k = 0.5;
    /// assert!((k - k2 - -3.0).abs() < 1e-12 && (-k * (k1 + k2) - 2.0).abs() < 1e-12);
    /// ```
    pub const fn gains(&self) -> [f64; 2] {
        self.gains
    }

    /// True once |e1| < [`E1_FLOOR`] and the w2 term is dropped.
    ///
    /// ```
    /// use nswrist_control::{Controller, Discontinuous, DiscontinuousParams};
    /// use nswrist_geometry::Euler;
    /// let mut c = Discontinuous::new(Euler::ZERO, DiscontinuousParams::default(), 1e-3).unwrap();
    /// c.control(0.0, &Euler::new(1.0, 0.5, 0.1)).unwrap();
    /// assert!(!c.is_frozen());
    /// // α within 1e-13 rad of the goal: w2 = e3/e1 is noise, u2 = −K2·e2 alone.
    /// let u = c.control(55.0, &Euler::new(1e-13, 0.01, 1e-4)).unwrap();
    /// assert!(c.is_frozen() && c.status().stage == Some(2));
    /// assert!((u.u2 + c.gains()[1] * 0.01f64.sin()).abs() < 1e-15);
    /// ```
    pub const fn is_frozen(&self) -> bool {
        self.frozen
    }

    fn error(&self, q: &Euler) -> Result<ChainState, ControlError> {
        Ok(self.goal.error(&ChainState::from_euler(q)?))
    }

    /// The law at z, once started.
    fn control_z(&mut self, z: &ChainState) -> Result<ChainInput, ControlError> {
        let e = self.goal.error(z);
        let [k1, k2] = self.gains;
        let u1 = -self.k * e.z1;
        if e.z1.abs() < E1_FLOOR {
            self.frozen = true;
            return Ok(ChainInput::new(u1, -k2 * e.z2));
        }
        let w = SigmaState::from_chain(&e)?;
        Ok(ChainInput::new(u1, -k1 * w.w2 - k2 * w.w3))
    }
}

impl Controller for Discontinuous {
    #[inline]
    fn control_chain(&mut self, _t: f64, z: &ChainState) -> Result<ChainInput, ControlError> {
        self.control_z(z)
    }

    fn is_started(&self) -> bool {
        self.started
    }

    /// Memoryless: no state of its own.
    fn continuous_states(&self) -> Option<usize> {
        Some(0)
    }

    /// Refuses e1(0) = 0 (unless the start is already at the goal) and starts that
    /// would need |sin β| ≥ 1 (see the type's docs).
    fn start(&mut self, _t0: f64, q0: &Euler) -> Result<(), ControlError> {
        let e = self.error(q0)?;
        self.frozen = false;
        if e.z1.abs() < E1_FLOOR {
            if e.max_abs() < E1_FLOOR {
                self.started = true;
                return Ok(());
            }
            return Err(ControlError::SigmaUndefinedAtStart { e1: e.z1 });
        }
        let needed = self.goal.chain().z2 + e.z3 / e.z1;
        if needed.abs() >= 1.0 {
            return Err(ControlError::Infeasible {
                quantity: "sin(beta) the sigma-process must pass, z2d + e3(0)/e1(0)",
                value: needed,
                limit: 1.0,
            });
        }
        self.started = true;
        Ok(())
    }

    /// Stage 1 while the σ-process runs, 2 once frozen; no sliding variable.
    fn status(&self) -> ControllerStatus {
        ControllerStatus {
            stage: Some(if self.frozen { 2 } else { 1 }),
            sliding: None,
        }
    }

    fn name(&self) -> &'static str {
        crate::names::DISCONTINUOUS
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Below |e1| < E1_FLOOR the w2 term is dropped and u2 = −K2·e2 stabilises β: the
    /// sign matters (with +K2·e2, β would run away).
    #[test]
    fn frozen_branch_feeds_back_minus_k2_e2() {
        let mut c = Discontinuous::new(Euler::ZERO, DiscontinuousParams::default(), 1e-3).unwrap();
        c.start(0.0, &Euler::new(0.5, 0.1, 0.05)).unwrap();
        let [_, k2] = c.gains();
        assert!(k2 > 0.0);
        for beta in [0.2, -0.3] {
            let u = c.control(1.0, &Euler::new(1e-13, beta, 0.0)).unwrap();
            assert!(c.is_frozen());
            let want = -k2 * beta.sin();
            assert!((u.u2 - want).abs() < 1e-15, "{} vs {want}", u.u2);
            assert!(u.u2 * beta < 0.0);
        }
    }

    /// |e1| = E1_FLOOR exactly is not below the floor: the σ-process still runs, at the
    /// start and in a step; a start at e1 = 0 is the goal only if all of |e| < E1_FLOOR.
    #[test]
    fn the_floor_is_exclusive() {
        let mut c = Discontinuous::new(Euler::ZERO, DiscontinuousParams::default(), 1e-3).unwrap();
        c.start(0.0, &Euler::new(E1_FLOOR, 0.0, 0.0)).unwrap();
        assert!(!c.is_frozen());
        c.start(0.0, &Euler::new(0.5, 0.1, 0.05)).unwrap();
        c.control(0.0, &Euler::new(0.5, 0.1, 0.05)).unwrap();
        assert!(!c.is_frozen());
        assert_eq!(c.status().stage, Some(1));
        let u = c
            .control(1.0, &Euler::new(E1_FLOOR, 0.0, 2.0 * E1_FLOOR))
            .unwrap();
        assert!(!c.is_frozen());
        // w2 = e3/e1 = 2 is fed back: u2 = −K1·2.
        let [k1, _] = c.gains();
        assert!((u.u2 + 2.0 * k1).abs() < 1e-12, "{}", u.u2);
        c.control(1.0, &Euler::new(E1_FLOOR / 2.0, 0.0, 0.0))
            .unwrap();
        assert!(c.is_frozen());
        assert_eq!(c.status().stage, Some(2));
        // e1 = 0 with e3 at the floor is not the goal.
        let e = c.start(0.0, &Euler::new(0.0, 0.0, E1_FLOOR)).unwrap_err();
        assert!(
            matches!(e, ControlError::SigmaUndefinedAtStart { .. }),
            "{e}"
        );
        c.start(0.0, &Euler::new(0.0, 0.0, E1_FLOOR / 2.0)).unwrap();
    }

    /// k·Ts = 1 exactly is refused (the bound is k·Ts < 1), just below is accepted.
    #[test]
    fn k_times_sample_time_of_one_is_refused() {
        let p = DiscontinuousParams {
            k: 0.5,
            poles: [-0.25, -0.125],
        };
        let e = Discontinuous::new(Euler::ZERO, p, 2.0).unwrap_err();
        assert!(
            matches!(e, ControlError::TooFastForSampleTime { parameter: "k", product_value, .. } if product_value == 1.0),
            "{e}"
        );
        Discontinuous::new(Euler::ZERO, p, 1.999).unwrap();
    }
}

//! The chain plant: the paper's Euler kinematics with the inputs held.

use nalgebra::Vector3;
use nswrist_geometry::Euler;
use nswrist_model::{ChartPoint, EulerInput, HeldFlow, ModelError, PhaseCache, rk4_step_staged};

use super::stage_disturbances;
use crate::SimError;
use crate::disturbance::Disturbance;
use crate::scenario::{MAX_CHAIN_SUBSTEPS, MAX_SUBSTEPS};

/// The paper's model: Euler kinematics (eq. 16) with the disturbance on v2,
/// α̇ = v1, β̇ = v2 + d(t), γ̇ = sin β · v1.
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_sim::{ChainPlant, Disturbance, DisturbanceSpec};
/// let d = Disturbance::new(&DisturbanceSpec::Constant { value: 0.2 }).unwrap();
/// let mut plant = ChainPlant { q: Euler::new(1.0, 0.5, 0.1) };
/// // At rest (v = 0) only the disturbance turns β: β̇ = d = 0.2 rad/s for 0.1 s.
/// plant.advance(0.0, 1e-3, 100, [0.0, 0.0], &d);
/// assert!((plant.q.beta - 0.52).abs() < 1e-14);
/// assert_eq!((plant.q.alpha, plant.q.gamma), (1.0, 0.1));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainPlant {
    /// The true orientation.
    pub q: Euler,
}

impl ChainPlant {
    #[inline]
    fn rate(q: &Vector3<f64>, v: [f64; 2], d: f64) -> Vector3<f64> {
        Vector3::new(v[0], v[1] + d, q[1].sin() * v[0])
    }

    /// Advance by `substeps` (at most [`MAX_CHAIN_SUBSTEPS`]) RK4 steps of `h` seconds
    /// from time `t` with `v` = (v1, v2) held.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_sim::{ChainPlant, Disturbance, DisturbanceSpec};
    /// let none = Disturbance::new(&DisturbanceSpec::None).unwrap();
    /// let mut plant = ChainPlant { q: Euler::new(1.0, 0.5, 0.1) };
    /// // v = (−0.5, 0) held for 1 ms in 4 steps: β stays, so γ̇ = sin β · v1 is constant.
    /// plant.advance(0.0, 0.25e-3, 4, [-0.5, 0.0], &none);
    /// assert!((plant.q.alpha - (1.0 - 0.5e-3)).abs() < 1e-15);
    /// assert!((plant.q.gamma - (0.1 - 0.5e-3 * 0.5f64.sin())).abs() < 1e-15);
    /// ```
    pub fn advance(
        &mut self,
        t: f64,
        h: f64,
        substeps: usize,
        v: [f64; 2],
        disturbance: &Disturbance,
    ) {
        let mut q = Vector3::from(self.q.to_array());
        let mut d = [0.0; 2 * MAX_SUBSTEPS + 1];
        let mut remaining = substeps.min(MAX_CHAIN_SUBSTEPS);
        let mut start = t;
        // d(t) is tabulated at the stage times of up to MAX_SUBSTEPS steps at a time.
        while remaining > 0 {
            let chunk = stage_disturbances(disturbance, start, h, remaining, &mut d) / 2;
            for j in 0..chunk {
                // The stage times are start + (2j + half_steps)·h/2; d was tabulated there.
                q = rk4_step_staged(q, 0.0, h, |stage, q| {
                    Self::rate(q, v, d[2 * j + stage.half_steps])
                });
            }
            remaining -= chunk;
            start += chunk as f64 * h;
        }
        self.q = Euler::new(q[0], q[1], q[2]);
    }

    /// Advance over one sample of [`ExactHold::sample_time`] from time `t` with `v` held,
    /// by the exact held-input flow (`integrator = "exact"`).
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_sim::{ChainPlant, Disturbance, DisturbanceSpec, ExactHold};
    /// // Section VI's disturbance 0.2 sin t, one sample of Ts = 1 ms.
    /// let d = Disturbance::new(&DisturbanceSpec::default_for("sine").unwrap()).unwrap();
    /// let hold = ExactHold::new(1e-3, &d).unwrap();
    /// let start = ChainPlant { q: Euler::new(1.0, 0.5, 0.1) };
    /// let (mut exact, mut rk4) = (start, start);
    /// exact.advance_exact(&hold, 0.3, [-0.5, 0.8]);
    /// // RK4 on 64 substeps agrees to round-off.
    /// rk4.advance(0.3, 1e-3 / 64.0, 64, [-0.5, 0.8], &d);
    /// assert!((exact.q.beta - rk4.q.beta).abs() < 1e-15 && (exact.q.gamma - rk4.q.gamma).abs() < 1e-15);
    /// ```
    #[inline]
    pub fn advance_exact(&mut self, hold: &ExactHold, t: f64, v: [f64; 2]) {
        self.q = hold.flow.advance(&self.q, t, EulerInput::new(v[0], v[1]));
    }

    /// [`ChainPlant::advance_exact`] over sample `k` (t = k·Ts) from `point`, the plant's
    /// own orientation with its sin β and cos β (computed once a sample for the
    /// controller), and the disturbance phases from `hold`'s cache: the closed loop's
    /// form, with no transcendental function for β while |β̇| ≤ 1/(64·Ts). Within
    /// round-off of `advance_exact` (tested).
    #[inline]
    #[doc(hidden)]
    pub fn advance_exact_at(
        &mut self,
        hold: &mut ExactHold,
        point: &ChartPoint,
        k: u64,
        v: [f64; 2],
    ) {
        debug_assert_eq!(*point.euler(), self.q);
        let (q, (sin_beta, cos_beta)) =
            hold.flow
                .advance_at(point, k, &mut hold.phases, EulerInput::new(v[0], v[1]));
        hold.trig = Some(PropagatedTrig {
            beta: q.beta,
            sin_beta,
            cos_beta,
            age: hold.point_age + 1,
        });
        self.q = q;
    }
}

/// The exact held-input flow of the chain plant for one sample period and disturbance,
/// tabulated once per run ([`nswrist_model::HeldFlow`]): α and β in closed form with the
/// disturbance's integral, γ by the Gauss–Legendre rule that reaches round-off (3 points
/// at Ts = 1 ms and |v2| of a few rad/s).
#[derive(Clone, Debug, PartialEq)]
pub struct ExactHold {
    flow: HeldFlow,
    /// The disturbance phases at the start of the current block of samples.
    phases: PhaseCache,
    /// sin β and cos β of the state the last sample ended at, propagated by the flow.
    trig: Option<PropagatedTrig>,
    /// Samples since the pair of the last [`ExactHold::point`] was computed exactly.
    point_age: u32,
}

/// Samples after which [`ExactHold::point`] computes sin β and cos β afresh instead of
/// taking the flow's propagated pair (about an ulp of drift a sample).
pub const TRIG_RESYNC: u32 = 64;

#[derive(Clone, Copy, Debug, PartialEq)]
struct PropagatedTrig {
    beta: f64,
    sin_beta: f64,
    cos_beta: f64,
    age: u32,
}

impl ExactHold {
    /// Tabulate for samples of `sample_time` seconds under `disturbance`.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] (`sample_time`) for a non-finite or non-positive
    /// period.
    pub fn new(sample_time: f64, disturbance: &Disturbance) -> Result<Self, SimError> {
        let (sinusoids, offset) = disturbance.parts();
        HeldFlow::new(sample_time, offset, sinusoids)
            .map(|flow| Self {
                flow,
                phases: PhaseCache::default(),
                trig: None,
                point_age: 0,
            })
            .map_err(|e| SimError::InvalidParameter {
                parameter: "sample_time".into(),
                value: sample_time,
                reason: if matches!(e, nswrist_model::ModelError::NonFinite { field: "h" }) {
                    "must be finite and positive"
                } else {
                    "the disturbance cannot be integrated exactly"
                },
            })
    }

    /// The point at the plant's orientation `q` for the controller: with the sin β and
    /// cos β that the last sample's flow propagated, when they belong to this very β and
    /// are younger than [`TRIG_RESYNC`] samples, else computed afresh. Either way within
    /// a few dozen ulp of `sin_cos(β)` (tested), and the same bits for the same run.
    ///
    /// # Errors
    /// As [`ChartPoint::new`].
    #[inline]
    pub fn point(&mut self, q: &Euler) -> Result<ChartPoint, ModelError> {
        if let Some(t) = self.trig {
            if t.beta.to_bits() == q.beta.to_bits() && t.age < TRIG_RESYNC {
                self.point_age = t.age;
                return ChartPoint::with_trig(q, t.sin_beta, t.cos_beta);
            }
        }
        self.point_age = 0;
        ChartPoint::new(q)
    }

    /// The sample period the flow was tabulated for, s.
    pub fn sample_time(&self) -> f64 {
        self.flow.h()
    }
}

//! Tracking of a planned reference: backstepping on the chain-form error dynamics
//! (Jiang & Nijmeijer) with integral action against the disturbance on β̇.

use nswrist_geometry::Euler;
use nswrist_model::{ChainInput, ChainReference, ChainState, ChartPoint};
#[cfg(not(feature = "std"))]
use num_traits::Float as _;
use serde::{Deserialize, Serialize};

use crate::error::{positive, sampled};
use crate::{ControlError, ControlResult, Controller, ControllerStatus, LawStates};

/// Parameters of [`Tracking`], as in a scenario's `[controller]` table with
/// `kind = "tracking"` (keys `k1`, `k2`, `k3`, `ki`, `integral_limit`).
///
/// Defaults: k1 = 5 /s, k2 = 60 /s, k3 = 20 s, ki = 900 /s² (the (s, ∫s) loop has a double
/// pole at −30 /s), integral_limit = 1 /s.
///
/// ```
/// use nswrist_control::{ControlError, Tracking, TrackingParams};
/// # use nswrist_model::{ChainReference, ReferencePoint};
/// # #[derive(Clone, Copy, Debug)] struct Home;
/// # impl ChainReference for Home {
/// #     fn at(&self, _t: f64) -> ReferencePoint { ReferencePoint::default() }
/// #     fn peak_u1(&self) -> f64 { 0.0 }
/// # }
/// let p = TrackingParams::default();
/// // The (s, ∫s) loop p² + k2·p + ki has its double pole at −30 /s: k2² = 4·ki.
/// assert_eq!(p.k2 * p.k2, 4.0 * p.ki);
/// // √ki·Ts = 3.2 at ki = 1e7: the sampled integral loop would be unstable.
/// let stiff = TrackingParams { ki: 1e7, ..p };
/// let e = Tracking::new(Home, stiff, 1e-3).unwrap_err();
/// assert!(matches!(e, ControlError::TooFastForSampleTime { parameter: "ki", .. }));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackingParams {
    /// Gain of u1 = u1r − k1·e1, 1/s.
    pub k1: f64,
    /// Gain of the surface s in u2, 1/s.
    pub k2: f64,
    /// Backstepping gain of s = e2 + k3·u1r·e3, s (e3 decays at the rate k3·u1r²).
    pub k3: f64,
    /// Integral gain on s, 1/s²; zero turns the integral action off.
    pub ki: f64,
    /// Bound on |ki·∫s dt| (anti-windup), 1/s.
    pub integral_limit: f64,
}

impl Default for TrackingParams {
    fn default() -> Self {
        Self {
            k1: 5.0,
            k2: 60.0,
            k3: 20.0,
            ki: 900.0,
            integral_limit: 1.0,
        }
    }
}

/// A tracking controller for a reference trajectory (any [`ChainReference`], such as a
/// plan of `nswrist-plan`): it reads the reference at t − t0 (t0 is the time
/// given to [`Controller::start`]) and drives the errors
///
/// ```text
/// e1 = z1 − z1r,  e2 = z2 − z2r,  e3 = z3 − z3r
/// ė1 = u1 − u1r,  ė2 = u2 − u2r + cos β·d,  ė3 = z2·u1 − z2r·u1r = u1r·e2 + z2·(u1 − u1r)
/// ```
///
/// with the backstepping law of Jiang & Nijmeijer:
///
/// ```text
/// u1 = u1r − k1·e1
/// s  = e2 + k3·u1r·e3                                   (e2 = −k3·u1r·e3 is the virtual law)
/// u2 = u2r − k3·(u̇1r·e3 + u1r·ė3) − u1r·e3 − k2·s − ki·∫s dt
/// ```
///
/// With V = (e3² + s²)/2 and no disturbance (ki = 0),
/// V̇ = −k3·u1r²·e3² − k2·s² − k1·z2·e1·e3, and e1 = e1(0)·exp(−k1·t).
///
/// **Guarantee.** e1 → 0 exponentially, for any start. If u1r is persistently exciting
/// (∫ₜ^{t+δ} u1r² ≥ μ > 0 for all t), (e3, s) → 0 globally and exponentially: the result of
/// Jiang & Nijmeijer (1999, Theorem 1) for the chained form. A rest-to-rest plan is not
/// persistently exciting: s still decays at the rate k2, but e3 only by the factor
/// exp(−k3·∫ u1r² dt) over the plan, and is then held. The integral term makes (s, ∫s) a
/// stable second-order loop (p² + k2·p + ki) driven by cos β·d, so a constant disturbance
/// is rejected exactly and d = D·sin ωt leaves |s| ≤ D·ω / |ki − ω² + j·k2·ω|.
///
/// **Not guaranteed:** the workspace bound during the transient from a start off the
/// plan. The virtual law e2 = −k3·u1r·e3 moves sin β away from the reference by k3·u1r·e3
/// (0.3 for e3 = 0.05 rad at u1r = 0.3 rad/s, k3 = 20); started on the plan, the errors
/// stay at the disturbance residual and the plan's margin absorbs them.
///
/// **At u1r = 0** (the ends and the junctions of a plan's sweeps, where u̇1r = 0 as well)
/// the law needs no switch: every e3 term is weighted by u1r or u̇1r, so it reduces
/// continuously to the regulator of (e1, e2) with e3 held, all a smooth feedback can do at
/// an instant of rest (Brockett's condition). No division anywhere.
///
/// Reference: Z.-P. Jiang, H. Nijmeijer, "Tracking control of mobile robots: a case study
/// in backstepping", Automatica 33(7), 1997; "A recursive technique for tracking control of
/// nonholonomic systems in chained form", IEEE TAC 44(2), 1999. Chain form: eqs. 17–18.
///
/// ```
/// use nswrist_control::{Controller, Tracking, TrackingParams};
/// use nswrist_geometry::Euler;
/// use nswrist_model::flow;
/// # use nswrist_model::{ChainInput, ChainReference, ChainState, ReferencePoint};
/// # /// α sweeping at 0.3 rad/s with β = 0 (so γ̇ = sin β·α̇ = 0): ż_r = (u1r, u2r, z2r·u1r).
/// # #[derive(Clone, Copy, Debug)] struct Sweep;
/// # impl ChainReference for Sweep {
/// #     fn at(&self, t: f64) -> ReferencePoint {
/// #         let u = ChainInput::new(0.3, 0.0);
/// #         ReferencePoint { z: ChainState::new(0.3 * t, 0.0, 0.0), u, u_dot: ChainInput::default() }
/// #     }
/// #     fn peak_u1(&self) -> f64 { 0.3 }
/// # }
/// let ts = 1e-3;
/// let mut c = Tracking::new(Sweep, TrackingParams::default(), ts).unwrap();
/// // Start 0.05 rad off in α and β and 0.01 rad off in γ; the exact hold of eq. 16.
/// let mut q = Euler::new(0.05, 0.05, 0.01);
/// for k in 0..4000 {
///     let u = c.control(k as f64 * ts, &q).unwrap();
///     q = flow(&q, u.to_euler_input(q.beta).unwrap(), ts);
/// }
/// // e1 is gone; s = e2 + k3·u1r·e3 is held at 0 (k3·u1r = 6), and u1r = 0.3 rad/s,
/// // persistently exciting, decays e3 at k3·u1r² = 1.8 /s: 0.01·e^(−7.2) = 7.5e-6.
/// let (e1, e2, e3) = (q.alpha - 0.3 * 4.0, q.beta.sin(), q.gamma);
/// assert!(e1.abs() < 1e-9 && (e2 + 6.0 * e3).abs() < 1e-6 && e3.abs() < 1.5e-5);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Tracking<R> {
    reference: R,
    p: TrackingParams,
    ts: f64,
    t0: f64,
    integral: f64,
    last_s: f64,
    started: bool,
}

impl<R: ChainReference> Tracking<R> {
    /// A controller tracking `reference`, run at sample period `ts` (s).
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] for a gain or Ts not positive and finite
    /// (ki ≥ 0), k1·Ts, k2·Ts, √ki·Ts or k3·max(u1r)²·Ts not below 1.
    ///
    /// ```
    /// use nswrist_control::{ControlError, Tracking, TrackingParams};
    /// # use nswrist_model::{ChainInput, ChainReference, ChainState, ReferencePoint};
    /// # /// α sweeping at 0.3 rad/s with β = 0 (so γ̇ = sin β·α̇ = 0): ż_r = (u1r, u2r, z2r·u1r).
    /// # #[derive(Clone, Copy, Debug)] struct Sweep;
    /// # impl ChainReference for Sweep {
    /// #     fn at(&self, t: f64) -> ReferencePoint {
    /// #         let u = ChainInput::new(0.3, 0.0);
    /// #         ReferencePoint { z: ChainState::new(0.3 * t, 0.0, 0.0), u, u_dot: ChainInput::default() }
    /// #     }
    /// #     fn peak_u1(&self) -> f64 { 0.3 }
    /// # }
    /// assert!(Tracking::new(Sweep, TrackingParams::default(), 1e-3).is_ok());
    /// // k3·u1r²·Ts = 1.8 at k3 = 2e4: e3 would decay past zero within a sample.
    /// let fast = TrackingParams { k3: 2e4, ..TrackingParams::default() };
    /// let e = Tracking::new(Sweep, fast, 1e-3).unwrap_err();
    /// assert!(matches!(e, ControlError::TooFastForSampleTime { parameter: "k3", .. }));
    /// ```
    pub fn new(reference: R, params: TrackingParams, ts: f64) -> Result<Self, ControlError> {
        let ts = positive("sample_time", ts)?;
        let k1 = positive("k1", params.k1)?;
        let k2 = positive("k2", params.k2)?;
        let k3 = positive("k3", params.k3)?;
        positive("integral_limit", params.integral_limit)?;
        if !(params.ki.is_finite() && params.ki >= 0.0) {
            return Err(ControlError::InvalidParameter {
                parameter: "ki",
                value: params.ki,
                reason: "must be finite and not negative",
            });
        }
        sampled("k1", k1, k1, ts, "k1*sample_time", "the sampled e1 decay")?;
        sampled("k2", k2, k2, ts, "k2*sample_time", "the sampled s decay")?;
        sampled(
            "ki",
            params.ki,
            params.ki.sqrt(),
            ts,
            "sqrt(ki)*sample_time",
            "the sampled (s, integral) loop",
        )?;
        let u1_peak = reference.peak_u1();
        sampled(
            "k3",
            k3,
            k3 * u1_peak * u1_peak,
            ts,
            "k3*max(u1r)^2*sample_time",
            "the sampled e3 decay",
        )?;
        Ok(Self {
            reference,
            p: params,
            ts,
            t0: 0.0,
            integral: 0.0,
            last_s: 0.0,
            started: false,
        })
    }

    /// The reference being tracked.
    ///
    /// ```
    /// use nswrist_control::{Tracking, TrackingParams};
    /// use nswrist_model::ChainReference;
    /// # use nswrist_model::{ChainInput, ChainState, ReferencePoint};
    /// # /// α sweeping at 0.3 rad/s with β = 0 (so γ̇ = sin β·α̇ = 0): ż_r = (u1r, u2r, z2r·u1r).
    /// # #[derive(Clone, Copy, Debug)] struct Sweep;
    /// # impl ChainReference for Sweep {
    /// #     fn at(&self, t: f64) -> ReferencePoint {
    /// #         let u = ChainInput::new(0.3, 0.0);
    /// #         ReferencePoint { z: ChainState::new(0.3 * t, 0.0, 0.0), u, u_dot: ChainInput::default() }
    /// #     }
    /// #     fn peak_u1(&self) -> f64 { 0.3 }
    /// # }
    /// let c = Tracking::new(Sweep, TrackingParams::default(), 1e-3).unwrap();
    /// assert_eq!(c.reference().peak_u1(), 0.3);
    /// assert_eq!(c.reference().at(2.0).z.z1, 0.6); // α_r after 2 s, rad
    /// ```
    pub const fn reference(&self) -> &R {
        &self.reference
    }

    /// The surface s = e2 + k3·u1r·e3 at the last sample.
    ///
    /// ```
    /// use nswrist_control::{Controller, Tracking, TrackingParams};
    /// use nswrist_geometry::Euler;
    /// # use nswrist_model::{ChainInput, ChainReference, ChainState, ReferencePoint};
    /// # /// α sweeping at 0.3 rad/s with β = 0 (so γ̇ = sin β·α̇ = 0): ż_r = (u1r, u2r, z2r·u1r).
    /// # #[derive(Clone, Copy, Debug)] struct Sweep;
    /// # impl ChainReference for Sweep {
    /// #     fn at(&self, t: f64) -> ReferencePoint {
    /// #         let u = ChainInput::new(0.3, 0.0);
    /// #         ReferencePoint { z: ChainState::new(0.3 * t, 0.0, 0.0), u, u_dot: ChainInput::default() }
    /// #     }
    /// #     fn peak_u1(&self) -> f64 { 0.3 }
    /// # }
    /// let mut c = Tracking::new(Sweep, TrackingParams::default(), 1e-3).unwrap();
    /// // On the reference but 0.01 rad off in γ: s = 0 + k3·u1r·e3 = 20·0.3·0.01.
    /// c.control(0.0, &Euler::new(0.0, 0.0, 0.01)).unwrap();
    /// assert!((c.surface() - 0.06).abs() < 1e-15);
    /// ```
    pub const fn surface(&self) -> f64 {
        self.last_s
    }

    /// The law at z and t, once started.
    fn control_z(&mut self, t: f64, z: &ChainState) -> ChainInput {
        // The input is held over [t, t + Ts): feed forward the reference at mid-sample,
        // whose hold matches ∫ u_r over the sample to O(Ts³) instead of O(Ts²).
        let mid = self.reference.at(t - self.t0 + 0.5 * self.ts).u;
        let (u, s) = self.law(t, z, mid, self.integral);
        // Integrate s, keeping |ki·∫s| within the limit (anti-windup).
        if self.p.ki > 0.0 {
            let bound = self.p.integral_limit / self.p.ki;
            self.integral = (self.integral + s * self.ts).clamp(-bound, bound);
        }
        self.last_s = s;
        u
    }

    /// The inputs at z and t with the feed-forward `feed` and ∫s = `integral`, and s.
    fn law(&self, t: f64, z: &ChainState, feed: ChainInput, integral: f64) -> (ChainInput, f64) {
        let r = self.reference.at(t - self.t0);
        let (zr, ur, ur_dot) = (r.z, r.u, r.u_dot);
        let p = &self.p;
        let e1 = z.z1 - zr.z1;
        let e2 = z.z2 - zr.z2;
        let e3 = z.z3 - zr.z3;
        let u1 = feed.u1 - p.k1 * e1;
        let s = e2 + p.k3 * ur.u1 * e3;
        let e3_dot = z.z2 * u1 - zr.z2 * ur.u1;
        let integral = p.ki * integral;
        let u2 =
            feed.u2 - p.k3 * (ur_dot.u1 * e3 + ur.u1 * e3_dot) - ur.u1 * e3 - p.k2 * s - integral;
        (ChainInput::new(u1, u2), s)
    }
}

impl<R: ChainReference> Controller for Tracking<R> {
    fn start(&mut self, t0: f64, q0: &Euler) -> Result<(), ControlError> {
        ChainState::from_euler(q0)?;
        if !t0.is_finite() {
            return Err(ControlError::InvalidParameter {
                parameter: "t0",
                value: t0,
                reason: "must be finite",
            });
        }
        self.t0 = t0;
        self.integral = 0.0;
        self.last_s = 0.0;
        self.started = true;
        Ok(())
    }

    #[inline]
    fn control_chain(&mut self, t: f64, z: &ChainState) -> Result<ChainInput, ControlError> {
        Ok(self.control_z(t, z))
    }

    fn is_started(&self) -> bool {
        self.started
    }

    /// One state, ∫s dt.
    fn continuous_states(&self) -> Option<usize> {
        Some(1)
    }

    /// The same law in continuous time: the reference's own u_r(t) fed forward (no
    /// mid-sample hold), w = ∫s dt with ẇ = s, held at ±integral_limit/ki while s pushes
    /// it further out (the anti-windup of the sampled law, in continuous time).
    fn control_continuous(
        &mut self,
        t: f64,
        p: &ChartPoint,
        mut w: LawStates<'_>,
    ) -> ControlResult {
        self.start_once(t, p.euler())?;
        let feed = self.reference.at(t - self.t0).u;
        let (ki, limit) = (self.p.ki, self.p.integral_limit);
        let integral = match w.values().first() {
            Some(&w0) if ki > 0.0 => w0.clamp(-limit / ki, limit / ki),
            _ => 0.0,
        };
        let (u, s) = self.law(t, &p.chain_state(), feed, integral);
        if let Some(rate) = w.rates_mut().first_mut() {
            let bound = if ki > 0.0 { limit / ki } else { 0.0 };
            let held =
                ki <= 0.0 || (integral >= bound && s > 0.0) || (integral <= -bound && s < 0.0);
            *rate = if held { 0.0 } else { s };
        }
        self.last_s = s;
        Ok(u)
    }

    fn status(&self) -> ControllerStatus {
        ControllerStatus {
            stage: None,
            sliding: Some(self.last_s),
        }
    }

    fn name(&self) -> &'static str {
        crate::names::TRACKING
    }
}

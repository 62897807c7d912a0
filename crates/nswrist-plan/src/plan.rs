//! A planned motion and its closed-form evaluation.

use nswrist_geometry::Euler;
use nswrist_model::{ChainInput, ChainState, EulerInput};
use serde::Serialize;

use crate::sweep::Sweep;
use crate::{Objective, PlanLimits};

/// The most sweeps (monotone runs of α) one plan holds; a [`Plan`] stores them inline so
/// it is `Copy` and evaluating it never allocates.
pub const MAX_SWEEPS: usize = 8;

/// The reference at one instant: state, inputs and their rates, in both coordinates.
///
/// ```
/// # use nswrist_geometry::Euler;
/// # use nswrist_plan::{PlanLimits, Planner};
/// # let planner = Planner::new(PlanLimits::default()).unwrap();
/// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
/// let r = plan.sample(2.0);
/// // Both coordinates agree: z2 = sin β, u1 = v1, u2 = cos β·v2 (eq. 17).
/// assert!((r.z.z2 - r.euler.beta.sin()).abs() < 1e-15 && r.u.u1 == r.v.v1);
/// assert!((r.u.u2 - r.euler.beta.cos() * r.v.v2).abs() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Reference {
    /// The time, s.
    pub t: f64,
    /// z_r = (α, sin β, γ).
    pub z: ChainState,
    /// u_r: u1 in rad/s, u2 in 1/s. Obeys ż = (u1, u2, z2·u1) (eq. 18).
    pub u: ChainInput,
    /// u̇_r: rad/s², 1/s².
    pub u_dot: ChainInput,
    /// (α, β, γ), rad.
    pub euler: Euler,
    /// v_r = (α̇, β̇), rad/s.
    pub v: EulerInput,
    /// v̇_r, rad/s².
    pub v_dot: EulerInput,
}

impl Reference {
    pub(crate) fn new(t: f64, z: ChainState, u: ChainInput, u_dot: ChainInput) -> Self {
        // |z2| ≤ sin c < 1 on every plan, so cos β > 0.
        let cb = (1.0 - z.z2 * z.z2).max(f64::MIN_POSITIVE).sqrt();
        let beta = z.z2.asin();
        let v2 = u.u2 / cb;
        Self {
            t,
            z,
            u,
            u_dot,
            euler: Euler::new(z.z1, beta, z.z3),
            v: EulerInput::new(u.u1, v2),
            // d/dt (u2 / cos β) = u̇2 / cos β + v2²·tan β.
            v_dot: EulerInput::new(u_dot.u1, u_dot.u2 / cb + v2 * v2 * z.z2 / cb),
        }
    }

    fn at_rest(t: f64, z: ChainState) -> Self {
        Self::new(t, z, ChainInput::ZERO, ChainInput::ZERO)
    }
}

/// The largest values along a plan (sampled densely at construction).
///
/// ```
/// # use nswrist_geometry::Euler;
/// # use nswrist_plan::{PlanLimits, Planner};
/// # let planner = Planner::new(PlanLimits::default()).unwrap();
/// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
/// let p = plan.peaks();
/// // No sample of a fine grid exceeds them (to the plan's own tolerance).
/// let worst = (0..=6000).map(|k| plan.sample(k as f64 * 1e-3).v.v1.abs()).fold(0.0, f64::max);
/// assert!(worst <= p.v1 * (1.0 + 1e-9) && p.v1 <= 1.0 && p.alpha <= 1.0);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PlanPeaks {
    /// max |α|, rad.
    pub alpha: f64,
    /// max |β|, rad.
    pub beta: f64,
    /// max |v1|, rad/s.
    pub v1: f64,
    /// max |v2|, rad/s.
    pub v2: f64,
    /// max |v̇1|, rad/s².
    pub a1: f64,
    /// max |v̇2|, rad/s².
    pub a2: f64,
}

/// A feasible rest-to-rest reference from a start to a goal orientation.
///
/// Built by [`Planner::plan`](crate::Planner::plan) (feasible) or
/// [`Planner::solve`](crate::Planner::solve) (any [`Objective`]); evaluated in closed form by
/// [`Plan::sample`] (no allocation, no search beyond the ≤ [`MAX_SWEEPS`] sweeps).
/// Before t = 0 it rests at the start, after t = [`Plan::duration`] at the goal.
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_plan::{PlanLimits, Planner};
/// let planner = Planner::new(PlanLimits::default()).unwrap();
/// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
/// // The nonholonomic constraint γ̇ = sin β·α̇ (eq. 16) by a central difference.
/// let (t, h) = (2.5, 1e-5);
/// let dgamma = (plan.sample(t + h).euler.gamma - plan.sample(t - h).euler.gamma) / (2.0 * h);
/// let r = plan.sample(t);
/// assert!((dgamma - r.euler.beta.sin() * r.v.v1).abs() < 1e-8);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Plan {
    pub(crate) start: ChainState,
    pub(crate) goal: ChainState,
    pub(crate) duration: f64,
    pub(crate) shortest: f64,
    pub(crate) limits: PlanLimits,
    pub(crate) sweeps: [Sweep; MAX_SWEEPS],
    pub(crate) count: usize,
    pub(crate) peaks: PlanPeaks,
    pub(crate) objective: Objective,
    pub(crate) iterations: usize,
    pub(crate) lower_bound: f64,
    pub(crate) energy: f64,
}

impl Plan {
    /// The planned duration T, s.
    ///
    /// ```
    /// # use nswrist_geometry::Euler;
    /// # use nswrist_plan::{PlanLimits, Planner};
    /// # let planner = Planner::new(PlanLimits::default()).unwrap();
    /// // Section VI's move, (1, 0.5, 0.1) to home, in 6 s.
    /// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
    /// assert_eq!(plan.duration(), 6.0);
    /// assert_eq!(plan.sample(6.0).euler.to_array(), [0.0, 0.0, 0.0]);
    /// ```
    pub const fn duration(&self) -> f64 {
        self.duration
    }

    /// The shortest duration of this path under the limits, s (≤ [`Self::duration`]).
    ///
    /// ```
    /// # use nswrist_geometry::Euler;
    /// # use nswrist_plan::{PlanLimits, Planner};
    /// # let planner = Planner::new(PlanLimits::default()).unwrap();
    /// // Section VI's move, (1, 0.5, 0.1) to home, in 6 s.
    /// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
    /// let shortest = plan.shortest_duration();
    /// assert!(shortest > plan.lower_bound_duration() && shortest <= 6.0);
    /// let q0 = Euler::new(1.0, 0.5, 0.1);
    /// assert!(planner.plan(&q0, &Euler::ZERO, shortest).is_ok());
    /// assert!(planner.plan(&q0, &Euler::ZERO, 0.99 * shortest).is_err());
    /// ```
    pub const fn shortest_duration(&self) -> f64 {
        self.shortest
    }

    /// The limits the plan respects.
    ///
    /// ```
    /// # use nswrist_geometry::Euler;
    /// # use nswrist_plan::{PlanLimits, Planner};
    /// # let planner = Planner::new(PlanLimits::default()).unwrap();
    /// // Section VI's move, (1, 0.5, 0.1) to home, in 6 s.
    /// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
    /// assert_eq!(plan.limits(), &PlanLimits::default());
    /// assert!(plan.peaks().v2 <= plan.limits().v2_max);
    /// ```
    pub const fn limits(&self) -> &PlanLimits {
        &self.limits
    }

    /// The sweeps of α, in time order (empty when start = goal).
    ///
    /// ```
    /// # use nswrist_geometry::Euler;
    /// # use nswrist_plan::{PlanLimits, Planner};
    /// # let planner = Planner::new(PlanLimits::default()).unwrap();
    /// // Section VI's move, (1, 0.5, 0.1) to home, in 6 s.
    /// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
    /// // α falls monotonically from 1 to 0: one sweep, over the whole 6 s.
    /// let sweeps = plan.sweeps();
    /// assert_eq!(sweeps.len(), 1);
    /// assert_eq!((sweeps[0].alpha0, sweeps[0].delta, sweeps[0].duration), (1.0, -1.0, 6.0));
    /// ```
    pub fn sweeps(&self) -> &[Sweep] {
        &self.sweeps[..self.count]
    }

    /// The start in chain coordinates.
    ///
    /// ```
    /// # use nswrist_geometry::Euler;
    /// # use nswrist_plan::{PlanLimits, Planner};
    /// # let planner = Planner::new(PlanLimits::default()).unwrap();
    /// // Section VI's move, (1, 0.5, 0.1) to home, in 6 s.
    /// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
    /// assert_eq!(plan.start().to_array(), [1.0, 0.5f64.sin(), 0.1]); // eq. 17
    /// ```
    pub const fn start(&self) -> ChainState {
        self.start
    }

    /// The goal in chain coordinates.
    ///
    /// ```
    /// # use nswrist_geometry::Euler;
    /// # use nswrist_plan::{PlanLimits, Planner};
    /// # let planner = Planner::new(PlanLimits::default()).unwrap();
    /// // Section VI's move, (1, 0.5, 0.1) to home, in 6 s.
    /// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
    /// assert_eq!(plan.goal(), nswrist_model::ChainState::ZERO);
    /// assert_eq!(plan.sample(7.0).z, plan.goal()); // at rest after T
    /// ```
    pub const fn goal(&self) -> ChainState {
        self.goal
    }

    /// The largest |α|, |β|, |v1|, |v2| along the plan.
    ///
    /// ```
    /// # use nswrist_geometry::Euler;
    /// # use nswrist_plan::{PlanLimits, Planner};
    /// # let planner = Planner::new(PlanLimits::default()).unwrap();
    /// // Section VI's move, (1, 0.5, 0.1) to home, in 6 s.
    /// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
    /// // The largest |β| is at least the start's 0.5 rad, and within c = 1.
    /// assert!(plan.peaks().beta >= 0.5 && plan.peaks().beta <= 1.0);
    /// ```
    pub const fn peaks(&self) -> &PlanPeaks {
        &self.peaks
    }

    /// The reference at time `t` (s); at rest at the start for t ≤ 0 and at the goal for
    /// t ≥ T. Closed form: O([`MAX_SWEEPS`]), no allocation.
    ///
    /// ```
    /// # use nswrist_geometry::Euler;
    /// # use nswrist_plan::{PlanLimits, Planner};
    /// # let planner = Planner::new(PlanLimits::default()).unwrap();
    /// // Section VI's move, (1, 0.5, 0.1) to home, in 6 s.
    /// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
    /// // ż3 = z2·u1 (eq. 18) by a central difference, and rest at both ends.
    /// let (t, h) = (2.0, 1e-5);
    /// let dz3 = (plan.sample(t + h).z.z3 - plan.sample(t - h).z.z3) / (2.0 * h);
    /// let r = plan.sample(t);
    /// assert!((dz3 - r.z.z2 * r.u.u1).abs() < 1e-8);
    /// assert_eq!((plan.sample(-1.0).u.u1, plan.sample(6.0).u.u2), (0.0, 0.0));
    /// ```
    pub fn sample(&self, t: f64) -> Reference {
        if self.count == 0 || t.is_nan() || t <= 0.0 {
            return Reference::at_rest(t, self.start);
        }
        if t >= self.duration {
            return Reference::at_rest(t, self.goal);
        }
        let sweeps = self.sweeps();
        let k = sweeps.iter().rposition(|s| s.t0 <= t).unwrap_or_default();
        let s = &sweeps[k];
        let tau = ((t - s.t0) / s.duration).clamp(0.0, 1.0);
        let (z, u, u_dot) = s.at(tau);
        Reference::new(t, z, u, u_dot)
    }

    /// The objective the plan was made for.
    ///
    /// ```
    /// # use nswrist_geometry::Euler;
    /// # use nswrist_plan::{PlanLimits, Planner};
    /// # let planner = Planner::new(PlanLimits::default()).unwrap();
    /// // Section VI's move, (1, 0.5, 0.1) to home, in 6 s.
    /// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
    /// assert_eq!(plan.objective().name(), "feasible");
    /// ```
    pub const fn objective(&self) -> Objective {
        self.objective
    }

    /// Iterations of the optimiser (Nelder–Mead steps summed over the sweeps); 0 for a
    /// [`Objective::Feasible`] plan.
    ///
    /// ```
    /// # use nswrist_geometry::Euler;
    /// # use nswrist_plan::{Objective, PlanLimits, Planner};
    /// let planner = Planner::new(PlanLimits::default()).unwrap();
    /// let (q0, q1) = (Euler::new(0.5, 0.2, 0.05), Euler::ZERO);
    /// assert_eq!(planner.plan(&q0, &q1, 3.0).unwrap().iterations(), 0);
    /// assert!(planner.solve(&q0, &q1, 3.0, Objective::Time).unwrap().iterations() > 0);
    /// ```
    pub const fn iterations(&self) -> usize {
        self.iterations
    }

    /// A valid lower bound on the duration of any motion from the start to the goal under
    /// the limits, s: the rate- and acceleration-limited motion of α alone, and of β alone.
    ///
    /// ```
    /// # use nswrist_geometry::Euler;
    /// # use nswrist_plan::{PlanLimits, Planner};
    /// # let planner = Planner::new(PlanLimits::default()).unwrap();
    /// // Section VI's move, (1, 0.5, 0.1) to home, in 6 s.
    /// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
    /// // α must move by 1 rad at |α̇| ≤ 1 rad/s, |α̈| ≤ 10 rad/s²: at least
    /// // 1/1 + 1/10 = 1.1 s (accelerate, coast, brake).
    /// assert!((plan.lower_bound_duration() - 1.1).abs() < 1e-9);
    /// ```
    pub const fn lower_bound_duration(&self) -> f64 {
        self.lower_bound
    }

    /// ∫₀ᵀ (v1² + v2²) dt, rad²/s.
    ///
    /// ```
    /// # use nswrist_geometry::Euler;
    /// # use nswrist_plan::{PlanLimits, Planner};
    /// # let planner = Planner::new(PlanLimits::default()).unwrap();
    /// // Section VI's move, (1, 0.5, 0.1) to home, in 6 s.
    /// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
    /// // Cauchy–Schwarz: ∫v² ≥ (∫v)²/T, so at least (Δα² + Δβ²)/T = 1.25/6.
    /// assert!(plan.energy() >= 1.25 / 6.0);
    /// // Against the trapezoid rule on a 1 ms grid.
    /// let v2 = |k: i32| { let v = plan.sample(k as f64 * 1e-3).v; v.v1 * v.v1 + v.v2 * v.v2 };
    /// let trapezoid: f64 = (0..6000).map(|k| 0.5e-3 * (v2(k) + v2(k + 1))).sum();
    /// assert!((trapezoid - plan.energy()).abs() < 1e-6 * plan.energy());
    /// ```
    pub const fn energy(&self) -> f64 {
        self.energy
    }

    /// Dense-sampled peaks and the energy of a time-scaled plan (`n` grid intervals per
    /// piece of each sweep, golden-section refined).
    pub(crate) fn measure(&mut self, n: usize) {
        let mut p = PlanPeaks {
            alpha: self.start.z1.abs().max(self.goal.z1.abs()),
            beta: self.start.z2.asin().abs().max(self.goal.z2.asin().abs()),
            ..PlanPeaks::default()
        };
        let mut energy = 0.0;
        for s in self.sweeps() {
            let [alpha, beta, v1, v2, a1, a2] = s.unit_peaks(n, true);
            let t = s.duration;
            p.alpha = p.alpha.max(alpha);
            p.beta = p.beta.max(beta);
            p.v1 = p.v1.max(v1 / t);
            p.v2 = p.v2.max(v2 / t);
            p.a1 = p.a1.max(a1 / (t * t));
            p.a2 = p.a2.max(a2 / (t * t));
            energy += s.unit_energy(ENERGY_PANELS) / t;
        }
        self.peaks = p;
        self.energy = energy;
    }
}

/// Gauss–Legendre panels per piece of a sweep for the energy integral.
pub(crate) const ENERGY_PANELS: usize = 16;

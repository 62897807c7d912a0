//! The search for a feasible path and its time scaling.

use nswrist_geometry::Euler;
use nswrist_model::{ChainState, golden_section};
use serde::{Deserialize, Serialize};

use crate::plan::{MAX_SWEEPS, Plan, PlanPeaks};
use crate::sweep::Sweep;
use crate::{LimbLimits, Objective, PlanError};

/// Grid of via α (per unit of the interval [−c, c]) in the two-sweep search.
const VIA_ALPHA_GRID: usize = 40;
/// Grid of via sin β in [−sin c, sin c] in the two-sweep search.
const VIA_Z2_GRID: usize = 20;
/// Grid of the reversal amplitude A in the many-sweep search.
const AMPLITUDE_GRID: usize = 10;
/// Samples of τ per sweep while ranking candidates.
const COARSE_SAMPLES: usize = 48;
/// Samples of τ per sweep (then golden-section refined) for the chosen plan.
const FINE_SAMPLES: usize = 2048;
/// Sweeps shorter than this (rad) are not considered: their slope sin β = dγ/dα explodes.
const MIN_SWEEP: f64 = 1e-3;
/// Start and goal closer than this in every chain coordinate need no motion.
const SAME_POSE: f64 = 1e-12;

/// The limits a plan respects, as in a `[plan]` table (keys `c`, `v1_max`, `v2_max`,
/// `a1_max`, `a2_max`, `margin`).
///
/// Defaults: c = 1 rad (the paper's), |v1|, |v2| ≤ 1 rad/s, |v̇1|, |v̇2| ≤ 10 rad/s².
///
/// ```
/// use nswrist_plan::PlanLimits;
/// let l: PlanLimits = toml::from_str("v1_max = 0.5\nmargin = 0.02").unwrap();
/// assert_eq!((l.c, l.v1_max, l.v2_max, l.margin), (1.0, 0.5, 1.0, 0.02));
/// assert!(toml::from_str::<PlanLimits>("v_max = 0.5").is_err()); // unknown key
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlanLimits {
    /// Workspace bound c of |α|, |β| ≤ c along the whole path (eq. 21), rad, in (0, π/2).
    pub c: f64,
    /// Limit on |v1| = |α̇|, rad/s.
    pub v1_max: f64,
    /// Limit on |v2| = |β̇|, rad/s.
    pub v2_max: f64,
    /// Limit on |v̇1| = |α̈|, rad/s².
    pub a1_max: f64,
    /// Limit on |v̇2| = |β̈|, rad/s².
    pub a2_max: f64,
    /// Room kept for the tracking error, rad, in [0, c): the path stays within
    /// |α|, |β| ≤ c − margin except where the start or the goal itself lies closer to c
    /// (the paper's start has α = c): a sweep never passes its own end values there.
    pub margin: f64,
}

impl Default for PlanLimits {
    fn default() -> Self {
        Self {
            c: 1.0,
            v1_max: 1.0,
            v2_max: 1.0,
            a1_max: DEFAULT_ACCEL,
            a2_max: DEFAULT_ACCEL,
            margin: DEFAULT_MARGIN,
        }
    }
}

/// The default [`PlanLimits::margin`], rad: fifty times the tracking error of the paper's
/// disturbance (2e-4 rad) and far above the zero-order-hold lag of α (≈ 1e-5 rad).
pub const DEFAULT_MARGIN: f64 = 0.01;

/// The default [`PlanLimits::a1_max`] and [`PlanLimits::a2_max`], rad/s².
pub const DEFAULT_ACCEL: f64 = 10.0;

/// A `[plan]` table of a scenario: the duration, the limits and the objective. The start and
/// the goal are the scenario's `[initial]` and `[goal]`.
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_plan::PlanSpec;
/// // The `[plan]` of the plan-track scenario: 6 s, the default limits.
/// let spec: PlanSpec = toml::from_str("duration = 6.0").unwrap();
/// let plan = spec.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO).unwrap();
/// assert_eq!(plan.duration(), 6.0);
/// assert!(plan.peaks().v1 <= spec.v1_max);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanSpec {
    /// The planned duration T, s.
    pub duration: f64,
    /// Workspace bound c, rad (default 1).
    #[serde(default = "default_c")]
    pub c: f64,
    /// Limit on |v1|, rad/s (default 1).
    #[serde(default = "default_rate")]
    pub v1_max: f64,
    /// Limit on |v2|, rad/s (default 1).
    #[serde(default = "default_rate")]
    pub v2_max: f64,
    /// Room kept inside c for the tracking error, rad (default [`DEFAULT_MARGIN`]).
    #[serde(default = "default_margin")]
    pub margin: f64,
    /// Limit on |v̇1|, rad/s² (default [`DEFAULT_ACCEL`]).
    #[serde(default = "default_accel")]
    pub a1_max: f64,
    /// Limit on |v̇2|, rad/s² (default [`DEFAULT_ACCEL`]).
    #[serde(default = "default_accel")]
    pub a2_max: f64,
    /// What the plan optimises (default [`Objective::Feasible`], today's planner, so that
    /// existing scenarios keep their results). For [`Objective::Time`] the plan's own
    /// duration replaces `duration`.
    #[serde(default)]
    pub objective: Objective,
}

fn default_accel() -> f64 {
    DEFAULT_ACCEL
}

fn default_margin() -> f64 {
    DEFAULT_MARGIN
}

fn default_c() -> f64 {
    PlanLimits::default().c
}

fn default_rate() -> f64 {
    1.0
}

impl PlanSpec {
    /// The limits of this table.
    ///
    /// ```
    /// use nswrist_plan::{PlanLimits, PlanSpec};
    /// let spec: PlanSpec = toml::from_str("duration = 6.0\nv2_max = 0.5").unwrap();
    /// assert_eq!(spec.limits(), PlanLimits { v2_max: 0.5, ..PlanLimits::default() });
    /// ```
    pub const fn limits(&self) -> PlanLimits {
        PlanLimits {
            c: self.c,
            v1_max: self.v1_max,
            v2_max: self.v2_max,
            a1_max: self.a1_max,
            a2_max: self.a2_max,
            margin: self.margin,
        }
    }

    /// Plan from `start` to `goal` in `duration` under these limits, for the objective.
    ///
    /// # Errors
    /// As [`Planner::new`] and [`Planner::solve`].
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_plan::{PlanError, PlanSpec};
    /// // 1 s is too short for the paper's move at |v1| ≤ 1 rad/s (α alone needs 1.1 s).
    /// let spec: PlanSpec = toml::from_str("duration = 1.0").unwrap();
    /// let e = spec.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO).unwrap_err();
    /// let PlanError::TooShort { shortest, .. } = e else { panic!("{e}") };
    /// assert!(shortest > 1.1);
    /// ```
    pub fn plan(&self, start: &Euler, goal: &Euler) -> Result<Plan, PlanError> {
        Planner::new(self.limits())?.solve(start, goal, self.duration, self.objective)
    }
}

/// A validated set of limits and the path search.
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_plan::{PlanLimits, Planner};
/// let planner = Planner::new(PlanLimits::default()).unwrap();
/// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
/// let end = plan.sample(6.0);
/// assert!(end.euler.alpha.abs() < 1e-15 && end.v.v2 == 0.0);
/// // α never passes the start's |α| = c = 1.
/// assert!(plan.peaks().alpha <= 1.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Planner {
    limits: PlanLimits,
    limbs: Option<LimbLimits>,
}

/// The knots of a candidate path: (α, sin β, γ) at each junction, with u = 0 there.
#[derive(Clone, Copy, Debug)]
struct Knots {
    k: [(f64, f64, f64); MAX_SWEEPS + 1],
    n: usize,
}

impl Knots {
    fn new(points: &[(f64, f64, f64)]) -> Self {
        let mut k = [(0.0, 0.0, 0.0); MAX_SWEEPS + 1];
        let n = points.len().min(MAX_SWEEPS + 1);
        k[..n].copy_from_slice(&points[..n]);
        Self { k, n }
    }

    fn sweeps(&self) -> impl Iterator<Item = Sweep> + '_ {
        self.k[..self.n].windows(2).map(|w| {
            let (a0, s0, g0) = w[0];
            let (a1, s1, g1) = w[1];
            Sweep::hermite(a0, a1 - a0, (g0, s0), (g1, s1))
        })
    }
}

/// The result of the path search of a [`Planner`] for one start and goal: the fastest
/// candidate's sweeps, each lasting its own shortest duration. Planning from it at any
/// duration ([`Self::plan`], [`Self::solve`]) repeats no search, and gives what the
/// planner's own [`Planner::plan`] and [`Planner::solve`] give.
///
/// ```
/// # use nswrist_geometry::Euler;
/// # use nswrist_plan::{PlanLimits, Planner};
/// let planner = Planner::new(PlanLimits::default()).unwrap();
/// let (q0, home) = (Euler::new(1.0, 0.5, 0.1), Euler::ZERO); // Section VI's move
/// let path = planner.path(&q0, &home).unwrap();
/// // One search, any duration: the plans of the planner, bit for bit.
/// for t in [2.0, 6.0, 20.0] {
///     assert_eq!(path.plan(t).unwrap(), planner.plan(&q0, &home, t).unwrap());
/// }
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Path {
    pub(crate) planner: Planner,
    pub(crate) start: ChainState,
    pub(crate) goal: ChainState,
    /// The sweeps, their count and the sum of their shortest durations; `None` when
    /// start = goal.
    timed: Option<([Sweep; MAX_SWEEPS], usize, f64)>,
}

/// A duration must be positive and finite.
pub(crate) fn check_duration(duration: f64) -> Result<(), PlanError> {
    if duration.is_finite() && duration > 0.0 {
        Ok(())
    } else {
        Err(PlanError::InvalidParameter {
            parameter: "duration",
            value: duration,
            reason: "must be positive and finite",
        })
    }
}

impl Path {
    /// The planner that searched this path.
    ///
    /// ```
    /// # use nswrist_geometry::Euler;
    /// # use nswrist_plan::{PlanLimits, Planner};
    /// let planner = Planner::new(PlanLimits::default()).unwrap();
    /// let (q0, home) = (Euler::new(1.0, 0.5, 0.1), Euler::ZERO); // Section VI's move
    /// assert_eq!(planner.path(&q0, &home).unwrap().planner(), &planner);
    /// ```
    pub const fn planner(&self) -> &Planner {
        &self.planner
    }

    /// The shortest duration T* (s) of the path under the limits; 0 when start = goal.
    ///
    /// ```
    /// # use nswrist_geometry::Euler;
    /// # use nswrist_plan::{PlanLimits, Planner};
    /// let planner = Planner::new(PlanLimits::default()).unwrap();
    /// let (q0, home) = (Euler::new(1.0, 0.5, 0.1), Euler::ZERO); // Section VI's move
    /// // One quintic sweep of Δα = 1 rad: peak |α̇| = 15/8 rad/s per second of sweep, so
    /// // at |v1| ≤ 1 rad/s it takes at least 15/8 s.
    /// let shortest = planner.path(&q0, &home).unwrap().shortest_duration();
    /// assert!(shortest >= 15.0 / 8.0 - 1e-12);
    /// assert_eq!(planner.path(&home, &home).unwrap().shortest_duration(), 0.0);
    /// ```
    pub fn shortest_duration(&self) -> f64 {
        self.timed.map_or(0.0, |(_, _, shortest)| shortest)
    }

    /// The rest-to-rest plan along this path in `duration` seconds: [`Planner::plan`]
    /// without its search.
    ///
    /// # Errors
    /// As [`Planner::plan`], except the errors of the search ([`PlanError::OutsideWorkspace`],
    /// [`PlanError::NoPath`]), which [`Planner::path`] reported.
    ///
    /// ```
    /// # use nswrist_geometry::Euler;
    /// # use nswrist_plan::{PlanLimits, Planner};
    /// let planner = Planner::new(PlanLimits::default()).unwrap();
    /// let (q0, home) = (Euler::new(1.0, 0.5, 0.1), Euler::ZERO); // Section VI's move
    /// let path = planner.path(&q0, &home).unwrap();
    /// // Stretching a plan k times divides its rates by k.
    /// let (fast, slow) = (path.plan(2.0).unwrap(), path.plan(6.0).unwrap());
    /// assert!((fast.peaks().v1 - 3.0 * slow.peaks().v1).abs() < 1e-9);
    /// assert!(path.plan(0.5).is_err()); // below T*
    /// ```
    pub fn plan(&self, duration: f64) -> Result<Plan, PlanError> {
        check_duration(duration)?;
        let (zs, zg) = (self.start, self.goal);
        let limits = self.planner.limits;
        let mut plan = Plan {
            start: zs,
            goal: zg,
            duration,
            shortest: 0.0,
            limits,
            sweeps: [Sweep::default(); MAX_SWEEPS],
            count: 0,
            peaks: PlanPeaks::default(),
            objective: Objective::Feasible,
            iterations: 0,
            lower_bound: lower_bound(&limits, zs, zg),
            energy: 0.0,
        };
        let Some((sweeps, count, shortest)) = self.timed else {
            plan.measure(FINE_SAMPLES);
            return Ok(plan);
        };
        // Each sweep gets the same multiple of its own shortest time, so every rate scales
        // by shortest / duration.
        plan.sweeps = sweeps;
        plan.count = count;
        if duration < shortest {
            return Err(PlanError::TooShort {
                duration,
                shortest,
                v1_max: limits.v1_max,
                v2_max: limits.v2_max,
                a1_max: limits.a1_max,
                a2_max: limits.a2_max,
            });
        }
        if let Some(l) = &self.planner.limbs {
            if plan
                .sweeps()
                .iter()
                .any(|s| !l.unit_peaks(s, FINE_SAMPLES).1)
            {
                let [stroke_min, stroke_max] = l.stroke();
                return Err(PlanError::LimbStroke {
                    stroke_min,
                    stroke_max,
                });
            }
        }
        let scale = duration / shortest;
        let mut t0 = 0.0;
        for s in &mut plan.sweeps[..plan.count] {
            s.t0 = t0;
            s.duration *= scale;
            t0 += s.duration;
        }
        plan.shortest = shortest;
        plan.measure(FINE_SAMPLES);
        Ok(plan)
    }
}

impl Planner {
    /// Validate the limits.
    ///
    /// # Errors
    /// [`PlanError::InvalidParameter`] naming `c` (outside (0, π/2)), `margin` (outside
    /// [0, c)), `v1_max`, `v2_max`, `a1_max` or `a2_max` (not positive and finite).
    ///
    /// ```
    /// use nswrist_plan::{PlanError, PlanLimits, Planner};
    /// // The chain form needs |β| < π/2, so c ≥ π/2 is refused by name.
    /// let e = Planner::new(PlanLimits { c: 1.6, ..PlanLimits::default() }).unwrap_err();
    /// assert!(matches!(e, PlanError::InvalidParameter { parameter: "c", .. }));
    /// let e = Planner::new(PlanLimits { v1_max: 0.0, ..PlanLimits::default() }).unwrap_err();
    /// assert!(matches!(e, PlanError::InvalidParameter { parameter: "v1_max", .. }));
    /// ```
    pub fn new(limits: PlanLimits) -> Result<Self, PlanError> {
        let c = limits.c;
        if !(c.is_finite() && c > 0.0 && c < std::f64::consts::FRAC_PI_2) {
            return Err(PlanError::InvalidParameter {
                parameter: "c",
                value: c,
                reason: "must lie in (0, π/2)",
            });
        }
        let m = limits.margin;
        if !(m.is_finite() && m >= 0.0 && m < c) {
            return Err(PlanError::InvalidParameter {
                parameter: "margin",
                value: m,
                reason: "must lie in [0, c)",
            });
        }
        for (parameter, value) in [
            ("v1_max", limits.v1_max),
            ("v2_max", limits.v2_max),
            ("a1_max", limits.a1_max),
            ("a2_max", limits.a2_max),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(PlanError::InvalidParameter {
                    parameter,
                    value,
                    reason: "must be positive and finite",
                });
            }
        }
        Ok(Self {
            limits,
            limbs: None,
        })
    }

    /// The same planner, also keeping the limb lengths in a stroke and their rates under a
    /// speed limit along every plan (through IK): the shortest durations account for the
    /// limb speed, and a path whose limbs leave the stroke is refused.
    ///
    /// ```
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_plan::{LimbLimits, PlanLimits, Planner};
    /// let planner = Planner::new(PlanLimits::default()).unwrap();
    /// let (q0, home) = (Euler::new(1.0, 0.5, 0.1), Euler::ZERO);
    /// // Limbs no faster than 5 cm/s make the paper's move slower.
    /// let limbs = LimbLimits::new(&Geometry::default(), [0.15, 0.6], 0.05).unwrap();
    /// let slow = planner.with_limbs(limbs);
    /// let t_free = planner.shortest_duration(&q0, &home).unwrap();
    /// assert!(slow.shortest_duration(&q0, &home).unwrap() > t_free);
    /// assert_eq!(slow.limbs(), Some(&limbs));
    /// ```
    #[must_use]
    pub const fn with_limbs(self, limbs: LimbLimits) -> Self {
        Self {
            limits: self.limits,
            limbs: Some(limbs),
        }
    }

    /// The limb limits, if any.
    ///
    /// ```
    /// use nswrist_plan::{PlanLimits, Planner};
    /// assert_eq!(Planner::new(PlanLimits::default()).unwrap().limbs(), None);
    /// ```
    pub const fn limbs(&self) -> Option<&LimbLimits> {
        self.limbs.as_ref()
    }

    /// The limits.
    ///
    /// ```
    /// use nswrist_plan::{PlanLimits, Planner};
    /// let limits = PlanLimits { c: 0.8, ..PlanLimits::default() };
    /// assert_eq!(Planner::new(limits).unwrap().limits().c, 0.8);
    /// ```
    pub const fn limits(&self) -> &PlanLimits {
        &self.limits
    }

    /// The shortest duration (s) of the planner's path from `start` to `goal` under the
    /// limits; 0 when start = goal.
    ///
    /// # Errors
    /// As [`Self::plan`], without [`PlanError::TooShort`].
    ///
    /// ```
    /// # use nswrist_geometry::Euler;
    /// # use nswrist_plan::{PlanLimits, Planner};
    /// let planner = Planner::new(PlanLimits::default()).unwrap();
    /// let (q0, home) = (Euler::new(1.0, 0.5, 0.1), Euler::ZERO); // Section VI's move
    /// let shortest = planner.shortest_duration(&q0, &home).unwrap();
    /// // No shorter than the α-only bound 1.1 s; planning in it meets a limit with equality.
    /// assert!(shortest > 1.1);
    /// let plan = planner.plan(&q0, &home, shortest).unwrap();
    /// let p = plan.peaks();
    /// let ratio = (p.v1 / 1.0).max(p.v2 / 1.0).max(p.a1 / 10.0).max(p.a2 / 10.0);
    /// assert!((ratio - 1.0).abs() < 1e-6, "{ratio}");
    /// ```
    pub fn shortest_duration(&self, start: &Euler, goal: &Euler) -> Result<f64, PlanError> {
        Ok(self.path(start, goal)?.shortest_duration())
    }

    /// The path search from `start` to `goal`, done once: its [`Path`] gives the shortest
    /// duration and plans at any duration ([`Path::plan`], [`Path::solve`]) without
    /// searching again, with the same results as [`Self::plan`] and [`Self::solve`].
    ///
    /// # Errors
    /// As [`Self::shortest_duration`].
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_plan::{PlanError, PlanLimits, Planner};
    /// let planner = Planner::new(PlanLimits::default()).unwrap();
    /// // A goal with β = 1.2 rad lies outside |β| ≤ c = 1.
    /// let e = planner.path(&Euler::new(1.0, 0.5, 0.1), &Euler::new(0.0, 1.2, 0.0)).unwrap_err();
    /// assert!(matches!(e, PlanError::OutsideWorkspace { which: "goal", .. }), "{e}");
    /// ```
    pub fn path(&self, start: &Euler, goal: &Euler) -> Result<Path, PlanError> {
        let (zs, zg) = self.endpoints(start, goal)?;
        let timed = self.best(zs, zg)?.map(|(knots, _)| self.timed(&knots));
        Ok(Path {
            planner: *self,
            start: zs,
            goal: zg,
            timed,
        })
    }

    /// A rest-to-rest plan from `start` to `goal` in `duration` seconds.
    ///
    /// # Errors
    /// - [`PlanError::InvalidParameter`] (`duration`) for a duration not positive and finite;
    /// - [`PlanError::OutsideWorkspace`] for a start or goal outside |α|, |β| ≤ c;
    /// - [`PlanError::NoPath`] when no path of the family keeps |β| ≤ c;
    /// - [`PlanError::TooShort`] with the shortest feasible duration when the rate limits
    ///   cannot be met in `duration`.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_plan::{PlanLimits, Planner, replay};
    /// let planner = Planner::new(PlanLimits::default()).unwrap();
    /// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
    /// // Replayed through eq. 16 by RK4, the plan's rates land on its own poses.
    /// assert!(replay(&plan, 2000).max_error < 1e-10);
    /// let e = planner.plan(&Euler::ZERO, &Euler::new(0.5, 0.0, 0.0), -1.0).unwrap_err();
    /// assert!(e.to_string().starts_with("`duration` = -1"), "{e}");
    /// ```
    pub fn plan(&self, start: &Euler, goal: &Euler, duration: f64) -> Result<Plan, PlanError> {
        check_duration(duration)?;
        self.path(start, goal)?.plan(duration)
    }

    /// The sweeps of `knots`, each lasting its own shortest (fine) duration, and their sum.
    fn timed(&self, knots: &Knots) -> ([Sweep; MAX_SWEEPS], usize, f64) {
        let mut sweeps = [Sweep::default(); MAX_SWEEPS];
        let mut shortest = 0.0;
        let mut count = 0;
        for (slot, s) in sweeps.iter_mut().zip(knots.sweeps()) {
            *slot = s;
            slot.duration = s.shortest(&self.limits, FINE_SAMPLES);
            if let Some(l) = &self.limbs {
                slot.duration = slot
                    .duration
                    .max(l.unit_peaks(&s, FINE_SAMPLES).0 / l.speed_max());
            }
            shortest += slot.duration;
            count += 1;
        }
        (sweeps, count, shortest)
    }

    /// The α terms of the shortest duration of a quintic sweep of |Δα| = `delta`.
    fn alpha_time(&self, delta: f64) -> f64 {
        use crate::sweep::{QUINTIC_PEAK_ACCEL, QUINTIC_PEAK_RATE};
        (delta * QUINTIC_PEAK_RATE / self.limits.v1_max)
            .max((delta * QUINTIC_PEAK_ACCEL / self.limits.a1_max).sqrt())
    }

    pub(crate) fn endpoints(
        &self,
        start: &Euler,
        goal: &Euler,
    ) -> Result<(ChainState, ChainState), PlanError> {
        let c = self.limits.c;
        for (which, q) in [("start", start), ("goal", goal)] {
            if !q.is_finite() || q.alpha.abs() > c || q.beta.abs() > c {
                return Err(PlanError::OutsideWorkspace {
                    which,
                    alpha: q.alpha,
                    beta: q.beta,
                    c,
                });
            }
        }
        Ok((
            ChainState::from_euler(start)?,
            ChainState::from_euler(goal)?,
        ))
    }

    /// Feasible in the workspace: every knot |α| ≤ c, every sweep long enough and
    /// max |sin β| ≤ sin c. Returns the (coarse) shortest duration.
    fn cost(&self, knots: &Knots) -> Option<f64> {
        let inner = self.limits.c - self.limits.margin;
        let n = knots.n;
        if knots.k[1..n - 1].iter().any(|k| k.0.abs() > inner) {
            return None;
        }
        let s_inner = inner.sin();
        let mut total = 0.0;
        for s in knots.sweeps() {
            // NaN fails both tests and is refused too.
            let long_enough = s.delta.abs() >= MIN_SWEEP;
            let ends = s.z2_at(0.0).abs().max(s.z2_at(1.0).abs());
            let in_bound = s.peak_z2() <= s_inner.max(ends);
            if !long_enough || !in_bound {
                return None;
            }
            total += s.shortest(&self.limits, COARSE_SAMPLES);
        }
        Some(total)
    }

    /// The fastest candidate: the direct sweep, two sweeps through a via point on a grid,
    /// else 3 to [`MAX_SWEEPS`] sweeps reversing at ±A. `None` when start = goal.
    fn best(&self, zs: ChainState, zg: ChainState) -> Result<Option<(Knots, f64)>, PlanError> {
        let d = [zs.z1 - zg.z1, zs.z2 - zg.z2, zs.z3 - zg.z3];
        if d.iter().all(|x| x.abs() <= SAME_POSE) {
            return Ok(None);
        }
        let c = self.limits.c;
        let inner = c - self.limits.margin;
        let s_max = inner.sin();
        let a = (zs.z1, zs.z2, zs.z3);
        let b = (zg.z1, zg.z2, zg.z3);
        let mut best: Option<(Knots, f64)> = None;
        // The α part of a candidate's duration, a lower bound of its cost: a candidate whose
        // bound is no shorter than the best so far cannot win (the search keeps the first
        // of equals), so it is skipped unevaluated.
        let alpha_bound = |knots: &[f64]| -> f64 {
            knots
                .windows(2)
                .map(|w| self.alpha_time((w[1] - w[0]).abs()))
                .sum()
        };
        let beaten = |bound: f64, best: &Option<(Knots, f64)>| {
            best.as_ref().is_some_and(|(_, t)| bound >= *t)
        };
        let consider = |knots: Knots, best: &mut Option<(Knots, f64)>| {
            let mut alphas = [0.0; MAX_SWEEPS + 1];
            for (x, k) in alphas.iter_mut().zip(&knots.k[..knots.n]) {
                *x = k.0;
            }
            if beaten(alpha_bound(&alphas[..knots.n]), best) {
                return;
            }
            if let Some(cost) = self.cost(&knots) {
                if best.as_ref().is_none_or(|(_, t)| cost < *t) {
                    *best = Some((knots, cost));
                }
            }
        };
        // One sweep.
        consider(Knots::new(&[a, b]), &mut best);
        // Two sweeps through (α1, z2_1, γ1): α1 and z2_1 on a grid, γ1 minimising the peak
        // |sin β| (a convex function of γ1: golden section).
        for i in 0..=VIA_ALPHA_GRID {
            let a1 = -inner + 2.0 * inner * i as f64 / VIA_ALPHA_GRID as f64;
            if (a1 - a.0).abs() < MIN_SWEEP || (a1 - b.0).abs() < MIN_SWEEP {
                continue;
            }
            if beaten(alpha_bound(&[a.0, a1, b.0]), &best) {
                continue;
            }
            for j in 0..=VIA_Z2_GRID {
                let s1 = -s_max + 2.0 * s_max * j as f64 / VIA_Z2_GRID as f64;
                let g1 = best_via_gamma(a, b, a1, s1);
                consider(Knots::new(&[a, (a1, s1, g1), b]), &mut best);
            }
        }
        if best.is_some() {
            return Ok(best);
        }
        // Several sweeps between −A and +A, sin β = 0 at the reversals, γ shared among the
        // sweeps in proportion to their length.
        for n in 3..=MAX_SWEEPS {
            for i in 1..=AMPLITUDE_GRID {
                let amp = inner * i as f64 / AMPLITUDE_GRID as f64;
                for first in [-1.0, 1.0] {
                    let mut pts = [(0.0, 0.0, 0.0); MAX_SWEEPS + 1];
                    pts[0] = a;
                    pts[n] = b;
                    for (k, p) in pts.iter_mut().enumerate().take(n).skip(1) {
                        let sign = if k % 2 == 1 { first } else { -first };
                        *p = (sign * amp, 0.0, 0.0);
                    }
                    let length: f64 = pts[..=n].windows(2).map(|w| (w[1].0 - w[0].0).abs()).sum();
                    let mut run = 0.0;
                    for k in 1..n {
                        run += (pts[k].0 - pts[k - 1].0).abs();
                        pts[k].2 = a.2 + (b.2 - a.2) * run / length;
                    }
                    consider(Knots::new(&pts[..=n]), &mut best);
                }
            }
            if best.is_some() {
                return Ok(best);
            }
        }
        Err(PlanError::NoPath {
            delta_gamma: b.2 - a.2,
            c,
            sweeps: MAX_SWEEPS,
        })
    }
}

/// The γ at the via point (α1, z2_1) that minimises max |sin β| over both sweeps.
fn best_via_gamma(a: (f64, f64, f64), b: (f64, f64, f64), a1: f64, s1: f64) -> f64 {
    let peak = |g1: f64| {
        let first = Sweep::hermite(a.0, a1 - a.0, (a.2, a.1), (g1, s1));
        let second = Sweep::hermite(a1, b.0 - a1, (g1, s1), (b.2, b.1));
        first.peak_z2().max(second.peak_z2())
    };
    let span = (a1 - a.0).abs() + (b.0 - a1).abs();
    let centre = a.2 + (b.2 - a.2) * (a1 - a.0).abs() / span;
    let half = 2.0 * span + (b.2 - a.2).abs();
    let (lo, hi) = golden_section(centre - half, centre + half, 60, peak, |f1, f2| f1 <= f2);
    0.5 * (lo + hi)
}

/// The shortest rest-to-rest motion over `distance` of one coordinate with rate ≤ `v` and
/// acceleration ≤ `a`: bang-bang when the rate limit is never reached, else a trapezoid.
pub(crate) fn rest_to_rest_time(distance: f64, v: f64, a: f64) -> f64 {
    let d = distance.abs();
    if d * a <= v * v {
        2.0 * (d / a).sqrt()
    } else {
        d / v + v / a
    }
}

/// A lower bound on the duration of any motion from `zs` to `zg` under the limits: α alone
/// and β alone must each make their change within their rate and acceleration limits.
pub(crate) fn lower_bound(limits: &PlanLimits, zs: ChainState, zg: ChainState) -> f64 {
    let alpha = rest_to_rest_time(zg.z1 - zs.z1, limits.v1_max, limits.a1_max);
    let beta = rest_to_rest_time(zg.z2.asin() - zs.z2.asin(), limits.v2_max, limits.a2_max);
    alpha.max(beta)
}

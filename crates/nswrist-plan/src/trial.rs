//! Checks of a plan that do not trust its construction: a replay through the Euler
//! kinematics by an independent integrator, a dense resampling of every limit, and the
//! planning trial of the validation that compares the objectives on one start and goal.

use nalgebra::Vector3;
use nswrist_geometry::Euler;
use nswrist_model::rk4_step;
use serde::Serialize;

use crate::{Objective, Plan, PlanError, PlanLimits, Planner};

/// Relative slack on a limit in [`limit_ratio`] judgements: the rounding of a peak met with
/// equality (a time-optimal plan runs at its limits).
pub const LIMIT_TOLERANCE: f64 = 1e-9;

/// How far a replay of a plan's rates drifts from the plan's own pose.
///
/// ```
/// # use nswrist_geometry::Euler;
/// # use nswrist_plan::{PlanLimits, Planner, replay};
/// # let planner = Planner::new(PlanLimits::default()).unwrap();
/// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
/// // RK4's error falls like h⁴: 200 steps drift far more than 800.
/// let (coarse, fine) = (replay(&plan, 200), replay(&plan, 800));
/// assert_eq!(fine.steps, 800);
/// assert!(fine.max_error < coarse.max_error / 50.0 && coarse.end_error <= coarse.max_error);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Replay {
    /// max over the steps of |(α, β, γ)_replayed − (α, β, γ)_plan|∞, rad.
    pub max_error: f64,
    /// The same at t = T, rad.
    pub end_error: f64,
    /// RK4 steps taken.
    pub steps: usize,
}

/// Replay `plan`: integrate α̇ = v1(t), β̇ = v2(t), γ̇ = sin β · v1(t) (eq. 16) from the start
/// with the classical RK4 in `steps` steps over [0, T], feeding the plan's v(t) at each
/// stage, and compare the replayed pose with the plan's at every step.
///
/// A plan that meets the nonholonomic constraint exactly leaves only the integrator's
/// O(h⁴) error; one that does not drifts in γ. Allocates nothing.
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_plan::{PlanLimits, Planner, replay};
/// let planner = Planner::new(PlanLimits::default()).unwrap();
/// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
/// let r = replay(&plan, 2000);
/// assert!(r.max_error < 1e-10, "{:e}", r.max_error);
/// ```
pub fn replay(plan: &Plan, steps: usize) -> Replay {
    let steps = steps.max(1);
    let t_end = plan.duration();
    let h = t_end / steps as f64;
    let rhs = |t: f64, q: &Vector3<f64>| {
        let v = plan.sample(t).v;
        Vector3::new(v.v1, v.v2, q[1].sin() * v.v1)
    };
    let s = plan.sample(0.0).euler;
    let mut q = Vector3::new(s.alpha, s.beta, s.gamma);
    let mut out = Replay {
        steps,
        ..Replay::default()
    };
    for k in 0..steps {
        let t = h * k as f64;
        q = rk4_step(q, t, h, rhs);
        let p = plan
            .sample(if k + 1 == steps { t_end } else { t + h })
            .euler;
        let e = (q[0] - p.alpha)
            .abs()
            .max((q[1] - p.beta).abs())
            .max((q[2] - p.gamma).abs());
        out.max_error = out.max_error.max(e);
        if k + 1 == steps {
            out.end_error = e;
        }
    }
    out
}

/// The largest of |α|/bound_α, |β|/bound_β, |v1|/v1_max, |v2|/v2_max, |v̇1|/a1_max,
/// |v̇2|/a2_max over `samples` + 1 uniform instants of [0, T] of `plan.sample` (not the
/// plan's own peaks). The bounds of |α|, |β| are c − margin, or the start's and the goal's
/// own values where those are larger. ≤ 1 + [`LIMIT_TOLERANCE`] when every limit holds.
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_plan::{LIMIT_TOLERANCE, PlanLimits, Planner, limit_ratio};
/// let planner = Planner::new(PlanLimits::default()).unwrap();
/// let (q0, home) = (Euler::new(1.0, 0.5, 0.1), Euler::ZERO);
/// // At its shortest duration a plan meets a rate or acceleration limit with equality.
/// let shortest = planner.shortest_duration(&q0, &home).unwrap();
/// let ratio = limit_ratio(&planner.plan(&q0, &home, shortest).unwrap(), 5000);
/// assert!(ratio <= 1.0 + LIMIT_TOLERANCE && ratio > 0.99);
/// ```
pub fn limit_ratio(plan: &Plan, samples: usize) -> f64 {
    let l = plan.limits();
    let inner = l.c - l.margin;
    let (s, g) = (plan.sample(0.0).euler, plan.sample(plan.duration()).euler);
    let bound_alpha = inner.max(s.alpha.abs()).max(g.alpha.abs());
    let bound_beta = inner.max(s.beta.abs()).max(g.beta.abs());
    let samples = samples.max(1);
    let mut worst = 0.0f64;
    for k in 0..=samples {
        let r = plan.sample(plan.duration() * k as f64 / samples as f64);
        let ratios = [
            r.euler.alpha.abs() / bound_alpha,
            r.euler.beta.abs() / bound_beta,
            r.v.v1.abs() / l.v1_max,
            r.v.v2.abs() / l.v2_max,
            r.v_dot.v1.abs() / l.a1_max,
            r.v_dot.v2.abs() / l.a2_max,
        ];
        for x in ratios {
            // NaN makes the ratio NaN, which fails every `<=` judgement.
            worst = if x.is_nan() { f64::NAN } else { worst.max(x) };
        }
    }
    worst
}

/// The three objectives on one start and goal, judged by [`replay`] and [`limit_ratio`] at
/// the resolution of [`crate::verify`].
///
/// ```
/// # use nswrist_plan::PlanningOutcome;
/// // What `planning_trial` gives on Section VI's move at twice T* (rounded; the trial
/// // itself takes ~0.2 s, too long for a doc example).
/// let outcome = PlanningOutcome {
///     feasible_shortest: 1.875, duration: 3.75,
///     feasible_energy: 0.5437, energy: 0.3913, energy_ratio: 0.7198,
///     time_duration: 1.1437, lower_bound: 1.1, time_ratio: 1.0397,
///     energy_replay: 5.0e-12, time_replay: 2.0e-12,
///     energy_limit_ratio: 1.0, time_limit_ratio: 1.0, feasible_limit_ratio: 1.0,
///     iterations: [1932, 3156],
/// };
/// assert!(outcome.passes(1e-9));
/// // A least-time plan faster than α alone allows (1 s at 1 rad/s plus a 0.1 s ramp) fails.
/// assert!(!PlanningOutcome { time_duration: 1.09, ..outcome }.passes(1e-9));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PlanningOutcome {
    /// The feasible plan's shortest duration T*, s.
    pub feasible_shortest: f64,
    /// The duration of the feasible and the energy plan, `stretch`·T*, s.
    pub duration: f64,
    /// ∫ (v1² + v2²) dt of the feasible plan, rad²/s.
    pub feasible_energy: f64,
    /// ∫ (v1² + v2²) dt of the energy plan, rad²/s.
    pub energy: f64,
    /// energy / feasible_energy (≤ 1: the energy plan starts from the feasible one).
    pub energy_ratio: f64,
    /// The time plan's duration, s.
    pub time_duration: f64,
    /// The lower bound on any duration, s.
    pub lower_bound: f64,
    /// time_duration / lower_bound (≥ 1).
    pub time_ratio: f64,
    /// Worst replay error of the energy plan, rad, at twice the CLI's RK4 steps.
    pub energy_replay: f64,
    /// Worst replay error of the time plan, rad, at twice the CLI's RK4 steps.
    pub time_replay: f64,
    /// [`limit_ratio`] of the energy plan.
    pub energy_limit_ratio: f64,
    /// [`limit_ratio`] of the time plan.
    pub time_limit_ratio: f64,
    /// [`limit_ratio`] of the feasible plan.
    pub feasible_limit_ratio: f64,
    /// Optimiser iterations of the energy and of the time plan.
    pub iterations: [usize; 2],
}

impl PlanningOutcome {
    /// Every judgement of the validation: the energy plan uses no more energy than the
    /// feasible plan at the same duration, the time plan is no longer than T* (and no
    /// shorter than the lower bound), both replay within `replay_tolerance` rad, and every
    /// limit holds on the dense resampling of all three plans.
    ///
    /// ```
    /// # use nswrist_plan::{LIMIT_TOLERANCE, PlanningOutcome};
    /// # let outcome = PlanningOutcome {
    /// #     feasible_shortest: 1.875, duration: 3.75,
    /// #     feasible_energy: 0.5437, energy: 0.3913, energy_ratio: 0.7198,
    /// #     time_duration: 1.1437, lower_bound: 1.1, time_ratio: 1.0397,
    /// #     energy_replay: 5.0e-12, time_replay: 2.0e-12,
    /// #     energy_limit_ratio: 1.0, time_limit_ratio: 1.0, feasible_limit_ratio: 1.0,
    /// #     iterations: [1932, 3156],
    /// # };
    /// // Section VI's trial (as in [`PlanningOutcome`]): replays to 5e-12 rad.
    /// assert!(outcome.passes(1e-9) && !outcome.passes(1e-12));
    /// // A limit met with equality passes; one exceeded beyond the rounding does not.
    /// let over = PlanningOutcome { time_limit_ratio: 1.0 + 10.0 * LIMIT_TOLERANCE, ..outcome };
    /// assert!(!over.passes(1e-9));
    /// ```
    pub fn passes(&self, replay_tolerance: f64) -> bool {
        let limits_hold = [
            self.energy_limit_ratio,
            self.time_limit_ratio,
            self.feasible_limit_ratio,
        ]
        .iter()
        .all(|r| *r <= 1.0 + LIMIT_TOLERANCE);
        self.energy <= self.feasible_energy
            && self.time_duration <= self.feasible_shortest
            && self.time_duration >= self.lower_bound
            && self.energy_replay <= replay_tolerance
            && self.time_replay <= replay_tolerance
            && limits_hold
    }
}

/// The planning trial of the validation: from `start` to `goal` under `limits`, the feasible
/// plan's T*, the feasible and the energy plan at `stretch`·T* (`stretch` ≥ 1), and the time
/// plan; each replayed and resampled. Deterministic: no randomness, the caller draws the
/// start and the goal.
///
/// # Errors
/// [`PlanError::InvalidParameter`] naming `stretch` (not ≥ 1 and finite) and as
/// [`Planner::new`] and [`Planner::solve`]. A start equal to the goal has no motion to
/// judge: refused as [`PlanError::InvalidParameter`] naming `goal`.
pub fn planning_trial(
    start: &Euler,
    goal: &Euler,
    limits: PlanLimits,
    stretch: f64,
) -> Result<PlanningOutcome, PlanError> {
    if !(stretch.is_finite() && stretch >= 1.0) {
        return Err(PlanError::InvalidParameter {
            parameter: "stretch",
            value: stretch,
            reason: "must be at least 1 and finite",
        });
    }
    // One path search serves the three objectives (as `Planner::solve` would find it).
    let path = Planner::new(limits)?.path(start, goal)?;
    let shortest = path.shortest_duration();
    if shortest <= 0.0 {
        return Err(PlanError::InvalidParameter {
            parameter: "goal",
            value: 0.0,
            reason: "equals the start: no motion to plan",
        });
    }
    let duration = stretch * shortest;
    let feasible = path.solve(duration, Objective::Feasible)?;
    let energy = path.solve(duration, Objective::Energy)?;
    let time = path.solve(duration, Objective::Time)?;
    // The replay judges the plan, so its own RK4 error (O(h⁴)) must sit well below the
    // plan's: twice the steps of `nswrist plan` (`crate::verify`). At the CLI's 4000 a
    // second an energetic plan's replay error is RK4's alone: 1.08e-9 rad on a 4.08 s plan
    // (seed 3, trial 700 of the validation at 10⁵), 9.2e-11 rad at twice the steps,
    // 1.0e-11 at four times. The limits are resampled at the CLI's own resolution.
    let steps = |p: &Plan| 2 * crate::replay_steps(p.duration());
    let samples = |p: &Plan| crate::resample_count(p.duration());
    Ok(PlanningOutcome {
        feasible_shortest: shortest,
        duration,
        feasible_energy: feasible.energy(),
        energy: energy.energy(),
        energy_ratio: energy.energy() / feasible.energy(),
        time_duration: time.duration(),
        lower_bound: time.lower_bound_duration(),
        time_ratio: time.duration() / time.lower_bound_duration(),
        energy_replay: replay(&energy, steps(&energy)).max_error,
        time_replay: replay(&time, steps(&time)).max_error,
        energy_limit_ratio: limit_ratio(&energy, samples(&energy)),
        time_limit_ratio: limit_ratio(&time, samples(&time)),
        feasible_limit_ratio: limit_ratio(&feasible, samples(&feasible)),
        iterations: [energy.iterations(), time.iterations()],
    })
}

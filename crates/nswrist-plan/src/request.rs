//! A planning request as the front ends take it (`nswrist plan`, Python's `nswrist.plan`):
//! checked once, solved, verified within a fixed budget, tabulated.
//!
//! The work of a request is bounded by what it writes, not by the plan's duration:
//! - the rows of the table, T·rate + 1, are at most [`MAX_ROWS`], refused before planning
//!   when the duration is given (and after, for the time objective, which finds its own);
//! - the verification ([`verify`]) takes [`REPLAY_RATE`] RK4 steps and [`RESAMPLE_RATE`]
//!   resampled instants per second of plan up to [`MAX_REPLAY_STEPS`] and
//!   [`MAX_RESAMPLES`]. Every sweep of a plan of duration T is a shape run in a time
//!   proportional to T, and RK4 with N steps on a time-scaled ODE makes the same error
//!   whatever the scale, so a longer plan needs no more steps than a 20 s one.
//!
//! ```
//! use nswrist_geometry::{Euler, Geometry};
//! use nswrist_plan::{Objective, PlanLimits, PlanRequest, verify};
//! let request = PlanRequest {
//!     time: Some(6.0),
//!     ..PlanRequest::new(Euler::new(1.0, 0.5, 0.1), Euler::ZERO, Objective::Energy)
//! };
//! let plan = request.solve(&Geometry::default()).unwrap();
//! let checks = verify(&plan);
//! assert!(checks.replay.max_error < 1e-9 && checks.limit_ratio <= 1.0 + 1e-9);
//! // A table of 1e7 rows is refused before any planning.
//! let long = PlanRequest { time: Some(1e4), ..request };
//! assert!(long.solve(&Geometry::default()).unwrap_err().to_string().contains("1e+06"));
//! ```

use nswrist_geometry::{Euler, Geometry, Sig};

use crate::{
    LimbLimits, Objective, Plan, PlanError, PlanLimits, Planner, Replay, limit_ratio, replay,
};

/// The most rows of a plan's table (`plan.csv`): a million rows of 12 columns are about
/// 200 MB of text.
pub const MAX_ROWS: f64 = 1e6;

/// RK4 steps per second of plan in the replay of [`verify`] (at least
/// [`MIN_REPLAY_STEPS`], at most [`MAX_REPLAY_STEPS`]).
pub const REPLAY_RATE: f64 = 4000.0;

/// Resampled instants per second of plan in the limit check of [`verify`] (at least
/// [`MIN_RESAMPLES`], at most [`MAX_RESAMPLES`]).
pub const RESAMPLE_RATE: f64 = 20_000.0;

/// The fewest RK4 steps of a replay.
pub const MIN_REPLAY_STEPS: usize = 2000;

/// The most RK4 steps of a replay: [`REPLAY_RATE`] over 20 s.
pub const MAX_REPLAY_STEPS: usize = 80_000;

/// The fewest resampled instants of a limit check.
pub const MIN_RESAMPLES: usize = 20_000;

/// The most resampled instants of a limit check: [`RESAMPLE_RATE`] over 20 s.
pub const MAX_RESAMPLES: usize = 400_000;

/// What to plan: the flags of `nswrist plan` (and the arguments of `nswrist.plan`).
///
/// ```
/// use nswrist_geometry::{Euler, Geometry};
/// use nswrist_plan::{Objective, PlanRequest};
/// let request = PlanRequest {
///     time: Some(6.0),
///     ..PlanRequest::new(Euler::new(1.0, 0.5, 0.1), Euler::ZERO, Objective::Feasible)
/// };
/// let plan = request.solve(&Geometry::default()).unwrap();
/// // 6 s at 1000 rows per second: 6001 rows, t = 0 to 6 s.
/// assert_eq!(plan.table(&Geometry::default(), request.rate).len(), 6001);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanRequest {
    /// The start orientation.
    pub start: Euler,
    /// The goal orientation.
    pub goal: Euler,
    /// The duration, s: required by the feasible and energy objectives, refused with the
    /// time objective (which finds its own).
    pub time: Option<f64>,
    /// What the plan optimises.
    pub objective: Objective,
    /// Rows per second of the table.
    pub rate: f64,
    /// The rate, acceleration and workspace limits.
    pub limits: PlanLimits,
    /// Limb stroke [min, max], m (with `limb_speed_max`).
    pub stroke: Option<[f64; 2]>,
    /// Limit on |limb rate|, m/s (with `stroke`).
    pub limb_speed_max: Option<f64>,
}

impl PlanRequest {
    /// A request from `start` to `goal` for `objective`, with the defaults of `nswrist
    /// plan`: no duration, 1000 rows per second, the default limits, no limb limits.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_plan::{Objective, PlanLimits, PlanRequest};
    /// let r = PlanRequest::new(Euler::new(1.0, 0.5, 0.1), Euler::ZERO, Objective::Time);
    /// assert_eq!((r.time, r.rate, r.limits), (None, 1000.0, PlanLimits::default()));
    /// assert_eq!(r.check(), Ok(1.0)); // the time objective finds its own duration
    /// ```
    pub fn new(start: Euler, goal: Euler, objective: Objective) -> Self {
        Self {
            start,
            goal,
            time: None,
            objective,
            rate: 1000.0,
            limits: PlanLimits::default(),
            stroke: None,
            limb_speed_max: None,
        }
    }

    /// The duration to plan in: `time` (or, for the time objective, a stand-in it ignores).
    ///
    /// # Errors
    /// [`PlanError::Request`] for a rate or a duration that is not positive and finite, a
    /// duration missing (feasible, energy) or given (time), a table of more than
    /// [`MAX_ROWS`] rows, or one of `stroke` and `limb_speed_max` without the other.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_plan::{Objective, PlanRequest};
    /// let r = PlanRequest::new(Euler::new(1.0, 0.5, 0.1), Euler::ZERO, Objective::Energy);
    /// assert!(r.check().unwrap_err().to_string().contains("--time is required"));
    /// assert_eq!(PlanRequest { time: Some(6.0), ..r }.check(), Ok(6.0));
    /// ```
    pub fn check(&self) -> Result<f64, PlanError> {
        let refuse = |flag: &'static str, reason: String| Err(PlanError::Request { flag, reason });
        if !(self.rate.is_finite() && self.rate > 0.0) {
            return refuse(
                "--rate",
                format!(
                    "{} must be a positive number of rows per second",
                    Sig(self.rate)
                ),
            );
        }
        let time = match (self.time, self.objective) {
            (Some(t), Objective::Time) => {
                return refuse(
                    "--time",
                    format!(
                        "{} s is not read by --objective time, which finds the shortest duration itself; leave --time out",
                        Sig(t)
                    ),
                );
            }
            (Some(t), _) => t,
            // The time objective finds its own duration; any valid one stands in.
            (None, Objective::Time) => 1.0,
            (None, o) => {
                return refuse(
                    "--time",
                    format!("is required for --objective {}", o.name()),
                );
            }
        };
        if !(time.is_finite() && time > 0.0) {
            return refuse(
                "--time",
                format!("{} must be a positive number of seconds", Sig(time)),
            );
        }
        if self.objective != Objective::Time {
            check_rows(time, self.rate)?;
        }
        if self.stroke.is_some() != self.limb_speed_max.is_some() {
            return refuse("--stroke", "and --limb-speed-max go together".into());
        }
        Ok(time)
    }

    /// The planner of these limits (and limb limits on `geometry`).
    ///
    /// # Errors
    /// As [`Planner::new`] and [`LimbLimits::new`].
    ///
    /// ```
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_plan::{Objective, PlanRequest};
    /// let r = PlanRequest {
    ///     stroke: Some([0.15, 0.6]),
    ///     limb_speed_max: Some(0.05), // m/s
    ///     ..PlanRequest::new(Euler::new(1.0, 0.5, 0.1), Euler::ZERO, Objective::Feasible)
    /// };
    /// let planner = r.planner(&Geometry::default()).unwrap();
    /// assert_eq!(planner.limbs().unwrap().speed_max(), 0.05);
    /// ```
    pub fn planner(&self, geometry: &Geometry) -> Result<Planner, PlanError> {
        let planner = Planner::new(self.limits)?;
        Ok(match (self.stroke, self.limb_speed_max) {
            (Some(stroke), Some(speed)) => {
                planner.with_limbs(LimbLimits::new(geometry, stroke, speed)?)
            }
            _ => planner,
        })
    }

    /// Check the request ([`Self::check`]), plan, and check the table's rows again at the
    /// plan's own duration (the time objective's is known only now).
    ///
    /// # Errors
    /// As [`Self::check`], [`Self::planner`] and [`Planner::solve`].
    ///
    /// ```
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_plan::{Objective, PlanError, PlanRequest};
    /// let g = Geometry::default();
    /// // Section VI's move in 6 s, with limbs no faster than 5 cm/s.
    /// let request = PlanRequest {
    ///     time: Some(6.0),
    ///     stroke: Some([0.15, 0.6]),
    ///     limb_speed_max: Some(0.05),
    ///     ..PlanRequest::new(Euler::new(1.0, 0.5, 0.1), Euler::ZERO, Objective::Feasible)
    /// };
    /// let Err(PlanError::TooShort { shortest, .. }) = request.solve(&g) else {
    ///     panic!("6 s accepted at 5 cm/s");
    /// };
    /// // At the limb-speed bound the fastest row's held rate is the limit.
    /// let plan = PlanRequest { time: Some(shortest), ..request }.solve(&g).unwrap();
    /// let fastest = plan.table(&g, 1000.0).iter().fold(0.0f64, |m, r| m.max(r[8].abs()).max(r[9].abs()));
    /// assert!(fastest <= 0.05 * (1.0 + 1e-6) && fastest > 0.049, "{fastest}");
    /// ```
    pub fn solve(&self, geometry: &Geometry) -> Result<Plan, PlanError> {
        let time = self.check()?;
        let planner = self.planner(geometry)?;
        let plan = planner.solve(&self.start, &self.goal, time, self.objective)?;
        check_rows(plan.duration(), self.rate)?;
        Ok(plan)
    }
}

/// Refuse a table of more than [`MAX_ROWS`] rows.
fn check_rows(time: f64, rate: f64) -> Result<(), PlanError> {
    let rows = time * rate;
    if rows > MAX_ROWS {
        return Err(PlanError::Request {
            flag: "--time",
            reason: format!(
                "{} s x --rate {} = {} rows is more than the {} rows a plan table holds: lower --rate or --time",
                Sig(time),
                Sig(rate),
                Sig(rows),
                Sig(MAX_ROWS)
            ),
        });
    }
    Ok(())
}

/// The checks of a plan that do not trust its construction ([`replay`], [`limit_ratio`]),
/// at the resolution of [`verify`].
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_plan::{PlanLimits, Planner, replay_steps, resample_count, verify};
/// let planner = Planner::new(PlanLimits::default()).unwrap();
/// let plan = planner.plan(&Euler::new(0.5, 0.2, 0.05), &Euler::ZERO, 3.0).unwrap();
/// let v = verify(&plan);
/// assert_eq!((v.replay.steps, v.samples), (replay_steps(3.0), resample_count(3.0)));
/// assert!(v.replay.max_error < 1e-12 && v.limit_ratio <= 1.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Verification {
    /// The RK4 replay through α̇ = v1, β̇ = v2, γ̇ = sin β·v1.
    pub replay: Replay,
    /// The worst limit ratio on the resampling (≤ 1 + [`crate::LIMIT_TOLERANCE`] when
    /// every limit holds).
    pub limit_ratio: f64,
    /// The resampled instants, beyond t = 0.
    pub samples: usize,
}

/// The RK4 steps of the replay of a plan of `duration` s: [`REPLAY_RATE`] per second,
/// within [[`MIN_REPLAY_STEPS`], [`MAX_REPLAY_STEPS`]].
///
/// ```
/// use nswrist_plan::{MAX_REPLAY_STEPS, MIN_REPLAY_STEPS, replay_steps};
/// assert_eq!(replay_steps(6.0), 24_000); // 4000 a second
/// assert_eq!((replay_steps(0.1), replay_steps(1e9)), (MIN_REPLAY_STEPS, MAX_REPLAY_STEPS));
/// ```
pub fn replay_steps(duration: f64) -> usize {
    budget(duration, REPLAY_RATE, MIN_REPLAY_STEPS, MAX_REPLAY_STEPS)
}

/// The resampled instants of the limit check of a plan of `duration` s:
/// [`RESAMPLE_RATE`] per second, within [[`MIN_RESAMPLES`], [`MAX_RESAMPLES`]].
///
/// ```
/// use nswrist_plan::{MAX_RESAMPLES, MIN_RESAMPLES, resample_count};
/// assert_eq!(resample_count(6.0), 120_000); // 20 000 a second
/// assert_eq!((resample_count(0.5), resample_count(f64::NAN)), (MIN_RESAMPLES, MIN_RESAMPLES));
/// assert_eq!(resample_count(1e9), MAX_RESAMPLES);
/// ```
pub fn resample_count(duration: f64) -> usize {
    budget(duration, RESAMPLE_RATE, MIN_RESAMPLES, MAX_RESAMPLES)
}

fn budget(duration: f64, rate: f64, min: usize, max: usize) -> usize {
    let n = (duration * rate).ceil();
    if n.is_nan() {
        return min;
    }
    (n.min(max as f64) as usize).max(min)
}

/// Replay `plan` by RK4 in [`replay_steps`] steps and resample its limits at
/// [`resample_count`] instants: at most [`MAX_REPLAY_STEPS`] and [`MAX_RESAMPLES`],
/// whatever its duration.
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_plan::{LIMIT_TOLERANCE, PlanLimits, Planner, verify};
/// let planner = Planner::new(PlanLimits::default()).unwrap();
/// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
/// let v = verify(&plan);
/// assert!(v.replay.max_error < 1e-12 && v.limit_ratio <= 1.0 + LIMIT_TOLERANCE);
/// ```
pub fn verify(plan: &Plan) -> Verification {
    let samples = resample_count(plan.duration());
    Verification {
        replay: replay(plan, replay_steps(plan.duration())),
        limit_ratio: limit_ratio(plan, samples),
        samples,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request(objective: Objective, time: Option<f64>) -> PlanRequest {
        PlanRequest {
            time,
            ..PlanRequest::new(Euler::new(0.6, 0.2, 0.1), Euler::ZERO, objective)
        }
    }

    fn message(r: &PlanRequest) -> String {
        r.check().unwrap_err().to_string()
    }

    #[test]
    fn requests_are_refused_by_flag() {
        assert_eq!(request(Objective::Energy, Some(6.0)).check(), Ok(6.0));
        assert_eq!(request(Objective::Time, None).check(), Ok(1.0));
        assert_eq!(
            message(&request(Objective::Energy, None)),
            "--time is required for --objective energy"
        );
        assert!(
            message(&request(Objective::Time, Some(1e9)))
                .starts_with("--time: 1e+09 s is not read by --objective time")
        );
        for t in [0.0, -2.0, f64::NAN, f64::INFINITY] {
            assert!(
                message(&request(Objective::Feasible, Some(t)))
                    .ends_with("must be a positive number of seconds"),
                "{t}"
            );
        }
        let bad_rate = PlanRequest {
            rate: f64::NEG_INFINITY,
            ..request(Objective::Energy, Some(6.0))
        };
        assert_eq!(
            message(&bad_rate),
            "--rate: -inf must be a positive number of rows per second"
        );
        let half = PlanRequest {
            stroke: Some([0.2, 0.5]),
            ..request(Objective::Energy, Some(6.0))
        };
        assert_eq!(message(&half), "--stroke and --limb-speed-max go together");
    }

    #[test]
    fn a_table_beyond_the_row_limit_is_refused_before_planning() {
        let long = request(Objective::Energy, Some(1e4));
        let e = message(&long);
        assert!(e.contains("1e+07 rows") && e.contains("1e+06 rows"), "{e}");
        // At the limit: a million rows are accepted.
        let at = PlanRequest {
            rate: 100.0,
            ..request(Objective::Feasible, Some(1e4))
        };
        assert_eq!(at.check(), Ok(1e4));
    }

    #[test]
    fn the_verification_budget_is_bounded_and_unchanged_up_to_twenty_seconds() {
        assert_eq!(replay_steps(0.1), MIN_REPLAY_STEPS);
        assert_eq!(replay_steps(6.0), 24_000);
        assert_eq!(replay_steps(20.0), MAX_REPLAY_STEPS);
        assert_eq!(replay_steps(1e4), MAX_REPLAY_STEPS);
        assert_eq!(replay_steps(f64::INFINITY), MAX_REPLAY_STEPS);
        assert_eq!(resample_count(6.0), 120_000);
        assert_eq!(resample_count(1e9), MAX_RESAMPLES);
        assert_eq!(resample_count(f64::NAN), MIN_RESAMPLES);
    }

    #[test]
    fn a_long_plan_replays_as_accurately_as_a_short_one() {
        // The same shapes in 10 s and in 1e4 s: the replay error, at the same steps,
        // is scale-invariant.
        let g = Geometry::default();
        let short = request(Objective::Feasible, Some(20.0)).solve(&g).unwrap();
        let long = PlanRequest {
            rate: 1.0,
            ..request(Objective::Feasible, Some(1e4))
        }
        .solve(&g)
        .unwrap();
        let (a, b) = (verify(&short), verify(&long));
        assert_eq!(a.replay.steps, b.replay.steps);
        assert!(b.replay.max_error < 1e-9, "{:?}", b.replay);
        assert!(
            (b.replay.max_error - a.replay.max_error).abs() < 1e-12,
            "{a:?} {b:?}"
        );
        assert!(b.limit_ratio <= 1.0 + crate::LIMIT_TOLERANCE);
    }
}

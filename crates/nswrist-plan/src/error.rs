//! The one error type of the planning layer.

use nswrist_geometry::Sig;
use nswrist_model::ModelError;

/// Why a plan was refused.
///
/// Every variant names the parameter or the quantity at fault; only a refused request
/// carries a formatted string (its reason, with the values).
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_plan::{PlanError, PlanLimits, Planner};
/// let planner = Planner::new(PlanLimits::default()).unwrap();
/// // The paper's move needs more than 1.1 s at |v1| ≤ 1 rad/s, |v̇1| ≤ 10 rad/s².
/// let e = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 1.0).unwrap_err();
/// assert!(matches!(e, PlanError::TooShort { duration: 1.0, shortest, .. } if shortest > 1.1));
/// assert!(e.to_string().contains("the shortest feasible duration is"), "{e}");
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// A limit or a duration outside its valid range.
    #[error("`{parameter}` = {}: {reason}", Sig(*.value))]
    InvalidParameter {
        /// The scenario-file key of the parameter, e.g. `v1_max` or `duration`.
        parameter: &'static str,
        /// The refused value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// The start or the goal lies outside |α|, |β| ≤ c (or is not finite).
    #[error(
        "the {which} orientation (alpha = {}, beta = {}) is outside the workspace |alpha|, |beta| <= c = {}",
        Sig(*.alpha), Sig(*.beta), Sig(*.c)
    )]
    OutsideWorkspace {
        /// `start` or `goal`.
        which: &'static str,
        /// Its α, rad.
        alpha: f64,
        /// Its β, rad.
        beta: f64,
        /// The bound c, rad.
        c: f64,
    },
    /// No path of the planner's family keeps |β| ≤ c: γ must change by more than
    /// [`MAX_SWEEPS`](crate::MAX_SWEEPS) sweeps of α across the workspace can produce.
    #[error(
        "no path with at most {sweeps} sweeps of alpha keeps |beta| <= c = {} while gamma changes by {} rad",
        Sig(*.c), Sig(*.delta_gamma)
    )]
    NoPath {
        /// The change of γ asked for, rad.
        delta_gamma: f64,
        /// The bound c, rad.
        c: f64,
        /// The largest number of sweeps tried.
        sweeps: usize,
    },
    /// The path exists but cannot be run in the asked time within the rate limits.
    #[error(
        "`duration` = {} s is too short for v1_max = {} rad/s, v2_max = {} rad/s, a1_max = {} rad/s^2, a2_max = {} rad/s^2: the shortest feasible duration is {} s",
        Sig(*.duration), Sig(*.v1_max), Sig(*.v2_max), Sig(*.a1_max), Sig(*.a2_max), Sig(*.shortest)
    )]
    TooShort {
        /// The duration asked for, s.
        duration: f64,
        /// The shortest duration the planner found for this start and goal, s.
        shortest: f64,
        /// The limit on |v1| = |α̇|, rad/s.
        v1_max: f64,
        /// The limit on |v2| = |β̇|, rad/s.
        v2_max: f64,
        /// The limit on |v̇1|, rad/s².
        a1_max: f64,
        /// The limit on |v̇2|, rad/s².
        a2_max: f64,
    },
    /// The path moves a limb out of its stroke (checked when limb limits are given).
    #[error(
        "the path moves a limb outside its stroke [{}, {}] m",
        Sig(*.stroke_min), Sig(*.stroke_max)
    )]
    LimbStroke {
        /// The shortest allowed limb length, m.
        stroke_min: f64,
        /// The longest allowed limb length, m.
        stroke_max: f64,
    },
    /// A planning request refused before planning ([`PlanRequest`](crate::PlanRequest)):
    /// the flag of `nswrist plan` at fault (Python's argument of the same name) and why.
    #[error("{flag}{}{reason}", if reason.starts_with("is ") || reason.starts_with("and ") { " " } else { ": " })]
    Request {
        /// The flag, e.g. `--rate`.
        flag: &'static str,
        /// What is wrong, with the value.
        reason: String,
    },
    /// A coordinate change of the model layer failed.
    #[error(transparent)]
    Model(#[from] ModelError),
}

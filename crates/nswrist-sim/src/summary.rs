//! What a run reports: why it stopped and its summary. The sampled loop (`run.rs`) and
//! the continuous mode (`continuous.rs`) both produce these; neither imports the other's
//! module for them.

use nswrist_geometry::Sig;
use serde::Serialize;

use crate::metrics::Metrics;
use crate::scenario::PlantKind;

/// How far, in rad, |α| or |β| may pass the bound c before the run counts as having
/// left the workspace: round-off and the O(Ts³) path error of the robot loop, not motion.
/// The metrics report the exact maxima.
pub const WORKSPACE_TOLERANCE: f64 = 1e-6;

/// Why a run stopped.
///
/// ```
/// use nswrist_sim::{Record, Scenario, Simulation, StopReason};
/// // A band of 1.1 rad holds every error of the paper's start: with `stop`, the run
/// // ends once it has held for 50 ms, long before its 20 s.
/// let mut s = Scenario::builtin("paper-smc").unwrap();
/// (s.convergence.tolerance, s.convergence.hold, s.convergence.stop) = (1.1, 0.05, true);
/// let (summary, _) = Simulation::new(&s, Record::Summary).unwrap().run();
/// assert_eq!(summary.stop_reason, StopReason::Converged);
/// assert!((summary.t_end - 0.05).abs() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// It ran for the whole `duration`.
    DurationReached,
    /// Every error stayed below the convergence tolerance for the hold time
    /// (only with `convergence.stop = true`).
    Converged,
    /// |α| or |β| exceeded the workspace bound c.
    LeftWorkspace,
    /// The sensorless FK could not follow the limb readings.
    EstimatorFailed,
    /// The controller refused its input (e.g. an estimate with |β| ≥ π/2).
    ControllerFailed,
    /// A state became NaN or infinite.
    NonFinite,
    /// The continuous mode's adaptive solver could not meet its tolerances (its step fell
    /// below round-off): the run has no result, and the binary exits 1 writing nothing.
    SolverFailed,
}

impl StopReason {
    /// The kebab-case name used in files.
    ///
    /// ```
    /// use nswrist_sim::StopReason;
    /// // The same name as the summary's JSON.
    /// use StopReason::{DurationReached, LeftWorkspace, SolverFailed};
    /// for r in [DurationReached, LeftWorkspace, SolverFailed] {
    ///     assert_eq!(serde_json::to_string(&r).unwrap(), format!("\"{}\"", r.as_str()));
    /// }
    /// ```
    pub fn as_str(self) -> &'static str {
        match self {
            Self::DurationReached => "duration-reached",
            Self::Converged => "converged",
            Self::LeftWorkspace => "left-workspace",
            Self::EstimatorFailed => "estimator-failed",
            Self::ControllerFailed => "controller-failed",
            Self::NonFinite => "non-finite",
            Self::SolverFailed => "solver-failed",
        }
    }
}

/// Why a pose left the workspace, with every digit of α and β (shortest round trip): a
/// crossing of 2e-6 rad shows, which six digits would round to the bound itself.
pub(crate) fn outside_detail(alpha: f64, beta: f64, bound: f64) -> String {
    format!(
        "alpha = {alpha}, beta = {beta}: |alpha| or |beta| above the bound {bound} by more than {WORKSPACE_TOLERANCE:e} rad"
    )
}

/// What one call of [`Simulation::step`](crate::Simulation::step) did.
///
/// ```
/// use nswrist_sim::{Record, Scenario, Simulation, Step, StopReason};
/// let mut s = Scenario::builtin("paper-smc").unwrap();
/// s.duration = 1e-3; // one sample after t = 0
/// let mut sim = Simulation::new(&s, Record::Summary).unwrap();
/// assert_eq!(sim.step(), Step::Advanced);
/// assert_eq!(sim.step(), Step::Stopped(StopReason::DurationReached));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// One sample was taken and the plant advanced to the next.
    Advanced,
    /// The run is over (this and every later call).
    Stopped(StopReason),
}

/// The outcome of a whole run.
///
/// ```
/// use nswrist_sim::{Record, Scenario, Simulation, StopReason};
/// let mut s = Scenario::builtin("paper-smc").unwrap();
/// s.duration = 0.25;
/// let (r, _) = Simulation::new(&s, Record::Summary).unwrap().run();
/// assert_eq!((r.stop_reason, r.samples, r.t_end), (StopReason::DurationReached, 251, 0.25));
/// // The goal is home: the final error is the final state.
/// assert_eq!(r.final_state.error, r.final_state.euler);
/// // |α(T) − α(0)| ≤ ∫|v1| dt ≤ the control effort (α̇ = v1, eq. 16).
/// assert!(r.metrics.control_effort >= (r.final_state.euler[0] - 1.0).abs());
/// ```
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    /// The scenario name.
    pub scenario: String,
    /// `chain` or `robot`.
    pub plant: PlantKind,
    /// The controller kind.
    pub controller: String,
    /// Why the run stopped.
    pub stop_reason: StopReason,
    /// What went wrong, for the stop reasons that are failures.
    pub stop_detail: Option<String>,
    /// The time of the last sample, s.
    pub t_end: f64,
    /// Samples taken.
    pub samples: usize,
    /// The band of `time_to_converge` and of the stop rule (`convergence.tolerance`), rad.
    pub convergence_tolerance: f64,
    /// The final state.
    #[serde(rename = "final")]
    pub final_state: FinalState,
    /// The figures of merit.
    #[serde(flatten)]
    pub metrics: Metrics,
    /// `mode = "continuous"`: the integrator's work.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ode: Option<OdeSummary>,
}

/// The work of the continuous mode's adaptive integrator over a run.
///
/// ```
/// use nswrist_sim::{Record, Scenario, Simulation};
/// let set = [
///     ("mode".to_string(), "continuous".to_string()),
///     ("duration".to_string(), "0.5".to_string()),
/// ];
/// let s = Scenario::load("paper-discontinuous", &set).unwrap().0;
/// let (r, _) = Simulation::new(&s, Record::Summary).unwrap().run();
/// let work = r.ode.unwrap();
/// assert!(work.accepted > 0 && work.rhs > 11 * work.accepted);
/// // u1 = −k·α in continuous time: α(t) = e^(−k t) with k = 0.5.
/// assert!((r.final_state.euler[0] - (-0.25f64).exp()).abs() < 1e-7);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct OdeSummary {
    /// Right-hand-side evaluations (each one controller evaluation).
    pub rhs: usize,
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
}

/// The state at the end of a run.
///
/// ```
/// use nswrist_sim::{Record, Scenario, Simulation};
/// // On the robot plant the controller reads the incremental FK's estimate (eqs. 6–7),
/// // which stays within a microradian of the truth over 0.2 s of ideal sensors.
/// let mut s = Scenario::builtin("robot-smc").unwrap();
/// s.duration = 0.2;
/// let (r, _) = Simulation::new(&s, Record::Summary).unwrap().run();
/// let (truth, estimate) = (r.final_state.euler, r.final_state.estimate.unwrap());
/// assert!(truth.iter().zip(estimate).all(|(t, e)| (t - e).abs() < 1e-6));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FinalState {
    /// True (α, β, γ), rad.
    pub euler: [f64; 3],
    /// Its error from the goal, rad.
    pub error: [f64; 3],
    /// Robot plant: the estimate, rad.
    pub estimate: Option<[f64; 3]>,
}

/// The detail of a stop at time `t`: "at t = … s: {detail}".
pub(crate) fn detail_at(t: f64, detail: &dyn std::fmt::Display) -> String {
    format!("at t = {} s: {detail}", Sig(t))
}

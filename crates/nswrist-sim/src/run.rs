//! The sampled-data closed loop.

use nalgebra::Vector2;
use serde::Serialize;

use nswrist_control::ControlError;
use nswrist_control::Controller;
use nswrist_geometry::{Euler, EulerSinCos, Geometry, Sig, WorkspaceBound};
use nswrist_kinematics::{
    Estimator, EstimatorOptions, KinematicsError, chordal_distance_squared, limb_lengths,
};
use nswrist_model::{ChainInput, ChartPoint, Dop853, EulerInput};

use crate::SimError;
use crate::build::build_controller;
use crate::continuous::{
    Continuous, Limits, State, StepObserver, closed_loop_rate, law_states, ode_failure,
    sample_strictly_after,
};
use crate::devices::{Actuators, Sensor};
use crate::disturbance::Disturbance;
use crate::metrics::{Metrics, MetricsAccumulator, larger, within_band};
use crate::plant::{ChainPlant, ExactHold, RobotPlant, SampledDisturbance};
use crate::scenario::{
    ControllerSpec, Integrator, MAX_CHAIN_SUBSTEPS, MAX_SAMPLES, MAX_SUBSTEPS, Mode, PlantKind,
    Scenario,
};
use crate::trace::{Trace, TraceColumns, TraceRow};
use nswrist_control::RateCommand;

/// How far, in rad, |α| or |β| may pass the bound c before the run counts as having
/// left the workspace: round-off and the O(Ts³) path error of the robot loop, not motion.
/// The metrics report the exact maxima.
pub const WORKSPACE_TOLERANCE: f64 = 1e-6;

/// Why a run stopped.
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
}

impl StopReason {
    /// The kebab-case name used in files.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::DurationReached => "duration-reached",
            Self::Converged => "converged",
            Self::LeftWorkspace => "left-workspace",
            Self::EstimatorFailed => "estimator-failed",
            Self::ControllerFailed => "controller-failed",
            Self::NonFinite => "non-finite",
        }
    }
}

/// What one call of [`Simulation::step`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// One sample was taken and the plant advanced to the next.
    Advanced,
    /// The run is over (this and every later call).
    Stopped(StopReason),
}

/// The outcome of a whole run.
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
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct OdeSummary {
    /// Right-hand-side evaluations (each one controller evaluation).
    pub rhs: usize,
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
}

/// Why `mode = "continuous"` refuses a controller, or `None` if it takes it.
fn continuous_refusal(spec: &ControllerSpec) -> Option<&'static str> {
    match spec {
        ControllerSpec::Discontinuous(_) => None,
        ControllerSpec::HierarchicalSmc(_) | ControllerSpec::MultiPassSmc(_) => Some(
            "the law switches by sign(): an adaptive step collapses at the discontinuity; use mode = \"sampled\"",
        ),
        ControllerSpec::BoundaryLayerSmc(_) => Some(
            "its stages change once a sample by a sampled test, which has no continuous-time form yet; use mode = \"sampled\"",
        ),
        ControllerSpec::Tracking(_) => None,
    }
}

/// The state at the end of a run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FinalState {
    /// True (α, β, γ), rad.
    pub euler: [f64; 3],
    /// Its error from the goal, rad.
    pub error: [f64; 3],
    /// Robot plant: the estimate, rad.
    pub estimate: Option<[f64; 3]>,
}

/// The plant and, on the robot, the blocks between it and the controller. This is the
/// one place where the two plant kinds differ.
#[derive(Debug)]
enum Plant {
    /// The paper's model: the controller reads the true state and drives v directly.
    Chain(ChainPlant),
    /// The real wrist with its sensors, estimator, rate command and actuators.
    Robot(Box<Robot>),
}

#[derive(Debug)]
struct Robot {
    wrist: RobotPlant,
    sensor: Sensor,
    estimator: Estimator,
    command: RateCommand,
    actuators: Actuators,
    /// The geometry the estimator and controller believe in.
    model: Geometry,
    /// The limb rates held over the current sample, m/s.
    limb_rates: Vector2<f64>,
    /// The disturbance at the stage times, sample by sample (one RK4 step a sample).
    sampled: Option<SampledDisturbance>,
    /// The sines and cosines of the estimate's angles, read off its rotation: for the
    /// controller's point and the rate command.
    estimate_trig: Option<EulerSinCos>,
}

impl Robot {
    /// Rate command → actuators: what is held over the next sample.
    fn actuate(
        &mut self,
        estimate: &Euler,
        v: EulerInput,
        ts: f64,
        row: &mut TraceRow,
    ) -> Actuation {
        // Everything up to the limits uses the estimate and the model geometry: all the
        // controller knows.
        let r_est = *self.estimator.rotation();
        let command = self.command.limb_rates_at(
            &self.model,
            &r_est,
            self.estimate_trig.as_ref(),
            estimate,
            v,
            ts,
        );
        let (rates, saturation) = self.actuators.limit(&row.lengths.into(), &command, ts);
        self.limb_rates = rates;
        row.limb_rates = rates.into();
        Actuation {
            estimate_chord2: chordal_distance_squared(&r_est, &self.wrist.rotation),
            saturated: saturation.any(),
        }
    }
}

/// What the actuation of one sample did (robot plant).
#[derive(Clone, Copy, Debug)]
struct Actuation {
    /// ‖R̂ − R‖_F² between estimate and truth: a monotone function of their angle.
    estimate_chord2: f64,
    saturated: bool,
}

impl Plant {
    /// The true orientation now.
    fn truth(&self) -> Euler {
        match self {
            Self::Chain(p) => p.q,
            Self::Robot(r) => Euler::from_rotation(&r.wrist.rotation).unwrap_or(Euler::new(
                f64::NAN,
                f64::NAN,
                f64::NAN,
            )),
        }
    }

    /// Sensor → estimator: the orientation the controller reads at sample `k`.
    fn measure(&mut self, k: usize, row: &mut TraceRow) -> Result<Euler, KinematicsError> {
        match self {
            Self::Chain(p) => Ok(p.q),
            Self::Robot(r) => {
                let (lengths, readings) = r.sensor.read(&r.wrist.geometry, &r.wrist.rotation);
                row.lengths = lengths.into();
                // The first sample is the known start: nothing to integrate yet.
                if k > 0 {
                    r.estimator.update(&readings)?;
                }
                // The estimator's `euler()`, with the sines and cosines besides.
                let (estimate, trig) = Euler::from_rotation_with_trig(r.estimator.rotation())?;
                r.estimate_trig = Some(trig);
                row.estimate = estimate.to_array();
                Ok(estimate)
            }
        }
    }
}

/// The integration of one sample: the exact flow when tabulated, else `substeps` RK4
/// steps of `h` seconds.
#[derive(Clone, Debug)]
struct Hold {
    h: f64,
    substeps: usize,
    exact: Option<Box<ExactHold>>,
}

/// A sampled-data closed loop, built from a validated [`Scenario`].
///
/// At each sample t = k·Ts the controller reads its estimate and sets (u1, u2); the
/// Euler rates v = (v1, v2) of eq. 17 at that estimate (chain plant), or the limb rates
/// commanded from them (robot plant), are held until the next sample, and the plant is
/// integrated in between by the exact held-input flow (chain plant, `integrator =
/// "exact"`) or by `substeps` RK4 steps.
pub struct Simulation {
    scenario: Scenario,
    ts: f64,
    hold: Hold,
    samples: usize,
    bound: f64,
    goal: Euler,
    controller: Box<dyn Controller + Send>,
    disturbance: Disturbance,
    plant: Plant,
    k: usize,
    metrics: MetricsAccumulator,
    converged_since: Option<f64>,
    record: bool,
    columns: TraceColumns,
    /// The row of the last sample taken, whether the last call of `step` took one, and
    /// whether its chain state and disturbance are still to be filled (on first read, so
    /// a run without a trace never computes them).
    row: TraceRow,
    fresh_row: bool,
    row_pending: bool,
    stopped: Option<(StopReason, Option<String>)>,
    last_estimate: Option<Euler>,
    continuous: Option<Box<Continuous>>,
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("scenario", &self.scenario.name)
            .field("k", &self.k)
            .field("stopped", &self.stopped)
            .finish_non_exhaustive()
    }
}

fn positive(parameter: &str, v: f64) -> Result<(), SimError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidParameter {
            parameter: parameter.into(),
            value: v,
            reason: "must be finite and positive",
        })
    }
}

/// The key whose value sets the workspace bound: `workspace_bound` when given, else the
/// controller's (or the plan's) `c`.
fn bound_key(s: &Scenario) -> &'static str {
    match (&s.workspace_bound, &s.controller) {
        (Some(_), _) => "workspace_bound",
        (None, ControllerSpec::Discontinuous(_)) => "workspace_bound",
        (None, ControllerSpec::Tracking(_)) if s.plan.is_some() => "plan.c",
        (None, ControllerSpec::Tracking(_)) => "workspace_bound",
        (None, _) => "controller.c",
    }
}

/// The largest |error| of (α, β, γ) from `goal`, rad.
#[inline(always)]
fn goal_error(goal: &Euler, q: &Euler) -> f64 {
    // q is finite here (both callers test it first).
    larger(
        larger((q.alpha - goal.alpha).abs(), (q.beta - goal.beta).abs()),
        (q.gamma - goal.gamma).abs(),
    )
}

/// Whether |α| or |β| exceeds `limit`.
#[inline(always)]
fn outside(q: &Euler, limit: f64) -> bool {
    q.alpha.abs() > limit || q.beta.abs() > limit
}

impl Simulation {
    /// Validate a scenario and set up its loop, refusing before the run a start or goal
    /// outside the workspace, an infeasible controller and any bad parameter. Every table
    /// is validated, whatever the plant: a chain run refuses a bad `[sensor]` too.
    ///
    /// `record` chooses whether [`Simulation::run`] keeps the rows in a [`Trace`]; to
    /// stream them instead, use [`Simulation::run_with`].
    ///
    /// # Errors
    /// [`SimError`] naming the key at fault ([`SimError::key`]).
    pub fn new(scenario: &Scenario, record: bool) -> Result<Self, SimError> {
        let s = scenario;
        positive("duration", s.duration)?;
        positive("sample_time", s.sample_time)?;
        let (max_substeps, substeps_reason) = match s.plant {
            PlantKind::Chain => (
                MAX_CHAIN_SUBSTEPS,
                "must be between 1 and 256 (chain plant)",
            ),
            PlantKind::Robot => (MAX_SUBSTEPS, "must be between 1 and 64 (robot plant)"),
        };
        if !(1..=max_substeps).contains(&s.substeps) {
            return Err(SimError::InvalidParameter {
                parameter: "substeps".into(),
                value: s.substeps as f64,
                reason: substeps_reason,
            });
        }
        if s.mode == Mode::Continuous {
            if s.plant == PlantKind::Robot {
                return Err(SimError::InvalidSetting {
                    parameter: "mode".into(),
                    value: "continuous".into(),
                    reason: "continuous mode runs the chain plant only (the robot loop is sampled by nature: sensors, FK, actuators)".into(),
                });
            }
            if let Some(reason) = continuous_refusal(&s.controller) {
                return Err(SimError::InvalidSetting {
                    parameter: "mode".into(),
                    value: format!("continuous with controller.kind = {}", s.controller.kind()),
                    reason: reason.into(),
                });
            }
            positive("ode.rtol", s.ode.rtol)?;
            positive("ode.atol", s.ode.atol)?;
        }
        let integrator = s.integrator.unwrap_or(Integrator::default_for(s.plant));
        if s.plant == PlantKind::Robot && integrator == Integrator::Exact {
            return Err(SimError::InvalidSetting {
                parameter: "integrator".into(),
                value: "exact".into(),
                reason: "the robot plant has no closed-form flow (its rotation follows the \
                         limb rates through the Jacobian); use integrator = \"rk4\""
                    .into(),
            });
        }
        let ratio = s.duration / s.sample_time;
        if ratio > MAX_SAMPLES {
            return Err(SimError::InvalidSetting {
                parameter: "duration".into(),
                value: Sig(s.duration).to_string(),
                reason: format!(
                    "with sample_time = {} s it gives {} samples; at most {} are run",
                    Sig(s.sample_time),
                    Sig(ratio),
                    Sig(MAX_SAMPLES)
                ),
            });
        }
        // Tolerate round-off in duration / sample_time (20 / 1e-3 = 19999.999…).
        let samples = (ratio + 1e-9).floor() as usize;
        let c = s.effective_workspace_bound();
        let bound = WorkspaceBound::new(c).map_err(|_| SimError::InvalidParameter {
            parameter: bound_key(s).into(),
            value: c,
            reason: "the workspace bound must lie in (0, pi/2)",
        })?;
        let initial = s.initial.to_euler();
        let goal = s.goal.to_euler();
        for (which, q) in [("initial", initial), ("goal", goal)] {
            if !q.is_finite() {
                return Err(SimError::InvalidSetting {
                    parameter: format!("{which}.euler"),
                    value: format!("[{}, {}, {}]", Sig(q.alpha), Sig(q.beta), Sig(q.gamma)),
                    reason: "must be finite".into(),
                });
            }
            if !bound.contains(&q) {
                return Err(SimError::OutsideWorkspace {
                    which,
                    alpha: q.alpha,
                    beta: q.beta,
                    bound: bound.value(),
                });
            }
        }
        positive("convergence.tolerance", s.convergence.tolerance)?;
        if !(s.convergence.hold.is_finite() && s.convergence.hold >= 0.0) {
            return Err(SimError::InvalidParameter {
                parameter: "convergence.hold".into(),
                value: s.convergence.hold,
                reason: "must be finite and not negative",
            });
        }
        let disturbance = Disturbance::new(&s.disturbance)?;
        let exact = match integrator {
            Integrator::Exact if s.mode == Mode::Sampled => {
                Some(Box::new(ExactHold::new(s.sample_time, &disturbance)?))
            }
            _ => None,
        };
        let sensor = Sensor::new(&s.sensor)?;
        let actuators = Actuators::new(&s.actuator)?;
        let mut controller = build_controller(s)?;
        controller.start(0.0, &initial)?;
        if s.mode == Mode::Continuous && controller.continuous_states().is_none() {
            return Err(SimError::InvalidSetting {
                parameter: "mode".into(),
                value: format!("continuous with controller.kind = {}", s.controller.kind()),
                reason: "the law has no continuous-time form".into(),
            });
        }

        let geometry = s.geometry.clone().unwrap_or_default();
        // The wrist as built; the estimator and controller only know `geometry`.
        let true_geometry = s.true_geometry.clone().unwrap_or_else(|| geometry.clone());
        let robot = s.plant == PlantKind::Robot;
        let plant = if robot {
            let r0 = initial.rotation();
            let d0 = limb_lengths(&true_geometry, &r0);
            if !actuators.within_stroke(&d0) {
                let [lo, hi] = actuators.stroke();
                return Err(SimError::InvalidSetting {
                    parameter: "actuator.stroke".into(),
                    value: format!("[{}, {}]", Sig(lo), Sig(hi)),
                    reason: format!(
                        "does not contain the limb lengths [{}, {}] m of the initial pose",
                        Sig(d0[0]),
                        Sig(d0[1])
                    ),
                });
            }
            Plant::Robot(Box::new(Robot {
                wrist: RobotPlant {
                    geometry: true_geometry,
                    rotation: r0,
                },
                sensor,
                estimator: Estimator::new(
                    geometry.clone(),
                    r0,
                    s.sensor.fk,
                    EstimatorOptions::default(),
                )?,
                command: s.actuator.command,
                actuators,
                model: geometry.clone(),
                limb_rates: Vector2::zeros(),
                estimate_trig: None,
                sampled: if s.substeps == 1 {
                    SampledDisturbance::new(&disturbance, s.sample_time)
                } else {
                    None
                },
            }))
        } else {
            Plant::Chain(ChainPlant { q: initial })
        };
        let continuous = if s.mode == Mode::Continuous {
            let x0 = State::new(initial.alpha, initial.beta, initial.gamma, 0.0, 0.0);
            let n = law_states(controller.as_ref());
            let mut f =
                |t: f64, x: &State| closed_loop_rate(controller.as_mut(), n, &disturbance, t, x);
            let ode =
                Dop853::new(0.0, x0, s.ode.rtol, s.ode.atol, s.duration, &mut f).map_err(|e| {
                    SimError::InvalidSetting {
                        parameter: "mode".into(),
                        value: "continuous".into(),
                        reason: ode_failure(e),
                    }
                })?;
            let limits = Limits {
                goal,
                band: s.convergence.tolerance,
                bound: bound.value(),
                stop_on_convergence: s.convergence.stop,
                hold: s.convergence.hold,
            };
            let v2 = ode.rate()[1] - disturbance.at(0.0);
            let stage = controller.status().stage.unwrap_or(0);
            let mut row_controller = build_controller(s)?;
            row_controller.start(0.0, &initial)?;
            Some(Box::new(Continuous {
                ode,
                t_end: samples as f64 * s.sample_time,
                observer: StepObserver::new(limits, &x0, v2, stage),
                stop: None,
                row_controller,
                last: x0,
            }))
        } else {
            None
        };
        let mut resolved = s.clone();
        resolved.geometry = Some(geometry);
        resolved.integrator = Some(integrator);
        let columns = TraceColumns {
            robot,
            staged: controller.status().stage.is_some(),
        };
        Ok(Self {
            scenario: resolved,
            ts: s.sample_time,
            hold: Hold {
                h: s.sample_time / s.substeps as f64,
                substeps: s.substeps,
                exact,
            },
            samples,
            bound: bound.value(),
            goal,
            controller,
            disturbance,
            plant,
            k: 0,
            metrics: MetricsAccumulator::new(s.sample_time, s.convergence.tolerance, robot),
            converged_since: None,
            record,
            columns,
            row: TraceRow::default(),
            fresh_row: false,
            row_pending: false,
            stopped: None,
            last_estimate: None,
            continuous,
        })
    }

    /// The scenario as run: geometry filled in, everything explicit.
    pub fn resolved_scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The sample index k of the next step.
    pub fn sample_index(&self) -> usize {
        self.k
    }

    /// The number of samples after t = 0 that a run to `duration` takes.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The columns this run's trace rows carry.
    pub fn columns(&self) -> TraceColumns {
        self.columns
    }

    /// The true orientation now.
    pub fn true_orientation(&self) -> Euler {
        self.plant.truth()
    }

    /// The row of the last sample taken, if the last [`Simulation::step`] took one
    /// (every call does, until the run has stopped).
    ///
    /// It takes `&mut self` because the row's chain state `z` and disturbance `d(t)` are
    /// computed here, on the first read of each row, and not by `step`.
    pub fn last_row(&mut self) -> Option<&TraceRow> {
        if !self.fresh_row {
            return None;
        }
        if self.row_pending {
            self.row_pending = false;
            self.row.fill_chain_state();
            self.row.disturbance = self.disturbance.at(self.row.t);
            if let Some(c) = self.continuous.as_deref_mut() {
                // The law at the row's state, from its own instance.
                let inputs = ChartPoint::new(&Euler::from_array(self.row.euler))
                    .ok()
                    .and_then(|p| {
                        let w = &c.last.as_slice()[4..];
                        let n = c
                            .row_controller
                            .continuous_states()
                            .unwrap_or(0)
                            .min(w.len());
                        let mut rate = [0.0; nswrist_control::MAX_CONTINUOUS_STATES];
                        let u = c
                            .row_controller
                            .control_continuous(self.row.t, &p, &w[..n], &mut rate[..n])
                            .ok()?;
                        Some((u, u.to_euler_input_at(&p)))
                    });
                let nan = f64::NAN;
                let (u, v) =
                    inputs.unwrap_or((ChainInput::new(nan, nan), EulerInput::new(nan, nan)));
                self.row.set_inputs(u, v);
                self.row.stage = c.row_controller.status().stage.unwrap_or(0);
            }
        }
        Some(&self.row)
    }

    fn stop(&mut self, reason: StopReason, detail: Option<String>) -> Step {
        self.stopped = Some((reason, detail));
        Step::Stopped(reason)
    }

    /// Take the sample at t = k·Ts, in the order of the block diagram: truth, sensor and
    /// estimator, controller, rate command and actuators, then the plant over [t, t + Ts].
    pub fn step(&mut self) -> Step {
        self.fresh_row = false;
        if let Some((reason, _)) = self.stopped {
            return Step::Stopped(reason);
        }
        if self.continuous.is_some() {
            return self.step_continuous();
        }
        self.fresh_row = true;
        self.row_pending = true;
        let t = self.k as f64 * self.ts;
        let truth = self.plant.truth();
        self.row = TraceRow::sampled(t, &truth);
        if !truth.is_finite() {
            return self.stop_non_finite(t);
        }
        let max_error = self.goal_error(&truth);
        self.metrics.observe_state(t, &self.row.euler, max_error);

        let estimate = match self.plant.measure(self.k, &mut self.row) {
            Ok(q) => q,
            Err(e) => return self.stop_at(t, StopReason::EstimatorFailed, &e),
        };
        self.last_estimate = Some(estimate);
        if self.left_workspace(&truth) {
            return self.stop_left_workspace(t, &truth);
        }

        let (point, u, v) = match self.control(t, &estimate) {
            Ok(control) => control,
            Err(e) => return self.stop_at(t, StopReason::ControllerFailed, &e),
        };
        self.row.set_inputs(u, v);
        self.metrics.observe_stage(t, self.row.stage);
        if let Plant::Robot(robot) = &mut self.plant {
            let a = robot.actuate(&estimate, v, self.ts, &mut self.row);
            let lengths = self.row.lengths;
            self.metrics
                .observe_robot(a.estimate_chord2, a.saturated, lengths);
        }

        if let Some(reason) = self.finished(t, max_error) {
            return self.stop(reason, None);
        }
        self.metrics.observe_inputs([v.v1, v.v2]);
        match &mut self.plant {
            Plant::Chain(p) => match self.hold.exact.as_deref_mut() {
                // The chain plant's controller reads the true state: `point` is `p.q`.
                Some(exact) => p.advance_exact_at(exact, &point, self.k as u64, [v.v1, v.v2]),
                None => p.advance(
                    t,
                    self.hold.h,
                    self.hold.substeps,
                    [v.v1, v.v2],
                    &self.disturbance,
                ),
            },
            Plant::Robot(r) => {
                let rates = r.limb_rates;
                let advanced = match r.sampled.as_mut() {
                    Some(d) => {
                        let d = d.at(self.k as u64);
                        r.wrist.advance_one(self.hold.h, &rates, &d)
                    }
                    None => r.wrist.advance(
                        t,
                        self.hold.h,
                        self.hold.substeps,
                        &rates,
                        &self.disturbance,
                    ),
                };
                if let Err(e) = advanced {
                    return self.stop_at(t, StopReason::NonFinite, &e);
                }
            }
        }
        self.k += 1;
        Step::Advanced
    }

    #[cold]
    #[inline(never)]
    fn stop_non_finite(&mut self, t: f64) -> Step {
        self.stop(StopReason::NonFinite, Some(format!("at t = {} s", Sig(t))))
    }

    #[cold]
    #[inline(never)]
    fn stop_left_workspace(&mut self, t: f64, truth: &Euler) -> Step {
        let detail = format!(
            "alpha = {}, beta = {} (bound {})",
            Sig(truth.alpha),
            Sig(truth.beta),
            Sig(self.bound)
        );
        self.stop_at(t, StopReason::LeftWorkspace, &detail)
    }

    /// The samples of a run without a trace on the chain plant with the exact flow, in
    /// one loop: the operations of [`Simulation::step`] in its order (so the same bits),
    /// without its row, its last estimate and its dispatch on the plant and the
    /// integrator, which the profile showed to cost about as much as the sample itself.
    /// It returns before the first sample that stops the run or may (state not finite
    /// or out of the workspace, a converged stop, the last sample, a point outside the
    /// chart), which `step` then takes from its start; a controller failure it stops
    /// itself, as `step` does, since the controller has moved.
    fn fast_forward(&mut self) {
        if self.stopped.is_some() || self.continuous.is_some() {
            return;
        }
        let (Plant::Chain(plant), Some(exact)) = (&mut self.plant, self.hold.exact.as_deref_mut())
        else {
            return;
        };
        let convergence = self.scenario.convergence;
        let limit = self.bound + WORKSPACE_TOLERANCE;
        let mut taken = None;
        while self.k < self.samples {
            let t = self.k as f64 * self.ts;
            let truth = plant.q;
            if !truth.is_finite() || outside(&truth, limit) {
                break;
            }
            let max_error = goal_error(&self.goal, &truth);
            let converged = within_band(max_error, convergence.tolerance);
            if converged
                && convergence.stop
                && t - self.converged_since.unwrap_or(t) >= convergence.hold
            {
                break;
            }
            // `point` is repeatable: `step` computes the same point for a refused state.
            let Ok(point) = exact.point(&truth) else {
                break;
            };
            self.metrics.observe_state(t, &truth.to_array(), max_error);
            taken = Some(truth);
            let u = match self.controller.control_at(t, &point) {
                Ok(u) => u,
                Err(e) => {
                    self.last_estimate = taken;
                    self.stop_at(t, StopReason::ControllerFailed, &e);
                    return;
                }
            };
            let v = u.to_euler_input_at(&point);
            self.metrics
                .observe_stage(t, self.controller.status().stage.unwrap_or(0));
            if converged {
                self.converged_since.get_or_insert(t);
            } else {
                self.converged_since = None;
            }
            self.metrics.observe_inputs([v.v1, v.v2]);
            plant.advance_exact_at(exact, &point, self.k as u64, [v.v1, v.v2]);
            self.k += 1;
        }
        if taken.is_some() {
            self.last_estimate = taken;
        }
    }

    /// One sample of `mode = "continuous"`: the integrator steps until the state at this
    /// sample is known (observing its steps for the metrics), the row is read from the
    /// dense output, and the run stops here if a step found a stop for this sample.
    #[inline(never)]
    fn step_continuous(&mut self) -> Step {
        let (k, ts) = (self.k, self.ts);
        let t = k as f64 * ts;
        let Some(c) = self.continuous.as_deref_mut() else {
            return Step::Stopped(StopReason::NonFinite);
        };
        if let Err(e) = c.reach(k, ts, self.controller.as_mut(), &self.disturbance) {
            // The last accepted state ends the run.
            c.last = *c.ode.x();
            self.set_chain_state();
            return self.stop_at(t, StopReason::NonFinite, &e);
        }
        c.last = c.state_at(k, ts);
        let stop = c.stop.clone();
        self.set_chain_state();
        self.fresh_row = true;
        self.row_pending = true;
        self.row = TraceRow::sampled(t, &self.plant.truth());
        match stop {
            Some((ks, reason, detail)) if ks <= k => self.stop(reason, detail),
            _ if k >= self.samples => self.stop(StopReason::DurationReached, None),
            _ => {
                self.k += 1;
                Step::Advanced
            }
        }
    }

    /// A whole continuous run without a trace: the integrator's steps to the end, no
    /// sample visited. The same steps, metrics and final state as sample by sample.
    fn run_continuous(&mut self) {
        let ts = self.ts;
        let Some(c) = self.continuous.as_deref_mut() else {
            return;
        };
        let outcome = c.reach(
            self.samples,
            ts,
            self.controller.as_mut(),
            &self.disturbance,
        );
        let (k, reason, detail) = match outcome {
            Err(e) => {
                // Sample by sample this failure comes while reaching the first sample
                // after the last accepted step.
                let k = sample_strictly_after(c.ode.t(), ts);
                c.last = *c.ode.x();
                let detail = format!("at t = {} s: {e}", Sig(k as f64 * ts));
                (k, StopReason::NonFinite, Some(detail))
            }
            Ok(()) => {
                let (k, reason, detail) =
                    c.stop
                        .clone()
                        .unwrap_or((self.samples, StopReason::DurationReached, None));
                c.last = c.state_at(k, ts);
                (k, reason, detail)
            }
        };
        self.k = k;
        self.set_chain_state();
        self.stop(reason, detail);
    }

    /// The chain plant's orientation from the continuous state.
    fn set_chain_state(&mut self) {
        if let (Some(c), Plant::Chain(p)) = (self.continuous.as_deref(), &mut self.plant) {
            p.q = Euler::new(c.last[0], c.last[1], c.last[2]);
        }
    }

    #[cold]
    #[inline(never)]
    fn stop_at(&mut self, t: f64, reason: StopReason, detail: &dyn std::fmt::Display) -> Step {
        self.stop(reason, Some(format!("at t = {} s: {detail}", Sig(t))))
    }

    /// The largest |error| of (α, β, γ) from the goal, rad.
    fn goal_error(&self, q: &Euler) -> f64 {
        goal_error(&self.goal, q)
    }

    fn left_workspace(&self, q: &Euler) -> bool {
        outside(q, self.bound + WORKSPACE_TOLERANCE)
    }

    /// The estimate with its sin β and cos β (one `sin_cos`, shared by the controller,
    /// the rate conversion and the exact flow), the controller's (u1, u2) there, and the
    /// Euler rates v of eq. 17.
    #[inline(always)]
    fn control(
        &mut self,
        t: f64,
        estimate: &Euler,
    ) -> Result<(ChartPoint, ChainInput, EulerInput), ControlError> {
        // The exact flow carries sin β and cos β over from the last sample.
        let point = match (self.hold.exact.as_deref_mut(), &self.plant) {
            (Some(exact), _) => exact.point(estimate),
            // The robot reads sin β̂ and cos β̂ off the estimate's rotation.
            (None, Plant::Robot(r)) => match &r.estimate_trig {
                Some(trig) => ChartPoint::with_trig(estimate, trig.sin[1], trig.cos[1]),
                None => ChartPoint::new(estimate),
            },
            (None, Plant::Chain(_)) => ChartPoint::new(estimate),
        }
        // The error the controller itself gives for a point outside the chart.
        .map_err(ControlError::from)?;
        let u = self.controller.control_at(t, &point)?;
        let v = u.to_euler_input_at(&point);
        self.row.stage = self.controller.status().stage.unwrap_or(0);
        Ok((point, u, v))
    }

    /// Whether the run ends at this sample: converged (with `convergence.stop`) or at the
    /// end of `duration`.
    fn finished(&mut self, t: f64, max_error: f64) -> Option<StopReason> {
        let convergence = self.scenario.convergence;
        if within_band(max_error, convergence.tolerance) {
            let since = *self.converged_since.get_or_insert(t);
            if convergence.stop && t - since >= convergence.hold {
                return Some(StopReason::Converged);
            }
        } else {
            self.converged_since = None;
        }
        (self.k >= self.samples).then_some(StopReason::DurationReached)
    }

    /// Run to the end and return the summary and the trace (empty unless `record`).
    pub fn run(mut self) -> (RunSummary, Trace) {
        let mut trace = Trace {
            rows: Vec::new(),
            robot: self.columns.robot,
            staged: self.columns.staged,
        };
        if !self.record {
            // No row is read, so none is completed.
            if self.continuous.is_some() {
                self.run_continuous();
            } else {
                self.fast_forward();
                while let Step::Advanced = self.step() {}
            }
            return (self.finish(), trace);
        }
        trace.rows.reserve_exact(self.samples + 1);
        let summary = self.run_with(|row| {
            trace.rows.push(*row);
            Ok::<(), std::convert::Infallible>(())
        });
        let Ok(summary) = summary;
        (summary, trace)
    }

    /// Run to the end, handing every row to `sink` as it is taken, and return the summary.
    /// Memory does not depend on the duration.
    ///
    /// # Errors
    /// The first error of `sink`, which ends the run there.
    pub fn run_with<E>(
        mut self,
        mut sink: impl FnMut(&TraceRow) -> Result<(), E>,
    ) -> Result<RunSummary, E> {
        loop {
            let step = self.step();
            if let Some(row) = self.last_row() {
                sink(row)?;
            }
            if let Step::Stopped(_) = step {
                return Ok(self.finish());
            }
        }
    }

    /// The summary of a stopped run.
    fn finish(self) -> RunSummary {
        let (stop_reason, stop_detail) = self
            .stopped
            .clone()
            .unwrap_or((StopReason::DurationReached, None));
        let t_end = self.k as f64 * self.ts;
        let truth = self.plant.truth();
        let error = [
            truth.alpha - self.goal.alpha,
            truth.beta - self.goal.beta,
            truth.gamma - self.goal.gamma,
        ];
        RunSummary {
            scenario: self.scenario.name.clone(),
            plant: self.scenario.plant,
            controller: self.scenario.controller.kind().to_string(),
            stop_reason,
            stop_detail,
            t_end,
            samples: self.k + 1,
            convergence_tolerance: self.scenario.convergence.tolerance,
            final_state: FinalState {
                euler: truth.to_array(),
                error,
                estimate: if self.columns.robot {
                    self.last_estimate.map(Euler::to_array)
                } else {
                    None
                },
            },
            metrics: match self.continuous.as_deref() {
                Some(c) => c.observer.clone().finish(t_end, c.last[3]),
                None => self.metrics.finish(t_end),
            },
            ode: self.continuous.map(|c| {
                let s = c.ode.stats();
                OdeSummary {
                    rhs: s.rhs,
                    accepted: s.accepted,
                    rejected: s.rejected,
                }
            }),
        }
    }
}

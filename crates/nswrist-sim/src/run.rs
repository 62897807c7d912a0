//! The sampled-data closed loop.

use nalgebra::Vector2;
use serde::Serialize;

use nswrist_control::Controller;
use nswrist_geometry::{Euler, Geometry, WorkspaceBound};
use nswrist_kinematics::{Estimator, EstimatorOptions, limb_lengths, orientation_error};
use nswrist_model::{ChainInput, ChainState};

use crate::SimError;
use crate::build::build_controller;
use crate::devices::{Actuators, Sensor};
use crate::disturbance::Disturbance;
use crate::metrics::{Metrics, MetricsAccumulator};
use crate::plant::{ChainPlant, RobotPlant};
use crate::scenario::{MAX_SAMPLES, MAX_SUBSTEPS, PlantKind, Scenario};
use crate::trace::{Trace, TraceRow};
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
    /// The final state.
    #[serde(rename = "final")]
    pub final_state: FinalState,
    /// The figures of merit.
    #[serde(flatten)]
    pub metrics: Metrics,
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

/// The part of the loop that depends on the plant.
#[derive(Debug)]
enum Loop {
    Chain(ChainPlant),
    Robot(Box<RobotLoop>),
}

#[derive(Debug)]
struct RobotLoop {
    plant: RobotPlant,
    estimator: Estimator,
    sensor: Sensor,
    actuators: Actuators,
    /// The geometry the estimator and controller believe in.
    model: Geometry,
    command: RateCommand,
    limb_rates: Vector2<f64>,
}

/// A sampled-data closed loop, built from a validated [`Scenario`].
///
/// At each sample k·Ts the controller reads its estimate and sets (u1, u2), held until
/// the next sample; the plant is integrated in between by `substeps` RK4 steps.
pub struct Simulation {
    scenario: Scenario,
    ts: f64,
    h: f64,
    substeps: usize,
    samples: usize,
    bound: f64,
    goal: Euler,
    controller: Box<dyn Controller + Send>,
    disturbance: Disturbance,
    plant: Loop,
    k: usize,
    metrics: MetricsAccumulator,
    converged_since: Option<f64>,
    trace: Option<Trace>,
    stopped: Option<(StopReason, Option<String>)>,
    last_estimate: Option<Euler>,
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

impl Simulation {
    /// Validate a scenario and set up its loop, refusing before the run a start or goal
    /// outside the workspace, an infeasible controller and any bad parameter.
    ///
    /// `record` chooses whether a [`Trace`] is kept (pre-sized to the whole run).
    ///
    /// # Errors
    /// [`SimError`] naming the parameter at fault.
    pub fn new(scenario: &Scenario, record: bool) -> Result<Self, SimError> {
        let s = scenario;
        positive("duration", s.duration)?;
        positive("sample_time", s.sample_time)?;
        if !(1..=MAX_SUBSTEPS).contains(&s.substeps) {
            return Err(SimError::InvalidParameter {
                parameter: "substeps".into(),
                value: s.substeps as f64,
                reason: "must be between 1 and 64",
            });
        }
        let ratio = s.duration / s.sample_time;
        if ratio > MAX_SAMPLES {
            return Err(SimError::InvalidParameter {
                parameter: "sample_time".into(),
                value: s.sample_time,
                reason: "gives more than 1e8 samples over `duration`",
            });
        }
        // Tolerate round-off in duration / sample_time (20 / 1e-3 = 19999.999…).
        let samples = (ratio + 1e-9).floor() as usize;
        let bound = WorkspaceBound::new(s.effective_workspace_bound()).map_err(|_| {
            SimError::InvalidParameter {
                parameter: "workspace_bound".into(),
                value: s.effective_workspace_bound(),
                reason: "must lie in (0, pi/2)",
            }
        })?;
        let initial = s.initial.to_euler();
        let goal = s.goal.to_euler();
        for (which, q) in [("initial", initial), ("goal", goal)] {
            if !q.is_finite() {
                return Err(SimError::InvalidParameter {
                    parameter: format!("{which}.euler"),
                    value: f64::NAN,
                    reason: "must be finite",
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
        let mut controller = build_controller(s)?;
        controller.start(0.0, &initial)?;

        let geometry = s.geometry.clone().unwrap_or_default();
        // The wrist as built; the estimator and controller only know `geometry`.
        let true_geometry = s.true_geometry.clone().unwrap_or_else(|| geometry.clone());
        let robot = s.plant == PlantKind::Robot;
        let plant = if robot {
            let r0 = initial.rotation();
            Loop::Robot(Box::new(RobotLoop {
                plant: RobotPlant {
                    geometry: true_geometry,
                    rotation: r0,
                },
                estimator: Estimator::new(
                    geometry.clone(),
                    r0,
                    s.sensor.fk,
                    EstimatorOptions::default(),
                )?,
                sensor: Sensor::new(&s.sensor)?,
                actuators: Actuators::new(&s.actuator)?,
                model: geometry.clone(),
                command: s.actuator.command,
                limb_rates: Vector2::zeros(),
            }))
        } else {
            Loop::Chain(ChainPlant { q: initial })
        };
        if let Loop::Robot(r) = &plant {
            let d0 = limb_lengths(&r.plant.geometry, &r.plant.rotation);
            if !r.actuators.within_stroke(&d0) {
                return Err(SimError::InvalidParameter {
                    parameter: "actuator.stroke".into(),
                    value: if d0[0] < r.actuators.stroke()[0] || d0[0] > r.actuators.stroke()[1] {
                        d0[0]
                    } else {
                        d0[1]
                    },
                    reason: "does not contain the limb lengths of the initial pose",
                });
            }
        }
        let mut resolved = s.clone();
        resolved.geometry = Some(geometry);
        let staged = controller.status().stage.is_some();
        let trace = record.then(|| Trace {
            rows: Vec::with_capacity(samples + 1),
            robot,
            staged,
        });
        Ok(Self {
            scenario: resolved,
            ts: s.sample_time,
            h: s.sample_time / s.substeps as f64,
            substeps: s.substeps,
            samples,
            bound: bound.value(),
            goal,
            controller,
            disturbance,
            plant,
            k: 0,
            metrics: MetricsAccumulator::new(s.sample_time, robot),
            converged_since: None,
            trace,
            stopped: None,
            last_estimate: None,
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

    /// The true orientation now.
    pub fn true_orientation(&self) -> Euler {
        match &self.plant {
            Loop::Chain(p) => p.q,
            Loop::Robot(r) => Euler::from_rotation(&r.plant.rotation).unwrap_or(Euler::new(
                f64::NAN,
                f64::NAN,
                f64::NAN,
            )),
        }
    }

    fn stop(&mut self, reason: StopReason, detail: Option<String>) -> Step {
        self.stopped = Some((reason, detail));
        Step::Stopped(reason)
    }

    /// Take the sample at t = k·Ts: measure, control, record, then integrate to (k+1)·Ts.
    pub fn step(&mut self) -> Step {
        if let Some((reason, _)) = self.stopped {
            return Step::Stopped(reason);
        }
        let t = self.k as f64 * self.ts;
        let truth = self.true_orientation();
        let mut row = TraceRow {
            t,
            euler: truth.to_array(),
            ..TraceRow::default()
        };
        if !truth.is_finite() {
            self.record(row);
            return self.stop(StopReason::NonFinite, Some(format!("at t = {t} s")));
        }
        let err = [
            truth.alpha - self.goal.alpha,
            truth.beta - self.goal.beta,
            truth.gamma - self.goal.gamma,
        ];
        let max_error = err.iter().fold(0.0f64, |m, e| m.max(e.abs()));
        self.metrics.observe_state(t, &row.euler, max_error);
        if let Ok(z) = ChainState::from_euler(&truth) {
            row.z = z.to_array();
        }

        // Measurement: the true state (chain), or lengths through the sensorless FK (robot).
        let measured = match &mut self.plant {
            Loop::Chain(p) => Ok(p.q),
            Loop::Robot(r) => {
                let lengths = limb_lengths(&r.plant.geometry, &r.plant.rotation);
                row.lengths = [lengths[0], lengths[1]];
                // The encoder reads the true length less its zero offset; the estimator
                // adds the offsets of the model geometry back.
                let [o1, o2] = r.plant.geometry.length_offsets();
                let reading = r.sensor.read(&(lengths - Vector2::new(o1, o2)));
                let updated = if self.k == 0 {
                    Ok(())
                } else {
                    r.estimator.update(&reading).map(|_| ())
                };
                updated
                    .and_then(|()| r.estimator.euler())
                    .map_err(|e| e.to_string())
            }
        };
        let estimate = match measured {
            Ok(q) => q,
            Err(e) => {
                self.record(row);
                return self.stop(
                    StopReason::EstimatorFailed,
                    Some(format!("at t = {t} s: {e}")),
                );
            }
        };
        self.last_estimate = Some(estimate);
        row.estimate = estimate.to_array();

        let limit = self.bound + WORKSPACE_TOLERANCE;
        if truth.alpha.abs() > limit || truth.beta.abs() > limit {
            self.record(row);
            return self.stop(
                StopReason::LeftWorkspace,
                Some(format!(
                    "at t = {t} s: alpha = {}, beta = {} (bound {})",
                    truth.alpha, truth.beta, self.bound
                )),
            );
        }

        // Control.
        let control = self
            .controller
            .control(t, &estimate)
            .map_err(|e| e.to_string())
            .and_then(|u: ChainInput| {
                u.to_euler_input(estimate.beta)
                    .map(|v| (u, v))
                    .map_err(|e| e.to_string())
            });
        let (u, v) = match control {
            Ok(uv) => uv,
            Err(e) => {
                self.record(row);
                return self.stop(
                    StopReason::ControllerFailed,
                    Some(format!("at t = {t} s: {e}")),
                );
            }
        };
        let status = self.controller.status();
        row.stage = status.stage.unwrap_or(0);
        self.metrics.observe_stage(t, row.stage);
        row.u = [u.u1, u.u2];
        row.v = [v.v1, v.v2];
        row.disturbance = self.disturbance.at(t);

        if let Loop::Robot(r) = &mut self.plant {
            // Everything here uses the estimate and the model geometry: all the
            // controller knows.
            let r_est = *r.estimator.rotation();
            let command = r
                .command
                .limb_rates(&r.model, &r_est, &estimate, v, self.ts);
            let lengths = Vector2::new(row.lengths[0], row.lengths[1]);
            let (rates, saturation) = r.actuators.limit(&lengths, &command, self.ts);
            r.limb_rates = rates;
            row.limb_rates = [rates[0], rates[1]];
            let est_error = orientation_error(&r_est, &r.plant.rotation);
            self.metrics
                .observe_robot(est_error, saturation.any(), row.lengths);
        }
        self.record(row);

        if max_error < self.scenario.convergence.tolerance {
            let since = *self.converged_since.get_or_insert(t);
            if self.scenario.convergence.stop && t - since >= self.scenario.convergence.hold {
                return self.stop(StopReason::Converged, None);
            }
        } else {
            self.converged_since = None;
        }
        if self.k >= self.samples {
            return self.stop(StopReason::DurationReached, None);
        }

        // Integrate the plant over [t, t + Ts] with the inputs held.
        self.metrics.observe_inputs(row.v);
        match &mut self.plant {
            Loop::Chain(p) => p.advance(t, self.h, self.substeps, row.v, &self.disturbance),
            Loop::Robot(r) => {
                let rates = r.limb_rates;
                if let Err(e) = r
                    .plant
                    .advance(t, self.h, self.substeps, &rates, &self.disturbance)
                {
                    return self.stop(StopReason::NonFinite, Some(format!("at t = {t} s: {e}")));
                }
            }
        }
        self.k += 1;
        Step::Advanced
    }

    fn record(&mut self, row: TraceRow) {
        if let Some(trace) = &mut self.trace {
            trace.rows.push(row);
        }
    }

    /// Run to the end and return the summary and the trace (empty when not recorded).
    pub fn run(mut self) -> (RunSummary, Trace) {
        while self.step() == Step::Advanced {}
        self.finish()
    }

    /// The summary of a stopped run, and its trace.
    fn finish(self) -> (RunSummary, Trace) {
        let (stop_reason, stop_detail) = self
            .stopped
            .clone()
            .unwrap_or((StopReason::DurationReached, None));
        let t_end = self.k as f64 * self.ts;
        let truth = self.true_orientation();
        let euler = truth.to_array();
        let error = [
            euler[0] - self.goal.alpha,
            euler[1] - self.goal.beta,
            euler[2] - self.goal.gamma,
        ];
        let robot = matches!(self.plant, Loop::Robot(_));
        let summary = RunSummary {
            scenario: self.scenario.name.clone(),
            plant: self.scenario.plant,
            controller: self.scenario.controller.kind().to_string(),
            stop_reason,
            stop_detail,
            t_end,
            samples: self.k + 1,
            final_state: FinalState {
                euler,
                error,
                estimate: if robot {
                    self.last_estimate.map(Euler::to_array)
                } else {
                    None
                },
            },
            metrics: self.metrics.finish(t_end),
        };
        (summary, self.trace.unwrap_or_default())
    }
}

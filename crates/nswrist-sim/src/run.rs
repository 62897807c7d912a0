//! The closed loop: [`Simulation`] takes the samples of a [`ValidScenario`].

use nswrist_control::Controller;
use nswrist_geometry::{Euler, Sig};

use crate::SimError;
use crate::blocks::{Blocks, Held, Rk4Hold};
use crate::continuous::Sampled;
use crate::disturbance::Disturbance;
use crate::metrics::{MetricsAccumulator, goal_error, outside, within_band};
use crate::scenario::{ConvergenceSpec, Scenario};
use crate::summary::{FinalState, RunSummary, Step, StopReason, WORKSPACE_TOLERANCE, detail_at};
use crate::trace::{Trace, TraceColumns, TraceRow};
use crate::valid::ValidScenario;

/// What [`Simulation::run`] keeps of the rows.
///
/// ```
/// use nswrist_sim::{Record, Scenario, Simulation};
/// let mut s = Scenario::builtin("paper-smc").unwrap();
/// s.duration = 0.1;
/// let (_, none) = Simulation::new(&s, Record::Summary).unwrap().run();
/// let (summary, all) = Simulation::new(&s, Record::Trace).unwrap().run();
/// assert!(none.rows.is_empty());
/// assert_eq!((all.rows.len(), summary.samples), (101, 101)); // t = 0, 1 ms, …, 0.1 s
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Record {
    /// The summary only: no row is completed or kept (the Monte Carlo case, the fast
    /// path of [`Simulation::run`]).
    #[default]
    Summary,
    /// Every row, in the [`Trace`] that [`Simulation::run`] returns.
    Trace,
}

/// A sampled-data closed loop, built from a validated [`Scenario`].
///
/// At each sample t = k·Ts the controller reads its estimate and sets (u1, u2); the
/// Euler rates v = (v1, v2) of eq. 17 at that estimate (chain plant), or the limb rates
/// commanded from them (robot plant), are held until the next sample, and the plant is
/// integrated in between by the exact held-input flow (chain plant, `integrator =
/// "exact"`) or by `substeps` RK4 steps.
///
/// ```
/// use nswrist_sim::{Record, Scenario, Simulation};
/// // The σ-process law (eqs. 19–20) holds u1 = −k·α over each sample of Ts on α̇ = v1,
/// // so α(k·Ts) = (1 − k·Ts)^k·α(0): k = 0.5, Ts = 1 ms, 500 samples from α = 1.
/// let mut s = Scenario::builtin("paper-discontinuous").unwrap();
/// s.duration = 0.5;
/// let (summary, _) = Simulation::new(&s, Record::Summary).unwrap().run();
/// let alpha = summary.final_state.euler[0];
/// assert!((alpha - (1.0 - 0.5e-3f64).powi(500)).abs() < 1e-12);
/// ```
pub struct Simulation {
    scenario: Scenario,
    sample_time: f64,
    samples: usize,
    bound: f64,
    goal: Euler,
    convergence: ConvergenceSpec,
    disturbance: Disturbance,
    rk4: Rk4Hold,
    blocks: Blocks,
    k: usize,
    metrics: MetricsAccumulator,
    converged_since: Option<f64>,
    record: Record,
    columns: TraceColumns,
    /// The row of the last sample taken, whether the last call of `step` took one, and
    /// whether its chain state and disturbance are still to be filled (on first read, so
    /// a run without a trace never computes them).
    row: TraceRow,
    fresh_row: bool,
    row_pending: bool,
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

impl Simulation {
    /// Validate a scenario ([`Scenario::validate`]) and set up its loop.
    ///
    /// `record` chooses whether [`Simulation::run`] keeps the rows in a [`Trace`]; to
    /// stream them instead, use [`Simulation::run_with`].
    ///
    /// # Errors
    /// [`SimError`] naming the key at fault ([`SimError::key`]).
    ///
    /// ```
    /// use nswrist_sim::{Record, Scenario, Simulation};
    /// let s = Scenario::builtin("paper-smc").unwrap();
    /// assert_eq!(Simulation::new(&s, Record::Summary).unwrap().samples(), 20_000);
    /// // |z2*| ≤ sin c keeps |β| ≤ c (the Theorem): z2* = 0.9 > sin 1 is refused before
    /// // the run, naming its key.
    /// let set = [("controller.z2_star".to_string(), "0.9".to_string())];
    /// let s = Scenario::load("paper-smc", &set).unwrap().0;
    /// let e = Simulation::new(&s, Record::Summary).unwrap_err();
    /// assert_eq!(e.key().as_deref(), Some("controller.z2_star"), "{e}");
    /// ```
    pub fn new(scenario: &Scenario, record: Record) -> Result<Self, SimError> {
        Ok(Self::from_valid(scenario.validate()?, record))
    }

    /// The loop of a validated scenario: assembly only, nothing is checked or built.
    ///
    /// ```
    /// use nswrist_sim::{Record, Scenario, Simulation};
    /// // Validate once, run many times: the same scenario gives the same numbers.
    /// let mut s = Scenario::builtin("paper-smc").unwrap();
    /// s.duration = 0.2;
    /// let valid = s.validate().unwrap();
    /// let (a, _) = Simulation::from_valid(valid.clone(), Record::Summary).run();
    /// let (b, _) = Simulation::from_valid(valid, Record::Summary).run();
    /// assert_eq!(a, b);
    /// assert!(a.final_state.euler[1] > 0.2 && a.final_state.euler[1] < 0.5); // β falls
    /// ```
    pub fn from_valid(valid: ValidScenario, record: Record) -> Self {
        let s = &valid.scenario;
        Self {
            sample_time: s.sample_time,
            samples: valid.samples,
            bound: valid.bound,
            goal: valid.goal,
            convergence: s.convergence,
            metrics: MetricsAccumulator::for_scenario(
                s,
                valid.samples,
                valid.columns.robot,
                valid.columns.estimation,
            )
            .with_drive_guard(valid.columns.drive_guard),
            scenario: valid.scenario,
            disturbance: valid.disturbance,
            rk4: valid.rk4,
            blocks: valid.blocks,
            k: 0,
            converged_since: None,
            record,
            columns: valid.columns,
            row: TraceRow::default(),
            fresh_row: false,
            row_pending: false,
            stopped: None,
            last_estimate: None,
        }
    }

    /// The scenario as run: geometry filled in, everything explicit.
    ///
    /// ```
    /// use nswrist_geometry::Geometry;
    /// use nswrist_sim::{Integrator, Record, Scenario, Simulation};
    /// let s = Scenario::builtin("paper-smc").unwrap();
    /// assert!(s.geometry.is_none() && s.integrator.is_none());
    /// let sim = Simulation::new(&s, Record::Summary).unwrap();
    /// let resolved = sim.resolved_scenario();
    /// assert_eq!(resolved.geometry, Some(Geometry::default()));
    /// assert_eq!(resolved.integrator, Some(Integrator::Exact));
    /// ```
    pub fn resolved_scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The sample index k of the next step.
    ///
    /// ```
    /// use nswrist_sim::{Record, Scenario, Simulation};
    /// let mut sim = Simulation::new(&Scenario::builtin("paper-smc").unwrap(), Record::Summary)
    ///     .unwrap();
    /// assert_eq!(sim.sample_index(), 0);
    /// sim.step();
    /// sim.step();
    /// assert_eq!(sim.sample_index(), 2); // the next sample is at t = 2 ms
    /// ```
    pub fn sample_index(&self) -> usize {
        self.k
    }

    /// The number of samples after t = 0 that a run to `duration` takes.
    ///
    /// ```
    /// use nswrist_sim::{Record, Scenario, Simulation};
    /// let mut s = Scenario::builtin("paper-smc").unwrap();
    /// s.duration = 0.3; // 0.3 / 1e-3 is 299.99999999999994 in floats: still 300 samples
    /// assert_eq!(Simulation::new(&s, Record::Summary).unwrap().samples(), 300);
    /// ```
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The columns this run's trace rows carry.
    ///
    /// ```
    /// use nswrist_sim::{Record, Scenario, Simulation};
    /// let robot = Scenario::builtin("robot-smc").unwrap();
    /// let columns = Simulation::new(&robot, Record::Summary).unwrap().columns();
    /// assert!(columns.robot && columns.staged);
    /// assert!(columns.header().starts_with("t,alpha,beta,gamma,"));
    /// assert!(columns.names().any(|n| n == "d1")); // the limb lengths
    /// ```
    pub fn columns(&self) -> TraceColumns {
        self.columns
    }

    /// The true orientation now.
    ///
    /// ```
    /// use nswrist_sim::{Record, Scenario, Simulation};
    /// let mut sim = Simulation::new(&Scenario::builtin("paper-smc").unwrap(), Record::Summary)
    ///     .unwrap();
    /// assert_eq!(sim.true_orientation().to_array(), [1.0, 0.5, 0.1]);
    /// sim.step();
    /// // The exact flow of eq. 16 over 1 ms: α moves by v1·Ts.
    /// let v1 = sim.last_row().unwrap().v[0];
    /// assert!((sim.true_orientation().alpha - (1.0 + v1 * 1e-3)).abs() < 1e-15);
    /// ```
    pub fn true_orientation(&self) -> Euler {
        self.blocks.truth()
    }

    /// The row of the last sample taken, if the last [`Simulation::step`] took one
    /// (every call does, until the run has stopped).
    ///
    /// It takes `&mut self` because the row's chain state `z` and disturbance `d(t)` are
    /// computed here, on the first read of each row, and not by `step`.
    ///
    /// ```
    /// use nswrist_sim::{Record, Scenario, Simulation};
    /// let mut sim = Simulation::new(&Scenario::builtin("paper-smc").unwrap(), Record::Summary)
    ///     .unwrap();
    /// assert!(sim.last_row().is_none());
    /// sim.step();
    /// let row = sim.last_row().unwrap();
    /// // The row of t = 0: the start, its chain state z2 = sin β (eq. 17), d(0) = 0.
    /// assert_eq!((row.t, row.z[1], row.disturbance), (0.0, 0.5f64.sin(), 0.0));
    /// ```
    pub fn last_row(&mut self) -> Option<&TraceRow> {
        if !self.fresh_row {
            return None;
        }
        if self.row_pending {
            self.row_pending = false;
            self.row.fill_chain_state();
            self.row.disturbance = self.disturbance.at(self.row.t);
            if let Blocks::Continuous(c) = &mut self.blocks {
                let (u, v, stage) = c.row_inputs(self.row.t, &Euler::from_array(self.row.euler));
                self.row.set_inputs(u, v);
                self.row.stage = stage;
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
    ///
    /// ```
    /// use nswrist_sim::{Record, Scenario, Simulation, Step, StopReason};
    /// let mut s = Scenario::builtin("paper-smc").unwrap();
    /// s.duration = 0.003; // three samples of 1 ms after t = 0
    /// let mut sim = Simulation::new(&s, Record::Summary).unwrap();
    /// let mut advanced = 0;
    /// while let Step::Advanced = sim.step() {
    ///     advanced += 1;
    /// }
    /// assert_eq!(advanced, 3);
    /// // Once stopped, every call says why.
    /// assert_eq!(sim.step(), Step::Stopped(StopReason::DurationReached));
    /// ```
    pub fn step(&mut self) -> Step {
        if let Some(step) = self.step_unsampled() {
            return step;
        }
        let t = self.k as f64 * self.sample_time;
        let truth = self.blocks.truth();
        self.row = TraceRow::sampled(t, &truth);
        if !truth.is_finite() {
            return self.stop_non_finite(t);
        }
        let max_error = goal_error(&self.goal, &truth);
        self.metrics.observe_state(t, &self.row.euler, max_error);
        let estimate = match self.blocks.sense(t, &mut self.row) {
            Ok(q) => q,
            Err(e) => return self.stop_at(t, StopReason::EstimatorFailed, &e),
        };
        self.last_estimate = Some(estimate);
        if outside(&truth, self.bound + WORKSPACE_TOLERANCE) {
            return self.stop_left_workspace(t, &truth);
        }
        let held = match self.blocks.control(t, &estimate, &mut self.row) {
            Ok(held) => held,
            Err(e) => return self.stop_at(t, StopReason::ControllerFailed, &e),
        };
        self.observe_held(t, &held);
        if let Some(reason) = self.finished(t, max_error) {
            return self.stop(reason, None);
        }
        self.metrics.observe_inputs([held.v.v1, held.v.v2]);
        let (k, rk4, disturbance) = (self.k, &self.rk4, &self.disturbance);
        if let Err(e) = self.blocks.advance(t, k, &held, rk4, disturbance) {
            return self.stop_at(t, StopReason::NonFinite, &e);
        }
        self.k += 1;
        Step::Advanced
    }

    /// The call of [`Simulation::step`] that takes no sampled sample: the run has
    /// stopped, or it is continuous. Otherwise `None`, with a fresh row to fill.
    #[inline(always)]
    fn step_unsampled(&mut self) -> Option<Step> {
        self.fresh_row = false;
        if let Some((reason, _)) = self.stopped {
            return Some(Step::Stopped(reason));
        }
        if let Blocks::Continuous(_) = self.blocks {
            return Some(self.step_continuous());
        }
        (self.fresh_row, self.row_pending) = (true, true);
        None
    }

    /// The stage, and on the robot the estimate error, the saturation and the lengths.
    #[inline(always)]
    fn observe_held(&mut self, t: f64, held: &Held) {
        self.metrics.observe_stage(t, self.row.stage);
        if let Some(a) = held.actuation {
            let lengths = self.row.lengths;
            self.metrics
                .observe_robot(a.estimate_chord2, a.saturated, lengths);
            if self.columns.estimation {
                self.metrics.observe_estimator(&a.estimator);
            }
            if self.columns.drive_guard {
                self.metrics.observe_drive(&a.drive);
            }
        }
    }

    #[cold]
    #[inline(never)]
    fn stop_non_finite(&mut self, t: f64) -> Step {
        self.stop(StopReason::NonFinite, Some(format!("at t = {} s", Sig(t))))
    }

    #[cold]
    #[inline(never)]
    fn stop_left_workspace(&mut self, t: f64, truth: &Euler) -> Step {
        let detail = crate::summary::outside_detail(truth.alpha, truth.beta, self.bound);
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
        if self.stopped.is_some() {
            return;
        }
        let Blocks::Chain(chain) = &mut self.blocks else {
            return;
        };
        let Some(exact) = chain.exact.as_deref_mut() else {
            return;
        };
        let (plant, controller) = (&mut chain.plant, &mut chain.controller);
        let convergence = self.convergence;
        let limit = self.bound + WORKSPACE_TOLERANCE;
        let mut taken = None;
        while self.k < self.samples {
            let t = self.k as f64 * self.sample_time;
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
            let u = match controller.control_at(t, &point) {
                Ok(u) => u,
                Err(e) => {
                    self.last_estimate = taken;
                    self.stop_at(t, StopReason::ControllerFailed, &e);
                    return;
                }
            };
            let v = u.to_euler_input_at(&point);
            self.metrics
                .observe_stage(t, controller.status().stage.unwrap_or(0));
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

    /// One sample of `mode = "continuous"`: the integrator's steps until the state at
    /// this sample is known, and the row read from the dense output.
    #[inline(never)]
    fn step_continuous(&mut self) -> Step {
        let Blocks::Continuous(c) = &mut self.blocks else {
            return Step::Stopped(StopReason::NonFinite);
        };
        let sampled = c.sample(self.k, &self.disturbance);
        if let Sampled::Failed(reason, detail) = sampled {
            return self.stop(reason, Some(detail));
        }
        let t = self.k as f64 * self.sample_time;
        (self.fresh_row, self.row_pending) = (true, true);
        self.row = TraceRow::sampled(t, &c.truth());
        match sampled {
            Sampled::Failed(reason, _) => Step::Stopped(reason),
            Sampled::Stopped(reason, detail) => self.stop(reason, detail),
            Sampled::Advanced => {
                self.k += 1;
                Step::Advanced
            }
        }
    }

    #[cold]
    #[inline(never)]
    fn stop_at(&mut self, t: f64, reason: StopReason, detail: &dyn std::fmt::Display) -> Step {
        self.stop(reason, Some(detail_at(t, detail)))
    }

    /// Whether the run ends at this sample: converged (with `convergence.stop`) or at the
    /// end of `duration`.
    fn finished(&mut self, t: f64, max_error: f64) -> Option<StopReason> {
        let convergence = self.convergence;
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

    /// Run to the end and return the summary and the trace (empty unless
    /// [`Record::Trace`]).
    ///
    /// ```
    /// use nswrist_sim::{Record, Scenario, Simulation};
    /// // Section VI: sliding mode from (1, 0.5, 0.1). In stage S1 β goes to
    /// // arcsin z2* = arcsin 0.2 ≈ 0.201 rad in about 0.3 s, where stage S2 begins.
    /// let mut s = Scenario::builtin("paper-smc").unwrap();
    /// s.duration = 0.5;
    /// let (summary, trace) = Simulation::new(&s, Record::Trace).unwrap().run();
    /// let s2 = summary.metrics.stages.iter().find(|e| e.stage == 2).unwrap();
    /// assert!(s2.t > 0.2 && s2.t < 0.35, "S2 at {} s", s2.t);
    /// let beta = trace.at(0.4).unwrap().euler[1];
    /// assert!((beta - 0.2f64.asin()).abs() < 0.01);
    /// ```
    pub fn run(mut self) -> (RunSummary, Trace) {
        let mut trace = Trace {
            rows: Vec::new(),
            robot: self.columns.robot,
            staged: self.columns.staged,
            estimation: self.columns.estimation,
            drive_guard: self.columns.drive_guard,
        };
        if self.record == Record::Summary {
            // No row is read, so none is completed.
            if let Blocks::Continuous(c) = &mut self.blocks {
                let (k, reason, detail) = c.run_to_end(&self.disturbance);
                self.k = k;
                self.stop(reason, detail);
            } else {
                self.fast_forward();
                while let Step::Advanced = self.step() {}
            }
            return (self.finish(), trace);
        }
        trace.rows.reserve_exact(self.samples + 1);
        let summary = self.run_with(|row| trace.rows.push(*row));
        (summary, trace)
    }

    /// Run to the end, handing every row to `observe` as it is taken, and return the
    /// summary. Memory does not depend on the duration.
    ///
    /// ```
    /// use nswrist_sim::{Record, Scenario, Simulation};
    /// let mut s = Scenario::builtin("paper-smc").unwrap();
    /// s.duration = 0.5;
    /// // The largest |β| of the rows as they stream, against the summary's.
    /// let mut max_beta = 0.0f64;
    /// let summary = Simulation::new(&s, Record::Summary)
    ///     .unwrap()
    ///     .run_with(|row| max_beta = max_beta.max(row.euler[1].abs()));
    /// assert_eq!(max_beta, summary.metrics.max_abs_beta);
    /// ```
    pub fn run_with(self, mut observe: impl FnMut(&TraceRow)) -> RunSummary {
        let summary = self.try_run_with(|row| {
            observe(row);
            Ok::<(), std::convert::Infallible>(())
        });
        match summary {
            Ok(summary) => summary,
            Err(never) => match never {},
        }
    }

    /// [`Simulation::run_with`] with a fallible `sink` (e.g. a file writer): the first
    /// error of `sink` ends the run there.
    ///
    /// # Errors
    /// The first error of `sink`, unchanged.
    ///
    /// ```
    /// use nswrist_sim::{Record, Scenario, Simulation};
    /// let s = Scenario::builtin("paper-smc").unwrap();
    /// let sim = Simulation::new(&s, Record::Summary).unwrap();
    /// let ended = sim.try_run_with(|row| if row.t >= 0.1 { Err(row.t) } else { Ok(()) });
    /// assert!(matches!(ended, Err(t) if (t - 0.1).abs() < 1e-12));
    /// ```
    pub fn try_run_with<E>(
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
        let t_end = self.k as f64 * self.sample_time;
        let truth = self.blocks.truth();
        let error = [
            truth.alpha - self.goal.alpha,
            truth.beta - self.goal.beta,
            truth.gamma - self.goal.gamma,
        ];
        let (metrics, ode) = match &self.blocks {
            Blocks::Continuous(c) => (c.metrics(t_end), Some(c.work())),
            _ => (self.metrics.finish(t_end), None),
        };
        RunSummary {
            scenario: self.scenario.name.clone(),
            plant: self.scenario.plant,
            controller: self.scenario.controller.kind().to_string(),
            stop_reason,
            stop_detail,
            t_end,
            samples: self.k + 1,
            convergence_tolerance: self.convergence.tolerance,
            final_state: FinalState {
                euler: truth.to_array(),
                error,
                estimate: if self.columns.robot {
                    self.last_estimate.map(Euler::to_array)
                } else {
                    None
                },
            },
            metrics,
            ode,
        }
    }
}

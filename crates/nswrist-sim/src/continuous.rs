//! `mode = "continuous"`: the continuous-time closed loop, and its figures of merit taken
//! from the integrator's accepted steps and their dense output, never from the sample
//! grid, so a run without a trace costs its steps, not its samples.
//!
//! The state integrated is (α, β, γ, E) with Ė = |v1| + |v2|: the control effort is a
//! quadrature inside the same error-controlled ODE. Per accepted step [t0, t1]:
//! - max |α|, |β|: the step's end, and where the rate of α or β changes sign inside the
//!   step, the extremum of the dense output by golden-section search;
//! - leaving the workspace: the first time |α| or |β| passes c + [`WORKSPACE_TOLERANCE`],
//!   by bisection on the dense output;
//! - the convergence band: at the steps' ends, with the time the error last entered the
//!   band located by bisection (so `time_to_converge` is a time of the solution, not a
//!   sample time);
//! - chattering: sign changes of v2 = β̇ − d(t) between the steps' ends;
//! - stages: the controller's status after each step.
//!
//! A stop found inside a step (left the workspace, or converged with `convergence.stop`
//! after `convergence.hold`) ends the run at the first sample at or after it, as the
//! sampled loop stops at a sample; the steps needed to reach that sample are taken but
//! not observed. Both ways of running ([`Simulation::step`](crate::Simulation::step) one
//! sample at a time, or [`Simulation::run`](crate::Simulation::run) without a trace) take
//! the same steps, so they report the same bits.

use nalgebra::Vector5;
use nswrist_control::{ControlError, Controller, LawStates};
use nswrist_geometry::{Euler, Sig};
use nswrist_model::{ChainInput, ChartPoint, Dop853, EulerInput, OdeFailure, golden_section};

use crate::build::RunLaw;
use crate::disturbance::Disturbance;
use crate::metrics::{Metrics, StageEntry, within_band};
use crate::scenario::OdeSpec;
use crate::summary::{OdeSummary, StopReason, WORKSPACE_TOLERANCE, detail_at};

/// (α, β, γ, effort, the law's own state: ∫s dt of the tracking law, else 0).
type State = Vector5<f64>;

/// Iterations of bisection and golden-section search on the dense output of one step:
/// enough to reach round-off in t (0.618⁸⁰ ≈ 2e-17 of the step).
const SEARCH_ITERATIONS: usize = 80;

/// The closed-loop right-hand side: v from the controller's continuous-time law at the
/// state itself, α̇ = v1, β̇ = v2 + d(t), γ̇ = sin β·v1, Ė = |v1| + |v2|, and the law's
/// own state's rate; `n` = [`law_states`] of the controller.
fn closed_loop_rate(
    controller: &mut RunLaw,
    n: usize,
    disturbance: &Disturbance,
    t: f64,
    x: &State,
) -> Result<State, String> {
    let point = ChartPoint::new(&Euler::new(x[0], x[1], x[2]))
        .map_err(|e| ControlError::from(e).to_string())?;
    let mut w_rate = [0.0; LAW_STATES];
    let u = controller
        .control_continuous(
            t,
            &point,
            LawStates::new(&x.as_slice()[4..4 + n], &mut w_rate),
        )
        .map_err(|e| e.to_string())?;
    let v = u.to_euler_input_at(&point);
    Ok(State::new(
        v.v1,
        v.v2 + disturbance.at(t),
        point.sin_beta() * v.v1,
        v.v1.abs() + v.v2.abs(),
        w_rate[0],
    ))
}

/// The law states the state vector carries.
const LAW_STATES: usize = nswrist_control::MAX_CONTINUOUS_STATES;

/// How many of the state vector's law states `controller` uses.
fn law_states(controller: &RunLaw) -> usize {
    controller.continuous_states().unwrap_or(0).min(LAW_STATES)
}

/// The text of an integrator failure.
/// The stop of a run whose solver failed: [`StopReason::SolverFailed`] for a step below
/// round-off (the tolerances cannot be met), [`StopReason::NonFinite`] otherwise.
pub(crate) fn ode_stop(e: OdeFailure<String>) -> (StopReason, String) {
    let reason = match e {
        OdeFailure::StepTooSmall { .. } => StopReason::SolverFailed,
        OdeFailure::Rhs(_) | OdeFailure::NonFinite { .. } => StopReason::NonFinite,
    };
    (reason, ode_failure(e))
}

pub(crate) fn ode_failure(e: OdeFailure<String>) -> String {
    match e {
        OdeFailure::Rhs(e) => e,
        OdeFailure::StepTooSmall { t } => {
            format!("the adaptive step fell below round-off at t = {} s", Sig(t))
        }
        OdeFailure::NonFinite { t } => format!("a non-finite stage at t = {} s", Sig(t)),
    }
}

/// What the observer needs of the scenario.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Limits {
    pub goal: Euler,
    pub band: f64,
    pub bound: f64,
    pub stop_on_convergence: bool,
    pub hold: f64,
}

/// A stop found inside a step, at time `t`.
#[derive(Clone, Debug)]
pub(crate) struct Event {
    pub t: f64,
    pub reason: StopReason,
    pub detail: Option<String>,
}

/// The figures of merit of a continuous run, accumulated step by step.
#[derive(Clone, Debug)]
pub(crate) struct StepObserver {
    limits: Limits,
    max_abs: [f64; 2],
    /// When the error last entered the band; `None` while it is outside.
    entered: Option<f64>,
    last_v2_sign: f64,
    sign_changes: u64,
    stages: Vec<StageEntry>,
    last_stage: u8,
}

fn goal_error(goal: &Euler, x: &State) -> f64 {
    (x[0] - goal.alpha)
        .abs()
        .max((x[1] - goal.beta).abs())
        .max((x[2] - goal.gamma).abs())
}

/// The first t in [a, b] where `holds(t)`, given it fails at a and holds at b (to
/// round-off in t, by bisection).
fn first_crossing(mut a: f64, mut b: f64, holds: impl Fn(f64) -> bool) -> f64 {
    for _ in 0..SEARCH_ITERATIONS {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        if holds(m) {
            b = m;
        } else {
            a = m;
        }
    }
    b
}

/// The largest g on [a, b] for a g with one interior maximum, and where it is.
fn interior_max(a: f64, b: f64, g: impl Fn(f64) -> f64) -> (f64, f64) {
    let (lo, hi) = golden_section(a, b, SEARCH_ITERATIONS, &g, |ga, gb| ga >= gb);
    let at = 0.5 * (lo + hi);
    (at, g(at))
}

impl StepObserver {
    /// Start at (0, x0) with v2 there and the controller's stage.
    pub fn new(limits: Limits, x0: &State, v2: f64, stage: u8) -> Self {
        let mut stages = Vec::with_capacity(4);
        if stage != 0 {
            stages.push(StageEntry { stage, t: 0.0 });
        }
        Self {
            limits,
            max_abs: [x0[0].abs(), x0[1].abs()],
            entered: within_band(goal_error(&limits.goal, x0), limits.band).then_some(0.0),
            last_v2_sign: if v2 != 0.0 { v2.signum() } else { 0.0 },
            sign_changes: 0,
            stages,
            last_stage: stage,
        }
    }

    /// Observe the accepted step from (t0, x0) with rate f0 to the integrator's current
    /// point; `d` and `stage` are d(t1) and the controller's stage after the step.
    /// Returns the first stop inside the step, if any.
    pub fn observe(
        &mut self,
        ode: &Dop853<5>,
        (t0, x0, f0): (f64, &State, &State),
        d: f64,
        stage: u8,
    ) -> Option<Event> {
        let (t1, x1, f1) = (ode.t(), *ode.x(), *ode.rate());
        let limit = self.limits.bound + WORKSPACE_TOLERANCE;
        let mut event: Option<Event> = None;
        for i in 0..2 {
            let (peak_t, peak) = if f0[i] * f1[i] < 0.0 {
                let interior = interior_max(t0, t1, |t| ode.dense(t)[i].abs());
                if interior.1 > x1[i].abs() {
                    interior
                } else {
                    (t1, x1[i].abs())
                }
            } else {
                (t1, x1[i].abs())
            };
            self.max_abs[i] = self.max_abs[i].max(peak);
            if peak > limit && x0[i].abs() <= limit {
                let t = first_crossing(t0, peak_t, |t| ode.dense(t)[i].abs() > limit);
                if event.as_ref().is_none_or(|e| t < e.t) {
                    let q = ode.dense(t);
                    event = Some(Event {
                        t,
                        reason: StopReason::LeftWorkspace,
                        detail: Some(format!(
                            "at t = {} s: {}",
                            Sig(t),
                            crate::summary::outside_detail(q[0], q[1], self.limits.bound)
                        )),
                    });
                }
            }
        }
        let (goal, band) = (self.limits.goal, self.limits.band);
        if within_band(goal_error(&goal, &x1), band) {
            if self.entered.is_none() {
                let inside = |t: f64| within_band(goal_error(&goal, &ode.dense(t)), band);
                self.entered = Some(first_crossing(t0, t1, inside));
            }
        } else {
            self.entered = None;
        }
        if let (true, Some(since)) = (self.limits.stop_on_convergence, self.entered) {
            if t1 - since >= self.limits.hold && event.is_none() {
                event = Some(Event {
                    t: (since + self.limits.hold).max(t0),
                    reason: StopReason::Converged,
                    detail: None,
                });
            }
        }
        let v2 = f1[1] - d;
        if v2 != 0.0 {
            let s = v2.signum();
            if self.last_v2_sign != 0.0 && s != self.last_v2_sign {
                self.sign_changes += 1;
            }
            self.last_v2_sign = s;
        }
        if stage != self.last_stage {
            self.stages.push(StageEntry { stage, t: t1 });
            self.last_stage = stage;
        }
        event
    }

    /// The metrics of a run that ended at `t_end` with effort `effort`.
    pub fn finish(self, t_end: f64, effort: f64) -> Metrics {
        Metrics {
            time_to_converge: self.entered,
            max_abs_alpha: self.max_abs[0],
            max_abs_beta: self.max_abs[1],
            control_effort: effort,
            chattering: if t_end > 0.0 {
                self.sign_changes as f64 / t_end
            } else {
                0.0
            },
            max_estimate_error: None,
            rms_estimate_error: None,
            estimation: None,
            saturation_time: None,
            drive_fault_time: None,
            limb_length_range: None,
            stages: self.stages,
            // Refused with `mode = "continuous"` (MetricsAccumulator::for_scenario).
            steady: None,
        }
    }
}

/// The continuous mode's integrator, its law and what it has found so far.
#[derive(Clone)]
pub(crate) struct Continuous {
    ode: Dop853<5>,
    /// The law inside the right-hand side.
    controller: RunLaw,
    /// A copy of the law made before the run, for the trace rows' inputs: reading a row
    /// never touches the controller inside the ODE, so a trace cannot change the run.
    row_controller: RunLaw,
    sample_time: f64,
    /// The samples after t = 0 of a run to `duration`.
    samples: usize,
    observer: StepObserver,
    /// The stop found inside a step: the sample it ends the run at, why, and the detail.
    stop: Option<(usize, StopReason, Option<String>)>,
    /// The state (with the effort) at the last sample reached.
    last: State,
}

impl std::fmt::Debug for Continuous {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Continuous")
            .field("t", &self.ode.t())
            .field("stop", &self.stop)
            .finish_non_exhaustive()
    }
}

/// The first sample at or after `t` and strictly after `t0`.
fn sample_after(t: f64, t0: f64, sample_time: f64) -> usize {
    let mut k = (t / sample_time).ceil().max(0.0) as usize;
    while k > 0 && (k - 1) as f64 * sample_time >= t && (k - 1) as f64 * sample_time > t0 {
        k -= 1;
    }
    while (k as f64 * sample_time) < t || k as f64 * sample_time <= t0 {
        k += 1;
    }
    k
}

/// The first sample strictly after `t`.
fn sample_strictly_after(t: f64, sample_time: f64) -> usize {
    sample_after(t, t, sample_time)
}

/// How one sample of the continuous mode ended.
pub(crate) enum Sampled {
    /// The state at the sample is known; the run goes on.
    Advanced,
    /// The run ends at this sample.
    Stopped(StopReason, Option<String>),
    /// The integrator failed on the way to this sample: the run ends at the last
    /// accepted state, without a row; why (non-finite, or the solver failed) and the
    /// detail.
    Failed(StopReason, String),
}

impl Continuous {
    /// The continuous loop from `initial` with the started `controller`, for `duration`
    /// seconds, read at `samples` samples of `sample_time`.
    ///
    /// # Errors
    /// The integrator's failure at the start (the law refusing the start), as text.
    pub fn new(
        controller: RunLaw,
        initial: &Euler,
        ode: &OdeSpec,
        limits: Limits,
        (duration, samples, sample_time): (f64, usize, f64),
        disturbance: &Disturbance,
    ) -> Result<Self, String> {
        let x0 = State::new(initial.alpha, initial.beta, initial.gamma, 0.0, 0.0);
        let (row_controller, mut law) = (controller, controller);
        let n = law_states(&law);
        let mut f = |t: f64, x: &State| closed_loop_rate(&mut law, n, disturbance, t, x);
        let ode =
            Dop853::new(0.0, x0, ode.rtol, ode.atol, duration, &mut f).map_err(ode_failure)?;
        let v2 = ode.rate()[1] - disturbance.at(0.0);
        let stage = law.status().stage.unwrap_or(0);
        Ok(Self {
            ode,
            controller: law,
            row_controller,
            sample_time,
            samples,
            observer: StepObserver::new(limits, &x0, v2, stage),
            stop: None,
            last: x0,
        })
    }

    /// The orientation at the last sample reached.
    pub fn truth(&self) -> Euler {
        Euler::new(self.last[0], self.last[1], self.last[2])
    }

    /// Take accepted steps until the state at sample `k` is known, or at the run's stop
    /// sample if that comes first; observe them until a stop is found. The steps do not
    /// depend on `k`, only on where the run ends, so reaching every sample in turn and
    /// reaching the last one at once take the very same steps.
    ///
    /// # Errors
    /// The integrator's failure: why the run stops ([`ode_stop`]) and the text.
    fn reach(&mut self, k: usize, disturbance: &Disturbance) -> Result<(), (StopReason, String)> {
        let sample_time = self.sample_time;
        loop {
            let (target, t_stop) = match &self.stop {
                Some((ks, ..)) => (k.min(*ks) as f64 * sample_time, *ks as f64 * sample_time),
                None => (k as f64 * sample_time, self.samples as f64 * sample_time),
            };
            if self.ode.t() >= target {
                return Ok(());
            }
            let (t0, x0, f0) = (self.ode.t(), *self.ode.x(), *self.ode.rate());
            let controller = &mut self.controller;
            let n = law_states(controller);
            let mut f = |t: f64, x: &State| closed_loop_rate(controller, n, disturbance, t, x);
            self.ode
                .step(t_stop, f64::INFINITY, &mut f)
                .map_err(ode_stop)?;
            if self.stop.is_none() {
                let stage = self.controller.status().stage.unwrap_or(0);
                let d = disturbance.at(self.ode.t());
                if let Some(e) = self.observer.observe(&self.ode, (t0, &x0, &f0), d, stage) {
                    let ks = sample_after(e.t, t0, sample_time);
                    self.stop = Some((ks, e.reason, e.detail));
                }
            }
        }
    }

    /// The state at sample `k`, once [`Continuous::reach`] got there.
    fn state_at(&self, k: usize) -> State {
        let t = k as f64 * self.sample_time;
        if self.ode.t() == t {
            *self.ode.x()
        } else {
            self.ode.dense(t)
        }
    }

    /// Sample `k`: the integrator steps until the state there is known (observing its
    /// steps for the metrics), and the run stops here if a step found a stop for it.
    pub fn sample(&mut self, k: usize, disturbance: &Disturbance) -> Sampled {
        if let Err((reason, e)) = self.reach(k, disturbance) {
            // The last accepted state ends the run.
            self.last = *self.ode.x();
            return Sampled::Failed(reason, detail_at(k as f64 * self.sample_time, &e));
        }
        self.last = self.state_at(k);
        match &self.stop {
            Some((ks, reason, detail)) if *ks <= k => Sampled::Stopped(*reason, detail.clone()),
            _ if k >= self.samples => Sampled::Stopped(StopReason::DurationReached, None),
            _ => Sampled::Advanced,
        }
    }

    /// A whole run without a trace: the integrator's steps to the end, no sample visited.
    /// The same steps, metrics and final state as sample by sample. Returns the last
    /// sample, why the run stopped there and the detail.
    pub fn run_to_end(&mut self, disturbance: &Disturbance) -> (usize, StopReason, Option<String>) {
        let sample_time = self.sample_time;
        match self.reach(self.samples, disturbance) {
            Err((reason, e)) => {
                // Sample by sample this failure comes while reaching the first sample
                // after the last accepted step.
                let k = sample_strictly_after(self.ode.t(), sample_time);
                self.last = *self.ode.x();
                (k, reason, Some(detail_at(k as f64 * sample_time, &e)))
            }
            Ok(()) => {
                let (k, reason, detail) =
                    self.stop
                        .clone()
                        .unwrap_or((self.samples, StopReason::DurationReached, None));
                self.last = self.state_at(k);
                (k, reason, detail)
            }
        }
    }

    /// The inputs and the stage of a row at time `t` and orientation `euler`: the law at
    /// the row's state, from its own instance (NaN inputs where it refuses).
    pub fn row_inputs(&mut self, t: f64, euler: &Euler) -> (ChainInput, EulerInput, u8) {
        let w = &self.last.as_slice()[4..];
        let law = &mut self.row_controller;
        let inputs = ChartPoint::new(euler).ok().and_then(|p| {
            let n = law_states(law).min(w.len());
            let mut rate = [0.0; LAW_STATES];
            let u = law
                .control_continuous(t, &p, LawStates::new(&w[..n], &mut rate))
                .ok()?;
            Some((u, u.to_euler_input_at(&p)))
        });
        let nan = f64::NAN;
        let (u, v) = inputs.unwrap_or((ChainInput::new(nan, nan), EulerInput::new(nan, nan)));
        (u, v, law.status().stage.unwrap_or(0))
    }

    /// The figures of merit of a run that ended at `t_end`.
    pub fn metrics(&self, t_end: f64) -> Metrics {
        self.observer.clone().finish(t_end, self.last[3])
    }

    /// The integrator's work.
    pub fn work(&self) -> OdeSummary {
        let s = self.ode.stats();
        OdeSummary {
            rhs: s.rhs,
            accepted: s.accepted,
            rejected: s.rejected,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_after_a_time() {
        let sample_time = 1e-3;
        assert_eq!(sample_after(0.0025, 0.002, sample_time), 3);
        assert_eq!(sample_after(0.003, 0.002, sample_time), 3);
        // At the step's start itself: the next sample.
        assert_eq!(sample_after(0.002, 0.002, sample_time), 3);
        assert_eq!(sample_strictly_after(0.0, sample_time), 1);
        assert_eq!(sample_after(19.9995, 19.999, sample_time), 20_000);
        for k in [0usize, 1, 7, 19_999] {
            let t = k as f64 * sample_time;
            assert_eq!(sample_after(t, t - 0.5 * sample_time, sample_time), k);
        }
    }

    #[test]
    fn searches_reach_round_off() {
        let t = first_crossing(0.0, 1.0, |t| t * t > 0.3);
        assert!((t - 0.3f64.sqrt()).abs() < 4.0 * f64::EPSILON, "{t}");
        let (at, max) = interior_max(0.0, 2.0, |t| 1.0 - (t - 0.7).powi(2));
        assert!((at - 0.7).abs() < 1e-7, "{at}");
        assert!((max - 1.0).abs() < 1e-15, "{max}");
    }
}

//! What the regulation checks (`smc-theorem`, `multi-pass`, `discontinuous`,
//! `robot-loop`) share: the accumulator of a regulation run, how a run is judged, and the
//! scenarios and gains they start from.

use serde_json::{Value, json};

use nswrist_control::{MultiPassParams, SmcParams, Z2Star, check_single_pass};
use nswrist_geometry::{Euler, Geometry, Sig};
use nswrist_sim::{
    ControllerSpec, ConvergenceSpec, DisturbanceSpec, PlantKind, Pose, RunSummary, Scenario,
    Simulation, Step, StopReason,
};

use crate::check::{Figure, Plot, angles};
use crate::stats::{FirstFailure, Histogram, Repro, Stat, comment};
use crate::trial::{self, Stream};
use crate::{Config, accumulator};

/// The figure of the convergence-time histograms of the regulation checks.
pub const CONVERGENCE_FIGURE: Figure = Figure {
    file: "convergence-time.svg",
    title: "Time to converge (0.01 rad band)",
    x_label: "time to converge [s]",
    y_label: "trials",
};

impl RegulationAcc {
    /// The runs' times to converge as the `label` series of [`CONVERGENCE_FIGURE`].
    pub fn convergence_plot(&self, label: &'static str) -> Plot {
        Plot::Histogram {
            figure: CONVERGENCE_FIGURE,
            label,
            histogram: self.time_histogram.clone(),
        }
    }
}

/// Bins of the convergence-time histograms: 0–20 s in 0.5 s steps.
fn time_histogram() -> Histogram {
    Histogram::new(0.0, 20.0, 40)
}

accumulator! {
    /// What every regulation run leaves.
    pub struct RegulationAcc {
        /// Starts drawn.
        pub trials: u64,
        /// Starts outside the law's domain (not run).
        pub infeasible: u64,
        /// Runs that met the convergence criterion within the bounds.
        pub converged: u64,
        /// Runs that ended outside |α|, |β| ≤ c.
        pub left_workspace: u64,
        /// max |α| and max |β| over each run, rad.
        pub max_abs_alpha: Stat,
        /// See `max_abs_alpha`.
        pub max_abs_beta: Stat,
        /// Time to the 0.01 rad band, s.
        pub time_to_converge: Stat,
        /// Its histogram.
        pub time_histogram: Histogram = time_histogram(),
        /// The largest final |error| of the angles the criterion looks at, rad.
        pub final_error: Stat,
        /// ∫(|v1| + |v2|) dt, rad.
        pub effort: Stat,
        /// Sign changes of v2 per second.
        pub chattering: Stat,
        /// The first failing trial.
        pub first_failure: FirstFailure,
    }
}

impl RegulationAcc {
    /// One drawn start.
    pub fn one() -> Self {
        Self {
            trials: 1,
            ..Self::default()
        }
    }

    /// Runs that were attempted.
    pub fn ran(&self) -> u64 {
        self.trials - self.infeasible
    }

    /// At least one run was attempted, and every attempted run converged: the part of a
    /// regulation claim every section judges.
    pub fn all_converged(&self) -> bool {
        self.ran() > 0 && self.converged == self.ran()
    }

    /// The figures every regulation section reports.
    pub fn figures(&self) -> Value {
        json!({
            "ran": self.ran(),
            "infeasible": self.infeasible,
            "converged": self.converged,
            "converged_share": share(self.converged, self.ran()),
            "left_workspace": self.left_workspace,
            "max_abs_alpha": self.max_abs_alpha.to_json(),
            "max_abs_beta": self.max_abs_beta.to_json(),
            "time_to_converge": self.time_to_converge.to_json(),
            "time_to_converge_median": self.time_histogram.quantile(0.5),
            "time_to_converge_p95": self.time_histogram.quantile(0.95),
            "final_error": self.final_error.to_json(),
            "control_effort": self.effort.to_json(),
            "chattering": self.chattering.to_json(),
        })
    }
}

/// a / b, 0 when b = 0.
pub fn share(a: u64, b: u64) -> f64 {
    if b == 0 { 0.0 } else { a as f64 / b as f64 }
}

/// The highest angular frequency of a drawn disturbance, rad/s (the random signal's
/// largest bandwidth; a sine's frequency stays below 3 rad/s): |ḋ| ≤ bound × this.
pub const DISTURBANCE_MAX_FREQUENCY: f64 = 5.0;

/// A bounded disturbance below `bound` (rad/s on β̇): a sine or a band-limited random
/// signal, with random amplitude, frequency and phase; |ḋ| ≤ bound ×
/// [`DISTURBANCE_MAX_FREQUENCY`].
pub fn draw_disturbance(d: &mut Stream, bound: f64) -> DisturbanceSpec {
    let amplitude = trial::uniform(d, 0.0, bound);
    if trial::coin(d) {
        DisturbanceSpec::Sine {
            amplitude,
            frequency: trial::uniform(d, 0.2, 3.0),
            phase: trial::uniform(d, 0.0, std::f64::consts::TAU),
        }
    } else {
        DisturbanceSpec::Random {
            amplitude,
            bandwidth: trial::uniform(d, 0.5, DISTURBANCE_MAX_FREQUENCY),
            seed: trial::seed(d),
        }
    }
}

/// How a regulation run is judged: the errors must end within these bounds, rad.
#[derive(Clone, Copy, Debug)]
pub struct Criterion {
    /// Bound on the final |α error|.
    pub alpha: f64,
    /// Bound on the final |β error|, if judged.
    pub beta: Option<f64>,
    /// Bound on the final |γ error|.
    pub gamma: f64,
}

/// Whether the run's limbs stayed inside the actuator stroke (true on the chain plant).
pub fn stroke_ok(scenario: &Scenario, s: &RunSummary) -> bool {
    s.metrics.limb_length_range.is_none_or(|[lo, hi]| {
        let [smin, smax] = scenario.actuator.stroke;
        lo >= smin - 1e-9 && hi <= smax + 1e-9
    })
}

/// The run of `scenario`, or `None` with the refusal recorded in `acc` as trial `index`.
fn simulation(acc: &mut RegulationAcc, index: u64, scenario: &Scenario) -> Option<Simulation> {
    match Simulation::new(scenario, nswrist_sim::Record::Summary) {
        Ok(s) => Some(s),
        Err(e) => {
            let why = format!("start {} refused: {e}", angles(scenario.initial.euler));
            fail_with_scenario(&mut acc.first_failure, index, scenario, why, &[]);
            None
        }
    }
}

/// Run one scenario and fold its summary into `acc` under `criterion`; with
/// `residual_from`, also the max |β| after that time. `None` if the scenario was refused.
pub fn regulate(
    acc: &mut RegulationAcc,
    index: u64,
    scenario: &Scenario,
    criterion: Criterion,
    residual_from: Option<f64>,
) -> Option<(RunSummary, Option<f64>)> {
    let sim = simulation(acc, index, scenario)?;
    let (summary, residual) = match residual_from {
        None => (sim.run().0, None),
        Some(t0) => run_tracking_beta(sim, t0, scenario.sample_time),
    };
    fold_summary(acc, index, scenario, &summary, criterion);
    Some((summary, residual))
}

/// As [`regulate`] without a residual, calling `observe` with the row of every sample.
pub fn regulate_observed(
    acc: &mut RegulationAcc,
    index: u64,
    scenario: &Scenario,
    criterion: Criterion,
    mut observe: impl FnMut(&nswrist_sim::TraceRow),
) -> Option<RunSummary> {
    let mut sim = simulation(acc, index, scenario)?;
    loop {
        let step = sim.step();
        if let Some(row) = sim.last_row() {
            observe(row);
        }
        if step != Step::Advanced {
            break;
        }
    }
    let (summary, _) = sim.run();
    fold_summary(acc, index, scenario, &summary, criterion);
    Some(summary)
}

/// Run to the end while recording max |β| after `t0`.
fn run_tracking_beta(mut sim: Simulation, t0: f64, ts: f64) -> (RunSummary, Option<f64>) {
    let mut residual = 0.0f64;
    while sim.step() == Step::Advanced {
        if sim.sample_index() as f64 * ts >= t0 {
            residual = residual.max(sim.true_orientation().beta.abs());
        }
    }
    let (summary, _) = sim.run();
    (summary, Some(residual))
}

fn fold_summary(
    acc: &mut RegulationAcc,
    index: u64,
    scenario: &Scenario,
    s: &RunSummary,
    criterion: Criterion,
) {
    let m = &s.metrics;
    acc.max_abs_alpha.push(m.max_abs_alpha);
    acc.max_abs_beta.push(m.max_abs_beta);
    acc.effort.push(m.control_effort);
    acc.chattering.push(m.chattering);
    if let Some(t) = m.time_to_converge {
        acc.time_to_converge.push(t);
        acc.time_histogram.push(t);
    }
    let [ea, eb, eg] = s.final_state.error.map(f64::abs);
    let mut worst = ea.max(eg);
    let mut ok = ea <= criterion.alpha && eg <= criterion.gamma;
    if let Some(b) = criterion.beta {
        worst = worst.max(eb);
        ok &= eb <= b;
    }
    acc.final_error.push(worst);
    let c = scenario.effective_workspace_bound();
    let inside = s.stop_reason != StopReason::LeftWorkspace
        && m.max_abs_alpha <= c + nswrist_sim::WORKSPACE_TOLERANCE
        && m.max_abs_beta <= c + nswrist_sim::WORKSPACE_TOLERANCE;
    if !inside {
        acc.left_workspace += 1;
    }
    let failed_stop = matches!(
        s.stop_reason,
        StopReason::EstimatorFailed | StopReason::ControllerFailed | StopReason::NonFinite
    );
    if ok && inside && stroke_ok(scenario, s) && !failed_stop {
        acc.converged += 1;
    } else {
        let judged = format!(
            "the check requires: final |alpha|, |gamma| errors <= {}, {}{}; |alpha|, |beta| <= {} throughout; the limbs inside their stroke; no estimator, controller or non-finite stop",
            Sig(criterion.alpha),
            Sig(criterion.gamma),
            criterion
                .beta
                .map(|b| format!(", |beta| error <= {}", Sig(b)))
                .unwrap_or_default(),
            Sig(c)
        );
        fail_with_scenario(
            &mut acc.first_failure,
            index,
            scenario,
            failure_text(scenario, s),
            &[judged],
        );
    }
}

/// Why a regulation run failed, from its scenario and summary: the start, the stop and
/// the final figures (a rerun of the trial's scenario gives the same text).
pub fn failure_text(scenario: &Scenario, s: &RunSummary) -> String {
    let m = &s.metrics;
    format!(
        "start {}: {} at t = {} s, final error {}, max |alpha| {}, max |beta| {}",
        angles(scenario.initial.euler),
        s.stop_reason.as_str(),
        Sig(s.t_end),
        angles(s.final_state.error),
        Sig(m.max_abs_alpha),
        Sig(m.max_abs_beta)
    )
}

/// The scenario file that reruns trial `index`: `scenario` renamed `<its name>-trial-<index>`,
/// headed by comments saying why it failed, what the check requires (`notes`) and how to
/// run it. `None` if it cannot be written as TOML.
pub fn scenario_repro(
    index: u64,
    scenario: &Scenario,
    why: &str,
    notes: &[String],
) -> Option<Repro> {
    let mut named = scenario.clone();
    named.name = format!("{}-trial-{index}", scenario.name);
    let toml = named.to_toml_string().ok()?;
    let mut text = comment(&format!("{} trial {index}: {why}", scenario.name));
    for n in notes {
        text.push_str(&comment(n));
    }
    text.push_str(&format!(
        "# rerun it: save this file as {0}.toml, then `nswrist simulate --scenario {0}.toml`\n",
        named.name
    ));
    text.push_str(&toml);
    Some(Repro::Scenario(text))
}

/// Record that trial `index` failed, with the scenario that reruns it when it can be
/// written ([`scenario_repro`]).
pub fn fail_with_scenario(
    first: &mut FirstFailure,
    index: u64,
    scenario: &Scenario,
    why: String,
    notes: &[String],
) {
    match scenario_repro(index, scenario, &why, notes) {
        Some(r) => first.set_with(index, why, r),
        None => first.set(index, why),
    }
}

/// The geometry a validation runs on.
pub fn geometry_of(base: &Scenario) -> Geometry {
    base.geometry.clone().unwrap_or_default()
}

/// The sliding-mode gains of the base scenario (the paper's when it has none).
pub fn smc_params(base: &Scenario) -> SmcParams {
    match &base.controller {
        ControllerSpec::HierarchicalSmc(p) => *p,
        ControllerSpec::MultiPassSmc(p) => SmcParams {
            z2_star: SmcParams::default().z2_star,
            ..p.single_pass()
        },
        ControllerSpec::BoundaryLayerSmc(p) => p.without_boundary_layer(),
        ControllerSpec::ImplicitSmc(p) => *p,
        ControllerSpec::SuperTwistingSmc(p) => p.gains,
        _ => SmcParams::default(),
    }
}

/// The multi-pass law with the base gains, `auto` z2* and the default margin.
pub fn multi_pass_params(p: &SmcParams) -> MultiPassParams {
    MultiPassParams::from_single_pass(
        SmcParams {
            z2_star: Z2Star::Auto,
            ..*p
        },
        MultiPassParams::default().margin,
    )
}

/// The paper's |z2*| of the base scenario (0.2 unless it names a number).
pub(crate) fn paper_z2(p: &SmcParams) -> f64 {
    match p.z2_star {
        Z2Star::Value(z) => z.abs(),
        Z2Star::Auto => 0.2,
    }
}

/// The base scenario on the chain plant from `start` under `controller`, named after
/// the check (`check`), with no workspace stop.
pub fn regulation_scenario(
    cfg: &Config,
    check: &str,
    start: [f64; 3],
    controller: ControllerSpec,
) -> Scenario {
    let mut s = cfg.base.clone();
    s.name = check.into();
    s.plant = PlantKind::Chain;
    s.initial = Pose { euler: start };
    s.controller = controller;
    s.workspace_bound = None;
    s
}

/// [`regulation_scenario`] under a sliding-mode `controller` with the convergence test of
/// the gains `p` ([`smc_convergence`]): the scenario and its criterion.
pub fn smc_scenario(
    cfg: &Config,
    check: &str,
    start: [f64; 3],
    controller: ControllerSpec,
    p: &SmcParams,
) -> (Scenario, Criterion) {
    let mut s = regulation_scenario(cfg, check, start, controller);
    let (convergence, criterion) = smc_convergence(p);
    s.convergence = convergence;
    (s, criterion)
}

/// [`smc_scenario`] under the paper's law (eq. 24) with the gains `p` and z2* = `z2`.
pub fn paper_law_scenario(
    cfg: &Config,
    check: &str,
    start: [f64; 3],
    p: &SmcParams,
    z2: f64,
) -> (Scenario, Criterion) {
    let law = ControllerSpec::HierarchicalSmc(SmcParams {
        z2_star: Z2Star::Value(z2),
        ..*p
    });
    smc_scenario(cfg, check, start, law, p)
}

/// The smallest convergence band of the sliding-mode laws, rad (the band is
/// max(this, 2ε)).
pub const SMC_BAND_FLOOR: f64 = 2e-3;

/// The convergence test of the sliding-mode laws and its criterion:
/// final |errors| ≤ max([`SMC_BAND_FLOOR`], 2ε).
pub fn smc_convergence(p: &SmcParams) -> (ConvergenceSpec, Criterion) {
    let tolerance = (2.0 * p.epsilon).max(SMC_BAND_FLOOR);
    (
        ConvergenceSpec {
            tolerance,
            hold: 0.5,
            stop: true,
            steady_window: None,
        },
        Criterion {
            alpha: tolerance,
            beta: Some(tolerance),
            gamma: tolerance,
        },
    )
}

/// The sign of ±|z2*| that satisfies eq. 24 from `start`, if any.
pub fn paper_z2_for(p: &SmcParams, goal: &Euler, start: &Euler) -> Option<f64> {
    let c = p.c;
    let z = paper_z2(p);
    [z, -z]
        .into_iter()
        .find(|&s| check_single_pass(c, s, goal, start).is_ok())
}

/// The most starts a trial draws before it gives up as infeasible.
pub const MAX_START_DRAWS: usize = 256;

/// A start drawn by [`draw_start`] (|γ| ≤ 0.5) until the paper's law is feasible from it
/// (eq. 24), with that z2*; `None` after [`MAX_START_DRAWS`] draws.
pub fn draw_paper_start(d: &mut Stream, p: &SmcParams, goal: &Euler) -> Option<([f64; 3], f64)> {
    (0..MAX_START_DRAWS).find_map(|_| {
        let start = draw_start(d, p.c.value(), 0.5);
        paper_z2_for(p, goal, &Euler::from_array(start)).map(|z| (start, z))
    })
}

/// A start with |α|, |β| ≤ 0.95c and |γ| ≤ `gamma`.
pub fn draw_start(d: &mut Stream, c: f64, gamma: f64) -> [f64; 3] {
    [
        trial::symmetric(d, 0.95 * c),
        trial::symmetric(d, 0.95 * c),
        trial::symmetric(d, gamma),
    ]
}

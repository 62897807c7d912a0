//! `sampling`: every regulation law at Ts = 4, 2, 1, 0.5 and 0.25 ms, on the paper's start,
//! goal and disturbance and on random starts and disturbances within the bound. It
//! measures what chattering costs and what accuracy it buys: the steady error, the last
//! stage's sliding variable, the total variation and the sign changes of v1 and v2 per
//! second, the time to converge and the effort, each with its order in Ts (the slope of a
//! log–log fit). It judges the claims of the two chattering-free laws, `implicit-smc` and
//! `super-twisting-smc`.
//!
//! # Setup
//! Every run lasts [`DURATION`] on the chain plant (the exact hold); its steady figures are
//! the summary's `steady` over the last quarter ([`STEADY_FRACTION`]). ε follows the
//! sample period, ε = [`EPSILON_RATE`]·Ts (1e-4 rad at 1 ms): γ ends at about ε, so a
//! fixed ε would put a floor under every law's steady error and hide its order in Ts;
//! at a tenth of the explicit law's chattering k·Ts it masks neither law's accuracy.
//! Trial 0 is the paper's case (the base scenario's start, goal, disturbance and z2*);
//! the others draw a start with |α|, |β| ≤ 0.95c, |γ| ≤ 0.5 and a disturbance below
//! 0.8·min(k3, k4) as `smc-theorem` does, with z2* = auto. The super-twisting gains are
//! chosen from the bounds of the disturbances drawn: |d| ≤ 0.8·min(k3, k4) and
//! |ḋ| ≤ that × [`DISTURBANCE_MAX_FREQUENCY`] (the paper's 0.2 and 0.2 in trial 0).
//! A single-pass law refused at the start (no z2* satisfies eq. 24) and a σ-process start
//! outside its domain are counted as infeasible, not run.

use serde_json::{Value, json};

use nswrist_control::{
    BoundaryLayerParams, ControlError, DiscontinuousParams, SmcParams, SuperTwistingParams,
    TwistingGains, Z2Star,
};
use nswrist_geometry::{Euler, Sig};
use nswrist_model::{ChainGoal, ChainState};
use nswrist_sim::{
    ControllerSpec, ConvergenceSpec, DisturbanceSpec, Record, RunSummary, Scenario, SimError,
    Simulation, SteadyFigures, StopReason,
};

use super::discontinuous::{DISCONTINUOUS_MAX_BETA, sigma_transient_peak};
use super::regulation::{
    DISTURBANCE_MAX_FREQUENCY, draw_disturbance, draw_start, fail_with_scenario,
    multi_pass_params, regulation_scenario, smc_params,
};
use super::smc_theorem::DISTURBANCE_SHARE;
use crate::check::{AtLeast, AtMost, Band, Check, Figure, Plot, power_line};
use crate::stats::{FirstFailure, Stat};
use crate::trial::Stream;
use crate::{Config, Sabotage, Section, Table, accumulator};

/// The sample periods, s, longest first.
pub const PERIODS: [f64; 5] = [4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4];
/// The index of Ts = 1 ms in [`PERIODS`], where the variation claims are judged.
const ONE_MS: usize = 2;
/// The length of every run, s: with the paper's z2* = 0.2 and ε = 0.1·Ts, S2 is long at
/// the shortest period (ln(|e3(0)|/ε)/(k1·z2*²) = 10 s at 0.25 ms); that run enters the
/// 0.01 rad band at 12.8 s (measured), well before the steady window at 22.5 s.
pub const DURATION: f64 = 30.0;
/// The steady window is the last quarter of the run.
pub const STEADY_FRACTION: f64 = 0.25;
/// ε = this × Ts, rad/s.
pub const EPSILON_RATE: f64 = 0.1;
/// A run has converged when its steady error (max |q − goal| over the window) is below
/// this, rad: the paper's convergence band.
pub const CONVERGED_BAND: f64 = 0.01;
/// The super-twisting law's design bound on |d| when the base scenario's disturbance has
/// none (a bound must be positive): this share of min(k3, k4).
pub const TWIST_FLOOR_SHARE: f64 = 0.05;

/// `implicit-smc`: the order in Ts of its steady error, paper's case and the random
/// trials' geometric mean.
pub const IMPLICIT_ORDER: AtLeast = AtLeast(0.9);
/// `implicit-smc`: the total variation of v2 per second at Ts = 1 ms, paper's case,
/// rad/s² (the explicit law: about 1,730 there).
pub const IMPLICIT_VARIATION: AtMost = AtMost(1.0);
/// `super-twisting-smc`: the order in Ts of the last stage's sliding variable
/// max |e2| = max |sin β − sin β_d|, paper's case and the random trials' geometric mean.
pub const TWIST_ORDER: AtLeast = AtLeast(1.8);
/// `super-twisting-smc`: its total variation of v2 per second over the explicit law's at
/// Ts = 1 ms, every trial.
pub const TWIST_VARIATION_SHARE: AtMost = AtMost(1.0 / 20.0);
/// `super-twisting-smc`: after reaching (the steady window), |v2(k+1) − v2(k)| ≤ C·κ·Ts,
/// κ its S3–S4 integral gain: a continuous v2 (a step of order Ts), with C this.
pub const TWIST_STEP: AtMost = AtMost(8.0);

/// The laws compared, in table order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Law {
    /// The σ-process (eqs. 19–20).
    Discontinuous,
    /// The Theorem's sign law.
    Hierarchical,
    /// Sweeps of the sign law.
    MultiPass,
    /// sat(s/φ) (Remark 2).
    BoundaryLayer,
    /// The implicit discretization of sign(s).
    Implicit,
    /// The super-twisting algorithm.
    SuperTwisting,
}

/// Every law, in table order.
pub const LAWS: [Law; 6] = [
    Law::Discontinuous,
    Law::Hierarchical,
    Law::MultiPass,
    Law::BoundaryLayer,
    Law::Implicit,
    Law::SuperTwisting,
];

const HIERARCHICAL: usize = 1;
const IMPLICIT: usize = 4;
const TWIST: usize = 5;

impl Law {
    /// The controller kind.
    pub fn name(self) -> &'static str {
        use nswrist_control::names;
        match self {
            Self::Discontinuous => names::DISCONTINUOUS,
            Self::Hierarchical => names::HIERARCHICAL_SMC,
            Self::MultiPass => names::MULTI_PASS_SMC,
            Self::BoundaryLayer => names::BOUNDARY_LAYER_SMC,
            Self::Implicit => names::IMPLICIT_SMC,
            Self::SuperTwisting => names::SUPER_TWISTING_SMC,
        }
    }
}

/// The figure of the steady error.
pub const ERROR_FIGURE: Figure = Figure {
    file: "sampling-error.svg",
    title: "Steady error against the sample period (random starts)",
    x_label: "sample period Ts [s]",
    y_label: "max |q - goal| over the last quarter [rad]",
};

/// The figure of the last stage's sliding variable.
pub const SLIDING_FIGURE: Figure = Figure {
    file: "sampling-sliding.svg",
    title: "Last stage's sliding variable against the sample period (random starts)",
    x_label: "sample period Ts [s]",
    y_label: "max |sin beta - sin beta_d| over the last quarter",
};

/// The figure of the total variation of v2.
pub const VARIATION_FIGURE: Figure = Figure {
    file: "sampling-variation.svg",
    title: "Total variation of v2 per second against the sample period (random starts)",
    x_label: "sample period Ts [s]",
    y_label: "total variation of v2 per second [rad/s^2]",
};

/// The check.
#[derive(Clone, Copy, Debug)]
pub struct Sampling;

accumulator! {
    /// The runs of one law at one sample period.
    pub struct Cell {
        /// Runs made.
        pub ran: u64,
        /// Starts outside the law's domain (not run).
        pub infeasible: u64,
        /// Runs whose steady error ended below [`CONVERGED_BAND`] within the bounds.
        pub converged: u64,
        /// Runs that passed |α|, |β| ≤ c.
        pub left_workspace: u64,
        /// max |q − goal| over the steady window, rad.
        pub steady_error: Stat,
        /// max |sin β − sin β_d| over the steady window.
        pub steady_e2: Stat,
        /// Total variation of v1 per second, rad/s².
        pub variation_v1: Stat,
        /// Total variation of v2 per second, rad/s².
        pub variation_v2: Stat,
        /// Sign changes of v1 per second.
        pub sign_changes_v1: Stat,
        /// Sign changes of v2 per second.
        pub sign_changes_v2: Stat,
        /// The largest sample-to-sample step of v2 in the window, rad/s.
        pub max_step_v2: Stat,
        /// Time to the 0.01 rad band, s.
        pub time_to_converge: Stat,
        /// ∫(|v1| + |v2|) dt, rad.
        pub effort: Stat,
        /// ln of each figure above, in `Metric::ALL` order (a zero is non-finite): the
        /// geometric means that the orders and the figures use.
        pub logs: [Stat; 8],
    }
}

accumulator! {
    /// Every cell of the paper's case and of the random trials, and the claims.
    pub struct SamplingAcc {
        /// Random trials run (trial 0, the paper's case, apart).
        pub trials: u64,
        /// The paper's case, by law and period.
        pub paper: [[Cell; 5]; 6],
        /// The random trials, by law and period.
        pub random: [[Cell; 5]; 6],
        /// (trial, period) pairs where both converged and `implicit-smc`'s steady error
        /// exceeded `hierarchical-smc`'s.
        pub implicit_worse: u64,
        /// (trial, period) pairs where `hierarchical-smc` converged and `implicit-smc`
        /// did not.
        pub implicit_lost: u64,
        /// `super-twisting-smc`'s largest step of v2 in the window over κ·Ts, per run.
        pub twist_step: Stat,
        /// `super-twisting-smc`'s total variation of v2 over `hierarchical-smc`'s at
        /// 1 ms, per trial.
        pub twist_share: Stat,
        /// Runs of the two judged laws that failed: not converged, outside the
        /// workspace, refused, or refused where `hierarchical-smc` was not.
        pub judged_failures: u64,
        /// The first failing trial.
        pub first_failure: FirstFailure,
    }
}

/// What one trial runs every law on.
#[derive(Clone, Debug)]
struct Case {
    start: [f64; 3],
    disturbance: DisturbanceSpec,
    z2_star: Z2Star,
    /// The super-twisting design bounds: |d| (rad/s) and |ḋ| (rad/s²).
    d_bound: f64,
    d_rate_bound: f64,
}

/// The bounds of |d| and |ḋ| of a disturbance.
pub(crate) fn bounds_of(d: &DisturbanceSpec) -> (f64, f64) {
    match *d {
        DisturbanceSpec::None => (0.0, 0.0),
        DisturbanceSpec::Sine {
            amplitude,
            frequency,
            ..
        } => (amplitude.abs(), (amplitude * frequency).abs()),
        DisturbanceSpec::Constant { value } => (value.abs(), 0.0),
        DisturbanceSpec::Random {
            amplitude,
            bandwidth,
            ..
        } => (amplitude.abs(), (amplitude * bandwidth).abs()),
    }
}

impl Case {
    /// The base scenario's start, disturbance and z2*.
    fn paper(cfg: &Config, p: &SmcParams) -> Self {
        let (d, rate) = bounds_of(&cfg.base.disturbance);
        let floor = TWIST_FLOOR_SHARE * p.k3.min(p.k4);
        Self {
            start: cfg.base.initial.euler,
            disturbance: cfg.base.disturbance.clone(),
            z2_star: p.z2_star,
            d_bound: d.max(floor),
            d_rate_bound: rate,
        }
    }

    /// A random start and disturbance, z2* = auto.
    fn random(p: &SmcParams, d: &mut Stream) -> Self {
        let start = draw_start(d, p.c.value(), 0.5);
        let bound = DISTURBANCE_SHARE * p.k3.min(p.k4);
        Self {
            start,
            disturbance: draw_disturbance(d, bound),
            z2_star: Z2Star::Auto,
            d_bound: bound,
            d_rate_bound: bound * DISTURBANCE_MAX_FREQUENCY,
        }
    }
}

/// What one run left.
#[derive(Clone, Debug)]
enum Outcome {
    /// Outside the law's domain.
    Infeasible,
    /// Refused for another reason (a failure).
    Refused(String),
    /// Run.
    Ran(Box<Run>),
}

#[derive(Clone, Debug)]
struct Run {
    scenario: Scenario,
    summary: RunSummary,
    steady: SteadyFigures,
    converged: bool,
    inside: bool,
}

impl Outcome {
    fn run(&self) -> Option<&Run> {
        match self {
            Self::Ran(r) => Some(r),
            _ => None,
        }
    }

    fn converged(&self) -> bool {
        self.run().is_some_and(|r| r.converged)
    }
}

/// The controller of `law` for `case` at sample period `ts`, with the base gains `p`.
fn controller(law: Law, case: &Case, p: &SmcParams, ts: f64) -> ControllerSpec {
    let gains = SmcParams {
        z2_star: case.z2_star,
        epsilon: EPSILON_RATE * ts,
        ..*p
    };
    match law {
        Law::Discontinuous => ControllerSpec::Discontinuous(DiscontinuousParams::default()),
        Law::Hierarchical => ControllerSpec::HierarchicalSmc(gains),
        Law::MultiPass => ControllerSpec::MultiPassSmc(multi_pass_params(&gains)),
        Law::BoundaryLayer => ControllerSpec::BoundaryLayerSmc(
            gains.with_boundary_layer(BoundaryLayerParams::default().phi),
        ),
        Law::Implicit => ControllerSpec::ImplicitSmc(gains),
        Law::SuperTwisting => ControllerSpec::SuperTwistingSmc(SuperTwistingParams {
            gains,
            disturbance_bound: case.d_bound,
            disturbance_rate_bound: case.d_rate_bound,
        }),
    }
}

/// The σ-process's domain: its nominal transient keeps |β| < 1.2 rad (as the
/// `discontinuous` check).
pub(crate) fn sigma_feasible(cfg: &Config, start: [f64; 3]) -> bool {
    let goal = cfg.base.goal.to_euler();
    ChainGoal::new(&goal)
        .ok()
        .and_then(|g| {
            let e = g.error(&ChainState::from_euler(&Euler::from_array(start)).ok()?);
            Some(sigma_transient_peak(
                &DiscontinuousParams::default(),
                g.chain().z2,
                &e,
            ))
        })
        .is_some_and(|peak| peak < DISCONTINUOUS_MAX_BETA.sin())
}

/// Run `law` on `case` at `ts`.
fn run_one(cfg: &Config, case: &Case, law: Law, p: &SmcParams, ts: f64) -> Outcome {
    if law == Law::Discontinuous && !sigma_feasible(cfg, case.start) {
        return Outcome::Infeasible;
    }
    let mut s = regulation_scenario(cfg, Sampling::NAME, case.start, controller(law, case, p, ts));
    s.sample_time = ts;
    s.duration = DURATION;
    s.integrator = None;
    s.disturbance = case.disturbance.clone();
    s.convergence = ConvergenceSpec {
        tolerance: CONVERGED_BAND,
        hold: 0.0,
        stop: false,
        steady_window: Some(STEADY_FRACTION * DURATION),
    };
    if law == Law::Discontinuous {
        s.workspace_bound = Some(nswrist_sim::DEFAULT_WORKSPACE_BOUND);
    }
    let sim = match Simulation::new(&s, Record::Summary) {
        Ok(sim) => sim,
        Err(SimError::Control(
            ControlError::NoSinglePass { .. } | ControlError::Infeasible { .. },
        )) => return Outcome::Infeasible,
        Err(e) => return Outcome::Refused(e.to_string()),
    };
    let (summary, _) = sim.run();
    let c = s.effective_workspace_bound() + nswrist_sim::WORKSPACE_TOLERANCE;
    let m = &summary.metrics;
    let inside = summary.stop_reason != StopReason::LeftWorkspace
        && m.max_abs_alpha <= c
        && m.max_abs_beta <= c;
    let steady = m.steady.unwrap_or_default();
    let converged = summary.stop_reason == StopReason::DurationReached
        && inside
        && steady.max_error < CONVERGED_BAND;
    Outcome::Ran(Box::new(Run {
        scenario: s,
        steady,
        converged,
        inside,
        summary,
    }))
}

impl Cell {
    fn push(&mut self, o: &Outcome) {
        match o {
            Outcome::Infeasible => self.infeasible += 1,
            // A refusal is a failed run of the law (counted, not measured).
            Outcome::Refused(_) => self.ran += 1,
            Outcome::Ran(r) => {
                self.ran += 1;
                self.converged += u64::from(r.converged);
                self.left_workspace += u64::from(!r.inside);
                let f = &r.steady;
                self.steady_error.push(f.max_error);
                self.steady_e2.push(f.max_abs_e2);
                self.variation_v1.push(f.variation_v1);
                self.variation_v2.push(f.variation_v2);
                self.sign_changes_v1.push(f.sign_changes_v1);
                self.sign_changes_v2.push(f.sign_changes_v2);
                self.max_step_v2.push(f.max_step_v2);
                if let Some(t) = r.summary.metrics.time_to_converge {
                    self.time_to_converge.push(t);
                }
                self.effort.push(r.summary.metrics.control_effort);
                let values = [
                    f.max_error,
                    f.max_abs_e2,
                    f.variation_v1,
                    f.variation_v2,
                    f.sign_changes_v1,
                    f.sign_changes_v2,
                    r.summary.metrics.time_to_converge.unwrap_or(f64::NAN),
                    r.summary.metrics.control_effort,
                ];
                for (log, x) in self.logs.iter_mut().zip(values) {
                    log.push(x.ln());
                }
            }
        }
    }
}

/// Why a run of a judged law failed, if it did.
fn failure_of(o: &Outcome, hierarchical: &Outcome) -> Option<String> {
    match o {
        Outcome::Infeasible if hierarchical.run().is_some() => {
            Some("refused as infeasible where hierarchical-smc ran".into())
        }
        Outcome::Infeasible => None,
        Outcome::Refused(e) => Some(format!("refused: {e}")),
        Outcome::Ran(r) if !r.converged => Some(format!(
            "did not converge: {} at t = {} s, steady error {}, max |alpha| {}, max |beta| {}",
            r.summary.stop_reason.as_str(),
            Sig(r.summary.t_end),
            Sig(r.steady.max_error),
            Sig(r.summary.metrics.max_abs_alpha),
            Sig(r.summary.metrics.max_abs_beta)
        )),
        Outcome::Ran(_) => None,
    }
}

/// Record a failure of trial `index` at the `j`-th period, with the run's scenario when
/// there is one.
fn fail(first: &mut FirstFailure, index: u64, o: &Outcome, why: String, notes: &[String]) {
    match o.run() {
        Some(r) => fail_with_scenario(first, index, &r.scenario, why, notes),
        None => first.set(index, why),
    }
}

impl Check for Sampling {
    type Acc = SamplingAcc;
    const NAME: &'static str = "sampling";

    /// The paper's case and one random trial per 50 samples: at least 4, or 1 in quick
    /// mode (each trial is 30 runs of 30 s, up to 120 000 samples each).
    fn trials(&self, cfg: &Config) -> u64 {
        1 + (cfg.samples / 50).max(if cfg.quick { 1 } else { 4 })
    }

    fn trial(&self, cfg: &Config, index: u64, d: &mut Stream) -> SamplingAcc {
        let p = smc_params(&cfg.base);
        let case = if index == 0 {
            Case::paper(cfg, &p)
        } else {
            Case::random(&p, d)
        };
        let mut acc = SamplingAcc {
            trials: u64::from(index > 0),
            ..SamplingAcc::default()
        };
        let outcomes: Vec<[Outcome; 5]> = LAWS
            .iter()
            .map(|&law| {
                let law = if law == Law::SuperTwisting && cfg.sabotaged(Sabotage::TwistIsSign) {
                    Law::Hierarchical
                } else {
                    law
                };
                PERIODS.map(|ts| run_one(cfg, &case, law, &p, ts))
            })
            .collect();
        let cells = if index == 0 {
            &mut acc.paper
        } else {
            &mut acc.random
        };
        for (l, row) in outcomes.iter().enumerate() {
            for (j, o) in row.iter().enumerate() {
                cells[l][j].push(o);
            }
        }
        let notes = [format!(
            "the check requires: implicit-smc and super-twisting-smc converge (steady error over \
            the last quarter below {CONVERGED_BAND} rad) inside |alpha|, |beta| <= c wherever \
            hierarchical-smc can start; implicit-smc's steady error <= hierarchical-smc's; \
            super-twisting-smc's v2 steps <= {TWIST_STEP} kappa Ts after reaching and its \
            variation <= {} of hierarchical-smc's at 1 ms",
            Sig(TWIST_VARIATION_SHARE.0)
        )];
        let (h, im, st) = (&outcomes[HIERARCHICAL], &outcomes[IMPLICIT], &outcomes[TWIST]);
        for (j, &ts) in PERIODS.iter().enumerate() {
            let at = format!("Ts = {} s", Sig(ts));
            for (name, o) in [("implicit-smc", &im[j]), ("super-twisting-smc", &st[j])] {
                if let Some(why) = failure_of(o, &h[j]) {
                    acc.judged_failures += 1;
                    let why = format!("{name} at {at}: {why}");
                    fail(&mut acc.first_failure, index, o, why, &notes);
                }
            }
            if h[j].converged() && !im[j].converged() {
                acc.implicit_lost += 1;
            }
            if let (Some(a), Some(b)) = (im[j].run(), h[j].run()) {
                if a.converged && b.converged && a.steady.max_error > b.steady.max_error {
                    acc.implicit_worse += 1;
                    let why = format!(
                        "implicit-smc at {at}: steady error {} above hierarchical-smc's {}",
                        Sig(a.steady.max_error),
                        Sig(b.steady.max_error)
                    );
                    fail(&mut acc.first_failure, index, &im[j], why, &notes);
                }
            }
            if let Some(r) = st[j].run().filter(|r| r.converged) {
                let kappa = twist_kappa(&r.scenario);
                let ratio = r.steady.max_step_v2 / (kappa * ts);
                acc.twist_step.push(ratio);
                if !TWIST_STEP.admits(ratio) {
                    let why = format!(
                        "super-twisting-smc at {at}: v2 steps by {} = {} kappa Ts after reaching",
                        Sig(r.steady.max_step_v2),
                        Sig(ratio)
                    );
                    fail(&mut acc.first_failure, index, &st[j], why, &notes);
                }
            }
            if j == ONE_MS {
                if let (Some(a), Some(b)) = (st[j].run(), h[j].run()) {
                    let share = a.steady.variation_v2 / b.steady.variation_v2;
                    acc.twist_share.push(share);
                    if !TWIST_VARIATION_SHARE.admits(share) {
                        let why = format!(
                            "super-twisting-smc at {at}: variation of v2 {} per s, {} of \
                            hierarchical-smc's",
                            Sig(a.steady.variation_v2),
                            Sig(share)
                        );
                        fail(&mut acc.first_failure, index, &st[j], why, &notes);
                    }
                }
            }
        }
        acc
    }

    fn judge(&self, a: &SamplingAcc) -> Section {
        let orders = |cells: &[[Cell; 5]; 6], l: usize, f: Metric| order(&column(cells, l, f));
        let paper_error = column(&a.paper, IMPLICIT, Metric::SteadyError);
        let paper_hier = column(&a.paper, HIERARCHICAL, Metric::SteadyError);
        let paper_no_worse = paper_error
            .iter()
            .zip(&paper_hier)
            .all(|(i, h)| i.is_finite() && *i <= *h);
        let implicit_orders = [
            orders(&a.paper, IMPLICIT, Metric::SteadyError),
            orders(&a.random, IMPLICIT, Metric::SteadyError),
        ];
        let twist_orders = [
            orders(&a.paper, TWIST, Metric::SteadyE2),
            orders(&a.random, TWIST, Metric::SteadyE2),
        ];
        let implicit_variation = a.paper[IMPLICIT][ONE_MS].variation_v2.max;
        let paper_share = a.paper[TWIST][ONE_MS].variation_v2.max
            / a.paper[HIERARCHICAL][ONE_MS].variation_v2.max;
        let passed = a.judged_failures == 0
            && a.implicit_worse == 0
            && a.implicit_lost == 0
            && paper_no_worse
            && implicit_orders.iter().all(|&o| IMPLICIT_ORDER.admits(o))
            && IMPLICIT_VARIATION.admits(implicit_variation)
            && twist_orders.iter().all(|&o| TWIST_ORDER.admits(o))
            && a.twist_step.count > 0
            && TWIST_STEP.admits_all(&a.twist_step)
            && TWIST_VARIATION_SHARE.admits_all(&a.twist_share)
            && TWIST_VARIATION_SHARE.admits(paper_share);
        let figures = json!({
            "random_trials": a.trials,
            "periods": PERIODS,
            "epsilon_rate": EPSILON_RATE,
            "duration": DURATION,
            "implicit": {
                "steady_error_order_paper": finite(implicit_orders[0]),
                "steady_error_order_random": finite(implicit_orders[1]),
                "variation_v2_1ms_paper": finite(implicit_variation),
                "worse_than_hierarchical": a.implicit_worse,
                "lost_where_hierarchical_converged": a.implicit_lost,
            },
            "super_twisting": {
                "e2_order_paper": finite(twist_orders[0]),
                "e2_order_random": finite(twist_orders[1]),
                "max_step_over_kappa_ts": a.twist_step.to_json(),
                "variation_share_1ms_paper": finite(paper_share),
                "variation_share_1ms": a.twist_share.to_json(),
            },
            "judged_failures": a.judged_failures,
        });
        let judged_runs = 2 * PERIODS.len() as u64 * (a.trials + 1);
        Section {
            name: Self::NAME,
            passed,
            judged: true,
            trials: a.trials + 1,
            figures,
            thresholds: vec![
                format!(
                    "every law at Ts = 4, 2, 1, 0.5, 0.25 ms for {DURATION} s on the chain plant; \
                    epsilon = {EPSILON_RATE} Ts; steady figures over the last quarter; trial 0 \
                    the paper's case, the others random starts |alpha|, |beta| <= 0.95c, |gamma| \
                    <= 0.5 with z2* = auto and disturbances below {DISTURBANCE_SHARE} min(k3, \
                    k4), |d'| below that x {DISTURBANCE_MAX_FREQUENCY} /s (the super-twisting \
                    design bounds)"
                ),
                format!(
                    "implicit-smc: steady error no worse than hierarchical-smc's at every Ts \
                    (every trial); its order in Ts >= {IMPLICIT_ORDER} (paper's case and the \
                    random trials' geometric mean); variation of v2 <= {IMPLICIT_VARIATION} \
                    rad/s^2 at 1 ms (paper's case); converges wherever hierarchical-smc converges"
                ),
                format!(
                    "super-twisting-smc: after reaching, |v2(k+1) - v2(k)| <= {TWIST_STEP} kappa \
                    Ts; order of max |e2| in Ts >= {TWIST_ORDER} (paper's case and the random \
                    trials' geometric mean); variation of v2 <= {} of hierarchical-smc's at 1 ms \
                    (every trial)",
                    Sig(TWIST_VARIATION_SHARE.0)
                ),
                format!(
                    "both: 0 failures (steady error below {CONVERGED_BAND} rad, |alpha|, |beta| <= \
                    c); {}",
                    power_line(judged_runs, "runs")
                ),
            ],
            tables: tables(a),
            ..Section::failure(&a.first_failure)
        }
    }

    fn plots(&self, a: &SamplingAcc) -> Vec<Plot> {
        let mut out = Vec::new();
        for (figure, f) in [
            (ERROR_FIGURE, Metric::SteadyError),
            (SLIDING_FIGURE, Metric::SteadyE2),
            (VARIATION_FIGURE, Metric::VariationV2),
        ] {
            // Every law in every figure, so that a law keeps its colour.
            for (l, law) in LAWS.iter().enumerate() {
                let points: Vec<Band> = PERIODS
                    .iter()
                    .enumerate()
                    .filter_map(|(j, &ts)| {
                        let s = f.of(&a.random[l][j]);
                        let mid = geometric_mean(&a.random[l][j], f);
                        (s.count > 0 && mid.is_finite()).then_some(Band {
                            x: ts,
                            mid,
                            min: s.min,
                            max: s.max,
                        })
                    })
                    .collect();
                if points.is_empty() {
                    continue;
                }
                let measured = order(&column(&a.random, l, f));
                out.push(Plot::LogLog {
                    figure,
                    label: law.name(),
                    points,
                    reference_order: if measured.is_finite() {
                        (measured * 2.0).round() / 2.0
                    } else {
                        0.0
                    },
                });
            }
        }
        out
    }
}

/// The S3–S4 integral gain κ of a super-twisting scenario.
fn twist_kappa(s: &Scenario) -> f64 {
    match &s.controller {
        ControllerSpec::SuperTwistingSmc(p) => {
            TwistingGains::new(
                p.gains.k4,
                p.gains.c.value(),
                p.disturbance_bound,
                p.disturbance_rate_bound,
            )
            .kappa
        }
        _ => f64::NAN,
    }
}

/// The figures of a cell that the tables and orders show.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Metric {
    SteadyError,
    SteadyE2,
    VariationV1,
    VariationV2,
    SignChangesV1,
    SignChangesV2,
    TimeToConverge,
    Effort,
}

impl Metric {
    const ALL: [Self; 8] = [
        Self::SteadyError,
        Self::SteadyE2,
        Self::VariationV1,
        Self::VariationV2,
        Self::SignChangesV1,
        Self::SignChangesV2,
        Self::TimeToConverge,
        Self::Effort,
    ];

    fn of(self, c: &Cell) -> &Stat {
        match self {
            Self::SteadyError => &c.steady_error,
            Self::SteadyE2 => &c.steady_e2,
            Self::VariationV1 => &c.variation_v1,
            Self::VariationV2 => &c.variation_v2,
            Self::SignChangesV1 => &c.sign_changes_v1,
            Self::SignChangesV2 => &c.sign_changes_v2,
            Self::TimeToConverge => &c.time_to_converge,
            Self::Effort => &c.effort,
        }
    }

    fn index(self) -> usize {
        self as usize
    }

    fn head(self) -> &'static str {
        match self {
            Self::SteadyError => "steady max |q - goal| [rad]",
            Self::SteadyE2 => "steady max |e2|",
            Self::VariationV1 => "variation of v1 [rad/s per s]",
            Self::VariationV2 => "variation of v2 [rad/s per s]",
            Self::SignChangesV1 => "sign changes of v1 per s",
            Self::SignChangesV2 => "sign changes of v2 per s",
            Self::TimeToConverge => "time to converge [s]",
            Self::Effort => "effort [rad]",
        }
    }
}

/// The geometric mean of figure `f` of law `l` at each period: NaN where nothing was
/// measured or a value was zero (no order can be fitted through it).
fn column(cells: &[[Cell; 5]; 6], l: usize, f: Metric) -> [f64; 5] {
    std::array::from_fn(|j| geometric_mean(&cells[l][j], f))
}

/// exp(mean ln) of figure `f` over a cell's runs (NaN if none, or if one was zero).
fn geometric_mean(c: &Cell, f: Metric) -> f64 {
    let log = &c.logs[f.index()];
    if log.non_finite > 0 || log.count == 0 {
        f64::NAN
    } else {
        log.mean().exp()
    }
}

/// The least-squares slope of ln y against ln Ts over the periods where y is finite and
/// positive (NaN with fewer than two).
fn order(y: &[f64; 5]) -> f64 {
    let pts: Vec<(f64, f64)> = PERIODS
        .iter()
        .zip(y)
        .filter(|(_, v)| v.is_finite() && **v > 0.0)
        .map(|(t, v)| (t.ln(), v.ln()))
        .collect();
    if pts.len() < 2 {
        return f64::NAN;
    }
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    sxy / sxx
}

/// `x` as JSON, null when not finite.
fn finite(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

/// Three significant digits, `-` when not finite.
fn cell_text(x: f64) -> String {
    if !x.is_finite() {
        "-".into()
    } else if x == 0.0 {
        "0".into()
    } else if (1e-2..1e4).contains(&x.abs()) {
        let digits = (2 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.2e}")
    }
}

/// The section's tables: the paper's case and the random means by law and period, and
/// the orders.
fn tables(a: &SamplingAcc) -> Vec<Table> {
    let mut columns = vec!["law".to_string(), "Ts [ms]".to_string()];
    columns.extend(Metric::ALL.iter().map(|f| f.head().to_string()));
    let by_period = |cells: &[[Cell; 5]; 6], title: String| {
        let mut rows = Vec::new();
        for (l, law) in LAWS.iter().enumerate() {
            for (j, ts) in PERIODS.iter().enumerate() {
                let c = &cells[l][j];
                let mut row = vec![law.name().to_string(), cell_text(ts * 1e3)];
                if c.ran == 0 {
                    row.extend(Metric::ALL.iter().map(|_| "infeasible".to_string()));
                } else {
                    row.extend(Metric::ALL.iter().map(|f| cell_text(f.of(c).mean())));
                }
                rows.push(row);
            }
        }
        Table {
            title,
            columns: columns.clone(),
            rows,
        }
    };
    let mut order_columns = vec!["law".to_string()];
    order_columns.extend(Metric::ALL.iter().map(|f| f.head().to_string()));
    let order_rows = LAWS
        .iter()
        .enumerate()
        .map(|(l, law)| {
            let mut row = vec![law.name().to_string()];
            row.extend(Metric::ALL.iter().map(|&f| {
                format!(
                    "{} / {}",
                    cell_text(order(&column(&a.paper, l, f))),
                    cell_text(order(&column(&a.random, l, f)))
                )
            }));
            row
        })
        .collect();
    let converged_rows = LAWS
        .iter()
        .enumerate()
        .map(|(l, law)| {
            let mut row = vec![law.name().to_string()];
            row.extend(a.random[l].iter().map(|c| {
                format!(
                    "{}/{} ({} infeasible)",
                    c.converged, c.ran, c.infeasible
                )
            }));
            row
        })
        .collect();
    let mut converged_columns = vec!["law".to_string()];
    converged_columns.extend(PERIODS.iter().map(|ts| format!("Ts = {} ms", cell_text(ts * 1e3))));
    vec![
        by_period(
            &a.paper,
            "Trial 0, the base scenario's start, goal, disturbance and z2* (paper-smc: the \
            paper's case); steady figures over the last quarter"
                .into(),
        ),
        by_period(
            &a.random,
            format!("Random starts and disturbances: the arithmetic mean over {} trials", a.trials),
        ),
        Table {
            title: "Measured orders in Ts, the slope of the log-log fit over the five periods: \
                paper's case / geometric mean of the random trials (- where a value is zero)"
                .into(),
            columns: order_columns,
            rows: order_rows,
        },
        Table {
            title: "Random trials converged / run, by period".into(),
            columns: converged_columns,
            rows: converged_rows,
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sign law in the super-twisting column: its v2 jumps by about 2k every sample,
    /// far beyond the super-twisting bound on the step, and the check fails; the true
    /// column passes on the same two trials.
    #[test]
    fn the_sign_law_in_place_of_super_twisting_fails_sampling() {
        let cfg = Config::with_mode(8, 1, true).unwrap();
        let bad = crate::checks::fails_under(Sampling::NAME, &cfg, Sabotage::TwistIsSign);
        // The column is the hierarchical law itself, so its variation of v2 is that law's.
        let share = bad.figures["super_twisting"]["variation_share_1ms_paper"].as_f64();
        assert_eq!(share, Some(1.0), "{:?}", bad.figures);
        assert!(!TWIST_VARIATION_SHARE.admits(1.0));
    }

    /// The fitted order is the exponent of a power law, and ignores what cannot be logged.
    #[test]
    fn order_of_a_power_law() {
        let y = PERIODS.map(|t| 3.0 * t * t);
        assert!((order(&y) - 2.0).abs() < 1e-12);
        let mut y = PERIODS.map(|t| 0.5 * t);
        y[4] = 0.0;
        assert!((order(&y) - 1.0).abs() < 1e-12);
        assert!(order(&[f64::NAN; 5]).is_nan());
    }

    #[test]
    fn bounds_of_each_disturbance_kind() {
        let sine = DisturbanceSpec::Sine {
            amplitude: 0.2,
            frequency: -3.0,
            phase: 1.0,
        };
        assert_eq!(bounds_of(&sine), (0.2, 0.6000000000000001));
        assert_eq!(bounds_of(&DisturbanceSpec::Constant { value: -0.1 }), (0.1, 0.0));
        let random = DisturbanceSpec::Random {
            amplitude: 0.5,
            bandwidth: 4.0,
            seed: 3,
        };
        assert_eq!(bounds_of(&random), (0.5, 2.0));
        assert_eq!(bounds_of(&DisturbanceSpec::None), (0.0, 0.0));
    }

    /// The paper's case and one random trial pass, the paper's case alone does not (no
    /// random order), and each judged claim, broken in the accumulator, fails the section.
    #[test]
    fn the_judge_reads_every_claim() {
        use crate::stats::Merge;
        let cfg = Config::new(50, 1).unwrap();
        let mut acc = Sampling.trial(&cfg, 0, &mut crate::trial::stream(1, 11, 0));
        assert!(!Sampling.judge(&acc).passed);
        acc.merge(&Sampling.trial(&cfg, 1, &mut crate::trial::stream(1, 11, 1)));
        let section = Sampling.judge(&acc);
        assert!(section.passed, "{:?}", section.figures);
        assert_eq!(section.tables.len(), 4);
        assert_eq!(section.tables[0].rows.len(), LAWS.len() * PERIODS.len());
        // The explicit law chatters: about 1,732 rad/s per second at 1 ms.
        let v = acc.paper[HIERARCHICAL][ONE_MS].variation_v2.max;
        assert!(v > 1500.0, "{v}");
        let breaks: [fn(&mut SamplingAcc); 6] = [
            |a| a.implicit_worse = 1,
            |a| a.implicit_lost = 1,
            |a| a.judged_failures = 1,
            |a| a.twist_step.push(TWIST_STEP.0 * 1.01),
            |a| a.twist_share.push(TWIST_VARIATION_SHARE.0 * 1.01),
            |a| a.paper[IMPLICIT][ONE_MS].variation_v2 = Stat::of(IMPLICIT_VARIATION.0 * 1.01),
        ];
        for (i, broken) in breaks.iter().enumerate() {
            let mut a = acc.clone();
            broken(&mut a);
            assert!(!Sampling.judge(&a).passed, "break {i} passed");
        }
        // An order below its bound: the implicit law's steady error made flat in Ts.
        let mut a = acc.clone();
        for cell in &mut a.paper[IMPLICIT] {
            cell.logs[Metric::SteadyError.index()] = Stat::of(1e-3f64.ln());
        }
        assert!(!Sampling.judge(&a).passed);
        let mut a = acc;
        for (j, cell) in a.paper[TWIST].iter_mut().enumerate() {
            cell.logs[Metric::SteadyE2.index()] = Stat::of((PERIODS[j] * 1e-2).ln());
        }
        assert!(!Sampling.judge(&a).passed);
    }

    #[test]
    fn cell_text_keeps_three_digits() {
        assert_eq!(cell_text(1774.4), "1774");
        assert_eq!(cell_text(0.143), "0.143");
        assert_eq!(cell_text(4.77e-3), "4.77e-3");
        assert_eq!(cell_text(f64::NAN), "-");
    }
}

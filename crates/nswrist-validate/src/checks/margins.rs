//! `margins`: how much of each real-robot imperfection every law survives on the robot
//! plant, with the incremental FK and with the predictive estimator. For each law, each
//! estimator and each knob (the drives' lag τ, the drives' delay, the readings' delay, the
//! reading noise, the dropout rate and the dropout burst length), from the paper's start
//! and from random starts, bisection finds the largest value at which the loop still
//! converges to the band within the run. It judges the claim of issue 27 that a drive
//! delay of 2 samples, which the plain law does not survive from the paper's start, is
//! survived with the prediction.
//!
//! # Setup
//! The base scenario (paper-smc: its gains, goal, duration, sample time and disturbance)
//! on the robot plant with one RK4 step a sample (as `robot-smc`), ideal devices except
//! the knob searched. The predictive filter takes its `[estimator]` defaults, so its
//! model of the drives and of the readings' delay is the plant's own. The SMC laws keep
//! the base gains with z2* = ±|z2*| by eq. 24 (`multi-pass-smc`: auto); `super-twisting-smc`
//! takes the base disturbance's bounds; the σ-process starts only inside its domain (as in
//! `discontinuous`).
//!
//! A run converges when it meets the criterion of `robot-loop` ([`converged`]).
//! [`largest_passing_int`] and [`largest_passing_log`] assume the loop converges up to a
//! threshold and fails beyond it; a loop that recovers at a larger value is not seen.

use serde_json::{Value, json};

use nswrist_control::{BoundaryLayerParams, MAX_DELAY, SmcParams, SuperTwistingParams, Z2Star};
use nswrist_geometry::{Euler, Sig};
use nswrist_sim::{
    ControllerSpec, ConvergenceSpec, EstimatorKind, MAX_BURST, PlantKind, Scenario, SensorSpec,
};

use super::discontinuous::FINAL_ERROR;
use super::regulation::{
    Criterion, RegulationAcc, draw_paper_start, fail_with_scenario, multi_pass_params, paper_z2_for,
    regulate, regulation_scenario, smc_convergence, smc_params,
};
use super::robot_loop::ESTIMATE_ERROR;
use super::sampling::{Law, bounds_of, sigma_feasible};
use crate::check::{AtLeast, CellValue, Check, Figure, Plot, angles};
use crate::stats::{FirstFailure, Stat};
use crate::trial::{self, Stream};
use crate::{Config, Section, Table, accumulator};

/// The laws searched, in table order (every law the robot loop runs without a plan).
pub const LAWS: [Law; 6] = [
    Law::Hierarchical,
    Law::BoundaryLayer,
    Law::Implicit,
    Law::SuperTwisting,
    Law::MultiPass,
    Law::Discontinuous,
];

/// The estimators, in table order.
pub const ESTIMATORS: [EstimatorKind; 2] = [EstimatorKind::Magnus, EstimatorKind::Predictive];

/// What is searched: one imperfection of the drives or the sensors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Knob {
    /// `actuator.delay`, samples.
    ActuatorDelay,
    /// `actuator.lag`, s.
    Lag,
    /// `sensor.delay`, samples.
    SensorDelay,
    /// `sensor.noise_std`, m.
    Noise,
    /// `sensor.dropout` with bursts of one sample.
    DropoutRate,
    /// `sensor.dropout_burst` at a dropout rate of [`BURST_RATE`].
    DropoutBurst,
}

/// The knobs, in table order (the judged drive delay first).
pub const KNOBS: [Knob; 6] = [
    Knob::ActuatorDelay,
    Knob::Lag,
    Knob::SensorDelay,
    Knob::Noise,
    Knob::DropoutRate,
    Knob::DropoutBurst,
];

/// The range searched of a knob.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Range {
    /// Whole numbers lo..=hi, by bisection.
    Int(u64, u64),
    /// [lo, hi], by bisection of the logarithm in [`LOG_STEPS`] steps.
    Log(f64, f64),
}

/// Steps of the logarithmic bisection: a bracket of (hi/lo)^(1/2⁶), within 15% for the
/// widest range searched (τ over 3.7 decades).
pub const LOG_STEPS: u32 = 6;

/// The rate at which bursts of missing readings start when their length is searched,
/// per sample (one a second at 1 ms on average).
pub const BURST_RATE: f64 = 1e-3;

impl Knob {
    /// The scenario key.
    pub fn key(self) -> &'static str {
        match self {
            Self::ActuatorDelay => "actuator.delay",
            Self::Lag => "actuator.lag",
            Self::SensorDelay => "sensor.delay",
            Self::Noise => "sensor.noise_std",
            Self::DropoutRate => "sensor.dropout",
            Self::DropoutBurst => "sensor.dropout_burst",
        }
    }

    /// The column head of the table.
    pub fn head(self) -> &'static str {
        match self {
            Self::ActuatorDelay => "actuator delay [samples]",
            Self::Lag => "actuator lag tau [s]",
            Self::SensorDelay => "sensor delay [samples]",
            Self::Noise => "noise std [m]",
            Self::DropoutRate => "dropout rate",
            Self::DropoutBurst => "dropout burst [samples]",
        }
    }

    /// The range searched.
    pub fn range(self) -> Range {
        match self {
            Self::ActuatorDelay | Self::SensorDelay => Range::Int(0, MAX_DELAY as u64),
            Self::Lag => Range::Log(1e-4, 0.5),
            Self::Noise => Range::Log(1e-8, 1e-3),
            Self::DropoutRate => Range::Log(1e-3, 0.9),
            Self::DropoutBurst => Range::Int(1, MAX_BURST as u64),
        }
    }

    /// `s` with this knob at `value`.
    pub fn apply(self, s: &mut Scenario, value: f64) {
        match self {
            Self::ActuatorDelay => s.actuator.delay = value as usize,
            Self::Lag => s.actuator.lag = value,
            Self::SensorDelay => s.sensor.delay = value as usize,
            Self::Noise => s.sensor.noise_std = value,
            Self::DropoutRate => s.sensor.dropout = value,
            Self::DropoutBurst => {
                s.sensor.dropout = BURST_RATE;
                s.sensor.dropout_burst = value as usize;
            }
        }
    }
}

/// The largest whole number in lo..=hi at which `pass` holds, by bisection, assuming it
/// holds up to a threshold and not beyond: `None` when it fails at `lo`, `hi` when it
/// holds there. Calls `pass` at most 2 + ⌈log₂(hi − lo)⌉ times.
///
/// ```
/// use nswrist_validate::checks::margins::largest_passing_int;
/// assert_eq!(largest_passing_int(0, 32, |n| n <= 5), Some(5));
/// assert_eq!(largest_passing_int(1, 10, |_| false), None);
/// ```
pub fn largest_passing_int(lo: u64, hi: u64, mut pass: impl FnMut(u64) -> bool) -> Option<u64> {
    if !pass(lo) {
        return None;
    }
    if hi <= lo || pass(hi) {
        return Some(hi.max(lo));
    }
    // pass(a), !pass(b).
    let (mut a, mut b) = (lo, hi);
    while b - a > 1 {
        let m = a + (b - a) / 2;
        if pass(m) {
            a = m;
        } else {
            b = m;
        }
    }
    Some(a)
}

/// The largest value in [lo, hi] (0 < lo < hi) found to pass by `steps` bisections of
/// the logarithm, assuming `pass` holds up to a threshold and not beyond: `None` when it
/// fails at `lo`, `hi` when it holds there; else a passing value within a factor
/// (hi/lo)^(1/2^steps) below the threshold. Calls `pass` at most 2 + `steps` times.
///
/// ```
/// use nswrist_validate::checks::margins::largest_passing_log;
/// let m = largest_passing_log(1e-4, 1.0, 20, |x| x <= 0.003).unwrap();
/// assert!(m <= 0.003 && m > 0.003 * 0.9999);
/// ```
pub fn largest_passing_log(
    lo: f64,
    hi: f64,
    steps: u32,
    mut pass: impl FnMut(f64) -> bool,
) -> Option<f64> {
    if !pass(lo) {
        return None;
    }
    if pass(hi) {
        return Some(hi);
    }
    let (mut a, mut b) = (lo.ln(), hi.ln());
    for _ in 0..steps {
        let m = 0.5 * (a + b);
        if pass(m.exp()) {
            a = m;
        } else {
            b = m;
        }
    }
    Some(a.exp())
}

/// The check.
#[derive(Clone, Copy, Debug)]
pub struct Margins;

accumulator! {
    /// The margins of one law, estimator and knob over some starts.
    pub struct MarginCell {
        /// Bisections run (starts inside the law's domain).
        pub ran: u64,
        /// Starts outside the law's domain (not run).
        pub infeasible: u64,
        /// Bisections whose loop failed at the bottom of the range (for a delay: with
        /// no delay at all).
        pub below: u64,
        /// Bisections whose loop converged at the top of the range.
        pub ceiling: u64,
        /// The margins found (bisections with a passing value).
        pub margin: Stat,
    }
}

accumulator! {
    /// Every cell, from the paper's start and from the random starts.
    pub struct MarginsAcc {
        /// Bisections run.
        pub trials: u64,
        /// Simulation runs made.
        pub runs: u64,
        /// The paper's start (the base scenario's), by law, estimator and knob.
        pub paper: [[[MarginCell; 6]; 2]; 6],
        /// The random starts.
        pub random: [[[MarginCell; 6]; 2]; 6],
        /// The first failing judged bisection.
        pub first_failure: FirstFailure,
    }
}

/// The judged claim: from the paper's start, `hierarchical-smc` with the predictive
/// estimator converges with a drive delay of at least this many samples.
pub const PREDICTED_DELAY: AtLeast = AtLeast(2.0);

/// Bisections of one start.
const CELLS: u64 = (LAWS.len() * ESTIMATORS.len() * KNOBS.len()) as u64;

/// Below this many samples only the judged cells run (the drive delay of the paper's law
/// from the paper's start, with each estimator): a short validation keeps its claim.
pub const FULL_TABLE_SAMPLES: u64 = 100;

/// The stream of random start `k` (shared by every cell of that start): outside the
/// registry's stream ids, so no other check's draws change.
const START_STREAM: u64 = 1 << 40;

/// The random starts: 1 in quick mode, else one per 1,000 samples, 2 to 8.
pub fn random_starts(cfg: &Config) -> u64 {
    if cfg.quick {
        1
    } else {
        (cfg.samples / 1000).clamp(2, 8)
    }
}

/// (start, law, estimator, knob) of bisection `index`: knob, then law, then estimator
/// within a start, so that indices 0 and 1 are the judged cells.
fn cell_of(index: u64) -> (u64, usize, usize, usize) {
    let start = index / CELLS;
    let r = (index % CELLS) as usize;
    let per_knob = LAWS.len() * ESTIMATORS.len();
    (
        start,
        (r % per_knob) / ESTIMATORS.len(),
        r % ESTIMATORS.len(),
        r / per_knob,
    )
}

/// A start feasible for the paper's law (eq. 24), drawn as `robot-loop` draws (|α|, |β|
/// ≤ 0.95c, |γ| ≤ 0.5), with the sensor seed of its noise and dropouts.
fn random_start(cfg: &Config, k: u64) -> Option<([f64; 3], u64)> {
    let mut d: Stream = trial::stream(cfg.seed, START_STREAM, k);
    let p = smc_params(&cfg.base);
    let goal = cfg.base.goal.to_euler();
    let (start, _) = draw_paper_start(&mut d, &p, &goal)?;
    Some((start, trial::seed(&mut d)))
}

/// The controller of `law` from `start` with the base gains `p`, `None` outside its
/// domain.
fn controller(cfg: &Config, law: Law, start: [f64; 3], p: &SmcParams) -> Option<ControllerSpec> {
    let goal = cfg.base.goal.to_euler();
    let single = || {
        paper_z2_for(p, &goal, &Euler::from_array(start)).map(|z| SmcParams {
            z2_star: Z2Star::Value(z),
            ..*p
        })
    };
    Some(match law {
        Law::Discontinuous => {
            if !sigma_feasible(cfg, start) {
                return None;
            }
            ControllerSpec::Discontinuous(nswrist_control::DiscontinuousParams::default())
        }
        Law::Hierarchical => ControllerSpec::HierarchicalSmc(single()?),
        Law::MultiPass => ControllerSpec::MultiPassSmc(multi_pass_params(p)),
        Law::BoundaryLayer => ControllerSpec::BoundaryLayerSmc(
            single()?.with_boundary_layer(BoundaryLayerParams::default().phi),
        ),
        Law::Implicit => ControllerSpec::ImplicitSmc(single()?),
        Law::SuperTwisting => {
            let (d, rate) = bounds_of(&cfg.base.disturbance);
            ControllerSpec::SuperTwistingSmc(SuperTwistingParams {
                gains: single()?,
                disturbance_bound: d.max(super::sampling::TWIST_FLOOR_SHARE * p.k3.min(p.k4)),
                disturbance_rate_bound: rate,
            })
        }
    })
}

/// The robot-plant scenario of `law` from `start` with `estimator` and ideal devices,
/// named after `check`, and its criterion; `None` outside the law's domain. SMC laws take
/// the band of [`smc_convergence`], the σ-process the final |α|, |γ| of `discontinuous`;
/// both widened by the estimate error [`ESTIMATE_ERROR`] of `robot-loop`.
pub fn robot_scenario(
    cfg: &Config,
    check: &str,
    law: Law,
    estimator: EstimatorKind,
    start: [f64; 3],
    sensor_seed: u64,
) -> Option<(Scenario, Criterion)> {
    let p = smc_params(&cfg.base);
    let mut s = regulation_scenario(cfg, check, start, controller(cfg, law, start, &p)?);
    if law == Law::MultiPass {
        // As `multi-pass`: its passes take longer than the paper's run.
        s.duration = s.duration.max(super::multi_pass::MIN_DURATION);
    }
    s.plant = PlantKind::Robot;
    s.substeps = 1;
    s.integrator = None;
    s.sensor = SensorSpec {
        fk: estimator,
        seed: sensor_seed,
        ..SensorSpec::default()
    };
    if cfg.sabotaged(crate::Sabotage::FilterIgnoresDriveDelay) {
        s.estimator.actuator_delay = Some(0);
    }
    let margin = ESTIMATE_ERROR.0;
    let criterion = if law == Law::Discontinuous {
        s.workspace_bound = Some(nswrist_sim::DEFAULT_WORKSPACE_BOUND);
        s.convergence = ConvergenceSpec {
            stop: false,
            ..ConvergenceSpec::default()
        };
        Criterion {
            alpha: FINAL_ERROR.0 + margin,
            beta: None,
            gamma: FINAL_ERROR.0 + margin,
        }
    } else {
        let (mut convergence, criterion) = smc_convergence(&p);
        convergence.tolerance += margin;
        s.convergence = convergence;
        Criterion {
            alpha: criterion.alpha + margin,
            beta: criterion.beta.map(|b| b + margin),
            gamma: criterion.gamma + margin,
        }
    };
    Some((s, criterion))
}

/// Whether `s` converges under `criterion` (the judgement of the regulation checks: the
/// final errors, the workspace, the stroke, no failed stop); a start the law refuses as
/// outside its domain does not. Also counts the run.
pub fn converged(s: &Scenario, criterion: Criterion, runs: &mut u64) -> bool {
    *runs += 1;
    let mut acc = RegulationAcc::one();
    regulate(&mut acc, 0, s, criterion, None);
    acc.converged == 1
}

/// The result of one bisection.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Found {
    /// Outside the law's domain.
    Infeasible,
    /// The loop fails at the bottom of the range.
    Below,
    /// The largest passing value, and whether it is the top of the range.
    Margin(f64, bool),
}

/// Bisect `knob` on the base scenario `s`.
fn search(knob: Knob, s: &Scenario, criterion: Criterion, runs: &mut u64) -> Found {
    let mut pass = |v: f64| {
        let mut t = s.clone();
        knob.apply(&mut t, v);
        converged(&t, criterion, runs)
    };
    match knob.range() {
        Range::Int(lo, hi) => match largest_passing_int(lo, hi, |n| pass(n as f64)) {
            None => Found::Below,
            Some(m) => Found::Margin(m as f64, m == hi),
        },
        Range::Log(lo, hi) => match largest_passing_log(lo, hi, LOG_STEPS, pass) {
            None => Found::Below,
            Some(m) => Found::Margin(m, m == hi),
        },
    }
}

impl MarginCell {
    fn push(&mut self, f: Found) {
        match f {
            Found::Infeasible => self.infeasible += 1,
            Found::Below => {
                self.ran += 1;
                self.below += 1;
            }
            Found::Margin(m, top) => {
                self.ran += 1;
                self.ceiling += u64::from(top);
                self.margin.push(m);
            }
        }
    }

    /// The margin that held from every start run: the smallest found, `< lo` when one
    /// start failed at the bottom, `>= hi` when every start held at the top.
    fn text(&self, knob: Knob) -> String {
        let (lo, hi) = match knob.range() {
            Range::Int(lo, hi) => (lo as f64, hi as f64),
            Range::Log(lo, hi) => (lo, hi),
        };
        if self.ran == 0 {
            return if self.infeasible > 0 {
                "infeasible".into()
            } else {
                "-".into()
            };
        }
        if self.below > 0 {
            return match knob {
                Knob::ActuatorDelay | Knob::SensorDelay => "fails at 0".into(),
                _ => format!("< {}", Sig(lo)),
            };
        }
        if self.ceiling == self.ran {
            return format!(">= {}", Sig(hi));
        }
        Sig(self.margin.min).to_string()
    }

    /// The smallest margin as a share of the range searched, on a log scale for the
    /// continuous knobs (0 at the bottom, 1 at the top); `None` when none ran, 0 when a
    /// start failed at the bottom.
    fn share(&self, knob: Knob) -> Option<f64> {
        if self.ran == 0 {
            return None;
        }
        if self.below > 0 {
            return Some(0.0);
        }
        Some(match knob.range() {
            Range::Int(lo, hi) => (self.margin.min - lo as f64) / (hi - lo) as f64,
            Range::Log(lo, hi) => (self.margin.min / lo).ln() / (hi / lo).ln(),
        })
    }
}

/// The figure of the margins.
pub const MARGINS_FIGURE: Figure = Figure {
    file: "margins.svg",
    title: "Margins, smallest over the starts, as a share of each knob's range (log for tau, noise, dropout rate): dark the bottom, yellow the top; red: fails at the bottom; grey: not run",
    x_label: "knob, left to right: actuator delay, lag tau, sensor delay, noise std, dropout rate, dropout burst",
    y_label: "law top to bottom (hierarchical, boundary layer, implicit, super-twisting, multi-pass, discontinuous), FK above predictive",
};

impl Check for Margins {
    type Acc = MarginsAcc;
    const NAME: &'static str = "margins";

    /// One bisection per start, law, estimator and knob (72 a start): the paper's start
    /// and [`random_starts`] random ones; below [`FULL_TABLE_SAMPLES`] samples the two
    /// judged cells only.
    fn trials(&self, cfg: &Config) -> u64 {
        if cfg.samples < FULL_TABLE_SAMPLES {
            2
        } else {
            CELLS * (1 + random_starts(cfg))
        }
    }

    fn trial(&self, cfg: &Config, index: u64, _d: &mut Stream) -> MarginsAcc {
        let (start_k, l, e, k) = cell_of(index);
        let mut acc = MarginsAcc {
            trials: 1,
            ..MarginsAcc::default()
        };
        let from = if start_k == 0 {
            Some((cfg.base.initial.euler, cfg.base.sensor.seed))
        } else {
            random_start(cfg, start_k - 1)
        };
        let (law, knob) = (LAWS[l], KNOBS[k]);
        let found = match from
            .and_then(|(start, seed)| robot_scenario(cfg, Self::NAME, law, ESTIMATORS[e], start, seed))
        {
            None => Found::Infeasible,
            Some((s, criterion)) => {
                let found = search(knob, &s, criterion, &mut acc.runs);
                if start_k == 0 && index < 2 && law == Law::Hierarchical {
                    judge_delay(&mut acc, index, e, &s, criterion, found);
                }
                found
            }
        };
        let cells = if start_k == 0 {
            &mut acc.paper
        } else {
            &mut acc.random
        };
        cells[l][e][k].push(found);
        acc
    }

    fn judge(&self, a: &MarginsAcc) -> Section {
        let fk = &a.paper[0][0][0];
        let predicted = &a.paper[0][1][0];
        let predicted_margin = if predicted.below > 0 || predicted.ran == 0 {
            f64::NAN
        } else {
            predicted.margin.min
        };
        let plain_margin = if fk.below > 0 { -1.0 } else { fk.margin.min };
        let passed = predicted.ran == 1 && PREDICTED_DELAY.admits(predicted_margin);
        let plain_fails_at_claim = fk.ran == 1 && plain_margin < PREDICTED_DELAY.0;
        let figures = json!({
            "bisections": a.trials,
            "runs": a.runs,
            "random_starts": a.random[0][0][0].ran + a.random[0][0][0].infeasible,
            "paper_start_actuator_delay": {
                "hierarchical_fk": finite(plain_margin),
                "hierarchical_predictive": finite(predicted_margin),
                "fk_fails_at_the_claimed_delay": plain_fails_at_claim,
            },
        });
        Section {
            name: Self::NAME,
            passed,
            judged: true,
            trials: a.trials,
            figures,
            thresholds: vec![
                "every law on the robot plant (base gains and disturbance, one RK4 step a sample, \
                ideal devices but the knob), magnus FK and the predictive filter (its model of the \
                drives and of the readings' delay the plant's own); converged: the robot-loop \
                criterion within the base duration"
                    .into(),
                format!(
                    "bisection of the largest value that converges: delays 0..={MAX_DELAY} samples, \
                    tau in [1e-4, 0.5] s, noise std in [1e-8, 1e-3] m, dropout rate in [1e-3, 0.9], \
                    burst length 1..={MAX_BURST} at a dropout rate of {BURST_RATE} (log bisections \
                    in {LOG_STEPS} steps); the table gives the smallest over the starts; reported, \
                    not judged"
                ),
                format!(
                    "judged: from the paper's start, hierarchical-smc with the predictive filter \
                    converges with an actuator delay >= {PREDICTED_DELAY} samples (the magnus FK's \
                    margin there is reported beside it)"
                ),
                format!(
                    "starts: the paper's and {} random (feasible for eq. 24); below \
                    {FULL_TABLE_SAMPLES} samples only the judged cells",
                    random_starts_text(a)
                ),
            ],
            tables: tables(a),
            ..Section::failure(&a.first_failure)
        }
    }

    fn plots(&self, a: &MarginsAcc) -> Vec<Plot> {
        let rows = LAWS.len() * ESTIMATORS.len();
        let mut cells = Vec::new();
        for (l, _) in LAWS.iter().enumerate() {
            for (e, _) in ESTIMATORS.iter().enumerate() {
                let row = l * ESTIMATORS.len() + e;
                let y = (rows as f64 - 1.0) / 2.0 - row as f64;
                for (k, &knob) in KNOBS.iter().enumerate() {
                    let x = k as f64 - (KNOBS.len() as f64 - 1.0) / 2.0;
                    let mut both = a.paper[l][e][k].clone();
                    crate::stats::Merge::merge(&mut both, &a.random[l][e][k]);
                    let value = match both.share(knob) {
                        None => CellValue::Infeasible,
                        Some(_) if both.below > 0 => CellValue::Failed,
                        Some(s) => CellValue::Value(12.0 * s),
                    };
                    cells.push((x, y, value));
                }
            }
        }
        if a.trials == 0 {
            return Vec::new();
        }
        vec![Plot::Grid {
            figure: MARGINS_FIGURE,
            dx: 1.0,
            dy: 1.0,
            cells,
        }]
    }
}

/// Record the judged claim of bisection `index` (estimator `e` of the paper's law, from
/// the paper's start): the predictive filter's failure below [`PREDICTED_DELAY`], with the
/// scenario that fails.
fn judge_delay(
    acc: &mut MarginsAcc,
    index: u64,
    e: usize,
    s: &Scenario,
    criterion: Criterion,
    found: Found,
) {
    if ESTIMATORS[e] != EstimatorKind::Predictive {
        return;
    }
    let margin = match found {
        Found::Margin(m, _) => m,
        _ => -1.0,
    };
    if PREDICTED_DELAY.admits(margin) {
        return;
    }
    let mut failing = s.clone();
    Knob::ActuatorDelay.apply(&mut failing, PREDICTED_DELAY.0);
    let mut run = RegulationAcc::one();
    regulate(&mut run, index, &failing, criterion, None);
    let why = format!(
        "hierarchical-smc with the predictive filter from {}: actuator delay margin {} below {PREDICTED_DELAY} samples",
        angles(s.initial.euler),
        if margin < 0.0 {
            "none (fails with no delay)".to_string()
        } else {
            Sig(margin).to_string()
        }
    );
    fail_with_scenario(
        &mut acc.first_failure,
        index,
        &failing,
        why,
        &[format!(
            "the check requires: this scenario (actuator.delay = {PREDICTED_DELAY}) converges"
        )],
    );
}

fn random_starts_text(a: &MarginsAcc) -> String {
    (a.random[0][0][0].ran + a.random[0][0][0].infeasible).to_string()
}

/// `x` as JSON, null when not finite.
fn finite(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

/// The margins table: a row per law and estimator, the paper's start / the smallest over
/// the random starts in each knob's column.
fn tables(a: &MarginsAcc) -> Vec<Table> {
    let mut columns = vec!["law".to_string(), "estimator".to_string()];
    columns.extend(KNOBS.iter().map(|k| k.head().to_string()));
    let mut rows = Vec::new();
    for (l, law) in LAWS.iter().enumerate() {
        for (e, est) in ESTIMATORS.iter().enumerate() {
            let mut row = vec![law.name().to_string(), estimator_name(*est).to_string()];
            row.extend(KNOBS.iter().enumerate().map(|(k, &knob)| {
                format!(
                    "{} / {}",
                    a.paper[l][e][k].text(knob),
                    a.random[l][e][k].text(knob)
                )
            }));
            rows.push(row);
        }
    }
    vec![Table {
        title: "Largest value at which the loop still converges: the paper's start / the \
            smallest over the random starts (- not run)"
            .into(),
        columns,
        rows,
    }]
}

/// The estimator's name in the table.
pub fn estimator_name(e: EstimatorKind) -> &'static str {
    match e {
        EstimatorKind::Screw => "screw FK",
        EstimatorKind::Magnus => "magnus FK",
        EstimatorKind::Predictive => "predictive",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bisection of whole numbers finds the threshold of a monotone predicate, and
    /// calls it no more than 2 + ⌈log₂(hi − lo)⌉ times.
    #[test]
    fn integer_bisection_finds_the_threshold() {
        for threshold in 0..=40u64 {
            let mut calls = 0;
            let found = largest_passing_int(0, 32, |n| {
                calls += 1;
                n <= threshold
            });
            assert_eq!(found, Some(threshold.min(32)), "{threshold}");
            assert!(calls <= 2 + 5, "{threshold}: {calls}");
        }
        assert_eq!(largest_passing_int(1, 1000, |n| n < 1), None);
        assert_eq!(largest_passing_int(1, 1000, |n| n <= 1), Some(1));
        assert_eq!(largest_passing_int(1, 1000, |n| n <= 999), Some(999));
        assert_eq!(largest_passing_int(5, 5, |_| true), Some(5));
    }

    /// The log bisection brackets the threshold within its stated factor, from below.
    #[test]
    fn log_bisection_brackets_the_threshold() {
        let (lo, hi): (f64, f64) = (1e-4, 0.5);
        let factor = (hi / lo).powf(1.0 / 64.0);
        for threshold in [1.1e-4, 3e-3, 0.0123, 0.2, 0.49] {
            let mut calls = 0;
            let m = largest_passing_log(lo, hi, LOG_STEPS, |x| {
                calls += 1;
                x <= threshold
            })
            .unwrap();
            assert!(m <= threshold && m * factor * (1.0 + 1e-12) >= threshold, "{threshold}: {m}");
            assert_eq!(calls, 2 + LOG_STEPS, "{threshold}");
        }
        assert_eq!(largest_passing_log(lo, hi, 6, |_| true), Some(hi));
        assert_eq!(largest_passing_log(lo, hi, 6, |x| x < lo), None);
    }

    /// A predictive filter that assumes drives without delay no longer predicts through
    /// the real one: from the paper's start it fails below the claimed drive delay and
    /// the check fails; told the delay, it passes.
    #[test]
    fn a_filter_blind_to_the_drive_delay_fails_margins() {
        let cfg = Config::new(24, 1).unwrap();
        let bad = crate::checks::fails_under(Margins::NAME, &cfg, crate::Sabotage::FilterIgnoresDriveDelay);
        assert!(bad.first_failure.unwrap().contains("actuator delay margin"));
    }

    /// Indices 0 and 1 are the judged cells; every cell of a start appears once.
    #[test]
    fn cells_are_enumerated_once_judged_first() {
        assert_eq!(cell_of(0), (0, 0, 0, 0));
        assert_eq!(cell_of(1), (0, 0, 1, 0));
        assert_eq!(LAWS[0], Law::Hierarchical);
        assert_eq!(KNOBS[0], Knob::ActuatorDelay);
        let mut seen = std::collections::BTreeSet::new();
        for i in 0..CELLS {
            let (s, l, e, k) = cell_of(i);
            assert_eq!(s, 0);
            assert!(seen.insert((l, e, k)));
        }
        assert_eq!(cell_of(CELLS).0, 1);
    }

    /// The two judged bisections of a short validation: the predictive filter survives
    /// the claimed drive delay from the paper's start, the plain law does not; a filter
    /// margin below the claim, or none, fails the section.
    #[test]
    fn the_judge_reads_the_delay_claim() {
        use crate::stats::Merge;
        let cfg = Config::new(24, 1).unwrap();
        assert_eq!(Margins.trials(&cfg), 2);
        let mut acc = MarginsAcc::default();
        for i in 0..2 {
            acc.merge(&Margins.trial(&cfg, i, &mut crate::trial::stream(1, 13, i)));
        }
        let section = Margins.judge(&acc);
        assert!(section.passed, "{:?}", section.figures);
        let delay = &section.figures["paper_start_actuator_delay"];
        assert_eq!(delay["fk_fails_at_the_claimed_delay"], true, "{delay}");
        assert!(delay["hierarchical_predictive"].as_f64().unwrap() >= 2.0);
        assert_eq!(section.tables[0].rows.len(), LAWS.len() * ESTIMATORS.len());
        assert!(section.tables[0].rows[2][2].ends_with("/ -"), "{:?}", section.tables[0].rows);
        let breaks: [fn(&mut MarginCell); 3] = [
            |c| c.margin = Stat::of(1.0),
            |c| {
                c.margin = Stat::default();
                c.below = 1;
            },
            |c| *c = MarginCell::default(),
        ];
        for (i, broken) in breaks.iter().enumerate() {
            let mut a = acc.clone();
            broken(&mut a.paper[0][1][0]);
            assert!(!Margins.judge(&a).passed, "break {i} passed");
        }
        assert_eq!(Margins.plots(&acc).len(), 1);
    }
}

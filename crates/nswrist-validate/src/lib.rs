//! Seeded, rayon-parallel Monte Carlo validation of the claims of `nswrist`: the
//! kinematics, the FK drift orders, the sliding-mode Theorem, the laws beyond the paper,
//! the robot loop, determinism and throughput.
//!
//! A validation is a set of named checks ([`CHECKS`]). Each check draws its trials from
//! their own streams ([`trial::stream`]`(seed, check, index)`), runs them in parallel in
//! fixed chunks, and folds them into an accumulator whose merge is exact
//! ([`stats::ExactSum`], counts, extremes, histograms).
//!
//! # Invariants
//! - The [`Partial`] result, and the report made from it, are bit-identical for a given
//!   seed and sample count whatever the thread count and however the trials are split
//!   into shards (`--shard I/N`); only the wall-clock figures of `throughput` vary.
//! - Aggregation is streaming: trials are run in batches of fixed size and folded into
//!   fixed-size accumulators, so memory does not grow with the number of trials.
//! - A check passes or fails on thresholds stated in its report section.
//!
//! # Design decision
//! Sums are accumulated as integers of 1e-15 ([`stats::ExactSum`]) rather than as f64:
//! floating-point addition is not associative, so an f64 sum would depend on how rayon
//! split the work and the report could not be bit-identical across thread counts and
//! shards. A quantum of 1e-15 is far below every reported figure.
//!
//! # Contents
//! - [`Config`], [`run`], [`merge`], [`report`]: the driver.
//! - [`checks`]: what one trial of each check does.
//! - [`Report`]: the JSON and Markdown report.
#![deny(missing_docs)]

pub mod checks;
pub mod stats;
pub mod trial;

use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use nswrist_geometry::Geometry;
use nswrist_sim::{Scenario, Simulation};

use checks::{CalibrationAcc, DriftAcc, KinematicsAcc, MapAcc, RegulationAcc, TrackingAcc};
use stats::Stat;

/// The checks, in report order.
pub const CHECKS: [&str; 10] = [
    "kinematics",
    "fk-drift",
    "smc-theorem",
    "multi-pass",
    "discontinuous",
    "robot-loop",
    "tracking",
    "calibration",
    "determinism",
    "throughput",
];

/// Trials per chunk (one rayon task runs one chunk in index order).
const CHUNK: u64 = 16;
/// Chunks per batch (a batch is collected, folded, and dropped).
const BATCH: u64 = 64;

/// Why a validation could not run or merge.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ValidateError {
    /// A parameter is out of range.
    #[error("`{parameter}`: {reason}")]
    InvalidParameter {
        /// The flag or key, e.g. `samples` or `shard`.
        parameter: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// Partial results that do not belong together.
    #[error("cannot merge: {0}")]
    Mismatch(String),
    /// The base scenario was refused.
    #[error("base scenario: {0}")]
    Scenario(#[from] nswrist_sim::SimError),
}

/// A deliberately broken controller, to show that validation catches it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Fault {
    /// The sliding-mode law with the sign of z2* that violates eq. 24.
    WrongZ2Sign,
}

/// Which part of the trial indices to run: indices ≡ `index` (mod `count`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, 0 ≤ index < count.
    pub index: u64,
    /// Number of shards.
    pub count: u64,
}

impl Shard {
    /// The whole run.
    pub const WHOLE: Self = Self { index: 0, count: 1 };

    /// Parse `I/N`.
    ///
    /// # Errors
    /// [`ValidateError::InvalidParameter`] naming `shard`.
    pub fn parse(text: &str) -> Result<Self, ValidateError> {
        let bad = |reason: &str| ValidateError::InvalidParameter {
            parameter: "shard",
            reason: format!("{reason} (expected I/N with 0 <= I < N, got `{text}`)"),
        };
        let (i, n) = text.split_once('/').ok_or_else(|| bad("no `/`"))?;
        let index: u64 = i.trim().parse().map_err(|_| bad("I is not a number"))?;
        let count: u64 = n.trim().parse().map_err(|_| bad("N is not a number"))?;
        if count == 0 || index >= count {
            return Err(bad("out of range"));
        }
        Ok(Self { index, count })
    }

    fn owns(self, i: u64) -> bool {
        i % self.count == self.index
    }
}

/// What to validate.
#[derive(Clone, Debug)]
pub struct Config {
    /// The base number of trials; each check scales it ([`Config::trials`]).
    pub samples: u64,
    /// The seed of every stream.
    pub seed: u64,
    /// Quick mode: `throughput` reported but not judged.
    pub quick: bool,
    /// The part of the trials to run.
    pub shard: Shard,
    /// The base scenario: geometry, gains, goal, duration and sample time.
    pub base: Scenario,
    /// A fault to inject, if any.
    pub fault: Option<Fault>,
    /// Cells per side of the (α, γ) start map.
    pub map_side: usize,
    /// Whether to run the wall-clock `throughput` check.
    pub timing: bool,
}

impl Config {
    /// A configuration on the paper's sliding-mode scenario.
    ///
    /// # Errors
    /// [`ValidateError::InvalidParameter`] for zero samples.
    pub fn new(samples: u64, seed: u64) -> Result<Self, ValidateError> {
        if samples == 0 {
            return Err(ValidateError::InvalidParameter {
                parameter: "samples",
                reason: "must be at least 1".into(),
            });
        }
        Ok(Self {
            samples,
            seed,
            quick: false,
            shard: Shard::WHOLE,
            base: Scenario::builtin("paper-smc")?,
            fault: None,
            map_side: 25,
            timing: true,
        })
    }

    /// Trials of a check for this sample count.
    pub fn trials(&self, check: &str) -> u64 {
        let s = self.samples;
        match check {
            "kinematics" => 5 * s,
            "fk-drift" => (s / 50).max(6),
            "smc-theorem" => s,
            "multi-pass" | "discontinuous" => (s / 2).max(4),
            "robot-loop" => (s / 20).max(4),
            "tracking" => (s / 2).max(4),
            "calibration" => (s / 100).max(2),
            _ => 0,
        }
    }

    pub(crate) fn geometry(&self) -> Geometry {
        checks::geometry_of(&self.base)
    }

    pub(crate) fn bound(&self) -> f64 {
        checks::smc_params(&self.base).c
    }
}

/// The accumulated results of a run or a shard: everything the report is made from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Partial {
    /// The seed.
    pub seed: u64,
    /// The base sample count.
    pub samples: u64,
    /// Quick mode.
    pub quick: bool,
    /// The shards folded in so far (indices), and their count.
    pub shards: Vec<u64>,
    /// The number of shards of the run.
    pub shard_count: u64,
    /// The base scenario's name.
    pub base: String,
    /// The injected fault.
    pub fault: Option<Fault>,
    /// `kinematics`.
    pub kinematics: KinematicsAcc,
    /// `fk-drift`.
    pub fk_drift: DriftAcc,
    /// `smc-theorem`.
    pub smc: RegulationAcc,
    /// The (α, γ) start map of the paper's law.
    pub smc_map: MapAcc,
    /// `multi-pass`.
    pub multi_pass: RegulationAcc,
    /// `discontinuous`.
    pub discontinuous: RegulationAcc,
    /// `robot-loop`.
    pub robot: RegulationAcc,
    /// `tracking`.
    pub tracking: TrackingAcc,
    /// `calibration`.
    pub calibration: CalibrationAcc,
    /// `determinism` (run by shard 0).
    pub determinism: Option<Determinism>,
    /// `throughput` (run by shard 0).
    pub throughput: Option<Throughput>,
    /// The built-in `plan-track` against `paper-smc` from the paper's start (shard 0).
    pub plan_vs_regulator: Option<PlanVsRegulator>,
}

/// The result of the `determinism` check.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Determinism {
    /// Trials rerun.
    pub trials: u64,
    /// Whether 1 and 2 threads gave the same bytes.
    pub identical: bool,
}

/// The built-in `plan-track` run (planned in 6 s, tracked under 0.2 sin t) against the
/// paper's sliding-mode regulator `paper-smc`, both from (1, 0.5, 0.1) to home.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanVsRegulator {
    /// plan-track: max |error| at the planned time T, rad.
    pub tracking_error_at_t: f64,
    /// plan-track: time to the 0.01 rad band, s.
    pub tracking_time: Option<f64>,
    /// plan-track: sign changes of v2 per second.
    pub tracking_chattering: f64,
    /// paper-smc: time to the 0.01 rad band, s.
    pub regulator_time: Option<f64>,
    /// paper-smc: sign changes of v2 per second.
    pub regulator_chattering: f64,
}

fn run_plan_vs_regulator() -> Result<PlanVsRegulator, ValidateError> {
    let run = |name: &str| -> Result<nswrist_sim::RunSummary, ValidateError> {
        Ok(Simulation::new(&Scenario::builtin(name)?, false)?.run().0)
    };
    let (track, reg) = (run("plan-track")?, run("paper-smc")?);
    Ok(PlanVsRegulator {
        tracking_error_at_t: track
            .final_state
            .error
            .iter()
            .fold(0.0f64, |m, e| m.max(e.abs())),
        tracking_time: track.metrics.time_to_converge,
        tracking_chattering: track.metrics.chattering,
        regulator_time: reg.metrics.time_to_converge,
        regulator_chattering: reg.metrics.chattering,
    })
}

/// The result of the `throughput` check (wall clock: varies between runs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Throughput {
    /// Runs of the paper scenario timed on each pool.
    pub trials: u64,
    /// Seconds on one thread (best of three in full mode).
    pub seconds_1: f64,
    /// Seconds on two threads (best of three in full mode).
    pub seconds_2: f64,
}

impl Throughput {
    /// Trials per second on two threads.
    pub fn trials_per_second(&self) -> f64 {
        self.trials as f64 / self.seconds_2
    }
    /// The speed-up from one to two threads.
    pub fn speedup(&self) -> f64 {
        self.seconds_1 / self.seconds_2
    }
}

/// Progress: (check, trials done, trials in all).
pub type Progress<'a> = &'a (dyn Fn(&str, u64, u64) + Sync);

/// Run the trials `0..n` owned by the shard, in parallel, folding exactly.
fn drive<A, F, M>(
    cfg: &Config,
    name: &str,
    id: u64,
    n: u64,
    trial: F,
    merge: M,
    progress: Progress<'_>,
) -> A
where
    A: Default + Send,
    F: Fn(&Config, u64, &mut trial::Draw) -> A + Sync,
    M: Fn(&mut A, &A) + Sync,
{
    let mut total = A::default();
    let mut start = 0;
    progress(name, 0, n);
    while start < n {
        let end = (start + CHUNK * BATCH).min(n);
        let chunks: Vec<(u64, u64)> = (start..end)
            .step_by(CHUNK as usize)
            .map(|a| (a, (a + CHUNK).min(end)))
            .collect();
        let parts: Vec<A> = chunks
            .into_par_iter()
            .map(|(a, b)| {
                let mut acc = A::default();
                for i in (a..b).filter(|&i| cfg.shard.owns(i)) {
                    let mut draw = trial::stream(cfg.seed, id, i);
                    merge(&mut acc, &trial(cfg, i, &mut draw));
                }
                acc
            })
            .collect();
        for p in &parts {
            merge(&mut total, p);
        }
        progress(name, end, n);
        start = end;
    }
    total
}

fn run_map(cfg: &Config, progress: Progress<'_>) -> MapAcc {
    let side = cfg.map_side.max(2);
    let n = side * side;
    progress("start-map", 0, n as u64);
    let cells: Vec<_> = (0..n)
        .into_par_iter()
        .map(|i| {
            cfg.shard
                .owns(i as u64)
                .then(|| checks::map_cell(cfg, side, i))
        })
        .collect();
    progress("start-map", n as u64, n as u64);
    MapAcc { side, cells }
}

fn pool(threads: usize) -> Result<rayon::ThreadPool, ValidateError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| ValidateError::InvalidParameter {
            parameter: "threads",
            reason: e.to_string(),
        })
}

fn run_determinism(cfg: &Config) -> Result<Determinism, ValidateError> {
    let mut sub = cfg.clone();
    sub.shard = Shard::WHOLE;
    let silent: Progress<'_> = &|_, _, _| {};
    let n = 48.min(cfg.trials("smc-theorem"));
    let run = |threads: usize| -> Result<String, ValidateError> {
        let smc = pool(threads)?.install(|| {
            drive(
                &sub,
                "smc-theorem",
                2,
                n,
                checks::smc_trial,
                RegulationAcc::merge,
                silent,
            )
        });
        let robot = pool(threads)?.install(|| {
            drive(
                &sub,
                "robot-loop",
                5,
                4,
                checks::robot_trial,
                RegulationAcc::merge,
                silent,
            )
        });
        Ok(serde_json::to_string(&(smc, robot)).unwrap_or_default())
    };
    let (one, two) = (run(1)?, run(2)?);
    Ok(Determinism {
        trials: n + 4,
        identical: !one.is_empty() && one == two,
    })
}

fn run_throughput(cfg: &Config) -> Result<Throughput, ValidateError> {
    let scenario = Scenario::builtin("paper-smc")?;
    // Validate once, so the timed loop measures runs, not parsing.
    Simulation::new(&scenario, false)?;
    // Quick mode only reports throughput (it is not judged there), so one short timing.
    let (trials, repetitions) = if cfg.quick { (16, 1) } else { (300, 3) };
    // The best of three timings per pool (full mode): the machine is shared, and other
    // load only ever adds time.
    let time = |threads: usize| -> Result<f64, ValidateError> {
        let p = pool(threads)?;
        let mut best = f64::INFINITY;
        for _ in 0..repetitions {
            let start = Instant::now();
            p.install(|| {
                (0..trials).into_par_iter().for_each(|_| {
                    if let Ok(sim) = Simulation::new(&scenario, false) {
                        std::hint::black_box(sim.run());
                    }
                });
            });
            best = best.min(start.elapsed().as_secs_f64());
        }
        Ok(best)
    };
    let seconds_1 = time(1)?;
    let seconds_2 = time(2)?;
    Ok(Throughput {
        trials,
        seconds_1,
        seconds_2,
    })
}

/// Run every check of `cfg` (its shard of them), on the current rayon pool.
///
/// # Errors
/// [`ValidateError`] if the base scenario is refused or a pool cannot be built.
pub fn run(cfg: &Config, progress: Progress<'_>) -> Result<Partial, ValidateError> {
    Simulation::new(&cfg.base, false)?;
    let kinematics = drive(
        cfg,
        "kinematics",
        0,
        cfg.trials("kinematics"),
        checks::kinematics_trial,
        KinematicsAcc::merge,
        progress,
    );
    let fk_drift = drive(
        cfg,
        "fk-drift",
        1,
        cfg.trials("fk-drift"),
        checks::drift_trial,
        DriftAcc::merge,
        progress,
    );
    let smc = drive(
        cfg,
        "smc-theorem",
        2,
        cfg.trials("smc-theorem"),
        checks::smc_trial,
        RegulationAcc::merge,
        progress,
    );
    let smc_map = run_map(cfg, progress);
    let multi_pass = drive(
        cfg,
        "multi-pass",
        3,
        cfg.trials("multi-pass"),
        checks::multi_pass_trial,
        RegulationAcc::merge,
        progress,
    );
    let discontinuous = drive(
        cfg,
        "discontinuous",
        4,
        cfg.trials("discontinuous"),
        checks::discontinuous_trial,
        RegulationAcc::merge,
        progress,
    );
    let robot = drive(
        cfg,
        "robot-loop",
        5,
        cfg.trials("robot-loop"),
        checks::robot_trial,
        RegulationAcc::merge,
        progress,
    );
    let tracking = drive(
        cfg,
        "tracking",
        6,
        cfg.trials("tracking"),
        checks::tracking_trial,
        TrackingAcc::merge,
        progress,
    );
    let calibration = drive(
        cfg,
        "calibration",
        7,
        cfg.trials("calibration"),
        checks::calibration_trial,
        CalibrationAcc::merge,
        progress,
    );
    let first = cfg.shard.index == 0;
    let determinism = if first {
        Some(run_determinism(cfg)?)
    } else {
        None
    };
    let plan_vs_regulator = if first {
        Some(run_plan_vs_regulator()?)
    } else {
        None
    };
    let throughput = if first && cfg.timing {
        Some(run_throughput(cfg)?)
    } else {
        None
    };
    Ok(Partial {
        seed: cfg.seed,
        samples: cfg.samples,
        quick: cfg.quick,
        shards: vec![cfg.shard.index],
        shard_count: cfg.shard.count,
        base: cfg.base.name.clone(),
        fault: cfg.fault,
        kinematics,
        fk_drift,
        smc,
        smc_map,
        multi_pass,
        discontinuous,
        robot,
        tracking,
        calibration,
        determinism,
        throughput,
        plan_vs_regulator,
    })
}

/// Fold shard results into one, refusing parts of different runs or repeated shards.
///
/// # Errors
/// [`ValidateError::Mismatch`] naming what differs.
pub fn merge(parts: &[Partial]) -> Result<Partial, ValidateError> {
    let Some((first, rest)) = parts.split_first() else {
        return Err(ValidateError::Mismatch("no partial results given".into()));
    };
    let mut total = first.clone();
    for p in rest {
        let same = (
            p.seed,
            p.samples,
            p.quick,
            p.shard_count,
            &p.base,
            p.fault,
            p.smc_map.side,
        ) == (
            total.seed,
            total.samples,
            total.quick,
            total.shard_count,
            &total.base,
            total.fault,
            total.smc_map.side,
        );
        if !same {
            return Err(ValidateError::Mismatch(format!(
                "shard {:?} was run with other settings (seed, samples, quick, shard count, scenario or fault)",
                p.shards
            )));
        }
        if let Some(s) = p.shards.iter().find(|s| total.shards.contains(s)) {
            return Err(ValidateError::Mismatch(format!("shard {s} is given twice")));
        }
        total.shards.extend(&p.shards);
        total.kinematics.merge(&p.kinematics);
        total.fk_drift.merge(&p.fk_drift);
        total.smc.merge(&p.smc);
        total.smc_map.merge(&p.smc_map);
        total.multi_pass.merge(&p.multi_pass);
        total.discontinuous.merge(&p.discontinuous);
        total.robot.merge(&p.robot);
        total.tracking.merge(&p.tracking);
        total.calibration.merge(&p.calibration);
        total.determinism = total.determinism.take().or(p.determinism.clone());
        total.throughput = total.throughput.take().or(p.throughput.clone());
        total.plan_vs_regulator = total
            .plan_vs_regulator
            .take()
            .or(p.plan_vs_regulator.clone());
    }
    total.shards.sort_unstable();
    Ok(total)
}

/// One section of the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Section {
    /// The check's name.
    pub name: &'static str,
    /// Whether it passed.
    pub passed: bool,
    /// Whether it counts towards the verdict (throughput does not in quick mode).
    pub judged: bool,
    /// Trials it ran.
    pub trials: u64,
    /// Its figures.
    pub figures: Value,
    /// Its thresholds, as text.
    pub thresholds: Vec<String>,
    /// The first failing trial, if any.
    pub first_failure: Option<String>,
}

/// The validation report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// True when every judged section passed.
    pub passed: bool,
    /// The seed.
    pub seed: u64,
    /// The base sample count.
    pub samples: u64,
    /// Quick mode.
    pub quick: bool,
    /// The base scenario.
    pub scenario: String,
    /// The injected fault, if any.
    pub fault: Option<Fault>,
    /// Trials per second of the paper scenario on two threads (wall clock).
    pub trials_per_second: Option<f64>,
    /// The sections, in [`CHECKS`] order.
    pub sections: Vec<Section>,
    /// Which figures are wall-clock measurements (all others are bit-reproducible).
    pub timing_note: &'static str,
}

fn share(a: u64, b: u64) -> f64 {
    if b == 0 { 0.0 } else { a as f64 / b as f64 }
}

fn regulation_figures(a: &RegulationAcc) -> Value {
    json!({
        "ran": a.ran(),
        "infeasible": a.infeasible,
        "converged": a.converged,
        "converged_share": share(a.converged, a.ran()),
        "left_workspace": a.left_workspace,
        "max_abs_alpha": a.max_abs_alpha.to_json(),
        "max_abs_beta": a.max_abs_beta.to_json(),
        "time_to_converge": a.time_to_converge.to_json(),
        "time_to_converge_median": a.time_histogram.quantile(0.5),
        "time_to_converge_p95": a.time_histogram.quantile(0.95),
        "final_error": a.final_error.to_json(),
        "control_effort": a.effort.to_json(),
        "chattering": a.chattering.to_json(),
    })
}

fn first_failure(f: &checks::FirstFailure) -> Option<String> {
    f.0.as_ref().map(|(i, w)| format!("trial {i}: {w}"))
}

fn order_ok(s: &Stat, lo: f64, hi: f64) -> bool {
    s.count > 0 && s.non_finite == 0 && (lo..=hi).contains(&s.mean())
}

/// Judge a (merged) partial result.
pub fn report(p: &Partial) -> Report {
    let mut sections = Vec::with_capacity(CHECKS.len());
    let k = &p.kinematics;
    sections.push(Section {
        name: "kinematics",
        passed: k.trials > 0
            && k.fk_refused == 0
            && k.fk_error.max <= 1e-10
            && k.jacobian_error.max <= 1e-6,
        judged: true,
        trials: k.trials,
        figures: json!({
            "fk_round_trip_error": k.fk_error.to_json(),
            "jacobian_relative_error": k.jacobian_error.to_json(),
            "fk_refused": k.fk_refused,
            "condition_D_inv_N": k.condition.to_json(),
        }),
        thresholds: vec![
            "IK then one FK step recovers the pose to <= 1e-10 rad".into(),
            "N agrees with a central difference of IK to <= 1e-6 (relative)".into(),
            "no FK step refused".into(),
        ],
        first_failure: first_failure(&k.first_failure),
    });
    let f = &p.fk_drift;
    let geo = |logs: &[Stat; 3]| -> Vec<Value> {
        checks::DRIFT_PERIODS
            .iter()
            .zip(logs)
            .map(|(t, s)| json!({"period": t, "geometric_mean_error": s.mean().exp(), "min": s.min.exp(), "max": s.max.exp()}))
            .collect()
    };
    sections.push(Section {
        name: "fk-drift",
        passed: f.refused == 0
            && order_ok(&f.order_screw, 1.8, 2.2)
            && order_ok(&f.order_magnus, 2.6, 3.4),
        judged: true,
        trials: f.trials,
        figures: json!({
            "order_screw": f.order_screw.to_json(),
            "order_magnus": f.order_magnus.to_json(),
            "screw": geo(&f.log_error_screw),
            "magnus": geo(&f.log_error_magnus),
            "refused": f.refused,
        }),
        thresholds: vec![
            "mean fitted order of screw in [1.8, 2.2]".into(),
            "mean fitted order of magnus in [2.6, 3.4]".into(),
            "no FK step refused".into(),
        ],
        first_failure: first_failure(&f.first_failure),
    });
    let s = &p.smc;
    let map_cells: Vec<&checks::MapCell> = p.smc_map.cells.iter().flatten().collect();
    let mut smc_fig = regulation_figures(s);
    smc_fig["feasible_share_paper_z2"] = json!(share(s.ran(), s.trials));
    smc_fig["feasible_share_auto_z2"] = json!(share(s.feasible_auto, s.trials));
    smc_fig["map_cells"] = json!(map_cells.len());
    smc_fig["map_feasible_share"] = json!(share(
        map_cells.iter().filter(|c| c.feasible).count() as u64,
        map_cells.len() as u64
    ));
    smc_fig["map_converged"] = json!(map_cells.iter().filter(|c| c.converged).count());
    let map_ok = map_cells.iter().all(|c| !c.feasible || c.converged);
    sections.push(Section {
        name: "smc-theorem",
        passed: s.ran() > 0 && s.converged == s.ran() && s.left_workspace == 0 && map_ok,
        judged: true,
        trials: s.trials,
        figures: smc_fig,
        thresholds: vec![
            "starts |alpha|, |beta| <= 0.95c, |gamma| <= 0.5; disturbances below 0.8 min(k3, k4)".into(),
            "100% of the starts where eq. 24 is feasible converge (final |errors| <= max(2e-3, 2 epsilon))".into(),
            "|alpha|, |beta| <= c throughout".into(),
        ],
        first_failure: first_failure(&s.first_failure),
    });
    let m = &p.multi_pass;
    sections.push(Section {
        name: "multi-pass",
        passed: m.ran() > 0 && m.converged == m.trials && m.left_workspace == 0,
        judged: true,
        trials: m.trials,
        figures: regulation_figures(m),
        thresholds: vec![
            "starts |alpha|, |beta| <= 0.95c, |gamma| <= 1; disturbances below 0.8 min(k3, k4)"
                .into(),
            "100% converge within |alpha|, |beta| <= c".into(),
        ],
        first_failure: first_failure(&m.first_failure),
    });
    let d = &p.discontinuous;
    let mut disc_fig = regulation_figures(d);
    disc_fig["beta_residual"] = d.beta_residual.to_json();
    disc_fig["beta_residual_median"] = json!(d.beta_histogram.quantile(0.5));
    disc_fig["beta_residual_p95"] = json!(d.beta_histogram.quantile(0.95));
    disc_fig["beta_residual_histogram"] = json!(d.beta_histogram);
    sections.push(Section {
        name: "discontinuous",
        passed: d.ran() > 0 && d.converged == d.ran() && d.beta_residual.non_finite == 0 && d.beta_residual.max <= 0.5,
        judged: true,
        trials: d.trials,
        figures: disc_fig,
        thresholds: vec![
            "starts 0.05 <= |alpha| <= 0.95, |beta| <= 0.95, |gamma| <= 0.5 whose nominal transient keeps |beta| < 1.2 (else infeasible); sine disturbance <= 0.2".into(),
            "|alpha|, |gamma| end below 1e-3 in 100% of the runs".into(),
            "beta's residual over the last 5 s is bounded (<= 0.5 rad); its distribution is reported".into(),
        ],
        first_failure: first_failure(&d.first_failure),
    });
    let r = &p.robot;
    let mut robot_fig = regulation_figures(r);
    robot_fig["max_estimate_error"] = r.estimate_error.to_json();
    robot_fig["limb_min"] = r.limb_min.to_json();
    robot_fig["limb_max"] = r.limb_max.to_json();
    robot_fig["outside_stroke"] = json!(r.outside_stroke);
    sections.push(Section {
        name: "robot-loop",
        passed: r.ran() > 0
            && r.converged == r.ran()
            && r.outside_stroke == 0
            && r.estimate_error.max <= 1e-3,
        judged: true,
        trials: r.trials,
        figures: robot_fig,
        thresholds: vec![
            "robot plant, magnus FK, 1 um quantisation, 1e-7 m noise; smc-theorem draws".into(),
            "100% of the feasible starts converge (final |errors| <= max(2e-3, 2 epsilon) + 1e-3)"
                .into(),
            "estimate error <= 1e-3 rad; every limb inside its stroke".into(),
        ],
        first_failure: first_failure(&r.first_failure),
    });
    let tr = &p.tracking;
    let pvr = p.plan_vs_regulator.as_ref();
    let plan_beats_paper = pvr.is_some_and(|v| {
        v.tracking_error_at_t <= 1e-3
            && v.tracking_chattering <= checks::TRACKING_MAX_SIGN_CHANGES
            && v.tracking_time
                .zip(v.regulator_time)
                .is_some_and(|(a, b)| a < b)
    });
    sections.push(Section {
        name: "tracking",
        passed: tr.found > 0 && tr.passed == tr.found && tr.left_workspace == 0 && plan_beats_paper,
        judged: true,
        trials: tr.trials,
        figures: json!({
            "plans_found_share": share(tr.found, tr.trials),
            "plans_found_within_6s_share": share(tr.found_in_time, tr.trials),
            "tracked_within_1e-3": tr.passed,
            "left_workspace": tr.left_workspace,
            "error_at_T": tr.error_at_t.to_json(),
            "shortest_time": tr.shortest_time.to_json(),
            "plan_time": tr.plan_time.to_json(),
            "extra_v2_sign_changes": tr.extra_sign_changes.to_json(),
            "tracking_effort": tr.effort.to_json(),
            "tracking_chattering": tr.chattering.to_json(),
            "regulator_time_to_converge": tr.regulator_time.to_json(),
            "regulator_effort": tr.regulator_effort.to_json(),
            "regulator_chattering": tr.regulator_chattering.to_json(),
            "faster_than_regulator_share": share(tr.faster_than_regulator, tr.found),
            "plan_track_vs_paper_smc": pvr,
        }),
        thresholds: vec![
            "start and goal |alpha|, |beta| <= 0.95, |gamma| <= 1; plan in 6 s, else in 1.5 x the shortest time; chain plant, d = 0.2 sin t".into(),
            format!("every found plan is tracked to <= 1e-3 rad at T inside the bounds, v2 changing sign at most {} times a second", checks::TRACKING_MAX_SIGN_CHANGES),
            "regulator for comparison: multi-pass SMC on the same pair".into(),
            "plan-track (6 s plan from the paper's start) reaches the 0.01 rad band before paper-smc, within 1e-3 rad at T and without chattering".into(),
        ],
        first_failure: first_failure(&tr.first_failure),
    });
    let ca = &p.calibration;
    sections.push(Section {
        name: "calibration",
        passed: ca.trials > 0
            && ca.failed_fits == 0
            && ca.max_normalized_error.count == ca.trials
            && ca.max_normalized_error.max <= checks::CALIBRATION_MAX_SIGMAS
            && ca.closed_loop_after.count == ca.trials
            && ca.closed_loop_after.max <= checks::CALIBRATION_CLOSED_LOOP,
        judged: true,
        trials: ca.trials,
        figures: json!({
            "failed_fits": ca.failed_fits,
            "fits_with_warnings": ca.warned,
            "max_normalized_error": ca.max_normalized_error.to_json(),
            "max_abs_error_m": ca.max_abs_error.to_json(),
            "rms_residual_before_m": ca.rms_before.to_json(),
            "rms_residual_after_m": ca.rms_after.to_json(),
            "closed_loop_error_nominal": ca.closed_loop_before.to_json(),
            "closed_loop_error_calibrated": ca.closed_loop_after.to_json(),
            "estimate_error_nominal": ca.estimate_error_before.to_json(),
            "estimate_error_calibrated": ca.estimate_error_after.to_json(),
            "ten_times_closer_share": share(ca.ten_times_closer, ca.trials),
        }),
        thresholds: vec![
            "joints +-4 mm and offsets +-1 mm off; 300 poses; reading noise 2e-6..2e-5 m, angle noise 2e-5..2e-4 rad".into(),
            format!("every parameter within {} of its own standard deviations of the truth", checks::CALIBRATION_MAX_SIGMAS),
            format!("robot-smc-miscalibrated with the fitted geometry ends within {} rad of the goal", checks::CALIBRATION_CLOSED_LOOP),
        ],
        first_failure: first_failure(&ca.first_failure),
    });
    let det = p.determinism.as_ref();
    sections.push(Section {
        name: "determinism",
        passed: det.is_some_and(|d| d.identical),
        judged: true,
        trials: det.map_or(0, |d| d.trials),
        figures: json!({ "identical_on_1_and_2_threads": det.map(|d| d.identical) }),
        thresholds: vec!["the same seed gives the same bytes on 1 and 2 threads".into()],
        first_failure: None,
    });
    let t = p.throughput.as_ref();
    sections.push(Section {
        name: "throughput",
        passed: t.is_some_and(|t| t.trials_per_second() >= 300.0 && t.speedup() >= 1.8),
        judged: !p.quick && t.is_some(),
        trials: t.map_or(0, |t| t.trials),
        figures: json!({
            "trials_per_second_2_threads": t.map(Throughput::trials_per_second),
            "trials_per_second_1_thread": t.map(|t| t.trials as f64 / t.seconds_1),
            "speedup_1_to_2_threads": t.map(Throughput::speedup),
        }),
        thresholds: vec![
            "paper-smc (20 s, 1 ms, chain plant): >= 300 trials/s on 2 threads".into(),
            "speed-up >= 1.8 from 1 to 2 threads (not judged in --quick mode)".into(),
        ],
        first_failure: None,
    });
    Report {
        passed: sections.iter().all(|s| s.passed || !s.judged),
        seed: p.seed,
        samples: p.samples,
        quick: p.quick,
        scenario: p.base.clone(),
        fault: p.fault,
        trials_per_second: t.map(Throughput::trials_per_second),
        sections,
        timing_note: "trials_per_second and the throughput section are wall-clock measurements; every other figure is bit-identical for a given seed and sample count, whatever the thread count or sharding",
    }
}

impl Report {
    /// The report as Markdown: a summary table, then each section's figures.
    pub fn to_markdown(&self) -> String {
        let mut md = String::new();
        md.push_str(&format!(
            "# nswrist validation: {}\n\nseed {}, samples {}, base scenario `{}`{}{}\n\n",
            if self.passed { "PASSED" } else { "FAILED" },
            self.seed,
            self.samples,
            self.scenario,
            if self.quick { ", quick" } else { "" },
            self.fault
                .map(|f| format!(
                    ", injected fault `{}`",
                    serde_json::to_value(f)
                        .ok()
                        .and_then(|v| v.as_str().map(String::from))
                        .unwrap_or_default()
                ))
                .unwrap_or_default(),
        ));
        md.push_str("| check | result | trials | thresholds |\n|---|---|---|---|\n");
        for s in &self.sections {
            let verdict = match (s.passed, s.judged) {
                (true, _) => "pass",
                (false, true) => "**FAIL**",
                (false, false) => "below target (not judged)",
            };
            md.push_str(&format!(
                "| {} | {} | {} | {} |\n",
                s.name,
                verdict,
                s.trials,
                s.thresholds.join("; ").replace('|', "\\|")
            ));
        }
        for s in &self.sections {
            md.push_str(&format!("\n## {}\n\n", s.name));
            if let Some(f) = &s.first_failure {
                md.push_str(&format!("First failure: {f}\n\n"));
            }
            md.push_str("```json\n");
            md.push_str(&serde_json::to_string_pretty(&s.figures).unwrap_or_default());
            md.push_str("\n```\n");
        }
        md.push_str(&format!("\n{}.\n", self.timing_note));
        md
    }
}

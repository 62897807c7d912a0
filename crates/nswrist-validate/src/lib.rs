//! Seeded, rayon-parallel Monte Carlo validation of the claims of `nswrist`: the
//! kinematics, the FK drift orders, the sliding-mode Theorem, the laws beyond the paper,
//! the robot loop, calibration and determinism; throughput is reported, never judged.
//!
//! A validation is a registry of checks ([`checks::REGISTRY`]). A check ([`Check`]) says
//! how many trials it runs, what one trial does with its own seeded stream
//! ([`trial::stream`]`(seed, stream id, index)`, the stream id being the check's position
//! in the registry), and how the merged accumulator is judged into a report [`Section`].
//! Trials run in parallel in fixed chunks and fold into the check's accumulator, whose
//! merge ([`stats::Merge`]) is exact ([`stats::ExactSum`], counts, extremes, histograms).
//! Thresholds are typed constants ([`check::AtMost`], [`check::Within`]) read both by the
//! judge and by the section's text.
//!
//! # Invariants
//! - The [`Partial`] result, and the report made from it, are bit-identical for a given
//!   seed and sample count whatever the thread count and however the trials are split
//!   into shards (`--shard I/N`); only the wall-clock figures of `throughput` vary.
//! - Aggregation is streaming: trials are run in batches of fixed size and folded into
//!   fixed-size accumulators, so memory does not grow with the number of trials.
//! - [`Config`] knows nothing of any check; the report and the figures ([`plots`]) are
//!   made by iterating the registry.
//! - A check passes or fails on thresholds stated in its report section; wall-clock
//!   figures never fail a validation.
//!
//! # Design decisions
//! Sums are accumulated as integers of 1e-15 ([`stats::ExactSum`]) rather than as f64:
//! floating-point addition is not associative, so an f64 sum would depend on how rayon
//! split the work and the report could not be bit-identical across thread counts and
//! shards. A quantum of 1e-15 is far below every reported figure.
//!
//! The registry holds checks as [`check::Entry`] trait objects, which store accumulators
//! as JSON: a partial result of any set of checks is then one serialisable value, and
//! merging or judging it needs no code that names a check.
//!
//! # Adding a check
//! Write `checks/<name>.rs` with a unit struct implementing [`Check`] (its accumulator
//! declared with [`accumulator!`], its thresholds as constants), and append
//! `<name>::<Struct>,` to the `registry!` list in `checks/mod.rs` (that one line also
//! declares the module). Appending keeps the stream ids, hence the results, of every
//! other check; the report, the merge and the figures need no other change.
//!
//! # Contents
//! - [`Config`], [`run`], [`merge`], [`report`], [`plots`]: the driver.
//! - [`check`]: the [`Check`] trait, thresholds and figure series.
//! - [`checks`]: the checks and their registry.
//! - [`Report`]: the JSON and Markdown report.
#![deny(missing_docs)]

pub mod check;
pub mod checks;
mod ode;
pub mod stats;
pub mod trial;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use nswrist_sim::{Scenario, Simulation};

pub use check::Check;
use check::Plot;
use checks::REGISTRY;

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
    /// The base number of trials; each check scales it ([`Check::trials`]).
    pub samples: u64,
    /// The seed of every stream.
    pub seed: u64,
    /// Quick mode: a short `throughput` timing.
    pub quick: bool,
    /// The part of the trials to run.
    pub shard: Shard,
    /// The base scenario: geometry, gains, goal, duration and sample time.
    pub base: Scenario,
    /// A fault to inject, if any.
    pub fault: Option<Fault>,
    /// Cells per side of the (α, γ) start map of `smc-theorem`.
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
}

/// One check's accumulated result, stored as JSON (see [`check::Entry`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CheckResult {
    /// The check's name.
    pub check: String,
    /// Its accumulator.
    pub acc: Value,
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
    /// The shards folded in so far (indices).
    pub shards: Vec<u64>,
    /// The number of shards of the run.
    pub shard_count: u64,
    /// The base scenario's name.
    pub base: String,
    /// The injected fault.
    pub fault: Option<Fault>,
    /// Cells per side of the start map.
    pub map_side: usize,
    /// Whether wall-clock timing ran.
    pub timing: bool,
    /// One result per check, in registry order.
    pub results: Vec<CheckResult>,
}

/// Progress: (check, trials done, trials in all), called from the worker threads after
/// each chunk (so possibly out of order: keep the largest count).
pub type Progress<'a> = &'a (dyn Fn(&str, u64, u64) + Sync);

/// Run the first `n` trials owned by the shard, in parallel, folding exactly.
pub(crate) fn drive<C: Check>(
    check: &C,
    cfg: &Config,
    id: u64,
    n: u64,
    progress: Progress<'_>,
) -> C::Acc {
    use stats::Merge;
    use std::sync::atomic::{AtomicU64, Ordering};
    let mut total = C::Acc::default();
    let done = AtomicU64::new(0);
    let mut start = 0;
    progress(C::NAME, 0, n);
    while start < n {
        let end = (start + CHUNK * BATCH).min(n);
        let chunks: Vec<(u64, u64)> = (start..end)
            .step_by(CHUNK as usize)
            .map(|a| (a, (a + CHUNK).min(end)))
            .collect();
        let parts: Vec<C::Acc> = chunks
            .into_par_iter()
            .map(|(a, b)| {
                let mut acc = C::Acc::default();
                for i in (a..b).filter(|&i| cfg.shard.owns(i)) {
                    let mut rng = trial::stream(cfg.seed, id, i);
                    acc.merge(&check.trial(cfg, i, &mut rng));
                }
                // Progress per chunk, so long batches still report (the count only).
                progress(
                    C::NAME,
                    done.fetch_add(b - a, Ordering::Relaxed) + (b - a),
                    n,
                );
                acc
            })
            .collect();
        for p in &parts {
            total.merge(p);
        }
        start = end;
    }
    total
}

pub(crate) fn pool(threads: usize) -> Result<rayon::ThreadPool, ValidateError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| ValidateError::InvalidParameter {
            parameter: "threads",
            reason: e.to_string(),
        })
}

/// The total number of trials of `cfg` over every check (for progress and ETA).
pub fn total_trials(cfg: &Config) -> u64 {
    REGISTRY.iter().map(|e| e.trials(cfg)).sum()
}

/// Run every check of `cfg` (its shard of them), on the current rayon pool.
///
/// # Errors
/// [`ValidateError`] if the base scenario is refused or a result cannot be stored.
pub fn run(cfg: &Config, progress: Progress<'_>) -> Result<Partial, ValidateError> {
    Simulation::new(&cfg.base, nswrist_sim::Record::Summary)?;
    let mut results = Vec::with_capacity(REGISTRY.len());
    for (id, entry) in REGISTRY.iter().enumerate() {
        results.push(CheckResult {
            check: entry.name().into(),
            acc: entry.run(cfg, id as u64, entry.trials(cfg), progress)?,
        });
    }
    Ok(Partial {
        seed: cfg.seed,
        samples: cfg.samples,
        quick: cfg.quick,
        shards: vec![cfg.shard.index],
        shard_count: cfg.shard.count,
        base: cfg.base.name.clone(),
        fault: cfg.fault,
        map_side: cfg.map_side,
        timing: cfg.timing,
        results,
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
    let settings = |p: &Partial| {
        (
            p.seed,
            p.samples,
            p.quick,
            p.shard_count,
            p.base.clone(),
            p.fault,
            p.map_side,
            p.timing,
            p.results
                .iter()
                .map(|r| r.check.clone())
                .collect::<Vec<_>>(),
        )
    };
    let mut total = first.clone();
    for p in rest {
        if settings(p) != settings(&total) {
            return Err(ValidateError::Mismatch(format!(
                "shard {:?} was run with other settings (seed, samples, quick, shard count, scenario, fault, map side, timing or checks)",
                p.shards
            )));
        }
        if let Some(s) = p.shards.iter().find(|s| total.shards.contains(s)) {
            return Err(ValidateError::Mismatch(format!("shard {s} is given twice")));
        }
        total.shards.extend(&p.shards);
        for (t, r) in total.results.iter_mut().zip(&p.results) {
            let Some((_, entry)) = checks::find(&t.check) else {
                return Err(ValidateError::Mismatch(format!(
                    "unknown check `{}`",
                    t.check
                )));
            };
            t.acc = entry.merge(&t.acc, &r.acc)?;
        }
    }
    total.shards.sort_unstable();
    Ok(total)
}

/// One section of the report.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Section {
    /// The check's name.
    pub name: &'static str,
    /// Whether it passed.
    pub passed: bool,
    /// Whether it counts towards the verdict (wall-clock sections do not).
    pub judged: bool,
    /// Trials it ran.
    pub trials: u64,
    /// Its figures.
    pub figures: Value,
    /// Its thresholds, as text.
    pub thresholds: Vec<String>,
    /// The first failing trial, if any.
    pub first_failure: Option<String>,
    /// The first failing trial's scenario file ([`stats::Repro::Scenario`]), for the
    /// checks whose trial is a simulation run; absent from the JSON when none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_failure_scenario: Option<String>,
    /// The first failing trial's inputs ([`stats::Repro::Inputs`]) for the other checks:
    /// `nswrist` commands, or values; absent from the JSON when none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_failure_inputs: Option<String>,
}

impl Section {
    /// A section with only the failure fields set, from a check's first failure: a judge
    /// completes it with `..Section::failure(&acc.first_failure)`.
    pub fn failure(first: &stats::FirstFailure) -> Self {
        let (scenario, inputs) = match first.repro() {
            Some(stats::Repro::Scenario(s)) => (Some(s.clone()), None),
            Some(stats::Repro::Inputs(i)) => (None, Some(i.clone())),
            None => (None, None),
        };
        Self {
            first_failure: first.text(),
            first_failure_scenario: scenario,
            first_failure_inputs: inputs,
            ..Self::default()
        }
    }

    /// The verdict as a word: `pass`, `FAIL`, or for a section not judged `reported (not
    /// judged)` or `not run (not judged)`.
    pub fn verdict(&self) -> &'static str {
        match (self.passed, self.judged) {
            (true, true) => "pass",
            (false, true) => "FAIL",
            (true, false) => "reported (not judged)",
            (false, false) => "not run (not judged)",
        }
    }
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
    /// The sections, in registry order.
    pub sections: Vec<Section>,
    /// Which figures are wall-clock measurements (all others are bit-reproducible).
    pub timing_note: &'static str,
}

/// The stored result of a registry entry, if the partial has one.
fn result_of<'a>(p: &'a Partial, name: &str) -> Option<&'a Value> {
    p.results.iter().find(|r| r.check == name).map(|r| &r.acc)
}

/// Judge a (merged) partial result: one section per registry entry, in order.
pub fn report(p: &Partial) -> Report {
    let sections: Vec<Section> = REGISTRY
        .iter()
        .map(|e| match result_of(p, e.name()) {
            Some(acc) => e.judge(acc),
            None => Section {
                name: e.name(),
                judged: true,
                first_failure: Some("the partial result has no result of this check".into()),
                ..Section::default()
            },
        })
        .collect();
    Report {
        passed: sections.iter().all(|s| s.passed || !s.judged),
        seed: p.seed,
        samples: p.samples,
        quick: p.quick,
        scenario: p.base.clone(),
        fault: p.fault,
        sections,
        timing_note: "the throughput section is a wall-clock measurement, reported and never judged; every other figure is bit-identical for a given seed and sample count, whatever the thread count or sharding",
    }
}

/// The figures of a (merged) partial result, one entry per figure file in registry order
/// of first appearance, with every check's series for it.
pub fn plots(p: &Partial) -> Vec<(check::Figure, Vec<Plot>)> {
    let mut figures: Vec<(check::Figure, Vec<Plot>)> = Vec::new();
    for e in REGISTRY.iter() {
        let Some(acc) = result_of(p, e.name()) else {
            continue;
        };
        for plot in e.plots(acc) {
            match figures
                .iter_mut()
                .find(|(f, _)| f.file == plot.figure().file)
            {
                Some((_, series)) => series.push(plot),
                None => figures.push((*plot.figure(), vec![plot])),
            }
        }
    }
    figures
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
            let verdict = match s.verdict() {
                "FAIL" => "**FAIL**",
                v => v,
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
            if let Some(toml) = &s.first_failure_scenario {
                md.push_str(&format!(
                    "The failing trial's scenario (`nswrist simulate --scenario FILE` reruns it):\n\n```toml\n{}\n```\n\n",
                    toml.trim_end()
                ));
            }
            if let Some(inputs) = &s.first_failure_inputs {
                md.push_str(&format!(
                    "The failing trial's inputs:\n\n```sh\n{}\n```\n\n",
                    inputs.trim_end()
                ));
            }
            md.push_str("```json\n");
            md.push_str(&serde_json::to_string_pretty(&s.figures).unwrap_or_default());
            md.push_str("\n```\n");
        }
        md.push_str(&format!("\n{}.\n", self.timing_note));
        md
    }
}

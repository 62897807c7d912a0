//! Seeded, rayon-parallel Monte Carlo validation of the claims of `nswrist`: the
//! kinematics, the FK drift orders, the sliding-mode Theorem, the laws beyond the paper,
//! the robot loop, calibration, determinism, and every regulation law against the sample
//! period (`sampling`: orders in Ts, the chattering-free laws' claims); throughput is
//! reported, never judged.
//!
//! Equation, Theorem and Remark numbers refer to *Motion Control of an Underactuated
//! Parallel Robot with First Order Nonholonomic Constraint*, the paper nswrist implements
//! (with the project's errata applied).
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
//! - [`eta`]: the time left of a run, each check weighed by its cost per trial.
//!
//! # A first check
//! One check of the registry, run and judged on its own (what `nswrist validate` does for
//! each): `kinematics` compares one FK step with the true pose and eq. 9 with a central
//! difference at 5 × 200 random poses.
//!
//! ```
//! use nswrist_validate::{Config, checks};
//! let cfg = Config::new(200, 1).unwrap();
//! let (id, check) = checks::find("kinematics").unwrap();
//! let trials = check.trials(&cfg);
//! let section = check.judge(&check.run(&cfg, id, trials, &|_, _, _| {}).unwrap());
//! assert!(section.passed, "{:?}", section.first_failure);
//! assert_eq!((section.name, section.trials), ("kinematics", 1000));
//! // The same seed gives the same figures, to the bit.
//! let again = check.judge(&check.run(&cfg, id, trials, &|_, _, _| {}).unwrap());
//! assert_eq!(section.figures, again.figures);
//! ```
#![deny(missing_docs)]

pub mod check;
pub mod checks;
pub mod eta;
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

/// The largest base sample count accepted: 100 times the documented 10⁵ run (whose
/// regulation checks alone take minutes), and far from any overflow of the trial counts.
pub const MAX_SAMPLES: u64 = 10_000_000;

/// The most shards a run is split into, and the shard type it shares with the workspace
/// analysis.
pub use nswrist_geometry::{MAX_SHARDS, Shard};

/// The cells per side of the `smc-theorem` start map accepted (25 by default, 11 quick).
pub const MAP_SIDES: std::ops::RangeInclusive<usize> = 2..=101;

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
    /// A file that does not read as a partial result: serde's reason names the field.
    #[error("{origin}: not a partial validation result: {reason}")]
    NotPartial {
        /// The file (or the position among the partials).
        origin: String,
        /// What is wrong, e.g. "missing field `digest` at line 1 column 30".
        reason: String,
    },
    /// A partial result refused by a merge: the file, the field at fault and why.
    #[error("{origin}: `{field}` {reason}")]
    Partial {
        /// The file (or the position among the partials) the result came from.
        origin: String,
        /// The field at fault, e.g. `shards` or `results[2].trials`.
        field: String,
        /// What is wrong.
        reason: String,
    },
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

/// A fault a unit test of this crate injects into the one thing a check guards, to show
/// that the check fails under it (and passes without it). No run outside these tests can
/// set one: [`Config`] holds it only under `cfg(test)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) enum Sabotage {
    /// `kinematics`: the one-step FK estimate turned by 1e-8 rad about the base z axis.
    FkEstimateOff,
    /// `kinematics`: the limb rates of N scaled by 1 + 1e-5.
    JacobianScaled,
    /// `fk-drift`: the magnus method without its vertical (Magnus) term, i.e. screw.
    MagnusTermDropped,
    /// `multi-pass`: one pass of the paper's law with z2* = +|z2*| instead of the passes.
    OnePassOnly,
    /// `tracking`: the tracking law without its integral action (ki = 0).
    TrackingWithoutIntegral,
    /// `calibration`: the fit's result replaced by the nominal layout it started from.
    CalibrationSkipped,
    /// `determinism`: every trial's stream seeded with the thread count as well.
    ThreadDependentStream,
    /// `planning`: the energy plan's replay 1e-8 rad off eq. 16.
    EnergyPlanOffConstraint,
    /// `margins`: the predictive filter assumes the drives have no delay.
    FilterIgnoresDriveDelay,
    /// `sampling`: the super-twisting column runs the first-order sign law instead.
    TwistIsSign,
}

/// Parse the shard `I/N` of a run ([`Shard::parse`]).
///
/// # Errors
/// [`ValidateError::InvalidParameter`] naming `shard`.
///
/// # Example
/// ```
/// let shard = nswrist_validate::parse_shard("2/8").unwrap();
/// assert_eq!(shard.share(100), 13);
/// assert!(nswrist_validate::parse_shard("8/8").is_err());
/// ```
pub fn parse_shard(text: &str) -> Result<Shard, ValidateError> {
    Shard::parse(text).map_err(|fault| ValidateError::InvalidParameter {
        parameter: "shard",
        reason: format!("{fault} (expected I/N with 0 <= I < N, got `{text}`)"),
    })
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
    /// The unit tests' injected fault.
    #[cfg(test)]
    pub(crate) sabotage: Option<Sabotage>,
}

impl Config {
    /// A configuration on the paper's sliding-mode scenario.
    ///
    /// # Errors
    /// [`ValidateError::InvalidParameter`] for zero samples.
    pub fn new(samples: u64, seed: u64) -> Result<Self, ValidateError> {
        let cfg = Self {
            samples,
            seed,
            quick: false,
            shard: Shard::WHOLE,
            base: Scenario::builtin("paper-smc")?,
            fault: None,
            map_side: 25,
            timing: true,
            #[cfg(test)]
            sabotage: None,
        };
        cfg.check()?;
        Ok(cfg)
    }

    /// Whether a unit test injected `fault` (never outside this crate's tests).
    pub(crate) fn sabotaged(&self, fault: Sabotage) -> bool {
        #[cfg(test)]
        return self.sabotage == Some(fault);
        #[cfg(not(test))]
        {
            let _ = fault;
            false
        }
    }

    /// [`Config::new`] in quick mode or not: quick takes the coarse 11 × 11 start map.
    ///
    /// # Errors
    /// As [`Config::new`].
    pub fn with_mode(samples: u64, seed: u64, quick: bool) -> Result<Self, ValidateError> {
        let mut cfg = Self::new(samples, seed)?;
        cfg.quick = quick;
        if quick {
            cfg.map_side = 11;
        }
        Ok(cfg)
    }

    /// Refuse counts out of range: `samples` in 1..=[`MAX_SAMPLES`], `map_side` in
    /// [`MAP_SIDES`], a shard with 0 ≤ index < count ≤ [`MAX_SHARDS`].
    ///
    /// # Errors
    /// [`ValidateError::InvalidParameter`] naming the field.
    pub fn check(&self) -> Result<(), ValidateError> {
        if !(1..=MAX_SAMPLES).contains(&self.samples) {
            return Err(ValidateError::InvalidParameter {
                parameter: "samples",
                reason: format!("{} is outside 1..={MAX_SAMPLES}", self.samples),
            });
        }
        if !MAP_SIDES.contains(&self.map_side) {
            return Err(ValidateError::InvalidParameter {
                parameter: "map_side",
                reason: format!(
                    "{} cells per side is outside {}..={}",
                    self.map_side,
                    MAP_SIDES.start(),
                    MAP_SIDES.end()
                ),
            });
        }
        let Shard { index, count } = self.shard;
        if count == 0 || index >= count || count > MAX_SHARDS {
            return Err(ValidateError::InvalidParameter {
                parameter: "shard",
                reason: format!("{index}/{count} is outside 0 <= I < N <= {MAX_SHARDS}"),
            });
        }
        Ok(())
    }
}

/// One check's accumulated result, stored as JSON (see [`check::Entry`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CheckResult {
    /// The check's name.
    pub check: String,
    /// The trials folded into `acc`: the indices of the check's trials that the partial's
    /// shards own ([`Shard::share`]).
    pub trials: u64,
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
    /// SHA-256 of the base scenario's TOML ([`Scenario::to_toml_string`]), hex: the
    /// geometry, gains, goal and times every trial derives from.
    pub scenario_digest: String,
    /// The injected fault.
    pub fault: Option<Fault>,
    /// Cells per side of the start map.
    pub map_side: usize,
    /// Whether wall-clock timing ran.
    pub timing: bool,
    /// One result per check, in registry order.
    pub results: Vec<CheckResult>,
    /// The shard files a merge folded in, in shard order (empty in a shard's own file).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub merged_from: Vec<MergedShard>,
    /// SHA-256 of every other field ([`Partial::content_digest`]), hex: a merge refuses a
    /// partial whose content does not match it.
    pub digest: String,
}

/// One partial result a merge folded in: where it came from and its digest.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct MergedShard {
    /// The file (or position) it was read from.
    pub origin: String,
    /// Its shards.
    pub shards: Vec<u64>,
    /// Its [`Partial::digest`].
    pub digest: String,
}

/// SHA-256 of `bytes`, as 64 lowercase hex digits.
fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest as _;
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The [`Partial::scenario_digest`] of a base scenario.
///
/// # Errors
/// [`ValidateError::Scenario`] if the scenario cannot be written as TOML.
pub fn scenario_digest(base: &Scenario) -> Result<String, ValidateError> {
    Ok(sha256_hex(base.to_toml_string()?.as_bytes()))
}

impl Partial {
    /// SHA-256 of the partial's JSON with `digest` left empty, hex. JSON objects are
    /// written with sorted keys and floats in shortest round-trip form, so a partial read
    /// back from its file gives the same digest.
    pub fn content_digest(&self) -> String {
        let mut bare = self.clone();
        bare.digest.clear();
        sha256_hex(&serde_json::to_vec(&bare).unwrap_or_default())
    }

    /// Read a partial result from the JSON text of `origin` (a file name) and check it on
    /// its own: its digest, its counts and its results ([`merge`] checks them together).
    ///
    /// # Errors
    /// [`ValidateError::NotPartial`] for text that is not a partial result;
    /// [`ValidateError::Partial`] naming `origin` and the field at fault.
    pub fn from_json(origin: &str, text: &str) -> Result<Self, ValidateError> {
        let p: Self = serde_json::from_str(text).map_err(|e| ValidateError::NotPartial {
            origin: origin.into(),
            reason: e.to_string(),
        })?;
        p.verify(origin)?;
        Ok(p)
    }

    /// The checks of [`Partial::from_json`] on a partial already read.
    fn verify(&self, origin: &str) -> Result<(), ValidateError> {
        let bad = |field: &str, reason: String| ValidateError::Partial {
            origin: origin.into(),
            field: field.into(),
            reason,
        };
        let computed = self.content_digest();
        if self.digest != computed {
            return Err(bad(
                "digest",
                format!(
                    "= {} does not match the content, whose digest is {}: the file was edited or damaged",
                    crate::short_digest(&self.digest),
                    crate::short_digest(&computed)
                ),
            ));
        }
        if !(1..=MAX_SAMPLES).contains(&self.samples) {
            return Err(bad(
                "samples",
                format!("= {} is outside 1..={MAX_SAMPLES}", self.samples),
            ));
        }
        if !MAP_SIDES.contains(&self.map_side) {
            return Err(bad(
                "map_side",
                format!(
                    "= {} is outside {}..={}",
                    self.map_side,
                    MAP_SIDES.start(),
                    MAP_SIDES.end()
                ),
            ));
        }
        if !(1..=MAX_SHARDS).contains(&self.shard_count) {
            return Err(bad(
                "shard_count",
                format!("= {} is outside 1..={MAX_SHARDS}", self.shard_count),
            ));
        }
        if self.shards.is_empty() {
            return Err(bad(
                "shards",
                "is empty: a partial holds at least one shard".into(),
            ));
        }
        for (k, &s) in self.shards.iter().enumerate() {
            if s >= self.shard_count {
                return Err(bad(
                    "shards",
                    format!(
                        "holds shard {s}, outside 0..{} (`shard_count` = {})",
                        self.shard_count, self.shard_count
                    ),
                ));
            }
            if self.shards[..k].contains(&s) {
                return Err(bad("shards", format!("holds shard {s} twice")));
            }
        }
        let names: Vec<&str> = self.results.iter().map(|r| r.check.as_str()).collect();
        let registry: Vec<&str> = REGISTRY.iter().map(|e| e.name()).collect();
        if names != registry {
            return Err(bad(
                "results",
                format!(
                    "holds {} checks ({}); a partial result holds the {} of the registry, in order: {}",
                    names.len(),
                    if names.is_empty() {
                        "none".into()
                    } else {
                        names.join(", ")
                    },
                    registry.len(),
                    registry.join(", ")
                ),
            ));
        }
        let cfg = self.counting_config()?;
        for (k, (r, entry)) in self.results.iter().zip(REGISTRY.iter()).enumerate() {
            let n = entry.trials(&cfg);
            let expected: u64 = self
                .shards
                .iter()
                .map(|&index| {
                    Shard {
                        index,
                        count: self.shard_count,
                    }
                    .share(n)
                })
                .sum();
            if r.trials != expected {
                return Err(bad(
                    &format!("results[{k}].trials"),
                    format!(
                        "= {} for `{}`, but shards {:?} of {} own {expected} of its {n} trials",
                        r.trials, r.check, self.shards, self.shard_count
                    ),
                ));
            }
            entry
                .check_acc(&r.acc)
                .map_err(|e| bad(&format!("results[{k}].acc"), format!("({}): {e}", r.check)))?;
        }
        Ok(())
    }

    /// A configuration with this partial's counts, for the checks' trial counts (which
    /// depend on the counts and the mode only, never on the base scenario).
    fn counting_config(&self) -> Result<Config, ValidateError> {
        let mut cfg = Config::new(self.samples, self.seed)?;
        cfg.quick = self.quick;
        cfg.map_side = self.map_side;
        cfg.timing = self.timing;
        cfg.fault = self.fault;
        Ok(cfg)
    }
}

/// The first 12 hex digits of a digest, for a message.
fn short_digest(d: &str) -> String {
    let shown: String = d.chars().take(12).collect();
    if d.chars().count() > 12 {
        format!("{shown}...")
    } else if shown.is_empty() {
        "(empty)".into()
    } else {
        shown
    }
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
                    let mut seed = cfg.seed;
                    if cfg.sabotaged(Sabotage::ThreadDependentStream) {
                        seed ^= rayon::current_num_threads() as u64;
                    }
                    let mut rng = trial::stream(seed, id, i);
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

/// The most trials of each check timed by [`probe_costs`].
const PROBE_TRIALS: u64 = 8;

/// Trials per probe: a check of n trials is probed on n / 64 of them (1 to
/// `PROBE_TRIALS`), so a short run spends little on its estimate.
const TRIALS_PER_PROBE: u64 = 64;

/// (name, trial indices, seconds per trial) of every check of `cfg`, in run order: the
/// weights of the progress estimate ([`eta::Eta`]). The cost is the mean of up to
/// `PROBE_TRIALS` trials spread evenly over the check's indices (its first trials can be
/// unlike the rest: starts outside a law's domain cost nothing, the start map comes last),
/// run on the current rayon pool and dropped; a check of one trial is not probed (0).
/// Wall-clock figures, never part of a result.
pub fn probe_costs(cfg: &Config) -> Vec<(String, u64, f64)> {
    let jobs: Vec<(usize, u64)> = REGISTRY
        .iter()
        .enumerate()
        .filter(|(_, e)| e.trials(cfg) > 1)
        .flat_map(|(k, e)| {
            let n = e.trials(cfg);
            let probes = (n / TRIALS_PER_PROBE).clamp(1, PROBE_TRIALS);
            (0..probes).filter_map(move |j| {
                // The owned index nearest below j·n/probes + (its share of the gap)/2.
                let at = (2 * j + 1) * n / (2 * probes);
                let index = at - at % cfg.shard.count + cfg.shard.index;
                (index < n).then_some((k, index))
            })
        })
        .collect();
    let times: Vec<(usize, f64)> = jobs
        .into_par_iter()
        .map(|(k, index)| (k, REGISTRY[k].time_trial(cfg, k as u64, index)))
        .collect();
    REGISTRY
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let mine: Vec<f64> = times.iter().filter(|(j, _)| *j == k).map(|t| t.1).collect();
            let cost = if mine.is_empty() {
                0.0
            } else {
                mine.iter().sum::<f64>() / mine.len() as f64
            };
            (e.name().to_string(), e.trials(cfg), cost)
        })
        .collect()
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
    cfg.check()?;
    Simulation::new(&cfg.base, nswrist_sim::Record::Summary)?;
    let mut results = Vec::with_capacity(REGISTRY.len());
    for (id, entry) in REGISTRY.iter().enumerate() {
        let n = entry.trials(cfg);
        results.push(CheckResult {
            check: entry.name().into(),
            trials: cfg.shard.share(n),
            acc: entry.run(cfg, id as u64, n, progress)?,
        });
    }
    let mut partial = Partial {
        seed: cfg.seed,
        samples: cfg.samples,
        quick: cfg.quick,
        shards: vec![cfg.shard.index],
        shard_count: cfg.shard.count,
        base: cfg.base.name.clone(),
        scenario_digest: scenario_digest(&cfg.base)?,
        fault: cfg.fault,
        map_side: cfg.map_side,
        timing: cfg.timing,
        results,
        merged_from: Vec::new(),
        digest: String::new(),
    };
    partial.digest = partial.content_digest();
    Ok(partial)
}

/// Fold the partial results of every shard of one run into the result of the whole run,
/// each given with its origin (a file name): what [`report`] judges.
///
/// Every partial is checked on its own ([`Partial::from_json`]: its digest, counts and
/// results), then together: the same settings (seed, samples, quick, shard count, base
/// scenario and its digest, fault, map side, timing), each shard once, and every shard
/// 0..N present. Nothing is merged unless every check passes. The result lists the
/// partials it was made from ([`Partial::merged_from`]), except for an unsharded run
/// (shard count 1), whose merge is the run itself.
///
/// # Errors
/// [`ValidateError::Partial`] naming the file and the field at fault;
/// [`ValidateError::Mismatch`] for no partial or a missing shard.
pub fn merge(parts: &[(String, Partial)]) -> Result<Partial, ValidateError> {
    let Some(((first_origin, first), rest)) = parts.split_first() else {
        return Err(ValidateError::Mismatch("no partial results given".into()));
    };
    for (origin, p) in parts {
        p.verify(origin)?;
    }
    let settings = |p: &Partial| -> [(&'static str, String); 9] {
        [
            ("seed", p.seed.to_string()),
            ("samples", p.samples.to_string()),
            ("quick", p.quick.to_string()),
            ("shard_count", p.shard_count.to_string()),
            ("base", p.base.clone()),
            ("scenario_digest", short_digest(&p.scenario_digest)),
            ("fault", format!("{:?}", p.fault)),
            ("map_side", p.map_side.to_string()),
            ("timing", p.timing.to_string()),
        ]
    };
    let reference = settings(first);
    let mut owner: Vec<(u64, &str)> = first
        .shards
        .iter()
        .map(|&s| (s, first_origin.as_str()))
        .collect();
    for (origin, p) in rest {
        for ((field, value), (_, expected)) in settings(p).iter().zip(&reference) {
            if value != expected {
                return Err(ValidateError::Partial {
                    origin: origin.clone(),
                    field: (*field).into(),
                    reason: format!(
                        "= {value} differs from {expected} in {first_origin}: the shards of one run share every setting"
                    ),
                });
            }
        }
        for &s in &p.shards {
            if let Some((_, other)) = owner.iter().find(|(t, _)| *t == s) {
                return Err(ValidateError::Partial {
                    origin: origin.clone(),
                    field: "shards".into(),
                    reason: format!("holds shard {s}, which {other} holds too"),
                });
            }
            owner.push((s, origin.as_str()));
        }
    }
    let missing: Vec<String> = (0..first.shard_count)
        .filter(|s| !owner.iter().any(|(t, _)| t == s))
        .map(|s| s.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(ValidateError::Mismatch(format!(
            "shard{} {} of {} missing: every shard 0..{} is needed for a report",
            if missing.len() == 1 { "" } else { "s" },
            missing.join(", "),
            first.shard_count,
            first.shard_count
        )));
    }
    let mut total = first.clone();
    for (_, p) in rest {
        total.shards.extend(&p.shards);
        for ((t, r), entry) in total
            .results
            .iter_mut()
            .zip(&p.results)
            .zip(REGISTRY.iter())
        {
            t.acc = entry.merge(&t.acc, &r.acc)?;
            t.trials += r.trials;
        }
    }
    total.shards.sort_unstable();
    let mut sources: Vec<MergedShard> = parts
        .iter()
        .map(|(origin, p)| MergedShard {
            origin: origin.clone(),
            shards: p.shards.clone(),
            digest: p.digest.clone(),
        })
        .collect();
    sources.sort_by_key(|m| m.shards.first().copied());
    // An unsharded run is its own whole: its report is the one `validate` writes.
    if first.shard_count > 1 {
        total.merged_from = sources;
    }
    total.digest = total.content_digest();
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
    /// Tables of figures the section reports beside `figures` (e.g. one row per law and
    /// sample period); absent from the JSON when none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub tables: Vec<Table>,
}

/// A table of a report section: a title, the column heads and the rows, as text.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Table {
    /// What the table shows.
    pub title: String,
    /// The column heads.
    pub columns: Vec<String>,
    /// The rows, each as many cells as there are columns.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// The table as Markdown: the title in bold, then a pipe table (a `|` in a cell is
    /// escaped).
    ///
    /// ```
    /// use nswrist_validate::Table;
    /// let t = Table {
    ///     title: "orders".into(),
    ///     columns: vec!["law".into(), "max |e2|".into()],
    ///     rows: vec![vec!["super-twisting-smc".into(), "1.97".into()]],
    /// };
    /// assert_eq!(
    ///     t.to_markdown(),
    ///     "**orders**\n\n| law | max \\|e2\\| |\n|---|---|\n| super-twisting-smc | 1.97 |\n"
    /// );
    /// ```
    pub fn to_markdown(&self) -> String {
        let cell = |c: &str| c.replace('|', "\\|");
        let line = |cells: &[String]| {
            let inner: Vec<String> = cells.iter().map(|c| cell(c)).collect();
            format!("| {} |\n", inner.join(" | "))
        };
        let mut md = format!("**{}**\n\n", self.title);
        md.push_str(&line(&self.columns));
        md.push_str(&format!("|{}\n", "---|".repeat(self.columns.len())));
        for r in &self.rows {
            md.push_str(&line(r));
        }
        md
    }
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
    /// The shard files a merged report was made from, with their digests (absent for a
    /// run that was not sharded).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub merged_from: Vec<MergedShard>,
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
        merged_from: p.merged_from.clone(),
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
        if !self.merged_from.is_empty() {
            md.push_str("Merged from:\n\n");
            for m in &self.merged_from {
                md.push_str(&format!(
                    "- `{}`: shard{} {:?}, SHA-256 `{}`\n",
                    m.origin,
                    if m.shards.len() == 1 { "" } else { "s" },
                    m.shards,
                    m.digest
                ));
            }
            md.push('\n');
        }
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
            for t in &s.tables {
                md.push_str(&t.to_markdown());
                md.push('\n');
            }
            md.push_str("```json\n");
            md.push_str(&serde_json::to_string_pretty(&s.figures).unwrap_or_default());
            md.push_str("\n```\n");
        }
        md.push_str(&format!("\n{}.\n", self.timing_note));
        md
    }
}

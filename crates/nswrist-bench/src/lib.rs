//! Wall-clock timings and instruction-count workloads of nswrist's hot paths: the
//! harness behind `nswrist bench` (and `simulate --bench`), whose figures BENCHMARKS.md
//! records beside the per-crate divan benches.
//!
//! - [`timings`]: the built-in scenario runs, one chain-loop and one robot-loop sample,
//!   one FK step per method, one controller step, and the Monte Carlo throughput on one
//!   and two threads. Each figure is the median of `repeats` timings; the 1- and 2-thread
//!   batches alternate, and the speed-up is the median of each round's ratio, so a host
//!   whose speed drifts moves both sides of a ratio.
//! - [`run_workload`]: times nothing. It runs one [`Workload`] `iterations` times inside
//!   [`callgrind_workload`], for the instruction counts of `.ci/suites.d/instructions.sh`
//!   (`valgrind --tool=callgrind --toggle-collect='*callgrind_workload*'`), which are
//!   repeatable where wall time is not.
//!
//! Nothing here is judged: a busy machine gives slower figures, never a failure.
//!
//! ```no_run
//! let t = nswrist_bench::timings(&nswrist_bench::Options { repeats: 3, quick: true })?;
//! for m in &t.measurements {
//!     println!("{}: {} s per {}", m.name, m.median_seconds, m.unit);
//! }
//! # Ok::<(), nswrist_bench::BenchError>(())
//! ```
#![deny(missing_docs)]

use std::time::Instant;

use nalgebra::{Rotation3, Vector2, Vector3};
use rayon::prelude::*;
use serde::Serialize;

use nswrist_control::{ControlError, Controller, HierarchicalSmc, SmcParams};
use nswrist_geometry::{Euler, Geometry};
use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, KinematicsError, limb_lengths};
use nswrist_sim::{BUILTIN, Record, Scenario, SimError, Simulation};

/// Why a timing or a workload could not run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A scenario was refused.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The estimator was refused.
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// The controller was refused.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// A thread pool could not be built.
    #[error("cannot build a thread pool of {threads}: {reason}")]
    Pool {
        /// Its threads.
        threads: usize,
        /// rayon's reason.
        reason: String,
    },
}

/// What [`timings`] measures how often.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Options {
    /// Timings per figure (at least 1); each figure is their median.
    pub repeats: u32,
    /// Short timings (few runs and steps per timing): quick but noisy.
    pub quick: bool,
}

/// The operations whose instructions `.ci/suites.d/instructions.sh` counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Workload {
    /// One `Estimator::update` (magnus FK) of a smooth 1 kHz motion.
    FkStep,
    /// One hierarchical-SMC `control` call.
    ControllerStep,
    /// One `Simulation::step` of paper-smc (chain plant), after 1000 samples.
    ChainSample,
    /// One `Simulation::step` of robot-smc, after 1000 samples.
    RobotSample,
    /// One whole 20 s paper-smc run, no trace.
    PaperSmcRun,
    /// One whole 20 s paper-discontinuous run in `mode = "continuous"` without
    /// disturbance, no trace.
    ContinuousRun,
}

/// paper-discontinuous in continuous mode without disturbance: the issue's reference run.
fn continuous_scenario() -> Result<Scenario, SimError> {
    builtin_with(
        "paper-discontinuous",
        &[("mode", "continuous"), ("disturbance.kind", "none")],
    )
}

/// Built-in `name` (never a file of that name) with `--set` overrides.
fn builtin_with(name: &str, overrides: &[(&str, &str)]) -> Result<Scenario, SimError> {
    let Some(&nswrist_sim::Builtin { toml: text, .. }) = BUILTIN.iter().find(|b| b.name == name)
    else {
        // Names the built-ins that exist.
        return Scenario::builtin(name);
    };
    let overrides: Vec<(String, String)> = overrides
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    Scenario::from_toml_str(text, name, &overrides)
}

/// One timed figure.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Measurement {
    /// What was timed.
    pub name: String,
    /// What one operation is.
    pub unit: &'static str,
    /// Operations per timing.
    pub operations: u64,
    /// Median over the timings of the seconds per operation.
    pub median_seconds: f64,
    /// 1 / median_seconds.
    pub per_second: f64,
    /// Every timing, seconds per operation.
    pub timings: Vec<f64>,
}

/// Every figure of [`timings`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Timings {
    /// Timings per figure.
    pub repeats: u32,
    /// Threads available to the process.
    pub threads: usize,
    /// The figures.
    pub measurements: Vec<Measurement>,
    /// Speed-up of the Monte Carlo throughput from one to two threads: the median over
    /// the rounds of (1-thread time / 2-thread time), the two batches of a round run one
    /// after the other.
    pub speedup_1_to_2_threads: f64,
}

/// The median (NaN for no value).
pub fn median(xs: &[f64]) -> f64 {
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Time `repeats` runs of `one` (which performs `operations` operations and returns the
/// seconds they took).
fn measure(
    name: impl Into<String>,
    unit: &'static str,
    operations: u64,
    repeats: u32,
    mut one: impl FnMut() -> Result<f64, BenchError>,
) -> Result<Measurement, BenchError> {
    let mut timings = Vec::with_capacity(repeats as usize);
    for _ in 0..repeats {
        timings.push(one()? / operations as f64);
    }
    let m = median(&timings);
    Ok(Measurement {
        name: name.into(),
        unit,
        operations,
        median_seconds: m,
        per_second: 1.0 / m,
        timings,
    })
}

fn seconds_of(f: impl FnOnce()) -> f64 {
    let start = Instant::now();
    f();
    start.elapsed().as_secs_f64()
}

/// A long run of built-in `name` advanced past its start, for timing single samples.
fn long_sim(name: &str) -> Result<Simulation, SimError> {
    let scenario = builtin_with(name, &[("duration", "1e4")])?;
    let mut sim = Simulation::new(&scenario, Record::Summary)?;
    for _ in 0..1000 {
        sim.step();
    }
    Ok(sim)
}

/// Limb lengths of a smooth motion sampled at 1 kHz, and its starting rotation.
fn smooth_motion(g: &Geometry, n: usize) -> (Rotation3<f64>, Vec<Vector2<f64>>) {
    let period = 1e-3;
    let start = Euler::new(0.3, -0.2, 0.4).rotation();
    let mut truth = start;
    let lengths = (0..n)
        .map(|k| {
            let t = (k as f64 + 0.5) * period;
            let omega = Vector3::new(0.3 * (0.7 * t).sin(), 0.2 * (1.1 * t).cos(), 0.0);
            truth = Rotation3::new(omega * period) * truth;
            limb_lengths(g, &truth)
        })
        .collect();
    (start, lengths)
}

fn pool(threads: usize) -> Result<rayon::ThreadPool, BenchError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| BenchError::Pool {
            threads,
            reason: e.to_string(),
        })
}

/// The median wall time, s, of `n` whole runs of `scenario` without a trace (the
/// scenario is built before each timing starts).
///
/// # Errors
/// [`BenchError::Sim`] when the scenario is refused.
pub fn median_run_seconds(scenario: &Scenario, n: usize) -> Result<f64, BenchError> {
    let mut times = Vec::with_capacity(n);
    for _ in 0..n {
        let sim = Simulation::new(scenario, Record::Summary)?;
        times.push(seconds_of(|| {
            std::hint::black_box(sim.run());
        }));
    }
    Ok(median(&times))
}

/// Every timing (see the [crate] documentation).
///
/// # Errors
/// [`BenchError`] when a built-in scenario, the estimator, the controller or a thread
/// pool is refused.
pub fn timings(options: &Options) -> Result<Timings, BenchError> {
    let r = options.repeats.max(1);
    let (steps, runs) = if options.quick { (200, 8) } else { (5000, 200) };
    let mut out = Vec::new();
    for &nswrist_sim::Builtin { name, .. } in BUILTIN {
        let scenario = Scenario::builtin(name)?;
        Simulation::new(&scenario, Record::Summary)?;
        out.push(measure(format!("run {name}"), "run", 1, r, || {
            let sim = Simulation::new(&scenario, Record::Summary)?;
            Ok(seconds_of(|| {
                std::hint::black_box(sim.run());
            }))
        })?);
    }
    let continuous = continuous_scenario()?;
    out.push(measure(
        "run paper-discontinuous, mode = continuous, no disturbance".to_string(),
        "run",
        1,
        r,
        || {
            let sim = Simulation::new(&continuous, Record::Summary)?;
            Ok(seconds_of(|| {
                std::hint::black_box(sim.run());
            }))
        },
    )?);
    for name in ["paper-smc", "robot-smc"] {
        let mut sim = long_sim(name)?;
        out.push(measure(
            format!("{name} sample"),
            "sample",
            steps,
            r,
            || {
                Ok(seconds_of(|| {
                    for _ in 0..steps {
                        std::hint::black_box(sim.step());
                    }
                }))
            },
        )?);
    }
    let g = Geometry::default();
    let (start, lengths) = smooth_motion(&g, steps as usize);
    for method in FkMethod::ALL {
        out.push(measure(
            format!("FK step ({method})"),
            "step",
            steps,
            r,
            || {
                let mut est =
                    Estimator::new(g.clone(), start, method, EstimatorOptions::default())?;
                let t = Instant::now();
                for l in &lengths {
                    std::hint::black_box(est.update(l)?);
                }
                Ok(t.elapsed().as_secs_f64())
            },
        )?);
    }
    let poses = controller_poses(steps as usize);
    out.push(measure(
        "controller step (hierarchical SMC)",
        "step",
        steps,
        r,
        || {
            let mut c = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), 1e-3)?;
            let t = Instant::now();
            for (k, q) in poses.iter().enumerate() {
                // An error (a start outside eq. 24's domain) is a result to time too.
                let _ = std::hint::black_box(c.control(k as f64 * 1e-3, q));
            }
            Ok(t.elapsed().as_secs_f64())
        },
    )?);
    let scenario = Scenario::builtin("paper-smc")?;
    let pools = [pool(1)?, pool(2)?];
    // One batch on 1 thread, then one on 2, alternated: each round's ratio compares two
    // timings taken moments apart, so a machine whose speed drifts (a shared host) moves
    // both; the speed-up is the median of the rounds' ratios.
    let mut timings = [Vec::new(), Vec::new()];
    for _ in 0..r {
        for (times, p) in timings.iter_mut().zip(&pools) {
            let seconds = seconds_of(|| {
                p.install(|| {
                    (0..runs).into_par_iter().for_each(|_| {
                        if let Ok(sim) = Simulation::new(&scenario, Record::Summary) {
                            std::hint::black_box(sim.run());
                        }
                    });
                });
            });
            times.push(seconds / runs as f64);
        }
    }
    let ratios: Vec<f64> = timings[0]
        .iter()
        .zip(&timings[1])
        .map(|(one, two)| one / two)
        .collect();
    for (times, threads) in timings.into_iter().zip([1, 2]) {
        let m = median(&times);
        out.push(Measurement {
            name: format!(
                "Monte Carlo trials, {threads} thread{}",
                if threads == 1 { "" } else { "s" }
            ),
            unit: "paper-smc run",
            operations: runs,
            median_seconds: m,
            per_second: 1.0 / m,
            timings: times,
        });
    }
    Ok(Timings {
        repeats: r,
        threads: rayon::current_num_threads(),
        measurements: out,
        speedup_1_to_2_threads: median(&ratios),
    })
}

/// Poses along a straight approach to the goal, for the controller steps.
fn controller_poses(n: usize) -> Vec<Euler> {
    (0..n)
        .map(|k| {
            let s = k as f64 / n as f64;
            Euler::new(0.8 * (1.0 - s), 0.3 * (1.0 - s), 0.2 * (1.0 - s))
        })
        .collect()
}

/// The function whose instructions callgrind counts (`--toggle-collect`): `iterations`
/// calls of `operation`, and nothing else.
#[inline(never)]
pub fn callgrind_workload(iterations: u32, operation: &mut dyn FnMut()) {
    for _ in 0..iterations {
        operation();
    }
}

/// Set `workload` up, then run it `iterations` times inside [`callgrind_workload`].
///
/// # Errors
/// [`BenchError`] when its setup is refused, or an FK step fails.
pub fn run_workload(workload: Workload, iterations: u32) -> Result<(), BenchError> {
    let n = iterations as usize;
    match workload {
        Workload::FkStep => {
            let g = Geometry::default();
            let (start, lengths) = smooth_motion(&g, n);
            let mut est = Estimator::new(g, start, FkMethod::Magnus, EstimatorOptions::default())?;
            let mut steps = lengths.iter();
            let mut failed = None;
            callgrind_workload(iterations, &mut || {
                if let Some(l) = steps.next() {
                    if let Err(e) = est.update(l) {
                        failed = Some(e);
                    }
                }
            });
            if let Some(e) = failed {
                return Err(e.into());
            }
        }
        Workload::ControllerStep => {
            let poses = controller_poses(n);
            let mut c = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), 1e-3)?;
            let mut k = 0;
            callgrind_workload(iterations, &mut || {
                if let Some(q) = poses.get(k) {
                    let _ = std::hint::black_box(c.control(k as f64 * 1e-3, q));
                }
                k += 1;
            });
        }
        Workload::ChainSample | Workload::RobotSample => {
            let name = if workload == Workload::ChainSample {
                "paper-smc"
            } else {
                "robot-smc"
            };
            let mut sim = long_sim(name)?;
            callgrind_workload(iterations, &mut || {
                std::hint::black_box(sim.step());
            });
        }
        Workload::PaperSmcRun | Workload::ContinuousRun => {
            let scenario = if workload == Workload::PaperSmcRun {
                Scenario::builtin("paper-smc")?
            } else {
                continuous_scenario()?
            };
            let mut sims = (0..n)
                .map(|_| Simulation::new(&scenario, Record::Summary))
                .collect::<Result<Vec<_>, _>>()?;
            callgrind_workload(iterations, &mut || {
                if let Some(sim) = sims.pop() {
                    std::hint::black_box(sim.run());
                }
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn the_median_of_odd_even_and_no_values() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(median(&[]).is_nan());
    }

    #[test]
    fn every_workload_sets_up_and_runs() {
        for w in [
            Workload::FkStep,
            Workload::ControllerStep,
            Workload::ChainSample,
            Workload::RobotSample,
            Workload::PaperSmcRun,
            Workload::ContinuousRun,
        ] {
            run_workload(w, 2).unwrap_or_else(|e| panic!("{w:?}: {e}"));
        }
    }
}

//! `nswrist bench`: wall-clock timings of the built-in scenario runs, one chain-loop and
//! one robot-loop sample, one FK step, one controller step, and the Monte Carlo
//! throughput on one and two threads. Each figure is the median of `--repeats` timings;
//! the 1- and 2-thread batches alternate, and the speed-up is the median of each round's
//! ratio.
//! Nothing here is judged: a busy machine gives slower figures, never a failure
//! (`validate` judges only claims about the wrist).
//!
//! `nswrist bench --workload NAME --iterations N` times nothing: it runs one operation N
//! times inside [`callgrind_workload`], for the instruction counts of
//! `.ci/suites.d/instructions.sh` (`valgrind --tool=callgrind
//! --toggle-collect='*callgrind_workload*'`), which are repeatable where wall time is
//! not.

use std::time::Instant;

use anyhow::{Context, anyhow};
use nalgebra::{Rotation3, Vector2, Vector3};
use rayon::prelude::*;
use serde::Serialize;

use nswrist_control::{Controller, HierarchicalSmc, SmcParams};
use nswrist_geometry::{Euler, Geometry, Sig};
use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths};
use nswrist_sim::{BUILTIN, Scenario, Simulation};

use crate::Failure;

/// Flags of `nswrist bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Print the results as JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Timings per figure; each figure is their median.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1000))]
    repeats: u32,
    /// Short timings (few runs and steps per timing): quick but noisy.
    #[arg(long)]
    quick: bool,
    /// Time nothing: run this operation `--iterations` times, for an instruction
    /// counter (callgrind) to count. Its setup runs outside the counted function.
    #[arg(long, value_name = "NAME")]
    workload: Option<Workload>,
    /// Operations of `--workload` (only with it).
    #[arg(long, default_value_t = 1000, requires = "workload", value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    iterations: u32,
}

/// The operations whose instructions `.ci/suites.d/instructions.sh` counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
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

/// paper-discontinuous in continuous mode without disturbance: the reference run.
fn continuous_scenario() -> anyhow::Result<Scenario> {
    let text = nswrist_sim::BUILTIN
        .iter()
        .find(|b| b.0 == "paper-discontinuous")
        .map(|b| b.2)
        .ok_or_else(|| anyhow::anyhow!("no built-in paper-discontinuous"))?;
    let overrides = [
        ("mode".to_string(), "continuous".to_string()),
        ("disturbance.kind".to_string(), "none".to_string()),
    ];
    Ok(Scenario::from_toml_str(
        text,
        "paper-discontinuous",
        &overrides,
    )?)
}

/// One timed figure.
#[derive(Debug, Serialize)]
struct Measurement {
    /// What was timed.
    name: String,
    /// What one operation is.
    unit: &'static str,
    /// Operations per timing.
    operations: u64,
    /// Median over the timings of the seconds per operation.
    median_seconds: f64,
    /// 1 / median_seconds.
    per_second: f64,
    /// Every timing, seconds per operation.
    timings: Vec<f64>,
}

/// The whole result.
#[derive(Debug, Serialize)]
struct Bench {
    /// Timings per figure.
    repeats: u32,
    /// Threads available to the process.
    threads: usize,
    /// The figures.
    measurements: Vec<Measurement>,
    /// Speed-up of the Monte Carlo throughput from one to two threads: the median over
    /// the rounds of (1-thread time / 2-thread time), the two batches of a round run one
    /// after the other.
    speedup_1_to_2_threads: f64,
}

fn median(xs: &[f64]) -> f64 {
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
    mut one: impl FnMut() -> anyhow::Result<f64>,
) -> anyhow::Result<Measurement> {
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
fn long_sim(name: &str) -> anyhow::Result<Simulation> {
    let text = BUILTIN
        .iter()
        .find(|b| b.0 == name)
        .map(|b| b.2)
        .ok_or_else(|| anyhow!("no built-in {name}"))?;
    let overrides = [("duration".to_string(), "1e4".to_string())];
    let scenario = Scenario::from_toml_str(text, name, &overrides)?;
    let mut sim = Simulation::new(&scenario, nswrist_sim::Record::Summary)?;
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

fn pool(threads: usize) -> anyhow::Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("cannot build a thread pool")
}

fn bench(a: &BenchArgs) -> anyhow::Result<Bench> {
    let r = a.repeats;
    let (steps, runs) = if a.quick { (200, 8) } else { (5000, 200) };
    let mut out = Vec::new();
    for (name, _, _) in BUILTIN {
        let scenario = Scenario::builtin(name)?;
        Simulation::new(&scenario, nswrist_sim::Record::Summary)?;
        out.push(measure(format!("run {name}"), "run", 1, r, || {
            let sim = Simulation::new(&scenario, nswrist_sim::Record::Summary)?;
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
            let sim = Simulation::new(&continuous, nswrist_sim::Record::Summary)?;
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
                        if let Ok(sim) = Simulation::new(&scenario, nswrist_sim::Record::Summary) {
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
    Ok(Bench {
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
fn callgrind_workload(iterations: u32, operation: &mut dyn FnMut()) {
    for _ in 0..iterations {
        operation();
    }
}

/// Set `workload` up, then run it `iterations` times inside [`callgrind_workload`].
fn run_workload(workload: Workload, iterations: u32) -> anyhow::Result<()> {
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
                .map(|_| Simulation::new(&scenario, nswrist_sim::Record::Summary))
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

/// Run `nswrist bench`.
pub fn run(a: &BenchArgs) -> Result<(), Failure> {
    if let Some(w) = a.workload {
        run_workload(w, a.iterations)?;
        return Ok(());
    }
    let b = bench(a)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&b)?);
        return Ok(());
    }
    println!("median of {} timings per figure (wall clock)", b.repeats);
    println!("{:<40} {:>14}  {:<24}", "figure", "per operation", "rate");
    for m in &b.measurements {
        println!(
            "{:<40} {:>12} s  {:<24}",
            m.name,
            Sig(m.median_seconds).to_string(),
            format!("{} {}/s", Sig(m.per_second.round()), m.unit)
        );
    }
    println!(
        "speed-up from 1 to 2 threads: {}",
        Sig((b.speedup_1_to_2_threads * 100.0).round() / 100.0)
    );
    Ok(())
}

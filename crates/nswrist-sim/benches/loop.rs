//! Whole runs of the built-in scenarios (20 s at 1 ms, 4 RK4 substeps on the chain plant,
//! one on the robot plant), single-threaded,
//! without a trace: the sample loop as the Monte Carlo validation runs it.
//!
//! `cargo bench -p nswrist-sim --bench loop`
#![allow(clippy::unwrap_used)]

use nswrist_sim::{Scenario, Simulation};

fn main() {
    divan::main();
}

#[divan::bench(args = ["paper-smc", "paper-discontinuous", "robot-smc", "auto-smc", "multi-pass-smc", "boundary-layer-smc"], sample_count = 30)]
fn run(bencher: divan::Bencher<'_, '_>, name: &str) {
    let scenario = Scenario::builtin(name).unwrap();
    bencher
        .with_inputs(|| Simulation::new(&scenario, nswrist_sim::Record::Summary).unwrap())
        .bench_local_values(|sim| divan::black_box(sim.run()));
}

/// One sample of the robot loop (FK, controller, command, one RK4 step), in the middle of
/// a run.
#[divan::bench(sample_count = 100, sample_size = 100)]
fn robot_step(bencher: divan::Bencher<'_, '_>) {
    // A long run, so that no bench iteration meets the end of it.
    let text = nswrist_sim::BUILTIN
        .iter()
        .find(|b| b.name == "robot-smc")
        .unwrap()
        .toml;
    let overrides = [("duration".to_string(), "1e4".to_string())];
    let scenario = Scenario::from_toml_str(text, "robot-smc", &overrides).unwrap();
    let mut sim = Simulation::new(&scenario, nswrist_sim::Record::Summary).unwrap();
    for _ in 0..1000 {
        sim.step();
    }
    bencher.bench_local(|| divan::black_box(sim.step()));
}

//! Run a built-in scenario `n` times without a trace and print the median wall time of a
//! run: a quick probe, and a fixed workload for `valgrind --tool=callgrind`.
//!
//! `cargo run --release -p nswrist-sim --example run_scenario -- paper-smc 50 integrator=rk4`
#![allow(clippy::unwrap_used)]

use std::time::Instant;

use nswrist_sim::{BUILTIN, Scenario, Simulation};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args.first().map_or("paper-smc", String::as_str);
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(20);
    let overrides: Vec<(String, String)> = args
        .iter()
        .skip(2)
        .filter_map(|a| a.split_once('='))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let text = BUILTIN.iter().find(|b| b.name == name).unwrap().toml;
    let scenario = Scenario::from_toml_str(text, name, &overrides).unwrap();
    let mut times = Vec::with_capacity(n);
    for _ in 0..n {
        let sim = Simulation::new(&scenario, nswrist_sim::Record::Summary).unwrap();
        let start = Instant::now();
        let (summary, _) = sim.run();
        times.push(start.elapsed().as_secs_f64());
        std::hint::black_box(summary);
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{name} {overrides:?}: median {:.3} ms, fastest {:.3} ms over {n} runs",
        1e3 * times[n / 2],
        1e3 * times[0]
    );
}

//! Wall-clock seconds of each check of a validation, run one after another as `run` does:
//! `cargo run --release -p nswrist-validate --example section_times -- SAMPLES [CHECK...]`.
//!
//! A measuring aid for sizing the trial counts; its figures are wall-clock and never part
//! of a report. The digest (FNV-1a of the check's stored result) shows whether a change
//! kept a check's results bit for bit.

use std::time::Instant;

use nswrist_validate::{Config, checks::REGISTRY};

fn main() {
    let mut args = std::env::args().skip(1);
    let samples: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(2000);
    let only: Vec<String> = args.collect();
    let Ok(mut cfg) = Config::new(samples, 1) else {
        eprintln!("samples must be at least 1");
        std::process::exit(2);
    };
    cfg.timing = only.iter().any(|o| o == "throughput");
    let quiet = |_: &str, _: u64, _: u64| {};
    let mut total = 0.0;
    println!(
        "{:<16} {:>8} {:>10} {:>12}  result digest",
        "check", "trials", "seconds", "ms/trial"
    );
    for (id, entry) in REGISTRY.iter().enumerate() {
        if !only.is_empty() && !only.iter().any(|o| o == entry.name()) {
            continue;
        }
        let n = entry.trials(&cfg);
        let t = Instant::now();
        let digest = match entry.run(&cfg, id as u64, n, &quiet) {
            Ok(acc) => fnv1a(acc.to_string().as_bytes()),
            Err(e) => {
                eprintln!("{}: {e}", entry.name());
                0
            }
        };
        let s = t.elapsed().as_secs_f64();
        total += s;
        println!(
            "{:<16} {:>8} {:>10.2} {:>12.3}  {digest:016x}",
            entry.name(),
            n,
            s,
            1e3 * s / n.max(1) as f64
        );
    }
    println!("{:<16} {:>8} {:>10.2}", "total", "", total);
}

/// FNV-1a, 64 bits.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

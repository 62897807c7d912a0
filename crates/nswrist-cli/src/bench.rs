//! `nswrist bench`: the wall-clock timings of `nswrist_bench::timings`, printed as a
//! table or JSON, or with `--workload` one operation run for an instruction counter
//! (`nswrist_bench::run_workload`). Nothing here is judged.

use nswrist_bench::{Options, Workload};
use nswrist_geometry::Sig;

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

/// Run `nswrist bench`.
pub fn run(a: &BenchArgs) -> Result<(), Failure> {
    if let Some(w) = a.workload {
        nswrist_bench::run_workload(w, a.iterations)?;
        return Ok(());
    }
    let b = nswrist_bench::timings(&Options {
        repeats: a.repeats,
        quick: a.quick,
    })?;
    if a.json {
        out!("{}", serde_json::to_string_pretty(&b)?);
        return Ok(());
    }
    out!("median of {} timings per figure (wall clock)", b.repeats);
    out!("{:<40} {:>14}  {:<24}", "figure", "per operation", "rate");
    for m in &b.measurements {
        out!(
            "{:<40} {:>12} s  {:<24}",
            m.name,
            Sig(m.median_seconds).to_string(),
            format!("{} {}/s", Sig(m.per_second.round()), m.unit)
        );
    }
    out!(
        "speed-up from 1 to 2 threads: {}",
        Sig((b.speedup_1_to_2_threads * 100.0).round() / 100.0)
    );
    Ok(())
}

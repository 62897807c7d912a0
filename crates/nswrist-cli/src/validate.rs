//! `nswrist validate`: the Monte Carlo validation (run by `cargo xtask validate`).

use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow};
use indicatif::{ProgressBar, ProgressStyle};
use nswrist_validate::{Config, Fault, Partial, Shard};

use crate::{Failure, output, plot_validate as plot, simulate};

/// Flags of `nswrist validate`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct ValidateArgs {
    #[command(subcommand)]
    action: Option<Action>,
    /// Base number of trials (each check scales it).
    #[arg(long, default_value_t = 2000)]
    samples: u64,
    /// Seed of every random stream.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output directory.
    #[arg(long, default_value = "out/validate")]
    out: PathBuf,
    /// A quick run: 200 samples unless --samples is given, a coarse start map, throughput
    /// reported but not judged.
    #[arg(long)]
    quick: bool,
    /// Base scenario (built-in name or file): geometry, gains, goal, duration, sample time.
    #[arg(long, default_value = "paper-smc")]
    scenario: String,
    /// Run only trial indices ≡ I (mod N) and write a partial result to merge later.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Inject a deliberately broken controller (to see validation fail).
    #[arg(long, value_enum)]
    fault: Option<FaultArg>,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum FaultArg {
    /// The sliding-mode law with the sign of z2* that violates eq. 24.
    WrongZ2Sign,
}

#[derive(Debug, clap::Subcommand)]
enum Action {
    /// Merge the partial results of sharded runs into one report.
    Merge {
        /// Directories (or files) holding `partial-*.json`.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// Output directory of the merged report.
        #[arg(long, default_value = "out/validate")]
        out: PathBuf,
    },
}

fn progress_bar() -> ProgressBar {
    // Silent in CI and when stderr is not a terminal (indicatif hides itself there).
    if std::env::var_os("CI").is_some() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(0);
    if let Ok(style) = ProgressStyle::with_template("{msg:>14} [{bar:40}] {pos}/{len} ({eta})") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

/// Run `nswrist validate`.
pub fn run(a: &ValidateArgs) -> Result<(), Failure> {
    if let Some(Action::Merge { parts, out }) = &a.action {
        return merge(parts, out);
    }
    let samples =
        if a.quick && !std::env::args().any(|x| x == "--samples" || x.starts_with("--samples=")) {
            200
        } else {
            a.samples
        };
    let mut cfg = Config::new(samples, a.seed)?;
    cfg.quick = a.quick;
    if a.quick {
        cfg.map_side = 11;
    }
    cfg.base = simulate::load(&a.scenario, &[])?;
    cfg.fault = a.fault.map(|FaultArg::WrongZ2Sign| Fault::WrongZ2Sign);
    if let Some(s) = &a.shard {
        cfg.shard = Shard::parse(s)?;
    }
    let bar = progress_bar();
    let progress = |check: &str, done: u64, total: u64| {
        bar.set_message(check.to_string());
        bar.set_length(total);
        bar.set_position(done);
    };
    let partial = nswrist_validate::run(&cfg, &progress)?;
    bar.finish_and_clear();
    if cfg.shard != Shard::WHOLE {
        let name = format!("partial-{}-of-{}.json", cfg.shard.index, cfg.shard.count);
        let path = a.out.join(name);
        let mut text = serde_json::to_string(&partial)?;
        text.push('\n');
        output::write_atomic(&path, text.as_bytes())?;
        println!(
            "wrote {} (merge with `nswrist validate merge DIR...`)",
            path.display()
        );
        return Ok(());
    }
    finish(&partial, &a.out)
}

fn read_parts(paths: &[PathBuf]) -> anyhow::Result<Vec<Partial>> {
    let mut files = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut here: Vec<PathBuf> = std::fs::read_dir(p)
                .with_context(|| format!("cannot read directory {}", p.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| {
                    f.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(|n| n.starts_with("partial-") && n.ends_with(".json"))
                })
                .collect();
            here.sort();
            if here.is_empty() {
                return Err(anyhow!("{}: no partial-*.json inside", p.display()));
            }
            files.extend(here);
        } else {
            files.push(p.clone());
        }
    }
    files
        .iter()
        .map(|f| {
            let text = std::fs::read_to_string(f)
                .with_context(|| format!("cannot read {}", f.display()))?;
            serde_json::from_str(&text)
                .with_context(|| format!("{}: not a partial validation result", f.display()))
        })
        .collect()
}

fn merge(parts: &[PathBuf], out: &Path) -> Result<(), Failure> {
    let parts = read_parts(parts)?;
    let merged = nswrist_validate::merge(&parts)?;
    if merged.shards.len() as u64 != merged.shard_count {
        Err(anyhow!(
            "have shards {:?} of {}: every shard 0..{} is needed for a report",
            merged.shards,
            merged.shard_count,
            merged.shard_count
        ))?;
    }
    finish(&merged, out)
}

fn finish(partial: &Partial, out: &Path) -> Result<(), Failure> {
    let report = nswrist_validate::report(partial);
    let mut json = serde_json::to_string_pretty(&report)?;
    json.push('\n');
    let md = report.to_markdown();
    let times = plot::convergence_histogram_svg(partial)
        .map_err(|e| anyhow!("cannot draw convergence-time.svg: {e}"))?;
    let map =
        plot::start_map_svg(partial).map_err(|e| anyhow!("cannot draw start-map.svg: {e}"))?;
    let drift =
        plot::fk_drift_svg(partial).map_err(|e| anyhow!("cannot draw fk-drift.svg: {e}"))?;
    for (name, bytes) in [
        ("report.json", json.as_bytes()),
        ("report.md", md.as_bytes()),
        ("convergence-time.svg", times.as_bytes()),
        ("start-map.svg", map.as_bytes()),
        ("fk-drift.svg", drift.as_bytes()),
    ] {
        output::write_atomic(&out.join(name), bytes)?;
    }
    for s in &report.sections {
        let verdict = match (s.passed, s.judged) {
            (true, _) => "pass",
            (false, true) => "FAIL",
            (false, false) => "below target (not judged)",
        };
        println!("{:<14} {:<26} {} trials", s.name, verdict, s.trials);
        if !s.passed {
            if let Some(f) = &s.first_failure {
                println!("{:<14} first failure: {f}", "");
            }
        }
    }
    if let Some(t) = report.trials_per_second {
        println!("throughput: {t:.0} trials/s on 2 threads (paper-smc)");
    }
    println!(
        "{} — wrote {}/{{report.json, report.md, convergence-time.svg, start-map.svg, fk-drift.svg}}",
        if report.passed { "PASSED" } else { "FAILED" },
        out.display()
    );
    if report.passed {
        Ok(())
    } else {
        let failed: Vec<&str> = report
            .sections
            .iter()
            .filter(|s| s.judged && !s.passed)
            .map(|s| s.name)
            .collect();
        Err(Failure::Check(format!(
            "validation failed: {}",
            failed.join(", ")
        )))
    }
}

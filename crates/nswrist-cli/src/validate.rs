//! `nswrist validate`: the Monte Carlo validation (run by `cargo xtask validate`).

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use anyhow::{Context, anyhow};
use indicatif::{ProgressBar, ProgressStyle};
use nswrist_geometry::Sig;
use nswrist_validate::{Config, Fault, Partial, Shard};

use nswrist_report::output::{OutputSet, write_atomic};

use crate::{Failure, args, simulate};

/// Flags of `nswrist validate`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct ValidateArgs {
    #[command(subcommand)]
    action: Option<Action>,
    /// Base number of trials (each check scales it).
    #[arg(long, default_value_t = 2000, value_parser = args::whole_number)]
    samples: u64,
    /// Seed of every random stream.
    #[arg(long, default_value_t = 1, value_parser = args::whole_number)]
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

/// The environment variable that sets the interval of the plain progress line, in
/// seconds (default 10; used by the tests to see the line in a short run).
pub const PROGRESS_INTERVAL_VAR: &str = "NSWRIST_PROGRESS_INTERVAL";

/// Progress over the whole run: an indicatif bar with ETA on a terminal, else a plain
/// line on stderr at most every [`PROGRESS_INTERVAL_VAR`] seconds.
struct Progress {
    total: u64,
    start: Instant,
    /// Trials done per check (checks run one after another).
    done: Mutex<(BTreeMap<String, u64>, Instant)>,
    bar: Option<ProgressBar>,
    interval: Duration,
}

impl Progress {
    fn new(total: u64) -> Self {
        let terminal = std::io::stderr().is_terminal() && std::env::var_os("CI").is_none();
        let bar = terminal.then(|| {
            let bar = ProgressBar::new(total);
            if let Ok(style) = ProgressStyle::with_template(
                "{msg:>14} [{bar:40}] {pos}/{len} trials ({elapsed} elapsed, ETA {eta})",
            ) {
                bar.set_style(style.progress_chars("=> "));
            }
            bar
        });
        let interval = std::env::var(PROGRESS_INTERVAL_VAR)
            .ok()
            .and_then(|v| v.trim().parse::<f64>().ok())
            .filter(|s| s.is_finite() && *s >= 0.0)
            .map_or(Duration::from_secs(10), Duration::from_secs_f64);
        let start = Instant::now();
        Self {
            total,
            start,
            done: Mutex::new((BTreeMap::new(), start)),
            bar,
            interval,
        }
    }

    fn update(&self, check: &str, done: u64) {
        let Ok(mut state) = self.done.lock() else {
            return;
        };
        // Chunks finish out of order: keep the largest count.
        let count = state.0.entry(check.to_string()).or_insert(0);
        *count = (*count).max(done);
        let sum: u64 = state.0.values().sum();
        if let Some(bar) = &self.bar {
            bar.set_message(check.to_string());
            bar.set_position(sum);
            return;
        }
        let now = Instant::now();
        if now.duration_since(state.1) < self.interval {
            return;
        }
        state.1 = now;
        let elapsed = now.duration_since(self.start).as_secs_f64();
        let eta = if sum == 0 {
            "unknown".to_string()
        } else {
            let left = elapsed * (self.total.saturating_sub(sum)) as f64 / sum as f64;
            format!("{}s", left.round())
        };
        eprintln!(
            "validate: {sum}/{} trials ({check}), {}s elapsed, ETA {eta}",
            self.total,
            elapsed.round()
        );
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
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
    let bar = Progress::new(nswrist_validate::total_trials(&cfg));
    let progress = |check: &str, done: u64, _total: u64| bar.update(check, done);
    let partial = nswrist_validate::run(&cfg, &progress)?;
    bar.finish();
    if cfg.shard != Shard::WHOLE {
        let name = format!("partial-{}-of-{}.json", cfg.shard.index, cfg.shard.count);
        let path = a.out.join(name);
        let mut text = serde_json::to_string(&partial)?;
        text.push('\n');
        write_atomic(&path, text.as_bytes())?;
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
    let (report, files) = nswrist_report::validation_files(partial)?;
    let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
    // Every file is complete before the first goes into place.
    let mut set = OutputSet::create(out, &names)?;
    crate::warn_stale(set.removed_stale());
    for (name, bytes) in &files {
        set.put(name, bytes)?;
    }
    set.commit()?;
    for s in &report.sections {
        println!("{:<14} {:<26} {} trials", s.name, s.verdict(), s.trials);
        if s.judged && !s.passed {
            if let Some(f) = &s.first_failure {
                println!("{:<14} first failure: {f}", "");
            }
        }
        if !s.judged {
            if let Some(t) = s.figures["trials_per_second_2_threads"].as_f64() {
                println!(
                    "{:<14} {} trials/s on 2 threads (wall clock)",
                    "",
                    Sig(t.round())
                );
            }
        }
    }
    println!(
        "{} — wrote {}/{{{}}}",
        if report.passed { "PASSED" } else { "FAILED" },
        out.display(),
        names.join(", ")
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

//! `nswrist validate`: the Monte Carlo validation (run by `cargo xtask validate`).

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};
use nswrist_sim::input::{InputKind, read_text};
use nswrist_validate::eta::Eta;
use nswrist_validate::{Config, Fault, Partial, Shard};

use nswrist_report::output::{OutputSet, write_atomic};

use crate::{Failure, args, simulate};

/// Flags of `nswrist validate`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct ValidateArgs {
    #[command(subcommand)]
    action: Option<Action>,
    /// Base number of trials (each check scales it), at most 10^7.
    #[arg(long, default_value_t = 2000, value_parser = samples_count)]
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
    /// The wrist (a geometry TOML file, e.g. one written by `nswrist design`): replaces
    /// the base scenario's `[geometry]`, so every section runs on it.
    #[arg(long)]
    geometry: Option<PathBuf>,
    /// Run only trial indices ≡ I (mod N) and write a partial result to merge later.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Inject a deliberately broken controller (to see validation fail).
    #[arg(long, value_enum)]
    fault: Option<FaultArg>,
}

/// `--samples`: a whole number from 1 to [`nswrist_validate::MAX_SAMPLES`].
fn samples_count(text: &str) -> Result<u64, String> {
    let max = nswrist_validate::MAX_SAMPLES;
    match text.trim().parse::<u64>() {
        Ok(n) if (1..=max).contains(&n) => Ok(n),
        _ => Err(format!(
            "expected a whole number from 1 to {max}, found `{}`",
            args::short(text)
        )),
    }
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

/// Progress over the whole run: an indicatif bar on a terminal, else a plain line on
/// stderr at most every [`PROGRESS_INTERVAL_VAR`] seconds; both with the time left as
/// [`Eta`] weighs it (each check by its cost per trial).
struct Progress {
    total: u64,
    start: Instant,
    /// Trials done per check (checks run one after another), the estimate and the time of
    /// the last line.
    done: Mutex<(BTreeMap<String, u64>, Eta, Instant)>,
    bar: Option<ProgressBar>,
    interval: Duration,
}

impl Progress {
    fn new(checks: Vec<(String, u64, f64)>) -> Self {
        let total = checks.iter().map(|c| c.1).sum();
        let terminal = std::io::stderr().is_terminal() && std::env::var_os("CI").is_none();
        let bar = terminal.then(|| {
            let bar = ProgressBar::new(total);
            if let Ok(style) = ProgressStyle::with_template(
                "{prefix:>14} [{bar:40}] {pos}/{len} trials ({elapsed} elapsed, ETA {msg})",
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
            done: Mutex::new((BTreeMap::new(), Eta::new(checks), start)),
            bar,
            interval,
        }
    }

    fn update(&self, check: &str, done: u64) {
        let Ok(mut state) = self.done.lock() else {
            return;
        };
        let now = Instant::now();
        let elapsed = now.duration_since(self.start).as_secs_f64();
        // Chunks finish out of order: keep the largest count.
        let count = state.0.entry(check.to_string()).or_insert(0);
        *count = (*count).max(done);
        let sum: u64 = state.0.values().sum();
        state.1.update(check, done, elapsed);
        let eta = state
            .1
            .seconds_left(elapsed)
            .map_or_else(|| "unknown".to_string(), |s| format!("{}s", s.round()));
        if let Some(bar) = &self.bar {
            bar.set_prefix(check.to_string());
            bar.set_position(sum);
            bar.set_message(eta);
            return;
        }
        if now.duration_since(state.2) < self.interval {
            return;
        }
        state.2 = now;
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
    let mut cfg = Config::with_mode(samples, a.seed, a.quick)?;
    let (mut base, source) = simulate::load_located(&a.scenario, &[])?;
    if let Some(path) = &a.geometry {
        base.geometry = Some(args::geometry(Some(path))?);
    }
    // Refused at its file line, before any trial.
    base.validate().map_err(|e| source.locate(e))?;
    cfg.base = base;
    cfg.fault = a.fault.map(|FaultArg::WrongZ2Sign| Fault::WrongZ2Sign);
    if let Some(s) = &a.shard {
        cfg.shard = nswrist_validate::parse_shard(s)?;
    }
    let bar = Progress::new(nswrist_validate::probe_costs(&cfg));
    let progress = |check: &str, done: u64, _total: u64| bar.update(check, done);
    let partial = nswrist_validate::run(&cfg, &progress)?;
    bar.finish();
    if cfg.shard != Shard::WHOLE {
        let name = format!("partial-{}-of-{}.json", cfg.shard.index, cfg.shard.count);
        let path = a.out.join(name);
        let mut text = serde_json::to_string(&partial)?;
        text.push('\n');
        write_atomic(&path, text.as_bytes())?;
        out!(
            "wrote {} (merge with `nswrist validate merge DIR...`)",
            path.display()
        );
        return Ok(());
    }
    finish(&partial, &a.out)
}

/// The partial results of `paths` (files, or folders of `partial-*.json`), each read
/// bounded ([`InputKind::Partial`]) and checked on its own ([`Partial::from_json`]).
fn read_parts(paths: &[PathBuf]) -> anyhow::Result<Vec<(String, Partial)>> {
    let files = args::shard_files(paths, "partial-", nswrist_validate::MAX_SHARDS)?;
    files
        .iter()
        .map(|f| {
            let origin = f.display().to_string();
            let text = read_text(f, InputKind::Partial)?;
            Ok((origin.clone(), Partial::from_json(&origin, &text)?))
        })
        .collect()
}

fn merge(parts: &[PathBuf], out: &Path) -> Result<(), Failure> {
    let parts = read_parts(parts)?;
    let merged = nswrist_validate::merge(&parts)?;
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
    for line in nswrist_report::validation_summary_lines(&report, out, &names) {
        out!("{line}");
    }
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

//! `nswrist simulate` and `nswrist scenarios`.

use std::path::PathBuf;

use nswrist_geometry::Sig;
use nswrist_report::{OutputError, RUN_FILES, RunOutput};
use nswrist_sim::{
    BUILTIN, KEYS, PlantKind, RunSummary, Scenario, ScenarioSource, Simulation, StopReason,
};

use crate::{Failure, args};

/// Flags of `nswrist simulate`.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// A built-in scenario name (see `nswrist scenarios`) or a scenario file.
    #[arg(long, default_value = "paper-smc")]
    scenario: String,
    /// Output directory (default `out/<scenario-name>/`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override a scenario key, e.g. `--set controller.z2_star=auto` (repeatable; see
    /// `nswrist scenarios --keys`). Setting `controller.kind` or `disturbance.kind`
    /// switches to that kind's defaults, with the other `--set`s applied on top.
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_override)]
    overrides: Vec<(String, String)>,
    /// The wrist layout (a geometry TOML file, e.g. one written by `nswrist calibrate`):
    /// replaces the scenario's `[geometry]`, which the estimator and controller use.
    #[arg(long, value_name = "FILE")]
    geometry: Option<PathBuf>,
    /// The wrist as built (robot plant): replaces the scenario's `[true_geometry]`.
    #[arg(long, value_name = "FILE")]
    true_geometry: Option<PathBuf>,
    /// Rows of trace.csv per second of simulated time (default: every sample). The
    /// summary and figures still see every sample; the last sample is always written.
    #[arg(long, value_name = "HZ", value_parser = parse_rate, allow_hyphen_values = true)]
    trace_rate: Option<f64>,
    /// Run the scenario N times (at most 10000) without writing files and print the
    /// median wall time.
    #[arg(long, value_name = "N", value_parser = parse_count)]
    bench: Option<usize>,
    /// Print the summary (or the benchmark) as JSON.
    #[arg(long)]
    json: bool,
}

/// Flags of `nswrist scenarios`.
#[derive(Debug, clap::Args)]
pub struct ScenariosArgs {
    /// Print the resolved TOML of this scenario (a built-in name or a file): every key
    /// explicit, ready to copy into a file.
    #[arg(long, value_name = "NAME", conflicts_with = "keys")]
    show: Option<String>,
    /// List every scenario key with its unit, default and range.
    #[arg(long)]
    keys: bool,
}

fn parse_override(s: &str) -> Result<(String, String), String> {
    let (k, v) = s
        .split_once('=')
        .ok_or_else(|| format!("expected KEY=VALUE, got `{s}`"))?;
    let k = k.trim();
    if k.is_empty() {
        return Err(format!("empty key in `{s}`"));
    }
    Ok((k.to_string(), v.trim().to_string()))
}

fn parse_rate(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!(
            "{} rows per second: must be positive and finite",
            Sig(v)
        ))
    }
}

/// The most runs of `simulate --bench N`.
pub const MAX_BENCH_RUNS: usize = 10_000;

fn parse_count(s: &str) -> Result<usize, String> {
    match s.trim().parse::<i64>() {
        Ok(n) if (1..=MAX_BENCH_RUNS as i64).contains(&n) => Ok(n as usize),
        Ok(n) => Err(format!("{n}: N must be from 1 to {MAX_BENCH_RUNS}")),
        Err(_) => Err(format!(
            "`{}` is not a whole number from 1 to {MAX_BENCH_RUNS}",
            args::short(s)
        )),
    }
}

/// Load a scenario by built-in name or file path, with overrides applied.
pub fn load(spec: &str, overrides: &[(String, String)]) -> anyhow::Result<Scenario> {
    load_located(spec, overrides).map(|(s, _)| s)
}

/// [`load`], with the source that places later errors at their line or `--set`.
pub fn load_located(
    spec: &str,
    overrides: &[(String, String)],
) -> anyhow::Result<(Scenario, ScenarioSource)> {
    Ok(Scenario::load(spec, overrides)?)
}

/// The scenario of `a`, with `--geometry` and `--true-geometry` applied.
fn scenario_of(a: &SimulateArgs) -> anyhow::Result<(Scenario, ScenarioSource)> {
    let (mut scenario, source) = load_located(&a.scenario, &a.overrides)?;
    if let Some(path) = &a.geometry {
        scenario.geometry = Some(args::geometry(Some(path))?);
    }
    if let Some(path) = &a.true_geometry {
        if scenario.plant != PlantKind::Robot {
            anyhow::bail!(
                "--true-geometry {}: the wrist as built is read only by the robot plant; \
                 scenario {} runs the chain plant, whose controller reads the true state",
                path.display(),
                scenario.name
            );
        }
        scenario.true_geometry = Some(args::geometry(Some(path))?);
    }
    Ok((scenario, source))
}

/// Run `nswrist simulate`.
pub fn run(a: &SimulateArgs) -> Result<(), Failure> {
    let (scenario, source) = scenario_of(a)?;
    // Validate everything before the first file is touched.
    let sim =
        Simulation::new(&scenario, nswrist_sim::Record::Summary).map_err(|e| source.locate(e))?;

    if let Some(n) = a.bench {
        return bench(&scenario, n, a.json);
    }

    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&scenario.name));
    let mut out = RunOutput::for_simulation(&dir, &sim, a.trace_rate)?;
    crate::warn_stale(out.removed_stale());
    let names = out.names().to_vec();
    let summary = sim
        .try_run_with(|row| out.push(row))
        .map_err(|e| OutputError::Io {
            path: dir.join(RUN_FILES[0]),
            source: e,
        })?;
    // A run without a result writes nothing (dropping `out` removes what it began).
    solved(&summary)?;
    out.finish(&summary)?;
    if a.json {
        out!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        for line in nswrist_report::run_summary_lines(&summary, &dir, &names) {
            out!("{line}");
        }
    }
    Ok(())
}

/// Exit 1 for a run whose solver failed: it has no result to write.
fn solved(summary: &RunSummary) -> Result<(), Failure> {
    if summary.stop_reason == StopReason::SolverFailed {
        return Err(Failure::Check(format!(
            "run failed: {} ({}); nothing written",
            summary.stop_reason.as_str(),
            summary.stop_detail.as_deref().unwrap_or("no detail")
        )));
    }
    Ok(())
}

fn bench(scenario: &Scenario, n: usize, json: bool) -> Result<(), Failure> {
    // A run whose solver fails has no time worth reporting.
    solved(
        &Simulation::new(scenario, nswrist_sim::Record::Summary)?
            .run()
            .0,
    )?;
    let median = nswrist_bench::median_run_seconds(scenario, n)?;
    if json {
        out!(
            "{}",
            serde_json::json!({ "runs": n, "median_s": median, "scenario": scenario.name })
        );
    } else {
        out!("{}: {n} runs, median {median:.6} s per run", scenario.name);
    }
    Ok(())
}

/// Run `nswrist scenarios`.
pub fn scenarios(a: &ScenariosArgs) -> Result<(), Failure> {
    if a.keys {
        let width = KEYS.iter().map(|k| k.key.len()).max().unwrap_or(0);
        for k in KEYS {
            out!(
                "{:width$}  {:8}  default {:14}  {}. {}",
                k.key,
                k.unit,
                k.default,
                k.range,
                k.about
            );
        }
        return Ok(());
    }
    if let Some(spec) = &a.show {
        let (scenario, source) = load_located(spec, &[])?;
        let sim = Simulation::new(&scenario, nswrist_sim::Record::Summary)
            .map_err(|e| source.locate(e))?;
        out!(raw "{}", sim.resolved_scenario().to_toml_string()?);
        return Ok(());
    }
    let width = BUILTIN.iter().map(|b| b.name.len()).max().unwrap_or(0);
    for &nswrist_sim::Builtin { name, about, .. } in BUILTIN {
        out!("{name:width$}  {about}");
    }
    Ok(())
}

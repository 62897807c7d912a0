//! `nswrist simulate` and `nswrist scenarios`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, anyhow};
use nswrist_sim::{BUILTIN, RunSummary, Scenario, Simulation, Trace};

use crate::{Failure, figures, output, plot};

/// Flags of `nswrist simulate`.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// A built-in scenario name (see `nswrist scenarios`) or a scenario file.
    #[arg(long, default_value = "paper-smc")]
    scenario: String,
    /// Output directory (default `out/<scenario-name>/`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override a scenario key, e.g. `--set controller.z2_star=auto` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_override)]
    overrides: Vec<(String, String)>,
    /// Run the scenario N times without writing files and print the median wall time.
    #[arg(long, value_name = "N")]
    bench: Option<usize>,
    /// Print the summary (or the benchmark) as JSON.
    #[arg(long)]
    json: bool,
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

/// Load a scenario by built-in name or file path, with overrides applied.
pub fn load(spec: &str, overrides: &[(String, String)]) -> anyhow::Result<Scenario> {
    let path = Path::new(spec);
    if path.is_file() {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read scenario file {}", path.display()))?;
        return Ok(Scenario::from_toml_str(
            &text,
            &path.display().to_string(),
            overrides,
        )?);
    }
    if let Some((_, _, text)) = BUILTIN.iter().find(|(n, _, _)| *n == spec) {
        return Ok(Scenario::from_toml_str(text, spec, overrides)?);
    }
    if spec.ends_with(".toml") || spec.contains('/') {
        return Err(anyhow!("scenario file {spec} does not exist"));
    }
    Ok(Scenario::builtin(spec)?)
}

/// Run `nswrist simulate`.
pub fn run(a: &SimulateArgs) -> Result<(), Failure> {
    let scenario = load(&a.scenario, &a.overrides)?;
    // Validate everything before the first file is touched.
    let sim = Simulation::new(&scenario, a.bench.is_none())?;

    if let Some(n) = a.bench {
        if n == 0 {
            Err(anyhow!("--bench: N must be at least 1"))?;
        }
        drop(sim);
        let mut times = Vec::with_capacity(n);
        for _ in 0..n {
            let sim = Simulation::new(&scenario, false)?;
            let start = Instant::now();
            let (summary, _) = sim.run();
            times.push(start.elapsed().as_secs_f64());
            std::hint::black_box(summary);
        }
        times.sort_by(f64::total_cmp);
        let median = if n % 2 == 1 {
            times[n / 2]
        } else {
            0.5 * (times[n / 2 - 1] + times[n / 2])
        };
        if a.json {
            println!(
                "{}",
                serde_json::json!({ "runs": n, "median_s": median, "scenario": scenario.name })
            );
        } else {
            println!("{}: {n} runs, median {median:.6} s per run", scenario.name);
        }
        return Ok(());
    }

    let resolved = sim.resolved_scenario().to_toml_string()?;
    let mut data =
        figures::FigureData::new(figures::FigureSetup::from_scenario(sim.resolved_scenario()));
    let (summary, trace) = sim.run();
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&scenario.name));
    for row in &trace.rows {
        data.push(row);
    }
    write_outputs(&dir, &summary, &trace, &data, &resolved)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_summary(&summary, &dir);
    }
    Ok(())
}

fn write_outputs(
    dir: &Path,
    summary: &RunSummary,
    trace: &Trace,
    data: &figures::FigureData,
    resolved: &str,
) -> anyhow::Result<()> {
    // Render everything in memory first, so a failure leaves no partial set behind.
    let mut csv = Vec::with_capacity(trace.rows.len() * 200);
    trace
        .write_csv(&mut csv)
        .context("cannot format trace.csv")?;
    let mut json = serde_json::to_string_pretty(summary)?;
    json.push('\n');
    let states =
        plot::states_svg(summary, data).map_err(|e| anyhow!("cannot draw states.svg: {e}"))?;
    let inputs =
        plot::inputs_svg(summary, data).map_err(|e| anyhow!("cannot draw inputs.svg: {e}"))?;
    let robot = if data.setup().robot {
        Some(plot::robot_svg(summary, data).map_err(|e| anyhow!("cannot draw robot.svg: {e}"))?)
    } else {
        None
    };
    for (name, bytes) in [
        ("trace.csv", csv.as_slice()),
        ("summary.json", json.as_bytes()),
        ("scenario.toml", resolved.as_bytes()),
        ("states.svg", states.as_bytes()),
        ("inputs.svg", inputs.as_bytes()),
    ]
    .into_iter()
    .chain(robot.as_ref().map(|r| ("robot.svg", r.as_bytes())))
    {
        output::write_atomic(&dir.join(name), bytes)?;
    }
    Ok(())
}

fn print_summary(s: &RunSummary, dir: &Path) {
    let f = s.final_state.euler;
    println!(
        "scenario {} ({} plant, {})",
        s.scenario,
        serde_json::to_value(s.plant)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default(),
        s.controller
    );
    print!("stopped: {} at t = {} s", s.stop_reason.as_str(), s.t_end);
    match &s.stop_detail {
        Some(d) => println!(" ({d})"),
        None => println!(),
    }
    match s.metrics.time_to_converge {
        Some(t) => println!("time to converge (0.01 rad band): {t:.3} s"),
        None => println!("time to converge (0.01 rad band): not converged"),
    }
    println!(
        "final (alpha, beta, gamma): ({:.3e}, {:.3e}, {:.3e}) rad",
        f[0], f[1], f[2]
    );
    println!(
        "max |alpha| = {:.4} rad, max |beta| = {:.4} rad, effort = {:.4} rad, chattering = {:.1} sign changes/s",
        s.metrics.max_abs_alpha,
        s.metrics.max_abs_beta,
        s.metrics.control_effort,
        s.metrics.chattering
    );
    if let Some(e) = s.metrics.max_estimate_error {
        println!("max estimate error: {e:.3e} rad");
    }
    if !s.metrics.stages.is_empty() {
        let stages: Vec<String> = s
            .metrics
            .stages
            .iter()
            .map(|e| format!("S{} at {:.3} s", e.stage, e.t))
            .collect();
        println!("stages: {}", stages.join(", "));
    }
    println!(
        "wrote {}/{{trace.csv, summary.json, scenario.toml, states.svg, inputs.svg{}}}",
        dir.display(),
        if s.metrics.max_estimate_error.is_some() {
            ", robot.svg"
        } else {
            ""
        }
    );
}

/// Run `nswrist scenarios`: list the built-in scenarios.
pub fn list() {
    let width = BUILTIN.iter().map(|(n, _, _)| n.len()).max().unwrap_or(0);
    for (name, about, _) in BUILTIN {
        println!("{name:width$}  {about}");
    }
}

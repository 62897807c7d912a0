//! `nswrist workspace`: the maps of one wrist over |α|, |β| ≤ c and every γ
//! (`nswrist-design`), their report and figures (`nswrist-report`); shards and their merge.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow};
use nswrist_design::{DesignError, WorkspaceMap, WorkspacePartial, WorkspaceRequest};
use nswrist_sim::input::{Input, InputKind};

use nswrist_report::WORKSPACE_MAP_FILE;
use nswrist_report::output::{OutputSet, split};

use crate::{Failure, args};

/// Flags of `nswrist workspace`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct WorkspaceArgs {
    #[command(subcommand)]
    action: Option<Action>,
    /// Geometry file (TOML, as written by `calibrate` or `design`); the default layout
    /// otherwise.
    #[arg(long)]
    geometry: Option<PathBuf>,
    /// The workspace bound c: |alpha|, |beta| <= c, rad.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    c: f64,
    /// Grid points on the alpha, beta and gamma axes, both ends included (gamma from -pi
    /// to pi).
    #[arg(long, default_value = "41,41,37", value_parser = counts, conflicts_with = "samples", allow_hyphen_values = true)]
    grid: [u64; 3],
    /// Instead of the grid, this many uniform random poses (seeded by --seed).
    #[arg(long, value_parser = args::whole_number)]
    samples: Option<u64>,
    /// Seed of the random poses.
    #[arg(long, default_value_t = 1, value_parser = args::whole_number)]
    seed: u64,
    /// The actuator stroke MIN,MAX, m.
    #[arg(long, default_value = "0.15,0.6", value_parser = pair, allow_hyphen_values = true)]
    stroke: [f64; 2],
    /// Thresholds of the condition numbers whose shares are reported (comma-separated).
    #[arg(
        long,
        default_value = "50,100,1000,1e6",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    thresholds: Vec<f64>,
    /// Output directory.
    #[arg(long, default_value = "out/workspace")]
    out: PathBuf,
    /// Compute only poses k ≡ I (mod N) and write a partial result to merge later.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Print the report as one JSON object.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, clap::Subcommand)]
enum Action {
    /// Merge the partial results of sharded runs into the maps and the report.
    Merge {
        /// Directories (or files) holding `workspace-partial-*.json`.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "out/workspace")]
        out: PathBuf,
        /// Print the report as one JSON object.
        #[arg(long)]
        json: bool,
    },
}

/// `A,B,C` as three whole numbers.
pub fn counts(s: &str) -> Result<[u64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let bad = || {
        format!(
            "expected three whole numbers like 41,41,37, got `{}`",
            args::short(s)
        )
    };
    if parts.len() != 3 {
        return Err(bad());
    }
    let mut out = [0; 3];
    for (slot, p) in out.iter_mut().zip(&parts) {
        *slot = p.parse().map_err(|_| bad())?;
    }
    Ok(out)
}

/// `MIN,MAX` as two finite numbers.
pub fn pair(s: &str) -> Result<[f64; 2], String> {
    let v = list(s)?;
    <[f64; 2]>::try_from(v.as_slice()).map_err(|_| {
        format!(
            "expected two numbers like 0.15,0.6, got `{}`",
            args::short(s)
        )
    })
}

/// Comma-separated finite numbers.
fn list(s: &str) -> Result<Vec<f64>, String> {
    s.split(',')
        .map(|p| {
            let p = p.trim();
            match p.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(format!("`{}` is not a finite number", args::short(p))),
            }
        })
        .collect()
}

/// A design-layer error as the flag that set the value: `--stroke: …`.
pub fn flag_error(e: DesignError) -> anyhow::Error {
    match e.flag() {
        Some(name) => anyhow!("--{name}: {e}"),
        None => anyhow!(e),
    }
}

/// Run `nswrist workspace`.
pub fn run(a: &WorkspaceArgs) -> Result<(), Failure> {
    if let Some(Action::Merge { parts, out, json }) = &a.action {
        let parts = read_parts(parts)?;
        let map = nswrist_design::merge(&parts)?;
        return finish(&map, out, *json);
    }
    let request = WorkspaceRequest {
        grid: a.grid,
        samples: a.samples,
        seed: a.seed,
        thresholds: a.thresholds.clone(),
        shard: a.shard.clone(),
        ..WorkspaceRequest::new(a.c, a.stroke)
    };
    let spec = request.spec().map_err(flag_error)?;
    let geometry = args::geometry(a.geometry.as_deref())?;
    if a.shard.is_some() {
        let shard = request.shard().map_err(flag_error)?;
        let part = nswrist_design::analyse_shard(&geometry, &spec, shard);
        let path = a.out.join(format!(
            "workspace-partial-{}-of-{}.json",
            shard.index, shard.count
        ));
        let (dir, name) = split(&path)?;
        let mut set = OutputSet::create(dir, &[name])?;
        crate::warn_stale(set.removed_stale());
        // Streamed: a shard's text is about 200 bytes a pose.
        let mut file = set.file(name)?;
        serde_json::to_writer(&mut file, &part)
            .map_err(|e| file.error(std::io::Error::other(e)))?;
        file.write_all(b"\n").map_err(|e| file.error(e))?;
        set.stage(file);
        set.commit()?;
        out!(
            "wrote {} (merge with `nswrist workspace merge DIR...`)",
            path.display()
        );
        return Ok(());
    }
    let map = nswrist_design::analyse(&geometry, &spec);
    finish(&map, &a.out, a.json)
}

fn read_parts(paths: &[PathBuf]) -> anyhow::Result<Vec<WorkspacePartial>> {
    let files = args::shard_files(paths, "workspace-partial-", nswrist_design::MAX_SHARDS)?;
    files
        .iter()
        .map(|f| {
            // Parsed from the stream: a shard's text is about 200 bytes a pose.
            let input = Input::open(f, InputKind::WorkspaceShard)?;
            serde_json::from_reader(std::io::BufReader::new(input))
                .with_context(|| format!("{}: not a partial workspace result", f.display()))
        })
        .collect()
}

fn finish(map: &WorkspaceMap, out: &Path, json: bool) -> Result<(), Failure> {
    let (report, files) = nswrist_report::workspace_files(map)?;
    let mut names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
    names.insert(1, WORKSPACE_MAP_FILE);
    let mut set = OutputSet::create(out, &names)?;
    crate::warn_stale(set.removed_stale());
    for (name, bytes) in &files {
        set.put(name, bytes)?;
    }
    // Streamed: about 200 bytes a pose.
    let mut csv = set.file(WORKSPACE_MAP_FILE)?;
    nswrist_report::write_map_csv(map, &mut csv).map_err(|e| csv.error(e))?;
    set.stage(csv);
    set.commit()?;
    if json {
        out!("{}", serde_json::to_string(&report)?);
    } else {
        for line in nswrist_report::workspace_summary_lines(&report) {
            out!("{line}");
        }
        out!("wrote {}/{{{}}}", out.display(), names.join(", "));
    }
    Ok(())
}

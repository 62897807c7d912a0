//! `nswrist workspace`: the maps of one wrist over |α|, |β| ≤ c and every γ
//! (`nswrist-design`), their report and figures (`nswrist-report`); shards and their merge.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow};
use nswrist_design::{
    DesignError, Sampling, Shard, WorkspaceMap, WorkspacePartial, WorkspaceReport, WorkspaceSpec,
};
use nswrist_geometry::Sig;
use nswrist_sim::input::{Input, InputKind};

use crate::{Failure, args, output};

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
    #[arg(long, default_value_t = 1.0)]
    c: f64,
    /// Grid points on the alpha, beta and gamma axes, both ends included (gamma from -pi
    /// to pi).
    #[arg(long, default_value = "41,41,37", value_parser = counts, conflicts_with = "samples")]
    grid: [u64; 3],
    /// Instead of the grid, this many uniform random poses (seeded by --seed).
    #[arg(long, value_parser = args::whole_number)]
    samples: Option<u64>,
    /// Seed of the random poses.
    #[arg(long, default_value_t = 1, value_parser = args::whole_number)]
    seed: u64,
    /// The actuator stroke MIN,MAX, m.
    #[arg(long, default_value = "0.15,0.6", value_parser = pair)]
    stroke: [f64; 2],
    /// Thresholds of the condition numbers whose shares are reported (comma-separated).
    #[arg(long, default_value = "50,100,1000,1e6", value_delimiter = ',')]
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
pub fn list(s: &str) -> Result<Vec<f64>, String> {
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
    match e.parameter() {
        Some(p) => {
            let name = match p {
                "pareto" => "pareto-points".to_string(),
                "polish_iterations" => "polish".to_string(),
                "target_condition" => "target".to_string(),
                _ => p.strip_prefix("bounds.").unwrap_or(p).replace('_', "-"),
            };
            anyhow!("--{name}: {e}")
        }
        None => anyhow!(e),
    }
}

fn spec(a: &WorkspaceArgs) -> anyhow::Result<WorkspaceSpec> {
    let sampling = match a.samples {
        Some(count) => Sampling::Random {
            count,
            seed: a.seed,
        },
        None => Sampling::Grid {
            alpha: a.grid[0],
            beta: a.grid[1],
            gamma: a.grid[2],
        },
    };
    WorkspaceSpec::new(a.c, sampling, a.stroke)
        .and_then(|s| s.with_thresholds(&a.thresholds))
        .map_err(flag_error)
}

/// Run `nswrist workspace`.
pub fn run(a: &WorkspaceArgs) -> Result<(), Failure> {
    if let Some(Action::Merge { parts, out, json }) = &a.action {
        let parts = read_parts(parts)?;
        let map = nswrist_design::merge(&parts)?;
        return finish(&map, out, *json);
    }
    let spec = spec(a)?;
    let geometry = args::geometry(a.geometry.as_deref())?;
    if let Some(s) = &a.shard {
        let shard = Shard::parse(s).map_err(flag_error)?;
        let part = nswrist_design::analyse_shard(&geometry, &spec, shard);
        let path = a.out.join(format!(
            "workspace-partial-{}-of-{}.json",
            shard.index, shard.count
        ));
        let mut text = serde_json::to_string(&part)?;
        text.push('\n');
        output::write_atomic(&path, text.as_bytes())?;
        println!(
            "wrote {} (merge with `nswrist workspace merge DIR...`)",
            path.display()
        );
        return Ok(());
    }
    let map = nswrist_design::analyse(&geometry, &spec);
    finish(&map, &a.out, a.json)
}

fn read_parts(paths: &[PathBuf]) -> anyhow::Result<Vec<WorkspacePartial>> {
    let mut files = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut here: Vec<PathBuf> = std::fs::read_dir(p)
                .with_context(|| format!("cannot read directory {}", p.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| {
                    f.file_name().and_then(|n| n.to_str()).is_some_and(|n| {
                        n.starts_with("workspace-partial-") && n.ends_with(".json")
                    })
                })
                .collect();
            here.sort();
            if here.is_empty() {
                return Err(anyhow!(
                    "{}: no workspace-partial-*.json inside",
                    p.display()
                ));
            }
            files.extend(here);
        } else {
            files.push(p.clone());
        }
    }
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

/// The map as CSV, one row per pose, streamed into `out`.
fn write_map_csv(map: &WorkspaceMap, out: &mut impl Write) -> std::io::Result<()> {
    out.write_all(b"alpha,beta,gamma,condition,fk_condition,det,d1,d2,speed,clearance\n")?;
    for (k, f) in map.figures.iter().enumerate() {
        let q = map.spec.pose(k as u64);
        writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{}",
            q.alpha,
            q.beta,
            q.gamma,
            f.condition,
            f.fk_condition,
            f.det,
            f.lengths[0],
            f.lengths[1],
            f.speed,
            f.clearance
        )?;
    }
    Ok(())
}

fn singular_csv(map: &WorkspaceMap) -> Vec<u8> {
    let mut out = b"alpha,beta,gamma\n".to_vec();
    for p in map.singular_poses() {
        let _ = writeln!(out, "{},{},{}", p[0], p[1], p[2]);
    }
    out
}

/// The report's text, one figure a line.
pub fn summary_lines(r: &WorkspaceReport) -> Vec<String> {
    let pose = |p: [f64; 3]| format!("({}, {}, {})", Sig(p[0]), Sig(p[1]), Sig(p[2]));
    let ties = |t: &[[f64; 3]]| {
        if t.is_empty() {
            String::new()
        } else {
            let list: Vec<String> = t.iter().map(|p| pose(*p)).collect();
            format!(" (tied: {})", list.join(", "))
        }
    };
    let shares = |s: &[(f64, f64)]| {
        s.iter()
            .map(|(t, v)| format!("{} % above {}", Sig(100.0 * v), Sig(*t)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut lines = vec![
        format!(
            "poses            {} (|alpha|, |beta| <= {} rad, every gamma)",
            r.poses,
            Sig(r.c)
        ),
        format!(
            "cond(D^-1 N)     median {}, 99th percentile {}, max {} at {}{}",
            Sig(r.condition.median),
            Sig(r.condition.p99),
            Sig(r.condition.max),
            pose(r.condition.worst_pose),
            ties(&r.condition.tied_poses)
        ),
        format!("                 {}", shares(&r.condition.share_above)),
        format!(
            "FK Newton cond   median {}, 99th percentile {}, max {} at {}{}",
            Sig(r.fk_condition.median),
            Sig(r.fk_condition.p99),
            Sig(r.fk_condition.max),
            pose(r.fk_condition.worst_pose),
            ties(&r.fk_condition.tied_poses)
        ),
        format!("                 {}", shares(&r.fk_condition.share_above)),
        format!(
            "limb lengths     {}-{} m in a {}-{} m stroke ({} % of it used), {} % of poses outside",
            Sig(r.lengths.min),
            Sig(r.lengths.max),
            Sig(r.lengths.stroke[0]),
            Sig(r.lengths.stroke[1]),
            Sig(100.0 * r.lengths.stroke_use),
            Sig(100.0 * r.lengths.share_outside)
        ),
        format!(
            "speed needed     max {} m/s per rad/s at {}, median {}",
            Sig(r.speed.max),
            pose(r.speed.worst_pose),
            Sig(r.speed.median)
        ),
        format!(
            "clearance        {} m from O at {}; home cond {}",
            Sig(r.clearance.0),
            pose(r.clearance.1),
            Sig(r.home_condition)
        ),
    ];
    let s = &r.singular;
    lines.push(if !s.searched {
        "singular set     not searched (a random sample has no grid edges)".into()
    } else if s.crossings == 0 {
        "singular set     none found: det H keeps its sign on every grid edge".into()
    } else {
        let e = s.extent.unwrap_or_default();
        format!(
            "singular set     det H = 0 crossed on {} grid edges (alpha {}, beta {}, gamma {}), alpha in [{}, {}], beta in [{}, {}], gamma in [{}, {}]",
            s.crossings,
            s.crossings_by_axis[0],
            s.crossings_by_axis[1],
            s.crossings_by_axis[2],
            Sig(e[0][0]),
            Sig(e[0][1]),
            Sig(e[1][0]),
            Sig(e[1][1]),
            Sig(e[2][0]),
            Sig(e[2][1])
        )
    });
    lines
}

fn finish(map: &WorkspaceMap, out: &Path, json: bool) -> Result<(), Failure> {
    let report = map.report();
    let geometry_toml = nswrist_sim::geometry_to_toml_string(&map.geometry);
    let mut files: Vec<(String, Vec<u8>)> = vec![
        ("report.json".into(), {
            let mut t = serde_json::to_string_pretty(&report)?;
            t.push('\n');
            t.into_bytes()
        }),
        ("singular.csv".into(), singular_csv(map)),
        ("geometry.toml".into(), geometry_toml.clone().into_bytes()),
    ];
    files.extend(nswrist_report::workspace_svgs(map, &report)?);
    files.push((
        "workspace.html".into(),
        nswrist_report::workspace_html(map, &report, &geometry_toml)?.into_bytes(),
    ));
    let mut names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
    names.insert(1, "map.csv");
    output::prepare_dir(out, &names)?;
    for (name, bytes) in &files {
        output::write_atomic(&out.join(name), bytes)?;
    }
    // Streamed: about 200 bytes a pose.
    let mut csv = output::OutputFile::create(&out.join("map.csv"))?;
    write_map_csv(map, csv.writer()).map_err(|e| csv.error(e))?;
    csv.commit()?;
    if json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        for line in summary_lines(&report) {
            println!("{line}");
        }
        println!("wrote {}/{{{}}}", out.display(), names.join(", "));
    }
    Ok(())
}

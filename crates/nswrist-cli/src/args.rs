//! Parsing of command-line values shared by the subcommands.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use nswrist_geometry::{Euler, Geometry, Sig};

/// Parse `A,B,C` into three finite numbers; used by clap for `--euler` and friends.
pub fn triple(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected three comma-separated numbers like 1.0,0.5,0.1, got `{s}`"
        ));
    }
    let mut out = [0.0; 3];
    for (slot, p) in out.iter_mut().zip(&parts) {
        let v: f64 = p
            .parse()
            .map_err(|_| format!("`{}` is not a number", short(p)))?;
        if !v.is_finite() {
            return Err(format!("`{}` is not a finite number", short(p)));
        }
        *slot = v;
    }
    Ok(out)
}

/// Euler angles (radians) from a parsed triple.
pub fn euler(a: [f64; 3]) -> Euler {
    Euler::from_array(a)
}

/// The flags of a subcommand that works on one wrist and prints a report: the wrist's
/// geometry, and text or JSON.
#[derive(Debug, clap::Args)]
pub struct WristReport {
    /// Geometry file (TOML; e.g. one written by `nswrist calibrate`); the default layout
    /// otherwise.
    #[arg(long)]
    geometry: Option<PathBuf>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

impl WristReport {
    /// The geometry of `--geometry`, or the default layout.
    pub fn geometry(&self) -> anyhow::Result<Geometry> {
        geometry(self.geometry.as_deref())
    }
}

/// The geometry of `--geometry FILE`, or the default layout. A file refused before parsing
/// is named with its kind ("geometry file g.toml is not a regular file"), as the Python
/// package names it.
pub fn geometry(path: Option<&Path>) -> anyhow::Result<Geometry> {
    let Some(path) = path else {
        return Ok(Geometry::default());
    };
    let text = nswrist_sim::input::read_text(path, nswrist_sim::input::InputKind::Geometry)?;
    Ok(nswrist_sim::geometry_from_toml_str(
        &text,
        &path.display().to_string(),
    )?)
}

/// Refuse a pose outside |β| < π/2, where eq. 8 and the chain form are undefined.
pub fn check_beta(q: &Euler, flag: &str) -> anyhow::Result<()> {
    if q.beta.abs() >= std::f64::consts::FRAC_PI_2 {
        bail!("{flag}: beta = {} is outside |beta| < pi/2", Sig(q.beta));
    }
    Ok(())
}

/// A count or seed: a whole number from 0 to 2⁶⁴ − 1, with a message that says so.
pub fn whole_number(text: &str) -> Result<u64, String> {
    text.trim().parse::<u64>().map_err(|_| {
        format!(
            "expected a whole number from 0 to {}, found `{}`",
            u64::MAX,
            short(text)
        )
    })
}

/// At most 40 characters of a user's text, for a message.
pub fn short(text: &str) -> String {
    if text.chars().count() <= 40 {
        text.to_string()
    } else {
        format!("{}...", text.chars().take(40).collect::<String>())
    }
}

/// The partial results a merge reads: each path a file, or a folder whose `PREFIX*.json`
/// files are taken in name order; at most `max` of them (a merge holds one per shard).
pub fn shard_files(paths: &[PathBuf], prefix: &str, max: u64) -> anyhow::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for p in paths {
        if p.symlink_metadata().is_ok_and(|m| m.is_dir()) {
            let mut here: Vec<PathBuf> = std::fs::read_dir(p)
                .with_context(|| format!("cannot read directory {}", p.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| {
                    f.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(|n| n.starts_with(prefix) && n.ends_with(".json"))
                })
                .collect();
            here.sort();
            if here.is_empty() {
                bail!("{}: no {prefix}*.json inside", p.display());
            }
            files.extend(here);
        } else {
            files.push(p.clone());
        }
    }
    if files.len() as u64 > max {
        bail!(
            "{} partial results given: a run has at most {max} shards",
            files.len()
        );
    }
    Ok(files)
}

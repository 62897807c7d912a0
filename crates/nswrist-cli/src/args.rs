//! Parsing of command-line values shared by the subcommands.

use std::path::{Path, PathBuf};

use anyhow::bail;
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

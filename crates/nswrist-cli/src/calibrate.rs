//! `nswrist calibrate`: fit the joints and encoder offsets of a wrist to measured poses
//! and readings (the `nswrist-calib` crate), report identifiability, write the geometry.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow, bail};
use nswrist_calib::{CalibOptions, Measurement, PARAMETER_NAMES, calibrate, parameters};
use nswrist_geometry::Euler;
use serde::Serialize;

use crate::{args, output};

/// The columns of a measurement file, in any order (others are ignored).
const COLUMNS: [&str; 5] = ["alpha", "beta", "gamma", "d1", "d2"];

/// Flags of `nswrist calibrate`.
#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// CSV with columns `alpha,beta,gamma,d1,d2` (rad, rad, rad, m, m): one measured pose
    /// and its two limb readings per row.
    #[arg(long)]
    data: PathBuf,
    /// The nominal geometry to start from (TOML); the default layout otherwise.
    #[arg(long)]
    geometry: Option<PathBuf>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    /// Write the fitted geometry, offsets included, to this TOML file (for `--geometry`
    /// of `ik` and `fk`, or a scenario's `[geometry]` table).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Debug, Serialize)]
struct CalibrateReport {
    poses: usize,
    iterations: usize,
    /// A_1, A_2 (base frame), m.
    base_joints: [[f64; 3]; 2],
    /// B_1, B_2 (platform frame), m.
    platform_joints: [[f64; 3]; 2],
    /// o_1, o_2: true length = reading + o, m.
    length_offsets: [f64; 2],
    /// Fitted − nominal per parameter, m.
    correction: BTreeMap<&'static str, f64>,
    /// Standard deviation per parameter, m (null when unidentifiable).
    std: BTreeMap<&'static str, f64>,
    rms_residual: f64,
    rms_residual_nominal: f64,
    /// Residual standard deviation √(SSR / (2N − 14)), m.
    sigma: f64,
    singular_values: Vec<f64>,
    condition: f64,
    warnings: Vec<String>,
}

/// Read the measurements and the file line of each.
fn read_data(path: &Path) -> anyhow::Result<(Vec<Measurement>, Vec<u64>)> {
    let file = std::fs::File::open(path)
        .with_context(|| format!("cannot read measurement file {}", path.display()))?;
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(file);
    let name = path.display();
    let headers = reader
        .headers()
        .with_context(|| format!("{name}:1: cannot read the header"))?
        .clone();
    let mut columns = [0usize; 5];
    for (slot, key) in columns.iter_mut().zip(COLUMNS) {
        *slot = headers.iter().position(|h| h == key).ok_or_else(|| {
            anyhow!(
                "{name}:1: the header must name the columns `alpha,beta,gamma,d1,d2`, found `{}`",
                headers.iter().collect::<Vec<_>>().join(",")
            )
        })?;
    }
    let mut data = Vec::new();
    let mut lines = Vec::new();
    for row in reader.records() {
        let row = row.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            anyhow!("{name}:{line}: {e}")
        })?;
        let line = row.position().map_or(0, |p| p.line());
        let mut values = [0.0; 5];
        for (j, key) in COLUMNS.iter().enumerate() {
            let field = row.get(columns[j]).unwrap_or_default();
            let v: f64 = field
                .parse()
                .map_err(|_| anyhow!("{name}:{line}: `{key}` is not a number: `{field}`"))?;
            if !v.is_finite() {
                bail!("{name}:{line}: `{key}` is not finite: `{field}`");
            }
            values[j] = v;
        }
        let [alpha, beta, gamma, d1, d2] = values;
        data.push(Measurement {
            euler: Euler::new(alpha, beta, gamma),
            readings: [d1, d2],
        });
        lines.push(line);
    }
    Ok((data, lines))
}

/// Run `nswrist calibrate`.
pub fn run(a: &CalibrateArgs) -> Result<(), crate::Failure> {
    let nominal = args::geometry(a.geometry.as_deref())?;
    let (data, lines) = read_data(&a.data)?;
    let name = a.data.display();
    let fit = calibrate(&nominal, &data, &CalibOptions::default()).map_err(|e| {
        match e.row().and_then(|row| lines.get(row).map(|l| (row, *l))) {
            Some((row, line)) => {
                let text = e.to_string();
                let text = text
                    .strip_prefix(&format!("row {row}: "))
                    .unwrap_or(&text)
                    .to_string();
                anyhow!("{name}:{line}: {text}")
            }
            None => anyhow!("{name}: {e}"),
        }
    })?;
    let g = &fit.geometry;
    let point = |v: nalgebra::Vector3<f64>| [v.x, v.y, v.z];
    let id = &fit.identifiability;
    let nominal_p = parameters(&nominal);
    let warnings: Vec<String> = id.warnings.iter().map(ToString::to_string).collect();
    let report = CalibrateReport {
        poses: data.len(),
        iterations: fit.iterations,
        base_joints: [point(g.base_joint(0)), point(g.base_joint(1))],
        platform_joints: [point(g.platform_joint(0)), point(g.platform_joint(1))],
        length_offsets: g.length_offsets(),
        correction: PARAMETER_NAMES
            .iter()
            .zip(fit.parameters.iter().zip(&nominal_p))
            .map(|(n, (p, q))| (*n, p - q))
            .collect(),
        std: PARAMETER_NAMES
            .iter()
            .copied()
            .zip(id.std.iter().copied())
            .collect(),
        rms_residual: fit.rms_residual,
        rms_residual_nominal: fit.rms_residual_nominal,
        sigma: id.sigma,
        singular_values: id.singular_values.clone(),
        condition: id.condition,
        warnings,
    };

    if let Some(out) = &a.out {
        let text = format!(
            "# Fitted by `nswrist calibrate` from {name} ({} poses): rms residual {:.3e} m \
             (nominal {:.3e} m).\n{}",
            data.len(),
            fit.rms_residual,
            fit.rms_residual_nominal,
            nswrist_sim::geometry_to_toml_string(g)
        );
        output::write_atomic(out, text.as_bytes())?;
    }
    for w in &report.warnings {
        eprintln!("nswrist: warning: {w}");
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "{} poses, {} iterations: rms residual {:.3e} m (nominal geometry {:.3e} m)",
        report.poses, report.iterations, report.rms_residual, report.rms_residual_nominal
    );
    println!(
        "condition number of the Jacobian {:.1}, residual std {:.3e} m",
        report.condition, report.sigma
    );
    println!(
        "{:<24} {:>14} {:>14} {:>11}",
        "parameter", "fitted (m)", "correction", "std (m)"
    );
    for (j, n) in PARAMETER_NAMES.iter().enumerate() {
        println!(
            "{n:<24} {:>14.9} {:>+14.3e} {:>11.2e}",
            fit.parameters[j],
            fit.parameters[j] - nominal_p[j],
            id.std[j]
        );
    }
    if report.warnings.is_empty() {
        println!("every parameter is well identified");
    }
    if let Some(out) = &a.out {
        println!("wrote {}", out.display());
    }
    Ok(())
}

//! `nswrist calibrate`: fit the joints and encoder offsets of a wrist to measured poses
//! and readings (the `nswrist-calib` crate), report identifiability, write the geometry.
//!
//! It refuses to lie: when the data do not identify every parameter (the Jacobian is
//! numerically rank deficient, or a std exceeds `--max-std`) it writes no geometry and
//! exits 1, unless `--force`. Exit 2 for bad input, naming the file, line and column.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::anyhow;
use nswrist_calib::{
    CalibError, CalibOptions, Measurement, PARAMETER_NAMES, PARAMETERS, calibrate, parameters,
};
use nswrist_geometry::{Euler, Sig};
use serde::Serialize;

use crate::{Failure, args};

/// The columns of a measurement file, in any order (others are ignored).
const COLUMNS: [&str; 5] = ["alpha", "beta", "gamma", "d1", "d2"];

/// Flags of `nswrist calibrate`.
#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// CSV with columns `alpha,beta,gamma,d1,d2` (rad, rad, rad, m, m): one measured pose
    /// and its two limb readings per row.
    #[arg(long)]
    data: PathBuf,
    #[command(flatten)]
    shared: args::WristReport,
    /// Write the fitted geometry, offsets included, to this TOML file (for `--geometry`
    /// of `ik` and `fk`, or a scenario's `[geometry]` table). Not written when a
    /// parameter is not identified, unless `--force`.
    #[arg(long)]
    out: Option<PathBuf>,
    /// A parameter whose standard deviation exceeds this is not identified, m.
    #[arg(
        long,
        default_value_t = 1e-4,
        value_name = "METRES",
        allow_hyphen_values = true
    )]
    max_std: f64,
    /// Write the geometry and exit 0 even when some parameter is not identified (the
    /// run still says, on stderr, which ones).
    #[arg(long)]
    force: bool,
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
    /// Residual standard deviation √(SSR / (2N − rank)), m.
    sigma: f64,
    singular_values: Vec<f64>,
    condition: f64,
    /// The numerical rank of the Jacobian (14 when every combination is estimated).
    rank: usize,
    /// Every parameter identified: full rank and every std ≤ `max_std`.
    identified: bool,
    max_std: f64,
    /// The parameters whose std exceeds `max_std`.
    unidentified: Vec<&'static str>,
    warnings: Vec<String>,
}

/// Read the measurements and the file line of each.
fn read_data(path: &Path) -> anyhow::Result<(Vec<Measurement>, Vec<u64>)> {
    let rows = nswrist_sim::columns::read_columns(
        path,
        "--data",
        COLUMNS,
        nswrist_calib::MAX_POSES as u64,
    )?;
    Ok(rows
        .into_iter()
        .map(|(line, [alpha, beta, gamma, d1, d2])| {
            let m = Measurement {
                euler: Euler::new(alpha, beta, gamma),
                readings: [d1, d2],
            };
            (m, line)
        })
        .unzip())
}

/// The exit code a calibration error maps to: bad data or options are input (2); a fit
/// that could not complete is a failed run (1).
fn failure(e: &CalibError, text: String) -> Failure {
    if e.is_bad_input() {
        Failure::Input(anyhow!(text))
    } else {
        Failure::Check(text)
    }
}

/// Run `nswrist calibrate`.
pub fn run(a: &CalibrateArgs) -> Result<(), Failure> {
    if !(a.max_std.is_finite() && a.max_std > 0.0) {
        return Err(Failure::Input(anyhow!(
            "--max-std = {} is invalid: it must be finite and > 0 (metres)",
            Sig(a.max_std)
        )));
    }
    let nominal = a.shared.geometry()?;
    let (data, lines) = read_data(&a.data)?;
    let name = a.data.display();
    let options = CalibOptions {
        max_std: a.max_std,
        ..CalibOptions::default()
    };
    let fit = calibrate(&nominal, &data, &options).map_err(|e| {
        let text = match e.row().and_then(|row| lines.get(row)) {
            Some(line) => e.located(|_| format!("{name}:{line}")),
            None => format!("{name}: {e}"),
        };
        failure(&e, text)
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
        rank: id.rank,
        identified: id.is_identified(),
        max_std: id.max_std,
        unidentified: id.unidentified.iter().map(|u| u.parameter).collect(),
        warnings,
    };
    // The verdict, as the library words it: None when every parameter is identified.
    let refusal = fit.clone().identified().err().map(|e| e.to_string());

    for w in &report.warnings {
        eprintln!("nswrist: warning: {w}");
    }
    if a.shared.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_text(&report, &fit.parameters, &nominal_p, &id.std);
    }
    if let Some(why) = &refusal {
        if !a.force {
            let not_written = a
                .out
                .as_ref()
                .map(|o| format!("; {} not written (--force writes it anyway)", o.display()))
                .unwrap_or_default();
            return Err(Failure::Check(format!(
                "calibration refused: {name}: {why}{not_written}"
            )));
        }
        eprintln!(
            "nswrist: warning: --force: NOT IDENTIFIED, the fit is not supported by the data: \
             {why}"
        );
    }
    if let Some(out) = &a.out {
        let verdict = if refusal.is_some() {
            "NOT IDENTIFIED (written with --force)"
        } else {
            "every parameter identified"
        };
        let text = format!(
            "# Fitted by `nswrist calibrate` from {name} ({} poses): rms residual {} m \
             (nominal {} m); {verdict}.\n{}",
            data.len(),
            Sig(fit.rms_residual),
            Sig(fit.rms_residual_nominal),
            nswrist_sim::geometry_to_toml_string(g)
        );
        nswrist_report::output::write_atomic(out, text.as_bytes())?;
        if !a.shared.json {
            println!("wrote {}", out.display());
        }
    }
    Ok(())
}

/// The text report on stdout.
fn print_text(report: &CalibrateReport, fitted: &[f64], nominal: &[f64; PARAMETERS], std: &[f64]) {
    println!(
        "{} poses, {} iterations: rms residual {} m (nominal geometry {} m)",
        report.poses,
        report.iterations,
        Sig(report.rms_residual),
        Sig(report.rms_residual_nominal)
    );
    println!(
        "rank {} of {PARAMETERS}, condition number of the Jacobian {}, residual std {} m",
        report.rank,
        Sig(report.condition),
        Sig(report.sigma)
    );
    println!(
        "{:<24} {:>14} {:>14} {:>11}",
        "parameter", "fitted (m)", "correction", "std (m)"
    );
    for (j, n) in PARAMETER_NAMES.iter().enumerate() {
        let flag = if report.unidentified.contains(n) {
            "  > max-std"
        } else {
            ""
        };
        println!(
            "{n:<24} {:>14.9} {:>+14.3e} {:>11.2e}{flag}",
            fitted[j],
            fitted[j] - nominal[j],
            std[j]
        );
    }
    if report.identified {
        println!(
            "every parameter is well identified (rank {PARAMETERS}, every std <= {} m)",
            Sig(report.max_std)
        );
    } else {
        println!(
            "NOT IDENTIFIED: rank {} of {PARAMETERS}, {} parameters with std above {} m",
            report.rank,
            report.unidentified.len(),
            Sig(report.max_std)
        );
    }
}

//! `nswrist calibrate`: fit the joints and encoder offsets of a wrist to measured poses
//! and readings (the `nswrist-calib` crate), report identifiability, write the geometry.
//!
//! It refuses to lie: when the data do not identify every parameter (the Jacobian is
//! numerically rank deficient, or a std exceeds `--max-std`) it writes no geometry and
//! exits 1, unless `--force`. Exit 2 for bad input, naming the file, line and column.

use std::path::{Path, PathBuf};

use anyhow::anyhow;
use nswrist_calib::{CalibError, CalibOptions, CalibReport, Measurement, calibrate};
use nswrist_geometry::{Euler, Sig};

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
    let report = CalibReport::new(&fit, &nominal, data.len());
    // The verdict, as the library words it: None when every parameter is identified.
    let refusal = fit.clone().identified().err().map(|e| e.to_string());

    for w in &report.warnings {
        eprintln!("nswrist: warning: {w}");
    }
    if a.shared.json {
        out!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        for line in report.text_lines() {
            out!("{line}");
        }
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
            nswrist_sim::geometry_to_toml_string(&fit.geometry)
        );
        nswrist_report::output::write_atomic(out, text.as_bytes())?;
        if !a.shared.json {
            out!("wrote {}", out.display());
        }
    }
    Ok(())
}

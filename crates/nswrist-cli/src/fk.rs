//! `nswrist fk`: sensorless incremental forward kinematics (eqs. 6–7) over a limb-length
//! record.

use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow, bail};
use nalgebra::Vector2;
use nswrist_geometry::Sig;
use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths};
use serde::Serialize;

use crate::{args, csv_input};

/// The largest mismatch, in metres, accepted between the first row of the record and the
/// lengths of `--initial`.
const START_TOLERANCE: f64 = 1e-4;

/// Flags of `nswrist fk`.
#[derive(Debug, clap::Args)]
pub struct FkArgs {
    /// Known start orientation alpha,beta,gamma in radians.
    #[arg(long, value_parser = args::triple, allow_hyphen_values = true)]
    initial: [f64; 3],
    /// CSV with columns `t,d1,d2` (s, m, m; others are ignored): limb readings, which are
    /// the true lengths minus the geometry's `length_offsets`; the first row holds the
    /// readings at `--initial`.
    #[arg(long)]
    lengths: PathBuf,
    /// `screw` (the paper's, drift ~T²) or `magnus` (with the vertical Magnus term, ~T³).
    #[arg(long, default_value = "magnus")]
    method: FkMethod,
    #[command(flatten)]
    shared: args::WristReport,
    /// Write `t,alpha,beta,gamma` for every sample to this CSV file.
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Debug, Serialize)]
struct FkReport {
    method: String,
    samples: usize,
    /// Final estimate (alpha, beta, gamma), rad.
    #[serde(rename = "final")]
    final_euler: [f64; 3],
    t_final: f64,
    /// Most Newton iterations any sample needed.
    max_iterations: usize,
}

/// One parsed row of the length record.
struct Sample {
    line: u64,
    t: f64,
    lengths: Vector2<f64>,
}

fn read_record(path: &Path) -> anyhow::Result<Vec<Sample>> {
    let name = path.display();
    // Columns are found by name, so a `nswrist simulate` robot trace is a valid record.
    let rows = csv_input::read_columns(path, "length record", ["t", "d1", "d2"])?;
    let mut samples: Vec<Sample> = Vec::with_capacity(rows.len());
    for (line, values) in rows {
        let [t, d1, d2] = values;
        if d1 <= 0.0 || d2 <= 0.0 {
            bail!(
                "{name}:{line}: limb lengths must be positive, found d1 = {}, d2 = {}",
                Sig(d1),
                Sig(d2)
            );
        }
        if let Some(prev) = samples.last() {
            if t <= prev.t {
                bail!(
                    "{name}:{line}: `t` = {} does not increase (previous {})",
                    Sig(t),
                    Sig(prev.t)
                );
            }
        }
        samples.push(Sample {
            line,
            t,
            lengths: Vector2::new(d1, d2),
        });
    }
    if samples.is_empty() {
        bail!("{name}: no samples after the header");
    }
    Ok(samples)
}

/// Run `nswrist fk`.
pub fn run(a: &FkArgs) -> Result<(), crate::Failure> {
    let geometry = a.shared.geometry()?;
    let q0 = args::euler(a.initial);
    args::check_beta(&q0, "--initial")?;
    let samples = read_record(&a.lengths)?;
    let name = a.lengths.display();

    let r0 = q0.rotation();
    // The record holds readings: true length − encoder offset (geometry `length_offsets`).
    let offsets = geometry.length_offsets();
    let start = limb_lengths(&geometry, &r0) - Vector2::new(offsets[0], offsets[1]);
    let mismatch = (samples[0].lengths - start).abs().max();
    if mismatch > START_TOLERANCE {
        Err(anyhow!(
            "{name}:{}: the first row's readings ({}, {}) differ by {} m from the readings at --initial ({}, {}); the first row must be the initial pose",
            samples[0].line,
            Sig(samples[0].lengths[0]),
            Sig(samples[0].lengths[1]),
            Sig(mismatch),
            Sig(start[0]),
            Sig(start[1])
        ))?;
    }

    let mut estimator = Estimator::new(geometry, r0, a.method, EstimatorOptions::default())?;
    let mut rows = Vec::with_capacity(samples.len());
    rows.push((samples[0].t, q0));
    for s in &samples[1..] {
        estimator
            .update(&s.lengths)
            .with_context(|| format!("{name}:{}: forward kinematics failed", s.line))?;
        let q = estimator
            .euler()
            .with_context(|| format!("{name}:{}", s.line))?;
        rows.push((s.t, q));
    }
    let (t_final, q_final) = rows[rows.len() - 1];

    if let Some(out) = &a.out {
        let mut csv = csv::Writer::from_writer(Vec::with_capacity(80 * (rows.len() + 1)));
        csv.write_record(["t", "alpha", "beta", "gamma"])?;
        for (t, q) in &rows {
            csv.serialize((t, q.alpha, q.beta, q.gamma))?;
        }
        let bytes = csv
            .into_inner()
            .map_err(|e| anyhow!("cannot format {}: {e}", out.display()))?;
        nswrist_report::output::write_atomic(out, &bytes)?;
    }

    let report = FkReport {
        method: a.method.to_string(),
        samples: samples.len(),
        final_euler: q_final.to_array(),
        t_final,
        max_iterations: estimator.max_iterations_used(),
    };
    if a.shared.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "{} samples, method {}, at most {} Newton iterations per sample",
            report.samples, report.method, report.max_iterations
        );
        println!(
            "final orientation at t = {t_final} s: alpha = {:.12}, beta = {:.12}, gamma = {:.12} rad",
            q_final.alpha, q_final.beta, q_final.gamma
        );
        if let Some(out) = &a.out {
            println!("wrote {}", out.display());
        }
    }
    Ok(())
}

//! `nswrist fk`: sensorless incremental forward kinematics (eqs. 6–7) over a limb-length
//! record.

use std::path::PathBuf;

use anyhow::Context;
use nalgebra::Vector2;
use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths};
use nswrist_sim::columns::{LengthRecord, LengthSample};
use serde::Serialize;

use nswrist_report::output::{self, OutputError, OutputSet};

use crate::args;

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

/// Why the integration stopped short: bad input, or a write of `--out` that failed.
enum Fault {
    Input(anyhow::Error),
    Write(std::io::Error),
}

impl From<anyhow::Error> for Fault {
    fn from(e: anyhow::Error) -> Self {
        Self::Input(e)
    }
}

/// Integrate every row after `first` into `estimator`, writing `t,alpha,beta,gamma` of
/// every row to `out`: the last time and orientation.
fn integrate<W: std::io::Write>(
    record: &mut LengthRecord,
    estimator: &mut Estimator,
    first: (LengthSample, nswrist_geometry::Euler),
    mut out: Option<&mut csv::Writer<W>>,
) -> Result<(f64, nswrist_geometry::Euler), Fault> {
    let write = |out: &mut Option<&mut csv::Writer<W>>, t: f64, q: &nswrist_geometry::Euler| {
        out.as_mut().map_or(Ok(()), |csv| {
            csv.serialize((t, q.alpha, q.beta, q.gamma))
                .map_err(|e| Fault::Write(std::io::Error::other(e)))
        })
    };
    if let Some(csv) = out.as_mut() {
        csv.write_record(["t", "alpha", "beta", "gamma"])
            .map_err(|e| Fault::Write(std::io::Error::other(e)))?;
    }
    let (mut last, mut q) = first;
    write(&mut out, last.t, &q)?;
    while let Some(s) = record.next_sample().map_err(anyhow::Error::from)? {
        let name = record.name();
        estimator
            .update(&Vector2::from(s.lengths))
            .with_context(|| format!("{name}:{}: forward kinematics failed", s.line))?;
        q = estimator
            .euler()
            .with_context(|| format!("{name}:{}", s.line))?;
        write(&mut out, s.t, &q)?;
        last = s;
    }
    if let Some(csv) = out.as_mut() {
        csv.flush().map_err(Fault::Write)?;
    }
    Ok((last.t, q))
}

/// Run `nswrist fk`.
pub fn run(a: &FkArgs) -> Result<(), crate::Failure> {
    let geometry = a.shared.geometry()?;
    let q0 = args::euler(a.initial);
    args::check_beta(&q0, "--initial")?;
    let r0 = q0.rotation();
    // The record holds readings: true length − encoder offset (geometry `length_offsets`).
    let [o1, o2] = geometry.length_offsets();
    let start = limb_lengths(&geometry, &r0);
    let mut record = LengthRecord::open(&a.lengths, "--lengths")?;
    let first = record.start([start[0] - o1, start[1] - o2])?;

    let mut estimator = Estimator::new(geometry, r0, a.method, EstimatorOptions::default())?;
    // Rows stream from the record through the estimator to `--out`, which is renamed into
    // place only once the whole record has passed.
    let mut output = a
        .out
        .as_deref()
        .map(|out| -> Result<_, OutputError> {
            let (dir, name) = output::split(out)?;
            let set = OutputSet::create(dir, &[name])?;
            let file = set.file(name)?;
            Ok((set, file))
        })
        .transpose()?;
    let outcome = {
        let mut csv = output
            .as_mut()
            .map(|(_, file)| csv::Writer::from_writer(file));
        integrate(&mut record, &mut estimator, (first, q0), csv.as_mut())
    };
    let (t_final, q_final) = match outcome {
        Ok(o) => o,
        Err(Fault::Input(e)) => return Err(e.into()),
        Err(Fault::Write(e)) => match &output {
            Some((_, f)) => return Err(anyhow::Error::from(f.error(e)).into()),
            None => return Err(anyhow::Error::from(e).into()),
        },
    };
    record.finish()?;
    if let Some((mut set, file)) = output {
        crate::warn_stale(set.removed_stale());
        set.stage(file);
        set.commit()?;
    }

    let report = FkReport {
        method: a.method.to_string(),
        samples: record.rows() as usize,
        final_euler: q_final.to_array(),
        t_final,
        max_iterations: estimator.max_iterations_used(),
    };
    if a.shared.json {
        out!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        out!(
            "{} samples, method {}, at most {} Newton iterations per sample",
            report.samples,
            report.method,
            report.max_iterations
        );
        out!(
            "final orientation at t = {t_final} s: alpha = {:.12}, beta = {:.12}, gamma = {:.12} rad",
            q_final.alpha,
            q_final.beta,
            q_final.gamma
        );
        if let Some(out) = &a.out {
            out!("wrote {}", out.display());
        }
    }
    Ok(())
}

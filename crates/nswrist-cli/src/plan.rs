//! `nswrist plan`: a feasible rest-to-rest reference between two orientations, sampled to
//! `plan.csv` with the limb lengths and the limb rates that replay it, and drawn to
//! `plan.svg`.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{anyhow, bail};
use nalgebra::Vector2;
use nswrist_kinematics::limb_lengths;
use nswrist_plan::{PlanLimits, Planner};
use serde::Serialize;

use crate::{args, output, plot};

/// The largest number of rows written.
const MAX_ROWS: f64 = 1e7;

/// Flags of `nswrist plan`.
#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// Start orientation alpha,beta,gamma in radians.
    #[arg(long, value_parser = args::triple, allow_hyphen_values = true)]
    from: [f64; 3],
    /// Goal orientation alpha,beta,gamma in radians.
    #[arg(long, value_parser = args::triple, allow_hyphen_values = true)]
    to: [f64; 3],
    /// Duration of the motion, s.
    #[arg(long, allow_negative_numbers = true)]
    time: f64,
    /// Output directory (default `out/plan/`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Geometry file (TOML) for the limb lengths; default layout otherwise.
    #[arg(long)]
    geometry: Option<PathBuf>,
    /// Rows per second of plan.csv.
    #[arg(long, default_value_t = 1000.0, allow_negative_numbers = true)]
    rate: f64,
    /// Workspace bound c of |alpha|, |beta| along the path, rad.
    #[arg(long, default_value_t = PlanLimits::default().c)]
    c: f64,
    /// Limit on |v1| = |alpha rate|, rad/s.
    #[arg(long, default_value_t = PlanLimits::default().v1_max)]
    v1_max: f64,
    /// Limit on |v2| = |beta rate|, rad/s.
    #[arg(long, default_value_t = PlanLimits::default().v2_max)]
    v2_max: f64,
    /// Room kept inside c for the tracking error, rad.
    #[arg(long, default_value_t = PlanLimits::default().margin)]
    margin: f64,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Serialize)]
struct PlanReport {
    from: [f64; 3],
    to: [f64; 3],
    duration: f64,
    shortest_duration: f64,
    sweeps: usize,
    limits: PlanLimits,
    max_abs_alpha: f64,
    max_abs_beta: f64,
    max_abs_v1: f64,
    max_abs_v2: f64,
    limb_length_range: [f64; 2],
    rows: usize,
    dir: String,
}

/// Run `nswrist plan`.
pub fn run(a: &PlanArgs) -> Result<(), crate::Failure> {
    Ok(plan(a)?)
}

fn plan(a: &PlanArgs) -> anyhow::Result<()> {
    if !(a.rate.is_finite() && a.rate > 0.0) {
        bail!(
            "--rate: {} must be a positive number of rows per second",
            a.rate
        );
    }
    if !(a.time.is_finite() && a.time > 0.0) {
        bail!("--time: {} must be a positive number of seconds", a.time);
    }
    if a.time * a.rate > MAX_ROWS {
        bail!(
            "--time x --rate = {} rows is more than 1e7",
            a.time * a.rate
        );
    }
    let geometry = args::geometry(a.geometry.as_deref())?;
    let limits = PlanLimits {
        c: a.c,
        v1_max: a.v1_max,
        v2_max: a.v2_max,
        margin: a.margin,
    };
    let planner = Planner::new(limits)?;
    let plan = planner.plan(&args::euler(a.from), &args::euler(a.to), a.time)?;

    // Rows at k·h up to the first one at or past T (the plan rests at the goal after T).
    let h = 1.0 / a.rate;
    let n = (a.time * a.rate - 1e-9).ceil().max(0.0) as usize;
    let samples: Vec<_> = (0..=n).map(|k| plan.sample(k as f64 / a.rate)).collect();
    let lengths: Vec<Vector2<f64>> = samples
        .iter()
        .map(|r| limb_lengths(&geometry, &r.euler.rotation()))
        .collect();
    let mut csv = String::with_capacity((n + 2) * 160);
    csv.push_str("t,alpha,beta,gamma,v1,v2,d1,d2,d1_dot,d2_dot\n");
    let mut range = [f64::INFINITY, f64::NEG_INFINITY];
    for (k, (r, d)) in samples.iter().zip(&lengths).enumerate() {
        // The rates to hold until the next row: the secant of the limb lengths, so a
        // rate-commanded actuator ends every row on the plan's lengths.
        let rate = lengths
            .get(k + 1)
            .map_or(Vector2::zeros(), |next| (next - d) * a.rate);
        range = [range[0].min(d.min()), range[1].max(d.max())];
        writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{}",
            k as f64 / a.rate,
            r.euler.alpha,
            r.euler.beta,
            r.euler.gamma,
            r.v.v1,
            r.v.v2,
            d[0],
            d[1],
            rate[0],
            rate[1]
        )?;
    }
    let column = |f: &dyn Fn(usize) -> f64| (0..=n).map(|k| (k as f64 / a.rate, f(k))).collect();
    let figure = plot::PlanFigure {
        title: format!(
            "plan ({}, {}, {}) -> ({}, {}, {}) in {} s",
            a.from[0], a.from[1], a.from[2], a.to[0], a.to[1], a.to[2], a.time
        ),
        duration: (n as f64 * h).max(a.time),
        angles: [
            column(&|k| samples[k].euler.alpha),
            column(&|k| samples[k].euler.beta),
            column(&|k| samples[k].euler.gamma),
        ],
        rates: [column(&|k| samples[k].v.v1), column(&|k| samples[k].v.v2)],
        limbs: [column(&|k| lengths[k][0]), column(&|k| lengths[k][1])],
    };
    let svg = plot::plan_svg(&figure).map_err(|e| anyhow!("cannot draw plan.svg: {e}"))?;

    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join("plan"));
    output::write_atomic(&dir.join("plan.csv"), csv.as_bytes())?;
    output::write_atomic(&dir.join("plan.svg"), svg.as_bytes())?;

    let p = plan.peaks();
    let report = PlanReport {
        from: a.from,
        to: a.to,
        duration: plan.duration(),
        shortest_duration: plan.shortest_duration(),
        sweeps: plan.sweeps().len(),
        limits,
        max_abs_alpha: p.alpha,
        max_abs_beta: p.beta,
        max_abs_v1: p.v1,
        max_abs_v2: p.v2,
        limb_length_range: range,
        rows: n + 1,
        dir: dir.display().to_string(),
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "plan ({}, {}, {}) -> ({}, {}, {}) rad in {} s: {} sweep(s) of alpha",
            a.from[0], a.from[1], a.from[2], a.to[0], a.to[1], a.to[2], a.time, report.sweeps
        );
        println!(
            "shortest feasible duration {:.4} s for |v1| <= {} rad/s, |v2| <= {} rad/s, |alpha|, |beta| <= {} rad",
            report.shortest_duration, limits.v1_max, limits.v2_max, limits.c
        );
        println!(
            "max |alpha| = {:.4} rad, max |beta| = {:.4} rad, max |v1| = {:.4} rad/s, max |v2| = {:.4} rad/s, limbs {:.4}..{:.4} m",
            p.alpha, p.beta, p.v1, p.v2, range[0], range[1]
        );
        println!(
            "wrote {}/{{plan.csv ({} rows), plan.svg}}",
            dir.display(),
            report.rows
        );
    }
    Ok(())
}

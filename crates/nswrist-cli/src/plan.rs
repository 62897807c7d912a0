//! `nswrist plan`: a rest-to-rest reference between two orientations -- feasible, least
//! energy or least time -- sampled to `plan.csv` with the limb lengths and the limb rates
//! that replay it, summarised in `plan.json`, and drawn to `plan.svg`.

use std::path::PathBuf;

use anyhow::anyhow;
use nswrist_plan::{Objective, PlanLimits, PlanRequest, TABLE_COLUMNS, verify};
use serde::Serialize;

use nswrist_geometry::Sig;

use nswrist_report::output::{OutputSet, check_targets};
use nswrist_report::plot::{self, PlanFigure};

use crate::args;

/// The files `plan` writes.
const OUTPUTS: [&str; 4] = ["plan.csv", "plan.svg", "plan.html", "plan.json"];

/// What `--objective` optimises.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ObjectiveArg {
    /// The fastest plan of the fixed family, stretched to --time (optimises nothing).
    Feasible,
    /// Least integral of v1^2 + v2^2 over --time.
    Energy,
    /// Least duration under the rate and acceleration limits (--time not needed).
    Time,
}

impl From<ObjectiveArg> for Objective {
    fn from(o: ObjectiveArg) -> Self {
        match o {
            ObjectiveArg::Feasible => Self::Feasible,
            ObjectiveArg::Energy => Self::Energy,
            ObjectiveArg::Time => Self::Time,
        }
    }
}

/// Two comma-separated numbers.
fn stroke_pair(s: &str) -> Result<[f64; 2], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [lo, hi] = parts[..] else {
        return Err(format!(
            "expected MIN,MAX in metres like 0.2,0.5, got `{s}`"
        ));
    };
    let parse = |p: &str| {
        p.parse::<f64>()
            .map_err(|_| format!("`{p}` is not a number"))
    };
    Ok([parse(lo)?, parse(hi)?])
}

/// Flags of `nswrist plan`.
#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// Start orientation alpha,beta,gamma in radians.
    #[arg(long, value_parser = args::triple, allow_hyphen_values = true)]
    from: [f64; 3],
    /// Goal orientation alpha,beta,gamma in radians.
    #[arg(long, value_parser = args::triple, allow_hyphen_values = true)]
    to: [f64; 3],
    /// Duration of the motion, s (required by --objective feasible and energy; the time
    /// objective finds its own). At most 10^6 rows: --time x --rate <= 1e6.
    #[arg(long, allow_hyphen_values = true)]
    time: Option<f64>,
    /// What the plan optimises.
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Energy)]
    objective: ObjectiveArg,
    /// Output directory (default `out/plan/`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Geometry file (TOML) for the limb lengths; default layout otherwise.
    #[arg(long)]
    geometry: Option<PathBuf>,
    /// Rows per second of plan.csv.
    #[arg(long, default_value_t = 1000.0, allow_hyphen_values = true)]
    rate: f64,
    /// Workspace bound c of |alpha|, |beta| along the path, rad.
    #[arg(long, default_value_t = PlanLimits::default().c, allow_hyphen_values = true)]
    c: f64,
    /// Limit on |v1| = |alpha rate|, rad/s.
    #[arg(long, default_value_t = PlanLimits::default().v1_max, allow_hyphen_values = true)]
    v1_max: f64,
    /// Limit on |v2| = |beta rate|, rad/s.
    #[arg(long, default_value_t = PlanLimits::default().v2_max, allow_hyphen_values = true)]
    v2_max: f64,
    /// Limit on |v1 rate| = |alpha acceleration|, rad/s^2.
    #[arg(long, default_value_t = PlanLimits::default().a1_max, allow_hyphen_values = true)]
    a1_max: f64,
    /// Limit on |v2 rate| = |beta acceleration|, rad/s^2.
    #[arg(long, default_value_t = PlanLimits::default().a2_max, allow_hyphen_values = true)]
    a2_max: f64,
    /// Room kept inside c for the tracking error, rad.
    #[arg(long, default_value_t = PlanLimits::default().margin, allow_hyphen_values = true)]
    margin: f64,
    /// Limb stroke MIN,MAX in metres, kept along the path (with --limb-speed-max).
    #[arg(long, value_parser = stroke_pair, allow_hyphen_values = true)]
    stroke: Option<[f64; 2]>,
    /// Limit on |limb rate|, m/s, kept along the path (with --stroke).
    #[arg(long, allow_hyphen_values = true)]
    limb_speed_max: Option<f64>,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Serialize)]
struct PlanReport {
    from: [f64; 3],
    to: [f64; 3],
    objective: &'static str,
    duration: f64,
    energy: f64,
    shortest_duration: f64,
    lower_bound_duration: f64,
    iterations: usize,
    replay_residual: f64,
    limit_ratio: f64,
    sweeps: usize,
    limits: PlanLimits,
    max_abs_alpha: f64,
    max_abs_beta: f64,
    max_abs_v1: f64,
    max_abs_v2: f64,
    max_abs_a1: f64,
    max_abs_a2: f64,
    limb_length_range: [f64; 2],
    max_abs_limb_rate: f64,
    rows: usize,
    dir: String,
}

/// "energy plan (α, β, γ) -> (α, β, γ) rad in T s": the figure's title and the report's
/// first line.
fn motion(a: &PlanArgs, objective: &str, time: f64) -> String {
    let [f0, f1, f2] = a.from;
    let [t0, t1, t2] = a.to;
    format!(
        "{objective} plan ({f0}, {f1}, {f2}) -> ({t0}, {t1}, {t2}) rad in {} s",
        Sig(time)
    )
}

/// Run `nswrist plan`.
pub fn run(a: &PlanArgs) -> Result<(), crate::Failure> {
    Ok(plan(a)?)
}

fn plan(a: &PlanArgs) -> anyhow::Result<()> {
    let objective = Objective::from(a.objective);
    let request = PlanRequest {
        start: args::euler(a.from),
        goal: args::euler(a.to),
        time: a.time,
        objective,
        rate: a.rate,
        limits: PlanLimits {
            c: a.c,
            v1_max: a.v1_max,
            v2_max: a.v2_max,
            a1_max: a.a1_max,
            a2_max: a.a2_max,
            margin: a.margin,
        },
        stroke: a.stroke,
        limb_speed_max: a.limb_speed_max,
    };
    // The flags first (a table too long is refused here, before any planning), then the
    // geometry file.
    request.check()?;
    let geometry = args::geometry(a.geometry.as_deref())?;
    let limits = request.limits;
    let plan = request.solve(&geometry)?;
    let time = plan.duration();

    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join("plan"));
    // Refused before the work; the files are written only after the plan's checks.
    check_targets(&dir, &OUTPUTS)?;

    // Rows at k·h up to the first one at or past T (the plan rests at the goal after T).
    let h = 1.0 / a.rate;
    let rows = plan.table(&geometry, a.rate);
    let n = rows.len() - 1;
    let mut csv = csv::Writer::from_writer(Vec::with_capacity((n + 2) * 160));
    csv.write_record(TABLE_COLUMNS)?;
    let mut range = [f64::INFINITY, f64::NEG_INFINITY];
    let mut limb_rate = 0.0f64;
    for row in &rows {
        range = [
            range[0].min(row[6].min(row[7])),
            range[1].max(row[6].max(row[7])),
        ];
        limb_rate = limb_rate.max(row[8].abs()).max(row[9].abs());
        csv.serialize(row)?;
    }
    let csv = csv
        .into_inner()
        .map_err(|e| anyhow!("cannot format plan.csv: {e}"))?;
    let column = |i: usize| rows.iter().map(|row| (row[0], row[i])).collect();
    let figure = PlanFigure {
        title: motion(a, objective.name(), time),
        duration: (n as f64 * h).max(time),
        angles: [column(1), column(2), column(3)],
        rates: [column(4), column(5)],
        limbs: [column(6), column(7)],
    };
    let svg = plot::plan_svg(&figure).map_err(|e| anyhow!("cannot draw plan.svg: {e}"))?;

    let p = plan.peaks();
    let checks = verify(&plan);
    let steps = checks.replay.steps;
    let samples_dense = checks.samples;
    let report = PlanReport {
        from: a.from,
        to: a.to,
        objective: objective.name(),
        duration: time,
        energy: plan.energy(),
        shortest_duration: plan.shortest_duration(),
        lower_bound_duration: plan.lower_bound_duration(),
        iterations: plan.iterations(),
        replay_residual: checks.replay.max_error,
        limit_ratio: checks.limit_ratio,
        sweeps: plan.sweeps().len(),
        limits,
        max_abs_alpha: p.alpha,
        max_abs_beta: p.beta,
        max_abs_v1: p.v1,
        max_abs_v2: p.v2,
        max_abs_a1: p.a1,
        max_abs_a2: p.a2,
        limb_length_range: range,
        max_abs_limb_rate: limb_rate,
        rows: n + 1,
        dir: dir.display().to_string(),
    };
    let json = serde_json::to_string_pretty(&report)?;
    let list = |v: [f64; 3]| v.map(|x| x.to_string()).join(",");
    let request = format!(
        "nswrist plan --from {} --to {} --time {} --objective {}",
        list(a.from),
        list(a.to),
        report.duration,
        report.objective
    );
    let html = nswrist_report::plan_html(
        &figure,
        geometry,
        a.stroke,
        &serde_json::to_value(&report)?,
        request,
    )?;
    // Every check has passed: the four files go into place together.
    let mut files = OutputSet::create(&dir, &OUTPUTS)?;
    crate::warn_stale(files.removed_stale());
    for (name, bytes) in OUTPUTS.into_iter().zip([
        csv.as_slice(),
        svg.as_bytes(),
        html.as_bytes(),
        json.as_bytes(),
    ]) {
        files.put(name, bytes)?;
    }
    files.commit()?;
    if a.json {
        println!("{json}");
    } else {
        println!(
            "{}: {} sweep(s) of alpha, {} iterations",
            motion(a, report.objective, time),
            report.sweeps,
            report.iterations
        );
        println!(
            "energy int(v1^2 + v2^2) dt = {} rad^2/s; shortest duration of this path {} s, lower bound {} s",
            Sig(report.energy),
            Sig(report.shortest_duration),
            Sig(report.lower_bound_duration)
        );
        println!(
            "limits |v1| <= {} rad/s, |v2| <= {} rad/s, |v1'| <= {} rad/s^2, |v2'| <= {} rad/s^2, |alpha|, |beta| <= {} rad",
            Sig(limits.v1_max),
            Sig(limits.v2_max),
            Sig(limits.a1_max),
            Sig(limits.a2_max),
            Sig(limits.c)
        );
        println!(
            "max |alpha| = {:.4} rad, max |beta| = {:.4} rad, max |v1| = {:.4} rad/s, max |v2| = {:.4} rad/s, max |v1'| = {:.4}, max |v2'| = {:.4} rad/s^2, limbs {:.4}..{:.4} m",
            p.alpha, p.beta, p.v1, p.v2, p.a1, p.a2, range[0], range[1]
        );
        println!(
            "replayed through alpha' = v1, beta' = v2, gamma' = sin(beta) v1 (RK4, {steps} steps): max deviation {} rad; worst limit ratio on {} samples {}",
            Sig(report.replay_residual),
            samples_dense + 1,
            Sig(report.limit_ratio)
        );
        println!(
            "wrote {}/{{plan.csv ({} rows), plan.json, plan.svg, plan.html}}",
            dir.display(),
            report.rows
        );
    }
    Ok(())
}

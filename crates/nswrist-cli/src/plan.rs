//! `nswrist plan`: a rest-to-rest reference between two orientations -- feasible, least
//! energy or least time -- sampled to `plan.csv` with the limb lengths and the limb rates
//! that replay it, summarised in `plan.json`, and drawn to `plan.svg`.

use std::path::PathBuf;

use nswrist_plan::{Objective, PlanLimits, PlanRequest};
use nswrist_report::output::{OutputSet, check_targets};
use nswrist_report::{PLAN_FILES, PlanOutput};

use crate::args;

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
    let plan = request.solve(&geometry)?;

    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join("plan"));
    // Refused before the work; the files are written only after the plan's checks.
    check_targets(&dir, &PLAN_FILES)?;
    let output = PlanOutput::new(&request, &plan, &geometry, &dir)?;
    // Every check has passed: the four files go into place together.
    let mut files = OutputSet::create(&dir, &PLAN_FILES)?;
    crate::warn_stale(files.removed_stale());
    for (name, bytes) in PLAN_FILES.into_iter().zip(&output.files) {
        files.put(name, bytes)?;
    }
    files.commit()?;
    if a.json {
        out!("{}", output.json);
    } else {
        for line in &output.lines {
            out!("{line}");
        }
    }
    Ok(())
}

//! `nswrist design`: a joint layout with a well-conditioned workspace (`nswrist-design`),
//! written as the geometry TOML that `simulate --geometry`, `calibrate`, `validate
//! --geometry` and the C ABI's `NswristConfig` take, with its figures beside the default's.

use std::path::PathBuf;

use nswrist_design::{
    DesignRequest, DesignSpec, JointBounds, Objective, ParetoFigure, Sampling, Symmetry,
};
use nswrist_geometry::Sig;

use crate::workspace::{flag_error, pair};
use nswrist_report::output::{OutputSet, check_targets};

use crate::{Failure, args};

/// Flags of `nswrist design`.
#[derive(Debug, clap::Args)]
pub struct DesignArgs {
    /// The workspace bound c: |alpha|, |beta| <= c, every gamma, rad.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    c: f64,
    /// The actuator stroke MIN,MAX, m: every limb inside it at every pose.
    #[arg(long, default_value = "0.15,0.6", value_parser = pair, allow_hyphen_values = true)]
    stroke: [f64; 2],
    /// Radius MIN,MAX of the base joints about the z axis, m.
    #[arg(long, default_value = "0.05,0.4", value_parser = pair, allow_hyphen_values = true)]
    base_radius: [f64; 2],
    /// Height MIN,MAX of the base joints, m.
    #[arg(long, default_value = "-0.4,0.1", value_parser = pair, allow_hyphen_values = true)]
    base_height: [f64; 2],
    /// Radius MIN,MAX of the platform joints (platform frame), m.
    #[arg(long, default_value = "0.02,0.3", value_parser = pair, allow_hyphen_values = true)]
    platform_radius: [f64; 2],
    /// Height MIN,MAX of the platform joints (platform frame), m.
    #[arg(long, default_value = "-0.1,0.3", value_parser = pair, allow_hyphen_values = true)]
    platform_height: [f64; 2],
    /// Angle MIN,MAX of joint 1 of each body about z, rad (joint 2: mirrored, or in
    /// [-MAX, -MIN] with --symmetry none).
    #[arg(long, default_value = "0,3.141592653589793", value_parser = pair, allow_hyphen_values = true)]
    angle: [f64; 2],
    /// `mirror` (joint 2 is joint 1 mirrored in the x-z plane) or `none`.
    #[arg(long, value_enum, default_value = "mirror")]
    symmetry: SymmetryArg,
    /// The least distance between the two joints of one body, m.
    #[arg(long, default_value_t = 0.05, allow_hyphen_values = true)]
    min_separation: f64,
    /// The least distance from O to a limb at any pose (sphere radius plus margin), m.
    #[arg(long, default_value_t = 0.03, allow_hyphen_values = true)]
    min_clearance: f64,
    /// The largest cond(D^-1 N) allowed at home.
    #[arg(long, default_value_t = 10.0, allow_hyphen_values = true)]
    max_home_condition: f64,
    /// A layout is a solution when its worst cond(D^-1 N) is at most this.
    #[arg(long, default_value_t = 50.0, allow_hyphen_values = true)]
    target: f64,
    /// `condition` (the worst cond(D^-1 N)) or `mix` (with --weights).
    #[arg(long, value_enum, default_value = "condition")]
    objective: ObjectiveArg,
    /// Weights of log10(worst condition), stroke use and speed needed, for --objective mix
    /// (default 1,1,1; normalised to sum 1).
    #[arg(
        long,
        value_name = "CONDITION,STROKE,SPEED",
        allow_hyphen_values = true
    )]
    weights: Option<String>,
    /// Seed of the particle swarm.
    #[arg(long, default_value_t = 1, value_parser = args::whole_number)]
    seed: u64,
    /// Particles of the swarm.
    #[arg(long, default_value_t = 48, value_parser = args::whole_number)]
    particles: u64,
    /// Iterations of the swarm.
    #[arg(long, default_value_t = 120, value_parser = args::whole_number)]
    iterations: u64,
    /// Iterations of the Nelder-Mead polish.
    #[arg(long, default_value_t = 300, value_parser = args::whole_number)]
    polish: u64,
    /// The grid the search sees: points on the alpha, beta, gamma axes.
    #[arg(long, default_value = "13,13,19", value_parser = crate::workspace::counts, allow_hyphen_values = true)]
    search_grid: [u64; 3],
    /// The grid the result is judged on (the default is `nswrist workspace`'s).
    #[arg(long, default_value = "41,41,37", value_parser = crate::workspace::counts, allow_hyphen_values = true)]
    check_grid: [u64; 3],
    /// Also a Pareto front of the worst condition against `stroke` use or `speed` needed.
    #[arg(long, value_enum)]
    pareto: Option<ParetoArg>,
    /// Points of the Pareto front (one weighted search each; default 5).
    #[arg(long, value_parser = args::whole_number)]
    pareto_points: Option<u64>,
    /// Output directory: designed.toml, design.json, design.md (and pareto.svg).
    #[arg(long, default_value = "out/design")]
    out: PathBuf,
    /// Print the design as one JSON object.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum SymmetryArg {
    Mirror,
    None,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum ObjectiveArg {
    Condition,
    Mix,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum ParetoArg {
    Stroke,
    Speed,
}

fn request(a: &DesignArgs) -> DesignRequest {
    let spec = DesignSpec {
        bounds: JointBounds {
            base_radius: a.base_radius,
            base_height: a.base_height,
            platform_radius: a.platform_radius,
            platform_height: a.platform_height,
            angle: a.angle,
        },
        symmetry: match a.symmetry {
            SymmetryArg::Mirror => Symmetry::Mirror,
            SymmetryArg::None => Symmetry::None,
        },
        min_separation: a.min_separation,
        min_clearance: a.min_clearance,
        max_home_condition: a.max_home_condition,
        target_condition: a.target,
        // Mix weights 1, 1, 1 unless --weights gives others.
        objective: match a.objective {
            ObjectiveArg::Condition => Objective::Condition,
            ObjectiveArg::Mix => Objective::Mix {
                condition: 1.0,
                stroke: 1.0,
                speed: 1.0,
            },
        },
        seed: a.seed,
        particles: a.particles,
        iterations: a.iterations,
        polish_iterations: a.polish,
        search_grid: Sampling::grid(a.search_grid),
        check_grid: Sampling::grid(a.check_grid),
        ..DesignSpec::new(a.c, a.stroke)
    };
    DesignRequest {
        weights: a.weights.clone(),
        pareto: a.pareto.map(|p| match p {
            ParetoArg::Stroke => ParetoFigure::Stroke,
            ParetoArg::Speed => ParetoFigure::Speed,
        }),
        pareto_points: a.pareto_points,
        ..DesignRequest::new(spec)
    }
}

/// Run `nswrist design`.
pub fn run(a: &DesignArgs) -> Result<(), Failure> {
    let (spec, pareto) = request(a).check().map_err(flag_error)?;
    let names = nswrist_report::design_file_names(pareto.is_some());
    // Refused before the search, written together after it.
    check_targets(&a.out, names)?;
    let d = nswrist_design::design(&spec, pareto).map_err(flag_error)?;
    let files = nswrist_report::design_files(&d)?;
    let mut set = OutputSet::create(&a.out, names)?;
    crate::warn_stale(set.removed_stale());
    for (name, bytes) in &files {
        set.put(name, bytes)?;
    }
    set.commit()?;
    if a.json {
        out!("{}", serde_json::to_string(&d)?);
    } else {
        out!(raw "{}", nswrist_report::design_markdown(&d));
        out!("wrote {}/{{{}}}", a.out.display(), names.join(", "));
    }
    if d.solved {
        Ok(())
    } else {
        Err(Failure::Check(format!(
            "design: no layout within the bounds met the target {} and every constraint (best found: worst cond {}, violation {}); written as the best found",
            Sig(spec.target_condition),
            Sig(d.figures.worst_condition),
            Sig(d.violation)
        )))
    }
}

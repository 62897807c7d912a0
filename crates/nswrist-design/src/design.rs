//! Optimal design: the joint layout that minimises the worst conditioning over the
//! workspace (or a weighted mix with stroke use and speed), under the stroke, a minimum
//! joint separation, the limbs' clearance from the sphere and a non-singular home.
//!
//! The search is argmin's particle swarm (Kennedy & Eberhart, "Particle swarm
//! optimization", 1995) over the scaled joint coordinates, seeded by ChaCha8, its swarm's
//! costs evaluated in parallel and collected in order; then argmin's Nelder–Mead (Nelder &
//! Mead, 1965) polishes the best point. Both see the workspace on a search grid; the
//! result is judged on the check grid, the one `nswrist workspace` reports on.

use argmin::core::{CostFunction, Error as ArgminError, Executor, State};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use nalgebra::Rotation3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use nswrist_geometry::{Geometry, GeometrySpec};

use crate::DesignError;
use crate::error::in_range;
use crate::layout::{JointBounds, Layout, Symmetry};
use crate::pose::PoseFigures;
use crate::workspace::{Sampling, WorkspaceReport, WorkspaceSpec, analyse};

/// The cost of a layout the geometry layer refuses (coincident joints, singular home…).
const REFUSED: f64 = 1e6;
/// Every infeasible layout costs at least this, so that any feasible one is better.
const INFEASIBLE: f64 = 100.0;
/// Condition numbers are capped here before their logarithm (an exact singularity is ∞).
const CONDITION_CAP: f64 = 1e12;
/// Constraint violations are counted in units of this many metres.
const VIOLATION_UNIT: f64 = 0.01;
/// The most poses a design may evaluate the wrist at, over all its searches: 100 times
/// the default design (about 2 × 10⁷, 30 s on this project's 2 cores), so a design ends
/// within about an hour here whatever its flags.
pub const MAX_SEARCH_WORK: u64 = 2_000_000_000;

/// What the design minimises over the workspace.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Objective {
    /// log₁₀ of the worst cond(D⁻¹N).
    Condition,
    /// (`condition`·log₁₀(worst cond(D⁻¹N)) + `stroke`·(share of the stroke used) +
    /// `speed`·(largest limb speed needed for a unit rotation rate, m/s per rad/s)) / the
    /// sum of the weights.
    ///
    /// Normalised, the mix stays below the cost of every infeasible layout: log₁₀ of the
    /// condition is capped at 12, a feasible layout uses at most all of its stroke, and the
    /// speed is at most max_i |A_i| ≤ 15 m within any bounds
    /// (|(A_i × p_i)_xy| ≤ |A_i × (p_i − A_i)| ≤ |A_i| d_i).
    Mix {
        /// Weight of log₁₀ of the worst condition.
        condition: f64,
        /// Weight of the share of the stroke used.
        stroke: f64,
        /// Weight of the largest speed needed.
        speed: f64,
    },
}

/// The second figure of a Pareto front against the worst condition.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ParetoFigure {
    /// The share of the stroke the workspace uses.
    Stroke,
    /// The largest limb speed needed for a unit rotation rate.
    Speed,
}

/// A design problem and how to search it. [`DesignSpec::new`] gives the defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DesignSpec {
    /// The workspace bound c, rad.
    pub c: f64,
    /// The actuator stroke [min, max], m: every limb inside it at every pose.
    pub stroke: [f64; 2],
    /// Where the joints may be.
    pub bounds: JointBounds,
    /// Mirror symmetry or none.
    pub symmetry: Symmetry,
    /// The least distance between the two joints of one body, m.
    pub min_separation: f64,
    /// The least distance from O to a limb at any pose (the sphere's radius plus a
    /// margin), m.
    pub min_clearance: f64,
    /// The largest cond(D⁻¹N) allowed at home.
    pub max_home_condition: f64,
    /// A layout is a solution when its worst cond(D⁻¹N) on the check grid is at most this.
    pub target_condition: f64,
    /// What is minimised.
    pub objective: Objective,
    /// The seed of the swarm.
    pub seed: u64,
    /// Particles of the swarm.
    pub particles: u64,
    /// Iterations of the swarm.
    pub iterations: u64,
    /// Iterations of the Nelder–Mead polish.
    pub polish_iterations: u64,
    /// The poses the search sees.
    pub search_grid: Sampling,
    /// The search tightens the stroke at both ends and raises the clearance by this
    /// much, m: its grid misses the extremes between its points, which the check grid
    /// sees.
    pub search_margin: f64,
    /// The poses the result is judged on.
    pub check_grid: Sampling,
}

impl DesignSpec {
    /// The defaults for workspace bound `c` (rad) and `stroke` (m): default bounds, mirror
    /// symmetry, joints ≥ 5 cm apart, limbs ≥ 3 cm from O (a sphere of 2.5 cm radius and
    /// 5 mm of margin), home condition ≤ 10, target 50, worst-condition objective, seed
    /// 1, 48 particles × 120 iterations and 300 polish iterations on a 13 × 13 × 19 grid
    /// with a 5 mm margin on the stroke and the clearance, judged on the 41 × 41 × 37
    /// grid.
    pub fn new(c: f64, stroke: [f64; 2]) -> Self {
        Self {
            c,
            stroke,
            bounds: JointBounds::default(),
            symmetry: Symmetry::Mirror,
            min_separation: 0.05,
            min_clearance: 0.03,
            max_home_condition: 10.0,
            target_condition: 50.0,
            objective: Objective::Condition,
            seed: 1,
            particles: 48,
            iterations: 120,
            polish_iterations: 300,
            search_grid: Sampling::Grid {
                alpha: 13,
                beta: 13,
                gamma: 19,
            },
            search_margin: 0.005,
            check_grid: Sampling::DEFAULT_GRID,
        }
    }

    /// Check every field.
    ///
    /// # Errors
    /// [`DesignError`] naming the field.
    pub fn validate(&self) -> Result<(), DesignError> {
        // A grid's error names the grid it is about.
        let named = |grid: &'static str| {
            move |e: DesignError| match e {
                DesignError::CountOutOfRange {
                    parameter: "grid",
                    value,
                    expected,
                } => DesignError::CountOutOfRange {
                    parameter: grid,
                    value,
                    expected,
                },
                e => e,
            }
        };
        WorkspaceSpec::new(self.c, self.search_grid, self.stroke).map_err(named("search_grid"))?;
        WorkspaceSpec::new(self.c, self.check_grid, self.stroke).map_err(named("check_grid"))?;
        self.bounds.validate()?;
        in_range(
            "min_separation",
            self.min_separation,
            0.0,
            10.0,
            "in [0, 10] m",
        )?;
        in_range(
            "min_clearance",
            self.min_clearance,
            0.0,
            10.0,
            "in [0, 10] m",
        )?;
        in_range(
            "max_home_condition",
            self.max_home_condition,
            1.0,
            1e6,
            "in [1, 1e6]",
        )?;
        in_range(
            "target_condition",
            self.target_condition,
            1.0,
            1e12,
            "in [1, 1e12]",
        )?;
        in_range("search_margin", self.search_margin, 0.0, 1.0, "in [0, 1] m")?;
        if let Objective::Mix {
            condition,
            stroke,
            speed,
        } = self.objective
        {
            for w in [condition, stroke, speed] {
                in_range("weights", w, 0.0, 1e6, "weights in [0, 1e6], not all 0")?;
            }
            if condition + stroke + speed == 0.0 {
                return Err(DesignError::OutOfRange {
                    parameter: "weights",
                    value: 0.0,
                    expected: "weights in [0, 1e6], not all 0",
                });
            }
        }
        let counts = [
            ("particles", self.particles, 2, 10_000),
            ("iterations", self.iterations, 0, 100_000),
            ("polish_iterations", self.polish_iterations, 0, 100_000),
        ];
        for (name, n, lo, hi) in counts {
            if !(lo..=hi).contains(&n) {
                return Err(DesignError::CountOutOfRange {
                    parameter: name,
                    value: n,
                    expected: match name {
                        "particles" => "2 to 10000",
                        _ => "0 to 100000",
                    },
                });
            }
        }
        Ok(())
    }

    /// The most poses a design with `pareto_points` Pareto points evaluates the wrist at
    /// in its searches: the search grid's poses × the cost evaluations of one search (the
    /// swarm's particles × (iterations + 1), the polish's (iterations + 1) × (variables +
    /// 2) at most) × (1 + `pareto_points`), saturating.
    pub fn search_work(&self, pareto_points: u64) -> u64 {
        self.search_grid
            .len()
            .saturating_mul(self.search_costs())
            .saturating_mul(pareto_points.saturating_add(1))
    }

    /// Cost evaluations of one search, at most.
    fn search_costs(&self) -> u64 {
        let n = self.layout().dimension() as u64;
        let swarm = self
            .particles
            .saturating_mul(self.iterations.saturating_add(1));
        let polish = self
            .polish_iterations
            .saturating_add(1)
            .saturating_mul(n + 2);
        swarm.saturating_add(polish).saturating_add(1)
    }

    fn layout(&self) -> Layout<'_> {
        Layout {
            bounds: &self.bounds,
            symmetry: self.symmetry,
        }
    }
}

/// A layout's figures on a set of poses: what the cost and the constraints read.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LayoutFigures {
    /// The worst cond(D⁻¹N).
    pub worst_condition: f64,
    /// The worst condition of the FK Newton matrix.
    pub worst_fk_condition: f64,
    /// The poses where det H has the other sign than at home (a singular set between).
    pub sign_changes: u64,
    /// The poses the figures are over.
    pub poses: u64,
    /// The shortest and longest limb lengths, m.
    pub lengths: [f64; 2],
    /// The largest limb speed needed for a unit rotation rate, m/s per rad/s.
    pub max_speed: f64,
    /// The least distance from O to a limb, m.
    pub min_clearance: f64,
    /// cond(D⁻¹N) at home.
    pub home_condition: f64,
    /// |A_1 − A_2| and |B_1 − B_2|, m.
    pub separation: [f64; 2],
}

impl LayoutFigures {
    /// The figures of `g` over `rotations`.
    pub fn over(g: &Geometry, rotations: &[Rotation3<f64>]) -> Self {
        let home = PoseFigures::at(g, &Rotation3::identity());
        let mut out = Self {
            worst_condition: home.condition,
            worst_fk_condition: home.fk_condition,
            sign_changes: 0,
            poses: rotations.len() as u64,
            lengths: [
                home.lengths[0].min(home.lengths[1]),
                home.lengths[0].max(home.lengths[1]),
            ],
            max_speed: home.speed,
            min_clearance: home.clearance,
            home_condition: home.condition,
            separation: [
                (g.base_joint(0) - g.base_joint(1)).norm(),
                (g.platform_joint(0) - g.platform_joint(1)).norm(),
            ],
        };
        let sign = home.det.signum();
        for r in rotations {
            let f = PoseFigures::at(g, r);
            // `max` would drop a NaN: a pose whose figure cannot be computed is the worst.
            out.worst_condition = worst(out.worst_condition, f.condition);
            out.worst_fk_condition = worst(out.worst_fk_condition, f.fk_condition);
            if f.det.signum() != sign {
                out.sign_changes += 1;
            }
            for d in f.lengths {
                out.lengths[0] = out.lengths[0].min(d);
                out.lengths[1] = out.lengths[1].max(d);
            }
            out.max_speed = out.max_speed.max(f.speed);
            out.min_clearance = out.min_clearance.min(f.clearance);
        }
        out
    }

    /// The share of `stroke` the limbs use.
    pub fn stroke_use(&self, stroke: [f64; 2]) -> f64 {
        (self.lengths[1] - self.lengths[0]) / (stroke[1] - stroke[0])
    }

    /// The constraints' violation in units of 1 cm (and of decades of the home
    /// condition, and of shares of poses past the singular set); 0 when all hold.
    pub fn violation(&self, spec: &DesignSpec) -> f64 {
        let over = |x: f64| x.max(0.0) / VIOLATION_UNIT;
        over(spec.stroke[0] - self.lengths[0])
            + over(self.lengths[1] - spec.stroke[1])
            + over(spec.min_separation - self.separation[0])
            + over(spec.min_separation - self.separation[1])
            + over(spec.min_clearance - self.min_clearance)
            + (self.home_condition / spec.max_home_condition)
                .log10()
                .max(0.0)
            + if self.sign_changes > 0 {
                // Graded, so that the swarm sees the way to fewer crossings.
                1.0 + 10.0 * self.sign_changes as f64 / self.poses.max(1) as f64
            } else {
                0.0
            }
    }

    /// The objective's value (without constraints).
    pub fn objective(&self, spec: &DesignSpec) -> f64 {
        let log_condition = self.worst_condition.min(CONDITION_CAP).log10();
        let log_condition = if log_condition.is_nan() {
            CONDITION_CAP.log10()
        } else {
            log_condition
        };
        match spec.objective {
            Objective::Condition => log_condition,
            Objective::Mix {
                condition,
                stroke,
                speed,
            } => {
                (condition * log_condition
                    + stroke * self.stroke_use(spec.stroke)
                    + speed * self.max_speed)
                    / (condition + stroke + speed)
            }
        }
    }
}

fn worst(a: f64, b: f64) -> f64 {
    if b.is_nan() || b > a { b } else { a }
}

/// The cost argmin minimises: a feasible layout costs its objective, an infeasible one
/// [`INFEASIBLE`] plus its violation, a refused one [`REFUSED`].
struct Cost<'a> {
    spec: &'a DesignSpec,
    objective: Objective,
    rotations: &'a [Rotation3<f64>],
}

impl Cost<'_> {
    fn value(&self, x: &[f64]) -> f64 {
        let Ok(g) = self.spec.layout().geometry(x) else {
            return REFUSED;
        };
        let f = LayoutFigures::over(&g, self.rotations);
        let m = self.spec.search_margin;
        let spec = DesignSpec {
            objective: self.objective,
            stroke: [self.spec.stroke[0] + m, self.spec.stroke[1] - m],
            min_clearance: self.spec.min_clearance + m,
            ..self.spec.clone()
        };
        let violation = f.violation(&spec);
        if violation > 0.0 {
            INFEASIBLE + violation
        } else {
            f.objective(&spec)
        }
    }
}

impl CostFunction for Cost<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Self::Param) -> Result<f64, ArgminError> {
        Ok(self.value(x))
    }
}

/// One weighted search of a Pareto front: a layout with its worst condition and second
/// figure on the check grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParetoPoint {
    /// The weight of log₁₀ of the worst condition (the second figure has 1 − this).
    pub weight: f64,
    /// The worst cond(D⁻¹N) on the check grid.
    pub worst_condition: f64,
    /// The second figure on the check grid.
    pub figure: f64,
    /// Whether the layout meets every constraint on the check grid.
    pub feasible: bool,
    /// Whether it is on the front: feasible, and no other feasible point of the front is
    /// at least as good in both figures and better in one (nor an equal one earlier).
    pub on_front: bool,
    /// The layout.
    pub geometry: GeometrySpec,
}

/// A two-figure Pareto front against the worst condition: every weighted search, in the
/// order searched (the weight of the condition from 0 up to 1), marked on or off the front.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParetoFront {
    /// The second figure.
    pub figure: ParetoFigure,
    /// Every search's point.
    pub points: Vec<ParetoPoint>,
}

impl ParetoFront {
    /// The points on the front, by increasing worst condition.
    pub fn front(&self) -> Vec<&ParetoPoint> {
        let mut front: Vec<&ParetoPoint> = self.points.iter().filter(|p| p.on_front).collect();
        front.sort_by(|a, b| a.worst_condition.total_cmp(&b.worst_condition));
        front
    }
}

/// The outcome of a design.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Design {
    /// The problem solved.
    pub spec: DesignSpec,
    /// The best layout found.
    pub geometry: GeometrySpec,
    /// Whether it is a solution: every constraint holds and its worst cond(D⁻¹N) on the
    /// check grid is at most the target.
    pub solved: bool,
    /// Its figures on the check grid.
    pub figures: LayoutFigures,
    /// The default layout's figures on the same grid.
    pub default_figures: LayoutFigures,
    /// Its workspace report on the check grid.
    pub report: WorkspaceReport,
    /// The default layout's.
    pub default_report: WorkspaceReport,
    /// The constraints' violation of the best layout (0: all hold).
    pub violation: f64,
    /// The best cost the search reached, on the search grid.
    pub search_cost: f64,
    /// Cost evaluations made.
    pub evaluations: u64,
    /// The best layout's scaled variables in [0, 1].
    pub variables: Vec<f64>,
    /// The Pareto front, when asked for.
    pub pareto: Option<ParetoFront>,
}

/// The rotations of a sampling's poses.
fn rotations(
    c: f64,
    sampling: Sampling,
    stroke: [f64; 2],
) -> Result<Vec<Rotation3<f64>>, DesignError> {
    let spec = WorkspaceSpec::new(c, sampling, stroke)?;
    Ok((0..sampling.len())
        .map(|k| spec.pose(k).rotation())
        .collect())
}

/// Swarm then polish under `objective`; the best scaled variables, their cost and the
/// evaluations made.
fn search(
    spec: &DesignSpec,
    objective: Objective,
    seed: u64,
    poses: &[Rotation3<f64>],
) -> Result<(Vec<f64>, f64, u64), DesignError> {
    let n = spec.layout().dimension();
    let optimiser = |e: ArgminError| DesignError::Optimiser(e.to_string());
    let cost = Cost {
        spec,
        objective,
        rotations: poses,
    };
    // The default layout (clamped into the box) competes too: the search never returns a
    // layout worse than it when it is feasible.
    let start = spec.layout().scaled(&Geometry::default());
    let mut best = Best {
        cost: cost.value(&start),
        point: start,
        evaluations: 1,
    };
    if spec.iterations > 0 {
        let swarm = ParticleSwarm::new((vec![0.0; n], vec![1.0; n]), spec.particles as usize)
            .with_rng_generator(ChaCha8Rng::seed_from_u64(seed));
        let result = Executor::new(cost, swarm)
            .configure(|s| s.max_iters(spec.iterations))
            .run()
            .map_err(optimiser)?;
        let state = result.state();
        best.offer(
            cost_evaluations(&result.problem),
            state.get_best_param().map(|p| p.position.clone()),
            state.get_best_cost(),
        );
    }
    if spec.polish_iterations > 0 {
        let cost = Cost {
            spec,
            objective,
            rotations: poses,
        };
        // A simplex of 5 % steps along each axis, inside the box.
        let simplex: Vec<Vec<f64>> = std::iter::once(best.point.clone())
            .chain((0..n).map(|j| {
                let mut v = best.point.clone();
                v[j] = if v[j] > 0.5 { v[j] - 0.05 } else { v[j] + 0.05 };
                v
            }))
            .collect();
        let solver = NelderMead::new(simplex)
            .with_sd_tolerance(1e-10)
            .map_err(optimiser)?;
        let result = Executor::new(ClampedCost(cost), solver)
            .configure(|s| s.max_iters(spec.polish_iterations))
            .run()
            .map_err(optimiser)?;
        let state = result.state();
        best.offer(
            cost_evaluations(&result.problem),
            state
                .get_best_param()
                .map(|p| p.iter().map(|v| v.clamp(0.0, 1.0)).collect()),
            state.get_best_cost(),
        );
    }
    Ok((best.point, best.cost, best.evaluations))
}

/// The best point of a search so far, its cost and the evaluations made.
struct Best {
    point: Vec<f64>,
    cost: f64,
    evaluations: u64,
}

impl Best {
    /// Count a solver's `evaluations` and keep its best `point` if its `cost` is lower.
    fn offer(&mut self, evaluations: u64, point: Option<Vec<f64>>, cost: f64) {
        self.evaluations += evaluations;
        if let Some(p) = point.filter(|_| cost < self.cost) {
            self.point = p;
            self.cost = cost;
        }
    }
}

/// The cost evaluations an argmin run counted on its problem.
fn cost_evaluations<O>(problem: &argmin::core::Problem<O>) -> u64 {
    problem.counts.get("cost_count").copied().unwrap_or(0)
}

/// Nelder–Mead is unbounded: it sees the cost of the point clamped into the box.
struct ClampedCost<'a>(Cost<'a>);

impl CostFunction for ClampedCost<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Self::Param) -> Result<f64, ArgminError> {
        let clamped: Vec<f64> = x.iter().map(|v| v.clamp(0.0, 1.0)).collect();
        // Outside the box the cost grows with the distance, so the simplex comes back.
        let outside: f64 = x.iter().zip(&clamped).map(|(a, b)| (a - b).abs()).sum();
        Ok(self.0.value(&clamped) + outside)
    }
}

/// Design a layout for `spec`.
///
/// Deterministic: the same spec (seed included) gives the same design, bit for bit,
/// whatever the size of rayon's pool.
///
/// ```no_run
/// use nswrist_design::{design, DesignSpec};
/// let d = design(&DesignSpec::new(1.0, [0.15, 0.6]), None).unwrap();
/// assert!(d.solved && d.figures.worst_condition <= 50.0);
/// ```
///
/// # Errors
/// [`DesignError`] naming a field of `spec`, or the optimiser's own failure.
pub fn design(
    spec: &DesignSpec,
    pareto: Option<(ParetoFigure, u64)>,
) -> Result<Design, DesignError> {
    spec.validate()?;
    let pareto_points = match pareto {
        Some((_, points)) if !(2..=64).contains(&points) => {
            return Err(DesignError::CountOutOfRange {
                parameter: "pareto",
                value: points,
                expected: "2 to 64 points",
            });
        }
        Some((_, points)) => points,
        None => 0,
    };
    let work = spec.search_work(pareto_points);
    if work > MAX_SEARCH_WORK {
        return Err(DesignError::TooMuchWork {
            poses: spec.search_grid.len(),
            costs: spec.search_costs(),
            searches: pareto_points + 1,
            work,
        });
    }
    let search_poses = rotations(spec.c, spec.search_grid, spec.stroke)?;
    let (best, search_cost, mut evaluations) =
        search(spec, spec.objective, spec.seed, &search_poses)?;
    let geometry = spec.layout().geometry(&best)?;
    let check = WorkspaceSpec::new(spec.c, spec.check_grid, spec.stroke)?;
    let check_poses = rotations(spec.c, spec.check_grid, spec.stroke)?;
    let figures = LayoutFigures::over(&geometry, &check_poses);
    let default_figures = LayoutFigures::over(&Geometry::default(), &check_poses);
    let violation = figures.violation(spec);
    let report = analyse(&geometry, &check).report();
    let default_report = analyse(&Geometry::default(), &check).report();
    let solved = violation == 0.0 && figures.worst_condition <= spec.target_condition;
    let mut front = None;
    if let Some((figure, points)) = pareto {
        let mut searched = Vec::new();
        for k in 0..points {
            let weight = k as f64 / (points - 1) as f64;
            let objective = match figure {
                ParetoFigure::Stroke => Objective::Mix {
                    condition: weight,
                    stroke: 1.0 - weight,
                    speed: 0.0,
                },
                ParetoFigure::Speed => Objective::Mix {
                    condition: weight,
                    stroke: 0.0,
                    speed: 1.0 - weight,
                },
            };
            let (x, _, used) = search(
                spec,
                objective,
                spec.seed.wrapping_add(k + 1),
                &search_poses,
            )?;
            evaluations += used;
            let g = spec.layout().geometry(&x)?;
            let f = LayoutFigures::over(&g, &check_poses);
            searched.push(ParetoPoint {
                weight,
                worst_condition: f.worst_condition,
                figure: match figure {
                    ParetoFigure::Stroke => f.stroke_use(spec.stroke),
                    ParetoFigure::Speed => f.max_speed,
                },
                feasible: f.violation(spec) == 0.0,
                on_front: false,
                geometry: g.into(),
            });
        }
        mark_front(&mut searched);
        front = Some(ParetoFront {
            figure,
            points: searched,
        });
    }
    Ok(Design {
        spec: spec.clone(),
        geometry: geometry.into(),
        solved,
        figures,
        default_figures,
        report,
        default_report,
        violation,
        search_cost,
        evaluations,
        variables: best,
        pareto: front,
    })
}

/// Mark the feasible points no other feasible point beats (at least as good in both
/// figures, better in one); of equal points only the first is on the front.
fn mark_front(points: &mut [ParetoPoint]) {
    let beats = |q: &ParetoPoint, p: &ParetoPoint| {
        q.worst_condition <= p.worst_condition
            && q.figure <= p.figure
            && (q.worst_condition < p.worst_condition || q.figure < p.figure)
    };
    let equal = |q: &ParetoPoint, p: &ParetoPoint| {
        q.worst_condition == p.worst_condition && q.figure == p.figure
    };
    let on: Vec<bool> = points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            p.feasible
                && !points
                    .iter()
                    .enumerate()
                    .any(|(j, q)| q.feasible && (beats(q, p) || (j < i && equal(q, p))))
        })
        .collect();
    for (p, on) in points.iter_mut().zip(on) {
        p.on_front = on;
    }
}

/// The figures of `g` on `sampling` (for a report of a given layout beside a design).
///
/// # Errors
/// [`DesignError`] naming `c`, `grid` or `stroke`.
pub fn layout_figures(
    g: &Geometry,
    c: f64,
    sampling: Sampling,
    stroke: [f64; 2],
) -> Result<LayoutFigures, DesignError> {
    Ok(LayoutFigures::over(g, &rotations(c, sampling, stroke)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small(seed: u64) -> DesignSpec {
        DesignSpec {
            seed,
            particles: 8,
            iterations: 4,
            polish_iterations: 10,
            search_grid: Sampling::Grid {
                alpha: 5,
                beta: 5,
                gamma: 7,
            },
            check_grid: Sampling::Grid {
                alpha: 7,
                beta: 7,
                gamma: 9,
            },
            ..DesignSpec::new(1.0, [0.15, 0.6])
        }
    }

    #[test]
    fn the_same_seed_gives_the_same_design_on_1_and_2_threads() {
        let run = |threads: usize, seed: u64| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| design(&small(seed), None).unwrap())
        };
        let one = run(1, 7);
        let two = run(2, 7);
        let bits = |d: &Design| d.variables.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&one), bits(&two));
        assert_eq!(one, two);
        // …and another seed searches elsewhere.
        assert_ne!(bits(&run(2, 8)), bits(&one));
    }

    #[test]
    fn violations_count_each_constraint() {
        let spec = DesignSpec::new(1.0, [0.15, 0.6]);
        let g = Geometry::default();
        let poses = rotations(
            1.0,
            Sampling::Grid {
                alpha: 9,
                beta: 9,
                gamma: 13,
            },
            [0.15, 0.6],
        )
        .unwrap();
        let f = LayoutFigures::over(&g, &poses);
        // The default wrist is singular inside its workspace (det H changes sign), and
        // some poses bring a limb within 3 cm of O; the rest holds.
        assert!(f.sign_changes > 0);
        assert!(f.min_clearance < 0.03);
        let want =
            1.0 + 10.0 * f.sign_changes as f64 / f.poses as f64 + (0.03 - f.min_clearance) / 0.01;
        assert!(
            (f.violation(&spec) - want).abs() < 1e-12,
            "{}",
            f.violation(&spec)
        );
        let tight = DesignSpec {
            stroke: [0.25, 0.6],
            ..spec.clone()
        };
        let want_tight = want + (0.25 - f.lengths[0]) / 0.01;
        assert!((f.violation(&tight) - want_tight).abs() < 1e-9);
        let apart = DesignSpec {
            min_separation: 0.5,
            ..spec.clone()
        };
        let want_apart = want + (0.5 - f.separation[0]) / 0.01 + (0.5 - f.separation[1]) / 0.01;
        assert!((f.violation(&apart) - want_apart).abs() < 1e-9);
        let home = DesignSpec {
            max_home_condition: 2.0,
            ..spec
        };
        let want_home = want + (f.home_condition / 2.0).log10();
        assert!((f.violation(&home) - want_home).abs() < 1e-9);
    }

    #[test]
    fn the_front_keeps_only_undominated_feasible_points() {
        let p = |c: f64, s: f64, feasible: bool| ParetoPoint {
            weight: 0.0,
            worst_condition: c,
            figure: s,
            feasible,
            on_front: false,
            geometry: Geometry::default().into(),
        };
        let mut points = vec![
            p(20.0, 0.4, true),
            p(10.0, 0.5, true),
            p(15.0, 0.6, true),
            p(5.0, 0.1, false),
            p(10.0, 0.5, true),
        ];
        mark_front(&mut points);
        let on: Vec<bool> = points.iter().map(|q| q.on_front).collect();
        // (15, 0.6) is beaten by (10, 0.5); the infeasible point and the repeat are off.
        assert_eq!(on, [true, true, false, false, false]);
        let front = ParetoFront {
            figure: ParetoFigure::Stroke,
            points,
        };
        let got: Vec<(f64, f64)> = front
            .front()
            .iter()
            .map(|q| (q.worst_condition, q.figure))
            .collect();
        assert_eq!(got, [(10.0, 0.5), (20.0, 0.4)]);
    }

    #[test]
    fn bad_specs_are_named() {
        let mut s = DesignSpec::new(1.0, [0.15, 0.6]);
        s.particles = 1;
        assert!(
            design(&s, None)
                .unwrap_err()
                .to_string()
                .starts_with("`particles` = 1")
        );
        let s = DesignSpec {
            objective: Objective::Mix {
                condition: 0.0,
                stroke: 0.0,
                speed: 0.0,
            },
            ..DesignSpec::new(1.0, [0.15, 0.6])
        };
        assert!(
            s.validate()
                .unwrap_err()
                .to_string()
                .starts_with("`weights`")
        );
        let s = DesignSpec::new(1.0, [0.15, 0.6]);
        assert!(
            design(&s, Some((ParetoFigure::Stroke, 1)))
                .unwrap_err()
                .to_string()
                .starts_with("`pareto` = 1")
        );
        assert!(
            DesignSpec::new(1.6, [0.15, 0.6])
                .validate()
                .unwrap_err()
                .to_string()
                .starts_with("`c`")
        );
        // A grid's error names that grid: too few points on one, too many on the other.
        let (few, many) = ([1, 5, 5], [5, 5, 100_002]);
        for (search, check, name) in [(few, [5; 3], "search_grid"), ([5; 3], many, "check_grid")] {
            let grid = |[alpha, beta, gamma]: [u64; 3]| Sampling::Grid { alpha, beta, gamma };
            let s = DesignSpec {
                search_grid: grid(search),
                check_grid: grid(check),
                ..DesignSpec::new(1.0, [0.15, 0.6])
            };
            assert_eq!(s.validate().unwrap_err().parameter(), Some(name));
        }
    }

    #[test]
    fn a_search_over_its_work_bound_is_refused_before_it_starts() {
        let default = DesignSpec::new(1.0, [0.15, 0.6]);
        // The default: 13 × 13 × 19 poses × (48 × 121 + 301 × 8 + 1) evaluations.
        assert_eq!(default.search_work(0), 3211 * (48 * 121 + 301 * 8 + 1));
        assert_eq!(default.search_work(5), 6 * default.search_work(0));
        assert!(default.search_work(64) < MAX_SEARCH_WORK);
        let huge = DesignSpec {
            search_grid: Sampling::Grid {
                alpha: 100,
                beta: 100,
                gamma: 100,
            },
            ..default.clone()
        };
        let e = design(&huge, None).unwrap_err();
        assert!(
            matches!(
                e,
                DesignError::TooMuchWork {
                    poses: 1_000_000,
                    searches: 1,
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("more than 2000000000"), "{e}");
        let counts = DesignSpec {
            particles: 10_000,
            iterations: 100_000,
            polish_iterations: 100_000,
            ..default
        };
        assert!(counts.search_work(64) > MAX_SEARCH_WORK);
        assert!(matches!(
            design(&counts, Some((ParetoFigure::Speed, 64))),
            Err(DesignError::TooMuchWork { searches: 65, .. })
        ));
    }

    #[test]
    fn a_weighted_mix_keeps_every_feasible_layout_below_every_infeasible_one() {
        // The worst a feasible layout can score under any weights: the condition capped at
        // 1e12, all of the stroke used, the speed at the bounds' largest |A_i|.
        let f = LayoutFigures {
            worst_condition: f64::INFINITY,
            worst_fk_condition: f64::INFINITY,
            sign_changes: 0,
            poses: 1,
            lengths: [0.15, 0.6],
            max_speed: (10.0f64 * 10.0 + 10.0 * 10.0).sqrt(),
            min_clearance: 1.0,
            home_condition: 1.0,
            separation: [1.0, 1.0],
        };
        for (condition, stroke, speed) in [
            (1e6, 0.0, 0.0),
            (0.0, 1e6, 0.0),
            (0.0, 0.0, 1e6),
            (1e6, 1e6, 1e6),
        ] {
            let spec = DesignSpec {
                objective: Objective::Mix {
                    condition,
                    stroke,
                    speed,
                },
                ..DesignSpec::new(1.0, [0.15, 0.6])
            };
            let cost = f.objective(&spec);
            assert!(cost < INFEASIBLE, "{cost}");
        }
        // Normalised: scaling the weights leaves the cost as it is.
        let mix = |w: f64| DesignSpec {
            objective: Objective::Mix {
                condition: w,
                stroke: 2.0 * w,
                speed: 3.0 * w,
            },
            ..DesignSpec::new(1.0, [0.15, 0.6])
        };
        let g = LayoutFigures {
            worst_condition: 20.0,
            max_speed: 0.2,
            ..f
        };
        assert!((g.objective(&mix(1.0)) - g.objective(&mix(1e5))).abs() < 1e-12);
        let want = (20f64.log10() + 2.0 * 1.0 + 3.0 * 0.2) / 6.0;
        assert!((g.objective(&mix(1.0)) - want).abs() < 1e-15);
    }
}

//! Optimal plans: the feasible plan's sweeps reshaped by a Nelder–Mead search over the
//! coefficients of the path g and of the time scaling, for least energy or least time.

use nswrist_geometry::Euler;
use serde::{Deserialize, Serialize};

use crate::nelder_mead::{NelderMead, Report};
use crate::plan::{ENERGY_PANELS, MAX_SWEEPS, Plan};
use crate::planner::{Path, check_duration};
use crate::sweep::{PATH_LEN, SPEED_LEN, Sweep};
use crate::{LimbLimits, PlanError, PlanLimits, Planner};

/// What a plan optimises.
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_plan::{Basis, Objective, PlanLimits, Planner};
/// let planner = Planner::new(PlanLimits::default()).unwrap();
/// let path = planner.path(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO).unwrap(); // Section VI
/// let small = Basis { path: 1, speed: 1 }; // a small basis keeps the example quick
/// let plan = |o| path.solve_with(6.0, o, small).unwrap();
/// let (feasible, energy) = (plan(Objective::Feasible), plan(Objective::Energy));
/// // Less energy than the feasible plan in the same 6 s, never below (Δα² + Δβ²)/T.
/// assert!(energy.energy() < feasible.energy() && energy.energy() >= 1.25 / 6.0);
/// // The least time lies between α alone (1 s at 1 rad/s plus a 0.1 s ramp) and T*.
/// let time = plan(Objective::Time);
/// assert!(time.duration() >= 1.1 && time.duration() <= path.shortest_duration());
/// assert_eq!(time.objective(), Objective::Time);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// Today's planner: the fastest plan of a fixed family (quintic time scaling, cubic
    /// path), stretched to the duration. Optimises nothing; the initial guess of the others.
    #[default]
    Feasible,
    /// Least ∫₀ᵀ (v1² + v2²) dt for the given duration.
    Energy,
    /// Least duration under the rate and acceleration limits.
    Time,
}

impl Objective {
    /// The name used in files and on the command line.
    ///
    /// ```
    /// use nswrist_plan::Objective;
    /// for o in [Objective::Feasible, Objective::Energy, Objective::Time] {
    ///     assert_eq!(toml::Value::try_from(o).unwrap().as_str(), Some(o.name()));
    /// }
    /// ```
    pub const fn name(self) -> &'static str {
        match self {
            Self::Feasible => "feasible",
            Self::Energy => "energy",
            Self::Time => "time",
        }
    }
}

/// The most path basis functions a [`Basis`] may ask for.
pub const MAX_PATH_BASIS: usize = PATH_LEN - 4;
/// The most speed basis functions a [`Basis`] may ask for.
pub const MAX_SPEED_BASIS: usize = SPEED_LEN - 1;

/// The size of the search space of each sweep.
///
/// The path is g = (cubic Hermite of the feasible plan) + Δ·x²(1 − x)²·Σₖ θₖ·Lₖ(2x − 1)
/// over `path` shifted Legendre polynomials Lₖ, which keeps g and g' at both ends; the speed
/// polynomial is P ∝ 1 + Σⱼ θⱼ·Lⱼ(2τ − 1), j = 1..=`speed`; the ramp width r is one more
/// unknown. The default comes from the refinement study in the crate docs.
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_plan::{Basis, MAX_SPEED_BASIS, Objective, PlanError, PlanLimits, Planner};
/// assert_eq!(Basis::default(), Basis { path: 3, speed: 3 });
/// let planner = Planner::new(PlanLimits::default()).unwrap();
/// let (q0, home) = (Euler::new(1.0, 0.5, 0.1), Euler::ZERO);
/// let rich = Basis { path: 3, speed: MAX_SPEED_BASIS + 1 };
/// let e = planner.solve_with(&q0, &home, 6.0, Objective::Energy, rich).unwrap_err();
/// assert!(matches!(e, PlanError::InvalidParameter { parameter: "basis.speed", value: 9.0, .. }));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Basis {
    /// Path basis functions, 0..=[`MAX_PATH_BASIS`].
    pub path: usize,
    /// Speed basis functions, 0..=[`MAX_SPEED_BASIS`].
    pub speed: usize,
}

impl Default for Basis {
    fn default() -> Self {
        Self { path: 3, speed: 3 }
    }
}

/// Grid intervals per piece of a sweep while optimising (then golden-section refined).
const SEARCH_SAMPLES: usize = 32;
/// Gauss–Legendre panels per piece while optimising.
const SEARCH_PANELS: usize = 4;
/// Grid intervals per piece for the final check of the limits.
pub(crate) const CHECK_SAMPLES: usize = 2048;
/// Relative slack on a limit: rounding of a peak that the feasible plan meets with equality.
pub(crate) const LIMIT_SLACK: f64 = 1e-9;
/// Relative distance from a limit inside which the energy search is penalised.
const SEARCH_TIGHTEN: f64 = 1e-4;
/// The smallest ramp width r.
const MIN_RAMP: f64 = 1e-3;
/// Nelder–Mead iterations per sweep at most.
const MAX_ITERATIONS: usize = 4000;

/// x²(1 − x)²·Lₖ(2x − 1) and Lⱼ(2τ − 1) in monomials, lowest first.
fn legendre<const N: usize>(count: usize, bubble: bool) -> [[f64; N]; 10] {
    let mut out = [[0.0; N]; 10];
    // Shifted Legendre: L0 = 1, L1 = 2x − 1, (n + 1)L_{n+1} = (2n + 1)(2x − 1)Lₙ − n·L_{n−1}.
    let mut prev = [0.0; N];
    let mut cur = [0.0; N];
    cur[0] = 1.0;
    let mut all = [[0.0; N]; 10];
    for (n, slot) in all.iter_mut().enumerate().take(count.min(10)) {
        *slot = cur;
        let mut next = [0.0; N];
        let nf = n as f64;
        for k in 0..N {
            let mut v = -(2.0 * nf + 1.0) * cur[k] - nf * prev[k];
            if k > 0 {
                v += 2.0 * (2.0 * nf + 1.0) * cur[k - 1];
            }
            next[k] = v / (nf + 1.0);
        }
        prev = cur;
        cur = next;
    }
    for (o, l) in out.iter_mut().zip(all.iter()).take(count.min(10)) {
        if bubble {
            // Times x² − 2x³ + x⁴.
            for k in 0..N {
                let mut v = 0.0;
                if k >= 2 {
                    v += l[k - 2];
                }
                if k >= 3 {
                    v -= 2.0 * l[k - 3];
                }
                if k >= 4 {
                    v += l[k - 4];
                }
                o[k] = v;
            }
        } else {
            *o = *l;
        }
    }
    out
}

/// The most unknowns of one sweep's shape: path, ramp and speed coefficients.
const UNKNOWNS: usize = MAX_PATH_BASIS + 1 + MAX_SPEED_BASIS;
/// The unknowns of each sweep's shape.
type Shapes = [[f64; UNKNOWNS]; MAX_SWEEPS];

/// One sweep's search: the shape θ ↦ sweep, and its objective.
struct SweepSearch<'a> {
    base: Sweep,
    basis: Basis,
    limits: &'a PlanLimits,
    limbs: Option<&'a LimbLimits>,
    path: [[f64; PATH_LEN]; 10],
    speed: [[f64; SPEED_LEN]; 10],
    bound_alpha: f64,
    bound_beta: f64,
    /// The sweep's duration for [`Objective::Energy`]; `None` for [`Objective::Time`].
    duration: Option<f64>,
    /// The feasible sweep's unit energy, the penalty near a limit.
    penalty: f64,
}

impl SweepSearch<'_> {
    fn dimension(&self) -> usize {
        self.basis.path + 1 + self.basis.speed
    }

    /// θ = (path coefficients, r, speed coefficients); the feasible sweep is
    /// (0, ½, 0).
    fn start(&self) -> ([f64; UNKNOWNS], [f64; UNKNOWNS]) {
        let mut x = [0.0; UNKNOWNS];
        let mut step = [0.0; UNKNOWNS];
        let (p, s) = (self.basis.path, self.basis.speed);
        step[..p].fill(0.05);
        x[p] = 0.5;
        step[p] = -0.15;
        step[p + 1..=p + s].fill(0.2);
        (x, step)
    }

    fn shape(&self, theta: &[f64]) -> Option<Sweep> {
        let (p, s) = (self.basis.path, self.basis.speed);
        let r = theta[p];
        if !(MIN_RAMP..=0.5).contains(&r) {
            return None;
        }
        let mut sweep = self.base;
        sweep.ramp = r;
        for (k, th) in theta[..p].iter().enumerate() {
            for (c, b) in sweep.coeffs.iter_mut().zip(self.path[k]) {
                *c += self.base.delta * th * b;
            }
        }
        let mut speed = [0.0; SPEED_LEN];
        speed[0] = 1.0;
        for (j, th) in theta[p + 1..=p + s].iter().enumerate() {
            for (c, b) in speed.iter_mut().zip(self.speed[j + 1]) {
                *c += th * b;
            }
        }
        sweep.speed = speed;
        let n = sweep.rate_integral();
        if !(n.is_finite() && n > 1e-9) {
            return None;
        }
        for c in &mut sweep.speed {
            *c /= n;
        }
        Some(sweep)
    }

    /// The shortest duration of `sweep` under the rate and acceleration limits, from its
    /// unit-time peaks; `None` outside the workspace bounds.
    fn shortest(&self, sweep: &Sweep, peaks: &[f64; 6], samples: usize) -> Option<f64> {
        let [alpha, beta, v1, v2, a1, a2] = *peaks;
        let ok = alpha <= self.bound_alpha * (1.0 + LIMIT_SLACK)
            && beta <= self.bound_beta * (1.0 + LIMIT_SLACK);
        let l = self.limits;
        let t = (v1 / l.v1_max)
            .max(v2 / l.v2_max)
            .max((a1 / l.a1_max).sqrt())
            .max((a2 / l.a2_max).sqrt());
        let (t, ok) = match self.limbs {
            Some(l) => {
                let (speed, in_stroke) = l.unit_peaks(sweep, samples);
                (t.max(speed / l.speed_max()), ok && in_stroke)
            }
            None => (t, ok),
        };
        (ok && t.is_finite()).then_some(t)
    }

    /// The value to minimise: unit energy (at the fixed duration, within the limits) or the
    /// shortest duration; +∞ when infeasible.
    fn cost(&self, theta: &[f64], samples: usize, panels: usize) -> f64 {
        let Some(sweep) = self.shape(theta) else {
            return f64::INFINITY;
        };
        let Some(shortest) = self.shortest(&sweep, &sweep.unit_peaks(samples, false), samples)
        else {
            return f64::INFINITY;
        };
        match self.duration {
            Some(t) if shortest <= t * (1.0 + LIMIT_SLACK) => {
                let e = sweep.unit_energy(panels);
                // Within SEARCH_TIGHTEN of a limit (where the feasible start may sit) a
                // shape costs twice the start's energy, so the search moves strictly inside
                // the limits, where the sampled peaks cannot hide a violation.
                let e = if shortest > t * (1.0 - SEARCH_TIGHTEN) {
                    e + self.penalty
                } else {
                    e
                };
                if e.is_finite() { e } else { f64::INFINITY }
            }
            Some(_) => f64::INFINITY,
            None => shortest,
        }
    }
}

impl Planner {
    /// A rest-to-rest plan for `objective`, with the default [`Basis`].
    ///
    /// `duration` is the planned duration for [`Objective::Feasible`] and
    /// [`Objective::Energy`]; [`Objective::Time`] finds its own (and ignores it, beyond
    /// validating it).
    ///
    /// # Errors
    /// As [`Self::plan`]: for [`Objective::Energy`], [`PlanError::TooShort`] when `duration`
    /// is below the feasible plan's shortest duration (its initial guess).
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_plan::{Objective, PlanLimits, Planner};
    /// let planner = Planner::new(PlanLimits::default()).unwrap();
    /// let (q0, home) = (Euler::new(0.5, 0.2, 0.05), Euler::ZERO);
    /// // The least-time plan lies between the bound of α alone, 0.5 + 0.1 s, and the
    /// // feasible family's shortest.
    /// let fast = planner.solve(&q0, &home, 1.0, Objective::Time).unwrap();
    /// let feasible = planner.shortest_duration(&q0, &home).unwrap();
    /// assert!(fast.duration() >= 0.6 && fast.duration() <= feasible);
    /// ```
    pub fn solve(
        &self,
        start: &Euler,
        goal: &Euler,
        duration: f64,
        objective: Objective,
    ) -> Result<Plan, PlanError> {
        self.solve_with(start, goal, duration, objective, Basis::default())
    }

    /// [`Self::solve`] with a chosen basis (for the refinement study).
    ///
    /// # Errors
    /// As [`Self::solve`]; [`PlanError::InvalidParameter`] naming `basis.path` or
    /// `basis.speed` beyond [`MAX_PATH_BASIS`], [`MAX_SPEED_BASIS`].
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_plan::{Basis, Objective, PlanLimits, Planner};
    /// let planner = Planner::new(PlanLimits::default()).unwrap();
    /// let (q0, home) = (Euler::new(1.0, 0.5, 0.1), Euler::ZERO);
    /// // K = J = 0: only the ramp width is free. The refinement study's first row.
    /// let bare = Basis { path: 0, speed: 0 };
    /// let plan = planner.solve_with(&q0, &home, 6.0, Objective::Energy, bare).unwrap();
    /// assert!((plan.energy() - 0.253182).abs() < 1e-6, "{}", plan.energy());
    /// // Between the feasible plan's 0.339784 rad²/s and (Δα² + Δβ²)/T = 1.25/6.
    /// assert!(plan.energy() < 0.339784 && plan.energy() > 1.25 / 6.0);
    /// ```
    pub fn solve_with(
        &self,
        start: &Euler,
        goal: &Euler,
        duration: f64,
        objective: Objective,
        basis: Basis,
    ) -> Result<Plan, PlanError> {
        check_solve(duration, basis)?;
        self.path(start, goal)?
            .solve_with(duration, objective, basis)
    }
}

impl Path {
    /// [`Planner::solve`] along this path: the same plan, without the path search.
    ///
    /// # Errors
    /// As [`Planner::solve`], except the errors of the search, which [`Planner::path`]
    /// reported.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_plan::{Objective, PlanLimits, Planner};
    /// let planner = Planner::new(PlanLimits::default()).unwrap();
    /// let (q0, home) = (Euler::new(0.5, 0.2, 0.05), Euler::ZERO);
    /// // One search, then plans of any duration and objective along it.
    /// let path = planner.path(&q0, &home).unwrap();
    /// let fast = path.solve(1.0, Objective::Time).unwrap();
    /// // α alone needs 0.5 s at 1 rad/s plus a 0.1 s ramp; T* is the feasible family's.
    /// assert!(fast.duration() >= 0.6 && fast.duration() <= path.shortest_duration());
    /// assert_eq!(path.solve(6.0, Objective::Feasible).unwrap().duration(), 6.0);
    /// ```
    pub fn solve(&self, duration: f64, objective: Objective) -> Result<Plan, PlanError> {
        self.solve_with(duration, objective, Basis::default())
    }

    /// [`Planner::solve_with`] along this path.
    ///
    /// # Errors
    /// As [`Planner::solve_with`], except the errors of the search.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_plan::{Basis, Objective, PlanLimits, Planner};
    /// let planner = Planner::new(PlanLimits::default()).unwrap();
    /// let path = planner.path(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO).unwrap();
    /// let least = |k| path.solve_with(1.0, Objective::Time, Basis { path: k, speed: k });
    /// // The refinement study: 1.456 s with the ramp alone, 1.148 s with K = J = 1,
    /// // against T* = 1.875 s and the bound 1.1 s.
    /// let (t0, t1) = (least(0).unwrap().duration(), least(1).unwrap().duration());
    /// assert!((t0 - 1.45632).abs() < 1e-5 && (t1 - 1.14813).abs() < 1e-5);
    /// assert!(1.1 <= t1 && t1 < t0 && t0 < path.shortest_duration());
    /// ```
    pub fn solve_with(
        &self,
        duration: f64,
        objective: Objective,
        basis: Basis,
    ) -> Result<Plan, PlanError> {
        check_solve(duration, basis)?;
        let base = match objective {
            Objective::Feasible => self.plan(duration)?,
            Objective::Energy => match self.plan(duration) {
                Err(PlanError::TooShort { .. }) => {
                    return self.energy_from_time(duration, basis);
                }
                other => other?,
            },
            Objective::Time => {
                let shortest = self.shortest_duration();
                if shortest <= 0.0 {
                    let mut plan = self.plan(duration)?;
                    plan.objective = Objective::Time;
                    return Ok(plan);
                }
                self.plan(shortest)?
            }
        };
        if objective == Objective::Feasible || base.count == 0 {
            let mut plan = base;
            plan.objective = objective;
            return Ok(plan);
        }
        let optimised = self.planner.optimise(&base, objective, basis, None).0;
        // A sweep is only replaced by a shorter one, but the sum of the sweeps' times can
        // land a few ulps above the start's T* when none shortens (trial 418 of seed 1 at
        // 10⁵ samples: 6.64179 s both); the least-time plan is then the feasible plan at
        // T* itself, so it is never longer than T*.
        if objective == Objective::Time
            && (optimised.duration > base.duration || optimised.duration.is_nan())
        {
            let mut plan = base;
            plan.objective = Objective::Time;
            plan.iterations = optimised.iterations;
            return Ok(plan);
        }
        Ok(optimised)
    }

    /// Least energy in a `duration` shorter than the feasible plan's T*: start from the
    /// least-time plan's shapes, stretched to `duration`.
    fn energy_from_time(&self, duration: f64, basis: Basis) -> Result<Plan, PlanError> {
        let shortest = self.shortest_duration();
        let feasible = self.plan(shortest)?;
        let (time, shapes) = self
            .planner
            .optimise(&feasible, Objective::Time, basis, None);
        if duration < time.duration {
            let l = self.planner.limits();
            return Err(PlanError::TooShort {
                duration,
                shortest: time.duration,
                v1_max: l.v1_max,
                v2_max: l.v2_max,
                a1_max: l.a1_max,
                a2_max: l.a2_max,
            });
        }
        // The feasible knots, each sweep lasting its least time stretched by one factor.
        let mut base = feasible;
        base.duration = duration;
        let stretch = duration / time.duration;
        for (b, t) in base.sweeps[..base.count].iter_mut().zip(time.sweeps()) {
            b.duration = t.duration * stretch;
        }
        Ok(self
            .planner
            .optimise(&base, Objective::Energy, basis, Some(&shapes))
            .0)
    }
}

/// What a solve checks before any work: the basis sizes, then the duration.
fn check_solve(duration: f64, basis: Basis) -> Result<(), PlanError> {
    check_basis(basis)?;
    check_duration(duration)
}

/// The basis sizes must not exceed [`MAX_PATH_BASIS`], [`MAX_SPEED_BASIS`].
fn check_basis(basis: Basis) -> Result<(), PlanError> {
    for (parameter, value, max) in [
        ("basis.path", basis.path, MAX_PATH_BASIS),
        ("basis.speed", basis.speed, MAX_SPEED_BASIS),
    ] {
        if value > max {
            return Err(PlanError::InvalidParameter {
                parameter,
                value: value as f64,
                reason: "too many basis functions",
            });
        }
    }
    Ok(())
}

impl Planner {
    /// Reshape every sweep of `base` for `objective`, from the shapes `starts` (default: the
    /// feasible sweep itself); a sweep keeps its start shape unless the optimum beats it
    /// (or the start breaks a limit) and meets every limit on the dense check.
    /// Returns the plan and the unknowns of each sweep's shape.
    fn optimise(
        &self,
        base: &Plan,
        objective: Objective,
        basis: Basis,
        starts: Option<&Shapes>,
    ) -> (Plan, Shapes) {
        let limits = self.limits();
        let inner = limits.c - limits.margin;
        let mut plan = *base;
        plan.objective = objective;
        let mut iterations = 0;
        let mut shortest = 0.0;
        let mut shapes = [[0.0; UNKNOWNS]; MAX_SWEEPS];
        for (k, s) in plan.sweeps[..plan.count].iter_mut().enumerate() {
            let alpha_ends = s.alpha0.abs().max((s.alpha0 + s.delta).abs());
            let beta_ends = s.z2_at(0.0).asin().abs().max(s.z2_at(1.0).asin().abs());
            let search = SweepSearch {
                base: *s,
                basis,
                limits,
                limbs: self.limbs(),
                path: legendre(basis.path, true),
                speed: legendre(basis.speed + 1, false),
                bound_alpha: inner.max(alpha_ends),
                bound_beta: inner.max(beta_ends),
                duration: (objective == Objective::Energy).then_some(s.duration),
                penalty: s.unit_energy(SEARCH_PANELS),
            };
            let n = search.dimension();
            let (mut x0, step) = search.start();
            // The start shape: the feasible sweep itself, or the given unknowns.
            let mut fallback = *s;
            if let Some(th) = starts.map(|st| st[k]) {
                if let Some(shape) = search.shape(&th[..n]) {
                    x0 = th;
                    fallback = Sweep {
                        duration: s.duration,
                        t0: s.t0,
                        ..shape
                    };
                }
            }
            let f = |th: &[f64]| search.cost(th, SEARCH_SAMPLES, SEARCH_PANELS);
            let Report { x, iterations: it } =
                NelderMead::new(MAX_ITERATIONS).minimise(&x0[..n], &step[..n], f);
            iterations += it;
            let fallback_shortest = search.shortest(
                &fallback,
                &fallback.unit_peaks(CHECK_SAMPLES, true),
                CHECK_SAMPLES,
            );
            let mut chosen = (fallback, fallback_shortest.unwrap_or(s.duration), x0);
            if let Some(candidate) = search.shape(&x[..n]) {
                if let Some(t) = search.shortest(
                    &candidate,
                    &candidate.unit_peaks(CHECK_SAMPLES, true),
                    CHECK_SAMPLES,
                ) {
                    let better = match search.duration {
                        Some(d) => {
                            let start_ok =
                                fallback_shortest.is_some_and(|t0| t0 <= d * (1.0 + LIMIT_SLACK));
                            t <= d * (1.0 + LIMIT_SLACK)
                                && (!start_ok
                                    || candidate.unit_energy(ENERGY_PANELS)
                                        < fallback.unit_energy(ENERGY_PANELS))
                        }
                        None => fallback_shortest.is_none_or(|t0| t < t0),
                    };
                    if better {
                        chosen = (candidate, t, x);
                    }
                }
            }
            shapes[k] = chosen.2;
            let chosen = (chosen.0, chosen.1);
            let (mut sweep, t) = chosen;
            sweep.duration = match objective {
                Objective::Time => t,
                _ => s.duration,
            };
            shortest += t;
            *s = sweep;
        }
        let mut t0 = 0.0;
        for s in &mut plan.sweeps[..plan.count] {
            s.t0 = t0;
            t0 += s.duration;
        }
        if objective == Objective::Time {
            plan.duration = t0;
        }
        plan.shortest = shortest;
        plan.iterations = iterations;
        plan.measure(CHECK_SAMPLES);
        (plan, shapes)
    }
}

/// Evaluate a polynomial basis function (for tests).
#[cfg(test)]
fn eval<const N: usize>(c: &[f64; N], x: f64) -> f64 {
    crate::sweep::poly(c, x)[0]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::poly;

    #[test]
    fn shifted_legendre_polynomials_are_orthogonal_and_the_bubbles_vanish_at_the_ends() {
        let l: [[f64; SPEED_LEN]; 10] = legendre(6, false);
        for i in 0..6 {
            for j in 0..6 {
                let ip = crate::sweep::gauss(0.0, 1.0, |x| eval(&l[i], x) * eval(&l[j], x));
                let expect = if i == j {
                    1.0 / (2.0 * i as f64 + 1.0)
                } else {
                    0.0
                };
                assert!((ip - expect).abs() < 1e-13, "{i} {j}: {ip}");
            }
        }
        let b: [[f64; PATH_LEN]; 10] = legendre(MAX_PATH_BASIS, true);
        for row in b.iter().take(MAX_PATH_BASIS) {
            for x in [0.0, 1.0] {
                let [v, d, _, _] = poly(row, x);
                assert!(v.abs() < 1e-14 && d.abs() < 1e-12, "{v} {d}");
            }
        }
    }
}

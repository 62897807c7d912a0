//! Motion planning for the nS-2SPU wrist: smooth rest-to-rest references that obey the
//! nonholonomic constraint exactly, stay in the workspace and meet rate and acceleration
//! limits -- feasible, least energy in a chosen time, or least time.
//!
//! Equation, Theorem and Remark numbers refer to *Motion Control of an Underactuated
//! Parallel Robot with First Order Nonholonomic Constraint*, the paper nswrist implements
//! (with the project's errata applied).
//!
//! The wrist can follow only paths with γ̇ = sin β · α̇ (eq. 16). In chain form
//! (eqs. 17–18), ż1 = u1, ż2 = u2, ż3 = z2·u1 with z = (α, sin β, γ), and the system is
//! differentially flat with flat outputs (z1, z3) wherever u1 ≠ 0: z2 = ż3/ż1, u2 = ż2
//! (Fliess, Lévine, Martin, Rouchon 1995; Murray & Sastry 1993, §3 on chained forms).
//! A [`Planner`] turns a start, a goal, a duration T, [`PlanLimits`] and an [`Objective`]
//! into a [`Plan`] ([`Planner::solve`]), whose [`Plan::sample`] gives the reference z_r(t),
//! u_r(t), u̇_r(t) (and α, β, γ, v, v̇).
//!
//! # Invariants
//! - A [`Plan`] that exists is feasible: |α|, |β| ≤ c at every instant, and ≤ c − margin
//!   wherever the start and the goal themselves allow it (room for the tracking error:
//!   a sweep never passes the |α|, |β| of its own ends), |v1| ≤ v1_max, |v2| ≤ v2_max,
//!   |v̇1| ≤ a1_max, |v̇2| ≤ a2_max (to a relative 1e-9, [`LIMIT_TOLERANCE`], where a limit
//!   is met with equality), ż_r = (u1r, u2r, z2r·u1r) exactly, u_r = 0 at both ends, and
//!   u_r, u̇_r continuous (also across the junctions of sweeps).
//! - A [`Planner`] that exists has valid limits (0 < c < π/2, 0 ≤ margin < c, rate and
//!   acceleration limits positive and finite).
//! - Evaluating a plan is closed form and allocates nothing; a plan is `Copy` (sweeps are
//!   stored inline, at most [`MAX_SWEEPS`]). Solving is deterministic: no randomness, no
//!   threads, a fixed order of operations.
//! - SI units: rad, s; v in rad/s, u1 in rad/s, u2 in 1/s, v̇ in rad/s².
//!
//! # Design decision
//! The flat output z3 is parametrised by z1 along the path, not by time. Rest to rest,
//! u1 = ż1 vanishes at both ends, where z2 = ż3/ż1 is 0/0 for time polynomials.
//! Written as γ = g(α) on each monotone run ("sweep") of α, sin β = g'(α) is a polynomial
//! with no quotient of rates at all: it stays finite while u1 → 0, and its end values are
//! simply the boundary conditions sin β_start, sin β_goal. Where α must reverse, the path
//! is split into sweeps joined at rest (u1 = 0), which is also where a time
//! parametrisation of the flat outputs would be singular. On a sweep
//! ```text
//! α = a_k + Δ_k·x(τ),   γ = g_k(x),   sin β = g_k'(x)/Δ_k,   τ = (t − t_k)/T_k
//! u1 = Δ_k·ẋ,  u2 = g_k''(x)·ẋ/Δ_k,  u̇2 = (g_k'''·ẋ² + g_k''·ẍ)/Δ_k
//! ```
//! so ż3 = g_k'·ẋ = z2·u1 holds identically, *whatever* g_k and the time scaling x(τ):
//! every shape an optimiser tries satisfies the constraint exactly, and the optimisation
//! needs no equality constraint at all. A replay through α̇ = v1, β̇ = v2, γ̇ = sin β·v1
//! ([`replay`], RK4) shows only the integrator's error (≈ 5e-11 rad on the paper's move).
//!
//! # The feasible planner ([`Objective::Feasible`], [`Planner::plan`])
//! Each sweep has the quintic time scaling x = σ(τ) = 10τ³ − 15τ⁴ + 6τ⁵ and a cubic Hermite
//! g_k: g_k(0) = γ_k, g_k(1) = γ_{k+1}, g_k'(0) = Δ_k·sin β_k, g_k'(1) = Δ_k·sin β_{k+1}.
//! sin β is quadratic in x: its peak, hence max |β|, is in closed form. The path is, in order
//! of preference:
//! 1. one sweep from the start to the goal (needs α_start ≠ α_goal);
//! 2. two sweeps through a via point (α1, sin β1, γ1) at rest, α1 and sin β1 on a grid over
//!    the workspace, γ1 minimising max |sin β| (a convex function of γ1: golden section);
//! 3. 3 to [`MAX_SWEEPS`] sweeps reversing at ±A with sin β = 0 at the reversals, for large
//!    changes of γ.
//!
//! Via points and reversals lie within |α| ≤ c − margin, their sin β within sin(c − margin).
//! Among the feasible candidates the one with the shortest duration wins (a candidate whose
//! α alone needs longer than the best so far is skipped unevaluated).
//! **Time scaling:** every rate of a sweep scales like 1/T_k and every acceleration like
//! 1/T_k², so its shortest duration is T_k* = max(|Δ_k|·15/8 / v1_max, max|v2|·T_k / v2_max,
//! (|Δ_k|·10/√3 / a1_max)^½, (max|v̇2|·T_k² / a2_max)^½) from a unit-time sweep; the plan
//! needs T* = Σ T_k*, and for T ≥ T* each sweep gets T_k = T_k*·T/T* (all limits met);
//! for T < T* the planner refuses with [`PlanError::TooShort`] carrying T*.
//! T* is the shortest duration *of this family*, not the minimum-time motion of the wrist.
//! The search depends on the start, the goal and the limits only: [`Planner::path`] does it
//! once, and its [`Path`] gives T* and the plans of every duration and objective
//! ([`Path::plan`], [`Path::solve`]) bit for bit as [`Planner::plan`] and
//! [`Planner::solve`], which search each time.
//!
//! # Optimal plans ([`Objective::Energy`], [`Objective::Time`])
//! Both start from the feasible plan (its knots and, for energy, its split of T among the
//! sweeps) and reshape each sweep over a richer family that contains the feasible sweep.
//! For a duration below the feasible T* the energy search starts instead from the least-time
//! shapes stretched to T (refused with [`PlanError::TooShort`] below the least time).
//! The family:
//! ```text
//! g = (cubic Hermite) + Δ·x²(1 − x)²·Σ_{k<K} θ_k·L_k(2x − 1)      (same ends, same slopes)
//! dx/dτ = W(τ)·P(τ),  W = ψ(τ/r) | 1 | ψ((1 − τ)/r),  ψ(s) = s²(2 − s)²,  ∫₀¹ W·P = 1
//! P ∝ 1 + Σ_{1≤j≤J} θ'_j·L_j(2τ − 1)
//! ```
//! with L the shifted Legendre polynomials and r ∈ [10⁻³, ½] the ramp width: ramps at rest
//! with zero acceleration, then a free speed profile. (r, P) = (½, 15/8) is the quintic.
//! x(τ) is evaluated exactly by Gauss–Legendre quadrature of its polynomial pieces.
//! - **energy**: minimise ∫₀ᵀ (v1² + v2²) dt = (1/T_k)·∫₀¹ (v1² + v2²)|_{unit time} dτ per
//!   sweep at its fixed T_k, subject to every limit;
//! - **time**: minimise T_k = max(peak v1/v1_max, peak v2/v2_max, (peak v̇1/a1_max)^½,
//!   (peak v̇2/a2_max)^½) of the unit-time shape, subject to the workspace bounds.
//!
//! The search is a deterministic Nelder–Mead simplex (adaptive coefficients, restarts)
//! with an extreme barrier: an infeasible shape costs +∞, so the best vertex is always
//! feasible and never worse than the feasible start. During the search the peaks come from
//! 32 samples per piece of W, refined by a parabola; the energy search keeps 1e-4 away from
//! each limit. The result is then checked on 2048 samples per piece refined by golden
//! section, and a sweep keeps its feasible shape unless the optimum passes that check and
//! beats it. Hence: an energy plan never uses more energy than the feasible plan of the same
//! duration, and a time plan is never longer than the feasible T*.
//! The time objective is a maximum of peaks (not smooth) and infeasible shapes are +∞, which
//! is why the method is derivative-free; with ≤ 7 unknowns per sweep Nelder–Mead is fast
//! enough, and a hand-written one (≈ 150 lines, tested on Rosenbrock, a constrained linear
//! and a 5-d quadratic) adds no dependency.
//!
//! **Refinement study** (the paper's move (1, 0.5, 0.1) → (0, 0, 0), default limits;
//! `tests/refinement.rs`):
//!
//! | K = J | energy in 6 s, rad²/s | iterations | least time, s | iterations |
//! |---|---|---|---|---|
//! | 0 | 0.253182 | 41 | 1.45632 | 23 |
//! | 1 | 0.244134 | 194 | 1.14813 | 247 |
//! | 2 | 0.243507 | 764 | 1.14371 | 834 |
//! | **3** | **0.243268** | 2555 | **1.14371** | 3156 |
//! | 4 | 0.243258 | 2836 | 1.15035 | 4000 (cap) |
//! | 5 | 0.243245 | 2471 | 1.17172 | 4000 (cap) |
//!
//! From K = 2 to 3 the energy changes by 0.098% and the time by < 0.001%; from 3 to 4 the
//! energy changes by 0.004%: the default [`Basis`] is K = J = 3. Beyond it the time search
//! meets its iteration cap before its optimum (a local, non-smooth search in 9 and more
//! unknowns) -- richer bases are not better there. For comparison, the feasible plan uses
//! 0.339784 rad²/s in 6 s and needs 1.875 s; python-control's flatsys plan with a
//! 10-coefficient polynomial basis, energy-optimised, uses 0.2626. The lower bound of the
//! least time is 1.1 s (α alone: 1 rad at 1 rad/s with 10 rad/s² ramps).
//!
//! # Domain and guarantees
//! Any start and goal with |α|, |β| ≤ c (γ free). [`PlanError::NoPath`] only for changes of
//! γ beyond what [`MAX_SWEEPS`] sweeps produce. The optimal plans are optimal within their
//! family and up to the local search, not proven global optima; [`Plan::lower_bound_duration`]
//! bounds the least time from below, and [`planning_trial`] checks a pair of start and goal
//! against every judgement of the validation.
//!
//! # Limb limits
//! [`Planner::with_limbs`] adds a stroke and a speed limit of the limbs ([`LimbLimits`]):
//! d_i = |R·B_i − A_i| (IK, eq. 5) and ḋ_i = (R·B_i − A_i)·(ω × R·B_i)/d_i with ω of
//! eqs. 12, 15. Limb speeds scale like 1/T, so they enter every shortest duration beside
//! the rate limits (feasible T*, the time search, the energy search's feasibility); a path
//! whose limbs leave the stroke is refused by the feasible planner
//! ([`PlanError::LimbStroke`]) and, for the optimal ones, by the barrier. The limb checks
//! sample the grid only (2048 points per piece in the final check, no refinement).
//!
//! ```
//! use nswrist_geometry::Euler;
//! use nswrist_plan::{Objective, PlanLimits, Planner};
//! let planner = Planner::new(PlanLimits::default()).unwrap();
//! // The paper's start (eq. 25) to home: one sweep of α.
//! let (a, b) = (Euler::new(1.0, 0.5, 0.1), Euler::ZERO);
//! let plan = planner.plan(&a, &b, 6.0).unwrap();
//! assert_eq!(plan.sweeps().len(), 1);
//! // Too fast for |v1| ≤ 1 rad/s: refused with the shortest duration, 15/8 s for Δα = 1.
//! let err = planner.plan(&a, &b, 1.0).unwrap_err();
//! assert!(matches!(err, nswrist_plan::PlanError::TooShort { shortest, .. } if shortest >= 1.875));
//! // Least energy in 6 s, and least time.
//! let energy = planner.solve(&a, &b, 6.0, Objective::Energy).unwrap();
//! assert!(energy.energy() <= 0.2626 && energy.energy() < plan.energy());
//! let time = planner.solve(&a, &b, 6.0, Objective::Time).unwrap();
//! assert!(time.duration() < 1.875 && time.duration() >= time.lower_bound_duration());
//! ```
#![deny(missing_docs)]

mod error;
mod limbs;
mod nelder_mead;
mod optimal;
mod plan;
mod planner;
mod reference;
mod request;
mod sweep;
mod table;
mod trial;

pub use error::PlanError;
pub use limbs::LimbLimits;
pub use optimal::{Basis, MAX_PATH_BASIS, MAX_SPEED_BASIS, Objective};
pub use plan::{MAX_SWEEPS, Plan, PlanPeaks, Reference};
pub use planner::{DEFAULT_ACCEL, DEFAULT_MARGIN, Path, PlanLimits, PlanSpec, Planner};
pub use request::{
    MAX_REPLAY_STEPS, MAX_RESAMPLES, MAX_ROWS, MIN_REPLAY_STEPS, MIN_RESAMPLES, PlanRequest,
    REPLAY_RATE, RESAMPLE_RATE, Verification, replay_steps, resample_count, verify,
};
pub use sweep::{PATH_LEN, SPEED_LEN, Sweep};
pub use table::TABLE_COLUMNS;
pub use trial::{LIMIT_TOLERANCE, PlanningOutcome, Replay, limit_ratio, planning_trial, replay};

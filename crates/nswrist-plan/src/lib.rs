//! Feasible motion planning for the nS-2SPU wrist: smooth rest-to-rest references that obey
//! the nonholonomic constraint, stay in the workspace and meet rate limits in a chosen time.
//!
//! The wrist can follow only paths with γ̇ = sin β · α̇ (eq. 16). In chain form
//! (eqs. 17–18), ż1 = u1, ż2 = u2, ż3 = z2·u1 with z = (α, sin β, γ), and the system is
//! differentially flat with flat outputs (z1, z3) wherever u1 ≠ 0: z2 = ż3/ż1, u2 = ż2
//! (Fliess, Lévine, Martin, Rouchon 1995; Murray & Sastry 1993, §3 on chained forms).
//! A [`Planner`] turns a start, a goal, a duration T and [`PlanLimits`] into a [`Plan`],
//! whose [`Plan::sample`] gives the reference z_r(t), u_r(t), u̇_r(t) (and α, β, γ, v, v̇).
//!
//! # Invariants
//! - A [`Plan`] that exists is feasible: |α|, |β| ≤ c at every instant, and ≤ c − margin
//!   wherever the start and the goal themselves allow it (room for the tracking error:
//!   a sweep never passes the |α|, |β| of its own ends), |v1| ≤ v1_max and
//!   |v2| ≤ v2_max, ż_r = (u1r, u2r, z2r·u1r) exactly, u_r = 0 at both ends, and u_r, u̇_r
//!   continuous (also across the junctions of sweeps).
//! - A [`Planner`] that exists has valid limits (0 < c < π/2, rate limits positive).
//! - Building a plan allocates nothing (sweeps are stored inline, at most [`MAX_SWEEPS`]);
//!   evaluating one is closed form. A plan is `Copy`.
//! - SI units: rad, s; v in rad/s, u1 in rad/s, u2 in 1/s.
//!
//! # Design decision
//! The flat output z3 is parametrised by z1 along the path, not by time. Rest to rest,
//! u1 = ż1 vanishes at both ends, where z2 = ż3/ż1 is 0/0 for time polynomials.
//! Written as γ = g(α) on each monotone run ("sweep") of α, sin β = g'(α) is a polynomial
//! with no quotient of rates at all: it stays finite while u1 → 0, and its end values are
//! simply the boundary conditions sin β_start, sin β_goal. Where α must reverse, the path
//! is split into sweeps joined at rest (u1 = 0), which is also where a time
//! parametrisation of the flat outputs would be singular.
//!
//! # Algorithm
//! Each sweep k runs α from a_k to a_k + Δ_k with the quintic time scaling
//! ```text
//! x(t) = σ((t − t_k)/T_k),   σ(τ) = 10τ³ − 15τ⁴ + 6τ⁵   (σ', σ'' = 0 at τ = 0, 1)
//! α = a_k + Δ_k·x,   γ = g_k(x)  (cubic Hermite),   sin β = g_k'(x)/Δ_k
//! g_k(0) = γ_k, g_k(1) = γ_{k+1}, g_k'(0) = Δ_k·sin β_k, g_k'(1) = Δ_k·sin β_{k+1}
//! u1 = Δ_k·ẋ,  u2 = g_k''(x)·ẋ/Δ_k,  u̇2 = (g_k'''·ẋ² + g_k''·ẍ)/Δ_k
//! ```
//! so ż3 = g_k'·ẋ = z2·u1 holds identically. sin β is quadratic in x: its peak, hence max |β|,
//! is in closed form. The path is, in order of preference:
//! 1. one sweep from the start to the goal (needs α_start ≠ α_goal);
//! 2. two sweeps through a via point (α1, sin β1, γ1) at rest, α1 and sin β1 on a grid over
//!    the workspace, γ1 minimising max |sin β| (a convex function of γ1: golden section);
//! 3. 3 to [`MAX_SWEEPS`] sweeps reversing at ±A with sin β = 0 at the reversals, for large
//!    changes of γ.
//!
//! Via points and reversals lie within |α| ≤ c − margin, their sin β within sin(c − margin).
//! Among the feasible candidates the one with the shortest duration wins.
//! **Time scaling:** every rate of a sweep scales like 1/T_k, so its shortest duration is
//! T_k* = max(|Δ_k|·15/8 / v1_max, max_τ |v2|·T_k / v2_max) from a unit-time sweep; the plan
//! needs T* = Σ T_k*, and for T ≥ T* each sweep gets T_k = T_k*·T/T* (all limits met);
//! for T < T* the planner refuses with [`PlanError::TooShort`] carrying T*.
//!
//! # Domain and guarantees
//! Any start and goal with |α|, |β| ≤ c (γ free). The search is a grid, so T* is the shortest
//! duration *of the family searched*, not the minimum-time motion of the wrist.
//! [`PlanError::NoPath`] only for changes of γ beyond what [`MAX_SWEEPS`] sweeps produce.
//!
//! ```
//! use nswrist_geometry::Euler;
//! use nswrist_plan::{PlanLimits, Planner};
//! let planner = Planner::new(PlanLimits::default()).unwrap();
//! // The paper's start (eq. 25) to home: one sweep of α.
//! let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
//! assert_eq!(plan.sweeps().len(), 1);
//! // Too fast for |v1| ≤ 1 rad/s: refused with the shortest duration, 15/8 s for Δα = 1.
//! let err = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 1.0).unwrap_err();
//! assert!(matches!(err, nswrist_plan::PlanError::TooShort { shortest, .. } if shortest >= 1.875));
//! ```
#![deny(missing_docs)]

mod error;
mod nelder_mead;
mod optimal;
mod plan;
mod planner;
mod sweep;
mod trial;

pub use error::PlanError;
pub use optimal::{Basis, MAX_PATH_BASIS, MAX_SPEED_BASIS, Objective};
pub use plan::{MAX_SWEEPS, Plan, PlanPeaks, Reference};
pub use planner::{DEFAULT_ACCEL, DEFAULT_MARGIN, PlanLimits, PlanSpec, Planner};
pub use sweep::{PATH_LEN, SPEED_LEN, Sweep};
pub use trial::{LIMIT_TOLERANCE, PlanningOutcome, Replay, limit_ratio, planning_trial, replay};

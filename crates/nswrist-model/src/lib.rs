//! Nonholonomic Euler kinematics of the nS-2SPU wrist and its chain form.
//!
//! Equation, Theorem and Remark numbers refer to *Motion Control of an Underactuated
//! Parallel Robot with First Order Nonholonomic Constraint*, the paper nswrist implements
//! (with the project's errata applied).
//!
//! The passive sphere-and-roller joint forbids rotation about the base z axis
//! (k_bᵀ ω = 0). In fixed XYZ Euler angles q = (α, β, γ) this constraint is one row,
//! and its null space gives a driftless two-input system, which a change of coordinates
//! turns into the chain form every controller of `nswrist-control` works on.
//! This crate knows nothing about limbs (that is `nswrist-kinematics`) nor about
//! controllers.
//!
//! # Invariants
//! - SI units: radians, seconds; inputs in rad/s (v, u1) or 1/s (u2).
//! - The chain form is defined only for |β| < π/2 (|z2| < 1); every map that needs it
//!   refuses the outside with a [`ModelError`] naming the field, never a NaN.
//! - No heap allocation; every type is `Copy`. With default features off the crate is
//!   `#![no_std]` without an allocator (float functions from `libm`).
//!
//! # Design decision
//! Error coordinates about a goal are returned as a plain [`ChainState`], not a new type:
//! they satisfy the very same chain form (ė1 = u1, ė2 = u2, ė3 = e2·u1), so one
//! controller written for "regulate z to 0" regulates to any goal by being fed
//! e = [`ChainGoal::error`]. A separate type would force every controller to be written
//! twice or generic for no gain.
//!
//! # Contents
//! - [`angular_velocity_matrix`]: ω = E(q)·q̇ (eqs. 12–13)
//!   ```text
//!   E = [[cβcγ, −sγ, 0], [cβsγ, cγ, 0], [−sβ, 0, 1]]
//!   ```
//! - [`constraint_row`]: k_bᵀ ω = [−sβ, 0, 1]·q̇ = 0 (eq. 14).
//! - [`null_space`]: G = [[1, 0], [0, 1], [sβ, 0]] (eq. 15);
//!   [`euler_rates`]: α̇ = v1, β̇ = v2, γ̇ = sβ·v1 (eq. 16);
//!   [`angular_velocity`]: ω = E·G·v; [`flow`]: the exact arc of eq. 16 with v held.
//! - [`ChainState::from_euler`] / [`ChainState::to_euler`]: z = (α, sin β, γ) (eq. 17);
//!   [`ChainInput::from_euler_input`] / [`ChainInput::to_euler_input`]: u1 = v1,
//!   u2 = cos β·v2, back v2 = u2 / cos β (eq. 17); [`ChainState::derivative`]:
//!   ż1 = u1, ż2 = u2, ż3 = z2·u1 (eq. 18). Domain |β| < π/2, |z2| < 1.
//!   [`ChartPoint`]: a point of that domain with sin β and cos β computed once, shared
//!   by the chain state, the input map and the exact flow.
//! - [`SigmaState`]: w = (z1, z3/z1, z2) (eq. 19), domain z1 ≠ 0;
//!   [`SigmaState::derivative`]: under u1 = −k·z1,
//!   ẇ1 = −k·w1, **ẇ2 = k·w2 − k·w3**, ẇ3 = u2 (eq. 20 *as corrected*; the printed
//!   k·w1 − k·w2 is wrong, and a test shows it).
//! - [`ChainGoal`]: e1 = z1 − z1d, e2 = z2 − z2d, e3 = z3 − z3d − z2d·(z1 − z1d) and back
//!   (Remark 1); e obeys the chain form again.
//! - [`ChainReference`]: a reference trajectory z_r(t), u_r(t), u̇_r(t) in chain form,
//!   provided by the planner and followed by the tracking controller.
//! - [`rk4_step`] / [`rk4_step_staged`] / [`try_rk4_step_staged`]: the project's one fixed-step integrator, classical
//!   RK4 on any fixed-size state, with the stage time given to the right-hand side.
//! - [`golden_section`]: the project's one golden-section search.
//! - [`GaussLegendre`]: n-point Gauss–Legendre rules (nodes by Newton on Pₙ) and their
//!   error factor, for the γ quadrature of the exact-hold flow; [`HeldFlow`]: the flow of
//!   eq. 16 over one sample with v held and a disturbance whose integral is known in
//!   closed form (α, β exact, γ by Gauss–Legendre with enough points for round-off).
//! - [`Dop853`]: adaptive Dormand–Prince 8(5,3) with its order-7 dense output, one step
//!   at a time, the integrator of the continuous-time closed loop (the project's one
//!   adaptive integrator and step-size control); [`OdeStats`] counts its work.
//!
//! ```
//! use nswrist_geometry::Euler;
//! use nswrist_model::{ChainInput, ChainState, EulerInput};
//! // The paper's start (eq. 25): z = (1, sin 0.5, 0.1).
//! let q = Euler::new(1.0, 0.5, 0.1);
//! let z = ChainState::from_euler(&q).unwrap();
//! let u = ChainInput::from_euler_input(EulerInput::new(0.2, 1.0), q.beta).unwrap();
//! // ż3 = z2·u1 = γ̇ = sin β·v1.
//! assert!((z.derivative(u).z3 - 0.5f64.sin() * 0.2).abs() < 1e-15);
//! ```
#![cfg_attr(not(feature = "std"), no_std)]
#![deny(missing_docs)]

mod chain;
mod dop853;
mod error;
mod gauss;
mod goal;
mod held;
mod kinematics;
mod reference;
mod rk4;
mod search;
mod sigma;

pub use chain::{ChainInput, ChainState, ChartPoint, TRIG_CONSISTENCY};
pub use dop853::{Dop853, OdeFailure, OdeStats};
pub use error::ModelError;
pub use gauss::{GaussLegendre, MAX_GAUSS_POINTS};
pub use goal::ChainGoal;
pub use held::{
    HeldFlow, HeldRule, MAX_HELD_SINUSOIDS, PHASE_BLOCK, PhaseCache, PhaseTable, Phases, Sinusoid,
};
pub use kinematics::{
    EulerInput, angular_velocity, angular_velocity_matrix, constraint_row, euler_rates, flow,
    null_space,
};
pub use reference::{ChainReference, ReferencePoint};
pub use rk4::{RkStage, rk4_step, rk4_step_staged, try_rk4_step_staged};
pub use search::golden_section;
pub use sigma::SigmaState;

/// The nalgebra this crate's signatures use, so a dependent needs no pinned copy.
pub use nalgebra;

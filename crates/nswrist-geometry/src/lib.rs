//! Geometry of the nS-2SPU underactuated parallel wrist: joint layout, frames and the
//! fixed XYZ Euler convention.
//!
//! Equation, Theorem and Remark numbers refer to *Motion Control of an Underactuated
//! Parallel Robot with First Order Nonholonomic Constraint*, the paper nswrist implements
//! (with the project's errata applied).
//!
//! The wrist is a platform on a passive sphere at O, steered by two prismatic (SPU)
//! limbs. A roller on the sphere forbids rotation about the base z axis.
//! This crate says *where things are*; the kinematics crate says how they move.
//!
//! ```
//! use nswrist_geometry::{Euler, Geometry, WorkspaceBound};
//! // The default layout and the paper's start (eq. 25), inside its bound c = 1 rad.
//! let g = Geometry::default();
//! let q = Euler::new(1.0, 0.5, 0.1);
//! assert!(WorkspaceBound::new(1.0).unwrap().contains(&q));
//! // Limb i's length is |R·B_i − A_i| (eq. 5).
//! let r = q.rotation();
//! let d1 = (r * g.platform_joint(0) - g.base_joint(0)).norm();
//! assert!(d1 > 0.15 && d1 < 0.6, "{d1} m");
//! // Back to the angles (eq. 8).
//! let back = Euler::from_rotation(&r).unwrap();
//! assert!((back.alpha - 1.0).abs() < 1e-14);
//! ```
//!
//! # Invariants
//! - A [`Geometry`] that exists is valid (finite, non-degenerate, non-singular at home);
//!   a [`WorkspaceBound`] that exists lies in (0, π/2).
//! - SI units: metres and radians.
//! - No IO and no heap allocation: with default features off the crate is `#![no_std]`
//!   and needs no allocator (float functions then come from `libm`).
//!
//! # Design decision
//! Joints are stored as points A_i, B_i rather than as the paper's (c_i, a_i, e_i, b_i):
//! the products c_i a_i = A_i and e_i b_i = B_i are all the equations ever use, and one
//! vector per joint cannot fall out of sync with its norm.
//!
//! # Contents
//! - [`Euler::rotation`]: R = Rz(γ) Ry(β) Rx(α) (eq. 1).
//! - [`Euler::from_rotation`]: eq. 8 with the + root (errata).
//! - [`EulerSinCos`]: the sines and cosines of eq. 1, read off a rotation without
//!   trigonometry.
//! - [`Geometry`]: the layout, its default and its plain-data form ([`GeometrySpec`]),
//!   with the encoders' limb-length offsets ([`Geometry::length_offsets`]). With the
//!   `serde` feature these derive `Serialize`/`Deserialize`; reading and writing geometry
//!   *files* (TOML) is the simulator's job (`nswrist_sim::geometry_from_toml_str`).
//! - [`WorkspaceBound`]: |α|, |β| ≤ c (eq. 21).
//! - [`Sig`]: numbers in messages, at most six significant digits.
//! - [`Shard`]: the part `I/N` of a job split by index (a workspace analysis, a
//!   validation run), parsed once for both.
#![cfg_attr(not(feature = "std"), no_std)]
#![deny(missing_docs)]

mod error;
mod euler;
mod fmt;
mod layout;
mod shard;

pub use error::{Field, GeometryError};
pub use euler::{Euler, EulerSinCos, GIMBAL_LOCK_COS_BETA, WorkspaceBound};
pub use fmt::Sig;
pub use layout::{
    Geometry, GeometrySpec, MAX_HOME_CONDITION, MAX_LENGTH_OFFSET, MIN_JOINT_DISTANCE,
};
pub use shard::{MAX_SHARDS, Shard, ShardFault};

/// The nalgebra this crate's signatures use, so a dependent needs no pinned copy.
pub use nalgebra;

//! Designing the nS-2SPU wrist: workspace analysis and optimal joint layouts.
//!
//! A joint layout (the base joints A_i and the platform joints B_i) decides where in its
//! workspace |α|, |β| ≤ c, γ ∈ (−π, π] the wrist can be steered and sensed. Where D⁻¹N
//! (eqs. 10–11 of "Motion Control of an Underactuated Parallel Robot with First Order
//! Nonholonomic Constraint") loses rank, a bounded limb speed no longer produces every
//! admissible rotation and the incremental FK's Newton matrix (eqs. 6–7) degrades.
//!
//! # Algorithms
//! - [`PoseFigures`]: at one pose, cond₂(D⁻¹N), the condition of the FK Newton matrix,
//!   the limb lengths, the limb speed needed for a unit rotation rate, the limbs'
//!   clearance from the sphere.
//! - [`analyse`], [`analyse_shard`], [`merge`]: the maps over a grid or a seeded sample,
//!   on rayon, and their [`WorkspaceReport`] (worst values with poses, median and 99th
//!   percentile, shares above thresholds, the singular set det H = 0 located by bisection
//!   on the grid edges where det H changes sign).
//! - [`design`]: the layout within [`JointBounds`] that minimises the worst cond(D⁻¹N)
//!   (or a weighted mix with stroke use and speed, [`Objective`]) under the stroke, a
//!   minimum joint separation, the limbs' clearance from the sphere and a non-singular
//!   home, by argmin's seeded particle swarm and a Nelder–Mead polish; optionally a
//!   two-figure Pareto front ([`ParetoFront`]). A design's work is bounded
//!   ([`MAX_SEARCH_WORK`] pose evaluations) and refused before it starts when over.
//! - [`WorkspaceRequest`], [`DesignRequest`]: the front ends' requests as given (point
//!   counts, weights as written, a shard `I/N`), checked and assembled once into the
//!   specs above; every refusal names its field ([`DesignError::flag`]).
//!
//! # Design decision
//! The search sees the workspace on a coarser grid than the one the result is judged on
//! (13 × 13 × 19 against 41 × 41 × 37 poses by default), and counts the poses where det H
//! has the other sign than at home as a violated constraint: a worst value on a grid can
//! miss a singular surface between its points, a sign change cannot, so the search cannot
//! settle between grid points on a singular set.
//!
//! # Invariants
//! - Deterministic: a map, a report and a design depend on their inputs and seed only,
//!   never on the thread count or on the sharding (pose k is computed from k alone, and
//!   every reduction runs in pose order).
//! - Depends only on the geometry and kinematics layers; no IO.
//! - Every figure has an independent check in the tests (finite differences of eq. 5,
//!   a second computation of each condition number).
//!
//! # Example
//! ```
//! use nswrist_design::{analyse, Sampling, WorkspaceSpec};
//! use nswrist_geometry::Geometry;
//! // A coarse grid of the default wrist's workspace: 9 × 9 × 13 poses, c = 1 rad.
//! let spec = WorkspaceSpec::new(1.0, Sampling::Grid { alpha: 9, beta: 9, gamma: 13 }, [0.15, 0.6]).unwrap();
//! let report = analyse(&Geometry::default(), &spec).report();
//! assert!(report.lengths.share_outside == 0.0);
//! // The default layout is singular inside its workspace: det H changes sign.
//! assert!(report.singular.crossings > 0);
//! ```
#![deny(missing_docs)]

mod design;
mod error;
mod float_text;
mod layout;
mod pose;
mod request;
mod workspace;

pub use design::{
    Design, DesignSpec, LayoutFigures, MAX_SEARCH_WORK, Objective, ParetoFigure, ParetoFront,
    ParetoPoint, design, layout_figures,
};
pub use error::DesignError;
pub use layout::{JointBounds, Symmetry};
pub use pose::PoseFigures;
pub use request::{DEFAULT_PARETO_POINTS, DesignRequest, WorkspaceRequest};
pub use workspace::{
    DEFAULT_GRID_POINTS, FigureSummary, LengthSummary, MAX_AXIS_POINTS, MAX_LISTED_SINGULAR,
    MAX_LISTED_TIES, MAX_POSES, MAX_SHARDS, Sampling, Shard, SingularSet, WorkspaceMap,
    WorkspacePartial, WorkspaceReport, WorkspaceSpec, analyse, analyse_shard, merge, parse_shard,
};

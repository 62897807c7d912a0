//! The controllers' names: the `kind` of a scenario's `[controller]` table and what
//! [`Controller::name`](crate::Controller::name) returns. The one place they are spelt.

/// [`Discontinuous`](crate::Discontinuous), the σ-process law.
pub const DISCONTINUOUS: &str = "discontinuous";
/// [`HierarchicalSmc`](crate::HierarchicalSmc), the Theorem's sliding mode.
pub const HIERARCHICAL_SMC: &str = "hierarchical-smc";
/// [`BoundaryLayerSmc`](crate::BoundaryLayerSmc), Remark 2.
pub const BOUNDARY_LAYER_SMC: &str = "boundary-layer-smc";
/// [`MultiPassSmc`](crate::MultiPassSmc), beyond the paper.
pub const MULTI_PASS_SMC: &str = "multi-pass-smc";
/// [`Tracking`](crate::Tracking) of a reference.
pub const TRACKING: &str = "tracking";
/// [`ImplicitSmc`](crate::ImplicitSmc), the implicit discretization of the sign law.
pub const IMPLICIT_SMC: &str = "implicit-smc";
/// [`SuperTwistingSmc`](crate::SuperTwistingSmc), the super-twisting algorithm.
pub const SUPER_TWISTING_SMC: &str = "super-twisting-smc";

/// Every name, in the order of the crate's documentation.
pub const ALL: [&str; 7] = [
    DISCONTINUOUS,
    HIERARCHICAL_SMC,
    BOUNDARY_LAYER_SMC,
    MULTI_PASS_SMC,
    TRACKING,
    IMPLICIT_SMC,
    SUPER_TWISTING_SMC,
];

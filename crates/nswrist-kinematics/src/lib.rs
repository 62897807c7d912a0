//! Kinematics of the nS-2SPU underactuated parallel wrist: limb lengths from an
//! orientation, the Jacobian between angular velocity and limb rates, and sensorless
//! incremental forward kinematics that tracks the orientation from the two limb
//! lengths alone.
//!
//! Equation, Theorem and Remark numbers refer to *Motion Control of an Underactuated
//! Parallel Robot with First Order Nonholonomic Constraint*, the paper nswrist implements
//! (with the project's errata applied).
//!
//! The nonholonomic spherical joint forbids rotation about the base z axis
//! (k_bᵀ ω = 0, ω in the base frame), so two lengths cannot fix an orientation, but they
//! do fix each small horizontal *increment*: from a known start, the orientation is
//! followed sample by sample.
//!
//! # Invariants
//! - No heap allocation in IK, the Jacobian or a forward-kinematics step: only nalgebra
//!   fixed-size types, on success and on error alike (the benchmarks count allocations).
//!   With default features off the crate is `#![no_std]` without an allocator (float
//!   functions from `libm`); only parsing an [`FkMethod`] from a string needs `std`.
//! - Forward-kinematics increments are horizontal: φ = (φx, φy, 0) in the base frame,
//!   plus, for [`FkMethod::Magnus`], only the small vertical Magnus term.
//! - On any error an [`Estimator`] keeps its last good estimate, unchanged; nothing panics.
//! - SI units: metres, radians, seconds. Limbs are numbered 1 and 2 in errors.
//! - [`limb_lengths`] is the true geometric length |R B_i − A_i|; an [`Estimator`] takes
//!   sensor *readings* and adds the length offsets o_i of its own geometry
//!   ([`nswrist_geometry::Geometry::length_offsets`]): d_i = reading_i + o_i.
//!
//! # Design decision
//! The increment is multiplied on the **left**, R(k) = exp(\[φ\]×) R(k−1), and solved as
//! a 2×2 Newton problem in (φx, φy) with an analytic Jacobian, rather than the paper's
//! three screw unknowns with the constraint s_x² + s_y² = 1. The constraint acts on ω in
//! the base frame, so the left (base-frame) increment is the one that is horizontal; and
//! two unknowns for two lengths need neither a constraint nor a Lagrange multiplier, so a
//! step is a closed-form 2×2 solve and no SVD (about 90 ns, no allocation; see BENCHMARKS.md).
//!
//! # Algorithms
//! - [`limb_lengths`]: inverse kinematics d_i = |R B_i − A_i| (eq. 5).
//! - [`Jacobian`]: N and D (eqs. 9–11); [`Jacobian::limb_rates`] (eq. 9),
//!   [`Jacobian::angular_velocity`] (eq. 10) and the singularity measure
//!   [`Jacobian::condition`] = cond₂(D⁻¹N).
//! - [`Estimator`]: incremental forward kinematics (eqs. 6–7 with the errata), by
//!   [`FkMethod::Screw`] (the paper's, drift ∝ T²) or [`FkMethod::Magnus`] (drift ∝ T³).
//! - [`orientation_error`]: the angle between two orientations, to judge an estimate;
//!   [`chordal_distance_squared`], a monotone function of it without trigonometry, for
//!   running maxima ([`angle_from_chordal_squared`] converts back).
//! - [`orthonormalized`]: one Newton step to the nearest rotation, R (3I − RᵀR) / 2.
//! - [`sin_cos_sinc`]: sine, cosine and sinc of the small angles of one sample, by series.
//! - Errors: [`KinematicsError`], wrapping [`nswrist_geometry::GeometryError`].
//!
//! # First programs
//! The limb lengths at a pose (IK, eq. 5), and the condition of the Jacobian there:
//!
//! ```
//! use nswrist_geometry::{Euler, Geometry};
//! use nswrist_kinematics::{Jacobian, limb_lengths};
//! let (g, q) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1));
//! let d = limb_lengths(&g, &q.rotation());
//! assert!((d[0] - 0.368466).abs() < 1e-6 && (d[1] - 0.211969).abs() < 1e-6, "{d}");
//! // Eq. 5 is the distance from each base joint A_i to its platform joint R·B_i.
//! let by_hand = |i| (q.rotation() * g.platform_joint(i) - g.base_joint(i)).norm();
//! assert!((d[0] - by_hand(0)).abs() < 1e-15 && (d[1] - by_hand(1)).abs() < 1e-15);
//! assert!((Jacobian::at(&g, &q.rotation()).condition() - 14.86).abs() < 0.01);
//! ```
//!
//! The orientation from the two lengths alone: 2 s of a tilt about the base x axis (a
//! horizontal ω, as the roller allows) read at 1 kHz, followed by the incremental FK:
//!
//! ```
//! use nswrist_geometry::{Euler, Geometry};
//! use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths, orientation_error};
//! use nalgebra::{Rotation3, Vector3};
//! let g = Geometry::default();
//! let truth = |t: f64| Rotation3::new(Vector3::x() * 0.3 * t) * Euler::new(0.2, 0.1, 0.0).rotation();
//! let mut fk = Estimator::new(g.clone(), truth(0.0), FkMethod::Magnus, EstimatorOptions::default()).unwrap();
//! let mut worst = 0.0f64;
//! for k in 1..=2000 {
//!     let t = k as f64 * 1e-3;
//!     fk.update(&limb_lengths(&g, &truth(t))).unwrap();
//!     worst = worst.max(orientation_error(fk.rotation(), &truth(t)));
//! }
//! // 1.0e-13 rad: the Magnus step drifts as Ts³ (see [`FkMethod`]).
//! assert!(worst < 1e-12, "{worst:e}");
//! ```
#![cfg_attr(not(feature = "std"), no_std)]
#![deny(missing_docs)]

mod error;
mod fk;
mod ik;
mod jacobian;
mod linalg;

pub use error::KinematicsError;
pub use fk::{
    Estimator, EstimatorOptions, FkMethod, FkStep, MAX_ITERATIONS_LIMIT,
    angle_from_chordal_squared, chordal_distance_squared, orientation_error,
};
pub use ik::limb_lengths;
pub use jacobian::{HorizontalBlock, Jacobian, MAX_CONDITION};
pub use linalg::{SERIES_LIMIT, orthonormalized, sin_cos_sinc};

/// The nalgebra this crate's signatures use, so a dependent needs no pinned copy.
pub use nalgebra;

#[cfg(test)]
pub(crate) mod test_support {
    use nalgebra::Rotation3;
    use nswrist_geometry::{Euler, Geometry};

    use crate::Jacobian;

    /// det of the horizontal 2×2 block of N at a pose.
    pub fn horizontal_det(g: &Geometry, r: &Rotation3<f64>) -> f64 {
        let n = Jacobian::at(g, r).n();
        n[(0, 0)] * n[(1, 1)] - n[(0, 1)] * n[(1, 0)]
    }

    /// A pose of `g` where the horizontal block of N is singular to round-off, found by
    /// bisection in α on β = γ = 0 between α = 1.5 (det < 0, as at home) and α = 1.75
    /// (det > 0) for the default geometry. Outside the workspace, but reachable.
    pub fn singular_rotation(g: &Geometry) -> Rotation3<f64> {
        let at = |a: f64| horizontal_det(g, &Euler::new(a, 0.0, 0.0).rotation());
        let (mut lo, mut hi) = (1.5, 1.75);
        assert!(
            at(lo) < 0.0 && at(hi) > 0.0,
            "no sign change for this geometry"
        );
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if at(mid) < 0.0 { lo = mid } else { hi = mid }
        }
        Euler::new(lo, 0.0, 0.0).rotation()
    }
}

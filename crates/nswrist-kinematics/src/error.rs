//! The one error type of the kinematics layer.

use nswrist_geometry::{GeometryError, Sig};

/// Why a kinematic computation or a forward-kinematics update was refused.
///
/// Every variant carries the data needed to understand the refusal and names the limb,
/// field or option at fault. Limbs are numbered 1 and 2, as in the paper.
///
/// An [`Estimator`](crate::Estimator) that returns one of these from
/// [`update`](crate::Estimator::update) is left exactly as it was before the call.
///
/// ```
/// use nalgebra::{Rotation3, Vector2};
/// use nswrist_geometry::Geometry;
/// use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, KinematicsError};
/// let mut est = Estimator::new(Geometry::default(), Rotation3::identity(), FkMethod::Screw,
///     EstimatorOptions::default()).unwrap();
/// // 2 m is beyond any orientation of the default wrist: limb 1 is named.
/// let e = est.update(&Vector2::new(2.0, 0.35)).unwrap_err();
/// assert!(matches!(e, KinematicsError::Unreachable { limb: 1, .. }), "{e}");
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KinematicsError {
    /// An error of the geometry layer, e.g. gimbal lock in the Euler extraction (eq. 8).
    #[error(transparent)]
    Geometry(#[from] GeometryError),

    /// A measured limb length is NaN or infinite.
    #[error("the length of limb {limb} is not a finite number")]
    NonFiniteLength {
        /// The limb number, 1 or 2.
        limb: usize,
    },

    /// A limb rate ḋ_i is NaN or infinite.
    #[error("the rate of limb {limb} is not a finite number")]
    NonFiniteRate {
        /// The limb number, 1 or 2.
        limb: usize,
    },

    /// A limb length that no orientation at all can produce: d_i must lie in
    /// [ | |A_i| − |B_i| |, |A_i| + |B_i| ] (triangle O A_i B_i, eq. 2).
    #[error("limb {limb} cannot be {} m long: every orientation gives {} to {} m", Sig(*length), Sig(*min), Sig(*max))]
    Unreachable {
        /// The limb number, 1 or 2.
        limb: usize,
        /// The refused length, m.
        length: f64,
        /// The shortest length any orientation gives, m.
        min: f64,
        /// The longest length any orientation gives, m.
        max: f64,
    },

    /// The lengths ask for a rotation per sample larger than the estimator accepts: no
    /// nearby orientation reaches them (a jump in the readings, or a sample period too
    /// long for the motion).
    #[error(
        "the increment needed is {} rad, more than `max_increment` = {} rad per sample", Sig(*angle), Sig(*max)
    )]
    IncrementTooLarge {
        /// The angle |φ| of the increment Newton reached, rad.
        angle: f64,
        /// The option `max_increment`, rad.
        max: f64,
    },

    /// Newton's method did not bring the length residual under the tolerance.
    #[error("Newton did not converge in {iterations} iterations (length residual {} m)", Sig(*residual))]
    NotConverged {
        /// The number of Newton iterations performed.
        iterations: usize,
        /// The largest |d_i(φ) − d_i| at the last iterate, m (NaN if it was not finite).
        residual: f64,
    },

    /// The matrix to invert is singular or nearly so: the two limbs no longer
    /// determine the horizontal rotation.
    #[error("the Jacobian is singular: condition number {}", Sig(*condition))]
    SingularJacobian {
        /// The 2-norm condition number of the 2×2 matrix that was to be inverted
        /// (infinite when exactly singular).
        condition: f64,
    },

    /// An [`EstimatorOptions`](crate::EstimatorOptions) field out of range.
    #[error("option `{option}` = {} is invalid: it must be {expected}", Sig(*value))]
    InvalidOption {
        /// The field name, e.g. `max_increment`.
        option: &'static str,
        /// The refused value.
        value: f64,
        /// What is accepted, e.g. `finite and in (0, π/2)`.
        expected: &'static str,
    },

    /// A starting rotation that is not finite or not orthonormal.
    #[error("the initial rotation is not a rotation: max |RᵀR − I| = {}", Sig(*deviation))]
    InvalidRotation {
        /// The largest entry of |RᵀR − I| (NaN when not finite).
        deviation: f64,
    },

    /// A forward-kinematics method name that is not known (parsing needs `std`).
    #[cfg(feature = "std")]
    #[error("unknown forward-kinematics method `{found}`: expected `screw` or `magnus`")]
    UnknownMethod {
        /// The refused name.
        found: std::string::String,
    },
}

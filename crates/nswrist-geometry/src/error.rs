//! The one error type of the geometry layer.

/// Why a geometry, an Euler extraction or a workspace bound was refused.
///
/// Every variant names the field or parameter at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GeometryError {
    /// A coordinate is NaN or infinite.
    #[error("`{field}` is not a finite number")]
    NonFinite {
        /// The offending field, e.g. `base_joints[1][2]`.
        field: String,
    },
    /// A joint sits (almost) at the sphere centre O, so its limb has no lever arm.
    #[error("`{field}` is {radius:e} m from the sphere centre; it must be at least {min:e} m away")]
    JointAtCentre {
        /// The offending field, e.g. `platform_joints[0]`.
        field: String,
        /// Its distance from O in metres.
        radius: f64,
        /// The smallest distance accepted, in metres.
        min: f64,
    },
    /// A limb-length offset too large to be an encoder zero error.
    #[error("`{field}` = {value} m is too large: |offset| must be below {max} m")]
    OffsetTooLarge {
        /// The offending field, `length_offsets[0]` or `length_offsets[1]`.
        field: String,
        /// The refused offset, m.
        value: f64,
        /// The bound on |offset|, m.
        max: f64,
    },
    /// The two joints of one body coincide, so the two limbs act alike.
    #[error("the two `{field}` are {distance:e} m apart; they must be at least {min:e} m apart")]
    CoincidentJoints {
        /// `base_joints` or `platform_joints`.
        field: &'static str,
        /// Their distance in metres.
        distance: f64,
        /// The smallest distance accepted, in metres.
        min: f64,
    },
    /// A limb has (almost) zero length at the home orientation.
    #[error("limb {limb} has length {length:e} m at home; `base_joints[{index}]` and `platform_joints[{index}]` nearly coincide", index = limb - 1)]
    DegenerateLimb {
        /// The limb number, 1 or 2.
        limb: usize,
        /// Its length at home, in metres.
        length: f64,
    },
    /// The Jacobian D⁻¹N (eqs. 10–11) is singular or nearly so at the home orientation.
    #[error(
        "the layout is singular at home: condition number of D^-1 N is {condition:e} (limit {max:e})"
    )]
    SingularAtHome {
        /// The 2-norm condition number at home (infinite when exactly singular).
        condition: f64,
        /// The largest condition number accepted.
        max: f64,
    },
    /// A geometry file or table could not be parsed.
    #[error("{}{message}", line.map(|l| format!("line {l}: ")).unwrap_or_default())]
    Parse {
        /// The 1-based line of the fault, when known.
        line: Option<usize>,
        /// What is wrong, e.g. "missing field `platform_joints`".
        message: String,
    },
    /// Euler extraction (eq. 8) at |β| = π/2, where α and γ are not defined.
    #[error("`beta` is at ±π/2 (cos β = {cos_beta:e}): α and γ are undefined there")]
    GimbalLock {
        /// cos β of the rotation, at or below the tolerance.
        cos_beta: f64,
    },
    /// A workspace bound c outside (0, π/2).
    #[error("`{parameter}` = {value} is outside (0, π/2)")]
    InvalidBound {
        /// The parameter name, usually `c`.
        parameter: &'static str,
        /// The refused value, in radians.
        value: f64,
    },
}

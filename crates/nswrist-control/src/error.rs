//! The one error type of the control layer.

use nswrist_geometry::GeometryError;
use nswrist_model::ModelError;

/// Why a controller was refused at construction, at its start, or at a step.
///
/// Every variant names the parameter or the quantity at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A gain, bound or period outside its valid range (checked on construction).
    #[error("`{parameter}` = {value}: {reason}")]
    InvalidParameter {
        /// The scenario-file key of the parameter, e.g. `k1` or `poles[0]`.
        parameter: &'static str,
        /// The refused value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// A start, goal or planned excursion would leave the workspace (eq. 21, eq. 24).
    #[error("{quantity} = {value} exceeds the limit {limit} in magnitude")]
    Infeasible {
        /// What would be out of bounds, e.g. `final alpha of S2 (eq. 24)`.
        quantity: &'static str,
        /// Its value (rad, or dimensionless for a sine).
        value: f64,
        /// The bound on its magnitude.
        limit: f64,
    },
    /// No single z2* satisfies both |β| ≤ c and eq. 24 from this start
    /// (errata: e.g. z1(0) = 0, z3(0) = 0.9, c = 1). [`MultiPassSmc`](crate::MultiPassSmc)
    /// reaches such starts.
    #[error(
        "no single z2* keeps |alpha|, |beta| <= c = {c} from e1 = {e1}, e3 = {e3} (eq. 24); use the multi-pass controller"
    )]
    NoSinglePass {
        /// Error coordinate e1 = α − α_d at the start, rad.
        e1: f64,
        /// Error coordinate e3 at the start, rad.
        e3: f64,
        /// The workspace bound c, rad.
        c: f64,
    },
    /// The σ-process (eq. 19) needs e1(0) ≠ 0: with α(0) = α_d it is undefined, and
    /// under u1 = −k·e1 e1 never leaves zero.
    #[error(
        "e1 = alpha - alpha_goal = {e1} at the start: the sigma-process (eq. 19) is undefined there"
    )]
    SigmaUndefinedAtStart {
        /// Error coordinate e1 at the start, rad.
        e1: f64,
    },
    /// A coordinate change of the model layer failed (e.g. |β| ≥ π/2).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A geometry-layer value was refused.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
}

/// `value` if it is finite and positive, else [`ControlError::InvalidParameter`].
pub(crate) fn positive(parameter: &'static str, value: f64) -> Result<f64, ControlError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ControlError::InvalidParameter {
            parameter,
            value,
            reason: "must be positive and finite",
        })
    }
}

/// Refuse `value · ts ≥ 1`: the continuous design no longer describes the sampled loop.
pub(crate) fn sampled(
    parameter: &'static str,
    rate: f64,
    ts: f64,
    reason: &'static str,
) -> Result<(), ControlError> {
    if rate * ts < 1.0 {
        Ok(())
    } else {
        Err(ControlError::InvalidParameter {
            parameter,
            value: rate,
            reason,
        })
    }
}

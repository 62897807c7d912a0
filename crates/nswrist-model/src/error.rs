//! The one error type of the model layer.

use nswrist_geometry::Sig;

/// Why a coordinate change of the model layer was refused.
///
/// Every variant names the field at fault; none carries a formatted string.
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_model::{ChainState, ModelError};
/// // β = 1.6 rad is past π/2, outside the chart of the chain form (eq. 17).
/// let err = ChainState::from_euler(&Euler::new(1.0, 1.6, 0.1)).unwrap_err();
/// assert_eq!(err, ModelError::BetaOutOfChart { field: "beta", value: 1.6 });
/// assert!(err.to_string().starts_with("`beta` = 1.6 rad"), "{err}");
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A value is NaN or infinite.
    #[error("`{field}` is not a finite number")]
    NonFinite {
        /// The offending field, e.g. `alpha` or `u2`.
        field: &'static str,
    },
    /// |β| ≥ π/2: the chain form (eq. 17) needs cos β > 0.
    #[error(
        "`{field}` = {} rad is outside (-π/2, π/2), where the chain form (eq. 17) is defined", Sig(*value)
    )]
    BetaOutOfChart {
        /// The offending field, usually `beta`.
        field: &'static str,
        /// The refused angle, rad.
        value: f64,
    },
    /// |z2| ≥ 1: no β in (−π/2, π/2) has sin β = z2.
    #[error("`{field}` = {} is outside (-1, 1), the range of sin β on (-π/2, π/2)", Sig(*value))]
    Z2OutOfChart {
        /// The offending field, usually `z2`.
        field: &'static str,
        /// The refused value.
        value: f64,
    },
    /// The σ-process (eq. 19) divides by z1 (or e1): it is undefined at zero.
    #[error(
        "`{field}` = {}: the σ-process coordinate w2 = z3/z1 (eq. 19) is undefined at zero", Sig(*value)
    )]
    SigmaSingular {
        /// The offending field, `z1`.
        field: &'static str,
        /// The refused value.
        value: f64,
    },
    /// A count or parameter outside the range it accepts.
    #[error("`{field}` = {} is outside {range}", Sig(*value))]
    OutOfRange {
        /// The offending field, e.g. `points`.
        field: &'static str,
        /// The refused value.
        value: f64,
        /// The range accepted.
        range: &'static str,
    },
}

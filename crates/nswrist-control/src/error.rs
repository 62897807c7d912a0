//! The one error type of the control layer.

use nswrist_geometry::{GeometryError, Sig};
use nswrist_model::ModelError;

/// Why a controller was refused at construction, at its start, or at a step.
///
/// Every variant names the parameter or the quantity at fault.
///
/// ```
/// use nswrist_control::{ControlError, HierarchicalSmc, SmcParams};
/// use nswrist_geometry::Euler;
/// // A negative k1: the message names the key and the value.
/// let params = SmcParams { k1: -2.0, ..SmcParams::default() };
/// let e = HierarchicalSmc::new(Euler::ZERO, params, 1e-3).unwrap_err();
/// assert!(matches!(e, ControlError::InvalidParameter { parameter: "k1", .. }));
/// assert!(e.to_string().starts_with("`k1` = -2"), "{e}");
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A gain, bound or period outside its valid range (checked on construction).
    #[error("`{parameter}` = {}: {reason}", Sig(*value))]
    InvalidParameter {
        /// The scenario-file key of the parameter, e.g. `k1` or `poles[0]`.
        parameter: &'static str,
        /// The refused value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// A start, goal or planned excursion would leave the workspace (eq. 21, eq. 24).
    #[error("{quantity} = {} exceeds the limit {} in magnitude", Sig(*value), Sig(*limit))]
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
        "no single z2* keeps |alpha|, |beta| <= c = {} from e1 = {}, e3 = {} (eq. 24); use the multi-pass controller", Sig(*c), Sig(*e1), Sig(*e3)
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
        "e1 = alpha - alpha_goal = {} at the start: the sigma-process (eq. 19) is undefined there", Sig(*e1)
    )]
    SigmaUndefinedAtStart {
        /// Error coordinate e1 at the start, rad.
        e1: f64,
    },
    /// A gain too large for the sample period: the continuous design no longer describes
    /// the sampled loop. Names the key and the value the user gave, with the product that
    /// must stay below 1.
    #[error(
        "`{parameter}` = {}: {product} = {} must be below 1 at sample_time = {} s ({reason})",
        Sig(*value), Sig(*product_value), Sig(*sample_time)
    )]
    TooFastForSampleTime {
        /// The scenario-file key of the parameter, e.g. `k1` or `poles[0]`.
        parameter: &'static str,
        /// The value given for it.
        value: f64,
        /// The product checked, e.g. `k1*sin^2(c)*sample_time`.
        product: &'static str,
        /// Its value.
        product_value: f64,
        /// The sample period Ts, s.
        sample_time: f64,
        /// Why it must stay below 1.
        reason: &'static str,
    },
    /// The actuators' stroke is not [min, max] with 0 < min < max (m).
    #[error("`stroke` = [{}, {}]: must be [min, max] with 0 < min < max, m", Sig(*min), Sig(*max))]
    InvalidStroke {
        /// The shortest limb length given, m.
        min: f64,
        /// The longest limb length given, m.
        max: f64,
    },
    /// A law that follows a reference ([`Tracking`](crate::Tracking)) was built without one.
    #[error("the tracking law needs a reference (a plan) to follow")]
    MissingReference,
    /// A coordinate change of the model layer failed (e.g. |β| ≥ π/2).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A geometry-layer value was refused.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
}

impl ControlError {
    /// The scenario-file key at fault, for [`ControlError::InvalidParameter`] and
    /// [`ControlError::TooFastForSampleTime`].
    ///
    /// ```
    /// use nswrist_control::{Controller, ControlError, HierarchicalSmc, SmcParams};
    /// use nswrist_geometry::Euler;
    /// // k2·Ts = 2 at Ts = 1 ms: the sampled S4 decay would overshoot.
    /// let fast = SmcParams { k2: 2000.0, ..SmcParams::default() };
    /// let e = HierarchicalSmc::new(Euler::ZERO, fast, 1e-3).unwrap_err();
    /// assert!(matches!(e, ControlError::TooFastForSampleTime { .. }));
    /// assert_eq!(e.parameter(), Some("k2"));
    /// // A start outside the bound c = 1 is no parameter: it names a quantity instead.
    /// let mut c = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), 1e-3).unwrap();
    /// let e = c.start(0.0, &Euler::new(1.2, 0.0, 0.0)).unwrap_err();
    /// assert_eq!(e.parameter(), None);
    /// assert!(matches!(e, ControlError::Infeasible { quantity: "start alpha", .. }));
    /// ```
    pub fn parameter(&self) -> Option<&'static str> {
        match self {
            Self::InvalidParameter { parameter, .. }
            | Self::TooFastForSampleTime { parameter, .. } => Some(parameter),
            _ => None,
        }
    }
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

/// Refuse `rate · ts ≥ 1`, where `rate` is derived from `value`, the parameter's value as
/// given: the continuous design no longer describes the sampled loop.
pub(crate) fn sampled(
    parameter: &'static str,
    value: f64,
    rate: f64,
    ts: f64,
    product: &'static str,
    reason: &'static str,
) -> Result<(), ControlError> {
    let product_value = rate * ts;
    if product_value < 1.0 {
        Ok(())
    } else {
        Err(ControlError::TooFastForSampleTime {
            parameter,
            value,
            product,
            product_value,
            sample_time: ts,
            reason,
        })
    }
}

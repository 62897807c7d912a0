//! The one error type of the design layer.

use nswrist_geometry::{GeometryError, Sig};

/// Why a workspace analysis or a design could not run.
///
/// Every variant names the parameter at fault as the CLI's flag and the Python keyword
/// spell it (`c`, `stroke`, `grid`, …).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DesignError {
    /// A number out of its range.
    #[error("`{parameter}` = {value}: expected {expected}", value = Sig(*value))]
    OutOfRange {
        /// The parameter, e.g. `c` or `stroke`.
        parameter: &'static str,
        /// The value given.
        value: f64,
        /// The range it must lie in.
        expected: &'static str,
    },
    /// A count out of its range.
    #[error("`{parameter}` = {value}: expected {expected}")]
    CountOutOfRange {
        /// The parameter, e.g. `grid` or `samples`.
        parameter: &'static str,
        /// The value given.
        value: u64,
        /// The range it must lie in.
        expected: &'static str,
    },
    /// A pair `[min, max]` whose ends are out of order.
    #[error("`{parameter}` = [{min}, {max}]: expected min < max", min = Sig(*min), max = Sig(*max))]
    EmptyRange {
        /// The parameter, e.g. `stroke` or `bounds.base_radius`.
        parameter: &'static str,
        /// The lower end given.
        min: f64,
        /// The upper end given.
        max: f64,
    },
    /// A text that does not parse, e.g. a shard `I/N`.
    #[error("`{parameter}` = `{text}`: expected {expected}")]
    BadText {
        /// The parameter, e.g. `shard`.
        parameter: &'static str,
        /// The text given (at most 40 characters of it).
        text: String,
        /// What it must look like.
        expected: &'static str,
    },
    /// A value given that the rest of the request does not read, e.g. weights for the
    /// condition objective.
    #[error("{reason}")]
    NotRead {
        /// The parameter, e.g. `weights` or `pareto_points`.
        parameter: &'static str,
        /// Why it is not read, and what would read it.
        reason: &'static str,
    },
    /// One of a list of numbers that is not a finite number.
    #[error("`{text}` is not a finite number")]
    NotANumber {
        /// The parameter, e.g. `weights`.
        parameter: &'static str,
        /// The text given (at most 40 characters of it, then `...`).
        text: String,
    },
    /// A list of numbers of the wrong length.
    #[error("expected {expected}, found {found}")]
    WrongCount {
        /// The parameter, e.g. `weights`.
        parameter: &'static str,
        /// What it must hold.
        expected: &'static str,
        /// How many numbers it held.
        found: usize,
    },
    /// A search whose work exceeds [`crate::MAX_SEARCH_WORK`].
    #[error(
        "the search would evaluate the wrist at up to {work} poses ({poses} poses of the search grid × {costs} cost evaluations × {searches} searches), more than {limit}: use fewer particles, iterations, polish iterations, Pareto points or a coarser search grid",
        limit = crate::MAX_SEARCH_WORK
    )]
    TooMuchWork {
        /// Poses of the search grid.
        poses: u64,
        /// Cost evaluations of one search, at most.
        costs: u64,
        /// Searches: the design and one per Pareto point.
        searches: u64,
        /// Their product (saturating).
        work: u64,
    },
    /// Partial results that do not belong together.
    #[error("cannot merge workspace shards: {0}")]
    Mismatch(String),
    /// The optimiser failed (its own message).
    #[error("optimiser: {0}")]
    Optimiser(String),
    /// A geometry refused by the geometry layer.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
}

impl DesignError {
    /// The parameter the error is about (`c`, `stroke`, `bounds.base_radius`, …), if any.
    pub fn parameter(&self) -> Option<&'static str> {
        match self {
            Self::OutOfRange { parameter, .. }
            | Self::CountOutOfRange { parameter, .. }
            | Self::EmptyRange { parameter, .. }
            | Self::BadText { parameter, .. }
            | Self::NotRead { parameter, .. }
            | Self::NotANumber { parameter, .. }
            | Self::WrongCount { parameter, .. } => Some(parameter),
            _ => None,
        }
    }

    /// The flag of `nswrist workspace` or `nswrist design` that sets the parameter
    /// (`stroke`, `base-radius`, `polish`, …), if the error is about one.
    ///
    /// ```
    /// let e = nswrist_design::WorkspaceSpec::new(1.0, nswrist_design::Sampling::DEFAULT_GRID, [0.6, 0.1]).unwrap_err();
    /// assert_eq!(e.flag().as_deref(), Some("stroke"));
    /// ```
    pub fn flag(&self) -> Option<String> {
        self.parameter().map(|p| match p {
            "pareto" => "pareto-points".to_string(),
            "polish_iterations" => "polish".to_string(),
            "target_condition" => "target".to_string(),
            _ => p.strip_prefix("bounds.").unwrap_or(p).replace('_', "-"),
        })
    }
}

/// `x` finite and inside `[lo, hi]`, else [`DesignError::OutOfRange`].
pub(crate) fn in_range(
    parameter: &'static str,
    x: f64,
    lo: f64,
    hi: f64,
    expected: &'static str,
) -> Result<f64, DesignError> {
    if x.is_finite() && (lo..=hi).contains(&x) {
        Ok(x)
    } else {
        Err(DesignError::OutOfRange {
            parameter,
            value: x,
            expected,
        })
    }
}

/// A finite `[min, max]` with min < max, else an error naming `parameter`.
pub(crate) fn interval(parameter: &'static str, r: [f64; 2]) -> Result<[f64; 2], DesignError> {
    for x in r {
        if !x.is_finite() {
            return Err(DesignError::OutOfRange {
                parameter,
                value: x,
                expected: "finite numbers",
            });
        }
    }
    if r[0] < r[1] {
        Ok(r)
    } else {
        Err(DesignError::EmptyRange {
            parameter,
            min: r[0],
            max: r[1],
        })
    }
}

//! The one error type of the geometry layer.

use core::fmt;

use crate::Sig;

/// A field of a geometry, as a file names it: `base_joints[1]`, `platform_joints[0][2]`,
/// `length_offsets[1]`. Stored as parts, so an error needs no heap.
///
/// ```
/// use nswrist_geometry::Field;
/// assert_eq!(Field::coordinate("platform_joints", 0, 2).to_string(), "platform_joints[0][2]");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Field {
    /// The key, e.g. `base_joints`.
    pub name: &'static str,
    /// The element of the key's array (0-based), if any.
    pub index: Option<usize>,
    /// The coordinate of that element (0 = x, 1 = y, 2 = z), if any.
    pub coordinate: Option<usize>,
}

impl Field {
    /// A whole key, `name`.
    ///
    /// ```
    /// use nswrist_geometry::Field;
    /// assert_eq!(Field::key("length_offsets").to_string(), "length_offsets");
    /// ```
    pub const fn key(name: &'static str) -> Self {
        Self {
            name,
            index: None,
            coordinate: None,
        }
    }

    /// `name[index]`.
    ///
    /// ```
    /// use nswrist_geometry::Field;
    /// assert_eq!(Field::element("base_joints", 1).to_string(), "base_joints[1]");
    /// ```
    pub const fn element(name: &'static str, index: usize) -> Self {
        Self {
            name,
            index: Some(index),
            coordinate: None,
        }
    }

    /// `name[index][coordinate]`.
    ///
    /// ```
    /// use nswrist_geometry::Field;
    /// let f = Field::coordinate("base_joints", 1, 0);
    /// assert_eq!((f.index, f.coordinate), (Some(1), Some(0)));
    /// assert_eq!(f.to_string(), "base_joints[1][0]");
    /// ```
    pub const fn coordinate(name: &'static str, index: usize, coordinate: usize) -> Self {
        Self {
            name,
            index: Some(index),
            coordinate: Some(coordinate),
        }
    }
}

impl fmt::Display for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name)?;
        if let Some(i) = self.index {
            write!(f, "[{i}]")?;
        }
        if let Some(j) = self.coordinate {
            write!(f, "[{j}]")?;
        }
        Ok(())
    }
}

/// Why a geometry, an Euler extraction or a workspace bound was refused.
///
/// Every variant names the field or parameter at fault, and prints its numbers with at
/// most six significant digits ([`Sig`]).
///
/// ```
/// use nswrist_geometry::{GeometryError, WorkspaceBound};
/// let e = WorkspaceBound::new(-0.5).unwrap_err();
/// assert!(matches!(e, GeometryError::InvalidBound { parameter: "c", .. }));
/// assert!(e.to_string().contains("-0.5"), "{e}");
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GeometryError {
    /// A coordinate is NaN or infinite.
    #[error("`{field}` is not a finite number")]
    NonFinite {
        /// The offending field, e.g. `base_joints[1][2]`.
        field: Field,
    },
    /// A joint sits (almost) at the sphere centre O, so its limb has no lever arm.
    #[error("`{field}` is {} m from the sphere centre; it must be at least {} m away", Sig(*radius), Sig(*min))]
    JointAtCentre {
        /// The offending field, e.g. `platform_joints[0]`.
        field: Field,
        /// Its distance from O in metres.
        radius: f64,
        /// The smallest distance accepted, in metres.
        min: f64,
    },
    /// A limb-length offset too large to be an encoder zero error.
    #[error("`{field}` = {} m is too large: |offset| must be below {} m", Sig(*value), Sig(*max))]
    OffsetTooLarge {
        /// The offending field, `length_offsets[0]` or `length_offsets[1]`.
        field: Field,
        /// The refused offset, m.
        value: f64,
        /// The bound on |offset|, m.
        max: f64,
    },
    /// The two joints of one body coincide, so the two limbs act alike.
    #[error("the two `{field}` are {} m apart; they must be at least {} m apart", Sig(*distance), Sig(*min))]
    CoincidentJoints {
        /// `base_joints` or `platform_joints`.
        field: &'static str,
        /// Their distance in metres.
        distance: f64,
        /// The smallest distance accepted, in metres.
        min: f64,
    },
    /// A limb has (almost) zero length at the home orientation.
    #[error("limb {limb} has length {} m at home; `base_joints[{index}]` and `platform_joints[{index}]` nearly coincide", Sig(*length), index = limb - 1)]
    DegenerateLimb {
        /// The limb number, 1 or 2.
        limb: usize,
        /// Its length at home, in metres.
        length: f64,
    },
    /// The Jacobian D⁻¹N (eqs. 10–11) is singular or nearly so at the home orientation.
    #[error(
        "the layout is singular at home: condition number of D^-1 N is {} (limit {})", Sig(*condition), Sig(*max)
    )]
    SingularAtHome {
        /// The 2-norm condition number at home (infinite when exactly singular).
        condition: f64,
        /// The largest condition number accepted.
        max: f64,
    },
    /// Euler extraction (eq. 8) at |β| = π/2, where α and γ are not defined.
    #[error("`beta` is at ±π/2 (cos β = {}): α and γ are undefined there", Sig(*cos_beta))]
    GimbalLock {
        /// cos β of the rotation, at or below the tolerance.
        cos_beta: f64,
    },
    /// A workspace bound c outside (0, π/2).
    #[error("`{parameter}` = {} is outside (0, π/2)", Sig(*value))]
    InvalidBound {
        /// The parameter name, usually `c`.
        parameter: &'static str,
        /// The refused value, in radians.
        value: f64,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_print_at_most_six_significant_digits() {
        let e = GeometryError::InvalidBound {
            parameter: "c",
            value: 1e308,
        };
        assert_eq!(e.to_string(), "`c` = 1e+308 is outside (0, π/2)");
        let e = GeometryError::DegenerateLimb {
            limb: 2,
            length: 1.234_567_89e-5,
        };
        assert!(
            e.to_string().starts_with("limb 2 has length 1.23457e-05 m"),
            "{e}"
        );
        let e = GeometryError::JointAtCentre {
            field: Field::element("platform_joints", 0),
            radius: 0.000_012_345_678,
            min: 1e-4,
        };
        assert_eq!(
            e.to_string(),
            "`platform_joints[0]` is 1.23457e-05 m from the sphere centre; it must be at least 0.0001 m away"
        );
    }
}

//! The one error type of the calibration layer.

use nswrist_geometry::{GeometryError, Sig};

use crate::Unidentified;

/// Why a calibration was refused or failed.
///
/// Every variant names the row (0-based index into the measurements), the field or the
/// parameter at fault. Limbs are numbered 1 and 2.
///
/// ```
/// use nswrist_calib::{CalibError, CalibOptions, Measurement, calibrate};
/// use nswrist_geometry::{Euler, Geometry};
/// let home = Measurement { euler: Euler::new(0.0, 0.0, 0.0), readings: [0.3536, 0.3536] };
/// // Three poses cannot fix 14 parameters (each limb needs 7 + 1).
/// let e = calibrate(&Geometry::default(), &[home; 3], &CalibOptions::default()).unwrap_err();
/// assert_eq!(e, CalibError::TooFewPoses { found: 3, min: 8 });
/// assert!(e.is_bad_input() && e.row().is_none());
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CalibError {
    /// Fewer measured poses than the fit needs.
    #[error("{found} measured poses are too few: the 14 parameters need at least {min}")]
    TooFewPoses {
        /// The number of poses given.
        found: usize,
        /// The fewest accepted ([`MIN_POSES`](crate::MIN_POSES)).
        min: usize,
    },
    /// More measured poses than a fit takes.
    #[error("{found} measured poses are too many: a fit takes at most {max}")]
    TooManyPoses {
        /// The number of poses given.
        found: usize,
        /// The most accepted ([`MAX_POSES`](crate::MAX_POSES)).
        max: usize,
    },
    /// A pose angle or a reading is NaN or infinite.
    #[error("row {row}: `{field}` is not a finite number")]
    NonFinite {
        /// The 0-based row.
        row: usize,
        /// `alpha`, `beta`, `gamma`, `d1` or `d2`.
        field: &'static str,
    },
    /// A pose with |α| or |β| beyond the workspace bound.
    #[error(
        "row {row}: the pose (alpha = {}, beta = {}) is outside the workspace |alpha|, |beta| <= {} rad",
        Sig(*.alpha),
        Sig(*.beta),
        Sig(*.bound)
    )]
    OutsideWorkspace {
        /// The 0-based row.
        row: usize,
        /// α of the pose, rad.
        alpha: f64,
        /// β of the pose, rad.
        beta: f64,
        /// The bound in force, rad.
        bound: f64,
    },
    /// A reading so far from what the nominal geometry predicts at its pose that it
    /// cannot be a small calibration error (swapped columns, wrong units, wrong pose).
    #[error(
        "row {row}: `d{limb}` is {} m from the nominal geometry's length (at most {} m accepted)",
        Sig(*.residual),
        Sig(*.max)
    )]
    ImplausibleReading {
        /// The 0-based row.
        row: usize,
        /// The limb, 1 or 2.
        limb: usize,
        /// |R·B − A| − (reading + o) at the nominal geometry, m.
        residual: f64,
        /// The option `max_nominal_residual`, m.
        max: f64,
    },
    /// A pose at which a limb of the current fit has (almost) zero length, so the
    /// residual has no derivative.
    #[error("row {row}: limb {limb} has zero length at this pose")]
    DegenerateLimb {
        /// The 0-based row.
        row: usize,
        /// The limb, 1 or 2.
        limb: usize,
    },
    /// A [`CalibOptions`](crate::CalibOptions) field out of range.
    #[error("option `{option}` = {} is invalid: it must be {expected}", Sig(*.value))]
    InvalidOption {
        /// The field name.
        option: &'static str,
        /// The refused value.
        value: f64,
        /// What is accepted.
        expected: &'static str,
    },
    /// The fit moved a parameter further from the nominal geometry than a calibration
    /// can plausibly correct: the data do not fit this wrist (or fit a mirror solution).
    #[error(
        "the fit diverged: `{parameter}` moved {} m from nominal (at most {} m accepted)",
        Sig(*.change),
        Sig(*.max)
    )]
    Diverged {
        /// The parameter, e.g. `base_joints[1][2]`.
        parameter: &'static str,
        /// Its distance from the nominal value, m.
        change: f64,
        /// The option `max_correction`, m.
        max: f64,
    },
    /// The iteration limit was reached before the step fell below the tolerance.
    #[error(
        "the fit did not converge in {iterations} iterations (rms residual {} m)",
        Sig(*.rms)
    )]
    NotConverged {
        /// Iterations performed.
        iterations: usize,
        /// The rms residual at the last iterate, m.
        rms: f64,
    },
    /// The SVD of the stacked Jacobian did not converge (non-finite entries).
    #[error("the SVD of the stacked Jacobian did not converge")]
    Decomposition,
    /// The data do not identify every parameter: the stacked Jacobian is numerically
    /// rank deficient (some direction of the parameter space was held at its nominal
    /// value), or a parameter's standard deviation exceeds
    /// [`CalibOptions::max_std`](crate::CalibOptions::max_std). Returned by
    /// [`Calibration::identified`](crate::Calibration::identified).
    #[error("{}", not_identifiable(*.rank, .unidentified, *.max_std))]
    NotIdentifiable {
        /// The numerical rank of the stacked Jacobian: the number of parameter
        /// combinations the fit estimated, out of 14.
        rank: usize,
        /// The parameters whose std exceeds `max_std`, in parameter order.
        unidentified: Vec<Unidentified>,
        /// The option `max_std`, m.
        max_std: f64,
    },
    /// The fitted layout is not a valid geometry (e.g. an offset beyond the bound).
    #[error("the fitted geometry is invalid: {0}")]
    Geometry(#[from] GeometryError),
}

impl CalibError {
    /// The 0-based measurement row the error is about, if any (a CLI maps it to a line).
    ///
    /// ```
    /// use nswrist_calib::{CalibError, CalibOptions, Measurement, calibrate};
    /// use nswrist_geometry::{Euler, Geometry};
    /// let home = Measurement { euler: Euler::new(0.0, 0.0, 0.0), readings: [0.3536, 0.3536] };
    /// let mut data = [home; 10];
    /// data[6].euler.alpha = 1.6; // beyond the default bound of 1.5 rad
    /// let e = calibrate(&Geometry::default(), &data, &CalibOptions::default()).unwrap_err();
    /// assert!(matches!(e, CalibError::OutsideWorkspace { alpha: 1.6, .. }), "{e}");
    /// assert_eq!(e.row(), Some(6));
    /// ```
    pub fn row(&self) -> Option<usize> {
        match self {
            Self::NonFinite { row, .. }
            | Self::OutsideWorkspace { row, .. }
            | Self::ImplausibleReading { row, .. }
            | Self::DegenerateLimb { row, .. } => Some(*row),
            _ => None,
        }
    }

    /// The message placed at `place` instead of at `row N` when the error is about a
    /// row (the caller names the row its own way: `file.csv:12`, `poses[11]`); the
    /// message alone otherwise.
    ///
    /// ```
    /// use nswrist_calib::CalibError;
    /// let e = CalibError::NonFinite { row: 3, field: "d1" };
    /// assert_eq!(e.located(|row| format!("poses[{row}]")), "poses[3]: `d1` is not a finite number");
    /// ```
    pub fn located(&self, place: impl FnOnce(usize) -> String) -> String {
        let text = self.to_string();
        match self.row() {
            Some(row) => {
                let rest = text.strip_prefix(&format!("row {row}: ")).unwrap_or(&text);
                format!("{}: {rest}", place(row))
            }
            None => text,
        }
    }

    /// Whether the data or the options given are at fault (bad input: the CLI exits 2,
    /// Python raises `ValueError`). Otherwise the fit ran and could not complete, or the
    /// data do not identify every parameter (a failed run: exit 1, `RuntimeError`).
    ///
    /// ```
    /// use nswrist_calib::{CalibError, CalibOptions};
    /// let options = CalibOptions { max_std: 0.0, ..CalibOptions::default() };
    /// assert!(options.validate().unwrap_err().is_bad_input());
    /// // A fit that ran out of iterations is not the caller's input at fault.
    /// assert!(!CalibError::NotConverged { iterations: 100, rms: 1e-3 }.is_bad_input());
    /// ```
    pub fn is_bad_input(&self) -> bool {
        // No wildcard: a new variant must be classified here.
        match self {
            Self::TooFewPoses { .. }
            | Self::TooManyPoses { .. }
            | Self::NonFinite { .. }
            | Self::OutsideWorkspace { .. }
            | Self::ImplausibleReading { .. }
            | Self::InvalidOption { .. } => true,
            Self::Diverged { .. }
            | Self::NotConverged { .. }
            | Self::DegenerateLimb { .. }
            | Self::Decomposition
            | Self::Geometry(_)
            | Self::NotIdentifiable { .. } => false,
        }
    }
}

/// The message of [`CalibError::NotIdentifiable`].
fn not_identifiable(rank: usize, unidentified: &[Unidentified], max_std: f64) -> String {
    let mut text = String::from("the data do not identify every parameter");
    if rank < crate::PARAMETERS {
        text.push_str(&format!(
            ": the Jacobian is rank deficient (rank {rank} of {}: {} parameter combinations \
             are not estimated)",
            crate::PARAMETERS,
            crate::PARAMETERS - rank
        ));
    }
    if !unidentified.is_empty() {
        text.push_str(if rank < crate::PARAMETERS { "; " } else { ": " });
        text.push_str(&format!(
            "{} parameters have a std above {} m: ",
            unidentified.len(),
            Sig(max_std)
        ));
        let list: Vec<String> = unidentified.iter().map(ToString::to_string).collect();
        text.push_str(&list.join(", "));
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{CalibOptions, Measurement, calibrate};
    use nswrist_geometry::{Euler, Geometry};

    /// Bad data and options are input errors; a fit that ran and failed is not.
    #[test]
    fn input_errors_are_told_from_failed_fits() {
        let nominal = Geometry::default();
        let pose = Measurement {
            euler: Euler::new(0.1, 0.2, 0.0),
            readings: [0.1, 0.1],
        };
        let few = calibrate(&nominal, &[pose; 3], &CalibOptions::default()).unwrap_err();
        assert!(matches!(few, CalibError::TooFewPoses { .. }), "{few}");
        let nan = CalibError::NonFinite {
            row: 7,
            field: "d2",
        };
        let bad_option = CalibOptions {
            max_std: -1.0,
            ..CalibOptions::default()
        };
        let option = calibrate(&nominal, &[pose; 40], &bad_option).unwrap_err();
        assert!(
            matches!(option, CalibError::InvalidOption { .. }),
            "{option}"
        );
        let outside = CalibError::OutsideWorkspace {
            row: 0,
            alpha: 2.0,
            beta: 0.0,
            bound: 1.0,
        };
        let implausible = CalibError::ImplausibleReading {
            row: 0,
            limb: 1,
            residual: 1.0,
            max: 0.01,
        };
        for e in [few, nan, option, outside, implausible] {
            assert!(e.is_bad_input(), "{e}");
        }

        let geometry = Geometry::default()
            .with_length_offsets([f64::NAN, 0.0])
            .unwrap_err();
        let failed = [
            CalibError::Diverged {
                parameter: "base_joints[0][0]",
                change: 1.0,
                max: 0.05,
            },
            CalibError::NotConverged {
                iterations: 100,
                rms: 1e-3,
            },
            CalibError::DegenerateLimb { row: 3, limb: 2 },
            CalibError::Decomposition,
            CalibError::Geometry(geometry),
            CalibError::NotIdentifiable {
                rank: 12,
                unidentified: Vec::new(),
                max_std: 1e-4,
            },
        ];
        for e in failed {
            assert!(!e.is_bad_input(), "{e}");
        }
    }
}

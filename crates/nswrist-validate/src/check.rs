//! The [`Check`] trait, typed thresholds, and the figures a check contributes.
//!
//! A check is a unit struct implementing [`Check`]; the registry
//! ([`crate::checks::REGISTRY`]) lists them in report order, and a check's position there
//! is its stream id. The driver sees checks through [`Entry`], which erases the
//! accumulator type to JSON so that partial results of any check can be stored, merged and
//! judged alike.

use std::fmt;

use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::Value;

use nswrist_geometry::Sig;

use crate::stats::{Histogram, Merge, Stat};
use crate::trial::Stream;
use crate::{Config, Progress, Section, ValidateError};

/// An accumulator stored as JSON, or why it could not be.
pub type Stored = Result<Value, ValidateError>;

/// One claim, judged over seeded trials.
pub trait Check: Sync {
    /// What the trials fold into; its merge is exact, so the result does not depend on
    /// how the trials were split.
    type Acc: Merge + Default + Clone + Send + Serialize + DeserializeOwned;

    /// The check's name in the report (kebab-case).
    const NAME: &'static str;

    /// How many trials it runs for this configuration (its sample count, quick mode,
    /// map side). Trials beyond the random ones may be fixed runs that ignore their
    /// stream.
    fn trials(&self, cfg: &Config) -> u64;

    /// Trial `index`, drawing only from `rng`, its own stream.
    fn trial(&self, cfg: &Config, index: u64, rng: &mut Stream) -> Self::Acc;

    /// The report section of the merged accumulator.
    fn judge(&self, acc: &Self::Acc) -> Section;

    /// The figures' series this check contributes (none by default).
    fn plots(&self, _acc: &Self::Acc) -> Vec<Plot> {
        Vec::new()
    }
}

/// A [`Check`] with its accumulator as JSON: what the registry holds.
pub trait Entry: Sync {
    /// [`Check::NAME`].
    fn name(&self) -> &'static str;
    /// [`Check::trials`].
    fn trials(&self, cfg: &Config) -> u64;
    /// Run the first `n` trials owned by `cfg`'s shard under stream id `id`.
    ///
    /// # Errors
    /// [`ValidateError::Mismatch`] if the accumulator cannot be stored as JSON.
    fn run(&self, cfg: &Config, id: u64, n: u64, progress: Progress<'_>) -> Stored;
    /// Merge two stored accumulators.
    ///
    /// # Errors
    /// [`ValidateError::Mismatch`] if either is not this check's accumulator.
    fn merge(&self, a: &Value, b: &Value) -> Stored;
    /// Seconds one trial (`index`, under stream id `id`) takes on this thread; its result
    /// is dropped.
    fn time_trial(&self, cfg: &Config, id: u64, index: u64) -> f64;
    /// Whether a stored accumulator reads as this check's.
    ///
    /// # Errors
    /// [`ValidateError::Mismatch`] saying why not.
    fn check_acc(&self, acc: &Value) -> Result<(), ValidateError>;
    /// Judge a stored accumulator (a failed section if it cannot be read).
    fn judge(&self, acc: &Value) -> Section;
    /// The figures' series of a stored accumulator.
    fn plots(&self, acc: &Value) -> Vec<Plot>;
}

fn load<C: Check>(v: &Value) -> Result<C::Acc, ValidateError> {
    C::Acc::deserialize(v)
        .map_err(|e| ValidateError::Mismatch(format!("`{}` result: {e}", C::NAME)))
}

fn store<C: Check>(acc: &C::Acc) -> Stored {
    serde_json::to_value(acc)
        .map_err(|e| ValidateError::Mismatch(format!("`{}` result: {e}", C::NAME)))
}

use serde::Deserialize as _;

impl<C: Check> Entry for C {
    fn name(&self) -> &'static str {
        C::NAME
    }
    fn trials(&self, cfg: &Config) -> u64 {
        Check::trials(self, cfg)
    }
    fn run(&self, cfg: &Config, id: u64, n: u64, progress: Progress<'_>) -> Stored {
        store::<C>(&crate::drive(self, cfg, id, n, progress))
    }
    fn merge(&self, a: &Value, b: &Value) -> Stored {
        let mut total = load::<C>(a)?;
        total.merge(&load::<C>(b)?);
        store::<C>(&total)
    }
    fn time_trial(&self, cfg: &Config, id: u64, index: u64) -> f64 {
        let start = std::time::Instant::now();
        let mut rng = crate::trial::stream(cfg.seed, id, index);
        std::hint::black_box(self.trial(cfg, index, &mut rng));
        start.elapsed().as_secs_f64()
    }
    fn check_acc(&self, acc: &Value) -> Result<(), ValidateError> {
        load::<C>(acc).map(|_| ())
    }
    fn judge(&self, acc: &Value) -> Section {
        match load::<C>(acc) {
            Ok(a) => Check::judge(self, &a),
            Err(e) => Section {
                name: C::NAME,
                judged: true,
                first_failure: Some(e.to_string()),
                ..Section::default()
            },
        }
    }
    fn plots(&self, acc: &Value) -> Vec<Plot> {
        load::<C>(acc).map_or_else(|_| Vec::new(), |a| Check::plots(self, &a))
    }
}

// ---------------------------------------------------------------- thresholds

/// An upper limit: a figure passes when it is at most the limit (NaN never passes).
/// The judge calls [`AtMost::admits`] and the report's text prints the same value.
///
/// ```
/// use nswrist_validate::check::AtMost;
/// // The faults check's bound on the estimate error with outliers, rad.
/// let bound = AtMost(1e-4);
/// assert_eq!(bound.to_string(), "0.0001");
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AtMost(pub f64);

impl AtMost {
    /// Whether `x` is within the limit.
    ///
    /// ```
    /// use nswrist_validate::check::AtMost;
    /// let bound = AtMost(1e-4);
    /// assert!(bound.admits(1e-4) && bound.admits(1.2e-5));
    /// // Above the limit, and NaN, fail.
    /// assert!(!bound.admits(1.1e-4) && !bound.admits(f64::NAN));
    /// ```
    pub fn admits(self, x: f64) -> bool {
        x <= self.0
    }

    /// Whether every value a statistic saw is within the limit: none was NaN or infinite,
    /// and its largest is admitted.
    ///
    /// ```
    /// use nswrist_validate::check::AtMost;
    /// use nswrist_validate::stats::Stat;
    /// let mut errors = Stat::default();
    /// errors.push(2e-6);
    /// errors.push(7e-6);
    /// assert!(AtMost(1e-5).admits_all(&errors));
    /// errors.push(f64::NAN);
    /// assert!(!AtMost(1e-5).admits_all(&errors));
    /// ```
    pub fn admits_all(self, s: &Stat) -> bool {
        s.non_finite == 0 && self.admits(s.max)
    }
}

impl fmt::Display for AtMost {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", Sig(self.0))
    }
}

/// A lower limit: a figure passes when it is at least the limit (NaN never passes).
///
/// ```
/// use nswrist_validate::check::AtLeast;
/// // A share of runs that must converge.
/// let share = AtLeast(0.99);
/// assert_eq!(share.to_string(), "0.99");
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AtLeast(pub f64);

impl AtLeast {
    /// Whether `x` reaches the limit.
    ///
    /// ```
    /// use nswrist_validate::check::AtLeast;
    /// let share = AtLeast(0.99);
    /// assert!(share.admits(1.0) && !share.admits(0.98) && !share.admits(f64::NAN));
    /// ```
    pub fn admits(self, x: f64) -> bool {
        x >= self.0
    }
}

impl fmt::Display for AtLeast {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", Sig(self.0))
    }
}

/// A closed interval a figure must lie in (NaN never does).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Within(pub f64, pub f64);

impl Within {
    /// Whether `x` lies in the interval.
    pub fn admits(self, x: f64) -> bool {
        (self.0..=self.1).contains(&x)
    }
}

impl fmt::Display for Within {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{}, {}]", Sig(self.0), Sig(self.1))
    }
}

/// The probability with which the power statements of the report hold
/// ([`detectable_rate`], [`power_line`]).
pub const POWER: f64 = 0.95;

/// The smallest per-trial failure probability p that `n` independent trials reveal (show
/// at least one failing trial) with probability at least [`POWER`]: the p solving
/// 1 − (1 − p)ⁿ = [`POWER`], i.e. 1 − (1 − [`POWER`])^(1/n) ≈ 3/n. 1 for no trials.
pub fn detectable_rate(n: u64) -> f64 {
    if n == 0 {
        return 1.0;
    }
    1.0 - (1.0 - POWER).powf(1.0 / n as f64)
}

/// `x` in percent with three significant digits, e.g. `2.95%` or `0.0599%`.
fn percent(x: f64) -> String {
    let pct = 100.0 * x;
    let decimals = if pct > 0.0 && pct.is_finite() {
        (2 - pct.log10().floor() as i32).max(0) as usize
    } else {
        0
    };
    format!("{pct:.decimals$}%")
}

/// The thresholds line of a check whose `n` `units` must all pass: the failure rate it
/// would reveal with probability [`POWER`] ([`detectable_rate`]).
pub fn power_line(n: u64, units: &str) -> String {
    format!(
        "power: all {n} {units} must pass, so a failure rate of {} or more per {} fails the check with probability >= {}%",
        percent(detectable_rate(n)),
        units.trim_end_matches('s'),
        Sig(100.0 * POWER)
    )
}

/// Three angles as `(a, b, c)` with at most six significant digits.
pub fn angles(q: [f64; 3]) -> String {
    format!("({}, {}, {})", Sig(q[0]), Sig(q[1]), Sig(q[2]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The limits are closed and refuse NaN.
    #[test]
    fn limits_are_closed_and_refuse_nan() {
        assert!(AtLeast(0.9).admits(0.9) && !AtLeast(0.9).admits(0.899));
        assert!(!AtLeast(0.9).admits(f64::NAN) && !AtMost(1.0).admits(f64::NAN));
        assert!(AtMost(1.0).admits(1.0) && !AtMost(1.0).admits(1.0001));
        assert_eq!(AtLeast(1.8).to_string(), "1.8");
    }

    #[test]
    fn the_detectable_rate_is_revealed_with_the_stated_power() {
        for n in [1u64, 4, 100, 1000, 5000] {
            let p = detectable_rate(n);
            // P(at least one failure in n trials at rate p) = POWER, by the closed form...
            let shown = 1.0 - (1.0 - p).powi(n as i32);
            assert!((shown - POWER).abs() < 1e-12, "{n}: {shown}");
            // ...and a rate 1% lower is revealed less often.
            assert!(1.0 - (1.0 - 0.99 * p).powi(n as i32) < POWER, "{n}");
            // The rule of three: about 3/n (-ln 0.05 = 2.996) for large n.
            if n >= 100 {
                assert!((p * n as f64 / 2.996 - 1.0).abs() < 0.02, "{n}: {p}");
            }
        }
        assert_eq!(detectable_rate(0), 1.0);
        assert_eq!(percent(detectable_rate(100)), "2.95%");
        assert_eq!(percent(detectable_rate(5000)), "0.0599%");
        assert_eq!(
            power_line(1000, "pairs"),
            "power: all 1000 pairs must pass, so a failure rate of 0.299% or more per pair fails the check with probability >= 95%"
        );
    }
}

// ---------------------------------------------------------------- figures

/// A figure of the report: its file and labels. Series that name the same file are drawn
/// together.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Figure {
    /// The SVG file name, e.g. `convergence-time.svg`.
    pub file: &'static str,
    /// The caption.
    pub title: &'static str,
    /// The x axis label.
    pub x_label: &'static str,
    /// The y axis label.
    pub y_label: &'static str,
}

/// A point on log-log axes with the range of the trials around it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    /// Abscissa.
    pub x: f64,
    /// The central value (e.g. a geometric mean).
    pub mid: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

/// What one cell of a grid figure shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CellValue {
    /// Outside the law's domain.
    Infeasible,
    /// The run failed.
    Failed,
    /// The run succeeded, with this value (e.g. a time to converge, s).
    Value(f64),
}

/// One series of a figure.
#[derive(Clone, Debug, PartialEq)]
pub enum Plot {
    /// A histogram, drawn as a step outline with the others of its figure.
    Histogram {
        /// The figure.
        figure: Figure,
        /// The legend entry.
        label: &'static str,
        /// The counts.
        histogram: Histogram,
    },
    /// Points on log-log axes with their ranges, and a reference slope through the last.
    LogLog {
        /// The figure.
        figure: Figure,
        /// The legend entry.
        label: &'static str,
        /// The points.
        points: Vec<Band>,
        /// The order of the reference slope x^order.
        reference_order: f64,
    },
    /// A grid of cells of width `dx` and height `dy` centred on (x, y).
    Grid {
        /// The figure.
        figure: Figure,
        /// Cell width.
        dx: f64,
        /// Cell height.
        dy: f64,
        /// (x, y, value) of each cell run.
        cells: Vec<(f64, f64, CellValue)>,
    },
}

impl Plot {
    /// The figure this series belongs to.
    pub fn figure(&self) -> &Figure {
        match self {
            Self::Histogram { figure, .. }
            | Self::LogLog { figure, .. }
            | Self::Grid { figure, .. } => figure,
        }
    }
}

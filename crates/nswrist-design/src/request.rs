//! The requests of the front ends, as they give them: the values of `nswrist workspace`'s
//! and `nswrist design`'s flags, checked and assembled here once into the specs the
//! analysis and the search take, with errors naming the field (and [`DesignError::flag`]
//! the flag).

use nswrist_geometry::Shard;

use crate::DesignError;
use crate::design::{DesignSpec, Objective, ParetoFigure};
use crate::workspace::{DEFAULT_GRID_POINTS, Sampling, WorkspaceSpec, parse_shard};

/// Pareto points of a front when the request names none.
pub const DEFAULT_PARETO_POINTS: u64 = 5;

/// A workspace analysis as `nswrist workspace` is asked for it: a grid, or a seeded
/// sample when `samples` is given; the stroke; the thresholds whose shares are reported;
/// the shard `I/N`, if any.
///
/// # Example
/// ```
/// use nswrist_design::WorkspaceRequest;
/// let mut request = WorkspaceRequest::new(1.0, [0.15, 0.6]);
/// request.grid = [9, 9, 13];
/// assert_eq!(request.spec().unwrap().sampling().len(), 9 * 9 * 13);
/// // A shard out of range names the field.
/// request.shard = Some("4/4".into());
/// assert_eq!(request.shard().unwrap_err().parameter(), Some("shard"));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct WorkspaceRequest {
    /// The workspace bound c: |α|, |β| ≤ c, rad.
    pub c: f64,
    /// Grid points on the α, β and γ axes (unless `samples`).
    pub grid: [u64; 3],
    /// This many uniform random poses instead of the grid.
    pub samples: Option<u64>,
    /// The seed of the random poses.
    pub seed: u64,
    /// The actuator stroke [min, max], m.
    pub stroke: [f64; 2],
    /// Thresholds of the condition numbers whose shares are reported.
    pub thresholds: Vec<f64>,
    /// The shard `I/N` to compute, as written; the whole analysis without it.
    pub shard: Option<String>,
}

impl WorkspaceRequest {
    /// The defaults of `nswrist workspace` for bound `c` (rad) and `stroke` (m): the
    /// 41 × 41 × 37 grid, seed 1, thresholds 50, 100, 1000 and 10⁶, no shard.
    pub fn new(c: f64, stroke: [f64; 2]) -> Self {
        Self {
            c,
            grid: DEFAULT_GRID_POINTS,
            samples: None,
            seed: 1,
            stroke,
            thresholds: vec![50.0, 100.0, 1000.0, 1e6],
            shard: None,
        }
    }

    /// The analysis asked for.
    ///
    /// # Errors
    /// [`DesignError`] naming `c`, `grid`, `samples`, `stroke` or `thresholds`.
    pub fn spec(&self) -> Result<WorkspaceSpec, DesignError> {
        let sampling = match self.samples {
            Some(count) => Sampling::Random {
                count,
                seed: self.seed,
            },
            None => Sampling::grid(self.grid),
        };
        WorkspaceSpec::new(self.c, sampling, self.stroke)?.with_thresholds(&self.thresholds)
    }

    /// The shard asked for ([`Shard::WHOLE`] without one).
    ///
    /// # Errors
    /// [`DesignError::BadText`] naming `shard`.
    pub fn shard(&self) -> Result<Shard, DesignError> {
        self.shard.as_deref().map_or(Ok(Shard::WHOLE), parse_shard)
    }
}

/// A design as `nswrist design` is asked for it: the problem and its search, with the
/// objective's weights as written (`CONDITION,STROKE,SPEED`) and the Pareto front's
/// figure and points apart.
///
/// # Example
/// ```
/// use nswrist_design::{DesignRequest, DesignSpec, Objective};
/// let mut request = DesignRequest::new(DesignSpec {
///     objective: Objective::Mix { condition: 1.0, stroke: 1.0, speed: 1.0 },
///     ..DesignSpec::new(1.0, [0.15, 0.6])
/// });
/// request.weights = Some("2,1,1".into());
/// let (spec, pareto) = request.check().unwrap();
/// assert_eq!(spec.objective, Objective::Mix { condition: 2.0, stroke: 1.0, speed: 1.0 });
/// assert!(pareto.is_none());
/// // Weights the objective does not read are refused, naming the field.
/// request.spec.objective = Objective::Condition;
/// assert_eq!(request.check().unwrap_err().flag().as_deref(), Some("weights"));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct DesignRequest {
    /// The problem and its search. For [`Objective::Mix`], `weights` (when given)
    /// replace the weights it holds.
    pub spec: DesignSpec,
    /// The weights of [`Objective::Mix`], as written: `CONDITION,STROKE,SPEED`.
    pub weights: Option<String>,
    /// The second figure of a Pareto front, if one is asked for.
    pub pareto: Option<ParetoFigure>,
    /// Points of the front ([`DEFAULT_PARETO_POINTS`] unless given).
    pub pareto_points: Option<u64>,
}

impl DesignRequest {
    /// `spec` as asked for, without weights or a Pareto front.
    pub fn new(spec: DesignSpec) -> Self {
        Self {
            spec,
            weights: None,
            pareto: None,
            pareto_points: None,
        }
    }

    /// The checked design problem and its Pareto front (figure and points), if any.
    ///
    /// # Errors
    /// [`DesignError`] naming the field: weights given to the condition objective, not
    /// three finite numbers, or out of range; any field [`DesignSpec::validate`] refuses;
    /// Pareto points without a front.
    pub fn check(&self) -> Result<(DesignSpec, Option<(ParetoFigure, u64)>), DesignError> {
        let mut spec = self.spec.clone();
        match (&mut spec.objective, &self.weights) {
            (Objective::Condition, Some(_)) => {
                return Err(DesignError::NotRead {
                    parameter: "weights",
                    reason: "the weights apply to --objective mix only (the objective is condition)",
                });
            }
            (
                Objective::Mix {
                    condition,
                    stroke,
                    speed,
                },
                Some(text),
            ) => {
                let weights = numbers("weights", text)?;
                [*condition, *stroke, *speed] =
                    <[f64; 3]>::try_from(weights.as_slice()).map_err(|_| {
                        DesignError::WrongCount {
                            parameter: "weights",
                            expected: "three weights (condition, stroke, speed)",
                            found: weights.len(),
                        }
                    })?;
            }
            (_, None) => {}
        }
        spec.validate()?;
        let pareto = match (self.pareto, self.pareto_points) {
            (None, Some(_)) => {
                return Err(DesignError::NotRead {
                    parameter: "pareto_points",
                    reason: "the points apply to a front only (give --pareto stroke or --pareto speed)",
                });
            }
            (None, None) => None,
            (Some(figure), points) => Some((figure, points.unwrap_or(DEFAULT_PARETO_POINTS))),
        };
        Ok((spec, pareto))
    }
}

/// Comma-separated finite numbers, each refused as [`DesignError::NotANumber`].
fn numbers(parameter: &'static str, text: &str) -> Result<Vec<f64>, DesignError> {
    text.split(',')
        .map(|p| {
            let p = p.trim();
            match p.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(DesignError::NotANumber {
                    parameter,
                    text: short(p),
                }),
            }
        })
        .collect()
}

/// At most 40 characters of a user's text, `...` after a cut.
fn short(text: &str) -> String {
    if text.chars().count() <= 40 {
        text.to_string()
    } else {
        format!("{}...", text.chars().take(40).collect::<String>())
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn the_defaults_are_the_specs() {
        let spec = DesignSpec::new(1.0, [0.15, 0.6]);
        let (checked, pareto) = DesignRequest::new(spec.clone()).check().unwrap();
        assert_eq!(checked, spec);
        assert!(pareto.is_none());
        let w = WorkspaceRequest::new(1.0, [0.15, 0.6]);
        let thresholds = [50.0, 100.0, 1000.0, 1e6];
        let default = WorkspaceSpec::new(1.0, Sampling::DEFAULT_GRID, [0.15, 0.6]).unwrap();
        assert_eq!(
            w.spec().unwrap(),
            default.with_thresholds(&thresholds).unwrap()
        );
        assert_eq!(w.shard().unwrap(), Shard::WHOLE);
    }

    #[test]
    fn each_refusal_names_its_field_and_reads_as_before() {
        let mut r = DesignRequest::new(DesignSpec {
            objective: Objective::Mix {
                condition: 1.0,
                stroke: 1.0,
                speed: 1.0,
            },
            ..DesignSpec::new(1.0, [0.15, 0.6])
        });
        r.weights = Some("1, x".into());
        let e = r.check().unwrap_err();
        assert_eq!(e.to_string(), "`x` is not a finite number");
        r.weights = Some(format!("1,{}", "9".repeat(50) + "x"));
        let e = r.check().unwrap_err();
        assert!(e.to_string().ends_with("...` is not a finite number"));
        r.weights = Some("1,2".into());
        let e = r.check().unwrap_err();
        assert_eq!(e.flag().as_deref(), Some("weights"));
        assert_eq!(
            e.to_string(),
            "expected three weights (condition, stroke, speed), found 2"
        );
        // Weights out of range are the spec's refusal, naming the weights.
        r.weights = Some("1,-1,1".into());
        assert_eq!(r.check().unwrap_err().flag().as_deref(), Some("weights"));
        r.weights = None;
        r.pareto_points = Some(3);
        let e = r.check().unwrap_err();
        assert_eq!(e.flag().as_deref(), Some("pareto-points"));
        r.pareto = Some(ParetoFigure::Speed);
        assert_eq!(r.check().unwrap().1, Some((ParetoFigure::Speed, 3)));
        r.pareto_points = None;
        assert_eq!(r.check().unwrap().1, Some((ParetoFigure::Speed, 5)));
        r.spec.polish_iterations = 1 << 40;
        assert_eq!(r.check().unwrap_err().flag().as_deref(), Some("polish"));
    }
}

//! The one error type of the simulator layer.

use nswrist_control::ControlError;
use nswrist_geometry::{GeometryError, Sig};
use nswrist_kinematics::KinematicsError;
use nswrist_model::ModelError;

/// Why a scenario was refused or a run could not be set up.
///
/// Errors *during* a run are not errors: they end the run with a
/// [`StopReason`](crate::StopReason).
///
/// ```
/// use nswrist_sim::{Scenario, SimError};
/// // The paper's start, α = 1 rad, is outside a workspace bound of 0.8 rad (eq. 21).
/// let mut s = Scenario::builtin("paper-smc").unwrap();
/// s.workspace_bound = Some(0.8);
/// let e = s.validate().unwrap_err();
/// assert!(matches!(e, SimError::OutsideWorkspace { which: "initial", alpha: 1.0, .. }));
/// assert_eq!(e.key().as_deref(), Some("initial.euler"));
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A scenario file (or a `--set` override) is malformed.
    #[error("{origin}{}: {}{message}", line.map(|l| format!(":{l}")).unwrap_or_default(), key.as_ref().map(|k| format!("key `{k}`: ")).unwrap_or_default())]
    Scenario {
        /// The file name or scenario name.
        origin: String,
        /// The 1-based line of the fault, when known.
        line: Option<usize>,
        /// The dotted key at fault, when known, e.g. `controller.k1`.
        key: Option<String>,
        /// What is wrong.
        message: String,
    },
    /// An error about a value, with the place it came from (`file:line` or a `--set`).
    #[error("{origin}{}: {source}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Located {
        /// The file name, scenario name, or `--set key=value`.
        origin: String,
        /// The 1-based line, for a file.
        line: Option<usize>,
        /// What is wrong.
        #[source]
        source: Box<SimError>,
    },
    /// No built-in scenario has this name.
    #[error("no built-in scenario `{name}` (and no such file); built-in: {known}")]
    UnknownScenario {
        /// The name asked for.
        name: String,
        /// The names that exist, comma-separated.
        known: String,
    },
    /// An input file was refused before it was parsed: not a regular file, too large,
    /// not UTF-8 or unreadable.
    #[error(transparent)]
    Input(#[from] crate::input::InputError),
    /// `--scenario` looks like a file path (ends in `.toml` or has a `/`) that does not exist.
    #[error("scenario file {path} does not exist")]
    ScenarioFileMissing {
        /// The path given.
        path: String,
    },
    /// A numeric parameter of the scenario is out of range.
    #[error("`{parameter}` = {}: {reason}", Sig(*value))]
    InvalidParameter {
        /// The dotted key, e.g. `sample_time`.
        parameter: String,
        /// The refused value.
        value: f64,
        /// The rule it breaks.
        reason: &'static str,
    },
    /// A setting of the scenario is refused; the value as the user wrote it (a pair, a
    /// list, a name).
    #[error("`{parameter}` = {value}: {reason}")]
    InvalidSetting {
        /// The dotted key, e.g. `actuator.stroke`.
        parameter: String,
        /// The refused value, in short form.
        value: String,
        /// The rule it breaks.
        reason: String,
    },
    /// The start or goal lies outside |α|, |β| ≤ c.
    #[error(
        "`{which}.euler` = [{}, {}, ..] is outside the workspace |alpha|, |beta| <= {}", Sig(*alpha), Sig(*beta), Sig(*bound)
    )]
    OutsideWorkspace {
        /// `initial` or `goal`.
        which: &'static str,
        /// Its α, rad.
        alpha: f64,
        /// Its β, rad.
        beta: f64,
        /// The bound c, rad.
        bound: f64,
    },
    /// From the geometry layer.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// From the kinematics layer.
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// From the model layer.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// From the control layer (invalid gains, infeasible z2*, …).
    #[error("controller: {0}")]
    Control(#[from] ControlError),
    /// The `[plan]` of a tracking controller cannot be made.
    #[error("plan: {0}")]
    Plan(#[from] nswrist_plan::PlanError),
}

impl SimError {
    /// The dotted scenario key this error is about, when it is about one.
    ///
    /// ```
    /// use nswrist_sim::Scenario;
    /// let mut s = Scenario::builtin("paper-smc").unwrap();
    /// s.sample_time = 0.0;
    /// assert_eq!(s.validate().unwrap_err().key().as_deref(), Some("sample_time"));
    /// ```
    pub fn key(&self) -> Option<String> {
        match self {
            Self::Scenario { key, .. } => key.clone(),
            Self::Located { source, .. } => source.key(),
            Self::InvalidParameter { parameter, .. } | Self::InvalidSetting { parameter, .. } => {
                Some(parameter.clone())
            }
            Self::OutsideWorkspace { which, .. } => Some(format!("{which}.euler")),
            Self::Control(e) => Some(
                e.parameter()
                    .map_or_else(|| "controller".into(), |p| format!("controller.{p}")),
            ),
            Self::Geometry(_) => Some("geometry".into()),
            Self::Plan(_) => Some("plan".into()),
            _ => None,
        }
    }
}

/// An error and its causes on one line, `outer: inner: ...`, each cause once (a layer's
/// message may already quote the error it wraps), newlines folded: the one line the CLI
/// prints and the Python package raises.
///
/// ```
/// use nswrist_sim::{Scenario, one_line};
/// let set = [("duration".to_string(), "-1".to_string())];
/// let (s, source) = Scenario::load("paper-smc", &set).unwrap();
/// let e = source.locate(s.validate().unwrap_err());
/// assert_eq!(one_line(&e), "--set duration=-1: `duration` = -1: must be finite and positive");
/// ```
pub fn one_line(e: &(dyn std::error::Error + 'static)) -> String {
    let mut line = String::new();
    let mut cause = Some(e);
    while let Some(c) = cause {
        let text = c.to_string();
        if !line.contains(&text) {
            if !line.is_empty() {
                line.push_str(": ");
            }
            line.push_str(&text);
        }
        cause = c.source();
    }
    line.replace('\n', " ")
}

#[cfg(test)]
mod one_line_tests {
    use super::*;

    #[derive(Debug, thiserror::Error)]
    #[error("outer")]
    struct Outer(#[source] SimError);

    #[test]
    fn causes_join_once_on_one_line() {
        let inner = SimError::ScenarioFileMissing {
            path: "a/b.toml".into(),
        };
        assert_eq!(
            one_line(&Outer(inner.clone())),
            "outer: scenario file a/b.toml does not exist"
        );
        // A cause the outer message already quotes is not repeated.
        #[derive(Debug, thiserror::Error)]
        #[error("run failed: {0}")]
        struct Quoting(#[source] SimError);
        assert_eq!(
            one_line(&Quoting(inner)),
            "run failed: scenario file a/b.toml does not exist"
        );
    }
}

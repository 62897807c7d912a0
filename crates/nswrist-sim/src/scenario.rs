//! Scenario files: one TOML document describes a whole run.

use serde::{Deserialize, Serialize};

use nswrist_geometry::{Euler, Geometry};

use crate::SimError;
use crate::devices::{ActuatorSpec, SensorSpec};
use crate::disturbance::DisturbanceSpec;

/// The largest number of RK4 substeps per sample accepted.
pub const MAX_SUBSTEPS: usize = 64;

/// The largest number of samples in one run accepted (duration / sample_time).
pub const MAX_SAMPLES: f64 = 1e8;

/// The workspace bound used when the controller has no `c` of its own, rad.
pub const DEFAULT_WORKSPACE_BOUND: f64 = 1.5;

/// Which plant the loop integrates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlantKind {
    /// The paper's model (eq. 16 with β̇ = v2 + d); the controller reads the true state.
    #[default]
    Chain,
    /// The real loop: limb-rate actuators, limb-length sensors and sensorless FK.
    Robot,
}

/// An orientation table (`[initial]`, `[goal]`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// Fixed XYZ Euler angles [α, β, γ], rad.
    pub euler: [f64; 3],
}

impl Pose {
    /// As [`Euler`].
    pub fn to_euler(self) -> Euler {
        Euler::from_array(self.euler)
    }
}

/// When the run counts as converged (`[convergence]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ConvergenceSpec {
    /// Every |error| of (α, β, γ) below this counts as converged, rad.
    pub tolerance: f64,
    /// For at least this long, s.
    pub hold: f64,
    /// Stop the run once converged (otherwise it runs for `duration`).
    pub stop: bool,
}

impl Default for ConvergenceSpec {
    fn default() -> Self {
        Self {
            tolerance: 2e-3,
            hold: 1.0,
            stop: false,
        }
    }
}

/// The controller table (`[controller]`, keyed by `kind`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum ControllerSpec {
    /// The σ-process law (eqs. 19–20, corrected).
    Discontinuous(nswrist_control::DiscontinuousParams),
    /// The hierarchical sliding-mode law (eqs. 21–24, the Theorem).
    HierarchicalSmc(nswrist_control::SmcParams),
    /// Multi-pass hierarchical sliding mode (beyond the paper).
    MultiPassSmc(nswrist_control::MultiPassParams),
    /// Sliding mode with a boundary layer (Remark 2).
    BoundaryLayerSmc(nswrist_control::BoundaryLayerParams),
    /// Tracking of the planned reference of the `[plan]` table (Jiang–Nijmeijer
    /// backstepping with integral action).
    Tracking(nswrist_control::TrackingParams),
}

impl ControllerSpec {
    /// The `kind` key of this controller, from [`nswrist_control::names`] (a test checks
    /// that serde writes the same).
    pub fn kind(&self) -> &'static str {
        use nswrist_control::names;
        match self {
            Self::Discontinuous(_) => names::DISCONTINUOUS,
            Self::HierarchicalSmc(_) => names::HIERARCHICAL_SMC,
            Self::MultiPassSmc(_) => names::MULTI_PASS_SMC,
            Self::BoundaryLayerSmc(_) => names::BOUNDARY_LAYER_SMC,
            Self::Tracking(_) => names::TRACKING,
        }
    }
}

/// A whole run: what the file says, after parsing (validated by
/// [`Simulation::new`](crate::Simulation::new)).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name of the run, used for the default output folder.
    pub name: String,
    /// Length of the run, s.
    pub duration: f64,
    /// Sample period Ts of the controller, s.
    pub sample_time: f64,
    /// RK4 steps of the plant per sample.
    #[serde(default = "default_substeps")]
    pub substeps: usize,
    /// `chain` or `robot`.
    #[serde(default)]
    pub plant: PlantKind,
    /// |α|, |β| above this end the run as "left the workspace", rad. Defaults to the
    /// controller's `c`, or [`DEFAULT_WORKSPACE_BOUND`] for laws without one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub workspace_bound: Option<f64>,
    /// The start orientation.
    pub initial: Pose,
    /// The goal orientation (home by default).
    #[serde(default)]
    pub goal: Pose,
    /// The control law and its parameters.
    pub controller: ControllerSpec,
    /// The planned motion from `[initial]` to `[goal]` that a `tracking` controller follows
    /// (duration and limits); only with `controller.kind = "tracking"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plan: Option<nswrist_plan::PlanSpec>,
    /// The disturbance on v2.
    #[serde(default)]
    pub disturbance: DisturbanceSpec,
    /// When the run counts as converged.
    #[serde(default)]
    pub convergence: ConvergenceSpec,
    /// The wrist layout (the default geometry when absent).
    #[serde(
        default,
        deserialize_with = "crate::geometry_file::deserialize_optional",
        skip_serializing_if = "Option::is_none"
    )]
    pub geometry: Option<Geometry>,
    /// Robot plant: the wrist as built, when it differs from `[geometry]` (what the
    /// estimator and controller believe). The plant moves with these joints and the
    /// sensor reads true length − these `length_offsets`. Absent: the same as `geometry`.
    #[serde(
        default,
        deserialize_with = "crate::geometry_file::deserialize_optional",
        skip_serializing_if = "Option::is_none"
    )]
    pub true_geometry: Option<Geometry>,
    /// Limb sensors (robot plant).
    #[serde(default)]
    pub sensor: SensorSpec,
    /// Actuators (robot plant).
    #[serde(default)]
    pub actuator: ActuatorSpec,
}

fn default_substeps() -> usize {
    4
}

/// The built-in scenarios: (name, one-line description, TOML text).
pub const BUILTIN: &[(&str, &str, &str)] = &[
    (
        "paper-smc",
        "Section VI: hierarchical sliding mode from (1, 0.5, 0.1), 0.2 sin t on v2, chain plant",
        include_str!("../scenarios/paper-smc.toml"),
    ),
    (
        "paper-discontinuous",
        "Section VI: the sigma-process law, k = 0.5, poles (-1, -2), chain plant",
        include_str!("../scenarios/paper-discontinuous.toml"),
    ),
    (
        "robot-smc",
        "paper-smc on the robot plant: limb actuators, length sensors, magnus FK",
        include_str!("../scenarios/robot-smc.toml"),
    ),
    (
        "auto-smc",
        "paper-smc with z2_star = \"auto\": the fastest feasible z2*",
        include_str!("../scenarios/auto-smc.toml"),
    ),
    (
        "multi-pass-smc",
        "multi-pass sliding mode from (0, 0, 0.9), a start no single z2* can reach",
        include_str!("../scenarios/multi-pass-smc.toml"),
    ),
    (
        "boundary-layer-smc",
        "paper-smc with sign() replaced by a boundary layer (Remark 2): no chattering",
        include_str!("../scenarios/boundary-layer-smc.toml"),
    ),
    (
        "plan-track",
        "a planned 6 s motion from (1, 0.5, 0.1) to home, tracked under 0.2 sin t: no chattering",
        include_str!("../scenarios/plan-track.toml"),
    ),
    (
        "robot-plan-track",
        "plan-track on the robot plant: limb actuators, length sensors, magnus FK",
        include_str!("../scenarios/robot-plan-track.toml"),
    ),
    (
        "robot-smc-miscalibrated",
        "robot-smc on a wrist built with joints a few mm off and 1 mm encoder offsets",
        include_str!("../scenarios/robot-smc-miscalibrated.toml"),
    ),
];

impl Scenario {
    /// A built-in scenario by name.
    ///
    /// # Errors
    /// [`SimError::UnknownScenario`] listing the names that exist.
    pub fn builtin(name: &str) -> Result<Self, SimError> {
        let (_, _, text) = BUILTIN.iter().find(|(n, _, _)| *n == name).ok_or_else(|| {
            SimError::UnknownScenario {
                name: name.into(),
                known: BUILTIN
                    .iter()
                    .map(|(n, _, _)| *n)
                    .collect::<Vec<_>>()
                    .join(", "),
            }
        })?;
        Self::from_toml_str(text, name, &[])
    }

    /// Parse a scenario from TOML text, then apply `overrides` (`key.path`, `value`), each
    /// value read as a TOML value or else as a string (`controller.z2_star=auto`).
    ///
    /// `origin` (a file name) prefixes every message.
    ///
    /// # Errors
    /// [`SimError::Scenario`] with the line and the dotted key when the file is at fault,
    /// or naming the `--set` override.
    pub fn from_toml_str(
        text: &str,
        origin: &str,
        overrides: &[(String, String)],
    ) -> Result<Self, SimError> {
        let parsed: Self = toml::from_str(text).map_err(|e| {
            controller_error(origin, text).unwrap_or_else(|| located_error(origin, text, &e))
        })?;
        if overrides.is_empty() {
            return Ok(parsed);
        }
        let mut table: toml::Table =
            toml::from_str(text).map_err(|e| located_error(origin, text, &e))?;
        for (key, value) in overrides {
            set_dotted(&mut table, key, parse_value(value)).map_err(|message| {
                SimError::Scenario {
                    origin: origin.into(),
                    line: None,
                    key: Some(key.clone()),
                    message,
                }
            })?;
        }
        let described = overrides
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(" ");
        Self::deserialize(table).map_err(|e| SimError::Scenario {
            origin: format!("{origin} with --set {described}"),
            line: None,
            key: None,
            message: e.message().to_string(),
        })
    }

    /// The TOML text of this scenario, which [`Scenario::from_toml_str`] reads back to an
    /// equal value.
    ///
    /// # Errors
    /// [`SimError::Scenario`] if a value cannot be written as TOML (non-finite numbers).
    pub fn to_toml_string(&self) -> Result<String, SimError> {
        toml::to_string(self).map_err(|e| SimError::Scenario {
            origin: self.name.clone(),
            line: None,
            key: None,
            message: e.to_string(),
        })
    }

    /// The workspace bound in force: `workspace_bound`, else the controller's `c`, else
    /// [`DEFAULT_WORKSPACE_BOUND`].
    pub fn effective_workspace_bound(&self) -> f64 {
        self.workspace_bound.unwrap_or(match &self.controller {
            ControllerSpec::Discontinuous(_) => DEFAULT_WORKSPACE_BOUND,
            ControllerSpec::HierarchicalSmc(p) => p.c,
            ControllerSpec::MultiPassSmc(p) => p.gains.c,
            ControllerSpec::BoundaryLayerSmc(p) => p.gains.c,
            ControllerSpec::Tracking(_) => self.plan.map_or(DEFAULT_WORKSPACE_BOUND, |p| p.c),
        })
    }
}

/// Read a `--set` value: a TOML value if it parses as one, else a plain string.
fn parse_value(text: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(text.to_string()))
}

fn set_dotted(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let mut parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err("the key must be a dotted path like controller.k1".into());
    }
    let last = parts.pop().unwrap_or_default();
    let mut here = table;
    for (depth, p) in parts.iter().enumerate() {
        let entry = here
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        here = entry
            .as_table_mut()
            .ok_or_else(|| format!("`{}` is not a table", parts[..=depth].join(".")))?;
    }
    here.insert(last.to_string(), value);
    Ok(())
}

/// The precise error of a bad `[controller]` table, or `None` when that table is fine.
///
/// Serde buffers an internally tagged enum, so a bad value inside `[controller]` is
/// reported against the whole table. Deserialising the table again as the parameter
/// struct its `kind` names recovers the key, whose line is then found in `text`.
fn controller_error(origin: &str, text: &str) -> Option<SimError> {
    let table: toml::Table = toml::from_str(text).ok()?;
    let mut section = table.get("controller")?.as_table()?.clone();
    let kind = section.remove("kind")?.as_str()?.to_string();
    let standalone = toml::to_string(&section).ok()?;
    let error = {
        use nswrist_control::names;
        match kind.as_str() {
            names::DISCONTINUOUS => {
                toml::from_str::<nswrist_control::DiscontinuousParams>(&standalone).err()
            }
            names::HIERARCHICAL_SMC => {
                toml::from_str::<nswrist_control::SmcParams>(&standalone).err()
            }
            names::MULTI_PASS_SMC => {
                toml::from_str::<nswrist_control::MultiPassParams>(&standalone).err()
            }
            names::BOUNDARY_LAYER_SMC => {
                toml::from_str::<nswrist_control::BoundaryLayerParams>(&standalone).err()
            }
            names::TRACKING => toml::from_str::<nswrist_control::TrackingParams>(&standalone).err(),
            _ => None,
        }
    }?;
    let key = match located_error(origin, &standalone, &error) {
        SimError::Scenario { key: Some(k), .. } => Some(k),
        _ => None,
    };
    // The line of that key inside the `[controller]` table of the original text.
    let mut in_section = false;
    let mut line = None;
    for (i, l) in text.lines().enumerate() {
        let l = l.trim();
        if l.starts_with('[') {
            in_section = l == "[controller]";
        } else if in_section {
            let name = l.split_once('=').map(|(k, _)| k.trim());
            if name.is_some() && name == key.as_deref() {
                line = Some(i + 1);
            }
        }
    }
    Some(SimError::Scenario {
        origin: origin.into(),
        line,
        key: key.map(|k| format!("controller.{k}")),
        message: error.message().trim().to_string(),
    })
}

/// Turn a TOML error into one line with the line number and the dotted key.
fn located_error(origin: &str, text: &str, e: &toml::de::Error) -> SimError {
    let Some(span) = e.span() else {
        return SimError::Scenario {
            origin: origin.into(),
            line: None,
            key: None,
            message: e.message().to_string(),
        };
    };
    let before = &text[..span.start.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let line_text = text.lines().nth(line - 1).unwrap_or_default();
    let table = before
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('[') && !l.starts_with("[["))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    let header = line_text.trim();
    if header.starts_with('[') {
        // The error is about a whole table: name the table.
        let name = header
            .trim_matches(|c| c == '[' || c == ']')
            .trim()
            .to_string();
        return SimError::Scenario {
            origin: origin.into(),
            line: Some(line),
            key: Some(name),
            message: e.message().trim().to_string(),
        };
    }
    let key = line_text
        .split_once('=')
        .map(|(k, _)| k.trim().trim_matches('"').to_string())
        .filter(|k| !k.is_empty() && !k.starts_with('['))
        .map(|k| match &table {
            Some(t) if !line_text.trim_start().starts_with('[') => format!("{t}.{k}"),
            _ => k,
        })
        .or(table);
    SimError::Scenario {
        origin: origin.into(),
        line: Some(line),
        key,
        message: e.message().trim().to_string(),
    }
}

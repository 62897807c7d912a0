//! Scenario files: one TOML document describes a whole run.

use serde::{Deserialize, Serialize};

use nswrist_geometry::{Euler, Geometry};

use crate::SimError;
use crate::devices::{ActuatorSpec, EstimatorKind, SensorSpec};
use crate::disturbance::DisturbanceSpec;
use crate::faults::{EstimatorSpec, FaultSpec};
use crate::source::{ScenarioSource, key_at, key_spans, syntax_error};

/// The largest number of RK4 substeps per sample accepted on the robot plant.
pub const MAX_SUBSTEPS: usize = 64;

/// The largest number of RK4 substeps per sample accepted on the chain plant (enough
/// for a reference integration against which `integrator = "exact"` is checked).
pub const MAX_CHAIN_SUBSTEPS: usize = 256;

/// The largest number of samples in one run accepted (duration / sample_time).
pub const MAX_SAMPLES: f64 = 1e8;

pub use nswrist_control::DEFAULT_WORKSPACE_BOUND;

/// Which plant the loop integrates.
///
/// ```
/// use nswrist_sim::{PlantKind, Record, Scenario, Simulation};
/// let run = |name| {
///     let mut s = Scenario::builtin(name).unwrap();
///     s.duration = 0.01;
///     Simulation::new(&s, Record::Summary).unwrap().run().0
/// };
/// let (robot, chain) = (run("robot-smc"), run("paper-smc"));
/// assert_eq!((robot.plant, chain.plant), (PlantKind::Robot, PlantKind::Chain));
/// // Only the robot plant estimates its pose, from the limb lengths.
/// assert!(robot.metrics.max_estimate_error.unwrap() < 1e-6);
/// assert_eq!(chain.metrics.max_estimate_error, None);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlantKind {
    /// The paper's model (eq. 16 with β̇ = v2 + d); the controller reads the true state.
    #[default]
    Chain,
    /// The real loop: limb-rate actuators, limb-length sensors and sensorless FK.
    Robot,
}

/// How the plant is integrated between two samples (`integrator`).
///
/// ```
/// use nswrist_sim::{Integrator, Record, Scenario, Simulation};
/// let mut s = Scenario::builtin("paper-smc").unwrap();
/// s.duration = 0.2;
/// let run = |s: &Scenario| Simulation::new(s, Record::Summary).unwrap().run().0.final_state.euler;
/// let exact = run(&Scenario { integrator: Some(Integrator::Exact), ..s.clone() });
/// let rk4 = run(&Scenario { integrator: Some(Integrator::Rk4), substeps: 16, ..s });
/// // The closed-form flow and 16 RK4 steps a sample agree to round-off.
/// assert!((0..3).all(|i| (exact[i] - rk4[i]).abs() < 1e-12), "{exact:?} {rk4:?}");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    /// Chain plant only: the held-input flow in closed form (α, β, with the disturbance's
    /// integral) and Gauss–Legendre on γ̇ = sin β·v1, to round-off
    /// ([`nswrist_model::HeldFlow`]). The chain plant's default.
    Exact,
    /// `substeps` classical RK4 steps per sample. The robot plant's default (and only
    /// integrator).
    Rk4,
}

impl Integrator {
    /// The integrator a plant uses when the scenario names none.
    ///
    /// ```
    /// use nswrist_sim::{Integrator, PlantKind, Simulation, Record, Scenario};
    /// assert_eq!(Integrator::default_for(PlantKind::Chain), Integrator::Exact);
    /// assert_eq!(Integrator::default_for(PlantKind::Robot), Integrator::Rk4);
    /// // A run resolves it.
    /// let s = Scenario::builtin("robot-smc").unwrap();
    /// let sim = Simulation::new(&s, Record::Summary).unwrap();
    /// assert_eq!(sim.resolved_scenario().integrator, Some(Integrator::Rk4));
    /// ```
    pub fn default_for(plant: PlantKind) -> Self {
        match plant {
            PlantKind::Chain => Self::Exact,
            PlantKind::Robot => Self::Rk4,
        }
    }
}

/// Sampled-data or continuous-time closed loop (`mode`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// The controller runs at t = k·Ts and its inputs are held in between.
    #[default]
    Sampled,
    /// The controller is evaluated inside the right-hand side, integrated by adaptive
    /// Dormand–Prince 8(5,3) ([`nswrist_model::Dop853`]); the trace is its dense
    /// output on the `sample_time` grid, the metrics come from its steps. Chain plant,
    /// σ-process and tracking laws only.
    Continuous,
}

/// Tolerances of the continuous mode (`[ode]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OdeSpec {
    /// Relative tolerance per step.
    pub rtol: f64,
    /// Absolute tolerance per step, rad.
    pub atol: f64,
}

impl Default for OdeSpec {
    fn default() -> Self {
        Self {
            rtol: 1e-9,
            atol: 1e-12,
        }
    }
}

/// An orientation table (`[initial]`, `[goal]`).
///
/// ```
/// use nswrist_sim::{Pose, Scenario};
/// let mut s = Scenario::builtin("paper-smc").unwrap();
/// assert_eq!(s.goal, Pose { euler: [0.0; 3] });
/// // A goal beyond the workspace |α|, |β| ≤ c = 1 rad is refused, naming its key.
/// s.goal = Pose { euler: [1.2, 0.0, 0.0] };
/// let e = s.validate().unwrap_err();
/// assert_eq!(e.key().as_deref(), Some("goal.euler"), "{e}");
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// Fixed XYZ Euler angles [α, β, γ], rad.
    pub euler: [f64; 3],
}

impl Pose {
    /// As [`Euler`].
    ///
    /// ```
    /// use nswrist_sim::Scenario;
    /// let q = Scenario::builtin("paper-smc").unwrap().initial.to_euler();
    /// assert_eq!((q.alpha, q.beta, q.gamma), (1.0, 0.5, 0.1)); // Section VI's start
    /// ```
    pub fn to_euler(self) -> Euler {
        Euler::from_array(self.euler)
    }
}

/// When the run counts as converged (`[convergence]`).
///
/// ```
/// use nswrist_sim::{ConvergenceSpec, Record, Scenario, Simulation};
/// let mut s = Scenario::builtin("paper-smc").unwrap();
/// // Section VI's start is within 1 rad of home in every angle: a 2 rad band holds from
/// // t = 0, so a run that stops once converged ends after the 50 ms hold.
/// s.convergence = ConvergenceSpec { tolerance: 2.0, hold: 0.05, stop: true, ..Default::default() };
/// let (summary, _) = Simulation::new(&s, Record::Summary).unwrap().run();
/// assert_eq!(summary.stop_reason.as_str(), "converged");
/// assert!((summary.t_end - 0.05).abs() < 1.5e-3, "{}", summary.t_end);
/// assert_eq!(summary.metrics.time_to_converge, Some(0.0));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ConvergenceSpec {
    /// Every |error| of (α, β, γ) below this counts as converged, rad: the band of
    /// `time_to_converge` and of the stop rule alike. The default 0.01 rad is the band the
    /// paper's figures compare on.
    pub tolerance: f64,
    /// For at least this long, s.
    pub hold: f64,
    /// Stop the run once converged (otherwise it runs for `duration`).
    pub stop: bool,
    /// The summary's steady figures ([`SteadyFigures`](crate::SteadyFigures)) are taken
    /// over the last this many seconds of the run; absent: none (sampled mode only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steady_window: Option<f64>,
}

impl Default for ConvergenceSpec {
    fn default() -> Self {
        Self {
            tolerance: 1e-2,
            hold: 1.0,
            stop: false,
            steady_window: None,
        }
    }
}

/// The controller table (`[controller]`, keyed by `kind`): every law of
/// `nswrist-control` by name, with its parameters.
pub use nswrist_control::ControllerSpec;

/// The error of reading `params` (a TOML table without `kind`) as the parameters of
/// `kind`, or `None` when they are fine or the kind is unknown.
fn check_params(kind: &str, params: &str) -> Option<toml::de::Error> {
    let d = match toml::de::Deserializer::parse(params) {
        Ok(d) => d,
        Err(e) => return Some(e),
    };
    ControllerSpec::deserialize_params(kind, d)?.err()
}

/// A whole run: what the file says, after parsing; [`Scenario::validate`] checks it.
///
/// ```
/// use nswrist_sim::{Record, Scenario, Simulation};
/// // The σ-process law (eqs. 19–20, k = 0.5) from the paper's start, for 0.5 s at 1 kHz.
/// let text = r#"
/// name = "sigma"
/// duration = 0.5
/// sample_time = 1e-3
/// [initial]
/// euler = [1.0, 0.5, 0.1]
/// [controller]
/// kind = "discontinuous"
/// k = 0.5
/// poles = [-1.0, -2.0]
/// "#;
/// let scenario = Scenario::from_toml_str(text, "sigma.toml", &[]).unwrap();
/// let (summary, _) = Simulation::new(&scenario, Record::Summary).unwrap().run();
/// // u1 = −k·α held over each sample: α(k·Ts) = (1 − k·Ts)^k·α(0).
/// let alpha = summary.final_state.euler[0];
/// assert!((alpha - (1.0 - 0.5e-3f64).powi(500)).abs() < 1e-12);
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name of the run, used for the default output folder.
    pub name: String,
    /// Length of the run, s.
    pub duration: f64,
    /// Sample period Ts of the controller, s.
    pub sample_time: f64,
    /// RK4 steps of the plant per sample (`integrator = "rk4"` only).
    #[serde(default = "default_substeps")]
    pub substeps: usize,
    /// How the plant is integrated between samples; absent: the plant's default
    /// ([`Integrator::default_for`]). [`Simulation`](crate::Simulation) resolves it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub integrator: Option<Integrator>,
    /// `chain` or `robot`.
    #[serde(default)]
    pub plant: PlantKind,
    /// `sampled` (the default) or `continuous`.
    #[serde(default)]
    pub mode: Mode,
    /// The tolerances of `mode = "continuous"`.
    #[serde(default)]
    pub ode: OdeSpec,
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
    /// Robot plant: scheduled faults (a limb stuck, an encoder frozen).
    #[serde(default)]
    pub fault: FaultSpec,
    /// Robot plant, `sensor.fk = "predictive"`: the filter's parameters. Not written
    /// when no key is given (a resolved predictive run gives them all).
    #[serde(default, skip_serializing_if = "is_empty_table")]
    pub estimator: EstimatorSpec,
}

fn default_substeps() -> usize {
    4
}

/// A built-in scenario: its name, what it shows in one line, and its TOML text.
///
/// ```
/// use nswrist_sim::{BUILTIN, Builtin, Scenario};
/// let paper = Builtin::find("paper-smc").unwrap();
/// assert!(paper.about.starts_with("Section VI"));
/// assert_eq!(Scenario::from_toml_str(paper.toml, paper.name, &[]).unwrap().name, "paper-smc");
/// assert!(Builtin::find("no-such-run").is_none() && BUILTIN.len() > 5);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Builtin {
    /// Its name, as `--scenario` takes it.
    pub name: &'static str,
    /// What it shows, in one line.
    pub about: &'static str,
    /// The scenario file.
    pub toml: &'static str,
}

impl Builtin {
    /// The built-in scenario called `name`.
    ///
    /// ```
    /// use nswrist_sim::Builtin;
    /// // The README's first command runs this one: the paper's Section VI.
    /// let b = Builtin::find("paper-smc").unwrap();
    /// assert!(b.toml.contains("hierarchical-smc"));
    /// assert!(Builtin::find("no-such-run").is_none());
    /// ```
    pub fn find(name: &str) -> Option<&'static Builtin> {
        BUILTIN.iter().find(|b| b.name == name)
    }
}

/// The built-in scenarios.
pub const BUILTIN: &[Builtin] = &[
    Builtin {
        name: "paper-smc",
        about: "Section VI: hierarchical sliding mode from (1, 0.5, 0.1), 0.2 sin t on v2, chain plant",
        toml: include_str!("../scenarios/paper-smc.toml"),
    },
    Builtin {
        name: "paper-discontinuous",
        about: "Section VI: the sigma-process law, k = 0.5, poles (-1, -2), chain plant",
        toml: include_str!("../scenarios/paper-discontinuous.toml"),
    },
    Builtin {
        name: "robot-smc",
        about: "paper-smc on the robot plant: limb actuators, length sensors, magnus FK",
        toml: include_str!("../scenarios/robot-smc.toml"),
    },
    Builtin {
        name: "auto-smc",
        about: "paper-smc with z2_star = \"auto\": the fastest feasible z2*",
        toml: include_str!("../scenarios/auto-smc.toml"),
    },
    Builtin {
        name: "multi-pass-smc",
        about: "multi-pass sliding mode from (0, 0, 0.9), a start no single z2* can reach",
        toml: include_str!("../scenarios/multi-pass-smc.toml"),
    },
    Builtin {
        name: "boundary-layer-smc",
        about: "paper-smc with sign() replaced by a boundary layer (Remark 2): no chattering",
        toml: include_str!("../scenarios/boundary-layer-smc.toml"),
    },
    Builtin {
        name: "plan-track",
        about: "a planned 6 s motion from (1, 0.5, 0.1) to home, tracked under 0.2 sin t: no chattering",
        toml: include_str!("../scenarios/plan-track.toml"),
    },
    Builtin {
        name: "robot-plan-track",
        about: "plan-track on the robot plant: limb actuators, length sensors, magnus FK",
        toml: include_str!("../scenarios/robot-plan-track.toml"),
    },
    Builtin {
        name: "robot-smc-miscalibrated",
        about: "robot-smc on a wrist built with joints a few mm off and 1 mm encoder offsets",
        toml: include_str!("../scenarios/robot-smc-miscalibrated.toml"),
    },
    Builtin {
        name: "paper-implicit-smc",
        about: "paper-smc with the implicit discretization of sign(s): no chattering, O(Ts) accuracy",
        toml: include_str!("../scenarios/paper-implicit-smc.toml"),
    },
    Builtin {
        name: "paper-super-twisting",
        about: "paper-smc with the super-twisting algorithm: a continuous u2, O(Ts^2) in s",
        toml: include_str!("../scenarios/paper-super-twisting.toml"),
    },
];

impl Scenario {
    /// A built-in scenario by name.
    ///
    /// # Errors
    /// [`SimError::UnknownScenario`] listing the names that exist.
    ///
    /// ```
    /// use nswrist_sim::{BUILTIN, ControllerSpec, Scenario, SimError};
    /// // Section VI's sliding-mode gains: c = 1, z2* = 0.2, k1 = 20, k2 = 2, k3 = k4 = 1.
    /// let s = Scenario::builtin("paper-smc").unwrap();
    /// assert_eq!((s.initial.euler, s.sample_time), ([1.0, 0.5, 0.1], 1e-3));
    /// assert!(matches!(s.controller, ControllerSpec::HierarchicalSmc(_)));
    /// assert!(BUILTIN.iter().all(|b| Scenario::builtin(b.name).is_ok()));
    /// let Err(SimError::UnknownScenario { known, .. }) = Scenario::builtin("paper") else {
    ///     panic!("a name that is not built in")
    /// };
    /// assert!(known.contains("paper-smc"));
    /// ```
    pub fn builtin(name: &str) -> Result<Self, SimError> {
        let &Builtin { toml: text, .. } =
            BUILTIN
                .iter()
                .find(|b| b.name == name)
                .ok_or_else(|| SimError::UnknownScenario {
                    name: name.into(),
                    known: BUILTIN
                        .iter()
                        .map(|b| b.name)
                        .collect::<Vec<_>>()
                        .join(", "),
                })?;
        Self::from_toml_str(text, name, &[])
    }

    /// A scenario by file path or built-in name (the CLI's `--scenario`), with `overrides`
    /// applied as in [`Scenario::parse`]. Anything at the path wins over a built-in name,
    /// and must be a regular scenario file ([`crate::input`]).
    ///
    /// # Errors
    /// [`SimError::Input`] (not a regular file, too large, not UTF-8, unreadable),
    /// [`SimError::ScenarioFileMissing`] (a path ending in `.toml` or holding a `/`),
    /// [`SimError::UnknownScenario`], or an error of [`Scenario::parse`].
    ///
    /// ```
    /// use nswrist_sim::{Scenario, SimError};
    /// // No file of that name here: a built-in name, with a `--set` on top.
    /// let set = [("controller.k1".to_string(), "10".to_string())];
    /// let (s, source) = Scenario::load("paper-smc", &set).unwrap();
    /// assert_eq!(s.duration, 20.0);
    /// assert_eq!(source.override_of("controller.k1"), Some(&set[0]));
    /// let missing = Scenario::load("no/such/run.toml", &[]);
    /// assert!(matches!(missing, Err(SimError::ScenarioFileMissing { .. })));
    /// ```
    pub fn load(
        spec: &str,
        overrides: &[(String, String)],
    ) -> Result<(Self, ScenarioSource), SimError> {
        let path = std::path::Path::new(spec);
        // `symlink_metadata` does not open the path, so it cannot block on a FIFO; a
        // dangling link is read (and reported) as the file it names.
        if path.symlink_metadata().is_ok() {
            let text = crate::input::read_text(path, crate::input::InputKind::Scenario)?;
            return Self::parse(&text, &path.display().to_string(), overrides);
        }
        if let Some(&Builtin { toml: text, .. }) = BUILTIN.iter().find(|b| b.name == spec) {
            return Self::parse(text, spec, overrides);
        }
        if spec.ends_with(".toml") || spec.contains('/') {
            return Err(SimError::ScenarioFileMissing { path: spec.into() });
        }
        // Not a built-in either: `builtin` names the ones that exist.
        Self::builtin(spec).map(|s| (s, ScenarioSource::default()))
    }

    /// Parse a scenario from TOML text, then apply `overrides` (see [`Scenario::parse`]).
    ///
    /// # Errors
    /// As [`Scenario::parse`].
    ///
    /// ```
    /// use nswrist_sim::{Scenario, SimError};
    /// let text = "name = \"x\"\nduration = 1.0\nsample_time = 1e-3\n\
    ///             [initial]\neuler = [1.0, 0.5, 0.1]\n\
    ///             [controller]\nkind = \"sigma-process\"\n";
    /// // An unknown law is refused at its key and line.
    /// let Err(SimError::Scenario { line, key, .. }) = Scenario::from_toml_str(text, "x.toml", &[])
    /// else {
    ///     panic!("`sigma-process` is not a controller kind")
    /// };
    /// assert_eq!((line, key.as_deref()), (Some(7), Some("controller.kind")));
    /// // The law of eqs. 19–20 is `discontinuous`.
    /// let law = "discontinuous\"\nk = 0.5\npoles = [-1.0, -2.0]";
    /// let text = text.replace("sigma-process\"", law);
    /// assert_eq!(Scenario::from_toml_str(&text, "x.toml", &[]).unwrap().duration, 1.0);
    /// ```
    pub fn from_toml_str(
        text: &str,
        origin: &str,
        overrides: &[(String, String)],
    ) -> Result<Self, SimError> {
        Self::parse(text, origin, overrides).map(|(s, _)| s)
    }

    /// Parse a scenario from TOML text read from `origin` (a file name or a built-in
    /// scenario name), then apply `overrides` (`key.path`, `value`), each value read as a
    /// TOML value or else as a string (`controller.z2_star=auto`).
    ///
    /// Setting `controller.kind` or `disturbance.kind` to another kind replaces that
    /// table by the new kind's defaults; the other overrides then apply on top.
    ///
    /// The returned [`ScenarioSource`] places any later error (from
    /// [`Simulation::new`](crate::Simulation::new)) at its line or override.
    ///
    /// # Errors
    /// [`SimError::Scenario`] with the line and the dotted key when the file is at fault,
    /// or naming the `--set` override.
    ///
    /// ```
    /// use nswrist_sim::{BUILTIN, Scenario, one_line};
    /// let text = BUILTIN[0].toml; // paper-smc
    /// let set = [("controller.k1".to_string(), "-20".to_string())];
    /// let (scenario, source) = Scenario::parse(text, "paper-smc", &set).unwrap();
    /// assert_eq!(source.line_of("controller.k2"), Some(20));
    /// // A negative gain parses, and the check after it is placed at the `--set`.
    /// let e = source.locate(scenario.validate().unwrap_err());
    /// assert_eq!(e.key().as_deref(), Some("controller.k1"));
    /// assert!(one_line(&e).starts_with("--set controller.k1=-20: "), "{}", one_line(&e));
    /// ```
    pub fn parse(
        text: &str,
        origin: &str,
        overrides: &[(String, String)],
    ) -> Result<(Self, ScenarioSource), SimError> {
        crate::bounds::check_toml_bounds(text, origin)?;
        for (key, value) in overrides {
            let refuse = |message: String| SimError::Scenario {
                origin: crate::source::set_origin(key, value),
                line: None,
                key: Some(key.clone()),
                message,
            };
            crate::bounds::check_key_parts(key).map_err(refuse)?;
            crate::bounds::check_toml_bounds(&format!("v = {value}"), "")
                .map_err(|e| refuse(bounds_message(&e)))?;
        }
        let source = ScenarioSource::new(origin, text, overrides)?;
        let scenario = if overrides.is_empty() {
            deserialize_located(text, &source)?
        } else {
            let mut table: toml::Table =
                toml::from_str(text).map_err(|e| syntax_error(origin, text, &e))?;
            // Kinds first, so that the other overrides apply to the new kind's table.
            let (kinds, rest): (Vec<_>, Vec<_>) = overrides
                .iter()
                .partition(|(k, _)| KIND_KEYS.contains(&k.as_str()));
            for (key, value) in kinds.into_iter().chain(rest) {
                apply_override(&mut table, key, value).map_err(|message| SimError::Scenario {
                    origin: crate::source::set_origin(key, value),
                    line: None,
                    key: Some(key.clone()),
                    message,
                })?;
            }
            let merged = toml::to_string(&table).map_err(|e| SimError::Scenario {
                origin: origin.into(),
                line: None,
                key: None,
                message: e.to_string(),
            })?;
            deserialize_located(&merged, &source)?
        };
        scenario.check_name().map_err(|e| source.locate(e))?;
        Ok((scenario, source))
    }

    /// Refuse a name that is not a safe folder name: it becomes `out/<name>/`.
    fn check_name(&self) -> Result<(), SimError> {
        let n = &self.name;
        let ok = !n.is_empty()
            && n.len() <= MAX_NAME_LEN
            && !n.starts_with('.')
            && n.bytes()
                .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'.' | b'_' | b'-'));
        if ok {
            Ok(())
        } else {
            let shown: String = n.chars().take(MAX_NAME_LEN + 1).collect();
            Err(SimError::InvalidSetting {
                parameter: "name".into(),
                value: format!("{shown:?}"),
                reason: format!(
                    "a name is 1 to {MAX_NAME_LEN} characters of A-Z a-z 0-9 . _ - and does not start with a dot"
                ),
            })
        }
    }

    /// The TOML text of this scenario, which [`Scenario::from_toml_str`] reads back to an
    /// equal value.
    ///
    /// # Errors
    /// [`SimError::Scenario`] if a value cannot be written as TOML (non-finite numbers).
    ///
    /// ```
    /// use nswrist_sim::Scenario;
    /// let s = Scenario::builtin("robot-smc").unwrap();
    /// let text = s.to_toml_string().unwrap();
    /// assert_eq!(Scenario::from_toml_str(&text, "robot-smc", &[]).unwrap(), s);
    /// ```
    pub fn to_toml_string(&self) -> Result<String, SimError> {
        toml::to_string(self).map_err(|e| SimError::Scenario {
            origin: self.name.clone(),
            line: None,
            key: None,
            message: e.to_string(),
        })
    }

    /// Refuse a key that this run does not read, unless it holds its default (a resolved
    /// scenario writes every key): on the chain plant `[true_geometry]`, `[sensor]`,
    /// `[actuator]` and `[fault]` (robot plant only); `[estimator]` unless
    /// `sensor.fk = "predictive"`; `[ode]` outside `mode = "continuous"`;
    /// `integrator` in continuous mode; `substeps` unless `integrator = "rk4"` runs.
    ///
    /// # Errors
    /// [`SimError::InvalidSetting`] naming the first key that differs from its default and
    /// why it is not read.
    ///
    /// ```
    /// use nswrist_sim::Scenario;
    /// // Sensor noise on the chain plant, whose controller reads the true state.
    /// let set = [("sensor.noise_std".to_string(), "1e-5".to_string())];
    /// let s = Scenario::load("paper-smc", &set).unwrap().0;
    /// let e = s.check_unused_keys().unwrap_err();
    /// assert_eq!(e.key().as_deref(), Some("sensor.noise_std"));
    /// // On the robot plant it is read.
    /// assert!(Scenario::load("robot-smc", &set).unwrap().0.check_unused_keys().is_ok());
    /// ```
    pub fn check_unused_keys(&self) -> Result<(), SimError> {
        let refuse = |parameter: String, value: String, reason: String| {
            Err(SimError::InvalidSetting {
                parameter,
                value,
                reason,
            })
        };
        if self.plant == PlantKind::Chain {
            if self.true_geometry.is_some() {
                return refuse(
                    "true_geometry".into(),
                    "[true_geometry]".into(),
                    "the wrist as built is read only by plant = \"robot\"; on the chain plant the controller reads the true state".into(),
                );
            }
            for (section, differs) in [
                (
                    "sensor",
                    first_difference(&self.sensor, &SensorSpec::default()),
                ),
                (
                    "actuator",
                    first_difference(&self.actuator, &ActuatorSpec::default()),
                ),
                (
                    "fault",
                    first_difference(&self.fault, &FaultSpec::default()),
                ),
            ] {
                if let Some((key, value)) = differs {
                    return refuse(
                        format!("{section}.{key}"),
                        value,
                        format!(
                            "[{section}] is read only by plant = \"robot\"; this run is on the chain plant"
                        ),
                    );
                }
            }
        }
        if self.sensor.fk != EstimatorKind::Predictive {
            // A key that repeats the filter's default changes nothing, and resolved
            // scenarios written before the table's fields were optional list six of them.
            let defaults = nswrist_control::PredictiveParams::default();
            let given = EstimatorSpec::from(self.estimator.over(&defaults));
            if let Some((key, value)) = first_difference(&given, &EstimatorSpec::from(defaults)) {
                return refuse(
                    format!("estimator.{key}"),
                    value,
                    "[estimator] is read only by sensor.fk = \"predictive\" on plant = \"robot\""
                        .into(),
                );
            }
        }
        if self.mode == Mode::Sampled {
            if let Some((key, value)) = first_difference(&self.ode, &OdeSpec::default()) {
                return refuse(
                    format!("ode.{key}"),
                    value,
                    "the [ode] tolerances are read only by mode = \"continuous\"; this run is sampled".into(),
                );
            }
        }
        let default_integrator = Integrator::default_for(self.plant);
        let integrator = self.integrator.unwrap_or(default_integrator);
        if self.mode == Mode::Continuous && integrator != default_integrator {
            return refuse(
                "integrator".into(),
                format!("{integrator:?}").to_lowercase(),
                "the continuous mode integrates by its adaptive ODE solver ([ode]), not by `integrator`".into(),
            );
        }
        let rk4 = self.mode == Mode::Sampled && integrator == Integrator::Rk4;
        if !rk4 && self.substeps != default_substeps() {
            return refuse(
                "substeps".into(),
                self.substeps.to_string(),
                "substeps are read only by integrator = \"rk4\" in mode = \"sampled\"".into(),
            );
        }
        Ok(())
    }

    /// The workspace bound in force: `workspace_bound`, else the controller's `c`, else
    /// [`DEFAULT_WORKSPACE_BOUND`].
    ///
    /// ```
    /// use nswrist_sim::Scenario;
    /// let mut s = Scenario::builtin("paper-smc").unwrap();
    /// assert_eq!(s.effective_workspace_bound(), 1.0); // the Theorem's c
    /// s.workspace_bound = Some(1.2);
    /// assert_eq!(s.effective_workspace_bound(), 1.2);
    /// ```
    pub fn effective_workspace_bound(&self) -> f64 {
        self.workspace_bound
            .or(self.controller.workspace_bound())
            .or(self.tracked_plan().map(|p| p.c))
            .unwrap_or(DEFAULT_WORKSPACE_BOUND)
    }

    /// The `[plan]` that a `tracking` controller follows (`None` for the other laws).
    pub(crate) fn tracked_plan(&self) -> Option<nswrist_plan::PlanSpec> {
        match self.controller {
            ControllerSpec::Tracking(_) => self.plan,
            _ => None,
        }
    }
}

/// The first key (in the table's order) where `value` differs from `default`, with its
/// value as TOML.
/// True for an `[estimator]` table that gives no key.
fn is_empty_table(table: &EstimatorSpec) -> bool {
    *table == EstimatorSpec::default()
}

fn first_difference<T: Serialize>(value: &T, default: &T) -> Option<(String, String)> {
    let (Ok(a), Ok(b)) = (toml::Table::try_from(value), toml::Table::try_from(default)) else {
        return None;
    };
    a.iter()
        .find(|(k, v)| b.get(*k) != Some(*v))
        .map(|(k, v)| (k.clone(), v.to_string()))
}

/// The keys whose override switches a table to another kind's defaults.
const KIND_KEYS: [&str; 2] = ["controller.kind", "disturbance.kind"];

/// The longest scenario name accepted.
pub const MAX_NAME_LEN: usize = 64;

/// The message of a bounds error without its place (the caller gives the `--set`).
fn bounds_message(e: &SimError) -> String {
    match e {
        SimError::Scenario { message, .. } => message.clone(),
        other => other.to_string(),
    }
}

/// Read a `--set` value: a TOML value if it parses as one, else a plain string.
fn parse_value(text: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(text.to_string()))
}

/// Apply one `--set key=value` to the document.
fn apply_override(table: &mut toml::Table, key: &str, value: &str) -> Result<(), String> {
    let value = parse_value(value);
    if KIND_KEYS.contains(&key) {
        let (section, _) = key.split_once('.').unwrap_or((key, ""));
        let kind = value
            .as_str()
            .ok_or_else(|| "a kind is a name, e.g. \"sine\"".to_string())?;
        let current = table
            .get(section)
            .and_then(|t| t.get("kind"))
            .and_then(toml::Value::as_str);
        if current != Some(kind) {
            table.insert(
                section.into(),
                toml::Value::Table(default_table(section, kind)?),
            );
        }
        return Ok(());
    }
    set_dotted(table, key, value)
}

/// The table of `kind`'s defaults for the `section` (`controller` or `disturbance`).
fn default_table(section: &str, kind: &str) -> Result<toml::Table, String> {
    let value = match section {
        "controller" => ControllerSpec::default_for(kind).map(toml::Table::try_from),
        _ => DisturbanceSpec::default_for(kind).map(toml::Table::try_from),
    };
    let known = match section {
        "controller" => ControllerSpec::KINDS.join(", "),
        _ => DisturbanceSpec::KINDS.join(", "),
    };
    value
        .ok_or_else(|| format!("unknown {section} kind `{kind}`; known: {known}"))?
        .map_err(|e| e.to_string())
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

/// Deserialise `text` (the file, or the file with the overrides merged in) and place any
/// error at the key it is about: its line in the file, or its `--set`.
fn deserialize_located(text: &str, source: &ScenarioSource) -> Result<Scenario, SimError> {
    let error = match toml::from_str::<Scenario>(text) {
        // Serde ignores extra keys beside a unit variant (`kind = "none"`): refuse them.
        Ok(s) => match tagged_table_error(text, "disturbance") {
            None => return Ok(s),
            Some((k, message)) => {
                return Err(located(source, Some(format!("disturbance.{k}")), message));
            }
        },
        Err(e) => e,
    };
    let spans = key_spans(text).unwrap_or_default();
    let mut key = error
        .span()
        .and_then(|s| key_at(text, &spans, s.start))
        .map(str::to_string);
    let mut message = error.message().trim().to_string();
    let section = key
        .as_deref()
        .map(|k| k.split('.').next().unwrap_or(k).to_string());
    // Serde buffers the internally tagged `[controller]` and `[disturbance]` tables, so
    // their errors point at the whole table: read the table again as the fields of its
    // kind to find the key.
    let inner = match section.as_deref() {
        Some(s @ ("controller" | "disturbance")) => tagged_table_error(text, s),
        _ => None,
    };
    if let Some((inner_key, inner_message)) = inner {
        key = section.map(|s| format!("{s}.{inner_key}"));
        message = inner_message;
    } else if let Some(field) = named_field(&message) {
        // A missing field is reported at its table (name the field in it); an unknown
        // one at itself (keep the path to it).
        let is_table = |k: &str| spans.iter().any(|s| s.key == k && s.table);
        let names_field = |k: &str| k == field || k.ends_with(&format!(".{field}"));
        key = Some(match key {
            Some(k) if names_field(&k) => k,
            Some(t) if is_table(&t) => format!("{t}.{field}"),
            _ => field,
        });
    }
    Err(located(source, key, message))
}

/// A scenario error at the place of `key`: its `--set`, or its line in the file.
fn located(source: &ScenarioSource, key: Option<String>, message: String) -> SimError {
    let (origin, line) = match key.as_deref().and_then(|k| source.override_at(k)) {
        Some((k, v)) => (crate::source::set_origin(k, v), None),
        None => (
            source.origin().to_string(),
            key.as_deref().and_then(|k| source.line_of(k)),
        ),
    };
    SimError::Scenario {
        origin,
        line,
        key,
        message,
    }
}

/// The key and message of the error inside a bad `[controller]` or `[disturbance]`
/// table, if its kind is known and its fields are at fault.
fn tagged_table_error(text: &str, section: &str) -> Option<(String, String)> {
    let table: toml::Table = toml::from_str(text).ok()?;
    let mut fields = table.get(section)?.as_table()?.clone();
    let kind = fields.remove("kind")?.as_str()?.to_string();
    let standalone = toml::to_string(&fields).ok()?;
    let error = match section {
        "controller" => check_params(&kind, &standalone),
        _ => disturbance_fields_error(&kind, &standalone),
    }?;
    let spans = key_spans(&standalone).ok()?;
    let key = error
        .span()
        .and_then(|s| key_at(&standalone, &spans, s.start))
        .map(str::to_string)
        .or_else(|| named_field(error.message()))?;
    Some((key, error.message().trim().to_string()))
}

/// The error of reading `fields` as those of the disturbance `kind`: the variants of
/// [`DisturbanceSpec`] as plain structs, which serde can locate.
fn disturbance_fields_error(kind: &str, fields: &str) -> Option<toml::de::Error> {
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Nothing {}
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Sine {
        amplitude: f64,
        frequency: f64,
        #[serde(default)]
        phase: f64,
    }
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Constant {
        value: f64,
    }
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Random {
        amplitude: f64,
        bandwidth: f64,
        seed: u64,
    }
    match kind {
        "none" => toml::from_str::<Nothing>(fields).err(),
        "sine" => toml::from_str::<Sine>(fields).err(),
        "constant" => toml::from_str::<Constant>(fields).err(),
        "random" => toml::from_str::<Random>(fields).err(),
        _ => None,
    }
}

/// The field named by serde's "unknown field `x`" or "missing field `x`" message.
fn named_field(message: &str) -> Option<String> {
    let rest = message
        .strip_prefix("unknown field `")
        .or_else(|| message.strip_prefix("missing field `"))?;
    Some(rest[..rest.find('`')?].to_string())
}

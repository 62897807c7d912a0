//! Sampled-data closed-loop simulation of the nS-2SPU wrist: plants, disturbances,
//! sensors, actuators, scenarios, traces and metrics.
//!
//! Equation, Theorem and Remark numbers refer to *Motion Control of an Underactuated
//! Parallel Robot with First Order Nonholonomic Constraint*, the paper nswrist implements
//! (with the project's errata applied).
//!
//! A [`Scenario`] (one TOML document) says what to run; a [`Simulation`] runs it.
//! At each sample t = k·Ts the controller reads its estimate and sets (u1, u2); the Euler
//! rates v = (v1, v2) = (u1, u2 / cos β̂) of eq. 17 at that estimate (chain plant), or the
//! limb rates commanded from them (robot plant), are held until the next sample
//! (zero-order hold on v, not on u: u2 = cos β · v2 drifts with β inside a sample); the
//! plant is integrated in between: on the chain plant by default exactly (`integrator =
//! "exact"`: α, β in closed form with the disturbance's integral, γ by Gauss–Legendre to
//! round-off, [`nswrist_model::HeldFlow`]), else (and always on the robot plant) by
//! fixed-step classical RK4, `substeps` steps per sample.
//!
//! With `mode = "continuous"` (chain plant, σ-process and tracking laws) the controller is evaluated
//! inside the right-hand side instead, the loop is integrated by adaptive
//! Dormand–Prince 8(5,3) ([`nswrist_model::Dop853`]) and each sample reads its dense
//! output; the metrics come from the accepted steps, not the samples, so a run without a
//! trace visits no sample; [`RunSummary::ode`] counts the work.
//!
//! The loop is a chain of blocks in the order of the block diagram:
//! truth → [`Sensor`] (IK, encoder offsets, noise, quantisation) →
//! `nswrist_control::RobotCycle::step` (estimator: the incremental FK → controller →
//! [`RateCommand`] → [`Actuators`]: stroke, speed) → plant ([`ChainPlant`] or
//! [`RobotPlant`]). On the chain plant the controller reads the truth and drives v
//! directly.
//!
//! Two plants:
//! - `chain`: the paper's model, α̇ = v1, β̇ = v2 + d(t), γ̇ = sin β · v1 (eq. 16 with the
//!   disturbance of Section VI); the controller reads the true state.
//! - `robot`: the real loop. The controller's inputs become limb-rate commands at the
//!   *estimated* pose: either the tangent ḋ = D⁻¹N·ω with ω = E·G·v (eqs. 10–15), or
//!   (the default) its secant over one sample, see [`RateCommand`]; limited by the
//!   actuators' speed and stroke; the platform turns by the ω that solves N ω = D λ̇ at
//!   the *true* pose, plus the disturbance; the sensors return the limb lengths only
//!   (optionally noisy and quantised), and the incremental FK (eqs. 6–7) turns them into
//!   the estimate the controller reads.
//!
//! The controller is any law of `nswrist-control`, including `tracking` of a
//! `nswrist-plan` reference given by the scenario's `[plan]` table. On the robot plant a
//! scenario may give a `[true_geometry]`: the wrist as built, which moves the platform and
//! feeds the sensors, while the estimator and the controller only know `[geometry]`.
//!
//! # Invariants
//! - Deterministic: the same scenario gives the same bytes; every random stream is seeded
//!   from the scenario.
//! - A step allocates nothing (a test counts); rows stream to the caller
//!   ([`Simulation::run_with`], [`TraceWriter`]), so memory does not depend on the
//!   duration.
//! - A failure during a run is not an error but a [`StopReason`]; errors ([`SimError`])
//!   are for scenarios refused before the run, and each names its key
//!   ([`SimError::key`]), placed at its file line or `--set` by [`ScenarioSource`].
//! - Every table is validated whatever the plant; a scenario `name` is a safe folder name.
//!
//! # Design decision
//! The robot plant's state is the rotation matrix, integrated as Ṙ = \[ω\]×R: the RK4
//! stages then need no trigonometry and no Euler chart, and the Euler angles are computed
//! only once per sample, where the controller needs them.
//!
//! # Contents
//! - [`Scenario`], [`BUILTIN`]: the file format and the built-in runs;
//!   [`geometry_from_toml_str`], [`geometry_to_toml_string`]: geometry files.
//! - [`Scenario::validate`] → [`ValidScenario`]: every key checked once, the blocks
//!   built; [`Simulation`] ([`Record`], [`Step`], [`StopReason`], [`RunSummary`]): the
//!   loop, which only assembles a valid scenario and runs it.
//! - [`ChainPlant`], [`RobotPlant`]: the plants; [`Disturbance`], [`Sensor`]: the rest of
//!   the loop, and on the robot `nswrist_control::RobotCycle` (estimator, controller,
//!   [`RateCommand`], [`Actuators`]), the robot-side cycle the C ABI runs too.
//! - [`Metrics`], [`Trace`], [`TraceWriter`]: what a run leaves.
//! - [`KEYS`]: every scenario key with its unit, default and range.
//! - [`bounds`]: the nesting and array bounds of a TOML text, checked before parsing.
//! - [`input`]: bounded reads of input files (regular files only, a size limit per kind);
//!   [`columns`]: numeric CSV records read by column name, bounded, placed at `file:line`.
//!
//! # A first run
//! The paper's sliding-mode run (Section VI), shortened to 12 s, and what its summary says:
//!
//! ```
//! use nswrist_sim::{Record, Scenario, Simulation, StopReason};
//! let mut s = Scenario::builtin("paper-smc").unwrap();
//! s.duration = 12.0;
//! let (summary, trace) = Simulation::new(&s, Record::Trace).unwrap().run();
//! assert_eq!(summary.stop_reason, StopReason::DurationReached);
//! assert_eq!(trace.rows.len(), 12_001); // t = 0, 1 ms, …, 12 s
//! // The Theorem's four stages, in order, and |α|, |β| within c = 1 throughout.
//! let stages: Vec<u8> = summary.metrics.stages.iter().map(|e| e.stage).collect();
//! assert_eq!(stages, [1, 2, 3, 4]);
//! assert!(summary.metrics.max_abs_alpha <= 1.0 && summary.metrics.max_abs_beta <= 1.0);
//! assert!(summary.metrics.time_to_converge.is_some_and(|t| t < 12.0));
//! ```
#![deny(missing_docs)]

mod blocks;
pub mod bounds;
mod build;
pub mod columns;
mod continuous;
mod devices;
mod disturbance;
mod error;
mod faults;
mod geometry_file;
pub mod input;
mod keys;
mod metrics;
mod plant;
mod run;
mod scenario;
mod source;
mod summary;
mod trace;
mod valid;

pub use build::{RunLaw, build_controller};
// A test's counter (a continuous tracking run plans once), not API.
#[doc(hidden)]
pub use build::plans_made_on_this_thread;
pub use devices::{ActuatorSpec, EstimatorKind, Sensor, SensorSpec};
pub use disturbance::{Disturbance, DisturbanceSpec, RANDOM_COMPONENTS};
pub use error::{SimError, one_line};
pub use faults::{
    EstimatorSpec, FaultSpec, LENGTH_STD_FLOOR, MAX_BURST, estimator_params, resolve_estimator,
};
pub use geometry_file::{geometry_from_toml_str, geometry_to_toml_string};
pub use keys::{KEYS, KeyDoc};
pub use metrics::{EstimationMetrics, Metrics, StageEntry, SteadyFigures};
pub use nswrist_control::{Actuators, RateCommand, Saturation};
pub use plant::{ChainPlant, RobotPlant};
// The exact hold's speed machinery (its trigonometric recurrences and their resync),
// public for the tests that pin its bits, not API.
#[doc(hidden)]
pub use plant::{ExactHold, TRIG_RESYNC};
pub use run::{Record, Simulation};
pub use scenario::{
    BUILTIN, Builtin, ControllerSpec, ConvergenceSpec, DEFAULT_WORKSPACE_BOUND, Integrator,
    MAX_CHAIN_SUBSTEPS, MAX_NAME_LEN, MAX_SAMPLES, MAX_SUBSTEPS, PlantKind, Pose, Scenario,
};
pub use source::ScenarioSource;
pub use summary::{FinalState, OdeSummary, RunSummary, Step, StopReason, WORKSPACE_TOLERANCE};
pub use trace::{Trace, TraceColumns, TraceRow, TraceWriter};
pub use valid::ValidScenario;

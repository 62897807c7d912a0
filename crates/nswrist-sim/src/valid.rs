//! A scenario that passed every check: [`Scenario::validate`] checks every key once and
//! builds the run's blocks, so a [`ValidScenario`] cannot be invalid and
//! [`Simulation::from_valid`](crate::Simulation::from_valid) only assembles it.

use nswrist_control::{Controller, PoseEstimator, Predictive, RobotCycle};
use nswrist_geometry::{Euler, Sig, WorkspaceBound};
use nswrist_kinematics::{Estimator, EstimatorOptions, limb_lengths};

use crate::SimError;
use crate::blocks::{Blocks, ChainLoop, Rk4Hold, RobotLoop};
use crate::build::build_controller;
use crate::continuous::{Continuous, Limits};
use crate::devices::Sensor;
use crate::devices::{ActuatorSpec, EstimatorKind};
use crate::disturbance::Disturbance;
use crate::faults::PlantFaults;
use crate::plant::{ChainPlant, ExactHold, RobotPlant, SampledDisturbance};
use crate::scenario::{
    ControllerSpec, Integrator, MAX_CHAIN_SUBSTEPS, MAX_SAMPLES, MAX_SUBSTEPS, Mode, PlantKind,
    Scenario,
};
use crate::trace::TraceColumns;

/// A validated scenario with its blocks built (controller started, plan made, flow
/// tabulated), ready to run any number of times ([`Simulation::from_valid`] on a clone).
///
/// [`Simulation::from_valid`]: crate::Simulation::from_valid
///
/// ```
/// use nswrist_sim::{Record, Scenario, Simulation};
/// let valid = Scenario::builtin("paper-smc").unwrap().validate().unwrap();
/// assert_eq!(valid.samples(), 20_000);
/// let (summary, _) = Simulation::from_valid(valid, Record::Summary).run();
/// assert_eq!(summary.stop_reason.as_str(), "duration-reached");
/// ```
#[derive(Clone, Debug)]
pub struct ValidScenario {
    /// The scenario as it runs: geometry and integrator filled in.
    pub(crate) scenario: Scenario,
    pub(crate) samples: usize,
    pub(crate) bound: f64,
    pub(crate) goal: Euler,
    pub(crate) disturbance: Disturbance,
    pub(crate) rk4: Rk4Hold,
    pub(crate) blocks: Blocks,
    pub(crate) columns: TraceColumns,
}

impl ValidScenario {
    /// The scenario as it runs: geometry and integrator filled in, everything explicit.
    ///
    /// ```
    /// use nswrist_sim::{Integrator, Scenario};
    /// let s = Scenario::builtin("paper-smc").unwrap();
    /// assert_eq!(s.integrator, None);
    /// // The chain plant's default is the exact held-input flow.
    /// let valid = s.validate().unwrap();
    /// assert_eq!(valid.scenario().integrator, Some(Integrator::Exact));
    /// ```
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The number of samples after t = 0 that a run to `duration` takes.
    ///
    /// ```
    /// use nswrist_sim::{Record, Scenario, Simulation};
    /// let mut s = Scenario::builtin("paper-smc").unwrap();
    /// s.duration = 0.25; // at Ts = 1 ms
    /// let valid = s.validate().unwrap();
    /// assert_eq!(valid.samples(), 250);
    /// let (summary, _) = Simulation::from_valid(valid, Record::Summary).run();
    /// assert_eq!(summary.samples, 251); // and t = 0 itself
    /// ```
    pub fn samples(&self) -> usize {
        self.samples
    }
}

fn positive(parameter: &str, v: f64) -> Result<(), SimError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidParameter {
            parameter: parameter.into(),
            value: v,
            reason: "must be finite and positive",
        })
    }
}

/// The key whose value sets the workspace bound: `workspace_bound` when given, else the
/// controller's (or the plan's) `c`.
fn bound_key(s: &Scenario) -> &'static str {
    if s.workspace_bound.is_some() {
        "workspace_bound"
    } else if s.controller.workspace_bound().is_some() {
        "controller.c"
    } else if s.tracked_plan().is_some() {
        "plan.c"
    } else {
        "workspace_bound"
    }
}

/// Why `mode = "continuous"` refuses a controller, or `None` if it may take it (a law
/// without a continuous-time form is refused after it is built, in general terms).
fn continuous_refusal(spec: &ControllerSpec) -> Option<&'static str> {
    match spec {
        ControllerSpec::HierarchicalSmc(_) | ControllerSpec::MultiPassSmc(_) => Some(
            "the law switches by sign(): an adaptive step collapses at the discontinuity; use mode = \"sampled\"",
        ),
        ControllerSpec::BoundaryLayerSmc(_)
        | ControllerSpec::ImplicitSmc(_)
        | ControllerSpec::SuperTwistingSmc(_) => Some(
            "its stages change once a sample by a sampled test, which has no continuous-time form yet; use mode = \"sampled\"",
        ),
        _ => None,
    }
}

impl Scenario {
    /// Check every key of the scenario, once, and build the run's blocks: the controller
    /// (started at `[initial]`, a tracking plan made), the plant, and on the robot its
    /// sensors and [`RobotCycle`]. Refuses before the run a start or goal outside the
    /// workspace, an infeasible controller and any bad parameter. Every table is
    /// validated, whatever the plant: a chain run refuses a bad `[sensor]` too.
    ///
    /// # Errors
    /// [`SimError`] naming the key at fault ([`SimError::key`]).
    ///
    /// ```
    /// use nswrist_sim::Scenario;
    /// let mut s = Scenario::builtin("paper-smc").unwrap();
    /// assert!(s.validate().is_ok());
    /// s.sample_time = -1e-3;
    /// assert_eq!(s.validate().unwrap_err().key().as_deref(), Some("sample_time"));
    /// // A chain run still checks the robot's tables.
    /// let set = [("sensor.noise_std".to_string(), "-1".to_string())];
    /// let e = Scenario::load("paper-smc", &set).unwrap().0.validate().unwrap_err();
    /// assert_eq!(e.key().as_deref(), Some("sensor.noise_std"), "{e}");
    /// ```
    pub fn validate(&self) -> Result<ValidScenario, SimError> {
        let s = self;
        positive("duration", s.duration)?;
        positive("sample_time", s.sample_time)?;
        let (max_substeps, substeps_reason) = match s.plant {
            PlantKind::Chain => (
                MAX_CHAIN_SUBSTEPS,
                "must be between 1 and 256 (chain plant)",
            ),
            PlantKind::Robot => (MAX_SUBSTEPS, "must be between 1 and 64 (robot plant)"),
        };
        if !(1..=max_substeps).contains(&s.substeps) {
            return Err(SimError::InvalidParameter {
                parameter: "substeps".into(),
                value: s.substeps as f64,
                reason: substeps_reason,
            });
        }
        let continuous = s.mode == Mode::Continuous;
        if continuous {
            if s.plant == PlantKind::Robot {
                return Err(SimError::InvalidSetting {
                    parameter: "mode".into(),
                    value: "continuous".into(),
                    reason: "continuous mode runs the chain plant only (the robot loop is sampled by nature: sensors, FK, actuators)".into(),
                });
            }
            if let Some(reason) = continuous_refusal(&s.controller) {
                return Err(SimError::InvalidSetting {
                    parameter: "mode".into(),
                    value: format!("continuous with controller.kind = {}", s.controller.kind()),
                    reason: reason.into(),
                });
            }
            positive("ode.rtol", s.ode.rtol)?;
            positive("ode.atol", s.ode.atol)?;
        }
        let integrator = s.integrator.unwrap_or(Integrator::default_for(s.plant));
        if s.plant == PlantKind::Robot && integrator == Integrator::Exact {
            return Err(SimError::InvalidSetting {
                parameter: "integrator".into(),
                value: "exact".into(),
                reason: "the robot plant has no closed-form flow (its rotation follows the \
                         limb rates through the Jacobian); use integrator = \"rk4\""
                    .into(),
            });
        }
        s.check_unused_keys()?;
        let ratio = s.duration / s.sample_time;
        if ratio > MAX_SAMPLES {
            return Err(SimError::InvalidSetting {
                parameter: "duration".into(),
                value: Sig(s.duration).to_string(),
                reason: format!(
                    "with sample_time = {} s it gives {} samples; at most {} are run",
                    Sig(s.sample_time),
                    Sig(ratio),
                    Sig(MAX_SAMPLES)
                ),
            });
        }
        // Tolerate round-off in duration / sample_time (20 / 1e-3 = 19999.999…).
        let samples = (ratio + 1e-9).floor() as usize;
        let c = s.effective_workspace_bound();
        let bound = WorkspaceBound::new(c).map_err(|_| SimError::InvalidParameter {
            parameter: bound_key(s).into(),
            value: c,
            reason: "the workspace bound must lie in (0, pi/2)",
        })?;
        let initial = s.initial.to_euler();
        let goal = s.goal.to_euler();
        for (which, q) in [("initial", initial), ("goal", goal)] {
            if !q.is_finite() {
                return Err(SimError::InvalidSetting {
                    parameter: format!("{which}.euler"),
                    value: format!("[{}, {}, {}]", Sig(q.alpha), Sig(q.beta), Sig(q.gamma)),
                    reason: "must be finite".into(),
                });
            }
            if !bound.contains(&q) {
                return Err(SimError::OutsideWorkspace {
                    which,
                    alpha: q.alpha,
                    beta: q.beta,
                    bound: bound.value(),
                });
            }
        }
        positive("convergence.tolerance", s.convergence.tolerance)?;
        crate::metrics::check_steady_window(s)?;
        if !(s.convergence.hold.is_finite() && s.convergence.hold >= 0.0) {
            return Err(SimError::InvalidParameter {
                parameter: "convergence.hold".into(),
                value: s.convergence.hold,
                reason: "must be finite and not negative",
            });
        }
        let disturbance = Disturbance::new(&s.disturbance)?;
        let exact = match integrator {
            Integrator::Exact if !continuous => {
                Some(Box::new(ExactHold::new(s.sample_time, &disturbance)?))
            }
            _ => None,
        };
        let sensor = Sensor::new(&s.sensor)?;
        let actuators = s.actuator.actuators()?;
        let faults = PlantFaults::new(&s.sensor, &s.actuator, &s.fault, s.sample_time)?;
        let predictive = crate::estimator_params(&s.estimator, &s.sensor, &s.actuator)?;
        let filtered = s.sensor.fk == EstimatorKind::Predictive;
        let mut controller = build_controller(s)?;
        controller.start(0.0, &initial)?;
        if continuous && controller.continuous_states().is_none() {
            return Err(SimError::InvalidSetting {
                parameter: "mode".into(),
                value: format!("continuous with controller.kind = {}", s.controller.kind()),
                reason: "the law has no continuous-time form".into(),
            });
        }
        let robot = s.plant == PlantKind::Robot;
        let columns = TraceColumns {
            robot,
            staged: controller.status().stage.is_some(),
            estimation: robot && (filtered || faults.is_some()),
            drive_guard: robot && s.actuator.guard != 0.0,
        };

        let geometry = s.geometry.clone().unwrap_or_default();
        let blocks = if s.plant == PlantKind::Robot {
            // The wrist as built; the estimator and controller only know `geometry`.
            let true_geometry = s.true_geometry.clone().unwrap_or_else(|| geometry.clone());
            let r0 = initial.rotation();
            let d0 = limb_lengths(&true_geometry, &r0);
            if !actuators.within_stroke(&d0) {
                let [lo, hi] = actuators.stroke();
                return Err(SimError::InvalidSetting {
                    parameter: "actuator.stroke".into(),
                    value: format!("[{}, {}]", Sig(lo), Sig(hi)),
                    reason: format!(
                        "does not contain the limb lengths [{}, {}] m of the initial pose",
                        Sig(d0[0]),
                        Sig(d0[1])
                    ),
                });
            }
            let estimator: PoseEstimator = match s.sensor.fk.fk_method() {
                Some(method) => {
                    Estimator::new(geometry.clone(), r0, method, EstimatorOptions::default())?
                        .into()
                }
                None => Predictive::new(geometry.clone(), r0, predictive, s.sample_time)?.into(),
            };
            let mut cycle = RobotCycle::new(
                estimator,
                controller,
                s.actuator.command,
                actuators,
                s.sample_time,
            )?;
            if let Some(params) = drive_guard(s, &predictive)? {
                cycle = cycle.with_drive_guard(params)?;
            }
            let sampled = match s.substeps {
                1 => SampledDisturbance::new(&disturbance, s.sample_time),
                _ => None,
            };
            let wrist = RobotPlant {
                geometry: true_geometry,
                rotation: r0,
            };
            Blocks::Robot(Box::new(RobotLoop::new(
                wrist, sensor, cycle, sampled, faults,
            )))
        } else if continuous {
            let limits = Limits {
                goal,
                band: s.convergence.tolerance,
                bound: bound.value(),
                stop_on_convergence: s.convergence.stop,
                hold: s.convergence.hold,
            };
            let run = (s.duration, samples, s.sample_time);
            let c = Continuous::new(controller, &initial, &s.ode, limits, run, &disturbance)
                .map_err(|reason| SimError::InvalidSetting {
                    parameter: "mode".into(),
                    value: "continuous".into(),
                    reason,
                })?;
            Blocks::Continuous(Box::new(c))
        } else {
            Blocks::Chain(ChainLoop::new(ChainPlant { q: initial }, controller, exact))
        };
        let mut scenario = s.clone();
        scenario.geometry = Some(geometry);
        scenario.integrator = Some(integrator);
        if filtered {
            scenario.estimator = crate::resolve_estimator(&s.estimator, &s.sensor, &s.actuator);
        }
        Ok(ValidScenario {
            scenario,
            samples,
            bound: bound.value(),
            goal,
            disturbance,
            rk4: Rk4Hold {
                substep: s.sample_time / s.substeps as f64,
                substeps: s.substeps,
            },
            blocks,
            columns,
        })
    }
}

/// The drive-fault guard of a robot run (`actuator.guard`, `actuator.guard_after`;
/// `None` at 0), on the drives' model the filter predicts with.
fn drive_guard(
    s: &Scenario,
    predictive: &nswrist_control::PredictiveParams,
) -> Result<Option<nswrist_control::DriveGuardParams>, SimError> {
    let a = &s.actuator;
    if a.guard == 0.0 {
        if a.guard_after != ActuatorSpec::default().guard_after {
            return Err(SimError::InvalidSetting {
                parameter: "actuator.guard_after".into(),
                value: a.guard_after.to_string(),
                reason: "is read only with a drive-fault guard (actuator.guard > 0)".into(),
            });
        }
        return Ok(None);
    }
    // The guard compares each reading with the sample just past: readings late in fact
    // (`sensor.delay`) or in the filter's model (`estimator.sensor_delay`) are refused.
    let late = [
        ("sensor.delay", s.sensor.delay),
        ("estimator.sensor_delay", predictive.sensor_delay),
    ];
    if let Some((key, delay)) = late.into_iter().find(|(_, delay)| *delay > 0) {
        return Err(SimError::InvalidSetting {
            parameter: key.into(),
            value: delay.to_string(),
            reason: "must be 0 with the drive-fault guard (actuator.guard), which compares each reading with the sample just past".into(),
        });
    }
    let params = nswrist_control::DriveGuardParams {
        tolerance: a.guard,
        trip_after: a.guard_after,
        drive: predictive.drive(),
    };
    // The drives' model was checked with the estimator's table; name the guard's keys.
    if let Err(nswrist_control::ControlError::InvalidParameter {
        parameter,
        value,
        reason,
    }) = params.validate()
    {
        let (key, reason) = match parameter {
            "tolerance" => (
                "actuator.guard",
                "must be finite and positive, m a sample (0: no guard)",
            ),
            _ => ("actuator.guard_after", reason),
        };
        return Err(SimError::InvalidParameter {
            parameter: key.into(),
            value,
            reason,
        });
    }
    Ok(Some(params))
}

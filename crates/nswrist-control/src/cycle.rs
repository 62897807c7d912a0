//! The robot-side cycle: limb-length readings → incremental FK → controller → rate
//! command → actuator limits. The one place where readings become limb rates.

use nalgebra::{Rotation3, Vector2};
use nswrist_geometry::{Euler, Geometry};
use nswrist_kinematics::{Estimator, KinematicsError, limb_lengths};
use nswrist_model::{ChainInput, ChartPoint, EulerInput};

use crate::guard::{DriveGuard, DriveGuardParams, DriveStatus};
use crate::predictive::{EstimatorStatus, Predictive};
use crate::{Actuators, ControlError, Controller, ControllerStatus, RateCommand, Saturation};

/// The estimator of a [`RobotCycle`].
///
/// ```
/// use nswrist_control::{PoseEstimator, Predictive, PredictiveParams};
/// use nswrist_geometry::{Euler, Geometry};
/// use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod};
/// let (g, r0) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1).rotation());
/// let fk: PoseEstimator =
///     Estimator::new(g.clone(), r0, FkMethod::Magnus, EstimatorOptions::default()).unwrap().into();
/// let filter: PoseEstimator = Predictive::new(g, r0, PredictiveParams::default(), 1e-3).unwrap().into();
/// assert_eq!(fk.rotation(), filter.rotation());
/// ```
#[derive(Clone, Debug, PartialEq)]
// The filter's delay buffers are fixed arrays (no allocator in `no_std`); the enum is made
// once a run, so its size costs nothing a sample.
#[allow(clippy::large_enum_variant)]
pub enum PoseEstimator {
    /// The incremental FK (eqs. 6–7) from the readings alone; through a missing reading
    /// it holds its estimate.
    Incremental(Estimator),
    /// The predictive filter ([`Predictive`]): the commanded rates, corrected by the
    /// readings.
    Predictive(Predictive),
}

impl From<Estimator> for PoseEstimator {
    fn from(e: Estimator) -> Self {
        Self::Incremental(e)
    }
}

impl From<Predictive> for PoseEstimator {
    fn from(p: Predictive) -> Self {
        Self::Predictive(p)
    }
}

impl PoseEstimator {
    /// The estimate of the present pose.
    ///
    /// ```
    /// use nswrist_control::PoseEstimator;
    /// use nswrist_kinematics::{limb_lengths, orientation_error};
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod};
    /// # let (g, q0) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1));
    /// # let fk = Estimator::new(g.clone(), q0.rotation(), FkMethod::Magnus, EstimatorOptions::default()).unwrap();
    /// let mut fk = fk;
    /// // Ideal readings after 1 ms of α̇ = 1 rad/s on the held arc (eq. 16).
    /// let q1 = nswrist_model::flow(&q0, nswrist_model::EulerInput::new(1.0, 0.0), 1e-3);
    /// fk.update(&limb_lengths(&g, &q1.rotation())).unwrap();
    /// let estimator = PoseEstimator::from(fk);
    /// // The estimate follows them, γ included (γ̇ = sin β·α̇).
    /// assert!(orientation_error(estimator.rotation(), &q1.rotation()) < 1e-9);
    /// ```
    pub fn rotation(&self) -> &Rotation3<f64> {
        match self {
            Self::Incremental(e) => e.rotation(),
            Self::Predictive(p) => p.rotation(),
        }
    }

    /// The pose the controller reads: the present one, or for the predictive filter with
    /// a drive delay the pose where this sample's command takes effect.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_control::{PoseEstimator, Predictive, PredictiveParams};
    /// use nswrist_kinematics::limb_lengths;
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod};
    /// # let (g, q0) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1));
    /// # let fk = Estimator::new(g.clone(), q0.rotation(), FkMethod::Magnus, EstimatorOptions::default()).unwrap();
    /// // Drives that act two samples late: the controller reads where its command lands.
    /// let params = PredictiveParams { actuator_delay: 2, ..PredictiveParams::default() };
    /// let mut f = Predictive::new(g.clone(), q0.rotation(), params, 1e-3).unwrap();
    /// let d0 = limb_lengths(&g, &q0.rotation());
    /// let command = Vector2::new(0.01, -0.01);
    /// f.commanded(&command);
    /// f.update(&d0).unwrap(); // not yet moved
    /// let filter = PoseEstimator::from(f);
    /// let ahead = limb_lengths(&g, filter.control_rotation()) - d0;
    /// assert!((ahead - command * 1e-3).amax() < 1e-9);
    /// // The incremental FK has no model of the drives: it reads the present pose.
    /// let fk = PoseEstimator::from(fk);
    /// assert_eq!(fk.control_rotation(), fk.rotation());
    /// ```
    pub fn control_rotation(&self) -> &Rotation3<f64> {
        match self {
            Self::Incremental(e) => e.rotation(),
            Self::Predictive(p) => p.control_rotation(),
        }
    }

    /// The present estimate as Euler angles (eq. 8).
    ///
    /// # Errors
    /// [`KinematicsError::Geometry`] wrapping gimbal lock.
    ///
    /// ```
    /// use nswrist_control::PoseEstimator;
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod};
    /// # let (g, q0) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1));
    /// # let fk = Estimator::new(g.clone(), q0.rotation(), FkMethod::Magnus, EstimatorOptions::default()).unwrap();
    /// // At the start the estimate is the known start, the paper's (1, 0.5, 0.1).
    /// let q = PoseEstimator::from(fk).euler().unwrap();
    /// assert!((q.alpha - 1.0).abs() < 1e-12 && (q.beta - 0.5).abs() < 1e-12);
    /// assert!((q.gamma - 0.1).abs() < 1e-12);
    /// ```
    pub fn euler(&self) -> Result<Euler, KinematicsError> {
        Ok(Euler::from_rotation(self.rotation())?)
    }

    /// The geometry the readings refer to.
    ///
    /// ```
    /// use nswrist_control::PoseEstimator;
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod};
    /// # let (g, q0) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1));
    /// # let fk = Estimator::new(g.clone(), q0.rotation(), FkMethod::Magnus, EstimatorOptions::default()).unwrap();
    /// let estimator = PoseEstimator::from(fk);
    /// assert_eq!(estimator.geometry(), &g);
    /// // Ideal encoders: the readings are the lengths.
    /// assert_eq!(estimator.geometry().length_offsets(), [0.0, 0.0]);
    /// ```
    pub fn geometry(&self) -> &Geometry {
        match self {
            Self::Incremental(e) => e.geometry(),
            Self::Predictive(p) => p.geometry(),
        }
    }

    /// The incremental FK, if that is the estimator.
    ///
    /// ```
    /// use nswrist_control::PoseEstimator;
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod};
    /// # let (g, q0) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1));
    /// # let fk = Estimator::new(g.clone(), q0.rotation(), FkMethod::Magnus, EstimatorOptions::default()).unwrap();
    /// let estimator = PoseEstimator::from(fk);
    /// assert!(estimator.incremental().is_some() && estimator.predictive().is_none());
    /// ```
    pub fn incremental(&self) -> Option<&Estimator> {
        match self {
            Self::Incremental(e) => Some(e),
            Self::Predictive(_) => None,
        }
    }

    /// The predictive filter, if that is the estimator.
    ///
    /// ```
    /// use nswrist_control::{PoseEstimator, Predictive, PredictiveParams};
    /// use nswrist_geometry::{Euler, Geometry};
    /// let r0 = Euler::new(1.0, 0.5, 0.1).rotation();
    /// let f = Predictive::new(Geometry::default(), r0, PredictiveParams::default(), 1e-3).unwrap();
    /// let estimator = PoseEstimator::from(f);
    /// // The encoders' 1 µm, as the filter's defaults assume.
    /// assert_eq!(estimator.predictive().unwrap().params().length_std, 1e-6);
    /// assert!(estimator.incremental().is_none());
    /// ```
    pub fn predictive(&self) -> Option<&Predictive> {
        match self {
            Self::Incremental(_) => None,
            Self::Predictive(p) => Some(p),
        }
    }
}

/// Why a sample of the [`RobotCycle`] failed; the cycle keeps its last good estimate.
///
/// ```
/// use nswrist_control::{ControlError, CycleError};
/// # use nswrist_control::{Actuators, HierarchicalSmc, RateCommand, RobotCycle, SmcParams};
/// # use nswrist_geometry::{Euler, Geometry};
/// # use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths};
/// # let (g, q0, ts) = (Geometry::default(), Euler::new(1.2, 0.5, 0.1), 1e-3);
/// # let fk = Estimator::new(g.clone(), q0.rotation(), FkMethod::Magnus, EstimatorOptions::default()).unwrap();
/// # let law = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), ts).unwrap();
/// # let actuators = Actuators::new([0.15, 0.6], 1.0).unwrap();
/// // The start α = 1.2 is outside the law's bound c = 1: the first sample is refused.
/// let mut cycle = RobotCycle::new(fk, law, RateCommand::Secant, actuators, ts).unwrap();
/// let e = cycle.step(0.0, &limb_lengths(&g, &q0.rotation())).unwrap_err();
/// assert!(matches!(
///     e,
///     CycleError::Controller(ControlError::Infeasible { quantity: "start alpha", .. })
/// ));
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CycleError {
    /// The incremental FK could not follow the readings, or its estimate has no Euler
    /// angles (|β̂| = π/2).
    #[error("estimator: {0}")]
    Estimator(#[from] KinematicsError),
    /// The controller refused the estimate.
    #[error("controller: {0}")]
    Controller(#[from] ControlError),
}

/// What one sample of the [`RobotCycle`] commands, and why.
///
/// ```
/// # use nswrist_control::{Actuators, HierarchicalSmc, RateCommand, RobotCycle, SmcParams};
/// # use nswrist_geometry::{Euler, Geometry};
/// # use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths};
/// # let (g, q0, ts) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1), 1e-3);
/// # let fk = Estimator::new(g.clone(), q0.rotation(), FkMethod::Magnus, EstimatorOptions::default()).unwrap();
/// # let law = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), ts).unwrap();
/// # let actuators = Actuators::new([0.15, 0.6], 1.0).unwrap();
/// let mut cycle = RobotCycle::new(fk, law, RateCommand::Secant, actuators, ts).unwrap();
/// let command = cycle.step(0.0, &limb_lengths(&g, &q0.rotation())).unwrap();
/// // S1 of the Theorem at the paper's start: α held (u1 = 0), sin β driven down at k3 = 1.
/// assert_eq!(command.status.stage, Some(1));
/// assert_eq!((command.inputs.u1, command.inputs.u2), (0.0, -1.0));
/// assert!((command.euler_rates.v2 - -1.0 / 0.5f64.cos()).abs() < 1e-12);
/// // Finite limb rates within the 1 m/s limit, which did not act.
/// assert!(command.rates.amax() < 1.0 && !command.saturation.any());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimbCommand {
    /// The limb rates to hold until the next sample, after the actuator limits, m/s.
    pub rates: Vector2<f64>,
    /// The estimate the controller read, rad.
    pub estimate: Euler,
    /// The controller's chain-form inputs (u1, u2).
    pub inputs: ChainInput,
    /// The Euler rates (v1, v2) of eq. 17 behind the rates, rad/s.
    pub euler_rates: EulerInput,
    /// What the actuator limits did.
    pub saturation: Saturation,
    /// The controller's status after the sample.
    pub status: ControllerStatus,
    /// What the estimator did: a missing or refused reading, the samples without a
    /// correction, a lost estimate.
    pub estimator: EstimatorStatus,
    /// What the drive-fault guard saw and did ([`RobotCycle::with_drive_guard`]; all
    /// zero without one).
    pub drive: DriveStatus,
}

/// The robot-side cycle of the wrist: it owns the estimator (the incremental FK of
/// eqs. 6–7, on the geometry the controller knows), the controller, the rate command
/// and the actuator limits, and turns the limb readings of each sample into the limb
/// rates to hold until the next.
///
/// [`RobotCycle::step`] is the only place where that happens: the simulator's robot
/// plant, the C ABI (`nswrist-ffi`) and `examples/robot_cycle.rs` all call it, so they
/// command the same rates to the bit. No allocation; `no_std` without an allocator.
///
/// ```
/// use nswrist_control::{Actuators, HierarchicalSmc, RateCommand, RobotCycle, SmcParams};
/// use nswrist_geometry::{Euler, Geometry};
/// use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths};
/// let (g, q0, ts) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1), 1e-3);
/// let estimator = Estimator::new(g.clone(), q0.rotation(), FkMethod::Magnus, EstimatorOptions::default()).unwrap();
/// let law = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), ts).unwrap();
/// let actuators = Actuators::new([0.15, 0.6], 1.0).unwrap();
/// let mut cycle = RobotCycle::new(estimator, law, RateCommand::Secant, actuators, ts).unwrap();
/// // Ideal limbs: each reading is the last one plus rate · Ts.
/// let mut readings = limb_lengths(&g, &q0.rotation());
/// for k in 0..100 {
///     let command = cycle.step(k as f64 * ts, &readings).unwrap();
///     readings += command.rates * ts;
/// }
/// assert_eq!(cycle.samples(), 100);
/// ```
#[derive(Clone, Debug)]
pub struct RobotCycle<C> {
    estimator: PoseEstimator,
    controller: C,
    command: RateCommand,
    actuators: Actuators,
    sample_time: f64,
    /// Samples taken: the first one reads the known start.
    samples: u64,
    /// Samples in a row whose readings were missing (incremental FK).
    missing_in_a_row: u32,
    guard: Option<DriveGuard>,
}

impl<C: Controller> RobotCycle<C> {
    /// The cycle at the start the estimator was made at, run every `sample_time` seconds.
    /// The controller is started on its first sample unless the caller started it
    /// ([`Controller::start`], which reports an infeasible start before the run).
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] (`sample_time`) unless finite and positive.
    ///
    /// ```
    /// # use nswrist_control::{Actuators, HierarchicalSmc, RateCommand, RobotCycle, SmcParams};
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod};
    /// # let (g, q0, ts) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1), 1e-3);
    /// # let fk = Estimator::new(g.clone(), q0.rotation(), FkMethod::Magnus, EstimatorOptions::default()).unwrap();
    /// # let law = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), ts).unwrap();
    /// # let actuators = Actuators::new([0.15, 0.6], 1.0).unwrap();
    /// let e = RobotCycle::new(fk.clone(), law, RateCommand::Secant, actuators, 0.0).unwrap_err();
    /// assert_eq!(e.parameter(), Some("sample_time"));
    /// let cycle = RobotCycle::new(fk, law, RateCommand::Secant, actuators, ts).unwrap();
    /// assert_eq!(cycle.samples(), 0);
    /// ```
    pub fn new(
        estimator: impl Into<PoseEstimator>,
        controller: C,
        command: RateCommand,
        actuators: Actuators,
        sample_time: f64,
    ) -> Result<Self, ControlError> {
        let sample_time = crate::error::positive("sample_time", sample_time)?;
        Ok(Self {
            estimator: estimator.into(),
            controller,
            command,
            actuators,
            sample_time,
            samples: 0,
            missing_in_a_row: 0,
            guard: None,
        })
    }

    /// The cycle with a drive-fault guard ([`DriveGuardParams`]): while a limb's readings
    /// do not follow its command, the other limb is held at zero (module docs of
    /// `guard`: a parity-space residual against the drives' model and the disturbance on
    /// β̇). Off by default, so a cycle without it commands what it always did.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] for a parameter out of range, or `sensor_delay`
    /// when the predictive filter's readings are late: the guard compares each reading
    /// with the travel of the sample just past.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_control::DriveGuardParams;
    /// # use nswrist_control::{Actuators, HierarchicalSmc, RateCommand, RobotCycle, SmcParams};
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths};
    /// # let (g, q0, ts) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1), 1e-3);
    /// # let fk = Estimator::new(g.clone(), q0.rotation(), FkMethod::Magnus, EstimatorOptions::default()).unwrap();
    /// # let law = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), ts).unwrap();
    /// # let actuators = Actuators::new([0.15, 0.6], 1.0).unwrap();
    /// let mut cycle = RobotCycle::new(fk, law, RateCommand::Secant, actuators, ts)
    ///     .unwrap()
    ///     .with_drive_guard(DriveGuardParams::default())
    ///     .unwrap();
    /// let mut d = limb_lengths(&g, &q0.rotation());
    /// let mut command = cycle.step(0.0, &d).unwrap();
    /// // Limb 1 is stuck: the readings show only limb 2's travel. One sample is not
    /// // enough (an outlier looks the same); two in a row trip the guard.
    /// for k in 1..=2 {
    ///     assert!(!command.drive.fault);
    ///     d[1] += command.rates[1] * ts;
    ///     command = cycle.step(k as f64 * ts, &d).unwrap();
    /// }
    /// assert!(command.drive.fault && command.drive.limb == 1);
    /// // Limb 2 is held; limb 1 keeps the law's command, to show when it moves again.
    /// assert_eq!(command.rates[1], 0.0);
    /// assert_ne!(command.rates[0], 0.0);
    /// ```
    pub fn with_drive_guard(mut self, params: DriveGuardParams) -> Result<Self, ControlError> {
        if let PoseEstimator::Predictive(p) = &self.estimator {
            if p.params().sensor_delay > 0 {
                return Err(ControlError::InvalidParameter {
                    parameter: "sensor_delay",
                    value: p.params().sensor_delay as f64,
                    reason: "must be 0 with the drive-fault guard, which compares each \
                             reading with the sample just past",
                });
            }
        }
        self.guard = Some(DriveGuard::new(params, self.sample_time)?);
        Ok(self)
    }

    /// The sample at time `t` (s, the controller's clock): the encoder `readings` (m,
    /// the true lengths less the encoders' zero offsets; NaN in either when they are
    /// missing) in, the limb rates to hold until the next sample out, with what produced
    /// them.
    ///
    /// In order: the estimator advances to the readings (not at the first sample, which
    /// is the known start): the incremental FK solves eqs. 6–7, or holds its estimate
    /// when the readings are missing; the predictive filter predicts and corrects
    /// ([`Predictive::update`]). sin β̂ and cos β̂ are read off the estimate's rotation
    /// once, for the controller ([`Controller::control_at`]) and the rate command
    /// ([`RateCommand::limb_rates_at`]); the actuators limit the command against the
    /// lengths the readings give (plus the offsets of the geometry the estimator knows),
    /// or, without readings or with the filter, the lengths of the estimate. A lost
    /// estimate ([`EstimatorStatus::estimate_lost`]) commands zero rates without calling
    /// the controller. The filter is then told the rates held ([`Predictive::commanded`];
    /// zero when the sample fails).
    ///
    /// # Errors
    /// [`CycleError::Estimator`] when the FK cannot follow the readings (no controller
    /// call), [`CycleError::Controller`] when the controller refuses the estimate. A
    /// failed sample counts as taken.
    ///
    /// ```
    /// use nswrist_control::Stage;
    /// # use nswrist_control::{Actuators, HierarchicalSmc, RateCommand, RobotCycle, SmcParams};
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths};
    /// # let (g, q0, ts) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1), 1e-3);
    /// # let fk = Estimator::new(g.clone(), q0.rotation(), FkMethod::Magnus, EstimatorOptions::default()).unwrap();
    /// # let law = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), ts).unwrap();
    /// # let actuators = Actuators::new([0.15, 0.6], 1.0).unwrap();
    /// let mut cycle = RobotCycle::new(fk, law, RateCommand::Secant, actuators, ts).unwrap();
    /// // Ideal limbs for 0.5 s from the paper's start: each reading is the last plus rate·Ts.
    /// let mut d = limb_lengths(&g, &q0.rotation());
    /// for k in 0..500 {
    ///     let command = cycle.step(k as f64 * ts, &d).unwrap();
    ///     assert!(command.rates.amax() <= 1.0 && command.estimate.beta.abs() <= 1.0);
    ///     d += command.rates * ts;
    /// }
    /// // S1 took sin β from sin 0.5 to z2* = 0.2 at k3 = 1 (0.28 s); S2 now slides on it.
    /// assert_eq!(cycle.controller().stage(), Stage::S2);
    /// let beta = cycle.estimator().euler().unwrap().beta;
    /// assert!((beta.sin() - 0.2).abs() < 2e-3);
    /// ```
    #[inline]
    pub fn step(&mut self, t: f64, readings: &Vector2<f64>) -> Result<LimbCommand, CycleError> {
        let first = self.samples == 0;
        self.samples += 1;
        let drive = self
            .guard
            .as_mut()
            .map_or(DriveStatus::default(), |g| g.observe(readings));
        let mut command = self
            .estimate(first, readings)
            .and_then(|(missing, report)| self.command_at(t, readings, missing, report));
        // A failed sample holds zero rates.
        let mut held = command.as_ref().map_or(Vector2::zeros(), |c| c.rates);
        let mut believed = held;
        if let Some(guard) = &mut self.guard {
            held = guard.hold(&held);
            believed = guard.believed(&held);
            guard.commanded(&held, self.estimator.geometry(), self.estimator.rotation());
            if let Ok(c) = &mut command {
                c.rates = held;
                c.drive = drive;
            }
        }
        if let PoseEstimator::Predictive(p) = &mut self.estimator {
            p.commanded(&believed);
        }
        command
    }

    /// Advance the estimator to the readings (not at the first sample): whether they
    /// were missing, and what the estimator did.
    #[inline(always)]
    fn estimate(
        &mut self,
        first: bool,
        readings: &Vector2<f64>,
    ) -> Result<(bool, EstimatorStatus), CycleError> {
        let mut report = EstimatorStatus::default();
        let mut missing = false;
        if !first {
            match &mut self.estimator {
                PoseEstimator::Incremental(fk) => {
                    if readings[0].is_nan() || readings[1].is_nan() {
                        missing = true;
                        self.missing_in_a_row += 1;
                        report.reading_missing = true;
                        report.prediction_only = self.missing_in_a_row;
                    } else {
                        fk.update(readings)?;
                        self.missing_in_a_row = 0;
                    }
                }
                PoseEstimator::Predictive(p) => report = p.update(readings)?,
            }
        }
        Ok((missing, report))
    }

    /// The controller, the rate command and the limits at the estimate of this sample.
    #[inline(always)]
    fn command_at(
        &mut self,
        t: f64,
        readings: &Vector2<f64>,
        missing: bool,
        report: EstimatorStatus,
    ) -> Result<LimbCommand, CycleError> {
        let rotation = *self.estimator.control_rotation();
        let (estimate, trig) =
            Euler::from_rotation_with_trig(&rotation).map_err(KinematicsError::from)?;
        if report.estimate_lost {
            return Ok(self.hold(estimate, report));
        }
        let (sin_beta, cos_beta) = trig.beta();
        let point =
            ChartPoint::with_trig(&estimate, sin_beta, cos_beta).map_err(ControlError::from)?;
        let inputs = self.controller.control_at(t, &point)?;
        let euler_rates = inputs.to_euler_input_at(&point);
        let status = self.controller.status();
        let geometry = self.estimator.geometry();
        let command = self.command.limb_rates_at(
            geometry,
            &rotation,
            Some(&trig),
            &estimate,
            euler_rates,
            self.sample_time,
        );
        let lengths = match &self.estimator {
            PoseEstimator::Incremental(_) if !missing => {
                let [o1, o2] = geometry.length_offsets();
                readings + Vector2::new(o1, o2)
            }
            _ => limb_lengths(geometry, &rotation),
        };
        let (rates, saturation) = self.actuators.limit(&lengths, &command, self.sample_time);
        Ok(LimbCommand {
            rates,
            estimate,
            inputs,
            euler_rates,
            saturation,
            status,
            estimator: report,
            drive: DriveStatus::default(),
        })
    }

    /// Zero rates at a lost estimate: the controller is not called.
    #[cold]
    fn hold(&self, estimate: Euler, report: EstimatorStatus) -> LimbCommand {
        LimbCommand {
            rates: Vector2::zeros(),
            estimate,
            inputs: ChainInput::default(),
            euler_rates: EulerInput::new(0.0, 0.0),
            saturation: Saturation::default(),
            status: self.controller.status(),
            estimator: report,
            drive: DriveStatus::default(),
        }
    }

    /// The estimator: its rotation is the estimate of the last sample.
    ///
    /// ```
    /// use nswrist_kinematics::orientation_error;
    /// # use nswrist_control::{Actuators, HierarchicalSmc, RateCommand, RobotCycle, SmcParams};
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths};
    /// # let (g, q0, ts) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1), 1e-3);
    /// # let fk = Estimator::new(g.clone(), q0.rotation(), FkMethod::Magnus, EstimatorOptions::default()).unwrap();
    /// # let law = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), ts).unwrap();
    /// # let actuators = Actuators::new([0.15, 0.6], 1.0).unwrap();
    /// let mut cycle = RobotCycle::new(fk, law, RateCommand::Secant, actuators, ts).unwrap();
    /// let d0 = limb_lengths(&g, &q0.rotation());
    /// cycle.step(0.0, &d0).unwrap();
    /// // Limbs that did not move: the estimate stays at the start.
    /// cycle.step(ts, &d0).unwrap();
    /// let estimate = cycle.estimator().rotation();
    /// assert!(orientation_error(estimate, &q0.rotation()) < 1e-12);
    /// ```
    pub fn estimator(&self) -> &PoseEstimator {
        &self.estimator
    }

    /// The controller.
    ///
    /// ```
    /// use nswrist_control::Controller;
    /// # use nswrist_control::{Actuators, HierarchicalSmc, RateCommand, RobotCycle, SmcParams};
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths};
    /// # let (g, q0, ts) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1), 1e-3);
    /// # let fk = Estimator::new(g.clone(), q0.rotation(), FkMethod::Magnus, EstimatorOptions::default()).unwrap();
    /// # let law = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), ts).unwrap();
    /// # let actuators = Actuators::new([0.15, 0.6], 1.0).unwrap();
    /// let mut cycle = RobotCycle::new(fk, law, RateCommand::Secant, actuators, ts).unwrap();
    /// assert!(!cycle.controller().is_started());
    /// cycle.step(0.0, &limb_lengths(&g, &q0.rotation())).unwrap();
    /// // The first sample started the law: the paper's z2* = 0.2 is feasible from there.
    /// assert!(cycle.controller().is_started());
    /// assert_eq!(cycle.controller().z2_star(), Some(0.2));
    /// ```
    pub fn controller(&self) -> &C {
        &self.controller
    }

    /// The sample time, s.
    ///
    /// ```
    /// # use nswrist_control::{Actuators, HierarchicalSmc, RateCommand, RobotCycle, SmcParams};
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod};
    /// # let (g, q0, ts) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1), 1e-3);
    /// # let fk = Estimator::new(g.clone(), q0.rotation(), FkMethod::Magnus, EstimatorOptions::default()).unwrap();
    /// # let law = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), ts).unwrap();
    /// # let actuators = Actuators::new([0.15, 0.6], 1.0).unwrap();
    /// let cycle = RobotCycle::new(fk, law, RateCommand::Secant, actuators, 1e-3).unwrap();
    /// // The paper's 1 ms: sample k is at t = k·Ts.
    /// assert_eq!(cycle.sample_time(), 1e-3);
    /// ```
    pub fn sample_time(&self) -> f64 {
        self.sample_time
    }

    /// Samples taken so far.
    ///
    /// ```
    /// # use nalgebra::Vector2;
    /// # use nswrist_control::{Actuators, HierarchicalSmc, RateCommand, RobotCycle, SmcParams};
    /// # use nswrist_geometry::{Euler, Geometry};
    /// # use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths};
    /// # let (g, q0, ts) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1), 1e-3);
    /// # let fk = Estimator::new(g.clone(), q0.rotation(), FkMethod::Magnus, EstimatorOptions::default()).unwrap();
    /// # let law = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), ts).unwrap();
    /// # let actuators = Actuators::new([0.15, 0.6], 1.0).unwrap();
    /// let mut cycle = RobotCycle::new(fk, law, RateCommand::Secant, actuators, ts).unwrap();
    /// let d0 = limb_lengths(&g, &q0.rotation());
    /// cycle.step(0.0, &d0).unwrap();
    /// // Readings 0.2 m off no pose near the estimate: the FK refuses them, and the
    /// // failed sample counts as taken.
    /// assert!(cycle.step(ts, &(d0 + Vector2::new(0.2, -0.2))).is_err());
    /// assert_eq!(cycle.samples(), 2);
    /// ```
    pub fn samples(&self) -> u64 {
        self.samples
    }
}

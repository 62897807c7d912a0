//! The robot-side cycle: limb-length readings → incremental FK → controller → rate
//! command → actuator limits. The one place where readings become limb rates.

use nalgebra::{Rotation3, Vector2};
use nswrist_geometry::{Euler, Geometry};
use nswrist_kinematics::{Estimator, KinematicsError, limb_lengths};
use nswrist_model::{ChainInput, ChartPoint, EulerInput};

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
    pub fn rotation(&self) -> &Rotation3<f64> {
        match self {
            Self::Incremental(e) => e.rotation(),
            Self::Predictive(p) => p.rotation(),
        }
    }

    /// The pose the controller reads: the present one, or for the predictive filter with
    /// a drive delay the pose where this sample's command takes effect.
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
    pub fn euler(&self) -> Result<Euler, KinematicsError> {
        Ok(Euler::from_rotation(self.rotation())?)
    }

    /// The geometry the readings refer to.
    pub fn geometry(&self) -> &Geometry {
        match self {
            Self::Incremental(e) => e.geometry(),
            Self::Predictive(p) => p.geometry(),
        }
    }

    /// The incremental FK, if that is the estimator.
    pub fn incremental(&self) -> Option<&Estimator> {
        match self {
            Self::Incremental(e) => Some(e),
            Self::Predictive(_) => None,
        }
    }

    /// The predictive filter, if that is the estimator.
    pub fn predictive(&self) -> Option<&Predictive> {
        match self {
            Self::Incremental(_) => None,
            Self::Predictive(p) => Some(p),
        }
    }
}

/// Why a sample of the [`RobotCycle`] failed; the cycle keeps its last good estimate.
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
/// use nalgebra::Vector2;
/// use nswrist_control::{Actuators, Controller, HierarchicalSmc, RateCommand, RobotCycle, SmcParams};
/// use nswrist_geometry::{Euler, Geometry};
/// use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths};
/// let (g, q0, ts) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1), 1e-3);
/// let estimator = Estimator::new(g.clone(), q0.rotation(), FkMethod::Magnus, EstimatorOptions::default()).unwrap();
/// let law = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), ts).unwrap();
/// let actuators = Actuators::new([0.15, 0.6], 1.0).unwrap();
/// let mut cycle = RobotCycle::new(estimator, law, RateCommand::Exact, actuators, ts).unwrap();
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
}

impl<C: Controller> RobotCycle<C> {
    /// The cycle at the start the estimator was made at, run every `sample_time` seconds.
    /// The controller is started on its first sample unless the caller started it
    /// ([`Controller::start`], which reports an infeasible start before the run).
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] (`sample_time`) unless finite and positive.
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
        })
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
    #[inline]
    pub fn step(&mut self, t: f64, readings: &Vector2<f64>) -> Result<LimbCommand, CycleError> {
        let first = self.samples == 0;
        self.samples += 1;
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
                PoseEstimator::Predictive(p) => match p.update(readings) {
                    Ok(status) => report = status,
                    Err(e) => {
                        p.commanded(&Vector2::zeros());
                        return Err(e.into());
                    }
                },
            }
        }
        let command = self.command_at(t, readings, missing, report);
        if let PoseEstimator::Predictive(p) = &mut self.estimator {
            let held = command.as_ref().map_or(Vector2::zeros(), |c| c.rates);
            p.commanded(&held);
        }
        command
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
        let point = ChartPoint::with_trig(&estimate, trig.sin[1], trig.cos[1])
            .map_err(ControlError::from)?;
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
        }
    }

    /// The estimator: its rotation is the estimate of the last sample.
    pub fn estimator(&self) -> &PoseEstimator {
        &self.estimator
    }

    /// The controller.
    pub fn controller(&self) -> &C {
        &self.controller
    }

    /// The sample time, s.
    pub fn sample_time(&self) -> f64 {
        self.sample_time
    }

    /// Samples taken so far.
    pub fn samples(&self) -> u64 {
        self.samples
    }
}

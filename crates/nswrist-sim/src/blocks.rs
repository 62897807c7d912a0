//! The blocks of a sampled run between the truth and the plant, one variant per plant:
//! the one place where the two plant kinds differ. [`Simulation::step`](crate::Simulation::step)
//! calls them in the order of the block diagram: [`Blocks::sense`] (sensor and
//! estimator), [`Blocks::control`] (controller, rate command, actuators),
//! [`Blocks::advance`] (the plant over one sample).

use nalgebra::Vector2;
use nswrist_control::{
    ControlError, Controller, CycleError, EstimatorStatus, LimbCommand, RobotCycle,
};
use nswrist_geometry::Euler;
use nswrist_kinematics::{KinematicsError, chordal_distance_squared};
use nswrist_model::{ChartPoint, EulerInput};

use crate::SimError;
use crate::build::RunLaw;
use crate::continuous::Continuous;
use crate::devices::Sensor;
use crate::disturbance::Disturbance;
use crate::faults::PlantFaults;
use crate::plant::{ChainPlant, ExactHold, RobotPlant, SampledDisturbance};
use crate::trace::TraceRow;

/// Everything between the truth and the plant, by plant and mode.
// One value a run: the chain loop, the hot path of the Monte Carlo validation, stays
// inline (no pointer to follow in its sample loop); the others are boxed.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub(crate) enum Blocks {
    /// The paper's model, sampled: the controller reads the true state and drives v.
    Chain(ChainLoop),
    /// The real wrist: sensors, then the robot-side cycle (estimator, controller, rate
    /// command, actuators).
    Robot(Box<RobotLoop>),
    /// The chain plant in continuous time (`continuous.rs`).
    Continuous(Box<Continuous>),
}

/// The sampled chain plant and its controller.
#[derive(Clone, Debug)]
pub(crate) struct ChainLoop {
    pub plant: ChainPlant,
    pub controller: RunLaw,
    /// The exact held-input flow (`integrator = "exact"`), else RK4.
    pub exact: Option<Box<ExactHold>>,
    /// The point the controller read at this sample (the exact flow starts there).
    point: Option<ChartPoint>,
}

/// The robot plant, its sensors and its cycle.
#[derive(Clone, Debug)]
pub(crate) struct RobotLoop {
    pub wrist: RobotPlant,
    pub sensor: Sensor,
    pub cycle: RobotCycle<RunLaw>,
    /// The disturbance at the stage times, sample by sample (one RK4 step a sample).
    pub sampled: Option<SampledDisturbance>,
    /// The imperfect drives and sensors, and the scheduled faults (`None`: ideal).
    pub faults: Option<PlantFaults>,
    /// What the cycle commanded at this sample.
    command: Result<LimbCommand, ControlError>,
}

/// What is held over the next sample, and what the actuation did (robot plant).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Held {
    /// The Euler rates v of eq. 17.
    pub v: EulerInput,
    pub actuation: Option<Actuation>,
}

/// What the actuation of one sample did (robot plant).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Actuation {
    /// ‖R̂ − R‖_F² between estimate and truth: a monotone function of their angle.
    pub estimate_chord2: f64,
    pub saturated: bool,
    /// What the estimator did at this sample.
    pub estimator: EstimatorStatus,
    /// What the drive-fault guard saw.
    pub drive: nswrist_control::DriveStatus,
}

/// The RK4 integration of one sample: `substeps` steps of `substep` seconds.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Rk4Hold {
    pub substep: f64,
    pub substeps: usize,
}

impl ChainLoop {
    pub fn new(plant: ChainPlant, controller: RunLaw, exact: Option<Box<ExactHold>>) -> Self {
        Self {
            plant,
            controller,
            exact,
            point: None,
        }
    }
}

impl RobotLoop {
    pub fn new(
        wrist: RobotPlant,
        sensor: Sensor,
        cycle: RobotCycle<RunLaw>,
        sampled: Option<SampledDisturbance>,
        faults: Option<PlantFaults>,
    ) -> Self {
        Self {
            wrist,
            sensor,
            cycle,
            sampled,
            faults,
            command: Err(ControlError::MissingReference),
        }
    }
}

impl Blocks {
    /// The true orientation now.
    pub fn truth(&self) -> Euler {
        match self {
            Self::Chain(c) => c.plant.q,
            Self::Robot(r) => Euler::from_rotation(&r.wrist.rotation).unwrap_or(Euler::new(
                f64::NAN,
                f64::NAN,
                f64::NAN,
            )),
            Self::Continuous(c) => c.truth(),
        }
    }

    /// Sensor → estimator: the orientation the controller reads at time `t`. On the
    /// robot this runs the whole cycle at once, whose command [`Blocks::control`] then
    /// hands out (the controller has read the estimate either way).
    #[inline(always)]
    pub fn sense(&mut self, t: f64, row: &mut TraceRow) -> Result<Euler, KinematicsError> {
        match self {
            Self::Robot(r) => r.sense(t, row),
            Self::Chain(c) => Ok(c.plant.q),
            Self::Continuous(c) => Ok(c.truth()),
        }
    }

    /// Controller → rate command → actuators at the `estimate` of time `t`: what is held
    /// over the next sample. Fills the row's inputs, stage and limb rates.
    #[inline(always)]
    pub fn control(
        &mut self,
        t: f64,
        estimate: &Euler,
        row: &mut TraceRow,
    ) -> Result<Held, ControlError> {
        match self {
            Self::Chain(c) => c.control(t, estimate, row),
            Self::Robot(r) => r.control(row),
            Self::Continuous(_) => Err(ControlError::MissingReference),
        }
    }

    /// The plant over the sample `k` from time `t`, with `held` held.
    ///
    /// # Errors
    /// The robot plant's failure (a non-finite rate, a singular Jacobian).
    #[inline(always)]
    pub fn advance(
        &mut self,
        t: f64,
        k: usize,
        held: &Held,
        rk4: &Rk4Hold,
        disturbance: &Disturbance,
    ) -> Result<(), SimError> {
        match self {
            Self::Chain(c) => {
                c.advance(t, k, held.v, rk4, disturbance);
                Ok(())
            }
            Self::Robot(r) => r.advance(t, k, rk4, disturbance),
            Self::Continuous(_) => Ok(()),
        }
    }
}

impl ChainLoop {
    /// The estimate (the truth) with its sin β and cos β (one `sin_cos`, shared by the
    /// controller, the rate conversion and the exact flow), the controller's (u1, u2)
    /// there, and the Euler rates v of eq. 17.
    #[inline(always)]
    fn control(
        &mut self,
        t: f64,
        estimate: &Euler,
        row: &mut TraceRow,
    ) -> Result<Held, ControlError> {
        // The exact flow carries sin β and cos β over from the last sample.
        let point = match self.exact.as_deref_mut() {
            Some(exact) => exact.point(estimate),
            None => ChartPoint::new(estimate),
        }
        // The error the controller itself gives for a point outside the chart.
        .map_err(ControlError::from)?;
        let u = self.controller.control_at(t, &point)?;
        let v = u.to_euler_input_at(&point);
        row.stage = self.controller.status().stage.unwrap_or(0);
        row.set_inputs(u, v);
        self.point = Some(point);
        Ok(Held { v, actuation: None })
    }

    /// The plant over sample `k` from time `t` with `v` held.
    #[inline(always)]
    fn advance(
        &mut self,
        t: f64,
        k: usize,
        v: EulerInput,
        rk4: &Rk4Hold,
        disturbance: &Disturbance,
    ) {
        let v = [v.v1, v.v2];
        match (self.exact.as_deref_mut(), &self.point) {
            // The chain plant's controller reads the true state: `point` is the plant's.
            (Some(exact), Some(point)) => self.plant.advance_exact_at(exact, point, k as u64, v),
            _ => self
                .plant
                .advance(t, rk4.substep, rk4.substeps, v, disturbance),
        }
    }
}

impl RobotLoop {
    #[inline(always)]
    fn sense(&mut self, t: f64, row: &mut TraceRow) -> Result<Euler, KinematicsError> {
        let (lengths, mut readings) = self.sensor.read(&self.wrist.geometry, &self.wrist.rotation);
        row.lengths = lengths.into();
        if let Some(f) = self.faults.as_mut() {
            readings = f.sense(t, readings);
        }
        let estimate = match self.cycle.step(t, &readings) {
            Ok(command) => {
                self.command = Ok(command);
                command.estimate
            }
            Err(CycleError::Estimator(e)) => return Err(e),
            Err(CycleError::Controller(e)) => {
                self.command = Err(e);
                self.cycle.estimator().euler()?
            }
        };
        row.estimate = estimate.to_array();
        Ok(estimate)
    }

    #[inline(always)]
    fn control(&mut self, row: &mut TraceRow) -> Result<Held, ControlError> {
        let command = self.command.clone()?;
        row.stage = command.status.stage.unwrap_or(0);
        row.set_inputs(command.inputs, command.euler_rates);
        row.limb_rates = command.rates.into();
        row.estimation = command.estimator;
        row.drive = command.drive;
        // Everything up to the limits used the estimate and the model geometry: all the
        // controller knows.
        let estimate_chord2 =
            chordal_distance_squared(self.cycle.estimator().rotation(), &self.wrist.rotation);
        Ok(Held {
            v: command.euler_rates,
            actuation: Some(Actuation {
                estimate_chord2,
                saturated: command.saturation.any(),
                estimator: command.estimator,
                drive: command.drive,
            }),
        })
    }

    /// The wrist over one sample with the commanded limb rates held.
    #[inline(always)]
    fn advance(
        &mut self,
        t: f64,
        k: usize,
        rk4: &Rk4Hold,
        disturbance: &Disturbance,
    ) -> Result<(), SimError> {
        let rates: Vector2<f64> = match &self.command {
            Ok(c) => c.rates,
            Err(_) => Vector2::zeros(),
        };
        if let Some(f) = self.faults.as_mut() {
            let motion = f.motion(t, &rates);
            return match self.sampled.as_mut() {
                Some(d) => {
                    let d = d.at(k as u64);
                    self.wrist.advance_moving(rk4.substep, &motion, &d)
                }
                None => {
                    self.wrist
                        .advance_motion(t, rk4.substep, rk4.substeps, &motion, disturbance)
                }
            };
        }
        match self.sampled.as_mut() {
            Some(d) => {
                let d = d.at(k as u64);
                self.wrist.advance_one(rk4.substep, &rates, &d)
            }
            None => self
                .wrist
                .advance(t, rk4.substep, rk4.substeps, &rates, disturbance),
        }
    }
}

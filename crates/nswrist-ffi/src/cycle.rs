//! A C configuration to the robot-side cycle of `nswrist-control` ([`RobotCycle`]), and
//! its step with the codes of the C ABI. The cycle itself (readings → estimator →
//! controller → rate command → limits) is `RobotCycle::step`: nothing of it is written
//! here.

use nalgebra::{Vector2, Vector3};
use nswrist_control::{
    Actuators, Controller, CycleError, DriveGuardParams, DriveParams, Law, MAX_DELAY,
    PoseEstimator, Predictive, RateCommand, RobotCycle,
};
use nswrist_geometry::{Euler, Geometry, WorkspaceBound};
use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths};
use nswrist_plan::Plan;

use crate::settings::{self, Value};
use crate::{NswristCommand, NswristConfig, NswristError, NswristFk, NswristStatus};

/// One robot's cycle: any law of `nswrist-control`, tracking a plan.
pub(crate) type Cycle = RobotCycle<Law<Plan>>;

fn finite(values: &[f64]) -> bool {
    values.iter().all(|x| x.is_finite())
}

/// Validate a configuration and build the cycle at its start pose.
pub(crate) fn new(c: &NswristConfig, settings: &[(String, Value)]) -> Result<Cycle, NswristError> {
    let numbers = [
        c.sample_time,
        c.max_speed,
        c.actuator_lag,
        c.actuator_rate_limit,
        c.drive_guard,
    ];
    if !finite(&numbers)
        || !finite(&c.goal)
        || !finite(&c.start)
        || !finite(&c.stroke)
        || !finite(c.base_joints.as_flattened())
        || !finite(c.platform_joints.as_flattened())
        || !finite(&c.length_offsets)
    {
        return Err(NswristError::NotFinite);
    }
    let v = |a: [f64; 3]| Vector3::from(a);
    let geometry = Geometry::new(
        [v(c.base_joints[0]), v(c.base_joints[1])],
        [v(c.platform_joints[0]), v(c.platform_joints[1])],
    )
    .and_then(|g| g.with_length_offsets(c.length_offsets))
    .map_err(|_| NswristError::InvalidGeometry)?;
    if c.sample_time <= 0.0 {
        return Err(NswristError::InvalidParameter);
    }
    let method = match c.fk {
        NswristFk::Magnus => Some(FkMethod::Magnus),
        NswristFk::Screw => Some(FkMethod::Screw),
        NswristFk::Predictive => None,
    };
    // The robot's drives and sensor, checked whichever estimator reads them.
    let drive = DriveParams {
        lag: c.actuator_lag,
        delay: c.actuator_delay as usize,
        rate_limit: c.actuator_rate_limit,
    };
    drive
        .validate()
        .map_err(|_| NswristError::InvalidParameter)?;
    if c.sensor_delay as usize > MAX_DELAY {
        return Err(NswristError::InvalidParameter);
    }
    let command = match c.command {
        NswristCommand::Secant => RateCommand::Secant,
        NswristCommand::Tangent => RateCommand::Tangent,
    };
    let actuators =
        Actuators::new(c.stroke, c.max_speed).map_err(|_| NswristError::InvalidParameter)?;
    let spec = settings::controller(settings).map_err(|_| NswristError::InvalidParameter)?;
    let plan = settings::plan(settings).map_err(|_| NswristError::InvalidParameter)?;
    let (start, goal) = (Euler::from_array(c.start), Euler::from_array(c.goal));
    // The law's own bound, else the plan's, else the widest.
    let c_bound = spec
        .workspace_bound()
        .or(plan.map(|p| p.c))
        .unwrap_or(nswrist_control::DEFAULT_WORKSPACE_BOUND);
    let bound = WorkspaceBound::new(c_bound).map_err(|_| NswristError::InvalidParameter)?;
    if !bound.contains(&start) || !bound.contains(&goal) {
        return Err(NswristError::InfeasibleStart);
    }
    let reference = match (&spec, plan) {
        (nswrist_control::ControllerSpec::Tracking(_), Some(p)) => Some(
            p.plan(&start, &goal)
                .map_err(|_| NswristError::InfeasibleStart)?,
        ),
        (nswrist_control::ControllerSpec::Tracking(_), None) => {
            return Err(NswristError::InvalidParameter);
        }
        (_, Some(_)) => return Err(NswristError::InvalidParameter),
        (_, None) => None,
    };
    let mut law = spec
        .build(goal, c.sample_time, reference)
        .map_err(|_| NswristError::InvalidParameter)?;
    law.start(0.0, &start)
        .map_err(|_| NswristError::InfeasibleStart)?;
    let r0 = start.rotation();
    if !actuators.within_stroke(&limb_lengths(&geometry, &r0)) {
        return Err(NswristError::InfeasibleStart);
    }
    let estimator: PoseEstimator = match method {
        // `estimator.*` is the predictive filter's table: refused as the scenario does.
        Some(_) if settings::has_estimator(settings) => {
            return Err(NswristError::InvalidParameter);
        }
        Some(method) => Estimator::new(geometry, r0, method, EstimatorOptions::default())
            .map_err(|_| NswristError::InfeasibleStart)?
            .into(),
        None => {
            let devices = [
                ("sensor_delay", f64::from(c.sensor_delay)),
                ("actuator_lag", c.actuator_lag),
                ("actuator_delay", f64::from(c.actuator_delay)),
                ("actuator_rate_limit", c.actuator_rate_limit),
            ];
            let params = settings::estimator(settings, devices)
                .map_err(|_| NswristError::InvalidParameter)?;
            Predictive::new(geometry, r0, params, c.sample_time)
                .map_err(|_| NswristError::InvalidParameter)?
                .into()
        }
    };
    let cycle = RobotCycle::new(estimator, law, command, actuators, c.sample_time)
        .map_err(|_| NswristError::InvalidParameter)?;
    if c.drive_guard == 0.0 {
        return Ok(cycle);
    }
    if c.sensor_delay > 0 {
        return Err(NswristError::InvalidParameter);
    }
    let guard = DriveGuardParams {
        tolerance: c.drive_guard,
        trip_after: c.drive_guard_after,
        drive: match cycle.estimator().predictive() {
            Some(p) => p.params().drive(),
            None => drive,
        },
    };
    cycle
        .with_drive_guard(guard)
        .map_err(|_| NswristError::InvalidParameter)
}

/// One sample at time `t` (s): the encoder readings (m, zero offsets removed; `None`
/// when they are missing) in, the limb rates to hold until the next sample (m/s) out,
/// with the status.
pub(crate) fn step(
    cycle: &mut Cycle,
    t: f64,
    readings: Option<[f64; 2]>,
) -> Result<([f64; 2], NswristStatus), NswristError> {
    if !t.is_finite() || readings.is_some_and(|r| !finite(&r)) {
        return Err(NswristError::NotFinite);
    }
    // `RobotCycle::step` reads NaN as missing.
    let readings = readings.unwrap_or([f64::NAN; 2]);
    let command = cycle
        .step(t, &Vector2::from(readings))
        .map_err(|e| match e {
            CycleError::Estimator(_) => NswristError::EstimatorFailed,
            CycleError::Controller(_) => NswristError::ControllerFailed,
        })?;
    Ok((
        command.rates.into(),
        NswristStatus {
            estimate: command.estimate.to_array(),
            euler_rates: [command.euler_rates.v1, command.euler_rates.v2],
            stage: i32::from(command.status.stage.unwrap_or(0)),
            speed_saturated: command.saturation.speed,
            stroke_saturated: command.saturation.stroke,
            reading_missing: command.estimator.reading_missing,
            outlier_rejected: command.estimator.outlier_rejected,
            estimate_lost: command.estimator.estimate_lost,
            prediction_only: command.estimator.prediction_only,
            uncertainty: command.estimator.uncertainty,
            drive_fault: command.drive.fault,
            failed_limb: u32::from(command.drive.limb),
            drive_residual: command.drive.residual,
        },
    ))
}

//! The robot-side cycle in safe Rust: readings → incremental FK → controller → rate
//! command → actuator limits. The `extern "C"` layer in `lib.rs` only checks pointers and
//! copies plain data in and out of it.

use nalgebra::{Rotation3, Vector2, Vector3};
use nswrist_control::{
    BoundaryLayerParams, BoundaryLayerSmc, Controller, HierarchicalSmc, RateCommand, SmcParams,
    Z2Star,
};
use nswrist_geometry::{Euler, EulerSinCos, Geometry, WorkspaceBound};
use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths};
use nswrist_model::ChartPoint;
use nswrist_sim::{ActuatorSpec, Actuators};

use crate::{
    NswristCommand, NswristConfig, NswristController, NswristError, NswristFk, NswristStatus,
};

/// The controller a cycle runs: an enum rather than a trait object, so that a step needs
/// no virtual call and the cycle holds no heap pointer but the estimator's geometry.
#[derive(Debug)]
enum Law {
    Smc(HierarchicalSmc),
    BoundaryLayer(BoundaryLayerSmc),
}

impl Law {
    fn get(&mut self) -> &mut dyn Controller {
        match self {
            Self::Smc(c) => c,
            Self::BoundaryLayer(c) => c,
        }
    }
}

/// One robot's cycle.
#[derive(Debug)]
pub(crate) struct Cycle {
    geometry: Geometry,
    estimator: Estimator,
    law: Law,
    command: RateCommand,
    actuators: Actuators,
    ts: f64,
    /// Samples taken so far: the first one uses the known start.
    samples: u64,
}

fn finite(values: &[f64]) -> bool {
    values.iter().all(|x| x.is_finite())
}

impl Cycle {
    /// Validate a configuration and build the cycle at its start pose.
    pub(crate) fn new(c: &NswristConfig) -> Result<Self, NswristError> {
        let numbers = [
            c.c,
            c.z2_star,
            c.k1,
            c.k2,
            c.k3,
            c.k4,
            c.epsilon,
            c.phi,
            c.sample_time,
            c.max_speed,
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
            NswristFk::Magnus => FkMethod::Magnus,
            NswristFk::Screw => FkMethod::Screw,
        };
        let command = match c.command {
            NswristCommand::Exact => RateCommand::Exact,
            NswristCommand::Jacobian => RateCommand::Jacobian,
        };
        let actuators = Actuators::new(&ActuatorSpec {
            stroke: c.stroke,
            max_speed: c.max_speed,
            command,
        })
        .map_err(|_| NswristError::InvalidParameter)?;
        let gains = SmcParams {
            c: c.c,
            // z2* = 0 selects the fastest feasible level, as `z2_star = "auto"` in a scenario.
            z2_star: if c.z2_star == 0.0 {
                Z2Star::Auto
            } else {
                Z2Star::Value(c.z2_star)
            },
            k1: c.k1,
            k2: c.k2,
            k3: c.k3,
            k4: c.k4,
            epsilon: c.epsilon,
        };
        let goal = Euler::from_array(c.goal);
        let start = Euler::from_array(c.start);
        let bound = WorkspaceBound::new(c.c).map_err(|_| NswristError::InvalidParameter)?;
        if !bound.contains(&start) || !bound.contains(&goal) {
            return Err(NswristError::InfeasibleStart);
        }
        let mut law = match c.controller {
            NswristController::HierarchicalSmc => Law::Smc(
                HierarchicalSmc::new(goal, gains, c.sample_time)
                    .map_err(|_| NswristError::InvalidParameter)?,
            ),
            NswristController::BoundaryLayerSmc => Law::BoundaryLayer(
                BoundaryLayerSmc::new(
                    goal,
                    BoundaryLayerParams { gains, phi: c.phi },
                    c.sample_time,
                )
                .map_err(|_| NswristError::InvalidParameter)?,
            ),
        };
        law.get()
            .start(0.0, &start)
            .map_err(|_| NswristError::InfeasibleStart)?;
        let r0 = start.rotation();
        if !actuators.within_stroke(&limb_lengths(&geometry, &r0)) {
            return Err(NswristError::InfeasibleStart);
        }
        let estimator = Estimator::new(geometry.clone(), r0, method, EstimatorOptions::default())
            .map_err(|_| NswristError::InfeasibleStart)?;
        Ok(Self {
            geometry,
            estimator,
            law,
            command,
            actuators,
            ts: c.sample_time,
            samples: 0,
        })
    }

    /// One sample at time `t` (s): the encoder readings (m, zero offsets removed) in, the
    /// limb rates to hold until the next sample (m/s) out, with the status.
    ///
    /// The order and the library calls are the simulator's robot loop
    /// (`nswrist_sim::Simulation::step`), so the rates are the same to the bit. The one
    /// difference is the stroke check: the simulator knows the true lengths, the cycle
    /// uses the readings plus the model's offsets (equal on a calibrated, noiseless wrist).
    pub(crate) fn step(
        &mut self,
        t: f64,
        readings: [f64; 2],
    ) -> Result<([f64; 2], NswristStatus), NswristError> {
        if !t.is_finite() || !finite(&readings) {
            return Err(NswristError::NotFinite);
        }
        let readings = Vector2::from(readings);
        if self.samples > 0 {
            self.estimator
                .update(&readings)
                .map_err(|_| NswristError::EstimatorFailed)?;
        }
        let q = self
            .estimator
            .euler()
            .map_err(|_| NswristError::EstimatorFailed)?;
        let r: Rotation3<f64> = *self.estimator.rotation();
        // sin β̂ and cos β̂ read off the estimate's rotation, for the controller and the
        // rate command, as the simulator's robot loop does.
        let trig = EulerSinCos::from_rotation(&r).ok();
        let point = match &trig {
            Some(trig) => ChartPoint::with_trig(&q, trig.sin[1], trig.cos[1]),
            None => ChartPoint::new(&q),
        }
        .map_err(|_| NswristError::ControllerFailed)?;
        let law = self.law.get();
        let u = law
            .control_at(t, &point)
            .map_err(|_| NswristError::ControllerFailed)?;
        let v = u.to_euler_input_at(&point);
        let stage = law.status().stage.unwrap_or(0);
        let command = self
            .command
            .limb_rates_at(&self.geometry, &r, trig.as_ref(), &q, v, self.ts);
        let [o1, o2] = self.geometry.length_offsets();
        let lengths = readings + Vector2::new(o1, o2);
        let (rates, saturation) = self.actuators.limit(&lengths, &command, self.ts);
        self.samples += 1;
        Ok((
            rates.into(),
            NswristStatus {
                estimate: q.to_array(),
                euler_rates: [v.v1, v.v2],
                stage: i32::from(stage),
                speed_saturated: saturation.speed,
                stroke_saturated: saturation.stroke,
            },
        ))
    }
}

//! The robot-side cycle from the four core crates alone (they build without std):
//! limb-length readings → incremental FK → controller → rate command → actuator limits,
//! all inside [`RobotCycle::step`].
//!
//! `cargo run -p nswrist-control --example robot_cycle` runs the paper's sliding mode from
//! (1, 0.5, 0.1) with ideal actuators (each reading is the last one plus rate · Ts).
use nalgebra::Vector2;
use nswrist_control::{
    Actuators, ControlError, Controller, CycleError, HierarchicalSmc, RateCommand, RobotCycle,
    SmcParams,
};
use nswrist_geometry::{Euler, Geometry};
use nswrist_kinematics::{Estimator, EstimatorOptions, FkMethod, limb_lengths};

/// A robot's cycle at `start`: it knows `geometry`, estimates by `fk`, runs `controller`
/// every `ts` seconds, commands limb rates by `command` within a 0.15–0.60 m stroke at
/// 1 m/s.
pub fn robot<C: Controller>(
    geometry: &Geometry,
    start: &Euler,
    fk: FkMethod,
    command: RateCommand,
    controller: C,
    ts: f64,
) -> Result<RobotCycle<C>, Box<dyn std::error::Error>> {
    let estimator = Estimator::new(
        geometry.clone(),
        start.rotation(),
        fk,
        EstimatorOptions::default(),
    )?;
    let actuators = Actuators::new([0.15, 0.60], 1.0)?;
    Ok(RobotCycle::new(
        estimator, controller, command, actuators, ts,
    )?)
}

/// The limb rates of sample `k` (t = k·Ts) for `readings`.
pub fn command<C: Controller>(
    cycle: &mut RobotCycle<C>,
    k: usize,
    readings: &Vector2<f64>,
) -> Result<Vector2<f64>, CycleError> {
    let t = k as f64 * cycle.sample_time();
    cycle.step(t, readings).map(|c| c.rates)
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (geometry, q0, ts) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1), 1e-3);
    let mut controller = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), ts)?;
    controller
        .start(0.0, &q0)
        .map_err(|e: ControlError| e.to_string())?;
    let mut cycle = robot(
        &geometry,
        &q0,
        FkMethod::Magnus,
        RateCommand::Secant,
        controller,
        ts,
    )?;
    let mut readings = limb_lengths(&geometry, &q0.rotation());
    for k in 0..=10_000 {
        readings += command(&mut cycle, k, &readings)? * ts;
    }
    let q = cycle.estimator().euler()?;
    println!(
        "after 10 s: alpha {:.4}, beta {:.4}, gamma {:.4} rad",
        q.alpha, q.beta, q.gamma
    );
    Ok(())
}

//! The robot-side cycle built from the four core crates alone
//! (`nswrist-control/examples/robot_cycle.rs`) is the simulator's robot loop: fed the same
//! readings, it commands the same limb rates at every sample.
#![allow(clippy::unwrap_used)]

// `main` and the error payloads are the example's, unused here.
#[allow(dead_code)]
#[path = "../../nswrist-control/examples/robot_cycle.rs"]
mod robot_cycle;

use nalgebra::Vector2;
use nswrist_control::{Controller, HierarchicalSmc};
use nswrist_kinematics::{Estimator, EstimatorOptions};
use nswrist_sim::{ControllerSpec, RateCommand, Scenario, Simulation};
use robot_cycle::RobotCycle;

fn compare(command: RateCommand, initial: [f64; 3]) {
    let mut s = Scenario::builtin("robot-smc").unwrap();
    s.actuator.command = command;
    s.initial.euler = initial;
    let (summary, trace) = Simulation::new(&s, true).unwrap().run();
    let ControllerSpec::HierarchicalSmc(params) = s.controller else {
        panic!("robot-smc runs the hierarchical sliding mode");
    };
    let (q0, goal) = (s.initial.to_euler(), s.goal.to_euler());
    let geometry = s.geometry.clone().unwrap_or_default();
    let mut controller = HierarchicalSmc::new(goal, params, s.sample_time).unwrap();
    controller.start(0.0, &q0).unwrap();
    let estimator = Estimator::new(
        geometry.clone(),
        q0.rotation(),
        s.sensor.fk,
        EstimatorOptions::default(),
    )
    .unwrap();
    let mut robot = RobotCycle {
        geometry,
        estimator,
        controller,
        command,
        ts: s.sample_time,
    };
    // The last row is the final state, recorded without a command.
    let rows = &trace.rows[..trace.rows.len() - 1];
    assert!(
        rows.len() >= 20_000,
        "{command:?}: {} rows, {:?}",
        rows.len(),
        summary.stop_detail
    );
    let mut worst = 0.0f64;
    for (k, row) in rows.iter().enumerate() {
        // robot-smc's sensor has no noise, quantisation or offsets: reading = length.
        let readings = Vector2::from(row.lengths);
        let rates = robot.step(k, &readings).unwrap();
        let sim = Vector2::from(row.limb_rates);
        worst = worst.max((rates - sim).amax());
        assert_eq!(
            robot.controller.status().stage,
            Some(row.stage),
            "sample {k}"
        );
    }
    // Same code on the same inputs: bit for bit (no actuator limit acts on robot-smc).
    assert_eq!(worst, 0.0, "{command:?}: largest difference {worst:e} m/s");
}

#[test]
fn example_cycle_matches_the_simulator_sample_for_sample() {
    compare(RateCommand::Exact, [1.0, 0.5, 0.1]);
    // The tangent drifts by O(Ts) from the arc, which from α(0) = c crosses the bound:
    // start inside it.
    compare(RateCommand::Jacobian, [0.9, 0.5, 0.1]);
}

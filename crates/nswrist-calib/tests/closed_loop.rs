//! What calibration buys in the closed loop: `robot-smc-miscalibrated` run with the
//! nominal geometry, and again with the geometry fitted to 300 simulated measurements.
#![allow(clippy::unwrap_used)]

use nswrist_calib::{CalibOptions, Noise, PoseBox, calibrate, synthetic_data};
use nswrist_geometry::Euler;
use nswrist_kinematics::orientation_error;
use nswrist_sim::{RunSummary, Scenario, Simulation, StopReason};

/// The angle, rad, between the final true orientation and the goal.
fn distance_to_goal(s: &RunSummary, goal: [f64; 3]) -> f64 {
    orientation_error(
        &Euler::from_array(s.final_state.euler).rotation(),
        &Euler::from_array(goal).rotation(),
    )
}

#[test]
fn calibration_brings_the_miscalibrated_wrist_ten_times_closer_to_the_goal() {
    let scenario = Scenario::builtin("robot-smc-miscalibrated").unwrap();
    let nominal = scenario.geometry.clone().unwrap_or_default();
    let truth = scenario.true_geometry.clone().unwrap();
    assert_ne!(nominal, truth);

    let data = synthetic_data(&truth, &PoseBox::WORKSPACE, 300, Noise::ISSUE, 7, 1);
    let fit = calibrate(&nominal, &data, &CalibOptions::default()).unwrap();
    assert!(fit.identifiability.warnings.is_empty());
    let mut calibrated = scenario.clone();
    calibrated.geometry = Some(fit.geometry.clone());

    let (before, _) = Simulation::new(&scenario, nswrist_sim::Record::Summary)
        .unwrap()
        .run();
    let (after, _) = Simulation::new(&calibrated, nswrist_sim::Record::Summary)
        .unwrap()
        .run();
    for s in [&before, &after] {
        assert_eq!(
            s.stop_reason,
            StopReason::DurationReached,
            "{:?}",
            s.stop_detail
        );
    }
    let goal = scenario.goal.euler;
    let (d_before, d_after) = (
        distance_to_goal(&before, goal),
        distance_to_goal(&after, goal),
    );
    let (e_before, e_after) = (
        before.metrics.max_estimate_error.unwrap(),
        after.metrics.max_estimate_error.unwrap(),
    );
    println!(
        "nominal: final distance {d_before:.3e} rad, max estimate error {e_before:.3e} rad; \
         calibrated: {d_after:.3e} rad, {e_after:.3e} rad"
    );
    // The numbers quoted in the crate docs (rounded there).
    assert!(d_before > 1e-2, "{d_before}");
    assert!(10.0 * d_after < d_before, "{d_after} vs {d_before}");
    assert!(10.0 * e_after < e_before, "{e_after} vs {e_before}");
}

const OFFSET_GEOMETRY: &str = "base_joints = [[0.1414213562373095, 0.1414213562373095, -0.3], \
    [0.1414213562373095, -0.1414213562373095, -0.3]]\n\
    platform_joints = [[0.10606601717798213, 0.10606601717798213, 0.05], \
    [0.10606601717798213, -0.10606601717798213, 0.05]]\n\
    length_offsets = [0.001, -0.001]\n";

fn robot_smc_with(tables: &str) -> Scenario {
    let text = nswrist_sim::BUILTIN
        .iter()
        .find(|b| b.name == "robot-smc")
        .unwrap()
        .toml;
    Scenario::from_toml_str(&format!("{text}\n{tables}"), "test", &[]).unwrap()
}

#[test]
fn offsets_known_to_the_model_cancel_and_unknown_ones_do_not() {
    let offsets = OFFSET_GEOMETRY;
    // The encoders read 1 mm short / long; the model knows it: as good as robot-smc.
    let known = robot_smc_with(&format!(
        "[geometry]\n{offsets}\n[true_geometry]\n{offsets}"
    ));
    let (s, _) = Simulation::new(&known, nswrist_sim::Record::Summary)
        .unwrap()
        .run();
    assert!(
        s.metrics.max_estimate_error.unwrap() < 1e-6,
        "{:?}",
        s.metrics
    );
    // The model does not know the offsets: the estimate is off by milliradians.
    let unknown = robot_smc_with(&format!("[true_geometry]\n{offsets}"));
    let (s, _) = Simulation::new(&unknown, nswrist_sim::Record::Summary)
        .unwrap()
        .run();
    assert!(
        s.metrics.max_estimate_error.unwrap() > 1e-3,
        "{:?}",
        s.metrics
    );
}

#[test]
fn true_geometry_round_trips_and_is_validated() {
    let scenario = Scenario::builtin("robot-smc-miscalibrated").unwrap();
    let sim = Simulation::new(&scenario, nswrist_sim::Record::Summary).unwrap();
    let text = sim.resolved_scenario().to_toml_string().unwrap();
    assert!(text.contains("[true_geometry]") && text.contains("length_offsets"));
    let again = Scenario::from_toml_str(&text, "resolved", &[]).unwrap();
    assert_eq!(&again, sim.resolved_scenario());
    // Absent: the plant is the model (robot-smc resolves without a true geometry).
    let plain = Scenario::builtin("robot-smc").unwrap();
    assert!(plain.true_geometry.is_none());

    let bad = OFFSET_GEOMETRY.replace("0.001, -0.001", "0.001, 0.5");
    let text = nswrist_sim::BUILTIN
        .iter()
        .find(|b| b.name == "robot-smc")
        .unwrap()
        .toml;
    let e = Scenario::from_toml_str(&format!("{text}\n[true_geometry]\n{bad}"), "bad.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("true_geometry") && e.contains("length_offsets[1]"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1, "{e}");
}

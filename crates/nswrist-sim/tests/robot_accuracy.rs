//! The robot plant's integration error against a reference integration: the limb rates
//! of whole robot runs replayed through the plant at the scenarios' own `substeps` and
//! through classical RK4 at 64 substeps a sample.
#![allow(clippy::unwrap_used)]

use nalgebra::{Rotation3, Vector2};
use nswrist_kinematics::orientation_error;
use nswrist_sim::{BUILTIN, Disturbance, RobotPlant, Scenario, Simulation};

/// Substeps of the reference integration.
const REFERENCE_SUBSTEPS: usize = 64;

/// Local error: the largest angle between one sample integrated with `substeps` and
/// with the reference, both from the reference state. Global error: the largest angle
/// between the two integrations run open loop through the whole run.
fn replay_errors(name: &str, substeps: Option<usize>) -> (usize, f64, f64) {
    let text = BUILTIN.iter().find(|b| b.name == name).unwrap().toml;
    let scenario = Scenario::from_toml_str(text, name, &[]).unwrap();
    let (_, trace) = Simulation::new(&scenario, nswrist_sim::Record::Trace)
        .unwrap()
        .run();
    let geometry = scenario
        .true_geometry
        .clone()
        .or(scenario.geometry.clone())
        .unwrap_or_default();
    let disturbance = Disturbance::new(&scenario.disturbance).unwrap();
    let ts = scenario.sample_time;
    let start: Rotation3<f64> = scenario.initial.to_euler().rotation();
    let plant = |rotation| RobotPlant {
        geometry: geometry.clone(),
        rotation,
    };
    let (mut fast, mut reference) = (plant(start), plant(start));
    let (mut local, mut global) = (0.0f64, 0.0f64);
    for (k, row) in trace.rows.iter().enumerate().take(trace.rows.len() - 1) {
        let t = k as f64 * ts;
        let rates = Vector2::from(row.limb_rates);
        let n = substeps.unwrap_or(scenario.substeps);
        let mut one = plant(reference.rotation);
        one.advance(t, ts / n as f64, n, &rates, &disturbance)
            .unwrap();
        fast.advance(t, ts / n as f64, n, &rates, &disturbance)
            .unwrap();
        let m = REFERENCE_SUBSTEPS;
        reference
            .advance(t, ts / m as f64, m, &rates, &disturbance)
            .unwrap();
        local = local.max(orientation_error(&one.rotation, &reference.rotation));
        global = global.max(orientation_error(&fast.rotation, &reference.rotation));
    }
    (substeps.unwrap_or(scenario.substeps), local, global)
}

/// The stated accuracy of the robot plant at the built-in scenarios' settings.
/// Measured: at most 1.6e-15 rad a sample and 1.8e-13 rad over a run at
/// `substeps = 1` (4 substeps: 6.9e-16 and 1.5e-14). One step a sample takes the
/// disturbance's step angle by series (`sample_disturbances`), the reference by libm.
const LOCAL_BOUND: f64 = 1e-14;
const GLOBAL_BOUND: f64 = 1e-12;

#[test]
fn robot_plant_error_against_rk4_at_64_substeps() {
    for name in ["robot-smc", "robot-smc-miscalibrated", "robot-plan-track"] {
        let (substeps, local, global) = replay_errors(name, None);
        println!("{name}: substeps {substeps}, local {local:e} rad, global {global:e} rad");
        assert_eq!(substeps, 1, "{name}");
        assert!(local <= LOCAL_BOUND, "{name}: local error {local:e} rad");
        assert!(
            global <= GLOBAL_BOUND,
            "{name}: global error {global:e} rad"
        );
    }
}

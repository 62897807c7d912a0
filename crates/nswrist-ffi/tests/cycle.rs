//! The C API against the simulator: the same limb rates at every sample. (The C program in `tests/c/` checks the same from C.)
#![allow(clippy::unwrap_used, clippy::undocumented_unsafe_blocks)]

use nswrist_ffi::{
    NswristCommand, NswristConfig, NswristCycle, NswristError, NswristFk, NswristStatus,
    nswrist_cycle_free, nswrist_cycle_new, nswrist_cycle_step,
};
use nswrist_sim::{Scenario, Simulation};

fn new_cycle(config: &NswristConfig) -> *mut NswristCycle {
    let mut cycle = std::ptr::null_mut();
    // SAFETY: valid pointers.
    assert_eq!(
        unsafe { nswrist_cycle_new(config, &mut cycle) },
        NswristError::Ok
    );
    cycle
}

fn step(cycle: *mut NswristCycle, t: f64, d: [f64; 2]) -> ([f64; 2], NswristStatus) {
    let mut rates = [0.0; 2];
    let mut status = NswristStatus::default();
    // SAFETY: a live cycle and valid arrays.
    let e = unsafe { nswrist_cycle_step(cycle, t, d.as_ptr(), rates.as_mut_ptr(), &mut status) };
    assert_eq!(e, NswristError::Ok, "t = {t}");
    (rates, status)
}

/// robot-smc with `overrides`, and the cycle configuration that matches it.
fn replay_matches(overrides: &[(&str, &str)], fk: NswristFk, command: NswristCommand) {
    let overrides: Vec<(String, String)> = overrides
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let text = include_str!("../../nswrist-sim/scenarios/robot-smc.toml");
    let scenario = Scenario::from_toml_str(text, "robot-smc", &overrides).unwrap();
    let (summary, trace) = Simulation::new(&scenario, true).unwrap().run();
    assert_eq!(summary.stop_reason.as_str(), "duration-reached");
    let config = NswristConfig {
        fk,
        command,
        ..NswristConfig::default()
    };
    let cycle = new_cycle(&config);
    let mut worst = 0.0f64;
    for row in &trace.rows {
        let (rates, status) = step(cycle, row.t, row.lengths);
        for (r, want) in rates.iter().zip(row.limb_rates) {
            worst = worst.max((r - want).abs());
        }
        assert_eq!(status.estimate, row.estimate, "t = {}", row.t);
        assert_eq!(
            status.stage,
            i32::from(row.stage),
            "t = {} {overrides:?}",
            row.t
        );
        assert_eq!(status.euler_rates, row.v);
    }
    // SAFETY: from nswrist_cycle_new.
    unsafe { nswrist_cycle_free(cycle) };
    assert!(trace.rows.len() == 20_001 && worst <= 1e-12, "{worst}");
}

#[test]
fn the_cycle_commands_the_simulators_limb_rates() {
    replay_matches(&[], NswristFk::Magnus, NswristCommand::Exact);
    replay_matches(
        &[("sensor.fk", "screw")],
        NswristFk::Screw,
        NswristCommand::Exact,
    );
}

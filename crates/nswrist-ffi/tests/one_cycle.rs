//! One robot cycle, three front ends: the simulator's robot plant, the C ABI and
//! `nswrist-control/examples/robot_cycle.rs` all call `nswrist_control::RobotCycle::step`,
//! so fed the simulator's readings they command the simulator's limb rates to the bit,
//! for every law of `nswrist-control`. (The C program in `tests/c/` checks the same from
//! C.)
#![allow(clippy::unwrap_used, clippy::undocumented_unsafe_blocks)]

// `main` is the example's, unused here.
#[allow(dead_code)]
#[path = "../../nswrist-control/examples/robot_cycle.rs"]
mod robot_cycle;

use std::ffi::CString;

use nalgebra::Vector2;
use nswrist_control::{Controller, ControllerSpec, names};
use nswrist_ffi::{
    NswristCommand, NswristConfig, NswristCycle, NswristError, NswristFk, NswristStatus,
    nswrist_config_set, nswrist_config_set_text, nswrist_cycle_free, nswrist_cycle_new,
    nswrist_cycle_step,
};
use nswrist_sim::{Record, Scenario, Simulation, build_controller};

fn set(config: &mut NswristConfig, key: &str, value: f64) {
    let key = CString::new(key).unwrap();
    assert_eq!(
        unsafe { nswrist_config_set(config, key.as_ptr(), value) },
        NswristError::Ok
    );
}

fn set_text(config: &mut NswristConfig, key: &str, text: &str) {
    let (key, text) = (CString::new(key).unwrap(), CString::new(text).unwrap());
    assert_eq!(
        unsafe { nswrist_config_set_text(config, key.as_ptr(), text.as_ptr()) },
        NswristError::Ok
    );
}

/// The C configuration of a robot scenario: its pose, sample time, sensor, actuators, and
/// its `[controller]` and `[plan]` tables key by key, as a C program would set them.
fn config_of(s: &Scenario) -> NswristConfig {
    let mut c = NswristConfig {
        start: s.initial.euler,
        goal: s.goal.euler,
        sample_time: s.sample_time,
        fk: match s.sensor.fk.fk_method() {
            Some(nswrist_kinematics::FkMethod::Magnus) => NswristFk::Magnus,
            Some(nswrist_kinematics::FkMethod::Screw) => NswristFk::Screw,
            None => panic!("the C ABI has no predictive estimator yet"),
        },
        command: match s.actuator.command {
            nswrist_sim::RateCommand::Exact => NswristCommand::Exact,
            nswrist_sim::RateCommand::Jacobian => NswristCommand::Jacobian,
        },
        stroke: s.actuator.stroke,
        max_speed: s.actuator.max_speed,
        ..NswristConfig::default()
    };
    let table: toml::Table = toml::from_str(&s.to_toml_string().unwrap()).unwrap();
    for section in ["controller", "plan"] {
        let Some(t) = table.get(section).and_then(toml::Value::as_table) else {
            continue;
        };
        for (key, value) in t {
            let key = format!("{section}.{key}");
            match value {
                toml::Value::Float(x) => set(&mut c, &key, *x),
                toml::Value::Integer(i) => set(&mut c, &key, *i as f64),
                toml::Value::String(text) => set_text(&mut c, &key, text),
                toml::Value::Array(items) => {
                    for (i, x) in items.iter().enumerate() {
                        set(&mut c, &format!("{key}[{i}]"), x.as_float().unwrap());
                    }
                }
                other => panic!("{key} = {other}"),
            }
        }
    }
    c
}

fn ffi_step(cycle: *mut NswristCycle, t: f64, d: [f64; 2]) -> ([f64; 2], NswristStatus) {
    let mut rates = [0.0; 2];
    let mut status = NswristStatus::default();
    let e = unsafe { nswrist_cycle_step(cycle, t, d.as_ptr(), rates.as_mut_ptr(), &mut status) };
    assert_eq!(e, NswristError::Ok, "t = {t}");
    (rates, status)
}

/// The scenario's trace against the C ABI and the example, sample by sample; returns the
/// number of samples compared.
fn three_front_ends_agree(name: &str, overrides: &[(&str, &str)]) -> usize {
    let text = nswrist_sim::BUILTIN.iter().find(|b| b.0 == name).unwrap().2;
    let overrides: Vec<(String, String)> = overrides
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let s = Scenario::from_toml_str(text, name, &overrides).unwrap();
    let (summary, trace) = Simulation::new(&s, Record::Trace).unwrap().run();
    assert_eq!(
        summary.stop_reason.as_str(),
        "duration-reached",
        "{name} {overrides:?}"
    );

    let config = config_of(&s);
    let mut cycle = std::ptr::null_mut();
    assert_eq!(
        unsafe { nswrist_cycle_new(&config, &mut cycle) },
        NswristError::Ok,
        "{name} {overrides:?}"
    );

    let geometry = s.geometry.clone().unwrap_or_default();
    let q0 = s.initial.to_euler();
    let mut law = build_controller(&s).unwrap();
    law.start(0.0, &q0).unwrap();
    let mut example = robot_cycle::robot(
        &geometry,
        &q0,
        s.sensor.fk.fk_method().unwrap(),
        s.actuator.command,
        law,
        s.sample_time,
    )
    .unwrap();

    // The last row is the final state, recorded without a command.
    let rows = &trace.rows[..trace.rows.len() - 1];
    for (k, row) in rows.iter().enumerate() {
        // These scenarios' sensors have no noise, quantisation or offsets.
        let (rates, status) = ffi_step(cycle, row.t, row.lengths);
        let readings = Vector2::from(row.lengths);
        let from_example = robot_cycle::command(&mut example, k, &readings).unwrap();
        let what = format!("{name} {overrides:?} sample {k}");
        assert_eq!(rates, row.limb_rates, "C ABI, {what}");
        assert_eq!(
            <[f64; 2]>::from(from_example),
            row.limb_rates,
            "example, {what}"
        );
        assert_eq!(status.estimate, row.estimate, "{what}");
        assert_eq!(status.euler_rates, row.v, "{what}");
        assert_eq!(status.stage, i32::from(row.stage), "{what}");
    }
    unsafe { nswrist_cycle_free(cycle) };
    rows.len()
}

#[test]
fn the_simulator_the_c_abi_and_the_example_command_the_same_rates_for_every_law() {
    let mut kinds = Vec::new();
    for kind in ControllerSpec::KINDS {
        let samples = match kind {
            names::TRACKING => three_front_ends_agree("robot-plan-track", &[]),
            // The errata's start, which no single pass reaches.
            names::MULTI_PASS_SMC => three_front_ends_agree(
                "robot-smc",
                &[
                    ("controller.kind", kind),
                    ("initial.euler", "[0.0, 0.0, 0.9]"),
                ],
            ),
            _ => three_front_ends_agree("robot-smc", &[("controller.kind", kind)]),
        };
        assert!(samples >= 6000, "{kind}: {samples}");
        kinds.push(kind);
    }
    assert_eq!(kinds, names::ALL);
}

#[test]
fn the_same_with_the_screw_fk_and_the_tangent_command() {
    three_front_ends_agree("robot-smc", &[("sensor.fk", "screw")]);
    // From the paper's start α(0) = c: the tangent, taken at the middle of the held arc,
    // no longer crosses the bound.
    three_front_ends_agree("robot-smc", &[("actuator.command", "jacobian")]);
}

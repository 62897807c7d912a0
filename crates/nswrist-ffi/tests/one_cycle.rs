//! One robot cycle, three front ends: the simulator's robot plant, the C ABI and
//! `nswrist-control/examples/robot_cycle.rs` all call `nswrist_control::RobotCycle::step`,
//! so fed the simulator's readings they command the simulator's limb rates to the bit,
//! for every law of `nswrist-control`, and the C ABI does with the predictive estimator
//! through dropouts and imperfect drives, with the simulator's fault flags. (The C
//! program in `tests/c/` checks the same from C.)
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
    nswrist_cycle_step, nswrist_cycle_step_missing,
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
            None => NswristFk::Predictive,
        },
        command: match s.actuator.command {
            nswrist_sim::RateCommand::Secant => NswristCommand::Secant,
            nswrist_sim::RateCommand::Tangent => NswristCommand::Tangent,
        },
        stroke: s.actuator.stroke,
        max_speed: s.actuator.max_speed,
        actuator_lag: s.actuator.lag,
        actuator_rate_limit: s.actuator.rate_limit,
        actuator_delay: s.actuator.delay as u32,
        sensor_delay: s.sensor.delay as u32,
        drive_guard: s.actuator.guard,
        drive_guard_after: s.actuator.guard_after,
        ..NswristConfig::default()
    };
    // The resolved scenario: its `[estimator]` table has every value explicit.
    let resolved = Simulation::new(s, Record::Summary)
        .unwrap()
        .resolved_scenario()
        .to_toml_string()
        .unwrap();
    let table: toml::Table = toml::from_str(&resolved).unwrap();
    let predictive = c.fk == NswristFk::Predictive;
    let sections: &[&str] = if predictive {
        &["controller", "plan", "estimator"]
    } else {
        &["controller", "plan"]
    };
    for &section in sections {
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

/// One sample through the C ABI; `None`: the readings are missing.
fn ffi_step(cycle: *mut NswristCycle, t: f64, d: Option<[f64; 2]>) -> ([f64; 2], NswristStatus) {
    let mut rates = [0.0; 2];
    let mut status = NswristStatus::default();
    let e = match d {
        Some(d) => unsafe {
            nswrist_cycle_step(cycle, t, d.as_ptr(), rates.as_mut_ptr(), &mut status)
        },
        None => unsafe { nswrist_cycle_step_missing(cycle, t, rates.as_mut_ptr(), &mut status) },
    };
    assert_eq!(e, NswristError::Ok, "t = {t}");
    (rates, status)
}

/// The scenario's trace against the C ABI and the example, sample by sample; returns the
/// number of samples compared.
fn three_front_ends_agree(name: &str, overrides: &[(&str, &str)]) -> usize {
    let text = nswrist_sim::BUILTIN
        .iter()
        .find(|b| b.name == name)
        .unwrap()
        .toml;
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
    // The example runs the incremental FK only, without a drive-fault guard.
    let guarded = s.actuator.guard != 0.0;
    let mut example = s.sensor.fk.fk_method().filter(|_| !guarded).map(|method| {
        robot_cycle::robot(
            &geometry,
            &q0,
            method,
            s.actuator.command,
            law,
            s.sample_time,
        )
        .unwrap()
    });

    // The last row is the final state, recorded without a command.
    let rows = &trace.rows[..trace.rows.len() - 1];
    for (k, row) in rows.iter().enumerate() {
        // These scenarios' sensors have no noise, quantisation, offsets or delay: the
        // readings are the true lengths, or missing.
        let flags = row.estimation;
        let readings = (!flags.reading_missing).then_some(row.lengths);
        let (rates, status) = ffi_step(cycle, row.t, readings);
        let what = format!("{name} {overrides:?} sample {k}");
        assert_eq!(rates, row.limb_rates, "C ABI, {what}");
        if let Some(example) = example.as_mut() {
            let readings = Vector2::from(row.lengths);
            let from_example = robot_cycle::command(example, k, &readings).unwrap();
            assert_eq!(
                <[f64; 2]>::from(from_example),
                row.limb_rates,
                "example, {what}"
            );
        }
        assert_eq!(status.estimate, row.estimate, "{what}");
        assert_eq!(status.euler_rates, row.v, "{what}");
        assert_eq!(status.stage, i32::from(row.stage), "{what}");
        let got = (
            status.reading_missing,
            status.outlier_rejected,
            status.prediction_only,
            status.estimate_lost,
            status.uncertainty,
        );
        let want = (
            flags.reading_missing,
            flags.outlier_rejected,
            flags.prediction_only,
            flags.estimate_lost,
            flags.uncertainty,
        );
        assert_eq!(got, want, "fault flags, {what}");
        let drive = (
            status.drive_fault,
            status.failed_limb,
            status.drive_residual,
        );
        let want = (
            row.drive.fault,
            u32::from(row.drive.limb),
            row.drive.residual,
        );
        assert_eq!(drive, want, "drive guard, {what}");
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
    three_front_ends_agree("robot-smc", &[("actuator.command", "tangent")]);
}

/// The predictive estimator through the simulator's dropouts (bursts of up to 20
/// samples) on drives with a lag, a delay and a rate limit: the C ABI, given the true
/// lengths where the simulator's sensor read and told the others are missing, commands
/// the simulator's rates and reports its flags, sample by sample.
#[test]
fn the_same_with_the_predictive_estimator_through_dropouts_and_imperfect_drives() {
    let dropouts = [
        ("sensor.fk", "predictive"),
        ("sensor.dropout", "0.01"),
        ("sensor.dropout_burst", "20"),
        ("duration", "8"),
    ];
    three_front_ends_agree("robot-smc", &dropouts);
    let drives = [
        ("sensor.fk", "predictive"),
        ("sensor.dropout", "0.005"),
        ("sensor.dropout_burst", "5"),
        ("actuator.lag", "0.0005"),
        ("actuator.delay", "1"),
        ("actuator.rate_limit", "20"),
        ("duration", "8"),
    ];
    three_front_ends_agree("robot-smc", &drives);
}

/// A limb stuck for 50 ms under the drive-fault guard, with either estimator: the C ABI
/// holds the other limb where the simulator does and reports the same status.
#[test]
fn the_same_with_a_stuck_limb_under_the_drive_guard() {
    for fk in ["magnus", "predictive"] {
        let stuck = [
            ("sensor.fk", fk),
            ("fault.stuck_limb", "1"),
            ("fault.stuck_from", "0.5"),
            ("fault.stuck_until", "0.55"),
            ("actuator.guard", "1e-5"),
            ("duration", "2"),
        ];
        three_front_ends_agree("robot-smc", &stuck);
        // Not vacuous: the guard held the drives for the stuck time, to two samples.
        let overrides: Vec<_> = stuck
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        let s = Scenario::load("robot-smc", &overrides).unwrap().0;
        let (summary, _) = Simulation::new(&s, Record::Summary).unwrap().run();
        let held = summary.metrics.drive_fault_time.unwrap();
        assert!((held - 0.05).abs() <= 2.5e-3, "{fk}: {held}");
    }
}

/// A change of a configuration.
type Edit = fn(&mut NswristConfig);

/// The defaults of the new fields are today's cycle: a configuration with them left at
/// zero commands what it did before they existed (the replay above with the incremental
/// FK), and bad values of them are refused by code.
#[test]
fn the_drive_fields_are_checked() {
    let good = NswristConfig::default();
    assert_eq!(
        (
            good.actuator_lag,
            good.actuator_rate_limit,
            good.actuator_delay,
            good.sensor_delay
        ),
        (0.0, 0.0, 0, 0)
    );
    assert_eq!((good.drive_guard, good.drive_guard_after), (0.0, 2));
    let cases: [(Edit, NswristError); 10] = [
        (|c| c.actuator_lag = -1e-3, NswristError::InvalidParameter),
        (|c| c.actuator_lag = f64::NAN, NswristError::NotFinite),
        (
            |c| c.actuator_rate_limit = f64::INFINITY,
            NswristError::NotFinite,
        ),
        (|c| c.actuator_delay = 33, NswristError::InvalidParameter),
        (|c| c.sensor_delay = 33, NswristError::InvalidParameter),
        (|c| c.drive_guard = -1e-5, NswristError::InvalidParameter),
        (|c| c.drive_guard = f64::NAN, NswristError::NotFinite),
        (
            |c| {
                c.drive_guard = 1e-5;
                c.drive_guard_after = 0;
            },
            NswristError::InvalidParameter,
        ),
        // The guard compares each reading with the sample just past.
        (
            |c| {
                c.drive_guard = 1e-5;
                c.sensor_delay = 1;
            },
            NswristError::InvalidParameter,
        ),
        // The estimator's table without the predictive estimator.
        (
            |c| set(c, "estimator.lost_bound", 0.01),
            NswristError::InvalidParameter,
        ),
    ];
    for (i, (edit, want)) in cases.iter().enumerate() {
        let mut c = good;
        edit(&mut c);
        let mut cycle = std::ptr::null_mut();
        assert_eq!(
            unsafe { nswrist_cycle_new(&c, &mut cycle) },
            *want,
            "case {i}"
        );
        assert!(cycle.is_null());
    }
    let mut c = NswristConfig {
        fk: NswristFk::Predictive,
        ..good
    };
    for (key, value) in [
        ("estimator.lost_bound", 2.0),
        ("estimator.max_rejections", 1.5),
        ("estimator.length_std", 0.0),
    ] {
        let mut bad = c;
        set(&mut bad, key, value);
        let mut cycle = std::ptr::null_mut();
        assert_eq!(
            unsafe { nswrist_cycle_new(&bad, &mut cycle) },
            NswristError::InvalidParameter,
            "{key} = {value}"
        );
    }
    set(&mut c, "estimator.lost_bound", 0.01);
    let mut cycle = std::ptr::null_mut();
    assert_eq!(
        unsafe { nswrist_cycle_new(&c, &mut cycle) },
        NswristError::Ok
    );
    unsafe { nswrist_cycle_free(cycle) };
}

//! The drive-fault guard as scenario keys (`actuator.guard`, `actuator.guard_after`):
//! every bad value named, its trace columns and summary figure only when it is on, and a
//! stuck limb held for the time it was stuck.
#![allow(clippy::unwrap_used)]

use nswrist_sim::{Record, Scenario, Simulation};

fn load(sets: &[(&str, &str)]) -> Scenario {
    let sets: Vec<(String, String)> = sets
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    Scenario::load("robot-smc", &sets).unwrap().0
}

#[test]
fn bad_guard_settings_name_their_key() {
    let late_model = [
        ("actuator.guard", "1e-5"),
        ("sensor.fk", "predictive"),
        ("estimator.sensor_delay", "1"),
    ];
    let cases: [(&[(&str, &str)], &str); 6] = [
        // The filter's model of late readings is refused by its own key.
        (&late_model, "estimator.sensor_delay"),
        (&[("actuator.guard", "-1e-5")], "actuator.guard"),
        (&[("actuator.guard", "nan")], "actuator.guard"),
        (
            &[("actuator.guard", "1e-5"), ("actuator.guard_after", "0")],
            "actuator.guard_after",
        ),
        // Read only with a guard.
        (&[("actuator.guard_after", "3")], "actuator.guard_after"),
        // The guard compares each reading with the sample just past.
        (
            &[("actuator.guard", "1e-5"), ("sensor.delay", "1")],
            "sensor.delay",
        ),
    ];
    for (sets, key) in cases {
        let e = Simulation::new(&load(sets), Record::Summary).unwrap_err();
        assert_eq!(e.key().as_deref(), Some(key), "{sets:?}: {e}");
    }
}

#[test]
fn the_guard_reports_only_when_on_and_holds_a_stuck_limb() {
    let stuck = [
        ("fault.stuck_limb", "2"),
        ("fault.stuck_from", "1.0"),
        ("fault.stuck_until", "1.05"),
        ("duration", "2"),
    ];
    let (off, trace) = Simulation::new(&load(&stuck), Record::Trace).unwrap().run();
    assert_eq!(off.metrics.drive_fault_time, None);
    assert!(!trace.header().contains("drive_fault"));
    let mut guarded = stuck.to_vec();
    guarded.push(("actuator.guard", "1e-5"));
    let (on, trace) = Simulation::new(&load(&guarded), Record::Trace)
        .unwrap()
        .run();
    assert!(
        trace
            .header()
            .ends_with(",drive_fault,failed_limb,drive_residual")
    );
    let held: Vec<_> = trace.rows.iter().filter(|r| r.drive.fault).collect();
    // The motions from 1.000 s to 1.049 s are stuck: from the reading of the second
    // (1.002 s) to that of the last (1.050 s); the first free motion's reading clears it.
    assert_eq!(
        held.len(),
        49,
        "{:?}",
        held.iter().map(|r| r.t).collect::<Vec<_>>()
    );
    assert!((held[0].t - 1.002).abs() < 1e-9 && (held[48].t - 1.050).abs() < 1e-9);
    assert!(
        held.iter()
            .all(|r| r.drive.limb == 2 && r.limb_rates[0] == 0.0)
    );
    assert!((on.metrics.drive_fault_time.unwrap() - 0.049).abs() < 1e-12);
    // Without a fault nothing is held: the residual stays under the tolerance.
    let quiet = [("actuator.guard", "1e-5"), ("duration", "2")];
    let (_, trace) = Simulation::new(&load(&quiet), Record::Trace).unwrap().run();
    assert!(
        trace
            .rows
            .iter()
            .all(|r| !r.drive.fault && r.drive.residual.abs() < 1e-5)
    );
}

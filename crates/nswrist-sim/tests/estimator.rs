//! The predictive estimator against the incremental FK in whole `robot-smc` runs, for the
//! "Done when" items of issue 27 that a test can hold: a single 1 mm outlier.
#![allow(clippy::unwrap_used)]

use nswrist_sim::{BUILTIN, Record, RunSummary, Scenario, Simulation};

/// `robot-smc` with the `overrides`, run to its end (20 s) without a trace.
fn run(overrides: &[(&str, &str)]) -> RunSummary {
    let text = BUILTIN.iter().find(|b| b.name == "robot-smc").unwrap().toml;
    let overrides: Vec<(String, String)> = overrides
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let scenario = Scenario::from_toml_str(text, "robot-smc", &overrides).unwrap();
    let valid = scenario.validate().unwrap();
    Simulation::from_valid(valid, Record::Summary).run().0
}

/// One reading of limb 1 is 1 mm off at t = 3 s (during S2, the limbs moving). The
/// incremental FK follows it: its estimate jumps by milliradians and, the FK being
/// incremental, keeps part of the jump. The filter's innovation test refuses that one
/// reading, and its error stays below 1e-4 rad (in fact at its outlier-free 1e-7).
#[test]
fn a_single_1_mm_outlier_is_refused_by_the_filter_and_followed_by_the_fk() {
    let outlier = [
        ("fault.outlier_limb", "1"),
        ("fault.outlier_at", "3.0"),
        ("sensor.outlier_size", "1e-3"),
    ];
    let with = |fk: &'static str, noise: &'static str| {
        let mut o = vec![("sensor.fk", fk), ("sensor.noise_std", noise)];
        o.extend(outlier);
        run(&o)
    };
    let error = |s: &RunSummary| s.metrics.max_estimate_error.unwrap();

    // Without noise: the outlier is the only fault.
    let fk_clean = run(&[("sensor.fk", "magnus")]);
    let fk = with("magnus", "0");
    let filter = with("predictive", "0");
    assert!(error(&fk_clean) < 1e-6, "{}", error(&fk_clean));
    assert!(
        error(&fk) > 1e-3,
        "the FK's error {} did not jump",
        error(&fk)
    );
    assert!(
        error(&filter) < 1e-4,
        "the filter's error {}",
        error(&filter)
    );
    let e = filter.metrics.estimation.unwrap();
    assert_eq!(
        (
            e.outliers_rejected,
            e.reacquisitions,
            e.longest_prediction_only
        ),
        (1, 0, 1),
        "{e:?}"
    );
    for s in [&fk, &filter] {
        assert_eq!(s.stop_reason.as_str(), "duration-reached");
        assert!(s.metrics.time_to_converge.is_some(), "{s:?}");
    }

    // With 1 µm of reading noise (the filter then also refuses the odd noisy reading, at
    // its gate's 0.1 % false-alarm rate).
    let fk = with("magnus", "1e-6");
    let filter = with("predictive", "1e-6");
    assert!(
        error(&fk) > 1e-3,
        "the FK's error {} did not jump",
        error(&fk)
    );
    assert!(
        error(&filter) < 1e-4,
        "the filter's error {}",
        error(&filter)
    );
    assert!(filter.metrics.estimation.unwrap().outliers_rejected >= 1);
    assert!(filter.metrics.time_to_converge.is_some());
}

/// The limb-rate commands take effect 2 samples late (`actuator.delay = 2`). From the
/// paper's start α = c, on the workspace bound, the plain hierarchical law on the Magnus
/// FK computes each command for a pose the wrist has left by the time it acts, and α
/// crosses c within 4 ms. The filter with the delay in its drive model reads the pose at
/// which the command takes effect (a Smith predictor) and the run converges as fast as
/// without a delay; the same filter told of no delay leaves the workspace like the FK.
#[test]
fn a_two_sample_drive_delay_is_survived_only_with_the_prediction() {
    let delayed = |fk: &'static str, model: Option<&'static str>| {
        let mut o = vec![("sensor.fk", fk), ("actuator.delay", "2")];
        if let Some(m) = model {
            o.push(("estimator.actuator_delay", m));
        }
        run(&o)
    };
    let plain = delayed("magnus", None);
    assert_eq!(plain.stop_reason.as_str(), "left-workspace", "{plain:?}");
    assert!(plain.t_end < 0.01, "{}", plain.t_end);
    let unmodelled = delayed("predictive", Some("0"));
    assert_eq!(unmodelled.stop_reason.as_str(), "left-workspace");

    let predicted = delayed("predictive", None);
    let undelayed = run(&[("sensor.fk", "predictive")]);
    assert_eq!(predicted.stop_reason.as_str(), "duration-reached");
    let (with, without) = (
        predicted.metrics.time_to_converge.unwrap(),
        undelayed.metrics.time_to_converge.unwrap(),
    );
    // The loop is the delay-free one shifted by the delay (2 ms), and the same law.
    assert!((with - without).abs() < 0.01, "{with} vs {without}");
    assert!(predicted.metrics.max_estimate_error.unwrap() < 1e-6);
}

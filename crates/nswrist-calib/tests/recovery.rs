//! Recovery of a perturbed wrist from synthetic measurements, the identifiability
//! report, and the refusals.
#![allow(clippy::unwrap_used)]

use nswrist_calib::{
    CalibError, CalibOptions, MIN_POSES, Measurement, Noise, PARAMETER_NAMES, PoseBox, calibrate,
    parameters, perturbed_geometry, recovery_trial, synthetic_data,
};
use nswrist_geometry::{Euler, Geometry};

/// The issue's case: joints about 4 mm off, offsets about 1 mm, 300 poses spread over
/// |α|, |β|, |γ| ≤ 1 rad, 1e-5 m reading noise and 1e-4 rad angle noise.
#[test]
fn recovers_every_parameter_within_0_2_mm_and_the_residual_falls_to_the_noise() {
    let nominal = Geometry::default();
    let truth = perturbed_geometry(&nominal, 4e-3, 1e-3, 2024, 0).unwrap();
    let true_p = parameters(&truth);
    let nominal_p = parameters(&nominal);
    let moved = true_p
        .iter()
        .zip(&nominal_p)
        .take(12)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(moved > 3e-3, "the wrist must really be off: {moved}");

    let data = synthetic_data(&truth, &PoseBox::WORKSPACE, 300, Noise::ISSUE, 2024, 1);
    let fit = calibrate(&nominal, &data, &CalibOptions::default()).unwrap();
    for (j, name) in PARAMETER_NAMES.iter().enumerate() {
        let error = fit.parameters[j] - true_p[j];
        assert!(error.abs() < 2e-4, "{name}: off by {error:e} m");
        // The reported std explains the error (|z| < 4.5 for 14 normal draws).
        let z = error / fit.identifiability.std[j];
        assert!(z.abs() < 4.5, "{name}: {error:e} m is {z} std");
    }
    // Millimetres before; after, the noise level: readings 1e-5 m plus the angle noise
    // through a lever of about 0.15 m (≈ 1.5e-5 m).
    assert!(
        fit.rms_residual_nominal > 1e-3,
        "{}",
        fit.rms_residual_nominal
    );
    assert!(
        fit.rms_residual > 1e-5 && fit.rms_residual < 2.5e-5,
        "{}",
        fit.rms_residual
    );
    assert!(fit.identifiability.warnings.is_empty());
    assert!(fit.identifiability.condition < 300.0);
    // The fitted geometry is the one in the file form, offsets included.
    let again = nswrist_sim::geometry_from_toml_str(
        &nswrist_sim::geometry_to_toml_string(&fit.geometry),
        "fit",
    )
    .unwrap();
    assert_eq!(parameters(&again).to_vec(), fit.parameters);
}

#[test]
fn noiseless_data_is_fitted_to_round_off() {
    let nominal = Geometry::default();
    let truth = perturbed_geometry(&nominal, 4e-3, 1e-3, 5, 0).unwrap();
    let quiet = Noise {
        reading_std: 0.0,
        angle_std: 0.0,
    };
    let data = synthetic_data(&truth, &PoseBox::WORKSPACE, 40, quiet, 5, 1);
    let fit = calibrate(&nominal, &data, &CalibOptions::default()).unwrap();
    let true_p = parameters(&truth);
    for j in 0..14 {
        assert!(
            (fit.parameters[j] - true_p[j]).abs() < 1e-12,
            "{}",
            PARAMETER_NAMES[j]
        );
    }
    assert!(fit.rms_residual < 1e-14);
    // Full rank without any gauge: the poses are measured in the base frame and the
    // platform frame, which fixes both.
    assert!(fit.identifiability.condition < 1e3);
}

#[test]
fn a_small_patch_of_the_workspace_is_flagged_and_a_spread_is_not() {
    let nominal = Geometry::default();
    let truth = perturbed_geometry(&nominal, 4e-3, 1e-3, 11, 0).unwrap();
    let patch = PoseBox {
        centre: [0.3, 0.2, 0.1],
        half_width: [0.05; 3],
    };
    let data = synthetic_data(&truth, &patch, 300, Noise::ISSUE, 11, 1);
    let fit = calibrate(&nominal, &data, &CalibOptions::default()).unwrap();
    let warnings = &fit.identifiability.warnings;
    assert!(!warnings.is_empty());
    // The weakest direction: an encoder offset against the height of its base joint
    // (both lengthen the limb alike when the limb barely turns).
    let weakest = &warnings[0];
    let names: Vec<&str> = weakest.components.iter().map(|c| c.parameter).collect();
    assert!(
        names.iter().any(|n| n.starts_with("length_offsets"))
            && names
                .iter()
                .any(|n| n.starts_with("base_joints") && n.ends_with("[2]")),
        "{weakest}"
    );
    assert!(weakest.condition > 1e3 && weakest.std > 1e-3, "{weakest}");
    assert!(weakest.to_string().contains("cannot separate"));
    // Every weak direction is listed, weakest first.
    assert!(
        warnings
            .windows(2)
            .all(|w| w[0].singular_value <= w[1].singular_value)
    );

    let spread = synthetic_data(&truth, &PoseBox::WORKSPACE, 300, Noise::ISSUE, 11, 1);
    let fit = calibrate(&nominal, &spread, &CalibOptions::default()).unwrap();
    assert!(
        fit.identifiability.warnings.is_empty(),
        "{:?}",
        fit.identifiability.warnings
    );
}

#[test]
fn the_reported_std_matches_the_scatter_over_trials() {
    // 16 independent trials: the normalised errors (fitted − true)/std are about N(0, 1),
    // so their rms over 224 values lies in [0.8, 1.25] (≈ ±5 standard errors).
    let mut z2 = Vec::new();
    for trial in 0..16 {
        let t = recovery_trial(99, trial, Noise::ISSUE).unwrap();
        assert!(t.max_abs_error < 3e-4, "trial {trial}: {}", t.max_abs_error);
        assert_eq!(t.warnings, 0);
        z2.extend(t.normalized_errors.iter().map(|z| z * z));
    }
    let rms = (z2.iter().sum::<f64>() / z2.len() as f64).sqrt();
    assert!((0.8..1.25).contains(&rms), "rms normalised error {rms}");
}

#[test]
fn recovery_trials_are_deterministic_and_independent() {
    let a = recovery_trial(3, 4, Noise::ISSUE).unwrap();
    assert_eq!(a, recovery_trial(3, 4, Noise::ISSUE).unwrap());
    let b = recovery_trial(3, 5, Noise::ISSUE).unwrap();
    assert_ne!(a.errors, b.errors);
    let json = serde_json::to_value(&a).unwrap();
    assert_eq!(json["normalized_errors"].as_array().unwrap().len(), 14);
}

fn good_data() -> Vec<Measurement> {
    synthetic_data(
        &Geometry::default(),
        &PoseBox::WORKSPACE,
        20,
        Noise::ISSUE,
        1,
        0,
    )
}

#[test]
fn bad_data_is_refused_naming_the_row() {
    let g = Geometry::default();
    let o = CalibOptions::default();
    let data = good_data();
    assert_eq!(
        calibrate(&g, &data[..MIN_POSES - 1], &o).unwrap_err(),
        CalibError::TooFewPoses {
            found: MIN_POSES - 1,
            min: MIN_POSES
        }
    );
    let mut d = data.clone();
    d[3].readings[1] = f64::NAN;
    let e = calibrate(&g, &d, &o).unwrap_err();
    assert_eq!(
        e,
        CalibError::NonFinite {
            row: 3,
            field: "d2"
        }
    );
    assert_eq!(e.row(), Some(3));
    let mut d = data.clone();
    d[5].euler = Euler::new(0.1, 1.55, 0.0);
    assert!(matches!(
        calibrate(&g, &d, &o).unwrap_err(),
        CalibError::OutsideWorkspace { row: 5, .. }
    ));
    let mut d = data.clone();
    d[6].readings.swap(0, 1);
    d[6].readings[0] += 0.2;
    assert!(matches!(
        calibrate(&g, &d, &o).unwrap_err(),
        CalibError::ImplausibleReading {
            row: 6,
            limb: 1,
            ..
        }
    ));
    let e = calibrate(
        &g,
        &data,
        &CalibOptions {
            workspace_bound: 2.0,
            ..o
        },
    )
    .unwrap_err();
    assert!(matches!(
        e,
        CalibError::InvalidOption {
            option: "workspace_bound",
            ..
        }
    ));
}

#[test]
fn data_from_another_wrist_diverge_or_fail_instead_of_fitting_garbage() {
    // Readings of a wrist whose base joints sit 4 cm lower, with a tight correction
    // bound: the fit must refuse, naming the parameter that ran away.
    let g = Geometry::default();
    let mut p = parameters(&g);
    p[2] -= 0.04;
    p[5] -= 0.04;
    let other = nswrist_calib::geometry(&p).unwrap();
    let data = synthetic_data(&other, &PoseBox::WORKSPACE, 50, Noise::ISSUE, 2, 0);
    let options = CalibOptions {
        max_correction: 0.01,
        ..CalibOptions::default()
    };
    match calibrate(&g, &data, &options).unwrap_err() {
        CalibError::Diverged { change, max, .. } => assert!(change > max),
        e => panic!("expected Diverged, got {e}"),
    }
}

#[test]
fn rotations_about_one_axis_only_are_fitted_with_every_blind_direction_named() {
    // Poses turning about x alone: several combinations are unobservable in principle.
    // The fit still converges (it takes no step along them) and names them all.
    let nominal = Geometry::default();
    let truth = perturbed_geometry(&nominal, 4e-3, 1e-3, 3, 0).unwrap();
    let alpha_only = PoseBox {
        centre: [0.0; 3],
        half_width: [1.0, 0.0, 0.0],
    };
    let data = synthetic_data(&truth, &alpha_only, 300, Noise::ISSUE, 3, 1);
    let fit = calibrate(&nominal, &data, &CalibOptions::default()).unwrap();
    assert!(
        fit.identifiability.warnings.len() >= 4,
        "{:?}",
        fit.identifiability.warnings
    );
    assert!(fit.identifiability.condition > 1e3);
    // The identifiable part is fitted: the residual still falls to the noise.
    assert!(fit.rms_residual < 2.5e-5 && fit.rms_residual_nominal > 1e-3);
    // Nothing ran away along a blind direction.
    let moved = fit
        .parameters
        .iter()
        .zip(&parameters(&nominal))
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(moved < 0.02, "{moved}");
}

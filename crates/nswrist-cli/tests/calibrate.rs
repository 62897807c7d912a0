//! `nswrist calibrate` end to end: a generated CSV in a temp dir, JSON, the geometry file
//! it writes, identifiability warnings and refusals.
#![allow(clippy::unwrap_used)]

mod common;

use common::{assert_bad_input, nswrist, scratch};

use std::path::Path;

use nswrist_calib::{
    Measurement, Noise, PARAMETER_NAMES, PoseBox, parameters, perturbed_geometry, synthetic_data,
};
use nswrist_geometry::Geometry;

fn write_csv(path: &Path, data: &[Measurement]) {
    let mut text = String::from("alpha,beta,gamma,d1,d2\n");
    for m in data {
        let q = m.euler;
        text.push_str(&format!(
            "{},{},{},{},{}\n",
            q.alpha, q.beta, q.gamma, m.readings[0], m.readings[1]
        ));
    }
    std::fs::write(path, text).unwrap();
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The issue's acceptance: 300 poses of a wrist whose joints are about 4 mm off, reading
/// noise 1e-5 m, angle noise 1e-4 rad.
#[test]
fn recovers_a_wrist_4_mm_off_and_writes_a_geometry_the_other_commands_accept() {
    let dir = scratch("recover");
    let truth = perturbed_geometry(&Geometry::default(), 4e-3, 1e-3, 77, 0).unwrap();
    let data = synthetic_data(&truth, &PoseBox::WORKSPACE, 300, Noise::ISSUE, 77, 1);
    let csv = dir.join("poses.csv");
    write_csv(&csv, &data);
    let fitted = dir.join("fitted.toml");
    let out = nswrist(&[
        "calibrate",
        "--data",
        s(&csv),
        "--json",
        "--out",
        s(&fitted),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();

    let mut got = Vec::new();
    for key in ["base_joints", "platform_joints"] {
        for joint in v[key].as_array().unwrap() {
            got.extend(
                joint
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap()),
            );
        }
    }
    got.extend(
        v["length_offsets"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap()),
    );
    let want = parameters(&truth);
    assert_eq!(got.len(), 14);
    for j in 0..14 {
        assert!(
            (got[j] - want[j]).abs() < 2e-4,
            "parameter {j}: {} vs {}",
            got[j],
            want[j]
        );
    }
    let before = v["rms_residual_nominal"].as_f64().unwrap();
    let after = v["rms_residual"].as_f64().unwrap();
    assert!(before > 1e-3, "{before}");
    assert!(after < 2.5e-5, "{after}");
    assert_eq!(v["singular_values"].as_array().unwrap().len(), 14);
    assert!(v["std"]["length_offsets[1]"].as_f64().unwrap() < 1e-4);
    assert_eq!(v["warnings"], serde_json::json!([]));

    // The file round-trips, offsets included, and `ik` takes it.
    let g =
        nswrist_sim::geometry_from_toml_str(&std::fs::read_to_string(&fitted).unwrap(), "fitted")
            .unwrap();
    assert!((g.length_offsets()[0] - truth.length_offsets()[0]).abs() < 2e-4);
    let ik = nswrist(&["ik", "--euler", "0,0,0", "--geometry", s(&fitted), "--json"]);
    assert!(
        ik.status.success(),
        "{}",
        String::from_utf8_lossy(&ik.stderr)
    );
    // Text mode names every parameter.
    let text = nswrist(&["calibrate", "--data", s(&csv)]);
    let stdout = String::from_utf8_lossy(&text.stdout);
    assert!(stdout.contains("length_offsets[1]") && stdout.contains("well identified"));
}

#[test]
fn a_small_patch_is_flagged_in_json_and_on_stderr_and_refused() {
    let dir = scratch("patch");
    let truth = perturbed_geometry(&Geometry::default(), 4e-3, 1e-3, 8, 0).unwrap();
    let patch = PoseBox {
        centre: [0.2, -0.1, 0.3],
        half_width: [0.05; 3],
    };
    let data = synthetic_data(&truth, &patch, 100, Noise::ISSUE, 8, 1);
    let csv = dir.join("patch.csv");
    write_csv(&csv, &data);
    let fitted = dir.join("patch.toml");
    let out = nswrist(&[
        "calibrate",
        "--data",
        s(&csv),
        "--json",
        "--out",
        s(&fitted),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(!fitted.exists());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["identified"], serde_json::json!(false));
    let warnings = v["warnings"].as_array().unwrap();
    assert!(!warnings.is_empty());
    assert_eq!(v["rank"].as_u64().unwrap() as usize, 14 - warnings.len());
    let stderr = String::from_utf8_lossy(&out.stderr);
    // One line per weak direction, then the refusal.
    assert_eq!(stderr.lines().count(), warnings.len() + 1, "{stderr}");
    assert!(
        stderr.contains("warning: the data cannot separate") && stderr.contains("length_offsets")
    );
    assert!(stderr.contains("calibration refused") && stderr.contains("rank deficient"));
    assert_short_numbers(&stderr);
}

/// Every number in `text` has at most six significant digits.
fn assert_short_numbers(text: &str) {
    for token in text.split(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-')) {
        let mantissa = token.split('e').next().unwrap_or("");
        let digits: String = mantissa
            .chars()
            .filter(char::is_ascii_digit)
            .skip_while(|&c| c == '0')
            .collect();
        assert!(
            digits.len() <= 6,
            "`{token}` has more than 6 digits in: {text}"
        );
    }
}

fn data_file(name: &str) -> String {
    format!("{}/../../tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The issue's two cases of data that cannot identify the wrist: each exits 1 and writes
/// nothing; with --force it writes the file, exits 0 and says what is not identified.
fn refused_then_forced(csv: &str, dir_name: &str, needle: &str) {
    let dir = scratch(dir_name);
    let fitted = dir.join("fit.toml");
    let out = nswrist(&["calibrate", "--data", csv, "--out", s(&fitted)]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(
        !fitted.exists(),
        "a refused calibration wrote {}",
        fitted.display()
    );
    assert!(!stdout.contains("well identified"), "{stdout}");
    assert!(stdout.contains("NOT IDENTIFIED"), "{stdout}");
    let last = stderr.trim_end().lines().last().unwrap();
    assert!(
        last.contains("calibration refused")
            && last.contains(needle)
            && last.contains("not written"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"));
    assert_short_numbers(&stderr);

    let out = nswrist(&["calibrate", "--data", csv, "--out", s(&fitted), "--force"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains("--force: NOT IDENTIFIED") && stderr.contains(needle),
        "{stderr}"
    );
    let text = std::fs::read_to_string(&fitted).unwrap();
    assert!(text.contains("NOT IDENTIFIED (written with --force)"));
    nswrist_sim::geometry_from_toml_str(&text, "forced").unwrap();
}

#[test]
fn eight_poses_are_refused_because_the_offsets_std_exceeds_max_std() {
    let csv = data_file("calibration-8-poses.csv");
    refused_then_forced(&csv, "eight", "length_offsets[0] (std ");
    // The std is what refuses them: with a limit above it the same data pass.
    let out = nswrist(&["calibrate", "--data", &csv, "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["rank"], serde_json::json!(14));
    let worst = PARAMETER_NAMES
        .iter()
        .map(|n| v["std"][n].as_f64().unwrap())
        .fold(0.0f64, f64::max);
    assert!(worst > 1e-3, "{worst}");
    let limit = format!("{}", 2.0 * worst);
    let out = nswrist(&["calibrate", "--data", &csv, "--max-std", &limit]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("well identified"));
}

#[test]
fn three_hundred_copies_of_one_pose_are_refused_as_rank_deficient() {
    let csv = data_file("calibration-one-pose.csv");
    refused_then_forced(&csv, "one-pose", "rank deficient (rank 2 of 14");
}

#[test]
fn the_repository_data_are_identified_and_written() {
    let dir = scratch("repo-data");
    let fitted = dir.join("fit.toml");
    let out = nswrist(&[
        "calibrate",
        "--data",
        &data_file("calibration-poses.csv"),
        "--out",
        s(&fitted),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("every parameter is well identified"));
    assert!(fitted.exists());
}

#[test]
fn a_bad_max_std_is_bad_input() {
    let csv = data_file("calibration-poses.csv");
    for bad in ["0", "-1e-4", "nan", "inf"] {
        let flag = format!("--max-std={bad}");
        assert_bad_input(&nswrist(&["calibrate", "--data", &csv, &flag]), "--max-std");
    }
    assert_bad_input(
        &nswrist(&["calibrate", "--data", &csv, "--max-std", "tiny"]),
        "--max-std",
    );
}

#[test]
fn bad_rows_name_the_file_and_line() {
    let dir = scratch("bad");
    let data = synthetic_data(
        &Geometry::default(),
        &PoseBox::WORKSPACE,
        20,
        Noise::ISSUE,
        1,
        0,
    );
    let csv = dir.join("d.csv");
    write_csv(&csv, &data);
    let good = std::fs::read_to_string(&csv).unwrap();
    let mut lines: Vec<String> = good.lines().map(String::from).collect();

    let edit = |lines: &[String], name: &str| {
        let path = dir.join(name);
        std::fs::write(&path, lines.join("\n") + "\n").unwrap();
        path
    };
    let mut bad = lines.clone();
    bad[3] = "0.1,0.2,zero,0.35,0.35".into();
    let p = edit(&bad, "nan.csv");
    assert_bad_input(
        &nswrist(&["calibrate", "--data", s(&p)]),
        "nan.csv:4: `gamma` is not a number",
    );

    let mut bad = lines.clone();
    bad[2] = "0.1,0.2,0.3,NaN,0.35".into();
    let p = edit(&bad, "nan-value.csv");
    assert_bad_input(
        &nswrist(&["calibrate", "--data", s(&p)]),
        "nan-value.csv:3: `d1` is not finite",
    );

    let mut bad = lines.clone();
    bad[7] = "0.1,0.2,0.3,0.35".into();
    let p = edit(&bad, "ragged.csv");
    assert_bad_input(&nswrist(&["calibrate", "--data", s(&p)]), "ragged.csv:8:");

    let mut bad = lines.clone();
    bad[5] = "0.1,1.56,0,0.35,0.35".into();
    let p = edit(&bad, "outside.csv");
    assert_bad_input(
        &nswrist(&["calibrate", "--data", s(&p)]),
        "outside.csv:6: the pose",
    );

    let mut bad = lines.clone();
    bad[0] = "alpha,beta,gamma,d1,length2".into();
    let p = edit(&bad, "header.csv");
    assert_bad_input(
        &nswrist(&["calibrate", "--data", s(&p)]),
        "header.csv:1: the header",
    );

    lines.truncate(5);
    let p = edit(&lines, "few.csv");
    assert_bad_input(
        &nswrist(&["calibrate", "--data", s(&p)]),
        "4 measured poses are too few",
    );

    let out = nswrist(&["calibrate", "--data", s(&dir.join("missing.csv"))]);
    assert_bad_input(&out, "--data: CSV file");
    assert_bad_input(&out, "missing.csv does not exist");
    assert!(!dir.join("never.toml").exists());
}

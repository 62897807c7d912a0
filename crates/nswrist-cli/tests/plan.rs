//! `nswrist plan` end to end: the file, its replay on the robot plant, refusals.
#![allow(clippy::unwrap_used)]

mod common;

use common::{nswrist, scratch};

use nalgebra::Vector2;
use nswrist_geometry::{Euler, Geometry};
use nswrist_sim::{Disturbance, DisturbanceSpec, RobotPlant};

/// plan.csv as a header and rows of numbers.
fn read_csv(dir: &std::path::Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(dir.join("plan.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// The acceptance: hold each row's d1_dot, d2_dot for its millisecond on the robot
/// plant from the start, with no disturbance, and end within 1e-3 rad of the goal.
#[test]
fn plan_csv_replays_open_loop_on_the_robot_plant() {
    let dir = scratch("replay");
    let out = nswrist(&[
        "plan",
        "--from",
        "1,0.5,0.1",
        "--to",
        "0,0,0",
        "--time",
        "6",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (header, rows) = read_csv(&dir);
    assert_eq!(
        header,
        "t,alpha,beta,gamma,v1,v2,d1,d2,d1_dot,d2_dot,v1_dot,v2_dot"
    );
    assert_eq!(rows.len(), 6001);
    assert!(dir.join("plan.svg").is_file());

    let mut plant = RobotPlant {
        geometry: Geometry::default(),
        rotation: Euler::new(1.0, 0.5, 0.1).rotation(),
    };
    let none = Disturbance::new(&DisturbanceSpec::default()).unwrap();
    let mut worst_path = 0.0f64;
    for w in rows.windows(2) {
        let (row, next) = (&w[0], &w[1]);
        let h = next[0] - row[0];
        plant
            .advance(row[0], h / 4.0, 4, &Vector2::new(row[8], row[9]), &none)
            .unwrap();
        // The replayed pose stays on the planned one at every row.
        let q = Euler::from_rotation(&plant.rotation).unwrap();
        let e = (q.alpha - next[1])
            .abs()
            .max((q.beta - next[2]).abs())
            .max((q.gamma - next[3]).abs());
        worst_path = worst_path.max(e);
    }
    let end = Euler::from_rotation(&plant.rotation).unwrap();
    let err = end.alpha.abs().max(end.beta.abs()).max(end.gamma.abs());
    eprintln!("replay: end error {err:e} rad, worst path error {worst_path:e} rad");
    assert!(err <= 1e-3, "replay ends {err} rad from the goal");
    // In fact far closer: the secant rates leave only an O(h²) path error.
    assert!(err <= 1e-6 && worst_path <= 1e-6, "{err} {worst_path}");
}

#[test]
fn rows_follow_the_rate_and_the_ends_are_the_given_orientations_at_rest() {
    let dir = scratch("rate");
    let out = nswrist(&[
        "plan",
        "--from",
        "0,0.5,0",
        "--to",
        "0.2,-0.1,0.3",
        "--time",
        "5",
        "--rate",
        "100",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["rows"], 501);
    let (_, rows) = read_csv(&dir);
    assert_eq!(rows.len(), 501);
    let (first, last) = (&rows[0], &rows[500]);
    assert_eq!(&first[..6], &[0.0, 0.0, 0.5, 0.0, 0.0, 0.0]);
    assert_eq!(last[0], 5.0);
    for (x, y) in last[1..4].iter().zip([0.2, -0.1, 0.3]) {
        assert!((x - y).abs() < 1e-15, "{x} vs {y}");
    }
    assert_eq!(&last[4..6], &[0.0, 0.0]);
    assert_eq!(&last[8..10], &[0.0, 0.0]);
    // Limits hold on every row (|v| ≤ 1 rad/s, |alpha|, |beta| ≤ 1 rad by default).
    for r in &rows {
        assert!(r[1].abs() <= 1.0 && r[2].abs() <= 1.0 && r[4].abs() <= 1.0 && r[5].abs() <= 1.0);
    }
}

#[test]
fn infeasible_times_exit_2_with_the_shortest_duration_and_write_nothing() {
    let dir = scratch("short");
    let target = dir.join("out");
    let out = nswrist(&[
        "plan",
        "--from",
        "1,0.5,0.1",
        "--to",
        "0,0,0",
        "--time",
        "1",
        "--objective",
        "feasible",
        "--out",
        target.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("shortest feasible duration is 1.875"),
        "{stderr}"
    );
    assert!(!target.exists());
    // The energy objective (the default) goes below the feasible family's 1.875 s, down to
    // the least time, which is above the lower bound of 1.1 s.
    let out = nswrist(&[
        "plan",
        "--from",
        "1,0.5,0.1",
        "--to",
        "0,0,0",
        "--time",
        "1",
        "--out",
        target.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    let shortest: f64 = stderr
        .split("shortest feasible duration is ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap();
    assert!((1.1..1.875).contains(&shortest), "{stderr}");
    assert!(!target.exists());

    for (args, needle) in [
        (vec!["--time", "6", "--v2-max", "0"], "v2_max"),
        (vec!["--time", "6", "--c", "2"], "`c`"),
        (vec!["--time", "-1"], "--time"),
        (vec!["--time", "6", "--rate", "0"], "--rate"),
    ] {
        let mut all = vec!["plan", "--from", "1,0.5,0.1", "--to", "0,0,0"];
        all.extend(args);
        let out = nswrist(&all);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(needle), "`{needle}` not in {stderr}");
    }
    let out = nswrist(&["plan", "--from", "0,1.2,0", "--to", "0,0,0", "--time", "6"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("start orientation"), "{stderr}");
}

/// The acceptance on the paper's move: the energy plan in 6 s beats python-control's
/// energy-optimised flatsys plan (0.2626) and the feasible plan (0.3398); the time plan beats
/// the feasible T* = 1.875 s. Both replay to 1e-9 rad and meet every limit, on the report's
/// dense check and on plan.csv's own rows (finite differences of v for the accelerations).
#[test]
fn energy_and_time_objectives_beat_the_feasible_plan_on_the_paper_move() {
    let run = |objective: &str, extra: &[&str]| {
        let dir = scratch(objective);
        let mut args = vec![
            "plan",
            "--from",
            "1,0.5,0.1",
            "--to",
            "0,0,0",
            "--objective",
            objective,
            "--out",
            dir.to_str().unwrap(),
            "--json",
        ];
        args.extend(extra);
        let out = nswrist(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let file: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
        assert_eq!(report, file);
        (report, read_csv(&dir).1)
    };
    let (feasible, _) = run("feasible", &["--time", "6"]);
    let (energy, rows) = run("energy", &["--time", "6"]);
    let (time, time_rows) = run("time", &[]);
    let f = |r: &serde_json::Value, k: &str| r[k].as_f64().unwrap();
    eprintln!(
        "energy: feasible {} -> energy plan {}; time: {} s (lower bound {} s)",
        f(&feasible, "energy"),
        f(&energy, "energy"),
        f(&time, "duration"),
        f(&time, "lower_bound_duration")
    );
    assert_eq!(energy["objective"], "energy");
    assert!((f(&feasible, "energy") - 0.3398).abs() < 1e-4);
    assert!(f(&energy, "energy") <= 0.2626);
    assert!(f(&energy, "iterations") > 0.0);
    assert!(f(&time, "duration") < 1.875);
    assert!(f(&time, "duration") >= f(&time, "lower_bound_duration"));
    assert!((f(&time, "lower_bound_duration") - 1.1).abs() < 1e-12);
    for r in [&feasible, &energy, &time] {
        assert!(f(r, "replay_residual") <= 1e-9, "{r}");
        assert!(f(r, "limit_ratio") <= 1.0 + 1e-9, "{r}");
    }
    // Integrate the energy from the rows (trapezoid) as an independent check.
    let mut e = 0.0;
    for w in rows.windows(2) {
        let h = w[1][0] - w[0][0];
        e += 0.5 * h * (w[0][4].powi(2) + w[0][5].powi(2) + w[1][4].powi(2) + w[1][5].powi(2));
    }
    assert!((e - f(&energy, "energy")).abs() < 1e-5, "{e}");
    for rows in [&rows, &time_rows] {
        for r in rows.iter() {
            assert!(r[1].abs() <= 1.0 && r[2].abs() <= 1.0);
            assert!(r[4].abs() <= 1.0 + 1e-9 && r[5].abs() <= 1.0 + 1e-9);
            assert!(r[10].abs() <= 10.0 + 1e-8 && r[11].abs() <= 10.0 + 1e-8);
        }
        let last = rows.last().unwrap();
        assert!(last[1].abs() < 1e-12 && last[2].abs() < 1e-12 && last[3].abs() < 1e-12);
    }
}

#[test]
fn the_time_objective_needs_no_time_but_the_others_do() {
    let out = nswrist(&["plan", "--from", "1,0.5,0.1", "--to", "0,0,0"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("--time is required"), "{stderr}");
    let out = nswrist(&[
        "plan",
        "--from",
        "1,0.5,0.1",
        "--to",
        "0,0,0",
        "--time",
        "6",
        "--a2-max=-3",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("a2_max"), "{stderr}");
}

/// With a stroke and a limb speed, the plan's secant limb rates in plan.csv stay under the
/// speed (to the secant's O(h²)), and the least time grows.
#[test]
fn limb_limits_from_the_command_line_hold_in_the_file() {
    let run = |extra: &[&str]| {
        let dir = scratch(&format!("limbs{}", extra.len()));
        let mut args = vec![
            "plan",
            "--from",
            "1,0.5,0.1",
            "--to",
            "0,0,0",
            "--objective",
            "time",
            "--out",
            dir.to_str().unwrap(),
            "--json",
        ];
        args.extend(extra);
        let out = nswrist(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        (report, read_csv(&dir).1)
    };
    let (free, _) = run(&[]);
    let (slow, rows) = run(&["--stroke", "0.2,0.45", "--limb-speed-max", "0.1"]);
    let f = |r: &serde_json::Value, k: &str| r[k].as_f64().unwrap();
    assert!(f(&slow, "duration") > f(&free, "duration"));
    assert!(
        f(&slow, "max_abs_limb_rate") <= 0.1 * (1.0 + 1e-4),
        "{slow}"
    );
    for r in &rows {
        assert!(r[6] >= 0.2 && r[6] <= 0.45 && r[7] >= 0.2 && r[7] <= 0.45);
        assert!(r[8].abs() <= 0.1 * (1.0 + 1e-4) && r[9].abs() <= 0.1 * (1.0 + 1e-4));
    }
    let out = nswrist(&[
        "plan",
        "--from",
        "1,0.5,0.1",
        "--to",
        "0,0,0",
        "--time",
        "6",
        "--stroke",
        "0.2,0.45",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("go together"), "{stderr}");
}

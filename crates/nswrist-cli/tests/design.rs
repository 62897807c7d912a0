//! `nswrist workspace` and `nswrist design` end to end: files, shards, determinism, bad
//! input; `validate --geometry` refuses a bad file.
#![allow(clippy::unwrap_used)]

mod common;

use common::{assert_bad_input, json, nswrist, scratch};

const GRID: &str = "9,7,13";

#[test]
fn workspace_writes_the_maps_and_its_json_is_the_report() {
    let dir = scratch("workspace");
    let out = dir.to_str().unwrap();
    let run = nswrist(&["workspace", "--grid", GRID, "--out", out, "--json"]);
    let report = json(&run);
    let file: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(report, file);
    assert_eq!(report["poses"], 9 * 7 * 13);
    for name in [
        "map.csv",
        "singular.csv",
        "geometry.toml",
        "condition.svg",
        "fk-condition.svg",
        "stroke.svg",
        "speed.svg",
        "workspace.html",
    ] {
        assert!(dir.join(name).is_file(), "{name}");
    }
    let csv = std::fs::read_to_string(dir.join("map.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 9 * 7 * 13);
    // The default wrist crosses its singular set on this coarse grid too.
    let singular = std::fs::read_to_string(dir.join("singular.csv")).unwrap();
    assert_eq!(
        singular.lines().count() as u64 - 1,
        report["singular"]["crossings"].as_u64().unwrap()
    );
    assert!(report["singular"]["crossings"].as_u64().unwrap() > 0);
}

#[test]
fn shards_merge_into_the_files_of_one_run() {
    let dir = scratch("workspace-shards");
    let one = dir.join("one");
    let parts = dir.join("parts");
    let merged = dir.join("merged");
    assert!(
        nswrist(&["workspace", "--grid", GRID, "--out", one.to_str().unwrap()])
            .status
            .success()
    );
    for i in 0..3 {
        let shard = format!("{i}/3");
        let p = nswrist(&[
            "workspace",
            "--grid",
            GRID,
            "--shard",
            &shard,
            "--out",
            parts.to_str().unwrap(),
        ]);
        assert!(p.status.success(), "{}", String::from_utf8_lossy(&p.stderr));
    }
    let m = nswrist(&[
        "workspace",
        "merge",
        parts.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(m.status.success(), "{}", String::from_utf8_lossy(&m.stderr));
    for name in [
        "report.json",
        "map.csv",
        "singular.csv",
        "condition.svg",
        "workspace.html",
    ] {
        assert_eq!(
            std::fs::read(one.join(name)).unwrap(),
            std::fs::read(merged.join(name)).unwrap(),
            "{name}"
        );
    }
    std::fs::remove_file(parts.join("workspace-partial-1-of-3.json")).unwrap();
    let m = nswrist(&[
        "workspace",
        "merge",
        parts.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert_bad_input(&m, "missing shards 1 of 3");
}

#[test]
fn bad_workspace_input_names_the_flag_and_value() {
    assert_bad_input(
        &nswrist(&["workspace", "--c", "2"]),
        "--c: `c` = 2: expected in (0, pi/2) rad",
    );
    assert_bad_input(
        &nswrist(&["workspace", "--stroke", "0.6,0.1"]),
        "--stroke: `stroke` = [0.6, 0.1]: expected min < max",
    );
    assert_bad_input(
        &nswrist(&["workspace", "--grid", "1,5,5"]),
        "--grid: `grid` = 1",
    );
    assert_bad_input(
        &nswrist(&["workspace", "--grid", "5,5"]),
        "expected three whole numbers",
    );
    assert_bad_input(
        &nswrist(&["workspace", "--samples", "0"]),
        "--samples: `samples` = 0",
    );
    assert_bad_input(
        &nswrist(&["workspace", "--shard", "3/3"]),
        "--shard: `shard` = `3/3`: expected I/N",
    );
    assert_bad_input(
        &nswrist(&["workspace", "--thresholds", "0.5"]),
        "--thresholds: `thresholds` = 0.5",
    );
    // Hostile values: NaN, negative (a value, not a flag), huge grids.
    assert_bad_input(
        &nswrist(&["workspace", "--c", "NaN"]),
        "--c: `c` = NaN: expected in (0, pi/2) rad",
    );
    assert_bad_input(
        &nswrist(&["workspace", "--stroke", "-0.1,0.6"]),
        "--stroke: `stroke` = -0.1",
    );
    assert_bad_input(
        &nswrist(&["workspace", "--stroke", "nan,0.6"]),
        "`nan` is not a finite number",
    );
    assert_bad_input(
        &nswrist(&["workspace", "--grid", "-1,5,5"]),
        "expected three whole numbers like 41,41,37, got `-1,5,5`",
    );
    assert_bad_input(
        &nswrist(&["workspace", "--grid", "2000,2000,2"]),
        "--grid: `grid` = 8000000: expected at most 2000000 poses in all",
    );
    assert_bad_input(
        &nswrist(&["workspace", "--grid", "18446744073709551615,2,2"]),
        "--grid: `grid` = 18446744073709551615: expected 2 to 100001 points per axis",
    );
    assert_bad_input(
        &nswrist(&["workspace", "--samples", "2000001"]),
        "--samples: `samples` = 2000001",
    );
    assert_bad_input(
        &nswrist(&["workspace", "--thresholds", "-5,nan"]),
        "--thresholds: `thresholds` = -5",
    );
}

#[test]
fn design_is_deterministic_and_writes_a_geometry_the_other_commands_take() {
    let dir = scratch("design");
    let small = [
        "design",
        "--particles",
        "6",
        "--iterations",
        "2",
        "--polish",
        "5",
        "--search-grid",
        "5,5,7",
        "--check-grid",
        "7,7,9",
        "--seed",
        "3",
    ];
    let run = |sub: &str| {
        let out = dir.join(sub);
        let mut args = small.to_vec();
        let o = out.to_str().unwrap().to_string();
        args.extend(["--out", &o]);
        let p = nswrist(&args);
        assert!(
            matches!(p.status.code(), Some(0 | 1)),
            "{}",
            String::from_utf8_lossy(&p.stderr)
        );
        (
            p.status.code(),
            std::fs::read(out.join("designed.toml")).unwrap(),
            std::fs::read(out.join("design.json")).unwrap(),
        )
    };
    let (code, toml, design) = run("a");
    assert_eq!(run("b"), (code, toml.clone(), design.clone()));
    let d: serde_json::Value = serde_json::from_slice(&design).unwrap();
    assert_eq!(code == Some(0), d["solved"].as_bool().unwrap());
    // The written geometry is read by ik (and so by simulate, calibrate, validate).
    let path = dir.join("a/designed.toml");
    let ik = nswrist(&[
        "ik",
        "--euler",
        "0,0,0",
        "--geometry",
        path.to_str().unwrap(),
        "--json",
    ]);
    let ik = json(&ik);
    let home = d["figures"]["home_condition"].as_f64().unwrap();
    let got = ik["condition"].as_f64().unwrap_or(f64::NAN);
    assert!((got - home).abs() <= 1e-9 * home, "{got} vs {home}: {ik}");
}

#[test]
fn a_pareto_front_lists_every_search_and_is_drawn() {
    let dir = scratch("design-pareto");
    let out = dir.to_str().unwrap();
    let p = nswrist(&[
        "design",
        "--particles",
        "6",
        "--iterations",
        "2",
        "--polish",
        "5",
        "--search-grid",
        "5,5,7",
        "--check-grid",
        "7,7,9",
        "--pareto",
        "speed",
        "--pareto-points",
        "3",
        "--out",
        out,
    ]);
    assert!(
        matches!(p.status.code(), Some(0 | 1)),
        "{}",
        String::from_utf8_lossy(&p.stderr)
    );
    let d: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("design.json")).unwrap()).unwrap();
    let front = &d["pareto"];
    assert_eq!(front["figure"], "speed");
    let points = front["points"].as_array().unwrap();
    let weights: Vec<f64> = points
        .iter()
        .map(|p| p["weight"].as_f64().unwrap())
        .collect();
    assert_eq!(weights, [0.0, 0.5, 1.0]);
    // A point on the front is feasible, and no feasible point beats it in both figures.
    for p in points.iter().filter(|p| p["on_front"] == true) {
        assert_eq!(p["feasible"], true);
        let (c, f) = (
            p["worst_condition"].as_f64().unwrap(),
            p["figure"].as_f64().unwrap(),
        );
        assert!(!points.iter().any(|q| {
            let (qc, qf) = (
                q["worst_condition"].as_f64().unwrap(),
                q["figure"].as_f64().unwrap(),
            );
            q["feasible"] == true && qc <= c && qf <= f && (qc < c || qf < f)
        }));
    }
    let md = std::fs::read_to_string(dir.join("design.md")).unwrap();
    assert!(
        md.contains("## Pareto front: worst cond(D⁻¹N) against the speed needed"),
        "{md}"
    );
    assert_eq!(md.matches("\n| 0.5 | ").count(), 1, "{md}");
    let svg = std::fs::read_to_string(dir.join("pareto.svg")).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("Pareto front"),
        "{}",
        &svg[..200]
    );
    assert!(svg.contains("the default layout") && svg.contains("target cond 50"));
}

#[test]
fn bad_design_input_names_the_flag_and_value() {
    assert_bad_input(
        &nswrist(&["design", "--base-radius", "0.4,0.1"]),
        "--base-radius: `bounds.base_radius` = [0.4, 0.1]: expected min < max",
    );
    assert_bad_input(
        &nswrist(&["design", "--particles", "1"]),
        "--particles: `particles` = 1",
    );
    assert_bad_input(
        &nswrist(&["design", "--objective", "mix", "--weights", "0,0,0"]),
        "--weights",
    );
    assert_bad_input(
        &nswrist(&["design", "--weights", "1,2", "--objective", "mix"]),
        "--weights: expected three weights",
    );
    assert_bad_input(
        &nswrist(&["design", "--min-clearance", "-1"]),
        "--min-clearance: `min_clearance` = -1",
    );
    // Negative bounds are values, not flags.
    assert_bad_input(
        &nswrist(&["design", "--base-height", "-0.4,0.1", "--particles", "1"]),
        "--particles: `particles` = 1",
    );
    assert_bad_input(
        &nswrist(&["design", "--angle", "-4,0"]),
        "--angle: `bounds.angle` = -4: expected an angle in [-pi, pi] rad",
    );
    assert_bad_input(
        &nswrist(&["design", "--c", "nan"]),
        "--c: `c` = NaN: expected in (0, pi/2) rad",
    );
    assert_bad_input(
        &nswrist(&["design", "--target", "nan"]),
        "--target: `target_condition` = NaN",
    );
    // Each grid's error names its own flag.
    assert_bad_input(
        &nswrist(&["design", "--search-grid", "1,5,5"]),
        "--search-grid: `search_grid` = 1",
    );
    assert_bad_input(
        &nswrist(&["design", "--check-grid", "2000,2000,2"]),
        "--check-grid: `check_grid` = 8000000: expected at most 2000000 poses in all",
    );
    // A search too large to end is refused before it starts.
    assert_bad_input(
        &nswrist(&["design", "--search-grid", "100,100,100"]),
        "the search would evaluate the wrist at up to",
    );
    assert_bad_input(
        &nswrist(&["design", "--particles", "10000", "--iterations", "100000"]),
        "more than 2000000000",
    );
    // Weights belong to the mix.
    assert_bad_input(
        &nswrist(&["design", "--weights", "1,2,3"]),
        "--weights: the weights apply to --objective mix only",
    );
    assert_bad_input(
        &nswrist(&["design", "--objective", "mix", "--weights", "1,nan,1"]),
        "--weights: `nan` is not a finite number",
    );
    assert_bad_input(
        &nswrist(&["design", "--objective", "mix", "--weights", "-1,1,1"]),
        "--weights: `weights` = -1",
    );
    assert_bad_input(
        &nswrist(&["design", "--pareto", "stroke", "--pareto-points", "65"]),
        "--pareto-points: `pareto` = 65: expected 2 to 64 points",
    );
    assert_bad_input(
        &nswrist(&["design", "--pareto-points", "3"]),
        "--pareto-points: the points apply to a front only",
    );
}

#[test]
fn validate_refuses_a_bad_geometry_file() {
    let dir = scratch("validate-geometry");
    let path = dir.join("bad.toml");
    std::fs::write(&path, "base_joints = [[0.0, 0.0, 0.0], [0.1, 0.1, -0.3]]\nplatform_joints = [[0.1, 0.1, 0.05], [0.1, -0.1, 0.05]]\n").unwrap();
    let out = nswrist(&[
        "validate",
        "--quick",
        "--geometry",
        path.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_bad_input(&out, "base_joints[0]");
    let missing = nswrist(&["validate", "--quick", "--geometry", "/nonexistent/g.toml"]);
    assert_bad_input(&missing, "/nonexistent/g.toml");
}

#[test]
fn an_output_through_a_symlink_is_refused_and_nothing_is_written() {
    let dir = scratch("design-symlink");
    let target = dir.join("elsewhere");
    std::fs::write(&target, "keep").unwrap();
    for (command, name) in [("workspace", "map.csv"), ("design", "design.md")] {
        let out = dir.join(command);
        std::fs::create_dir(&out).unwrap();
        std::os::unix::fs::symlink(&target, out.join(name)).unwrap();
        let mut args = vec![command, "--out", out.to_str().unwrap()];
        if command == "workspace" {
            args.extend(["--grid", GRID]);
        }
        assert_bad_input(
            &nswrist(&args),
            &format!("refusing to write {}", out.join(name).display()),
        );
        // Only the symlink is there, and what it points to is untouched.
        let left: Vec<_> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left, [std::ffi::OsString::from(name)], "{command}");
    }
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep");
    std::fs::remove_dir_all(&dir).unwrap();
}

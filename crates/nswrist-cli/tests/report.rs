//! `report.html` (simulate, validate) and `plan.html` (plan) end to end: their size and
//! bounds, then each opened from disk in headless Chromium (driven by playwright-core on
//! Node): no console error, no network request, a drawn canvas, the slider and play
//! moving the pose, a click on a plot seeking, the page's rotation agreeing with Rust's
//! R·B_i to 1e-9; hover read-outs on the validation charts. Screenshots land in
//! `target/report-screenshots/`.
//!
//! Without Chromium, Node or playwright-core the browser part prints that it was skipped;
//! with the environment variable `CI` set (CI runs with CI=true) a missing browser fails.
#![allow(clippy::unwrap_used)]

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{nswrist, scratch};

const CHROMIUM: &str = "/usr/bin/chromium";

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| workspace().join("target"), PathBuf::from)
}

/// Node and the playwright-core folder, or why not.
fn browser() -> Result<PathBuf, String> {
    if !Path::new(CHROMIUM).exists() {
        return Err(format!("{CHROMIUM} is absent"));
    }
    match Command::new("node").arg("--version").output() {
        Ok(o) if o.status.success() => {}
        _ => return Err("node is not on PATH".into()),
    }
    let candidates = [
        std::env::var_os("NSWRIST_PLAYWRIGHT_CORE").map(PathBuf::from),
        Some(workspace().join("target/ci-node/node_modules/playwright-core")),
        Some(target_dir().join("ci-node/node_modules/playwright-core")),
    ];
    candidates
        .into_iter()
        .flatten()
        .find(|p| p.join("package.json").exists())
        .ok_or_else(|| "playwright-core is not installed (see .ci/setup.d/browser.sh)".into())
}

/// The browser, or `None` after saying the test is skipped; on CI a missing browser fails.
fn browser_or_skip(test: &str) -> Option<PathBuf> {
    match browser() {
        Ok(p) => Some(p),
        Err(why) if std::env::var_os("CI").is_some() => {
            panic!("{test}: CI must run the browser tests, but {why}")
        }
        Err(why) => {
            eprintln!("{test}: browser test skipped: {why}");
            None
        }
    }
}

/// Run the page checks of `check.cjs` and return its findings.
fn open(playwright: &Path, page: &Path, kind: &str, screenshot: &str) -> serde_json::Value {
    let shots = target_dir().join("report-screenshots");
    std::fs::create_dir_all(&shots).unwrap();
    let script = workspace().join("crates/nswrist-report/tests/browser/check.cjs");
    let o = Command::new("node")
        .arg(&script)
        .arg(playwright)
        .arg(CHROMIUM)
        .arg(page)
        .arg(kind)
        .arg(shots.join(screenshot))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    let findings: serde_json::Value = stdout
        .lines()
        .rev()
        .find_map(|l| serde_json::from_str(l).ok())
        .unwrap_or_else(|| {
            panic!(
                "no findings: {stdout}{}",
                String::from_utf8_lossy(&o.stderr)
            )
        });
    assert!(o.status.success(), "{findings}");
    assert_eq!(
        findings["console_errors"],
        serde_json::json!([]),
        "{findings}"
    );
    assert_eq!(findings["page_errors"], serde_json::json!([]), "{findings}");
    assert_eq!(findings["requests"], serde_json::json!([]), "{findings}");
    assert!(shots.join(screenshot).exists());
    findings
}

/// The embedded data of a page.
fn data(page: &str) -> serde_json::Value {
    let start = page.find("id=\"report-data\">").unwrap() + "id=\"report-data\">".len();
    let end = start + page[start..].find("</script>").unwrap();
    serde_json::from_str(&page[start..end]).unwrap()
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap()
}

/// The run-page checks: canvas drawn, the page's R·B_i equal to Rust's, slider, play,
/// seek, hover and orbit.
fn assert_run_page(r: &serde_json::Value) {
    assert!(f(&r["scene_colours"]) > 50.0, "blank scene: {r}");
    assert!(f(&r["joint_error"]["count"]) >= 2.0, "{r}");
    assert!(f(&r["joint_error"]["worst"]) <= 1e-9, "{r}");
    let s = &r["slider"];
    assert_ne!(s["timeStart"], s["timeEnd"], "{r}");
    assert!(
        s["timeStart"].as_str().unwrap().starts_with("t = 0.000 s"),
        "{r}"
    );
    assert_eq!(f(&s["t_after"]), f(&s["T"]));
    assert!(
        f(&s["changed_pixels"]) > 1000.0,
        "the pose did not change: {r}"
    );
    assert!(f(&r["play"]["t2"]) > f(&r["play"]["t1"]) + 0.1, "play: {r}");
    let seek = &r["seek"];
    let span = f(&s["T"]) - f(&s["t0"]);
    assert!(
        (f(&seek["t"]) - f(&seek["expected"])).abs() < 0.01 * span,
        "seek: {r}"
    );
    assert!(
        r["hover"].as_str().unwrap().starts_with("t = "),
        "hover: {r}"
    );
    assert!(f(&r["orbit_changed_pixels"]) > 1000.0, "orbit: {r}");
}

#[test]
fn simulate_writes_a_bounded_report_that_works_in_a_browser() {
    let dir = scratch("report-sim");
    let paper = dir.join("paper");
    let o = nswrist(&["simulate", "--out", paper.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let page = std::fs::read_to_string(paper.join("report.html")).unwrap();
    // 20 s at 1 kHz: 20 001 samples.
    assert!(page.len() <= 3_000_000, "{} bytes", page.len());
    let d = data(&page);
    let frames = d["frames"]["t"].as_array().unwrap().len();
    assert!((1024..=2049).contains(&frames), "{frames} frames");
    assert_eq!(f(&d["t_end"]), 20.0);
    assert_eq!(d["stages"].as_array().unwrap().len(), 4);

    // Ten times longer: the page stays as large, whatever the duration.
    let long = dir.join("long");
    let o = nswrist(&[
        "simulate",
        "--set",
        "duration=200",
        "--out",
        long.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let long_page = std::fs::read_to_string(long.join("report.html")).unwrap();
    let ld = data(&long_page);
    assert!(ld["frames"]["t"].as_array().unwrap().len() <= 2049);
    for p in ld["plots"].as_array().unwrap() {
        for s in p["series"].as_array().unwrap() {
            assert!(s["t"].as_array().unwrap().len() <= 700, "{}", s["name"]);
        }
    }
    assert!(
        long_page.len() < page.len() * 3 / 2,
        "{} vs {}",
        long_page.len(),
        page.len()
    );

    // The robot plant draws the estimate as a ghost; this wrist is miscalibrated.
    let robot = dir.join("robot");
    let o = nswrist(&[
        "simulate",
        "--scenario",
        "robot-smc-miscalibrated",
        "--out",
        robot.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let robot_page = std::fs::read_to_string(robot.join("report.html")).unwrap();
    let rd = data(&robot_page);
    assert!(rd["frames"]["estimate"].is_object());
    assert!(rd["frames"]["lengths"].is_array());

    let Some(playwright) = browser_or_skip("simulate report") else {
        return;
    };
    let r = open(
        &playwright,
        &paper.join("report.html"),
        "run",
        "simulate.png",
    );
    assert_run_page(&r);
    let r = open(&playwright, &robot.join("report.html"), "run", "robot.png");
    assert_run_page(&r);
}

#[test]
fn plan_writes_a_page_that_works_in_a_browser() {
    let dir = scratch("report-plan");
    let o = nswrist(&[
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
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let page = std::fs::read_to_string(dir.join("plan.html")).unwrap();
    assert!(page.len() <= 3_000_000);
    let d = data(&page);
    assert_eq!(d["kind"], "plan");
    assert_eq!(f(&d["t_end"]), 6.0);
    let Some(playwright) = browser_or_skip("plan page") else {
        return;
    };
    assert_run_page(&open(
        &playwright,
        &dir.join("plan.html"),
        "run",
        "plan.png",
    ));
}

#[test]
fn validate_quick_writes_a_report_that_works_in_a_browser() {
    let dir = scratch("report-validate");
    let o = Command::new(env!("CARGO_BIN_EXE_nswrist"))
        .args(["validate", "--quick", "--out", dir.to_str().unwrap()])
        .env("CI", "true")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stdout));
    let page = std::fs::read_to_string(dir.join("report.html")).unwrap();
    let d = data(&page);
    assert_eq!(d["report"]["passed"], true);
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(
        d["report"]["sections"].as_array().unwrap().len(),
        json["sections"].as_array().unwrap().len()
    );
    // A broken controller: the failed section offers the run to repeat.
    let failed = scratch("report-validate-fault");
    let o = Command::new(env!("CARGO_BIN_EXE_nswrist"))
        .args([
            "validate",
            "--quick",
            "--samples",
            "20",
            "--fault",
            "wrong-z2-sign",
        ])
        .args(["--out", failed.to_str().unwrap()])
        .env("CI", "true")
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let Some(playwright) = browser_or_skip("validate report") else {
        return;
    };
    let check = |r: &serde_json::Value, verdict: &str| {
        assert_eq!(r["verdict"], verdict, "{r}");
        assert_eq!(
            f(&r["sections"]),
            json["sections"].as_array().unwrap().len() as f64
        );
        let charts = r["chart_colours"].as_array().unwrap();
        assert_eq!(charts.len(), d["charts"].as_array().unwrap().len(), "{r}");
        assert!(charts.iter().all(|c| f(c) > 20.0), "a blank chart: {r}");
        assert!(
            r["hover"].as_str().unwrap().contains("trials"),
            "hover: {r}"
        );
    };
    let r = open(
        &playwright,
        &dir.join("report.html"),
        "validate",
        "validate.png",
    );
    check(&r, "PASSED");
    assert_eq!(r["copy_blocks"], serde_json::json!([]));
    assert!(r.get("copy").is_none(), "{r}");
    let r = open(
        &playwright,
        &failed.join("report.html"),
        "validate",
        "validate-failed.png",
    );
    check(&r, "FAILED");
    let blocks = r["copy_blocks"].as_array().unwrap();
    assert!(!blocks.is_empty(), "{r}");
    let text = blocks[0].as_str().unwrap();
    assert!(text.contains("--fault wrong-z2-sign"), "{text}");
    assert!(text.contains("[controller]"), "{text}");
    // The failing trial's own scenario, in its block, as report.json has it.
    let failed_json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(failed.join("report.json")).unwrap()).unwrap();
    let smc = failed_json["sections"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == "smc-theorem")
        .unwrap();
    let scenario = smc["first_failure_scenario"].as_str().unwrap();
    let shown = r["scenario_blocks"].as_array().unwrap();
    assert_eq!(shown.len(), 1, "{r}");
    assert!(shown[0].as_str().unwrap().ends_with(scenario), "{r}");
    assert_eq!(r["inputs_blocks"], serde_json::json!([]), "{r}");
    // Its copy button answers (clipboard or selection) without a console error, which
    // `open` asserts, and leaves the block selected; so it does without the clipboard API.
    let answered = |v: &serde_json::Value| {
        ["Copied", "Selected: press Ctrl+C"].contains(&v["button"].as_str().unwrap())
    };
    assert!(answered(&r["copy"]), "{r}");
    assert_eq!(r["copy"]["selected"], true, "{r}");
    assert!(answered(&r["copy_fallback"]), "{r}");
    assert!(f(&r["copy_fallback"]["selected_chars"]) > 100.0, "{r}");
}

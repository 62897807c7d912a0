//! The figures `nswrist simulate` writes: which files, their labels, their size.
#![allow(clippy::unwrap_used)]

mod common;

use common::{nswrist, scratch};

use std::path::Path;

fn simulate(scenario: &str, duration: &str, out: &Path) {
    let o = nswrist(&[
        "simulate",
        "--scenario",
        scenario,
        "--set",
        &format!("duration={duration}"),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The text of every `<text>` element of an SVG.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|s| {
            let body = s.split_once('>')?.1;
            Some(body.split_once("</text>")?.0.trim().to_string())
        })
        .collect()
}

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn check_labels(name: &str, svg: &str) {
    let t = texts(svg);
    assert!(t.len() > 10, "{name}: only {} labels", t.len());
    for s in &t {
        assert!(
            !(s.starts_with("-0")
                && s.trim_start_matches("-0")
                    .trim_start_matches('.')
                    .chars()
                    .all(|c| c == '0')),
            "{name}: label {s:?}"
        );
    }
    assert!(svg.len() <= 1_000_000, "{name}: {} bytes", svg.len());
}

#[test]
fn a_robot_run_writes_robot_svg_with_the_estimate_error_and_the_stroke() {
    let dir = scratch("fig-robot");
    simulate("robot-smc", "8", &dir);
    let robot = read(&dir, "robot.svg");
    check_labels("robot.svg", &robot);
    let t = texts(&robot);
    for needle in ["estimate error [rad]", "limb length [m]", "limb rate [m/s]"] {
        assert!(
            t.iter().any(|s| s == needle),
            "robot.svg lacks {needle}: {t:?}"
        );
    }
    assert!(t.iter().any(|s| s.starts_with("stroke min 0.15")), "{t:?}");
    assert!(t.iter().any(|s| s.starts_with("stroke max 0.6")), "{t:?}");
    // Log scale: decade labels.
    assert!(t.iter().any(|s| s.starts_with("1e-")), "{t:?}");
    for f in ["states.svg", "inputs.svg"] {
        check_labels(f, &read(&dir, f));
    }
}

#[test]
fn a_chain_run_has_no_robot_figure_and_draws_chattering_v2_as_a_band() {
    let dir = scratch("fig-chain");
    simulate("paper-smc", "8", &dir);
    assert!(!dir.join("robot.svg").exists());
    let inputs = read(&dir, "inputs.svg");
    check_labels("inputs.svg", &inputs);
    let t = texts(&inputs);
    assert!(t.iter().any(|s| s.contains(": inputs (")), "{t:?}");
    assert!(!inputs.contains("control effort"));
    // v2 of the sliding-mode law switches every sample: a band (polygon) and its mean.
    assert!(
        t.iter().any(|s| s.starts_with("v2 (range; mean over")),
        "{t:?}"
    );
    assert!(inputs.contains("<polygon"));
    // The disturbance is dashed, in the plot and in the legend.
    assert!(inputs.contains("stroke-dasharray"));
    let states = read(&dir, "states.svg");
    check_labels("states.svg", &states);
    // Stage labels S1..S4, each once per panel.
    let t = texts(&states);
    for s in ["S1", "S2", "S3", "S4"] {
        assert_eq!(t.iter().filter(|x| *x == s).count(), 2, "{s}: {t:?}");
    }
}

#[test]
fn a_tracking_run_overlays_the_plan() {
    let dir = scratch("fig-track");
    simulate("plan-track", "6", &dir);
    let states = read(&dir, "states.svg");
    check_labels("states.svg", &states);
    let t = texts(&states);
    for s in ["alpha plan", "beta plan", "gamma plan", "max |q - plan|"] {
        assert!(t.iter().any(|x| x == s), "{s}: {t:?}");
    }
}

/// A continuous-time run's figures say so in their titles; a sampled run's do not.
#[test]
fn a_continuous_run_is_titled_continuous() {
    for (mode, expect) in [
        ("continuous", "plan-track: states (tracking, continuous)"),
        ("sampled", "plan-track: states (tracking)"),
    ] {
        let dir = scratch(&format!("fig-{mode}"));
        let o = nswrist(&[
            "simulate",
            "--scenario",
            "plan-track",
            "--set",
            &format!("mode={mode}"),
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let t = texts(&read(&dir, "states.svg"));
        assert!(t.iter().any(|s| s == expect), "{mode}: {t:?}");
        let inputs = texts(&read(&dir, "inputs.svg"));
        assert_eq!(
            inputs.iter().any(|s| s.contains(", continuous)")),
            mode == "continuous",
            "{inputs:?}"
        );
    }
}

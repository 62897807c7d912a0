//! `nswrist validate` end to end: byte-identical reports on 1 and 2 threads, shards that
//! merge to the whole, a broken controller that fails by name, the plain progress line off
//! a terminal, and `nswrist bench`.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use nswrist_geometry::Sig;
use nswrist_validate::check::angles;

fn validate(threads: &str, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_nswrist"))
        .arg("validate")
        .args(args)
        .env("RAYON_NUM_THREADS", threads)
        .env("CI", "true")
        .output()
        .unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("nswrist-validate-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// report.json without its wall-clock figures.
fn deterministic_part(dir: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("trials_per_second");
    // Which shard files a merged report came from.
    v.as_object_mut().unwrap().remove("merged_from");
    v["sections"]
        .as_array_mut()
        .unwrap()
        .retain(|s| s["name"] != "throughput");
    v
}

const SMALL: [&str; 4] = ["--quick", "--samples", "24", "--seed"];

#[test]
fn reports_are_identical_on_one_and_two_threads() {
    let (a, b) = (scratch("t1"), scratch("t2"));
    for (threads, dir) in [("1", &a), ("2", &b)] {
        let mut args = SMALL.to_vec();
        args.extend(["11", "--out", dir.to_str().unwrap()]);
        let o = validate(threads, &args);
        assert!(
            o.status.success(),
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
    }
    assert_eq!(deterministic_part(&a), deterministic_part(&b));
    for f in [
        "report.md",
        "convergence-time.svg",
        "start-map.svg",
        "fk-drift.svg",
        "margins.svg",
    ] {
        assert!(std::fs::metadata(a.join(f)).unwrap().len() > 0, "{f}");
    }
    // Every figure but the timing ones is the same bytes in the Markdown too.
    let md = |d: &Path| {
        let text = std::fs::read_to_string(d.join("report.md")).unwrap();
        text.split("\n## throughput").next().unwrap().to_string()
    };
    assert_eq!(md(&a), md(&b));
    // The robustness sections: judged, passed, and the margins table a row per law and
    // estimator.
    let report = deterministic_part(&a);
    for name in ["faults", "margins"] {
        let s = section(&report, name);
        assert_eq!(
            (&s["passed"], &s["judged"]),
            (&true.into(), &true.into()),
            "{s}"
        );
    }
    let margins = section(&report, "margins");
    assert_eq!(
        margins["tables"][0]["rows"].as_array().unwrap().len(),
        12,
        "{margins}"
    );
    let text = std::fs::read_to_string(a.join("report.md")).unwrap();
    assert!(text.contains("\n## margins") && text.contains("| hierarchical-smc | predictive |"));
}

#[test]
fn shards_merge_into_the_same_report() {
    let whole = scratch("whole");
    let parts = scratch("parts");
    let merged = scratch("merged");
    let mut args = SMALL.to_vec();
    args.extend(["4", "--out", whole.to_str().unwrap()]);
    assert!(validate("2", &args).status.success());
    for shard in ["0/2", "1/2"] {
        let mut args = SMALL.to_vec();
        args.extend(["4", "--shard", shard, "--out", parts.to_str().unwrap()]);
        let o = validate("2", &args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let o = validate(
        "2",
        &[
            "merge",
            parts.to_str().unwrap(),
            "--out",
            merged.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(deterministic_part(&whole), deterministic_part(&merged));
    // The merged report names its shard files and their digests.
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(merged.join("report.json")).unwrap()).unwrap();
    let from = report["merged_from"].as_array().unwrap();
    assert_eq!(from.len(), 2, "{report}");
    for (k, m) in from.iter().enumerate() {
        assert!(
            m["origin"]
                .as_str()
                .unwrap()
                .ends_with(&format!("partial-{k}-of-2.json"))
        );
        assert_eq!(m["shards"], serde_json::json!([k]));
        assert_eq!(m["digest"].as_str().unwrap().len(), 64);
    }
    assert!(
        std::fs::read_to_string(merged.join("report.md"))
            .unwrap()
            .contains("Merged from:")
    );
    // A missing shard is refused.
    std::fs::remove_file(parts.join("partial-1-of-2.json")).unwrap();
    let o = validate(
        "2",
        &[
            "merge",
            parts.to_str().unwrap(),
            "--out",
            merged.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("shard 1 of 2 missing: every shard"));
}

/// Regular files under `dir` (none when it does not exist).
fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

/// A partial result with `edit` applied and its digest recomputed: a forgery a merge must
/// still refuse by its content.
fn forged(text: &str, edit: impl Fn(&mut nswrist_validate::Partial)) -> String {
    let mut p: nswrist_validate::Partial = serde_json::from_str(text).unwrap();
    edit(&mut p);
    p.digest = p.content_digest();
    serde_json::to_string(&p).unwrap()
}

#[test]
fn a_merge_refuses_what_it_cannot_prove_and_writes_nothing() {
    let parts = scratch("proof-parts");
    let other = scratch("proof-other");
    for (shard, seed, dir) in [
        ("0/2", "4", &parts),
        ("1/2", "4", &parts),
        ("1/2", "5", &other),
    ] {
        let mut args = SMALL.to_vec();
        args.extend([seed, "--shard", shard, "--out", dir.to_str().unwrap()]);
        let o = validate("2", &args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let read = |dir: &Path, k: u64| {
        std::fs::read_to_string(dir.join(format!("partial-{k}-of-2.json"))).unwrap()
    };
    let (zero, one) = (read(&parts, 0), read(&parts, 1));
    // (what, the files given to the merge, what the refusal says).
    type Case<'a> = (&'a str, Vec<(&'a str, String)>, &'a str);
    let cases: Vec<Case<'_>> = vec![
        (
            "duplicated",
            vec![
                ("a.json", zero.clone()),
                ("b.json", zero.clone()),
                ("c.json", one.clone()),
            ],
            "b.json: `shards` holds shard 0, which",
        ),
        (
            "missing",
            vec![("a.json", zero.clone())],
            "shard 1 of 2 missing",
        ),
        (
            "relabelled",
            vec![
                ("a.json", zero.replace("\"shards\":[0]", "\"shards\":[1]")),
                ("b.json", zero.clone()),
            ],
            "a.json: `digest` = ",
        ),
        (
            "renamed",
            vec![("partial-1-of-2.json", zero.clone())],
            "shard 1 of 2 missing",
        ),
        (
            "out of range",
            vec![
                ("a.json", forged(&zero, |p| p.shards = vec![5])),
                ("b.json", one.clone()),
            ],
            "a.json: `shards` holds shard 5, outside 0..2",
        ),
        (
            "tampered",
            vec![
                ("a.json", zero.replacen("\"trials\":", "\"trials\":1", 1)),
                ("b.json", one.clone()),
            ],
            "a.json: `digest`",
        ),
        (
            "mixed settings",
            vec![("a.json", zero.clone()), ("b.json", read(&other, 1))],
            "b.json: `seed` = 5 differs from 4 in",
        ),
        (
            "empty results",
            vec![
                ("a.json", forged(&zero, |p| p.results.clear())),
                ("b.json", forged(&one, |p| p.results.clear())),
            ],
            "a.json: `results` holds 0 checks (none)",
        ),
        (
            "absurd samples",
            vec![
                ("a.json", forged(&zero, |p| p.samples = u64::MAX)),
                ("b.json", one.clone()),
            ],
            "a.json: `samples` = 18446744073709551615 is outside 1..=10000000",
        ),
        (
            "map side 0",
            vec![
                ("a.json", forged(&zero, |p| p.map_side = 0)),
                ("b.json", one.clone()),
            ],
            "a.json: `map_side` = 0 is outside 2..=101",
        ),
        (
            "map side 100000",
            vec![
                ("a.json", forged(&zero, |p| p.map_side = 100_000)),
                ("b.json", one.clone()),
            ],
            "a.json: `map_side` = 100000",
        ),
        (
            "trial counts",
            vec![
                ("a.json", forged(&zero, |p| p.results[0].trials += 1)),
                ("b.json", one.clone()),
            ],
            "a.json: `results[0].trials` = ",
        ),
        (
            "not a partial",
            vec![("a.json", "{\"seed\": 1}".into())],
            "a.json: not a partial validation result: missing field `samples`",
        ),
    ];
    for (what, files, needle) in cases {
        let dir = scratch(&format!("proof-{}", what.replace(' ', "-")));
        std::fs::create_dir_all(&dir).unwrap();
        let mut args = vec!["merge".to_string()];
        for (name, text) in &files {
            std::fs::write(dir.join(name), text).unwrap();
            args.push(dir.join(name).to_str().unwrap().to_string());
        }
        let out = dir.join("out");
        args.extend(["--out".into(), out.to_str().unwrap().to_string()]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = validate("1", &args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{what}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{what}: {stderr}");
        assert!(
            stderr.contains(needle),
            "{what}: `{needle}` not in {stderr}"
        );
        assert_eq!(files_in(&out), Vec::<String>::new(), "{what}: wrote a file");
    }
    // A symlink planted at report.md: refused before report.json is written.
    let out = scratch("proof-symlink");
    std::fs::create_dir_all(&out).unwrap();
    std::os::unix::fs::symlink("/etc/hostname", out.join("report.md")).unwrap();
    let o = validate(
        "1",
        &[
            "merge",
            parts.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("report.md"));
    assert_eq!(files_in(&out), Vec::<String>::new());
}

#[test]
fn a_broken_controller_fails_and_is_named() {
    let dir = scratch("fault");
    let mut args = SMALL.to_vec();
    args.extend([
        "2",
        "--fault",
        "wrong-z2-sign",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let o = validate("2", &args);
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("validation failed: smc-theorem"),
        "{stderr}"
    );
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["passed"], false);
    assert_eq!(report["fault"], "wrong-z2-sign");
    // The failing trial's scenario: `nswrist simulate` refuses it for the same reason.
    let smc = section(&report, "smc-theorem");
    let why = smc["first_failure"].as_str().unwrap();
    let reason = &why[why.find("refused: ").unwrap() + "refused: ".len()..];
    let file = dir.join("failing.toml");
    std::fs::write(&file, smc["first_failure_scenario"].as_str().unwrap()).unwrap();
    let o = simulate(&file, &dir.join("rerun"));
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains(reason), "{reason}\n{stderr}");
    // The passing sections print no reproduction.
    let planning = section(&report, "planning");
    assert!(
        planning.get("first_failure_scenario").is_none(),
        "{planning}"
    );
    assert!(planning.get("first_failure_inputs").is_none(), "{planning}");
}

/// The section `name` of a report.json.
fn section<'a>(report: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    report["sections"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == name)
        .unwrap()
}

fn simulate(scenario: &Path, out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_nswrist"))
        .args(["simulate", "--json", "--scenario"])
        .arg(scenario)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

#[test]
fn a_failing_run_reruns_from_its_scenario_file() {
    // A base scenario too short to converge in: robot-loop fails on its first trial.
    let dir = scratch("short");
    std::fs::create_dir_all(&dir).unwrap();
    let mut base = nswrist_sim::Scenario::builtin("paper-smc").unwrap();
    base.name = "short".into();
    base.duration = 0.5;
    let base_file = dir.join("short.toml");
    std::fs::write(&base_file, base.to_toml_string().unwrap()).unwrap();
    let mut args = SMALL.to_vec();
    args.extend(["6", "--scenario", base_file.to_str().unwrap()]);
    args.extend(["--out", dir.to_str().unwrap()]);
    let o = validate("2", &args);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap();
    let robot = section(&report, "robot-loop");
    assert_eq!(robot["passed"], false);
    let toml = robot["first_failure_scenario"].as_str().unwrap();
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.contains(toml.trim_end()), "report.md lacks the scenario");
    let file = dir.join("failing.toml");
    std::fs::write(&file, toml).unwrap();
    let o = simulate(&file, &dir.join("rerun"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // The rerun ends where the trial did: the same stop, time and final error.
    let scenario = nswrist_sim::Scenario::from_toml_str(toml, "failing.toml", &[]).unwrap();
    let error: Vec<f64> = summary["final"]["error"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_f64().unwrap())
        .collect();
    let expected = format!(
        "start {}: {} at t = {} s, final error {}",
        angles(scenario.initial.euler),
        summary["stop_reason"].as_str().unwrap(),
        Sig(summary["t_end"].as_f64().unwrap()),
        angles([error[0], error[1], error[2]])
    );
    let why = robot["first_failure"].as_str().unwrap();
    assert!(why.contains(&expected), "{why}\n{expected}");
}

#[test]
fn bad_flags_exit_2() {
    for (args, needle) in [
        (vec!["--shard", "2/2"], "shard"),
        (vec!["--samples", "0"], "samples"),
        (vec!["--scenario", "nope"], "nope"),
        (
            vec!["--seed", "-1"],
            "--seed <SEED>': expected a whole number",
        ),
        (
            vec!["--samples", "1e3"],
            "--samples <SAMPLES>': expected a whole number",
        ),
    ] {
        let o = validate("1", &args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(needle),
            "{args:?}"
        );
    }
}

#[test]
fn off_a_terminal_progress_is_a_plain_line_with_done_total_and_eta() {
    let dir = scratch("progress");
    let mut args = SMALL.to_vec();
    args.extend(["3", "--out", dir.to_str().unwrap()]);
    // The interval (10 s by default) set to 0 s: a line at every progress report.
    let o = Command::new(env!("CARGO_BIN_EXE_nswrist"))
        .arg("validate")
        .args(&args)
        .env("RAYON_NUM_THREADS", "2")
        .env("NSWRIST_PROGRESS_INTERVAL", "0")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stderr = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("validate: "))
        .collect();
    assert!(lines.len() > 3, "{stderr}");
    // "validate: D/T trials (check), Es elapsed, ETA Xs" with D <= T, T the same throughout.
    let mut totals = Vec::new();
    for l in &lines {
        let counts = l["validate: ".len()..].split(' ').next().unwrap();
        let (d, t) = counts.split_once('/').unwrap();
        let (d, t): (u64, u64) = (d.parse().unwrap(), t.parse().unwrap());
        assert!(d <= t, "{l}");
        assert!(l.contains(" ETA "), "{l}");
        totals.push(t);
    }
    assert!(totals.windows(2).all(|w| w[0] == w[1]), "{stderr}");
    // The last line of a finished run counts every trial but possibly the last check's.
    let last = lines.last().unwrap();
    assert!(
        last.contains("margins") || last.contains("faults"),
        "{last}"
    );
}

#[test]
fn bench_prints_json_and_a_table() {
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_nswrist"))
            .arg("bench")
            .args(args)
            .env("RAYON_NUM_THREADS", "2")
            .output()
            .unwrap()
    };
    let o = run(&["--quick", "--repeats", "1", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["repeats"], 1);
    let names: Vec<&str> = v["measurements"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            assert_eq!(m["timings"].as_array().unwrap().len(), 1);
            assert!(m["median_seconds"].as_f64().unwrap() > 0.0, "{m}");
            m["name"].as_str().unwrap()
        })
        .collect();
    for needle in [
        "run paper-smc",
        "robot-smc sample",
        "FK step (screw)",
        "FK step (magnus)",
        "controller step",
        "Monte Carlo trials, 1 thread",
        "Monte Carlo trials, 2 threads",
    ] {
        assert!(
            names.iter().any(|n| n.starts_with(needle)),
            "{needle}: {names:?}"
        );
    }
    assert!(v["speedup_1_to_2_threads"].as_f64().unwrap() > 0.0);
    let o = run(&["--quick", "--repeats", "3"]);
    assert!(o.status.success());
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.starts_with("median of 3 timings"), "{table}");
    assert!(table.contains("speed-up from 1 to 2 threads"), "{table}");
    assert_eq!(run(&["--repeats", "0"]).status.code(), Some(2));
}

//! `nswrist validate` end to end: byte-identical reports on 1 and 2 threads, shards that
//! merge to the whole, and a broken controller that fails by name.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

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
    ] {
        assert!(std::fs::metadata(a.join(f)).unwrap().len() > 0, "{f}");
    }
    // Every figure but the timing ones is the same bytes in the Markdown too.
    let md = |d: &Path| {
        let text = std::fs::read_to_string(d.join("report.md")).unwrap();
        text.split("\n## throughput").next().unwrap().to_string()
    };
    assert_eq!(md(&a), md(&b));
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
    assert!(String::from_utf8_lossy(&o.stderr).contains("every shard"));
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
}

#[test]
fn bad_flags_exit_2() {
    for (args, needle) in [
        (vec!["--shard", "2/2"], "shard"),
        (vec!["--samples", "0"], "samples"),
        (vec!["--scenario", "nope"], "nope"),
    ] {
        let o = validate("1", &args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(needle),
            "{args:?}"
        );
    }
}

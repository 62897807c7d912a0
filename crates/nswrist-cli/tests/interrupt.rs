//! Nothing left behind: a run interrupted by SIGINT or SIGTERM, killed, or refused leaves
//! its output folder as it was: every file of a run in place, or none, no temporary file,
//! and no folder the run made. Each test spawns the binary, signals it and looks.
#![allow(clippy::unwrap_used)]

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::{assert_bad_input, nswrist, scratch};

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_nswrist"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn signal(child: &Child, name: &str) {
    let pid = child.id().to_string();
    assert!(
        Command::new("kill")
            .args([&format!("-{name}"), &pid])
            .status()
            .unwrap()
            .success()
    );
}

/// Every name in `dir`, sorted (none when it does not exist).
fn names(dir: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut v: Vec<String> = entries
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Wait until `dir` holds a temporary file, as a run streaming its trace does.
fn wait_for_temporary(dir: &Path, child: &mut Child) {
    let start = Instant::now();
    while !names(dir).iter().any(|n| n.ends_with(".tmp")) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before its trace was seen"
        );
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no temporary file appeared"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn out(dir: &Path) -> &str {
    dir.to_str().unwrap()
}

/// The folder a run makes is gone again after SIGINT or SIGTERM, with its files, and the
/// exit code is 128 + the signal.
#[test]
fn an_interrupted_simulate_removes_the_folder_it_made() {
    let base = scratch("int-made");
    for (sig, code) in [("INT", 130), ("TERM", 143)] {
        let dir = base.join(format!("new-{sig}/deeper"));
        let mut child = spawn(&["simulate", "--set", "duration=2000", "--out", out(&dir)]);
        wait_for_temporary(&dir, &mut child);
        signal(&child, sig);
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(code));
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(stderr.contains(&format!("SIG{sig}")), "{stderr}");
        assert!(stderr.contains("not written"), "{stderr}");
        assert_eq!(names(&base), Vec::<String>::new(), "SIG{sig} left folders");
    }
    std::fs::remove_dir_all(&base).unwrap();
}

/// A folder that existed before keeps what it held (a former run's complete set), and
/// nothing else, whenever the signal comes: during the trace, or while the files are
/// rendered and renamed. Each try ends with the old set or a complete new one.
#[test]
fn a_signal_at_any_moment_leaves_the_old_set_or_the_new_one() {
    let dir = scratch("int-any");
    let first = nswrist(&["simulate", "--set", "duration=1", "--out", out(&dir)]);
    assert!(first.status.success());
    let files = names(&dir);
    assert_eq!(files.len(), 6, "{files:?}");
    let old = std::fs::read(dir.join("summary.json")).unwrap();
    // About as long as the run, so that some signals land in its last moments.
    let start = Instant::now();
    let timed = nswrist(&["simulate", "--set", "duration=40", "--out", out(&dir)]);
    assert!(timed.status.success());
    let run = start.elapsed();
    let (mut interrupted, mut completed) = (0, 0);
    for k in 0..8u32 {
        std::fs::write(dir.join("summary.json"), &old).unwrap();
        std::fs::write(dir.join("trace.csv"), "old\n").unwrap();
        let child = spawn(&["simulate", "--set", "duration=40", "--out", out(&dir)]);
        std::thread::sleep(run.mul_f64(0.5 + 0.1 * f64::from(k)));
        signal(&child, "INT");
        let o = child.wait_with_output().unwrap();
        assert_eq!(names(&dir), files, "try {k}: {:?}", o.status);
        let summary = std::fs::read(dir.join("summary.json")).unwrap();
        let trace = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
        // The old set, or the whole new one: never a new trace beside an old summary.
        let new = summary != old;
        assert_eq!(trace != "old\n", new, "try {k}: summary and trace disagree");
        if new {
            assert_eq!(trace.lines().count(), 40_002, "try {k}");
        }
        match o.status.code() {
            Some(130) => interrupted += 1,
            Some(0) => {
                completed += 1;
                assert!(new, "try {k}");
            }
            other => panic!("try {k}: exit {other:?}"),
        }
    }
    eprintln!("{interrupted} tries interrupted, {completed} completed");
    assert!(
        interrupted > 0,
        "no try was interrupted ({completed} completed)"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `plan` writes its four files only after its own checks, each to a temporary name: a
/// plan interrupted before its end leaves no plan.csv or plan.svg, and no folder. This
/// plan (900,001 rows) takes about 2 s here; the signal comes when plan.csv appears (it
/// must not, before the end) or after 0.4 s.
#[test]
fn an_interrupted_plan_writes_nothing() {
    let base = scratch("int-plan");
    for (sig, code) in [("INT", 130), ("TERM", 143)] {
        let dir = base.join(format!("plan-{sig}"));
        let mut child = spawn(&[
            "plan",
            "--from",
            "1,0.5,0.1",
            "--to",
            "0,0,0",
            "--objective",
            "feasible",
            "--time",
            "3000",
            "--rate",
            "300",
            "--out",
            out(&dir),
        ]);
        let start = Instant::now();
        while !dir.join("plan.csv").exists() && start.elapsed() < Duration::from_millis(400) {
            std::thread::sleep(Duration::from_millis(5));
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the plan ended within {:?}: make it longer",
            start.elapsed()
        );
        signal(&child, sig);
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(code));
        assert_eq!(names(&base), Vec::<String>::new(), "SIG{sig}");
    }
    std::fs::remove_dir_all(&base).unwrap();
}

/// A run killed with SIGKILL cannot clean up: its trace.csv.PID.tmp stays. The next run
/// in that folder removes it, says so on stderr, and leaves only its own files.
#[test]
fn a_killed_runs_temporary_file_is_removed_by_the_next_run() {
    let dir = scratch("int-kill");
    let mut child = spawn(&["simulate", "--set", "duration=2000", "--out", out(&dir)]);
    wait_for_temporary(&dir, &mut child);
    let stale = format!("trace.csv.{}.tmp", child.id());
    signal(&child, "KILL");
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), None, "killed by a signal");
    let left = names(&dir);
    assert_eq!(left, std::slice::from_ref(&stale), "{left:?}");
    let next = nswrist(&["simulate", "--set", "duration=1", "--out", out(&dir)]);
    assert!(next.status.success());
    let stderr = String::from_utf8_lossy(&next.stderr);
    assert!(
        stderr.contains("warning: removed") && stderr.contains(&stale),
        "{stderr}"
    );
    let left = names(&dir);
    assert_eq!(left.len(), 6, "{left:?}");
    assert!(left.iter().all(|n| !n.ends_with(".tmp")), "{left:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Refused runs make nothing: an unsafe target among the outputs refuses `plan` before
/// its work and `simulate` before its run, and neither makes the folder they were given.
#[test]
fn a_refused_run_makes_nothing() {
    let base = scratch("int-refused");
    std::fs::create_dir_all(base.join("plan")).unwrap();
    std::os::unix::fs::symlink("/tmp/nswrist-victim", base.join("plan/plan.svg")).unwrap();
    let o = nswrist(&[
        "plan",
        "--from",
        "1,0.5,0.1",
        "--to",
        "0,0,0",
        "--time",
        "4",
        "--out",
        out(&base.join("plan")),
    ]);
    assert_bad_input(&o, "plan.svg");
    assert_eq!(names(&base.join("plan")), ["plan.svg"]);
    assert!(!Path::new("/tmp/nswrist-victim").exists());
    // Below a regular file: nothing can be made, and nothing is.
    std::fs::write(base.join("file"), "x").unwrap();
    let below: PathBuf = base.join("file/sub");
    let o = nswrist(&["simulate", "--set", "duration=1", "--out", out(&below)]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(names(&base), ["file", "plan"]);
    std::fs::remove_dir_all(&base).unwrap();
}

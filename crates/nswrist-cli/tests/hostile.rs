//! The binary against hostile input (issue 25): FIFOs, devices and folders given as files,
//! huge, deep and non-UTF-8 files, absurd counts, keys the run does not read, a solver
//! that fails. Every case runs under a 512 MB address-space limit (`ulimit -v`) and a time
//! limit, exits with its code and one line on stderr naming the fault, and leaves no file
//! behind. A case that blocks, aborts (an allocation past the limit is an abort) or
//! panics fails its test.
#![allow(clippy::unwrap_used)]

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::scratch;

/// The address-space limit of every run, KiB.
const MEMORY_KIB: u64 = 512 * 1024;

/// The longest a case may take before it counts as blocked.
const TIME_LIMIT: Duration = Duration::from_secs(120);

/// Run `nswrist args` in `dir` under [`MEMORY_KIB`] and [`TIME_LIMIT`].
fn limited(dir: &Path, args: &[&str]) -> (Output, Duration) {
    let start = Instant::now();
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {MEMORY_KIB} && exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_nswrist"))
        .args(args)
        .current_dir(dir)
        .env("CI", "true")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    loop {
        if child.try_wait().unwrap().is_some() {
            return (child.wait_with_output().unwrap(), start.elapsed());
        }
        if start.elapsed() > TIME_LIMIT {
            let _ = child.kill();
            let out = child.wait_with_output().unwrap();
            panic!(
                "{args:?} blocked for {TIME_LIMIT:?}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Every regular file under `dir`, relative.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let e = e.unwrap();
            let t = e.file_type().unwrap();
            if t.is_dir() {
                stack.push(e.path());
            } else if t.is_file() {
                out.push(e.path().strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

/// Run one case: exit `code`, one line on stderr containing `needle`, no new file in
/// `dir`, no panic.
fn case(dir: &Path, args: &[&str], code: i32, needle: &str) -> Duration {
    let before = files(dir);
    let (out, took) = limited(dir, args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(code),
        "{args:?} (signal or wrong code): {stderr}"
    );
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
    assert!(
        stderr.contains(needle),
        "{args:?}: `{needle}` not in: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert_eq!(files(dir), before, "{args:?} left a file behind");
    took
}

fn fifo(path: &Path) {
    let made = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(made.success());
}

/// A sparse file of `len` bytes (no disk space).
fn sparse(path: &Path, len: u64) {
    std::fs::File::create(path).unwrap().set_len(len).unwrap();
}

const GEOMETRY: &str = "base_joints = [[0.1414213562373095, 0.1414213562373095, -0.3], \
    [0.1414213562373095, -0.1414213562373095, -0.3]]\n\
    platform_joints = [[0.10606601717798213, 0.10606601717798213, 0.05], \
    [0.10606601717798213, -0.10606601717798213, 0.05]]\n";

#[test]
fn fifos_devices_and_folders_are_not_regular_files_and_never_block() {
    let dir = scratch("hostile-special");
    fifo(&dir.join("f"));
    std::fs::create_dir(dir.join("d")).unwrap();
    let shards = dir.join("shards");
    std::fs::create_dir(&shards).unwrap();
    std::os::unix::fs::symlink("/dev/zero", shards.join("partial-0-of-1.json")).unwrap();
    for (input, found) in [
        ("f", "(it is a FIFO)"),
        ("/dev/zero", "(it is a character device)"),
        ("d", "(it is a directory)"),
    ] {
        let took = case(
            &dir,
            &["ik", "--euler", "0,0,0", "--geometry", input],
            2,
            &format!("geometry file {input} is not a regular file {found}"),
        );
        assert!(took < Duration::from_secs(30), "{input}: {took:?}");
        case(
            &dir,
            &[
                "simulate",
                "--scenario",
                "robot-smc",
                "--true-geometry",
                input,
                "--out",
                "o",
            ],
            2,
            &format!("geometry file {input} is not a regular file {found}"),
        );
        case(
            &dir,
            &["calibrate", "--data", input],
            2,
            &format!("--data: CSV file {input} is not a regular file {found}"),
        );
        case(
            &dir,
            &["fk", "--initial", "0,0,0", "--lengths", input],
            2,
            &format!("--lengths: CSV file {input} is not a regular file {found}"),
        );
        case(
            &dir,
            &["simulate", "--scenario", input, "--out", "o"],
            2,
            &format!("scenario file {input} is not a regular file {found}"),
        );
        case(
            &dir,
            &["fmu", "--library", input, "--out", "w.fmu"],
            2,
            &format!("shared library {input} is not a regular file {found}"),
        );
    }
    case(
        &dir,
        &["validate", "merge", "f"],
        2,
        "partial result f is not a regular file (it is a FIFO)",
    );
    case(
        &dir,
        &["validate", "merge", "shards", "--out", "o"],
        2,
        "partial-0-of-1.json is not a regular file (it is a character device)",
    );
    // A missing file is another message.
    case(
        &dir,
        &["ik", "--euler", "0,0,0", "--geometry", "none.toml"],
        2,
        "geometry file none.toml does not exist",
    );
    case(
        &dir,
        &["simulate", "--scenario", "none.toml"],
        2,
        "scenario file none.toml does not exist",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn huge_files_are_refused_with_the_limit_before_they_are_read() {
    let dir = scratch("hostile-huge");
    sparse(&dir.join("big.csv"), 4 << 30);
    sparse(&dir.join("big.toml"), 2 << 20);
    sparse(&dir.join("big.json"), 32 << 20);
    sparse(&dir.join("big.so"), 300 << 20);
    for (args, needle) in [
        (
            vec!["fk", "--initial", "0,0,0", "--lengths", "big.csv"],
            "larger than the limit of 1073741824 bytes",
        ),
        (
            vec!["calibrate", "--data", "big.csv"],
            "larger than the limit of 1073741824 bytes",
        ),
        (
            vec!["simulate", "--scenario", "big.toml"],
            "larger than the limit of 1048576 bytes",
        ),
        (
            vec!["ik", "--euler", "0,0,0", "--geometry", "big.toml"],
            "larger than the limit of 65536 bytes",
        ),
        (
            vec!["validate", "merge", "big.json"],
            "larger than the limit of 16777216 bytes",
        ),
        (
            vec!["fmu", "--library", "big.so", "--out", "w.fmu"],
            "larger than the limit of 268435456 bytes",
        ),
    ] {
        let took = case(&dir, &args, 2, needle);
        assert!(took < Duration::from_secs(30), "{args:?}: {took:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn deep_and_long_toml_is_refused_before_parsing() {
    let dir = scratch("hostile-deep");
    let deep_key = vec!["a"; 20_000].join(".");
    std::fs::write(
        dir.join("key.toml"),
        format!("name = \"x\"\n{deep_key} = 1\n"),
    )
    .unwrap();
    let brackets = format!(
        "name = \"x\"\na = {}{}\n",
        "[".repeat(100_000),
        "]".repeat(100_000)
    );
    std::fs::write(dir.join("array.toml"), &brackets).unwrap();
    // 20 000 levels: within the geometry file's 64 KiB.
    let geometry = format!("a = {}{}\n", "[".repeat(20_000), "]".repeat(20_000));
    std::fs::write(dir.join("geometry.toml"), &geometry).unwrap();
    let long = format!(
        "{GEOMETRY}length_offsets = [{}]\n",
        vec!["0"; 5000].join(",")
    );
    std::fs::write(dir.join("long.toml"), &long).unwrap();
    for (args, needle) in [
        (
            vec!["simulate", "--scenario", "key.toml"],
            "key.toml:2: nested deeper than 16 levels",
        ),
        (
            vec!["simulate", "--scenario", "array.toml"],
            "array.toml:2: nested deeper than 16 levels",
        ),
        (
            vec!["validate", "--scenario", "array.toml"],
            "array.toml:2: nested deeper than 16 levels",
        ),
        (
            vec!["ik", "--euler", "0,0,0", "--geometry", "geometry.toml"],
            "geometry.toml:1: nested deeper",
        ),
        (
            vec!["ik", "--euler", "0,0,0", "--geometry", "long.toml"],
            "long.toml:3: an array of more than 4096 values",
        ),
    ] {
        case(&dir, &args, 2, needle);
    }
    // Any depth of --set: 20 000 parts and 100 000 brackets are refused at the --set.
    let set = format!("{deep_key}=1");
    case(
        &dir,
        &["simulate", "--set", &set],
        2,
        "a key has at most 8 dotted parts, this one has 20000",
    );
    let set = format!("x={}", "[".repeat(100_000));
    case(&dir, &["simulate", "--set", &set], 2, "--set x=[[[[");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn non_utf8_input_names_the_argument_or_the_file() {
    use std::os::unix::ffi::OsStrExt;
    let dir = scratch("hostile-utf8");
    std::fs::write(dir.join("s.toml"), b"name = \"a\xffb\"\n").unwrap();
    case(
        &dir,
        &["simulate", "--scenario", "s.toml"],
        2,
        "scenario file s.toml is not UTF-8 text (invalid byte at offset 9)",
    );
    std::fs::write(dir.join("r.csv"), b"t,d1,d2\n0,0.35\xff,0.35\n").unwrap();
    case(
        &dir,
        &["fk", "--initial", "0,0,0", "--lengths", "r.csv"],
        2,
        "r.csv:2",
    );
    // A flag's value that is not UTF-8: clap's message does not say which.
    let before = files(&dir);
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {MEMORY_KIB} && exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_nswrist"))
        .arg("simulate")
        .arg("--set")
        .arg(std::ffi::OsStr::from_bytes(b"name=\xff"))
        .current_dir(&dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("the value of --set is not valid UTF-8"),
        "{stderr}"
    );
    assert_eq!(files(&dir), before);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_count_is_capped_and_negative_values_are_values() {
    let dir = scratch("hostile-counts");
    for (args, needle) in [
        (
            vec!["validate", "--samples", "18446744073709551615"],
            "'--samples <SAMPLES>': expected a whole number from 1 to 10000000, found `18446744073709551615`",
        ),
        (
            vec!["validate", "--samples", "0"],
            "expected a whole number from 1 to 10000000, found `0`",
        ),
        (vec!["validate", "--shard", "5/2", "--quick"], "`shard`"),
        (
            vec!["validate", "--shard", "0/99999", "--quick"],
            "at most 4096 shards",
        ),
        (
            vec!["simulate", "--bench", "1000000000"],
            "N must be from 1 to 10000",
        ),
        (
            vec!["bench", "--workload", "fk-step", "--iterations", "2000000"],
            "for '--iterations <ITERATIONS>'",
        ),
        (
            vec!["bench", "--repeats", "-1"],
            "invalid value '-1' for '--repeats <REPEATS>'",
        ),
        (
            vec!["simulate", "--trace-rate", "-inf"],
            "invalid value '-inf' for '--trace-rate <HZ>'",
        ),
        (
            vec!["plan", "--from", "0,0,0", "--to", "1,0,0", "--time", "-inf"],
            "--time: -inf must be a positive number of seconds",
        ),
        (
            vec![
                "plan", "--from", "0,0,0", "--to", "1,0,0", "--time", "1", "--c", "-nan",
            ],
            "`c`",
        ),
    ] {
        case(&dir, &args, 2, needle);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn keys_the_run_does_not_read_are_refused_with_the_reason() {
    let dir = scratch("hostile-unused");
    std::fs::write(dir.join("g.toml"), GEOMETRY).unwrap();
    for (args, needle) in [
        (
            vec!["simulate", "--true-geometry", "g.toml", "--out", "o"],
            "--true-geometry g.toml: the wrist as built is read only by the robot plant",
        ),
        (
            vec!["simulate", "--set", "ode.rtol=1e-6", "--out", "o"],
            "--set ode.rtol=1e-6: `ode.rtol` = 0.000001: the [ode] tolerances are read only by mode = \"continuous\"",
        ),
        (
            vec!["simulate", "--set", "sensor.noise_std=1e-6", "--out", "o"],
            "`sensor.noise_std` = 0.000001: [sensor] is read only by plant = \"robot\"",
        ),
        (
            vec!["simulate", "--set", "fault.stuck_limb=1", "--out", "o"],
            "`fault.stuck_limb` = 1: [fault] is read only by plant = \"robot\"",
        ),
        (
            vec![
                "simulate",
                "--scenario",
                "robot-smc",
                "--set",
                "estimator.gate=20",
                "--out",
                "o",
            ],
            "`estimator.gate` = 20.0: [estimator] is read only by sensor.fk = \"predictive\"",
        ),
        (
            vec!["simulate", "--set", "substeps=8", "--out", "o"],
            "`substeps` = 8: substeps are read only by integrator = \"rk4\"",
        ),
        (
            vec![
                "plan",
                "--from",
                "0,0,0",
                "--to",
                "1,0,0",
                "--objective",
                "time",
                "--time",
                "1e9",
                "--out",
                "o",
            ],
            "--time: 1e+09 s is not read by --objective time",
        ),
        (vec!["bench", "--iterations", "5"], "--workload <NAME>"),
    ] {
        case(&dir, &args, 2, needle);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_failed_solve_exits_1_and_writes_nothing() {
    let dir = scratch("hostile-ode");
    let args = [
        "simulate",
        "--scenario",
        "paper-discontinuous",
        "--set",
        "mode=continuous",
        "--set",
        "ode.rtol=1e-30",
        "--set",
        "ode.atol=1e-300",
        "--out",
        "o",
    ];
    case(
        &dir,
        &args,
        1,
        "run failed: solver-failed (at t = 0.001 s: the adaptive step fell below round-off at t = 0 s); nothing written",
    );
    let json: Vec<&str> = args.iter().copied().chain(["--json"]).collect();
    case(&dir, &json, 1, "solver-failed");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn records_of_one_row_or_absurd_times_are_refused() {
    let dir = scratch("hostile-fk");
    let d = "0.3535533905932738";
    std::fs::write(dir.join("one.csv"), format!("t,d1,d2\n0,{d},{d}\n")).unwrap();
    case(
        &dir,
        &[
            "fk",
            "--initial",
            "0,0,0",
            "--lengths",
            "one.csv",
            "--out",
            "o.csv",
        ],
        2,
        "one.csv: one row only",
    );
    std::fs::write(
        dir.join("far.csv"),
        format!("t,d1,d2\n0,{d},{d}\n1e300,{d},{d}\n"),
    )
    .unwrap();
    case(
        &dir,
        &[
            "fk",
            "--initial",
            "0,0,0",
            "--lengths",
            "far.csv",
            "--out",
            "o.csv",
        ],
        2,
        "far.csv:3: `t` = 1e+300 s is outside |t| <= 1e+09 s",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_fmu_library_must_be_an_elf_shared_object_with_the_cycle() {
    let dir = scratch("hostile-fmu");
    std::fs::write(dir.join("lib.toml"), "name = \"x\"\n").unwrap();
    case(
        &dir,
        &["fmu", "--library", "lib.toml", "--out", "w.fmu"],
        2,
        "--library lib.toml: not an ELF shared object",
    );
    let mut text = vec![b'a'; 100 << 20];
    text[0] = b'#';
    std::fs::write(dir.join("big.txt"), &text).unwrap();
    case(
        &dir,
        &["fmu", "--library", "big.txt", "--out", "w.fmu"],
        2,
        "not an ELF shared object",
    );
    // An ELF executable is not a shared object with the FMU's functions.
    let exe = env!("CARGO_BIN_EXE_nswrist");
    case(
        &dir,
        &["fmu", "--library", exe, "--out", "w.fmu"],
        2,
        "--library",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn messages_name_the_key_the_value_and_the_place() {
    let dir = scratch("hostile-messages");
    std::fs::write(
        dir.join("same.toml"),
        "base_joints = [[0.2, 0.0, -0.3], [0.2, 0.0, -0.3]]\nplatform_joints = [[0.1, 0.1, 0.05], [0.1, -0.1, 0.05]]\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("dup.toml"),
        "name = \"x\"\nduration = 1\nduration = 2\n",
    )
    .unwrap();
    std::fs::write(dir.join("str.toml"), "name = \"x\\q\"\n").unwrap();
    std::fs::write(
        dir.join("fmu.toml"),
        "name = \"x\"\nduration = 1.0\nsample_time = -1e-3\nplant = \"robot\"\n[initial]\neuler = [0.1, 0, 0]\n[controller]\nkind = \"hierarchical-smc\"\n",
    )
    .unwrap();
    for (args, needle) in [
        (
            vec!["simulate", "--set", "a.b.c.d=1"],
            "--set a.b.c.d=1: key `a`: unknown field `a`",
        ),
        (
            vec!["simulate", "--set", "ode.foo=1"],
            "--set ode.foo=1: key `ode.foo`: unknown field `foo`",
        ),
        (
            vec!["simulate", "--set", "controller.kind=tracking"],
            "--set controller.kind=tracking: `controller.kind` = \"tracking\": tracking needs a [plan] table",
        ),
        (
            vec!["ik", "--euler", "0,0,0", "--geometry", "same.toml"],
            "same.toml:1: the two `base_joints` are 0 m apart",
        ),
        (
            vec!["simulate", "--scenario", "dup.toml"],
            "dup.toml:3: key `duration`: duplicate key",
        ),
        (
            vec!["simulate", "--scenario", "str.toml"],
            "str.toml:1: key `name`: ",
        ),
        (
            vec!["fmu", "--scenario", "fmu.toml", "--out", "w.fmu"],
            "fmu.toml:3: `sample_time` = -0.001",
        ),
    ] {
        case(&dir, &args, 2, needle);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_plan_too_long_for_its_table_is_refused_at_once() {
    let dir = scratch("hostile-plan");
    let took = case(
        &dir,
        &[
            "plan",
            "--from",
            "1,0.5,0.1",
            "--to",
            "0,0,0",
            "--objective",
            "energy",
            "--time",
            "1e4",
            "--out",
            "o",
        ],
        2,
        "--time: 10000 s x --rate 1000 = 1e+07 rows is more than the 1e+06 rows a plan table holds",
    );
    assert!(took < Duration::from_secs(5), "{took:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn workspace_and_design_refuse_hostile_input_before_any_work() {
    let dir = scratch("hostile-workspace");
    fifo(&dir.join("f"));
    std::fs::create_dir(dir.join("d")).unwrap();
    let shards = dir.join("shards");
    std::fs::create_dir(&shards).unwrap();
    std::os::unix::fs::symlink("/dev/zero", shards.join("workspace-partial-0-of-1.json")).unwrap();
    sparse(&dir.join("big.json"), 700 << 20);
    // A shard that claims 2^64 - 1 shards: refused before a slot is allocated for each.
    let claim = r#"{"spec":{"c":1.0,"sampling":{"kind":"grid","alpha":2,"beta":2,"gamma":2},"stroke":[0.15,0.6],"thresholds":[50.0]},"geometry":{"base_joints":[[0.1414213562373095,0.1414213562373095,-0.3],[0.1414213562373095,-0.1414213562373095,-0.3]],"platform_joints":[[0.10606601717798213,0.10606601717798213,0.05],[0.10606601717798213,-0.10606601717798213,0.05]]},"shard":{"index":0,"count":18446744073709551615},"figures":[]}"#;
    std::fs::write(dir.join("claim.json"), claim).unwrap();
    for (input, found) in [
        ("f", "(it is a FIFO)"),
        ("/dev/zero", "(it is a character device)"),
        ("d", "(it is a directory)"),
    ] {
        let took = case(
            &dir,
            &["workspace", "--geometry", input, "--out", "o"],
            2,
            &format!("geometry file {input} is not a regular file {found}"),
        );
        assert!(took < Duration::from_secs(30), "{input}: {took:?}");
        case(
            &dir,
            &["validate", "--quick", "--geometry", input, "--out", "o"],
            2,
            &format!("geometry file {input} is not a regular file {found}"),
        );
    }
    for (args, needle) in [
        (
            vec!["workspace", "merge", "f", "--out", "o"],
            "workspace shard f is not a regular file (it is a FIFO)",
        ),
        (
            vec!["workspace", "merge", "shards", "--out", "o"],
            "workspace-partial-0-of-1.json is not a regular file (it is a character device)",
        ),
        (
            vec!["workspace", "merge", "big.json", "--out", "o"],
            "workspace shard big.json is larger than the limit of 672137216 bytes",
        ),
        (
            vec!["workspace", "merge", "claim.json", "--out", "o"],
            "shard count 18446744073709551615: expected 1 to 4096",
        ),
        (
            vec!["workspace", "--c", "NaN", "--out", "o"],
            "--c: `c` = NaN: expected in (0, pi/2) rad",
        ),
        (
            vec!["workspace", "--stroke", "-0.1,0.6", "--out", "o"],
            "--stroke: `stroke` = -0.1",
        ),
        (
            vec!["workspace", "--grid", "100001,100001,100001", "--out", "o"],
            "--grid: `grid` = 1000030000300001: expected at most 2000000 poses in all",
        ),
        (
            vec![
                "workspace",
                "--samples",
                "18446744073709551615",
                "--out",
                "o",
            ],
            "--samples: `samples` = 18446744073709551615: expected 1 to 2000000 poses",
        ),
        (
            vec!["workspace", "--thresholds", "1e400", "--out", "o"],
            "--thresholds: `thresholds` = inf",
        ),
        (
            vec!["workspace", "--shard", "0/99999", "--out", "o"],
            "--shard: `shard` = `0/99999`: expected I/N with whole numbers 0 <= I < N <= 4096",
        ),
        (
            vec!["design", "--search-grid", "100001,100001,2", "--out", "o"],
            "--search-grid: `search_grid` = 20000400002: expected at most 2000000 poses in all",
        ),
        (
            vec!["design", "--check-grid", "2000,2000,2", "--out", "o"],
            "--check-grid: `check_grid` = 8000000",
        ),
        (
            vec!["design", "--search-grid", "100,100,100", "--out", "o"],
            "the search would evaluate the wrist at up to",
        ),
        (
            vec![
                "design",
                "--particles",
                "10000",
                "--iterations",
                "100000",
                "--polish",
                "100000",
                "--pareto",
                "speed",
                "--pareto-points",
                "64",
                "--out",
                "o",
            ],
            "× 65 searches), more than 2000000000",
        ),
        (
            vec!["design", "--c", "-nan", "--out", "o"],
            "--c: `c` = NaN",
        ),
        (
            vec!["design", "--base-height", "-inf,0.1", "--out", "o"],
            "for '--base-height <BASE_HEIGHT>': `-inf` is not a finite number",
        ),
    ] {
        let took = case(&dir, &args, 2, needle);
        assert!(took < Duration::from_secs(30), "{args:?}: {took:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A reader that leaves (`nswrist scenarios --keys | head`) ends the run quietly with
/// exit code 141, as a shell reports SIGPIPE, and no panic: the read end of the pipe is
/// closed before the binary starts, so its first write fails.
#[test]
fn a_closed_stdout_ends_the_run_quietly_with_141() {
    for args in [
        &["scenarios", "--keys"][..],
        &["ik", "--euler", "0.1,0.2,0.3"],
    ] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let out = Command::new(env!("CARGO_BIN_EXE_nswrist"))
            .args(args)
            .stdout(Stdio::from(writer))
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(141), "{args:?}: {stderr}");
        assert!(stderr.is_empty(), "{args:?}: {stderr}");
    }
}

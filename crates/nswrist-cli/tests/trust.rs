//! Trustworthy output (issue 10): streaming traces, safe files, signals, errors that name
//! the real fault, exit codes, and one convergence definition. One test per behaviour.
#![allow(clippy::unwrap_used)]

mod common;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{assert_bad_input, json, nswrist, scratch};

fn out_dir(dir: &std::path::Path) -> String {
    dir.to_str().unwrap().to_string()
}

/// Exit code 1 and one line on stderr containing `needle`.
fn assert_run_failure(out: &std::process::Output, needle: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "stderr: {stderr}");
    assert_eq!(
        stderr.trim_end().lines().count(),
        1,
        "not one line: {stderr}"
    );
    assert!(stderr.contains(needle), "`{needle}` not in: {stderr}");
}

#[test]
fn trace_numbers_are_shortest_round_trip_and_rows_short() {
    let dir = scratch("ryu");
    let o = nswrist(&["simulate", "--set", "duration=30", "--out", &out_dir(&dir)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
    let rows = text.lines().count() - 1;
    assert_eq!(rows, 30_001);
    // The decaying states reach subnormal values late in the run; each must still be a
    // short exponent form, not a 330-digit decimal.
    let longest = text.split([',', '\n']).map(str::len).max().unwrap();
    assert!(longest <= 24, "a field of {longest} characters");
    let per_row = text.len() as f64 / rows as f64;
    assert!(per_row <= 300.0, "{per_row} bytes a row");
    for field in text.lines().nth(20_000).unwrap().split(',') {
        let x: f64 = field.parse().unwrap();
        assert_eq!(x.to_string().parse::<f64>().unwrap().to_bits(), x.to_bits());
    }
}

#[test]
fn trace_rate_thins_rows_but_keeps_the_summary() {
    let dir = scratch("rate");
    let (full, thin) = (dir.join("full"), dir.join("thin"));
    let s_full = json(&nswrist(&[
        "simulate",
        "--set",
        "duration=5",
        "--out",
        &out_dir(&full),
        "--json",
    ]));
    let s_thin = json(&nswrist(&[
        "simulate",
        "--set",
        "duration=5",
        "--trace-rate",
        "100",
        "--out",
        &out_dir(&thin),
        "--json",
    ]));
    assert_eq!(s_full, s_thin, "the summary sees every sample either way");
    let text = std::fs::read_to_string(thin.join("trace.csv")).unwrap();
    let times: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(times.len(), 501);
    assert!((times[1] - 0.01).abs() < 1e-12);
    assert!(
        (times.last().unwrap() - 5.0).abs() < 1e-12,
        "the last sample is written"
    );
    assert_bad_input(
        &nswrist(&[
            "simulate",
            "--trace-rate",
            "-3",
            "--out",
            &out_dir(&dir.join("x")),
        ]),
        "--trace-rate",
    );
    assert!(!dir.join("x").exists());
}

#[test]
fn sigterm_while_writing_leaves_no_temporary_file() {
    let dir = scratch("sigterm");
    let child = Command::new(env!("CARGO_BIN_EXE_nswrist"))
        .args([
            "simulate",
            "--set",
            "duration=2000",
            "--out",
            &out_dir(&dir),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the trace is being written.
    let start = Instant::now();
    let tmp_exists = || {
        std::fs::read_dir(&dir)
            .unwrap()
            .any(|e| e.unwrap().file_name().to_string_lossy().ends_with(".tmp"))
    };
    while !tmp_exists() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no temporary file appeared"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(200));
    let pid = child.id().to_string();
    assert!(
        Command::new("kill")
            .args(["-TERM", &pid])
            .status()
            .unwrap()
            .success()
    );
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(143));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("SIGTERM") && stderr.contains("trace.csv"),
        "{stderr}"
    );
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

#[test]
fn unsafe_targets_are_refused_and_left_untouched() {
    let dir = scratch("targets");
    // A symlink as --out, and a symlink, a FIFO and a device as output files.
    let real = dir.join("real");
    std::fs::create_dir_all(&real).unwrap();
    let link = dir.join("link");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    assert_bad_input(
        &nswrist(&["simulate", "--set", "duration=1", "--out", &out_dir(&link)]),
        "symbolic link",
    );
    assert_eq!(std::fs::read_dir(&real).unwrap().count(), 0);

    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, "keep").unwrap();
    std::os::unix::fs::symlink(&victim, out.join("summary.json")).unwrap();
    assert_bad_input(
        &nswrist(&["simulate", "--set", "duration=1", "--out", &out_dir(&out)]),
        "summary.json",
    );
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep");
    assert_eq!(
        std::fs::read_dir(&out).unwrap().count(),
        1,
        "nothing else written"
    );

    let fifo = dir.join("fifo.csv");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let record = dir.join("lengths.csv");
    std::fs::write(
        &record,
        "t,d1,d2\n0,0.3535533905932738,0.3535533905932738\n",
    )
    .unwrap();
    let fk = |target: &str| {
        nswrist(&[
            "fk",
            "--initial",
            "0,0,0",
            "--lengths",
            record.to_str().unwrap(),
            "--out",
            target,
        ])
    };
    assert_bad_input(&fk(fifo.to_str().unwrap()), "a FIFO");
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    assert_bad_input(&fk("/dev/full"), "a device");
    use std::os::unix::fs::FileTypeExt;
    assert!(
        std::fs::symlink_metadata("/dev/full")
            .unwrap()
            .file_type()
            .is_char_device()
    );
}

#[test]
fn scenario_names_are_safe_folder_names() {
    let dir = scratch("names");
    for bad in ["../e", "/tmp/x", ".hidden", "a b", &"n".repeat(65)] {
        let o = Command::new(env!("CARGO_BIN_EXE_nswrist"))
            .current_dir(&dir)
            .args([
                "simulate",
                "--set",
                &format!("name={bad}"),
                "--set",
                "duration=1",
            ])
            .output()
            .unwrap();
        assert_bad_input(&o, "`name`");
    }
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    let o = Command::new(env!("CARGO_BIN_EXE_nswrist"))
        .current_dir(&dir)
        .args(["simulate", "--set", "name=ok-1.2_x", "--set", "duration=1"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.join("out/ok-1.2_x/trace.csv").is_file());
}

#[test]
fn errors_blame_the_key_and_value_the_user_gave() {
    let cases: [(&[&str], &str); 8] = [
        (
            &["simulate", "--set", "duration=1e12"],
            "--set duration=1e12: `duration` = 1e+12",
        ),
        (
            &["simulate", "--set", "sample_time=100"],
            "controller: `k1` = 20: k1*sin^2(c)*sample_time = 1416.15 must be below 1 at sample_time = 100 s",
        ),
        (
            // c is a WorkspaceBound: refused where the file is read, with the key's place.
            &["simulate", "--set", "controller.c=0"],
            "--set controller.c=0: key `controller.c`: `c` = 0 is outside (0, π/2)",
        ),
        (
            &[
                "simulate",
                "--scenario",
                "robot-smc",
                "--set",
                "actuator.stroke=[0.6,0.15]",
            ],
            "`actuator.stroke` = [0.6, 0.15]",
        ),
        (
            &[
                "simulate",
                "--scenario",
                "robot-smc",
                "--set",
                "actuator.stroke=[0.15,0.3]",
            ],
            "`actuator.stroke` = [0.15, 0.3]: does not contain the limb lengths [0.",
        ),
        (&["ik", "--euler", "0,1e308,0"], "beta = 1e+308"),
        (&["simulate", "--scenario", "/tmp"], "is a directory"),
        (
            &[
                "simulate",
                "--set",
                "controller.kind=hierarchical-smc",
                "--set",
                "controller.k9=1",
            ],
            "--set controller.k9=1",
        ),
    ];
    for (args, needle) in cases {
        let o = nswrist(args);
        assert_bad_input(&o, needle);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(
            !stderr
                .split(|c: char| !c.is_ascii_digit())
                .any(|d| d.len() > 8),
            "a long number in: {stderr}"
        );
    }
}

#[test]
fn errors_found_after_parsing_name_file_and_line() {
    let dir = scratch("lines");
    let paper = include_str!("../../nswrist-sim/scenarios/paper-smc.toml");
    let file = dir.join("s.toml");
    let line_of =
        |text: &str, needle: &str| text.lines().position(|l| l.starts_with(needle)).unwrap() + 1;
    for (from, to, key) in [
        ("duration = 20.0", "duration = nan", "duration"),
        ("k2 = 2.0", "k2 = -2.0", "k2"),
        ("amplitude = 0.2", "amplitude = -0.2", "amplitude"),
    ] {
        let text = paper.replace(from, to);
        std::fs::write(&file, &text).unwrap();
        let o = nswrist(&[
            "simulate",
            "--scenario",
            file.to_str().unwrap(),
            "--out",
            &out_dir(&dir.join("o")),
        ]);
        let line = line_of(&text, to);
        assert_bad_input(&o, &format!("s.toml:{line}:"));
        assert_bad_input(&o, key);
    }
    assert!(!dir.join("o").exists());
}

#[test]
fn clap_keeps_its_list_and_takes_negative_numbers() {
    let o = nswrist(&["ik"]);
    assert_bad_input(&o, "--euler");
    assert_bad_input(&o, "required arguments were not provided");
    for (args, needle) in [
        (
            &[
                "plan",
                "--from",
                "1,0.5,0.1",
                "--to",
                "0,0,0",
                "--time",
                "6",
                "--c",
                "-1",
            ][..],
            "-1",
        ),
        (&["simulate", "--bench", "-1"][..], "--bench"),
        (
            &["ik", "--euler", "0,0,0", "--omega", "-1,0,1"][..],
            "omega_z = 1",
        ),
    ] {
        let o = nswrist(args);
        assert_bad_input(&o, needle);
        assert!(!String::from_utf8_lossy(&o.stderr).contains("unexpected argument"));
    }
}

#[test]
fn io_failures_exit_1() {
    // /proc refuses new files: the run cannot complete, which is not bad input. (A
    // read-only directory would not do: the tests may run as root.)
    let o = nswrist(&[
        "simulate",
        "--set",
        "duration=1",
        "--out",
        "/proc/self/nswrist-test",
    ]);
    assert_run_failure(&o, "cannot write /proc/self/nswrist-test");
}

#[test]
fn tables_are_validated_whatever_the_plant() {
    for set in [
        "sensor.noise_std=-1",
        "sensor.quantization=nan",
        "actuator.stroke=[0.6,0.15]",
        "actuator.max_speed=0",
    ] {
        let key = set.split('=').next().unwrap();
        assert_bad_input(&nswrist(&["simulate", "--set", set, "--bench", "1"]), key);
    }
}

#[test]
fn one_convergence_definition() {
    let dir = scratch("converge");
    let args = [
        "simulate",
        "--set",
        "convergence.stop=true",
        "--set",
        "convergence.tolerance=0.1",
        "--out",
        &out_dir(&dir),
    ];
    let o = nswrist(&args);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("stopped: converged"), "{text}");
    assert!(text.contains("time to converge (0.1 rad band): "), "{text}");
    assert!(!text.contains("not converged"), "{text}");
    let mut with_json = args.to_vec();
    with_json.push("--json");
    let s = json(&nswrist(&with_json));
    assert_eq!(s["convergence_tolerance"], 0.1);
    let t = s["time_to_converge"].as_f64().unwrap();
    let t_end = s["t_end"].as_f64().unwrap();
    // Stopped after holding the band for convergence.hold = 1 s since entering it.
    assert!(
        (t_end - t - 1.0).abs() < 1.5e-3,
        "t_end {t_end}, converged at {t}"
    );
    // The default band is 0.01 rad, the one the paper's figures compare on.
    let d = json(&nswrist(&[
        "simulate",
        "--set",
        "duration=10",
        "--out",
        &out_dir(&dir),
        "--json",
    ]));
    assert_eq!(d["convergence_tolerance"], 0.01);
}

#[test]
fn parse_errors_name_the_key_and_its_place() {
    let dir = scratch("parse");
    let paper = include_str!("../../nswrist-sim/scenarios/paper-smc.toml");
    let file = dir.join("p.toml");
    let cases = [
        (
            paper.replace("euler = [1.0, 0.5, 0.1]\n", ""),
            "p.toml:9: key `initial.euler`: missing field",
        ),
        (
            paper.replace("kind = \"sine\"", "kind = \"sinus\""),
            "key `disturbance.kind`: unknown variant `sinus`",
        ),
        (
            paper.replace("frequency = 1.0", "frequency = 1.0\nfoo = 2"),
            "key `disturbance.foo`: unknown field",
        ),
        (
            paper.replace("k1 = 20.0", "k1 = 20.0\nfoo = 2"),
            "key `controller.foo`: unknown field",
        ),
        (
            paper.replace("k3 = 1.0", "k3 = \"x\""),
            "key `controller.k3`: invalid type",
        ),
    ];
    for (text, needle) in cases {
        std::fs::write(&file, &text).unwrap();
        let o = nswrist(&[
            "simulate",
            "--scenario",
            file.to_str().unwrap(),
            "--bench",
            "1",
        ]);
        assert_bad_input(&o, needle);
        let line: usize = String::from_utf8_lossy(&o.stderr)
            .split("p.toml:")
            .nth(1)
            .and_then(|r| r.split(':').next()?.parse().ok())
            .unwrap_or_else(|| panic!("no line for {needle}"));
        let key = needle
            .split('`')
            .nth(1)
            .unwrap()
            .rsplit('.')
            .next()
            .unwrap();
        let at = text.lines().nth(line - 1).unwrap();
        assert!(
            at.starts_with(key)
                || at.starts_with(&format!(
                    "[{}",
                    needle.split('`').nth(1).unwrap().split('.').next().unwrap()
                )),
            "line {line} is `{at}` for {needle}"
        );
    }
    for (sets, needle) in [
        (
            &["controller.kind=discontinuous", "controller.c=1"][..],
            "--set controller.c=1: key `controller.c`: unknown field",
        ),
        (
            &["disturbance.amplitude=x"][..],
            "--set disturbance.amplitude=x: key `disturbance.amplitude`",
        ),
        (
            &["disturbance.kind=none", "disturbance.amplitude=1"][..],
            "--set disturbance.amplitude=1",
        ),
        (
            &["disturbance.kind=wind"][..],
            "unknown disturbance kind `wind`",
        ),
    ] {
        let mut args = vec!["simulate", "--bench", "1"];
        for s in sets {
            args.extend(["--set", s]);
        }
        assert_bad_input(&nswrist(&args), needle);
    }
    // A kind switch keeps working with the new kind's defaults and the other overrides.
    let s = json(&nswrist(&[
        "simulate",
        "--set",
        "controller.kind=discontinuous",
        "--set",
        "controller.k=0.8",
        "--set",
        "duration=2",
        "--out",
        &out_dir(&dir.join("o")),
        "--json",
    ]));
    assert_eq!(s["controller"], "discontinuous");
}

#[test]
fn scenarios_show_and_keys() {
    let shown = nswrist(&["scenarios", "--show", "robot-smc"]);
    assert!(shown.status.success());
    let text = String::from_utf8_lossy(&shown.stdout).to_string();
    assert!(
        text.contains("name = \"robot-smc\"") && text.contains("[geometry]"),
        "{text}"
    );
    // What --show prints is a scenario that runs to the same summary.
    let dir = scratch("show");
    let file = dir.join("shown.toml");
    std::fs::write(&file, &text).unwrap();
    let a = json(&nswrist(&[
        "simulate",
        "--scenario",
        "robot-smc",
        "--set",
        "duration=1",
        "--out",
        &out_dir(&dir.join("a")),
        "--json",
    ]));
    let b = json(&nswrist(&[
        "simulate",
        "--scenario",
        file.to_str().unwrap(),
        "--set",
        "duration=1",
        "--out",
        &out_dir(&dir.join("b")),
        "--json",
    ]));
    assert_eq!(a["final"], b["final"]);
    let keys = nswrist(&["scenarios", "--keys"]);
    let keys = String::from_utf8_lossy(&keys.stdout).to_string();
    for k in [
        "controller.z2_star",
        "disturbance.frequency",
        "actuator.stroke",
        "convergence.tolerance",
    ] {
        assert!(keys.lines().any(|l| l.starts_with(k)), "{k} not listed");
    }
    assert!(
        keys.lines()
            .any(|l| l.starts_with("disturbance.frequency") && l.contains("rad/s"))
    );
    assert_bad_input(&nswrist(&["scenarios", "--show", "nope"]), "paper-smc");
}

/// Every key of the imperfect robot (drives, sensor faults, scheduled faults) and of the
/// predictive estimator is listed by `scenarios --keys`, with its unit, its default and
/// its range.
#[test]
fn scenarios_keys_lists_the_robots_faults_and_the_predictive_estimator() {
    let out = nswrist(&["scenarios", "--keys"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    let listed = |key: &str| {
        text.lines()
            .find(|l| l.split_whitespace().next() == Some(key))
            .map(str::to_string)
    };
    let keys = [
        ("actuator.lag", "s", "0", ">= 0, finite"),
        ("actuator.delay", "samples", "0", "0 to 32"),
        ("actuator.rate_limit", "m/s^2", "0", ">= 0, finite"),
        ("sensor.delay", "samples", "0", "0 to 32"),
        ("sensor.dropout", "-", "0", "[0, 1)"),
        ("sensor.dropout_burst", "samples", "1", "1 to 1000"),
        ("sensor.outlier_rate", "-", "0", "[0, 1]"),
        ("sensor.outlier_size", "m", "0.001", ">= 0, finite"),
        ("fault.stuck_limb", "-", "0", "0 (none), 1, 2"),
        ("fault.stuck_from", "s", "0", ">= 0, finite"),
        ("fault.stuck_until", "s", "0", ">= fault.stuck_from, finite"),
        ("fault.frozen_encoder", "-", "0", "0 (none), 1, 2"),
        ("fault.frozen_from", "s", "0", ">= 0, finite"),
        (
            "fault.frozen_until",
            "s",
            "0",
            ">= fault.frozen_from, finite",
        ),
        ("fault.outlier_limb", "-", "0", "0 (none), 1, 2"),
        ("fault.outlier_at", "s", "0", ">= 0, finite"),
        (
            "estimator.length_std",
            "m",
            "sqrt(noise_std^2",
            "> 0, finite",
        ),
        ("estimator.rate_std", "rad/s", "0.001", ">= 0, finite"),
        ("estimator.bias_std", "rad/s", "0.2", ">= 0, finite"),
        ("estimator.bias_rate", "rad/s^2", "1", ">= 0, finite"),
        ("estimator.gate", "-", "13.8", "> 0, finite"),
        ("estimator.max_rejections", "-", "3", "1 to 1000"),
        ("estimator.lost_bound", "rad", "0.05", "(0, 1]"),
        (
            "estimator.sensor_delay",
            "samples",
            "sensor.delay",
            "0 to 32",
        ),
        (
            "estimator.actuator_lag",
            "s",
            "actuator.lag",
            ">= 0, finite",
        ),
        (
            "estimator.actuator_delay",
            "samples",
            "actuator.delay",
            "0 to 32",
        ),
        (
            "estimator.actuator_rate_limit",
            "m/s^2",
            "actuator.rate_limit",
            ">= 0, finite",
        ),
    ];
    for (key, unit, default, range) in keys {
        let line = listed(key).unwrap_or_else(|| panic!("{key} not listed"));
        let mut words = line.split_whitespace();
        assert_eq!(words.nth(1), Some(unit), "{key}: {line}");
        assert_eq!(words.next(), Some("default"), "{key}: {line}");
        assert_eq!(words.next(), Some(default), "{key}: {line}");
        // After the default, the range the scenario checks.
        let after_default = line.split_once(" default ").map_or("", |(_, rest)| rest);
        assert!(
            after_default.contains(range),
            "{key}: no range `{range}` in {line}"
        );
    }
    let fk = listed("sensor.fk").unwrap_or_default();
    assert!(fk.contains("predictive"), "{fk}");
}

#[test]
fn geometry_files_replace_the_scenario_tables() {
    let dir = scratch("geom");
    let g = dir.join("g.toml");
    std::fs::write(
        &g,
        "base_joints = [[0.21, 0.2, -0.3], [0.2, -0.2, -0.3]]\nplatform_joints = [[0.1, 0.1, 0.05], [0.1, -0.1, 0.05]]\n",
    )
    .unwrap();
    let o = dir.join("o");
    let s = json(&nswrist(&[
        "simulate",
        "--scenario",
        "robot-smc",
        "--set",
        "duration=1",
        "--true-geometry",
        g.to_str().unwrap(),
        "--out",
        &out_dir(&o),
        "--json",
    ]));
    let plain = json(&nswrist(&[
        "simulate",
        "--scenario",
        "robot-smc",
        "--set",
        "duration=1",
        "--out",
        &out_dir(&o),
        "--json",
    ]));
    assert_ne!(
        s["max_estimate_error"], plain["max_estimate_error"],
        "the wrist as built moved"
    );
    let written = std::fs::read_to_string(o.join("scenario.toml")).unwrap();
    assert!(written.contains("[geometry]"));
    let three = dir.join("three.toml");
    std::fs::write(
        &three,
        "base_joints = [[0.14, 0.14, -0.3], [0.14, -0.14, -0.3], [0, 0.2, -0.3]]\nplatform_joints = [[0.1, 0.1, 0.05], [0.1, -0.1, 0.05]]\n",
    )
    .unwrap();
    assert_bad_input(
        &nswrist(&[
            "simulate",
            "--geometry",
            three.to_str().unwrap(),
            "--bench",
            "1",
        ]),
        "three.toml",
    );
}

#[test]
fn the_readme_calibration_tour_ends_closer_to_the_goal() {
    let dir = scratch("tour");
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let fitted = dir.join("fitted.toml");
    let o = nswrist(&[
        "calibrate",
        "--data",
        &format!("{root}/tests/data/calibration-poses.csv"),
        "--out",
        fitted.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let wrist = format!("{root}/tests/data/calibration-wrist.toml");
    let run = |extra: &[&str]| {
        let out = dir.join(format!("o{}", extra.len()));
        let mut args = vec![
            "simulate",
            "--scenario",
            "robot-smc-miscalibrated",
            "--true-geometry",
            &wrist,
            "--json",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        json(&nswrist(&args))
    };
    let worst = |s: &serde_json::Value| {
        s["final"]["error"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| e.as_f64().unwrap().abs())
            .fold(0.0, f64::max)
    };
    let nominal = worst(&run(&[]));
    let calibrated = worst(&run(&["--geometry", fitted.to_str().unwrap()]));
    // The README's claim: above 1e-2 rad with the nominal model, more than tenfold less
    // with the fitted one (4.9e-2 and 1.8e-4 rad here).
    assert!(nominal > 1e-2, "nominal {nominal}");
    assert!(calibrated < 1e-3, "calibrated {calibrated}");
    assert!(10.0 * calibrated < nominal, "{calibrated} vs {nominal}");
}

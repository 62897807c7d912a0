//! The binary against random input of every class it reads: flags, scenario TOML, length
//! CSV, geometry files and output paths. Nothing panics, and the exit code says what
//! happened: 0 done, 1 a run or check failed, 2 bad input with one line on stderr.
#![allow(clippy::unwrap_used)]

mod common;

use common::{nswrist, scratch};
use proptest::prelude::*;

fn check(out: &std::process::Output, what: &str) -> Result<(), TestCaseError> {
    let stderr = String::from_utf8_lossy(&out.stderr);
    prop_assert!(!stderr.contains("panicked"), "{what}: {stderr}");
    let code = out.status.code();
    prop_assert!(
        matches!(code, Some(0..=2)),
        "{what}: exit {code:?}: {stderr}"
    );
    if code == Some(2) {
        prop_assert_eq!(stderr.trim_end().lines().count(), 1, "{}: {}", what, stderr);
        prop_assert!(stderr.starts_with("nswrist: error: "), "{what}: {stderr}");
    }
    Ok(())
}

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-1".to_string()),
        Just("0".to_string()),
        Just("1e308".to_string()),
        Just("-1e-320".to_string()),
        Just("abc".to_string()),
        Just(String::new()),
        (-2.0f64..2.0).prop_map(|x| format!("{x}")),
    ]
}

fn triple() -> impl Strategy<Value = String> {
    prop_oneof![
        (number(), number(), number()).prop_map(|(a, b, c)| format!("{a},{b},{c}")),
        (number(), number()).prop_map(|(a, b)| format!("{a},{b}")),
        Just("0.1,0.2,0".to_string()),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn ik_flags(euler in triple(), omega in proptest::option::of(triple())) {
        let mut args = vec!["ik".to_string(), "--euler".into(), euler];
        if let Some(w) = omega {
            args.extend(["--omega".into(), w]);
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        check(&nswrist(&args), &args.join(" "))?;
    }

    #[test]
    fn plan_flags(from in triple(), to in triple(), time in number(), c in number()) {
        let dir = scratch("fuzz-plan");
        let out = dir.join("o");
        let args = [
            "plan", "--from", &from, "--to", &to, "--time", &time, "--c", &c,
            "--out", out.to_str().unwrap(),
        ];
        check(&nswrist(&args), &args.join(" "))?;
    }

    #[test]
    fn simulate_sets(
        key in prop::sample::select(vec![
            "duration", "sample_time", "substeps", "plant", "controller.kind", "controller.k1",
            "controller.z2_star", "disturbance.kind", "disturbance.amplitude", "sensor.noise_std",
            "actuator.stroke", "convergence.tolerance", "initial.euler", "name", "geometry",
        ]),
        value in prop_oneof![
            number(),
            Just("[0.6, 0.15]".to_string()),
            Just("\"robot\"".to_string()),
            Just("random".to_string()),
            Just("../x".to_string()),
            Just("[1, 0.5]".to_string()),
        ],
    ) {
        let set = format!("{key}={value}");
        let args = ["simulate", "--set", &set, "--set", "duration=0.05", "--bench", "1"];
        check(&nswrist(&args), &set)?;
    }

    #[test]
    fn fk_records(rows in prop::collection::vec((number(), number(), number()), 0..6), header in prop::sample::select(vec!["t,d1,d2", "t,d1", "d1,d2,t", ""])) {
        let dir = scratch("fuzz-fk");
        let file = dir.join("r.csv");
        let mut text = format!("{header}\n0,0.3535533905932738,0.3535533905932738\n");
        for (t, a, b) in rows {
            text.push_str(&format!("{t},{a},{b}\n"));
        }
        std::fs::write(&file, text).unwrap();
        let args = ["fk", "--initial", "0,0,0", "--lengths", file.to_str().unwrap()];
        check(&nswrist(&args), "fk record")?;
    }

    #[test]
    fn geometry_files(
        base in prop::collection::vec((number(), number(), number()), 0..4),
        platform in prop::collection::vec((number(), number(), number()), 0..4),
    ) {
        let dir = scratch("fuzz-geometry");
        let file = dir.join("g.toml");
        let list = |v: &[(String, String, String)]| {
            v.iter().map(|(a, b, c)| format!("[{a}, {b}, {c}]")).collect::<Vec<_>>().join(", ")
        };
        std::fs::write(
            &file,
            format!("base_joints = [{}]\nplatform_joints = [{}]\n", list(&base), list(&platform)),
        )
        .unwrap();
        let args = ["ik", "--euler", "0,0,0", "--geometry", file.to_str().unwrap()];
        check(&nswrist(&args), "geometry")?;
    }

    #[test]
    fn output_paths(kind in 0usize..6) {
        let dir = scratch("fuzz-out");
        let target = match kind {
            0 => "/dev/null".to_string(),
            1 => "/dev/full".to_string(),
            2 => dir.to_str().unwrap().to_string(),
            3 => {
                let link = dir.join("l");
                std::os::unix::fs::symlink("/etc/hostname", &link).unwrap();
                link.to_str().unwrap().to_string()
            }
            4 => "/proc/self/x/y".to_string(),
            _ => dir.join("fresh/dir/file").to_str().unwrap().to_string(),
        };
        let args = ["simulate", "--set", "duration=0.05", "--out", &target];
        check(&nswrist(&args), &target)?;
    }
}

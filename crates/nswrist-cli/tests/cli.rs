//! The `nswrist` binary end to end: numbers against independent models, files, exit codes.
#![allow(clippy::unwrap_used)]

mod common;

use common::{assert_bad_input, json, nswrist, scratch};

use std::path::Path;

use nalgebra::{Rotation3, Vector3};
use nswrist_geometry::{Euler, Geometry};
use nswrist_kinematics::limb_lengths;

/// An independent model of eqs. 1, 4 and 11 in plain arrays, in the paper's notation:
/// c_i, a_i for the base joint, e_i, b_i for the platform joint.
mod independent {
    type V = [f64; 3];
    pub fn rot(q: [f64; 3]) -> [[f64; 3]; 3] {
        let (a, b, g) = (q[0], q[1], q[2]);
        let rx = [
            [1.0, 0.0, 0.0],
            [0.0, a.cos(), -a.sin()],
            [0.0, a.sin(), a.cos()],
        ];
        let ry = [
            [b.cos(), 0.0, b.sin()],
            [0.0, 1.0, 0.0],
            [-b.sin(), 0.0, b.cos()],
        ];
        let rz = [
            [g.cos(), -g.sin(), 0.0],
            [g.sin(), g.cos(), 0.0],
            [0.0, 0.0, 1.0],
        ];
        mul(&rz, &mul(&ry, &rx))
    }
    fn mul(x: &[[f64; 3]; 3], y: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
        std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| x[i][k] * y[k][j]).sum()))
    }
    pub fn apply(m: &[[f64; 3]; 3], v: V) -> V {
        std::array::from_fn(|i| (0..3).map(|k| m[i][k] * v[k]).sum())
    }
    pub fn cross(a: V, b: V) -> V {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    }
    /// (lengths, rows of N) of the default geometry from the design notes.
    pub fn ik(q: [f64; 3]) -> ([f64; 2], [V; 2]) {
        let r = rot(q);
        let mut d = [0.0; 2];
        let mut n = [[0.0; 3]; 2];
        for (i, phi) in [45f64.to_radians(), -45f64.to_radians()]
            .into_iter()
            .enumerate()
        {
            let (c, a) = (0.2f64.hypot(0.3), [0.2 * phi.cos(), 0.2 * phi.sin(), -0.3]);
            let a = a.map(|x| x / c);
            let e = 0.15f64.hypot(0.05);
            let b = apply(
                &r,
                [0.15 * phi.cos(), 0.15 * phi.sin(), 0.05].map(|x| x / e),
            );
            // eq. 4: d² = |e b − c a|²
            d[i] = (0..3)
                .map(|k| (e * b[k] - c * a[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            n[i] = cross(a, b).map(|x| c * e * x);
        }
        (d, n)
    }
}

#[test]
fn ik_agrees_with_an_independent_model() {
    for q in [
        [0.0, 0.0, 0.0],
        [0.3, -0.2, 0.4],
        [-0.9, 0.95, -1.0],
        [1.0, 0.5, 0.1],
    ] {
        let arg = format!("{},{},{}", q[0], q[1], q[2]);
        let v = json(&nswrist(&[
            "ik",
            "--euler",
            &arg,
            "--json",
            "--omega",
            "0.3,-0.7,0",
        ]));
        let (d, n) = independent::ik(q);
        for i in 0..2 {
            let got = v["lengths"][i].as_f64().unwrap();
            assert!((got - d[i]).abs() < 1e-12, "d{} {got} vs {}", i + 1, d[i]);
            for k in 0..3 {
                let got = v["N"][i][k].as_f64().unwrap();
                assert!(
                    (got - n[i][k]).abs() < 1e-12,
                    "N[{i}][{k}] {got} vs {}",
                    n[i][k]
                );
            }
            // eq. 9: d_i ḋ_i = N_i · ω.
            let rate = v["limb_rates"][i].as_f64().unwrap();
            let expected = (n[i][0] * 0.3 - n[i][1] * 0.7) / d[i];
            assert!((rate - expected).abs() < 1e-12);
        }
        assert_eq!(v["N"][2], serde_json::json!([0.0, 0.0, 1.0]));
        assert!(v["condition"].as_f64().unwrap() < 45.0);
    }
}

/// A smooth nonholonomic motion from `q0`: α̇ = 0.3 sin 0.7t, β̇ = 0.2 cos 1.1t,
/// γ̇ = sin β·α̇, integrated by RK4 with 20 steps per sample; returns the truth at every
/// sample and writes the limb lengths as a `t,d1,d2` record.
fn smooth_record(path: &Path, q0: [f64; 3], duration: f64, ts: f64) -> Vec<[f64; 3]> {
    let g = Geometry::default();
    let f = |t: f64, x: [f64; 3]| {
        let v1 = 0.3 * (0.7 * t).sin();
        [v1, 0.2 * (1.1 * t).cos(), x[1].sin() * v1]
    };
    let n = (duration / ts).round() as usize;
    let mut x = q0;
    let mut truth = vec![x];
    let mut csv = String::from("t,d1,d2\n");
    let push = |csv: &mut String, t: f64, x: [f64; 3]| {
        let d = limb_lengths(&g, &Euler::from_array(x).rotation());
        csv.push_str(&format!("{t},{},{}\n", d[0], d[1]));
    };
    push(&mut csv, 0.0, x);
    let m = 20;
    let h = ts / m as f64;
    for k in 0..n {
        for j in 0..m {
            let t = k as f64 * ts + j as f64 * h;
            let add = |x: [f64; 3], k: [f64; 3], s: f64| std::array::from_fn(|i| x[i] + s * k[i]);
            let k1 = f(t, x);
            let k2 = f(t + h / 2.0, add(x, k1, h / 2.0));
            let k3 = f(t + h / 2.0, add(x, k2, h / 2.0));
            let k4 = f(t + h, add(x, k3, h));
            x = std::array::from_fn(|i| {
                x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
        truth.push(x);
        push(&mut csv, (k + 1) as f64 * ts, x);
    }
    std::fs::write(path, csv).unwrap();
    truth
}

fn angle_between(a: [f64; 3], b: [f64; 3]) -> f64 {
    let ra = Euler::from_array(a).rotation();
    let rb = Euler::from_array(b).rotation();
    let d: Rotation3<f64> = ra * rb.inverse();
    // asin of half the skew part is accurate for tiny angles, unlike acos of the trace.
    let skew = d.matrix() - d.matrix().transpose();
    Vector3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]).norm() / 2.0
}

#[test]
fn fk_on_a_smooth_10_s_record_at_1_khz_meets_its_drift_targets() {
    let dir = scratch("fk");
    let record = dir.join("smooth.csv");
    let q0 = [0.2, -0.1, 0.3];
    let truth = smooth_record(&record, q0, 10.0, 1e-3);
    let last = *truth.last().unwrap();
    for (method, bound) in [("screw", 1e-7), ("magnus", 1e-9)] {
        let out_csv = dir.join(format!("{method}.csv"));
        let v = json(&nswrist(&[
            "fk",
            "--initial",
            "0.2,-0.1,0.3",
            "--lengths",
            record.to_str().unwrap(),
            "--method",
            method,
            "--json",
            "--out",
            out_csv.to_str().unwrap(),
        ]));
        assert_eq!(v["samples"], 10_001);
        let fin: Vec<f64> = (0..3).map(|i| v["final"][i].as_f64().unwrap()).collect();
        let err = angle_between([fin[0], fin[1], fin[2]], last);
        assert!(err < bound, "{method}: final error {err:e} rad");
        assert!(v["max_iterations"].as_u64().unwrap() <= 3);
        let written = std::fs::read_to_string(&out_csv).unwrap();
        assert!(written.starts_with("t,alpha,beta,gamma\n"));
        assert_eq!(written.lines().count(), 10_002);
    }
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let dir = scratch("bad");
    assert_bad_input(&nswrist(&["ik", "--euler", "1,2"]), "--euler");
    assert_bad_input(
        &nswrist(&["ik", "--euler", "0,nan,0"]),
        "not a finite number",
    );
    assert_bad_input(&nswrist(&["ik", "--euler", "0,1.6,0"]), "beta");
    assert_bad_input(
        &nswrist(&["ik", "--euler", "0,0,0", "--geometry", "/nonexistent.toml"]),
        "/nonexistent.toml",
    );

    let geometry = dir.join("singular.toml");
    std::fs::write(
        &geometry,
        "base_joints = [[0.2, 0.0, -0.3], [-0.2, 0.0, -0.3]]\n\
         platform_joints = [[0.15, 0.0, 0.05], [-0.15, 0.0, 0.05]]\n",
    )
    .unwrap();
    assert_bad_input(
        &nswrist(&[
            "ik",
            "--euler",
            "0,0,0",
            "--geometry",
            geometry.to_str().unwrap(),
        ]),
        "singular at home",
    );
    std::fs::write(&geometry, "base_joints = [[0.2, 0.0, -0.3]]\n").unwrap();
    assert_bad_input(
        &nswrist(&[
            "ik",
            "--euler",
            "0,0,0",
            "--geometry",
            geometry.to_str().unwrap(),
        ]),
        "singular.toml",
    );

    let record = dir.join("lengths.csv");
    let d = limb_lengths(&Geometry::default(), &Euler::ZERO.rotation());
    let good = format!("t,d1,d2\n0,{},{}\n", d[0], d[1]);
    let cases = [
        (
            format!("{good}0.001,{},abc\n", d[0]),
            "lengths.csv:3: `d2` is not a number",
        ),
        (
            format!("{good}0.0,{},{}\n", d[0], d[1]),
            "lengths.csv:3: `t`",
        ),
        ("time,d1,d2\n0,0.35,0.35\n".to_string(), "lengths.csv:1"),
        ("t,d1,d2\n0,0.30,0.35\n".to_string(), "first row"),
        ("t,d1,d2\n".to_string(), "no samples"),
        (
            format!("{good}0.001,0.5,0.2\n"),
            "lengths.csv:3: forward kinematics failed",
        ),
    ];
    for (text, needle) in cases {
        std::fs::write(&record, text).unwrap();
        let out = nswrist(&[
            "fk",
            "--initial",
            "0,0,0",
            "--lengths",
            record.to_str().unwrap(),
        ]);
        assert_bad_input(&out, needle);
    }
    assert_bad_input(
        &nswrist(&[
            "fk",
            "--initial",
            "0,0,0",
            "--lengths",
            record.to_str().unwrap(),
            "--method",
            "euler",
        ]),
        "--method",
    );
}

/// The run's files as the report crate lists them; the test reads `trace.csv` and
/// `summary.json` by name below, and that no other file is left.
use nswrist_report::RUN_FILES as FILES;

#[test]
fn simulate_writes_its_files_and_repeats_byte_for_byte() {
    let dir = scratch("sim");
    let (a, b) = (dir.join("a"), dir.join("b"));
    for out in [&a, &b] {
        let o = nswrist(&[
            "simulate",
            "--scenario",
            "paper-smc",
            "--set",
            "duration=3",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    for f in FILES {
        let x = std::fs::read(a.join(f)).unwrap();
        assert!(!x.is_empty(), "{f} is empty");
        assert_eq!(
            x,
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs between runs"
        );
    }
    let header = std::fs::read_to_string(a.join("trace.csv")).unwrap();
    assert!(header.starts_with("t,alpha,beta,gamma,z1,z2,z3,v1,v2,u1,u2"));
    assert!(header.lines().next().unwrap().ends_with(",stage"));
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("summary.json")).unwrap()).unwrap();
    for key in [
        "scenario",
        "stop_reason",
        "final",
        "max_abs_alpha",
        "max_abs_beta",
        "time_to_converge",
        "control_effort",
        "chattering",
        "max_estimate_error",
        "stages",
    ] {
        assert!(summary.get(key).is_some(), "summary lacks {key}");
    }
    // The resolved scenario reruns to the same summary.
    let again = dir.join("again");
    let o = nswrist(&[
        "simulate",
        "--scenario",
        a.join("scenario.toml").to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let back: serde_json::Value =
        serde_json::from_slice(&std::fs::read(again.join("summary.json")).unwrap()).unwrap();
    assert_eq!(back["final"], summary["final"]);
    // No temporary file is left behind.
    for entry in std::fs::read_dir(&a).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        assert!(FILES.contains(&name.as_str()), "stray file {name}");
    }
}

#[test]
fn bad_scenarios_exit_2_and_write_nothing() {
    let dir = scratch("badsim");
    let file = dir.join("bad.toml");
    let paper = include_str!("../../nswrist-sim/scenarios/paper-smc.toml");
    let out = dir.join("out");
    let cases = [
        (paper.replace("k2 = 2.0", "k2 = 2.0\nkk = 1"), "bad.toml:"),
        (paper.replace("k1 = 20.0", "k1 = \"x\""), "controller.k1"),
        (
            paper.replace("[1.0, 0.5, 0.1]", "[1.3, 0.5, 0.1]"),
            "outside the workspace",
        ),
        (
            paper.replace("[1.0, 0.5, 0.1]", "[0.0, 0.0, 0.9]"),
            "controller",
        ),
        (
            paper.replace("sample_time = 1e-3", "sample_time = -1e-3"),
            "sample_time",
        ),
    ];
    for (text, needle) in cases {
        std::fs::write(&file, text).unwrap();
        let o = nswrist(&[
            "simulate",
            "--scenario",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_bad_input(&o, needle);
        assert!(
            !out.exists(),
            "output written for a refused scenario ({needle})"
        );
    }
    assert_bad_input(
        &nswrist(&["simulate", "--scenario", "no-such-run"]),
        "paper-smc",
    );
    assert_bad_input(
        &nswrist(&["simulate", "--scenario", "/no/such/file.toml"]),
        "does not exist",
    );
    assert_bad_input(
        &nswrist(&["simulate", "--set", "controller.k1=-1", "--bench", "1"]),
        "k1",
    );
    assert_bad_input(&nswrist(&["simulate", "--set", "nonsense"]), "KEY=VALUE");
}

#[test]
fn bench_and_scenarios_list() {
    let v = json(&nswrist(&[
        "simulate",
        "--set",
        "duration=1",
        "--bench",
        "3",
        "--json",
    ]));
    assert_eq!(v["runs"], 3);
    assert!(v["median_s"].as_f64().unwrap() > 0.0);
    let list = nswrist(&["scenarios"]);
    let text = String::from_utf8_lossy(&list.stdout);
    for name in [
        "paper-smc",
        "paper-discontinuous",
        "robot-smc",
        "multi-pass-smc",
        "boundary-layer-smc",
    ] {
        assert!(text.contains(name), "{name} not listed");
    }
}

#[test]
fn fk_reads_encoder_readings_through_the_geometry_offsets() {
    let dir = scratch("fk-offsets");
    let record = dir.join("true.csv");
    let truth = smooth_record(&record, [0.1, 0.2, -0.1], 1.0, 1e-3);
    // Readings = true length − offset.
    let offsets = [0.001, -0.0005];
    let text = std::fs::read_to_string(&record).unwrap();
    let mut readings = String::from("t,d1,d2\n");
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        readings.push_str(&format!(
            "{},{},{}\n",
            v[0],
            v[1] - offsets[0],
            v[2] - offsets[1]
        ));
    }
    let readings_file = dir.join("readings.csv");
    std::fs::write(&readings_file, readings).unwrap();
    let geometry = dir.join("offsets.toml");
    std::fs::write(
        &geometry,
        format!(
            "{}length_offsets = [{}, {}]\n",
            nswrist_sim::geometry_to_toml_string(&Geometry::default()),
            offsets[0],
            offsets[1]
        ),
    )
    .unwrap();
    let v = json(&nswrist(&[
        "fk",
        "--initial",
        "0.1,0.2,-0.1",
        "--lengths",
        readings_file.to_str().unwrap(),
        "--geometry",
        geometry.to_str().unwrap(),
        "--json",
    ]));
    let fin: Vec<f64> = (0..3).map(|i| v["final"][i].as_f64().unwrap()).collect();
    let err = angle_between([fin[0], fin[1], fin[2]], *truth.last().unwrap());
    assert!(err < 1e-9, "final error {err:e}");
    // Without the offsets the same readings are refused at the first row.
    let out = nswrist(&[
        "fk",
        "--initial",
        "0.1,0.2,-0.1",
        "--lengths",
        readings_file.to_str().unwrap(),
    ]);
    assert_bad_input(&out, "first row");
}

#[test]
fn the_committed_calibration_fixture_recovers_its_documented_wrist() {
    // tests/data/make-calibration-poses.py documents the true layout of the fixture.
    let data = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/data/calibration-poses.csv"
    );
    let v = json(&nswrist(&["calibrate", "--data", data, "--json"]));
    let phi = std::f64::consts::FRAC_PI_4;
    let base = [
        [
            0.20 * phi.cos() + 0.003,
            0.20 * phi.sin() - 0.002,
            -0.30 + 0.004,
        ],
        [
            0.20 * phi.cos() - 0.004,
            -0.20 * phi.sin() + 0.001,
            -0.30 - 0.003,
        ],
    ];
    let platform = [
        [
            0.15 * phi.cos() + 0.002,
            0.15 * phi.sin() + 0.003,
            0.05 - 0.001,
        ],
        [
            0.15 * phi.cos() - 0.001,
            -0.15 * phi.sin() - 0.004,
            0.05 + 0.002,
        ],
    ];
    for i in 0..2 {
        for k in 0..3 {
            let a = v["base_joints"][i][k].as_f64().unwrap();
            let b = v["platform_joints"][i][k].as_f64().unwrap();
            assert!(
                (a - base[i][k]).abs() < 2e-4,
                "A{}[{k}] {a} vs {}",
                i + 1,
                base[i][k]
            );
            assert!(
                (b - platform[i][k]).abs() < 2e-4,
                "B{}[{k}] {b} vs {}",
                i + 1,
                platform[i][k]
            );
        }
    }
    for (i, o) in [0.0012, -0.0008].iter().enumerate() {
        assert!((v["length_offsets"][i].as_f64().unwrap() - o).abs() < 2e-4);
    }
    assert!(v["rms_residual"].as_f64().unwrap() < 3e-5);
    assert!(v["rms_residual_nominal"].as_f64().unwrap() > 1e-3);
    assert_eq!(v["warnings"], serde_json::json!([]));
}

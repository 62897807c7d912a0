//! Built-in scenarios end to end: the paper's claims, snapshots, determinism, refusals.
#![allow(clippy::unwrap_used)]

use nswrist_sim::{BUILTIN, RunSummary, Scenario, SimError, Simulation, StopReason, Trace};

fn run(name: &str, overrides: &[(&str, &str)]) -> (RunSummary, Trace) {
    let text = BUILTIN.iter().find(|b| b.name == name).unwrap().toml;
    let overrides: Vec<(String, String)> = overrides
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let scenario = Scenario::from_toml_str(text, name, &overrides).unwrap();
    Simulation::new(&scenario, nswrist_sim::Record::Trace)
        .unwrap()
        .run()
}

/// Round to `digits` significant digits, so snapshots hold summaries, not float dumps;
/// anything below 1e-9 (round-off, not behaviour) snaps to zero.
fn round(x: f64, digits: i32) -> f64 {
    if x.abs() < 1e-9 || !x.is_finite() {
        return if x.is_finite() { 0.0 } else { x };
    }
    let scale = 10f64.powi(digits - 1 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}

#[derive(serde::Serialize)]
struct Snapshot {
    stop_reason: StopReason,
    t_end: f64,
    samples: usize,
    final_euler: [f64; 3],
    time_to_converge: Option<f64>,
    max_abs_alpha: f64,
    max_abs_beta: f64,
    control_effort: f64,
    chattering: f64,
    max_estimate_error: Option<f64>,
    limb_length_range: Option<[f64; 2]>,
    stages: Vec<(u8, f64)>,
    /// (t, α, β, γ, v1, v2, stage) at fixed times.
    trace: Vec<[f64; 7]>,
    /// The steady figures, for the scenarios that ask for them (absent from the older
    /// snapshots).
    #[serde(skip_serializing_if = "Option::is_none")]
    steady: Option<SteadySnap>,
}

#[derive(serde::Serialize)]
struct SteadySnap {
    from: f64,
    max_error: f64,
    max_abs_e2: f64,
    variation_v1: f64,
    variation_v2: f64,
    sign_changes_v1: f64,
    sign_changes_v2: f64,
    max_step_v2: f64,
}

fn snapshot(s: &RunSummary, trace: &Trace) -> Snapshot {
    let r3 = |x: f64| round(x, 4);
    Snapshot {
        stop_reason: s.stop_reason,
        t_end: s.t_end,
        samples: s.samples,
        // Final values are near zero: absolute rounding to 1e-6 rad.
        final_euler: s.final_state.euler.map(|x| (x * 1e6).round() / 1e6 + 0.0),
        time_to_converge: s.metrics.time_to_converge.map(r3),
        max_abs_alpha: r3(s.metrics.max_abs_alpha),
        max_abs_beta: r3(s.metrics.max_abs_beta),
        control_effort: r3(s.metrics.control_effort),
        chattering: r3(s.metrics.chattering),
        max_estimate_error: s.metrics.max_estimate_error.map(|e| round(e, 2)),
        limb_length_range: s.metrics.limb_length_range.map(|r| r.map(r3)),
        stages: s
            .metrics
            .stages
            .iter()
            .map(|e| (e.stage, r3(e.t)))
            .collect(),
        trace: [0.0, 0.25, 0.5, 1.0, 2.0, 5.0, 7.0, 10.0, 20.0]
            .iter()
            .filter_map(|&t| trace.at(t))
            .map(|r| {
                [
                    r3(r.t),
                    r3(r.euler[0]),
                    r3(r.euler[1]),
                    r3(r.euler[2]),
                    r3(r.v[0]),
                    r3(r.v[1]),
                    f64::from(r.stage),
                ]
            })
            .collect(),
        steady: s.metrics.steady.map(|f| SteadySnap {
            from: f.from,
            max_error: r3(f.max_error),
            max_abs_e2: r3(f.max_abs_e2),
            variation_v1: r3(f.variation_v1),
            variation_v2: r3(f.variation_v2),
            sign_changes_v1: r3(f.sign_changes_v1),
            sign_changes_v2: r3(f.sign_changes_v2),
            max_step_v2: r3(f.max_step_v2),
        }),
    }
}

#[test]
fn builtin_summaries_snapshot() {
    for &nswrist_sim::Builtin { name, .. } in BUILTIN {
        let (s, trace) = run(name, &[]);
        insta::assert_yaml_snapshot!(name, snapshot(&s, &trace));
    }
}

#[test]
fn paper_smc_meets_the_papers_claims() {
    let (s, trace) = run("paper-smc", &[]);
    assert_eq!(s.stop_reason, StopReason::DurationReached);
    // β reaches asin 0.2 ± 0.01 within 0.5 s.
    let target = 0.2f64.asin();
    let reached = trace
        .rows
        .iter()
        .find(|r| (r.euler[1] - target).abs() <= 0.01)
        .unwrap();
    assert!(reached.t <= 0.5, "beta reached asin 0.2 at {}", reached.t);
    let [a, b, g] = s.final_state.euler;
    assert!(
        a.abs() <= 2e-3 && b.abs() <= 2e-3 && g.abs() <= 2e-3,
        "{a} {b} {g}"
    );
    assert!(s.metrics.max_abs_alpha <= 1.0 && s.metrics.max_abs_beta <= 1.0);
    let stages: Vec<u8> = s.metrics.stages.iter().map(|e| e.stage).collect();
    assert_eq!(stages, [1, 2, 3, 4]);
}

/// A goal away from zero: convergence, its time and the stop rule measure the error to
/// the goal (the error coordinates of Remark 1), not the state.
#[test]
fn a_goal_away_from_zero_converges_and_stops_on_its_error() {
    let (s, trace) = run(
        "auto-smc",
        &[
            ("goal.euler", "[0.2, 0.1, 0.3]"),
            ("convergence.stop", "true"),
            ("convergence.hold", "0.5"),
        ],
    );
    assert_eq!(s.stop_reason, StopReason::Converged, "{:?}", s.stop_detail);
    let since = s.metrics.time_to_converge.unwrap();
    // The run stops at the first sample held inside the band for 0.5 s.
    assert!(
        (s.t_end - since - 0.5).abs() < 1.5e-3,
        "{} {since}",
        s.t_end
    );
    let tolerance = s.convergence_tolerance;
    assert!(s.final_state.error.iter().all(|e| e.abs() < tolerance));
    // Inside the band from `since` on, outside at the sample before it.
    let goal = [0.2, 0.1, 0.3];
    let error = |r: &nswrist_sim::TraceRow| {
        (0..3)
            .map(|i| (r.euler[i] - goal[i]).abs())
            .fold(0.0, f64::max)
    };
    let first = trace.rows.iter().position(|r| r.t >= since - 1e-9).unwrap();
    assert!(first > 0 && error(&trace.rows[first - 1]) >= tolerance);
    for r in &trace.rows[first..] {
        assert!(error(r) < tolerance, "t = {}: {}", r.t, error(r));
    }
}

#[test]
fn paper_discontinuous_leaves_beta_oscillating() {
    let (s, trace) = run("paper-discontinuous", &[]);
    let [a, _, g] = s.final_state.euler;
    assert!(a.abs() < 1e-3 && g.abs() < 1e-3, "{a} {g}");
    let late: Vec<f64> = trace
        .rows
        .iter()
        .filter(|r| r.t > 12.0)
        .map(|r| r.euler[1])
        .collect();
    let amplitude = late.iter().fold(0.0f64, |m, b| m.max(b.abs()));
    // The disturbance enters β's channel and the σ-process cannot reject it (Section VI).
    assert!(
        (0.03..0.15).contains(&amplitude),
        "beta amplitude {amplitude}"
    );
    assert!(s.metrics.time_to_converge.is_none());
}

#[test]
fn robot_smc_tracks_with_a_tiny_estimate_error_and_inside_the_stroke() {
    let (s, _) = run("robot-smc", &[]);
    assert_eq!(s.stop_reason, StopReason::DurationReached);
    let e = s.metrics.max_estimate_error.unwrap();
    assert!(e < 1e-6, "estimate error {e}");
    let [a, b, g] = s.final_state.euler;
    assert!(
        a.abs() <= 2e-3 && b.abs() <= 2e-3 && g.abs() <= 2e-3,
        "{a} {b} {g}"
    );
    let [lo, hi] = s.metrics.limb_length_range.unwrap();
    assert!(lo >= 0.15 && hi <= 0.60, "limbs {lo}..{hi}");
}

#[test]
fn robot_and_chain_plants_agree_on_a_smooth_run() {
    let smooth = [
        ("disturbance.kind", "none"),
        ("initial.euler", "[0.5, 0.2, 0.1]"),
        ("duration", "10.0"),
    ];
    let (_, chain) = run("paper-discontinuous", &smooth);
    let mut robot_overrides = smooth.to_vec();
    robot_overrides.push(("plant", "robot"));
    let (_, robot) = run("paper-discontinuous", &robot_overrides);
    assert_eq!(chain.rows.len(), robot.rows.len());
    let diff = chain
        .rows
        .iter()
        .zip(&robot.rows)
        .flat_map(|(c, r)| (0..3).map(move |i| (c.euler[i] - r.euler[i]).abs()))
        .fold(0.0, f64::max);
    assert!(diff < 1e-6, "chain and robot differ by {diff} rad");
}

/// The chattering-free laws close the loop through the limbs and the sensorless FK: they
/// converge with a tiny estimate error, through the chain plant's stages (the ε band that
/// ends S2 is crossed a few samples apart: e3 decays by 0.08 % a sample, so 1e-7 of FK
/// error moves the crossing), to the chain plant's final errors.
#[test]
fn chattering_free_laws_run_on_the_robot_plant() {
    for (name, kind) in [
        ("paper-implicit-smc", "implicit-smc"),
        ("paper-super-twisting", "super-twisting-smc"),
    ] {
        let (robot, _) = run("robot-smc", &[("controller.kind", kind)]);
        assert_eq!(robot.stop_reason, StopReason::DurationReached, "{kind}");
        assert!(robot.metrics.max_estimate_error.unwrap() < 1e-6, "{kind}");
        assert!(
            robot.final_state.error.iter().all(|e| e.abs() < 2e-3),
            "{kind}: {:?}",
            robot.final_state.error
        );
        let (chain, _) = run(name, &[]);
        let (a, b) = (&chain.metrics.stages, &robot.metrics.stages);
        assert_eq!(a.len(), b.len(), "{kind}");
        for (x, y) in a.iter().zip(b) {
            assert_eq!(x.stage, y.stage, "{kind}");
            assert!((x.t - y.t).abs() <= 5e-3, "{kind}: {x:?} vs {y:?}");
        }
        for (x, y) in chain.final_state.error.iter().zip(&robot.final_state.error) {
            assert!((x - y).abs() < 1e-5, "{kind}: {x} vs {y}");
        }
    }
}

#[test]
fn the_same_scenario_gives_the_same_bytes() {
    let bytes = || {
        let (s, trace) = run(
            "robot-smc",
            &[("sensor.noise_std", "1e-6"), ("sensor.seed", "5")],
        );
        let mut out = Vec::new();
        trace.write_csv(&mut out).unwrap();
        out.extend(serde_json::to_vec(&s).unwrap());
        out
    };
    assert_eq!(bytes(), bytes());
}

#[test]
fn auto_z2_star_converges_faster_than_the_papers_choice() {
    let (paper, _) = run("paper-smc", &[]);
    let (auto, _) = run("auto-smc", &[]);
    let s3 = |s: &RunSummary| s.metrics.stages.iter().find(|e| e.stage == 3).unwrap().t;
    assert!(
        2.0 * s3(&auto) <= s3(&paper),
        "{} vs {}",
        s3(&auto),
        s3(&paper)
    );
    assert!(auto.metrics.max_abs_alpha <= 1.0 && auto.metrics.max_abs_beta <= 1.0);
}

/// The chattering-free laws on the paper's run: they converge, and their steady figures
/// (last 5 s) show a v2 that moves with the disturbance, where the explicit law's jumps
/// by 2·k4 every sample.
#[test]
fn chattering_free_laws_converge_with_a_smooth_v2() {
    let window = [("convergence.steady_window", "5.0")];
    let (explicit, _) = run("paper-smc", &window);
    let e = explicit.metrics.steady.unwrap();
    for name in ["paper-implicit-smc", "paper-super-twisting"] {
        let (s, _) = run(name, &[]);
        assert_eq!(s.stop_reason, StopReason::DurationReached, "{name}");
        let f = s.metrics.steady.unwrap();
        assert!(f.max_error < 2e-3, "{name}: {f:?}");
        assert!(
            f.variation_v2 < e.variation_v2 / 100.0,
            "{name}: {f:?} vs {e:?}"
        );
        assert!(f.max_step_v2 < 0.01, "{name}: {f:?}");
        assert!(s.final_state.error.iter().all(|x| x.abs() < 2e-3), "{name}");
    }
    // The explicit law: about 1,774 rad/s per second and 887 sign changes per second.
    assert!(
        e.variation_v2 > 1500.0 && e.sign_changes_v2 > 800.0,
        "{e:?}"
    );
    // No window asked for: no figures, and none in the summary's JSON.
    let (plain, _) = run("paper-smc", &[]);
    assert!(plain.metrics.steady.is_none());
}

#[test]
fn a_steady_window_is_refused_when_not_positive_or_in_continuous_mode() {
    let text = paper_text() + "\n[convergence]\nsteady_window = -1.0\n";
    let e = refusal(&text);
    assert_eq!(e.key().as_deref(), Some("convergence.steady_window"), "{e}");
    let text = BUILTIN
        .iter()
        .find(|b| b.name == "paper-discontinuous")
        .unwrap()
        .toml;
    let s = Scenario::from_toml_str(
        text,
        "c.toml",
        &[
            ("mode".into(), "continuous".into()),
            ("convergence.steady_window".into(), "2.0".into()),
        ],
    );
    let e = Simulation::new(&s.unwrap(), nswrist_sim::Record::Summary).unwrap_err();
    assert_eq!(e.key().as_deref(), Some("convergence.steady_window"), "{e}");
}

fn refusal(text: &str) -> SimError {
    match Scenario::from_toml_str(text, "bad.toml", &[]) {
        Err(e) => e,
        Ok(s) => Simulation::new(&s, nswrist_sim::Record::Summary).unwrap_err(),
    }
}

fn paper_text() -> String {
    BUILTIN[0].toml.to_string()
}

#[test]
fn bad_files_are_refused_with_line_and_key() {
    let text = paper_text().replace("k2 = 2.0", "k2 = 2.0\nk9 = 1.0");
    let msg = refusal(&text).to_string();
    assert!(msg.starts_with("bad.toml:"), "{msg}");
    assert!(msg.contains("k9"), "{msg}");

    let text = paper_text().replace("sample_time = 1e-3", "sample_time = \"fast\"");
    let e = refusal(&text);
    let SimError::Scenario { line, key, .. } = &e else {
        panic!("{e}")
    };
    assert_eq!(*line, Some(5));
    assert_eq!(key.as_deref(), Some("sample_time"), "{e}");

    let text = paper_text().replace("k1 = 20.0", "k1 = -20.0");
    let msg = refusal(&text).to_string();
    assert!(msg.contains("k1"), "{msg}");

    let text = paper_text().replace("duration = 20.0", "duration = 0.0");
    assert!(refusal(&text).to_string().contains("duration"));
}

#[test]
fn starts_outside_the_workspace_or_infeasible_are_refused_before_the_run() {
    let text = paper_text().replace("euler = [1.0, 0.5, 0.1]", "euler = [1.2, 0.5, 0.1]");
    assert!(matches!(
        refusal(&text),
        SimError::OutsideWorkspace {
            which: "initial",
            ..
        }
    ));
    // From (0, 0, 0.9) no single z2* exists (errata): the single-pass law refuses.
    let text = paper_text().replace("euler = [1.0, 0.5, 0.1]", "euler = [0.0, 0.0, 0.9]");
    assert!(
        matches!(refusal(&text), SimError::Control(_)),
        "{}",
        refusal(&text)
    );
}

#[test]
fn overrides_apply_and_name_themselves_on_error() {
    let (s, _) = run(
        "paper-smc",
        &[("controller.z2_star", "auto"), ("duration", "2.0")],
    );
    assert!((s.t_end - 2.0).abs() < 1e-12);
    let e = Scenario::from_toml_str(
        &paper_text(),
        "paper-smc",
        &[("controller.k7".to_string(), "1".to_string())],
    )
    .unwrap_err();
    assert!(e.to_string().contains("--set controller.k7=1"), "{e}");
}

#[test]
fn resolved_scenario_round_trips() {
    let s = Scenario::builtin("robot-smc").unwrap();
    let sim = Simulation::new(&s, nswrist_sim::Record::Summary).unwrap();
    let text = sim.resolved_scenario().to_toml_string().unwrap();
    let back = Scenario::from_toml_str(&text, "resolved", &[]).unwrap();
    assert_eq!(&back, sim.resolved_scenario());
}

/// `actuator.command` takes the names of earlier versions, "exact" and "jacobian", as
/// aliases of "secant" and "tangent", and nothing else.
#[test]
fn rate_command_aliases() {
    let text = BUILTIN.iter().find(|b| b.name == "robot-smc").unwrap().toml;
    let command = |value: &str| {
        let set = vec![("actuator.command".to_string(), value.to_string())];
        Scenario::from_toml_str(text, "robot-smc", &set).map(|s| s.actuator.command)
    };
    use nswrist_sim::RateCommand::{Secant, Tangent};
    assert_eq!(command("secant").unwrap(), Secant);
    assert_eq!(command("exact").unwrap(), Secant);
    assert_eq!(command("tangent").unwrap(), Tangent);
    assert_eq!(command("jacobian").unwrap(), Tangent);
    let e = command("midpoint").unwrap_err().to_string();
    assert!(
        e.contains("actuator.command") && e.contains("`tangent`"),
        "{e}"
    );
}

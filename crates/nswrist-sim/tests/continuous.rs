//! `mode = "continuous"`: the σ-process loop against its closed form, refusals by key.
#![allow(clippy::unwrap_used)]

use nswrist_control::Controller;
use nswrist_sim::{RunSummary, Simulation, StopReason, Trace};

mod common;

use common::builtin_with as scenario;

fn run(name: &str, overrides: &[(&str, &str)]) -> (RunSummary, Trace) {
    Simulation::new(
        &scenario(name, overrides).unwrap(),
        nswrist_sim::Record::Trace,
    )
    .unwrap()
    .run()
}

/// The continuous σ-process loop from (α0, β0, γ0) to 0 without disturbance, in closed
/// form: z1 = α0 e^(−kt); (w2, w3) = e^(Mt) w(0), M = [[k, −k], [−K1, −K2]] (corrected
/// eq. 20 with u2 = −K1 w2 − K2 w3), by Sylvester's formula for distinct eigenvalues
/// p1, p2; then β = asin w3, γ = w2·z1.
fn closed_form(q0: [f64; 3], k: f64, p: [f64; 2], t: f64) -> [f64; 3] {
    let k2 = k - (p[0] + p[1]);
    let k1 = -p[0] * p[1] / k - k2;
    let m = [[k, -k], [-k1, -k2]];
    let z1 = q0[0] * (-k * t).exp();
    let w0 = [q0[2] / q0[0], q0[1].sin()];
    let (e1, e2) = ((p[0] * t).exp(), (p[1] * t).exp());
    // e^(Mt) = (e^(p1 t)(M − p2 I) − e^(p2 t)(M − p1 I)) / (p1 − p2)
    let entry = |i: usize, j: usize| {
        let id = if i == j { 1.0 } else { 0.0 };
        (e1 * (m[i][j] - p[1] * id) - e2 * (m[i][j] - p[0] * id)) / (p[0] - p[1])
    };
    let w2 = entry(0, 0) * w0[0] + entry(0, 1) * w0[1];
    let w3 = entry(1, 0) * w0[0] + entry(1, 1) * w0[1];
    [z1, w3.asin(), w2 * z1]
}

#[test]
fn paper_discontinuous_matches_the_closed_form() {
    let set = [("mode", "continuous"), ("disturbance.kind", "none")];
    let (summary, trace) = run("paper-discontinuous", &set);
    let ode = summary.ode.unwrap();
    eprintln!("{ode:?}");
    assert!(
        ode.accepted > 10 && ode.rhs == 2 + 11 * (ode.accepted + ode.rejected) + 4 * ode.accepted,
        "{ode:?}"
    );
    let mut worst = 0.0f64;
    for t in [1.0, 2.0, 5.0, 10.0] {
        let row = trace.at(t).unwrap();
        assert!((row.t - t).abs() < 1e-9);
        let want = closed_form([1.0, 0.5, 0.1], 0.5, [-1.0, -2.0], row.t);
        for (got, want) in row.euler.iter().zip(want) {
            worst = worst.max((got - want).abs());
        }
    }
    eprintln!("largest error at t = 1, 2, 5, 10 s: {worst:e} rad");
    // 8.6e-11 rad seen (README): DOP853's global error at rtol 1e-9, atol 1e-12 over
    // 48 steps; the tolerance is 10x that.
    assert!(worst <= 8.7e-10, "{worst:e}");
    // Every sample of the trace, not only those four, is on the closed form.
    let all = trace
        .rows
        .iter()
        .flat_map(|r| {
            let want = closed_form([1.0, 0.5, 0.1], 0.5, [-1.0, -2.0], r.t);
            (0..3).map(move |i| (r.euler[i] - want[i]).abs())
        })
        .fold(0.0, f64::max);
    eprintln!("largest error over every sample: {all:e} rad");
    // 3.9e-10 rad seen (README): the dense output between steps is order 7, a little
    // less accurate than the steps; 10x.
    assert!(all <= 4.0e-9, "{all:e}");
    // The sampled loop differs from it by O(Ts): far more than the tolerance.
    let (_, sampled) = run("paper-discontinuous", &[("disturbance.kind", "none")]);
    let row = sampled.at(1.0).unwrap();
    let want = closed_form([1.0, 0.5, 0.1], 0.5, [-1.0, -2.0], 1.0);
    let gap = (0..3)
        .map(|i| (row.euler[i] - want[i]).abs())
        .fold(0.0, f64::max);
    assert!(gap > 1e-6, "{gap:e}");
}

#[test]
fn tighter_tolerances_cost_more_and_agree_better() {
    let loose = run(
        "paper-discontinuous",
        &[
            ("mode", "continuous"),
            ("ode.rtol", "1e-6"),
            ("ode.atol", "1e-9"),
        ],
    );
    let tight = run(
        "paper-discontinuous",
        &[
            ("mode", "continuous"),
            ("ode.rtol", "1e-12"),
            ("ode.atol", "1e-15"),
        ],
    );
    assert!(tight.0.ode.unwrap().rhs > 2 * loose.0.ode.unwrap().rhs);
    let gap = (0..3)
        .map(|i| (loose.0.final_state.euler[i] - tight.0.final_state.euler[i]).abs())
        .fold(0.0, f64::max);
    assert!(gap > 0.0 && gap < 1e-4, "{gap:e}");
}

#[test]
fn sign_laws_and_the_robot_plant_are_refused_by_key() {
    for name in ["paper-smc", "multi-pass-smc", "robot-plan-track"] {
        let s = scenario(name, &[("mode", "continuous")]).unwrap();
        let e = Simulation::new(&s, nswrist_sim::Record::Summary).unwrap_err();
        assert_eq!(e.key().as_deref(), Some("mode"), "{name}: {e}");
        if name != "robot-plan-track" {
            assert!(e.to_string().contains("sign"), "{name}: {e}");
        }
    }
    let s = scenario(
        "paper-discontinuous",
        &[("mode", "continuous"), ("ode.rtol", "0")],
    )
    .unwrap();
    let e = Simulation::new(&s, nswrist_sim::Record::Summary).unwrap_err();
    assert_eq!(e.key().as_deref(), Some("ode.rtol"), "{e}");
    assert!(scenario("paper-discontinuous", &[("mode", "sometimes")]).is_err());
}

/// The summary is the same bits whether the run records a trace, streams its rows one
/// sample at a time, or runs without a trace (where no sample is visited), including
/// runs that stop inside a step.
#[test]
fn trace_or_not_the_summary_is_the_same() {
    let cases: [&[(&str, &str)]; 4] = [
        &[("mode", "continuous"), ("disturbance.kind", "none")],
        &[("mode", "continuous")],
        &[
            ("mode", "continuous"),
            ("disturbance.kind", "none"),
            ("convergence.stop", "true"),
            ("convergence.hold", "0.5"),
        ],
        // Needs sin β = γ0/α0 = 0.95: β runs out past c = 1.
        &[
            ("mode", "continuous"),
            ("initial.euler", "[0.8, 0.2, 0.76]"),
            ("workspace_bound", "1.0"),
        ],
    ];
    let mut reasons = Vec::new();
    for set in cases {
        let s = scenario("paper-discontinuous", set).unwrap();
        let (with_trace, trace) = Simulation::new(&s, nswrist_sim::Record::Trace)
            .unwrap()
            .run();
        let (without, empty) = Simulation::new(&s, nswrist_sim::Record::Summary)
            .unwrap()
            .run();
        let mut streamed = 0usize;
        let by_rows = Simulation::new(&s, nswrist_sim::Record::Summary)
            .unwrap()
            .run_with(|_| streamed += 1);
        assert_eq!(with_trace, without, "{set:?}");
        assert_eq!(with_trace, by_rows, "{set:?}");
        assert!(empty.rows.is_empty());
        assert_eq!(trace.rows.len(), streamed);
        assert_eq!(trace.rows.len(), with_trace.samples, "{set:?}");
        let last = trace.rows.last().unwrap();
        assert_eq!(last.t, with_trace.t_end);
        assert_eq!(last.euler, with_trace.final_state.euler);
        reasons.push(with_trace.stop_reason);
    }
    assert_eq!(
        reasons,
        [
            StopReason::DurationReached,
            StopReason::DurationReached,
            StopReason::Converged,
            StopReason::LeftWorkspace
        ]
    );
}

/// The figures of merit are those of the continuous solution: against the closed form,
/// the time α = e^(−kt) enters the 0.01 band (the last coordinate to do so), the effort
/// ∫|v1| + |v2| dt = α0(1 − e^(−kT)) + ∫|v2| dt, and max |β|, all far closer than the
/// sampled loop's O(Ts).
#[test]
fn metrics_are_those_of_the_continuous_solution() {
    let set = [("mode", "continuous"), ("disturbance.kind", "none")];
    let (s, trace) = run("paper-discontinuous", &set);
    let (k, band) = (0.5f64, 0.01f64);
    let entry = (1.0f64 / band).ln() / k;
    // Every other coordinate is inside the band well before α.
    let row = trace.at(entry - 0.5).unwrap();
    assert!(row.euler[1].abs() < band && row.euler[2].abs() < band);
    let got = s.metrics.time_to_converge.unwrap();
    assert!((got - entry).abs() < 1e-9, "{got} vs {entry}");
    // ∫|v2| from the closed form by the trapezoid rule on a fine grid of β̇.
    let n = 200_000;
    let h = 20.0 / n as f64;
    let beta = |t: f64| closed_form([1.0, 0.5, 0.1], k, [-1.0, -2.0], t)[1];
    let mut v2 = 0.0;
    let mut max_beta = 0.0f64;
    for i in 0..n {
        let t = i as f64 * h;
        let rate = (beta(t + h) - beta(t)) / h;
        v2 += rate.abs() * h;
        max_beta = max_beta.max(beta(t).abs());
    }
    let effort = (1.0 - (-k * 20.0).exp()) + v2;
    assert!(
        (s.metrics.control_effort - effort).abs() < 1e-6,
        "{} vs {effort}",
        s.metrics.control_effort
    );
    assert!((s.metrics.max_abs_beta - max_beta).abs() < 1e-9);
    assert_eq!(s.metrics.max_abs_alpha, 1.0);
    // The sampled loop's own figures differ by its O(Ts).
    let (sampled, _) = run("paper-discontinuous", &[("disturbance.kind", "none")]);
    let gap = (sampled.metrics.time_to_converge.unwrap() - entry).abs();
    assert!(gap > 1e-5, "{gap}");
}

/// Continuous tracking of a planned motion (`plan-track`, the paper's disturbance): the
/// same law (with its ∫s state) integrated here by classical RK4 at 1e-5 s, independent of
/// the DOP853 and of the loop, agrees with the trace at every second; the sampled loop
/// differs from both by its O(Ts).
#[test]
fn tracking_matches_an_independent_fine_integration() {
    let s = scenario("plan-track", &[("mode", "continuous")]).unwrap();
    let (summary, trace) = Simulation::new(&s, nswrist_sim::Record::Trace)
        .unwrap()
        .run();
    assert_eq!(summary.stop_reason, StopReason::DurationReached);
    let ode = summary.ode.unwrap();
    assert!(ode.accepted > 10, "{ode:?}");
    let mut law = nswrist_sim::build_controller(&s).unwrap();
    let q0 = s.initial.to_euler();
    law.start(0.0, &q0).unwrap();
    assert_eq!(law.continuous_states(), Some(1));
    let rate = |law: &mut nswrist_sim::RunLaw, t: f64, x: [f64; 4]| {
        let p = nswrist_model::ChartPoint::new(&nswrist_geometry::Euler::new(x[0], x[1], x[2]))
            .unwrap();
        let mut w_rate = [0.0];
        let u = law
            .control_continuous(t, &p, nswrist_control::LawStates::new(&x[3..], &mut w_rate))
            .unwrap();
        let v = u.to_euler_input_at(&p);
        [v.v1, v.v2 + 0.2 * t.sin(), p.sin_beta() * v.v1, w_rate[0]]
    };
    let h = 1e-5;
    let mut x = [q0.alpha, q0.beta, q0.gamma, 0.0];
    let mut worst = 0.0f64;
    for i in 0..600_000usize {
        let t = i as f64 * h;
        let add = |x: [f64; 4], k: [f64; 4], c: f64| std::array::from_fn(|j| x[j] + c * k[j]);
        let k1 = rate(&mut law, t, x);
        let k2 = rate(&mut law, t + h / 2.0, add(x, k1, h / 2.0));
        let k3 = rate(&mut law, t + h / 2.0, add(x, k2, h / 2.0));
        let k4 = rate(&mut law, t + h, add(x, k3, h));
        x = std::array::from_fn(|j| x[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]));
        if (i + 1) % 100_000 == 0 {
            let row = trace.at((i + 1) as f64 * h).unwrap();
            for (got, want) in row.euler.iter().zip(&x) {
                worst = worst.max((got - want).abs());
            }
        }
    }
    eprintln!("continuous tracking vs RK4 at 1e-5 s: {worst:e} rad");
    // 6.3e-13 rad seen (README): RK4's error at 1e-5 s is about h⁴ = 1e-20 s⁴ times
    // the flow's fourth derivative, so the agreement is DOP853's; 10x.
    assert!(worst < 6.3e-12, "{worst:e}");
    let (sampled, _) = run("plan-track", &[]);
    let gap = (0..3)
        .map(|j| (sampled.final_state.euler[j] - summary.final_state.euler[j]).abs())
        .fold(0.0, f64::max);
    assert!(gap > 1e-8 && gap < 1e-4, "{gap:e}");
}

//! The paper's two runs against an independent implementation of the same model, written
//! here from the errata alone: its own control laws, its own stage machine, its own RK4
//! (16 steps per sample, four times finer than the scenarios').
//!
//! Every sample is compared. Seen on 2026-12-24: the two agree to 3.6e-14 rad (the
//! σ-process) and 2.3e-14 rad (sliding mode), and the sliding mode's stages switch at the
//! same samples. That agreement is the project's RK4 truncation at 4 steps a sample
//! against this one's at 16 (h⁴ ≈ 4e-15 s⁴ times the flow's fourth derivative, plus
//! round-off over 20,000 samples); the tolerances are 10× the agreement seen.
#![allow(clippy::unwrap_used)]

use nswrist_sim::{Scenario, Simulation, Trace};

const TS: f64 = 1e-3;
const SUBSTEPS: usize = 16;

fn d(t: f64) -> f64 {
    0.2 * t.sin()
}

/// ZOH on (v1, v2), RK4 of α̇ = v1, β̇ = v2 + d(t), γ̇ = sin β v1; `law` maps
/// (t, α, β, γ) to (u1, u2). Returns (α, β, γ) at every sample.
fn simulate(mut law: impl FnMut(f64, [f64; 3]) -> [f64; 2]) -> Vec<[f64; 3]> {
    let mut x = [1.0, 0.5, 0.1];
    let mut out = vec![x];
    let h = TS / SUBSTEPS as f64;
    for k in 0..20_000 {
        let t = k as f64 * TS;
        let u = law(t, x);
        let v = [u[0], u[1] / x[1].cos()];
        let f = |t: f64, x: [f64; 3]| [v[0], v[1] + d(t), x[1].sin() * v[0]];
        for j in 0..SUBSTEPS {
            let s = t + j as f64 * h;
            let k1 = f(s, x);
            let k2 = f(s + h / 2.0, std::array::from_fn(|i| x[i] + h / 2.0 * k1[i]));
            let k3 = f(s + h / 2.0, std::array::from_fn(|i| x[i] + h / 2.0 * k2[i]));
            let k4 = f(s + h, std::array::from_fn(|i| x[i] + h * k3[i]));
            x = std::array::from_fn(|i| {
                x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
        out.push(x);
    }
    out
}

fn project(name: &str) -> Trace {
    Simulation::new(
        &Scenario::builtin(name).unwrap(),
        nswrist_sim::Record::Trace,
    )
    .unwrap()
    .run()
    .1
}

fn compare(trace: &Trace, reference: &[[f64; 3]], tolerance: f64) {
    assert_eq!(trace.rows.len(), reference.len());
    let mut worst = 0.0f64;
    for (k, (row, want)) in trace.rows.iter().zip(reference).enumerate() {
        for (i, (got, want)) in row.euler.iter().zip(want).enumerate() {
            let diff = (got - want).abs();
            worst = worst.max(diff);
            assert!(
                diff <= tolerance,
                "sample {k}: angle {i} differs by {diff:e}"
            );
        }
    }
}

#[test]
fn discontinuous_law_matches_an_independent_implementation() {
    let (k, p1, p2) = (0.5, -1.0, -2.0);
    let k2 = k - (p1 + p2);
    let k1 = -p1 * p2 / k - k2;
    let reference = simulate(|_, x| {
        let (z1, z2, z3) = (x[0], x[1].sin(), x[2]);
        let (w2, w3) = (z3 / z1, z2);
        [-k * z1, -k1 * w2 - k2 * w3]
    });
    compare(&project("paper-discontinuous"), &reference, 3.6e-13);
}

#[test]
fn sliding_mode_law_matches_an_independent_implementation() {
    let (z2s, k1, k2, k3, k4, eps) = (0.2, 20.0, 2.0, 1.0, 1.0, 1e-3);
    let mut stage = 1;
    let mut last_s = f64::NAN;
    let mut stages = Vec::new();
    let reference = simulate(|_, x| {
        let (z1, z2, z3) = (x[0], x[1].sin(), x[2]);
        // A sampled "s = 0": within one sample of travel, or crossed since the last sample.
        let reached = |s: f64, band: f64, last: f64| s.abs() <= band || s * last < 0.0;
        if stage == 1 && reached(z2 - z2s, k3 * TS, last_s) {
            stage = 2;
        }
        if stage == 2 && z3.abs() < eps {
            stage = 3;
            last_s = f64::NAN;
        }
        if stage == 3 && reached(z2, k4 * TS, last_s) {
            stage = 4;
        }
        let (u1, s, gain) = match stage {
            1 => (0.0, z2 - z2s, k3),
            2 => (-k1 * z2s * z3, z2 - z2s, k3),
            3 => (0.0, z2, k4),
            _ => (-k2 * z1, z2, k4),
        };
        last_s = s;
        stages.push(stage);
        [u1, -gain * s.signum()]
    });
    let trace = project("paper-smc");
    compare(&trace, &reference, 2.3e-13);
    // The stage of every sample at which the law ran (the last row only closes the run).
    for (k, (row, &want)) in trace.rows.iter().zip(&stages).enumerate() {
        assert_eq!(row.stage, want, "sample {k}");
    }
    assert_eq!(stages.last(), Some(&4));
}

//! Benchmarks of the planner on the paper's move (1, 0.5, 0.1) → (0, 0, 0), default limits
//! (divan). The budget: the optimal plans solve in ≤ 200 ms.
//!
//! `cargo bench -p nswrist-plan --bench plan`

use divan::{Bencher, black_box};
use nswrist_geometry::Euler;
use nswrist_plan::{Objective, PlanLimits, Planner};

fn main() {
    divan::main();
}

fn solve(bencher: Bencher<'_, '_>, objective: Objective) {
    let Ok(planner) = Planner::new(PlanLimits::default()) else {
        return;
    };
    let (a, b) = (Euler::new(1.0, 0.5, 0.1), Euler::ZERO);
    bencher.bench_local(|| {
        planner
            .solve(black_box(&a), black_box(&b), 6.0, objective)
            .map(|p| p.duration())
    });
}

#[divan::bench(sample_count = 10, sample_size = 1)]
fn feasible(bencher: Bencher<'_, '_>) {
    solve(bencher, Objective::Feasible);
}

#[divan::bench(sample_count = 10, sample_size = 1)]
fn energy(bencher: Bencher<'_, '_>) {
    solve(bencher, Objective::Energy);
}

#[divan::bench(sample_count = 10, sample_size = 1)]
fn time(bencher: Bencher<'_, '_>) {
    solve(bencher, Objective::Time);
}

/// Evaluating a plan (the tracking controller's per-sample cost).
#[divan::bench]
fn sample(bencher: Bencher<'_, '_>) {
    let Ok(planner) = Planner::new(PlanLimits::default()) else {
        return;
    };
    let Ok(plan) = planner.solve(
        &Euler::new(1.0, 0.5, 0.1),
        &Euler::ZERO,
        6.0,
        Objective::Energy,
    ) else {
        return;
    };
    bencher.bench_local(|| plan.sample(black_box(2.345)));
}

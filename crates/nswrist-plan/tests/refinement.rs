//! The refinement study of the crate docs: the paper's move, (1, 0.5, 0.1) → (0, 0, 0),
//! solved for least energy in 6 s and for least time, over growing bases. The default
//! basis is where one more refinement step changes the objective by less than 0.1%.
#![allow(clippy::unwrap_used)]

use nswrist_geometry::Euler;
use nswrist_plan::{Basis, Objective, PlanLimits, Planner};

#[test]
fn the_default_basis_is_refined_to_a_tenth_of_a_percent() {
    let planner = Planner::new(PlanLimits::default()).unwrap();
    let (a, b) = (Euler::new(1.0, 0.5, 0.1), Euler::ZERO);
    let default = Basis::default();
    assert_eq!(default.path, default.speed);
    let mut table = Vec::new();
    for n in 0..=default.path + 2 {
        let basis = Basis { path: n, speed: n };
        let energy = planner
            .solve_with(&a, &b, 6.0, Objective::Energy, basis)
            .unwrap();
        let time = planner
            .solve_with(&a, &b, 6.0, Objective::Time, basis)
            .unwrap();
        eprintln!(
            "| {n} | {n} | {:.6} | {} | {:.5} | {} |",
            energy.energy(),
            energy.iterations(),
            time.duration(),
            time.iterations()
        );
        table.push((energy.energy(), time.duration()));
    }
    let k = default.path;
    let change = |i: usize, j: usize, f: fn(&(f64, f64)) -> f64| {
        (f(&table[i]) - f(&table[j])).abs() / f(&table[j])
    };
    // Each richer basis contains the poorer ones, but the search is local: the study
    // asserts convergence at the default, not monotonicity beyond it.
    assert!(change(k, k - 1, |t| t.0) < 1e-3, "energy {table:?}");
    assert!(change(k, k - 1, |t| t.1) < 1e-3, "time {table:?}");
    assert!(change(k + 1, k, |t| t.0) < 1e-3, "energy {table:?}");
    // Coarser bases are measurably worse: the study is not flat.
    assert!(table[0].0 > table[k].0 * 1.01 && table[0].1 > table[k].1 * 1.01);
    // The acceptance figures.
    assert!(table[k].0 <= 0.2626 && table[k].1 < 1.875);
}

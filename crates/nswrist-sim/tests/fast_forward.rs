//! A run without a trace takes its chain samples in one loop (`fast_forward`), a run
//! with a trace sample by sample (`step`): they must give the same summary, bit for bit,
//! whatever stops the run.
#![allow(clippy::unwrap_used)]

use nswrist_sim::{Scenario, Simulation, StopReason};
use proptest::prelude::*;

mod common;

fn scenario(name: &str, overrides: &[(&str, &str)]) -> Scenario {
    common::builtin_with(name, overrides).unwrap()
}

/// The summaries of the two paths, as `Debug` text (which tells −0.0 from 0.0 and
/// prints every float to round-trip precision), and the stop reason.
fn both_paths(s: &Scenario) -> (String, String, StopReason) {
    let (fast, empty) = Simulation::new(s, nswrist_sim::Record::Summary)
        .unwrap()
        .run();
    assert!(empty.rows.is_empty());
    let (stepped, trace) = Simulation::new(s, nswrist_sim::Record::Trace)
        .unwrap()
        .run();
    assert_eq!(trace.rows.len(), stepped.samples);
    (
        format!("{fast:?}"),
        format!("{stepped:?}"),
        stepped.stop_reason,
    )
}

const CHAIN: [&str; 5] = [
    "paper-smc",
    "paper-discontinuous",
    "auto-smc",
    "multi-pass-smc",
    "boundary-layer-smc",
];

#[test]
fn every_chain_scenario_and_stop_reason_gives_the_same_summary_bits() {
    let cases: &[&[(&str, &str)]] = &[
        &[],
        &[("convergence.stop", "true"), ("convergence.hold", "0.5")],
        &[("duration", "0.0105")],
        &[("disturbance.kind", "none")],
        &[("disturbance.kind", "random"), ("disturbance.seed", "7")],
        &[
            ("disturbance.kind", "constant"),
            ("disturbance.value", "0.3"),
        ],
        // sin β = γ0/α0 = 0.95 is needed: β runs out past c = 1.
        &[
            ("initial.euler", "[0.8, 0.2, 0.76]"),
            ("workspace_bound", "1.0"),
        ],
        // S2 carries α to 0.85 + 0.02/0.2 = 0.95 (eq. 24): α runs out past 0.9.
        &[
            ("initial.euler", "[0.85, 0.5, -0.02]"),
            ("workspace_bound", "0.9"),
        ],
        // A goal away from zero (the error, not the state, decides convergence).
        &[
            ("goal.euler", "[0.1, -0.05, 0.2]"),
            ("convergence.stop", "true"),
            ("convergence.hold", "0.5"),
        ],
    ];
    let (mut reasons, mut exits) = (Vec::new(), Vec::new());
    for name in CHAIN {
        for set in cases {
            let s = scenario(name, set);
            // A start a law refuses (multi-pass-smc's own start is far from the others')
            // has no run to compare.
            if Simulation::new(&s, nswrist_sim::Record::Summary).is_err() {
                continue;
            }
            let (fast, stepped, reason) = both_paths(&s);
            assert_eq!(fast, stepped, "{name} {set:?}");
            reasons.push(reason);
            if reason == StopReason::LeftWorkspace {
                // Which angle ran out: both must be covered.
                exits.push(if fast.contains("alpha = 0.9") {
                    "alpha"
                } else {
                    "beta"
                });
            }
        }
    }
    for reason in [
        StopReason::DurationReached,
        StopReason::Converged,
        StopReason::LeftWorkspace,
    ] {
        assert!(
            reasons.contains(&reason),
            "{reason:?} not covered: {reasons:?}"
        );
    }
    assert!(
        exits.contains(&"alpha") && exits.contains(&"beta"),
        "{exits:?}"
    );
}

#[test]
fn the_rk4_integrator_and_the_robot_plant_are_unaffected() {
    for s in [
        scenario("paper-smc", &[("integrator", "rk4")]),
        scenario("robot-smc", &[("duration", "0.5")]),
    ] {
        let (fast, stepped, _) = both_paths(&s);
        assert_eq!(fast, stepped);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn random_starts_give_the_same_summary_bits(
        law in 0usize..5,
        alpha in -0.9..0.9f64,
        beta in -0.9..0.9f64,
        gamma in -0.9..0.9f64,
        stop in any::<bool>(),
        duration in 0.5..3.0f64,
    ) {
        let start = format!("[{alpha}, {beta}, {gamma}]");
        let duration = duration.to_string();
        let stop = stop.to_string();
        let set = [
            ("initial.euler", start.as_str()),
            ("duration", duration.as_str()),
            ("convergence.stop", stop.as_str()),
            ("convergence.hold", "0.2"),
        ];
        let s = scenario(CHAIN[law], &set);
        // Starts a law refuses (infeasible, σ undefined) have no run to compare.
        prop_assume!(Simulation::new(&s, nswrist_sim::Record::Summary).is_ok());
        let (fast, stepped, _) = both_paths(&s);
        prop_assert_eq!(fast, stepped);
    }
}

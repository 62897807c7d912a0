//! The sample loop allocates nothing: `Simulation::step` with no trace kept, on both
//! plants and every built-in law, under a counting global allocator.
#![allow(clippy::unwrap_used)]

use std::alloc::System;

use nswrist_sim::{BUILTIN, Scenario, Simulation, Step};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

/// Heap allocations (and reallocations) made by `f`. The tests of this file run one at a
/// time (`--test-threads` does not matter: the counter is global, so each test holds the
/// lock while it counts).
fn allocations(f: impl FnOnce()) -> usize {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _guard = LOCK
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let region = Region::new(GLOBAL);
    f();
    let stats = region.change();
    stats.allocations + stats.reallocations
}

#[test]
fn a_step_allocates_nothing() {
    // The check below could not pass by a counter that counts nothing.
    let count = allocations(|| {
        std::hint::black_box(vec![1u8; 64]);
    });
    assert!(count >= 1);
    for (name, _, _) in BUILTIN {
        let scenario = Scenario::builtin(name).unwrap();
        let mut sim = Simulation::new(&scenario, false).unwrap();
        let mut steps = 0;
        let count = allocations(|| {
            while steps < 5000 && sim.step() == Step::Advanced {
                steps += 1;
            }
        });
        assert!(steps > 1000, "{name} stopped early");
        // Stage changes append to a log pre-sized for 16 entries; nothing else may allocate.
        assert_eq!(count, 0, "{name}: {count} allocations in {steps} steps");
    }
}

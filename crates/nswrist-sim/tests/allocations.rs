//! The sample loop allocates nothing: `Simulation::step` with no trace kept, on both
//! plants and every built-in law, under a counting global allocator.
#![allow(clippy::unwrap_used)]

use nswrist_sim::{BUILTIN, Scenario, Simulation, Step};
/// Heap allocations (reallocations included) made by `f` on this thread.
/// `allocation_counter` is this test binary's global allocator and counts per thread, so
/// the harness's other threads never enter the count.
fn allocations(f: impl FnOnce()) -> u64 {
    allocation_counter::measure(f).count_total
}

#[test]
fn a_step_allocates_nothing() {
    // The check below could not pass by a counter that counts nothing.
    let count = allocations(|| {
        std::hint::black_box(vec![1u8; 64]);
    });
    assert!(count >= 1);
    for &nswrist_sim::Builtin { name, .. } in BUILTIN {
        let scenario = Scenario::builtin(name).unwrap();
        let mut sim = Simulation::new(&scenario, nswrist_sim::Record::Summary).unwrap();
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

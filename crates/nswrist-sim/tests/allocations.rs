//! The sample loop allocates nothing: `Simulation::step` with no trace kept, on both
//! plants and every built-in law, under a counting global allocator.
#![allow(clippy::unwrap_used)]

use nswrist_sim::{BUILTIN, Scenario, Simulation, Step};

#[test]
fn a_step_allocates_nothing() {
    for (name, _, _) in BUILTIN {
        let scenario = Scenario::builtin(name).unwrap();
        let mut sim = Simulation::new(&scenario, false).unwrap();
        let mut steps = 0;
        let info = allocation_counter::measure(|| {
            while steps < 5000 && sim.step() == Step::Advanced {
                steps += 1;
            }
        });
        assert!(steps > 1000, "{name} stopped early");
        // Stage changes append to a log pre-sized for 16 entries; nothing else may allocate.
        assert_eq!(
            info.count_total, 0,
            "{name}: {} allocations in {steps} steps",
            info.count_total
        );
    }
}

#[test]
fn the_counter_sees_allocations() {
    // The check above could not pass by a counter that counts nothing.
    let info = allocation_counter::measure(|| {
        std::hint::black_box(vec![1u8; 64]);
    });
    assert_eq!(info.count_total, 1);
}

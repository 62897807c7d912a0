//! The sample loop allocates nothing in the other integration modes either: RK4 at the
//! chain plant's largest substep count, and the continuous mode's adaptive steps.
#![allow(clippy::unwrap_used)]

use nswrist_sim::{BUILTIN, Scenario, Simulation, Step};

// `allocation_counter` is this test binary's global allocator; it counts per thread
// (reallocations included), so the harness's other threads never enter a count.

#[test]
fn rk4_and_continuous_steps_allocate_nothing() {
    for (name, set) in [
        ("paper-smc", [("integrator", "rk4"), ("substeps", "256")]),
        (
            "paper-discontinuous",
            [("mode", "continuous"), ("ode.rtol", "1e-12")],
        ),
    ] {
        let text = BUILTIN.iter().find(|b| b.name == name).unwrap().toml;
        let set: Vec<(String, String)> = set
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        let scenario = Scenario::from_toml_str(text, name, &set).unwrap();
        let mut sim = Simulation::new(&scenario, nswrist_sim::Record::Summary).unwrap();
        let mut steps = 0;
        let counted = allocation_counter::measure(|| {
            while steps < 5000 && sim.step() == Step::Advanced {
                steps += 1;
            }
        });
        assert_eq!(steps, 5000, "{name} stopped early");
        assert_eq!(counted.count_total, 0, "{name}");
    }
    // The counter counts.
    let counted = allocation_counter::measure(|| {
        std::hint::black_box(vec![1u8; 64]);
    });
    assert!(counted.count_total >= 1);
}

//! A sample of the C API allocates nothing, counted on this thread by `allocation_counter`
//! (this test binary's global allocator; reallocations count as allocations).
#![allow(clippy::unwrap_used, clippy::undocumented_unsafe_blocks)]

use nswrist_ffi::{
    NswristConfig, NswristCycle, NswristError, NswristFk, NswristStatus, nswrist_config_default,
    nswrist_cycle_free, nswrist_cycle_new, nswrist_cycle_step, nswrist_cycle_step_missing,
};

fn new_cycle(config: &NswristConfig) -> *mut NswristCycle {
    let mut cycle = std::ptr::null_mut();
    // SAFETY: valid pointers.
    assert_eq!(
        unsafe { nswrist_cycle_new(config, &mut cycle) },
        NswristError::Ok
    );
    cycle
}

fn step(cycle: *mut NswristCycle, t: f64, d: [f64; 2]) -> ([f64; 2], NswristStatus) {
    let mut rates = [0.0; 2];
    let mut status = NswristStatus::default();
    // SAFETY: a live cycle and valid arrays.
    let e = unsafe { nswrist_cycle_step(cycle, t, d.as_ptr(), rates.as_mut_ptr(), &mut status) };
    assert_eq!(e, NswristError::Ok, "t = {t}");
    (rates, status)
}

#[test]
fn a_sample_allocates_nothing() {
    let mut config = NswristConfig::default();
    // SAFETY: a valid pointer.
    assert_eq!(
        unsafe { nswrist_config_default(&mut config) },
        NswristError::Ok
    );
    let cycle = new_cycle(&config);
    let geometry = nswrist_geometry::Geometry::default();
    let start = nswrist_geometry::Euler::from_array(config.start).rotation();
    let mut d: [f64; 2] = nswrist_kinematics::limb_lengths(&geometry, &start).into();
    let mut stages = 0;
    let counted = allocation_counter::measure(|| {
        // 10 s of ideal actuators: through S1..S4.
        for k in 0..10_000 {
            let t = k as f64 * config.sample_time;
            let (rates, status) = step(cycle, t, d);
            d = [
                d[0] + rates[0] * config.sample_time,
                d[1] + rates[1] * config.sample_time,
            ];
            stages = stages.max(status.stage);
        }
    });
    assert_eq!(counted.count_total, 0);
    assert_eq!(stages, 4);
    // The counter counts.
    let counted = allocation_counter::measure(|| {
        std::hint::black_box(vec![1u8; 8]);
    });
    assert_eq!(counted.count_total, 1);
    // SAFETY: from nswrist_cycle_new.
    unsafe { nswrist_cycle_free(cycle) };
}

/// The same with the predictive estimator on drives with a delay, through missing
/// readings (every tenth sample).
#[test]
fn a_sample_of_the_predictive_estimator_allocates_nothing() {
    let config = NswristConfig {
        fk: NswristFk::Predictive,
        actuator_delay: 2,
        ..NswristConfig::default()
    };
    let cycle = new_cycle(&config);
    let geometry = nswrist_geometry::Geometry::default();
    let start = nswrist_geometry::Euler::from_array(config.start).rotation();
    let mut d: [f64; 2] = nswrist_kinematics::limb_lengths(&geometry, &start).into();
    let mut missing = 0;
    let mut delayed = [[0.0; 2]; 2];
    let counted = allocation_counter::measure(|| {
        for k in 0..3000 {
            let t = k as f64 * config.sample_time;
            let (rates, status) = if k % 10 == 9 {
                let mut rates = [0.0; 2];
                let mut status = NswristStatus::default();
                // SAFETY: a live cycle and valid arrays.
                let e = unsafe {
                    nswrist_cycle_step_missing(cycle, t, rates.as_mut_ptr(), &mut status)
                };
                assert_eq!(e, NswristError::Ok, "t = {t}");
                (rates, status)
            } else {
                step(cycle, t, d)
            };
            missing += usize::from(status.reading_missing);
            // Limbs that move by the rates commanded two samples earlier.
            let applied = delayed[k % 2];
            delayed[k % 2] = rates;
            d = [
                d[0] + applied[0] * config.sample_time,
                d[1] + applied[1] * config.sample_time,
            ];
        }
    });
    assert_eq!(counted.count_total, 0);
    assert_eq!(missing, 300);
    // SAFETY: from nswrist_cycle_new.
    unsafe { nswrist_cycle_free(cycle) };
}

//! The checks, one file each, and the registry that orders them.
//!
//! A check's position in [`REGISTRY`] is its stream id (trial `i` of the check at position
//! `k` draws from [`crate::trial::stream`]`(seed, k, i)`) and its place in the report, so
//! a new check goes at the end of the `registry!` list, which also declares its module.
//! The regulation checks share [`regulation`].

pub mod regulation;

use crate::check::Entry;

/// Declares each check's module and lists it in [`REGISTRY`], from one line per check.
macro_rules! registry {
    ($($module:ident :: $check:ident),* $(,)?) => {
        $(pub mod $module;)*

        /// Every check, in report order; the position is the stream id.
        pub static REGISTRY: &[&dyn Entry] = &[$(&$module::$check),*];
    };
}

// Append new checks at the end: the position is the stream id of a check's trials.
registry! {
    kinematics::Kinematics,
    fk_drift::FkDrift,
    smc_theorem::SmcTheorem,
    multi_pass::MultiPass,
    discontinuous::Discontinuous,
    robot_loop::RobotLoop,
    tracking::Tracking,
    calibration::Calibration,
    determinism::Determinism,
    throughput::Throughput,
    planning::Planning,
    sampling::Sampling,
    faults::Faults,
    margins::Margins,
}

/// The registry entry of a check and its stream id.
pub fn find(name: &str) -> Option<(u64, &'static dyn Entry)> {
    REGISTRY
        .iter()
        .position(|e| e.name() == name)
        .map(|i| (i as u64, REGISTRY[i]))
}

/// The section of check `name` with `fault` injected, after asserting that the check
/// passes under `cfg` without it and fails with it: each check's fault test.
#[cfg(test)]
pub(crate) fn fails_under(
    name: &str,
    cfg: &crate::Config,
    fault: crate::Sabotage,
) -> crate::Section {
    let (good, bad) = judged_with_and_without(name, cfg, fault);
    assert!(good.passed, "{name} without {fault:?}: {:?}", good.figures);
    assert!(!bad.passed, "{name} with {fault:?}: {:?}", bad.figures);
    bad
}

/// One check's section over all its trials under `cfg`, and the same with `fault`
/// injected.
#[cfg(test)]
fn judged_with_and_without(
    name: &str,
    cfg: &crate::Config,
    fault: crate::Sabotage,
) -> (crate::Section, crate::Section) {
    let section = |cfg: &crate::Config| {
        let (id, entry) = find(name).expect("a registered check");
        let n = entry.trials(cfg);
        let acc = entry.run(cfg, id, n, &|_, _, _| {}).expect("stored");
        entry.judge(&acc)
    };
    let mut broken = cfg.clone();
    broken.sabotage = Some(fault);
    (section(cfg), section(&broken))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_kebab_case() {
        for (i, e) in REGISTRY.iter().enumerate() {
            assert_eq!(find(e.name()).map(|(id, _)| id), Some(i as u64));
            assert!(
                e.name().chars().all(|c| c.is_ascii_lowercase() || c == '-'),
                "{}",
                e.name()
            );
        }
    }
}

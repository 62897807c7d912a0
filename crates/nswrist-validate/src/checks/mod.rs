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

//! The checks, one file each, and the registry that orders them.
//!
//! A check's position in [`REGISTRY`] is its stream id (trial `i` of the check at position
//! `k` draws from [`crate::trial::stream`]`(seed, k, i)`) and its place in the report, so
//! a new check goes at the end. The regulation checks share [`regulation`].

pub mod calibration;
pub mod determinism;
pub mod discontinuous;
pub mod fk_drift;
pub mod kinematics;
pub mod multi_pass;
pub mod regulation;
pub mod robot_loop;
pub mod smc_theorem;
pub mod throughput;
pub mod tracking;

use crate::check::Entry;

/// Every check, in report order; the position is the stream id.
pub static REGISTRY: [&dyn Entry; 10] = [
    &kinematics::Kinematics,
    &fk_drift::FkDrift,
    &smc_theorem::SmcTheorem,
    &multi_pass::MultiPass,
    &discontinuous::Discontinuous,
    &robot_loop::RobotLoop,
    &tracking::Tracking,
    &calibration::Calibration,
    &determinism::Determinism,
    &throughput::Throughput,
];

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

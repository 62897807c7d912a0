//! Project chores for nswrist, run as `cargo xtask <task>`.
//!
//! The heavy work of a task runs in a release build of the real `nswrist` binary, never
//! inside this debug-built helper.

use std::path::PathBuf;
use std::process::ExitCode;

/// The workspace root, found from this crate's manifest directory.
fn project_root() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    dir.parent().map(PathBuf::from).unwrap_or(dir)
}

fn main() -> ExitCode {
    let task = std::env::args().nth(1);
    match task.as_deref() {
        Some("validate") => {
            eprintln!(
                "xtask validate: the Monte Carlo validation is not built yet (issue 5); \
                 the test suite in {} is the current validation",
                project_root().display()
            );
            ExitCode::from(2)
        }
        _ => {
            eprintln!(
                "usage: cargo xtask <task>\n\ntasks:\n  validate   Monte Carlo validation (not built yet)"
            );
            ExitCode::from(2)
        }
    }
}

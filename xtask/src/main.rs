//! Project chores for nswrist, run as `cargo xtask <task>` (alias in `.cargo/config.toml`).
//!
//! The heavy work of a task runs in a release build of the real `nswrist` binary, never
//! inside this debug-built helper, whose only dependency is `serde_json` (to read
//! rustdoc's JSON in `doc-coverage`).

mod doc_coverage;

use std::path::PathBuf;
use std::process::{Command, ExitCode};

const USAGE: &str = "usage: cargo xtask <task> [args]

tasks:
  validate [--samples N] [--seed S] [--out DIR] [--quick] [--scenario NAME|FILE]
           [--shard I/N] [--fault wrong-z2-sign]
                          Monte Carlo validation of every claim; writes report.json,
                          report.md, report.html and figures into DIR
                          (default out/validate).
                          Exit code 0 when every check passes, 1 when one fails.
  validate merge DIR... [--out DIR]
                          Merge the partial results of --shard runs into one report.
  bench [--json] [--repeats N] [--quick]
                          Wall-clock timings (medians of N, default 5): scenario runs,
                          a robot sample, FK and controller steps, Monte Carlo
                          trials/s on 1 and 2 threads. Printed, never judged.
  instructions [--update]
                          Instruction counts (valgrind --tool=callgrind) of the FK
                          step, controller step, chain and robot samples and one
                          paper-smc run against benches/instructions.baseline.json
                          (fails above +10%); --update writes a new baseline.
  doc-coverage [--missing] [CRATE...]
                          Public items with a runnable doc example, per library crate
                          (needs a nightly toolchain for rustdoc's JSON). Fails when
                          a crate falls below its floor (the count it had reached);
                          --missing lists the items without one.";

/// The workspace root, found from this crate's manifest directory.
fn project_root() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    dir.parent().map(PathBuf::from).unwrap_or(dir)
}

/// The workspace's target directory (`CARGO_TARGET_DIR`, else `target/`).
fn target_dir() -> PathBuf {
    let root = project_root();
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .map(|t| if t.is_absolute() { t } else { root.join(t) })
        .unwrap_or_else(|| root.join("target"))
}

/// Build the release `nswrist` binary and return its path.
fn release_binary() -> Result<PathBuf, String> {
    let root = project_root();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(&cargo)
        .args([
            "build",
            "--release",
            "--package",
            "nswrist-cli",
            "--bin",
            "nswrist",
        ])
        .current_dir(&root)
        .status()
        .map_err(|e| format!("cannot run {cargo}: {e}"))?;
    if !status.success() {
        return Err("building the release nswrist binary failed".into());
    }
    Ok(target_dir()
        .join("release")
        .join(format!("nswrist{}", std::env::consts::EXE_SUFFIX)))
}

/// Build the release binary and run `nswrist <command> <args>`, passing its exit code on.
fn run_release(command: &str, args: &[String]) -> ExitCode {
    let binary = match release_binary() {
        Ok(b) => b,
        Err(e) => {
            eprintln!("xtask: {e}");
            return ExitCode::from(2);
        }
    };
    match Command::new(&binary)
        .arg(command)
        .args(args)
        .current_dir(project_root())
        .status()
    {
        Ok(status) => ExitCode::from(status.code().map_or(2, |c| c.clamp(0, 255) as u8)),
        Err(e) => {
            eprintln!("xtask: cannot run {}: {e}", binary.display());
            ExitCode::from(2)
        }
    }
}

/// Run `.ci/suites.d/instructions.sh` (it builds the release binary itself).
fn instructions(args: &[String]) -> ExitCode {
    let script = project_root().join(".ci/suites.d/instructions.sh");
    match Command::new("bash")
        .arg(&script)
        .args(args)
        .current_dir(project_root())
        .status()
    {
        Ok(status) => ExitCode::from(status.code().map_or(2, |c| c.clamp(0, 255) as u8)),
        Err(e) => {
            eprintln!("xtask: cannot run {}: {e}", script.display());
            ExitCode::from(2)
        }
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some(command @ ("validate" | "bench")) => run_release(command, &args[1..]),
        Some("instructions") => instructions(&args[1..]),
        Some("doc-coverage") => doc_coverage::run(&project_root(), &target_dir(), &args[1..]),
        Some("-h" | "--help" | "help") => {
            println!("{USAGE}");
            ExitCode::SUCCESS
        }
        _ => {
            eprintln!("{USAGE}");
            ExitCode::from(2)
        }
    }
}

//! The `nswrist` binary: a thin shell over the nswrist library crates.
//!
//! It parses flags and files, calls the libraries, prints results and writes files.
//! It holds no algorithm. Library errors come up typed; this binary alone turns them
//! into one line on stderr and an exit code:
//! - 0: success;
//! - 1: a run that could not complete or a check that failed (a write the file system
//!   refused, a failed validation, an unidentifiable calibration);
//! - 2: bad input (flags, files, values, unsafe output paths), with a message naming what
//!   is wrong, and where: the file and line, or the `--set`;
//! - 130 or 143: interrupted by SIGINT or SIGTERM; the files in progress are removed;
//! - 141: stdout closed early (`nswrist scenarios --keys | head`), as a shell reports SIGPIPE.

/// `println!` (`print!` with `raw`) handing a failed write to the caller's `?`: a closed
/// pipe ends the run with exit code 141 (see `main`), never a panic.
macro_rules! out {
    (raw $($arg:tt)*) => {{ use std::io::Write as _; write!(std::io::stdout().lock(), $($arg)*)? }};
    ($($arg:tt)*) => {{ use std::io::Write as _; writeln!(std::io::stdout().lock(), $($arg)*)? }};
}

mod args;
mod bench;
mod calibrate;
mod design;
mod fk;
mod fmu;
mod ik;
mod plan;
mod simulate;
mod validate;
mod workspace;

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use nswrist_report::OutputError;

/// Model, control and simulate the nS-2SPU underactuated parallel wrist.
#[derive(Debug, Parser)]
#[command(name = "nswrist", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

// Every subcommand takes negative numbers as values (`--c -1`), so that they are refused
// on their merits rather than as unknown flags.
#[derive(Debug, Subcommand)]
enum Command {
    /// Inverse kinematics: limb lengths, Jacobian N (eq. 11) and its conditioning at a pose.
    #[command(allow_negative_numbers = true)]
    Ik(ik::IkArgs),
    /// Sensorless forward kinematics: integrate a limb-length record into orientations.
    #[command(allow_negative_numbers = true)]
    Fk(fk::FkArgs),
    /// Run a closed-loop scenario (the paper's sliding-mode run by default) and write its
    /// trace, summary, resolved scenario and figures.
    #[command(allow_negative_numbers = true)]
    Simulate(simulate::SimulateArgs),
    /// Plan a feasible rest-to-rest motion between two orientations in a given time and
    /// write plan.csv (with the limb rates that replay it) and plan.svg.
    #[command(allow_negative_numbers = true)]
    Plan(plan::PlanArgs),
    /// List the built-in scenarios, print one (`--show NAME`), or list every scenario key
    /// with its unit, default and range (`--keys`).
    Scenarios(simulate::ScenariosArgs),
    /// Kinematic calibration: fit the joints and encoder offsets to measured poses and
    /// readings, report how well each parameter is identified, write the geometry.
    #[command(allow_negative_numbers = true)]
    Calibrate(calibrate::CalibrateArgs),
    /// Monte Carlo validation of every claim, with a report (see `cargo xtask validate`).
    #[command(allow_negative_numbers = true)]
    Validate(validate::ValidateArgs),
    /// Workspace analysis: cond(D^-1 N), the FK Newton matrix, limb lengths against the
    /// stroke and the speed needed, over |alpha|, |beta| <= c and every gamma; the singular
    /// set; maps per gamma slice.
    #[command(allow_negative_numbers = true)]
    Workspace(workspace::WorkspaceArgs),
    /// Optimal design: a joint layout whose worst cond(D^-1 N) over the workspace is
    /// smallest, within bounds, under stroke, separation, clearance and home constraints.
    #[command(allow_negative_numbers = true)]
    Design(design::DesignArgs),
    /// Wall-clock timings: scenario runs, a robot sample, FK and controller steps, Monte
    /// Carlo trials/s on 1 and 2 threads (medians; never judged).
    #[command(allow_negative_numbers = true)]
    Bench(bench::BenchArgs),
    /// Write an FMI 2.0 co-simulation FMU of a scenario's closed loop (needs the shared
    /// library: `cargo build --release -p nswrist-fmu`).
    Fmu(fmu::FmuArgs),
}

/// An error the binary reports, with the exit code it maps to.
#[derive(Debug)]
enum Failure {
    /// Bad input: exit code 2; or, when its cause is a failed write
    /// ([`OutputError::Io`]), a run that could not complete: exit code 1.
    Input(anyhow::Error),
    /// A check the command ran failed: exit code 1.
    Check(String),
}

impl<E: Into<anyhow::Error>> From<E> for Failure {
    fn from(e: E) -> Self {
        Self::Input(e.into())
    }
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Ik(a) => ik::run(&a),
        Command::Fk(a) => fk::run(&a),
        Command::Simulate(a) => simulate::run(&a),
        Command::Calibrate(a) => calibrate::run(&a),
        Command::Plan(a) => plan::run(&a),
        Command::Scenarios(a) => simulate::scenarios(&a),
        Command::Validate(a) => validate::run(&a),
        Command::Workspace(a) => workspace::run(&a),
        Command::Design(a) => design::run(&a),
        Command::Bench(a) => bench::run(&a),
        Command::Fmu(a) => fmu::run(&a),
    }
}

/// 1 when `e` is a failure of the run itself (a write the file system refused), 2 when it
/// is bad input.
fn exit_code(e: &anyhow::Error) -> u8 {
    let io = e.chain().any(|c| {
        matches!(
            c.downcast_ref::<OutputError>(),
            Some(OutputError::Io { .. })
        )
    });
    if io { 1 } else { 2 }
}

/// Whether `e` is a write to a closed stdout (the reader of a pipe left).
fn stdout_closed(e: &anyhow::Error) -> bool {
    let io = e.downcast_ref::<std::io::Error>();
    io.is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
}

/// On SIGINT or SIGTERM: remove the temporary files in progress and the folders made for
/// them, say which outputs were not written, and exit with 130 or 143.
fn install_signal_handlers() -> std::io::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
    std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                // Held until the exit: no output can be renamed into place after this.
                let abandoned = nswrist_report::output::abandon_in_progress();
                let name = if signal == SIGINT {
                    "SIGINT"
                } else {
                    "SIGTERM"
                };
                let lost: Vec<String> = abandoned
                    .not_written()
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect();
                if lost.is_empty() {
                    eprintln!("nswrist: interrupted by {name}");
                } else {
                    eprintln!(
                        "nswrist: interrupted by {name}: not written: {}",
                        lost.join(", ")
                    );
                }
                std::process::exit(128 + signal);
            }
        })?;
    Ok(())
}

/// A warning line for each stale temporary file an output set removed.
fn warn_stale(removed: &[std::path::PathBuf]) {
    for path in removed {
        eprintln!(
            "nswrist: warning: removed {}, a temporary file left by an earlier run that was killed",
            path.display()
        );
    }
}

/// clap's message on one line: the error and its list of what is missing or allowed,
/// without the usage block and the help hint.
fn usage_line(e: &clap::Error) -> String {
    let text = e.to_string();
    let mut parts: Vec<&str> = Vec::new();
    for line in text.lines() {
        let line = line.trim();
        if line.is_empty() || line.starts_with("For more information") {
            continue;
        }
        if line.starts_with("Usage:") {
            break;
        }
        parts.push(line.trim_start_matches("error: "));
    }
    parts.join(" ")
}

/// The argument that is not UTF-8, named by its position and the flag before it, for
/// clap's "invalid UTF-8 was detected in one or more arguments".
fn non_utf8_argument(args: &[std::ffi::OsString]) -> Option<String> {
    let k = args.iter().position(|a| a.to_str().is_none())?;
    let shown = args[k].to_string_lossy();
    let shown = args::short(&shown);
    Some(match args[..k].last().and_then(|a| a.to_str()) {
        Some(flag) if flag.starts_with('-') && k > 1 => {
            format!("the value of {flag} is not valid UTF-8: `{shown}` (argument {k})")
        }
        _ => format!("argument {k} is not valid UTF-8: `{shown}`"),
    })
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // Help and version go to stdout with exit code 0.
        Err(e) if !e.use_stderr() => e.exit(),
        Err(e) => {
            let args: Vec<std::ffi::OsString> = std::env::args_os().collect();
            let line = match e.kind() {
                clap::error::ErrorKind::InvalidUtf8 => {
                    non_utf8_argument(&args).unwrap_or_else(|| usage_line(&e))
                }
                _ => usage_line(&e),
            };
            eprintln!("nswrist: error: {line} (see `nswrist --help`)");
            return ExitCode::from(2);
        }
    };
    if let Err(e) = install_signal_handlers() {
        eprintln!("nswrist: warning: cannot install signal handlers: {e}");
    }
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(e)) if stdout_closed(&e) => ExitCode::from(141),
        Err(Failure::Input(e)) => {
            eprintln!("nswrist: error: {}", nswrist_sim::one_line(e.as_ref()));
            ExitCode::from(exit_code(&e))
        }
        Err(Failure::Check(what)) => {
            eprintln!("nswrist: {what}");
            ExitCode::from(1)
        }
    }
}

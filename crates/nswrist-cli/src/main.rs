//! The `nswrist` binary: a thin shell over the nswrist library crates.
//!
//! It parses flags and files, calls the libraries, prints results and writes files.
//! It holds no algorithm. Library errors come up typed; this binary alone turns them
//! into one line on stderr and an exit code:
//! - 0: success;
//! - 1: a check the command ran failed;
//! - 2: bad input (flags, files, values), with a message naming what is wrong.

mod args;
mod bench;
mod calibrate;
mod fk;
mod ik;
mod output;
mod plan;
mod plot;
mod plot_validate;
mod simulate;
mod validate;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Model, control and simulate the nS-2SPU underactuated parallel wrist.
#[derive(Debug, Parser)]
#[command(name = "nswrist", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Inverse kinematics: limb lengths, Jacobian N (eq. 11) and its conditioning at a pose.
    Ik(ik::IkArgs),
    /// Sensorless forward kinematics: integrate a limb-length record into orientations.
    Fk(fk::FkArgs),
    /// Run a closed-loop scenario (the paper's sliding-mode run by default) and write its
    /// trace, summary, resolved scenario and figures.
    Simulate(simulate::SimulateArgs),
    /// Plan a feasible rest-to-rest motion between two orientations in a given time and
    /// write plan.csv (with the limb rates that replay it) and plan.svg.
    Plan(plan::PlanArgs),
    /// List the built-in scenarios.
    Scenarios,
    /// Kinematic calibration: fit the joints and encoder offsets to measured poses and
    /// readings, report how well each parameter is identified, write the geometry.
    Calibrate(calibrate::CalibrateArgs),
    /// Monte Carlo validation of every claim, with a report (see `cargo xtask validate`).
    Validate(validate::ValidateArgs),
    /// Wall-clock timings: scenario runs, a robot sample, FK and controller steps, Monte
    /// Carlo trials/s on 1 and 2 threads (medians; never judged).
    Bench(bench::BenchArgs),
}

/// An error the binary reports, with the exit code it maps to.
#[derive(Debug)]
enum Failure {
    /// Bad input: exit code 2.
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
        Command::Scenarios => {
            simulate::list();
            Ok(())
        }
        Command::Validate(a) => validate::run(&a),
        Command::Bench(a) => bench::run(&a),
    }
}

/// The cause chain of `e` on one line, each cause once: a layer's message may already
/// quote the error it wraps.
fn one_line(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if line.contains(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line.replace('\n', " ")
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // Help and version go to stdout with exit code 0.
        Err(e) if !e.use_stderr() => e.exit(),
        Err(e) => {
            // Usage errors: clap's first line names the flag and the problem.
            let text = e.to_string();
            let first = text.lines().next().unwrap_or("error: invalid arguments");
            eprintln!("nswrist: {first} (see `nswrist --help`)");
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(e)) => {
            eprintln!("nswrist: error: {}", one_line(&e));
            ExitCode::from(2)
        }
        Err(Failure::Check(what)) => {
            eprintln!("nswrist: {what}");
            ExitCode::from(1)
        }
    }
}

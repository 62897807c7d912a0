//! `nswrist fmu`: an FMI 2.0 co-simulation FMU of a scenario's closed loop.
//!
//! The archive is written by `nswrist_fmu::archive`: `modelDescription.xml`, the shared
//! library of `nswrist-fmu` as `binaries/linux64/nswrist_fmu.so`, and the scenario text as
//! `resources/scenario.toml`. The library is not inside this binary: it is looked for
//! next to the executable (`target/<profile>/libnswrist_fmu.so`, where
//! `cargo build --release -p nswrist-fmu` puts it) unless `--library` names it.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use nswrist_fmu::MODEL_IDENTIFIER;
use nswrist_sim::BUILTIN;

use crate::Failure;
use nswrist_report::output;

/// Flags of `nswrist fmu`.
#[derive(Debug, clap::Args)]
pub struct FmuArgs {
    /// A built-in scenario name (see `nswrist scenarios`) or a scenario file.
    #[arg(long, default_value = "robot-smc")]
    pub scenario: String,
    /// The FMU file to write.
    #[arg(long, default_value = "wrist.fmu")]
    pub out: PathBuf,
    /// The shared library of nswrist-fmu (default: libnswrist_fmu.so next to this
    /// executable).
    #[arg(long, value_name = "PATH")]
    pub library: Option<PathBuf>,
}

/// The scenario text of a built-in name or a file.
fn scenario_text(spec: &str) -> anyhow::Result<String> {
    let path = Path::new(spec);
    if path.is_file() {
        return std::fs::read_to_string(path)
            .with_context(|| format!("cannot read scenario file {}", path.display()));
    }
    if let Some((_, _, text)) = BUILTIN.iter().find(|(n, _, _)| *n == spec) {
        return Ok((*text).to_string());
    }
    // The same message as `simulate` for an unknown name or a missing file.
    crate::simulate::load(spec, &[])?;
    bail!("scenario {spec} not found")
}

fn library_path(a: &FmuArgs) -> anyhow::Result<PathBuf> {
    let path = match &a.library {
        Some(p) => p.clone(),
        None => std::env::current_exe()
            .context("cannot find this executable's folder")?
            .with_file_name(format!("lib{MODEL_IDENTIFIER}.so")),
    };
    if !path.is_file() {
        bail!(
            "the FMU needs the shared library {}, which does not exist: build it with \
             `cargo build --release -p nswrist-fmu` (it lands next to target/release/nswrist), \
             or give --library PATH",
            path.display()
        );
    }
    Ok(path)
}

/// Run `nswrist fmu`.
pub fn run(a: &FmuArgs) -> Result<(), Failure> {
    let text = scenario_text(&a.scenario)?;
    let scenario = crate::simulate::load(&a.scenario, &[])?;
    // Refuse here what the FMU would refuse at initialization.
    scenario.validate()?;
    let library = library_path(a)?;
    let so = std::fs::read(&library)
        .with_context(|| format!("cannot read the library {}", library.display()))?;
    output::check_file_target(&a.out)?;
    let bytes = nswrist_fmu::archive(&text, &so)?;
    output::write_atomic(&a.out, &bytes)?;
    println!(
        "wrote {} (FMI 2.0 co-simulation of scenario {}, {} samples of {} s; library {})",
        a.out.display(),
        scenario.name,
        (scenario.duration / scenario.sample_time).round(),
        scenario.sample_time,
        library.display()
    );
    Ok(())
}

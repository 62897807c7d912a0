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
use nswrist_sim::Builtin;
use nswrist_sim::input::{InputError, InputKind, read_bytes, read_text};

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

/// The scenario text of a built-in name or a file (a file wins, as in `simulate`).
fn scenario_text(spec: &str) -> anyhow::Result<String> {
    let path = Path::new(spec);
    if path.symlink_metadata().is_ok() {
        return Ok(read_text(path, InputKind::Scenario)?);
    }
    if let Some(builtin) = Builtin::find(spec) {
        return Ok(builtin.toml.to_string());
    }
    // The same message as `simulate` for an unknown name or a missing file.
    crate::simulate::load(spec, &[])?;
    bail!("scenario {spec} not found")
}

/// The path of the library to pack: `--library`, or the one next to this executable.
fn library_path(a: &FmuArgs) -> anyhow::Result<PathBuf> {
    match &a.library {
        Some(p) => Ok(p.clone()),
        None => Ok(std::env::current_exe()
            .context("cannot find this executable's folder")?
            .with_file_name(format!("lib{MODEL_IDENTIFIER}.so"))),
    }
}

/// The library's bytes, refused unless it is an ELF shared object of this platform that
/// exports every call of `nswrist_fmu::library::REQUIRED_SYMBOLS`.
fn library_bytes(path: &Path) -> anyhow::Result<Vec<u8>> {
    let bytes = match read_bytes(path, InputKind::Library) {
        Err(InputError::Missing { .. }) => bail!(
            "the FMU needs the shared library {}, which does not exist: build it with \
             `cargo build --release -p nswrist-fmu` (it lands next to target/release/nswrist), \
             or give --library PATH",
            path.display()
        ),
        other => other.context("--library")?,
    };
    nswrist_fmu::library::check_library(&bytes)
        .map_err(|e| anyhow::anyhow!("--library {}: {e}", path.display()))?;
    Ok(bytes)
}

/// Run `nswrist fmu`.
pub fn run(a: &FmuArgs) -> Result<(), Failure> {
    let text = scenario_text(&a.scenario)?;
    let (scenario, source) = crate::simulate::load_located(&a.scenario, &[])?;
    // Refuse here what the FMU would refuse at initialization, at its file line.
    scenario.validate().map_err(|e| source.locate(e))?;
    let library = library_path(a)?;
    let so = library_bytes(&library)?;
    output::check_file_target(&a.out)?;
    let bytes = nswrist_fmu::archive(&text, &so)?;
    output::write_atomic(&a.out, &bytes)?;
    out!(
        "wrote {} (FMI 2.0 co-simulation of scenario {}, {} samples of {} s; library {})",
        a.out.display(),
        scenario.name,
        (scenario.duration / scenario.sample_time).round(),
        scenario.sample_time,
        library.display()
    );
    Ok(())
}

//! The check of the shared library an FMU packs: an ELF shared object of this machine
//! that exports every call an FMI 2.0 co-simulation importer makes.
//!
//! ```
//! use nswrist_fmu::{FmuError, library::check_library};
//! let e = check_library(b"name = \"not a library\"\n").unwrap_err();
//! assert!(matches!(e, FmuError::NotALibrary(_)));
//! assert!(e.to_string().starts_with("not an ELF shared object"));
//! ```

use object::{Architecture, BinaryFormat, Object, ObjectKind, ObjectSymbol};

use crate::FmuError;

/// The architecture an FMU's `binaries/linux64` library must have.
const ARCHITECTURE: Architecture = Architecture::X86_64;

/// The symbols an FMU's library must export: the FMI 2.0 co-simulation calls an importer
/// makes to run the cycle.
pub const REQUIRED_SYMBOLS: [&str; 11] = [
    "fmi2GetVersion",
    "fmi2GetTypesPlatform",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2DoStep",
    "fmi2GetReal",
    "fmi2SetReal",
    "fmi2Terminate",
];

/// The names of the functions and objects `bytes` exports, when `bytes` is an ELF shared
/// object for x86-64.
///
/// # Errors
/// [`FmuError::NotALibrary`], saying what the bytes are instead.
pub fn exported_functions(bytes: &[u8]) -> Result<Vec<String>, FmuError> {
    let not = FmuError::NotALibrary;
    let file =
        object::File::parse(bytes).map_err(|e| not(format!("not an ELF shared object ({e})")))?;
    if file.format() != BinaryFormat::Elf {
        return Err(not(format!(
            "not an ELF shared object (a {:?} object file)",
            file.format()
        )));
    }
    if file.kind() != ObjectKind::Dynamic {
        return Err(not(format!(
            "an ELF file but not a shared object (kind {:?})",
            file.kind()
        )));
    }
    if file.architecture() != ARCHITECTURE {
        return Err(not(format!(
            "a shared object for {:?}, not for {ARCHITECTURE:?}",
            file.architecture()
        )));
    }
    Ok(file
        .dynamic_symbols()
        .filter(|s| s.is_definition() && s.is_global())
        .filter_map(|s| s.name().ok().map(str::to_string))
        .collect())
}

/// Refuse `bytes` unless it is a shared object of this platform that exports every one
/// of [`REQUIRED_SYMBOLS`].
///
/// # Errors
/// [`FmuError::NotALibrary`]; [`FmuError::MissingExports`] naming the calls it lacks.
pub fn check_library(bytes: &[u8]) -> Result<(), FmuError> {
    let exported = exported_functions(bytes)?;
    let missing: Vec<&'static str> = REQUIRED_SYMBOLS
        .iter()
        .copied()
        .filter(|s| !exported.iter().any(|e| e == s))
        .collect();
    if missing.is_empty() {
        Ok(())
    } else {
        Err(FmuError::MissingExports(missing))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_and_truncated_files_are_not_shared_objects() {
        for bytes in [&b"name = \"x\"\n"[..], b"\x7fELF", b"", &[0u8; 64][..]] {
            let e = exported_functions(bytes).unwrap_err().to_string();
            assert!(e.starts_with("not an ELF shared object"), "{e}");
        }
    }

    #[test]
    fn an_executable_is_not_a_shared_object_and_a_library_lists_its_exports() {
        // This test binary is an ELF executable (a PIE is ET_DYN too, so it may pass the
        // kind check: then it must not export the FMU's functions).
        let exe = std::fs::read(std::env::current_exe().unwrap()).unwrap();
        match exported_functions(&exe) {
            Err(e) => assert!(e.to_string().contains("not a shared object"), "{e}"),
            Ok(names) => assert!(!names.iter().any(|n| n == "fmi2DoStep")),
        }
        assert!(check_library(&exe).is_err());
    }
}

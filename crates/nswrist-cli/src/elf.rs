//! The check of `nswrist fmu --library`: the file is an ELF shared object of this machine
//! and what it exports.

use object::{Architecture, BinaryFormat, Object, ObjectKind, ObjectSymbol};

/// The architecture an FMU's `binaries/linux64` library must have.
const ARCHITECTURE: Architecture = Architecture::X86_64;

/// The names of the functions and objects `bytes` exports, when `bytes` is an ELF shared
/// object for x86-64; otherwise why not, in words.
pub fn exported_functions(bytes: &[u8]) -> Result<Vec<String>, String> {
    let file = object::File::parse(bytes).map_err(|e| format!("not an ELF shared object ({e})"))?;
    if file.format() != BinaryFormat::Elf {
        return Err(format!(
            "not an ELF shared object (a {:?} object file)",
            file.format()
        ));
    }
    if file.kind() != ObjectKind::Dynamic {
        return Err(format!(
            "an ELF file but not a shared object (kind {:?})",
            file.kind()
        ));
    }
    if file.architecture() != ARCHITECTURE {
        return Err(format!(
            "a shared object for {:?}, not for {ARCHITECTURE:?}",
            file.architecture()
        ));
    }
    Ok(file
        .dynamic_symbols()
        .filter(|s| s.is_definition() && s.is_global())
        .filter_map(|s| s.name().ok().map(str::to_string))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_and_truncated_files_are_not_shared_objects() {
        for bytes in [&b"name = \"x\"\n"[..], b"\x7fELF", b"", &[0u8; 64][..]] {
            let e = exported_functions(bytes).unwrap_err();
            assert!(e.starts_with("not an ELF shared object"), "{e}");
        }
    }

    #[test]
    fn an_executable_is_not_a_shared_object_and_a_library_lists_its_exports() {
        // This test binary is an ELF executable (a PIE is ET_DYN too, so it may pass the
        // kind check: then it must not export the FMU's functions).
        let exe = std::fs::read(std::env::current_exe().unwrap()).unwrap();
        match exported_functions(&exe) {
            Err(e) => assert!(e.contains("not a shared object"), "{e}"),
            Ok(names) => assert!(!names.iter().any(|n| n == "fmi2DoStep")),
        }
    }
}

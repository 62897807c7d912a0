//! `include/nswrist.h` is the header cbindgen generates from this crate now.
//! With `NSWRIST_BLESS_HEADER=1` the test rewrites the file instead of failing.
#![allow(clippy::unwrap_used)]

use std::path::Path;

#[test]
fn the_committed_header_is_current() {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).unwrap();
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(crate_dir)
        .with_config(config)
        .generate()
        .expect("cbindgen parses the crate")
        .write(&mut generated);
    let generated = String::from_utf8(generated).unwrap();
    let path = crate_dir.join("../../include/nswrist.h");
    if std::env::var_os("NSWRIST_BLESS_HEADER").is_some() {
        std::fs::write(&path, &generated).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/nswrist.h is stale: run `NSWRIST_BLESS_HEADER=1 cargo test -p nswrist-ffi --test header` and commit it"
    );
    // The header declares the whole API.
    for f in [
        "nswrist_cycle_new",
        "nswrist_cycle_step",
        "nswrist_cycle_free",
        "nswrist_error_message",
        "nswrist_config_default",
    ] {
        assert!(generated.contains(f), "{f}");
    }
    assert!(!generated.contains("fmi2DoStep"));
}

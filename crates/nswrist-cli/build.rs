//! Empty: it exists so that Cargo counts the build-dependency in Cargo.toml, which aligns
//! the proc-macros' features with the Python package's build (the wheel then reuses the
//! CLI's release build instead of compiling its dependencies again).

fn main() {}

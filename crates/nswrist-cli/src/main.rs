//! The `nswrist` binary.
fn main() {}

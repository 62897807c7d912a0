//! `nswrist fmu`: refusals. (The FMU itself is tested by FMPy in `.ci/suites.d/ffi.sh`.)
#![allow(clippy::unwrap_used)]

mod common;

use common::{assert_bad_input, nswrist, scratch};

#[test]
fn a_missing_library_names_the_build_command() {
    let dir = scratch("fmu-missing-library");
    let out = dir.join("wrist.fmu");
    let lib = dir.join("no-such-lib.so");
    let run = nswrist(&[
        "fmu",
        "--scenario",
        "robot-smc",
        "--out",
        out.to_str().unwrap(),
        "--library",
        lib.to_str().unwrap(),
    ]);
    assert_bad_input(&run, "cargo build --release -p nswrist-fmu");
    assert!(!out.exists());
}

#[test]
fn an_unknown_scenario_or_an_unrunnable_one_is_refused() {
    let dir = scratch("fmu-bad-scenario");
    let out = dir.join("wrist.fmu");
    let o = out.to_str().unwrap();
    assert_bad_input(
        &nswrist(&["fmu", "--scenario", "no-such", "--out", o]),
        "no-such",
    );
    let bad = dir.join("bad.toml");
    let text =
        include_str!("../../nswrist-sim/scenarios/robot-smc.toml").replace("k3 = 1.0", "k3 = -1.0");
    std::fs::write(&bad, text).unwrap();
    assert_bad_input(
        &nswrist(&["fmu", "--scenario", bad.to_str().unwrap(), "--out", o]),
        "k3",
    );
    assert!(!out.exists());
}

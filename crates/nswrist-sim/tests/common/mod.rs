//! Helpers shared by the integration tests.

use nswrist_sim::{BUILTIN, Scenario, SimError};

/// Built-in scenario `name` with `--set`-style `overrides`.
pub fn builtin_with(name: &str, overrides: &[(&str, &str)]) -> Result<Scenario, SimError> {
    let text = BUILTIN
        .iter()
        .find(|b| b.name == name)
        .unwrap_or_else(|| panic!("no built-in scenario {name}"))
        .toml;
    let overrides: Vec<(String, String)> = overrides
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    Scenario::from_toml_str(text, name, &overrides)
}

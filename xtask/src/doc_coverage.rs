//! `cargo xtask doc-coverage`: the public items of each library crate that carry a doc
//! example which runs as a doctest.
//!
//! The items are read from rustdoc's JSON output (a nightly toolchain's
//! `--output-format json`), walked from the crate root through public modules and
//! re-exports, so an item counts exactly when a user can name it. Counted: functions,
//! types (structs, enums, unions, aliases), traits, macros, and the public methods of
//! inherent impls. Not counted: constants, statics, fields, variants, trait impls and
//! modules. An example is a fenced block whose info string is empty, `rust` or
//! `should_panic` (not `text`, `ignore`, `no_run` or `compile_fail`).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use serde_json::Value;

/// The floor of each library crate's covered items: coverage may only rise. Raise a floor
/// with the examples that lift it; issue 24 aims geometry, kinematics, model and control
/// at every item.
const FLOORS: [(&str, usize); 12] = [
    ("nswrist-geometry", 39),
    ("nswrist-kinematics", 39),
    ("nswrist-model", 81),
    ("nswrist-control", 123),
    ("nswrist-plan", 60),
    ("nswrist-sim", 128),
    ("nswrist-calib", 28),
    ("nswrist-validate", 9),
    ("nswrist-design", 8),
    ("nswrist-report", 1),
    ("nswrist-ffi", 0),
    ("nswrist-fmu", 0),
];

/// One crate's count.
struct Coverage {
    items: usize,
    missing: Vec<String>,
}

/// Whether a doc comment holds a fenced block that rustdoc runs.
fn has_runnable_example(docs: &str) -> bool {
    let mut open = false;
    for line in docs.lines() {
        let Some(info) = line.trim_start().strip_prefix("```") else {
            continue;
        };
        if open {
            open = false;
            continue;
        }
        open = true;
        let runs = info
            .split(',')
            .map(str::trim)
            .filter(|t| !t.is_empty())
            .all(|t| t == "rust" || t == "should_panic" || t.starts_with("edition"));
        if runs {
            return true;
        }
    }
    false
}

/// The public items reachable from the crate root of one rustdoc JSON document.
fn coverage(doc: &Value) -> Result<Coverage, String> {
    let index = doc["index"]
        .as_object()
        .ok_or("rustdoc JSON has no index")?;
    let item = |id: &Value| -> Option<&Value> {
        let key = match id {
            Value::Number(n) => n.to_string(),
            Value::String(s) => s.clone(),
            _ => return None,
        };
        index
            .get(&key)
            .filter(|i| i["crate_id"].as_u64() == Some(0))
    };
    let public = |i: &Value| i["visibility"].as_str() == Some("public");
    let mut seen = BTreeSet::new();
    let mut cov = Coverage {
        items: 0,
        missing: Vec::new(),
    };
    let record = |name: String, docs: &Value, cov: &mut Coverage| {
        cov.items += 1;
        if !docs.as_str().is_some_and(has_runnable_example) {
            cov.missing.push(name);
        }
    };
    let mut stack = vec![doc["root"].clone()];
    while let Some(id) = stack.pop() {
        let Some(it) = item(&id) else { continue };
        if !seen.insert(id.to_string()) {
            continue;
        }
        let name = it["name"].as_str().unwrap_or("?").to_string();
        let Some((kind, inner)) = it["inner"].as_object().and_then(|o| o.iter().next()) else {
            continue;
        };
        match kind.as_str() {
            "module" if public(it) => {
                stack.extend(inner["items"].as_array().into_iter().flatten().cloned());
            }
            "use" if public(it) => {
                let target = &inner["id"];
                if inner["is_glob"].as_bool() == Some(true) {
                    if let Some(m) = item(target) {
                        let children = &m["inner"]["module"]["items"];
                        stack.extend(children.as_array().into_iter().flatten().cloned());
                    }
                } else {
                    stack.push(target.clone());
                }
            }
            "function" | "trait" | "type_alias" | "macro" if public(it) => {
                record(name, &it["docs"], &mut cov);
            }
            "struct" | "enum" | "union" if public(it) => {
                record(name.clone(), &it["docs"], &mut cov);
                for imp in inner["impls"].as_array().into_iter().flatten() {
                    let Some(imp) = item(imp) else { continue };
                    let body = &imp["inner"]["impl"];
                    if !body["trait"].is_null() || body["is_synthetic"].as_bool() == Some(true) {
                        continue;
                    }
                    for m in body["items"].as_array().into_iter().flatten() {
                        let Some(m) = item(m) else { continue };
                        if public(m) && m["inner"].get("function").is_some() {
                            let method = m["name"].as_str().unwrap_or("?");
                            record(format!("{name}::{method}"), &m["docs"], &mut cov);
                        }
                    }
                }
            }
            _ => {}
        }
    }
    cov.missing.sort();
    Ok(cov)
}

/// `cargo +nightly rustdoc --output-format json` for one crate; the JSON's path.
fn rustdoc_json(root: &Path, target: &Path, krate: &str) -> Result<PathBuf, String> {
    let status = Command::new("cargo")
        .args(["+nightly", "rustdoc", "--quiet", "--lib", "-p", krate])
        .arg("--target-dir")
        .arg(target)
        .args(["--", "-Z", "unstable-options", "--output-format", "json"])
        .current_dir(root)
        .status()
        .map_err(|e| format!("cannot run cargo +nightly rustdoc: {e}"))?;
    if !status.success() {
        return Err(format!(
            "cargo +nightly rustdoc -p {krate} failed (is a nightly toolchain installed?)"
        ));
    }
    Ok(target
        .join("doc")
        .join(format!("{}.json", krate.replace('-', "_"))))
}

/// Run the count; exit 1 if a crate is below its floor, 2 if rustdoc cannot run.
pub fn run(root: &Path, target: &Path, args: &[String]) -> ExitCode {
    let mut show_missing = false;
    let mut only = Vec::new();
    for a in args {
        match a.as_str() {
            "--missing" => show_missing = true,
            name if FLOORS.iter().any(|(c, _)| *c == name) => only.push(name.to_string()),
            other => {
                eprintln!("xtask doc-coverage: unknown argument {other:?}");
                return ExitCode::from(2);
            }
        }
    }
    let target = target.join("doc-coverage");
    let mut failed = false;
    println!(
        "{:<20} {:>6} {:>13} {:>7}",
        "crate", "items", "with example", "share"
    );
    for (krate, floor) in FLOORS {
        if !only.is_empty() && !only.iter().any(|o| o == krate) {
            continue;
        }
        let cov = rustdoc_json(root, &target, krate).and_then(|path| {
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
            let doc: Value = serde_json::from_str(&text)
                .map_err(|e| format!("{} is not rustdoc JSON: {e}", path.display()))?;
            coverage(&doc)
        });
        let cov = match cov {
            Ok(c) => c,
            Err(e) => {
                eprintln!("xtask doc-coverage: {e}");
                return ExitCode::from(2);
            }
        };
        let covered = cov.items - cov.missing.len();
        let verdict = if covered >= floor {
            ""
        } else {
            "  BELOW ITS FLOOR"
        };
        failed |= covered < floor;
        println!(
            "{krate:<20} {:>6} {covered:>13} {:>6.1}%{verdict}",
            cov.items,
            100.0 * covered as f64 / cov.items.max(1) as f64
        );
        if show_missing {
            for m in &cov.missing {
                println!("    no example: {m}");
            }
        }
    }
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_blocks_that_run_are_examples() {
        assert!(has_runnable_example("Text.\n```\nlet a = 1;\n```"));
        assert!(has_runnable_example("```rust\n```"));
        assert!(has_runnable_example("```should_panic\n```"));
        assert!(!has_runnable_example("```text\nx\n```"));
        assert!(!has_runnable_example("```ignore\n```\n```no_run\n```"));
        // The closing fence of a text block is not an opening one.
        assert!(!has_runnable_example("```text\n```\nprose"));
        assert!(has_runnable_example("```text\n```\n```\nrun();\n```"));
    }

    #[test]
    fn items_are_counted_from_the_root_through_public_modules_and_uses() {
        let doc = serde_json::json!({
            "root": 0,
            "index": {
                "0": {"crate_id": 0, "name": "k", "visibility": "public",
                      "inner": {"module": {"items": [1, 2, 3, 6]}}},
                "1": {"crate_id": 0, "name": "f", "visibility": "public", "docs": "```\n```",
                      "inner": {"function": {}}},
                "2": {"crate_id": 0, "name": "hidden", "visibility": "default",
                      "inner": {"module": {"items": [4]}}},
                "3": {"crate_id": 0, "name": "T", "visibility": "public", "docs": null,
                      "inner": {"use": {"id": 4, "is_glob": false}}},
                "4": {"crate_id": 0, "name": "T", "visibility": "public", "docs": "no example",
                      "inner": {"struct": {"impls": [5]}}},
                "5": {"crate_id": 0, "name": null, "visibility": "default",
                      "inner": {"impl": {"trait": null, "is_synthetic": false, "items": [7, 8]}}},
                "6": {"crate_id": 0, "name": "C", "visibility": "public",
                      "inner": {"constant": {}}},
                "7": {"crate_id": 0, "name": "new", "visibility": "public", "docs": "```\n```",
                      "inner": {"function": {}}},
                "8": {"crate_id": 0, "name": "private", "visibility": "default",
                      "inner": {"function": {}}}
            }
        });
        let cov = coverage(&doc).unwrap();
        assert_eq!(cov.items, 3);
        assert_eq!(cov.missing, vec!["T".to_string()]);
    }
}

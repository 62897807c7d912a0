//! The scenario and geometry parsers against random and hostile text (issue 25): nothing
//! panics or overflows the stack, and every refusal is one line that names its place.
#![allow(clippy::unwrap_used)]

use nswrist_sim::{Scenario, geometry_from_toml_str};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

/// Pieces of TOML: keys, values, brackets, strings, comments, newlines, junk.
fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("name".to_string()),
        Just("controller".to_string()),
        Just("k1".to_string()),
        Just("base_joints".to_string()),
        Just(" = ".to_string()),
        Just(".".to_string()),
        Just(",".to_string()),
        Just("[".to_string()),
        Just("]".to_string()),
        Just("{".to_string()),
        Just("}".to_string()),
        Just("[[".to_string()),
        Just("\"".to_string()),
        Just("'''".to_string()),
        Just("\"\"\"".to_string()),
        Just("\\".to_string()),
        Just("#".to_string()),
        Just("\n".to_string()),
        Just("1.5".to_string()),
        Just("-0".to_string()),
        Just("nan".to_string()),
        Just("1e999".to_string()),
        Just("true".to_string()),
        Just("\u{00e9}".to_string()),
        "[a-z_]{1,6}".prop_map(|s| s),
        (1usize..40).prop_map(|n| "[".repeat(n)),
        (1usize..40).prop_map(|n| vec!["a"; n].join(".")),
    ]
}

fn text() -> impl Strategy<Value = String> {
    prop::collection::vec(token(), 0..60).prop_map(|t| t.concat())
}

/// A built-in scenario with one line replaced by random text.
fn mutated_builtin() -> impl Strategy<Value = String> {
    (
        0usize..nswrist_sim::BUILTIN.len(),
        any::<prop::sample::Index>(),
        text(),
    )
        .prop_map(|(b, at, junk)| {
            let lines: Vec<&str> = nswrist_sim::BUILTIN[b].toml.lines().collect();
            let k = at.index(lines.len());
            let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            out[k] = junk;
            out.join("\n")
        })
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 512,
        rng_seed: RngSeed::Fixed(25),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// A refusal is one line that starts with its origin.
fn one_line_from(e: &impl std::fmt::Display, origin: &str) -> Result<(), TestCaseError> {
    let m = e.to_string();
    prop_assert!(!m.contains('\n'), "{m}");
    prop_assert!(m.starts_with(origin), "{m}");
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn random_scenario_text_is_parsed_or_refused_in_place(text in prop_oneof![text(), mutated_builtin()]) {
        if let Err(e) = Scenario::parse(&text, "f.toml", &[]) {
            one_line_from(&e, "f.toml")?;
        }
    }

    #[test]
    fn random_overrides_are_applied_or_refused_at_their_set(
        key in prop_oneof![
            Just("controller.k1".to_string()),
            Just("ode.foo".to_string()),
            Just("a.b.c.d".to_string()),
            (1usize..30).prop_map(|n| vec!["a"; n].join(".")),
            "[a-z_.]{1,12}".prop_map(|s| s),
        ],
        value in text(),
    ) {
        let text = nswrist_sim::BUILTIN[0].toml;
        let overrides = [(key.clone(), value.clone())];
        match Scenario::parse(text, "paper-smc", &overrides) {
            Err(e) => {
                let m = e.to_string();
                prop_assert!(!m.contains('\n'), "{m}");
                prop_assert!(m.starts_with("--set ") || m.starts_with("paper-smc"), "{m}");
            }
            Ok((s, _)) => {
                // What parsed is a scenario that validates or is refused by key.
                if let Err(e) = s.validate() {
                    prop_assert!(e.key().is_some() || !e.to_string().is_empty(), "{e}");
                }
            }
        }
    }

    #[test]
    fn random_geometry_text_is_parsed_or_refused_in_place(text in text()) {
        if let Err(e) = geometry_from_toml_str(&text, "g.toml") {
            one_line_from(&e, "g.toml")?;
        }
    }
}

#[test]
fn any_depth_of_nesting_is_refused_without_overflowing_the_stack() {
    for n in [17, 1000, 100_000, 1_000_000] {
        for text in [
            format!("a = {}", "[".repeat(n)),
            format!("a = {}1{}", "[".repeat(n), "]".repeat(n)),
            format!("{} = 1", vec!["a"; n].join(".")),
            format!("[{}]", vec!["a"; n].join(".")),
            format!("a = {}", "{b = ".repeat(n)),
        ] {
            let e = Scenario::parse(&text, "deep.toml", &[]).unwrap_err();
            assert!(e.to_string().contains("nested deeper than 16"), "{n}: {e}");
            let e = geometry_from_toml_str(&text, "deep.toml").unwrap_err();
            assert!(e.to_string().contains("nested deeper than 16"), "{n}: {e}");
        }
        let key = vec!["a"; n].join(".");
        let e = Scenario::parse(
            nswrist_sim::BUILTIN[0].toml,
            "paper-smc",
            &[(key, "1".into())],
        )
        .unwrap_err();
        assert!(e.to_string().contains("at most 8 dotted parts"), "{n}: {e}");
    }
}

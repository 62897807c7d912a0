//! Random mutations of every built-in scenario never panic: each gives a valid run or an
//! error that names the key at fault (or, for a TOML syntax error, the line).
#![allow(clippy::unwrap_used)]

use nswrist_sim::{BUILTIN, Scenario, SimError, Simulation};
use proptest::prelude::*;

/// One edit of one line of a scenario text.
#[derive(Clone, Debug)]
enum Edit {
    Delete,
    Value(&'static str),
    UnknownKey,
    Duplicate,
}

fn edits() -> impl Strategy<Value = Edit> {
    prop_oneof![
        Just(Edit::Delete),
        Just(Edit::UnknownKey),
        Just(Edit::Duplicate),
        prop::sample::select(vec![
            "nan",
            "inf",
            "-inf",
            "1e308",
            "-1e308",
            "-1",
            "0",
            "-0.5",
            "1e-300",
            "\"text\"",
            "true",
            "[1, 2]",
            "[]",
            "{ a = 1 }",
            "99999999999999999999",
            "\"auto\"",
            "\"robot\"",
            "\"sine\"",
            "\"tracking\"",
            "[0.6, 0.15]",
            "[nan, 0, 0]",
        ])
        .prop_map(Edit::Value),
    ]
}

fn mutate(text: &str, line: usize, edit: &Edit) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let i = line % lines.len();
    let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    let target = lines[i];
    match edit {
        Edit::Delete => {
            out.remove(i);
        }
        Edit::UnknownKey => out.insert(i + 1, "surprise_key = 1".into()),
        Edit::Duplicate => out.insert(i + 1, target.to_string()),
        Edit::Value(v) => {
            if let Some((k, _)) = target.split_once('=') {
                out[i] = format!("{k}= {v}");
            }
        }
    }
    out.join("\n") + "\n"
}

/// An error that says where: a key, or the line of a syntax error.
fn names_its_place(e: &SimError) -> bool {
    e.key().is_some() || matches!(e, SimError::Scenario { line: Some(_), .. })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn mutated_scenarios_run_or_name_the_key(
        which in 0..BUILTIN.len(),
        line in 0usize..200,
        edit in edits(),
        second in proptest::option::of((0usize..200, edits())),
    ) {
        let nswrist_sim::Builtin { name, toml: text, .. } = BUILTIN[which];
        let mut text = mutate(text, line, &edit);
        if let Some((line, edit)) = &second {
            text = mutate(&text, *line, edit);
        }
        match Scenario::parse(&text, name, &[]) {
            Err(e) => prop_assert!(names_its_place(&e), "{e}"),
            Ok((mut scenario, source)) => {
                // Keep each run short: the loop's behaviour is tested elsewhere.
                if scenario.duration.is_finite() && scenario.duration > 0.2 {
                    scenario.duration = 0.2;
                }
                match Simulation::new(&scenario, nswrist_sim::Record::Summary) {
                    Err(e) => {
                        let located = source.locate(e);
                        prop_assert!(names_its_place(&located), "{located}");
                        prop_assert!(located.to_string().starts_with(name)
                            || located.to_string().starts_with("--set"), "{located}");
                    }
                    Ok(sim) => {
                        let (summary, _) = sim.run();
                        prop_assert!(summary.samples >= 1);
                    }
                }
            }
        }
    }
}

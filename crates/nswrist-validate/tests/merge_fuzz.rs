//! The merge against hostile partial results (issue 25): any set of shards other than each
//! shard once is refused; any edit of a partial's text is refused or changes nothing; a
//! forgery with a recomputed digest never panics the merge or the report.
#![allow(clippy::unwrap_used)]

use std::sync::OnceLock;

use nswrist_validate::{Config, Partial, Shard, merge, report, run};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

/// Three shards of one small run, as the JSON text of their files.
fn shards() -> &'static [String; 3] {
    static SHARDS: OnceLock<[String; 3]> = OnceLock::new();
    SHARDS.get_or_init(|| {
        [0, 1, 2].map(|index| {
            let mut cfg = Config::with_mode(24, 3, true).unwrap();
            cfg.map_side = 4;
            cfg.timing = false;
            cfg.shard = Shard { index, count: 3 };
            serde_json::to_string(&run(&cfg, &|_, _, _| {}).unwrap()).unwrap()
        })
    })
}

fn parse(k: usize, text: &str) -> Result<(String, Partial), nswrist_validate::ValidateError> {
    let origin = format!("shard file {k}");
    Partial::from_json(&origin, text).map(|p| (origin, p))
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 64,
        rng_seed: RngSeed::Fixed(25),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn only_every_shard_once_merges(picks in prop::collection::vec(0usize..3, 0..6)) {
        let parts: Vec<(String, Partial)> = picks
            .iter()
            .enumerate()
            .map(|(k, &i)| parse(k, &shards()[i]).unwrap())
            .collect();
        let mut sorted = picks.clone();
        sorted.sort_unstable();
        let merged = merge(&parts);
        prop_assert_eq!(merged.is_ok(), sorted == [0, 1, 2], "{:?}: {:?}", picks, merged.err());
        if let Ok(m) = merged {
            prop_assert_eq!(m.shards, vec![0, 1, 2]);
        }
    }

    #[test]
    fn an_edited_partial_is_refused_or_unchanged(at in 0.0f64..1.0, digit in 0u8..10, which in 0usize..3) {
        let text = &shards()[which];
        let bytes = text.as_bytes();
        // Replace the first digit at or after a random position by another digit.
        let start = (at * bytes.len() as f64) as usize;
        let Some(k) = (start..bytes.len()).find(|&k| bytes[k].is_ascii_digit()) else {
            return Ok(());
        };
        let mut edited = bytes.to_vec();
        edited[k] = b'0' + digit;
        let edited = String::from_utf8(edited).unwrap();
        match parse(which, &edited) {
            Err(e) => prop_assert!(e.to_string().starts_with(&format!("shard file {which}: ")), "{e}"),
            // An edit that parses to the same values (a digit of a number's rounding) is
            // the same partial.
            Ok((_, p)) => prop_assert_eq!(p, parse(which, text).unwrap().1),
        }
    }

    #[test]
    fn a_forged_partial_never_panics(check in 0usize..11, value in prop_oneof![
        Just(serde_json::json!(u64::MAX)),
        Just(serde_json::json!(0)),
        Just(serde_json::json!(1e308)),
        Just(serde_json::json!(-1e308)),
        Just(serde_json::json!(null)),
        Just(serde_json::json!("170141183460469231731687303715884105727")),
        Just(serde_json::json!([])),
    ]) {
        // Every number of one check's accumulator replaced, in every shard, digests
        // recomputed: the merge and the report either refuse it or judge it.
        let forged: Vec<(String, Partial)> = (0..3)
            .map(|k| {
                let (origin, mut p) = parse(k, &shards()[k]).unwrap();
                if let Some(r) = p.results.get_mut(check) {
                    replace_numbers(&mut r.acc, &value);
                }
                p.digest = p.content_digest();
                (origin, p)
            })
            .collect();
        if let Ok(m) = merge(&forged) {
            let r = report(&m);
            let _ = r.to_markdown();
            let _ = nswrist_validate::plots(&m);
        }
    }
}

/// Every number inside `v` replaced by `with`.
fn replace_numbers(v: &mut serde_json::Value, with: &serde_json::Value) {
    match v {
        serde_json::Value::Number(_) => *v = with.clone(),
        serde_json::Value::Array(items) => items.iter_mut().for_each(|x| replace_numbers(x, with)),
        serde_json::Value::Object(map) => map.values_mut().for_each(|x| replace_numbers(x, with)),
        _ => {}
    }
}

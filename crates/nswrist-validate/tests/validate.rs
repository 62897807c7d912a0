//! The validation's own guarantees: thread-count and shard independence, and that a
//! broken controller fails it.
#![allow(clippy::unwrap_used)]

use nswrist_sim::{Scenario, Simulation};
use nswrist_validate::check::angles;
use nswrist_validate::checks::{self, regulation::failure_text};
use nswrist_validate::{Config, Fault, Partial, Section, Shard, merge, parse_shard, report, run};

fn small(seed: u64) -> Config {
    let mut cfg = Config::new(24, seed).unwrap();
    cfg.quick = true;
    cfg.map_side = 4;
    cfg.timing = false;
    cfg
}

fn on_threads(threads: usize, cfg: &Config) -> Partial {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| run(cfg, &|_, _, _| {}).unwrap())
}

/// The parts as a merge takes them, each named by its position.
fn named(parts: &[&Partial]) -> Vec<(String, Partial)> {
    parts
        .iter()
        .enumerate()
        .map(|(k, p)| (format!("part {k}"), (*p).clone()))
        .collect()
}

fn bytes(p: &Partial) -> String {
    serde_json::to_string(&report(p)).unwrap()
}

#[test]
fn one_and_two_threads_give_the_same_bytes() {
    let cfg = small(7);
    let one = on_threads(1, &cfg);
    let two = on_threads(2, &cfg);
    assert_eq!(
        serde_json::to_string(&one).unwrap(),
        serde_json::to_string(&two).unwrap()
    );
    assert_eq!(bytes(&one), bytes(&two));
    let r = report(&one);
    assert!(r.passed, "{}", r.to_markdown());
    // Another seed draws other trials.
    assert_ne!(bytes(&one), bytes(&on_threads(2, &small(8))));
}

#[test]
fn shards_merge_to_the_whole_run() {
    let whole = on_threads(2, &small(3));
    let parts: Vec<Partial> = (0..3)
        .map(|i| {
            let mut cfg = small(3);
            cfg.shard = Shard { index: i, count: 3 };
            on_threads(2, &cfg)
        })
        .collect();
    // Any order of the parts gives the same result.
    let merged = merge(&named(&[&parts[2], &parts[0], &parts[1]])).unwrap();
    assert_eq!(merged.shards, [0, 1, 2]);
    assert_eq!(merged.digest, merged.content_digest());
    let strip = |p: &Partial| {
        let mut p = p.clone();
        p.shards.clear();
        p.shard_count = 0;
        p.merged_from.clear();
        p.digest.clear();
        p
    };
    assert_eq!(strip(&merged), strip(&whole));
    assert_eq!(report(&merged).sections, report(&whole).sections);
    // Shard files in shard order, each with its digest.
    let from: Vec<(&str, u64)> = merged
        .merged_from
        .iter()
        .map(|m| (m.origin.as_str(), m.shards[0]))
        .collect();
    assert_eq!(from, [("part 1", 0), ("part 2", 1), ("part 0", 2)]);
    // An unsharded run merged alone is that run, with no provenance.
    let alone = merge(&named(&[&whole])).unwrap();
    assert!(alone.merged_from.is_empty());
    assert_eq!(alone, whole);
    assert!(merge(&named(&[&parts[0], &parts[0], &parts[1], &parts[2]])).is_err());
    assert!(merge(&named(&[&parts[0], &parts[1]])).is_err());
    assert!(
        parse_shard("3/3").is_err() && parse_shard("1/0").is_err() && parse_shard("x").is_err()
    );
}

#[test]
fn the_wrong_sign_of_z2_star_fails_smc_theorem_by_name() {
    let mut cfg = small(5);
    cfg.fault = Some(Fault::WrongZ2Sign);
    let r = report(&on_threads(2, &cfg));
    assert!(!r.passed);
    let failed: Vec<&str> = r
        .sections
        .iter()
        .filter(|s| !s.passed && s.judged)
        .map(|s| s.name)
        .collect();
    assert_eq!(failed, ["smc-theorem"]);
    let smc = r.sections.iter().find(|s| s.name == "smc-theorem").unwrap();
    assert!(smc.first_failure.is_some());
}

/// Trial `index` of the check from "trial I: why".
fn failing_index(section: &Section) -> u64 {
    let text = section.first_failure.as_deref().unwrap();
    let rest = text.strip_prefix("trial ").unwrap();
    rest[..rest.find(':').unwrap()].parse().unwrap()
}

/// The section's scenario, parsed and run again: it fails as the validation said, with
/// the same figures to the last printed digit.
fn assert_scenario_reproduces(section: &Section) {
    let toml = section
        .first_failure_scenario
        .as_deref()
        .unwrap_or_else(|| panic!("{} has no scenario: {section:?}", section.name));
    let index = failing_index(section);
    assert!(
        toml.starts_with(&format!("# {} trial {index}: ", section.name)),
        "{toml}"
    );
    let scenario = Scenario::from_toml_str(toml, "failing.toml", &[]).unwrap();
    assert_eq!(scenario.name, format!("{}-trial-{index}", section.name));
    // The run's failure, or the refusal of its start (the wrong z2* is refused by eq. 24).
    let why = match Simulation::new(&scenario, nswrist_sim::Record::Summary) {
        Ok(sim) => failure_text(&scenario, &sim.run().0),
        Err(e) => format!("start {} refused: {e}", angles(scenario.initial.euler)),
    };
    assert_eq!(
        section.first_failure.as_deref().unwrap(),
        format!("trial {index}: {why}"),
        "{toml}"
    );
}

/// One check's section, run alone (every trial of it).
fn judged(name: &str, cfg: &Config) -> Section {
    let (id, entry) = checks::find(name).unwrap();
    let acc = entry
        .run(cfg, id, entry.trials(cfg), &|_, _, _| {})
        .unwrap();
    entry.judge(&acc)
}

#[test]
fn a_failing_trial_carries_a_scenario_that_fails_again() {
    // The injected fault: the sign of z2* that violates eq. 24.
    let mut cfg = small(5);
    cfg.fault = Some(Fault::WrongZ2Sign);
    let smc = judged("smc-theorem", &cfg);
    assert!(!smc.passed);
    assert_scenario_reproduces(&smc);
    assert!(
        smc.first_failure_scenario
            .as_deref()
            .unwrap()
            .contains("kind = \"hierarchical-smc\""),
        "{smc:?}"
    );
    // A base scenario too short to converge in: the regulation checks that keep the base
    // duration fail on their first trial, each with its own scenario.
    let mut short = small(5);
    short.base.duration = 0.5;
    for name in ["smc-theorem", "discontinuous", "robot-loop"] {
        let s = judged(name, &short);
        assert!(!s.passed, "{name}");
        assert!(s.first_failure_inputs.is_none(), "{name}");
        assert_scenario_reproduces(&s);
    }
    let report = report(&on_threads(2, &short));
    let md = report.to_markdown();
    assert!(md.contains("The failing trial's scenario"), "{md}");
    let robot = report.sections.iter().find(|s| s.name == "robot-loop");
    let json = serde_json::to_value(robot.unwrap()).unwrap();
    assert!(json["first_failure_scenario"].is_string(), "{json}");
}

#[test]
fn a_passing_report_prints_no_reproduction() {
    let r = report(&on_threads(2, &small(7)));
    assert!(r.passed);
    let json = serde_json::to_string(&r).unwrap();
    assert!(!json.contains("first_failure_scenario"), "{json}");
    assert!(!json.contains("first_failure_inputs"), "{json}");
    assert!(!r.to_markdown().contains("The failing trial's"));
}

#[test]
fn merged_shards_keep_the_scenario_of_the_smallest_failing_index() {
    let mut cfg = small(9);
    cfg.fault = Some(Fault::WrongZ2Sign);
    let whole = on_threads(2, &cfg);
    let parts: Vec<Partial> = (0..2)
        .map(|i| {
            let mut c = cfg.clone();
            c.shard = Shard { index: i, count: 2 };
            // Through the JSON of a partial file, as `validate merge` reads it.
            let p = on_threads(2, &c);
            serde_json::from_str(&serde_json::to_string(&p).unwrap()).unwrap()
        })
        .collect();
    let smc = |p: &Partial| {
        report(p)
            .sections
            .into_iter()
            .find(|s| s.name == "smc-theorem")
            .unwrap()
    };
    let (a, b) = (smc(&parts[0]), smc(&parts[1]));
    // Both shards failed, at different trials; the merge keeps the smaller one.
    let (ia, ib) = (failing_index(&a), failing_index(&b));
    assert_ne!(ia, ib);
    let expected = if ia < ib { &a } else { &b };
    for merged in [
        merge(&named(&[&parts[0], &parts[1]])).unwrap(),
        merge(&named(&[&parts[1], &parts[0]])).unwrap(),
    ] {
        let m = smc(&merged);
        assert_eq!(m.first_failure, expected.first_failure);
        assert_eq!(m.first_failure_scenario, expected.first_failure_scenario);
        assert_eq!(m, smc(&whole));
    }
    assert_scenario_reproduces(&smc(&whole));
}

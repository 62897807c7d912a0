//! The validation's own guarantees: thread-count and shard independence, and that a
//! broken controller fails it.
#![allow(clippy::unwrap_used)]

use nswrist_validate::{Config, Fault, Partial, Shard, merge, report, run};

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
    let merged = merge(&[parts[2].clone(), parts[0].clone(), parts[1].clone()]).unwrap();
    assert_eq!(merged.shards, [0, 1, 2]);
    let strip = |p: &Partial| {
        let mut p = p.clone();
        p.shards.clear();
        p.shard_count = 0;
        p
    };
    assert_eq!(strip(&merged), strip(&whole));
    assert_eq!(report(&merged).sections, report(&whole).sections);
    assert!(merge(&[parts[0].clone(), parts[0].clone()]).is_err());
    assert!(
        Shard::parse("3/3").is_err() && Shard::parse("1/0").is_err() && Shard::parse("x").is_err()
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

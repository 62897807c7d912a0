//! `throughput`: trials per second of the paper scenario on one and two threads. A
//! wall-clock figure of a shared machine: reported, never judged (`nswrist bench`
//! measures it properly).

use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::json;

use nswrist_sim::{Scenario, Simulation};

use crate::check::Check;
use crate::trial::Stream;
use crate::{Config, Section, accumulator, pool};

/// The check: one trial when [`Config::timing`] is set, run by the shard owning index 0.
#[derive(Clone, Copy, Debug)]
pub struct Throughput;

/// One timing (wall clock: varies between runs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Runs of the paper scenario timed on each pool.
    pub trials: u64,
    /// Seconds on one thread (best of three in full mode).
    pub seconds_1: f64,
    /// Seconds on two threads (best of three in full mode).
    pub seconds_2: f64,
}

impl Timing {
    /// Trials per second on two threads.
    pub fn trials_per_second(&self) -> f64 {
        self.trials as f64 / self.seconds_2
    }
    /// The speed-up from one to two threads.
    pub fn speedup(&self) -> f64 {
        self.seconds_1 / self.seconds_2
    }
}

accumulator! {
    /// The timing.
    pub struct ThroughputAcc {
        /// Set by the one trial (`None` if the paper scenario or a pool was refused).
        pub timing: Option<Timing>,
    }
}

fn time(quick: bool) -> Option<Timing> {
    let scenario = Scenario::builtin("paper-smc").ok()?;
    // Validate once, so the timed loop measures runs, not parsing.
    Simulation::new(&scenario, nswrist_sim::Record::Summary).ok()?;
    let (trials, repetitions) = if quick { (16, 1) } else { (300, 3) };
    // The best of the timings per pool: other load only ever adds time.
    let time = |threads: usize| -> Option<f64> {
        let p = pool(threads).ok()?;
        let mut best = f64::INFINITY;
        for _ in 0..repetitions {
            let start = Instant::now();
            p.install(|| {
                (0..trials).into_par_iter().for_each(|_| {
                    if let Ok(sim) = Simulation::new(&scenario, nswrist_sim::Record::Summary) {
                        std::hint::black_box(sim.run());
                    }
                });
            });
            best = best.min(start.elapsed().as_secs_f64());
        }
        Some(best)
    };
    Some(Timing {
        trials,
        seconds_1: time(1)?,
        seconds_2: time(2)?,
    })
}

impl Check for Throughput {
    type Acc = ThroughputAcc;
    const NAME: &'static str = "throughput";

    fn trials(&self, cfg: &Config) -> u64 {
        u64::from(cfg.timing)
    }

    fn trial(&self, cfg: &Config, _index: u64, _d: &mut Stream) -> ThroughputAcc {
        ThroughputAcc {
            timing: time(cfg.quick),
        }
    }

    fn judge(&self, a: &ThroughputAcc) -> Section {
        let t = a.timing.as_ref();
        Section {
            name: Self::NAME,
            passed: t.is_some(),
            judged: false,
            trials: t.map_or(0, |t| t.trials),
            figures: json!({
                "trials_per_second_2_threads": t.map(Timing::trials_per_second),
                "trials_per_second_1_thread": t.map(|t| t.trials as f64 / t.seconds_1),
                "speedup_1_to_2_threads": t.map(Timing::speedup),
            }),
            thresholds: vec![
                "paper-smc (20 s, 1 ms, chain plant) on 1 and 2 threads; wall clock, reported and never judged (see `nswrist bench`)".into(),
            ],
            ..Section::default()
        }
    }
}

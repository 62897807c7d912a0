//! `determinism`: rerunning the first trials of other checks on one and on two threads
//! gives the same bytes.

use serde::{Deserialize, Serialize};
use serde_json::json;

use crate::check::Check;
use crate::trial::Stream;
use crate::{Config, Progress, Section, Shard, accumulator, pool};

/// The checks rerun, and how many of their first trials.
pub const RERUNS: [(&str, u64); 2] = [("smc-theorem", 48), ("robot-loop", 4)];

/// The check: one trial, run by the shard that owns index 0.
#[derive(Clone, Copy, Debug)]
pub struct Determinism;

/// The outcome of the reruns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rerun {
    /// Trials rerun.
    pub trials: u64,
    /// Whether 1 and 2 threads gave the same bytes (false if a rerun could not run).
    pub identical: bool,
}

accumulator! {
    /// The reruns' outcome.
    pub struct DeterminismAcc {
        /// Set by the one trial.
        pub rerun: Option<Rerun>,
    }
}

fn rerun(cfg: &Config) -> Rerun {
    let mut sub = cfg.clone();
    sub.shard = Shard::WHOLE;
    let silent: Progress<'_> = &|_, _, _| {};
    let mut trials = 0;
    let mut identical = true;
    for (name, first) in RERUNS {
        let Some((id, entry)) = crate::checks::find(name) else {
            identical = false;
            continue;
        };
        let n = first.min(entry.trials(&sub));
        trials += n;
        let on = |threads: usize| -> Option<String> {
            let v = pool(threads)
                .ok()?
                .install(|| entry.run(&sub, id, n, silent))
                .ok()?;
            Some(v.to_string())
        };
        let (one, two) = (on(1), on(2));
        identical &= one.is_some() && one == two;
    }
    Rerun { trials, identical }
}

impl Check for Determinism {
    type Acc = DeterminismAcc;
    const NAME: &'static str = "determinism";

    fn trials(&self, _cfg: &Config) -> u64 {
        1
    }

    fn trial(&self, cfg: &Config, _index: u64, _d: &mut Stream) -> DeterminismAcc {
        DeterminismAcc {
            rerun: Some(rerun(cfg)),
        }
    }

    fn judge(&self, a: &DeterminismAcc) -> Section {
        let det = a.rerun.as_ref();
        Section {
            name: Self::NAME,
            passed: det.is_some_and(|d| d.identical),
            judged: true,
            trials: det.map_or(0, |d| d.trials),
            figures: json!({ "identical_on_1_and_2_threads": det.map(|d| d.identical) }),
            thresholds: vec!["the same seed gives the same bytes on 1 and 2 threads".into()],
            ..Section::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Trials whose stream depends on the thread count give other bytes on 1 and 2
    /// threads: the check fails; seeded by (seed, check, index) alone they pass.
    #[test]
    fn a_thread_dependent_stream_fails_determinism() {
        let cfg = Config::new(1, 1).unwrap();
        crate::checks::fails_under(Determinism::NAME, &cfg, crate::Sabotage::ThreadDependentStream);
    }
}

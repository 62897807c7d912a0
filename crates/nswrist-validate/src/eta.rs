//! The time left of a validation run, weighing each check by its cost per trial.
//!
//! Checks run one after another and their trials cost from microseconds (`kinematics`) to
//! a fifth of a second (`planning`), so a count of trials says little about the time
//! left. [`Eta`] keeps, per check, its trial count and a probe of its cost per trial
//! ([`crate::probe_costs`], one thread, before the run), and learns from the run:
//! - a check that has started costs what its own trials took so far;
//! - a check not yet started costs its probe times the ratio of the time actually taken to
//!   the probed cost of the trials done so far (which folds in the thread count, the
//!   shard and the machine's load).
//!
//! Times are seconds since the start of the run, given by the caller, so the estimate is a
//! pure function of what it was told.
//!
//! ```
//! use nswrist_validate::eta::Eta;
//! // Two checks: 100 trials of 0.01 s, then 10 trials of 1 s (probed at half the cost).
//! let mut eta = Eta::new(vec![("fast".into(), 100, 0.005), ("slow".into(), 10, 0.5)]);
//! eta.update("fast", 0, 0.0);
//! eta.update("fast", 50, 0.5);
//! // 50 fast trials left at 0.01 s, 10 slow ones at 0.5 s × (0.5 s taken / 0.25 s probed).
//! assert!((eta.seconds_left(0.5).unwrap() - (0.5 + 10.0)).abs() < 1e-9);
//! ```

/// One check's progress.
#[derive(Clone, Debug)]
struct CheckProgress {
    name: String,
    trials: u64,
    probe: f64,
    done: u64,
    /// When its first progress report came, s.
    started: Option<f64>,
    /// When the next check started (it is finished), s.
    finished: Option<f64>,
}

/// The estimate of the time left; see the module docs.
#[derive(Clone, Debug)]
pub struct Eta {
    checks: Vec<CheckProgress>,
}

impl Eta {
    /// Checks in run order: (name, trials, probed seconds per trial).
    pub fn new(checks: Vec<(String, u64, f64)>) -> Self {
        Self {
            checks: checks
                .into_iter()
                .map(|(name, trials, probe)| CheckProgress {
                    name,
                    trials,
                    probe: if probe.is_finite() {
                        probe.max(0.0)
                    } else {
                        0.0
                    },
                    done: 0,
                    started: None,
                    finished: None,
                })
                .collect(),
        }
    }

    /// `check` has done `done` of its trials at time `now`; a check's first report marks
    /// its start and the end of every check before it.
    pub fn update(&mut self, check: &str, done: u64, now: f64) {
        let Some(k) = self.checks.iter().position(|c| c.name == check) else {
            return;
        };
        for c in &mut self.checks[..k] {
            if c.started.is_some() && c.finished.is_none() {
                c.finished = Some(now);
                c.done = c.trials;
            }
        }
        let c = &mut self.checks[k];
        c.started.get_or_insert(now);
        c.done = c.done.max(done).min(c.trials);
    }

    /// Seconds left at time `now`; `None` until some trial has been timed.
    pub fn seconds_left(&self, now: f64) -> Option<f64> {
        // The time taken and the probed cost of the trials done so far.
        let (mut taken, mut probed) = (0.0, 0.0);
        for c in &self.checks {
            if let Some(start) = c.started {
                if c.probe > 0.0 && c.done > 0 {
                    taken += c.finished.unwrap_or(now) - start;
                    probed += c.done as f64 * c.probe;
                }
            }
        }
        if probed <= 0.0 {
            return None;
        }
        let scale = taken / probed;
        let mut left = 0.0;
        for c in &self.checks {
            if c.finished.is_some() {
                continue;
            }
            let remaining = c.trials.saturating_sub(c.done) as f64;
            let per_trial = match c.started {
                Some(start) if c.done > 0 => (now - start) / c.done as f64,
                _ => c.probe * scale,
            };
            left += remaining * per_trial;
        }
        Some(left.max(0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_check_not_started_is_weighed_by_its_probe_and_a_running_one_by_itself() {
        let mut eta = Eta::new(vec![
            ("a".into(), 1000, 1e-4),
            ("b".into(), 10, 0.2),
            ("c".into(), 5, 0.0),
        ]);
        assert_eq!(eta.seconds_left(0.0), None);
        eta.update("a", 0, 0.0);
        eta.update("a", 1000, 0.2);
        // a took 0.2 s for a probed 0.1 s: b is expected at 0.4 s a trial.
        let left = eta.seconds_left(0.2).unwrap();
        assert!((left - 4.0).abs() < 1e-12, "{left}");
        // b starts at 0.25 s (a ends there) and its first 2 trials take 1 s in all.
        eta.update("b", 0, 0.25);
        eta.update("b", 2, 1.25);
        let left = eta.seconds_left(1.25).unwrap();
        assert!((left - 8.0 * 0.5).abs() < 1e-12, "{left}");
        // A check of unknown cost (probe 0) adds nothing until it runs.
        eta.update("c", 0, 5.0);
        assert_eq!(eta.seconds_left(5.0), Some(0.0));
    }

    #[test]
    fn out_of_order_and_unknown_reports_are_harmless() {
        let mut eta = Eta::new(vec![("a".into(), 10, 0.1)]);
        eta.update("a", 0, 0.0);
        eta.update("a", 6, 1.0);
        eta.update("a", 4, 1.1);
        eta.update("zzz", 3, 1.2);
        let left = eta.seconds_left(1.2).unwrap();
        assert!((left - 4.0 * 1.2 / 6.0).abs() < 1e-12, "{left}");
    }
}

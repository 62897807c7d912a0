//! The limb drives between the rate command and the limb: a transport delay of whole
//! samples, a rate limiter and a first-order lag (the blocks of Simulink's "Transport
//! Delay", "Rate Limiter" and "Transfer Fcn 1/(τs + 1)"), with the lag integrated exactly
//! over a sample. The simulator's robot plant moves its limbs through one
//! ([`LimbDrive`]), and the predictive estimator predicts with a model of it.

#[cfg(not(feature = "std"))]
use num_traits::Float as _;

use nalgebra::Vector2;

use crate::ControlError;

/// The most samples of delay a [`LimbDrive`] (and the predictive estimator's buffers) hold.
pub const MAX_DELAY: usize = 32;

/// The parameters of a [`LimbDrive`]: all zero is the ideal drive (the commanded rate is
/// the limb rate, at once).
///
/// ```
/// use nswrist_control::DriveParams;
/// assert!(DriveParams::default().is_ideal());
/// assert!(!DriveParams { lag: 0.01, ..DriveParams::default() }.is_ideal());
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriveParams {
    /// The time constant τ of the first-order lag from the (delayed, rate-limited)
    /// command to the limb rate, s; 0 for none. Finite and ≥ 0.
    pub lag: f64,
    /// Whole samples between a command and its effect, 0 ..= [`MAX_DELAY`].
    pub delay: usize,
    /// The largest change of the commanded rate per second, m/s²; 0 for none. Finite and
    /// ≥ 0.
    pub rate_limit: f64,
}

impl DriveParams {
    /// True when the drive passes the command through unchanged.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_control::{DriveParams, LimbDrive};
    /// let ideal = DriveParams::default();
    /// assert!(ideal.is_ideal());
    /// // The commanded 0.1 m/s is the limb rate, at once and over the whole sample.
    /// let mut drive = LimbDrive::new(ideal, 1e-3).unwrap();
    /// let motion = drive.advance(&Vector2::new(0.1, -0.1));
    /// assert_eq!(motion.travel(1e-3), Vector2::new(0.1, -0.1) * 1e-3);
    /// ```
    pub fn is_ideal(&self) -> bool {
        self.lag == 0.0 && self.delay == 0 && self.rate_limit == 0.0
    }

    /// Check every field.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] naming `lag`, `delay` or `rate_limit`.
    ///
    /// ```
    /// use nswrist_control::{DriveParams, MAX_DELAY};
    /// // A 5 ms lag behind a 2-sample delay and a 20 m/s² rate limiter.
    /// let drive = DriveParams { lag: 5e-3, delay: 2, rate_limit: 20.0 };
    /// assert!(drive.validate().is_ok());
    /// let long = DriveParams { delay: MAX_DELAY + 1, ..drive };
    /// assert_eq!(long.validate().unwrap_err().parameter(), Some("delay"));
    /// let negative = DriveParams { lag: -1e-3, ..drive };
    /// assert_eq!(negative.validate().unwrap_err().parameter(), Some("lag"));
    /// ```
    pub fn validate(&self) -> Result<(), ControlError> {
        let nonnegative = |parameter, value: f64| {
            if value.is_finite() && value >= 0.0 {
                Ok(())
            } else {
                Err(ControlError::InvalidParameter {
                    parameter,
                    value,
                    reason: "must be finite and not negative (0: none)",
                })
            }
        };
        nonnegative("lag", self.lag)?;
        nonnegative("rate_limit", self.rate_limit)?;
        if self.delay > MAX_DELAY {
            return Err(ControlError::InvalidParameter {
                parameter: "delay",
                // Exact for any delay that fits the message.
                value: self.delay as f64,
                reason: "must be at most 32 samples",
            });
        }
        Ok(())
    }
}

/// The limb rates over one sample of a [`LimbDrive`]: the rate starts at `start` and
/// approaches `target` with the time constant `lag`,
///
/// ```text
/// ḋ(τ) = target + (start − target)·e^(−τ/lag),
/// d(τ) − d(0) = target·τ + (start − target)·lag·(1 − e^(−τ/lag))      (0 ≤ τ ≤ Ts),
/// ```
///
/// the exact solution of lag·d̈ = target − ḋ; with `lag = 0` the rate is `target`
/// throughout (a held rate).
///
/// ```
/// use nalgebra::Vector2;
/// use nswrist_control::LimbMotion;
/// let m = LimbMotion::lagged(Vector2::zeros(), Vector2::new(0.1, -0.1), 0.01);
/// // After one time constant the rate has covered 1 − 1/e of the way.
/// assert!((m.rate_at(0.01)[0] - 0.1 * (1.0 - (-1.0f64).exp())).abs() < 1e-15);
/// // The travel is the integral of the rate: 0.1·(τ − lag·(1 − e^(−τ/lag))).
/// assert!((m.travel(0.01)[0] - 0.1 * (0.01 - 0.01 * (1.0 - (-1.0f64).exp()))).abs() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LimbMotion {
    /// The limb rates at the start of the sample, m/s.
    pub start: Vector2<f64>,
    /// The rates the lag approaches, m/s.
    pub target: Vector2<f64>,
    /// The time constant, s (0: the rate is `target` throughout).
    pub lag: f64,
}

impl LimbMotion {
    /// Rates held at `rates` (m/s) over the whole sample.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_control::LimbMotion;
    /// let m = LimbMotion::held(Vector2::new(0.1, -0.05));
    /// // The rate is the same throughout, so each limb travels rate·τ.
    /// assert_eq!(m.rate_at(0.0), m.rate_at(1e-3));
    /// assert!((m.travel(1e-3) - Vector2::new(1e-4, -5e-5)).amax() < 1e-18);
    /// ```
    pub fn held(rates: Vector2<f64>) -> Self {
        Self {
            start: rates,
            target: rates,
            lag: 0.0,
        }
    }

    /// Rates from `start` towards `target` (m/s) with the time constant `lag` (s).
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_control::LimbMotion;
    /// // A 5 ms lag from rest towards 0.1 m/s: after 1 ms it has covered 1 − e^(−0.2).
    /// let m = LimbMotion::lagged(Vector2::zeros(), Vector2::new(0.1, 0.1), 5e-3);
    /// assert!((m.rate_at(1e-3)[0] - 0.1 * (1.0 - (-0.2f64).exp())).abs() < 1e-15);
    /// // It starts at rest and never passes the target.
    /// assert_eq!(m.rate_at(0.0), Vector2::zeros());
    /// assert!(m.rate_at(1.0)[0] <= 0.1);
    /// ```
    pub fn lagged(start: Vector2<f64>, target: Vector2<f64>, lag: f64) -> Self {
        Self { start, target, lag }
    }

    /// The limb rates τ seconds into the sample, m/s.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_control::LimbMotion;
    /// let m = LimbMotion::lagged(Vector2::new(0.2, 0.0), Vector2::new(0.0, 0.2), 2e-3);
    /// // Halfway after lag·ln 2: the exponential of lag·d̈ = target − ḋ.
    /// let half = m.rate_at(2e-3 * 2f64.ln());
    /// assert!((half - Vector2::new(0.1, 0.1)).amax() < 1e-15);
    /// ```
    #[inline]
    pub fn rate_at(&self, tau: f64) -> Vector2<f64> {
        if self.lag == 0.0 {
            return self.target;
        }
        self.target + (self.start - self.target) * (-tau / self.lag).exp()
    }

    /// The distance each limb travels in the first τ seconds of the sample, m.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_control::LimbMotion;
    /// let m = LimbMotion::lagged(Vector2::new(0.3, -0.2), Vector2::new(-0.1, 0.05), 2e-3);
    /// // The travel's derivative is the rate (central difference at τ = 0.5 ms).
    /// let (tau, h) = (5e-4, 1e-7);
    /// let fd = (m.travel(tau + h) - m.travel(tau - h)) / (2.0 * h);
    /// assert!((fd - m.rate_at(tau)).amax() < 1e-9);
    /// ```
    #[inline]
    pub fn travel(&self, tau: f64) -> Vector2<f64> {
        if self.lag == 0.0 {
            return self.target * tau;
        }
        // lag·(1 − e^(−τ/lag)) by exp_m1: no cancellation when τ ≪ lag.
        let settled = -self.lag * (-tau / self.lag).exp_m1();
        self.target * tau + (self.start - self.target) * settled
    }

    /// This motion with limb `limb` (0 or 1) at rest throughout (a stuck limb).
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_control::LimbMotion;
    /// let m = LimbMotion::held(Vector2::new(0.1, 0.1)).with_limb_at_rest(1);
    /// // Limb 2 is stuck; limb 1 moves as commanded.
    /// assert_eq!(m.travel(1e-3), Vector2::new(0.1 * 1e-3, 0.0));
    /// // There is no third limb: nothing changes.
    /// assert_eq!(m.with_limb_at_rest(2), m);
    /// ```
    pub fn with_limb_at_rest(mut self, limb: usize) -> Self {
        if limb < 2 {
            self.start[limb] = 0.0;
            self.target[limb] = 0.0;
        }
        self
    }
}

/// Two limb drives: the commands of each sample pass a transport delay of `delay`
/// samples, then a rate limiter (the target may change by at most `rate_limit`·Ts a
/// sample), then a first-order lag of time constant `lag`, integrated exactly over the
/// sample ([`LimbMotion`]). They start at rest: no command before the first, a zero
/// rate, a zero target.
///
/// No allocation: the delay line is a fixed array of [`MAX_DELAY`] commands.
///
/// ```
/// use nalgebra::Vector2;
/// use nswrist_control::{DriveParams, LimbDrive};
/// let params = DriveParams { delay: 2, ..DriveParams::default() };
/// let mut drive = LimbDrive::new(params, 1e-3).unwrap();
/// let go = Vector2::new(0.1, 0.0);
/// // A command takes effect two samples later.
/// assert_eq!(drive.advance(&go).target, Vector2::zeros());
/// assert_eq!(drive.advance(&go).target, Vector2::zeros());
/// assert_eq!(drive.advance(&go).target, go);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimbDrive {
    params: DriveParams,
    sample_time: f64,
    /// The commands not yet in effect, oldest at `head`.
    pending: [Vector2<f64>; MAX_DELAY],
    head: usize,
    /// The rate limiter's last output, m/s.
    target: Vector2<f64>,
    /// The limb rates now (the lag's state), m/s.
    rate: Vector2<f64>,
}

impl LimbDrive {
    /// Drives with `params`, sampled every `sample_time` seconds, at rest.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] for a parameter out of range
    /// ([`DriveParams::validate`]) or a sample time not finite and positive.
    ///
    /// ```
    /// use nswrist_control::{DriveParams, LimbDrive};
    /// let drive = LimbDrive::new(DriveParams { lag: 5e-3, ..DriveParams::default() }, 1e-3).unwrap();
    /// // Drives start at rest.
    /// assert_eq!(drive.rate(), nalgebra::Vector2::zeros());
    /// let e = LimbDrive::new(DriveParams::default(), f64::NAN).unwrap_err();
    /// assert_eq!(e.parameter(), Some("sample_time"));
    /// let e = LimbDrive::new(DriveParams { rate_limit: -1.0, ..DriveParams::default() }, 1e-3);
    /// assert_eq!(e.unwrap_err().parameter(), Some("rate_limit"));
    /// ```
    pub fn new(params: DriveParams, sample_time: f64) -> Result<Self, ControlError> {
        params.validate()?;
        let sample_time = crate::error::positive("sample_time", sample_time)?;
        Ok(Self {
            params,
            sample_time,
            pending: [Vector2::zeros(); MAX_DELAY],
            head: 0,
            target: Vector2::zeros(),
            rate: Vector2::zeros(),
        })
    }

    /// The parameters.
    ///
    /// ```
    /// use nswrist_control::{DriveParams, LimbDrive};
    /// let params = DriveParams { delay: 3, ..DriveParams::default() };
    /// let drive = LimbDrive::new(params, 1e-3).unwrap();
    /// assert_eq!(drive.params(), &params);
    /// assert!(!drive.params().is_ideal());
    /// ```
    pub fn params(&self) -> &DriveParams {
        &self.params
    }

    /// The limb rates now, m/s.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_control::{DriveParams, LimbDrive};
    /// let (lag, ts) = (0.01, 1e-3);
    /// let mut drive = LimbDrive::new(DriveParams { lag, ..DriveParams::default() }, ts).unwrap();
    /// drive.advance(&Vector2::new(0.1, 0.0));
    /// // One sample of a 10 ms lag from rest: 0.1·(1 − e^(−Ts/τ)) m/s.
    /// assert!((drive.rate()[0] - 0.1 * (1.0 - (-ts / lag).exp())).abs() < 1e-15);
    /// ```
    pub fn rate(&self) -> Vector2<f64> {
        self.rate
    }

    /// Take the command of this sample (m/s) and give the limbs' motion over the next
    /// sample: the command of `delay` samples ago, rate-limited, through the lag.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_control::{DriveParams, LimbDrive};
    /// // 20 m/s² at 1 ms: the target rises by 0.02 m/s a sample towards the 0.1 m/s asked.
    /// let params = DriveParams { rate_limit: 20.0, ..DriveParams::default() };
    /// let mut drive = LimbDrive::new(params, 1e-3).unwrap();
    /// let go = Vector2::new(0.1, -0.1);
    /// let targets: Vec<f64> = (0..6).map(|_| drive.advance(&go).target[0]).collect();
    /// let expected = [0.02, 0.04, 0.06, 0.08, 0.1, 0.1];
    /// assert!(targets.iter().zip(expected).all(|(t, e)| (t - e).abs() < 1e-15));
    /// ```
    #[inline]
    pub fn advance(&mut self, command: &Vector2<f64>) -> LimbMotion {
        let delay = self.params.delay;
        let effective = if delay == 0 {
            *command
        } else {
            let out = self.pending[self.head];
            self.pending[self.head] = *command;
            self.head = (self.head + 1) % delay;
            out
        };
        self.target = if self.params.rate_limit > 0.0 {
            let step = self.params.rate_limit * self.sample_time;
            let change = (effective - self.target).map(|x| x.clamp(-step, step));
            self.target + change
        } else {
            effective
        };
        let motion = LimbMotion::lagged(self.rate, self.target, self.params.lag);
        self.rate = motion.rate_at(self.sample_time);
        motion
    }

    /// Stop limb `limb` (0 or 1) where it is: its rate is zero from now on until the next
    /// [`advance`](Self::advance) moves it again (a limb stuck for a sample).
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_control::{DriveParams, LimbDrive};
    /// let mut drive = LimbDrive::new(DriveParams { lag: 0.01, ..DriveParams::default() }, 1e-3).unwrap();
    /// drive.advance(&Vector2::new(0.1, 0.1));
    /// let moving = drive.rate();
    /// drive.stop_limb(0);
    /// // Limb 1 is stopped; limb 2 keeps its rate.
    /// assert_eq!(drive.rate(), Vector2::new(0.0, moving[1]));
    /// ```
    pub fn stop_limb(&mut self, limb: usize) {
        if limb < 2 {
            self.rate[limb] = 0.0;
        }
    }

    /// The motions of the next `n` samples (at most [`MAX_DELAY`]) that the commands
    /// already given determine, whatever is commanded from now on: those of the delay
    /// line. For n ≤ `delay` they do not depend on the coming commands.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_control::{DriveParams, LimbDrive, LimbMotion, MAX_DELAY};
    /// let params = DriveParams { delay: 2, ..DriveParams::default() };
    /// let mut drive = LimbDrive::new(params, 1e-3).unwrap();
    /// let go = Vector2::new(0.1, -0.1);
    /// drive.advance(&go);
    /// // Two samples are decided: the rest before `go`, then `go`; not a third.
    /// let mut out = [LimbMotion::default(); MAX_DELAY];
    /// assert_eq!(drive.committed(5, &mut out), 2);
    /// assert_eq!((out[0].target, out[1].target), (Vector2::zeros(), go));
    /// ```
    pub fn committed(&self, n: usize, out: &mut [LimbMotion; MAX_DELAY]) -> usize {
        let n = n.min(self.params.delay);
        let mut copy = *self;
        for slot in out.iter_mut().take(n) {
            *slot = copy.advance(&Vector2::zeros());
        }
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lag's closed form against RK4 of lag·ḋ' = target − ḋ with d' = ḋ, at 1e4 steps.
    #[test]
    fn the_lag_is_the_exact_solution_of_its_ode() {
        let m = LimbMotion::lagged(Vector2::new(0.3, -0.2), Vector2::new(-0.1, 0.05), 2e-3);
        let (ts, n) = (1e-3, 10_000);
        let h = ts / n as f64;
        let f = |x: [f64; 2], i: usize| [x[1], (m.target[i] - x[1]) / m.lag];
        for i in 0..2 {
            let mut x = [0.0, m.start[i]];
            for _ in 0..n {
                let k1 = f(x, i);
                let k2 = f([x[0] + 0.5 * h * k1[0], x[1] + 0.5 * h * k1[1]], i);
                let k3 = f([x[0] + 0.5 * h * k2[0], x[1] + 0.5 * h * k2[1]], i);
                let k4 = f([x[0] + h * k3[0], x[1] + h * k3[1]], i);
                for j in 0..2 {
                    x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
                }
            }
            assert!((x[0] - m.travel(ts)[i]).abs() < 1e-16, "{i}: {x:?}");
            assert!((x[1] - m.rate_at(ts)[i]).abs() < 1e-13, "{i}: {x:?}");
        }
        // A vanishing lag is the held rate, but for the (start − target)·lag it settles in.
        let quick = LimbMotion::lagged(m.start, m.target, 1e-12);
        let settled = (m.start - m.target) * 1e-12;
        assert!((quick.travel(ts) - m.target * ts - settled).amax() < 1e-18);
        assert_eq!(LimbMotion::held(m.target).travel(ts), m.target * ts);
    }

    #[test]
    fn delay_rate_limit_and_lag_act_in_that_order() {
        let ts = 1e-3;
        let go = Vector2::new(0.1, -0.05);
        let limited = DriveParams {
            rate_limit: 20.0,
            ..DriveParams::default()
        };
        let mut d = LimbDrive::new(limited, ts).unwrap();
        // 20 m/s² · 1 ms = 0.02 m/s a sample: 0.1 m/s is reached at the fifth sample.
        let targets: Vec<f64> = (0..6).map(|_| d.advance(&go).target[0]).collect();
        for (k, t) in targets.iter().enumerate() {
            let expected = (0.02 * (k + 1) as f64).min(0.1);
            assert!((t - expected).abs() < 1e-15, "{k}: {t}");
        }
        // Each limb is limited on its own: limb 2 reaches −0.05 at the third sample.
        let mut d = LimbDrive::new(limited, ts).unwrap();
        let second: Vec<f64> = (0..3).map(|_| d.advance(&go).target[1]).collect();
        assert!((second[1] + 0.04).abs() < 1e-15 && (second[2] + 0.05).abs() < 1e-15);
        let mut lagged = LimbDrive::new(
            DriveParams {
                lag: 0.01,
                delay: 1,
                ..DriveParams::default()
            },
            ts,
        )
        .unwrap();
        assert_eq!(
            lagged.advance(&go),
            LimbMotion::lagged(Vector2::zeros(), Vector2::zeros(), 0.01)
        );
        let m = lagged.advance(&go);
        assert_eq!((m.start, m.target), (Vector2::zeros(), go));
        assert!((lagged.rate() - go * (1.0 - (-0.1f64).exp())).amax() < 1e-15);
        lagged.stop_limb(0);
        assert_eq!(lagged.advance(&go).start[0], 0.0);
        assert_eq!(m.with_limb_at_rest(1).travel(ts)[1], 0.0);
    }

    #[test]
    fn the_committed_motions_are_those_the_delay_line_holds() {
        let params = DriveParams {
            delay: 3,
            lag: 5e-3,
            ..DriveParams::default()
        };
        let mut d = LimbDrive::new(params, 1e-3).unwrap();
        let commands = [0.1, 0.2, 0.3, 0.4].map(|x| Vector2::new(x, -x));
        for c in &commands {
            d.advance(c);
        }
        let mut out = [LimbMotion::default(); MAX_DELAY];
        assert_eq!(d.committed(5, &mut out), 3);
        let mut copy = d;
        for (k, m) in out.iter().take(3).enumerate() {
            // Whatever comes next, the next three motions are the pending commands'.
            assert_eq!(copy.advance(&Vector2::new(9.0, 9.0)), *m, "{k}");
            assert_eq!(m.target, commands[k + 1]);
        }
    }

    #[test]
    fn parameters_are_refused_by_name() {
        let cases = [
            (
                DriveParams {
                    lag: -1.0,
                    ..DriveParams::default()
                },
                "lag",
            ),
            (
                DriveParams {
                    lag: f64::NAN,
                    ..DriveParams::default()
                },
                "lag",
            ),
            (
                DriveParams {
                    rate_limit: f64::INFINITY,
                    ..DriveParams::default()
                },
                "rate_limit",
            ),
            (
                DriveParams {
                    delay: MAX_DELAY + 1,
                    ..DriveParams::default()
                },
                "delay",
            ),
        ];
        for (p, name) in cases {
            assert_eq!(LimbDrive::new(p, 1e-3).unwrap_err().parameter(), Some(name));
        }
        assert_eq!(
            LimbDrive::new(DriveParams::default(), 0.0)
                .unwrap_err()
                .parameter(),
            Some("sample_time")
        );
        // The bounds themselves are admitted: the longest delay line, no lag, no limiter.
        let longest = DriveParams {
            delay: MAX_DELAY,
            lag: 0.0,
            rate_limit: 0.0,
        };
        assert_eq!(longest.validate(), Ok(()));
        assert!(LimbDrive::new(longest, 1e-3).is_ok());
    }

    #[test]
    fn stopping_a_limb_that_does_not_exist_changes_nothing() {
        let params = DriveParams {
            lag: 0.01,
            ..DriveParams::default()
        };
        let mut d = LimbDrive::new(params, 1e-3).unwrap();
        d.advance(&Vector2::new(0.1, -0.1));
        let before = d.rate();
        assert!(before.iter().all(|&r| r != 0.0));
        d.stop_limb(2);
        assert_eq!(d.rate(), before);
        d.stop_limb(1);
        assert_eq!(d.rate(), Vector2::new(before[0], 0.0));
    }
}

//! The robot plant's imperfect devices: drives with a delay, a rate limit and a lag
//! (`[actuator] delay, rate_limit, lag`), sensors whose readings arrive late, drop out in
//! bursts or jump (`[sensor] delay, dropout, dropout_burst, outlier_rate,
//! outlier_size`), scheduled faults (`[fault]`: a limb stuck, an encoder frozen), and the
//! file form of the predictive estimator's parameters (`[estimator]`).
//!
//! Every random draw comes from stream 1 of the ChaCha8 generator seeded by
//! `sensor.seed` (the reading noise uses stream 0), and only when its rate is positive:
//! with every key at its default nothing here is built and a run is today's to the bit.

use nalgebra::Vector2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use nswrist_control::{
    ControlError, DriveParams, LimbDrive, LimbMotion, MAX_DELAY, PredictiveParams,
};

use crate::SimError;
use crate::devices::{ActuatorSpec, SensorSpec};

/// The longest burst of missing readings accepted, samples.
pub const MAX_BURST: usize = 1000;

/// Scheduled faults of the robot plant (`[fault]`): a limb that does not move, and an
/// encoder whose reading does not change, each over an interval of time.
///
/// ```
/// use nswrist_sim::{FaultSpec, Scenario};
/// // Limb 1 stuck for 50 ms from t = 2 s on the robot plant (the `faults` check's case).
/// let set = [("fault.stuck_limb", "1"), ("fault.stuck_from", "2"), ("fault.stuck_until", "2.05")]
///     .map(|(k, v)| (k.to_string(), v.to_string()));
/// let text = Scenario::builtin("robot-smc").unwrap().to_toml_string().unwrap();
/// let s = Scenario::from_toml_str(&text, "robot-smc", &set).unwrap();
/// assert_eq!(s.fault, FaultSpec { stuck_limb: 1, stuck_from: 2.0, stuck_until: 2.05, ..FaultSpec::default() });
/// // Limb 3 does not exist: refused by key.
/// let bad = [("fault.stuck_limb".to_string(), "3".to_string())];
/// let e = Scenario::from_toml_str(&text, "robot-smc", &bad).and_then(|s| s.validate().map(|_| ()));
/// assert!(e.unwrap_err().to_string().contains("fault.stuck_limb"));
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FaultSpec {
    /// The limb that sticks (1 or 2; 0: none): its rate is zero from `stuck_from` to
    /// `stuck_until`, whatever is commanded.
    pub stuck_limb: u8,
    /// When the limb sticks, s.
    pub stuck_from: f64,
    /// When it moves again, s.
    pub stuck_until: f64,
    /// The encoder that freezes (1 or 2; 0: none): it reads what it read at
    /// `frozen_from` until `frozen_until`.
    pub frozen_encoder: u8,
    /// When the encoder freezes, s.
    pub frozen_from: f64,
    /// When it reads again, s.
    pub frozen_until: f64,
    /// The encoder that reads one outlier (1 or 2; 0: none): `sensor.outlier_size` added
    /// to its reading at the first sample at or after `outlier_at`.
    pub outlier_limb: u8,
    /// When that outlier is read, s.
    pub outlier_at: f64,
}

/// The predictive estimator's parameters as a scenario gives them (`[estimator]`, read
/// with `sensor.fk = "predictive"`): every field of [`PredictiveParams`] is optional.
/// [`resolve_estimator`] takes the absent device model (`length_std`, `sensor_delay`,
/// `actuator_*`) from the plant's own devices, and [`estimator_params`] the rest from
/// the filter's defaults.
///
/// ```
/// use nswrist_sim::EstimatorSpec;
/// // An empty table: the filter's defaults, with the device model left to the plant.
/// let spec = EstimatorSpec::default();
/// assert_eq!((spec.gate, spec.length_std, spec.sensor_delay), (None, None, None));
/// ```
pub type EstimatorSpec = nswrist_control::PredictiveTable;

/// The least `length_std` the filter is given when it takes it from the sensor, m: the
/// readings of a noiseless sensor are still rounded to about 1e-16 m, and the filter's
/// prediction is a few 1e-15 m from the plant's RK4.
pub const LENGTH_STD_FLOOR: f64 = 1e-9;

/// `spec` with every absent value of the device model taken from the sensor and the
/// actuators, and every other absent value from the filter's defaults: the table a run
/// reports in its resolved scenario, with every field given. The device model:
/// `length_std` = √(noise_std² + quantization²/12), at least [`LENGTH_STD_FLOOR`];
/// `sensor_delay` = `sensor.delay`; `actuator_lag`, `actuator_delay` and
/// `actuator_rate_limit` = the actuator's `lag`, `delay` and `rate_limit`.
///
/// ```
/// use nswrist_sim::{ActuatorSpec, EstimatorSpec, SensorSpec, resolve_estimator};
/// // 1 µm quantisation and 1e-7 m noise: σ_d = √(σ² + q²/12) = 2.9e-7 m; a 2-sample
/// // sensor delay and a 5 ms drive lag come from the plant.
/// let sensor = SensorSpec { quantization: 1e-6, noise_std: 1e-7, delay: 2, ..SensorSpec::default() };
/// let actuator = ActuatorSpec { lag: 5e-3, ..ActuatorSpec::default() };
/// let r = resolve_estimator(&EstimatorSpec::default(), &sensor, &actuator);
/// let sigma = (1e-14f64 + 1e-12 / 12.0).sqrt();
/// assert_eq!((r.length_std, r.sensor_delay, r.actuator_lag), (Some(sigma), Some(2), Some(5e-3)));
/// assert_eq!(r.gate, Some(nswrist_control::PredictiveParams::default().gate));
/// // A value the table gives is kept.
/// let given = EstimatorSpec { sensor_delay: Some(0), ..EstimatorSpec::default() };
/// assert_eq!(resolve_estimator(&given, &sensor, &actuator).sensor_delay, Some(0));
/// ```
pub fn resolve_estimator(
    spec: &EstimatorSpec,
    sensor: &SensorSpec,
    actuator: &ActuatorSpec,
) -> EstimatorSpec {
    let from_sensor = (sensor.noise_std * sensor.noise_std
        + sensor.quantization * sensor.quantization / 12.0)
        .sqrt()
        .max(LENGTH_STD_FLOOR);
    let plant = PredictiveParams {
        length_std: from_sensor,
        sensor_delay: sensor.delay,
        actuator_lag: actuator.lag,
        actuator_delay: actuator.delay,
        actuator_rate_limit: actuator.rate_limit,
        ..PredictiveParams::default()
    };
    EstimatorSpec::from(spec.over(&plant))
}

/// The filter's parameters of `spec` (absent values from the sensor, the actuators and
/// the filter's defaults, as [`resolve_estimator`]), checked.
///
/// # Errors
/// [`SimError::InvalidParameter`] naming `estimator.<field>`.
///
/// ```
/// use nswrist_sim::{ActuatorSpec, EstimatorSpec, SensorSpec, estimator_params};
/// let (sensor, actuator) = (SensorSpec::default(), ActuatorSpec::default());
/// let p = estimator_params(&EstimatorSpec::default(), &sensor, &actuator).unwrap();
/// // A noiseless sensor still gives the filter σ_d = LENGTH_STD_FLOOR.
/// assert_eq!(p.length_std, nswrist_sim::LENGTH_STD_FLOOR);
/// let bad = EstimatorSpec { gate: Some(-1.0), ..EstimatorSpec::default() };
/// let e = estimator_params(&bad, &sensor, &actuator).unwrap_err().to_string();
/// assert!(e.contains("estimator.gate"), "{e}");
/// ```
pub fn estimator_params(
    spec: &EstimatorSpec,
    sensor: &SensorSpec,
    actuator: &ActuatorSpec,
) -> Result<PredictiveParams, SimError> {
    let p = resolve_estimator(spec, sensor, actuator).over(&PredictiveParams::default());
    p.validate().map_err(|e| named("estimator", e))?;
    Ok(p)
}

/// A control-layer refusal of a parameter as the scenario key `table.parameter`.
fn named(table: &str, e: ControlError) -> SimError {
    match e {
        ControlError::InvalidParameter {
            parameter,
            value,
            reason,
        } => SimError::InvalidParameter {
            parameter: format!("{table}.{parameter}"),
            value,
            reason,
        },
        other => SimError::from(other),
    }
}

fn probability(parameter: &str, v: f64, upper_open: bool) -> Result<(), SimError> {
    let ok = v.is_finite() && v >= 0.0 && if upper_open { v < 1.0 } else { v <= 1.0 };
    if ok {
        Ok(())
    } else {
        Err(SimError::InvalidParameter {
            parameter: parameter.into(),
            value: v,
            reason: if upper_open {
                "must be a probability in [0, 1)"
            } else {
                "must be a probability in [0, 1]"
            },
        })
    }
}

fn count(
    parameter: &str,
    v: usize,
    range: core::ops::RangeInclusive<usize>,
) -> Result<(), SimError> {
    if range.contains(&v) {
        Ok(())
    } else {
        Err(SimError::InvalidSetting {
            parameter: parameter.into(),
            value: v.to_string(),
            reason: format!("must be in {}..={} (samples)", range.start(), range.end()),
        })
    }
}

/// A scheduled interval of one limb: the limb (0 or 1) and [from, until), s.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Interval {
    limb: usize,
    from: f64,
    until: f64,
}

impl Interval {
    /// The interval of `limb` (0: none) from `from` to `until` (s), each checked under
    /// its key `fault.<name>`.
    fn new(keys: [&str; 3], limb: u8, from: f64, until: f64) -> Result<Option<Self>, SimError> {
        let [limb_key, from_key, until_key] = keys;
        if limb > 2 {
            return Err(SimError::InvalidSetting {
                parameter: format!("fault.{limb_key}"),
                value: limb.to_string(),
                reason: "must be 1 or 2 (0: none)".into(),
            });
        }
        for (name, v) in [(from_key, from), (until_key, until)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SimError::InvalidParameter {
                    parameter: format!("fault.{name}"),
                    value: v,
                    reason: "must be finite and not negative (s)",
                });
            }
        }
        if until < from {
            return Err(SimError::InvalidParameter {
                parameter: format!("fault.{until_key}"),
                value: until,
                reason: "must not be before the fault's start (s)",
            });
        }
        Ok((limb > 0).then(|| Self {
            limb: usize::from(limb) - 1,
            from,
            until,
        }))
    }

    fn contains(&self, t: f64) -> bool {
        t >= self.from && t < self.until
    }
}

/// The imperfect devices of one robot run: built only when a key of theirs is not at its
/// default.
#[derive(Clone, Debug)]
pub(crate) struct PlantFaults {
    /// The drives between the held command and the limbs.
    drive: LimbDrive,
    stuck: Option<Interval>,
    frozen: Option<Interval>,
    /// The scheduled outlier: its limb and time, until it is read.
    scheduled_outlier: Option<(usize, f64)>,
    /// The frozen encoder's reading, once frozen.
    frozen_reading: Option<f64>,
    delay: usize,
    /// The readings on their way, oldest at `head` (filled at the first sample).
    on_the_way: [Vector2<f64>; MAX_DELAY],
    head: usize,
    started: bool,
    dropout: f64,
    burst: usize,
    burst_left: usize,
    outlier_rate: f64,
    outlier_size: f64,
    rng: ChaCha8Rng,
}

impl PlantFaults {
    /// Check every key of the devices, and build them if any is not at its default
    /// (`None`: the ideal devices of today's plant).
    ///
    /// # Errors
    /// [`SimError`] naming the key (`actuator.lag`, `sensor.dropout`, `fault.stuck_limb`,
    /// …).
    pub fn new(
        sensor: &SensorSpec,
        actuator: &ActuatorSpec,
        fault: &FaultSpec,
        sample_time: f64,
    ) -> Result<Option<Self>, SimError> {
        let drive = DriveParams {
            lag: actuator.lag,
            delay: actuator.delay,
            rate_limit: actuator.rate_limit,
        };
        count("actuator.delay", actuator.delay, 0..=MAX_DELAY)?;
        drive.validate().map_err(|e| named("actuator", e))?;
        count("sensor.delay", sensor.delay, 0..=MAX_DELAY)?;
        probability("sensor.dropout", sensor.dropout, true)?;
        count("sensor.dropout_burst", sensor.dropout_burst, 1..=MAX_BURST)?;
        probability("sensor.outlier_rate", sensor.outlier_rate, false)?;
        if !(sensor.outlier_size.is_finite() && sensor.outlier_size >= 0.0) {
            return Err(SimError::InvalidParameter {
                parameter: "sensor.outlier_size".into(),
                value: sensor.outlier_size,
                reason: "must be finite and not negative (m)",
            });
        }
        let stuck = Interval::new(
            ["stuck_limb", "stuck_from", "stuck_until"],
            fault.stuck_limb,
            fault.stuck_from,
            fault.stuck_until,
        )?;
        let frozen = Interval::new(
            ["frozen_encoder", "frozen_from", "frozen_until"],
            fault.frozen_encoder,
            fault.frozen_from,
            fault.frozen_until,
        )?;
        let outlier = Interval::new(
            ["outlier_limb", "outlier_at", "outlier_at"],
            fault.outlier_limb,
            fault.outlier_at,
            fault.outlier_at,
        )?;
        let ideal = drive.is_ideal()
            && stuck.is_none()
            && frozen.is_none()
            && outlier.is_none()
            && sensor.delay == 0
            && sensor.dropout == 0.0
            && sensor.outlier_rate == 0.0;
        if ideal {
            return Ok(None);
        }
        let mut rng = ChaCha8Rng::seed_from_u64(sensor.seed);
        rng.set_stream(1);
        Ok(Some(Self {
            drive: LimbDrive::new(drive, sample_time).map_err(|e| named("actuator", e))?,
            stuck,
            frozen,
            scheduled_outlier: outlier.map(|o| (o.limb, o.from)),
            frozen_reading: None,
            delay: sensor.delay,
            on_the_way: [Vector2::zeros(); MAX_DELAY],
            head: 0,
            started: false,
            dropout: sensor.dropout,
            burst: sensor.dropout_burst,
            burst_left: 0,
            outlier_rate: sensor.outlier_rate,
            outlier_size: sensor.outlier_size,
            rng,
        }))
    }

    /// What arrives of the encoders' `reading` taken at time `t` (s): frozen, jumped by
    /// an outlier, delayed, and NaN when the sample drops out.
    pub fn sense(&mut self, t: f64, reading: Vector2<f64>) -> Vector2<f64> {
        let mut r = reading;
        if let Some(f) = self.frozen {
            if f.contains(t) {
                r[f.limb] = *self.frozen_reading.get_or_insert(r[f.limb]);
            } else {
                self.frozen_reading = None;
            }
        }
        if let Some((limb, at)) = self.scheduled_outlier {
            if t >= at {
                r[limb] += self.outlier_size;
                self.scheduled_outlier = None;
            }
        }
        if self.outlier_rate > 0.0 && self.rng.random_bool(self.outlier_rate) {
            let limb = usize::from(self.rng.random_bool(0.5));
            let sign = if self.rng.random_bool(0.5) { 1.0 } else { -1.0 };
            r[limb] += sign * self.outlier_size;
        }
        if self.delay > 0 {
            if !self.started {
                // Before the run the encoders read the start.
                self.on_the_way = [r; MAX_DELAY];
            }
            let arrived = self.on_the_way[self.head];
            self.on_the_way[self.head] = r;
            self.head = (self.head + 1) % self.delay;
            r = arrived;
        }
        self.started = true;
        let missing = if self.burst_left > 0 {
            self.burst_left -= 1;
            true
        } else if self.dropout > 0.0 && self.rng.random_bool(self.dropout) {
            self.burst_left = self.burst - 1;
            true
        } else {
            false
        };
        if missing {
            Vector2::repeat(f64::NAN)
        } else {
            r
        }
    }

    /// The limbs' motion over the sample from time `t` (s) under the held `command`
    /// (m/s): through the drives, with a stuck limb at rest.
    pub fn motion(&mut self, t: f64, command: &Vector2<f64>) -> LimbMotion {
        let motion = self.drive.advance(command);
        match self.stuck {
            Some(s) if s.contains(t) => {
                self.drive.stop_limb(s.limb);
                motion.with_limb_at_rest(s.limb)
            }
            _ => motion,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn faults(sensor: SensorSpec, fault: FaultSpec) -> PlantFaults {
        PlantFaults::new(&sensor, &ActuatorSpec::default(), &fault, 1e-3)
            .unwrap()
            .unwrap()
    }

    #[test]
    fn defaults_build_nothing() {
        let none = PlantFaults::new(
            &SensorSpec::default(),
            &ActuatorSpec::default(),
            &FaultSpec::default(),
            1e-3,
        )
        .unwrap();
        assert!(none.is_none());
    }

    #[test]
    fn dropouts_come_in_bursts_at_their_rate() {
        let mut f = faults(
            SensorSpec {
                dropout: 0.01,
                dropout_burst: 20,
                seed: 7,
                ..SensorSpec::default()
            },
            FaultSpec::default(),
        );
        let n = 200_000;
        let (mut missing, mut bursts, mut run, mut longest) = (0, 0, 0, 0);
        for k in 0..n {
            let r = f.sense(k as f64 * 1e-3, Vector2::new(0.3, 0.3));
            if r[0].is_nan() {
                assert!(r[1].is_nan());
                missing += 1;
                run += 1;
                longest = longest.max(run);
            } else {
                if run > 0 {
                    bursts += 1;
                    // Bursts can join: a multiple of 20.
                    assert_eq!(run % 20, 0, "{run}");
                }
                run = 0;
                assert_eq!(r, Vector2::new(0.3, 0.3));
            }
        }
        // A burst starts at rate 0.01 per sample outside bursts: a share
        // 0.01·20 / (1 + 0.01·19) = 16.8 % of the samples are missing.
        let share = f64::from(missing) / n as f64;
        assert!((share - 0.168).abs() < 0.01, "{share}");
        assert!(bursts > 1000 && longest >= 20);
    }

    #[test]
    fn outliers_delay_and_a_frozen_encoder() {
        let mut f = faults(
            SensorSpec {
                outlier_rate: 1.0,
                outlier_size: 1e-3,
                delay: 2,
                ..SensorSpec::default()
            },
            FaultSpec {
                frozen_encoder: 2,
                frozen_from: 0.005,
                frozen_until: 0.008,
                ..FaultSpec::default()
            },
        );
        let mut got = Vec::new();
        for k in 0..12 {
            let t = k as f64 * 1e-3;
            got.push(f.sense(t, Vector2::new(0.3 + t, 0.2 + t)));
        }
        for (k, r) in got.iter().enumerate() {
            // Two samples late (the start before the run), each with one 1 mm jump.
            let sent = k.saturating_sub(2) as f64 * 1e-3;
            let mut expected = Vector2::new(0.3 + sent, 0.2 + sent);
            if (5..8).contains(&k.saturating_sub(2)) {
                expected[1] = 0.2 + 0.005;
            }
            let jump = r - expected;
            let sizes: Vec<f64> = jump.iter().map(|x| (x.abs() * 1e6).round() / 1e6).collect();
            assert!(
                sizes.contains(&1e-3) && sizes.contains(&0.0),
                "{k}: {r:?} vs {expected:?}"
            );
        }
    }

    #[test]
    fn a_stuck_limb_does_not_move() {
        let mut f = faults(
            SensorSpec::default(),
            FaultSpec {
                stuck_limb: 1,
                stuck_from: 0.002,
                stuck_until: 0.004,
                ..FaultSpec::default()
            },
        );
        let go = Vector2::new(0.1, -0.1);
        let travel: Vec<Vector2<f64>> = (0..6)
            .map(|k| f.motion(k as f64 * 1e-3, &go).travel(1e-3))
            .collect();
        for (k, d) in travel.iter().enumerate() {
            let limb1 = if (2..4).contains(&k) { 0.0 } else { 1e-4 };
            assert!(
                (d[0] - limb1).abs() < 1e-18 && (d[1] + 1e-4).abs() < 1e-18,
                "{k}"
            );
        }
    }

    #[test]
    fn keys_are_refused_by_name() {
        let s = SensorSpec::default();
        let a = ActuatorSpec::default();
        let f = FaultSpec::default();
        let cases: Vec<(SensorSpec, ActuatorSpec, FaultSpec, &str)> = vec![
            (
                SensorSpec {
                    dropout: 1.0,
                    ..s.clone()
                },
                a.clone(),
                f,
                "sensor.dropout",
            ),
            (
                SensorSpec {
                    dropout: f64::NAN,
                    ..s.clone()
                },
                a.clone(),
                f,
                "sensor.dropout",
            ),
            (
                SensorSpec {
                    dropout_burst: 0,
                    ..s.clone()
                },
                a.clone(),
                f,
                "sensor.dropout_burst",
            ),
            (
                SensorSpec {
                    delay: 33,
                    ..s.clone()
                },
                a.clone(),
                f,
                "sensor.delay",
            ),
            (
                SensorSpec {
                    outlier_rate: 1.5,
                    ..s.clone()
                },
                a.clone(),
                f,
                "sensor.outlier_rate",
            ),
            (
                SensorSpec {
                    outlier_size: -1.0,
                    ..s.clone()
                },
                a.clone(),
                f,
                "sensor.outlier_size",
            ),
            (
                s.clone(),
                ActuatorSpec {
                    lag: -1.0,
                    ..a.clone()
                },
                f,
                "actuator.lag",
            ),
            (
                s.clone(),
                ActuatorSpec {
                    delay: 40,
                    ..a.clone()
                },
                f,
                "actuator.delay",
            ),
            (
                s.clone(),
                ActuatorSpec {
                    rate_limit: f64::INFINITY,
                    ..a.clone()
                },
                f,
                "actuator.rate_limit",
            ),
            (
                s.clone(),
                a.clone(),
                FaultSpec { stuck_limb: 3, ..f },
                "fault.stuck_limb",
            ),
            (
                s.clone(),
                a.clone(),
                FaultSpec {
                    stuck_limb: 1,
                    stuck_from: 2.0,
                    stuck_until: 1.0,
                    ..f
                },
                "fault.stuck_until",
            ),
            (
                s.clone(),
                a.clone(),
                FaultSpec {
                    frozen_encoder: 1,
                    frozen_from: f64::NAN,
                    ..f
                },
                "fault.frozen_from",
            ),
        ];
        for (s, a, f, key) in cases {
            let e = PlantFaults::new(&s, &a, &f, 1e-3).unwrap_err();
            assert_eq!(e.key().as_deref(), Some(key), "{e}");
        }
        let gate = EstimatorSpec {
            gate: Some(0.0),
            ..EstimatorSpec::default()
        };
        let e = estimator_params(&gate, &s, &a).unwrap_err();
        assert_eq!(e.key().as_deref(), Some("estimator.gate"));
        let delay = EstimatorSpec {
            actuator_delay: Some(99),
            ..EstimatorSpec::default()
        };
        let e = estimator_params(&delay, &s, &a).unwrap_err();
        assert_eq!(e.key().as_deref(), Some("estimator.actuator_delay"));
        // Absent values come from the plant.
        let noisy = SensorSpec {
            noise_std: 3e-6,
            quantization: 1.2e-5,
            delay: 2,
            ..s
        };
        let p = estimator_params(&EstimatorSpec::default(), &noisy, &a).unwrap();
        assert!((p.length_std - (9e-12f64 + 1.2e-5f64.powi(2) / 12.0).sqrt()).abs() < 1e-18);
        assert_eq!(p.sensor_delay, 2);
        assert_eq!(
            estimator_params(&EstimatorSpec::default(), &SensorSpec::default(), &a)
                .unwrap()
                .length_std,
            LENGTH_STD_FLOOR
        );
    }
}

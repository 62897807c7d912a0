//! The robot plant's limb sensors, and the file form of its actuators (the limits
//! themselves are `nswrist_control::Actuators`, part of the robot-side cycle).

use nalgebra::Vector2;
use nswrist_control::{Actuators, ControlError, RateCommand};
use nswrist_kinematics::FkMethod;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use nswrist_geometry::Sig;

use crate::SimError;
use rand::Rng;
use rand_distr::StandardNormal;

/// The estimator that turns the readings into the estimate (`sensor.fk`): the
/// incremental FK by one of its methods, or the predictive filter.
///
/// ```
/// use nswrist_sim::{EstimatorKind, Record, Scenario, Simulation};
/// let run = |fk: &str| {
///     let set = [("duration", "0.05"), ("sensor.fk", fk)].map(|(k, v)| (k.to_string(), v.to_string()));
///     let s = Scenario::load("robot-smc", &set).unwrap().0;
///     assert_eq!(s.sensor.fk, if fk == "screw" { EstimatorKind::Screw } else { EstimatorKind::Magnus });
///     Simulation::new(&s, Record::Summary).unwrap().run().0.metrics.max_estimate_error.unwrap()
/// };
/// // Both readings of eqs. 6–7 track the pose from the limb lengths alone.
/// let (screw, magnus) = (run("screw"), run("magnus"));
/// assert!(screw < 1e-5 && magnus < 1e-5, "{screw} {magnus}");
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EstimatorKind {
    /// The incremental FK, the paper's screw reading (eqs. 6–7).
    Screw,
    /// The incremental FK with the vertical Magnus term (the default).
    #[default]
    Magnus,
    /// The predictive filter of `nswrist_control::Predictive` (`[estimator]`).
    Predictive,
}

impl EstimatorKind {
    /// The incremental FK's method, `None` for the predictive filter.
    ///
    /// ```
    /// use nswrist_kinematics::FkMethod;
    /// use nswrist_sim::EstimatorKind;
    /// assert_eq!(EstimatorKind::default().fk_method(), Some(FkMethod::Magnus));
    /// assert_eq!(EstimatorKind::Predictive.fk_method(), None);
    /// ```
    pub fn fk_method(self) -> Option<FkMethod> {
        match self {
            Self::Screw => Some(FkMethod::Screw),
            Self::Magnus => Some(FkMethod::Magnus),
            Self::Predictive => None,
        }
    }
}

impl From<FkMethod> for EstimatorKind {
    fn from(m: FkMethod) -> Self {
        match m {
            FkMethod::Screw => Self::Screw,
            FkMethod::Magnus => Self::Magnus,
        }
    }
}

/// The file form of the limb sensors (`[sensor]`, robot plant only).
///
/// ```
/// use nswrist_sim::{Scenario, SensorSpec};
/// // The default is an ideal sensor: no noise, no quantisation, no delay.
/// assert_eq!(Scenario::builtin("robot-smc").unwrap().sensor, SensorSpec::default());
/// let spec: SensorSpec = toml::from_str("noise_std = 1e-5\nseed = 7").unwrap();
/// assert_eq!((spec.noise_std, spec.seed, spec.quantization), (1e-5, 7, 0.0));
/// assert!(toml::from_str::<SensorSpec>("noise = 1e-5").is_err()); // unknown key
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSpec {
    /// The estimator that turns lengths into the estimate (`screw`, `magnus`, the
    /// default, or `predictive`).
    pub fk: EstimatorKind,
    /// Resolution of the length readings, m (0: none).
    pub quantization: f64,
    /// Standard deviation of additive Gaussian reading noise, m (0: none).
    pub noise_std: f64,
    /// Seed of the noise stream (and, on its stream 1, of the dropouts and outliers).
    pub seed: u64,
    /// How many samples old the readings are when they arrive, 0 ..= 32.
    pub delay: usize,
    /// The probability that a burst of missing readings starts at a sample, [0, 1).
    pub dropout: f64,
    /// The samples in each burst of missing readings, 1 ..= 1000.
    pub dropout_burst: usize,
    /// The probability that a sample's reading of one limb is an outlier, [0, 1].
    pub outlier_rate: f64,
    /// The size of an outlier, m, added with a random sign to a random limb.
    pub outlier_size: f64,
}

impl Default for SensorSpec {
    fn default() -> Self {
        Self {
            fk: EstimatorKind::Magnus,
            quantization: 0.0,
            noise_std: 0.0,
            seed: 0,
            delay: 0,
            dropout: 0.0,
            dropout_burst: 1,
            outlier_rate: 0.0,
            outlier_size: 1e-3,
        }
    }
}

/// Limb-length sensors: true length, plus seeded Gaussian noise, then quantised.
///
/// ```
/// use nalgebra::Rotation3;
/// use nswrist_geometry::Geometry;
/// use nswrist_sim::{Sensor, SensorSpec};
/// // At home both limbs of the default wrist are √0.125 ≈ 0.35355 m (eq. 5); a 0.1 mm
/// // encoder reads 0.3536 m.
/// let spec = SensorSpec { quantization: 1e-4, ..SensorSpec::default() };
/// let mut sensor = Sensor::new(&spec).unwrap();
/// let (truth, reading) = sensor.read(&Geometry::default(), &Rotation3::identity());
/// assert!((truth[0] - 0.125f64.sqrt()).abs() < 1e-15);
/// assert!((reading[0] - 0.3536).abs() < 1e-12 && (reading[1] - 0.3536).abs() < 1e-12);
/// ```
#[derive(Clone, Debug)]
pub struct Sensor {
    quantization: f64,
    noise_std: f64,
    rng: ChaCha8Rng,
}

impl Sensor {
    /// Validate a spec.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] naming `sensor.quantization` or `sensor.noise_std`
    /// when negative or not finite.
    ///
    /// ```
    /// use nswrist_sim::{Sensor, SensorSpec};
    /// let e = Sensor::new(&SensorSpec { noise_std: -1e-5, ..SensorSpec::default() }).unwrap_err();
    /// assert_eq!(e.key().as_deref(), Some("sensor.noise_std"));
    /// ```
    pub fn new(spec: &SensorSpec) -> Result<Self, SimError> {
        for (name, v) in [
            ("sensor.quantization", spec.quantization),
            ("sensor.noise_std", spec.noise_std),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SimError::InvalidParameter {
                    parameter: name.into(),
                    value: v,
                    reason: "must be finite and not negative",
                });
            }
        }
        Ok(Self {
            quantization: spec.quantization,
            noise_std: spec.noise_std,
            rng: ChaCha8Rng::seed_from_u64(spec.seed),
        })
    }

    /// The true limb lengths of `wrist` at `rotation` (eq. 5), m, and what the encoders
    /// read: the true length less its zero offset, plus noise, quantised. The estimator
    /// adds the offsets of its model geometry back.
    ///
    /// ```
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_kinematics::limb_lengths;
    /// use nswrist_sim::{Sensor, SensorSpec};
    /// // Seeded noise of 10 µm at the paper's start: the same seed, the same readings.
    /// let spec = SensorSpec { noise_std: 1e-5, seed: 3, ..SensorSpec::default() };
    /// let (wrist, r) = (Geometry::default(), Euler::new(1.0, 0.5, 0.1).rotation());
    /// let (truth, reading) = Sensor::new(&spec).unwrap().read(&wrist, &r);
    /// assert_eq!(truth, limb_lengths(&wrist, &r));
    /// assert_eq!(reading, Sensor::new(&spec).unwrap().read(&wrist, &r).1);
    /// assert!((reading - truth).amax() < 5e-5 && reading != truth);
    /// ```
    pub fn read(
        &mut self,
        wrist: &nswrist_geometry::Geometry,
        rotation: &nalgebra::Rotation3<f64>,
    ) -> (Vector2<f64>, Vector2<f64>) {
        let lengths = nswrist_kinematics::limb_lengths(wrist, rotation);
        let [o1, o2] = wrist.length_offsets();
        (
            lengths,
            self.read_lengths(&(lengths - Vector2::new(o1, o2))),
        )
    }

    /// The reading of the lengths `d` the encoders see, m: plus noise, quantised.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_sim::{Sensor, SensorSpec};
    /// // A 1 µm encoder rounds to the nearest micrometre.
    /// let spec = SensorSpec { quantization: 1e-6, ..SensorSpec::default() };
    /// let r = Sensor::new(&spec).unwrap().read_lengths(&Vector2::new(0.3536004, 0.2119996));
    /// assert!((r[0] - 0.353600).abs() < 1e-15 && (r[1] - 0.212000).abs() < 1e-15);
    /// ```
    pub fn read_lengths(&mut self, d: &Vector2<f64>) -> Vector2<f64> {
        let mut r = *d;
        if self.noise_std > 0.0 {
            let noise: [f64; 2] = [
                self.rng.sample(StandardNormal),
                self.rng.sample(StandardNormal),
            ];
            r += Vector2::from(noise) * self.noise_std;
        }
        if self.quantization > 0.0 {
            r = r.map(|x| (x / self.quantization).round() * self.quantization);
        }
        r
    }
}

/// The file form of the actuators (`[actuator]`, robot plant only).
///
/// ```
/// use nswrist_sim::{ActuatorSpec, Scenario};
/// let spec: ActuatorSpec = toml::from_str("stroke = [0.2, 0.5]\nmax_speed = 0.25").unwrap();
/// assert_eq!((spec.stroke, spec.max_speed, spec.lag), ([0.2, 0.5], 0.25, 0.0));
/// assert_eq!(Scenario::builtin("robot-smc").unwrap().actuator, ActuatorSpec::default());
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorSpec {
    /// Shortest and longest limb length, m.
    pub stroke: [f64; 2],
    /// Largest limb speed |ḋ_i|, m/s.
    pub max_speed: f64,
    /// How the limb-rate command is formed.
    pub command: RateCommand,
    /// The time constant of the first-order lag from the commanded to the actual limb
    /// rate, s (0: none).
    pub lag: f64,
    /// The samples between a command and its effect, 0 ..= 32.
    pub delay: usize,
    /// The largest change of the commanded rate, m/s² (0: none).
    pub rate_limit: f64,
    /// The drive-fault guard's tolerance, m a sample (0: no guard): while a limb's
    /// readings do not follow its command, the other limb is held
    /// ([`RobotCycle::with_drive_guard`](nswrist_control::RobotCycle::with_drive_guard)).
    pub guard: f64,
    /// Samples in a row over the guard's tolerance before it holds the drives.
    pub guard_after: u32,
}

impl Default for ActuatorSpec {
    /// A stroke of 0.15–0.60 m covers |α|, |β|, |γ| ≤ 1 rad on the default geometry
    /// (0.20–0.52 m); 1 m/s is well above what the paper's gains command. Ideal drives.
    fn default() -> Self {
        Self {
            stroke: [0.15, 0.60],
            max_speed: 1.0,
            command: RateCommand::Secant,
            lag: 0.0,
            delay: 0,
            rate_limit: 0.0,
            guard: 0.0,
            guard_after: 2,
        }
    }
}

impl ActuatorSpec {
    /// The actuators this table describes.
    ///
    /// # Errors
    /// [`SimError::InvalidSetting`] naming `actuator.stroke` (need 0 < min < max, finite)
    /// or [`SimError::InvalidParameter`] naming `actuator.max_speed` (need > 0).
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_sim::ActuatorSpec;
    /// // The default 0.15–0.60 m stroke holds the home lengths, 0.3536 m.
    /// let actuators = ActuatorSpec::default().actuators().unwrap();
    /// assert!(actuators.within_stroke(&Vector2::new(0.3536, 0.3536)));
    /// assert!(!actuators.within_stroke(&Vector2::new(0.3536, 0.7)));
    /// let reversed = ActuatorSpec { stroke: [0.6, 0.15], ..ActuatorSpec::default() };
    /// assert_eq!(reversed.actuators().unwrap_err().key().as_deref(), Some("actuator.stroke"));
    /// ```
    pub fn actuators(&self) -> Result<Actuators, SimError> {
        Actuators::new(self.stroke, self.max_speed).map_err(|e| match e {
            ControlError::InvalidStroke { min, max } => SimError::InvalidSetting {
                parameter: "actuator.stroke".into(),
                value: format!("[{}, {}]", Sig(min), Sig(max)),
                reason: "must be [min, max] with 0 < min < max, m".into(),
            },
            _ => SimError::InvalidParameter {
                parameter: "actuator.max_speed".into(),
                value: self.max_speed,
                reason: "must be finite and positive",
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantization_and_noise() {
        let mut s = Sensor::new(&SensorSpec {
            quantization: 1e-6,
            noise_std: 0.0,
            ..SensorSpec::default()
        })
        .unwrap();
        let r = s.read_lengths(&Vector2::new(0.3536004, 0.2));
        assert!((r[0] - 0.353600).abs() < 1e-15);

        let spec = SensorSpec {
            noise_std: 1e-5,
            seed: 3,
            ..SensorSpec::default()
        };
        let mut a = Sensor::new(&spec).unwrap();
        let mut b = Sensor::new(&spec).unwrap();
        let n = 20_000;
        let (mut sum, mut sum2) = (0.0, 0.0);
        for _ in 0..n {
            let ra = a.read_lengths(&Vector2::new(0.3, 0.3));
            assert_eq!(ra, b.read_lengths(&Vector2::new(0.3, 0.3)));
            for e in (ra - Vector2::new(0.3, 0.3)).iter() {
                sum += e;
                sum2 += e * e;
            }
        }
        let std = (sum2 / (2 * n) as f64).sqrt();
        assert!((std - 1e-5).abs() < 3e-7, "std {std}");
        assert!((sum / (2 * n) as f64).abs() < 3e-7);
    }

    #[test]
    fn refuses_bad_specs() {
        let e = ActuatorSpec {
            stroke: [0.5, 0.2],
            ..ActuatorSpec::default()
        }
        .actuators()
        .unwrap_err();
        assert!(e.to_string().contains("actuator.stroke"));
        let e = ActuatorSpec {
            max_speed: -1.0,
            ..ActuatorSpec::default()
        }
        .actuators()
        .unwrap_err();
        assert_eq!(e.key().as_deref(), Some("actuator.max_speed"));
        let e = Sensor::new(&SensorSpec {
            noise_std: -1.0,
            ..SensorSpec::default()
        })
        .unwrap_err();
        assert!(e.to_string().contains("sensor.noise_std"));
    }
}

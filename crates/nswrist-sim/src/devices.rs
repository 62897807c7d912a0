//! The robot plant's limb sensors and actuators.

use nalgebra::Vector2;
use nswrist_control::RateCommand;
use nswrist_kinematics::FkMethod;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use nswrist_geometry::Sig;

use crate::SimError;
use rand::Rng;
use rand_distr::StandardNormal;

/// The file form of the limb sensors (`[sensor]`, robot plant only).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSpec {
    /// The forward-kinematics method that turns lengths into the estimate (`screw` or
    /// `magnus`, the default).
    pub fk: FkMethod,
    /// Resolution of the length readings, m (0: none).
    pub quantization: f64,
    /// Standard deviation of additive Gaussian reading noise, m (0: none).
    pub noise_std: f64,
    /// Seed of the noise stream.
    pub seed: u64,
}

impl Default for SensorSpec {
    fn default() -> Self {
        Self {
            fk: FkMethod::Magnus,
            quantization: 0.0,
            noise_std: 0.0,
            seed: 0,
        }
    }
}

/// Limb-length sensors: true length, plus seeded Gaussian noise, then quantised.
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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorSpec {
    /// Shortest and longest limb length, m.
    pub stroke: [f64; 2],
    /// Largest limb speed |ḋ_i|, m/s.
    pub max_speed: f64,
    /// How the limb-rate command is formed.
    pub command: RateCommand,
}

impl Default for ActuatorSpec {
    /// A stroke of 0.15–0.60 m covers |α|, |β|, |γ| ≤ 1 rad on the default geometry
    /// (0.20–0.52 m); 1 m/s is well above what the paper's gains command.
    fn default() -> Self {
        Self {
            stroke: [0.15, 0.60],
            max_speed: 1.0,
            command: RateCommand::Exact,
        }
    }
}

/// What the actuator limits did to one command.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Saturation {
    /// The speed limit scaled the command down.
    pub speed: bool,
    /// A stroke end cut the command of at least one limb.
    pub stroke: bool,
}

impl Saturation {
    /// True when any limit acted.
    pub fn any(self) -> bool {
        self.speed || self.stroke
    }
}

/// Prismatic actuators with a stroke and a speed limit, driven by rate commands held for
/// one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuators {
    stroke: [f64; 2],
    max_speed: f64,
}

impl Actuators {
    /// Validate a spec.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] naming `actuator.stroke` (need 0 < min < max, finite)
    /// or `actuator.max_speed` (need > 0).
    pub fn new(spec: &ActuatorSpec) -> Result<Self, SimError> {
        let [lo, hi] = spec.stroke;
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi) {
            return Err(SimError::InvalidSetting {
                parameter: "actuator.stroke".into(),
                value: format!("[{}, {}]", Sig(lo), Sig(hi)),
                reason: "must be [min, max] with 0 < min < max, m".into(),
            });
        }
        if !(spec.max_speed.is_finite() && spec.max_speed > 0.0) {
            return Err(SimError::InvalidParameter {
                parameter: "actuator.max_speed".into(),
                value: spec.max_speed,
                reason: "must be finite and positive",
            });
        }
        Ok(Self {
            stroke: spec.stroke,
            max_speed: spec.max_speed,
        })
    }

    /// The stroke [min, max], m.
    pub fn stroke(&self) -> [f64; 2] {
        self.stroke
    }

    /// True when both lengths lie within the stroke.
    pub fn within_stroke(&self, d: &Vector2<f64>) -> bool {
        d.iter()
            .all(|&x| x >= self.stroke[0] - 1e-12 && x <= self.stroke[1] + 1e-12)
    }

    /// Limit a rate command `rate` (m/s) given the current lengths `d` (m) and the hold
    /// time `ts` (s).
    ///
    /// The speed limit scales both limbs by one factor, so the direction of ω (which is
    /// linear in the limb rates) is kept and the platform stays on its nonholonomic path.
    /// The stroke limit then cuts each limb so that it stops at its stroke end within the
    /// sample.
    pub fn limit(
        &self,
        d: &Vector2<f64>,
        rate: &Vector2<f64>,
        ts: f64,
    ) -> (Vector2<f64>, Saturation) {
        let mut sat = Saturation::default();
        let mut r = *rate;
        let peak = r.amax();
        if peak > self.max_speed {
            r *= self.max_speed / peak;
            sat.speed = true;
        }
        for i in 0..2 {
            let next = d[i] + r[i] * ts;
            if next > self.stroke[1] {
                r[i] = ((self.stroke[1] - d[i]) / ts).max(0.0);
                sat.stroke = true;
            } else if next < self.stroke[0] {
                r[i] = ((self.stroke[0] - d[i]) / ts).min(0.0);
                sat.stroke = true;
            }
        }
        (r, sat)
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
    fn speed_limit_keeps_direction_and_stroke_stops_limbs() {
        let act = Actuators::new(&ActuatorSpec {
            stroke: [0.2, 0.5],
            max_speed: 0.1,
            ..ActuatorSpec::default()
        })
        .unwrap();
        let (r, sat) = act.limit(&Vector2::new(0.3, 0.3), &Vector2::new(0.4, -0.2), 1e-3);
        assert!(sat.speed && !sat.stroke);
        assert!((r - Vector2::new(0.1, -0.05)).norm() < 1e-15);
        let (r, sat) = act.limit(&Vector2::new(0.49995, 0.3), &Vector2::new(0.1, 0.0), 1e-3);
        assert!(sat.stroke);
        assert!((0.49995 + r[0] * 1e-3 - 0.5).abs() < 1e-15);
    }

    #[test]
    fn refuses_bad_specs() {
        let e = Actuators::new(&ActuatorSpec {
            stroke: [0.5, 0.2],
            ..ActuatorSpec::default()
        })
        .unwrap_err();
        assert!(e.to_string().contains("actuator.stroke"));
        let e = Sensor::new(&SensorSpec {
            noise_std: -1.0,
            ..SensorSpec::default()
        })
        .unwrap_err();
        assert!(e.to_string().contains("sensor.noise_std"));
    }
}

//! Disturbances on v2: β̇ = v2 + d(t) (design notes; the paper's Section VI).

use nswrist_model::Sinusoid;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::SimError;

/// Number of sinusoids summed by the `random` disturbance.
pub const RANDOM_COMPONENTS: usize = 8;

/// The file form of a disturbance (`[disturbance]` table, keyed by `kind`).
///
/// ```
/// use nswrist_sim::{DisturbanceSpec, Scenario};
/// // Section VI's 0.2 sin(1 rad/s · t) on v2.
/// let text = "kind = 'sine'\namplitude = 0.2\nfrequency = 1.0";
/// let d: DisturbanceSpec = toml::from_str(text).unwrap();
/// assert_eq!(d, Scenario::builtin("paper-smc").unwrap().disturbance);
/// // A scenario refuses a key its kind does not read.
/// let set = [("disturbance.kind", "none"), ("disturbance.value", "1.0")];
/// let set = set.map(|(k, v)| (k.to_string(), v.to_string()));
/// let e = Scenario::load("paper-smc", &set).unwrap_err();
/// assert_eq!(e.key().as_deref(), Some("disturbance.value"), "{e}");
/// ```
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum DisturbanceSpec {
    /// d(t) = 0.
    #[default]
    None,
    /// d(t) = amplitude · sin(frequency · t + phase); rad/s, rad/s, rad.
    Sine {
        /// Amplitude, rad/s.
        amplitude: f64,
        /// Angular frequency, rad/s.
        frequency: f64,
        /// Phase, rad.
        #[serde(default)]
        phase: f64,
    },
    /// d(t) = value, rad/s.
    Constant {
        /// The constant value, rad/s.
        value: f64,
    },
    /// A seeded, bounded, band-limited signal: a sum of [`RANDOM_COMPONENTS`] sinusoids
    /// with random frequencies in (0, bandwidth], random phases and weights whose
    /// magnitudes add up to `amplitude`, so |d(t)| ≤ amplitude for all t.
    Random {
        /// The bound on |d(t)|, rad/s.
        amplitude: f64,
        /// The highest frequency present, rad/s.
        bandwidth: f64,
        /// Seed of the signal.
        seed: u64,
    },
}

impl DisturbanceSpec {
    /// Every `kind`.
    pub const KINDS: [&'static str; 4] = ["none", "sine", "constant", "random"];

    /// The disturbance of `kind` with its defaults: the paper's bound 0.2 rad/s, at
    /// 1 rad/s for the sine and a 5 rad/s bandwidth for the random signal.
    ///
    /// ```
    /// use nswrist_sim::{Disturbance, DisturbanceSpec};
    /// for kind in DisturbanceSpec::KINDS {
    ///     let d = Disturbance::new(&DisturbanceSpec::default_for(kind).unwrap()).unwrap();
    ///     assert!(d.bound() == 0.0 || d.bound() == 0.2, "{kind}");
    /// }
    /// assert_eq!(DisturbanceSpec::default_for("gust"), None);
    /// ```
    pub fn default_for(kind: &str) -> Option<Self> {
        Some(match kind {
            "none" => Self::None,
            "sine" => Self::Sine {
                amplitude: 0.2,
                frequency: 1.0,
                phase: 0.0,
            },
            "constant" => Self::Constant { value: 0.2 },
            "random" => Self::Random {
                amplitude: 0.2,
                bandwidth: 5.0,
                seed: 0,
            },
            _ => return None,
        })
    }
}

/// A disturbance ready to evaluate: d(t) in rad/s on β̇.
///
/// ```
/// use nswrist_sim::{Disturbance, DisturbanceSpec};
/// let d = Disturbance::new(&DisturbanceSpec::default_for("sine").unwrap()).unwrap();
/// // 0.2 sin t peaks at t = π/2.
/// assert!((d.at(std::f64::consts::FRAC_PI_2) - 0.2).abs() < 1e-16 && d.bound() == 0.2);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Disturbance {
    /// The sinusoids, plus a constant offset.
    components: [Sinusoid; RANDOM_COMPONENTS],
    count: usize,
    offset: f64,
    bound: f64,
}

impl Disturbance {
    /// Validate a spec and build the signal.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a non-finite or negative amplitude, a non-finite
    /// frequency or phase, or a non-positive bandwidth.
    ///
    /// ```
    /// use nswrist_sim::{Disturbance, DisturbanceSpec};
    /// let spec = DisturbanceSpec::Random { amplitude: 0.2, bandwidth: 0.0, seed: 1 };
    /// let e = Disturbance::new(&spec).unwrap_err();
    /// assert_eq!(e.key().as_deref(), Some("disturbance.bandwidth"));
    /// ```
    pub fn new(spec: &DisturbanceSpec) -> Result<Self, SimError> {
        let mut d = Self {
            components: [Sinusoid::default(); RANDOM_COMPONENTS],
            count: 0,
            offset: 0.0,
            bound: 0.0,
        };
        match *spec {
            DisturbanceSpec::None => {}
            DisturbanceSpec::Sine {
                amplitude,
                frequency,
                phase,
            } => {
                check_amplitude(amplitude)?;
                finite("disturbance.frequency", frequency)?;
                finite("disturbance.phase", phase)?;
                d.components[0] = Sinusoid::new(amplitude, frequency, phase);
                d.count = 1;
                d.bound = amplitude;
            }
            DisturbanceSpec::Constant { value } => {
                finite("disturbance.value", value)?;
                d.offset = value;
                d.bound = value.abs();
            }
            DisturbanceSpec::Random {
                amplitude,
                bandwidth,
                seed,
            } => {
                check_amplitude(amplitude)?;
                if !(bandwidth.is_finite() && bandwidth > 0.0) {
                    return Err(SimError::InvalidParameter {
                        parameter: "disturbance.bandwidth".into(),
                        value: bandwidth,
                        reason: "must be finite and positive",
                    });
                }
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                let mut weights = [0.0; RANDOM_COMPONENTS];
                for w in &mut weights {
                    *w = 0.1 + rng.random::<f64>();
                }
                let total: f64 = weights.iter().sum();
                for (c, w) in d.components.iter_mut().zip(weights) {
                    let frequency = bandwidth * (1.0 - rng.random::<f64>()); // in (0, bandwidth]
                    let phase = std::f64::consts::TAU * rng.random::<f64>();
                    *c = Sinusoid::new(amplitude * w / total, frequency, phase);
                }
                d.count = RANDOM_COMPONENTS;
                d.bound = amplitude;
            }
        }
        Ok(d)
    }

    /// d(t) in rad/s.
    ///
    /// ```
    /// use nswrist_sim::{Disturbance, DisturbanceSpec};
    /// let d = Disturbance::new(&DisturbanceSpec::Constant { value: -0.1 }).unwrap();
    /// assert_eq!((d.at(0.0), d.at(7.5)), (-0.1, -0.1));
    /// ```
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        let mut d = self.offset;
        for s in &self.components[..self.count] {
            d += s.at(t);
        }
        d
    }

    /// Fill `out[j]` with d(t0 + j·step) for every j, rad/s.
    ///
    /// One `sin_cos` pair per sinusoid, then exact angle-addition steps: over the few
    /// points of one sample the round-off stays at a few ulps, and each call starts afresh
    /// from t0, so nothing accumulates along a run.
    ///
    /// ```
    /// use nswrist_sim::{Disturbance, DisturbanceSpec};
    /// // The three stage times of one RK4 step of 1 ms at t = 2 s.
    /// let d = Disturbance::new(&DisturbanceSpec::default_for("random").unwrap()).unwrap();
    /// let mut out = [0.0; 3];
    /// d.fill(2.0, 0.5e-3, &mut out);
    /// for (j, x) in out.iter().enumerate() {
    ///     assert!((x - d.at(2.0 + j as f64 * 0.5e-3)).abs() < 1e-15);
    /// }
    /// ```
    #[inline]
    pub fn fill(&self, t0: f64, step: f64, out: &mut [f64]) {
        out.fill(self.offset);
        for &Sinusoid {
            amplitude: a,
            frequency: w,
            phase: p,
        } in &self.components[..self.count]
        {
            let (mut s, mut c) = (w * t0 + p).sin_cos();
            let (sd, cd) = (w * step).sin_cos();
            for d in out.iter_mut() {
                *d += a * s;
                (s, c) = (s * cd + c * sd, c * cd - s * sd);
            }
        }
    }

    /// The sinusoids (amplitude, angular frequency, phase) and the constant offset of
    /// d(t) = offset + Σ a sin(ω t + φ): what the exact-hold integrator integrates in
    /// closed form.
    pub(crate) fn parts(&self) -> (&[Sinusoid], f64) {
        (&self.components[..self.count], self.offset)
    }

    /// A bound on |d(t)| over all t, rad/s.
    ///
    /// ```
    /// use nswrist_sim::{Disturbance, DisturbanceSpec};
    /// // The random signal's weights add up to its amplitude: |d| ≤ 0.2 at every t.
    /// let spec = DisturbanceSpec::Random { amplitude: 0.2, bandwidth: 5.0, seed: 42 };
    /// let d = Disturbance::new(&spec).unwrap();
    /// assert_eq!(d.bound(), 0.2);
    /// assert!((0..2000).all(|i| d.at(i as f64 * 0.01).abs() <= d.bound()));
    /// ```
    pub fn bound(&self) -> f64 {
        self.bound
    }
}

fn check_amplitude(a: f64) -> Result<(), SimError> {
    if a.is_finite() && a >= 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidParameter {
            parameter: "disturbance.amplitude".into(),
            value: a,
            reason: "must be finite and not negative",
        })
    }
}

fn finite(parameter: &str, v: f64) -> Result<(), SimError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(SimError::InvalidParameter {
            parameter: parameter.into(),
            value: v,
            reason: "must be finite",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sine_matches_formula() {
        let d = Disturbance::new(&DisturbanceSpec::Sine {
            amplitude: 0.2,
            frequency: 1.0,
            phase: 0.3,
        })
        .unwrap();
        for t in [0.0, 0.7, 13.1] {
            assert!((d.at(t) - 0.2 * (t + 0.3).sin()).abs() < 1e-16);
        }
    }

    #[test]
    fn fill_matches_pointwise_evaluation() {
        let d = Disturbance::new(&DisturbanceSpec::Random {
            amplitude: 0.3,
            bandwidth: 5.0,
            seed: 11,
        })
        .unwrap();
        let mut out = [0.0; 9];
        d.fill(13.7, 1.25e-4, &mut out);
        for (j, v) in out.iter().enumerate() {
            assert!((v - d.at(13.7 + j as f64 * 1.25e-4)).abs() < 1e-15);
        }
    }

    #[test]
    fn random_is_bounded_seeded_and_band_limited() {
        let spec = DisturbanceSpec::Random {
            amplitude: 0.3,
            bandwidth: 2.0,
            seed: 7,
        };
        let a = Disturbance::new(&spec).unwrap();
        let b = Disturbance::new(&spec).unwrap();
        assert_eq!(a, b);
        let other = Disturbance::new(&DisturbanceSpec::Random {
            amplitude: 0.3,
            bandwidth: 2.0,
            seed: 8,
        })
        .unwrap();
        assert!((a.at(1.0) - other.at(1.0)).abs() > 1e-6);
        let peak = (0..100_000)
            .map(|k| a.at(k as f64 * 1e-3).abs())
            .fold(0.0, f64::max);
        assert!(peak <= 0.3 && peak > 0.05, "peak {peak}");
        assert!(
            a.components
                .iter()
                .all(|c| c.frequency > 0.0 && c.frequency <= 2.0)
        );
    }

    #[test]
    fn refuses_bad_values() {
        let e = Disturbance::new(&DisturbanceSpec::Sine {
            amplitude: -1.0,
            frequency: 1.0,
            phase: 0.0,
        })
        .unwrap_err();
        assert!(e.to_string().contains("disturbance.amplitude"), "{e}");
        let e = Disturbance::new(&DisturbanceSpec::Random {
            amplitude: 0.1,
            bandwidth: 0.0,
            seed: 1,
        })
        .unwrap_err();
        assert!(e.to_string().contains("disturbance.bandwidth"), "{e}");
    }
}

//! The limb actuators' limits, applied to every rate command before it is held.

use nalgebra::Vector2;

use crate::ControlError;

/// What the actuator limits did to one command.
///
/// ```
/// use nalgebra::Vector2;
/// use nswrist_control::{Actuators, Saturation};
/// let act = Actuators::new([0.15, 0.6], 1.0).unwrap();
/// // Limb 1 is 50 µm short of its stroke end: 0.1 m/s for 1 ms would pass it.
/// let (rates, sat) = act.limit(&Vector2::new(0.59995, 0.35), &Vector2::new(0.1, 0.0), 1e-3);
/// assert_eq!(sat, Saturation { speed: false, stroke: true });
/// assert!((rates[0] - 0.05).abs() < 1e-9); // it stops at 0.6 m
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Saturation {
    /// The speed limit scaled the command down.
    pub speed: bool,
    /// A stroke end cut the command of at least one limb.
    pub stroke: bool,
}

impl Saturation {
    /// True when any limit acted.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_control::Actuators;
    /// let act = Actuators::new([0.15, 0.6], 1.0).unwrap();
    /// // 0.05 m/s from mid-stroke is within both limits: the command passes unchanged.
    /// let command = Vector2::new(0.05, -0.02);
    /// let (rates, sat) = act.limit(&Vector2::new(0.35, 0.35), &command, 1e-3);
    /// assert!(!sat.any());
    /// assert_eq!(rates, command);
    /// ```
    pub fn any(self) -> bool {
        self.speed || self.stroke
    }
}

/// Prismatic actuators with a stroke and a speed limit, driven by rate commands held for
/// one sample.
///
/// ```
/// use nalgebra::Vector2;
/// use nswrist_control::Actuators;
/// let act = Actuators::new([0.2, 0.5], 0.1).unwrap();
/// // 0.4 m/s is above the limit: both limbs scale by 1/4, the direction is kept.
/// let (rates, saturation) = act.limit(&Vector2::new(0.3, 0.3), &Vector2::new(0.4, -0.2), 1e-3);
/// assert!(saturation.speed && !saturation.stroke);
/// assert!((rates - Vector2::new(0.1, -0.05)).amax() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuators {
    stroke: [f64; 2],
    max_speed: f64,
}

impl Actuators {
    /// Actuators with the stroke [min, max] (m) and the speed limit `max_speed` (m/s).
    ///
    /// # Errors
    /// [`ControlError::InvalidStroke`] unless 0 < min < max, both finite;
    /// [`ControlError::InvalidParameter`] (`max_speed`) unless finite and positive.
    ///
    /// ```
    /// use nswrist_control::{Actuators, ControlError};
    /// // A 0.15–0.60 m stroke at 1 m/s.
    /// assert!(Actuators::new([0.15, 0.6], 1.0).is_ok());
    /// let e = Actuators::new([0.6, 0.15], 1.0).unwrap_err();
    /// assert_eq!(e, ControlError::InvalidStroke { min: 0.6, max: 0.15 });
    /// let e = Actuators::new([0.15, 0.6], 0.0).unwrap_err();
    /// assert_eq!(e.parameter(), Some("max_speed"));
    /// ```
    pub fn new(stroke: [f64; 2], max_speed: f64) -> Result<Self, ControlError> {
        let [min, max] = stroke;
        if !(min.is_finite() && max.is_finite() && min > 0.0 && min < max) {
            return Err(ControlError::InvalidStroke { min, max });
        }
        if !(max_speed.is_finite() && max_speed > 0.0) {
            return Err(ControlError::InvalidParameter {
                parameter: "max_speed",
                value: max_speed,
                reason: "must be finite and positive",
            });
        }
        Ok(Self { stroke, max_speed })
    }

    /// The stroke [min, max], m.
    ///
    /// ```
    /// use nswrist_control::Actuators;
    /// use nswrist_geometry::Geometry;
    /// let act = Actuators::new([0.15, 0.6], 1.0).unwrap();
    /// let [min, max] = act.stroke();
    /// // The default layout's limbs are 0.3536 m long at home, inside the stroke.
    /// let g = Geometry::default();
    /// let home = (g.platform_joint(0) - g.base_joint(0)).norm();
    /// assert!(min < home && home < max && (home - 0.3536).abs() < 1e-4);
    /// ```
    pub fn stroke(&self) -> [f64; 2] {
        self.stroke
    }

    /// The speed limit, m/s.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_control::Actuators;
    /// let act = Actuators::new([0.15, 0.6], 0.1).unwrap();
    /// // A limited command has its fastest limb at the limit exactly.
    /// let (rates, _) = act.limit(&Vector2::new(0.35, 0.35), &Vector2::new(0.3, -0.6), 1e-3);
    /// assert!((rates.amax() - act.max_speed()).abs() < 1e-15);
    /// ```
    pub fn max_speed(&self) -> f64 {
        self.max_speed
    }

    /// True when both lengths lie within the stroke.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_control::Actuators;
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_kinematics::limb_lengths;
    /// let act = Actuators::new([0.15, 0.6], 1.0).unwrap();
    /// // The paper's start (1, 0.5, 0.1) is within a 0.15–0.60 m stroke; a 0.1 m limb is not.
    /// let d = limb_lengths(&Geometry::default(), &Euler::new(1.0, 0.5, 0.1).rotation());
    /// assert!(act.within_stroke(&d));
    /// assert!(!act.within_stroke(&Vector2::new(0.1, d[1])));
    /// ```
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
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_control::Actuators;
    /// let (act, ts) = (Actuators::new([0.15, 0.6], 1.0).unwrap(), 1e-3);
    /// // Limb 2 is 20 µm above its lower end and commanded down at 0.5 m/s.
    /// let d = Vector2::new(0.35, 0.15002);
    /// let (rates, sat) = act.limit(&d, &Vector2::new(0.1, -0.5), ts);
    /// assert!(sat.stroke && !sat.speed);
    /// // It ends the sample on its stroke end; limb 1 keeps its command.
    /// assert!((d[1] + rates[1] * ts - 0.15).abs() < 1e-15 && rates[0] == 0.1);
    /// ```
    #[inline]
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
    fn speed_limit_keeps_direction_and_stroke_stops_limbs() {
        let act = Actuators::new([0.2, 0.5], 0.1).unwrap();
        let (r, sat) = act.limit(&Vector2::new(0.3, 0.3), &Vector2::new(0.4, -0.2), 1e-3);
        assert!(sat.speed && !sat.stroke);
        assert!((r - Vector2::new(0.1, -0.05)).norm() < 1e-15);
        let (r, sat) = act.limit(&Vector2::new(0.49995, 0.3), &Vector2::new(0.1, 0.0), 1e-3);
        assert!(sat.stroke && !sat.speed);
        assert!((0.49995 + r[0] * 1e-3 - 0.5).abs() < 1e-15);
        let (r, sat) = act.limit(&Vector2::new(0.3, 0.20005), &Vector2::new(0.0, -0.1), 1e-3);
        assert!(sat.stroke);
        assert!((0.20005 + r[1] * 1e-3 - 0.2).abs() < 1e-15);
        // Inside every limit the command passes unchanged.
        let (r, sat) = act.limit(&Vector2::new(0.3, 0.3), &Vector2::new(0.05, -0.02), 1e-3);
        assert!(!sat.any());
        assert_eq!(r, Vector2::new(0.05, -0.02));
        // 0.1 m/s for 1 ms from 0.45 m ends at 0.4501 m, well inside: no cut (the travel
        // is rate·Ts, 0.1 mm, not rate + Ts).
        let (r, sat) = act.limit(&Vector2::new(0.45, 0.25), &Vector2::new(0.1, -0.04), 1e-3);
        assert!(!sat.any());
        assert_eq!(r, Vector2::new(0.1, -0.04));
        // A limb at rest on either stroke end, not commanded past it, is not cut.
        let (r, sat) = act.limit(&Vector2::new(0.5, 0.2), &Vector2::zeros(), 1e-3);
        assert!(!sat.any());
        assert_eq!(r, Vector2::zeros());
    }

    #[test]
    fn any_limit_that_acted_is_reported() {
        let speed = Saturation {
            speed: true,
            stroke: false,
        };
        let stroke = Saturation {
            speed: false,
            stroke: true,
        };
        assert!(speed.any() && stroke.any());
        assert!(!Saturation::default().any());
        // The same from the limits: the speed alone, then a stroke end alone.
        let act = Actuators::new([0.2, 0.5], 0.1).unwrap();
        let (_, sat) = act.limit(&Vector2::new(0.3, 0.3), &Vector2::new(0.4, -0.2), 1e-3);
        assert_eq!(sat, speed);
        let (_, sat) = act.limit(&Vector2::new(0.49995, 0.3), &Vector2::new(0.1, 0.0), 1e-3);
        assert_eq!(sat, stroke);
    }

    #[test]
    fn refuses_bad_limits_by_name() {
        for stroke in [[0.5, 0.2], [0.0, 0.2], [0.2, f64::NAN], [0.2, 0.2]] {
            let e = Actuators::new(stroke, 1.0).unwrap_err();
            assert!(
                matches!(e, ControlError::InvalidStroke { .. }),
                "{stroke:?}"
            );
        }
        for speed in [0.0, -1.0, f64::INFINITY] {
            let e = Actuators::new([0.2, 0.5], speed).unwrap_err();
            assert_eq!(e.parameter(), Some("max_speed"));
        }
        let a = Actuators::new([0.2, 0.5], 1.0).unwrap();
        assert!(a.within_stroke(&Vector2::new(0.2, 0.5)));
        assert!(!a.within_stroke(&Vector2::new(0.19, 0.3)));
        assert_eq!((a.stroke(), a.max_speed()), ([0.2, 0.5], 1.0));
    }
}

//! Actuator limits along a plan: the limb lengths (IK, eq. 5) within a stroke and their
//! rates within a speed.

use nalgebra::Vector3;
use nswrist_geometry::Geometry;
use nswrist_model::angular_velocity;

use crate::PlanError;
use crate::plan::Reference;
use crate::sweep::Sweep;

/// The stroke and the speed limit of both limbs, with the joints they act between.
///
/// Copied out of a [`Geometry`] so that a [`Planner`](crate::Planner) stays `Copy`.
///
/// ```
/// use nswrist_geometry::Geometry;
/// use nswrist_plan::{LimbLimits, PlanError};
/// let limbs = LimbLimits::new(&Geometry::default(), [0.15, 0.6], 0.05).unwrap();
/// assert_eq!((limbs.stroke(), limbs.speed_max()), ([0.15, 0.6], 0.05));
/// let e = LimbLimits::new(&Geometry::default(), [0.6, 0.15], 0.05).unwrap_err();
/// assert!(matches!(e, PlanError::InvalidParameter { parameter: "stroke_max", .. }));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimbLimits {
    base: [Vector3<f64>; 2],
    platform: [Vector3<f64>; 2],
    stroke: [f64; 2],
    speed_max: f64,
}

impl LimbLimits {
    /// Limbs of `geometry` with lengths in `stroke` = [min, max] (m) and |ḋ| ≤ `speed_max`
    /// (m/s).
    ///
    /// # Errors
    /// [`PlanError::InvalidParameter`] naming `stroke_min`, `stroke_max` (not finite, or
    /// not 0 ≤ min < max) or `limb_speed_max` (not positive and finite).
    ///
    /// ```
    /// use nswrist_geometry::Geometry;
    /// use nswrist_plan::{LimbLimits, PlanError};
    /// let g = Geometry::default();
    /// assert!(LimbLimits::new(&g, [0.15, 0.6], 0.05).is_ok());
    /// let e = LimbLimits::new(&g, [0.15, 0.6], 0.0).unwrap_err();
    /// assert!(matches!(e, PlanError::InvalidParameter { parameter: "limb_speed_max", .. }));
    /// ```
    pub fn new(geometry: &Geometry, stroke: [f64; 2], speed_max: f64) -> Result<Self, PlanError> {
        let [lo, hi] = stroke;
        if !(lo.is_finite() && lo >= 0.0) {
            return Err(PlanError::InvalidParameter {
                parameter: "stroke_min",
                value: lo,
                reason: "must be finite and not negative",
            });
        }
        if !(hi.is_finite() && hi > lo) {
            return Err(PlanError::InvalidParameter {
                parameter: "stroke_max",
                value: hi,
                reason: "must be finite and above stroke_min",
            });
        }
        if !(speed_max.is_finite() && speed_max > 0.0) {
            return Err(PlanError::InvalidParameter {
                parameter: "limb_speed_max",
                value: speed_max,
                reason: "must be positive and finite",
            });
        }
        Ok(Self {
            base: *geometry.base_joints(),
            platform: *geometry.platform_joints(),
            stroke,
            speed_max,
        })
    }

    /// The stroke [min, max], m.
    ///
    /// ```
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_plan::{LimbLimits, PlanError, PlanLimits, Planner};
    /// // Both limbs are √0.125 = 0.354 m at home: a stroke from 0.36 m cannot reach it.
    /// let limbs = LimbLimits::new(&Geometry::default(), [0.36, 0.6], 0.05).unwrap();
    /// let planner = Planner::new(PlanLimits::default()).unwrap().with_limbs(limbs);
    /// let e = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 10.0).unwrap_err();
    /// let [stroke_min, stroke_max] = limbs.stroke();
    /// assert_eq!(e, PlanError::LimbStroke { stroke_min, stroke_max });
    /// ```
    pub const fn stroke(&self) -> [f64; 2] {
        self.stroke
    }

    /// The limit on |ḋ|, m/s.
    ///
    /// ```
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_plan::{LimbLimits, PlanLimits, Planner};
    /// let planner = Planner::new(PlanLimits::default()).unwrap();
    /// let (q0, home) = (Euler::new(1.0, 0.5, 0.1), Euler::ZERO);
    /// let shortest = |speed| {
    ///     let limbs = LimbLimits::new(&Geometry::default(), [0.15, 0.6], speed).unwrap();
    ///     assert_eq!(limbs.speed_max(), speed);
    ///     planner.with_limbs(limbs).shortest_duration(&q0, &home).unwrap()
    /// };
    /// // Where the limb speed binds, rates scale like 1/T: a 5× slower limb, a 5× longer plan.
    /// assert!((shortest(0.01) / shortest(0.05) - 5.0).abs() < 1e-9);
    /// ```
    pub const fn speed_max(&self) -> f64 {
        self.speed_max
    }

    /// Limb lengths d_i = |R·B_i − A_i| (eq. 5) and rates
    /// ḋ_i = (R·B_i − A_i)·(ω × R·B_i)/d_i, ω the base-frame angular velocity (eqs. 12, 15).
    ///
    /// ```
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_plan::{LimbLimits, PlanLimits, Planner};
    /// let limbs = LimbLimits::new(&Geometry::default(), [0.15, 0.6], 0.05).unwrap();
    /// let planner = Planner::new(PlanLimits::default()).unwrap();
    /// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 6.0).unwrap();
    /// // ḋ against a central difference of the lengths (eq. 5) along the plan.
    /// let (t, h) = (2.0, 1e-6);
    /// let (d_plus, _) = limbs.at(&plan.sample(t + h));
    /// let (d_minus, _) = limbs.at(&plan.sample(t - h));
    /// let (_, d_dot) = limbs.at(&plan.sample(t));
    /// assert!((d_dot[0] - (d_plus[0] - d_minus[0]) / (2.0 * h)).abs() < 1e-8);
    /// // At rest at the end: the home lengths √0.125 m, not moving.
    /// let (d, d_dot) = limbs.at(&plan.sample(6.0));
    /// assert!((d[1] - 0.125f64.sqrt()).abs() < 1e-12 && d_dot == [0.0, 0.0]);
    /// ```
    pub fn at(&self, r: &Reference) -> ([f64; 2], [f64; 2]) {
        let rot = r.euler.rotation();
        let w = angular_velocity(&r.euler, r.v);
        let mut d = [0.0; 2];
        let mut d_dot = [0.0; 2];
        for i in 0..2 {
            let p = rot * self.platform[i];
            let e = p - self.base[i];
            d[i] = e.norm();
            d_dot[i] = e.dot(&w.cross(&p)) / d[i];
        }
        (d, d_dot)
    }

    /// The largest |ḋ| of `sweep` run in unit time (the speed at duration T is this over T),
    /// and whether every length stays in the stroke; `n` samples per piece of the window.
    pub(crate) fn unit_peaks(&self, sweep: &Sweep, n: usize) -> (f64, bool) {
        let n = n.max(4);
        let r = sweep.ramp;
        let (mut speed, mut in_stroke) = (0.0f64, true);
        for (a, b) in [(0.0, r), (r, 1.0 - r), (1.0 - r, 1.0)] {
            if b <= a {
                continue;
            }
            let h = (b - a) / n as f64;
            for i in 0..=n {
                let (d, d_dot) = self.at(&sweep.unit(a + h * i as f64));
                for k in 0..2 {
                    speed = speed.max(d_dot[k].abs());
                    in_stroke &= d[k] >= self.stroke[0] && d[k] <= self.stroke[1];
                }
            }
        }
        (speed, in_stroke)
    }
}

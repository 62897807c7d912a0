//! The drive-fault guard of the [`RobotCycle`](crate::RobotCycle): it holds the drives
//! while a limb does not follow its command (a stuck limb, a drive that failed).
//!
//! # Residual
//! Over one sample the readings move by Δd = d_k − d_{k−1}; the model of the drives
//! ([`LimbDrive`]) says the limbs travel t over it. The one other motion of the
//! wrist's model is the disturbance on β̇ (ω_d = d·(−sin γ, cos γ, 0), eqs. 13 and 15),
//! which moves the lengths along w = J·(−sin γ, cos γ, 0) (eq. 9) by an unknown amount.
//! The part of the mismatch m = Δd − t across w,
//!
//! ```text
//! r = (w × m) / |w|        (the 2-D cross product w_1 m_2 − w_2 m_1), m,
//! ```
//!
//! is zero up to the readings' noise whatever the disturbance: a parity-space residual
//! (Chow & Willsky, *Analytical redundancy and the design of robust failure detection
//! systems*, IEEE TAC 29(7), 1984). A limb i that did not move leaves m = −t_i·e_i + a·w,
//! so r = −t_i·(w × e_i)/|w|. w is taken at the estimate of the sample's start: its change
//! over a sample is O(Ts²), far below the quantum of the encoders.
//!
//! # Reaction
//! A sample whose |r| passes `tolerance` is a drive fault of limb i when the hypothesis
//! "limb i did not move" explains it: adding back t_i leaves |r| within `tolerance`.
//! After `trip_after` such samples in a row of the same limb the guard trips. A residual
//! that no limb at rest explains (a reading's outlier and its jump back, a jump of an
//! encoder) is no drive fault, and the count restarts: the default `trip_after = 2`
//! also lets one outlier that happens to look like a limb at rest pass. The sign of r
//! carries no evidence, since a sliding-mode law's command changes sign from one sample
//! to the next. Until the guard clears, the other limb is held at zero while the failed
//! one keeps the law's command, a probe: its next readings say whether it moves again,
//! and a limb held at zero cannot turn the platform about the wrong axis on its own. The
//! guard clears at the first sample whose residual is back within `tolerance`.
//!
//! Limits: the readings must be of this sample (no sensor delay), and the drives'
//! model must be the drives': a lag, delay or rate limit left out of it is a mismatch
//! the guard sees as a fault. A limb whose modelled travel is within `tolerance` (a rate
//! limiter averaging a chattering command to a few mm/s) cannot be seen stuck.

use nalgebra::{Rotation3, Vector2, Vector3};
use nswrist_geometry::Geometry;
use nswrist_kinematics::Jacobian;

use crate::ControlError;
use crate::drive::{DriveParams, LimbDrive};

/// The parameters of the drive-fault guard ([`RobotCycle::with_drive_guard`]).
///
/// [`RobotCycle::with_drive_guard`]: crate::RobotCycle::with_drive_guard
///
/// ```
/// use nswrist_control::DriveGuardParams;
/// // 10 µm a sample: ten encoder quanta of 1 µm.
/// let p = DriveGuardParams { tolerance: 1e-5, ..DriveGuardParams::default() };
/// assert!(p.validate().is_ok());
/// let off = DriveGuardParams { tolerance: 0.0, ..p };
/// assert_eq!(off.validate().unwrap_err().parameter(), Some("tolerance"));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveGuardParams {
    /// The residual above which a sample's readings do not follow the drives, m; finite
    /// and > 0. Above the readings' noise (twice the quantum, plus 3σ of the noise).
    pub tolerance: f64,
    /// Samples in a row over `tolerance`, each explained by the same limb at rest,
    /// before the guard trips, 1 ..= 1000.
    pub trip_after: u32,
    /// The model of the drives that the readings are compared with.
    pub drive: DriveParams,
}

impl Default for DriveGuardParams {
    fn default() -> Self {
        Self {
            tolerance: 1e-5,
            trip_after: 2,
            drive: DriveParams::default(),
        }
    }
}

impl DriveGuardParams {
    /// Check every field.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] naming `tolerance`, `trip_after`, or a field of
    /// the drives' model.
    ///
    /// ```
    /// use nswrist_control::DriveGuardParams;
    /// let never = DriveGuardParams { trip_after: 0, ..DriveGuardParams::default() };
    /// assert_eq!(never.validate().unwrap_err().parameter(), Some("trip_after"));
    /// ```
    pub fn validate(&self) -> Result<(), ControlError> {
        crate::error::positive("tolerance", self.tolerance)?;
        if !(1..=1000).contains(&self.trip_after) {
            return Err(ControlError::InvalidParameter {
                parameter: "trip_after",
                value: f64::from(self.trip_after),
                reason: "must be 1 ..= 1000 samples",
            });
        }
        self.drive.validate()
    }
}

/// What the drive-fault guard saw at a sample ([`LimbCommand::drive`]).
///
/// [`LimbCommand::drive`]: crate::LimbCommand::drive
///
/// ```
/// use nswrist_control::DriveStatus;
/// // Without a guard, or with the drives following: nothing held.
/// let s = DriveStatus::default();
/// assert!(!s.fault && s.limb == 0 && s.residual == 0.0);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriveStatus {
    /// The guard holds the drives this sample: a limb did not follow its command.
    pub fault: bool,
    /// The limb judged to have failed, 1 or 2; 0 when none is.
    pub limb: u8,
    /// This sample's residual r, m (0 without a guard or without two readings in a row).
    pub residual: f64,
    /// Samples in a row, this one included, that the guard has held the drives.
    pub held_for: u32,
}

/// The guard's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct DriveGuard {
    params: DriveGuardParams,
    drive: LimbDrive,
    sample_time: f64,
    /// The last readings, NaN when missing or before the first sample.
    last_reading: Vector2<f64>,
    /// The limbs' travel over the sample since, by the drives' model, m.
    travel: Vector2<f64>,
    /// The direction w of the disturbance in the lengths, at the last sample's estimate.
    disturbance: Vector2<f64>,
    /// Samples in a row that limb `suspect` at rest explains.
    over: u32,
    suspect: Option<usize>,
    /// The limb judged failed while tripped, 0 or 1.
    failed: Option<usize>,
    held_for: u32,
}

impl DriveGuard {
    pub fn new(params: DriveGuardParams, sample_time: f64) -> Result<Self, ControlError> {
        params.validate()?;
        Ok(Self {
            params,
            drive: LimbDrive::new(params.drive, sample_time)?,
            sample_time,
            last_reading: Vector2::repeat(f64::NAN),
            travel: Vector2::zeros(),
            disturbance: Vector2::zeros(),
            over: 0,
            suspect: None,
            failed: None,
            held_for: 0,
        })
    }

    /// Compare this sample's `readings` with the travel the drives were commanded.
    pub fn observe(&mut self, readings: &Vector2<f64>) -> DriveStatus {
        let last = core::mem::replace(&mut self.last_reading, *readings);
        let mut residual = 0.0;
        let w = self.disturbance;
        let norm = w.norm();
        if last.iter().chain(readings.iter()).all(|x| x.is_finite()) && norm > 0.0 {
            let m = (readings - last) - self.travel;
            let across = |m: Vector2<f64>| (w[0] * m[1] - w[1] * m[0]) / norm;
            residual = across(m);
            if residual.abs() > self.params.tolerance {
                // "Limb i did not move": add back its travel.
                let if_at_rest = |i: usize| {
                    across(m + Vector2::from_fn(|j, _| if i == j { self.travel[j] } else { 0.0 }))
                        .abs()
                };
                let (r0, r1) = (if_at_rest(0), if_at_rest(1));
                let tolerance = self.params.tolerance;
                let culprit = match (r0 <= tolerance, r1 <= tolerance) {
                    (true, true) => Some(usize::from(r1 < r0)),
                    (true, false) => Some(0),
                    (false, true) => Some(1),
                    (false, false) => None,
                };
                match culprit {
                    Some(i) if self.suspect == Some(i) => self.over += 1,
                    Some(_) => self.over = 1,
                    None => self.over = 0,
                }
                self.suspect = culprit;
                if self.over >= self.params.trip_after {
                    self.failed = culprit;
                }
            } else {
                self.over = 0;
                self.suspect = None;
                self.failed = None;
            }
        }
        self.held_for = if self.failed.is_some() {
            self.held_for + 1
        } else {
            0
        };
        DriveStatus {
            fault: self.failed.is_some(),
            limb: self.failed.map_or(0, |i| i as u8 + 1),
            residual,
            held_for: self.held_for,
        }
    }

    /// The rates to hold while tripped: the failed limb's command (the probe), the
    /// other at zero.
    pub fn hold(&self, rates: &Vector2<f64>) -> Vector2<f64> {
        match self.failed {
            None => *rates,
            Some(i) => Vector2::from_fn(|j, _| if i == j { rates[j] } else { 0.0 }),
        }
    }

    /// The rates the limbs are believed to move at: the failed limb at rest.
    pub fn believed(&self, held: &Vector2<f64>) -> Vector2<f64> {
        match self.failed {
            Some(i) => Vector2::from_fn(|j, _| if i == j { 0.0 } else { held[j] }),
            None => *held,
        }
    }

    /// Take the rates held until the next sample, and the estimate `rotation` (on
    /// `geometry`) the sample starts from.
    pub fn commanded(
        &mut self,
        held: &Vector2<f64>,
        geometry: &Geometry,
        rotation: &Rotation3<f64>,
    ) {
        self.travel = self.drive.advance(held).travel(self.sample_time);
        // cos β·(cos γ, sin γ) = (r11, r21), and cos β > 0 in the workspace.
        let r = rotation.matrix();
        let direction = Vector3::new(-r[(1, 0)], r[(0, 0)], 0.0);
        self.disturbance = Jacobian::at(geometry, rotation).limb_rates(&direction);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nswrist_geometry::Euler;
    use nswrist_kinematics::limb_lengths;

    /// The test pose, its lengths, and `guard` after its first readings there.
    fn started(mut guard: DriveGuard) -> (Geometry, Euler, Vector2<f64>, DriveGuard) {
        let g = Geometry::default();
        let q = Euler::new(0.4, 0.3, -0.2);
        let d0 = limb_lengths(&g, &q.rotation());
        guard.observe(&d0);
        (g, q, d0, guard)
    }

    /// A guard that trips at the first residual over the tolerance.
    fn guard() -> DriveGuard {
        let params = DriveGuardParams {
            trip_after: 1,
            ..DriveGuardParams::default()
        };
        DriveGuard::new(params, 1e-3).unwrap()
    }

    /// The disturbance's direction in the lengths, by a central difference of eq. 5 along
    /// β̇ (the disturbance of eq. 15 turns β alone).
    #[test]
    fn the_disturbance_direction_is_the_lengths_derivative_along_beta() {
        let g = Geometry::default();
        let q = Euler::new(0.4, 0.3, -0.2);
        let mut guard = guard();
        guard.commanded(&Vector2::zeros(), &g, &q.rotation());
        let h = 1e-6;
        let plus = limb_lengths(&g, &Euler::new(q.alpha, q.beta + h, q.gamma).rotation());
        let minus = limb_lengths(&g, &Euler::new(q.alpha, q.beta - h, q.gamma).rotation());
        let fd = (plus - minus) / (2.0 * h);
        // ω_d = (−sin γ, cos γ, 0) for β̇ = 1 is cos β times the w direction taken.
        let w = guard.disturbance * (1.0 / q.beta.cos());
        assert!((w - fd).amax() < 1e-8, "{w} vs {fd}");
    }

    /// Readings moved by the commanded travel plus any motion along β leave no residual;
    /// a limb at rest leaves t_i·(w × e_i)/|w| and is the one judged failed.
    #[test]
    fn a_beta_motion_passes_and_a_limb_at_rest_trips() {
        let g = Geometry::default();
        let q = Euler::new(0.4, 0.3, -0.2);
        let d0 = limb_lengths(&g, &q.rotation());
        let rates = Vector2::new(0.05, -0.03);
        for (stuck, beta_step) in [(None, 0.0), (None, 2e-3), (Some(0), 1e-3), (Some(1), -1e-3)] {
            let mut guard = guard();
            assert_eq!(guard.observe(&d0), DriveStatus::default());
            guard.commanded(&rates, &g, &q.rotation());
            let moved = Euler::new(q.alpha, q.beta + beta_step, q.gamma);
            let mut d1 = limb_lengths(&g, &moved.rotation()) + rates * 1e-3;
            if let Some(i) = stuck {
                d1[i] -= rates[i] * 1e-3;
            }
            let s = guard.observe(&d1);
            match stuck {
                // O(step²) of the chord against the tangent: far under 1 µm.
                None => assert!(!s.fault && s.residual.abs() < 1e-6, "{s:?}"),
                Some(i) => {
                    assert!(s.fault && s.limb == i as u8 + 1, "{s:?}");
                    let w = guard_direction(&g, &q);
                    let e = Vector2::from_fn(|j, _| if j == i { 1.0 } else { 0.0 });
                    let expected = -rates[i] * 1e-3 * (w[0] * e[1] - w[1] * e[0]) / w.norm();
                    assert!(
                        (s.residual - expected).abs() < 1e-6,
                        "{} vs {expected}",
                        s.residual
                    );
                    assert!(s.residual.abs() > 1e-5);
                }
            }
        }
    }

    fn guard_direction(g: &Geometry, q: &Euler) -> Vector2<f64> {
        let mut guard = guard();
        guard.commanded(&Vector2::zeros(), g, &q.rotation());
        guard.disturbance
    }

    /// Tripped: the failed limb probes, the other is held; the guard clears when the
    /// probe moves the readings as commanded.
    #[test]
    fn the_probe_holds_the_other_limb_and_clears_when_it_moves() {
        let (g, q, d0, mut guard) = started(guard());
        let rates = Vector2::new(0.05, -0.03);
        guard.commanded(&rates, &g, &q.rotation());
        let d1 = d0 + Vector2::new(0.0, rates[1] * 1e-3);
        assert_eq!(guard.observe(&d1).limb, 1);
        let probe = guard.hold(&rates);
        assert_eq!(probe, Vector2::new(rates[0], 0.0));
        assert_eq!(guard.believed(&probe), Vector2::zeros());
        // Still stuck: held again, and counted.
        guard.commanded(&probe, &g, &q.rotation());
        let s = guard.observe(&d1);
        assert!(s.fault && s.held_for == 2, "{s:?}");
        // Free: the probe's travel shows, the guard clears.
        guard.commanded(&probe, &g, &q.rotation());
        let s = guard.observe(&(d1 + probe * 1e-3));
        assert!(!s.fault && s.held_for == 0, "{s:?}");
        assert_eq!(guard.hold(&rates), rates);
    }

    /// A missing reading gives no residual, before and after it, and keeps the state.
    #[test]
    fn a_missing_reading_is_no_evidence() {
        let (g, q, d0, mut guard) = started(guard());
        guard.commanded(&Vector2::new(0.05, 0.0), &g, &q.rotation());
        let s = guard.observe(&Vector2::repeat(f64::NAN));
        assert_eq!(s, DriveStatus::default());
        guard.commanded(&Vector2::new(0.05, 0.0), &g, &q.rotation());
        assert_eq!(guard.observe(&d0), DriveStatus::default());
    }

    /// A single outlier (a jump and a jump back), which no limb at rest explains, does
    /// not trip the guard; a limb at rest does on its second sample, though a sliding
    /// mode's command, and so the residual, changes sign each sample.
    #[test]
    fn an_outlier_passes_and_a_limb_at_rest_trips_on_the_second_sample() {
        let g = Geometry::default();
        let q = Euler::new(0.4, 0.3, -0.2);
        let d0 = limb_lengths(&g, &q.rotation());
        let mut guard = DriveGuard::new(DriveGuardParams::default(), 1e-3).unwrap();
        guard.observe(&d0);
        let outlier = Vector2::new(1e-3, 0.0);
        let mut faults = Vec::new();
        for reading in [d0 + outlier, d0, d0] {
            guard.commanded(&Vector2::zeros(), &g, &q.rotation());
            let s = guard.observe(&reading);
            assert!(s.residual.abs() > 1e-5 || reading == d0, "{s:?}");
            faults.push(s.fault);
        }
        assert_eq!(faults, [false, false, false]);
        // A sliding mode's command changes sign each sample: so does the residual.
        // Limb 1 at rest, limb 2 moving.
        let rates = Vector2::new(0.05, -0.03);
        let mut d = d0;
        let faults: Vec<(bool, u8)> = [1.0, -1.0, 1.0]
            .iter()
            .map(|sign| {
                guard.commanded(&(rates * *sign), &g, &q.rotation());
                d[1] += rates[1] * *sign * 1e-3;
                let s = guard.observe(&d);
                (s.fault, s.limb)
            })
            .collect();
        assert_eq!(faults, [(false, 0), (true, 1), (true, 1)]);
    }

    /// Both limbs at rest: no single limb explains it, and the wrist did not move, so
    /// nothing turned it the wrong way; the guard does not trip.
    #[test]
    fn both_limbs_at_rest_are_no_single_drive_fault() {
        let (g, q, d0, mut guard) = started(guard());
        for _ in 0..3 {
            guard.commanded(&Vector2::new(0.05, -0.03), &g, &q.rotation());
            let s = guard.observe(&d0);
            assert!(!s.fault && s.residual.abs() > 1e-5, "{s:?}");
        }
    }

    /// Before the first command the guard has no direction of the disturbance, and so no
    /// residual: two readings are no evidence yet, whatever they are.
    #[test]
    fn no_command_yet_is_no_evidence() {
        let (_, _, d0, mut guard) = started(guard());
        let s = guard.observe(&(d0 + Vector2::new(1e-3, 0.0)));
        assert_eq!(s, DriveStatus::default());
    }

    /// The count is of one limb: a sample explained by limb 1 at rest, then one by limb 2,
    /// restart it, so a guard of `trip_after = 2` does not trip; a second sample of limb 2
    /// does.
    #[test]
    fn the_count_restarts_when_the_limb_changes() {
        let (g, q, mut d, mut guard) =
            started(DriveGuard::new(DriveGuardParams::default(), 1e-3).unwrap());
        let rates = Vector2::new(0.05, -0.03);
        let mut faults = Vec::new();
        for at_rest in [0, 1, 1] {
            guard.commanded(&rates, &g, &q.rotation());
            d[1 - at_rest] += rates[1 - at_rest] * 1e-3;
            let s = guard.observe(&d);
            faults.push((s.fault, s.limb));
        }
        assert_eq!(faults, [(false, 0), (false, 0), (true, 2)]);
    }

    /// `trip_after` samples over the tolerance in a row, not fewer.
    #[test]
    fn it_trips_after_the_set_count() {
        let g = Geometry::default();
        let q = Euler::new(0.4, 0.3, -0.2);
        let d0 = limb_lengths(&g, &q.rotation());
        let params = DriveGuardParams {
            trip_after: 3,
            ..DriveGuardParams::default()
        };
        let mut guard = DriveGuard::new(params, 1e-3).unwrap();
        guard.observe(&d0);
        let faults: Vec<bool> = (0..4)
            .map(|_| {
                guard.commanded(&Vector2::new(0.05, 0.0), &g, &q.rotation());
                guard.observe(&d0).fault
            })
            .collect();
        assert_eq!(faults, [false, false, true, true]);
    }
}

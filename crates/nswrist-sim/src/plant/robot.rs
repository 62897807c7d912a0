//! The robot plant: the real wrist's rotation driven by the held limb rates.

use nalgebra::{Matrix3, Rotation3, Vector2, Vector3};
use nswrist_control::LimbMotion;
use nswrist_geometry::Geometry;
use nswrist_kinematics::{
    HorizontalBlock, KinematicsError, limb_lengths, orthonormalized, sin_cos_sinc,
};
use nswrist_model::{MAX_HELD_SINUSOIDS, PhaseCache, PhaseTable, Sinusoid, try_rk4_step_staged};

use super::stage_disturbances;
use crate::SimError;
use crate::disturbance::Disturbance;
use crate::scenario::MAX_SUBSTEPS;

/// The real wrist: the platform turns by the ω that the held limb rates produce,
/// N(R) ω = D λ̇ (eq. 10), plus the disturbance on v2, ω_d = d(t)·(−sin γ, cos γ, 0)
/// (that is E·G·(0, d), eqs. 13 and 15).
///
/// The state is the rotation matrix itself, integrated as Ṙ = \[ω\]×R, so no Euler
/// singularity or trigonometry enters the RK4 stages.
///
/// Accuracy: with the limb rates held the flow is smooth over a sample, and one RK4
/// step of Ts = 1 ms is already at round-off. Replaying the limb rates of the built-in
/// robot runs, one step a sample differs from RK4 at 64 substeps by at most 1.6e-15 rad
/// per sample and 1.8e-13 rad over a 20 s run (test `robot_accuracy`), so the robot
/// scenarios take `substeps = 1`.
///
/// ```
/// use nalgebra::Vector2;
/// use nswrist_geometry::{Euler, Geometry};
/// use nswrist_kinematics::limb_lengths;
/// use nswrist_sim::{Disturbance, DisturbanceSpec, RobotPlant};
/// let none = Disturbance::new(&DisturbanceSpec::None).unwrap();
/// let rotation = Euler::new(1.0, 0.5, 0.1).rotation();
/// let mut plant = RobotPlant { geometry: Geometry::default(), rotation };
/// let before = limb_lengths(&plant.geometry, &plant.rotation);
/// // Limb 1 extends at 1 cm/s, limb 2 retracts at 1 cm/s, for 10 ms in 1 ms steps.
/// let rates = Vector2::new(0.01, -0.01);
/// for k in 0..10 {
///     plant.advance(k as f64 * 1e-3, 1e-3, 1, &rates, &none).unwrap();
/// }
/// // The platform turned so that the lengths (eq. 5) moved by ḋ·t.
/// let after = limb_lengths(&plant.geometry, &plant.rotation);
/// assert!((after - before - rates * 0.01).amax() < 1e-12);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct RobotPlant {
    /// The true geometry of the wrist.
    pub geometry: Geometry,
    /// The true orientation.
    pub rotation: Rotation3<f64>,
}

/// The vector field Ṙ = \[ω\]×R of one sample: the geometry's joints and the held rates.
struct Field<'a> {
    geometry: &'a Geometry,
    joints: [Vector3<f64>; 2],
    limb_rates: Vector2<f64>,
}

impl Field<'_> {
    /// Ṙ at the stage state `r`, whose limb lengths are `lengths`, m, with disturbance
    /// `d`, rad/s.
    #[inline]
    fn rate(
        &self,
        r: &Matrix3<f64>,
        lengths: Vector2<f64>,
        d: f64,
    ) -> Result<Matrix3<f64>, SimError> {
        let p = [r * self.joints[0], r * self.joints[1]];
        let w = HorizontalBlock::from_joints(self.geometry, &p, lengths)
            .angular_velocity(&self.limb_rates)?;
        let (mut wx, mut wy) = (w.x, w.y);
        if d != 0.0 {
            // cos β · (cos γ, sin γ) = (r11, r21), and cos β > 0 in the workspace.
            // A plain square root: no overflow is possible for entries of a rotation.
            let h = (r[(0, 0)] * r[(0, 0)] + r[(1, 0)] * r[(1, 0)]).sqrt();
            if h > 0.0 {
                let s = d / h;
                wx -= r[(1, 0)] * s;
                wy += r[(0, 0)] * s;
            }
        }
        // [ω]×R column by column, using ω_z = 0 (eq. 10, third row): 12 products, not 27.
        let mut rate = Matrix3::zeros();
        for j in 0..3 {
            let c = r.column(j);
            rate[(0, j)] = wy * c[2];
            rate[(1, j)] = -wx * c[2];
            rate[(2, j)] = wx * c[1] - wy * c[0];
        }
        Ok(rate)
    }
}

impl RobotPlant {
    /// Advance by `substeps` (at most [`MAX_SUBSTEPS`]) RK4 steps of `h` seconds from
    /// time `t` with the limb rates (m/s) held, then restore orthonormality.
    ///
    /// # Errors
    /// A non-finite limb rate or a singular Jacobian on the way, as
    /// [`SimError::Kinematics`].
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_sim::{Disturbance, DisturbanceSpec, RobotPlant};
    /// let d = Disturbance::new(&DisturbanceSpec::default_for("sine").unwrap()).unwrap();
    /// let rotation = Euler::new(1.0, 0.5, 0.1).rotation();
    /// let start = RobotPlant { geometry: Geometry::default(), rotation };
    /// let rates = Vector2::new(0.02, 0.01);
    /// // One RK4 step of Ts = 1 ms is at round-off already: 16 substeps agree.
    /// let (mut one, mut many) = (start.clone(), start);
    /// one.advance(0.3, 1e-3, 1, &rates, &d).unwrap();
    /// many.advance(0.3, 1e-3 / 16.0, 16, &rates, &d).unwrap();
    /// assert!(one.rotation.angle_to(&many.rotation) < 1e-14);
    /// // A non-finite rate is refused, not integrated.
    /// assert!(one.advance(0.3, 1e-3, 1, &Vector2::new(f64::NAN, 0.0), &d).is_err());
    /// ```
    pub fn advance(
        &mut self,
        t: f64,
        h: f64,
        substeps: usize,
        limb_rates: &Vector2<f64>,
        disturbance: &Disturbance,
    ) -> Result<(), SimError> {
        // d(t) at the stage times. One step a sample (the built-in robot scenarios) fills
        // three values, without clearing room for MAX_SUBSTEPS.
        if substeps == 1 {
            let mut d = [0.0; 3];
            sample_disturbances(disturbance, t, 0.5 * h, &mut d);
            return self.advance_steps(h, limb_rates, &d);
        }
        let mut buf = [0.0; 2 * MAX_SUBSTEPS + 1];
        let n = stage_disturbances(disturbance, t, h, substeps, &mut buf);
        self.advance_steps(h, limb_rates, &buf[..n])
    }

    /// One sample of one RK4 step of `h` seconds with the limb rates held and the
    /// disturbance at the stage times from `d` ([`SampledDisturbance`], the closed
    /// loop's form of [`RobotPlant::advance`] with `substeps = 1`).
    ///
    /// # Errors
    /// As [`RobotPlant::advance`].
    #[inline]
    pub(crate) fn advance_one(
        &mut self,
        h: f64,
        limb_rates: &Vector2<f64>,
        d: &[f64; 3],
    ) -> Result<(), SimError> {
        self.advance_steps(h, limb_rates, d)
    }

    /// RK4 steps of `h` over the stage disturbances `d` (2·steps + 1 values), then
    /// restore orthonormality.
    #[inline]
    fn advance_steps(
        &mut self,
        h: f64,
        limb_rates: &Vector2<f64>,
        d: &[f64],
    ) -> Result<(), SimError> {
        if let Some(i) = limb_rates.iter().position(|r| !r.is_finite()) {
            return Err(KinematicsError::NonFiniteRate { limb: i + 1 }.into());
        }
        let g = &self.geometry;
        let field = Field {
            geometry: g,
            joints: *g.platform_joints(),
            limb_rates: *limb_rates,
        };
        let mut r = self.rotation.into_inner();
        // With the rates held, the limb lengths are exactly d(τ) = d(0) + ḋ·τ: the stages
        // take them from there rather than from eq. 5 (which would cost two square roots
        // a stage). The ODE is the same on its exact solution, and RK4 keeps its order.
        let start = limb_lengths(g, &self.rotation);
        let at = |tau: f64| start + limb_rates * tau;
        for j in 0..d.len() / 2 {
            let tau = j as f64 * h;
            r = try_rk4_step_staged(r, tau, h, |stage, r| {
                field.rate(r, at(stage.time), d[2 * j + stage.half_steps])
            })?;
        }
        r = orthonormalized(&r);
        self.rotation = Rotation3::from_matrix_unchecked(r);
        Ok(())
    }
}

impl RobotPlant {
    /// Advance by `substeps` RK4 steps of `h` seconds from time `t` with the limbs moving
    /// as `motion` says over the sample (the drives' lag, a stuck limb: `faults.rs`),
    /// then restore orthonormality. With a held motion this is [`RobotPlant::advance`].
    ///
    /// # Errors
    /// As [`RobotPlant::advance`].
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// use nswrist_control::LimbMotion;
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_kinematics::limb_lengths;
    /// use nswrist_sim::{Disturbance, DisturbanceSpec, RobotPlant};
    /// let none = Disturbance::new(&DisturbanceSpec::None).unwrap();
    /// let rotation = Euler::new(1.0, 0.5, 0.1).rotation();
    /// let mut plant = RobotPlant { geometry: Geometry::default(), rotation };
    /// let before = limb_lengths(&plant.geometry, &plant.rotation);
    /// // Drives with a 5 ms lag, from rest towards 2 cm/s, over one 1 ms sample in 8 steps
    /// // (one RK4 step is 1e-11 m off: its h⁵ error against the 5 ms time constant).
    /// let m = LimbMotion::lagged(Vector2::zeros(), Vector2::new(0.02, -0.02), 5e-3);
    /// plant.advance_motion(0.0, 1e-3 / 8.0, 8, &m, &none).unwrap();
    /// // The limbs travelled what the lag lets them: eq. 5 agrees with the travel.
    /// let after = limb_lengths(&plant.geometry, &plant.rotation);
    /// assert!((after - before - m.travel(1e-3)).amax() < 1e-14);
    /// ```
    pub fn advance_motion(
        &mut self,
        t: f64,
        h: f64,
        substeps: usize,
        motion: &LimbMotion,
        disturbance: &Disturbance,
    ) -> Result<(), SimError> {
        let mut buf = [0.0; 2 * MAX_SUBSTEPS + 1];
        let n = stage_disturbances(disturbance, t, h, substeps, &mut buf);
        self.advance_moving(h, motion, &buf[..n])
    }

    /// RK4 steps of `h` over the stage disturbances `d` with the limbs moving as
    /// `motion` says: at a stage τ into the sample the rates are `motion.rate_at(τ)` and
    /// the lengths d(0) + `motion.travel(τ)`, both exact for the drives' lag.
    pub(crate) fn advance_moving(
        &mut self,
        h: f64,
        motion: &LimbMotion,
        d: &[f64],
    ) -> Result<(), SimError> {
        for rates in [motion.start, motion.target] {
            if let Some(i) = rates.iter().position(|r| !r.is_finite()) {
                return Err(KinematicsError::NonFiniteRate { limb: i + 1 }.into());
            }
        }
        let g = &self.geometry;
        let joints = *g.platform_joints();
        let mut r = self.rotation.into_inner();
        let start = limb_lengths(g, &self.rotation);
        for j in 0..d.len() / 2 {
            let tau = j as f64 * h;
            r = try_rk4_step_staged(r, tau, h, |stage, r| {
                let field = Field {
                    geometry: g,
                    joints,
                    limb_rates: motion.rate_at(stage.time),
                };
                field.rate(
                    r,
                    start + motion.travel(stage.time),
                    d[2 * j + stage.half_steps],
                )
            })?;
        }
        r = orthonormalized(&r);
        self.rotation = Rotation3::from_matrix_unchecked(r);
        Ok(())
    }
}

/// The disturbance at the RK4 stage times of one robot sample, d(t0), d(t0 + h/2) and
/// d(t0 + h) for t0 = k·h, without a `sin_cos` a sample: the phases at t0 from a
/// [`PhaseTable`] (a few ulp from `sin_cos`, nothing accumulating along a run), then the
/// recurrence of [`sample_disturbances`] by the half-step turn, computed once.
#[derive(Clone, Debug)]
pub(crate) struct SampledDisturbance {
    offset: f64,
    table: PhaseTable,
    cache: PhaseCache,
    /// Per sinusoid: the amplitude and (sin, cos) of ω·h/2.
    half_turn: [(f64, f64, f64); MAX_HELD_SINUSOIDS],
}

impl SampledDisturbance {
    /// For samples of `h` seconds; `None` for a disturbance the table cannot hold.
    pub(crate) fn new(disturbance: &Disturbance, h: f64) -> Option<Self> {
        let (components, offset) = disturbance.parts();
        let table = PhaseTable::new(h, components).ok()?;
        let mut half_turn = [(0.0, 0.0, 1.0); MAX_HELD_SINUSOIDS];
        for (
            slot,
            &Sinusoid {
                amplitude: a,
                frequency: w,
                ..
            },
        ) in half_turn.iter_mut().zip(components)
        {
            let (sd, cd, _) = sin_cos_sinc(w * (0.5 * h));
            *slot = (a, sd, cd);
        }
        Some(Self {
            offset,
            table,
            cache: PhaseCache::default(),
            half_turn,
        })
    }

    /// The three stage values of sample `k`.
    #[inline]
    pub(crate) fn at(&mut self, k: u64) -> [f64; 3] {
        let mut out = [self.offset; 3];
        // One sinusoid (the built-in scenarios) gets a loop of a fixed length.
        match self.table.sinusoids().len() {
            0 => {}
            1 => {
                let phases = self.table.phases_of::<1>(k, &mut self.cache);
                add_sinusoids(&mut out, &self.half_turn[..1], &phases);
            }
            n => {
                let phases = self.table.phases(k, &mut self.cache);
                add_sinusoids(&mut out, &self.half_turn[..n], &phases);
            }
        }
        out
    }
}

/// Add a·sin θ at the three stage times to `out`, θ turned by the half step each time.
#[inline]
fn add_sinusoids(out: &mut [f64; 3], half_turn: &[(f64, f64, f64)], phases: &[(f64, f64)]) {
    for (&(a, sd, cd), &(s0, c0)) in half_turn.iter().zip(phases) {
        let (mut s, mut c) = (s0, c0);
        for d in out.iter_mut() {
            *d += a * s;
            (s, c) = (s * cd + c * sd, c * cd - s * sd);
        }
    }
}

/// d(t) at t0, t0 + step and t0 + 2·step: the recurrence of [`Disturbance::fill`], with
/// the sine and cosine of each sinusoid's step angle ω·step (about 5e-4 rad for the
/// paper's 1 rad/s and a 1 ms sample) by series ([`sin_cos_sinc`]) rather than a second
/// libm call. The values agree with `fill` to a few ulp (test
/// `sample_disturbances_are_fill_to_round_off`).
#[inline]
fn sample_disturbances(disturbance: &Disturbance, t0: f64, step: f64, out: &mut [f64; 3]) {
    let (components, offset) = disturbance.parts();
    *out = [offset; 3];
    for &Sinusoid {
        amplitude: a,
        frequency: w,
        phase: p,
    } in components
    {
        let (mut s, mut c) = (w * t0 + p).sin_cos();
        let (sd, cd, _) = sin_cos_sinc(w * step);
        for d in out.iter_mut() {
            *d += a * s;
            (s, c) = (s * cd + c * sd, c * cd - s * sd);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::disturbance::DisturbanceSpec;

    /// One disturbance of every kind (random: eight sinusoids).
    fn every_kind() -> [DisturbanceSpec; 5] {
        [
            DisturbanceSpec::None,
            DisturbanceSpec::Constant { value: -0.2 },
            DisturbanceSpec::default_for("sine").unwrap_or_default(),
            DisturbanceSpec::Sine {
                amplitude: 0.3,
                frequency: 200.0,
                phase: 0.4,
            },
            DisturbanceSpec::default_for("random").unwrap_or_default(),
        ]
    }

    /// The table-driven stage values against `fill` at the same times, over many blocks
    /// of the table, for every kind of disturbance (random: eight sinusoids). Both round
    /// the phase's time (t = k·h, or the block's start plus i·h) to an ulp of t, so
    /// beyond a few ulp of the values they may differ by Σ|a·ω|·ulp(t).
    #[test]
    fn sampled_disturbance_is_fill_to_round_off() {
        let specs = every_kind();
        let h = 1e-3;
        for spec in specs {
            let d = Disturbance::new(&spec).unwrap_or_else(|e| panic!("{spec:?}: {e}"));
            let mut sampled = SampledDisturbance::new(&d, h).unwrap();
            let bound = d.bound().max(1.0);
            let (components, _) = d.parts();
            let rate: f64 = components
                .iter()
                .map(|c| (c.amplitude * c.frequency).abs())
                .sum();
            let mut worst = 0.0f64;
            for k in (0..20_000u64).chain(1_000_000..1_000_200) {
                let t = k as f64 * h;
                let mut reference = [0.0; 3];
                d.fill(t, 0.5 * h, &mut reference);
                let got = sampled.at(k);
                let tolerance = 8.0 * f64::EPSILON * bound + 4.0 * f64::EPSILON * t * rate;
                for i in 0..3 {
                    worst = worst.max((got[i] - reference[i]).abs() / tolerance);
                }
            }
            assert!(worst <= 1.0, "{spec:?}: {worst} of the tolerance");
        }
    }

    #[test]
    fn sample_disturbances_are_fill_to_round_off() {
        let specs = every_kind();
        for spec in specs {
            let d = Disturbance::new(&spec).unwrap_or_else(|e| panic!("{spec:?}: {e}"));
            let bound = d.bound().max(1.0);
            for k in 0..2000 {
                let t = k as f64 * 1.37e-2;
                for step in [5e-4, 5e-3, 0.1] {
                    let (mut fast, mut reference) = ([0.0; 3], [0.0; 3]);
                    sample_disturbances(&d, t, step, &mut fast);
                    d.fill(t, step, &mut reference);
                    for i in 0..3 {
                        assert!(
                            (fast[i] - reference[i]).abs() <= 8.0 * f64::EPSILON * bound,
                            "{spec:?} t {t} step {step}: {fast:?} vs {reference:?}"
                        );
                    }
                }
            }
        }
    }
}

//! Multi-pass hierarchical sliding mode (beyond the paper): sweeps of α at z2 = ±z2* for
//! starts that no single z2* can bring home inside the bound.

use nswrist_geometry::Euler;
use nswrist_model::{ChainGoal, ChainInput, ChainState};
#[cfg(not(feature = "std"))]
use num_traits::Float as _;

use crate::smc::{Gains, Switch, check_in_bound, reached, search_z2_star, sign};
use crate::{ControlError, Controller, ControllerStatus, SmcParams, Stage, Z2Star};

/// Parameters of [`MultiPassSmc`]: the gains of [`SmcParams`] and the planning `margin`.
///
/// `gains.z2_star` here caps |z2*| (its sign is chosen per pass); `"auto"` caps it at
/// sin c only. In a file the keys are flat, as for [`SmcParams`].
///
/// ```
/// use nswrist_control::{MultiPassParams, MultiPassSmc, Z2Star};
/// use nswrist_geometry::Euler;
/// let p = MultiPassParams::default();
/// assert_eq!((p.gains.z2_star, p.margin), (Z2Star::Auto, 0.05));
/// // A margin as wide as c = 1 leaves no room to sweep.
/// let wide = MultiPassParams { margin: 1.0, ..p };
/// let e = MultiPassSmc::new(Euler::ZERO, wide, 1e-3).unwrap_err();
/// assert_eq!(e.parameter(), Some("margin"));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MultiPassParams {
    /// The gains; `z2_star` is the cap on |z2*| during sweeps and the final pass.
    pub gains: SmcParams,
    /// Plans keep |α|, |β| ≤ c − margin (rad), leaving room for one sample of overshoot
    /// at the end of a sweep and for chattering. Default 0.05, in (0, c).
    pub margin: f64,
}

impl Default for MultiPassParams {
    fn default() -> Self {
        Self::from_single_pass(
            SmcParams {
                z2_star: Z2Star::Auto,
                ..SmcParams::default()
            },
            0.05,
        )
    }
}

impl MultiPassParams {
    /// The gains of a single-pass law, swept with `margin` (rad) kept clear of c; its
    /// `z2_star` caps |z2*| (or `auto`).
    ///
    /// ```
    /// use nswrist_control::{MultiPassParams, SmcParams};
    /// // The paper's gains with |z2*| ≤ 0.2, planned 0.1 rad inside c.
    /// let p = MultiPassParams::from_single_pass(SmcParams::default(), 0.1);
    /// assert_eq!((p.gains, p.margin), (SmcParams::default(), 0.1));
    /// ```
    pub fn from_single_pass(p: SmcParams, margin: f64) -> Self {
        Self { gains: p, margin }
    }

    /// The gains of one pass (the Theorem's law with this `z2_star`).
    ///
    /// ```
    /// use nswrist_control::{HierarchicalSmc, MultiPassParams, SmcParams};
    /// use nswrist_geometry::Euler;
    /// let p = MultiPassParams::from_single_pass(SmcParams { k1: 10.0, ..SmcParams::default() }, 0.05);
    /// assert_eq!(p.single_pass().k1, 10.0);
    /// // They build the Theorem's one-pass law.
    /// assert!(HierarchicalSmc::new(Euler::ZERO, p.single_pass(), 1e-3).is_ok());
    /// ```
    pub fn single_pass(&self) -> SmcParams {
        self.gains
    }
}

/// One sweep: α travels toward `edge` (absolute, rad) in direction `dir` (±1).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Sweep {
    edge: f64,
    dir: f64,
}

/// Hierarchical sliding mode in several passes.
///
/// In S2, α and e3 move together: Δe3 = e2·Δα. With e2 held at ±z2* (|z2d ± z2*| ≤
/// sin(c − m)), one sweep of α across the inner interval [−(c − m), c − m] removes up to
/// 2(c − m)·z2* from |e3|. The controller plans at the start and at the end of each sweep:
///
/// 1. if |e3| < ε: S3 → S4 as the Theorem;
/// 2. else if one pass is feasible within the inner bounds (the search of
///    [`auto_z2_star`](crate::auto_z2_star), |z2*| ≤ cap): that pass S1 → S4;
/// 3. else a sweep: for each sign σ of e2 = σ·z2m, α must move in direction
///    d = −σ·sign(e3) to shrink |e3|; it takes the σ with the largest
///    z2m·(distance to the edge d·(c − m)), runs S1 (e2 → σ·z2m, u1 = 0) then the S2 law
///    u1 = −k1·e2*·e3 until α reaches the edge, and plans again.
///
/// Each sweep but the first covers the whole inner interval, so the number of sweeps is
/// at most about |e3(0)| / (2(c − m)·z2m) + 1. Stages only move forward within a pass;
/// a new pass starts at S1. β stays between the levels asin(z2d ± z2m), α within
/// c − m plus one sample of travel (|u1|·Ts) at a sweep's end.
///
/// **Domain.** Start and goal in |α|, |β| ≤ c; at least one sign σ with
/// sin(c − m) − σ·z2d > 0 (any goal with |β_d| < c − m). **Guarantee.** Every such start is
/// brought to the goal (|e3| to about ε) without leaving |α|, |β| ≤ c, robust as
/// [`HierarchicalSmc`](crate::HierarchicalSmc) to a disturbance on β̇ below k3, k4.
///
/// ```
/// use nswrist_control::{Controller, ControlError, MultiPassParams, MultiPassSmc, SmcParams, Z2Star, auto_z2_star};
/// use nswrist_geometry::Euler;
/// use nswrist_model::flow;
/// // The errata's start (0, 0, 0.9): no single z2* keeps |α|, |β| ≤ c = 1 …
/// let (q0, ts) = (Euler::new(0.0, 0.0, 0.9), 1e-3);
/// let auto = SmcParams { z2_star: Z2Star::Auto, ..SmcParams::default() };
/// assert!(matches!(auto_z2_star(&auto, &Euler::ZERO, &q0), Err(ControlError::NoSinglePass { .. })));
/// // … but sweeps of α do, within the bound (the exact hold of eq. 16, 10 s).
/// let mut c = MultiPassSmc::new(Euler::ZERO, MultiPassParams::default(), ts).unwrap();
/// let (mut q, mut worst) = (q0, 0.0f64);
/// for k in 0..10_000 {
///     let u = c.control(k as f64 * ts, &q).unwrap();
///     q = flow(&q, u.to_euler_input(q.beta).unwrap(), ts);
///     worst = worst.max(q.alpha.abs()).max(q.beta.abs());
/// }
/// // One sweep; α, β within c − margin = 0.95 plus a sample of travel, never near c.
/// assert!(c.sweeps() == 1 && worst < 0.96);
/// assert!(q.alpha.abs() < 1e-3 && q.beta.abs() < 1e-3 && q.gamma.abs() < 2e-3);
/// ```
///
/// Reference: beyond the paper; built on eqs. 22–24 and the errata.
#[derive(Clone, Copy, Debug)]
pub struct MultiPassSmc {
    goal: ChainGoal,
    gains: Gains,
    ts: f64,
    cap: f64,
    margin: f64,
    stage: Stage,
    target: f64,
    sweep: Option<Sweep>,
    sweeps: u32,
    started: bool,
    prev_s: f64,
    s: f64,
}

impl MultiPassSmc {
    /// A controller to `goal`, run at sample period `ts` (s).
    ///
    /// # Errors
    /// As [`HierarchicalSmc::new`](crate::HierarchicalSmc::new), and `margin` outside (0, c).
    ///
    /// ```
    /// use nswrist_control::{ControlError, MultiPassParams, MultiPassSmc};
    /// use nswrist_geometry::Euler;
    /// assert!(MultiPassSmc::new(Euler::ZERO, MultiPassParams::default(), 1e-3).is_ok());
    /// // A goal with β_d = 1.2 lies outside c = 1.
    /// let e = MultiPassSmc::new(Euler::new(0.0, 1.2, 0.0), MultiPassParams::default(), 1e-3);
    /// assert!(matches!(e, Err(ControlError::Infeasible { quantity: "goal beta", .. })));
    /// ```
    pub fn new(goal: Euler, params: MultiPassParams, ts: f64) -> Result<Self, ControlError> {
        let gains = Gains::new(&params.single_pass())?;
        let ts = gains.check_sampled(ts)?;
        let c = gains.c.value();
        let cap = gains
            .check_z2_star(params.gains.z2_star)?
            .map_or(c.sin(), f64::abs);
        let margin = params.margin;
        if !(margin.is_finite() && margin > 0.0 && margin < c) {
            return Err(ControlError::InvalidParameter {
                parameter: "margin",
                value: margin,
                reason: "must lie in (0, c)",
            });
        }
        check_in_bound(gains.c, &goal, "goal alpha", "goal beta")?;
        Ok(Self {
            goal: ChainGoal::new(&goal)?,
            gains,
            ts,
            cap,
            margin,
            stage: Stage::S1,
            target: 0.0,
            sweep: None,
            sweeps: 0,
            started: false,
            prev_s: f64::NAN,
            s: f64::NAN,
        })
    }

    /// The current stage of the current pass.
    ///
    /// ```
    /// use nswrist_control::{Controller, MultiPassParams, MultiPassSmc, Stage};
    /// use nswrist_geometry::Euler;
    /// let mut c = MultiPassSmc::new(Euler::ZERO, MultiPassParams::default(), 1e-3).unwrap();
    /// // A start already in the band |e3| < ε goes straight to S3, as in the Theorem.
    /// c.control(0.0, &Euler::new(0.3, 0.2, 1e-4)).unwrap();
    /// assert_eq!(c.stage(), Stage::S3);
    /// ```
    pub fn stage(&self) -> Stage {
        self.stage
    }

    /// Sweeps begun so far (0 when a single pass sufficed).
    ///
    /// ```
    /// use nswrist_control::{Controller, MultiPassParams, MultiPassSmc};
    /// use nswrist_geometry::Euler;
    /// let mut c = MultiPassSmc::new(Euler::ZERO, MultiPassParams::default(), 1e-3).unwrap();
    /// // The paper's start (1, 0.5, 0.1) fits one pass: no sweep.
    /// c.control(0.0, &Euler::new(1.0, 0.5, 0.1)).unwrap();
    /// assert_eq!(c.sweeps(), 0);
    /// ```
    pub fn sweeps(&self) -> u32 {
        self.sweeps
    }

    /// True while the current pass is a sweep (not the final pass).
    ///
    /// ```
    /// use nswrist_control::{Controller, MultiPassParams, MultiPassSmc};
    /// use nswrist_geometry::Euler;
    /// let mut c = MultiPassSmc::new(Euler::ZERO, MultiPassParams::default(), 1e-3).unwrap();
    /// // From the errata's (0, 0, 0.9) the first pass is a sweep.
    /// c.control(0.0, &Euler::new(0.0, 0.0, 0.9)).unwrap();
    /// assert!(c.is_sweeping() && c.sweeps() == 1);
    /// ```
    pub fn is_sweeping(&self) -> bool {
        self.sweep.is_some()
    }

    /// Choose the next pass from the error coordinates `e`.
    fn plan(&mut self, e: &ChainState) -> Result<(), ControlError> {
        let zd = self.goal.chain();
        let inner = self.gains.c.value() - self.margin;
        let sin_inner = inner.sin();
        self.prev_s = f64::NAN;
        if e.z3.abs() < self.gains.epsilon {
            self.sweep = None;
            self.stage = Stage::S3;
            return Ok(());
        }
        if let Some(plan) = search_z2_star(e, &zd, self.cap, sin_inner, inner, &self.gains) {
            self.sweep = None;
            self.target = plan.z2_star;
            self.stage = Stage::S1;
            return Ok(());
        }
        let alpha = zd.z1 + e.z1;
        let mut best: Option<(f64, f64, Sweep)> = None;
        for sigma in [1.0, -1.0] {
            let level = self.cap.min(sin_inner - sigma * zd.z2);
            let dir = -sigma * sign(e.z3);
            let edge = dir * inner;
            let potential = level * (edge - alpha) * dir;
            if level > 0.0 && potential > best.map_or(0.0, |b| b.0) {
                best = Some((potential, sigma * level, Sweep { edge, dir }));
            }
        }
        match best {
            Some((potential, target, sweep)) if potential > 1e-9 => {
                self.sweep = Some(sweep);
                self.target = target;
                self.stage = Stage::S1;
                self.sweeps += 1;
                Ok(())
            }
            _ => Err(ControlError::NoSinglePass {
                e1: e.z1,
                e3: e.z3,
                c: self.gains.c.value(),
            }),
        }
    }

    /// The law at z, once started.
    fn control_z(&mut self, z: &ChainState) -> Result<ChainInput, ControlError> {
        let e = self.goal.error(z);
        let g = self.gains;
        let sw = Switch::Sign;
        // At most a handful of transitions per sample (a re-plan ends in S1 or S3).
        for _ in 0..8 {
            match self.stage {
                Stage::S1 | Stage::S2 if e.z3.abs() < g.epsilon => {
                    self.stage = Stage::S3;
                    self.sweep = None;
                    self.prev_s = f64::NAN;
                }
                Stage::S1 if reached(e.z2 - self.target, self.prev_s, sw.band(g.k3, self.ts)) => {
                    self.stage = Stage::S2;
                }
                Stage::S2 => match self.sweep {
                    Some(s) if s.dir * (self.goal.chain().z1 + e.z1 - s.edge) >= 0.0 => {
                        self.plan(&e)?;
                    }
                    _ => break,
                },
                Stage::S3 if reached(e.z2, self.prev_s, sw.band(g.k4, self.ts)) => {
                    self.stage = Stage::S4;
                }
                _ => break,
            }
        }
        let (u1, s, k) = match self.stage {
            Stage::S1 => (0.0, e.z2 - self.target, g.k3),
            Stage::S2 => (-g.k1 * self.target * e.z3, e.z2 - self.target, g.k3),
            Stage::S3 => (0.0, e.z2, g.k4),
            Stage::S4 => (-g.k2 * e.z1, e.z2, g.k4),
        };
        self.prev_s = s;
        self.s = s;
        Ok(ChainInput::new(u1, -k * sw.apply(s)))
    }
}

impl Controller for MultiPassSmc {
    #[inline]
    fn control_chain(&mut self, _t: f64, z: &ChainState) -> Result<ChainInput, ControlError> {
        self.control_z(z)
    }

    fn is_started(&self) -> bool {
        self.started
    }

    /// Checks the start bound and plans the first pass.
    fn start(&mut self, _t0: f64, q0: &Euler) -> Result<(), ControlError> {
        check_in_bound(self.gains.c, q0, "start alpha", "start beta")?;
        let e = self.goal.error(&ChainState::from_euler(q0)?);
        self.sweeps = 0;
        self.plan(&e)?;
        self.started = true;
        Ok(())
    }

    fn status(&self) -> ControllerStatus {
        ControllerStatus {
            stage: Some(self.stage.number()),
            sliding: self.s.is_finite().then_some(self.s),
        }
    }

    fn name(&self) -> &'static str {
        crate::names::MULTI_PASS_SMC
    }
}

#[cfg(test)]
mod tests {
    #[cfg(not(feature = "std"))]
    use num_traits::Float as _;

    use super::*;

    fn error_of(q: &Euler) -> ChainState {
        ChainGoal::new(&Euler::ZERO)
            .unwrap()
            .error(&ChainState::from_euler(q).unwrap())
    }

    /// In S2, u1 = −k1·z2*·e3 (eq. 22): the gain multiplies by the level, it does not
    /// divide by it.
    #[test]
    fn s2_law_is_minus_k1_times_level_times_e3() {
        let mut c = MultiPassSmc::new(Euler::ZERO, MultiPassParams::default(), 1e-3).unwrap();
        let q0 = Euler::new(0.5, 0.0, 0.3);
        c.start(0.0, &q0).unwrap();
        let level = c.target;
        assert!(level.abs() > 0.05 && level.abs() < 0.95, "{level}");
        // At sin β = z2* the S1 surface is reached: the law of S2 applies.
        let q = Euler::new(0.5, level.asin(), 0.3);
        let u = c.control(0.0, &q).unwrap();
        assert_eq!(c.stage(), Stage::S2);
        let want = -20.0 * level * error_of(&q).z3;
        assert!((u.u1 - want).abs() < 1e-12, "{} vs {want}", u.u1);
    }

    /// The sweep goes where it removes most of |e3|: with e2 held at ±level, α travelling
    /// from α(0) to the edge removes level·|edge − α(0)| (Δe3 = e2·Δα). From (±0.3, 0, 0.9)
    /// with |z2*| ≤ 0.2 no single pass fits; the far edge (travel 1.25, not 0.65) wins,
    /// and its sign of e2 is the one that shrinks e3 moving that way.
    #[test]
    fn the_sweep_takes_the_longer_travel_with_the_sign_that_shrinks_e3() {
        let mut params = MultiPassParams::default();
        params.gains.z2_star = Z2Star::Value(0.2);
        let inner = 1.0 - params.margin;
        for (alpha0, edge) in [(0.3, -inner), (-0.3, inner)] {
            let mut c = MultiPassSmc::new(Euler::ZERO, params, 1e-3).unwrap();
            c.start(0.0, &Euler::new(alpha0, 0.0, 0.9)).unwrap();
            let sweep = c.sweep.expect("a sweep, not a single pass");
            assert_eq!(c.sweeps(), 1);
            assert!(
                (sweep.edge - edge).abs() < 1e-15,
                "{alpha0}: edge {}",
                sweep.edge
            );
            assert_eq!(sweep.dir, edge.signum());
            // e3 = 0.9 > 0 shrinks as α moves by dir only if e2·dir < 0.
            assert!((c.target.abs() - 0.2).abs() < 1e-15);
            assert!(c.target * sweep.dir < 0.0, "{alpha0}: target {}", c.target);
        }
    }

    /// From the errata's (0, 0, 0.9) to the home pose the two sweeps tie exactly: α(0) = 0
    /// and z2d = 0, so both have the level min(cap, sin(c − m)) and the travel c − m. The
    /// first σ, +1, is kept (a later σ must do strictly better), so the run is the same
    /// whatever the order of equal candidates would be: e2 at +level, α towards −sign(e3).
    #[test]
    fn of_two_equal_sweeps_the_first_sign_is_kept() {
        let mut params = MultiPassParams::default();
        params.gains.z2_star = Z2Star::Value(0.2);
        let inner = 1.0 - params.margin;
        let q0 = Euler::new(0.0, 0.0, 0.9);
        let e = error_of(&q0);
        assert_eq!(e.z1, 0.0);
        let mut c = MultiPassSmc::new(Euler::ZERO, params, 1e-3).unwrap();
        c.start(0.0, &q0).unwrap();
        let sweep = c.sweep.expect("a sweep, not a single pass");
        assert_eq!(c.target, 0.2);
        assert_eq!(sweep.dir, -e.z3.signum());
        assert_eq!(sweep.edge, -e.z3.signum() * inner);
    }

    /// The planner picks the σ with the largest level·travel (the type's docs), where the
    /// level min(cap, sin(c − m) − σ·z2d) depends on σ once the goal has z2d ≠ 0. Goal
    /// β_d = asin 0.7: the level is 0.2 for σ = −1 but only sin 0.95 − 0.7 ≈ 0.113 for
    /// σ = +1, so from α(0) = 0.2 the far edge in the low level is not worth it, from
    /// α(0) = 0.5 it is.
    #[test]
    fn the_sweep_weighs_travel_by_the_level_of_its_sign() {
        let mut params = MultiPassParams::default();
        params.gains.z2_star = Z2Star::Value(0.2);
        let goal = Euler::new(0.0, 0.7f64.asin(), 0.0);
        let inner = 1.0 - params.margin;
        let mut chosen = [0.0; 2];
        for (i, alpha0) in [0.2, 0.5].into_iter().enumerate() {
            let mut c = MultiPassSmc::new(goal, params, 1e-3).unwrap();
            // e3 = γ − z2d·α > 0: too much for one pass with |z2*| ≤ 0.2.
            c.start(0.0, &Euler::new(alpha0, goal.beta, 0.9 + 0.7 * alpha0))
                .unwrap();
            assert!(c.is_sweeping());
            let sweep = c.sweep.unwrap();
            let candidates = [1.0, -1.0].map(|sigma: f64| {
                let level = 0.2f64.min(inner.sin() - sigma * 0.7);
                let dir = -sigma; // sign(e3) = +1
                (level * (dir * inner - alpha0) * dir, sigma * level, dir)
            });
            let best = if candidates[0].0 > candidates[1].0 {
                candidates[0]
            } else {
                candidates[1]
            };
            assert!((c.target - best.1).abs() < 1e-12, "{alpha0}: {}", c.target);
            assert_eq!(sweep.dir, best.2, "{alpha0}");
            assert!((sweep.edge - best.2 * inner).abs() < 1e-15);
            chosen[i] = c.target;
        }
        // The two starts take different signs: the level decides, not the travel alone.
        assert!(chosen[0] < 0.0 && chosen[1] > 0.0, "{chosen:?}");
    }

    /// A cap on |z2*| so small that a sweep removes almost nothing of e3 is refused as
    /// no pass, not planned as billions of sweeps.
    #[test]
    fn a_sweep_without_progress_is_refused() {
        let mut params = MultiPassParams::default();
        params.gains.z2_star = Z2Star::Value(1e-10);
        let mut c = MultiPassSmc::new(Euler::ZERO, params, 1e-3).unwrap();
        let e = c.start(0.0, &Euler::new(0.5, 0.0, 0.5)).unwrap_err();
        assert!(matches!(e, ControlError::NoSinglePass { .. }), "{e}");
        params.gains.z2_star = Z2Star::Value(0.1);
        let mut c = MultiPassSmc::new(Euler::ZERO, params, 1e-3).unwrap();
        c.start(0.0, &Euler::new(0.5, 0.0, 0.5)).unwrap();
        assert!(c.is_sweeping());
        assert_eq!(c.sweeps(), 1);
    }

    /// A start one pass can reach is no sweep.
    #[test]
    fn a_single_pass_start_is_not_a_sweep() {
        let mut c = MultiPassSmc::new(Euler::ZERO, MultiPassParams::default(), 1e-3).unwrap();
        c.start(0.0, &Euler::new(0.5, 0.0, 0.3)).unwrap();
        assert!(!c.is_sweeping());
        assert_eq!(c.sweeps(), 0);
    }

    /// The status carries the stage and the sliding variable s = e2 − z2* of S1.
    #[test]
    fn status_reports_stage_and_sliding_variable() {
        let mut c = MultiPassSmc::new(Euler::ZERO, MultiPassParams::default(), 1e-3).unwrap();
        assert_eq!(c.status().sliding, None);
        let q = Euler::new(0.5, 0.1, 0.3);
        c.control(0.0, &q).unwrap();
        let st = c.status();
        assert_eq!(st.stage, Some(c.stage().number()));
        assert_eq!(st.stage, Some(1));
        let s = st.sliding.expect("a sliding variable in S1");
        assert!((s - (0.1f64.sin() - c.target)).abs() < 1e-15, "{s}");
    }

    /// The gains given are the gains used: from_single_pass and single_pass keep them,
    /// and a bad one is refused by name.
    #[test]
    fn single_pass_gains_are_kept() {
        let g = SmcParams {
            k1: 7.0,
            k4: 3.0,
            ..SmcParams::default()
        };
        let p = MultiPassParams::from_single_pass(g, 0.125);
        assert_eq!(p.gains, g);
        assert_eq!(p.margin, 0.125);
        assert_eq!(p.single_pass(), g);
        let bad = MultiPassParams::from_single_pass(
            SmcParams {
                k1: -1.0,
                ..SmcParams::default()
            },
            0.05,
        );
        let e = MultiPassSmc::new(Euler::ZERO, bad, 1e-3).unwrap_err();
        assert_eq!(e.parameter(), Some("k1"), "{e}");
    }

    /// A sweep ends when α reaches its edge, exactly on it included (here the edge
    /// −(c − m) in direction −1): the controller plans again.
    #[test]
    fn a_sweep_ends_exactly_at_its_edge() {
        let mut params = MultiPassParams::default();
        params.gains.z2_star = Z2Star::Value(0.2);
        let mut c = MultiPassSmc::new(Euler::ZERO, params, 1e-3).unwrap();
        c.start(0.0, &Euler::new(0.3, 0.0, 0.9)).unwrap();
        let sweep = c.sweep.unwrap();
        assert_eq!(sweep.dir, -1.0);
        let beta = c.target.asin();
        c.control(0.0, &Euler::new(0.0, beta, 0.9)).unwrap();
        assert_eq!(c.stage(), Stage::S2);
        c.control(0.0, &Euler::new(sweep.edge + 1e-6, beta, 0.9))
            .unwrap();
        assert_eq!((c.stage(), c.sweeps()), (Stage::S2, 1));
        c.control(0.0, &Euler::new(sweep.edge, beta, 0.9)).unwrap();
        assert!(
            c.stage() != Stage::S2 || c.sweeps() == 2,
            "{:?}, {} sweeps",
            c.stage(),
            c.sweeps()
        );
        assert_eq!(
            c.sweeps(),
            2,
            "from (edge, z2*, 0.9) one more sweep is needed"
        );
    }
}

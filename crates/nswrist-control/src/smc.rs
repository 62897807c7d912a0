//! The hierarchical sliding-mode controller of the Theorem (eqs. 21–24), its boundary-layer
//! variant (Remark 2), the feasibility helper and the automatic z2*.

use nswrist_geometry::{Euler, WorkspaceBound};
use nswrist_model::{ChainGoal, ChainInput, ChainState};
#[cfg(not(feature = "std"))]
use num_traits::Float as _;
use serde::Serialize;

use crate::error::{positive, sampled};
use crate::implicit::implicit_u2;
use crate::super_twisting::{Twist, TwistGains};
use crate::{ControlError, ControllerStatus, Z2Star};

/// The automatic z2* keeps this fraction of c as margin: |α_final| ≤ 0.95·c and
/// |β| ≤ 0.95·c during S2, so chattering and disturbances cannot push past c.
pub const AUTO_MARGIN_FRACTION: f64 = 0.05;

/// Candidates per sign in the grid search of [`auto_z2_star`].
const AUTO_GRID: usize = 1000;

/// A stage of the Theorem's proof.
///
/// ```
/// use nswrist_control::{Controller, HierarchicalSmc, SmcParams, Stage};
/// use nswrist_geometry::Euler;
/// let mut c = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), 1e-3).unwrap();
/// // On the surface sin β = z2* = 0.2 with e3 = 0.1 ≥ ε: S1 passes to S2 at once, and
/// // u1 = −k1·z2*·e3 = −20·0.2·0.1 turns α.
/// let u = c.control(0.0, &Euler::new(1.0, 0.2f64.asin(), 0.1)).unwrap();
/// assert_eq!(c.stage(), Stage::S2);
/// assert!((u.u1 - -0.4).abs() < 1e-12);
/// // Stages only move forward.
/// assert!(Stage::S1 < Stage::S2 && Stage::S3 < Stage::S4);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Stage {
    /// S1: u1 = 0, u2 = −k3·sign(e2 − z2*) until e2 = z2*.
    S1 = 1,
    /// S2: u1 = −k1·z2*·e3, u2 = −k3·sign(e2 − z2*) until |e3| < ε.
    S2 = 2,
    /// S3: u1 = 0, u2 = −k4·sign(e2) until e2 = 0.
    S3 = 3,
    /// S4: u1 = −k2·e1, u2 = −k4·sign(e2); final.
    S4 = 4,
}

impl Stage {
    /// 1, 2, 3 or 4.
    ///
    /// ```
    /// use nswrist_control::{Controller, HierarchicalSmc, SmcParams, Stage};
    /// use nswrist_geometry::Euler;
    /// assert_eq!(Stage::S3.number(), 3);
    /// // The number is what the controller's status reports.
    /// let mut c = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), 1e-3).unwrap();
    /// c.control(0.0, &Euler::new(1.0, 0.5, 0.1)).unwrap();
    /// assert_eq!(c.status().stage, Some(c.stage().number()));
    /// ```
    pub const fn number(self) -> u8 {
        self as u8
    }
}

/// Parameters of [`HierarchicalSmc`], as in a scenario file: the seven gains of the
/// sliding-mode family, which [`BoundaryLayerParams`] and
/// [`MultiPassParams`](crate::MultiPassParams) compose.
///
/// In a file the keys are flat (`c`, `z2_star`, `k1`, `k2`, `k3`, `k4`, `epsilon`, and
/// `phi` or `margin` for the variants); absent keys take their defaults and unknown keys
/// are refused.
///
/// Defaults: the paper's c = 1, z2* = 0.2, k1 = 20, k2 = 2, k3 = k4 = 1 and this project's
/// ε = 1e-3 (errata).
///
/// ```
/// use nswrist_control::{HierarchicalSmc, SmcParams, Z2Star};
/// use nswrist_geometry::Euler;
/// let p = SmcParams::default();
/// assert_eq!((p.c.value(), p.z2_star, p.k1, p.k2, p.k3, p.k4), (1.0, Z2Star::Value(0.2), 20.0, 2.0, 1.0, 1.0));
/// // A zero band ε is refused by name.
/// let e = HierarchicalSmc::new(Euler::ZERO, SmcParams { epsilon: 0.0, ..p }, 1e-3).unwrap_err();
/// assert_eq!(e.parameter(), Some("epsilon"));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmcParams {
    /// Workspace bound c of |α|, |β| ≤ c (eq. 21), rad: valid by construction.
    pub c: WorkspaceBound,
    /// The level of sin β during S2, or auto.
    pub z2_star: Z2Star,
    /// S2 gain of u1 = −k1·z2*·e3, 1/s.
    pub k1: f64,
    /// S4 gain of u1 = −k2·e1, 1/s.
    pub k2: f64,
    /// Switching gain of u2 in S1–S2, 1/s; must exceed the disturbance bound.
    pub k3: f64,
    /// Switching gain of u2 in S3–S4, 1/s; must exceed the disturbance bound.
    pub k4: f64,
    /// Radius ε of the band |e3| < ε that ends S2, rad.
    pub epsilon: f64,
}

impl Default for SmcParams {
    fn default() -> Self {
        Self {
            c: WorkspaceBound::PAPER,
            z2_star: Z2Star::default(),
            k1: 20.0,
            k2: 2.0,
            k3: 1.0,
            k4: 1.0,
            epsilon: 1e-3,
        }
    }
}

/// Parameters of [`BoundaryLayerSmc`]: the gains of [`SmcParams`] and the layer width `phi`.
///
/// ```
/// use nswrist_control::{BoundaryLayerParams, BoundaryLayerSmc, SmcParams};
/// use nswrist_geometry::Euler;
/// let p = BoundaryLayerParams::default();
/// assert_eq!((p.gains, p.phi), (SmcParams::default(), 0.01));
/// // φ = 0 would be the sign law again: refused by name.
/// let e = BoundaryLayerSmc::new(Euler::ZERO, BoundaryLayerParams { phi: 0.0, ..p }, 1e-3);
/// assert_eq!(e.unwrap_err().parameter(), Some("phi"));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryLayerParams {
    /// The gains of the Theorem's law (flat keys in a file).
    pub gains: SmcParams,
    /// Boundary-layer width φ of sat(s/φ), dimensionless (a width in sin β). Default 0.01.
    pub phi: f64,
}

impl Default for BoundaryLayerParams {
    fn default() -> Self {
        SmcParams::default().with_boundary_layer(0.01)
    }
}

impl SmcParams {
    /// The same gains with sign(s) replaced by sat(s/φ), φ > 0.
    ///
    /// ```
    /// use nswrist_control::SmcParams;
    /// let p = SmcParams { k3: 2.0, ..SmcParams::default() }.with_boundary_layer(0.02);
    /// assert_eq!((p.gains.k3, p.phi), (2.0, 0.02));
    /// // The residual under |d| ≤ D = 0.2 is φ·D/k3 = 2e-3 in sin β (Remark 2).
    /// assert!((p.phi * 0.2 / p.gains.k3 - 2e-3).abs() < 1e-15);
    /// ```
    pub fn with_boundary_layer(self, phi: f64) -> BoundaryLayerParams {
        BoundaryLayerParams { gains: self, phi }
    }
}

impl BoundaryLayerParams {
    /// The same gains with the hard switch sign(s) (the Theorem's law).
    ///
    /// ```
    /// use nswrist_control::{HierarchicalSmc, SmcParams};
    /// use nswrist_geometry::Euler;
    /// let gains = SmcParams { k1: 10.0, ..SmcParams::default() };
    /// let sign = gains.with_boundary_layer(0.05).without_boundary_layer();
    /// assert_eq!(sign, gains);
    /// assert!(HierarchicalSmc::new(Euler::ZERO, sign, 1e-3).is_ok());
    /// ```
    pub fn without_boundary_layer(self) -> SmcParams {
        self.gains
    }
}

/// Validated gains shared by the SMC family.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Gains {
    pub(crate) c: WorkspaceBound,
    pub(crate) k1: f64,
    pub(crate) k2: f64,
    pub(crate) k3: f64,
    pub(crate) k4: f64,
    pub(crate) epsilon: f64,
}

impl Gains {
    pub(crate) fn new(p: &SmcParams) -> Result<Self, ControlError> {
        Ok(Self {
            c: p.c,
            k1: positive("k1", p.k1)?,
            k2: positive("k2", p.k2)?,
            k3: positive("k3", p.k3)?,
            k4: positive("k4", p.k4)?,
            epsilon: positive("epsilon", p.epsilon)?,
        })
    }

    /// Checks that need the sample period.
    pub(crate) fn check_sampled(&self, ts: f64) -> Result<f64, ControlError> {
        let ts = positive("sample_time", ts)?;
        let s = self.c.value().sin();
        sampled(
            "k1",
            self.k1,
            self.k1 * s * s,
            ts,
            "k1*sin^2(c)*sample_time",
            "the sampled S2 decay",
        )?;
        sampled(
            "k2",
            self.k2,
            self.k2,
            ts,
            "k2*sample_time",
            "the sampled S4 decay",
        )?;
        Ok(ts)
    }

    /// The validated fixed z2*, or nothing for auto.
    pub(crate) fn check_z2_star(&self, z: Z2Star) -> Result<Option<f64>, ControlError> {
        match z {
            Z2Star::Auto => Ok(None),
            Z2Star::Value(v) => {
                check_z2_value(self.c, v)?;
                Ok(Some(v))
            }
        }
    }
}

fn check_z2_value(c: WorkspaceBound, v: f64) -> Result<(), ControlError> {
    if v.is_finite() && v != 0.0 && v.abs() <= c.value().sin() {
        Ok(())
    } else {
        Err(ControlError::InvalidParameter {
            parameter: "z2_star",
            value: v,
            reason: "must satisfy 0 < |z2_star| <= sin c",
        })
    }
}

/// `Infeasible` unless |α|, |β| ≤ c.
pub(crate) fn check_in_bound(
    c: WorkspaceBound,
    q: &Euler,
    alpha: &'static str,
    beta: &'static str,
) -> Result<(), ControlError> {
    let cv = c.value();
    for (quantity, value) in [(alpha, q.alpha), (beta, q.beta)] {
        if value.is_nan() || value.abs() > cv {
            return Err(ControlError::Infeasible {
                quantity,
                value,
                limit: cv,
            });
        }
    }
    Ok(())
}

/// The sign function with sign(0) = 0.
pub(crate) fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// How u2 switches: sign(s) (the Theorem), sat(s/φ) (Remark 2), the implicit
/// discretization of sign(s) ([`crate::ImplicitSmc`]) or the super-twisting algorithm
/// ([`crate::SuperTwistingSmc`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Switch {
    Sign,
    Saturation { phi: f64 },
    Implicit { ts: f64 },
    SuperTwisting(TwistGains),
}

impl Switch {
    /// sign(s) or sat(s/φ): the memoryless switches (the implicit and super-twisting
    /// laws compute u2 in [`Hierarchy::control_z_smooth`] instead).
    pub(crate) fn apply(self, s: f64) -> f64 {
        match self {
            Self::Saturation { phi } => (s / phi).clamp(-1.0, 1.0),
            _ => sign(s),
        }
    }

    /// Half-width of the band in which "s = 0" counts as reached: one sample of travel at
    /// the gain, k·Ts, widened to φ for the boundary layer (inside it s approaches 0 only
    /// exponentially, and under a disturbance only to a residual below φ). The implicit
    /// law lands within |∫ cos β·d| ≤ D·Ts < k·Ts of the surface and the super-twisting
    /// law's first crossing is at most k·Ts deep (its guard), so both keep k·Ts.
    pub(crate) fn band(self, gain: f64, ts: f64) -> f64 {
        match self {
            Self::Saturation { phi } => (gain * ts).max(phi),
            _ => gain * ts,
        }
    }
}

/// "s = 0 reached": inside the band, or s changed sign since the previous sample.
pub(crate) fn reached(s: f64, prev: f64, band: f64) -> bool {
    s.abs() <= band || (prev.is_finite() && s * prev <= 0.0)
}

/// What [`check_single_pass`] and [`auto_z2_star`] predict for one pass S1 → S4.
///
/// ```
/// use nswrist_control::{SmcParams, Z2Star, auto_z2_star};
/// use nswrist_geometry::Euler;
/// let auto = SmcParams { z2_star: Z2Star::Auto, ..SmcParams::default() };
/// let plan = auto_z2_star(&auto, &Euler::ZERO, &Euler::new(1.0, 0.5, 0.1)).unwrap();
/// // eq. 24 at home: α ends S2 at e1(0) − e3(0)/z2*, within the margin 0.95·c.
/// assert!((plan.alpha_final - (1.0 - 0.1 / plan.z2_star)).abs() < 1e-12);
/// assert!(plan.alpha_final.abs() <= 0.95 && plan.sin_beta_s2 == plan.z2_star);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SinglePassPlan {
    /// The level z2* of e2 during S2.
    pub z2_star: f64,
    /// The absolute sin β during S2, z2d + z2*.
    pub sin_beta_s2: f64,
    /// The absolute α at the end of S2, α_d + e1(0) − e3(0)/z2* (eq. 24), rad.
    pub alpha_final: f64,
}

/// Estimated time (s) of one pass without disturbance, the cost [`auto_z2_star`] minimises:
/// |z2* − e2(0)|/k3 + ln(|e3(0)|/ε)/(k1·z2*²) + |z2*|/k4 + ln(|e1 after S2|/ε)/k2
/// (each log term clamped at 0).
pub(crate) fn estimated_time(z: f64, e: &ChainState, g: &Gains) -> f64 {
    let log_ratio = |x: f64| (x.abs() / g.epsilon).ln().max(0.0);
    let e1_final = e.z1 - e.z3 / z;
    (z - e.z2).abs() / g.k3
        + log_ratio(e.z3) / (g.k1 * z * z)
        + z.abs() / g.k4
        + log_ratio(e1_final) / g.k2
}

/// The fastest z2* with 0 < |z2*| ≤ `cap`, |z2d + z2*| ≤ `sin_beta_max` and
/// |α_d + e1 − e3/z2*| ≤ `alpha_max`, by grid search; `None` if there is none.
pub(crate) fn search_z2_star(
    e: &ChainState,
    zd: &ChainState,
    cap: f64,
    sin_beta_max: f64,
    alpha_max: f64,
    g: &Gains,
) -> Option<SinglePassPlan> {
    let mut best: Option<(SinglePassPlan, f64)> = None;
    for sgn in [1.0, -1.0] {
        for i in 1..=AUTO_GRID {
            let z = sgn * cap * i as f64 / AUTO_GRID as f64;
            let sin_beta_s2 = zd.z2 + z;
            let alpha_final = zd.z1 + e.z1 - e.z3 / z;
            if sin_beta_s2.abs() > sin_beta_max || alpha_final.abs() > alpha_max {
                continue;
            }
            let t = estimated_time(z, e, g);
            if best.is_none_or(|(_, tb)| t < tb) {
                let plan = SinglePassPlan {
                    z2_star: z,
                    sin_beta_s2,
                    alpha_final,
                };
                best = Some((plan, t));
            }
        }
    }
    best.map(|(plan, _)| plan)
}

/// Check that one pass S1 → S4 with the given z2* keeps |α|, |β| ≤ c from `start` to `goal`.
///
/// Checks, in this order, each as an error naming what fails:
/// - 0 < |z2*| ≤ sin c ([`ControlError::InvalidParameter`] `z2_star`);
/// - the start and the goal lie in |α|, |β| ≤ c (`start alpha`, `goal beta`, …);
/// - the absolute sin β during S2, z2d + z2*, has magnitude ≤ sin c;
/// - the absolute α at the end of S2, α_d + e1(0) − e3(0)/z2*, has magnitude ≤ c (eq. 24
///   in error coordinates with the absolute bound).
///
/// These suffice: β moves monotonically between its start, asin(z2d + z2*) and β_d, and α
/// monotonically from α(0) to the end of S2 (e3 never changes sign in S2) and then to α_d.
///
/// ```
/// use nswrist_control::check_single_pass;
/// use nswrist_geometry::{Euler, WorkspaceBound};
/// let c = WorkspaceBound::new(1.0).unwrap();
/// let plan = check_single_pass(c, 0.2, &Euler::ZERO, &Euler::new(1.0, 0.5, 0.1)).unwrap();
/// assert!((plan.alpha_final - 0.5).abs() < 1e-12); // 1 − 0.1/0.2
/// // The errata's start (0, 0, 0.9) has no feasible single pass at z2* = 0.5:
/// assert!(check_single_pass(c, 0.5, &Euler::ZERO, &Euler::new(0.0, 0.0, 0.9)).is_err());
/// ```
///
/// # Errors
/// As listed, and model errors for |β| ≥ π/2.
///
/// Reference: eqs. 21, 24.
pub fn check_single_pass(
    c: WorkspaceBound,
    z2_star: f64,
    goal: &Euler,
    start: &Euler,
) -> Result<SinglePassPlan, ControlError> {
    check_z2_value(c, z2_star)?;
    check_in_bound(c, start, "start alpha", "start beta")?;
    check_in_bound(c, goal, "goal alpha", "goal beta")?;
    let g = ChainGoal::new(goal)?;
    let e = g.error(&ChainState::from_euler(start)?);
    let zd = g.chain();
    let sin_c = c.value().sin();
    let sin_beta_s2 = zd.z2 + z2_star;
    if sin_beta_s2.abs() > sin_c {
        return Err(ControlError::Infeasible {
            quantity: "sin(beta) during S2, z2d + z2_star",
            value: sin_beta_s2,
            limit: sin_c,
        });
    }
    let alpha_final = zd.z1 + e.z1 - e.z3 / z2_star;
    if alpha_final.abs() > c.value() {
        return Err(ControlError::Infeasible {
            quantity: "final alpha of S2 (eq. 24), alpha_d + e1(0) - e3(0)/z2_star",
            value: alpha_final,
            limit: c.value(),
        });
    }
    Ok(SinglePassPlan {
        z2_star,
        sin_beta_s2,
        alpha_final,
    })
}

/// The automatic z2* (`z2_star = "auto"`): the feasible z2* of least estimated time,
/// with the margin [`AUTO_MARGIN_FRACTION`].
///
/// The estimate, without disturbance, is the sum of the stage durations
/// |z2* − e2(0)|/k3 + ln(|e3(0)|/ε)/(k1·z2*²) + |z2*|/k4 + ln(|α_final − α_d|/ε)/k2
/// (log terms clamped at 0), minimised over a grid of 1000 values of each sign.
///
/// Candidates are 0 < |z2*| ≤ sin c of both signs with |z2d + z2*| ≤ sin(0.95·c) and
/// |α_d + e1(0) − e3(0)/z2*| ≤ 0.95·c. Larger |z2*| makes S2 faster (rate k1·z2*²) but
/// costs S1/S3 travel |z2*|/k3, |z2*|/k4 and a longer S4; the sign decides on which side
/// α's excursion goes. `params.z2_star` is ignored.
///
/// ```
/// use nswrist_control::{auto_z2_star, SmcParams};
/// use nswrist_geometry::Euler;
/// let plan = auto_z2_star(&SmcParams::default(), &Euler::ZERO, &Euler::new(1.0, 0.5, 0.1)).unwrap();
/// assert!(plan.z2_star > 0.5 && plan.z2_star < 0.7);
/// ```
///
/// # Errors
/// Invalid gains or bound; a start or goal outside |α|, |β| ≤ c; and
/// [`ControlError::NoSinglePass`] when no z2* qualifies.
pub fn auto_z2_star(
    params: &SmcParams,
    goal: &Euler,
    start: &Euler,
) -> Result<SinglePassPlan, ControlError> {
    let g = Gains::new(params)?;
    check_in_bound(g.c, start, "start alpha", "start beta")?;
    check_in_bound(g.c, goal, "goal alpha", "goal beta")?;
    let cg = ChainGoal::new(goal)?;
    let e = cg.error(&ChainState::from_euler(start)?);
    auto_plan(&g, &cg, &e)
}

fn auto_plan(g: &Gains, goal: &ChainGoal, e: &ChainState) -> Result<SinglePassPlan, ControlError> {
    let c = g.c.value();
    let inner = c * (1.0 - AUTO_MARGIN_FRACTION);
    search_z2_star(e, &goal.chain(), c.sin(), inner.sin(), inner, g).ok_or(
        ControlError::NoSinglePass {
            e1: e.z1,
            e3: e.z3,
            c,
        },
    )
}

/// β and cos β from the chain coordinate z2 = sin β (|β| < π/2, so cos β > 0):
/// asin z2 and √((1 − z2)(1 + z2)), which keeps its relative accuracy near |z2| = 1. The
/// laws work in chain coordinates ([`Controller::control_chain`](crate::Controller::control_chain)),
/// so `control` and `control_at` give the same bits.
fn beta_cos(z2: f64) -> (f64, f64) {
    (z2.asin(), ((1.0 - z2) * (1.0 + z2)).sqrt())
}

/// How far the error e3 may leave Ω1 = {|e3| < ε} in S3, in units of ε, before the law
/// starts the Theorem again from the present state (an addition to the paper).
///
/// S3 holds u1 = 0, so in the chain form ė3 = e2·u1 = 0 (eq. 18) whatever the switch:
/// e3 keeps the value S2 left, below ε. Only a motion the chain form does not model moves
/// it there: a limb stuck while S3 holds v1 = 0 moves α, and with z2 far from zero in S3
/// the platform's γ moves too. Without a restart S4 then converges α and β and leaves γ
/// off for ever (5.0e-3 rad in a validation trial of the `faults` check with a limb stuck
/// for 50 ms). S4 is not watched: there ė3 = e2·u1 ≠ 0 by design, and a boundary layer's
/// residual e2 moves e3 past ε in a fault-free run (see [`BoundaryLayerSmc`]).
pub const RESTART_BAND: f64 = 2.0;

/// The stage machine shared by [`HierarchicalSmc`], [`BoundaryLayerSmc`],
/// [`ImplicitSmc`](crate::ImplicitSmc) and [`SuperTwistingSmc`](crate::SuperTwistingSmc):
/// the stages, their latched transitions and u1 are the Theorem's; the
/// laws differ only in how u2 drives the sliding variable ([`Switch`]). One addition:
/// when e3 leaves [`RESTART_BAND`]·ε in S3, the Theorem starts again from there.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Hierarchy {
    goal_q: Euler,
    goal: ChainGoal,
    gains: Gains,
    z2_config: Option<f64>,
    switch: Switch,
    /// The bands of "s = 0 reached" in S1 (gain k3) and S3 (k4), fixed for the run.
    bands: [f64; 2],
    z2_star: Option<f64>,
    stage: Stage,
    started: bool,
    prev_s: f64,
    s: f64,
    /// The absolute β on each stage's surface, asin(z2d + z2*) for S1–S2 and β_d for
    /// S3–S4 (latched at the start; read by the implicit and super-twisting laws).
    surface_beta: [f64; 2],
    /// The super-twisting law's state (unused by the other switches).
    twist: Twist,
    /// A restart from S3 was refused (the present state is not a start the Theorem
    /// admits); not tried again until S3 is entered anew.
    restart_refused: bool,
}

impl Hierarchy {
    pub(crate) fn new(
        goal: Euler,
        p: &SmcParams,
        switch: Switch,
        ts: f64,
    ) -> Result<Self, ControlError> {
        let gains = Gains::new(p)?;
        let ts = gains.check_sampled(ts)?;
        let z2_config = gains.check_z2_star(p.z2_star)?;
        check_in_bound(gains.c, &goal, "goal alpha", "goal beta")?;
        Ok(Self {
            goal_q: goal,
            goal: ChainGoal::new(&goal)?,
            gains,
            z2_config,
            switch,
            bands: [switch.band(gains.k3, ts), switch.band(gains.k4, ts)],
            z2_star: z2_config,
            stage: Stage::S1,
            started: false,
            prev_s: f64::NAN,
            s: f64::NAN,
            surface_beta: [f64::NAN; 2],
            twist: Twist::default(),
            restart_refused: false,
        })
    }

    pub(crate) fn start(&mut self, q0: &Euler) -> Result<(), ControlError> {
        check_in_bound(self.gains.c, q0, "start alpha", "start beta")?;
        let e = self.goal.error(&ChainState::from_euler(q0)?);
        self.prev_s = f64::NAN;
        if e.z3.abs() < self.gains.epsilon {
            // Already in Ω1: the Theorem goes straight to S3, S2 is never used.
            self.z2_star = self.z2_config;
            self.stage = Stage::S3;
        } else {
            let plan = match self.z2_config {
                Some(v) => check_single_pass(self.gains.c, v, &self.goal_q, q0)?,
                None => auto_plan(&self.gains, &self.goal, &e)?,
            };
            self.z2_star = Some(plan.z2_star);
            self.stage = Stage::S1;
        }
        if matches!(
            self.switch,
            Switch::Implicit { .. } | Switch::SuperTwisting(_)
        ) {
            // |z2d + z2*| ≤ sin c < 1 (checked above), so the arcsine is defined.
            let level = self.goal.chain().z2 + self.z2_star.unwrap_or(0.0);
            self.surface_beta = [level.asin(), self.goal_q.beta];
            let s0 = match self.stage {
                Stage::S1 | Stage::S2 => e.z2 - self.z2_star.unwrap_or(0.0),
                Stage::S3 | Stage::S4 => e.z2,
            };
            if let Switch::SuperTwisting(g) = self.switch {
                self.twist = Twist::start(&g, self.stage_index(), s0, self.surface_level());
            }
        }
        self.started = true;
        Ok(())
    }

    /// 0 for S1–S2 (s = e2 − z2*, gain k3), 1 for S3–S4 (s = e2, gain k4).
    fn stage_index(&self) -> usize {
        match self.stage {
            Stage::S1 | Stage::S2 => 0,
            Stage::S3 | Stage::S4 => 1,
        }
    }

    /// The absolute sin β on the current stage's surface: z2d + z2* or z2d.
    fn surface_level(&self) -> f64 {
        let zd = self.goal.chain().z2;
        match self.stage {
            Stage::S1 | Stage::S2 => zd + self.z2_star.unwrap_or(0.0),
            Stage::S3 | Stage::S4 => zd,
        }
    }

    /// The Theorem's stages at z, once started: moves the stage forward (several may pass
    /// in one sample) and gives (e, u1, s, k) of the stage reached and whether S3 was
    /// entered from S1–S2 in this sample.
    #[inline(always)]
    fn advance(&mut self, z: &ChainState) -> (ChainState, f64, f64, f64, bool) {
        let e = self.goal.error(z);
        let g = self.gains;
        let mut entered_s3 = false;
        loop {
            let z2s = self.z2_star.unwrap_or(0.0);
            match self.stage {
                Stage::S3 if e.z3.abs() >= RESTART_BAND * g.epsilon && !self.restart_refused => {
                    // The start's checks and plan, from the present state (RESTART_BAND).
                    let restarted = z.to_euler().ok().is_some_and(|q| self.start(&q).is_ok());
                    self.restart_refused = !restarted;
                }
                Stage::S1 | Stage::S2 if e.z3.abs() < g.epsilon => {
                    self.stage = Stage::S3;
                    self.prev_s = f64::NAN;
                    self.restart_refused = false;
                    entered_s3 = true;
                }
                Stage::S1 if reached(e.z2 - z2s, self.prev_s, self.bands[0]) => {
                    self.stage = Stage::S2;
                }
                Stage::S3 if reached(e.z2, self.prev_s, self.bands[1]) => {
                    self.stage = Stage::S4;
                }
                _ => break,
            }
        }
        let z2s = self.z2_star.unwrap_or(0.0);
        let (u1, s, k) = match self.stage {
            Stage::S1 => (0.0, e.z2 - z2s, g.k3),
            Stage::S2 => (-g.k1 * z2s * e.z3, e.z2 - z2s, g.k3),
            Stage::S3 => (0.0, e.z2, g.k4),
            Stage::S4 => (-g.k2 * e.z1, e.z2, g.k4),
        };
        self.prev_s = s;
        self.s = s;
        (e, u1, s, k, entered_s3)
    }

    /// The law at z, once started, for the memoryless switches (sign, saturation).
    pub(crate) fn control_z(&mut self, z: &ChainState) -> Result<ChainInput, ControlError> {
        let (_, u1, s, k, _) = self.advance(z);
        Ok(ChainInput::new(u1, -k * self.switch.apply(s)))
    }

    /// The law at z, once started, for the implicit and super-twisting switches: a
    /// function apart from [`Hierarchy::control_z`], so that the sign laws' sample is not
    /// lengthened by these two (the instruction gate measures it).
    pub(crate) fn control_z_smooth(&mut self, z: &ChainState) -> Result<ChainInput, ControlError> {
        let (e, u1, s, k, entered_s3) = self.advance(z);
        let (beta, cos_beta) = beta_cos(z.z2);
        let pair = self.stage_index();
        let u2 = match self.switch {
            Switch::Implicit { ts } => implicit_u2(self.surface_beta[pair], beta, cos_beta, k, ts),
            Switch::SuperTwisting(tg) => {
                if entered_s3 {
                    // The surface changed to e2 = 0: restart the integral so that u2 is
                    // continuous.
                    self.twist.restart(&tg, 1, e.z2, self.goal.chain().z2);
                }
                self.twist.step(&tg, pair, s, k, beta, cos_beta)
            }
            Switch::Sign | Switch::Saturation { .. } => -k * self.switch.apply(s),
        };
        Ok(ChainInput::new(u1, u2))
    }

    pub(crate) fn status(&self) -> ControllerStatus {
        ControllerStatus {
            stage: Some(self.stage.number()),
            sliding: self.s.is_finite().then_some(self.s),
        }
    }

    /// Whether the start has run.
    pub(crate) fn is_started(&self) -> bool {
        self.started
    }

    /// The current stage.
    pub(crate) fn stage(&self) -> Stage {
        self.stage
    }

    /// The z2* in use.
    pub(crate) fn z2_star(&self) -> Option<f64> {
        self.z2_star
    }
}

/// The hierarchical sliding-mode controller of the Theorem, in error coordinates about a goal.
///
/// ```text
/// S1: u1 = 0,            u2 = −k3·sign(e2 − z2*)   until e2 = z2*
/// S2: u1 = −k1·z2*·e3,   u2 = −k3·sign(e2 − z2*)   until |e3| < ε   (Ω1)
/// S3: u1 = 0,            u2 = −k4·sign(e2)         until e2 = 0     (Ω3)
/// S4: u1 = −k2·e1,       u2 = −k4·sign(e2)         final
/// ```
///
/// In S2, ė3 = z2*·u1 = −k1·z2*²·e3, so e3(t) = e3(0)·exp(−k1·z2*²·t) (errata; the paper
/// prints exp(−k1·z2*·t)) and α ends at α_d + e1(0) − e3(0)/z2* (eq. 24).
///
/// **Sampled use.** "e2 = z2*" and "e2 = 0" count as reached inside a band of one sample
/// of travel, |s| ≤ k3·Ts (k4·Ts), or when s changes sign between two samples (which
/// catches a disturbed step across the band). Stages move forward; a chattering s never
/// sends the controller back. If |e3(0)| < ε the controller starts in S3. Beyond the
/// paper: if |e3| leaves [`RESTART_BAND`]·ε in S3 (a fault the chain form does not
/// model, such as a stuck limb), the Theorem starts again from there.
///
/// **Domain.** Start and goal in |α|, |β| ≤ c, and z2* feasible ([`check_single_pass`]),
/// checked at [`Controller::start`](crate::Controller::start). **Guarantee.** |α|, |β| ≤ c throughout (up to one
/// sample of chattering in β), e2 → 0 and e1 → 0, |e3| ends at about ε; robust to a
/// disturbance on β̇ smaller than k3 and k4 (times cos β).
///
/// ```
/// use nswrist_control::{Controller, HierarchicalSmc, SmcParams, Stage};
/// use nswrist_geometry::Euler;
/// use nswrist_model::flow;
/// let ts = 1e-3;
/// let mut c = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), ts).unwrap();
/// // The paper's run from (1, 0.5, 0.1), without disturbance, the exact hold of eq. 16.
/// let (mut q, mut worst, mut s2_at) = (Euler::new(1.0, 0.5, 0.1), 0.0f64, None);
/// for k in 0..10_000 {
///     let u = c.control(k as f64 * ts, &q).unwrap();
///     if c.stage() == Stage::S2 && s2_at.is_none() {
///         s2_at = Some(k as f64 * ts);
///     }
///     q = flow(&q, u.to_euler_input(q.beta).unwrap(), ts);
///     worst = worst.max(q.alpha.abs()).max(q.beta.abs());
/// }
/// // S1 takes sin β from sin 0.5 to 0.2 at k3 = 1, about 0.28 s; the bound c = 1 holds.
/// assert!((s2_at.unwrap() - 0.28).abs() < 0.01 && worst <= 1.0);
/// // In S4 at 10 s: α converging, β within one sample of chattering k4·Ts, |γ| < ε.
/// assert_eq!(c.stage(), Stage::S4);
/// assert!(q.alpha.abs() < 1e-3 && q.beta.abs() < 1e-3 && q.gamma.abs() < 1e-3);
/// ```
///
/// Reference: eqs. 21–24 (Theorem), errata.
#[derive(Clone, Copy, Debug)]
pub struct HierarchicalSmc(Hierarchy);

impl HierarchicalSmc {
    /// A controller to the absolute orientation `goal`, run at sample period `ts` (s).
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] naming the parameter: gains, ε or Ts not
    /// positive and finite, c outside (0, π/2), z2* outside 0 < |z2*| ≤ sin c,
    /// k1·sin²c·Ts ≥ 1 or k2·Ts ≥ 1; [`ControlError::Infeasible`] for a goal outside c.
    ///
    /// ```
    /// use nswrist_control::{ControlError, HierarchicalSmc, SmcParams};
    /// use nswrist_geometry::Euler;
    /// // The paper's gains (Section VI) at Ts = 1 ms, to home.
    /// assert!(HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), 1e-3).is_ok());
    /// let slow = SmcParams { k3: -1.0, ..SmcParams::default() };
    /// assert!(matches!(
    ///     HierarchicalSmc::new(Euler::ZERO, slow, 1e-3),
    ///     Err(ControlError::InvalidParameter { parameter: "k3", .. })
    /// ));
    /// ```
    pub fn new(goal: Euler, params: SmcParams, ts: f64) -> Result<Self, ControlError> {
        Ok(Self(Hierarchy::new(goal, &params, Switch::Sign, ts)?))
    }
}

/// The stage accessors and the [`Controller`](crate::Controller) impl of a newtype over [`Hierarchy`]: the
/// hierarchical laws differ only in their switching function.
macro_rules! hierarchy_controller {
    ($law:ident, $name:expr) => {
        $crate::smc::hierarchy_controller!($law, $name, control_z);
    };
    ($law:ident, $name:expr, $control:ident) => {
        impl $law {
            /// The current stage.
            ///
            /// ```
            /// use nswrist_control::{Controller, Stage};
            /// use nswrist_geometry::Euler;
            #[doc = concat!("let mut c = nswrist_control::", stringify!($law), "::new(")]
            #[doc = concat!("    Euler::ZERO, ", stringify!($law), "_params(), 1e-3).unwrap();")]
            /// // From the paper's start (eq. 25) the Theorem begins with S1.
            /// c.control(0.0, &Euler::new(1.0, 0.5, 0.1)).unwrap();
            /// assert_eq!(c.stage(), Stage::S1);
            /// # #[allow(non_snake_case, dead_code)] fn HierarchicalSmc_params() -> nswrist_control::SmcParams { Default::default() }
            /// # #[allow(non_snake_case, dead_code)] fn BoundaryLayerSmc_params() -> nswrist_control::BoundaryLayerParams { Default::default() }
            /// # #[allow(non_snake_case, dead_code)] fn ImplicitSmc_params() -> nswrist_control::SmcParams { Default::default() }
            /// # #[allow(non_snake_case, dead_code)] fn SuperTwistingSmc_params() -> nswrist_control::SuperTwistingParams { Default::default() }
            /// ```
            pub fn stage(&self) -> $crate::Stage {
                self.0.stage()
            }

            /// The z2* in use (latched at the start for auto; `None` before it, or when the
            /// start skipped S2 under auto).
            ///
            /// ```
            /// use nswrist_control::Controller;
            /// use nswrist_geometry::Euler;
            #[doc = concat!("let mut c = nswrist_control::", stringify!($law), "::new(")]
            #[doc = concat!("    Euler::ZERO, ", stringify!($law), "_params(), 1e-3).unwrap();")]
            /// c.control(0.0, &Euler::new(1.0, 0.5, 0.1)).unwrap();
            /// // The paper's z2* = 0.2 (Section VI), the default.
            /// assert_eq!(c.z2_star(), Some(0.2));
            /// # #[allow(non_snake_case, dead_code)] fn HierarchicalSmc_params() -> nswrist_control::SmcParams { Default::default() }
            /// # #[allow(non_snake_case, dead_code)] fn BoundaryLayerSmc_params() -> nswrist_control::BoundaryLayerParams { Default::default() }
            /// # #[allow(non_snake_case, dead_code)] fn ImplicitSmc_params() -> nswrist_control::SmcParams { Default::default() }
            /// # #[allow(non_snake_case, dead_code)] fn SuperTwistingSmc_params() -> nswrist_control::SuperTwistingParams { Default::default() }
            /// ```
            pub fn z2_star(&self) -> Option<f64> {
                self.0.z2_star()
            }
        }

        impl $crate::Controller for $law {
            #[inline]
            fn control_chain(
                &mut self,
                _t: f64,
                z: &nswrist_model::ChainState,
            ) -> Result<nswrist_model::ChainInput, $crate::ControlError> {
                self.0.$control(z)
            }

            fn is_started(&self) -> bool {
                self.0.is_started()
            }

            /// Checks the start and goal bounds and z2*
            /// ([`check_single_pass`](crate::check_single_pass)), picks auto z2*.
            fn start(
                &mut self,
                _t0: f64,
                q0: &nswrist_geometry::Euler,
            ) -> Result<(), $crate::ControlError> {
                self.0.start(q0)
            }

            /// Stage 1–4 and the sliding variable s (e2 − z2* in S1–S2, e2 in S3–S4).
            fn status(&self) -> $crate::ControllerStatus {
                self.0.status()
            }

            fn name(&self) -> &'static str {
                $name
            }
        }
    };
}
pub(crate) use hierarchy_controller;

hierarchy_controller!(HierarchicalSmc, crate::names::HIERARCHICAL_SMC);

/// The hierarchical sliding mode with sign(s) replaced by sat(s/φ) (Remark 2).
///
/// Same stages as [`HierarchicalSmc`]; u2 = −k3·sat((e2 − z2*)/φ) and −k4·sat(e2/φ).
/// "s = 0" counts as reached at |s| ≤ max(k·Ts, φ).
///
/// **What it gives up.** Inside the layer u2 is a linear feedback of gain k/φ, so a
/// disturbance d on ż2 (|d| ≤ D < k) is no longer rejected exactly: s settles to a residual
/// |s| ≤ φ·D/k (< φ) instead of one sample of chattering. That residual enters ė3 = e2·u1
/// during S4, so the final |e3| can exceed ε by about φ·(D/k)·|e1 at S4|, and β keeps an
/// offset of about φ·D/k under a persistent disturbance. In exchange u2 is continuous (no
/// chattering). With D > k neither variant holds its sliding surface.
///
/// ```
/// use nswrist_control::{BoundaryLayerParams, BoundaryLayerSmc, Controller, Stage};
/// use nswrist_geometry::Euler;
/// use nswrist_model::{EulerInput, flow};
/// let (ts, d) = (1e-3, 0.2); // a constant disturbance of 0.2 rad/s on β̇
/// let mut c = BoundaryLayerSmc::new(Euler::ZERO, BoundaryLayerParams::default(), ts).unwrap();
/// let mut q = Euler::new(1.0, 0.5, 0.1);
/// for k in 0..1500 {
///     let u = c.control(k as f64 * ts, &q).unwrap();
///     let v = u.to_euler_input(q.beta).unwrap();
///     q = flow(&q, EulerInput::new(v.v1, v.v2 + d), ts);
/// }
/// // Sliding in S2: s = sin β − 0.2 settles at φ·cos β·d/k3, below φ·D/k3 = 2e-3.
/// let s = c.status().sliding.unwrap();
/// assert_eq!(c.stage(), Stage::S2);
/// assert!(s > 0.0 && s < 2e-3 && (s - 0.01 * q.beta.cos() * d).abs() < 1e-5);
/// ```
///
/// Reference: Remark 2.
#[derive(Clone, Copy, Debug)]
pub struct BoundaryLayerSmc(Hierarchy);

impl BoundaryLayerSmc {
    /// A controller to `goal`, run at sample period `ts` (s).
    ///
    /// # Errors
    /// As [`HierarchicalSmc::new`], and `phi` not positive and finite.
    ///
    /// ```
    /// use nswrist_control::{BoundaryLayerSmc, Controller, SmcParams};
    /// use nswrist_geometry::Euler;
    /// let p = SmcParams::default().with_boundary_layer(0.01);
    /// let mut c = BoundaryLayerSmc::new(Euler::ZERO, p, 1e-3).unwrap();
    /// // Half a layer above the surface sin β = 0.2: u2 = −k3·sat(0.005/0.01) = −0.5.
    /// let u = c.control(0.0, &Euler::new(1.0, 0.205f64.asin(), 0.1)).unwrap();
    /// assert!((u.u2 - -0.5).abs() < 1e-12);
    /// let e = BoundaryLayerSmc::new(Euler::ZERO, SmcParams::default().with_boundary_layer(f64::NAN), 1e-3);
    /// assert_eq!(e.unwrap_err().parameter(), Some("phi"));
    /// ```
    pub fn new(goal: Euler, params: BoundaryLayerParams, ts: f64) -> Result<Self, ControlError> {
        let phi = positive("phi", params.phi)?;
        Ok(Self(Hierarchy::new(
            goal,
            &params.without_boundary_layer(),
            Switch::Saturation { phi },
            ts,
        )?))
    }
}

hierarchy_controller!(BoundaryLayerSmc, crate::names::BOUNDARY_LAYER_SMC);

#[cfg(test)]
mod tests {
    use super::*;

    /// sign(0) = 0 (also for −0): at s = 0 the switch commands nothing, either way.
    #[test]
    fn sign_is_zero_at_zero_and_unit_elsewhere() {
        assert_eq!(sign(0.0), 0.0);
        assert_eq!(sign(-0.0), 0.0);
        assert_eq!(sign(1e-300), 1.0);
        assert_eq!(sign(-1e-300), -1.0);
        assert_eq!(Switch::Sign.apply(0.0), 0.0);
        assert_eq!(Switch::Saturation { phi: 0.1 }.apply(0.05), 0.5);
    }

    /// The band is one sample of travel k·Ts for sign(s), at least φ for sat(s/φ).
    #[test]
    fn band_is_one_sample_of_travel_widened_to_phi() {
        assert_eq!(Switch::Sign.band(2.0, 0.25), 0.5);
        assert_eq!(Switch::Saturation { phi: 0.75 }.band(2.0, 0.25), 0.75);
        assert_eq!(Switch::Saturation { phi: 0.125 }.band(2.0, 0.25), 0.5);
    }

    /// "Reached" means inside the band or a crossing of s = 0 since the previous sample;
    /// two samples on the same side are no crossing, whatever their magnitudes.
    #[test]
    fn reached_needs_the_band_or_a_crossing() {
        assert!(reached(0.05, 1.0, 0.1));
        assert!(reached(0.5, -0.5, 0.1));
        assert!(reached(-1e-200, 1e200, 0.0));
        // The previous sample on the surface itself.
        assert!(reached(0.5, 0.0, 0.1));
        assert!(!reached(0.5, 0.6, 0.1));
        assert!(!reached(1e-200, 1e200, 0.0));
        assert!(!reached(0.5, f64::NAN, 0.1));
    }

    /// The documented cost, by hand: with |e3| < ε and e1 after S2 below ε the log terms
    /// vanish and the time is |z2* − e2(0)|/k3 + |z2*|/k4.
    #[test]
    fn estimated_time_without_log_terms() {
        let p = SmcParams {
            k3: 0.5,
            k4: 4.0,
            epsilon: 1e-3,
            ..SmcParams::default()
        };
        let g = Gains::new(&p).unwrap();
        let e = ChainState::new(1e-4, -0.5, 1e-5);
        // e1 after S2 = 1e-4 − 1e-5/0.5 = 8e-5 < ε.
        let t = estimated_time(0.5, &e, &g);
        assert!((t - (1.0 / 0.5 + 0.5 / 4.0)).abs() < 1e-15, "{t}");
        // The log terms: ln(|e3|/ε)/(k1·z²) + ln(|e1_final|/ε)/k2.
        let e = ChainState::new(0.0, 0.5, 0.1);
        let t = estimated_time(0.5, &e, &g);
        let want = 100f64.ln() / (20.0 * 0.25) + 0.5 / 4.0 + 200f64.ln() / 2.0;
        assert!((t - want).abs() < 1e-12, "{t} vs {want}");
    }

    /// The two parameter conversions keep every gain.
    #[test]
    fn boundary_layer_conversions_round_trip() {
        let p = SmcParams {
            c: WorkspaceBound::new(0.8).unwrap(),
            z2_star: Z2Star::Value(-0.3),
            k1: 7.0,
            k2: 3.0,
            k3: 1.5,
            k4: 2.5,
            epsilon: 1e-4,
        };
        let b = p.with_boundary_layer(0.03);
        assert_eq!(b.gains, p);
        assert_eq!(b.phi, 0.03);
        assert_eq!(b.without_boundary_layer(), p);
    }

    /// The search admits a z2* exactly on either bound (|z2d + z2*| ≤ sin_beta_max,
    /// |α_final| ≤ alpha_max). Here time falls with |z2*| up to the cap 0.5 (the S2 term
    /// ln(|e3|/ε)/(k1·z2*²) dominates), so the fastest is z2* = 0.5, on both bounds.
    #[test]
    fn search_admits_z2_star_on_the_bounds() {
        let g = Gains::new(&SmcParams::default()).unwrap();
        let e = ChainState::new(0.1, 0.0, 0.5);
        let zd = ChainState::new(0.0, 0.0, 0.0);
        let alpha_at_cap = zd.z1 + e.z1 - e.z3 / 0.5;
        let plan = search_z2_star(&e, &zd, 0.5, 0.5, alpha_at_cap.abs(), &g).unwrap();
        assert_eq!(plan.z2_star, 0.5);
        assert_eq!(plan.sin_beta_s2, 0.5);
        assert_eq!(plan.alpha_final, alpha_at_cap);
        // A bound on α just below: no |z2*| ≤ 0.5 gives |0.1 − 0.5/z2*| below 0.9.
        assert!(search_z2_star(&e, &zd, 0.5, 0.5, alpha_at_cap.abs() - 1e-9, &g).is_none());
    }

    /// Of candidates of equal estimated time the first found is kept, so the plan does
    /// not depend on how ties fall: with e1 = e2 = 0 the time of −z2* is that of z2* to
    /// the bit, and the positive one (searched first) wins.
    #[test]
    fn of_equally_fast_z2_stars_the_first_is_kept() {
        let g = Gains::new(&SmcParams::default()).unwrap();
        let e = ChainState::new(0.0, 0.0, 0.3);
        let zd = ChainState::new(0.0, 0.0, 0.0);
        let plan = search_z2_star(&e, &zd, 0.8, 0.8, 0.95, &g).unwrap();
        assert!(plan.z2_star > 0.0, "{}", plan.z2_star);
        let t = estimated_time(plan.z2_star, &e, &g);
        assert_eq!(estimated_time(-plan.z2_star, &e, &g), t);
    }

    /// check_single_pass accepts |z2d + z2*| = sin c exactly (the bound is ≤).
    #[test]
    fn single_pass_accepts_sin_beta_on_the_bound() {
        let c = WorkspaceBound::new(1.0).unwrap();
        let sin_c = 1f64.sin();
        let plan = check_single_pass(c, sin_c, &Euler::ZERO, &Euler::new(0.5, 0.0, 0.1)).unwrap();
        assert_eq!(plan.sin_beta_s2, sin_c);
        let goal = Euler::new(0.0, 0.1, 0.0);
        let e = check_single_pass(c, sin_c, &goal, &Euler::new(0.5, 0.0, 0.1)).unwrap_err();
        assert!(matches!(e, ControlError::Infeasible { .. }), "{e}");
    }
}

#[cfg(test)]
mod restart_tests {
    use super::*;

    /// With a memoryless switch (sign, saturation) the smooth laws' path gives the sign
    /// law's input, u2 = −k·switch(s), in every stage: the two paths differ only in u2's
    /// law, never in the stages or u1.
    #[test]
    fn the_smooth_path_with_a_memoryless_switch_is_the_sign_law() {
        let p = SmcParams {
            z2_star: Z2Star::Value(0.2),
            ..SmcParams::default()
        };
        for switch in [Switch::Sign, Switch::Saturation { phi: 0.05 }] {
            let mut sign = Hierarchy::new(Euler::ZERO, &p, switch, 1e-3).unwrap();
            sign.start(&Euler::new(0.5, 0.1, 0.1)).unwrap();
            let mut smooth = sign;
            let mut stages = [false; 4];
            // S1 (e2 below z2*), S2, S3 (e3 in Ω1, e2 away from 0), S4.
            for q in [
                Euler::new(0.5, 0.1, 0.1),
                Euler::new(0.5, 0.2f64.asin(), 0.1),
                Euler::new(0.4, 0.15, 1e-4),
                Euler::new(0.3, 0.0, 1e-4),
                Euler::new(0.2, -0.03, 1e-4),
            ] {
                let z = ChainState::from_euler(&q).unwrap();
                let want = sign.control_z(&z).unwrap();
                let got = smooth.control_z_smooth(&z).unwrap();
                assert_eq!((got.u1, got.u2), (want.u1, want.u2), "{q:?}");
                assert_eq!(smooth.stage(), sign.stage());
                stages[sign.stage().number() as usize - 1] = true;
            }
            assert_eq!(stages, [true; 4], "{switch:?}");
        }
    }

    /// In S3 the Theorem leaves z3 alone; a state whose z3 has left the restart band
    /// (as after a stuck limb) starts the Theorem again, one inside it does not.
    #[test]
    fn z3_leaving_the_restart_band_in_s3_starts_the_theorem_again() {
        let p = SmcParams {
            z2_star: Z2Star::Value(0.2),
            ..SmcParams::default()
        };
        let mut h = Hierarchy::new(Euler::new(0.0, 0.0, 0.0), &p, Switch::Sign, 1e-3).unwrap();
        // Inside Ω1 at the start: straight to S3.
        h.start(&Euler::new(-0.3, 0.1, 0.5 * p.epsilon)).unwrap();
        assert_eq!(h.stage(), Stage::S3);
        // z3 drifts, but stays inside the band: still S3.
        let inside = ChainState::from_euler(&Euler::new(-0.3, 0.1, 1.9 * p.epsilon)).unwrap();
        h.control_z(&inside).unwrap();
        assert_eq!(h.stage(), Stage::S3);
        // Past RESTART_BAND·ε: the Theorem again, from S1 with a new plan.
        let out = ChainState::from_euler(&Euler::new(-0.3, 0.1, 2.1 * p.epsilon)).unwrap();
        let u = h.control_z(&out).unwrap();
        assert_eq!(h.stage(), Stage::S1);
        // S1 drives z2 towards z2* = 0.2 from sin 0.1: u2 > 0, and u1 = 0.
        assert!(u.u2 > 0.0 && u.u1 == 0.0, "{u:?}");
    }

    /// S4 moves e3 by design (ė3 = e2·u1), so it is not watched: e3 past the band there
    /// keeps the stage.
    #[test]
    fn s4_is_not_watched() {
        let p = SmcParams {
            z2_star: Z2Star::Value(0.2),
            ..SmcParams::default()
        };
        let mut h = Hierarchy::new(Euler::new(0.0, 0.0, 0.0), &p, Switch::Sign, 1e-3).unwrap();
        h.start(&Euler::new(-0.3, 0.0, 0.5 * p.epsilon)).unwrap();
        // β = 0 is on S3's surface: S4 at once.
        let on_surface = ChainState::from_euler(&Euler::new(-0.3, 0.0, 0.5 * p.epsilon)).unwrap();
        h.control_z(&on_surface).unwrap();
        assert_eq!(h.stage(), Stage::S4);
        let out = ChainState::from_euler(&Euler::new(-0.3, 0.0, 3.0 * p.epsilon)).unwrap();
        h.control_z(&out).unwrap();
        assert_eq!(h.stage(), Stage::S4);
    }

    /// A restart the Theorem does not admit (the state beyond the workspace bound) is
    /// refused once and the law stays in its stage.
    #[test]
    fn a_refused_restart_keeps_the_stage() {
        let p = SmcParams {
            z2_star: Z2Star::Value(0.2),
            ..SmcParams::default()
        };
        let mut h = Hierarchy::new(Euler::new(0.0, 0.0, 0.0), &p, Switch::Sign, 1e-3).unwrap();
        h.start(&Euler::new(-0.3, 0.1, 0.0)).unwrap();
        let beyond = ChainState::from_euler(&Euler::new(-1.2, 0.1, 0.01)).unwrap();
        h.control_z(&beyond).unwrap();
        assert_eq!(h.stage(), Stage::S3);
        assert!(h.restart_refused);
    }
}

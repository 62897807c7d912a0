//! The Monte Carlo checks: what one trial does and what it leaves in its accumulator.

use nalgebra::{Rotation3, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use nswrist_control::{
    DiscontinuousParams, MultiPassParams, SmcParams, Z2Star, auto_z2_star, check_single_pass,
};
use nswrist_geometry::{Euler, Geometry, WorkspaceBound};
use nswrist_kinematics::{
    Estimator, EstimatorOptions, FkMethod, Jacobian, limb_lengths, orientation_error,
};
use nswrist_model::{ChainGoal, ChainState};
use nswrist_sim::{
    ControllerSpec, ConvergenceSpec, DisturbanceSpec, PlantKind, Pose, RunSummary, Scenario,
    SensorSpec, Simulation, Step, StopReason,
};

use crate::stats::{Histogram, Stat};
use crate::trial::Draw;
use crate::{Config, Fault};

/// Sample periods of the `fk-drift` check, s.
pub const DRIFT_PERIODS: [f64; 3] = [0.02, 0.01, 0.005];

/// Bins of the convergence-time histograms: 0–20 s in 0.5 s steps.
fn time_histogram() -> Histogram {
    Histogram::new(0.0, 20.0, 40)
}

/// The first failing trial (smallest index, so the merge is order-independent).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FirstFailure(pub Option<(u64, String)>);

impl FirstFailure {
    fn set(&mut self, index: u64, why: String) {
        if self.0.as_ref().is_none_or(|(i, _)| index < *i) {
            self.0 = Some((index, why));
        }
    }
    fn merge(&mut self, o: &Self) {
        if let Some((i, w)) = &o.0 {
            self.set(*i, w.clone());
        }
    }
}

// ---------------------------------------------------------------- kinematics

/// `kinematics`: IK then one FK step round trips, and N against central differences.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct KinematicsAcc {
    /// Trials run.
    pub trials: u64,
    /// Angle between the FK estimate and the true pose after one step, rad.
    pub fk_error: Stat,
    /// max_i |ḋ_i(N) − ḋ_i(central difference)| / max(|ḋ|, 1e-3), relative.
    pub jacobian_error: Stat,
    /// Trials whose FK step was refused.
    pub fk_refused: u64,
    /// cond(D⁻¹N) at the drawn poses.
    pub condition: Stat,
    /// The first failing trial.
    pub first_failure: FirstFailure,
}

impl KinematicsAcc {
    /// Merge another accumulator.
    pub fn merge(&mut self, o: &Self) {
        self.trials += o.trials;
        self.fk_error.merge(&o.fk_error);
        self.jacobian_error.merge(&o.jacobian_error);
        self.fk_refused += o.fk_refused;
        self.condition.merge(&o.condition);
        self.first_failure.merge(&o.first_failure);
    }
}

/// One `kinematics` trial.
pub fn kinematics_trial(cfg: &Config, index: u64, d: &mut Draw) -> KinematicsAcc {
    let g = cfg.geometry();
    let c = cfg.bound();
    // The design workspace of the default geometry (design notes): |α|, |β| ≤ c, |γ| ≤ 1.
    let q0 = Euler::new(d.symmetric(c), d.symmetric(c), d.symmetric(1.0));
    let r0 = q0.rotation();
    let axis = d.uniform(0.0, std::f64::consts::TAU);
    let angle = d.uniform(1e-5, 0.05);
    let phi = Vector3::new(axis.cos(), axis.sin(), 0.0) * angle;
    let r1 = Rotation3::new(phi) * r0;
    let mut acc = KinematicsAcc {
        trials: 1,
        ..KinematicsAcc::default()
    };
    match Estimator::new(g.clone(), r0, FkMethod::Screw, EstimatorOptions::default())
        .and_then(|mut e| e.update(&limb_lengths(&g, &r1)).map(|_| e))
    {
        Ok(e) => {
            let err = orientation_error(e.rotation(), &r1);
            acc.fk_error.push(err);
            if err > 1e-10 {
                acc.first_failure
                    .set(index, format!("FK error {err:e} rad at {q0:?}"));
            }
        }
        Err(e) => {
            acc.fk_refused += 1;
            acc.first_failure
                .set(index, format!("FK refused at {q0:?}: {e}"));
        }
    }
    // N against a central difference of eq. 5 along a horizontal ω.
    let w = Vector3::new(d.symmetric(1.0), d.symmetric(1.0), 0.0);
    let h = 1e-6;
    let jac = Jacobian::at(&g, &r0);
    let analytic = jac.limb_rates(&w);
    let plus = limb_lengths(&g, &(Rotation3::new(w * h) * r0));
    let minus = limb_lengths(&g, &(Rotation3::new(w * -h) * r0));
    let numeric: Vector2<f64> = (plus - minus) / (2.0 * h);
    let scale = analytic.amax().max(1e-3);
    acc.jacobian_error.push((analytic - numeric).amax() / scale);
    acc.condition.push(jac.condition());
    acc
}

// ---------------------------------------------------------------- fk-drift

/// `fk-drift`: final FK error against the sample period, and the fitted order.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DriftAcc {
    /// Trials run.
    pub trials: u64,
    /// Fitted order of the screw method (slope of log error against log T).
    pub order_screw: Stat,
    /// Fitted order of the magnus method.
    pub order_magnus: Stat,
    /// ln(final error) per period of [`DRIFT_PERIODS`], screw.
    pub log_error_screw: [Stat; 3],
    /// ln(final error) per period of [`DRIFT_PERIODS`], magnus.
    pub log_error_magnus: [Stat; 3],
    /// Trials in which an FK step was refused.
    pub refused: u64,
    /// The first failing trial.
    pub first_failure: FirstFailure,
}

impl DriftAcc {
    /// Merge another accumulator.
    pub fn merge(&mut self, o: &Self) {
        self.trials += o.trials;
        self.order_screw.merge(&o.order_screw);
        self.order_magnus.merge(&o.order_magnus);
        for i in 0..3 {
            self.log_error_screw[i].merge(&o.log_error_screw[i]);
            self.log_error_magnus[i].merge(&o.log_error_magnus[i]);
        }
        self.refused += o.refused;
        self.first_failure.merge(&o.first_failure);
    }
}

/// Least-squares slope of y against x.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// One `fk-drift` trial: a random smooth nonholonomic motion of 4 s, its truth by RK4 at
/// h = 1e-4 s, and both FK methods fed its exact lengths at the three sample periods.
pub fn drift_trial(cfg: &Config, index: u64, d: &mut Draw) -> DriftAcc {
    let g = cfg.geometry();
    let q0 = [d.symmetric(0.5), d.symmetric(0.5), d.symmetric(1.0)];
    let (a1, w1, p1) = (
        d.uniform(0.1, 0.4),
        d.uniform(0.3, 1.5),
        d.uniform(0.0, 6.3),
    );
    let (a2, w2, p2) = (
        d.uniform(0.1, 0.4),
        d.uniform(0.3, 1.5),
        d.uniform(0.0, 6.3),
    );
    let rate = |t: f64, x: &[f64; 3]| {
        let v1 = a1 * (w1 * t + p1).sin();
        [v1, a2 * (w2 * t + p2).cos(), x[1].sin() * v1]
    };
    let duration = 4.0;
    // The truth at every multiple of the finest period.
    let finest = DRIFT_PERIODS[2];
    let per = (finest / 1e-4).round() as usize;
    let h = finest / per as f64;
    let n = (duration / finest).round() as usize;
    let mut x = q0;
    let mut truth = Vec::with_capacity(n + 1);
    truth.push(x);
    for k in 0..n {
        for j in 0..per {
            let t = (k * per + j) as f64 * h;
            let add = |x: &[f64; 3], k: &[f64; 3], s: f64| -> [f64; 3] {
                std::array::from_fn(|i| x[i] + s * k[i])
            };
            let k1 = rate(t, &x);
            let k2 = rate(t + h / 2.0, &add(&x, &k1, h / 2.0));
            let k3 = rate(t + h / 2.0, &add(&x, &k2, h / 2.0));
            let k4 = rate(t + h, &add(&x, &k3, h));
            x = std::array::from_fn(|i| {
                x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
        truth.push(x);
    }
    let mut acc = DriftAcc {
        trials: 1,
        ..DriftAcc::default()
    };
    let last = Euler::from_array(truth[n]).rotation();
    let start = Euler::from_array(q0).rotation();
    // ln(final error) at each period, or why a step was refused.
    let final_errors = |method: FkMethod| -> Result<[f64; 3], String> {
        let mut out = [0.0; 3];
        for (slot, &period) in out.iter_mut().zip(&DRIFT_PERIODS) {
            let stride = (period / finest).round() as usize;
            let mut est = Estimator::new(g.clone(), start, method, EstimatorOptions::default())
                .map_err(|e| e.to_string())?;
            for k in (stride..=n).step_by(stride) {
                let r = Euler::from_array(truth[k]).rotation();
                est.update(&limb_lengths(&g, &r))
                    .map_err(|e| format!("{method} refused a step at T = {period} s: {e}"))?;
            }
            *slot = orientation_error(est.rotation(), &last).max(1e-300).ln();
        }
        Ok(out)
    };
    let log_t = DRIFT_PERIODS.map(f64::ln);
    for method in [FkMethod::Screw, FkMethod::Magnus] {
        match final_errors(method) {
            Ok(log_e) => {
                let (orders, logs) = match method {
                    FkMethod::Screw => (&mut acc.order_screw, &mut acc.log_error_screw),
                    _ => (&mut acc.order_magnus, &mut acc.log_error_magnus),
                };
                orders.push(slope(&log_t, &log_e));
                for (s, e) in logs.iter_mut().zip(log_e) {
                    s.push(e);
                }
            }
            Err(why) => {
                acc.refused += 1;
                acc.first_failure.set(index, why);
            }
        }
    }
    acc
}

// ---------------------------------------------------------------- regulation

/// What a regulation check (`smc-theorem`, `multi-pass`, `discontinuous`, `robot-loop`)
/// accumulates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RegulationAcc {
    /// Starts drawn.
    pub trials: u64,
    /// Starts outside the law's domain (not run).
    pub infeasible: u64,
    /// Starts feasible for the automatic z2* (sliding mode only).
    pub feasible_auto: u64,
    /// Runs that met the convergence criterion within the bounds.
    pub converged: u64,
    /// Runs that ended outside |α|, |β| ≤ c.
    pub left_workspace: u64,
    /// max |α| and max |β| over each run, rad.
    pub max_abs_alpha: Stat,
    /// See `max_abs_alpha`.
    pub max_abs_beta: Stat,
    /// Time to the 0.01 rad band, s.
    pub time_to_converge: Stat,
    /// Its histogram.
    pub time_histogram: Histogram,
    /// The largest final |error| of the angles the criterion looks at, rad.
    pub final_error: Stat,
    /// ∫(|v1| + |v2|) dt, rad.
    pub effort: Stat,
    /// Sign changes of v2 per second.
    pub chattering: Stat,
    /// Robot plant: largest estimate error, rad.
    pub estimate_error: Stat,
    /// Robot plant: shortest and longest limb length, m.
    pub limb_min: Stat,
    /// See `limb_min`.
    pub limb_max: Stat,
    /// Robot plant: runs whose limbs left the stroke.
    pub outside_stroke: u64,
    /// Discontinuous: max |β| over the last 5 s, rad.
    pub beta_residual: Stat,
    /// Its histogram (0–0.2 rad).
    pub beta_histogram: Histogram,
    /// The first failing trial.
    pub first_failure: FirstFailure,
}

impl Default for RegulationAcc {
    fn default() -> Self {
        Self {
            trials: 0,
            infeasible: 0,
            feasible_auto: 0,
            converged: 0,
            left_workspace: 0,
            max_abs_alpha: Stat::default(),
            max_abs_beta: Stat::default(),
            time_to_converge: Stat::default(),
            time_histogram: time_histogram(),
            final_error: Stat::default(),
            effort: Stat::default(),
            chattering: Stat::default(),
            estimate_error: Stat::default(),
            limb_min: Stat::default(),
            limb_max: Stat::default(),
            outside_stroke: 0,
            beta_residual: Stat::default(),
            beta_histogram: Histogram::new(0.0, 0.2, 40),
            first_failure: FirstFailure::default(),
        }
    }
}

impl RegulationAcc {
    /// Merge another accumulator.
    pub fn merge(&mut self, o: &Self) {
        self.trials += o.trials;
        self.infeasible += o.infeasible;
        self.feasible_auto += o.feasible_auto;
        self.converged += o.converged;
        self.left_workspace += o.left_workspace;
        self.max_abs_alpha.merge(&o.max_abs_alpha);
        self.max_abs_beta.merge(&o.max_abs_beta);
        self.time_to_converge.merge(&o.time_to_converge);
        self.time_histogram.merge(&o.time_histogram);
        self.final_error.merge(&o.final_error);
        self.effort.merge(&o.effort);
        self.chattering.merge(&o.chattering);
        self.estimate_error.merge(&o.estimate_error);
        self.limb_min.merge(&o.limb_min);
        self.limb_max.merge(&o.limb_max);
        self.outside_stroke += o.outside_stroke;
        self.beta_residual.merge(&o.beta_residual);
        self.beta_histogram.merge(&o.beta_histogram);
        self.first_failure.merge(&o.first_failure);
    }

    /// Runs that were attempted.
    pub fn ran(&self) -> u64 {
        self.trials - self.infeasible
    }
}

/// A bounded disturbance below `bound` (rad/s on β̇): a sine or a band-limited random
/// signal, with random amplitude, frequency and phase.
fn draw_disturbance(d: &mut Draw, bound: f64) -> DisturbanceSpec {
    let amplitude = d.uniform(0.0, bound);
    if d.chance(0.5) {
        DisturbanceSpec::Sine {
            amplitude,
            frequency: d.uniform(0.2, 3.0),
            phase: d.uniform(0.0, std::f64::consts::TAU),
        }
    } else {
        DisturbanceSpec::Random {
            amplitude,
            bandwidth: d.uniform(0.5, 5.0),
            seed: d.word(),
        }
    }
}

/// How a regulation run is judged: the errors must end within these bounds, rad.
#[derive(Clone, Copy, Debug)]
struct Criterion {
    alpha: f64,
    beta: Option<f64>,
    gamma: f64,
}

/// Run one scenario, fold its summary into `acc` under `criterion`.
fn judge(
    acc: &mut RegulationAcc,
    index: u64,
    scenario: &Scenario,
    criterion: Criterion,
    residual_from: Option<f64>,
) {
    let sim = match Simulation::new(scenario, false) {
        Ok(s) => s,
        Err(e) => {
            acc.first_failure.set(
                index,
                format!("start {:?} refused: {e}", scenario.initial.euler),
            );
            return;
        }
    };
    let (summary, residual) = match residual_from {
        None => (sim.run().0, None),
        Some(t0) => run_tracking_beta(sim, t0, scenario.sample_time),
    };
    fold_summary(acc, index, scenario, &summary, criterion, residual);
}

/// Run to the end while recording max |β| after `t0`.
fn run_tracking_beta(mut sim: Simulation, t0: f64, ts: f64) -> (RunSummary, Option<f64>) {
    let mut residual = 0.0f64;
    while sim.step() == Step::Advanced {
        if sim.sample_index() as f64 * ts >= t0 {
            residual = residual.max(sim.true_orientation().beta.abs());
        }
    }
    let (summary, _) = sim.run();
    (summary, Some(residual))
}

fn fold_summary(
    acc: &mut RegulationAcc,
    index: u64,
    scenario: &Scenario,
    s: &RunSummary,
    criterion: Criterion,
    residual: Option<f64>,
) {
    let m = &s.metrics;
    acc.max_abs_alpha.push(m.max_abs_alpha);
    acc.max_abs_beta.push(m.max_abs_beta);
    acc.effort.push(m.control_effort);
    acc.chattering.push(m.chattering);
    if let Some(t) = m.time_to_converge {
        acc.time_to_converge.push(t);
        acc.time_histogram.push(t);
    }
    let [ea, eb, eg] = s.final_state.error.map(f64::abs);
    let mut worst = ea.max(eg);
    let mut ok = ea <= criterion.alpha && eg <= criterion.gamma;
    if let Some(b) = criterion.beta {
        worst = worst.max(eb);
        ok &= eb <= b;
    }
    acc.final_error.push(worst);
    let c = scenario.effective_workspace_bound();
    let inside = s.stop_reason != StopReason::LeftWorkspace
        && m.max_abs_alpha <= c + nswrist_sim::WORKSPACE_TOLERANCE
        && m.max_abs_beta <= c + nswrist_sim::WORKSPACE_TOLERANCE;
    if !inside {
        acc.left_workspace += 1;
    }
    let mut stroke_ok = true;
    if let Some(e) = m.max_estimate_error {
        acc.estimate_error.push(e);
    }
    if let Some([lo, hi]) = m.limb_length_range {
        acc.limb_min.push(lo);
        acc.limb_max.push(hi);
        let [smin, smax] = scenario.actuator.stroke;
        stroke_ok = lo >= smin - 1e-9 && hi <= smax + 1e-9;
        if !stroke_ok {
            acc.outside_stroke += 1;
        }
    }
    if let Some(r) = residual {
        acc.beta_residual.push(r);
        acc.beta_histogram.push(r);
    }
    let failed_stop = matches!(
        s.stop_reason,
        StopReason::EstimatorFailed | StopReason::ControllerFailed | StopReason::NonFinite
    );
    if ok && inside && stroke_ok && !failed_stop {
        acc.converged += 1;
    } else {
        acc.first_failure.set(
            index,
            format!(
                "start {:?}: {} at t = {} s, final error {:?}, max |alpha| {}, max |beta| {}",
                scenario.initial.euler,
                s.stop_reason.as_str(),
                s.t_end,
                s.final_state.error,
                m.max_abs_alpha,
                m.max_abs_beta
            ),
        );
    }
}

/// The sliding-mode gains of the base scenario (the paper's when it has none).
pub fn smc_params(base: &Scenario) -> SmcParams {
    match &base.controller {
        ControllerSpec::HierarchicalSmc(p) => *p,
        ControllerSpec::MultiPassSmc(p) => SmcParams {
            z2_star: SmcParams::default().z2_star,
            ..p.single_pass()
        },
        ControllerSpec::BoundaryLayerSmc(p) => p.without_boundary_layer(),
        _ => SmcParams::default(),
    }
}

/// The multi-pass law with the base gains, `auto` z2* and the default margin.
fn multi_pass_params(p: &SmcParams) -> MultiPassParams {
    MultiPassParams::from_single_pass(
        SmcParams {
            z2_star: Z2Star::Auto,
            ..*p
        },
        MultiPassParams::default().margin,
    )
}

/// The paper's |z2*| of the base scenario (0.2 unless it names a number).
fn paper_z2(p: &SmcParams) -> f64 {
    match p.z2_star {
        Z2Star::Value(z) => z.abs(),
        Z2Star::Auto => 0.2,
    }
}

fn regulation_scenario(cfg: &Config, start: [f64; 3], controller: ControllerSpec) -> Scenario {
    let mut s = cfg.base.clone();
    s.name = "validate".into();
    s.plant = PlantKind::Chain;
    s.initial = Pose { euler: start };
    s.controller = controller;
    s.workspace_bound = None;
    s
}

fn smc_convergence(p: &SmcParams) -> (ConvergenceSpec, Criterion) {
    let tolerance = (2.0 * p.epsilon).max(2e-3);
    (
        ConvergenceSpec {
            tolerance,
            hold: 0.5,
            stop: true,
        },
        Criterion {
            alpha: tolerance,
            beta: Some(tolerance),
            gamma: tolerance,
        },
    )
}

/// The sign of ±|z2*| that satisfies eq. 24 from `start`, if any.
pub fn paper_z2_for(p: &SmcParams, goal: &Euler, start: &Euler) -> Option<f64> {
    let c = WorkspaceBound::new(p.c).ok()?;
    let z = paper_z2(p);
    [z, -z]
        .into_iter()
        .find(|&s| check_single_pass(c, s, goal, start).is_ok())
}

/// One `smc-theorem` trial: the paper's law (|z2*| of the base scenario, the feasible
/// sign) from a random start with |α|, |β| ≤ 0.95c, |γ| ≤ 0.5 under a random disturbance
/// below min(k3, k4).
pub fn smc_trial(cfg: &Config, index: u64, d: &mut Draw) -> RegulationAcc {
    let p = smc_params(&cfg.base);
    let start = [
        d.symmetric(0.95 * p.c),
        d.symmetric(0.95 * p.c),
        d.symmetric(0.5),
    ];
    let disturbance = draw_disturbance(d, 0.8 * p.k3.min(p.k4));
    let goal = cfg.base.goal.to_euler();
    let mut acc = RegulationAcc {
        trials: 1,
        ..RegulationAcc::default()
    };
    let q0 = Euler::from_array(start);
    if auto_z2_star(&p, &goal, &q0).is_ok() {
        acc.feasible_auto = 1;
    }
    let Some(mut z) = paper_z2_for(&p, &goal, &q0) else {
        acc.infeasible = 1;
        return acc;
    };
    if cfg.fault == Some(Fault::WrongZ2Sign) {
        z = -z;
    }
    let mut s = regulation_scenario(
        cfg,
        start,
        ControllerSpec::HierarchicalSmc(SmcParams {
            z2_star: Z2Star::Value(z),
            ..p
        }),
    );
    s.disturbance = disturbance;
    let (convergence, criterion) = smc_convergence(&p);
    s.convergence = convergence;
    judge(&mut acc, index, &s, criterion, None);
    acc
}

/// One `multi-pass` trial: random start with |α|, |β| ≤ 0.95c, |γ| ≤ 1, random
/// disturbance below min(k3, k4).
pub fn multi_pass_trial(cfg: &Config, index: u64, d: &mut Draw) -> RegulationAcc {
    let p = smc_params(&cfg.base);
    let start = [
        d.symmetric(0.95 * p.c),
        d.symmetric(0.95 * p.c),
        d.symmetric(1.0),
    ];
    let disturbance = draw_disturbance(d, 0.8 * p.k3.min(p.k4));
    let mut acc = RegulationAcc {
        trials: 1,
        ..RegulationAcc::default()
    };
    let params = multi_pass_params(&p);
    let mut s = regulation_scenario(cfg, start, ControllerSpec::MultiPassSmc(params));
    s.disturbance = disturbance;
    s.duration = s.duration.max(30.0);
    let (convergence, criterion) = smc_convergence(&p);
    s.convergence = convergence;
    judge(&mut acc, index, &s, criterion, None);
    acc
}

/// The largest |β| the `discontinuous` check lets the σ-process's nominal transient reach,
/// rad: starts that need more are outside its domain (counted as infeasible).
pub const DISCONTINUOUS_MAX_BETA: f64 = 1.2;

/// max over t ≥ 0 of |z2d + w3(t)| for the nominal σ-process loop (no disturbance):
/// ẇ2 = k(w2 − w3), ẇ3 = −K1 w2 − K2 w3 (corrected eq. 20 with the pole-placement gains)
/// from w2 = e3/e1, w3 = e2, by RK4 over 20 / |p_slow| s.
pub fn sigma_transient_peak(p: &DiscontinuousParams, z2d: f64, e: &ChainState) -> f64 {
    if e.z1 == 0.0 {
        return f64::INFINITY;
    }
    let k = p.k;
    let k2 = k - (p.poles[0] + p.poles[1]);
    let k1 = -p.poles[0] * p.poles[1] / k - k2;
    let f = |w: [f64; 2]| [k * (w[0] - w[1]), -k1 * w[0] - k2 * w[1]];
    let slow = p.poles[0].abs().min(p.poles[1].abs()).max(1e-3);
    let fast = p.poles[0].abs().max(p.poles[1].abs()).max(k);
    let h = 0.05 / fast;
    let steps = (20.0 / slow / h).ceil() as usize;
    let mut w = [e.z3 / e.z1, e.z2];
    let mut peak = (z2d + w[1]).abs();
    for _ in 0..steps {
        let a = f(w);
        let b = f([w[0] + h / 2.0 * a[0], w[1] + h / 2.0 * a[1]]);
        let c = f([w[0] + h / 2.0 * b[0], w[1] + h / 2.0 * b[1]]);
        let d = f([w[0] + h * c[0], w[1] + h * c[1]]);
        for i in 0..2 {
            w[i] += h / 6.0 * (a[i] + 2.0 * b[i] + 2.0 * c[i] + d[i]);
        }
        peak = peak.max((z2d + w[1]).abs());
    }
    peak
}

/// One `discontinuous` trial: random start with 0.05 ≤ |α| ≤ 0.95, |β| ≤ 0.95,
/// |γ| ≤ 0.5 inside the law's domain ([`sigma_transient_peak`] below
/// sin [`DISCONTINUOUS_MAX_BETA`]), a sine disturbance of amplitude ≤ 0.2 on v2; α and γ
/// must end below 1e-3, and β's residual over the last 5 s is recorded.
pub fn discontinuous_trial(cfg: &Config, index: u64, d: &mut Draw) -> RegulationAcc {
    let alpha = d.uniform(0.05, 0.95) * if d.chance(0.5) { 1.0 } else { -1.0 };
    let start = [alpha, d.symmetric(0.95), d.symmetric(0.5)];
    let disturbance = DisturbanceSpec::Sine {
        amplitude: d.uniform(0.0, 0.2),
        frequency: d.uniform(0.2, 3.0),
        phase: d.uniform(0.0, std::f64::consts::TAU),
    };
    let mut acc = RegulationAcc {
        trials: 1,
        ..RegulationAcc::default()
    };
    let params = match &cfg.base.controller {
        ControllerSpec::Discontinuous(p) => *p,
        _ => DiscontinuousParams::default(),
    };
    // The σ-process's domain: its nominal transient must keep |β| ≤ 1.2 rad.
    let goal = cfg.base.goal.to_euler();
    let peak = ChainGoal::new(&goal).ok().and_then(|g| {
        let e = g.error(&ChainState::from_euler(&Euler::from_array(start)).ok()?);
        Some(sigma_transient_peak(&params, g.chain().z2, &e))
    });
    if peak.is_none_or(|p| p >= DISCONTINUOUS_MAX_BETA.sin()) {
        acc.infeasible = 1;
        return acc;
    }
    let mut s = regulation_scenario(cfg, start, ControllerSpec::Discontinuous(params));
    s.disturbance = disturbance;
    s.workspace_bound = Some(nswrist_sim::DEFAULT_WORKSPACE_BOUND);
    s.convergence = ConvergenceSpec {
        stop: false,
        ..ConvergenceSpec::default()
    };
    let criterion = Criterion {
        alpha: 1e-3,
        beta: None,
        gamma: 1e-3,
    };
    judge(&mut acc, index, &s, criterion, Some(s.duration - 5.0));
    acc
}

/// One `robot-loop` trial: a start drawn as for `smc-theorem` until the paper's law is
/// feasible from it, run on the robot plant with magnus FK, 1 µm quantisation and 1e-7 m
/// reading noise.
pub fn robot_trial(cfg: &Config, index: u64, d: &mut Draw) -> RegulationAcc {
    let p = smc_params(&cfg.base);
    let goal = cfg.base.goal.to_euler();
    let mut acc = RegulationAcc {
        trials: 1,
        ..RegulationAcc::default()
    };
    // Draw until the start is feasible for the paper's law: every trial runs the loop.
    let mut found = None;
    for _ in 0..256 {
        let start = [
            d.symmetric(0.95 * p.c),
            d.symmetric(0.95 * p.c),
            d.symmetric(0.5),
        ];
        if let Some(z) = paper_z2_for(&p, &goal, &Euler::from_array(start)) {
            found = Some((start, z));
            break;
        }
    }
    let Some((start, z)) = found else {
        acc.infeasible = 1;
        return acc;
    };
    acc.feasible_auto = 1;
    let disturbance = draw_disturbance(d, 0.8 * p.k3.min(p.k4));
    let seed = d.word();
    let mut s = regulation_scenario(
        cfg,
        start,
        ControllerSpec::HierarchicalSmc(SmcParams {
            z2_star: Z2Star::Value(z),
            ..p
        }),
    );
    s.plant = PlantKind::Robot;
    s.disturbance = disturbance;
    s.sensor = SensorSpec {
        fk: nswrist_kinematics::FkMethod::Magnus,
        quantization: 1e-6,
        noise_std: 1e-7,
        seed,
    };
    let (convergence, mut criterion) = smc_convergence(&p);
    s.convergence = convergence;
    // The estimate error (≈1e-5 rad from 1 µm steps) adds to the ε-band.
    criterion.alpha += 1e-3;
    criterion.beta = criterion.beta.map(|b| b + 1e-3);
    criterion.gamma += 1e-3;
    s.convergence.tolerance += 1e-3;
    judge(&mut acc, index, &s, criterion, None);
    acc
}

// ---------------------------------------------------------------- start map

/// One cell of the (α, γ) start map at β = 0 for the paper's law.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapCell {
    /// Start α, rad.
    pub alpha: f64,
    /// Start γ, rad.
    pub gamma: f64,
    /// Whether some sign of z2* satisfies eq. 24.
    pub feasible: bool,
    /// Whether the run converged within the bounds.
    pub converged: bool,
    /// Time to the 0.01 rad band, s.
    pub time: Option<f64>,
}

/// The start map, cell by cell (a cell is `None` until its shard has run it).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MapAcc {
    /// Cells per side.
    pub side: usize,
    /// Row-major cells, γ the slow index.
    pub cells: Vec<Option<MapCell>>,
}

impl MapAcc {
    /// Merge another accumulator (cells of other shards).
    pub fn merge(&mut self, o: &Self) {
        if self.cells.is_empty() {
            *self = o.clone();
            return;
        }
        for (a, b) in self.cells.iter_mut().zip(&o.cells) {
            if a.is_none() {
                *a = *b;
            }
        }
    }
}

/// Cell `index` of a `side`×`side` map over α ∈ [−0.95c, 0.95c], γ ∈ [−1, 1], β = 0,
/// with the paper's law and d(t) = 0.2 sin t.
pub fn map_cell(cfg: &Config, side: usize, index: usize) -> MapCell {
    let p = smc_params(&cfg.base);
    let lerp = |i: usize, a: f64| -a + 2.0 * a * i as f64 / (side - 1) as f64;
    let alpha = lerp(index % side, 0.95 * p.c);
    let gamma = lerp(index / side, 1.0);
    let goal = cfg.base.goal.to_euler();
    let q0 = Euler::new(alpha, 0.0, gamma);
    let Some(z) = paper_z2_for(&p, &goal, &q0) else {
        return MapCell {
            alpha,
            gamma,
            feasible: false,
            converged: false,
            time: None,
        };
    };
    let mut s = regulation_scenario(
        cfg,
        [alpha, 0.0, gamma],
        ControllerSpec::HierarchicalSmc(SmcParams {
            z2_star: Z2Star::Value(z),
            ..p
        }),
    );
    s.disturbance = DisturbanceSpec::Sine {
        amplitude: 0.2,
        frequency: 1.0,
        phase: 0.0,
    };
    let (convergence, criterion) = smc_convergence(&p);
    s.convergence = convergence;
    let mut acc = RegulationAcc::default();
    judge(&mut acc, index as u64, &s, criterion, None);
    MapCell {
        alpha,
        gamma,
        feasible: true,
        converged: acc.converged == 1,
        time: (acc.time_to_converge.count == 1).then_some(acc.time_to_converge.min),
    }
}

/// The geometry a validation runs on.
pub(crate) fn geometry_of(base: &Scenario) -> Geometry {
    base.geometry.clone().unwrap_or_default()
}

// ---------------------------------------------------------------- tracking

/// The fixed plan time the `tracking` check tries first, s.
pub const TRACKING_TIME: f64 = 6.0;

/// The most sign changes of v2 per second a tracked run may show.
pub const TRACKING_MAX_SIGN_CHANGES: f64 = 2.0;

/// `tracking`: plans between random start/goal pairs, tracked under the disturbance, and
/// compared with the multi-pass regulator on the same pairs.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TrackingAcc {
    /// Pairs drawn.
    pub trials: u64,
    /// Pairs with a plan within [`TRACKING_TIME`].
    pub found_in_time: u64,
    /// Pairs with any plan (the shortest time exists).
    pub found: u64,
    /// Tracked runs within 1e-3 rad of the goal at T, inside the bounds, v2 smooth
    /// (at most [`TRACKING_MAX_SIGN_CHANGES`] sign changes per second).
    pub passed: u64,
    /// Runs that left the bounds.
    pub left_workspace: u64,
    /// max |error| at T, rad.
    pub error_at_t: Stat,
    /// Shortest plan time, s.
    pub shortest_time: Stat,
    /// Plan time used, s.
    pub plan_time: Stat,
    /// Sign changes of v2 of the run minus those of the reference v2r.
    pub extra_sign_changes: Stat,
    /// Tracking: ∫(|v1| + |v2|) dt, rad.
    pub effort: Stat,
    /// Tracking: sign changes of v2 per second.
    pub chattering: Stat,
    /// Regulator (multi-pass SMC) on the same pair: time to the 0.01 rad band, s.
    pub regulator_time: Stat,
    /// Regulator: effort, rad.
    pub regulator_effort: Stat,
    /// Regulator: sign changes of v2 per second.
    pub regulator_chattering: Stat,
    /// Pairs where the tracked plan reached the goal band before the regulator.
    pub faster_than_regulator: u64,
    /// The first failing trial.
    pub first_failure: FirstFailure,
}

impl TrackingAcc {
    /// Merge another accumulator.
    pub fn merge(&mut self, o: &Self) {
        self.trials += o.trials;
        self.found_in_time += o.found_in_time;
        self.found += o.found;
        self.passed += o.passed;
        self.left_workspace += o.left_workspace;
        self.error_at_t.merge(&o.error_at_t);
        self.shortest_time.merge(&o.shortest_time);
        self.plan_time.merge(&o.plan_time);
        self.extra_sign_changes.merge(&o.extra_sign_changes);
        self.effort.merge(&o.effort);
        self.chattering.merge(&o.chattering);
        self.regulator_time.merge(&o.regulator_time);
        self.regulator_effort.merge(&o.regulator_effort);
        self.regulator_chattering.merge(&o.regulator_chattering);
        self.faster_than_regulator += o.faster_than_regulator;
        self.first_failure.merge(&o.first_failure);
    }
}

/// Sign changes of the reference v2r sampled at the scenario's sample period.
fn reference_sign_changes(plan: &nswrist_plan::Plan, ts: f64) -> u64 {
    let n = (plan.duration() / ts).round() as u64;
    let (mut last, mut changes) = (0.0f64, 0);
    for k in 0..=n {
        let v2 = plan.sample(k as f64 * ts).v.v2;
        if v2.abs() > 1e-9 {
            if last != 0.0 && v2.signum() != last {
                changes += 1;
            }
            last = v2.signum();
        }
    }
    changes
}

/// One `tracking` trial: start and goal uniform in |α|, |β| ≤ 0.95, |γ| ≤ 1; plan in
/// [`TRACKING_TIME`] s if feasible, else in 1.5 × the shortest time; track it on the chain
/// plant under d = 0.2 sin t; then the multi-pass regulator on the same pair.
pub fn tracking_trial(cfg: &Config, index: u64, d: &mut Draw) -> TrackingAcc {
    let mut acc = TrackingAcc {
        trials: 1,
        ..TrackingAcc::default()
    };
    let Ok(base) = Scenario::builtin("plan-track") else {
        return acc;
    };
    let Some(spec) = base.plan else {
        return acc;
    };
    let draw = |d: &mut Draw| [d.symmetric(0.95), d.symmetric(0.95), d.symmetric(1.0)];
    let (a, b) = (draw(d), draw(d));
    let (qa, qb) = (Euler::from_array(a), Euler::from_array(b));
    let Ok(planner) = nswrist_plan::Planner::new(spec.limits()) else {
        return acc;
    };
    let shortest = match planner.shortest_duration(&qa, &qb) {
        Ok(t) => t,
        Err(e) => {
            acc.first_failure
                .set(index, format!("no plan {a:?} -> {b:?}: {e}"));
            return acc;
        }
    };
    acc.found = 1;
    acc.shortest_time.push(shortest);
    let t_plan = if shortest <= TRACKING_TIME {
        acc.found_in_time = 1;
        TRACKING_TIME
    } else {
        (1.5 * shortest).max(3.0)
    };
    acc.plan_time.push(t_plan);
    let Ok(plan) = planner.plan(&qa, &qb, t_plan) else {
        acc.first_failure
            .set(index, format!("plan {a:?} -> {b:?} in {t_plan} s refused"));
        return acc;
    };
    let mut s = base.clone();
    s.initial = Pose { euler: a };
    s.goal = Pose { euler: b };
    s.duration = t_plan;
    s.plan = Some(nswrist_plan::PlanSpec {
        duration: t_plan,
        ..spec
    });
    let run = match Simulation::new(&s, false) {
        Ok(sim) => sim.run().0,
        Err(e) => {
            acc.first_failure.set(index, format!("{a:?} -> {b:?}: {e}"));
            return acc;
        }
    };
    let error = run
        .final_state
        .error
        .iter()
        .fold(0.0f64, |m, e| m.max(e.abs()));
    acc.error_at_t.push(error);
    let m = &run.metrics;
    let changes = (m.chattering * run.t_end).round();
    let extra = changes - reference_sign_changes(&plan, s.sample_time) as f64;
    acc.extra_sign_changes.push(extra);
    acc.effort.push(m.control_effort);
    acc.chattering.push(m.chattering);
    let inside = run.stop_reason != StopReason::LeftWorkspace;
    if !inside {
        acc.left_workspace = 1;
    }
    // Smooth, not sliding: the v2 of a tracked run changes sign only where the reference
    // or the disturbance it rejects does, a few times a second at most (the sliding-mode
    // law switches about 850 times a second).
    if error <= 1e-3
        && inside
        && m.chattering <= TRACKING_MAX_SIGN_CHANGES
        && run.stop_reason == StopReason::DurationReached
    {
        acc.passed = 1;
    } else {
        acc.first_failure.set(
            index,
            format!(
                "{a:?} -> {b:?} in {t_plan} s: {} with error {error:e} at T, {extra} extra v2 sign changes",
                run.stop_reason.as_str()
            ),
        );
    }
    // The regulator on the same pair, same disturbance.
    let p = smc_params(&cfg.base);
    let mut r = regulation_scenario(cfg, a, ControllerSpec::MultiPassSmc(multi_pass_params(&p)));
    r.goal = Pose { euler: b };
    r.disturbance = base.disturbance.clone();
    r.duration = 30.0;
    if let Ok(sim) = Simulation::new(&r, false) {
        let reg = sim.run().0;
        let t_reg = reg.metrics.time_to_converge.unwrap_or(f64::INFINITY);
        acc.regulator_time.push(t_reg);
        acc.regulator_effort.push(reg.metrics.control_effort);
        acc.regulator_chattering.push(reg.metrics.chattering);
        if m.time_to_converge.unwrap_or(f64::INFINITY) < t_reg {
            acc.faster_than_regulator = 1;
        }
    }
    acc
}

// ---------------------------------------------------------------- calibration

/// `calibration`: random miscalibrated wrists, 300 noisy poses each, the fit against the
/// truth in units of its own standard deviations, and the closed loop before and after.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CalibrationAcc {
    /// Wrists drawn.
    pub trials: u64,
    /// Fits that failed.
    pub failed_fits: u64,
    /// Fits with a weak-direction warning (none expected: the poses are spread).
    pub warned: u64,
    /// max over parameters of |fit − true| / std.
    pub max_normalized_error: Stat,
    /// max over parameters of |fit − true|, m.
    pub max_abs_error: Stat,
    /// rms residual at the nominal geometry, m.
    pub rms_before: Stat,
    /// rms residual after the fit, m.
    pub rms_after: Stat,
    /// Closed loop (robot-smc-miscalibrated): final max |error| with the nominal geometry, rad.
    pub closed_loop_before: Stat,
    /// The same with the calibrated geometry, rad.
    pub closed_loop_after: Stat,
    /// Closed loop: largest estimate error with the nominal geometry, rad.
    pub estimate_error_before: Stat,
    /// The same with the calibrated geometry, rad.
    pub estimate_error_after: Stat,
    /// Trials whose calibrated run ended at least 10× closer to the goal.
    pub ten_times_closer: u64,
    /// The first failing trial.
    pub first_failure: FirstFailure,
}

impl CalibrationAcc {
    /// Merge another accumulator.
    pub fn merge(&mut self, o: &Self) {
        self.trials += o.trials;
        self.failed_fits += o.failed_fits;
        self.warned += o.warned;
        self.max_normalized_error.merge(&o.max_normalized_error);
        self.max_abs_error.merge(&o.max_abs_error);
        self.rms_before.merge(&o.rms_before);
        self.rms_after.merge(&o.rms_after);
        self.closed_loop_before.merge(&o.closed_loop_before);
        self.closed_loop_after.merge(&o.closed_loop_after);
        self.estimate_error_before.merge(&o.estimate_error_before);
        self.estimate_error_after.merge(&o.estimate_error_after);
        self.ten_times_closer += o.ten_times_closer;
        self.first_failure.merge(&o.first_failure);
    }
}

/// One `calibration` trial: joints ±4 mm and offsets ±1 mm off the nominal layout, reading
/// noise in [2e-6, 2e-5] m and angle noise in [2e-5, 2e-4] rad, 300 poses over the
/// workspace; then `robot-smc-miscalibrated` on that wrist with the nominal and with the
/// fitted geometry.
pub fn calibration_trial(_cfg: &Config, index: u64, d: &mut Draw) -> CalibrationAcc {
    use nswrist_calib::{
        CalibOptions, Noise, PoseBox, TRIAL_JOINT_ERROR, TRIAL_OFFSET_ERROR, TRIAL_POSES,
        calibrate, parameters, perturbed_geometry, synthetic_data,
    };
    let mut acc = CalibrationAcc {
        trials: 1,
        ..CalibrationAcc::default()
    };
    let seed = d.word();
    let noise = Noise {
        reading_std: d.uniform(2e-6, 2e-5),
        angle_std: d.uniform(2e-5, 2e-4),
    };
    let nominal = Geometry::default();
    let truth = match perturbed_geometry(&nominal, TRIAL_JOINT_ERROR, TRIAL_OFFSET_ERROR, seed, 0) {
        Ok(g) => g,
        Err(e) => {
            acc.failed_fits = 1;
            acc.first_failure
                .set(index, format!("perturbed geometry: {e}"));
            return acc;
        }
    };
    let data = synthetic_data(&truth, &PoseBox::WORKSPACE, TRIAL_POSES, noise, seed, 1);
    let fit = match calibrate(&nominal, &data, &CalibOptions::default()) {
        Ok(f) => f,
        Err(e) => {
            acc.failed_fits = 1;
            acc.first_failure.set(index, format!("fit failed: {e}"));
            return acc;
        }
    };
    let true_p = parameters(&truth);
    let (mut worst_n, mut worst_abs) = (0.0f64, 0.0f64);
    for ((f, t), s) in fit
        .parameters
        .iter()
        .zip(&true_p)
        .zip(&fit.identifiability.std)
    {
        worst_abs = worst_abs.max((f - t).abs());
        worst_n = worst_n.max((f - t).abs() / s);
    }
    acc.max_normalized_error.push(worst_n);
    acc.max_abs_error.push(worst_abs);
    acc.rms_before.push(fit.rms_residual_nominal);
    acc.rms_after.push(fit.rms_residual);
    if !fit.identifiability.warnings.is_empty() {
        acc.warned = 1;
    }
    let Ok(base) = Scenario::builtin("robot-smc-miscalibrated") else {
        return acc;
    };
    let mut closed = [f64::NAN; 2];
    let mut estimate = [f64::NAN; 2];
    for (i, believed) in [nominal, fit.geometry.clone()].into_iter().enumerate() {
        let mut s = base.clone();
        s.true_geometry = Some(truth.clone());
        s.geometry = Some(believed);
        match Simulation::new(&s, false) {
            Ok(sim) => {
                let run = sim.run().0;
                closed[i] = run
                    .final_state
                    .error
                    .iter()
                    .fold(0.0f64, |m, e| m.max(e.abs()));
                estimate[i] = run.metrics.max_estimate_error.unwrap_or(f64::NAN);
            }
            Err(e) => acc
                .first_failure
                .set(index, format!("closed loop refused: {e}")),
        }
    }
    acc.closed_loop_before.push(closed[0]);
    acc.closed_loop_after.push(closed[1]);
    acc.estimate_error_before.push(estimate[0]);
    acc.estimate_error_after.push(estimate[1]);
    if closed[1] * 10.0 <= closed[0] {
        acc.ten_times_closer = 1;
    }
    if worst_n > CALIBRATION_MAX_SIGMAS || closed[1].is_nan() || closed[1] > CALIBRATION_CLOSED_LOOP
    {
        acc.first_failure.set(
            index,
            format!(
                "worst parameter {worst_n:.2} std off ({worst_abs:e} m); closed loop {:e} -> {:e} rad",
                closed[0], closed[1]
            ),
        );
    }
    acc
}

/// The most standard deviations a fitted parameter may lie from the truth.
pub const CALIBRATION_MAX_SIGMAS: f64 = 5.0;

/// The largest final error of the calibrated closed loop, rad.
pub const CALIBRATION_CLOSED_LOOP: f64 = 2e-3;

//! `fk-drift`: the final FK error of both methods against the sample period, and the
//! fitted order (screw second order, magnus third).

use serde_json::{Value, json};

use nswrist_geometry::Euler;
use nswrist_kinematics::{
    Estimator, EstimatorOptions, FkMethod, Jacobian, limb_lengths, orientation_error,
};

use super::regulation::geometry_of;
use crate::check::{Band, Check, Figure, Plot, Within};
use crate::ode::rk4_step;
use crate::stats::{FirstFailure, Repro, Stat, comment};
use crate::trial::{self, Stream};
use crate::{Config, Sabotage, Section, accumulator};

/// Sample periods of the check, s.
pub const DRIFT_PERIODS: [f64; 3] = [0.02, 0.01, 0.005];
/// Draws of a trial's motion before one that stays well conditioned is taken.
pub const MAX_DRAWS: usize = 64;
/// A motion that passes a pose whose FK Newton matrix (the horizontal block of D⁻¹N) has
/// a condition number above this at a 5 ms sample, or whose determinant changes sign
/// between two samples (a crossing of the singular set), is drawn again.
pub const MAX_MOTION_CONDITION: f64 = 1e3;
/// The mean fitted order the screw method must show.
pub const ORDER_SCREW: Within = Within(1.8, 2.2);
/// The mean fitted order the magnus method must show.
pub const ORDER_MAGNUS: Within = Within(2.6, 3.4);
/// The band every trial's fitted screw order must lie in (theory 2). Measured
/// (`validate`, fk-drift alone, seeds 1 / 2026): 1.99985–2.00002 / 1.99992–2.00002 over 40
/// trials at 2000 samples, 1.9961–2.0106 / 1.9691–2.0229 over 2000 trials at 10⁵; the
/// band is about 4× the largest deviation seen, and an order-1 or order-3 method is far
/// outside it.
pub const TRIAL_ORDER_SCREW: Within = Within(1.9, 2.1);
/// The band a trial's fitted magnus order should lie in (theory 3).
///
/// The final error is a third-order term plus higher ones, and on some motions the
/// third-order coefficient nearly cancels at one of the three periods, so the slope of
/// three points is not the order there: trial 805 of seed 2026 at 10⁵ samples ends at
/// 5.5e-11, 1.5e-10 and 2.8e-11 rad at T = 20, 10 and 5 ms (slope 0.48). Measured (seeds
/// 1 / 2026): all 40 trials in 2.80–3.31 / 2.97–3.08 at 2000 samples; at 10⁵, 1986 / 1984 of
/// 2000 in this band (0.7% and 0.8% outside, from 0.48 to 7.09), so at most
/// [`MAGNUS_OUTSIDE_SHARE`] of the trials, or [`MAGNUS_OUTSIDE_FLOOR`], may fall outside.
pub const TRIAL_ORDER_MAGNUS: Within = Within(2.5, 3.5);
/// The share of trials whose magnus order may lie outside [`TRIAL_ORDER_MAGNUS`]: 2.5× the
/// 0.8% seen at 10⁵ samples (an outside count of 40 of 2000 against 16 expected has
/// Poisson probability below 1e-6).
pub const MAGNUS_OUTSIDE_SHARE: f64 = 0.02;
/// The outside count always allowed, for short runs: at 40 trials and the 0.8% rate, 4 or
/// more outside has probability 4e-4.
pub const MAGNUS_OUTSIDE_FLOOR: u64 = 3;

/// The figure of the drift against the sample period.
pub const DRIFT_FIGURE: Figure = Figure {
    file: "fk-drift.svg",
    title: "FK drift after 4 s against the sample period",
    x_label: "sample period T [s]",
    y_label: "final orientation error [rad]",
};

/// The check.
#[derive(Clone, Copy, Debug)]
pub struct FkDrift;

accumulator! {
    /// Fitted orders and final errors per period.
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
        /// Trials whose magnus order lies outside [`TRIAL_ORDER_MAGNUS`].
        pub magnus_outside: u64,
        /// Trials in which an FK step was refused.
        pub refused: u64,
        /// Motions drawn again because they passed an ill-conditioned FK Newton matrix.
        pub redrawn: u64,
        /// The first failing trial.
        pub first_failure: FirstFailure,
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

fn order_ok(s: &Stat, range: Within) -> bool {
    s.count > 0 && s.non_finite == 0 && range.admits(s.mean())
}

/// The magnus trials that may lie outside [`TRIAL_ORDER_MAGNUS`] among `n`.
fn magnus_outside_allowed(n: u64) -> u64 {
    ((MAGNUS_OUTSIDE_SHARE * n as f64).floor() as u64).max(MAGNUS_OUTSIDE_FLOOR)
}

impl Check for FkDrift {
    type Acc = DriftAcc;
    const NAME: &'static str = "fk-drift";

    fn trials(&self, cfg: &Config) -> u64 {
        (cfg.samples / 50).max(6)
    }

    /// A random smooth nonholonomic motion of 4 s, its truth by RK4 at h = 1e-4 s, and
    /// both FK methods fed its exact lengths at the three sample periods.
    fn trial(&self, cfg: &Config, index: u64, d: &mut Stream) -> DriftAcc {
        let g = geometry_of(&cfg.base);
        let bound = cfg.base.effective_workspace_bound();
        let duration = 4.0;
        // The truth at every multiple of the finest period.
        let finest = DRIFT_PERIODS[2];
        let per = (finest / 1e-4).round() as usize;
        let h = finest / per as f64;
        let n = (duration / finest).round() as usize;
        // The waves' amplitudes are capped so that the motion stays inside the workspace
        // |α|, |β| ≤ c by construction (α and β follow their waves exactly; γ is free). A
        // motion is drawn again (from the same trial stream) only when it passes a pose
        // where the wrist's FK Newton matrix has a condition number above
        // MAX_MOTION_CONDITION, or crosses its singular set between two samples: there
        // neither FK method is meant to work (the default wrist is singular near
        // (0.7, −0.8, 2.09) inside its workspace).
        let mut redrawn = 0;
        let (q0, [(a1, w1, p1), (a2, w2, p2)], truth) = loop {
            let c = bound;
            let q0 = [
                trial::symmetric(d, 0.5 * c),
                trial::symmetric(d, 0.5 * c),
                trial::symmetric(d, std::f64::consts::PI),
            ];
            let mut wave = || {
                (
                    trial::uniform(d, 0.1, 0.4),
                    trial::uniform(d, 0.3, 1.5),
                    trial::uniform(d, 0.0, 6.3),
                )
            };
            let (mut first, mut second) = (wave(), wave());
            // |α(t) − α0| ≤ (a1/w1)(1 + |cos p1|), |β(t) − β0| ≤ (a2/w2)(1 + |sin p2|).
            first.0 = first.0.min((c - q0[0].abs()) * first.1 / (1.0 + first.2.cos().abs()));
            second.0 = second.0.min((c - q0[1].abs()) * second.1 / (1.0 + second.2.sin().abs()));
            let waves = [first, second];
            let [(a1, w1, p1), (a2, w2, p2)] = waves;
            let rate = |t: f64, x: &[f64; 3]| {
                let v1 = a1 * (w1 * t + p1).sin();
                [v1, a2 * (w2 * t + p2).cos(), x[1].sin() * v1]
            };
            let mut x = q0;
            let mut truth = Vec::with_capacity(n + 1);
            truth.push(x);
            for k in 0..n {
                for j in 0..per {
                    x = rk4_step(rate, (k * per + j) as f64 * h, &x, h);
                }
                truth.push(x);
            }
            // The condition is judged at the samples, and a sign change of the block's
            // determinant between two samples says the motion crossed the singular set
            // in between, where a sample's condition can still look moderate (a crossing
            // 2.8 ms after a sample reached 2.8e6 with both samples below 1e3).
            let mut previous_sign = None;
            let conditioned = truth.iter().all(|x| {
                let jacobian = Jacobian::at(&g, &Euler::from_array(*x).rotation());
                let sign = jacobian.n().fixed_view::<2, 2>(0, 0).determinant() > 0.0;
                let crossed = previous_sign.is_some_and(|p| p != sign);
                previous_sign = Some(sign);
                !crossed && jacobian.horizontal().condition() <= MAX_MOTION_CONDITION
            });
            // Bounded, so a wrist singular everywhere cannot loop for ever; such a motion
            // is then run as drawn and its refusals are reported.
            if conditioned || redrawn + 1 == MAX_DRAWS {
                break (q0, waves, truth);
            }
            redrawn += 1;
        };
        let mut acc = DriftAcc {
            trials: 1,
            redrawn: redrawn as u64,
            ..DriftAcc::default()
        };
        let last = Euler::from_array(truth[n]).rotation();
        let start = Euler::from_array(q0).rotation();
        // ln(final error) at each period, or why a step was refused.
        let final_errors = |method: FkMethod| -> Result<[f64; 3], String> {
            let mut out = [0.0; 3];
            for (slot, &period) in out.iter_mut().zip(&DRIFT_PERIODS) {
                let stride = (period / finest).round() as usize;
                let run_as = if method == FkMethod::Magnus && cfg.sabotaged(Sabotage::MagnusTermDropped) {
                    FkMethod::Screw
                } else {
                    method
                };
                let mut est = Estimator::new(g.clone(), start, run_as, EstimatorOptions::default())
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
                    let order = slope(&log_t, &log_e);
                    orders.push(order);
                    if method == FkMethod::Screw && !TRIAL_ORDER_SCREW.admits(order) {
                        // A screw trial outside its band fails the check on its own.
                        let waves = [[a1, w1, p1], [a2, w2, p2]];
                        let why = format!(
                            "screw fitted order {} outside {TRIAL_ORDER_SCREW} (final errors {} rad at T = 0.02, 0.01, 0.005 s)",
                            nswrist_geometry::Sig(order),
                            log_e.map(|l| nswrist_geometry::Sig(l.exp()).to_string()).join(", ")
                        );
                        let inputs = drift_inputs(index, q0, waves, &why);
                        acc.first_failure.set_with(index, why, inputs);
                    } else if method == FkMethod::Magnus && !TRIAL_ORDER_MAGNUS.admits(order) {
                        // Counted towards MAGNUS_OUTSIDE_SHARE.
                        acc.magnus_outside += 1;
                    }
                    for (s, e) in logs.iter_mut().zip(log_e) {
                        s.push(e);
                    }
                }
                Err(why) => {
                    acc.refused += 1;
                    let waves = [[a1, w1, p1], [a2, w2, p2]];
                    let inputs = drift_inputs(index, q0, waves, &why);
                    acc.first_failure.set_with(index, why, inputs);
                }
            }
        }
        acc
    }

    fn judge(&self, f: &DriftAcc) -> Section {
        let geo = |logs: &[Stat; 3]| -> Vec<Value> {
            DRIFT_PERIODS
                .iter()
                .zip(logs)
                .map(|(t, s)| json!({"period": t, "geometric_mean_error": s.mean().exp(), "min": s.min.exp(), "max": s.max.exp()}))
                .collect()
        };
        Section {
            name: Self::NAME,
            passed: f.refused == 0
                && order_ok(&f.order_screw, ORDER_SCREW)
                && order_ok(&f.order_magnus, ORDER_MAGNUS)
                && f.order_screw.count == f.trials
                && TRIAL_ORDER_SCREW.admits(f.order_screw.min)
                && TRIAL_ORDER_SCREW.admits(f.order_screw.max)
                && f.order_magnus.count == f.trials
                && f.magnus_outside <= magnus_outside_allowed(f.trials),
            judged: true,
            trials: f.trials,
            figures: json!({
                "order_screw": f.order_screw.to_json(),
                "order_magnus": f.order_magnus.to_json(),
                "screw": geo(&f.log_error_screw),
                "magnus": geo(&f.log_error_magnus),
                "magnus_outside_band": f.magnus_outside,
                "refused": f.refused,
                "redrawn": f.redrawn,
            }),
            thresholds: vec![
                format!("mean fitted order of screw in {ORDER_SCREW}"),
                format!("mean fitted order of magnus in {ORDER_MAGNUS}"),
                format!("every trial's fitted order of screw in {TRIAL_ORDER_SCREW}"),
                format!(
                    "trials' fitted orders of magnus in {TRIAL_ORDER_MAGNUS}, but at most max({}% of the trials, {MAGNUS_OUTSIDE_FLOOR}) (near-cancellations of the third-order term)",
                    MAGNUS_OUTSIDE_SHARE * 100.0
                ),
                "no FK step refused".into(),
                "motions inside |alpha|, |beta| <= c by construction (the workspace bound of the base scenario), gamma0 in [-pi, pi]".into(),
                format!(
                    "a motion passing an FK Newton matrix of condition > {} at a sample, or crossing its singular set between two, is drawn again (at most {MAX_DRAWS} draws); redraws reported, not judged",
                    nswrist_geometry::Sig(MAX_MOTION_CONDITION)
                ),
            ],
            ..Section::failure(&f.first_failure)
        }
    }

    fn plots(&self, f: &DriftAcc) -> Vec<Plot> {
        let series = |logs: &[Stat; 3]| -> Vec<Band> {
            DRIFT_PERIODS
                .iter()
                .zip(logs)
                .filter(|(_, s)| s.count > 0)
                .map(|(&x, s)| Band {
                    x,
                    mid: s.mean().exp(),
                    min: s.min.exp(),
                    max: s.max.exp(),
                })
                .collect()
        };
        vec![
            Plot::LogLog {
                figure: DRIFT_FIGURE,
                label: "screw",
                points: series(&f.log_error_screw),
                reference_order: 2.0,
            },
            Plot::LogLog {
                figure: DRIFT_FIGURE,
                label: "magnus",
                points: series(&f.log_error_magnus),
                reference_order: 3.0,
            },
        ]
    }
}

/// The inputs of a failed trial as values (no `nswrist` command integrates this motion):
/// the start and the two waves of v1 and v2 (amplitude, angular frequency, phase).
fn drift_inputs(index: u64, q0: [f64; 3], waves: [[f64; 3]; 2], why: &str) -> Repro {
    let [[a1, w1, p1], [a2, w2, p2]] = waves;
    Repro::Inputs(format!(
        "{}\
         # the motion: from q0, v1 = a1 sin(w1 t + p1), v2 = a2 cos(w2 t + p2), gamma rate = sin(beta) v1 (eq. 16), 4 s,\n\
         # its truth by RK4 at h = 1e-4 s; both FK methods fed its exact limb lengths every T = 0.02, 0.01, 0.005 s\n\
         q0 = [{}, {}, {}]\na1 = {a1}\nw1 = {w1}\np1 = {p1}\na2 = {a2}\nw2 = {w2}\np2 = {p2}\n",
        comment(&format!("{} trial {index}: {why}", FkDrift::NAME)),
        q0[0],
        q0[1],
        q0[2]
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The magnus method without its vertical term (the screw method under its name) is
    /// second order: its mean order leaves [`ORDER_MAGNUS`] and every trial leaves
    /// [`TRIAL_ORDER_MAGNUS`], so the check fails; it passes with the term.
    #[test]
    fn magnus_without_its_term_fails_fk_drift() {
        let cfg = Config::new(1, 1).unwrap();
        let bad = crate::checks::fails_under(FkDrift::NAME, &cfg, crate::Sabotage::MagnusTermDropped);
        assert_eq!(bad.figures["magnus_outside_band"], bad.trials);
        let mean = bad.figures["order_magnus"]["mean"].as_f64().unwrap();
        assert!((mean - 2.0).abs() < 0.05, "{mean}");
    }

    /// Trial 255 of seed 2026 (a 10⁵-sample run) first drew a motion whose samples all had
    /// a condition below 1e3 but which crossed the singular set 2.8 ms after one of them;
    /// the screw method then refused a step at T = 0.02 s. The crossing is now seen and
    /// the motion drawn again.
    #[test]
    fn a_motion_crossing_the_singular_set_between_samples_is_drawn_again() {
        let cfg = Config::new(100_000, 2026).unwrap();
        let (id, _) = super::super::find(FkDrift::NAME).unwrap();
        let acc = FkDrift.trial(&cfg, 255, &mut trial::stream(2026, id, 255));
        assert_eq!(acc.trials, 1);
        assert!(acc.redrawn >= 1, "{acc:?}");
        assert_eq!(acc.refused, 0, "{acc:?}");
    }
}

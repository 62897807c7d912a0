//! `smc-theorem`: the paper's sliding-mode law (the Theorem, eq. 24) from random starts
//! under bounded disturbances, and the (α, γ) start map at β = 0.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use nswrist_control::auto_z2_star;
use nswrist_geometry::{Euler, Sig};
use nswrist_sim::DisturbanceSpec;

use super::regulation::{
    CONVERGENCE_FIGURE, RegulationAcc, SMC_BAND_FLOOR, draw_disturbance, draw_start, paper_z2_for,
    paper_law_scenario, regulate, share, smc_params,
};
use crate::check::{CellValue, Check, Figure, Plot};
use crate::stats::FirstFailure;
use crate::trial::Stream;
use crate::{Config, Fault, Section, accumulator};

/// The share of min(k3, k4) the drawn disturbances stay below.
pub const DISTURBANCE_SHARE: f64 = 0.8;

/// The figure of the start map.
pub const MAP_FIGURE: Figure = Figure {
    file: "start-map.svg",
    title: "Paper's law (|z2*| = 0.2), beta(0) = 0, d = 0.2 sin t. Grey: eq. 24 infeasible; red: failed; colour: time to converge (purple 0 s, green 6 s, yellow >= 12 s)",
    x_label: "alpha(0) [rad]",
    y_label: "gamma(0) [rad]",
};

/// The check: trials `0..samples` are random starts, the next `map_side²` the cells of
/// the start map.
#[derive(Clone, Copy, Debug)]
pub struct SmcTheorem;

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

accumulator! {
    /// The random runs and the start map.
    pub struct SmcAcc {
        /// The random runs.
        pub run: RegulationAcc,
        /// Starts feasible for the automatic z2*.
        pub feasible_auto: u64,
        /// Cells per side of the map.
        pub map_side: Option<u64>,
        /// The map cells run so far, by cell index (row-major, γ the slow index).
        pub map: BTreeMap<u64, MapCell>,
    }
}

fn map_side(cfg: &Config) -> u64 {
    cfg.map_side.max(2) as u64
}

impl Check for SmcTheorem {
    type Acc = SmcAcc;
    const NAME: &'static str = "smc-theorem";

    fn trials(&self, cfg: &Config) -> u64 {
        cfg.samples + map_side(cfg).pow(2)
    }

    fn trial(&self, cfg: &Config, index: u64, d: &mut Stream) -> SmcAcc {
        if index < cfg.samples {
            random_start(cfg, index, d)
        } else {
            let side = map_side(cfg);
            let cell = index - cfg.samples;
            let mut acc = SmcAcc {
                map_side: Some(side),
                ..SmcAcc::default()
            };
            let (c, failure) = map_cell(cfg, side, cell, index);
            acc.map.insert(cell, c);
            // A failed cell is a failing trial of the check, after the random starts.
            acc.run.first_failure = failure;
            acc
        }
    }

    fn judge(&self, a: &SmcAcc) -> Section {
        let s = &a.run;
        let cells: Vec<&MapCell> = a.map.values().collect();
        let mut fig = s.figures();
        fig["feasible_share_paper_z2"] = serde_json::json!(share(s.ran(), s.trials));
        fig["feasible_share_auto_z2"] = serde_json::json!(share(a.feasible_auto, s.trials));
        fig["map_cells"] = serde_json::json!(cells.len());
        fig["map_feasible_share"] = serde_json::json!(share(
            cells.iter().filter(|c| c.feasible).count() as u64,
            cells.len() as u64
        ));
        fig["map_converged"] = serde_json::json!(cells.iter().filter(|c| c.converged).count());
        let map_ok = cells.iter().all(|c| !c.feasible || c.converged);
        Section {
            name: Self::NAME,
            passed: s.ran() > 0 && s.converged == s.ran() && s.left_workspace == 0 && map_ok,
            judged: true,
            trials: s.trials,
            figures: fig,
            thresholds: vec![
                format!(
                    "starts |alpha|, |beta| <= 0.95c, |gamma| <= 0.5; disturbances below {DISTURBANCE_SHARE} min(k3, k4)"
                ),
                format!(
                    "100% of the starts where eq. 24 is feasible converge (final |errors| <= max({}, 2 epsilon)), and every feasible cell of the start map",
                    Sig(SMC_BAND_FLOOR)
                ),
                "|alpha|, |beta| <= c throughout".into(),
            ],
            ..Section::failure(&s.first_failure)
        }
    }

    fn plots(&self, a: &SmcAcc) -> Vec<Plot> {
        let side = a.map_side.unwrap_or(2).max(2);
        let (amax, gmax) = a.map.values().fold((1e-9f64, 1e-9f64), |(x, y), c| {
            (x.max(c.alpha.abs()), y.max(c.gamma.abs()))
        });
        vec![
            Plot::Histogram {
                figure: CONVERGENCE_FIGURE,
                label: "hierarchical SMC (smc-theorem)",
                histogram: a.run.time_histogram.clone(),
            },
            Plot::Grid {
                figure: MAP_FIGURE,
                dx: 2.0 * amax / (side - 1) as f64,
                dy: 2.0 * gmax / (side - 1) as f64,
                cells: a
                    .map
                    .values()
                    .map(|c| {
                        let v = match (c.feasible, c.converged) {
                            (false, _) => CellValue::Infeasible,
                            (true, false) => CellValue::Failed,
                            (true, true) => CellValue::Value(c.time.unwrap_or(20.0)),
                        };
                        (c.alpha, c.gamma, v)
                    })
                    .collect(),
            },
        ]
    }
}

/// The paper's law (|z2*| of the base scenario, the feasible sign) from a random start
/// with |α|, |β| ≤ 0.95c, |γ| ≤ 0.5 under a random disturbance below 0.8 min(k3, k4).
fn random_start(cfg: &Config, index: u64, d: &mut Stream) -> SmcAcc {
    let p = smc_params(&cfg.base);
    let start = draw_start(d, p.c, 0.5);
    let disturbance = draw_disturbance(d, DISTURBANCE_SHARE * p.k3.min(p.k4));
    let goal = cfg.base.goal.to_euler();
    let mut acc = SmcAcc {
        run: RegulationAcc::one(),
        ..SmcAcc::default()
    };
    let q0 = Euler::from_array(start);
    if auto_z2_star(&p, &goal, &q0).is_ok() {
        acc.feasible_auto = 1;
    }
    let Some(mut z) = paper_z2_for(&p, &goal, &q0) else {
        acc.run.infeasible = 1;
        return acc;
    };
    if cfg.fault == Some(Fault::WrongZ2Sign) {
        z = -z;
    }
    let (mut s, criterion) = paper_law_scenario(cfg, SmcTheorem::NAME, start, &p, z);
    s.disturbance = disturbance;
    regulate(&mut acc.run, index, &s, criterion, None);
    acc
}

/// Cell `index` of a `side`×`side` map over α ∈ [−0.95c, 0.95c], γ ∈ [−1, 1], β = 0,
/// with the paper's law and d(t) = 0.2 sin t, run as trial `trial` of the check: the cell
/// and, if its run failed, that failure.
pub fn map_cell(cfg: &Config, side: u64, index: u64, trial: u64) -> (MapCell, FirstFailure) {
    let p = smc_params(&cfg.base);
    let lerp = |i: u64, a: f64| -a + 2.0 * a * i as f64 / (side - 1) as f64;
    let alpha = lerp(index % side, 0.95 * p.c);
    let gamma = lerp(index / side, 1.0);
    let goal = cfg.base.goal.to_euler();
    let q0 = Euler::new(alpha, 0.0, gamma);
    let Some(z) = paper_z2_for(&p, &goal, &q0) else {
        let cell = MapCell {
            alpha,
            gamma,
            feasible: false,
            converged: false,
            time: None,
        };
        return (cell, FirstFailure::default());
    };
    let (mut s, criterion) = paper_law_scenario(cfg, SmcTheorem::NAME, [alpha, 0.0, gamma], &p, z);
    s.disturbance = DisturbanceSpec::Sine {
        amplitude: 0.2,
        frequency: 1.0,
        phase: 0.0,
    };
    let mut acc = RegulationAcc::default();
    regulate(&mut acc, trial, &s, criterion, None);
    let cell = MapCell {
        alpha,
        gamma,
        feasible: true,
        converged: acc.converged == 1,
        time: (acc.time_to_converge.count == 1).then_some(acc.time_to_converge.min),
    };
    (cell, acc.first_failure)
}

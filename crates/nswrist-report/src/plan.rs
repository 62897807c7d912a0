//! `plan.html`: a planned motion (`nswrist plan`) animated on the wrist, with its angles,
//! rates and limb lengths.

use std::path::Path;

use nswrist_geometry::{Geometry, Sig};
use nswrist_plan::{Plan, PlanLimits, PlanRequest, TABLE_COLUMNS, verify};
use serde::Serialize;

use crate::figures::{Binned, report_series};
use crate::plot::{PlanFigure, plan_svg};
use crate::{Frame, FrameBuffer, Level, PlotPanel, PlotSeries, ReportError, SimReport, Table};

/// The page of a plan: `figure`'s curves as linked plots (the limb panel with the
/// `stroke` ends), the motion animated on `geometry`, the plan's `summary` (plan.json) as
/// a table and `request`, the command that made it, in place of a scenario.
///
/// # Errors
/// [`ReportError`] when the page cannot be made (a plan without a sample).
pub fn plan_html(
    figure: &PlanFigure,
    geometry: Geometry,
    stroke: Option<[f64; 2]>,
    summary: &serde_json::Value,
    request: String,
) -> Result<String, ReportError> {
    let series = |name: &str, color: &str, points: &[(f64, f64)]| {
        report_series(name, color, &Binned::from_points(points))
    };
    let [alpha, beta, gamma] = &figure.angles;
    let [v1, v2] = &figure.rates;
    let [d1, d2] = &figure.limbs;
    let panel = |title: &str, y_label: &str, series: Vec<PlotSeries>| PlotPanel {
        title: title.into(),
        y_label: y_label.into(),
        series,
        levels: Vec::new(),
    };
    let plots = vec![
        panel(
            "Orientation",
            "angle [rad]",
            vec![
                series("α", "#1f77b4", alpha),
                series("β", "#d62728", beta),
                series("γ", "#2ca02c", gamma),
            ],
        ),
        panel(
            "Rates",
            "rate [rad/s]",
            vec![series("v1", "#1f77b4", v1), series("v2", "#d62728", v2)],
        ),
        PlotPanel {
            levels: Level::stroke(stroke),
            ..panel(
                "Limb lengths",
                "length [m]",
                vec![series("d1", "#1f77b4", d1), series("d2", "#d62728", d2)],
            )
        },
    ];
    let mut frames = FrameBuffer::new();
    for (k, &(t, a)) in alpha.iter().enumerate() {
        let at = |c: &[(f64, f64)]| c.get(k).map_or(f64::NAN, |p| p.1);
        frames.push(Frame {
            t,
            euler: [a, at(beta), at(gamma)],
            estimate: None,
            lengths: Some([at(d1), at(d2)]),
            stage: 0,
        });
    }
    SimReport {
        kind: "plan",
        title: figure.title.clone(),
        geometry,
        stroke,
        frames: frames.frames(),
        stages: Vec::new(),
        plots,
        tables: vec![Table::from_json("Plan", summary)],
        scenario_toml: request,
    }
    .to_html()
}

/// The files `nswrist plan` writes, in the order [`PlanOutput::files`] holds them.
pub const PLAN_FILES: [&str; 4] = ["plan.csv", "plan.svg", "plan.html", "plan.json"];

/// A plan's summary, as `plan.json` holds it and `nswrist plan --json` prints it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanSummary {
    /// The start orientation α, β, γ, rad.
    pub from: [f64; 3],
    /// The goal orientation, rad.
    pub to: [f64; 3],
    /// What the plan optimises ([`Objective::name`](nswrist_plan::Objective::name)).
    pub objective: &'static str,
    /// The duration, s.
    pub duration: f64,
    /// ∫ v1² + v2² dt, rad²/s.
    pub energy: f64,
    /// The shortest duration of this path under the limits, s.
    pub shortest_duration: f64,
    /// A lower bound of the duration of any path, s.
    pub lower_bound_duration: f64,
    /// Iterations of the optimiser.
    pub iterations: usize,
    /// The largest deviation of the RK4 replay from the plan, rad.
    pub replay_residual: f64,
    /// The worst limit ratio on the resampling.
    pub limit_ratio: f64,
    /// Sweeps of α.
    pub sweeps: usize,
    /// The limits the plan keeps.
    pub limits: PlanLimits,
    /// max |α|, rad.
    pub max_abs_alpha: f64,
    /// max |β|, rad.
    pub max_abs_beta: f64,
    /// max |v1|, rad/s.
    pub max_abs_v1: f64,
    /// max |v2|, rad/s.
    pub max_abs_v2: f64,
    /// max |v1'|, rad/s².
    pub max_abs_a1: f64,
    /// max |v2'|, rad/s².
    pub max_abs_a2: f64,
    /// The shortest and the longest limb length of the table, m.
    pub limb_length_range: [f64; 2],
    /// The largest |limb rate| of the table, m/s.
    pub max_abs_limb_rate: f64,
    /// Rows of plan.csv.
    pub rows: usize,
    /// The output folder.
    pub dir: String,
}

/// What `nswrist plan` writes and prints of a plan: the bytes of [`PLAN_FILES`], the
/// summary, and the text report.
#[derive(Clone, Debug)]
pub struct PlanOutput {
    /// The summary.
    pub summary: PlanSummary,
    /// The summary as pretty JSON (plan.json without its newline).
    pub json: String,
    /// The bytes of each of [`PLAN_FILES`], in that order.
    pub files: [Vec<u8>; 4],
    /// The text report, one line an entry.
    pub lines: Vec<String>,
}

impl PlanOutput {
    /// The output of `plan`, solved from `request` for `geometry`, to go into `dir`: the
    /// table at `request.rate` rows per second up to the first row at or past the
    /// duration (the plan rests at the goal after it), its figure and page, and the
    /// checks of [`verify`].
    ///
    /// # Errors
    /// [`ReportError`] when a file cannot be formatted or drawn.
    pub fn new(
        request: &PlanRequest,
        plan: &Plan,
        geometry: &Geometry,
        dir: &Path,
    ) -> Result<Self, ReportError> {
        let (from, to) = (request.start.to_array(), request.goal.to_array());
        let objective = request.objective.name();
        let time = plan.duration();
        let rows = plan.table(geometry, request.rate);
        let n = rows.len() - 1;
        let csv_error = |e: &dyn std::fmt::Display| ReportError::Table {
            file: PLAN_FILES[0].into(),
            reason: e.to_string(),
        };
        let mut csv = csv::Writer::from_writer(Vec::with_capacity((n + 2) * 160));
        csv.write_record(TABLE_COLUMNS).map_err(|e| csv_error(&e))?;
        let mut range = [f64::INFINITY, f64::NEG_INFINITY];
        let mut limb_rate = 0.0f64;
        for row in &rows {
            range = [
                range[0].min(row[6].min(row[7])),
                range[1].max(row[6].max(row[7])),
            ];
            limb_rate = limb_rate.max(row[8].abs()).max(row[9].abs());
            csv.serialize(row).map_err(|e| csv_error(&e))?;
        }
        let csv = csv.into_inner().map_err(|e| csv_error(&e))?;
        let column = |i: usize| rows.iter().map(|row| (row[0], row[i])).collect();
        let figure = PlanFigure {
            title: motion(from, to, objective, time),
            duration: (n as f64 * (1.0 / request.rate)).max(time),
            angles: [column(1), column(2), column(3)],
            rates: [column(4), column(5)],
            limbs: [column(6), column(7)],
        };
        let svg = plan_svg(&figure).map_err(|reason| ReportError::Figure {
            file: PLAN_FILES[1].into(),
            reason,
        })?;

        let p = plan.peaks();
        let checks = verify(plan);
        let limits = request.limits;
        let summary = PlanSummary {
            from,
            to,
            objective,
            duration: time,
            energy: plan.energy(),
            shortest_duration: plan.shortest_duration(),
            lower_bound_duration: plan.lower_bound_duration(),
            iterations: plan.iterations(),
            replay_residual: checks.replay.max_error,
            limit_ratio: checks.limit_ratio,
            sweeps: plan.sweeps().len(),
            limits,
            max_abs_alpha: p.alpha,
            max_abs_beta: p.beta,
            max_abs_v1: p.v1,
            max_abs_v2: p.v2,
            max_abs_a1: p.a1,
            max_abs_a2: p.a2,
            limb_length_range: range,
            max_abs_limb_rate: limb_rate,
            rows: n + 1,
            dir: dir.display().to_string(),
        };
        let json = serde_json::to_string_pretty(&summary)?;
        let list = |v: [f64; 3]| v.map(|x| x.to_string()).join(",");
        let command = format!(
            "nswrist plan --from {} --to {} --time {} --objective {objective}",
            list(from),
            list(to),
            summary.duration,
        );
        let html = plan_html(
            &figure,
            geometry.clone(),
            request.stroke,
            &serde_json::to_value(&summary)?,
            command,
        )?;
        let lines = vec![
            format!(
                "{}: {} sweep(s) of alpha, {} iterations",
                figure.title, summary.sweeps, summary.iterations
            ),
            format!(
                "energy int(v1^2 + v2^2) dt = {} rad^2/s; shortest duration of this path {} s, lower bound {} s",
                Sig(summary.energy),
                Sig(summary.shortest_duration),
                Sig(summary.lower_bound_duration)
            ),
            format!(
                "limits |v1| <= {} rad/s, |v2| <= {} rad/s, |v1'| <= {} rad/s^2, |v2'| <= {} rad/s^2, |alpha|, |beta| <= {} rad",
                Sig(limits.v1_max),
                Sig(limits.v2_max),
                Sig(limits.a1_max),
                Sig(limits.a2_max),
                Sig(limits.c)
            ),
            format!(
                "max |alpha| = {:.4} rad, max |beta| = {:.4} rad, max |v1| = {:.4} rad/s, max |v2| = {:.4} rad/s, max |v1'| = {:.4}, max |v2'| = {:.4} rad/s^2, limbs {:.4}..{:.4} m",
                p.alpha, p.beta, p.v1, p.v2, p.a1, p.a2, range[0], range[1]
            ),
            format!(
                "replayed through alpha' = v1, beta' = v2, gamma' = sin(beta) v1 (RK4, {} steps): max deviation {} rad; worst limit ratio on {} samples {}",
                checks.replay.steps,
                Sig(summary.replay_residual),
                checks.samples + 1,
                Sig(summary.limit_ratio)
            ),
            format!(
                "wrote {}/{{plan.csv ({} rows), plan.json, plan.svg, plan.html}}",
                dir.display(),
                summary.rows
            ),
        ];
        let files = [
            csv,
            svg.into_bytes(),
            html.into_bytes(),
            json.clone().into_bytes(),
        ];
        Ok(Self {
            summary,
            json,
            files,
            lines,
        })
    }
}

/// "energy plan (α, β, γ) -> (α, β, γ) rad in T s": the figure's title and the report's
/// first line.
fn motion(from: [f64; 3], to: [f64; 3], objective: &str, time: f64) -> String {
    let [f0, f1, f2] = from;
    let [t0, t1, t2] = to;
    format!(
        "{objective} plan ({f0}, {f1}, {f2}) -> ({t0}, {t1}, {t2}) rad in {} s",
        Sig(time)
    )
}

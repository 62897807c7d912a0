//! `plan.html`: a planned motion (`nswrist plan`) animated on the wrist, with its angles,
//! rates and limb lengths.

use nswrist_geometry::Geometry;

use crate::figures::{Binned, report_series};
use crate::plot::PlanFigure;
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

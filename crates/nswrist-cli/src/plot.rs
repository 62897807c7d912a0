//! The figures of a run (the paper's Figs. 2–5): states and inputs against time, with the
//! stage boundaries of staged controllers marked. SVG only, text left to the viewer, so no
//! system font is needed.

use plotters::coord::Shift;
use plotters::prelude::*;

use nswrist_sim::{RunSummary, Trace};

const WIDTH: u32 = 960;
const PANEL_HEIGHT: u32 = 300;
/// Points kept per series: min/max per bucket keeps the envelope of chattering inputs.
const BUCKETS: usize = 1200;

const COLORS: [RGBColor; 3] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x2c, 0xa0, 0x2c),
];

/// Halfway to white: the estimate drawn beside its true state.
fn lighter(c: RGBColor) -> RGBColor {
    let mix = |x: u8| x / 2 + 128;
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

/// One named curve.
struct Series<'a> {
    label: &'a str,
    points: Vec<(f64, f64)>,
    color: RGBColor,
    dashed: bool,
}

/// Keep the first, smallest, largest and last point of each bucket, in time order.
fn decimate(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    if points.len() <= 4 * BUCKETS {
        return points.to_vec();
    }
    let per = points.len().div_ceil(BUCKETS);
    let mut out = Vec::with_capacity(4 * BUCKETS + 1);
    for chunk in points.chunks(per) {
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[lo].1 {
                lo = i;
            }
            if p.1 > chunk[hi].1 {
                hi = i;
            }
        }
        let mut idx = [0, lo, hi, chunk.len() - 1];
        idx.sort_unstable();
        let mut last = usize::MAX;
        for i in idx {
            if i != last {
                out.push(chunk[i]);
                last = i;
            }
        }
    }
    out
}

fn range(series: &[Series<'_>]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for p in &s.points {
            if p.1.is_finite() {
                lo = lo.min(p.1);
                hi = hi.max(p.1);
            }
        }
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(1e-3);
    (lo - pad, hi + pad)
}

fn panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    title: &str,
    y_desc: &str,
    t_end: f64,
    series: &[Series<'_>],
    stages: &[(u8, f64)],
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let (lo, hi) = range(series);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..t_end.max(1e-9), lo..hi)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(y_desc)
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(e)?;
    for (i, &(stage, t)) in stages.iter().enumerate() {
        // Alternate label heights, so that close stage switches stay readable.
        let label_y = hi - (i % 2) as f64 * 0.06 * (hi - lo);
        let gray = RGBColor(150, 150, 150);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(t, lo), (t, hi)],
                4,
                4,
                gray.stroke_width(1),
            ))
            .map_err(e)?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("S{stage}"),
                (t, label_y),
                ("sans-serif", 12).into_font().color(&gray),
            )))
            .map_err(e)?;
    }
    for s in series {
        let pts = decimate(&s.points);
        let color = s.color;
        let anno = if s.dashed {
            chart
                .draw_series(DashedLineSeries::new(pts, 6, 4, color.stroke_width(2)))
                .map_err(e)?
        } else {
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                .map_err(e)?
        };
        anno.label(s.label).legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
        });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .border_style(BLACK)
        .background_style(WHITE.mix(0.85))
        .draw()
        .map_err(e)?;
    Ok(())
}

fn stage_marks(summary: &RunSummary) -> Vec<(u8, f64)> {
    summary
        .metrics
        .stages
        .iter()
        .map(|s| (s.stage, s.t))
        .collect()
}

fn column(trace: &Trace, f: impl Fn(&nswrist_sim::TraceRow) -> f64) -> Vec<(f64, f64)> {
    trace.rows.iter().map(|r| (r.t, f(r))).collect()
}

/// The state figure: α, β, γ against time (and the estimates, dashed, on the robot plant).
pub fn states_svg(summary: &RunSummary, trace: &Trace) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root =
            SVGBackend::with_string(&mut svg, (WIDTH, PANEL_HEIGHT + 120)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let names = ["alpha", "beta", "gamma"];
        let est_names = ["alpha est", "beta est", "gamma est"];
        let mut series: Vec<Series<'_>> = (0..3)
            .map(|i| Series {
                label: names[i],
                points: column(trace, |r| r.euler[i]),
                color: COLORS[i],
                dashed: false,
            })
            .collect();
        if trace.robot {
            series.extend((0..3).map(|i| Series {
                label: est_names[i],
                points: column(trace, |r| r.estimate[i]),
                color: lighter(COLORS[i]),
                dashed: true,
            }));
        }
        let title = format!(
            "{}: state convergence ({})",
            summary.scenario, summary.controller
        );
        panel(
            &root,
            &title,
            "angle [rad]",
            summary.t_end,
            &series,
            &stage_marks(summary),
        )?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

/// The input figure: v1 above, v2 (with the disturbance d(t)) below.
pub fn inputs_svg(summary: &RunSummary, trace: &Trace) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, 2 * PANEL_HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (top, bottom) = root.split_vertically(PANEL_HEIGHT);
        let stages = stage_marks(summary);
        let title = format!(
            "{}: control effort ({})",
            summary.scenario, summary.controller
        );
        panel(
            &top,
            &title,
            "v1 [rad/s]",
            summary.t_end,
            &[Series {
                label: "v1",
                points: column(trace, |r| r.v[0]),
                color: COLORS[0],
                dashed: false,
            }],
            &stages,
        )?;
        panel(
            &bottom,
            "",
            "v2, d [rad/s]",
            summary.t_end,
            &[
                Series {
                    label: "v2",
                    points: column(trace, |r| r.v[1]),
                    color: COLORS[1],
                    dashed: false,
                },
                Series {
                    label: "disturbance d(t)",
                    points: column(trace, |r| r.disturbance),
                    color: RGBColor(120, 120, 120),
                    dashed: true,
                },
            ],
            &stages,
        )?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

/// The curves of a planned motion (`nswrist plan`), each as (t, value) points.
pub struct PlanFigure {
    /// Title of the top panel.
    pub title: String,
    /// Length of the time axis, s.
    pub duration: f64,
    /// α, β, γ, rad.
    pub angles: [Vec<(f64, f64)>; 3],
    /// v1, v2, rad/s.
    pub rates: [Vec<(f64, f64)>; 2],
    /// d1, d2, m.
    pub limbs: [Vec<(f64, f64)>; 2],
}

/// The plan figure: α, β, γ; v1, v2; and the limb lengths d1, d2 against time.
pub fn plan_svg(f: &PlanFigure) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, 3 * PANEL_HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (top, rest) = root.split_vertically(PANEL_HEIGHT);
        let (middle, bottom) = rest.split_vertically(PANEL_HEIGHT);
        let series = |labels: &[&'static str], data: &[Vec<(f64, f64)>]| -> Vec<Series<'static>> {
            labels
                .iter()
                .zip(data)
                .enumerate()
                .map(|(i, (label, points))| Series {
                    label,
                    points: points.clone(),
                    color: COLORS[i % COLORS.len()],
                    dashed: false,
                })
                .collect()
        };
        panel(
            &top,
            &f.title,
            "angle [rad]",
            f.duration,
            &series(&["alpha", "beta", "gamma"], &f.angles),
            &[],
        )?;
        panel(
            &middle,
            "",
            "rate [rad/s]",
            f.duration,
            &series(&["v1", "v2"], &f.rates),
            &[],
        )?;
        panel(
            &bottom,
            "",
            "limb length [m]",
            f.duration,
            &series(&["d1", "d2"], &f.limbs),
            &[],
        )?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

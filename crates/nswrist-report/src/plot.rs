//! The figures of a run (the paper's Figs. 2–5) and of a plan: states, inputs and the robot's
//! estimate and limbs against time, with the stages of staged controllers marked. SVG only,
//! text left to the viewer, so no system font is needed.
//!
//! Layout rules: legends and stage labels sit in a strip above the plot, never on a curve;
//! a series that switches fast is drawn as its min/max envelope with its moving average on
//! top; every curve comes from [`FigureData`] bins (at most one group per pixel column), so
//! a figure's size does not grow with the length of the run.

use std::fmt::Write as _;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::figures::{Binned, Column, FigureData, Signal, moving_average};
use nswrist_sim::RunSummary;

const WIDTH: u32 = 960;
const PANEL_HEIGHT: u32 = 300;
/// Panel margins and label areas, px: the plot spans [PLOT_LEFT, WIDTH − MARGIN_RIGHT].
const MARGIN: u32 = 8;
const MARGIN_RIGHT: u32 = 24;
const Y_LABEL_AREA: u32 = 64;
const X_LABEL_AREA: u32 = 38;
const PLOT_LEFT: i32 = (MARGIN + Y_LABEL_AREA) as i32;
const FONT: &str = "sans-serif";
/// Rough advance of one character of the 12 px font, px (SVG text is laid out by the
/// viewer, so widths are estimated).
const CHAR_WIDTH: i32 = 7;

const COLORS: [RGBColor; 3] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x2c, 0xa0, 0x2c),
];
const GRAY: RGBColor = RGBColor(110, 110, 110);
const GRID: RGBColor = RGBColor(228, 228, 228);

/// Halfway to black: a plan drawn over its own (same-hued) state stays visible.
fn darker(c: RGBColor) -> RGBColor {
    RGBColor(c.0 / 2, c.1 / 2, c.2 / 2)
}

/// A number with two significant digits (whole numbers below 10 000 in full): `0.25`,
/// `12`, `1e-3`, never `-0`.
pub fn short_number(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    let s = if (0.01..10_000.0).contains(&a) {
        let digits = (1 - a.log10().floor() as i32).max(0) as usize;
        trim(&format!("{x:.digits$}"))
    } else {
        let s = format!("{x:.1e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        format!("{}e{e}", trim(m))
    };
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0".into()
    } else {
        s
    }
}

fn trim(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

/// Round ticks over [lo, hi]: a step of 1, 2 or 5 × 10^k giving about `target` ticks.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> (f64, Vec<f64>) {
    let span = (hi - lo).abs().max(1e-300);
    let raw = span / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    // i · step, not lo + i · step: zero stays exactly zero.
    let ticks = (first..=last).map(|i| i as f64 * step).collect();
    (step, ticks)
}

/// A tick label for a tick of the given step: as many decimals as the step needs, and `0`
/// (never `-0.0`) at zero.
pub fn tick_label(v: f64, step: f64) -> String {
    if v.abs() < step * 1e-6 {
        return "0".into();
    }
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    if decimals > 4 || v.abs() >= 1e5 {
        return short_number(v);
    }
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0".into()
    } else {
        s
    }
}

/// A linear axis with given ticks, labelled by [`tick_label`] (or as powers of ten on a
/// log10 axis).
struct Axis {
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
    step: f64,
    log: bool,
}

impl plotters::coord::ranged1d::Ranged for Axis {
    type FormatOption = plotters::coord::ranged1d::NoDefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let x = (v - self.lo) / (self.hi - self.lo);
        let px = f64::from(limit.1 - limit.0) * x;
        // Far outside the plot still maps to a finite pixel.
        limit.0 + px.clamp(-1e6, 1e6).round() as i32
    }

    fn key_points<H: plotters::coord::ranged1d::KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

impl plotters::coord::ranged1d::ValueFormatter<f64> for Axis {
    fn format_ext(&self, v: &f64) -> String {
        if self.log && self.step == 0.0 {
            short_number(10f64.powf(*v))
        } else if self.log {
            match v.round() as i32 {
                0 => "1".into(),
                1 => "10".into(),
                -1 => "0.1".into(),
                k => format!("1e{k}"),
            }
        } else {
            tick_label(*v, self.step)
        }
    }
}

/// How a curve is drawn.
#[derive(Clone, Copy, PartialEq)]
enum Look {
    Solid,
    Dashed,
}

/// One named curve.
struct Curve {
    label: String,
    data: Binned,
    color: RGBColor,
    look: Look,
}

impl Curve {
    fn new(label: impl Into<String>, data: &Binned, color: RGBColor, look: Look) -> Self {
        Self {
            label: label.into(),
            data: data.clone(),
            color,
            look,
        }
    }
}

/// One panel: curves against time, linear or log10 in y.
struct Panel<'a> {
    title: String,
    y_desc: &'a str,
    curves: Vec<Curve>,
    /// Horizontal reference lines (value, legend label), dashed gray.
    levels: Vec<(f64, String)>,
    log: bool,
    stages: &'a [(u8, f64)],
}

impl<'a> Panel<'a> {
    /// A linear panel with no title and no reference lines.
    fn new(y_desc: &'a str, curves: Vec<Curve>, stages: &'a [(u8, f64)]) -> Self {
        Self {
            title: String::new(),
            y_desc,
            curves,
            levels: Vec::new(),
            log: false,
            stages,
        }
    }

    /// The figure's title, drawn above this (top) panel.
    fn titled(self, title: String) -> Self {
        Self { title, ..self }
    }

    /// A log-scale y axis.
    fn log(self) -> Self {
        Self { log: true, ..self }
    }

    /// Horizontal reference lines (value, legend label).
    fn with_levels(self, levels: Vec<(f64, String)>) -> Self {
        Self { levels, ..self }
    }
}

/// Estimated legend layout: each entry's x offset and row.
fn legend_layout(labels: &[String], width: i32) -> (Vec<(i32, i32)>, i32) {
    let mut out = Vec::with_capacity(labels.len());
    let (mut x, mut row) = (PLOT_LEFT, 0);
    for l in labels {
        let w = 30 + CHAR_WIDTH * l.chars().count() as i32 + 18;
        if x + w > width - MARGIN_RIGHT as i32 && x > PLOT_LEFT {
            x = PLOT_LEFT;
            row += 1;
        }
        out.push((x, row));
        x += w;
    }
    let rows = if labels.is_empty() { 0 } else { row + 1 };
    (out, rows)
}

/// Stage labels, one per stage interval, centred on it when there is room, pushed right
/// (on a second row when that helps) when stages are short. Returns (x, row) per label.
fn stage_layout(stages: &[(u8, f64)], t_end: f64, plot: (i32, i32)) -> Vec<(i32, i32)> {
    let px = |t: f64| plot.0 + ((t / t_end).clamp(0.0, 1.0) * (plot.1 - plot.0) as f64) as i32;
    let mut ends = [i32::MIN; 2];
    let mut out = Vec::with_capacity(stages.len());
    for (i, &(stage, t)) in stages.iter().enumerate() {
        let next = stages.get(i + 1).map_or(t_end, |s| s.1);
        let w = CHAR_WIDTH * (1 + stage.to_string().len() as i32) + 4;
        let mid = (px(t) + px(next)) / 2;
        let x = mid.clamp(plot.0 + w / 2, plot.1 - w / 2);
        let fits = |row: usize| x - w / 2 >= ends[row] + 4;
        let (x, row) = if fits(0) {
            (x, 0)
        } else if fits(1) {
            (x, 1)
        } else {
            let row = if ends[0] <= ends[1] { 0 } else { 1 };
            (ends[row] + 4 + w / 2, row)
        };
        ends[row] = x + w / 2;
        out.push((x, row as i32));
    }
    out
}

fn to_err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// The y range of a panel (log10 of it for log panels) and the floor of log panels.
fn y_range(p: &Panel<'_>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut smallest_positive = f64::INFINITY;
    for c in &p.curves {
        if let Some((a, b)) = c.data.range() {
            lo = lo.min(a);
            hi = hi.max(b);
        }
        if p.log {
            for b in c.data.bins().iter().filter(|b| b.count > 0) {
                for v in [b.min.1, b.max.1] {
                    if v > 0.0 {
                        smallest_positive = smallest_positive.min(v);
                    }
                }
            }
        }
    }
    for &(v, _) in &p.levels {
        lo = lo.min(v);
        hi = hi.max(v);
        if v > 0.0 {
            smallest_positive = smallest_positive.min(v);
        }
    }
    if p.log {
        if hi.is_nan() || hi <= 0.0 {
            return (-3.0, 0.0);
        }
        let top = hi.log10().ceil();
        let bottom = smallest_positive.log10().floor().max(top - 14.0);
        return (bottom, top.max(bottom + 1.0));
    }
    if lo.is_nan() || hi.is_nan() || lo > hi {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.06).max(1e-3 * hi.abs().max(lo.abs()).max(1e-3));
    (lo - pad, hi + pad)
}

fn draw_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    p: &Panel<'_>,
    t_end: f64,
    dashed: &mut Vec<String>,
) -> Result<(), String> {
    let t_end = if t_end > 0.0 && t_end.is_finite() {
        t_end
    } else {
        1.0
    };
    let (width, height) = area.dim_in_pixel();
    let (width, height) = (width as i32, height as i32);
    let plot_x = (PLOT_LEFT, width - MARGIN_RIGHT as i32);

    // Series that switch fast: per-column envelope and the half-width of the moving
    // average (three columns, a few pixels), named in the legend.
    let columns = (plot_x.1 - plot_x.0).max(1) as usize;
    let envelopes: Vec<Option<(Vec<Column>, usize)>> = p
        .curves
        .iter()
        .map(|c| {
            c.data.chatters().then(|| {
                let cols = c.data.columns(columns);
                let half = 1;
                (cols, half)
            })
        })
        .collect();
    let labels: Vec<String> = p
        .curves
        .iter()
        .zip(&envelopes)
        .map(|(c, e)| match e {
            Some((cols, half)) => {
                let window = t_end * (2 * half + 1) as f64 / cols.len().max(1) as f64;
                format!("{} (range; mean over {} s)", c.label, short_number(window))
            }
            None => c.label.clone(),
        })
        .chain(p.levels.iter().map(|l| l.1.clone()))
        .collect();
    let (legend, legend_rows) = legend_layout(&labels, width);
    let stage_pos = stage_layout(p.stages, t_end, plot_x);
    let stage_rows = stage_pos.iter().map(|s| s.1 + 1).max().unwrap_or(0);
    let title_h = if p.title.is_empty() { 4 } else { 26 };
    let legend_top = title_h;
    let stage_top = legend_top + 18 * legend_rows + 2;
    let header = (stage_top + 15 * stage_rows + 4).min(height / 2);
    let (head, body) = area.split_vertically(header as u32);

    if !p.title.is_empty() {
        head.draw(&Text::new(
            p.title.clone(),
            (PLOT_LEFT, 6),
            (FONT, 17).into_font().color(&BLACK),
        ))
        .map_err(to_err)?;
    }
    // Legend entries: a sample of the curve as drawn (dashed, or a band with its mean).
    for (i, (x, row)) in legend.iter().enumerate() {
        let y = legend_top + 18 * row + 9;
        let (color, look, band) = match p.curves.get(i) {
            Some(c) => (c.color, c.look, envelopes[i].is_some()),
            None => (GRAY, Look::Dashed, false),
        };
        if band {
            head.draw(&Rectangle::new(
                [(*x, y - 6), (x + 24, y + 6)],
                color.mix(0.25).filled(),
            ))
            .map_err(to_err)?;
        }
        let w = if band { 1 } else { 2 };
        match look {
            Look::Solid => head
                .draw(&PathElement::new(
                    vec![(*x, y), (x + 24, y)],
                    color.stroke_width(w),
                ))
                .map_err(to_err)?,
            Look::Dashed => {
                for k in 0..3 {
                    let x0 = x + 10 * k;
                    head.draw(&PathElement::new(
                        vec![(x0, y), (x0 + 5, y)],
                        color.stroke_width(w),
                    ))
                    .map_err(to_err)?;
                }
            }
        }
        head.draw(&Text::new(
            labels[i].clone(),
            (x + 30, y),
            (FONT, 13)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(to_err)?;
    }
    for (&(stage, _), &(x, row)) in p.stages.iter().zip(&stage_pos) {
        head.draw(&Text::new(
            format!("S{stage}"),
            (x, stage_top + 15 * row + 7),
            (FONT, 12)
                .into_font()
                .color(&GRAY)
                .pos(Pos::new(HPos::Center, VPos::Center)),
        ))
        .map_err(to_err)?;
    }

    let (lo, hi) = y_range(p);
    let (x_step, x_ticks) = nice_ticks(0.0, t_end, 8);
    let (y_step, y_ticks) = if p.log {
        let span = (hi - lo).round() as i64;
        let every = (span / 7 + 1).max(1);
        let decades = (lo as i64..=hi as i64).filter(|k| (k - lo as i64) % every == 0);
        // Over one or two decades, 2 and 5 times each power of ten as well (step 0 marks
        // such an axis for the labels).
        let (marks, step): (&[f64], f64) = if span <= 2 {
            (&[1.0, 2.0, 5.0], 0.0)
        } else {
            (&[1.0], 1.0)
        };
        let ticks = decades
            .flat_map(|k| marks.iter().map(move |m| k as f64 + m.log10()))
            .filter(|v| *v <= hi + 1e-9)
            .collect();
        (step, ticks)
    } else {
        nice_ticks(lo, hi, 6)
    };
    let log = p.log;
    let x_axis = Axis {
        lo: 0.0,
        hi: t_end,
        ticks: x_ticks,
        step: x_step,
        log: false,
    };
    let y_axis = Axis {
        lo,
        hi,
        ticks: y_ticks,
        step: y_step,
        log,
    };
    let mut chart = ChartBuilder::on(&body)
        .margin_left(MARGIN)
        .margin_right(MARGIN_RIGHT)
        .margin_top(2)
        .margin_bottom(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(x_axis, y_axis)
        .map_err(to_err)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(p.y_desc)
        .bold_line_style(GRID)
        .light_line_style(TRANSPARENT)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .draw()
        .map_err(to_err)?;

    for &(_, t) in p.stages.iter().filter(|s| s.1 > 0.0) {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(t, lo), (t, hi)],
                4,
                4,
                GRAY.mix(0.7).stroke_width(1),
            ))
            .map_err(to_err)?;
    }
    let floor = lo;
    let map = move |v: f64| {
        if log {
            if v > 0.0 { v.log10().max(floor) } else { floor }
        } else {
            v
        }
    };
    for (v, _) in &p.levels {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(0.0, map(*v)), (t_end, map(*v))],
                6,
                4,
                GRAY.stroke_width(1),
            ))
            .map_err(to_err)?;
    }
    // Bands first, then the lines on top of every band.
    for (c, cols) in p.curves.iter().zip(&envelopes) {
        if let Some((cols, _)) = cols {
            let mut band: Vec<(f64, f64)> = cols.iter().map(|k| (k.t, map(k.max))).collect();
            band.extend(cols.iter().rev().map(|k| (k.t, map(k.min))));
            chart
                .draw_series(std::iter::once(Polygon::new(
                    band,
                    c.color.mix(0.25).filled(),
                )))
                .map_err(to_err)?;
        }
    }
    for (c, cols) in p.curves.iter().zip(&envelopes) {
        let pts: Vec<(f64, f64)> = match cols {
            Some((cols, half)) => moving_average(cols, *half),
            None => c.data.line(),
        };
        let pts = pts.into_iter().map(|(t, v)| (t, map(v))).collect();
        draw_line(&mut chart, pts, c.color, c.look, dashed)?;
    }
    Ok(())
}

/// Draw a curve 2 px wide. A dashed curve becomes one SVG polyline with a dash pattern,
/// returned in `dashed` to be appended to the figure (so on top of the solid curves):
/// plotters would write every dash as an element of its own, and a long wiggly curve has
/// many.
fn draw_line<X, Y>(
    chart: &mut ChartContext<'_, SVGBackend<'_>, Cartesian2d<X, Y>>,
    pts: Vec<(f64, f64)>,
    color: RGBColor,
    look: Look,
    dashed: &mut Vec<String>,
) -> Result<(), String>
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    match look {
        Look::Solid => chart
            .draw_series(LineSeries::new(pts, color.stroke_width(2)))
            .map(|_| ())
            .map_err(to_err),
        Look::Dashed => {
            let mut points = String::with_capacity(8 * pts.len());
            let mut last = None;
            for p in &pts {
                let px = chart.backend_coord(p);
                if last != Some(px) {
                    write!(points, "{},{} ", px.0, px.1).map_err(to_err)?;
                    last = Some(px);
                }
            }
            dashed.push(format!(
                "<polyline fill=\"none\" stroke=\"#{:02X}{:02X}{:02X}\" stroke-width=\"2\" \
                 stroke-dasharray=\"7 5\" points=\"{}\"/>\n",
                color.0,
                color.1,
                color.2,
                points.trim_end()
            ));
            Ok(())
        }
    }
}

/// The end of the time axis: the last row's time.
fn t_end(summary: &RunSummary, data: &FigureData) -> f64 {
    data.last_row().map_or(summary.t_end, |r| r.t)
}

fn stage_marks(summary: &RunSummary) -> Vec<(u8, f64)> {
    summary
        .metrics
        .stages
        .iter()
        .map(|s| (s.stage, s.t))
        .collect()
}

fn render(height_panels: u32, t_end: f64, panels: &[Panel<'_>]) -> Result<String, String> {
    let mut svg = String::new();
    let mut dashed = Vec::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, height_panels)).into_drawing_area();
        root.fill(&WHITE).map_err(to_err)?;
        let areas = root.split_evenly((panels.len(), 1));
        for (area, p) in areas.iter().zip(panels) {
            draw_panel(area, p, t_end, &mut dashed)?;
        }
        root.present().map_err(to_err)?;
    }
    let end = svg
        .rfind("</svg>")
        .ok_or_else(|| "the SVG backend wrote no closing tag".to_string())?;
    svg.insert_str(end, &dashed.concat());
    Ok(svg)
}

const ANGLES: [(Signal, Signal, &str); 3] = [
    (Signal::Alpha, Signal::RefAlpha, "alpha"),
    (Signal::Beta, Signal::RefBeta, "beta"),
    (Signal::Gamma, Signal::RefGamma, "gamma"),
];

/// The state figure: α, β, γ against time (with the plan, dashed, on tracking runs), and
/// below it the distance to the goal on a log scale against the convergence band.
pub fn states_svg(summary: &RunSummary, data: &FigureData) -> Result<String, String> {
    let stages = stage_marks(summary);
    let mut curves: Vec<Curve> = ANGLES
        .iter()
        .enumerate()
        .map(|(i, (s, _, name))| Curve::new(*name, data.series(*s), COLORS[i], Look::Solid))
        .collect();
    if data.tracking() {
        curves.extend(ANGLES.iter().enumerate().map(|(i, (_, r, name))| {
            Curve::new(
                format!("{name} plan"),
                data.series(*r),
                darker(COLORS[i]),
                Look::Dashed,
            )
        }));
    }
    let mut errors = vec![Curve::new(
        "max |q - goal|",
        data.series(Signal::GoalError),
        BLACK,
        Look::Solid,
    )];
    if data.tracking() {
        errors.push(Curve::new(
            "max |q - plan|",
            data.series(Signal::TrackingError),
            COLORS[1],
            Look::Dashed,
        ));
    }
    let band = data.setup().convergence_band;
    let panels = [
        Panel::new("angle [rad]", curves, &stages).titled(format!(
            "{}: states ({})",
            summary.scenario,
            run_kind(summary)
        )),
        Panel::new("error [rad]", errors, &stages)
            .log()
            .with_levels(vec![(band, format!("{} rad band", short_number(band)))]),
    ];
    render(2 * PANEL_HEIGHT, t_end(summary, data), &panels)
}

/// The controller, and "continuous" for a run of `mode = "continuous"` (whose summary
/// carries the integrator's counts): a figure says which loop it shows.
fn run_kind(summary: &RunSummary) -> String {
    match summary.ode {
        Some(_) => format!("{}, continuous", summary.controller),
        None => summary.controller.clone(),
    }
}

/// The input figure: v1 above, v2 with the disturbance d(t) below. Inputs that switch fast
/// are drawn as their min/max envelope with their moving average.
pub fn inputs_svg(summary: &RunSummary, data: &FigureData) -> Result<String, String> {
    let stages = stage_marks(summary);
    let panels = [
        Panel::new(
            "v1 [rad/s]",
            vec![Curve::new(
                "v1",
                data.series(Signal::V1),
                COLORS[0],
                Look::Solid,
            )],
            &stages,
        )
        .titled(format!(
            "{}: inputs ({})",
            summary.scenario,
            run_kind(summary)
        )),
        Panel::new(
            "v2, d [rad/s]",
            vec![
                Curve::new("v2", data.series(Signal::V2), COLORS[1], Look::Solid),
                Curve::new(
                    "disturbance d(t)",
                    data.series(Signal::Disturbance),
                    GRAY,
                    Look::Dashed,
                ),
            ],
            &stages,
        ),
    ];
    render(2 * PANEL_HEIGHT, t_end(summary, data), &panels)
}

/// The robot figure: the estimate error (log scale), the limb lengths against their
/// stroke, and the limb rates.
pub fn robot_svg(summary: &RunSummary, data: &FigureData) -> Result<String, String> {
    let stages = stage_marks(summary);
    let stroke = data.setup().stroke;
    let curve =
        |name: &str, s: Signal, i: usize| Curve::new(name, data.series(s), COLORS[i], Look::Solid);
    let panels = [
        Panel::new(
            "estimate error [rad]",
            vec![Curve::new(
                "angle(estimate, truth)",
                data.series(Signal::EstimateError),
                BLACK,
                Look::Solid,
            )],
            &stages,
        )
        .titled(format!(
            "{}: robot ({})",
            summary.scenario,
            run_kind(summary)
        ))
        .log(),
        Panel::new(
            "limb length [m]",
            vec![curve("d1", Signal::D1, 0), curve("d2", Signal::D2, 1)],
            &stages,
        )
        .with_levels(stroke.map_or(Vec::new(), |[a, b]| {
            vec![
                (a, format!("stroke min {} m", short_number(a))),
                (b, format!("stroke max {} m", short_number(b))),
            ]
        })),
        Panel::new(
            "limb rate [m/s]",
            vec![
                curve("d1 rate", Signal::D1Dot, 0),
                curve("d2 rate", Signal::D2Dot, 1),
            ],
            &stages,
        ),
    ];
    render(3 * PANEL_HEIGHT, t_end(summary, data), &panels)
}

/// The curves of a planned motion (`nswrist plan`), each as (t, value) points.
#[derive(Clone, Debug, Default, PartialEq)]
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
    let curves = |labels: &[&str], data: &[Vec<(f64, f64)>]| -> Vec<Curve> {
        labels
            .iter()
            .zip(data)
            .enumerate()
            .map(|(i, (label, points))| Curve {
                label: label.to_string(),
                data: Binned::from_points(points),
                color: COLORS[i % COLORS.len()],
                look: Look::Solid,
            })
            .collect()
    };
    let panels = [
        Panel::new(
            "angle [rad]",
            curves(&["alpha", "beta", "gamma"], &f.angles),
            &[],
        )
        .titled(f.title.clone()),
        Panel::new("rate [rad/s]", curves(&["v1", "v2"], &f.rates), &[]),
        Panel::new("limb length [m]", curves(&["d1", "d2"], &f.limbs), &[]),
    ];
    render(3 * PANEL_HEIGHT, f.duration, &panels)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::FigureSetup;
    use nswrist_sim::{FinalState, Metrics, PlantKind, StageEntry, StopReason, TraceRow};

    /// A summary with many close stages, for figures of synthetic data.
    fn summary(t_end: f64) -> RunSummary {
        RunSummary {
            scenario: "synthetic".into(),
            plant: PlantKind::Robot,
            controller: "hierarchical-smc".into(),
            stop_reason: StopReason::DurationReached,
            stop_detail: None,
            t_end,
            samples: 0,
            convergence_tolerance: 0.01,
            final_state: FinalState {
                euler: [0.0; 3],
                error: [0.0; 3],
                estimate: None,
            },
            metrics: Metrics {
                stages: [(1, 0.0), (2, 0.3), (3, 60.0), (4, 60.1)]
                    .iter()
                    .map(|&(stage, t)| StageEntry { stage, t })
                    .collect(),
                ..Metrics::default()
            },
            ode: None,
        }
    }

    /// Noise in [-1, 1) from a fixed xorshift: no dependency, same bytes every run.
    struct Noise(u64);
    impl Noise {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// The worst case for size: a 2000 s robot tracking run at 1 kHz where every column
    /// chatters or wiggles, the plan included.
    fn long_run() -> FigureData {
        let mut data = FigureData::new(FigureSetup {
            sample_time: 1e-3,
            robot: true,
            stroke: Some([0.15, 0.6]),
            goal: [0.0; 3],
            convergence_band: 0.01,
            reference: Some(Box::new(|t: f64| {
                [(3.0 * t).sin(), 0.5 * (7.0 * t).cos(), 0.1 * (t * t).sin()]
            })),
        });
        let mut noise = Noise(0x9e37_79b9_7f4a_7c15);
        for k in 0..2_000_001u64 {
            let t = k as f64 * 1e-3;
            let mut n = || noise.next();
            let row = TraceRow {
                t,
                euler: [(3.0 * t).sin() + 0.01 * n(), 0.5 * n(), (-t).exp() * n()],
                v: [n(), if k % 2 == 0 { 1.0 } else { -1.0 }],
                disturbance: 0.2 * t.sin() + 0.05 * n(),
                lengths: [0.35 + 0.1 * n(), 0.35 + 0.1 * (t * 5.0).sin()],
                limb_rates: [n(), 1e-3 * n()],
                estimate: [n(), n(), n()],
                stage: 1 + (k % 4) as u8,
                ..TraceRow::default()
            };
            data.push(&row);
        }
        data
    }

    #[test]
    fn figures_of_a_run_without_rows_or_with_nan_rows_still_draw() {
        let setup = || FigureSetup {
            sample_time: 1e-3,
            robot: true,
            stroke: Some([0.15, 0.6]),
            goal: [0.0; 3],
            convergence_band: 0.01,
            reference: None,
        };
        let empty = FigureData::new(setup());
        let mut nan = FigureData::new(setup());
        for k in 0..3 {
            nan.push(&TraceRow {
                t: k as f64 * 1e-3,
                euler: [f64::NAN; 3],
                v: [f64::INFINITY, f64::NAN],
                ..TraceRow::default()
            });
        }
        for data in [empty, nan] {
            let s = summary(0.0);
            for svg in [
                states_svg(&s, &data).unwrap(),
                inputs_svg(&s, &data).unwrap(),
                robot_svg(&s, &data).unwrap(),
            ] {
                assert!(svg.contains("</svg>"));
                assert!(!svg.contains("NaN") && !svg.contains("inf"));
            }
        }
    }

    #[test]
    fn figures_of_a_2000_s_run_stay_under_1_mb() {
        let start = std::time::Instant::now();
        let data = long_run();
        let pushed = start.elapsed();
        let s = summary(2000.0);
        for (name, svg) in [
            ("states", states_svg(&s, &data).unwrap()),
            ("inputs", inputs_svg(&s, &data).unwrap()),
            ("robot", robot_svg(&s, &data).unwrap()),
        ] {
            assert!(svg.len() <= 1_000_000, "{name}.svg is {} bytes", svg.len());
            assert!(
                svg.ends_with("</svg>\n") || svg.ends_with("</svg>"),
                "{name}"
            );
            assert!(
                !svg.contains(">-0<") && !svg.contains(">-0.0"),
                "{name}: -0 label"
            );
            eprintln!("{name}.svg: {} bytes", svg.len());
            // To look at them: NSWRIST_FIGURE_DIR=/tmp/x cargo test -p nswrist-report under_1_mb
            if let Some(dir) = std::env::var_os("NSWRIST_FIGURE_DIR") {
                std::fs::write(std::path::Path::new(&dir).join(format!("{name}.svg")), &svg)
                    .unwrap();
            }
        }
        eprintln!(
            "2e6 rows pushed in {:.2} s, all figures in {:.2} s",
            pushed.as_secs_f64(),
            start.elapsed().as_secs_f64()
        );
    }

    #[test]
    fn tick_labels_never_read_minus_zero() {
        for (lo, hi) in [
            (-1.0, 1.0),
            (-0.3, 0.1),
            (-1e-3, 2e-3),
            (-7.0, 0.0),
            (-0.05, 0.05),
        ] {
            let (step, ticks) = nice_ticks(lo, hi, 6);
            assert!(ticks.contains(&0.0), "{lo}..{hi}: {ticks:?}");
            for t in ticks {
                let s = tick_label(t, step);
                assert!(!s.starts_with("-0") || s.len() > 2 && s != "-0.0", "{s}");
                assert!(
                    s.parse::<f64>().map_or(true, |v| v != 0.0 || s == "0"),
                    "{s}"
                );
            }
        }
        assert_eq!(tick_label(-1e-17, 0.2), "0");
        assert_eq!(tick_label(-0.0, 0.5), "0");
        assert_eq!(tick_label(-0.4, 0.2), "-0.4");
        assert_eq!(tick_label(1.5, 0.5), "1.5");
        assert_eq!(tick_label(20.0, 5.0), "20");
    }

    #[test]
    fn short_numbers_are_short() {
        assert_eq!(short_number(0.01), "0.01");
        assert_eq!(short_number(0.6), "0.6");
        assert_eq!(short_number(0.15), "0.15");
        assert_eq!(short_number(0.123456), "0.12");
        assert_eq!(short_number(0.224), "0.22");
        assert_eq!(short_number(-0.0), "0");
        assert_eq!(short_number(2e-4), "2e-4");
        assert_eq!(short_number(1234.6), "1235");
    }

    #[test]
    fn nice_ticks_are_round_and_inside() {
        let (step, ticks) = nice_ticks(0.0, 20.0, 8);
        assert_eq!(step, 5.0);
        assert_eq!(ticks, vec![0.0, 5.0, 10.0, 15.0, 20.0]);
        let (step, ticks) = nice_ticks(-0.93, 1.07, 6);
        assert!((step - 0.5).abs() < 1e-15);
        assert_eq!(ticks.first(), Some(&-0.5));
        assert_eq!(ticks.last(), Some(&1.0));
    }

    #[test]
    fn stage_labels_do_not_overlap() {
        let stages = [(1, 0.0), (2, 0.05), (3, 10.0), (4, 10.02), (5, 10.04)];
        let pos = stage_layout(&stages, 20.0, (72, 936));
        let w = CHAR_WIDTH * 2 + 4;
        for (i, a) in pos.iter().enumerate() {
            assert!(a.0 - w / 2 >= 72, "{a:?} left of the plot");
            for b in &pos[i + 1..] {
                assert!(a.1 != b.1 || (a.0 - b.0).abs() >= w, "{a:?} overlaps {b:?}");
            }
        }
    }
}

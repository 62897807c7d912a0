//! The figures of a workspace analysis (`nswrist workspace`, `nswrist.workspace`): one SVG
//! per map with a heat map per γ slice, and an HTML page whose 3D view passes through the
//! worst pose.

use plotters::prelude::*;
use serde_json::json;

use plotters::coord::combinators::IntoLogRange;

use nswrist_design::{
    Design, LayoutFigures, ParetoFigure, PoseFigures, Sampling, WorkspaceMap, WorkspaceReport,
};
use nswrist_geometry::{Euler, Sig};

use crate::{Frame, PlotPanel, PlotSeries, ReportError, SimReport, Table};

/// Colour levels of a heat map: few enough that neighbouring cells of one level merge
/// into one rectangle, so a map of 62,197 poses stays a few hundred kB.
const LEVELS: usize = 16;
/// Panels per row of the small multiples.
const COLUMNS: usize = 6;
/// Frames of the page's sweep through the worst pose.
const SWEEP_FRAMES: usize = 361;
/// The most γ slices a map draws (evenly chosen, both ends included): a finer γ axis
/// would only shrink the panels.
const MAX_PANELS: usize = 48;
/// The most cells along α or β in one panel: a finer grid is drawn in blocks, each
/// cell the worst value of its block, so that a map's size does not grow with the grid.
const MAX_CELLS: usize = 120;

/// One map: its file, title, colour-bar label and how a pose's value is read and scaled
/// to [0, 1].
struct MapKind {
    file: &'static str,
    title: &'static str,
    label: &'static str,
    value: fn(&PoseFigures, [f64; 2]) -> f64,
    /// Whether a low value is the bad one (the stroke margin), so that a block of poses
    /// shows its least value rather than its largest.
    low_is_worse: bool,
    /// (lo, hi, log scale).
    range: fn(&WorkspaceReport) -> (f64, f64, bool),
}

const MAPS: [MapKind; 4] = [
    MapKind {
        file: "condition.svg",
        title: "cond(D⁻¹N) (eq. 10), log scale",
        label: "cond",
        value: |f, _| f.condition,
        low_is_worse: false,
        range: |_| (1.0, 1e4, true),
    },
    MapKind {
        file: "fk-condition.svg",
        title: "condition of the FK Newton matrix (eqs. 6–7), log scale",
        label: "cond",
        value: |f, _| f.fk_condition,
        low_is_worse: false,
        range: |_| (1.0, 1e4, true),
    },
    MapKind {
        file: "stroke.svg",
        title: "stroke margin: min over limbs of d − stroke min, stroke max − d [m]",
        label: "m",
        value: |f, stroke| f.stroke_margin(stroke),
        low_is_worse: true,
        range: |r| {
            (
                0.0,
                0.5 * (r.lengths.stroke[1] - r.lengths.stroke[0]),
                false,
            )
        },
    },
    MapKind {
        file: "speed.svg",
        title: "limb speed needed for a unit rotation rate [m/s per rad/s]",
        label: "m/s",
        value: |f, _| f.speed,
        low_is_worse: false,
        range: |r| (0.0, r.speed.max.max(1e-9), false),
    },
];

/// The colour of level `k` of [`LEVELS`]: viridis-like, dark blue to yellow; magenta for
/// values off the scale's top end and NaN.
fn color(level: Option<usize>) -> RGBColor {
    const STOPS: [(f64, [u8; 3]); 5] = [
        (0.0, [68, 1, 84]),
        (0.25, [59, 82, 139]),
        (0.5, [33, 145, 140]),
        (0.75, [94, 201, 98]),
        (1.0, [253, 231, 37]),
    ];
    let Some(k) = level else {
        return RGBColor(230, 0, 180);
    };
    let t = k as f64 / (LEVELS - 1) as f64;
    let i = STOPS
        .iter()
        .rposition(|s| s.0 <= t)
        .unwrap_or(0)
        .min(STOPS.len() - 2);
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let w = (t - a.0) / (b.0 - a.0);
    let mix =
        |j: usize| (f64::from(a.1[j]) + w * (f64::from(b.1[j]) - f64::from(a.1[j]))).round() as u8;
    RGBColor(mix(0), mix(1), mix(2))
}

/// The level of `v` on [lo, hi] (log or linear); `None` above hi or for NaN; below lo
/// is level 0.
fn level(v: f64, (lo, hi, log): (f64, f64, bool)) -> Option<usize> {
    // Before the scale: `f64::max` would turn a NaN into `lo`, the best colour.
    if v.is_nan() {
        return None;
    }
    let t = if log {
        (v.max(lo).ln() - lo.ln()) / (hi.ln() - lo.ln())
    } else {
        (v - lo) / (hi - lo)
    };
    if t.is_nan() || t > 1.0 {
        return None;
    }
    Some(((t.max(0.0) * LEVELS as f64) as usize).min(LEVELS - 1))
}

fn figure_error(file: &str) -> impl Fn(String) -> ReportError + '_ {
    move |reason| ReportError::Figure {
        file: file.into(),
        reason,
    }
}

/// One map as SVG: a panel per γ slice (α across, β up), one colour scale for all.
fn map_svg(
    map: &WorkspaceMap,
    report: &WorkspaceReport,
    kind: &MapKind,
) -> Result<Vec<u8>, ReportError> {
    let Sampling::Grid { alpha, beta, gamma } = map.spec.sampling() else {
        return Ok(Vec::new());
    };
    let (na, nb, ng) = (alpha as usize, beta as usize, gamma as usize);
    // The slices drawn, and the blocks of poses each cell stands for.
    let slices: Vec<usize> = if ng <= MAX_PANELS {
        (0..ng).collect()
    } else {
        (0..MAX_PANELS)
            .map(|k| (k * (ng - 1) + (MAX_PANELS - 1) / 2) / (MAX_PANELS - 1))
            .collect()
    };
    let (sa, sb) = (na.div_ceil(MAX_CELLS), nb.div_ceil(MAX_CELLS));
    let rows = slices.len().div_ceil(COLUMNS);
    let (panel, header, bar) = (170u32, 40u32, 50u32);
    let size = (COLUMNS as u32 * panel, header + rows as u32 * panel + bar);
    let range = (kind.range)(report);
    let stroke = map.spec.stroke();
    let c = map.spec.c();
    let fail = figure_error(kind.file);
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
        let mut heading = format!(
            "{} over |α|, |β| ≤ {} rad, by γ slice (α across, β up)",
            kind.title,
            Sig(c)
        );
        if slices.len() < ng {
            heading.push_str(&format!("; {} of {ng} slices", slices.len()));
        }
        if sa * sb > 1 {
            heading.push_str(&format!(
                "; each cell the {} of {sa} × {sb} poses",
                if kind.low_is_worse {
                    "least"
                } else {
                    "largest"
                }
            ));
        }
        root.draw(&plotters::element::Text::new(
            heading,
            (10, 12),
            ("sans-serif", 15).into_font(),
        ))
        .map_err(|e| fail(e.to_string()))?;
        let body = root.margin(header, bar, 0, 0);
        let panels = body.split_evenly((rows, COLUMNS));
        let gammas = map.gamma_slices();
        for (&l, area) in slices.iter().zip(&panels) {
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!(
                        "γ = {}°",
                        Sig((gammas[l].to_degrees() * 10.0).round() / 10.0)
                    ),
                    ("sans-serif", 11),
                )
                .margin(4)
                .x_label_area_size(14)
                .y_label_area_size(24)
                .build_cartesian_2d(-c..c, -c..c)
                .map_err(|e| fail(e.to_string()))?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_labels(3)
                .y_labels(3)
                .label_style(("sans-serif", 9))
                .x_label_formatter(&|x| Sig(*x).to_string())
                .y_label_formatter(&|x| Sig(*x).to_string())
                .draw()
                .map_err(|e| fail(e.to_string()))?;
            let (da, db) = (2.0 * c / (na - 1) as f64, 2.0 * c / (nb - 1) as f64);
            let worse = |a: f64, b: f64| {
                let b_worse = if kind.low_is_worse { b < a } else { b > a };
                if a.is_nan() || !(b.is_nan() || b_worse) {
                    a
                } else {
                    b
                }
            };
            let mut cells = Vec::new();
            for j0 in (0..nb).step_by(sb) {
                let j1 = (j0 + sb).min(nb);
                // The level of the block of α bin `b` and this β bin.
                let block = |b: usize| {
                    let (i0, i1) = (b * sa, ((b + 1) * sa).min(na));
                    let mut v = (kind.value)(&map.figures[(l * nb + j0) * na + i0], stroke);
                    for j in j0..j1 {
                        for i in i0..i1 {
                            v = worse(v, (kind.value)(&map.figures[(l * nb + j) * na + i], stroke));
                        }
                    }
                    level(v, range)
                };
                let bins = na.div_ceil(sa);
                let mut b = 0;
                while b < bins {
                    let lv = block(b);
                    let mut end = b + 1;
                    while end < bins && block(end) == lv {
                        end += 1;
                    }
                    let x0 = -c + ((b * sa) as f64 - 0.5) * da;
                    let x1 = -c + (((end * sa).min(na)) as f64 - 0.5) * da;
                    let y0 = -c + (j0 as f64 - 0.5) * db;
                    let y1 = -c + (j1 as f64 - 0.5) * db;
                    cells.push(Rectangle::new(
                        [(x0.max(-c), y0.max(-c)), (x1.min(c), y1.min(c))],
                        color(lv).filled(),
                    ));
                    b = end;
                }
            }
            chart.draw_series(cells).map_err(|e| fail(e.to_string()))?;
        }
        // The colour bar.
        let y0 = (size.1 - bar + 12) as i32;
        for k in 0..LEVELS {
            let x = 60 + (k as i32) * 40;
            root.draw(&Rectangle::new(
                [(x, y0), (x + 40, y0 + 12)],
                color(Some(k)).filled(),
            ))
            .map_err(|e| fail(e.to_string()))?;
        }
        let x_off = 60 + LEVELS as i32 * 40 + 10;
        root.draw(&Rectangle::new(
            [(x_off, y0), (x_off + 40, y0 + 12)],
            color(None).filled(),
        ))
        .map_err(|e| fail(e.to_string()))?;
        let (lo, hi, log) = range;
        let ends = if log {
            format!("{} … {} (log)", Sig(lo), Sig(hi))
        } else {
            format!("{} … {}", Sig(lo), Sig(hi))
        };
        for (x, s) in [
            (10, kind.label.to_string()),
            (60, ends),
            (x_off, "above / NaN".into()),
        ] {
            root.draw(&plotters::element::Text::new(
                s,
                (x, y0 + 16),
                ("sans-serif", 11).into_font(),
            ))
            .map_err(|e| fail(e.to_string()))?;
        }
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    Ok(text.into_bytes())
}

/// The SVG maps of a grid analysis as (file name, bytes): `condition.svg`,
/// `fk-condition.svg`, `stroke.svg`, `speed.svg`; none for a random sample (it has no
/// slices).
///
/// # Errors
/// [`ReportError::Figure`] when plotters fails.
pub fn workspace_svgs(
    map: &WorkspaceMap,
    report: &WorkspaceReport,
) -> Result<Vec<(String, Vec<u8>)>, ReportError> {
    if !matches!(map.spec.sampling(), Sampling::Grid { .. }) {
        return Ok(Vec::new());
    }
    MAPS.iter()
        .map(|kind| Ok((kind.file.to_string(), map_svg(map, report, kind)?)))
        .collect()
}

/// The HTML page of an analysis (titled by whether the wrist is the default layout): the 3D wrist spinning once about z at the worst pose's
/// (α, β), t = γ + π, so that it passes through the worst pose at t = γ_worst + π; the
/// condition and the limb lengths along that sweep; the report as tables.
///
/// # Errors
/// [`ReportError`] when the page cannot be put together.
pub fn workspace_html(
    map: &WorkspaceMap,
    report: &WorkspaceReport,
    geometry_toml: &str,
) -> Result<String, ReportError> {
    // From the data alone, so that a merged analysis gives the same page as one run.
    let title = if map.geometry == nswrist_geometry::Geometry::default() {
        "the default layout"
    } else {
        "a custom layout"
    };
    let [a, b, worst_gamma] = report.condition.worst_pose;
    let pi = std::f64::consts::PI;
    let mut gammas: Vec<f64> = (0..SWEEP_FRAMES)
        .map(|k| -pi + 2.0 * pi * k as f64 / (SWEEP_FRAMES - 1) as f64)
        .collect();
    gammas.push(worst_gamma);
    gammas.sort_by(f64::total_cmp);
    gammas.dedup();
    let stroke = map.spec.stroke();
    let mut frames = Vec::with_capacity(gammas.len());
    let (mut t, mut cond, mut d1, mut d2) = (vec![], vec![], vec![], vec![]);
    for &g in &gammas {
        let f = PoseFigures::at(&map.geometry, &Euler::new(a, b, g).rotation());
        frames.push(Frame {
            t: g + pi,
            euler: [a, b, g],
            estimate: None,
            lengths: Some(f.lengths),
            stage: 0,
        });
        t.push(g + pi);
        cond.push(f.condition.min(1e300).log10());
        d1.push(f.lengths[0]);
        d2.push(f.lengths[1]);
    }
    let series = |name: &str, color: &str, v: &[f64]| PlotSeries {
        name: name.into(),
        color: color.into(),
        band: false,
        t: t.clone(),
        min: v.to_vec(),
        max: v.to_vec(),
        mean: v.to_vec(),
    };
    let plots = vec![
        PlotPanel {
            title: format!(
                "log10 cond(D⁻¹N) along γ at (α, β) = ({}, {}); t = γ + π",
                Sig(a),
                Sig(b)
            ),
            y_label: "log10 cond".into(),
            series: vec![series("log10 cond", "#d62728", &cond)],
            levels: vec![],
        },
        PlotPanel {
            title: "limb lengths along the sweep".into(),
            y_label: "d [m]".into(),
            series: vec![series("d1", "#1f77b4", &d1), series("d2", "#2ca02c", &d2)],
            levels: crate::Level::stroke(Some(stroke)),
        },
    ];
    let value = serde_json::to_value(report)?;
    let tables = vec![
        Table::from_json("condition of D⁻¹N", &value["condition"]),
        Table::from_json("condition of the FK Newton matrix", &value["fk_condition"]),
        Table::from_json(
            "limb speed for a unit rotation rate (m/s per rad/s)",
            &value["speed"],
        ),
        Table::from_json("limb lengths and stroke (m)", &value["lengths"]),
        Table::from_json("singular set (det H = 0)", &value["singular"]),
        Table::from_json(
            "workspace",
            &json!({ "poses": report.poses, "c": report.c, "sampling": value["sampling"], "home_condition": report.home_condition, "clearance": value["clearance"] }),
        ),
    ];
    SimReport {
        kind: "workspace",
        title: title.into(),
        geometry: map.geometry.clone(),
        stroke: Some(stroke),
        frames,
        stages: vec![],
        plots,
        tables,
        scenario_toml: geometry_toml.into(),
    }
    .to_html()
}

/// The Pareto front of a design as SVG (`pareto.svg`), or `None` when none was asked
/// for: every weighted search's layout at (worst cond(D⁻¹N), second figure), log scale
/// across, the front joined by a line, dominated points hollow, infeasible ones as
/// crosses; the design itself and the default layout marked; the target as a dashed line.
///
/// # Errors
/// [`ReportError::Figure`] when plotters fails.
pub fn pareto_svg(design: &Design) -> Result<Option<Vec<u8>>, ReportError> {
    let Some(front) = &design.pareto else {
        return Ok(None);
    };
    let fail = figure_error("pareto.svg");
    let stroke = design.spec.stroke;
    let (label, of) = match front.figure {
        ParetoFigure::Stroke => (
            "share of the stroke used",
            (|f: &LayoutFigures, stroke: [f64; 2]| f.stroke_use(stroke))
                as fn(&LayoutFigures, [f64; 2]) -> f64,
        ),
        ParetoFigure::Speed => (
            "speed needed [m/s per rad/s]",
            (|f: &LayoutFigures, _: [f64; 2]| f.max_speed) as fn(&LayoutFigures, [f64; 2]) -> f64,
        ),
    };
    // Every point drawn, the capped worst condition (an exact singularity is infinite).
    let cap = |c: f64| {
        if c.is_finite() {
            c.clamp(1.0, 1e12)
        } else {
            1e12
        }
    };
    let designed = (
        cap(design.figures.worst_condition),
        of(&design.figures, stroke),
    );
    let default = (
        cap(design.default_figures.worst_condition),
        of(&design.default_figures, stroke),
    );
    let points: Vec<(f64, f64)> = front
        .points
        .iter()
        .map(|p| (cap(p.worst_condition), p.figure))
        .chain([designed, default])
        .collect();
    let finite = |v: f64| if v.is_finite() { v } else { 0.0 };
    let (mut x_lo, mut x_hi) = (design.spec.target_condition, design.spec.target_condition);
    let (mut y_lo, mut y_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in &points {
        x_lo = x_lo.min(x);
        x_hi = x_hi.max(x);
        y_lo = y_lo.min(finite(y));
        y_hi = y_hi.max(finite(y));
    }
    let (x_lo, x_hi) = (x_lo / 1.5, x_hi * 1.5);
    let pad = 0.08 * (y_hi - y_lo).max(1e-3);
    let (y_lo, y_hi) = (y_lo - pad, y_hi + pad);
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (760, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("Pareto front: worst cond(D⁻¹N) against the {label}"),
                ("sans-serif", 16),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d((x_lo..x_hi).log_scale(), y_lo..y_hi)
            .map_err(|e| fail(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc("worst cond(D⁻¹N) over the workspace (check grid), log scale")
            .y_desc(label)
            .x_label_formatter(&|x| Sig(*x).to_string())
            .y_label_formatter(&|y| Sig(*y).to_string())
            .draw()
            .map_err(|e| fail(e.to_string()))?;
        let target = design.spec.target_condition;
        chart
            .draw_series(DashedLineSeries::new(
                [(target, y_lo), (target, y_hi)],
                6,
                4,
                BLACK.mix(0.6).stroke_width(1),
            ))
            .map_err(|e| fail(e.to_string()))?
            .label(format!("target cond {}", Sig(target)))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.6)));
        let blue = RGBColor(0x1f, 0x77, 0xb4);
        let line: Vec<(f64, f64)> = front
            .front()
            .iter()
            .map(|p| (cap(p.worst_condition), p.figure))
            .collect();
        chart
            .draw_series(LineSeries::new(line.clone(), blue.stroke_width(2)))
            .map_err(|e| fail(e.to_string()))?
            .label("front (one weighted search each)")
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, blue.filled()));
        chart
            .draw_series(line.iter().map(|&p| Circle::new(p, 5, blue.filled())))
            .map_err(|e| fail(e.to_string()))?;
        let dominated: Vec<(f64, f64)> = front
            .points
            .iter()
            .filter(|p| p.feasible && !p.on_front)
            .map(|p| (cap(p.worst_condition), p.figure))
            .collect();
        if !dominated.is_empty() {
            chart
                .draw_series(
                    dominated
                        .iter()
                        .map(|&p| Circle::new(p, 5, blue.stroke_width(1))),
                )
                .map_err(|e| fail(e.to_string()))?
                .label("dominated")
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, blue.stroke_width(1)));
        }
        let red = RGBColor(0xd6, 0x27, 0x28);
        let infeasible: Vec<(f64, f64)> = front
            .points
            .iter()
            .filter(|p| !p.feasible)
            .map(|p| (cap(p.worst_condition), finite(p.figure)))
            .collect();
        if !infeasible.is_empty() {
            chart
                .draw_series(
                    infeasible
                        .iter()
                        .map(|&p| Cross::new(p, 5, red.stroke_width(2))),
                )
                .map_err(|e| fail(e.to_string()))?
                .label("infeasible on the check grid")
                .legend(move |(x, y)| Cross::new((x + 10, y), 4, red.stroke_width(2)));
        }
        let green = RGBColor(0x2c, 0xa0, 0x2c);
        chart
            .draw_series([TriangleMarker::new(designed, 8, green.filled())])
            .map_err(|e| fail(e.to_string()))?
            .label("the design (designed.toml)")
            .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 6, green.filled()));
        let grey = RGBColor(0x55, 0x55, 0x55);
        chart
            .draw_series([Rectangle::new(
                [
                    (default.0 / 1.08, default.1 - 0.01 * (y_hi - y_lo)),
                    (default.0 * 1.08, default.1 + 0.01 * (y_hi - y_lo)),
                ],
                grey.filled(),
            )])
            .map_err(|e| fail(e.to_string()))?
            .label("the default layout")
            .legend(move |(x, y)| Rectangle::new([(x + 5, y - 4), (x + 13, y + 4)], grey.filled()));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .border_style(BLACK)
            .background_style(WHITE.mix(0.85))
            .draw()
            .map_err(|e| fail(e.to_string()))?;
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    Ok(Some(text.into_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nswrist_design::{WorkspaceSpec, analyse};
    use nswrist_geometry::Geometry;

    #[test]
    fn levels_cover_the_scale_and_flag_what_is_off_it() {
        let log = (1.0, 1e4, true);
        assert_eq!(level(0.5, log), Some(0));
        assert_eq!(level(1e4, log), Some(LEVELS - 1));
        assert_eq!(level(1e5, log), None);
        assert_eq!(level(f64::NAN, log), None);
        assert_eq!(level(f64::INFINITY, log), None);
        assert_eq!(level(0.5, (0.0, 1.0, false)), Some(LEVELS / 2));
        assert_ne!(color(Some(0)), color(Some(LEVELS - 1)));
    }

    #[test]
    fn the_maps_and_the_page_are_deterministic_and_bounded() {
        let spec = WorkspaceSpec::new(
            1.0,
            Sampling::Grid {
                alpha: 9,
                beta: 7,
                gamma: 13,
            },
            [0.15, 0.6],
        )
        .unwrap();
        let map = analyse(&Geometry::default(), &spec);
        let report = map.report();
        let svgs = workspace_svgs(&map, &report).unwrap();
        assert_eq!(
            svgs.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>(),
            [
                "condition.svg",
                "fk-condition.svg",
                "stroke.svg",
                "speed.svg"
            ]
        );
        let text = String::from_utf8(svgs[0].1.clone()).unwrap();
        assert!(
            text.contains("γ = 120°") && text.contains("<rect"),
            "{}",
            &text[..200]
        );
        assert_eq!(svgs, workspace_svgs(&map, &report).unwrap());
        let page = workspace_html(&map, &report, "base_joints = []").unwrap();
        assert_eq!(
            page,
            workspace_html(&map, &report, "base_joints = []").unwrap()
        );
        assert!(page.contains("nswrist workspace: the default layout"));
        // A grid finer than a map draws: at most MAX_PANELS slices, blocks of poses.
        let fine = WorkspaceSpec::new(
            1.0,
            Sampling::Grid {
                alpha: 2 * MAX_CELLS as u64 + 1,
                beta: 3,
                gamma: 2 * MAX_PANELS as u64 + 1,
            },
            [0.15, 0.6],
        )
        .unwrap();
        let fine = analyse(&Geometry::default(), &fine);
        let svgs = workspace_svgs(&fine, &fine.report()).unwrap();
        let condition = String::from_utf8(svgs[0].1.clone()).unwrap();
        assert!(
            condition.contains("48 of 97 slices"),
            "{}",
            &condition[..400]
        );
        assert!(condition.contains("each cell the largest of 3 × 1 poses"));
        assert_eq!(condition.matches("γ = ").count(), MAX_PANELS);
        assert!(condition.contains("γ = -180°") && condition.contains("γ = 180°"));
        let stroke = String::from_utf8(svgs[2].1.clone()).unwrap();
        assert!(stroke.contains("each cell the least of 3 × 1 poses"));
        // At most one rectangle per cell of a panel, plus the colour bar.
        let cells = MAX_PANELS * MAX_CELLS * 3 + LEVELS + 1;
        assert!(condition.matches("<rect").count() <= cells + 1);
        // A random sample has no slices, so no maps.
        let random =
            WorkspaceSpec::new(1.0, Sampling::Random { count: 50, seed: 1 }, [0.15, 0.6]).unwrap();
        let m = analyse(&Geometry::default(), &random);
        assert!(workspace_svgs(&m, &m.report()).unwrap().is_empty());
    }
}

//! The SVG figures of the validation, drawn from the series the checks contribute
//! ([`nswrist_validate::plots`]): histograms, log-log bands and grids, one SVG per figure.
//! The CLI's `validate` and the Python package's `validate` write the same bytes.

use plotters::coord::combinators::{BindKeyPoints, IntoLogRange};
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::prelude::*;

use nswrist_geometry::Sig;
use nswrist_validate::check::{Band, CellValue, Figure, Plot};

/// The series colours, in order (the first four are the figures' of one or two series).
const COLORS: [RGBColor; 6] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x8c, 0x56, 0x4b),
];

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// A tick label: at most six significant digits, and never "-0".
fn tick(x: f64) -> String {
    if x.abs() < 1e-12 {
        "0".into()
    } else {
        Sig(x).to_string()
    }
}

/// The legend's mark for a series: a short line in its colour.
fn legend_mark(style: ShapeStyle) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style)
}

/// Draw the legend box at `position`: the same frame and translucent fill on every figure.
fn draw_legend<'a, 'b: 'a, X, Y>(
    chart: &mut ChartContext<'a, SVGBackend<'b>, Cartesian2d<X, Y>>,
    position: SeriesLabelPosition,
) -> Result<(), String>
where
    X: plotters::coord::ranged1d::Ranged,
    Y: plotters::coord::ranged1d::Ranged,
{
    chart
        .configure_series_labels()
        .position(position)
        .border_style(BLACK)
        .background_style(WHITE.mix(0.85))
        .draw()
        .map_err(err)
}

/// The chart of a figure being drawn.
type Chart<'a, 'b, X, Y> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<X, Y>>;

/// A tick label formatter.
type TickLabel<'f, T> = &'f dyn Fn(&T) -> String;

/// What every figure shares: a white canvas of `size` px, the title in `title_size`
/// px, 12 px margins, the axes described, x ticks by [`tick`].
struct Frame<'f> {
    figure: &'f Figure,
    size: (u32, u32),
    title_size: u32,
    /// The width left of the plot for the y ticks and the y description, px.
    y_label_area: u32,
    /// Where the legend goes, drawn after the series; `None` for no legend.
    legend: Option<SeriesLabelPosition>,
}

impl Frame<'_> {
    /// The SVG of the frame over `x` × `y` with `body` drawn in it; y ticks by `y_tick`,
    /// or by plotters' own formatter when `None`.
    fn draw<XS, YS>(
        self,
        x: XS,
        y: YS,
        y_tick: Option<TickLabel<'_, <YS::CoordDescType as Ranged>::ValueType>>,
        body: impl FnOnce(
            &mut Chart<'_, '_, XS::CoordDescType, YS::CoordDescType>,
        ) -> Result<(), String>,
    ) -> Result<String, String>
    where
        XS: AsRangedCoord,
        YS: AsRangedCoord,
        XS::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
        YS::CoordDescType: ValueFormatter<<YS::CoordDescType as Ranged>::ValueType>,
    {
        let x_tick = |x: &f64| tick(*x);
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, self.size).into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            let mut chart = ChartBuilder::on(&root)
                .caption(self.figure.title, ("sans-serif", self.title_size))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(self.y_label_area)
                .build_cartesian_2d(x, y)
                .map_err(err)?;
            let mut mesh = chart.configure_mesh();
            mesh.x_desc(self.figure.x_label)
                .y_desc(self.figure.y_label)
                .x_label_formatter(&x_tick);
            if let Some(y_tick) = y_tick {
                mesh.y_label_formatter(y_tick);
            }
            mesh.draw().map_err(err)?;
            body(&mut chart)?;
            if let Some(position) = self.legend {
                draw_legend(&mut chart, position)?;
            }
            root.present().map_err(err)?;
        }
        Ok(svg)
    }
}

/// Draw one figure from its series (all of one kind).
pub fn figure_svg(figure: &Figure, series: &[Plot]) -> Result<String, String> {
    match series.first() {
        Some(Plot::Histogram { .. }) => histograms(figure, series),
        Some(Plot::LogLog { .. }) => log_log(figure, series),
        Some(Plot::Grid { .. }) => grid(figure, series),
        None => Err(format!("{}: no series", figure.file)),
    }
}

/// Step outlines of histograms of one layout, counts as integers.
fn histograms(figure: &Figure, series: &[Plot]) -> Result<String, String> {
    let hists: Vec<(&str, &nswrist_validate::stats::Histogram)> = series
        .iter()
        .filter_map(|p| match p {
            Plot::Histogram {
                label, histogram, ..
            } if !histogram.bins.is_empty() => Some((*label, histogram)),
            _ => None,
        })
        .collect();
    let (lo, hi) = hists
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (_, h)| {
            (a.min(h.lo), b.max(h.hi))
        });
    let (lo, hi) = if lo < hi { (lo, hi) } else { (0.0, 1.0) };
    let top = hists
        .iter()
        .flat_map(|(_, h)| h.bins.iter().copied())
        .max()
        .unwrap_or(0)
        .max(1);
    // Head room for the legend above the highest bin.
    let y_max = top + top / 3 + 1;
    let frame = Frame {
        figure,
        size: (960, 420),
        title_size: 18,
        y_label_area: 56,
        legend: Some(SeriesLabelPosition::UpperRight),
    };
    frame.draw(lo..hi, 0u64..y_max, None, |chart| {
        for (i, (label, h)) in hists.iter().enumerate() {
            let width = (h.hi - h.lo) / h.bins.len() as f64;
            let mut pts = vec![(h.lo, 0u64)];
            for (j, &b) in h.bins.iter().enumerate() {
                let x0 = h.lo + j as f64 * width;
                pts.push((x0, b));
                pts.push((x0 + width, b));
            }
            pts.push((h.hi, 0));
            let color = COLORS[i % COLORS.len()];
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                .map_err(err)?
                .label(*label)
                .legend(legend_mark(color.stroke_width(2)));
        }
        Ok(())
    })
}

/// Log-log bands: the central values joined, min–max bars, and a dashed reference slope
/// through the smallest x. Ticks at the points' abscissae and at every decade.
fn log_log(figure: &Figure, series: &[Plot]) -> Result<String, String> {
    let bands: Vec<(&str, &[Band], f64)> = series
        .iter()
        .filter_map(|p| match p {
            Plot::LogLog {
                label,
                points,
                reference_order,
                ..
            } => Some((*label, points.as_slice(), *reference_order)),
            _ => None,
        })
        .collect();
    let all = || bands.iter().flat_map(|(_, b, _)| b.iter());
    let positive = |x: f64| x.is_finite() && x > 0.0;
    let mut xs: Vec<f64> = all().map(|b| b.x).filter(|&x| positive(x)).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let (y_lo, y_hi) = all()
        .flat_map(|b| [b.min, b.max])
        .filter(|&y| positive(y))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), y| {
            (a.min(y), c.max(y))
        });
    let (y_lo, y_hi) = if y_lo <= y_hi {
        (y_lo, y_hi)
    } else {
        (1e-12, 1e-3)
    };
    let (x_lo, x_hi) = match (xs.first(), xs.last()) {
        (Some(&a), Some(&b)) => (a / 1.25, b * 1.25),
        _ => (1e-3, 1e-1),
    };
    // Whole decades around the data, and head room above it for the legend (upper left,
    // one 20 px row an entry in a plot area of about 420 px), so that it covers no data.
    let (d_lo, d_data) = (y_lo.log10().floor() as i32, y_hi.log10().ceil() as i32);
    let many = bands.len() > 2;
    let entries = if many { bands.len() } else { 2 * bands.len() };
    let legend_share = (20.0 * entries as f64 + 22.0) / 420.0;
    let span = f64::from((d_data - d_lo).max(1));
    let head_room = (span * legend_share / (1.0 - legend_share)).ceil() as i32;
    let d_hi = d_data + head_room;
    let decades: Vec<f64> = (d_lo..=d_hi).map(|d| 10f64.powi(d)).collect();
    let frame = Frame {
        figure,
        size: (800, 520),
        title_size: 18,
        y_label_area: 70,
        legend: Some(SeriesLabelPosition::UpperLeft),
    };
    let x = (x_lo..x_hi).log_scale().with_key_points(xs);
    let y = (10f64.powi(d_lo)..10f64.powi(d_hi))
        .log_scale()
        .with_key_points(decades);
    let decade = |y: &f64| format!("1e{}", y.log10().round() as i32);
    // Series drawn later would hide equal ones drawn before: each series' markers are
    // rings a size smaller than the one before (coinciding points show as concentric
    // rings) and its line thinner, and a series equal to an earlier one says so.
    let mids = |points: &[Band]| -> Vec<(f64, f64)> {
        points
            .iter()
            .filter(|b| positive(b.x) && positive(b.mid))
            .map(|b| (b.x, b.mid))
            .collect()
    };
    let same_as: Vec<Option<&str>> = bands
        .iter()
        .enumerate()
        .map(|(i, (_, points, _))| {
            let mine = mids(points);
            bands[..i]
                .iter()
                .find(|(_, other, _)| coincide(&mine, &mids(other)))
                .map(|(label, _, _)| *label)
        })
        .collect();
    let n = bands.len() as i32;
    frame.draw(x, y, Some(&decade), |chart| {
        let grey = RGBColor(120, 120, 120);
        for (i, (label, points, order)) in bands.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            let ok: Vec<&Band> = points
                .iter()
                .filter(|b| positive(b.x) && positive(b.mid))
                .collect();
            let ring = 3 + 2 * (n - 1 - i as i32);
            let width = (1 + (n - 1 - i as i32)).clamp(1, 3) as u32;
            for b in &ok {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(b.x, b.min.max(f64::MIN_POSITIVE)), (b.x, b.max)],
                        color.mix(0.5).stroke_width(1),
                    )))
                    .map_err(err)?;
            }
            let mid: Vec<(f64, f64)> = ok.iter().map(|b| (b.x, b.mid)).collect();
            // With many series the slope goes into the series' own legend entry.
            let slope = tick(*order);
            let mut text = if many {
                format!("{label} (geometric mean, min-max; slope T^{slope})")
            } else {
                format!("{label} (geometric mean, min-max)")
            };
            if let Some(other) = same_as[i] {
                text.push_str(&format!(", equal to {other}"));
            }
            chart
                .draw_series(LineSeries::new(mid.clone(), color.stroke_width(width)))
                .map_err(err)?
                .label(text)
                .legend(legend_mark(color.stroke_width(2)));
            chart
                .draw_series(
                    mid.iter()
                        .map(|&p| Circle::new(p, ring, color.stroke_width(2))),
                )
                .map_err(err)?;
            // The reference slope through the point of smallest x, over the data's x.
            if let Some(&(x0, y0)) = mid.iter().min_by(|a, b| a.0.total_cmp(&b.0)) {
                let x1 = mid.iter().map(|p| p.0).fold(x0, f64::max);
                let line: Vec<(f64, f64)> = [x0, x1]
                    .iter()
                    .map(|&x| (x, y0 * (x / x0).powf(*order)))
                    .collect();
                let dashed = chart
                    .draw_series(DashedLineSeries::new(line, 5, 5, grey.stroke_width(1)))
                    .map_err(err)?;
                if !many {
                    dashed
                        .label(format!("slope T^{slope}"))
                        .legend(legend_mark(grey.into()));
                }
            }
        }
        Ok(())
    })
}

/// Whether two series' central values are the same points (to 1e-9 relative).
fn coincide(a: &[(f64, f64)], b: &[(f64, f64)]) -> bool {
    !a.is_empty()
        && a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(p, q)| p.0 == q.0 && (p.1 - q.1).abs() <= 1e-9 * p.1.abs().max(q.1.abs()))
}

/// A viridis-like colour for a value: dark blue at 0, green at 6, yellow at 12 and beyond.
fn value_color(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let x = (t / 12.0).clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A grid of cells: grey where infeasible, red where failed, else a viridis-like scale.
fn grid(figure: &Figure, series: &[Plot]) -> Result<String, String> {
    let mut cells = Vec::new();
    let (mut dx, mut dy) = (1e-9f64, 1e-9f64);
    for p in series {
        if let Plot::Grid {
            dx: w,
            dy: h,
            cells: c,
            ..
        } = p
        {
            (dx, dy) = (dx.max(*w), dy.max(*h));
            cells.extend(c.iter().copied());
        }
    }
    let (xmax, ymax) = cells.iter().fold((1e-9f64, 1e-9f64), |(a, g), c| {
        (a.max(c.0.abs()), g.max(c.1.abs()))
    });
    let frame = Frame {
        figure,
        size: (900, 680),
        title_size: 12,
        y_label_area: 56,
        legend: None,
    };
    let x = (-xmax - dx / 2.0)..(xmax + dx / 2.0);
    let y = (-ymax - dy / 2.0)..(ymax + dy / 2.0);
    let y_tick = |y: &f64| tick(*y);
    frame.draw(x, y, Some(&y_tick), |chart| {
        chart
            .draw_series(cells.iter().map(|&(x, y, v)| {
                let color = match v {
                    CellValue::Infeasible => RGBColor(225, 225, 225),
                    CellValue::Failed => RGBColor(220, 30, 30),
                    CellValue::Value(t) => value_color(t),
                };
                Rectangle::new(
                    [(x - dx / 2.0, y - dy / 2.0), (x + dx / 2.0, y + dy / 2.0)],
                    color.filled(),
                )
            }))
            .map_err(err)?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_never_read_minus_zero() {
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(-1e-17), "0");
        assert_eq!(tick(0.30000000000000004), "0.3");
        assert_eq!(tick(-0.5), "-0.5");
    }

    const FIGURE: Figure = Figure {
        file: "t.svg",
        title: "t",
        x_label: "x",
        y_label: "y",
    };

    fn series(label: &'static str, scale: f64, reference_order: f64) -> Plot {
        Plot::LogLog {
            figure: FIGURE,
            label,
            points: [0.01, 0.02, 0.04]
                .iter()
                .map(|&x| Band {
                    x,
                    mid: scale * x,
                    min: 0.5 * scale * x,
                    max: 2.0 * scale * x,
                })
                .collect(),
            reference_order,
        }
    }

    #[test]
    fn log_log_names_coinciding_series_and_never_prints_minus_zero() {
        let plots = [
            series("first", 1.0, -0.0),
            series("second", 3.0, 1.0),
            series("third", 1.0, 1.0),
        ];
        let svg = figure_svg(&FIGURE, &plots).unwrap();
        assert!(svg.contains("third (geometric mean, min-max; slope T^1), equal to first"));
        assert!(!svg.contains("second (geometric mean, min-max; slope T^1), equal to"));
        assert!(svg.contains("slope T^0)"), "{svg}");
        assert!(!svg.contains("T^-0"));
        // Concentric rings: the first series' markers are the largest.
        assert!(svg.contains(r#"r="7""#) && svg.contains(r#"r="3""#));
    }

    #[test]
    fn coincide_needs_the_same_points() {
        let a = [(1.0, 2.0), (2.0, 4.0)];
        assert!(coincide(&a, &a));
        assert!(coincide(&a, &[(1.0, 2.0 + 1e-12), (2.0, 4.0)]));
        assert!(!coincide(&a, &[(1.0, 2.0), (2.0, 4.1)]));
        assert!(!coincide(&a, &a[..1]));
        assert!(!coincide(&[], &[]));
    }
}

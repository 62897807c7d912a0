//! The figures of `nswrist validate`: convergence-time histograms, the (α, γ) start map
//! of the paper's law, and the FK drift against the sample period.

use plotters::prelude::*;

use nswrist_validate::Partial;
use nswrist_validate::checks::DRIFT_PERIODS;

const COLORS: [RGBColor; 4] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0x94, 0x67, 0xbd),
];

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Histogram of the time to the 0.01 rad band, one curve per controller.
pub fn convergence_histogram_svg(p: &Partial) -> Result<String, String> {
    let series = [
        ("hierarchical SMC (smc-theorem)", &p.smc.time_histogram),
        ("multi-pass SMC", &p.multi_pass.time_histogram),
        ("discontinuous", &p.discontinuous.time_histogram),
        ("robot loop", &p.robot.time_histogram),
    ];
    let top = series
        .iter()
        .flat_map(|(_, h)| h.bins.iter().map(|&b| b as f64))
        .fold(1.0, f64::max);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (960, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption("Time to converge (0.01 rad band)", ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..20.0, 0.0..top * 1.1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("time to converge [s]")
            .y_desc("trials")
            .draw()
            .map_err(err)?;
        for (i, (label, h)) in series.iter().enumerate() {
            let width = (h.hi - h.lo) / h.bins.len() as f64;
            // A step outline of the histogram.
            let mut pts = vec![(h.lo, 0.0)];
            for (j, &b) in h.bins.iter().enumerate() {
                let x0 = h.lo + j as f64 * width;
                pts.push((x0, b as f64));
                pts.push((x0 + width, b as f64));
            }
            pts.push((h.hi, 0.0));
            let color = COLORS[i];
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                .map_err(err)?
                .label(*label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .border_style(BLACK)
            .background_style(WHITE.mix(0.85))
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// A viridis-like colour for a convergence time: dark blue at 0 s, green at 6 s, yellow
/// at 12 s and beyond.
fn time_color(t: f64) -> RGBColor {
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

/// The (α, γ) start plane at β = 0: grey where eq. 24 admits no z2* of the paper's
/// magnitude, red where a feasible run failed, and a viridis-like scale of convergence time.
pub fn start_map_svg(p: &Partial) -> Result<String, String> {
    let cells: Vec<_> = p.smc_map.cells.iter().flatten().collect();
    let side = p.smc_map.side.max(2);
    let (amax, gmax) = cells.iter().fold((1e-9f64, 1e-9f64), |(a, g), c| {
        (a.max(c.alpha.abs()), g.max(c.gamma.abs()))
    });
    let (da, dg) = (
        2.0 * amax / (side - 1) as f64,
        2.0 * gmax / (side - 1) as f64,
    );
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 680)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "Paper's law (|z2*| = 0.2), beta(0) = 0, d = 0.2 sin t. Grey: eq. 24 infeasible; red: failed; colour: time to converge (purple 0 s, green 6 s, yellow >= 12 s)",
                ("sans-serif", 12),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(
                (-amax - da / 2.0)..(amax + da / 2.0),
                (-gmax - dg / 2.0)..(gmax + dg / 2.0),
            )
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("alpha(0) [rad]")
            .y_desc("gamma(0) [rad]")
            .draw()
            .map_err(err)?;
        chart
            .draw_series(cells.iter().map(|c| {
                let color = match (c.feasible, c.converged, c.time) {
                    (false, _, _) => RGBColor(225, 225, 225),
                    (true, false, _) => RGBColor(220, 30, 30),
                    (true, true, t) => time_color(t.unwrap_or(20.0)),
                };
                Rectangle::new(
                    [
                        (c.alpha - da / 2.0, c.gamma - dg / 2.0),
                        (c.alpha + da / 2.0, c.gamma + dg / 2.0),
                    ],
                    color.filled(),
                )
            }))
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// FK drift against the sample period on log axes, geometric means over the trials with
/// their min–max range, and reference slopes T² and T³.
pub fn fk_drift_svg(p: &Partial) -> Result<String, String> {
    let f = &p.fk_drift;
    let series = [
        ("screw", &f.log_error_screw),
        ("magnus", &f.log_error_magnus),
    ];
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for (_, logs) in &series {
        for s in logs.iter() {
            if s.count > 0 {
                lo = lo.min(s.min.exp());
                hi = hi.max(s.max.exp());
            }
        }
    }
    if !lo.is_finite() {
        (lo, hi) = (1e-12, 1e-3);
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "FK drift after 4 s against the sample period",
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((0.004..0.025).log_scale(), (lo / 3.0..hi * 3.0).log_scale())
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("sample period T [s]")
            .y_desc("final orientation error [rad]")
            .y_label_formatter(&|y| format!("{y:.0e}"))
            .draw()
            .map_err(err)?;
        for (i, (label, logs)) in series.iter().enumerate() {
            let color = COLORS[i];
            let mean: Vec<(f64, f64)> = DRIFT_PERIODS
                .iter()
                .zip(logs.iter())
                .filter(|(_, s)| s.count > 0)
                .map(|(t, s)| (*t, s.mean().exp()))
                .collect();
            for (t, s) in DRIFT_PERIODS
                .iter()
                .zip(logs.iter())
                .filter(|(_, s)| s.count > 0)
            {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(*t, s.min.exp()), (*t, s.max.exp())],
                        color.mix(0.5).stroke_width(1),
                    )))
                    .map_err(err)?;
            }
            chart
                .draw_series(LineSeries::new(mean.clone(), color.stroke_width(2)))
                .map_err(err)?
                .label(format!("{label} (geometric mean, min-max)"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            chart
                .draw_series(
                    mean.iter()
                        .map(|&(t, e)| Circle::new((t, e), 4, color.filled())),
                )
                .map_err(err)?;
            // A reference slope through the finest point: T² for screw, T³ for magnus.
            if let Some(&(t0, e0)) = mean.last() {
                let order = if i == 0 { 2.0 } else { 3.0 };
                let line: Vec<(f64, f64)> = [t0, 0.02]
                    .iter()
                    .map(|&t| (t, e0 * (t / t0).powf(order)))
                    .collect();
                chart
                    .draw_series(DashedLineSeries::new(
                        line,
                        5,
                        5,
                        RGBColor(120, 120, 120).stroke_width(1),
                    ))
                    .map_err(err)?
                    .label(format!("slope T^{order}"))
                    .legend(|(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(120, 120, 120))
                    });
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .border_style(BLACK)
            .background_style(WHITE.mix(0.85))
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

//! The outputs of nswrist runs: figures, self-contained interactive HTML pages, and the
//! files they go in. The CLI and the Python package write the same bytes through it.
//!
//! - [`RunOutput`] (`nswrist simulate --out`, Python's `simulate(out=…)` and
//!   `Run.write`): a run's whole output set from its streamed rows — `trace.csv`,
//!   `summary.json`, `scenario.toml`, the figures of [`plot`] (`states.svg`,
//!   `inputs.svg`, `robot.svg`) drawn from the bounded bins of [`figures`], and
//!   `report.html`; [`run_summary_lines`], the text summary `nswrist simulate` prints;
//! - [`PlanOutput`] (`nswrist plan`): a plan's table, figure, page and summary;
//! - [`SimReport`] (that `report.html`, and [`plan_html`] for `nswrist plan`): the wrist
//!   in 3D (base and platform joints, the sphere with its roller and the roller's contact
//!   line, limbs as cylinders coloured by the share of the stroke they use, the
//!   platform's body axes and, on the robot plant, the estimated pose as a ghost),
//!   animated with play, speed and a time slider, and linked time plots whose cursor
//!   follows the animation and which seek it when clicked;
//! - [`validate_html`] and [`validation_files`] (`nswrist validate`): every section with
//!   its verdict, thresholds and figures, the charts with hover read-outs, and the static
//!   SVG figures of [`validate_svg`]; [`validation_summary_lines`], the verdict as text;
//! - [`workspace_svgs`] and [`workspace_html`] (`nswrist workspace`): the maps of a
//!   workspace analysis, a heat map per γ slice, and the 3D view through the worst pose;
//!   [`pareto_svg`] (`nswrist design --pareto`): the front of a design;
//!   [`workspace_summary_lines`] and [`design_markdown`]: their text reports;
//!   [`workspace_files`] and [`design_files`]: every file of both, as the CLI and Python
//!   write them;
//! - [`output`]: files written under temporary names and renamed into place together,
//!   never through a symlink or onto a device, and removed with the folders made for
//!   them when a run is refused, fails or is interrupted.
//!
//! The pages share one stylesheet and one script, both kept as source files under
//! `assets/` and inlined with `include_str!`.
//!
//! Invariants:
//! - a page makes no network request: data, script and style are inline, there is no
//!   font or image to fetch, and it opens from disk with no server;
//! - a figure's and a page's size are bounded whatever the run's length: the figures
//!   keep at most [`figures::MAX_BINS`] bins a series (min, max, first, last, sum), the
//!   animation at most [`MAX_FRAMES`] frames ([`FrameBuffer`] halves itself as a run
//!   streams in), a page's plot series one (min, max, mean) column per pixel;
//! - the 3D scene comes from the run's own [`Geometry`]: limb i joins the base joint A_i to
//!   R·B_i, R = Rz(γ) Ry(β) Rx(α) (eq. 1 of "Motion Control of an Underactuated Parallel
//!   Robot with First Order Nonholonomic Constraint"). The page embeds a few R·B_i computed
//!   here ([`SimReport::checkpoints`]) so that a browser test can compare the script's
//!   projection input with Rust's numbers;
//! - the same input gives the same bytes;
//! - a run's files are all in place, or none is ([`output::OutputSet`]).
//!
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use nswrist_sim::{Record, Scenario, Simulation};
//! let sim = Simulation::new(&Scenario::builtin("robot-smc")?, Record::Summary)?;
//! let (summary, files) = nswrist_report::write_run("out/robot-smc".as_ref(), sim, None)?;
//! println!("{} wrote {}", summary.scenario, files.join(", "));
//! # Ok(()) }
//! ```
#![deny(missing_docs)]

mod design_files;
pub mod figures;
mod frames;
pub mod output;
mod page;
mod plan;
pub mod plot;
mod run;
mod text;
mod validate;
pub mod validate_svg;
mod workspace;

pub use design_files::{
    WORKSPACE_MAP_FILE, design_file_names, design_files, workspace_files, write_map_csv,
};
pub use figures::{FigureData, FigureSetup};
pub use frames::{Frame, FrameBuffer, MAX_FRAMES};
pub use output::{OutputError, OutputSet};
pub use page::{Checkpoint, Level, PlotPanel, PlotSeries, SimReport, Stage, Table};
pub use plan::{PLAN_FILES, PlanOutput, PlanSummary, plan_html};
pub use run::{ROBOT_FILE, RUN_FILES, RunOutput, run_files, trace_stride, write_run};
pub use text::{
    design_markdown, run_summary_lines, validation_summary_lines, workspace_summary_lines,
};
pub use validate::{NamedFiles, validate_html, validation_files};
pub use workspace::{pareto_svg, workspace_html, workspace_svgs};

use nswrist_geometry::Geometry;

/// What can go wrong while a report is put together.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The embedded data could not be serialised.
    #[error("cannot serialise the report data: {0}")]
    Json(#[from] serde_json::Error),
    /// A plot series has columns of different lengths.
    #[error("plot `{plot}`, series `{series}`: t, min, max and mean have different lengths")]
    SeriesLength {
        /// The plot's title.
        plot: String,
        /// The series' name.
        series: String,
    },
    /// A validation figure could not be drawn.
    #[error("cannot draw {file}: {reason}")]
    Figure {
        /// The figure's file name.
        file: String,
        /// What the plotting backend said.
        reason: String,
    },
    /// A table could not be formatted.
    #[error("cannot format {file}: {reason}")]
    Table {
        /// The table's file name.
        file: String,
        /// What the writer said.
        reason: String,
    },
    /// The animation has no frame.
    #[error("the run has no frame to animate")]
    NoFrames,
    /// A trace rate that is not a positive, finite number of rows per second.
    #[error("trace rate {}: rows per second must be positive and finite", nswrist_geometry::Sig(*.0))]
    TraceRate(f64),
    /// An output file could not be written, or was refused.
    #[error("{0}")]
    Output(#[from] OutputError),
    /// The scenario could not be written as TOML.
    #[error("{0}")]
    Scenario(#[from] nswrist_sim::SimError),
}

impl ReportError {
    /// Whether the file system failed (a run that could not complete) rather than the
    /// input being at fault.
    pub fn is_io(&self) -> bool {
        matches!(self, Self::Output(OutputError::Io { .. }))
    }
}

/// The stylesheet of every page.
const CSS: &str = include_str!("../assets/report.css");
/// The 3D view: camera, projection and the wrist scene.
const VIEW3D_JS: &str = include_str!("../assets/view3d.js");
/// Time plots and validation charts on a canvas.
const CHARTS_JS: &str = include_str!("../assets/charts.js");
/// The page logic: tables, controls, the links between view and plots.
const APP_JS: &str = include_str!("../assets/app.js");

/// The sphere's drawn radius as a share of the nearest platform joint's distance from O
/// (the geometry has no sphere radius: the kinematics only need its centre).
const SPHERE_SHARE: f64 = 0.3;

/// The scene's fixed parts, from a geometry: what the script needs to draw the wrist.
fn scene_json(geometry: &Geometry, stroke: Option<[f64; 2]>) -> serde_json::Value {
    let v = |p: nalgebra::Vector3<f64>| serde_json::json!([p.x, p.y, p.z]);
    let radius = SPHERE_SHARE
        * geometry
            .platform_joints()
            .iter()
            .map(|p| p.norm())
            .fold(f64::INFINITY, f64::min);
    serde_json::json!({
        "base": [v(geometry.base_joint(0)), v(geometry.base_joint(1))],
        "platform": [v(geometry.platform_joint(0)), v(geometry.platform_joint(1))],
        "sphere_radius": radius,
        // The roller touches the sphere at −r·y_b with its axis along x_b: the contact
        // point moves at ω × c = r(ω_z, 0, −ω_x), and the roller forbids slip along its
        // axis, so ω_z = 0 (the sphere rolls about x_b and spins about y_b).
        "roller": [0.0, -radius, 0.0],
        "stroke": stroke,
    })
}

/// The whole page: the data as JSON in an inert script element (`</` escaped so that no
/// string can close it), then the style and the scripts.
fn html_page(title: &str, data: &serde_json::Value) -> Result<String, ReportError> {
    let json = serde_json::to_string(data)?.replace("</", "<\\/");
    let mut out = String::with_capacity(json.len() + 64 * 1024);
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    out.push_str(
        "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; \
         script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:\">\n",
    );
    out.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    out.push_str("<title>");
    out.push_str(&escape(title));
    out.push_str("</title>\n<style>\n");
    out.push_str(CSS);
    out.push_str("</style>\n</head>\n<body>\n<noscript>This report needs JavaScript.</noscript>\n");
    out.push_str("<script type=\"application/json\" id=\"report-data\">");
    out.push_str(&json);
    out.push_str("</script>\n<script>\n");
    out.push_str(VIEW3D_JS);
    out.push_str(CHARTS_JS);
    out.push_str(APP_JS);
    out.push_str("</script>\n</body>\n</html>\n");
    Ok(out)
}

/// `text` safe inside an HTML element.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A number for the page: seven significant digits (more than a pixel needs, and a third
/// of the bytes of a round-trip print); non-finite values become JSON null.
fn short(x: f64) -> serde_json::Value {
    if !x.is_finite() {
        return serde_json::Value::Null;
    }
    let rounded: f64 = format!("{x:.6e}").parse().unwrap_or(x);
    serde_json::json!(rounded)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_keeps_seven_digits_and_nulls_non_finite() {
        assert_eq!(short(0.123_456_789), serde_json::json!(0.1234568));
        assert_eq!(short(-1234.5678e-9), serde_json::json!(-1.234568e-6));
        assert_eq!(short(f64::NAN), serde_json::Value::Null);
        assert_eq!(short(f64::INFINITY), serde_json::Value::Null);
    }

    #[test]
    fn a_string_cannot_close_the_data_element() {
        let page = html_page(
            "a <b>",
            &serde_json::json!({ "text": "</script><script>alert(1)</script>" }),
        )
        .expect("page");
        let start = page.find("id=\"report-data\">").expect("data element");
        let end = start + page[start..].find("</script>").expect("its end");
        let inside = &page[start..end];
        assert!(inside.contains("<\\/script>"), "{inside}");
        assert!(page.contains("<title>a &lt;b&gt;</title>"));
    }

    #[test]
    fn the_page_fetches_nothing() {
        let page = html_page("t", &serde_json::json!({})).expect("page");
        for needle in [
            "http://", "https://", "src=\"", "href=\"", "@import", "url(",
        ] {
            assert!(!page.contains(needle), "the page contains {needle}");
        }
    }

    #[test]
    fn the_roller_touches_the_sphere() {
        let g = Geometry::default();
        let s = scene_json(&g, None);
        let r = s["sphere_radius"].as_f64().expect("radius");
        let c: Vec<f64> = s["roller"]
            .as_array()
            .expect("roller")
            .iter()
            .map(|x| x.as_f64().expect("number"))
            .collect();
        let dist = c.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((dist - r).abs() < 1e-15);
        // Inside the platform: the nearest joint is farther from O than the sphere's surface.
        assert!(r < g.platform_joint(0).norm());
    }
}

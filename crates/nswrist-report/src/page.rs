//! The page of one run (`simulate`) or one plan (`plan`): the 3D view, its controls, the
//! linked plots and the tables.

use nswrist_geometry::{Euler, Geometry};
use serde_json::{Value, json};

use crate::{Frame, ReportError, html_page, scene_json, short};

/// One series of a time plot: per pixel column its time and the (min, max, mean) of the
/// samples it holds, as made from the CLI's binned figure data.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlotSeries {
    /// The legend entry.
    pub name: String,
    /// A CSS colour.
    pub color: String,
    /// Draw as a min/max band with its mean (a fast-switching input) rather than a line.
    pub band: bool,
    /// Column times, s, increasing.
    pub t: Vec<f64>,
    /// Smallest value of each column.
    pub min: Vec<f64>,
    /// Largest value of each column.
    pub max: Vec<f64>,
    /// Mean of each column.
    pub mean: Vec<f64>,
}

/// A horizontal reference line of a plot (a goal, a stroke end, a band).
#[derive(Clone, Debug, PartialEq)]
pub struct Level {
    /// Its value.
    pub y: f64,
    /// Its label.
    pub label: String,
}

impl Level {
    /// The two ends of a limb stroke `[min, max]` (m), or none without a stroke.
    pub fn stroke(stroke: Option<[f64; 2]>) -> Vec<Self> {
        stroke.map_or(Vec::new(), |[lo, hi]| {
            vec![
                Self {
                    y: lo,
                    label: "stroke min".into(),
                },
                Self {
                    y: hi,
                    label: "stroke max".into(),
                },
            ]
        })
    }
}

/// One time plot.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlotPanel {
    /// The title.
    pub title: String,
    /// The y axis label with its unit.
    pub y_label: String,
    /// Its series.
    pub series: Vec<PlotSeries>,
    /// Reference lines.
    pub levels: Vec<Level>,
}

/// The start of a controller stage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stage {
    /// The stage number.
    pub stage: u8,
    /// When it started, s.
    pub t: f64,
}

/// A two-column table of names and values.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// The caption.
    pub title: String,
    /// (name, value) rows.
    pub rows: Vec<(String, String)>,
}

/// Everything the page of one run shows.
#[derive(Clone, Debug)]
pub struct SimReport {
    /// `simulate` or `plan`: the page's heading says which.
    pub kind: &'static str,
    /// The page title (the scenario's name).
    pub title: String,
    /// The layout the wrist is drawn with.
    pub geometry: Geometry,
    /// The actuator stroke [min, max], m, that colours the limbs.
    pub stroke: Option<[f64; 2]>,
    /// The animation, from a [`crate::FrameBuffer`] or a plan's samples.
    pub frames: Vec<Frame>,
    /// Stage starts, in time order.
    pub stages: Vec<Stage>,
    /// The linked plots.
    pub plots: Vec<PlotPanel>,
    /// Summary tables.
    pub tables: Vec<Table>,
    /// The resolved scenario (or plan request) as TOML, shown ready to copy.
    pub scenario_toml: String,
}

impl Table {
    /// A table of a JSON value's leaves, named by their path (`metrics.max_abs_alpha`,
    /// `final_state.euler[0]`); short arrays of numbers stay on one row.
    pub fn from_json(title: &str, value: &Value) -> Self {
        let mut rows = Vec::new();
        flatten("", value, &mut rows);
        Self {
            title: title.into(),
            rows,
        }
    }
}

fn flatten(prefix: &str, v: &Value, rows: &mut Vec<(String, String)>) {
    let join = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match v {
        Value::Object(map) => map.iter().for_each(|(k, x)| flatten(&join(k), x, rows)),
        Value::Array(items)
            if items.len() <= 8 && items.iter().all(|x| !x.is_object() && !x.is_array()) =>
        {
            let parts: Vec<String> = items.iter().map(leaf).collect();
            rows.push((prefix.to_string(), parts.join(", ")));
        }
        Value::Array(items) => items
            .iter()
            .enumerate()
            .for_each(|(i, x)| flatten(&format!("{prefix}[{i}]"), x, rows)),
        _ => rows.push((prefix.to_string(), leaf(v))),
    }
}

fn leaf(v: &Value) -> String {
    match v {
        Value::Null => "–".into(),
        Value::String(s) => s.clone(),
        Value::Number(n) => match n.as_f64() {
            Some(x) if n.is_f64() => nswrist_geometry::Sig(x).to_string(),
            _ => n.to_string(),
        },
        other => other.to_string(),
    }
}

/// Platform joints R·B_i at a few frames, in base coordinates: the numbers the page's
/// own rotation must reproduce.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint {
    /// The frame's index.
    pub frame: usize,
    /// R·B_1 and R·B_2, m.
    pub joints: [[f64; 3]; 2],
}

impl SimReport {
    /// R·B_i (eq. 1) at the first, middle and last frames and at two in between, computed
    /// with [`Euler::rotation`].
    pub fn checkpoints(&self) -> Vec<Checkpoint> {
        let n = self.frames.len();
        if n == 0 {
            return Vec::new();
        }
        let mut picks: Vec<usize> = [0, n / 4, n / 2, 3 * n / 4, n - 1].into();
        picks.dedup();
        picks
            .into_iter()
            .map(|i| {
                let [alpha, beta, gamma] = self.frames[i].euler;
                let r = Euler { alpha, beta, gamma }.rotation();
                let joint = |k: usize| {
                    let p = r * self.geometry.platform_joint(k);
                    [p.x, p.y, p.z]
                };
                Checkpoint {
                    frame: i,
                    joints: [joint(0), joint(1)],
                }
            })
            .collect()
    }

    /// The self-contained page.
    ///
    /// # Errors
    /// [`ReportError::NoFrames`] without a frame, [`ReportError::SeriesLength`] when a
    /// series' columns disagree in length.
    pub fn to_html(&self) -> Result<String, ReportError> {
        let (first, last) = match (self.frames.first(), self.frames.last()) {
            (Some(a), Some(b)) => (a, b),
            _ => return Err(ReportError::NoFrames),
        };
        let col = |f: &dyn Fn(&Frame) -> f64| -> Value {
            Value::Array(self.frames.iter().map(|x| short(f(x))).collect())
        };
        let robot = self.frames.iter().any(|f| f.estimate.is_some());
        let measured = self.frames.iter().any(|f| f.lengths.is_some());
        let nan3 = [f64::NAN; 3];
        let frames = json!({
            "t": col(&|f| f.t),
            "alpha": col(&|f| f.euler[0]),
            "beta": col(&|f| f.euler[1]),
            "gamma": col(&|f| f.euler[2]),
            "stage": Value::Array(self.frames.iter().map(|f| json!(f.stage)).collect()),
            "estimate": if robot {
                json!({
                    "alpha": col(&|f| f.estimate.unwrap_or(nan3)[0]),
                    "beta": col(&|f| f.estimate.unwrap_or(nan3)[1]),
                    "gamma": col(&|f| f.estimate.unwrap_or(nan3)[2]),
                })
            } else {
                Value::Null
            },
            "lengths": if measured {
                json!([
                    col(&|f| f.lengths.map_or(f64::NAN, |d| d[0])),
                    col(&|f| f.lengths.map_or(f64::NAN, |d| d[1])),
                ])
            } else {
                Value::Null
            },
        });
        // The checkpoints keep every digit: the test compares them to 1e-9, and the
        // angles they were computed from are the exact ones, not the page's short copies.
        let checks: Vec<Value> = self
            .checkpoints()
            .into_iter()
            .map(|c| json!({ "frame": c.frame, "euler": self.frames[c.frame].euler, "joints": c.joints }))
            .collect();
        let mut plots = Vec::with_capacity(self.plots.len());
        for p in &self.plots {
            let mut series = Vec::with_capacity(p.series.len());
            for s in &p.series {
                let n = s.t.len();
                if s.min.len() != n || s.max.len() != n || s.mean.len() != n {
                    return Err(ReportError::SeriesLength {
                        plot: p.title.clone(),
                        series: s.name.clone(),
                    });
                }
                let arr = |v: &[f64]| Value::Array(v.iter().map(|&x| short(x)).collect());
                series.push(json!({
                    "name": s.name, "color": s.color, "band": s.band,
                    "t": arr(&s.t), "min": arr(&s.min), "max": arr(&s.max), "mean": arr(&s.mean),
                }));
            }
            plots.push(json!({
                "title": p.title,
                "y_label": p.y_label,
                "series": series,
                "levels": p.levels.iter().map(|l| json!({ "y": short(l.y), "label": l.label })).collect::<Vec<_>>(),
            }));
        }
        let data = json!({
            "kind": self.kind,
            "title": self.title,
            "scene": scene_json(&self.geometry, self.stroke),
            "t0": first.t,
            "t_end": last.t,
            "frames": frames,
            "checkpoints": checks,
            "stages": self.stages.iter().map(|s| json!({ "stage": s.stage, "t": s.t })).collect::<Vec<_>>(),
            "plots": plots,
            "tables": self.tables.iter().map(|t| json!({ "title": t.title, "rows": t.rows })).collect::<Vec<_>>(),
            "scenario_toml": self.scenario_toml,
        });
        let title = format!("nswrist {}: {}", self.kind, self.title);
        html_page(&title, &data)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(frames: Vec<Frame>) -> SimReport {
        SimReport {
            kind: "simulate",
            title: "test".into(),
            geometry: Geometry::default(),
            stroke: Some([0.2, 0.5]),
            frames,
            stages: vec![],
            plots: vec![],
            tables: vec![],
            scenario_toml: String::new(),
        }
    }

    #[test]
    fn checkpoints_reproduce_the_limb_lengths() {
        // |R·B_i − A_i| written out by hand for R = Rz(γ) Ry(β) Rx(α), against the nalgebra
        // rotation the checkpoints use.
        let frames: Vec<Frame> = (0..9)
            .map(|k| {
                let s = k as f64 * 0.1;
                Frame {
                    t: s,
                    euler: [1.0 - s, 0.5 * s, -0.3 + s],
                    ..Frame::default()
                }
            })
            .collect();
        let r = report(frames.clone());
        let g = Geometry::default();
        for c in r.checkpoints() {
            let [a, b, y] = frames[c.frame].euler;
            let (ca, sa, cb, sb, cy, sy) = (a.cos(), a.sin(), b.cos(), b.sin(), y.cos(), y.sin());
            let m = [
                [cy * cb, cy * sb * sa - sy * ca, cy * sb * ca + sy * sa],
                [sy * cb, sy * sb * sa + cy * ca, sy * sb * ca - cy * sa],
                [-sb, cb * sa, cb * ca],
            ];
            for (i, joint) in c.joints.iter().enumerate() {
                let p = g.platform_joint(i);
                for row in 0..3 {
                    let want = m[row][0] * p.x + m[row][1] * p.y + m[row][2] * p.z;
                    assert!((joint[row] - want).abs() < 1e-15, "{joint:?}");
                }
            }
        }
        assert_eq!(r.checkpoints().len(), 5);
    }

    #[test]
    fn a_json_table_names_every_leaf() {
        let t = Table::from_json(
            "s",
            &json!({ "a": 1, "b": { "c": [0.5, 2], "d": null }, "e": [{ "f": "x" }] }),
        );
        let rows: Vec<(&str, &str)> = t
            .rows
            .iter()
            .map(|(k, v)| (k.as_str(), v.as_str()))
            .collect();
        assert_eq!(
            rows,
            [("a", "1"), ("b.c", "0.5, 2"), ("b.d", "–"), ("e[0].f", "x")]
        );
    }

    #[test]
    fn no_frames_and_ragged_series_are_refused() {
        assert!(matches!(
            report(vec![]).to_html(),
            Err(ReportError::NoFrames)
        ));
        let mut r = report(vec![Frame::default()]);
        r.plots.push(PlotPanel {
            title: "p".into(),
            series: vec![PlotSeries {
                name: "s".into(),
                t: vec![0.0, 1.0],
                min: vec![0.0],
                max: vec![0.0, 1.0],
                mean: vec![0.0, 1.0],
                ..PlotSeries::default()
            }],
            ..PlotPanel::default()
        });
        let e = r.to_html().expect_err("ragged");
        assert_eq!(
            e.to_string(),
            "plot `p`, series `s`: t, min, max and mean have different lengths"
        );
    }

    #[test]
    fn the_same_report_gives_the_same_bytes() {
        let frames: Vec<Frame> = (0..50)
            .map(|k| Frame {
                t: k as f64,
                euler: [0.01 * k as f64, 0.2, -0.1],
                estimate: Some([0.0; 3]),
                lengths: Some([0.3, 0.4]),
                stage: 1,
            })
            .collect();
        let a = report(frames.clone()).to_html().expect("html");
        let b = report(frames).to_html().expect("html");
        assert_eq!(a, b);
        assert!(a.starts_with("<!DOCTYPE html>"));
    }
}

//! The figures' data, gathered while a run streams its rows: a fixed number of time bins
//! per series, so memory and figure size do not grow with the length of the run.
//!
//! Each bin keeps the first, last, smallest and largest sample (with their times), the sum
//! and the count. A line drawn through first, min, max, last of every bin, in time order,
//! covers the same pixels as a line through every sample (the M4 rule), and per-column
//! min/max/mean draw a chattering input as its envelope and its moving average.
//!
//! Bins start one per sample (a short run keeps every sample exactly); when a run outgrows
//! [`MAX_BINS`], neighbouring bins merge in pairs and the bin width doubles. The merge is
//! exact (min of mins, sums add), so the figures of a run do not depend on its length
//! being known in advance, and a run that stops early still fills at least half the bins.

use nswrist_geometry::Euler;
use nswrist_kinematics::orientation_error;
use nswrist_sim::{PlantKind, Scenario, TraceRow};

/// Most bins per series: about one per pixel column of a figure. Even, so bins merge in
/// pairs.
pub const MAX_BINS: usize = 1500;

/// The planned (α, β, γ), rad, at time t, s.
pub type Reference = Box<dyn Fn(f64) -> [f64; 3] + Send>;

/// What a run's figures need to know before its first row.
pub struct FigureSetup {
    /// Sample period Ts, s: rows are binned by their sample index round(t / Ts).
    pub sample_time: f64,
    /// Whether the robot columns (lengths, rates, estimate) are meaningful.
    pub robot: bool,
    /// The actuator stroke [min, max], m (robot runs).
    pub stroke: Option<[f64; 2]>,
    /// The goal (α, β, γ), rad: the distance to it is plotted against the band.
    pub goal: [f64; 3],
    /// The band that defines the time to converge, rad.
    pub convergence_band: f64,
    /// The planned (α, β, γ) of a tracking run.
    pub reference: Option<Reference>,
}

impl std::fmt::Debug for FigureSetup {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FigureSetup")
            .field("sample_time", &self.sample_time)
            .field("robot", &self.robot)
            .field("stroke", &self.stroke)
            .field("goal", &self.goal)
            .field("convergence_band", &self.convergence_band)
            .field("tracking", &self.reference.is_some())
            .finish()
    }
}

impl FigureSetup {
    /// The setup of a (resolved) scenario's run: robot columns and stroke on the robot
    /// plant, the goal, `convergence.tolerance`, and the plan of a tracking run (planned
    /// again here from `[plan]`, `[initial]` and `[goal]`, as the controller does).
    pub fn from_scenario(s: &Scenario) -> Self {
        let robot = s.plant == PlantKind::Robot;
        let goal = s.goal.to_euler();
        let reference = s.plan.and_then(|spec| {
            // A plan that cannot be made has already stopped `Simulation::new`.
            let plan = spec.plan(&s.initial.to_euler(), &goal).ok()?;
            let f: Reference = Box::new(move |t| {
                let e = plan.sample(t).euler;
                [e.alpha, e.beta, e.gamma]
            });
            Some(f)
        });
        Self {
            sample_time: s.sample_time,
            robot,
            stroke: robot.then_some(s.actuator.stroke),
            goal: [goal.alpha, goal.beta, goal.gamma],
            convergence_band: s.convergence.tolerance,
            reference,
        }
    }
}

/// The series a run's figures can show.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Signal {
    /// α, rad.
    Alpha,
    /// β, rad.
    Beta,
    /// γ, rad.
    Gamma,
    /// v1, rad/s.
    V1,
    /// v2, rad/s.
    V2,
    /// The disturbance d(t) on v2, rad/s.
    Disturbance,
    /// max |q_i − goal_i|, rad.
    GoalError,
    /// Robot: the angle of the rotation between estimate and truth, rad.
    EstimateError,
    /// Robot: limb length d1, m.
    D1,
    /// Robot: limb length d2, m.
    D2,
    /// Robot: limb rate ḋ1, m/s.
    D1Dot,
    /// Robot: limb rate ḋ2, m/s.
    D2Dot,
    /// Tracking: the planned α, rad.
    RefAlpha,
    /// Tracking: the planned β, rad.
    RefBeta,
    /// Tracking: the planned γ, rad.
    RefGamma,
    /// Tracking: max |q_i − planned q_i|, rad.
    TrackingError,
}

const SIGNALS: usize = 16;

/// One bin: the samples with sample index in [i·2^level, (i+1)·2^level).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bin {
    /// Time and value of the first finite sample.
    pub first: (f64, f64),
    /// Time and value of the last finite sample.
    pub last: (f64, f64),
    /// Time and value of the smallest sample (the first of equals).
    pub min: (f64, f64),
    /// Time and value of the largest sample (the first of equals).
    pub max: (f64, f64),
    /// Sum of the values.
    pub sum: f64,
    /// Finite samples in the bin (0: empty).
    pub count: u64,
}

impl Bin {
    const EMPTY: Bin = Bin {
        first: (f64::NAN, f64::NAN),
        last: (f64::NAN, f64::NAN),
        min: (f64::NAN, f64::INFINITY),
        max: (f64::NAN, f64::NEG_INFINITY),
        sum: 0.0,
        count: 0,
    };

    fn add(&mut self, t: f64, v: f64) {
        if self.count == 0 {
            self.first = (t, v);
        }
        self.last = (t, v);
        if v < self.min.1 {
            self.min = (t, v);
        }
        if v > self.max.1 {
            self.max = (t, v);
        }
        self.sum += v;
        self.count += 1;
    }

    /// `self` followed by `later`.
    fn merge(self, later: Bin) -> Bin {
        if later.count == 0 {
            return self;
        }
        if self.count == 0 {
            return later;
        }
        Bin {
            first: self.first,
            last: later.last,
            min: if later.min.1 < self.min.1 {
                later.min
            } else {
                self.min
            },
            max: if later.max.1 > self.max.1 {
                later.max
            } else {
                self.max
            },
            sum: self.sum + later.sum,
            count: self.count + later.count,
        }
    }

    /// The mean of the values (NaN when empty).
    #[cfg(test)]
    pub fn mean(&self) -> f64 {
        self.sum / self.count as f64
    }
}

/// One series: its bins and its total variation Σ|v_k − v_{k−1}|.
#[derive(Clone, Debug)]
pub struct Binned {
    bins: Vec<Bin>,
    total_variation: f64,
    previous: Option<f64>,
    range: (f64, f64),
}

impl Binned {
    fn new() -> Self {
        Self {
            bins: Vec::with_capacity(MAX_BINS),
            total_variation: 0.0,
            previous: None,
            range: (f64::INFINITY, f64::NEG_INFINITY),
        }
    }

    fn add(&mut self, index: usize, t: f64, v: f64) {
        if !v.is_finite() {
            return;
        }
        while self.bins.len() <= index {
            self.bins.push(Bin::EMPTY);
        }
        self.bins[index].add(t, v);
        if let Some(p) = self.previous {
            self.total_variation += (v - p).abs();
        }
        self.previous = Some(v);
        self.range = (self.range.0.min(v), self.range.1.max(v));
    }

    fn halve(&mut self) {
        let n = self.bins.len().div_ceil(2);
        for i in 0..n {
            let a = self.bins[2 * i];
            let b = self.bins.get(2 * i + 1).copied().unwrap_or(Bin::EMPTY);
            self.bins[i] = a.merge(b);
        }
        self.bins.truncate(n);
    }

    /// The bins in time order (empty bins included).
    pub fn bins(&self) -> &[Bin] {
        &self.bins
    }

    /// Smallest and largest finite value; `None` when there is none.
    pub fn range(&self) -> Option<(f64, f64)> {
        (self.range.0 <= self.range.1).then_some(self.range)
    }

    /// Whether the series switches fast: it travels more than 200 times its range (100 full
    /// swings, one per ~9 pixel columns of a figure: too dense for a line to show), and has
    /// more samples than bins (otherwise a plain line shows every switch).
    pub fn chatters(&self) -> bool {
        let samples: u64 = self.bins.iter().map(|b| b.count).sum();
        match self.range() {
            Some((lo, hi)) => {
                samples > self.bins.len() as u64 && self.total_variation > 200.0 * (hi - lo)
            }
            None => false,
        }
    }

    /// The line to draw: first, min, max, last of each bin in time order, repeats dropped.
    /// With at most two samples per bin these are exactly the samples.
    pub fn line(&self) -> Vec<(f64, f64)> {
        let mut out = Vec::with_capacity(4 * self.bins.len());
        for b in self.bins.iter().filter(|b| b.count > 0) {
            let mut pts = [b.first, b.min, b.max, b.last];
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            for p in pts {
                if out.last() != Some(&p) {
                    out.push(p);
                }
            }
        }
        out
    }

    /// The envelope of `columns` equal groups of bins (fewer when there are fewer bins):
    /// per group (mid time, min, max, sum, count), empty groups dropped.
    pub fn columns(&self, columns: usize) -> Vec<Column> {
        let per = self.bins.len().div_ceil(columns.max(1)).max(1);
        self.bins
            .chunks(per)
            .filter_map(|chunk| {
                let b = chunk.iter().fold(Bin::EMPTY, |acc, b| acc.merge(*b));
                (b.count > 0).then_some(Column {
                    t: 0.5 * (b.first.0 + b.last.0),
                    min: b.min.1,
                    max: b.max.1,
                    sum: b.sum,
                    count: b.count,
                })
            })
            .collect()
    }
}

/// A group of bins drawn as one pixel column.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Column {
    /// Midpoint of its first and last sample times, s.
    pub t: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Sum of the values.
    pub sum: f64,
    /// Samples.
    pub count: u64,
}

/// The mean over a centred window of `2·half + 1` columns, at each column's time.
pub fn moving_average(columns: &[Column], half: usize) -> Vec<(f64, f64)> {
    (0..columns.len())
        .map(|i| {
            let lo = i.saturating_sub(half);
            let hi = (i + half + 1).min(columns.len());
            let (s, n) = columns[lo..hi]
                .iter()
                .fold((0.0, 0u64), |(s, n), c| (s + c.sum, n + c.count));
            (columns[i].t, s / n as f64)
        })
        .collect()
}

impl Binned {
    /// Bin a list of (t, value) points, one bin per point until there are more than
    /// [`MAX_BINS`] (plan figures, which are not streamed).
    pub fn from_points(points: &[(f64, f64)]) -> Self {
        let mut s = Self::new();
        let level = levels_for(points.len());
        for (k, &(t, v)) in points.iter().enumerate() {
            s.add(k >> level, t, v);
        }
        s
    }
}

/// The smallest number of pair merges that fits `samples` into [`MAX_BINS`].
fn levels_for(samples: usize) -> u32 {
    let mut level = 0;
    while samples.div_ceil(1 << level) > MAX_BINS {
        level += 1;
    }
    level
}

/// A run's figure data, fed one row at a time.
pub struct FigureData {
    setup: FigureSetup,
    series: Vec<Binned>,
    level: u32,
    first: Option<TraceRow>,
    last: Option<TraceRow>,
    rows: u64,
}

impl std::fmt::Debug for FigureData {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FigureData")
            .field("rows", &self.rows)
            .field("level", &self.level)
            .finish_non_exhaustive()
    }
}

impl FigureData {
    /// Empty figure data for a run with this setup (all memory is taken here).
    pub fn new(setup: FigureSetup) -> Self {
        Self {
            setup,
            series: (0..SIGNALS).map(|_| Binned::new()).collect(),
            level: 0,
            first: None,
            last: None,
            rows: 0,
        }
    }

    /// Add one row. O(1) amortised (a pair merge of all bins, O([`MAX_BINS`]), happens
    /// log2(rows / MAX_BINS) times in a whole run); never allocates.
    pub fn push(&mut self, row: &TraceRow) {
        if !row.t.is_finite() {
            return;
        }
        if self.first.is_none() {
            self.first = Some(*row);
        }
        self.last = Some(*row);
        self.rows += 1;
        let ts = self.setup.sample_time;
        let k = if ts > 0.0 {
            (row.t.max(0.0) / ts).round().min(u64::MAX as f64 / 2.0) as u64
        } else {
            self.rows - 1
        };
        while k >> self.level >= MAX_BINS as u64 {
            self.level += 1;
            for s in &mut self.series {
                s.halve();
            }
        }
        let i = (k >> self.level) as usize;
        let t = row.t;
        let q = row.euler;
        let mut put = |s: Signal, v: f64| self.series[s as usize].add(i, t, v);
        put(Signal::Alpha, q[0]);
        put(Signal::Beta, q[1]);
        put(Signal::Gamma, q[2]);
        put(Signal::V1, row.v[0]);
        put(Signal::V2, row.v[1]);
        put(Signal::Disturbance, row.disturbance);
        put(Signal::GoalError, max_abs_difference(&q, &self.setup.goal));
        if self.setup.robot {
            let rotation = |e: [f64; 3]| {
                Euler {
                    alpha: e[0],
                    beta: e[1],
                    gamma: e[2],
                }
                .rotation()
            };
            put(
                Signal::EstimateError,
                orientation_error(&rotation(row.estimate), &rotation(q)),
            );
            put(Signal::D1, row.lengths[0]);
            put(Signal::D2, row.lengths[1]);
            put(Signal::D1Dot, row.limb_rates[0]);
            put(Signal::D2Dot, row.limb_rates[1]);
        }
        if let Some(reference) = &self.setup.reference {
            let r = reference(t);
            put(Signal::RefAlpha, r[0]);
            put(Signal::RefBeta, r[1]);
            put(Signal::RefGamma, r[2]);
            put(Signal::TrackingError, max_abs_difference(&q, &r));
        }
    }

    /// The series of one signal (empty when the run does not have it).
    pub fn series(&self, s: Signal) -> &Binned {
        &self.series[s as usize]
    }

    /// The setup the data was made with.
    pub fn setup(&self) -> &FigureSetup {
        &self.setup
    }

    /// Rows pushed.
    #[cfg(test)]
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Samples per bin (a power of two).
    #[cfg(test)]
    pub fn samples_per_bin(&self) -> u64 {
        1 << self.level
    }

    /// The first row pushed.
    #[cfg(test)]
    pub fn first_row(&self) -> Option<&TraceRow> {
        self.first.as_ref()
    }

    /// The last row pushed.
    pub fn last_row(&self) -> Option<&TraceRow> {
        self.last.as_ref()
    }

    /// Whether the run has a planned reference.
    pub fn tracking(&self) -> bool {
        self.setup.reference.is_some()
    }

    /// Bins allocated over all series: fixed at creation.
    #[cfg(test)]
    pub fn bin_capacity(&self) -> usize {
        self.series.iter().map(|s| s.bins.capacity()).sum()
    }
}

/// Pixel columns of a plot in `report.html`: about its width on a wide screen.
pub const REPORT_COLUMNS: usize = 700;

/// One series of a report plot: the (min, max, mean) of [`REPORT_COLUMNS`] column groups,
/// drawn as a band when the series [`chatters`](Binned::chatters).
pub fn report_series(name: &str, color: &str, s: &Binned) -> crate::PlotSeries {
    let columns = s.columns(REPORT_COLUMNS);
    crate::PlotSeries {
        name: name.into(),
        color: color.into(),
        band: s.chatters(),
        t: columns.iter().map(|c| c.t).collect(),
        min: columns.iter().map(|c| c.min).collect(),
        max: columns.iter().map(|c| c.max).collect(),
        mean: columns.iter().map(|c| c.sum / c.count as f64).collect(),
    }
}

/// The linked plots of a run's report: states (and the plan), inputs, the distance to the
/// goal, and on the robot plant the estimate error and the limb lengths.
pub fn report_panels(data: &FigureData) -> Vec<crate::PlotPanel> {
    use crate::{Level, PlotPanel};
    const BLUE: &str = "#1f77b4";
    const RED: &str = "#d62728";
    const GREEN: &str = "#2ca02c";
    const GREY: &str = "#7f7f7f";
    let series = |name: &str, color: &str, s: Signal| report_series(name, color, data.series(s));
    let setup = data.setup();
    let mut states = vec![
        series("α", BLUE, Signal::Alpha),
        series("β", RED, Signal::Beta),
        series("γ", GREEN, Signal::Gamma),
    ];
    if data.tracking() {
        states.push(series("planned α", "#aec7e8", Signal::RefAlpha));
        states.push(series("planned β", "#ff9896", Signal::RefBeta));
        states.push(series("planned γ", "#98df8a", Signal::RefGamma));
    }
    let mut panels = vec![
        PlotPanel {
            title: "Orientation".into(),
            y_label: "angle [rad]".into(),
            series: states,
            levels: Vec::new(),
        },
        PlotPanel {
            title: "Inputs".into(),
            y_label: "rate [rad/s]".into(),
            series: vec![
                series("v1", BLUE, Signal::V1),
                series("v2", RED, Signal::V2),
                series("disturbance d(t) on v2", GREY, Signal::Disturbance),
            ],
            levels: Vec::new(),
        },
        PlotPanel {
            title: "Distance to the goal, max |q_i − goal_i|".into(),
            y_label: "error [rad]".into(),
            series: vec![series("goal error", BLUE, Signal::GoalError)],
            levels: vec![Level {
                y: setup.convergence_band,
                label: "convergence band".into(),
            }],
        },
    ];
    if data.tracking() {
        panels.push(PlotPanel {
            title: "Tracking error, max |q_i − planned q_i|".into(),
            y_label: "error [rad]".into(),
            series: vec![series("tracking error", BLUE, Signal::TrackingError)],
            levels: Vec::new(),
        });
    }
    if setup.robot {
        panels.push(PlotPanel {
            title: "Estimate error (angle between estimated and true orientation)".into(),
            y_label: "error [rad]".into(),
            series: vec![series("estimate error", BLUE, Signal::EstimateError)],
            levels: Vec::new(),
        });
        panels.push(PlotPanel {
            title: "Limb lengths".into(),
            y_label: "length [m]".into(),
            series: vec![
                series("d1", BLUE, Signal::D1),
                series("d2", RED, Signal::D2),
            ],
            levels: Level::stroke(setup.stroke),
        });
    }
    panels
}

/// max_i |a_i − b_i|; NaN when any difference is NaN (so the sample is left out rather than
/// drawn as 0).
fn max_abs_difference(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| {
        let d = (x - y).abs();
        if d.is_nan() || m.is_nan() {
            f64::NAN
        } else {
            m.max(d)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup(ts: f64, _duration: f64) -> FigureSetup {
        FigureSetup {
            sample_time: ts,
            robot: false,
            stroke: None,
            goal: [0.0; 3],
            convergence_band: 0.01,
            reference: None,
        }
    }

    fn row(t: f64, a: f64) -> TraceRow {
        TraceRow {
            t,
            euler: [a, 0.0, 0.0],
            ..TraceRow::default()
        }
    }

    #[test]
    fn a_short_run_keeps_every_sample() {
        let mut f = FigureData::new(setup(0.01, 5.0));
        let values: Vec<(f64, f64)> = (0..=500)
            .map(|k| (k as f64 * 0.01, ((k * 37) % 11) as f64 - 5.0))
            .collect();
        for &(t, a) in &values {
            f.push(&row(t, a));
        }
        assert_eq!(f.samples_per_bin(), 1);
        let s = f.series(Signal::Alpha);
        assert_eq!(s.bins().len(), values.len());
        // Every sample, in order (repeats of equal neighbours are dropped only within a bin).
        assert_eq!(s.line(), values);
    }

    #[test]
    fn min_max_mean_are_exact_after_merges() {
        // 10 000 samples: merged down to <= MAX_BINS bins of 8 samples each.
        let n = 10_000usize;
        let value = |k: usize| ((k * 7919) % 1000) as f64 * 0.5 - 100.0;
        let mut f = FigureData::new(setup(1e-3, 10.0));
        for k in 0..n {
            f.push(&row(k as f64 * 1e-3, value(k)));
        }
        let per = f.samples_per_bin() as usize;
        assert_eq!(per, 8);
        let s = f.series(Signal::Alpha);
        assert_eq!(s.bins().len(), n.div_ceil(per));
        for (i, b) in s.bins().iter().enumerate() {
            let ks: Vec<usize> = (i * per..((i + 1) * per).min(n)).collect();
            let vs: Vec<f64> = ks.iter().map(|&k| value(k)).collect();
            let min = vs.iter().copied().fold(f64::INFINITY, f64::min);
            let max = vs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let sum: f64 = vs.iter().sum();
            assert_eq!(b.count as usize, ks.len());
            assert_eq!(b.min.1, min);
            assert_eq!(b.max.1, max);
            assert_eq!(b.first, (ks[0] as f64 * 1e-3, vs[0]));
            assert_eq!(b.last.1, *vs.last().unwrap());
            assert!((b.mean() - sum / ks.len() as f64).abs() < 1e-12);
            // The time of the minimum is that of the first sample holding it.
            let k_min = ks[vs.iter().position(|&v| v == min).unwrap()];
            assert_eq!(b.min.0, k_min as f64 * 1e-3);
        }
        assert_eq!(f.first_row().unwrap().euler[0], value(0));
        assert_eq!(f.last_row().unwrap().euler[0], value(n - 1));
    }

    #[test]
    fn memory_is_bounded_by_the_bins() {
        let mut f = FigureData::new(setup(1e-3, 2000.0));
        let before = f.bin_capacity();
        for k in 0..2_000_001u64 {
            let t = k as f64 * 1e-3;
            f.push(&row(t, (t * 3.0).sin()));
        }
        assert_eq!(f.bin_capacity(), before);
        assert_eq!(before, SIGNALS * MAX_BINS);
        let bins = f.series(Signal::Alpha).bins().len();
        assert!((MAX_BINS / 2..=MAX_BINS).contains(&bins), "{bins}");
        assert_eq!(f.rows(), 2_000_001);
    }

    #[test]
    fn a_nan_state_is_left_out_of_the_goal_error() {
        let mut f = FigureData::new(setup(1.0, 2.0));
        f.push(&row(0.0, 0.5));
        f.push(&row(1.0, f64::NAN));
        let s = f.series(Signal::GoalError);
        assert_eq!(s.bins()[0].count, 1);
        assert_eq!(s.bins()[0].max.1, 0.5);
        assert_eq!(s.bins().len(), 1);
    }

    #[test]
    fn moving_average_weights_by_count() {
        let cols = [
            Column {
                t: 0.0,
                min: 0.0,
                max: 0.0,
                sum: 0.0,
                count: 1,
            },
            Column {
                t: 1.0,
                min: 3.0,
                max: 3.0,
                sum: 9.0,
                count: 3,
            },
        ];
        let m = moving_average(&cols, 1);
        assert_eq!(m, vec![(0.0, 9.0 / 4.0), (1.0, 9.0 / 4.0)]);
    }

    #[test]
    fn chattering_is_told_from_a_smooth_curve() {
        let mut f = FigureData::new(setup(1e-3, 20.0));
        for k in 0..20_000 {
            let t = k as f64 * 1e-3;
            let mut r = row(t, (t).sin());
            r.v = [t.cos(), if k % 2 == 0 { 1.0 } else { -1.0 }];
            f.push(&r);
        }
        assert!(f.series(Signal::V2).chatters());
        assert!(!f.series(Signal::V1).chatters());
        assert!(!f.series(Signal::Alpha).chatters());
        // 0.2 sin t: as a line over 300 s (48 periods), as a band over 2000 s (318).
        for (duration, band) in [(300.0, false), (2000.0, true)] {
            let mut f = FigureData::new(setup(1e-2, duration));
            for k in 0..=(duration * 100.0) as usize {
                let t = k as f64 * 1e-2;
                let mut r = row(t, 0.0);
                r.disturbance = 0.2 * t.sin();
                f.push(&r);
            }
            assert_eq!(
                f.series(Signal::Disturbance).chatters(),
                band,
                "{duration} s"
            );
        }
    }
}

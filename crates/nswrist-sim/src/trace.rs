//! The per-sample record of a run, and its CSV form.
//!
//! A run hands its rows to a sink as it goes ([`Simulation::run_with`]), so a trace can be
//! streamed to disk by a [`TraceWriter`] in memory that does not depend on the duration.
//! [`Trace`] keeps the rows in memory, for tests and short runs.
//!
//! [`Simulation::run_with`]: crate::Simulation::run_with

use std::io::Write;

/// One sample of a run at t = k·Ts: the state, the estimate, the inputs held over
/// [t, t + Ts) and the controller status.
///
/// ```
/// use nswrist_sim::{Record, Scenario, Simulation};
/// let mut s = Scenario::builtin("paper-smc").unwrap();
/// s.duration = 0.01;
/// let (_, trace) = Simulation::new(&s, Record::Trace).unwrap().run();
/// let r = trace.rows[5];
/// // z = (α, sin β, γ), and on the chain plant u2 = cos β · v2 at the true β (eq. 17).
/// assert_eq!(r.z, [r.euler[0], r.euler[1].sin(), r.euler[2]]);
/// assert!((r.u[1] - r.euler[1].cos() * r.v[1]).abs() < 1e-15 && r.u[0] == r.v[0]);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TraceRow {
    /// Time k·Ts, s.
    pub t: f64,
    /// True (α, β, γ), rad.
    pub euler: [f64; 3],
    /// Chain state z = (α, sin β, γ) of the true orientation.
    pub z: [f64; 3],
    /// Inputs (v1, v2) held over [t, t + Ts), rad/s.
    pub v: [f64; 2],
    /// Chain inputs (u1, u2) = (v1, cos β̂ · v2) at the estimate β̂ (eq. 17).
    pub u: [f64; 2],
    /// The disturbance d(t) on v2, rad/s.
    pub disturbance: f64,
    /// Robot plant: true limb lengths, m.
    pub lengths: [f64; 2],
    /// Robot plant: applied limb rates, m/s.
    pub limb_rates: [f64; 2],
    /// Robot plant: the estimate (α, β, γ) the controller read, rad.
    pub estimate: [f64; 3],
    /// The controller's stage (0 when it has none).
    pub stage: u8,
    /// Robot plant: what the estimator did (the `estimation` columns).
    pub estimation: nswrist_control::EstimatorStatus,
    /// Robot plant with the drive-fault guard: what it saw (the `drive_guard` columns).
    pub drive: nswrist_control::DriveStatus,
}

impl TraceRow {
    /// The row of sample time `t` with the true orientation `truth` and its chain state
    /// (zero where β is outside the chart); the rest is filled as the sample goes on.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_sim::TraceRow;
    /// let r = TraceRow::at(0.0, &Euler::new(1.0, 0.5, 0.1)); // Section VI's start
    /// assert_eq!(r.z, [1.0, 0.5f64.sin(), 0.1]);
    /// // β = π/2 is outside the chart (cos β = 0): no chain state.
    /// assert_eq!(TraceRow::at(0.0, &Euler::new(1.0, std::f64::consts::FRAC_PI_2, 0.1)).z, [0.0; 3]);
    /// ```
    pub fn at(t: f64, truth: &nswrist_geometry::Euler) -> Self {
        let z = nswrist_model::ChainState::from_euler(truth)
            .map(|z| z.to_array())
            .unwrap_or_default();
        Self {
            t,
            euler: truth.to_array(),
            z,
            ..Self::default()
        }
    }

    /// The row of sample time `t` with the true orientation `truth` only: the chain
    /// state is left at zero until [`TraceRow::fill_chain_state`], so a run whose rows
    /// nobody reads skips its `sin β`.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_sim::TraceRow;
    /// let q = Euler::new(1.0, 0.5, 0.1);
    /// let mut r = TraceRow::sampled(1e-3, &q);
    /// assert_eq!((r.t, r.euler, r.z), (1e-3, [1.0, 0.5, 0.1], [0.0; 3]));
    /// r.fill_chain_state();
    /// assert_eq!(r, TraceRow::at(1e-3, &q));
    /// ```
    pub fn sampled(t: f64, truth: &nswrist_geometry::Euler) -> Self {
        Self {
            t,
            euler: truth.to_array(),
            ..Self::default()
        }
    }

    /// Set `z` from `euler`, as [`TraceRow::at`] does (zero where β is outside the chart).
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_sim::TraceRow;
    /// let mut r = TraceRow::sampled(0.0, &Euler::new(-0.3, 0.2, 0.4));
    /// r.fill_chain_state();
    /// assert_eq!(r.z, [-0.3, 0.2f64.sin(), 0.4]); // z2 = sin β (eq. 17)
    /// ```
    pub fn fill_chain_state(&mut self) {
        let [a, b, g] = self.euler;
        self.z = nswrist_model::ChainState::from_euler(&nswrist_geometry::Euler::new(a, b, g))
            .map(|z| z.to_array())
            .unwrap_or_default();
    }

    /// Record the inputs held over this sample.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_model::{ChainInput, ChartPoint};
    /// use nswrist_sim::TraceRow;
    /// let q = Euler::new(1.0, 0.5, 0.1);
    /// let u = ChainInput::new(-0.5, 0.1);
    /// let v = u.to_euler_input_at(&ChartPoint::new(&q).unwrap());
    /// let mut r = TraceRow::at(0.0, &q);
    /// r.set_inputs(u, v);
    /// // v2 = u2 / cos β (eq. 17 inverted).
    /// assert_eq!(r.u, [-0.5, 0.1]);
    /// assert!((r.v[1] - 0.1 / 0.5f64.cos()).abs() < 1e-15);
    /// ```
    pub fn set_inputs(&mut self, u: nswrist_model::ChainInput, v: nswrist_model::EulerInput) {
        self.u = [u.u1, u.u2];
        self.v = [v.v1, v.v2];
    }
}

/// Which optional column groups a trace carries.
///
/// ```
/// use nswrist_sim::TraceColumns;
/// let chain = TraceColumns::default();
/// let robot = TraceColumns { robot: true, staged: true, ..chain };
/// // 12 columns on the chain plant; the robot adds lengths, rates and the estimate (7).
/// assert_eq!((chain.names().count(), robot.names().count()), (12, 20));
/// assert_eq!(robot.names().last(), Some("stage"));
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TraceColumns {
    /// The robot columns (limb lengths and rates, estimate).
    pub robot: bool,
    /// The controller's stage.
    pub staged: bool,
    /// The estimator's status (robot plant with the predictive filter or imperfect
    /// devices): `reading_missing`, `outlier_rejected`, `prediction_only`,
    /// `estimate_lost`, `uncertainty`, after the stage.
    pub estimation: bool,
    /// The drive-fault guard's status (robot plant with `actuator.guard` set):
    /// `drive_fault`, `failed_limb`, `drive_residual`, last.
    pub drive_guard: bool,
}

/// The names of the `drive_guard` columns.
const DRIVE_GUARD: [&str; 3] = ["drive_fault", "failed_limb", "drive_residual"];

/// The names of the `estimation` columns.
const ESTIMATION: [&str; 5] = [
    "reading_missing",
    "outlier_rejected",
    "prediction_only",
    "estimate_lost",
    "uncertainty",
];

impl TraceColumns {
    /// The CSV column names, in order.
    ///
    /// ```
    /// use nswrist_sim::TraceColumns;
    /// let names: Vec<_> = TraceColumns { estimation: true, ..Default::default() }.names().collect();
    /// assert_eq!(names[..5], ["t", "alpha", "beta", "gamma", "z1"]);
    /// assert_eq!(names[12..], ["reading_missing", "outlier_rejected", "prediction_only",
    ///     "estimate_lost", "uncertainty"]);
    /// ```
    pub fn names(self) -> impl Iterator<Item = &'static str> {
        const BASE: [&str; 12] = [
            "t",
            "alpha",
            "beta",
            "gamma",
            "z1",
            "z2",
            "z3",
            "v1",
            "v2",
            "u1",
            "u2",
            "disturbance",
        ];
        const ROBOT: [&str; 7] = [
            "d1",
            "d2",
            "d1_dot",
            "d2_dot",
            "alpha_est",
            "beta_est",
            "gamma_est",
        ];
        let robot: &[&str] = if self.robot { &ROBOT } else { &[] };
        let stage: &[&str] = if self.staged { &["stage"] } else { &[] };
        let estimation: &[&str] = if self.estimation { &ESTIMATION } else { &[] };
        let guard: &[&str] = if self.drive_guard { &DRIVE_GUARD } else { &[] };
        BASE.into_iter()
            .chain(robot.iter().copied())
            .chain(stage.iter().copied())
            .chain(estimation.iter().copied())
            .chain(guard.iter().copied())
    }

    /// The CSV header line, without the line end.
    ///
    /// ```
    /// use nswrist_sim::TraceColumns;
    /// assert_eq!(
    ///     TraceColumns::default().header(),
    ///     "t,alpha,beta,gamma,z1,z2,z3,v1,v2,u1,u2,disturbance"
    /// );
    /// ```
    pub fn header(self) -> String {
        self.names().collect::<Vec<_>>().join(",")
    }
}

/// A run's rows, kept in memory.
///
/// ```
/// use nswrist_sim::{Record, Scenario, Simulation};
/// let mut s = Scenario::builtin("paper-smc").unwrap();
/// s.duration = 0.05;
/// let (_, trace) = Simulation::new(&s, Record::Trace).unwrap().run();
/// // One row a sample at t = k·Ts, Ts = 1 ms, from Section VI's start.
/// assert_eq!(trace.rows.len(), 51);
/// assert!(trace.rows.iter().enumerate().all(|(k, r)| (r.t - k as f64 * 1e-3).abs() < 1e-15));
/// assert_eq!(trace.rows[0].euler, [1.0, 0.5, 0.1]);
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// The rows, one per sample.
    pub rows: Vec<TraceRow>,
    /// Whether the robot columns are meaningful.
    pub robot: bool,
    /// Whether the stage column is meaningful.
    pub staged: bool,
    /// Whether the estimation columns are meaningful.
    pub estimation: bool,
    /// Whether the drive-guard columns are meaningful.
    pub drive_guard: bool,
}

impl Trace {
    /// The column groups of this trace.
    ///
    /// ```
    /// use nswrist_sim::{Record, Scenario, Simulation};
    /// let mut s = Scenario::builtin("robot-smc").unwrap();
    /// s.duration = 0.01;
    /// let (_, trace) = Simulation::new(&s, Record::Trace).unwrap().run();
    /// // The robot plant fills the limb lengths, their rates and the estimate.
    /// assert!(trace.columns().robot);
    /// assert!((trace.rows[0].lengths[0] - 0.05f64.hypot(0.35)).abs() > 1e-3); // not at home
    /// ```
    pub fn columns(&self) -> TraceColumns {
        TraceColumns {
            robot: self.robot,
            staged: self.staged,
            estimation: self.estimation,
            drive_guard: self.drive_guard,
        }
    }

    /// The CSV header for this trace.
    ///
    /// ```
    /// use nswrist_sim::{Record, Scenario, Simulation};
    /// let mut s = Scenario::builtin("paper-smc").unwrap();
    /// s.duration = 0.01;
    /// let (_, trace) = Simulation::new(&s, Record::Trace).unwrap().run();
    /// // The hierarchical law reports its stage.
    /// assert!(trace.header().ends_with(",disturbance,stage"));
    /// ```
    pub fn header(&self) -> String {
        self.columns().header()
    }

    /// Write the trace as CSV (see [`TraceWriter`]).
    ///
    /// # Errors
    /// Whatever the writer returns.
    ///
    /// ```
    /// use nswrist_sim::{Record, Scenario, Simulation};
    /// let mut s = Scenario::builtin("paper-smc").unwrap();
    /// s.duration = 0.01;
    /// let (_, trace) = Simulation::new(&s, Record::Trace).unwrap().run();
    /// let mut csv = Vec::new();
    /// trace.write_csv(&mut csv).unwrap();
    /// let text = String::from_utf8(csv).unwrap();
    /// assert_eq!(text.lines().count(), 1 + 11); // the header, t = 0 to 10 ms
    /// // Each number reads back to the same f64.
    /// let beta: f64 = text.lines().nth(6).unwrap().split(',').nth(2).unwrap().parse().unwrap();
    /// assert_eq!(beta, trace.rows[5].euler[1]);
    /// ```
    pub fn write_csv<W: Write>(&self, w: W) -> std::io::Result<()> {
        let mut out = TraceWriter::new(w, self.columns())?;
        for r in &self.rows {
            out.write(r)?;
        }
        out.finish().map(drop)
    }

    /// The row at time `t` (the last row with row.t ≤ t).
    ///
    /// ```
    /// use nswrist_sim::{Record, Scenario, Simulation};
    /// let mut s = Scenario::builtin("paper-smc").unwrap();
    /// s.duration = 0.01;
    /// let (_, trace) = Simulation::new(&s, Record::Trace).unwrap().run();
    /// // Between samples the held row: t = 4.7 ms reads the sample of 4 ms.
    /// assert_eq!(trace.at(4.7e-3), Some(&trace.rows[4]));
    /// assert_eq!(trace.at(-1e-3), None);
    /// ```
    pub fn at(&self, t: f64) -> Option<&TraceRow> {
        let i = self.rows.partition_point(|r| r.t <= t + 1e-12);
        i.checked_sub(1).map(|i| &self.rows[i])
    }
}

/// Writes trace rows as CSV, one line per row, as they come.
///
/// Every number is printed in its shortest form that reads back to the same `f64`
/// (the `ryu` algorithm, through `csv`), in exponent notation where that is shorter: a
/// decaying 4.94e-320 takes 9 bytes, not 330. Equal runs give equal bytes.
///
/// ```
/// use nswrist_sim::{Record, Scenario, Simulation, TraceWriter};
/// let mut s = Scenario::builtin("paper-smc").unwrap();
/// s.duration = 0.02;
/// let sim = Simulation::new(&s, Record::Summary).unwrap();
/// // Stream the rows as the run makes them: nothing is kept but the bytes.
/// let mut out = TraceWriter::new(Vec::new(), sim.columns()).unwrap();
/// let summary = sim.try_run_with(|row| out.write(row)).unwrap();
/// assert_eq!(out.rows(), summary.samples as u64);
/// let text = String::from_utf8(out.finish().unwrap()).unwrap();
/// assert!(text.lines().nth(1).unwrap().starts_with("0.0,1.0,0.5,0.1,")); // Section VI's start
/// ```
#[derive(Debug)]
pub struct TraceWriter<W: Write> {
    csv: csv::Writer<W>,
    columns: TraceColumns,
    rows: u64,
}

impl<W: Write> TraceWriter<W> {
    /// Start a trace on `w` (buffer it yourself if it is a file: `csv` buffers too, but
    /// only one record's worth) and write the header.
    ///
    /// # Errors
    /// Whatever the writer returns.
    ///
    /// ```
    /// use nswrist_sim::{TraceColumns, TraceWriter};
    /// let columns = TraceColumns { robot: true, ..Default::default() };
    /// let bytes = TraceWriter::new(Vec::new(), columns).unwrap().finish().unwrap();
    /// assert_eq!(String::from_utf8(bytes).unwrap(), format!("{}\n", columns.header()));
    /// ```
    pub fn new(w: W, columns: TraceColumns) -> std::io::Result<Self> {
        let mut csv = csv::WriterBuilder::new()
            .buffer_capacity(1 << 16)
            .from_writer(w);
        csv.write_record(columns.names()).map_err(into_io)?;
        Ok(Self {
            csv,
            columns,
            rows: 0,
        })
    }

    /// Append one row.
    ///
    /// # Errors
    /// Whatever the writer returns.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_sim::{TraceColumns, TraceRow, TraceWriter};
    /// let mut w = TraceWriter::new(Vec::new(), TraceColumns::default()).unwrap();
    /// w.write(&TraceRow::at(0.25, &Euler::new(1.0, 0.0, 0.1))).unwrap();
    /// let text = String::from_utf8(w.finish().unwrap()).unwrap();
    /// // t, (α, β, γ), z = (α, sin β, γ), then v, u and d: each in its shortest form.
    /// assert_eq!(text.lines().nth(1), Some("0.25,1.0,0.0,0.1,1.0,0.0,0.1,0.0,0.0,0.0,0.0,0.0"));
    /// ```
    pub fn write(&mut self, r: &TraceRow) -> std::io::Result<()> {
        let base = [
            r.t,
            r.euler[0],
            r.euler[1],
            r.euler[2],
            r.z[0],
            r.z[1],
            r.z[2],
            r.v[0],
            r.v[1],
            r.u[0],
            r.u[1],
            r.disturbance,
        ];
        let robot = [
            r.lengths[0],
            r.lengths[1],
            r.limb_rates[0],
            r.limb_rates[1],
            r.estimate[0],
            r.estimate[1],
            r.estimate[2],
        ];
        let mut buffer = ryu::Buffer::new();
        for x in base {
            self.csv.write_field(buffer.format(x)).map_err(into_io)?;
        }
        if self.columns.robot {
            for x in robot {
                self.csv.write_field(buffer.format(x)).map_err(into_io)?;
            }
        }
        if self.columns.staged {
            let mut digits = itoa::Buffer::new();
            self.csv
                .write_field(digits.format(r.stage))
                .map_err(into_io)?;
        }
        if self.columns.estimation {
            let e = &r.estimation;
            let mut digits = itoa::Buffer::new();
            for flag in [e.reading_missing, e.outlier_rejected] {
                self.csv
                    .write_field(if flag { "1" } else { "0" })
                    .map_err(into_io)?;
            }
            self.csv
                .write_field(digits.format(e.prediction_only))
                .map_err(into_io)?;
            self.csv
                .write_field(if e.estimate_lost { "1" } else { "0" })
                .map_err(into_io)?;
            self.csv
                .write_field(buffer.format(e.uncertainty))
                .map_err(into_io)?;
        }
        if self.columns.drive_guard {
            let d = &r.drive;
            // The limb is 0, 1 or 2.
            let limb = ["0", "1", "2"][usize::from(d.limb.min(2))];
            let fault = if d.fault { "1" } else { "0" };
            for field in [fault, limb, buffer.format(d.residual)] {
                self.csv.write_field(field).map_err(into_io)?;
            }
        }
        self.csv.write_record(None::<&[u8]>).map_err(into_io)?;
        self.rows += 1;
        Ok(())
    }

    /// The number of rows written so far.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_sim::{TraceColumns, TraceRow, TraceWriter};
    /// let mut w = TraceWriter::new(std::io::sink(), TraceColumns::default()).unwrap();
    /// for k in 0..3 {
    ///     w.write(&TraceRow::at(k as f64 * 1e-3, &Euler::new(1.0, 0.5, 0.1))).unwrap();
    /// }
    /// assert_eq!(w.rows(), 3); // the header is not a row
    /// ```
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Flush and return the writer.
    ///
    /// # Errors
    /// Whatever the writer returns when flushed.
    ///
    /// ```
    /// use nswrist_geometry::Euler;
    /// use nswrist_sim::{TraceColumns, TraceRow, TraceWriter};
    /// let mut w = TraceWriter::new(Vec::new(), TraceColumns::default()).unwrap();
    /// w.write(&TraceRow::at(0.0, &Euler::new(1.0, 0.5, 0.1))).unwrap();
    /// // Only finish flushes the buffered record into the writer.
    /// let bytes = w.finish().unwrap();
    /// assert_eq!(bytes.iter().filter(|&&b| b == b'\n').count(), 2);
    /// ```
    pub fn finish(self) -> std::io::Result<W> {
        self.csv
            .into_inner()
            .map_err(|e| std::io::Error::new(e.error().kind(), e.error().to_string()))
    }
}

fn into_io(e: csv::Error) -> std::io::Error {
    match e.into_kind() {
        csv::ErrorKind::Io(io) => io,
        other => std::io::Error::other(format!("{other:?}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shortest_round_trip_numbers() {
        let row = TraceRow {
            t: 0.001,
            euler: [4.94e-320, -1.0 / 3.0, 1e21],
            z: [0.0, -0.0, 20.0],
            ..TraceRow::default()
        };
        let mut trace = Trace {
            rows: vec![row],
            robot: false,
            staged: true,
            estimation: false,
            drive_guard: false,
        };
        trace.rows[0].stage = 3;
        let mut bytes = Vec::new();
        trace.write_csv(&mut bytes).unwrap();
        let text = String::from_utf8(bytes).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next().unwrap(), trace.header());
        let fields: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(fields.len(), 13);
        assert_eq!(fields[1], "4.94e-320");
        assert_eq!(fields[12], "3");
        for (field, want) in fields.iter().zip([0.001f64, 4.94e-320, -1.0 / 3.0, 1e21]) {
            assert_eq!(field.parse::<f64>().unwrap().to_bits(), want.to_bits());
        }
        assert_eq!(
            fields[5].parse::<f64>().unwrap().to_bits(),
            (-0.0f64).to_bits()
        );
    }

    #[test]
    fn header_matches_fields() {
        for robot in [false, true] {
            for staged in [false, true] {
                for (estimation, drive_guard) in
                    [(false, false), (true, false), (false, true), (true, true)]
                {
                    let columns = TraceColumns {
                        robot,
                        staged,
                        estimation,
                        drive_guard,
                    };
                    let mut w = TraceWriter::new(Vec::new(), columns).unwrap();
                    w.write(&TraceRow::default()).unwrap();
                    let text = String::from_utf8(w.finish().unwrap()).unwrap();
                    let counts: Vec<usize> = text.lines().map(|l| l.split(',').count()).collect();
                    assert_eq!(counts[0], counts[1]);
                    assert_eq!(
                        counts[0],
                        12 + 7 * usize::from(robot)
                            + usize::from(staged)
                            + 5 * usize::from(estimation)
                            + 3 * usize::from(drive_guard)
                    );
                }
            }
        }
    }
}

//! The per-sample record of a run.

use std::io::Write;

/// One sample of a run at t = k·Ts: the state, the estimate, the inputs held over
/// [t, t + Ts) and the controller status.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TraceRow {
    /// Time k·Ts, s.
    pub t: f64,
    /// True (α, β, γ), rad.
    pub euler: [f64; 3],
    /// Chain state z = (α, sin β, γ) of the true orientation.
    pub z: [f64; 3],
    /// Inputs (v1, v2), rad/s.
    pub v: [f64; 2],
    /// Chain inputs (u1, u2).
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
}

/// A run's rows, pre-sized before the loop so that recording never reallocates.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// The rows, one per sample.
    pub rows: Vec<TraceRow>,
    /// Whether the robot columns are meaningful.
    pub robot: bool,
    /// Whether the stage column is meaningful.
    pub staged: bool,
}

impl Trace {
    /// The CSV header for this trace.
    pub fn header(&self) -> String {
        let mut h = String::from("t,alpha,beta,gamma,z1,z2,z3,v1,v2,u1,u2,disturbance");
        if self.robot {
            h.push_str(",d1,d2,d1_dot,d2_dot,alpha_est,beta_est,gamma_est");
        }
        if self.staged {
            h.push_str(",stage");
        }
        h
    }

    /// Write the trace as CSV, one row per sample, every number in its shortest exact
    /// decimal form (so equal runs give equal bytes).
    ///
    /// # Errors
    /// Whatever the writer returns.
    pub fn write_csv<W: Write>(&self, mut w: W) -> std::io::Result<()> {
        writeln!(w, "{}", self.header())?;
        for r in &self.rows {
            write!(
                w,
                "{},{},{},{},{},{},{},{},{},{},{},{}",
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
                r.disturbance
            )?;
            if self.robot {
                write!(
                    w,
                    ",{},{},{},{},{},{},{}",
                    r.lengths[0],
                    r.lengths[1],
                    r.limb_rates[0],
                    r.limb_rates[1],
                    r.estimate[0],
                    r.estimate[1],
                    r.estimate[2]
                )?;
            }
            if self.staged {
                write!(w, ",{}", r.stage)?;
            }
            writeln!(w)?;
        }
        Ok(())
    }

    /// The row at time `t` (the last row with row.t ≤ t).
    pub fn at(&self, t: f64) -> Option<&TraceRow> {
        let i = self.rows.partition_point(|r| r.t <= t + 1e-12);
        i.checked_sub(1).map(|i| &self.rows[i])
    }
}

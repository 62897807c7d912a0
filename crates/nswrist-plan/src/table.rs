//! A plan tabulated on a time grid: the rows of `plan.csv`.

use nalgebra::Vector2;
use nswrist_geometry::Geometry;
use nswrist_kinematics::limb_lengths;

use crate::Plan;

/// The columns of [`Plan::table`], in order: t (s); α, β, γ (rad); v1, v2 (rad/s); d1, d2
/// (m); the limb rates to hold until the next row ḋ1, ḋ2 (m/s); v̇1, v̇2 (rad/s²).
pub const TABLE_COLUMNS: [&str; 12] = [
    "t", "alpha", "beta", "gamma", "v1", "v2", "d1", "d2", "d1_dot", "d2_dot", "v1_dot", "v2_dot",
];

impl Plan {
    /// The plan at t = k/`rate` for k = 0 ..= n, n the first row at or past the duration T
    /// (the plan rests at the goal after T), one row of [`TABLE_COLUMNS`] each. The limb
    /// lengths are eq. 5 at the planned orientation; the limb rates are the secant to the
    /// next row's lengths (zero on the last row), so a rate-commanded actuator holding
    /// them ends every row on the plan's lengths.
    ///
    /// `rate` must be positive and finite (rows per second); the caller bounds the row
    /// count.
    ///
    /// ```
    /// use nswrist_geometry::{Euler, Geometry};
    /// use nswrist_plan::{PlanLimits, Planner};
    /// # let planner = Planner::new(PlanLimits::default()).unwrap();
    /// let plan = planner.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO, 2.0).unwrap();
    /// let g = Geometry::default();
    /// let rows = plan.table(&g, 100.0);
    /// assert_eq!(rows.len(), 201); // t = 0, 0.01, ..., 2 s
    /// // d1 is eq. 5 at the row's pose, and holding ḋ1 for 10 ms reaches the next row.
    /// let d = nswrist_kinematics::limb_lengths(&g, &plan.sample(rows[50][0]).euler.rotation());
    /// assert!((rows[50][6] - d[0]).abs() < 1e-15);
    /// assert!((rows[50][6] + rows[50][8] / 100.0 - rows[51][6]).abs() < 1e-15);
    /// ```
    pub fn table(&self, geometry: &Geometry, rate: f64) -> Vec<[f64; 12]> {
        let n = (self.duration() * rate - 1e-9).ceil().max(0.0) as usize;
        // One pass, each row's sample and lengths computed once: the next row's lengths
        // give this row's held rates.
        let at = |k: usize| {
            let r = self.sample(k as f64 / rate);
            let d = limb_lengths(geometry, &r.euler.rotation());
            (r, d)
        };
        let mut rows = Vec::with_capacity(n + 1);
        let mut here = at(0);
        for k in 0..=n {
            let next = (k < n).then(|| at(k + 1));
            let (r, d) = here;
            let hold = next.map_or(Vector2::zeros(), |(_, dn)| (dn - d) * rate);
            rows.push([
                k as f64 / rate,
                r.euler.alpha,
                r.euler.beta,
                r.euler.gamma,
                r.v.v1,
                r.v.v2,
                d[0],
                d[1],
                hold[0],
                hold[1],
                r.v_dot.v1,
                r.v_dot.v2,
            ]);
            if let Some(next) = next {
                here = next;
            }
        }
        rows
    }
}

#[cfg(test)]
mod tests {
    use nswrist_geometry::Euler;

    use crate::{Objective, PlanLimits, Planner};

    #[test]
    fn rows_span_the_plan_and_the_held_rates_reach_the_next_row() {
        let planner = Planner::new(PlanLimits::default()).unwrap();
        let plan = planner
            .solve(
                &Euler::new(0.6, 0.2, 0.1),
                &Euler::ZERO,
                6.0,
                Objective::Feasible,
            )
            .unwrap();
        let g = nswrist_geometry::Geometry::default();
        let rate = 200.0;
        let rows = plan.table(&g, rate);
        let last = rows.last().unwrap();
        assert!(last[0] >= plan.duration() && last[0] - plan.duration() < 1.0 / rate);
        assert_eq!(rows[0][0], 0.0);
        assert_eq!([rows[0][1], rows[0][2], rows[0][3]], [0.6, 0.2, 0.1]);
        for pair in rows.windows(2) {
            for i in 0..2 {
                let reached = pair[0][6 + i] + pair[0][8 + i] / rate;
                assert!((reached - pair[1][6 + i]).abs() < 1e-14);
            }
        }
        // Eq. 5 at the goal (the rest pose), and no rate to hold after the last row.
        let at_goal = nswrist_kinematics::limb_lengths(&g, &Euler::ZERO.rotation());
        assert!((last[6] - at_goal[0]).abs() < 1e-12 && (last[7] - at_goal[1]).abs() < 1e-12);
        assert_eq!([last[8], last[9]], [0.0, 0.0]);
    }
}

//! A [`Plan`] is a reference trajectory for the tracking controller of `nswrist-control`.

use nswrist_model::{ChainReference, ReferencePoint};

use crate::Plan;

impl ChainReference for Plan {
    /// [`Plan::sample`] in chain form.
    fn at(&self, t: f64) -> ReferencePoint {
        let r = self.sample(t);
        ReferencePoint {
            z: r.z,
            u: r.u,
            u_dot: r.u_dot,
        }
    }

    /// max |v1| of [`Plan::peaks`] (u1 = v1, eq. 17).
    fn peak_u1(&self) -> f64 {
        self.peaks().v1
    }
}

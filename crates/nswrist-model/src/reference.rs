//! The interface of a reference trajectory in chain form, which a planner provides and a
//! tracking controller follows.

use crate::{ChainInput, ChainState};

/// The reference at one instant, in chain form (eqs. 17–18): state z_r, inputs u_r and
/// their rates u̇_r, with ż_r = (u1r, u2r, z2r·u1r).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReferencePoint {
    /// z_r = (α, sin β, γ).
    pub z: ChainState,
    /// u_r: u1 in rad/s, u2 in 1/s.
    pub u: ChainInput,
    /// u̇_r: rad/s², 1/s².
    pub u_dot: ChainInput,
}

/// A reference trajectory in chain form, defined for every time (at rest before its start
/// and after its end, as a rest-to-rest plan is).
///
/// The planning crate implements it for its plans; the tracking controller takes any
/// implementation, so control does not depend on planning. Evaluation must not allocate:
/// it runs once or twice per controller sample.
pub trait ChainReference {
    /// The reference at time `t`, s (relative to the reference's own start).
    fn at(&self, t: f64) -> ReferencePoint;

    /// The largest |u1r| over the whole reference, rad/s: the tracking law checks its
    /// sampled e3 decay k3·max(u1r)²·Ts < 1 with it.
    fn peak_u1(&self) -> f64;
}

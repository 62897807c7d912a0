//! The interface of a reference trajectory in chain form, which a planner provides and a
//! tracking controller follows.

use crate::{ChainInput, ChainState};

/// The reference at one instant, in chain form (eqs. 17–18): state z_r, inputs u_r and
/// their rates u̇_r, with ż_r = (u1r, u2r, z2r·u1r).
///
/// ```
/// use nswrist_geometry::Euler;
/// use nswrist_model::{ChainInput, ChainState, EulerInput, ReferencePoint};
/// // The paper's start rolling at α̇ = 0.2 rad/s with β held: γ̇r = sin β·α̇.
/// let q = Euler::new(1.0, 0.5, 0.1);
/// let u = ChainInput::from_euler_input(EulerInput::new(0.2, 0.0), q.beta).unwrap();
/// let r = ReferencePoint { z: ChainState::from_euler(&q).unwrap(), u, u_dot: ChainInput::ZERO };
/// assert!((r.z.derivative(r.u).z3 - 0.5f64.sin() * 0.2).abs() < 1e-16);
/// assert_eq!(ReferencePoint::default().z, ChainState::ZERO);
/// ```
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
///
/// ```
/// use nswrist_model::{ChainInput, ChainReference, ChainState, ReferencePoint};
/// // A roll at u1 = 0.2 rad/s with z2 = sin 0.5 held: z_r = (0.2t, z2, 0.2·z2·t).
/// struct Roll;
/// impl ChainReference for Roll {
///     fn at(&self, t: f64) -> ReferencePoint {
///         let z2 = 0.5f64.sin();
///         let z = ChainState::new(0.2 * t, z2, 0.2 * z2 * t);
///         ReferencePoint { z, u: ChainInput::new(0.2, 0.0), u_dot: ChainInput::ZERO }
///     }
///     fn peak_u1(&self) -> f64 { 0.2 }
/// }
/// // ż3r by a central difference against z2r·u1r (eq. 18).
/// let (r, h) = (Roll.at(1.0), 1e-6);
/// let dz3 = (Roll.at(1.0 + h).z.z3 - Roll.at(1.0 - h).z.z3) / (2.0 * h);
/// assert!((dz3 - r.z.z2 * r.u.u1).abs() < 1e-9 && Roll.peak_u1() == 0.2);
/// ```
pub trait ChainReference {
    /// The reference at time `t`, s (relative to the reference's own start).
    fn at(&self, t: f64) -> ReferencePoint;

    /// The largest |u1r| over the whole reference, rad/s: the tracking law checks its
    /// sampled e3 decay k3·max(u1r)²·Ts < 1 with it.
    fn peak_u1(&self) -> f64;
}

//! The sampled-controller interface.

use nswrist_geometry::Euler;
use nswrist_model::{ChainInput, ChartPoint};

use crate::ControlError;

/// A controller run at a fixed sample period: one required method, defaults for the rest.
///
/// The trait is object safe; the simulator holds `Box<dyn Controller + Send>`.
/// A controller never integrates anything: the caller owns the state and the clock.
///
/// ```
/// use nswrist_control::{Controller, Discontinuous, DiscontinuousParams};
/// use nswrist_geometry::Euler;
/// let mut c: Box<dyn Controller + Send> = Box::new(
///     Discontinuous::new(Euler::ZERO, DiscontinuousParams::default(), 1e-3).unwrap(),
/// );
/// let q0 = Euler::new(1.0, 0.5, 0.1);
/// c.start(0.0, &q0).unwrap();
/// let u = c.control(0.0, &q0).unwrap();
/// assert!((u.u1 - -0.5).abs() < 1e-15); // u1 = −k·e1 with k = 0.5
/// ```
pub trait Controller {
    /// Inputs (u1, u2) in chain form for the estimated absolute orientation `q` at time `t` (s).
    fn control(&mut self, t: f64, q: &Euler) -> Result<ChainInput, ControlError>;

    /// [`Controller::control`] at a point whose sin β and cos β are already computed:
    /// the closed loop computes them once a sample and shares them with the rate
    /// conversion and the plant. The result has the same bits as `control(t, p.euler())`
    /// (the pair is `sin` and `cos` of β; tested for every law of this crate). Default:
    /// `control(t, p.euler())`.
    fn control_at(&mut self, t: f64, p: &ChartPoint) -> Result<ChainInput, ControlError> {
        self.control(t, p.euler())
    }

    /// The number of the law's own states in continuous time (at most
    /// [`MAX_CONTINUOUS_STATES`]), or `None` when the law has no continuous-time form
    /// (it switches, or keeps a sampled stage machine). Default: `None`.
    fn continuous_states(&self) -> Option<usize> {
        None
    }

    /// The continuous-time law at (t, p) with its own states `w` (as many as
    /// [`Controller::continuous_states`]): the inputs, and the rates of `w` written to
    /// `w_rate`. Only called when `continuous_states` is `Some`. Default: a memoryless law,
    /// [`Controller::control_at`].
    fn control_continuous(
        &mut self,
        t: f64,
        p: &ChartPoint,
        w: &[f64],
        w_rate: &mut [f64],
    ) -> Result<ChainInput, ControlError> {
        let _ = (w, w_rate);
        self.control_at(t, p)
    }

    /// Called once before a run with the start; validates feasibility (eq. 24 etc.), latches
    /// start-dependent choices (auto z2*). Default: Ok(()).
    fn start(&mut self, t0: f64, q0: &Euler) -> Result<(), ControlError> {
        let _ = (t0, q0);
        Ok(())
    }

    /// Short status the simulator records each sample. Default: ControllerStatus::default().
    fn status(&self) -> ControllerStatus {
        ControllerStatus::default()
    }

    /// Human name, e.g. "hierarchical-smc".
    fn name(&self) -> &'static str {
        "controller"
    }
}

/// The most states a law integrates in continuous time ([`Controller::continuous_states`]).
pub const MAX_CONTINUOUS_STATES: usize = 1;

/// What a controller reports after each sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControllerStatus {
    /// The current stage (S1..S4 of the Theorem as 1..4), if the controller has stages.
    pub stage: Option<u8>,
    /// The current sliding variable s, if the controller slides.
    pub sliding: Option<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Only `control` is required; the defaults give a generic name that is no
    /// scenario kind, an empty status and a start that accepts anything.
    struct Zero;

    impl Controller for Zero {
        fn control(&mut self, _t: f64, _q: &Euler) -> Result<ChainInput, ControlError> {
            Ok(ChainInput::new(0.0, 0.0))
        }
    }

    #[test]
    fn trait_defaults() {
        let mut c = Zero;
        assert_eq!(c.name(), "controller");
        assert!(!crate::names::ALL.contains(&c.name()));
        assert_eq!(c.status(), ControllerStatus::default());
        assert_eq!(c.start(0.0, &Euler::new(9.0, 9.0, 9.0)), Ok(()));
    }
}

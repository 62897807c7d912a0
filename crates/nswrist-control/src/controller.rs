//! The sampled-controller interface.

use nswrist_geometry::Euler;
use nswrist_model::{ChainInput, ChainState, ChartPoint};

use crate::ControlError;

/// A controller run at a fixed sample period: one required method, defaults for the rest.
///
/// The trait is object safe. A controller never integrates anything: the caller owns the
/// state and the clock. A law implements [`Controller::control_chain`], the law at a
/// chain state once started; [`Controller::control`] and [`Controller::control_at`] start
/// it on first use ([`Controller::start_once`]), so the lazy start is written once, here.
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
    /// Inputs (u1, u2) in chain form at the chain state `z` of the estimated orientation
    /// at time `t` (s), once started: the law itself. Callers use
    /// [`Controller::control`] or [`Controller::control_at`], which start the law first.
    fn control_chain(&mut self, t: f64, z: &ChainState) -> Result<ChainInput, ControlError>;

    /// Inputs (u1, u2) in chain form for the estimated absolute orientation `q` at time
    /// `t` (s), starting the law at (t, q) if it was not started.
    fn control(&mut self, t: f64, q: &Euler) -> Result<ChainInput, ControlError> {
        self.start_once(t, q)?;
        self.control_chain(t, &ChainState::from_euler(q)?)
    }

    /// [`Controller::control`] at a point whose sin β and cos β are already computed:
    /// the closed loop computes them once a sample and shares them with the rate
    /// conversion and the plant. The result has the same bits as `control(t, p.euler())`
    /// (the pair is `sin` and `cos` of β; tested for every law of this crate).
    #[inline]
    fn control_at(&mut self, t: f64, p: &ChartPoint) -> Result<ChainInput, ControlError> {
        self.start_once(t, p.euler())?;
        self.control_chain(t, &p.chain_state())
    }

    /// Whether [`Controller::start`] has run. Default: `true` (a law with nothing to
    /// latch at the start).
    fn is_started(&self) -> bool {
        true
    }

    /// [`Controller::start`] at (t, q) unless the law was started: the lazy start of
    /// `control` and `control_at`, and of a law's `control_continuous`.
    ///
    /// # Errors
    /// As [`Controller::start`].
    #[inline]
    fn start_once(&mut self, t: f64, q: &Euler) -> Result<(), ControlError> {
        if self.is_started() {
            Ok(())
        } else {
            self.start(t, q)
        }
    }

    /// The number of the law's own states in continuous time (at most
    /// [`MAX_CONTINUOUS_STATES`]), or `None` when the law has no continuous-time form
    /// (it switches, or keeps a sampled stage machine). Default: `None`.
    fn continuous_states(&self) -> Option<usize> {
        None
    }

    /// The continuous-time law at (t, p) with its own states `w` (as many as
    /// [`Controller::continuous_states`]): the inputs, and the states' rates written into
    /// `w`. Only called when `continuous_states` is `Some`. Default: a memoryless law,
    /// [`Controller::control_at`].
    fn control_continuous(&mut self, t: f64, p: &ChartPoint, w: LawStates<'_>) -> ControlResult {
        let _ = w;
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

/// What [`Controller::control`] and its kin return: the inputs in chain form, or why the
/// law refused.
///
/// ```
/// use nswrist_control::{ControlResult, Controller, Discontinuous, DiscontinuousParams};
/// use nswrist_geometry::Euler;
/// let mut law = Discontinuous::new(Euler::ZERO, DiscontinuousParams::default(), 1e-3).unwrap();
/// let u: ControlResult = law.control(0.0, &Euler::new(0.4, 0.2, 0.1));
/// assert!(u.unwrap().u1 < 0.0); // α is driven back to 0
/// ```
pub type ControlResult = Result<ChainInput, ControlError>;

/// A law's own continuous-time states and their rates, one rate a state: what
/// [`Controller::control_continuous`] reads and writes. The two slices always have the
/// same length (built from two of different lengths, the shorter one's).
///
/// ```
/// use nswrist_control::LawStates;
/// let w = [0.5]; // the integral of a tracking law's sliding variable, rad·s
/// let mut rate = [0.0; 4];
/// let mut states = LawStates::new(&w, &mut rate);
/// assert_eq!(states.values(), &[0.5]);
/// states.rates_mut()[0] = -0.25;
/// assert_eq!(rate, [-0.25, 0.0, 0.0, 0.0]);
/// ```
#[derive(Debug)]
pub struct LawStates<'a> {
    values: &'a [f64],
    rates: &'a mut [f64],
}

impl<'a> LawStates<'a> {
    /// The states `values` with the slice their rates are written to, both cut to the
    /// shorter length.
    ///
    /// ```
    /// use nswrist_control::LawStates;
    /// let mut rate = [0.0; 2];
    /// assert_eq!(LawStates::new(&[1.0, 2.0, 3.0], &mut rate).values(), &[1.0, 2.0]);
    /// ```
    pub fn new(values: &'a [f64], rates: &'a mut [f64]) -> Self {
        let n = values.len().min(rates.len());
        Self {
            values: &values[..n],
            rates: &mut rates[..n],
        }
    }

    /// No states: the form of a law without any.
    ///
    /// ```
    /// use nswrist_control::LawStates;
    /// assert!(LawStates::none().values().is_empty());
    /// ```
    pub fn none() -> Self {
        Self {
            values: &[],
            rates: &mut [],
        }
    }

    /// The states, in the law's order.
    ///
    /// ```
    /// use nswrist_control::LawStates;
    /// let mut rate = [0.0];
    /// assert_eq!(LawStates::new(&[0.1], &mut rate).values().first(), Some(&0.1));
    /// ```
    pub fn values(&self) -> &[f64] {
        self.values
    }

    /// The states' rates, for the law to write (one a state, in the same order).
    ///
    /// ```
    /// use nswrist_control::LawStates;
    /// let mut rate = [0.0];
    /// let mut w = LawStates::new(&[0.1], &mut rate);
    /// w.rates_mut()[0] = 3.0;
    /// assert_eq!(rate, [3.0]);
    /// ```
    pub fn rates_mut(&mut self) -> &mut [f64] {
        self.rates
    }
}

/// What a controller reports after each sample.
///
/// ```
/// use nswrist_control::{Controller, HierarchicalSmc, SmcParams};
/// use nswrist_geometry::Euler;
/// let mut c = HierarchicalSmc::new(Euler::ZERO, SmcParams::default(), 1e-3).unwrap();
/// // From the paper's start (1, 0.5, 0.1) the Theorem starts in S1 with s = e2 − z2*.
/// c.control(0.0, &Euler::new(1.0, 0.5, 0.1)).unwrap();
/// let status = c.status();
/// assert_eq!(status.stage, Some(1));
/// assert!((status.sliding.unwrap() - (0.5f64.sin() - 0.2)).abs() < 1e-15);
/// ```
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

    /// Only `control_chain` is required; the defaults give a generic name that is no
    /// scenario kind, an empty status and a start that accepts anything.
    struct Zero;

    impl Controller for Zero {
        fn control_chain(&mut self, _t: f64, _z: &ChainState) -> Result<ChainInput, ControlError> {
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
        // No continuous-time form unless the law says so: a continuous run refuses it.
        assert_eq!(c.continuous_states(), None);
    }

    /// A law that overrides `start` but keeps the default `is_started` (true) is never
    /// started lazily: `control`, `control_at` and `control_continuous` leave its start
    /// to the caller.
    struct Counting {
        starts: usize,
    }

    impl Controller for Counting {
        fn control_chain(&mut self, _t: f64, _z: &ChainState) -> Result<ChainInput, ControlError> {
            Ok(ChainInput::new(1.0, -1.0))
        }

        fn start(&mut self, _t0: f64, _q0: &Euler) -> Result<(), ControlError> {
            self.starts += 1;
            Ok(())
        }
    }

    #[test]
    fn the_default_is_started_leaves_the_start_to_the_caller() {
        let mut c = Counting { starts: 0 };
        let q = Euler::new(0.3, 0.2, 0.1);
        let p = ChartPoint::new(&q).unwrap();
        assert!(c.is_started());
        c.control(0.0, &q).unwrap();
        c.control_at(1e-3, &p).unwrap();
        let u = c.control_continuous(2e-3, &p, LawStates::none()).unwrap();
        assert_eq!((u.u1, u.u2), (1.0, -1.0));
        assert_eq!(c.starts, 0);
        c.start_once(0.0, &q).unwrap();
        assert_eq!(c.starts, 0);
    }
}

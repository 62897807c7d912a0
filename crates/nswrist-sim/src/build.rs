//! From a controller table (and, for tracking, a plan table) to a running controller.

use std::cell::Cell;

use nswrist_control::Law;
use nswrist_plan::Plan;

use crate::SimError;
use crate::scenario::{ControllerSpec, Scenario};

/// The controller of a run: any law of `nswrist-control`, tracking a planned reference.
///
/// ```
/// use nswrist_control::Controller;
/// use nswrist_sim::{RunLaw, Scenario, build_controller};
/// let s = Scenario::builtin("paper-discontinuous").unwrap();
/// let mut law: RunLaw = build_controller(&s).unwrap();
/// // The σ-process law (eqs. 19–20): u1 = −k·α, k = 0.5, at Section VI's start.
/// let u = law.control(0.0, &s.initial.to_euler()).unwrap();
/// assert_eq!(u.u1, -0.5);
/// ```
pub type RunLaw = Law<Plan>;

thread_local! {
    /// Plans made on this thread by [`build_controller`].
    static PLANS: Cell<u64> = const { Cell::new(0) };
}

/// How many plans [`build_controller`] has made on the calling thread: a test reads it
/// before and after a run to count that a run plans once.
#[doc(hidden)]
pub fn plans_made_on_this_thread() -> u64 {
    PLANS.with(Cell::get)
}

/// Build the controller a scenario names, for the run from `[initial]` to `[goal]` at the
/// sample period `sample_time`. Parameters are validated by the controller's constructor;
/// a `tracking` controller first plans its reference from the `[plan]` table.
///
/// ```
/// use nswrist_control::Controller;
/// let s = nswrist_sim::Scenario::builtin("plan-track").unwrap();
/// let law = nswrist_sim::build_controller(&s).unwrap();
/// assert_eq!(law.name(), "tracking");
/// ```
///
/// # Errors
/// - [`SimError::Control`] naming the invalid parameter;
/// - [`SimError::Plan`] for a plan that cannot be made (too short a `plan.duration`
///   reports the shortest feasible one);
/// - [`SimError::InvalidSetting`] naming `controller.kind` for a `tracking` controller
///   without a `[plan]` table, or `plan` for a `[plan]` table beside another controller.
pub fn build_controller(scenario: &Scenario) -> Result<RunLaw, SimError> {
    let goal = scenario.goal.to_euler();
    let tracking = matches!(scenario.controller, ControllerSpec::Tracking(_));
    if scenario.plan.is_some() && !tracking {
        return Err(SimError::InvalidSetting {
            parameter: "plan".into(),
            value: "[plan]".into(),
            reason: format!(
                "a [plan] table is read only by controller.kind = \"tracking\", not by {:?}",
                scenario.controller.kind()
            ),
        });
    }
    let reference = match scenario.tracked_plan() {
        // The plan is made here and handed to the tracking law as its reference.
        Some(spec) => {
            PLANS.with(|n| n.set(n.get() + 1));
            Some(spec.plan(&scenario.initial.to_euler(), &goal)?)
        }
        None if tracking => {
            return Err(SimError::InvalidSetting {
                parameter: "controller.kind".into(),
                value: "\"tracking\"".into(),
                reason: "tracking needs a [plan] table with a duration, e.g. --set plan.duration=6"
                    .into(),
            });
        }
        None => None,
    };
    Ok(scenario
        .controller
        .build(goal, scenario.sample_time, reference)?)
}

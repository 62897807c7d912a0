//! From a controller table (and, for tracking, a plan table) to a running controller.

use nswrist_control::{
    BoundaryLayerSmc, Controller, Discontinuous, HierarchicalSmc, MultiPassSmc, Tracking,
};

use crate::SimError;
use crate::scenario::{ControllerSpec, Scenario};

/// Build the controller a scenario names, for the run from `[initial]` to `[goal]` at the
/// sample period `sample_time`. Parameters are validated by the controller's constructor;
/// a `tracking` controller first plans its reference from the `[plan]` table.
///
/// # Errors
/// - [`SimError::Control`] naming the invalid parameter;
/// - [`SimError::Plan`] for a plan that cannot be made (too short a `plan.duration`
///   reports the shortest feasible one);
/// - [`SimError::InvalidParameter`] (`plan`) for a `tracking` controller without a
///   `[plan]` table, or a `[plan]` table beside another controller.
pub fn build_controller(scenario: &Scenario) -> Result<Box<dyn Controller + Send>, SimError> {
    let goal = scenario.goal.to_euler();
    let ts = scenario.sample_time;
    let tracking = matches!(scenario.controller, ControllerSpec::Tracking(_));
    if scenario.plan.is_some() && !tracking {
        return Err(SimError::InvalidParameter {
            parameter: "plan".into(),
            value: f64::NAN,
            reason: "a [plan] table is read only by controller.kind = \"tracking\"",
        });
    }
    Ok(match &scenario.controller {
        ControllerSpec::Discontinuous(p) => Box::new(Discontinuous::new(goal, *p, ts)?),
        ControllerSpec::HierarchicalSmc(p) => Box::new(HierarchicalSmc::new(goal, *p, ts)?),
        ControllerSpec::MultiPassSmc(p) => Box::new(MultiPassSmc::new(goal, *p, ts)?),
        ControllerSpec::BoundaryLayerSmc(p) => Box::new(BoundaryLayerSmc::new(goal, *p, ts)?),
        ControllerSpec::Tracking(p) => {
            let spec = scenario.plan.ok_or(SimError::InvalidParameter {
                parameter: "plan".into(),
                value: f64::NAN,
                reason: "controller.kind = \"tracking\" needs a [plan] table with a duration",
            })?;
            // The plan is made here and handed to the tracking law as its reference.
            let plan = spec.plan(&scenario.initial.to_euler(), &goal)?;
            Box::new(Tracking::new(plan, *p, ts)?)
        }
    })
}

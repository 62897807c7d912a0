//! From a controller table to a running controller.

use nswrist_control::{BoundaryLayerSmc, Controller, Discontinuous, HierarchicalSmc, MultiPassSmc};
use nswrist_geometry::Euler;

use crate::SimError;
use crate::scenario::ControllerSpec;

/// Build the controller a scenario names, for regulation to `goal` at sample period `ts`
/// (s). Parameters are validated by the controller's constructor.
///
/// # Errors
/// [`SimError::Control`] naming the invalid parameter.
pub fn build_controller(
    spec: &ControllerSpec,
    goal: Euler,
    ts: f64,
) -> Result<Box<dyn Controller + Send>, SimError> {
    Ok(match spec {
        ControllerSpec::Discontinuous(p) => Box::new(Discontinuous::new(goal, *p, ts)?),
        ControllerSpec::HierarchicalSmc(p) => Box::new(HierarchicalSmc::new(goal, *p, ts)?),
        ControllerSpec::MultiPassSmc(p) => Box::new(MultiPassSmc::new(goal, *p, ts)?),
        ControllerSpec::BoundaryLayerSmc(p) => Box::new(BoundaryLayerSmc::new(goal, *p, ts)?),
    })
}

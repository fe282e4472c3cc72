//! The controller classes in the simulators' loop (`Simulator.run`, `RapierSimulator.run`): each
//! class hands over a copy of its core controller, its model and its kind of reference, and
//! takes the controller back after the run (so that its diagnostics show the last step).

use osc_core::controller::Controller;
use osc_core::{FrameId, Model};
use pyo3::prelude::*;

use super::reference::ReferenceKind;
use super::{
    decoupling::PyDynamicDecoupling, dextrous_coordination::PyDextrousCoordination,
    goal_position::PyGoalPositionController, hierarchy::PyTaskHierarchy,
    joint_space::PyComputedTorque, joint_space::PyJointPid, passive::PyPassiveController,
    singularity_aware::PySingularityAwareController, tracking::PyTrajectoryTracking,
    two_rate::PyTwoRateController, unified_force::PyUnifiedMotionForce,
};

/// A controller class that runs in the simulators' loop.
pub(crate) trait LoopController {
    /// The core controller.
    type Core: Controller<System = Model, Reference: Send> + Clone + Send;
    /// How its reference is read from Python.
    type Kind: ReferenceKind<Reference = <Self::Core as Controller>::Reference>;

    /// A copy of the core controller for the loop.
    fn core(&self) -> Self::Core;

    /// The controller's model (`None`: the controller has none, e.g. a PID; the loop then uses
    /// the simulator's).
    fn model(&self) -> Option<&Model>;

    /// The kind of reference.
    fn kind(&self) -> Self::Kind;

    /// Takes the controller back after the loop.
    fn restore(&mut self, core: Self::Core);

    /// The frame whose position `run` records by default (the task frame), if any.
    fn frame(&self) -> Option<FrameId> {
        None
    }

    /// Prepares the loop's copy of the controller for the simulator's servo period (checks it
    /// against the controller's own timing, or takes it as the controller's sample period).
    fn prepare(&self, core: &mut Self::Core, servo_period: f64) -> PyResult<()> {
        let _ = (core, servo_period);
        Ok(())
    }
}

/// What to do with a [`LoopController`] of whatever class (the callback of
/// [`visit_controller`]).
pub(crate) trait LoopVisitor {
    type Output;

    fn visit<W: LoopController>(self, controller: &mut W) -> Self::Output;
}

/// Calls `visitor` with `obj` if it is one of the controller classes; gives the visitor back
/// otherwise.
pub(crate) fn visit_controller<V: LoopVisitor>(
    obj: &Bound<'_, PyAny>,
    visitor: V,
) -> Result<V::Output, V> {
    macro_rules! classes {
        ($($class:ty),* $(,)?) => {
            $(
                if let Ok(mut c) = obj.extract::<PyRefMut<'_, $class>>() {
                    return Ok(visitor.visit(&mut *c));
                }
            )*
        };
    }
    classes!(
        PyPassiveController,
        PyDynamicDecoupling,
        PyGoalPositionController,
        PyTrajectoryTracking,
        PyUnifiedMotionForce,
        PyTwoRateController,
        PyTaskHierarchy,
        PySingularityAwareController,
        PyDextrousCoordination,
        PyComputedTorque,
        PyJointPid,
    );
    Err(visitor)
}

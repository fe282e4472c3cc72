//! The one controller interface of osc: every controller of the notes — joint-space PID and
//! computed torque (ch. 3), the operational-space controllers (ch. 4), the task hierarchy
//! (§5.1), and the controllers of the later chapters — implements [`Controller`], so that a
//! simulator, a real-time loop or the Python bindings run any of them the same way.
//!
//! # One control step
//!
//! ```text
//! Γ = controller.torque(system, workspace, input, reference)
//! ```
//!
//! * `system` is what the controller commands and `workspace` its preallocated scratch
//!   ([`ControlledSystem`]): for a single arm the immutable [`Model`] and its [`Data`] — the
//!   Model/Data split of every per-cycle algorithm of osc-core. The controller holds no robot
//!   model of its own (only, optionally, an *estimate* model with the same kinematics and other
//!   dynamic parameters, from which it takes Λ̂, μ̂, p̂, Â, ĝ).
//! * `input` is what the robot's sensors report at this tick ([`ControlInput`]): the time, the
//!   measured q and q̇ and the wrenches of the force/torque sensors ([`SensedWrench`]), which a
//!   force task needs and every other controller ignores. A simulator maps its encoder and
//!   sensor readings onto it; a real robot's driver does the same.
//! * `reference` is what the controller is to achieve, one type per kind of task
//!   ([`Controller::Reference`]):
//!
//!   | kind | type | controllers |
//!   |---|---|---|
//!   | pose set-point | [`PoseSetPoint`] | [`PassiveController`], [`GoalPositionController`] |
//!   | pose trajectory sample | [`PoseReference`] | [`TrajectoryTracking`], [`TwoRateController`] |
//!   | operational command F* | [`TaskCommand`] | [`DynamicDecoupling`] |
//!   | motion/force command | [`MotionForceReference`] | [`UnifiedMotionForce`] |
//!   | per-level commands | [`HierarchyCommand`] | [`TaskHierarchy`] |
//!   | joint trajectory sample | [`JointReference`] | [`ComputedTorque`], [`JointPid`] |
//!
//! * The torque Γ (n) is written into `out`. No controller allocates in [`Controller::torque`].
//!
//! **Two rates (§4.4.5).** [`Controller::refresh`] is the optional slow-rate layer: a loop calls
//! it before [`Controller::torque`] on every r-th tick, r = refresh period / servo period
//! ([`Controller::refresh_period`] is the period the controller asks for, if any). Single-rate
//! controllers ignore it.
//!
//! # Controllers over several models (multi-arm systems, ch. 8)
//!
//! The associated type [`Controller::System`] is what a controller commands. A single-arm
//! controller has `System = Model` (workspace [`Data`]). A controller that commands several
//! arms at once from one object reference implements [`ControlledSystem`] for its rig — the arms'
//! models with their base placements and the held object — with a workspace holding one `Data`
//! per arm; its `input.q`, `input.qd` and `out` are the concatenation of the arms' joint
//! vectors in the rig's order, and `input.wrenches` holds one sensed wrench per wrist. A loop
//! that is generic over `C: Controller` with `C::System = S` then runs it unchanged.
//!
//! # Writing a controller
//!
//! ```
//! use osc_core::controller::{ControlInput, Controller};
//! use osc_core::dynamics::gravity_torques;
//! use osc_core::{Data, Model, Result};
//!
//! /// Gravity compensation with joint damping: Γ = g(q) − k q̇.
//! struct Damped(f64);
//!
//! impl Controller for Damped {
//!     type System = Model;
//!     type Reference = ();
//!     fn torque(&mut self, model: &Model, data: &mut Data, input: &ControlInput<'_>,
//!               _: &(), out: &mut [f64]) -> Result<()> {
//!         let g = gravity_torques(model, data, input.q)?;
//!         for ((o, g), qd) in out.iter_mut().zip(g.iter()).zip(input.qd) {
//!             *o = g - self.0 * qd;
//!         }
//!         Ok(())
//!     }
//! }
//! ```
//!
//! [`PoseSetPoint`]: crate::operational::reference::PoseSetPoint
//! [`PoseReference`]: crate::operational::reference::PoseReference
//! [`TaskCommand`]: crate::operational::controllers::TaskCommand
//! [`MotionForceReference`]: crate::operational::controllers::MotionForceReference
//! [`HierarchyCommand`]: crate::redundancy::HierarchyCommand
//! [`JointReference`]: crate::control::JointReference
//! [`PassiveController`]: crate::operational::controllers::PassiveController
//! [`GoalPositionController`]: crate::operational::controllers::GoalPositionController
//! [`TrajectoryTracking`]: crate::operational::controllers::TrajectoryTracking
//! [`TwoRateController`]: crate::operational::controllers::TwoRateController
//! [`DynamicDecoupling`]: crate::operational::controllers::DynamicDecoupling
//! [`UnifiedMotionForce`]: crate::operational::controllers::UnifiedMotionForce
//! [`TaskHierarchy`]: crate::redundancy::TaskHierarchy
//! [`ComputedTorque`]: crate::control::ComputedTorque
//! [`JointPid`]: crate::control::JointPid

mod estimate;
mod input;

pub(crate) use estimate::{EstimateModel, check_same_kinematics};
pub use input::{ControlInput, SensedWrench};

use crate::{Data, Model, Result};

/// What a [`Controller`] commands, and the workspace its per-cycle algorithms need.
pub trait ControlledSystem {
    /// The preallocated workspace (for a single arm, [`Data`]).
    type Workspace;

    /// Number of joints commanded (the length of q, q̇ and Γ).
    fn dof(&self) -> usize;

    /// A workspace sized for this system.
    fn create_workspace(&self) -> Self::Workspace;
}

impl ControlledSystem for Model {
    type Workspace = Data;

    fn dof(&self) -> usize {
        Model::dof(self)
    }

    fn create_workspace(&self) -> Data {
        self.create_data()
    }
}

/// The workspace type of a controller's system.
pub type WorkspaceOf<C> = <<C as Controller>::System as ControlledSystem>::Workspace;

/// A controller: joint torques from the measured state and a reference (module docs).
pub trait Controller {
    /// What the controller commands: [`Model`] for a single arm.
    type System: ControlledSystem;

    /// What the controller follows at one tick (module docs for the types).
    type Reference;

    /// The joint torques Γ for the state in `input` and `reference`, written to `out` (n).
    /// `workspace` is scratch: it holds the kinematics and dynamics of the last call
    /// afterwards. No allocation.
    ///
    /// Errors: [`crate::OscError`] for inputs of the wrong size, non-finite inputs, an invalid
    /// reference, or a failing algorithm (e.g. a singular A).
    fn torque(
        &mut self,
        system: &Self::System,
        workspace: &mut <Self::System as ControlledSystem>::Workspace,
        input: &ControlInput<'_>,
        reference: &Self::Reference,
        out: &mut [f64],
    ) -> Result<()>;

    /// The slow-rate layer of §4.4.5: refreshes configuration-dependent coefficients at the
    /// state of `input`. A loop calls it before `torque` at the first tick and then every
    /// refresh period. The default does nothing.
    fn refresh(
        &mut self,
        system: &Self::System,
        workspace: &mut <Self::System as ControlledSystem>::Workspace,
        input: &ControlInput<'_>,
    ) -> Result<()> {
        let _ = (system, workspace, input);
        Ok(())
    }

    /// The refresh period (s) the controller asks for, if it has a slow-rate layer (a loop
    /// with its own refresh schedule may override it). `None` by default.
    fn refresh_period(&self) -> Option<f64> {
        None
    }

    /// The task error of the last [`Self::torque`] (e.g. x − x_d and δΦ), for recording.
    /// Empty by default.
    fn task_error(&self) -> &[f64] {
        &[]
    }
}

/// A controller that commands zero torque (for passive simulations).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ZeroTorque;

impl Controller for ZeroTorque {
    type System = Model;
    type Reference = ();

    fn torque(
        &mut self,
        model: &Model,
        _: &mut Data,
        input: &ControlInput<'_>,
        _: &(),
        out: &mut [f64],
    ) -> Result<()> {
        crate::error::check_len("out", out, model.dof())?;
        input.check(model.dof())?;
        out.fill(0.0);
        Ok(())
    }
}

/// A closure `FnMut(&ControlInput, &mut [f64]) -> Result<()>` as a single-arm controller with no
/// reference (e.g. a quick experiment, or a law written against the raw input).
#[derive(Debug, Clone, Copy)]
pub struct FnController<F>(pub F);

impl<F> Controller for FnController<F>
where
    F: FnMut(&ControlInput<'_>, &mut [f64]) -> Result<()>,
{
    type System = Model;
    type Reference = ();

    fn torque(
        &mut self,
        model: &Model,
        _: &mut Data,
        input: &ControlInput<'_>,
        _: &(),
        out: &mut [f64],
    ) -> Result<()> {
        crate::error::check_len("out", out, model.dof())?;
        (self.0)(input, out)
    }
}

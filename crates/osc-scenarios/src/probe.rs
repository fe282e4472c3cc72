//! The task errors a scenario records, measured independently of the controller: x − x_d and
//! the exact rotation vector δΦ = log(R R_dᵀ) of the operational frame, from the probe's own
//! forward kinematics at the measured q (which, with the scenarios' ideal encoders, is the true
//! plant state).

use nalgebra::{Matrix3, Vector3};
use osc_core::controller::{ControlInput, Controller};
use osc_core::kinematics::frame_pose;
use osc_core::operational::controllers::{MotionForceReference, OrientationErrorKind};
use osc_core::operational::reference::{PoseReference, PoseSetPoint};
use osc_core::{Data, FrameId, Model};
use osc_sim::Result;

/// The names of the six task-error columns of [`PoseErrorProbe`]: x − x_d and the exact
/// rotation vector δΦ = log(R R_dᵀ).
pub const POSE_ERROR_COLUMNS: [&str; 6] = ["ex", "ey", "ez", "ephi_x", "ephi_y", "ephi_z"];

/// A reference that holds a desired pose of the operational frame.
pub trait DesiredPose {
    /// (x_d, R_d).
    fn desired_pose(&self) -> (&Vector3<f64>, &Matrix3<f64>);
}

impl DesiredPose for PoseReference {
    fn desired_pose(&self) -> (&Vector3<f64>, &Matrix3<f64>) {
        (&self.position, &self.orientation)
    }
}

impl DesiredPose for PoseSetPoint {
    fn desired_pose(&self) -> (&Vector3<f64>, &Matrix3<f64>) {
        (&self.position, &self.orientation)
    }
}

impl DesiredPose for MotionForceReference {
    fn desired_pose(&self) -> (&Vector3<f64>, &Matrix3<f64>) {
        (&self.motion.position, &self.motion.orientation)
    }
}

/// A controller with a probe: the controller's torque, and as its task error (x − x_d; δΦ) of
/// `frame` (columns [`POSE_ERROR_COLUMNS`]).
#[derive(Debug, Clone)]
pub struct PoseErrorProbe<C> {
    controller: C,
    frame: FrameId,
    error: [f64; 6],
}

impl<C> PoseErrorProbe<C> {
    /// `controller`, probed at `frame`.
    pub fn new(controller: C, frame: FrameId) -> Self {
        Self {
            controller,
            frame,
            error: [0.0; 6],
        }
    }

    /// The controller.
    pub fn controller(&self) -> &C {
        &self.controller
    }
}

impl<C> Controller for PoseErrorProbe<C>
where
    C: Controller<System = Model>,
    C::Reference: DesiredPose,
{
    type System = Model;
    type Reference = C::Reference;

    fn torque(
        &mut self,
        model: &Model,
        data: &mut Data,
        input: &ControlInput<'_>,
        reference: &C::Reference,
        out: &mut [f64],
    ) -> osc_core::Result<()> {
        self.controller.torque(model, data, input, reference, out)?;
        let pose = frame_pose(model, data, input.q, self.frame)?;
        let (x_d, r_d) = reference.desired_pose();
        let e = pose.translation - x_d;
        let phi = OrientationErrorKind::Exact.delta_phi(&pose.rotation, r_d)?;
        self.error = [e.x, e.y, e.z, phi.x, phi.y, phi.z];
        Ok(())
    }

    fn refresh(
        &mut self,
        model: &Model,
        data: &mut Data,
        input: &ControlInput<'_>,
    ) -> osc_core::Result<()> {
        self.controller.refresh(model, data, input)
    }

    fn refresh_period(&self) -> Option<f64> {
        self.controller.refresh_period()
    }

    fn task_error(&self) -> &[f64] {
        &self.error
    }
}

/// The pose of `frame` at q (position, rotation).
pub fn pose_at(model: &Model, frame: FrameId, q: &[f64]) -> Result<(Vector3<f64>, Matrix3<f64>)> {
    let mut data = model.create_data();
    let pose = frame_pose(model, &mut data, q, frame)?;
    Ok((pose.translation, pose.rotation))
}

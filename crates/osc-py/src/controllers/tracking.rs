//! `osc.TrajectoryTracking`: eq. 4.34 and its orientation analogue (§4.4.5) with dynamic
//! decoupling.

use osc_core::operational::controllers::TrajectoryTracking;
use osc_core::{FrameId, Model};
use pyo3::prelude::*;

use super::reference::{PoseReferenceKind, from_arguments};
use super::{ControlledArm, LoopController, array, servo_layer};
use crate::args::{self, SingularityThreshold};
use crate::model::PyModel;

/// Trajectory tracking with dynamic decoupling (§4.3.4, §4.4.5):
///
///     F* = ẍ_d − k_p (x − x_d) − k_v (ẋ − ẋ_d)           (eq. 4.34)
///     M* = ω̇_d − k_p,r δΦ − k_v,r (ω − ω_d)
///
/// then F = Λ̂F* + μ̂ + p̂ and Γ = JᵀF + NᵀΓ0, so that every error obeys ë + k_v ė + k_p e = 0.
///
/// Args:
///     model, frame, task: as for `DynamicDecoupling`.
///     kp, kv: translation gains (s⁻², s⁻¹); kp_rot, kv_rot: rotation gains (default kp, kv).
///     orientation_error: δΦ formula ("euler_parameters", "direction_cosines", "exact").
///     coriolis_compensation, gravity_compensation, estimate, singularity_threshold: as for
///         `DynamicDecoupling`.
///
/// In `Simulator.run(duration, controller, reference)` the reference has the entries of
/// `torque`: {"position", "velocity", "acceleration": (3,), "orientation": (3, 3),
/// "angular_velocity", "angular_acceleration": (3,)}, e.g. sampled per servo tick.
#[pyclass(name = "TrajectoryTracking", module = "osc")]
pub(crate) struct PyTrajectoryTracking {
    arm: ControlledArm,
    controller: TrajectoryTracking,
}

#[pymethods]
impl PyTrajectoryTracking {
    #[new]
    #[pyo3(signature = (model, frame, kp, kv, *, kp_rot = None, kv_rot = None, task = None, orientation_error = None, coriolis_compensation = true, gravity_compensation = true, estimate = None, singularity_threshold = SingularityThreshold::ModelSetting), text_signature = "(model, frame, kp, kv, *, kp_rot=None, kv_rot=None, task=None, orientation_error=None, coriolis_compensation=True, gravity_compensation=True, estimate=None, singularity_threshold=...)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: PyRef<'_, PyModel>,
        frame: &Bound<'_, PyAny>,
        kp: f64,
        kv: f64,
        kp_rot: Option<f64>,
        kv_rot: Option<f64>,
        task: Option<&Bound<'_, PyAny>>,
        orientation_error: Option<&Bound<'_, PyAny>>,
        coriolis_compensation: bool,
        gravity_compensation: bool,
        estimate: Option<PyRef<'_, PyModel>>,
        singularity_threshold: SingularityThreshold,
    ) -> PyResult<Self> {
        let arm = ControlledArm::new(&model);
        let (decoupling, translation, rotation) = servo_layer(
            &model,
            frame,
            task,
            (kp, kv, kp_rot, kv_rot),
            coriolis_compensation,
            gravity_compensation,
            estimate,
            singularity_threshold,
        )?;
        let controller = TrajectoryTracking::new(decoupling, translation, rotation)
            .with_orientation_error(args::orientation_error_kind(orientation_error)?);
        Ok(Self { arm, controller })
    }

    /// One control step: Γ (n) for the state (q, q̇) and the reference at this instant.
    ///
    /// Args:
    ///     q, qd: joint positions and velocities (n).
    ///     position, velocity, acceleration: x_d, ẋ_d, ẍ_d (3 each, base frame; the
    ///         derivatives default to 0).
    ///     orientation: R_d (3 × 3); needed unless task="position".
    ///     angular_velocity, angular_acceleration: ω_d, ω̇_d (3 each, default 0; see
    ///         `osc.angular_motion_from_euler_parameters` to get them from λ_d(t)).
    ///     null_space_torque, null_space_acceleration: Γ0 or q̈0 (n) for the null space
    ///         (default: the posture of `set_posture`, if any).
    ///     out: optional (n,) float64 array for Γ.
    #[pyo3(signature = (q, qd, position, velocity = None, acceleration = None, orientation = None, angular_velocity = None, angular_acceleration = None, *, null_space_torque = None, null_space_acceleration = None, out = None))]
    #[allow(clippy::too_many_arguments)]
    fn torque<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        position: &Bound<'py, PyAny>,
        velocity: Option<&Bound<'py, PyAny>>,
        acceleration: Option<&Bound<'py, PyAny>>,
        orientation: Option<&Bound<'py, PyAny>>,
        angular_velocity: Option<&Bound<'py, PyAny>>,
        angular_acceleration: Option<&Bound<'py, PyAny>>,
        null_space_torque: Option<&Bound<'py, PyAny>>,
        null_space_acceleration: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let reference = from_arguments(
            &self.kind(),
            &[
                ("position", Some(position)),
                ("velocity", velocity),
                ("acceleration", acceleration),
                ("orientation", orientation),
                ("angular_velocity", angular_velocity),
                ("angular_acceleration", angular_acceleration),
            ],
        )?;
        self.arm.read_state(q, qd)?;
        super::tick_with_null_space(
            &mut self.arm,
            &mut self.controller,
            TrajectoryTracking::decoupling_mut,
            &reference,
            &[],
            (null_space_torque, null_space_acceleration),
        )?;
        self.arm.output(py, out)
    }

    /// x − x_d (3) of the last step.
    #[getter]
    fn position_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.last_command().position_error.as_slice())
    }

    /// δΦ (3) of the last step.
    #[getter]
    fn orientation_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(
            py,
            self.controller.last_command().orientation_error.as_slice(),
        )
    }

    /// F*₆ = (F*; M*) (6) of the last step.
    #[getter]
    fn acceleration_command<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.last_command().acceleration.as_slice())
    }

    fn __repr__(&self) -> String {
        format!(
            "osc.TrajectoryTracking(model={:?}, task={})",
            self.arm.model.name(),
            args::task_name(&self.controller.decoupling().task().selection)
        )
    }
}

impl LoopController for PyTrajectoryTracking {
    type Core = TrajectoryTracking;
    type Kind = PoseReferenceKind;

    fn core(&self) -> TrajectoryTracking {
        self.controller.clone()
    }

    fn model(&self) -> Option<&Model> {
        Some(&self.arm.model)
    }

    fn kind(&self) -> PoseReferenceKind {
        PoseReferenceKind {
            selection: self.controller.decoupling().task().selection,
        }
    }

    fn restore(&mut self, core: TrajectoryTracking) {
        self.controller = core;
    }

    fn frame(&self) -> Option<FrameId> {
        Some(self.controller.decoupling().task().frame)
    }
}

posture_methods!(
    PyTrajectoryTracking,
    |c: &mut TrajectoryTracking, p| c.decoupling_mut().set_posture(p),
    /// Configures a null-space posture (see `DynamicDecoupling.set_posture`).
);

decoupling_getters!(
    PyTrajectoryTracking,
    force:
    /// F (m) of the last step.
    state:
    /// The measured task-frame state of the last step.
);

//! `osc.GoalPositionController`: the velocity-saturated goal law of §4.3.3 (eq. 4.29-4.33)
//! with dynamic decoupling.

use osc_core::operational::controllers::GoalPositionController;
use osc_core::{FrameId, Model};
use pyo3::prelude::*;

use super::reference::{PoseSetPointKind, from_arguments};
use super::{ControlledArm, LoopController, array, servo_layer, speed_limit};
use crate::args::{self, SingularityThreshold};
use crate::errors::IntoPyResult;
use crate::model::PyModel;

/// Goal-position control with dynamic decoupling and a speed limit (§4.3.3):
///
///     F* = −k_v (v − ν ẋ_d),   ẋ_d = (k_p/k_v)(x_goal − x),   ν = sat(V_max / |ẋ_d|)
///
/// (eq. 4.29-4.33), and the same for the orientation with ω, δΦ and Ω_max. Starting at rest,
/// the frame moves on the straight line to the goal at most at V_max. F is then
/// Λ̂F* + μ̂ + p̂ and Γ = JᵀF + NᵀΓ0.
///
/// Args:
///     model, frame, task: as for `DynamicDecoupling`.
///     kp, kv: translation gains (s⁻², s⁻¹).
///     v_max: linear speed limit (m/s; default none).
///     kp_rot, kv_rot: rotation gains (default kp, kv).
///     omega_max: angular speed limit (rad/s; default none).
///     orientation_error: δΦ formula ("euler_parameters", "direction_cosines", "exact").
///     coriolis_compensation, gravity_compensation, estimate, singularity_threshold: as for
///         `DynamicDecoupling`.
///
/// In `Simulator.run(duration, controller, reference)` the reference has the entries of
/// `torque`: {"position": (3,), "orientation": (3, 3)}.
#[pyclass(name = "GoalPositionController", module = "osc")]
pub(crate) struct PyGoalPositionController {
    arm: ControlledArm,
    controller: GoalPositionController,
}

/// A speed limit for display: `inf` for none.
fn limit(v: f64) -> String {
    if v == f64::MAX {
        "inf".into()
    } else {
        v.to_string()
    }
}

#[pymethods]
impl PyGoalPositionController {
    #[new]
    #[pyo3(signature = (model, frame, kp, kv, *, v_max = None, kp_rot = None, kv_rot = None, omega_max = None, task = None, orientation_error = None, coriolis_compensation = true, gravity_compensation = true, estimate = None, singularity_threshold = SingularityThreshold::ModelSetting), text_signature = "(model, frame, kp, kv, *, v_max=None, kp_rot=None, kv_rot=None, omega_max=None, task=None, orientation_error=None, coriolis_compensation=True, gravity_compensation=True, estimate=None, singularity_threshold=...)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: PyRef<'_, PyModel>,
        frame: &Bound<'_, PyAny>,
        kp: f64,
        kv: f64,
        v_max: Option<f64>,
        kp_rot: Option<f64>,
        kv_rot: Option<f64>,
        omega_max: Option<f64>,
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
        let controller = GoalPositionController::new(
            decoupling,
            translation,
            speed_limit("v_max", v_max)?,
            rotation,
            speed_limit("omega_max", omega_max)?,
        )
        .py()?
        .with_orientation_error(args::orientation_error_kind(orientation_error)?);
        Ok(Self { arm, controller })
    }

    /// One control step: Γ (n) for the state (q, q̇) and the goal pose.
    ///
    /// Args:
    ///     q, qd: joint positions and velocities (n).
    ///     position: goal position (3, base frame).
    ///     orientation: goal orientation (3 × 3); needed unless task="position".
    ///     null_space_torque, null_space_acceleration: Γ0 or q̈0 (n) for the null space
    ///         (default: the posture of `set_posture`, if any).
    ///     out: optional (n,) float64 array for Γ.
    #[pyo3(signature = (q, qd, position, orientation = None, *, null_space_torque = None, null_space_acceleration = None, out = None))]
    #[allow(clippy::too_many_arguments)]
    fn torque<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        position: &Bound<'py, PyAny>,
        orientation: Option<&Bound<'py, PyAny>>,
        null_space_torque: Option<&Bound<'py, PyAny>>,
        null_space_acceleration: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let goal = from_arguments(
            &self.kind(),
            &[("position", Some(position)), ("orientation", orientation)],
        )?;
        self.arm.read_state(q, qd)?;
        super::tick_with_null_space(
            &mut self.arm,
            &mut self.controller,
            GoalPositionController::decoupling_mut,
            &goal,
            &[],
            (null_space_torque, null_space_acceleration),
        )?;
        self.arm.output(py, out)
    }

    /// ν ẋ_d (3) of the last step: the speed-limited commanded velocity.
    #[getter]
    fn commanded_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.commanded_velocity().as_slice())
    }

    /// V_max (m/s; inf for none).
    #[getter]
    fn v_max(&self) -> f64 {
        let v = self.controller.v_max();
        if v == f64::MAX { f64::INFINITY } else { v }
    }

    /// Ω_max (rad/s; inf for none).
    #[getter]
    fn omega_max(&self) -> f64 {
        let v = self.controller.omega_max();
        if v == f64::MAX { f64::INFINITY } else { v }
    }

    /// ν_r ω_d (3) of the last step.
    #[getter]
    fn commanded_angular_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.commanded_angular_velocity().as_slice())
    }

    fn __repr__(&self) -> String {
        format!(
            "osc.GoalPositionController(model={:?}, task={}, v_max={}, omega_max={})",
            self.arm.model.name(),
            args::task_name(&self.controller.decoupling().task().selection),
            limit(self.controller.v_max()),
            limit(self.controller.omega_max())
        )
    }
}

impl LoopController for PyGoalPositionController {
    type Core = GoalPositionController;
    type Kind = PoseSetPointKind;

    fn core(&self) -> GoalPositionController {
        self.controller.clone()
    }

    fn model(&self) -> Option<&Model> {
        Some(&self.arm.model)
    }

    fn kind(&self) -> PoseSetPointKind {
        PoseSetPointKind {
            selection: self.controller.decoupling().task().selection,
        }
    }

    fn restore(&mut self, core: GoalPositionController) {
        self.controller = core;
    }

    fn frame(&self) -> Option<FrameId> {
        Some(self.controller.decoupling().task().frame)
    }
}

posture_methods!(
    PyGoalPositionController,
    |c: &mut GoalPositionController, p| c.decoupling_mut().set_posture(p),
    /// Configures a null-space posture (see `DynamicDecoupling.set_posture`).
);

decoupling_getters!(
    PyGoalPositionController,
    force:
    /// F (m) of the last step.
    state:
    /// The measured task-frame state of the last step.
);

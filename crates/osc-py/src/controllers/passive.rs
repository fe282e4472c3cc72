//! `osc.PassiveController`: Γ = JᵀF + ĝ with F = −k_p(x − x_goal) − k_v ẋ (eq. 4.19-4.20).

use osc_core::operational::controllers::PassiveController;
use osc_core::{FrameId, Model};
use pyo3::prelude::*;

use super::reference::{PoseSetPointKind, from_arguments};
use super::{ControlledArm, LoopController, array, gains, state_dict, task_arg};
use crate::args;
use crate::errors::IntoPyResult;
use crate::model::PyModel;

/// Passive end-effector control (§4.3.1): the gradient of an attractive potential, gravity
/// compensation and dissipation,
///
///     Γ = Jᵀ F + ĝ(q),   F = (−k_p (x_p − x_goal) − k_v v ;  −k_p,r δΦ − k_v,r ω),
///
/// along the task directions. The end effector converges to the goal with the arm's own,
/// configuration-dependent inertia (no decoupling).
///
/// Args:
///     model: the robot (copied).
///     frame: the task frame.
///     kp, kv: translation gains (s⁻², s⁻¹ for a unit mass; here force per metre and per m/s).
///     kp_rot, kv_rot: rotation gains (default: kp, kv).
///     task: "pose" (default), "position", "orientation" or an (m, 6) selection.
///     orientation_error: δΦ formula, "euler_parameters" (default), "direction_cosines",
///         "exact".
///     gravity_compensation: add ĝ(q) (default true).
///     estimate: a model with the robot's kinematics providing ĝ.
///
/// In `Simulator.run(duration, controller, reference)` the reference has the entries of
/// `torque`: {"position": (3,), "orientation": (3, 3)}.
#[pyclass(name = "PassiveController", module = "osc")]
pub(crate) struct PyPassiveController {
    arm: ControlledArm,
    controller: PassiveController,
}

#[pymethods]
impl PyPassiveController {
    #[new]
    #[pyo3(signature = (model, frame, kp, kv, *, kp_rot = None, kv_rot = None, task = None, orientation_error = None, gravity_compensation = true, estimate = None))]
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
        gravity_compensation: bool,
        estimate: Option<PyRef<'_, PyModel>>,
    ) -> PyResult<Self> {
        let arm = ControlledArm::new(&model);
        let task = task_arg(&arm.model, frame, task)?;
        let (translation, rotation) = gains(kp, kv, kp_rot, kv_rot)?;
        let mut controller = PassiveController::new(&arm.model, task, translation, rotation)
            .py()?
            .with_gravity_compensation(gravity_compensation)
            .with_orientation_error(args::orientation_error_kind(orientation_error)?);
        if let Some(e) = estimate {
            controller = controller
                .with_estimate_model(&arm.model, e.model.clone())
                .py()?;
        }
        Ok(Self { arm, controller })
    }

    /// One control step: Γ (n) for the state (q, q̇) and the goal pose.
    ///
    /// Args:
    ///     q, qd: joint positions and velocities (n).
    ///     position: goal position of the frame origin (3, base frame).
    ///     orientation: goal orientation (3 × 3 rotation); needed unless task="position".
    ///     out: optional (n,) float64 array for Γ.
    #[pyo3(signature = (q, qd, position, orientation = None, *, out = None))]
    fn torque<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        position: &Bound<'py, PyAny>,
        orientation: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let goal = from_arguments(
            &self.kind(),
            &[("position", Some(position)), ("orientation", orientation)],
        )?;
        self.arm.read_state(q, qd)?;
        self.arm.tick(&mut self.controller, &goal, &[])?;
        self.arm.output(py, out)
    }

    /// F (m) of the last step.
    #[getter]
    fn force<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.force())
    }

    /// The measured task-frame state of the last step.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        state_dict(py, self.controller.state())
    }

    /// Number of joints n.
    #[getter]
    fn dof(&self) -> usize {
        self.arm.model.dof()
    }

    fn __repr__(&self) -> String {
        format!(
            "osc.PassiveController(model={:?}, task={})",
            self.arm.model.name(),
            args::task_name(&self.controller.task().selection)
        )
    }
}

impl LoopController for PyPassiveController {
    type Core = PassiveController;
    type Kind = PoseSetPointKind;

    fn core(&self) -> PassiveController {
        self.controller.clone()
    }

    fn model(&self) -> Option<&Model> {
        Some(&self.arm.model)
    }

    fn kind(&self) -> PoseSetPointKind {
        PoseSetPointKind {
            selection: self.controller.task().selection,
        }
    }

    fn restore(&mut self, core: PassiveController) {
        self.controller = core;
    }

    fn frame(&self) -> Option<FrameId> {
        Some(self.controller.task().frame)
    }
}

//! `osc.DynamicDecoupling`: F = Λ̂F* + μ̂ + p̂ (eq. 4.21), Γ = JᵀF + NᵀΓ0 (eq. 4.18, 5.11).

use osc_core::operational::controllers::DynamicDecoupling;
use osc_core::{FrameId, Model};
use pyo3::prelude::*;

use super::reference::{TaskCommandKind, from_arguments};
use super::{ControlledArm, LoopController, array, decoupling_layer, state_dict, task_arg};
use crate::args::SingularityThreshold;
use crate::arrays;
use crate::model::PyModel;

/// Dynamic decoupling of an operational task (§4.3.2):
///
///     F = Λ̂(q) F* + μ̂(q, q̇) + p̂(q)        (eq. 4.21)
///     Γ = Jᵀ F + Nᵀ Γ0                     (eq. 4.18, 5.11)
///
/// With exact estimates the task frame behaves as a unit mass, ẍ = F* (eq. 4.27), whatever the
/// null-space torque Γ0. `torque(q, qd, f_star)` does the whole step in Rust.
///
/// Args:
///     model: the robot (copied).
///     frame: the task frame (name or index).
///     task: "pose" (default, m = 6), "position", "orientation" or an (m, 6) selection.
///     coriolis_compensation: include μ̂ (§4.3.2 advises dropping a poor μ̂).
///     gravity_compensation: include p̂.
///     estimate: a model with the robot's kinematics and other dynamic parameters, from which
///         Λ̂, μ̂, p̂ are taken (e.g. `model.with_scaled_inertias(1.1)`); default: the robot's.
///     singularity_threshold: damping threshold of Λ̂ near singularities (None: exact;
///         default: the model's setting).
///
/// In `Simulator.run(duration, controller, reference)` the reference has the entries of
/// `torque`: {"f_star": (m,), "force": (m,)}.
#[pyclass(name = "DynamicDecoupling", module = "osc")]
pub(crate) struct PyDynamicDecoupling {
    arm: ControlledArm,
    controller: DynamicDecoupling,
}

#[pymethods]
impl PyDynamicDecoupling {
    #[new]
    #[pyo3(signature = (model, frame, *, task = None, coriolis_compensation = true, gravity_compensation = true, estimate = None, singularity_threshold = SingularityThreshold::ModelSetting), text_signature = "(model, frame, *, task=None, coriolis_compensation=True, gravity_compensation=True, estimate=None, singularity_threshold=...)")]
    fn new(
        model: PyRef<'_, PyModel>,
        frame: &Bound<'_, PyAny>,
        task: Option<&Bound<'_, PyAny>>,
        coriolis_compensation: bool,
        gravity_compensation: bool,
        estimate: Option<PyRef<'_, PyModel>>,
        singularity_threshold: SingularityThreshold,
    ) -> PyResult<Self> {
        let arm = ControlledArm::new(&model);
        let task = task_arg(&arm.model, frame, task)?;
        let controller = decoupling_layer(
            &model,
            task,
            coriolis_compensation,
            gravity_compensation,
            estimate,
            singularity_threshold,
        )?;
        Ok(Self { arm, controller })
    }

    /// One control step: Γ (n) for the state (q, q̇) and the desired task acceleration
    /// `f_star` (m).
    ///
    /// Args:
    ///     q, qd: joint positions and velocities (n).
    ///     f_star: F*, the input of the decoupled unit-mass task (m).
    ///     force: an operational force added to F (m), e.g. a sensed contact force.
    ///     null_space_torque: Γ0 (n), projected by Nᵀ.
    ///     null_space_acceleration: q̈0 (n), giving Γ0 = Â q̈0, projected by Nᵀ.
    ///     out: optional (n,) float64 array for Γ.
    ///
    /// Without a null-space argument the posture of `set_posture` (if any) is used.
    #[pyo3(signature = (q, qd, f_star, *, force = None, null_space_torque = None, null_space_acceleration = None, out = None))]
    #[allow(clippy::too_many_arguments)]
    fn torque<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        f_star: &Bound<'py, PyAny>,
        force: Option<&Bound<'py, PyAny>>,
        null_space_torque: Option<&Bound<'py, PyAny>>,
        null_space_acceleration: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let command = from_arguments(&self.kind(), &[("f_star", Some(f_star)), ("force", force)])?;
        self.arm.read_state(q, qd)?;
        super::tick_with_null_space(
            &mut self.arm,
            &mut self.controller,
            |c| c,
            &command,
            &[],
            (null_space_torque, null_space_acceleration),
        )?;
        self.arm.output(py, out)
    }

    /// Number of joints n.
    #[getter]
    fn dof(&self) -> usize {
        self.controller.dof()
    }

    /// Task dimension m.
    #[getter]
    fn dim(&self) -> usize {
        self.controller.dim()
    }

    /// F (m) of the last step.
    #[getter]
    fn force<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.force())
    }

    /// Λ̂ (m × m) of the last step.
    #[getter]
    fn task_inertia<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let l = self.controller.task_dynamics().inertia();
        arrays::output_matrix(py, "task_inertia", l.nrows(), l.ncols(), None, |r, c| {
            l[(r, c)]
        })
    }

    /// The measured task-frame state of the last step (dict: position, rotation,
    /// linear_velocity, angular_velocity).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        state_dict(py, self.controller.state())
    }

    fn __repr__(&self) -> String {
        format!(
            "osc.DynamicDecoupling(model={:?}, dof={}, task={})",
            self.arm.model.name(),
            self.controller.dof(),
            crate::args::task_name(&self.controller.task().selection)
        )
    }
}

impl LoopController for PyDynamicDecoupling {
    type Core = DynamicDecoupling;
    type Kind = TaskCommandKind;

    fn core(&self) -> DynamicDecoupling {
        self.controller.clone()
    }

    fn model(&self) -> Option<&Model> {
        Some(&self.arm.model)
    }

    fn kind(&self) -> TaskCommandKind {
        TaskCommandKind {
            dim: self.controller.dim(),
        }
    }

    fn restore(&mut self, core: DynamicDecoupling) {
        self.controller = core;
    }

    fn frame(&self) -> Option<FrameId> {
        Some(self.controller.task().frame)
    }
}

posture_methods!(
    PyDynamicDecoupling,
    DynamicDecoupling::set_posture,
    /// Configures a posture for the null space of a redundant arm, used by `torque` when no
    /// null-space argument is given: q̈0 = −K (q − posture) − damping · q̇ (− ∇V_limits), i.e.
    /// Γ0 = −Â(∇V0 + k_vq q̇) of §5.1.3-5.1.4, projected by Nᵀ.
    ///
    /// Args:
    ///     posture: the joint positions to attract the arm to (n).
    ///     stiffness: K (a number or n numbers, s⁻²).
    ///     damping: k_vq (s⁻¹), joint damping of the internal motion.
    ///     joint_limit_margin: also push away from the position limits inside this band.
    ///     joint_limit_stiffness: stiffness of that joint-limit potential.
);

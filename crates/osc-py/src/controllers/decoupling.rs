//! `osc.DynamicDecoupling`: F = Λ̂F* + μ̂ + p̂ (eq. 4.21), Γ = JᵀF + NᵀΓ0 (eq. 4.18, 5.11).

use osc_core::operational::controllers::DynamicDecoupling;
use pyo3::prelude::*;

use super::{Plant, Posture, array, decoupling_layer, state_dict, task_arg};
use crate::arrays;
use crate::errors::IntoPyResult;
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
///     singularity_threshold: damping threshold of Λ̂ near singularities (None: exact).
#[pyclass(name = "DynamicDecoupling", module = "osc")]
pub(crate) struct PyDynamicDecoupling {
    plant: Plant,
    controller: DynamicDecoupling,
    posture: Option<Posture>,
    f_star: Vec<f64>,
    extra: Vec<f64>,
}

#[pymethods]
impl PyDynamicDecoupling {
    #[new]
    #[pyo3(signature = (model, frame, *, task = None, coriolis_compensation = true, gravity_compensation = true, estimate = None, singularity_threshold = Some(1e-6)), text_signature = "(model, frame, *, task=None, coriolis_compensation=True, gravity_compensation=True, estimate=None, singularity_threshold=1e-06)")]
    fn new(
        model: PyRef<'_, PyModel>,
        frame: &Bound<'_, PyAny>,
        task: Option<&Bound<'_, PyAny>>,
        coriolis_compensation: bool,
        gravity_compensation: bool,
        estimate: Option<PyRef<'_, PyModel>>,
        singularity_threshold: Option<f64>,
    ) -> PyResult<Self> {
        let plant = Plant::new(&model);
        let task = task_arg(&plant.model, frame, task)?;
        let controller = decoupling_layer(
            &plant,
            task,
            coriolis_compensation,
            gravity_compensation,
            estimate,
            singularity_threshold,
        )?;
        let m = controller.dim();
        Ok(Self {
            plant,
            controller,
            posture: None,
            f_star: vec![0.0; m],
            extra: vec![0.0; m],
        })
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
        let p = &mut self.plant;
        p.read_state(q, qd)?;
        arrays::read_vector(f_star, "f_star", &mut self.f_star)?;
        if let Some(f) = force {
            arrays::read_vector(f, "force", &mut self.extra)?;
        }
        p.apply_null_space(
            &mut self.controller,
            self.posture.as_mut(),
            null_space_torque,
            null_space_acceleration,
        )?;
        self.controller
            .update(&p.model, &mut p.data, &p.q, &p.qd)
            .py()?;
        match force {
            None => self.controller.torque(&self.f_star, &mut p.tau),
            Some(_) => self
                .controller
                .torque_with_force(&self.f_star, &self.extra, &mut p.tau),
        }
        .py()?;
        p.output(py, out)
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
            self.plant.model.name(),
            self.controller.dof(),
            crate::args::task_name(&self.controller.task().selection)
        )
    }
}

posture_methods!(
    PyDynamicDecoupling,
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

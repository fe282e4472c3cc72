//! `osc.TaskHierarchy`: prioritized tasks with dynamically consistent recursive null-space
//! projection (§5.1).

use osc_core::dynamics::update_joint_space_model;
use osc_core::operational::Task;
use osc_core::redundancy::{TaskHierarchy, posture_torque};
use osc_core::{FrameId, Model};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};

use super::reference::{HierarchyKind, from_arguments};
use super::{ControlledArm, LoopController, task_arg};
use crate::args::SingularityThreshold;
use crate::arrays;
use crate::errors::{IntoPyResult, osc_error};
use crate::model::PyModel;

/// A hierarchy of operational tasks, `tasks[0]` with the highest priority:
///
///     Γ = Σ_k J_k|precᵀ F_k + P_Lᵀ Γ0,
///     F_k = Λ_k|prec (F_k* − J̇_k q̇ − J_k A⁻¹(Γ_prec,k − b − g))
///
/// with J_k|prec = J_k N_1 ⋯ N_(k-1)|prec. Each level achieves its desired acceleration F_k*
/// whenever that does not disturb the levels above, which are never disturbed by the levels
/// below.
///
/// Args:
///     model: the robot (copied).
///     tasks: a list of frame names (full pose) or (frame, task) pairs, task as for
///         `Model.jacobian` ("pose", "position", "orientation" or an (m, 6) selection).
///     singularity_threshold: damping threshold of each level's Λ (None: exact; default: the
///         model's setting).
///
/// A posture as the lowest level (`set_posture`): Γ0 = A q̈* + b + g with
/// q̈* = −K (q − posture) − k_vq q̇, projected by P_Lᵀ. In `Simulator.run(duration, controller,
/// reference)` the reference is {"f_stars": [F_1*, …, F_L*]} (each level's array with a leading
/// sample dimension for a sampled reference).
#[pyclass(name = "TaskHierarchy", module = "osc")]
pub(crate) struct PyTaskHierarchy {
    arm: ControlledArm,
    controller: TaskHierarchy,
    dims: Vec<usize>,
    gamma0: Vec<f64>,
    posture_acceleration: Vec<f64>,
}

#[pymethods]
impl PyTaskHierarchy {
    #[new]
    #[pyo3(signature = (model, tasks, *, singularity_threshold = SingularityThreshold::ModelSetting), text_signature = "(model, tasks, *, singularity_threshold=...)")]
    fn new(
        model: PyRef<'_, PyModel>,
        tasks: &Bound<'_, PyAny>,
        singularity_threshold: SingularityThreshold,
    ) -> PyResult<Self> {
        let arm = ControlledArm::new(&model);
        let mut levels: Vec<Task> = Vec::new();
        for item in tasks
            .try_iter()
            .map_err(|_| osc_error("`tasks` must be a list of frames or (frame, task) pairs"))?
        {
            let item = item?;
            let task = match item.cast::<PyTuple>() {
                Ok(t) if t.len() == 2 => {
                    task_arg(&arm.model, &t.get_item(0)?, Some(&t.get_item(1)?))?
                }
                Ok(_) => return Err(osc_error("a task pair must be (frame, task)")),
                Err(_) => task_arg(&arm.model, &item, None)?,
            };
            levels.push(task);
        }
        let controller = TaskHierarchy::new(&arm.model, &levels)
            .py()?
            .with_policy(singularity_threshold.policy(model.policy)?)
            .py()?;
        let dims: Vec<usize> = levels.iter().map(Task::dim).collect();
        let n = arm.model.dof();
        Ok(Self {
            arm,
            controller,
            dims,
            gamma0: vec![0.0; n],
            posture_acceleration: vec![0.0; n],
        })
    }

    /// One control step: Γ (n) for the state (q, q̇) and the desired task accelerations.
    ///
    /// Args:
    ///     q, qd: joint positions and velocities (n).
    ///     f_stars: one desired acceleration F_k* (m_k) per level.
    ///     null_space_torque: Γ0 (n) for the remaining null space, projected by P_Lᵀ.
    ///     posture_acceleration: q̈* (n) of a joint-space posture level at the bottom, giving
    ///         Γ0 = A q̈* + b + g (e.g. −k_p (q − q0) − k_v q̇).
    ///     out: optional (n,) float64 array for Γ.
    ///
    /// Without a null-space argument the posture of `set_posture` (if any) is used.
    #[pyo3(signature = (q, qd, f_stars, *, null_space_torque = None, posture_acceleration = None, out = None))]
    #[allow(clippy::too_many_arguments)]
    fn torque<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        f_stars: &Bound<'py, PyAny>,
        null_space_torque: Option<&Bound<'py, PyAny>>,
        posture_acceleration: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let command = from_arguments(&self.kind(), &[("f_stars", Some(f_stars))])?;
        let p = &mut self.arm;
        p.read_state(q, qd)?;
        if null_space_torque.is_none() && posture_acceleration.is_none() {
            p.tick(&mut self.controller, &command, &[])?;
            return p.output(py, out);
        }
        // An explicit Γ0 for this call: the lower-level API of the hierarchy.
        update_joint_space_model(&p.model, &mut p.data, &p.q, &p.qd).py()?;
        match (null_space_torque, posture_acceleration) {
            (Some(_), Some(_)) => {
                return Err(osc_error(
                    "give `null_space_torque` or `posture_acceleration`, not both",
                ));
            }
            (Some(t), _) => arrays::read_vector(t, "null_space_torque", &mut self.gamma0)?,
            (None, a) => {
                if let Some(a) = a {
                    arrays::read_vector(a, "posture_acceleration", &mut self.posture_acceleration)?;
                }
                posture_torque(
                    &p.model,
                    &p.data,
                    &self.posture_acceleration,
                    &mut self.gamma0,
                )
                .py()?;
            }
        }
        let levels: Vec<&[f64]> = command
            .accelerations
            .iter()
            .zip(&self.dims)
            .map(|(a, m)| &a.as_slice()[..*m])
            .collect();
        self.controller
            .torque_from_joint_space_model(
                &p.model,
                &p.data,
                &levels,
                Some(&self.gamma0),
                &mut p.tau,
            )
            .py()?;
        p.output(py, out)
    }

    /// F_k (m_k) of every level at the last step.
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for k in 0..self.controller.len() {
            list.append(super::array(py, self.controller.force(k).py()?))?;
        }
        Ok(list)
    }

    /// The projected Jacobian J_k|prec (m_k × n) of level `k` at the last step.
    fn projected_jacobian<'py>(&self, py: Python<'py>, k: usize) -> PyResult<Bound<'py, PyAny>> {
        let j = self.controller.projected_jacobian(k).py()?;
        arrays::output_dmatrix(py, "projected_jacobian", j, None)
    }

    /// Number of levels.
    fn __len__(&self) -> usize {
        self.controller.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "osc.TaskHierarchy(model={:?}, levels={}, dims={:?})",
            self.arm.model.name(),
            self.controller.len(),
            self.dims
        )
    }
}

impl LoopController for PyTaskHierarchy {
    type Core = TaskHierarchy;
    type Kind = HierarchyKind;

    fn core(&self) -> TaskHierarchy {
        self.controller.clone()
    }

    fn model(&self) -> Option<&Model> {
        Some(&self.arm.model)
    }

    fn kind(&self) -> HierarchyKind {
        HierarchyKind {
            dims: self.dims.clone(),
        }
    }

    fn restore(&mut self, core: TaskHierarchy) {
        self.controller = core;
    }

    fn frame(&self) -> Option<FrameId> {
        self.controller.task(0).ok().map(|t| t.frame)
    }
}

posture_methods!(
    PyTaskHierarchy,
    TaskHierarchy::set_posture,
    /// Configures a posture as the lowest level, used by `torque` when no null-space argument
    /// is given: q̈* = −K (q − posture) − damping · q̇ (− ∇V_limits), Γ0 = A q̈* + b + g,
    /// projected by P_Lᵀ.
    ///
    /// Args:
    ///     posture: the joint positions to attract the arm to (n).
    ///     stiffness: K (a number or n numbers, s⁻²).
    ///     damping: k_vq (s⁻¹).
    ///     joint_limit_margin: also push away from the position limits inside this band.
    ///     joint_limit_stiffness: stiffness of that joint-limit potential.
);

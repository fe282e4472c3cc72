//! `osc.TaskHierarchy`: prioritized tasks with dynamically consistent recursive null-space
//! projection (§5.1).

use osc_core::dynamics::update_joint_space_model;
use osc_core::operational::Task;
use osc_core::redundancy::{TaskHierarchy, posture_torque};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};

use super::{Plant, task_arg};
use crate::args;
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
///     singularity_threshold: damping threshold of each level's Λ (None: exact).
#[pyclass(name = "TaskHierarchy", module = "osc")]
pub(crate) struct PyTaskHierarchy {
    plant: Plant,
    hierarchy: TaskHierarchy,
    dims: Vec<usize>,
    f_stars: Vec<Vec<f64>>,
    gamma0: Vec<f64>,
}

#[pymethods]
impl PyTaskHierarchy {
    #[new]
    #[pyo3(signature = (model, tasks, *, singularity_threshold = Some(1e-6)), text_signature = "(model, tasks, *, singularity_threshold=1e-06)")]
    fn new(
        model: PyRef<'_, PyModel>,
        tasks: &Bound<'_, PyAny>,
        singularity_threshold: Option<f64>,
    ) -> PyResult<Self> {
        let plant = Plant::new(&model);
        let mut levels: Vec<Task> = Vec::new();
        for item in tasks
            .try_iter()
            .map_err(|_| osc_error("`tasks` must be a list of frames or (frame, task) pairs"))?
        {
            let item = item?;
            let task = match item.cast::<PyTuple>() {
                Ok(t) if t.len() == 2 => {
                    task_arg(&plant.model, &t.get_item(0)?, Some(&t.get_item(1)?))?
                }
                Ok(_) => return Err(osc_error("a task pair must be (frame, task)")),
                Err(_) => task_arg(&plant.model, &item, None)?,
            };
            levels.push(task);
        }
        let hierarchy = TaskHierarchy::new(&plant.model, &levels)
            .py()?
            .with_policy(args::inversion_policy(singularity_threshold)?)
            .py()?;
        let dims: Vec<usize> = levels.iter().map(Task::dim).collect();
        let n = plant.model.dof();
        Ok(Self {
            plant,
            hierarchy,
            f_stars: dims.iter().map(|m| vec![0.0; *m]).collect(),
            dims,
            gamma0: vec![0.0; n],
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
        let items: Vec<Bound<'py, PyAny>> = f_stars
            .try_iter()
            .map_err(|_| osc_error("`f_stars` must be a sequence of arrays, one per level"))?
            .collect::<PyResult<_>>()?;
        if items.len() != self.dims.len() {
            return Err(osc_error(format!(
                "`f_stars` must hold {} arrays (one per level), got {}",
                self.dims.len(),
                items.len()
            )));
        }
        for (k, item) in items.iter().enumerate() {
            arrays::read_vector(item, &format!("f_stars[{k}]"), &mut self.f_stars[k])?;
        }
        let p = &mut self.plant;
        p.read_state(q, qd)?;
        update_joint_space_model(&p.model, &mut p.data, &p.q, &p.qd).py()?;
        let gamma0 = match (null_space_torque, posture_acceleration) {
            (Some(_), Some(_)) => {
                return Err(osc_error(
                    "give `null_space_torque` or `posture_acceleration`, not both",
                ));
            }
            (Some(t), None) => {
                arrays::read_vector(t, "null_space_torque", &mut self.gamma0)?;
                Some(self.gamma0.as_slice())
            }
            (None, Some(a)) => {
                let mut qdd = vec![0.0; p.model.dof()];
                arrays::read_vector(a, "posture_acceleration", &mut qdd)?;
                posture_torque(&p.model, &p.data, &qdd, &mut self.gamma0).py()?;
                Some(self.gamma0.as_slice())
            }
            (None, None) => None,
        };
        let f: Vec<&[f64]> = self.f_stars.iter().map(Vec::as_slice).collect();
        self.hierarchy
            .compute(&p.model, &mut p.data, &f, gamma0, &mut p.tau)
            .py()?;
        p.output(py, out)
    }

    /// The forces F_k of every level at the last step (a list of arrays).
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for k in 0..self.hierarchy.len() {
            list.append(super::array(py, self.hierarchy.force(k).py()?))?;
        }
        Ok(list)
    }

    /// The projected Jacobian J_k|prec (m_k × n) of level `k` at the last step.
    fn projected_jacobian<'py>(&self, py: Python<'py>, k: usize) -> PyResult<Bound<'py, PyAny>> {
        let j = self.hierarchy.projected_jacobian(k).py()?;
        arrays::output_dmatrix(py, "projected_jacobian", j, None)
    }

    /// Number of levels.
    fn __len__(&self) -> usize {
        self.hierarchy.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "osc.TaskHierarchy(model={:?}, levels={}, dims={:?})",
            self.plant.model.name(),
            self.hierarchy.len(),
            self.dims
        )
    }
}

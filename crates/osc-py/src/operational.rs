//! Operational-space methods of `osc.Model` (chapter 4 and §5.1 of the notes): Λ⁻¹ = J A⁻¹ Jᵀ
//! (eq. 5.1), Λ, J̄ = A⁻¹ Jᵀ Λ (eq. 5.6), μ (eq. 5.8), p (eq. 5.9), Nᵀ = I − Jᵀ J̄ᵀ (eq. 5.11),
//! and Λ(x) in a representation (eq. 4.45).

use nalgebra::{DMatrix, Matrix6};
use osc_core::kinematics::geometric_model::{MAX_COORDINATES, coordinate_count, geometric_model};
use osc_core::operational::representation_inertia::task_inertia_in_representation;
use osc_core::operational::{
    InversionPolicy, TaskConditioning, TaskDynamics, TaskSelection, recursive_inverse_inertia,
};
use osc_core::spatial::representation::representation_left_inverse;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::{self, SingularityThreshold};
use crate::arrays;
use crate::errors::IntoPyResult;
use crate::kinematics::representations;
use crate::model::{PyModel, Workspace, detach_if};

impl PyModel {
    /// Reads the inputs of an operational-space call into `ws` and updates there the
    /// joint-space model at (q, q̇) (q̇ = 0 without `qd`) and the task dynamics of (`frame`,
    /// `task`) with the inversion policy of `threshold` (the model's setting unless given).
    /// Releases the GIL for large models.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn update_task(
        &self,
        py: Python<'_>,
        ws: &mut Workspace,
        q: &Bound<'_, PyAny>,
        qd: Option<&Bound<'_, PyAny>>,
        frame: &Bound<'_, PyAny>,
        task: Option<&Bound<'_, PyAny>>,
        threshold: SingularityThreshold,
    ) -> PyResult<TaskConditioning> {
        let id = ws.frame_id(&self.model, frame)?;
        let selection = args::task_selection(task)?;
        let policy = threshold.policy(self.policy)?;
        ws.read_q(q)?;
        if let Some(qd) = qd {
            arrays::read_vector(qd, "qd", &mut ws.qd)?;
        }
        let with_velocity = qd.is_some();
        let model = &self.model;
        detach_if(py, self.is_large(), || {
            ws.update_task_dynamics(model, id, selection, policy, with_velocity)
        })
        .py()
    }
}

/// A dict describing a [`TaskConditioning`].
fn conditioning_dict<'py>(py: Python<'py>, c: &TaskConditioning) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(
        "reciprocal_condition_estimate",
        c.reciprocal_condition_estimate,
    )?;
    d.set_item("eigenvalue_range", c.eigenvalue_range)?;
    d.set_item("regularized", c.regularized)?;
    Ok(d)
}

/// Λ, m × m, as an output array.
fn inertia_output<'py>(
    py: Python<'py>,
    name: &str,
    td: &TaskDynamics,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let l = td.inertia();
    arrays::output_matrix(py, name, l.nrows(), l.ncols(), out, |r, c| l[(r, c)])
}

/// Nᵀ = I − Jᵀ J̄ᵀ (n × n) as an output array.
fn projector_output<'py>(
    py: Python<'py>,
    td: &TaskDynamics,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let n = td.jacobian().ncols();
    let mut n_t = DMatrix::zeros(n, n);
    td.null_space_projector(&mut n_t).py()?;
    arrays::output_dmatrix(py, "null_space_projector", &n_t, out)
}

#[pymethods]
impl PyModel {
    /// The operational-space kinetic energy matrix Λ(q) = (J A⁻¹ Jᵀ)⁻¹ (eq. 4.44, 5.1) of frame
    /// `frame` (6 × 6 for the full pose, Λ0; m × m for a task selection), computed from the
    /// sparse LᵀDL factor of A without forming A⁻¹.
    ///
    /// Near a kinematic singularity Λ⁻¹ loses rank; with a `singularity_threshold` (the
    /// model's setting `Model.singularity_threshold`, 1e-6 unless changed with
    /// `with_singularity_threshold`) Λ is then the damped inverse (bounded, continuous); with
    /// `singularity_threshold=None` the exact inverse is required and a singular Λ⁻¹ raises.
    /// Every operational-space method takes the same `singularity_threshold` keyword.
    ///
    /// Args:
    ///     q: joint positions (n).
    ///     frame: frame name (or index).
    ///     task: "pose" (default), "position", "orientation" or an (m, 6) selection.
    ///     singularity_threshold: damping threshold in (0, 1) on σ_min/σ_max of Λ⁻¹, None for
    ///         the exact inverse; omitted (or `...`): the model's setting.
    ///     out: optional (m, m) float64 array to write into.
    #[pyo3(signature = (q, frame, *, task = None, singularity_threshold = SingularityThreshold::ModelSetting, out = None), text_signature = "($self, q, frame, *, task=None, singularity_threshold=..., out=None)")]
    fn task_inertia<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        task: Option<&Bound<'py, PyAny>>,
        singularity_threshold: SingularityThreshold,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        self.update_task(py, &mut ws, q, None, frame, task, singularity_threshold)?;
        inertia_output(py, "task_inertia", ws.task_dynamics(), out)
    }

    /// Λ⁻¹(q) = J A⁻¹ Jᵀ (eq. 5.1), m × m (see `task_inertia`).
    ///
    /// Args:
    ///     method: "ltdl" (default: from the sparse LᵀDL factor of A) or "recursive" (the O(n)
    ///         force-propagator recursion along the articulated-body algorithm, without A:
    ///         Λ⁻¹ = S Λ0⁻¹ Sᵀ for the task selection S). Both agree to round-off.
    #[pyo3(signature = (q, frame, *, task = None, method = None, out = None))]
    fn task_inertia_inverse<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        task: Option<&Bound<'py, PyAny>>,
        method: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let recursive = match method
            .map(|m| args::text(m, "method"))
            .transpose()?
            .as_deref()
        {
            None | Some("ltdl") => false,
            Some("recursive") => true,
            Some(other) => {
                return Err(crate::errors::osc_error(format!(
                    "`method` must be \"ltdl\" or \"recursive\", got {other:?}"
                )));
            }
        };
        let mut ws = self.workspace();
        if recursive {
            let id = ws.frame_id(&self.model, frame)?;
            let selection = args::task_selection(task)?;
            ws.read_q(q)?;
            let ws = &mut *ws;
            let full = recursive_inverse_inertia(&self.model, &mut ws.data, &ws.q, id).py()?;
            let s = selection.matrix();
            let m = selection.dim();
            let reduced = s * full * s.transpose();
            return arrays::output_matrix(py, "task_inertia_inverse", m, m, out, |r, c| {
                reduced[(r, c)]
            });
        }
        // Λ⁻¹ does not depend on how Λ is inverted: any damped policy (never an error at a
        // singularity), the model's own when it has one (its task buffers are then reused).
        let policy = match self.policy {
            InversionPolicy::Exact => InversionPolicy::default(),
            damped => damped,
        };
        let threshold = SingularityThreshold::Given(args::policy_threshold(policy));
        self.update_task(py, &mut ws, q, None, frame, task, threshold)?;
        let l = ws.task_dynamics().inertia_inverse();
        arrays::output_matrix(
            py,
            "task_inertia_inverse",
            l.nrows(),
            l.ncols(),
            out,
            |r, c| l[(r, c)],
        )
    }

    /// The operational-space centrifugal/Coriolis and gravity forces (μ, p) (m each) of frame
    /// `frame` at (q, q̇): μ = J̄ᵀ b − Λ J̇ q̇ (eq. 5.8, 4.9), p = J̄ᵀ g (eq. 5.9, 4.10), so that
    /// Λ ẍ + μ + p = F for the task (`operational_dynamics` keys `coriolis_centrifugal_force`
    /// and `gravity_force`).
    ///
    /// Returns:
    ///     (mu, p).
    #[pyo3(signature = (q, qd, frame, *, task = None, singularity_threshold = SingularityThreshold::ModelSetting), text_signature = "($self, q, qd, frame, *, task=None, singularity_threshold=...)")]
    fn task_bias<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        task: Option<&Bound<'py, PyAny>>,
        singularity_threshold: SingularityThreshold,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let mut ws = self.workspace();
        self.update_task(py, &mut ws, q, Some(qd), frame, task, singularity_threshold)?;
        let td = ws.task_dynamics();
        Ok((
            arrays::output_vector(
                py,
                "task_bias",
                td.coriolis_centrifugal_force().as_slice(),
                None,
            )?,
            arrays::output_vector(py, "task_bias", td.gravity_force().as_slice(), None)?,
        ))
    }

    /// The dynamically consistent generalized inverse J̄ = A⁻¹ Jᵀ Λ (eq. 5.6) of the task
    /// Jacobian of frame `frame`: n × m, with J J̄ = I.
    #[pyo3(signature = (q, frame, *, task = None, singularity_threshold = SingularityThreshold::ModelSetting, out = None), text_signature = "($self, q, frame, *, task=None, singularity_threshold=..., out=None)")]
    fn dynamically_consistent_inverse<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        task: Option<&Bound<'py, PyAny>>,
        singularity_threshold: SingularityThreshold,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        self.update_task(py, &mut ws, q, None, frame, task, singularity_threshold)?;
        arrays::output_dmatrix(
            py,
            "dynamically_consistent_inverse",
            ws.task_dynamics().dynamically_consistent_inverse(),
            out,
        )
    }

    /// The dynamically consistent null-space projector Nᵀ = I − Jᵀ J̄ᵀ (eq. 5.11), n × n:
    /// torques Nᵀ Γ0 produce no acceleration of the task (J A⁻¹ Nᵀ = 0).
    #[pyo3(signature = (q, frame, *, task = None, singularity_threshold = SingularityThreshold::ModelSetting, out = None), text_signature = "($self, q, frame, *, task=None, singularity_threshold=..., out=None)")]
    fn null_space_projector<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        task: Option<&Bound<'py, PyAny>>,
        singularity_threshold: SingularityThreshold,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        self.update_task(py, &mut ws, q, None, frame, task, singularity_threshold)?;
        projector_output(py, ws.task_dynamics(), out)
    }

    /// Everything of the operational-space model of frame `frame` at (q, q̇) in one call, as a
    /// dict. Each array's key is the name of the `Model` method that returns the same array
    /// on its own; the two forces of `task_bias` are named as forces:
    ///
    /// * `jacobian`: J (m × n);
    /// * `jacobian_dot_qdot`: J̇q̇ (m);
    /// * `task_inertia`: Λ (m × m, eq. 5.1);
    /// * `task_inertia_inverse`: Λ⁻¹ = J A⁻¹ Jᵀ (m × m);
    /// * `dynamically_consistent_inverse`: J̄ = A⁻¹ Jᵀ Λ (n × m, eq. 5.6);
    /// * `coriolis_centrifugal_force`: μ = J̄ᵀ b − Λ J̇q̇ (m, eq. 5.8);
    /// * `gravity_force`: p = J̄ᵀ g (m, eq. 5.9);
    /// * `null_space_projector`: Nᵀ = I − Jᵀ J̄ᵀ (n × n, eq. 5.11);
    /// * `conditioning`: a dict with `regularized` (True where Λ is the damped inverse),
    ///   `reciprocal_condition_estimate` and `eigenvalue_range`.
    #[pyo3(signature = (q, qd, frame, *, task = None, singularity_threshold = SingularityThreshold::ModelSetting), text_signature = "($self, q, qd, frame, *, task=None, singularity_threshold=...)")]
    fn operational_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        task: Option<&Bound<'py, PyAny>>,
        singularity_threshold: SingularityThreshold,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut ws = self.workspace();
        let conditioning =
            self.update_task(py, &mut ws, q, Some(qd), frame, task, singularity_threshold)?;
        let td = ws.task_dynamics();
        let d = PyDict::new(py);
        d.set_item(
            "jacobian",
            arrays::output_dmatrix(py, "jacobian", td.jacobian(), None)?,
        )?;
        d.set_item(
            "jacobian_dot_qdot",
            arrays::output_vector(
                py,
                "jacobian_dot_qdot",
                td.bias_acceleration().as_slice(),
                None,
            )?,
        )?;
        d.set_item(
            "task_inertia",
            inertia_output(py, "task_inertia", td, None)?,
        )?;
        let li = td.inertia_inverse();
        d.set_item(
            "task_inertia_inverse",
            arrays::output_matrix(
                py,
                "task_inertia_inverse",
                li.nrows(),
                li.ncols(),
                None,
                |r, c| li[(r, c)],
            )?,
        )?;
        d.set_item(
            "dynamically_consistent_inverse",
            arrays::output_dmatrix(
                py,
                "dynamically_consistent_inverse",
                td.dynamically_consistent_inverse(),
                None,
            )?,
        )?;
        d.set_item(
            "coriolis_centrifugal_force",
            arrays::output_vector(
                py,
                "coriolis_centrifugal_force",
                td.coriolis_centrifugal_force().as_slice(),
                None,
            )?,
        )?;
        d.set_item(
            "gravity_force",
            arrays::output_vector(py, "gravity_force", td.gravity_force().as_slice(), None)?,
        )?;
        d.set_item("null_space_projector", projector_output(py, td, None)?)?;
        d.set_item("conditioning", conditioning_dict(py, &conditioning)?)?;
        Ok(d)
    }

    /// The kinetic energy matrix in the operational coordinates x = (x_p; x_r) of a
    /// representation, Λ(x) = E⁻ᵀ Λ0 E⁻¹ (eq. 4.45, with the left inverse E⁺ for the redundant
    /// direction cosines and Euler parameters, whose Λ(x) is singular of rank 6):
    /// (3 + m_r) × (3 + m_r). See `pose_coordinates` for the representation names.
    #[pyo3(signature = (q, frame, position_rep = None, orientation_rep = None, *, singularity_threshold = SingularityThreshold::ModelSetting), text_signature = "($self, q, frame, position_rep=None, orientation_rep=None, *, singularity_threshold=...)")]
    fn task_inertia_in_representation<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        position_rep: Option<&Bound<'py, PyAny>>,
        orientation_rep: Option<&Bound<'py, PyAny>>,
        singularity_threshold: SingularityThreshold,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (pos, rot) = representations(position_rep, orientation_rep)?;
        let mut ws = self.workspace();
        self.update_task(py, &mut ws, q, None, frame, None, singularity_threshold)?;
        let td = ws.task_dynamics();
        let lambda0 = Matrix6::from_fn(|r, c| td.inertia()[(r, c)]);
        let task_frame = td.task().frame;
        debug_assert_eq!(td.task().selection, TaskSelection::Pose);
        let mut x = [0.0; MAX_COORDINATES];
        let m = coordinate_count(pos, rot);
        let ws = &mut *ws;
        geometric_model(
            &self.model,
            &mut ws.data,
            &ws.q,
            task_frame,
            pos,
            rot,
            &mut x,
        )
        .py()?;
        let mut e_plus = DMatrix::zeros(6, m);
        representation_left_inverse(pos, &x[..3], rot, &x[3..m], &mut e_plus).py()?;
        let mut lambda_x = DMatrix::zeros(m, m);
        task_inertia_in_representation(&lambda0, &e_plus, &mut lambda_x).py()?;
        arrays::output_dmatrix(py, "task_inertia_in_representation", &lambda_x, None)
    }
}

//! §7.1–7.2 of the notes, macro/mini structures (osc-core `macro_mini`): the class
//! `osc.MacroMini`, the split of a model into a macro- and a mini-manipulator with the
//! composed Jacobian J0 = [V J_M, J_m] and the decomposition Λ0⁻¹ = Λ_m⁻¹ + Λ̄_C.

use nalgebra::Matrix3;
use osc_core::dynamics::update_joint_space_model;
use osc_core::macro_mini::{MacroMini, OperationalBlock, ThreeDofExample};
use osc_core::operational::Task;
use osc_core::{Data, Model};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::args;
use crate::arrays;
use crate::errors::{IntoPyResult, osc_error};
use crate::model::PyModel;

/// Registers `MacroMini`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyMacroMini>()
}

/// A model split into a macro-manipulator (joints 0 .. n_M − 1) and a mini-manipulator (joints
/// n_M .. n − 1) for one operational task (§7.1–7.2 of the notes).
///
/// `MacroMini(model, split_joint, frame, task="pose")`: `split_joint` (an index or a joint
/// name) is the first joint of the mini, n_M; `task` is "pose", "position", "orientation" or
/// an (m, 6) array of orthonormal directions of [v; ω]. R_M is the frame of the macro's last
/// link (the body the first mini joint is mounted on). After `update(q)`:
///
///     V = [I −p̂_m; 0 I]                      (eq. 7.4, p_m from R_M to the point)
///     J0 = [V J_M, J_m]                      (eq. 7.3)
///     A_m = A22                              (Lemma 1)
///     Λ0⁻¹ = Λ_m⁻¹ + Λ̄_C,  Λ̄_C ⪰ 0          (eq. 7.7–7.8, Theorem 2)
///
/// computed from the LᵀDL factor of A (no inverse of A or A22 is formed). All matrices are in
/// the base frame R0; the effective mass along a unit u is 1/(uᵀ Λ⁻¹ u).
///
/// Raises:
///     OscError: n_M = 0, `split_joint` ≥ n, n_m < m (eq. 7.1: a 3-dof mini only for a
///         position or orientation task), a mini that is not one subtree or does not carry
///         the frame, an unknown frame or joint, a bad task.
#[pyclass(name = "MacroMini", module = "osc")]
pub(crate) struct PyMacroMini {
    model: Model,
    data: Data,
    q: Vec<f64>,
    qd: Vec<f64>,
    split: MacroMini,
    updated: bool,
}

/// The joint index of a `split_joint` argument (an int or a joint name).
fn joint_index(model: &Model, joint: &Bound<'_, PyAny>) -> PyResult<usize> {
    if let Ok(name) = joint.cast::<PyString>() {
        let name = name.to_cow()?;
        return model
            .joint_names()
            .position(|n| n == name.as_ref())
            .ok_or_else(|| osc_error(format!("unknown joint `{name}`")));
    }
    if !joint.is_instance_of::<pyo3::types::PyBool>()
        && let Ok(index) = joint.extract::<i64>()
    {
        return usize::try_from(index).map_err(|_| {
            osc_error(format!(
                "`split_joint` must be a joint index ≥ 0 or a joint name, got {index}"
            ))
        });
    }
    Err(osc_error(format!(
        "`split_joint` must be a joint index (int) or name (str), got {}",
        args::type_name(joint)
    )))
}

impl PyMacroMini {
    fn check_updated(&self) -> PyResult<&MacroMini> {
        if self.updated {
            Ok(&self.split)
        } else {
            Err(osc_error("MacroMini: call update(q) first"))
        }
    }
}

fn matrix3<'py>(py: Python<'py>, name: &str, m: &Matrix3<f64>) -> PyResult<Bound<'py, PyAny>> {
    arrays::output_matrix3(py, name, m)
}

#[pymethods]
impl PyMacroMini {
    #[new]
    #[pyo3(signature = (model, split_joint, frame, task = None))]
    fn new(
        model: PyRef<'_, PyModel>,
        split_joint: &Bound<'_, PyAny>,
        frame: &Bound<'_, PyAny>,
        task: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let m = model.model.clone();
        let task = Task {
            frame: args::resolve_frame(&m, frame)?,
            selection: args::task_selection(task)?,
        };
        let split_joint = joint_index(&m, split_joint)?;
        let split = MacroMini::new(&m, split_joint, task).py()?;
        let n = m.dof();
        Ok(Self {
            data: m.create_data(),
            model: m,
            q: vec![0.0; n],
            qd: vec![0.0; n],
            split,
            updated: false,
        })
    }

    /// The 3-dof macro/mini arm of the notes' example (§7.2, Fig. 7.3) with parameters I1
    /// (inertia of link 1 about axis 1), m2, m3 (point masses): joints j1 (revolute z), j2
    /// (prismatic x1), j3 (prismatic y1), frame `ee` at (q2, q3) in R1. The defaults give
    /// exactly `osc.models.macro_mini()`.
    ///
    /// Raises:
    ///     OscError: a parameter that is not finite and > 0.
    #[staticmethod]
    #[pyo3(signature = (link1_inertia = 0.8, link2_mass = 1.0, link3_mass = 0.4))]
    fn three_dof_example(
        link1_inertia: f64,
        link2_mass: f64,
        link3_mass: f64,
    ) -> PyResult<PyModel> {
        let example = ThreeDofExample::new(link1_inertia, link2_mass, link3_mass).py()?;
        Ok(PyModel::new(example.model().py()?))
    }

    /// Recomputes every quantity at the configuration q (n; A and Λ do not depend on q̇).
    ///
    /// Raises:
    ///     OscError: wrong length, NaN/inf, a singular A.
    fn update(&mut self, q: &Bound<'_, PyAny>) -> PyResult<()> {
        arrays::read_vector(q, "q", &mut self.q)?;
        arrays::check_finite("q", &self.q)?;
        self.updated = false;
        update_joint_space_model(&self.model, &mut self.data, &self.q, &self.qd).py()?;
        self.split.update(&self.model, &self.data).py()?;
        self.updated = true;
        Ok(())
    }

    /// n_M, the first joint of the mini.
    #[getter]
    fn split_joint(&self) -> usize {
        self.split.split_joint()
    }

    /// n_M, the macro's degrees of freedom.
    #[getter]
    fn macro_dof(&self) -> usize {
        self.split.macro_dof()
    }

    /// n_m, the mini's degrees of freedom.
    #[getter]
    fn mini_dof(&self) -> usize {
        self.split.mini_dof()
    }

    /// Task dimension m.
    #[getter]
    fn dim(&self) -> usize {
        self.split.dim()
    }

    /// The body (joint index) of R_M, the macro's last link.
    #[getter]
    fn macro_body(&self) -> usize {
        self.split.macro_body()
    }

    /// S_M (3 × 3), the rotation of R_M in R0.
    fn macro_rotation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        matrix3(py, "macro_rotation", self.check_updated()?.macro_rotation())
    }

    /// V = [I −p̂_m; 0 I] (6 × 6, eq. 7.4).
    fn velocity_transformation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = self.check_updated()?.velocity_transformation();
        arrays::output_column_major(
            py,
            "velocity_transformation",
            v.as_slice(),
            6,
            (0, 6),
            6,
            None,
        )
    }

    /// J_M(0) (6 × n_M): the macro's basic Jacobian at the origin of R_M.
    fn macro_jacobian<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let j = self.check_updated()?.macro_jacobian();
        arrays::output_column_major(
            py,
            "macro_jacobian",
            j.as_slice(),
            6,
            (0, 6),
            j.ncols(),
            None,
        )
    }

    /// J_m(0) (6 × n_m): the mini's basic Jacobian of the operational point, in R0.
    fn mini_jacobian<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let j = self.check_updated()?.mini_jacobian();
        arrays::output_column_major(
            py,
            "mini_jacobian",
            j.as_slice(),
            6,
            (0, 6),
            j.ncols(),
            None,
        )
    }

    /// The composed basic Jacobian J0 = [V J_M, J_m] (6 × n, eq. 7.3).
    fn basic_jacobian<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let j = self.check_updated()?.basic_jacobian();
        arrays::output_column_major(
            py,
            "basic_jacobian",
            j.as_slice(),
            6,
            (0, 6),
            j.ncols(),
            None,
        )
    }

    /// The task Jacobian J = S J0 (m × n).
    fn jacobian<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::output_dmatrix(py, "jacobian", self.check_updated()?.jacobian(), None)
    }

    /// A_m = A22 (n_m × n_m), the mini's kinetic energy matrix (Lemma 1).
    fn mini_mass_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::output_dmatrix(
            py,
            "mini_mass_matrix",
            self.check_updated()?.mini_mass_matrix(),
            None,
        )
    }

    /// Λ0⁻¹ = J A⁻¹ Jᵀ (m × m).
    fn inertia_inverse<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = self.check_updated()?.inertia_inverse();
        arrays::output_matrix(py, "inertia_inverse", v.nrows(), v.ncols(), None, |r, c| {
            v[(r, c)]
        })
    }

    /// Λ_m(0)⁻¹ = J_m A_m⁻¹ J_mᵀ (m × m), the mini's with the macro locked.
    fn mini_inertia_inverse<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = self.check_updated()?.mini_inertia_inverse();
        arrays::output_matrix(
            py,
            "mini_inertia_inverse",
            v.nrows(),
            v.ncols(),
            None,
            |r, c| v[(r, c)],
        )
    }

    /// Λ̄_C (m × m, eq. 7.8), non-negative definite: Λ0⁻¹ = Λ_m⁻¹ + Λ̄_C.
    fn coupling_inertia_inverse<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = self.check_updated()?.coupling_inertia_inverse();
        arrays::output_matrix(
            py,
            "coupling_inertia_inverse",
            v.nrows(),
            v.ncols(),
            None,
            |r, c| v[(r, c)],
        )
    }

    /// Λ0 (m × m) of the combined system.
    ///
    /// Raises:
    ///     OscError: Λ0⁻¹ singular to working precision.
    fn inertia<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = self.check_updated()?.inertia().py()?;
        arrays::output_matrix(py, "inertia", v.nrows(), v.ncols(), None, |r, c| v[(r, c)])
    }

    /// Λ_m(0) (m × m), the mini's operational kinetic energy matrix.
    ///
    /// Raises:
    ///     OscError: at a singularity of the mini (Λ_m⁻¹ singular).
    fn mini_inertia<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = self.check_updated()?.mini_inertia().py()?;
        arrays::output_matrix(py, "mini_inertia", v.nrows(), v.ncols(), None, |r, c| {
            v[(r, c)]
        })
    }

    /// The decomposition of the "linear" or "angular" block of a pose task (eq. 7.14–7.17):
    /// a dict of 3 × 3 arrays inertia_inverse (Λ_v⁻¹), mini_inertia_inverse (Λ_m(v)⁻¹),
    /// coupling_inertia_inverse (Λ̄_C(v)), and inertia (Λ_v) and mini_inertia (Λ_m(v)), None
    /// where not invertible.
    ///
    /// Raises:
    ///     OscError: a task other than "pose", a name other than "linear" / "angular".
    fn block<'py>(
        &self,
        py: Python<'py>,
        block: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let split = self.check_updated()?;
        let which = match args::text(block, "block")?.as_ref() {
            "linear" => OperationalBlock::Linear,
            "angular" => OperationalBlock::Angular,
            other => {
                return Err(osc_error(format!(
                    "`block` must be \"linear\" or \"angular\", got {other:?}"
                )));
            }
        };
        let b = split.block(which).py()?;
        let out = PyDict::new(py);
        out.set_item(
            "inertia_inverse",
            matrix3(py, "inertia_inverse", &b.inertia_inverse)?,
        )?;
        out.set_item(
            "mini_inertia_inverse",
            matrix3(py, "mini_inertia_inverse", &b.mini_inertia_inverse)?,
        )?;
        out.set_item(
            "coupling_inertia_inverse",
            matrix3(py, "coupling_inertia_inverse", &b.coupling_inertia_inverse)?,
        )?;
        match b.inertia {
            Some(l) => out.set_item("inertia", matrix3(py, "inertia", &l)?)?,
            None => out.set_item("inertia", py.None())?,
        }
        match b.mini_inertia {
            Some(l) => out.set_item("mini_inertia", matrix3(py, "mini_inertia", &l)?)?,
            None => out.set_item("mini_inertia", py.None())?,
        }
        Ok(out)
    }

    fn __repr__(&self) -> String {
        format!(
            "osc.MacroMini({}: macro joints 0..{}, mini joints {}..{}, task {})",
            self.model.name(),
            self.split.split_joint(),
            self.split.split_joint(),
            self.model.dof(),
            args::task_name(&self.split.task().selection)
        )
    }
}

//! The augmented object of §8.1 (Theorem 3) in Python: `osc.AugmentedObject`, a workspace
//! over an `osc.MultiArmRig` (osc-core `multi_arm::augmented`), with the minimum-effort
//! distribution of the object wrench among the arms (`multi_arm::distribution`, criterion (i)).

use nalgebra::{Matrix6, Vector6};
use osc_core::multi_arm::{AugmentedObject, MinimumEffort, MultiArmRig, RigData};
use pyo3::prelude::*;

use crate::arrays;
use crate::errors::{IntoPyResult, osc_error};
use crate::multi_arm::PyMultiArmRig;

/// Registers `AugmentedObject`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyAugmentedObject>()
}

/// The augmented object of a rig (§8.1, Theorem 3): the object and the N arms seen at the
/// common operational point x (the origin of the object frame O), in world axes, rows [v; ω]
/// and wrenches [f; n] with the moment about x:
///
///     Λ⊕ = Λ_L + Σ Λ_i               (eq. 8.8)
///     μ⊕ = μ_L + Σ μ_i,  p⊕ = p_L + Σ p_i   (eq. 8.10–8.11)
///     Λ⊕ ẍ + μ⊕ + p⊕ = F⊕ = Σ F_i,  Γ_i = J_iᵀ F_i   (eq. 8.9, 8.12)
///
/// Λ_i, μ_i, p_i are those of arm i alone (unconnected) for the point x fixed in its grasping
/// body, from the arm's task dynamics (Λ_i = (J_i A_i⁻¹ J_iᵀ)⁻¹); Λ_L = Λ_L(0) is the object's
/// kinetic energy matrix at x (eq. 8.4), μ_L its centrifugal/Coriolis and p_L its gravity
/// wrench. The object pose and velocity come from arm 0 (on a closed rig every arm gives the
/// same).
///
/// `AugmentedObject(rig)` builds the workspace once (a copy of the rig); `update(q, qd)`
/// recomputes everything at the stacked rig state without allocating in Rust. Every property
/// is that of the last `update` (reading one before the first `update` raises).
///
/// Raises:
///     OscError: a grasp frame attached to an arm's fixed base.
#[pyclass(name = "AugmentedObject", module = "osc")]
pub(crate) struct PyAugmentedObject {
    rig: MultiArmRig,
    data: RigData,
    augmented: AugmentedObject,
    effort: MinimumEffort,
    q: Vec<f64>,
    qd: Vec<f64>,
    updated: bool,
}

fn vector6_out<'py>(py: Python<'py>, name: &str, v: &Vector6<f64>) -> PyResult<Bound<'py, PyAny>> {
    arrays::output_vector(py, name, v.as_slice(), None)
}

fn matrix6_out<'py>(py: Python<'py>, name: &str, m: &Matrix6<f64>) -> PyResult<Bound<'py, PyAny>> {
    arrays::output_matrix(py, name, 6, 6, None, |r, c| m[(r, c)])
}

impl PyAugmentedObject {
    fn ready(&self) -> PyResult<&AugmentedObject> {
        if self.updated {
            Ok(&self.augmented)
        } else {
            Err(osc_error(
                "AugmentedObject: call `update(q, qd)` before reading the model",
            ))
        }
    }

    fn arm(&self, i: i64) -> PyResult<usize> {
        crate::multi_arm::arm_index(&self.rig, i)
    }
}

#[pymethods]
impl PyAugmentedObject {
    #[new]
    fn new(rig: PyRef<'_, PyMultiArmRig>) -> PyResult<Self> {
        let rig = rig.rig.clone();
        let augmented = AugmentedObject::new(&rig).py()?;
        Ok(Self {
            data: rig.create_data(),
            effort: MinimumEffort::new(rig.arm_count()),
            q: vec![0.0; rig.dof()],
            qd: vec![0.0; rig.dof()],
            augmented,
            rig,
            updated: false,
        })
    }

    /// Recomputes the model at the stacked rig state (q, q̇) (Σ nᵢ each, the rig's order).
    ///
    /// Raises:
    ///     OscError: wrong lengths, non-finite values, a singular A_i or Λ_i⁻¹.
    fn update(&mut self, q: &Bound<'_, PyAny>, qd: &Bound<'_, PyAny>) -> PyResult<()> {
        arrays::read_vector(q, "q", &mut self.q)?;
        arrays::read_vector(qd, "qd", &mut self.qd)?;
        arrays::check_finite("q", &self.q)?;
        arrays::check_finite("qd", &self.qd)?;
        self.updated = false;
        self.augmented
            .update(&self.rig, &mut self.data, &self.q, &self.qd)
            .py()?;
        self.updated = true;
        Ok(())
    }

    /// Number of arms N.
    #[getter]
    fn arm_count(&self) -> usize {
        self.rig.arm_count()
    }

    /// Λ⊕ = Λ_L + Σ Λ_i (6 × 6, eq. 8.8).
    #[getter]
    fn inertia<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        matrix6_out(py, "inertia", self.ready()?.inertia())
    }

    /// μ⊕ = μ_L + Σ μ_i (6, eq. 8.10).
    #[getter]
    fn coriolis_centrifugal_force<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        vector6_out(
            py,
            "coriolis_centrifugal_force",
            self.ready()?.coriolis_centrifugal_force(),
        )
    }

    /// p⊕ = p_L + Σ p_i (6, eq. 8.11).
    #[getter]
    fn gravity_force<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        vector6_out(py, "gravity_force", self.ready()?.gravity_force())
    }

    /// Λ_L(0), the object's kinetic energy matrix at x in world axes (6 × 6, eq. 8.4:
    /// [[m I, −m r̂], [m r̂, I_C + m r̂ᵀ r̂]], r from x to the centre of mass).
    #[getter]
    fn load_inertia<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        matrix6_out(py, "load_inertia", self.ready()?.load_inertia())
    }

    /// μ_L of the object at x (6): [m ω×(ω×r); ω×I_C ω + m r×(ω×(ω×r))].
    #[getter]
    fn load_coriolis_centrifugal_force<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        vector6_out(
            py,
            "load_coriolis_centrifugal_force",
            self.ready()?.load_coriolis_centrifugal_force(),
        )
    }

    /// p_L of the object at x (6): [−m g0; −m r × g0].
    #[getter]
    fn load_gravity_force<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        vector6_out(py, "load_gravity_force", self.ready()?.load_gravity_force())
    }

    /// Λ_i of arm i alone at x, world axes (6 × 6).
    fn arm_inertia<'py>(&self, py: Python<'py>, i: i64) -> PyResult<Bound<'py, PyAny>> {
        let i = self.arm(i)?;
        matrix6_out(py, "arm_inertia", self.ready()?.arm_inertia(i))
    }

    /// μ_i of arm i at x, world axes (6); includes the velocity terms of the transport from
    /// the grasp frame to x (they are inside J̇_i q̇_i of the point x).
    fn arm_coriolis_centrifugal_force<'py>(
        &self,
        py: Python<'py>,
        i: i64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let i = self.arm(i)?;
        vector6_out(
            py,
            "arm_coriolis_centrifugal_force",
            self.ready()?.arm_coriolis_centrifugal_force(i),
        )
    }

    /// p_i of arm i at x, world axes (6).
    fn arm_gravity_force<'py>(&self, py: Python<'py>, i: i64) -> PyResult<Bound<'py, PyAny>> {
        let i = self.arm(i)?;
        vector6_out(py, "arm_gravity_force", self.ready()?.arm_gravity_force(i))
    }

    /// J_i, arm i's Jacobian of the point x (6 × n_i, rows [v; ω] in world axes).
    fn arm_jacobian<'py>(&self, py: Python<'py>, i: i64) -> PyResult<Bound<'py, PyAny>> {
        let i = self.arm(i)?;
        let j = self.ready()?.arm_jacobian(i);
        arrays::output_column_major(py, "arm_jacobian", j.as_slice(), 6, (0, 6), j.ncols(), None)
    }

    /// The grasp points p_i (origins of the grasp frames) in the world: (N, 3).
    #[getter]
    fn grasp_points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let a = self.ready()?;
        let n = a.arm_count();
        arrays::output_matrix(py, "grasp_points", n, 3, None, |r, c| a.grasp_point(r)[c])
    }

    /// world_T_O, the object pose (4 × 4).
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let h = self.ready()?.pose().to_homogeneous();
        arrays::output_matrix(py, "pose", 4, 4, None, |r, c| h[(r, c)])
    }

    /// The object velocity [v; ω] at x, world axes (6).
    #[getter]
    fn twist<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        vector6_out(py, "twist", self.ready()?.twist())
    }

    /// F⊕ = Λ⊕ F* + μ⊕ + p⊕ (6, eq. 8.13 with perfect estimates): the resultant wrench at x
    /// that makes the augmented object a unit mass / unit inertia, ẍ = F* (eq. 8.14).
    ///
    /// Raises:
    ///     OscError: `f_star` not 6 finite numbers.
    fn decoupling_force<'py>(
        &self,
        py: Python<'py>,
        f_star: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let f = arrays::vector6(f_star, "f_star")?;
        arrays::check_finite("f_star", f.as_slice())?;
        let a = self.ready()?;
        vector6_out(py, "decoupling_force", &a.decoupling_force(&f))
    }

    /// Γ_i = J_iᵀ F (n_i): arm i's joint torques for an operational force F at x (world axes).
    fn arm_torque<'py>(
        &self,
        py: Python<'py>,
        i: i64,
        force: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let i = self.arm(i)?;
        let f = arrays::vector6(force, "force")?;
        arrays::check_finite("force", f.as_slice())?;
        let a = self.ready()?;
        let mut out = vec![0.0; a.arm_jacobian(i).ncols()];
        a.arm_torque(i, &f, &mut out).py()?;
        arrays::output_vector(py, "arm_torque", &out, None)
    }

    /// Minimum total actuator effort (§8.1, criterion (i)): the operational forces F_i at x
    /// (an (N, 6) array) with Σ F_i = `wrench` that minimise ½ Σ |J_iᵀ F_i|²,
    ///
    ///     F_i = M_i⁻¹ (Σ_k M_k⁻¹)⁻¹ F,   M_i = J_i J_iᵀ.
    ///
    /// Raises:
    ///     OscError: `wrench` not 6 finite numbers, an arm singular at x (M_i not invertible).
    fn minimum_effort_forces<'py>(
        &mut self,
        py: Python<'py>,
        wrench: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let w = arrays::vector6(wrench, "wrench")?;
        arrays::check_finite("wrench", w.as_slice())?;
        self.ready()?;
        let a = &self.augmented;
        let forces = self
            .effort
            .distribute((0..a.arm_count()).map(|i| a.arm_jacobian(i)), &w)
            .py()?;
        arrays::output_matrix(
            py,
            "minimum_effort_forces",
            forces.len(),
            6,
            None,
            |r, c| forces[r][c],
        )
    }

    /// The stacked joint torques (Σ nᵢ) Γ_i = J_iᵀ F_i of `minimum_effort_forces(wrench)`: they
    /// apply `wrench` to the object at x through the arms (at rest with g = 0 the object gets
    /// ẍ = Λ⊕⁻¹ `wrench`, Theorem 3).
    ///
    /// Raises:
    ///     OscError: as `minimum_effort_forces`; `out` of the wrong shape.
    #[pyo3(signature = (wrench, out = None))]
    fn minimum_effort_torques<'py>(
        &mut self,
        py: Python<'py>,
        wrench: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let w = arrays::vector6(wrench, "wrench")?;
        arrays::check_finite("wrench", w.as_slice())?;
        self.ready()?;
        let mut tau = vec![0.0; self.rig.dof()];
        self.effort
            .torques(&self.rig, &self.augmented, &w, &mut tau)
            .py()?;
        arrays::output_vector(py, "minimum_effort_torques", &tau, out)
    }

    fn __repr__(&self) -> String {
        format!(
            "osc.AugmentedObject(arms={}, dof={}, updated={})",
            self.rig.arm_count(),
            self.rig.dof(),
            self.updated
        )
    }
}

//! Redundancy methods of `osc.Model` (§5.1.3-5.1.4 of the notes): the A-weighted null-space
//! torque of a posture potential and the combined dissipation of a redundant arm.

use nalgebra::DMatrix;
use osc_core::redundancy::{
    JointLimitPotential, PosturePotential, dissipation_matrix, dissipative_torque,
    null_space_torque,
};
use pyo3::prelude::*;

use crate::args::SingularityThreshold;
use crate::arrays;
use crate::errors::IntoPyResult;
use crate::model::PyModel;

#[pymethods]
impl PyModel {
    /// The null-space torque Γ0 = −A(q)(∇V0(q) + k_vq q̇) (n) of §5.1.3-5.1.4, with the posture
    /// potential V0 = ½ Σ k_i (q_i − posture_i)² (plus, with `joint_limit_margin`, a penalty in
    /// that band next to the position limits). Project it with `null_space_projector` (or pass
    /// it as `null_space_torque=` to a controller): Nᵀ Γ0 moves the arm only in the null space
    /// of the task.
    ///
    /// Args:
    ///     q, qd: joint positions and velocities (n).
    ///     posture: the attracting joint positions (n).
    ///     stiffness: k_i (a number or n numbers, ≥ 0).
    ///     damping: k_vq ≥ 0.
    #[pyo3(signature = (q, qd, posture, stiffness, damping, *, joint_limit_margin = None, joint_limit_stiffness = 0.0, out = None))]
    #[allow(clippy::too_many_arguments)]
    fn null_space_torque<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        posture: &Bound<'py, PyAny>,
        stiffness: &Bound<'py, PyAny>,
        damping: f64,
        joint_limit_margin: Option<f64>,
        joint_limit_stiffness: f64,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.model.dof();
        let mut ws = self.workspace();
        ws.read_q_qd(q, qd)?;
        let target = arrays::vector(posture, "posture", Some(n))?;
        let k = match stiffness.extract::<f64>() {
            Ok(k) => vec![k; n],
            Err(_) => arrays::vector(stiffness, "stiffness", Some(n))?,
        };
        let potential = PosturePotential::new(&target, &k).py()?;
        let model = &self.model;
        let ws = &mut *ws;
        let data = &mut ws.data;
        osc_core::dynamics::update_joint_space_model(model, data, &ws.q, &ws.qd).py()?;
        let mut gamma0 = vec![0.0; n];
        null_space_torque(model, data, &potential, damping, &ws.q, &ws.qd, &mut gamma0).py()?;
        if let Some(margin) = joint_limit_margin {
            let limits = JointLimitPotential::new(model, margin, joint_limit_stiffness).py()?;
            // the torque is linear in the potential: add −A ∇V_limits (no second damping term)
            null_space_torque(model, data, &limits, 0.0, &ws.q, &ws.qd, &mut ws.third).py()?;
            for (g, l) in gamma0.iter_mut().zip(&ws.third) {
                *g += l;
            }
        }
        arrays::output_vector(py, "null_space_torque", &gamma0, out)
    }

    /// The combined dissipation of a redundant arm (§5.1.3): Γ_dis = −k_v JᵀΛJ q̇ +
    /// Nᵀ(−k_vq A q̇) = −D(q) q̇ (n) for the task of frame `frame`; D ≻ 0 iff k_v, k_vq > 0.
    #[pyo3(signature = (q, qd, frame, k_v, k_vq, *, task = None, singularity_threshold = SingularityThreshold::ModelSetting), text_signature = "($self, q, qd, frame, k_v, k_vq, *, task=None, singularity_threshold=...)")]
    #[allow(clippy::too_many_arguments)]
    fn dissipative_torque<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        k_v: f64,
        k_vq: f64,
        task: Option<&Bound<'py, PyAny>>,
        singularity_threshold: SingularityThreshold,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        self.update_task(py, &mut ws, q, Some(qd), frame, task, singularity_threshold)?;
        let model = &self.model;
        let mut tau = vec![0.0; model.dof()];
        let ws = &mut *ws;
        let td = &ws.task.as_ref().expect("updated above").1;
        dissipative_torque(model, &ws.data, td, k_v, k_vq, &ws.qd, &mut tau).py()?;
        arrays::output_vector(py, "dissipative_torque", &tau, None)
    }

    /// The dissipation matrix D(q) = (k_v − k_vq) JᵀΛJ + k_vq A (n × n) of §5.1.3, with
    /// `dissipative_torque` = −D q̇.
    #[pyo3(signature = (q, frame, k_v, k_vq, *, task = None, singularity_threshold = SingularityThreshold::ModelSetting), text_signature = "($self, q, frame, k_v, k_vq, *, task=None, singularity_threshold=...)")]
    #[allow(clippy::too_many_arguments)]
    fn dissipation_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        k_v: f64,
        k_vq: f64,
        task: Option<&Bound<'py, PyAny>>,
        singularity_threshold: SingularityThreshold,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        self.update_task(py, &mut ws, q, None, frame, task, singularity_threshold)?;
        let model = &self.model;
        let n = model.dof();
        let mut d = DMatrix::zeros(n, n);
        let ws = &mut *ws;
        let td = &ws.task.as_ref().expect("updated above").1;
        dissipation_matrix(model, &ws.data, td, k_v, k_vq, &mut d).py()?;
        arrays::output_dmatrix(py, "dissipation_matrix", &d, None)
    }
}

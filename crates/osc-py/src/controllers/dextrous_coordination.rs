//! `osc.DextrousCoordination`: dextrous dynamic coordination of a macro/mini manipulator
//! (§7.3, eq. 7.19–7.21).

use osc_core::macro_mini::{DextrousCoordination, NullSpaceGradient};
use osc_core::redundancy::JointLimitPotential;
use osc_core::{FrameId, Model};
use pyo3::prelude::*;

use super::reference::{PoseReferenceKind, from_arguments};
use super::{ControlledArm, LoopController, array, servo_layer};
use crate::args::{self, SingularityThreshold};
use crate::arrays;
use crate::errors::{IntoPyResult, osc_error};
use crate::model::PyModel;

/// Dextrous dynamic coordination of a macro/mini manipulator (§7.3): whole-system trajectory
/// tracking (eq. 4.34 through eq. 5.7) plus the null-space torque
///
///     V = k_d Σ_{i ≥ split} (q_i − (q̄_i + q_i)/2)²          (eq. 7.19)
///     Γ_nd = [I − Jᵀ J̄ᵀ] Γ0                                   (eq. 7.20–7.21)
///
/// with Γ0 = −∇V − k_vq A q̇ (gradient="unweighted", eq. 7.20 as printed, the default) or
/// Γ0 = −A(∇V + k_vq q̇) (gradient="mass_weighted", eq. 5.18; on a heavy macro it reaches the
/// macro only in proportion to the mini/macro mass ratio, so the return is slow), plus joint-limit
/// avoidance and the gravity of the internal motions (Nᵀ g). Joints 0..split are the macro,
/// split..n the mini (1 ≤ split < n).
///
/// Args:
///     model, frame, task: as for `TrajectoryTracking` (task "position" or "pose").
///     split: index of the first mini joint.
///     kp, kv: translation gains (s⁻², s⁻¹); kp_rot, kv_rot: rotation gains (default kp, kv).
///     mid_range_gain: k_d of eq. 7.19 (default 0).
///     dissipation: k_vq of §5.1.3 (default 0).
///     working_lower, working_upper: the bounds of eq. 7.19 for the mini joints (n − split
///         each; default the model's joint limits).
///     joint_limit_margin, joint_limit_stiffness: joint-limit avoidance (off by default).
///     gradient: "unweighted" (default) or "mass_weighted".
///     orientation_error, coriolis_compensation, gravity_compensation, singularity_threshold:
///         as for `TrajectoryTracking` (no estimate model).
///
/// In `Simulator.run(duration, controller, reference)` the reference has the entries of
/// `torque`, as for `TrajectoryTracking`.
#[pyclass(name = "DextrousCoordination", module = "osc")]
pub(crate) struct PyDextrousCoordination {
    arm: ControlledArm,
    controller: DextrousCoordination,
}

#[pymethods]
impl PyDextrousCoordination {
    #[new]
    #[pyo3(signature = (model, frame, split, kp, kv, *, kp_rot = None, kv_rot = None, task = None, mid_range_gain = 0.0, dissipation = 0.0, working_lower = None, working_upper = None, joint_limit_margin = None, joint_limit_stiffness = 0.0, gradient = None, orientation_error = None, coriolis_compensation = true, gravity_compensation = true, singularity_threshold = SingularityThreshold::ModelSetting), text_signature = "(model, frame, split, kp, kv, *, kp_rot=None, kv_rot=None, task=None, mid_range_gain=0.0, dissipation=0.0, working_lower=None, working_upper=None, joint_limit_margin=None, joint_limit_stiffness=0.0, gradient=None, orientation_error=None, coriolis_compensation=True, gravity_compensation=True, singularity_threshold=...)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: PyRef<'_, PyModel>,
        frame: &Bound<'_, PyAny>,
        split: &Bound<'_, PyAny>,
        kp: f64,
        kv: f64,
        kp_rot: Option<f64>,
        kv_rot: Option<f64>,
        task: Option<&Bound<'_, PyAny>>,
        mid_range_gain: f64,
        dissipation: f64,
        working_lower: Option<&Bound<'_, PyAny>>,
        working_upper: Option<&Bound<'_, PyAny>>,
        joint_limit_margin: Option<f64>,
        joint_limit_stiffness: f64,
        gradient: Option<&Bound<'_, PyAny>>,
        orientation_error: Option<&Bound<'_, PyAny>>,
        coriolis_compensation: bool,
        gravity_compensation: bool,
        singularity_threshold: SingularityThreshold,
    ) -> PyResult<Self> {
        let split: i64 = split.extract().map_err(|_| {
            osc_error("`split` must be an integer (the index of the first mini joint)")
        })?;
        let n = model.model.dof();
        let split = usize::try_from(split).unwrap_or(usize::MAX);
        let arm = ControlledArm::new(&model);
        let (decoupling, translation, rotation) = servo_layer(
            &model,
            frame,
            task,
            (kp, kv, kp_rot, kv_rot),
            coriolis_compensation,
            gravity_compensation,
            None,
            singularity_threshold,
        )?;
        let mut controller =
            DextrousCoordination::new(&model.model, decoupling, split, translation, rotation)
                .py()?
                .with_mid_range_gain(mid_range_gain)
                .py()?
                .with_dissipation(dissipation)
                .py()?
                .with_gradient(gradient_kind(gradient)?)
                .with_orientation_error(args::orientation_error_kind(orientation_error)?);
        match (working_lower, working_upper) {
            (None, None) => {}
            (Some(lo), Some(hi)) => {
                let lo = arrays::vector(lo, "working_lower", Some(n - split))?;
                let hi = arrays::vector(hi, "working_upper", Some(n - split))?;
                controller = controller.with_working_range(&lo, &hi).py()?;
            }
            _ => {
                return Err(osc_error(
                    "give both `working_lower` and `working_upper`, or neither",
                ));
            }
        }
        if let Some(margin) = joint_limit_margin {
            let limits =
                JointLimitPotential::new(&model.model, margin, joint_limit_stiffness).py()?;
            controller = controller.with_joint_limit_avoidance(limits).py()?;
        }
        Ok(Self { arm, controller })
    }

    /// One control step: Γ (n) for the state (q, q̇) and the reference at this instant
    /// (arguments as for `TrajectoryTracking.torque`, without the null-space inputs).
    #[pyo3(signature = (q, qd, position, velocity = None, acceleration = None, orientation = None, angular_velocity = None, angular_acceleration = None, *, out = None))]
    #[allow(clippy::too_many_arguments)]
    fn torque<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        position: &Bound<'py, PyAny>,
        velocity: Option<&Bound<'py, PyAny>>,
        acceleration: Option<&Bound<'py, PyAny>>,
        orientation: Option<&Bound<'py, PyAny>>,
        angular_velocity: Option<&Bound<'py, PyAny>>,
        angular_acceleration: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let reference = from_arguments(
            &self.kind(),
            &[
                ("position", Some(position)),
                ("velocity", velocity),
                ("acceleration", acceleration),
                ("orientation", orientation),
                ("angular_velocity", angular_velocity),
                ("angular_acceleration", angular_acceleration),
            ],
        )?;
        self.arm.read_state(q, qd)?;
        self.arm.tick(&mut self.controller, &reference, &[])?;
        self.arm.output(py, out)
    }

    /// Index of the first mini joint.
    #[getter]
    fn split(&self) -> usize {
        self.controller.split()
    }

    /// The mid-range posture (n; the macro entries are 0 and carry no stiffness).
    #[getter]
    fn mid_range<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.mid_range())
    }

    /// V of eq. 7.19 at q.
    fn mid_range_potential(&self, q: &Bound<'_, PyAny>) -> PyResult<f64> {
        let q = arrays::vector(q, "q", Some(self.arm.model.dof()))?;
        arrays::check_finite("q", &q)?;
        let v = self.controller.mid_range_potential(&q);
        if !v.is_finite() {
            return Err(osc_error(format!(
                "the mid-range potential overflows at this `q` (V = {v})"
            )));
        }
        Ok(v)
    }

    /// Nᵀ Γ0 (n) of the last step: Γ_nd of eq. 7.21 with the limit avoidance, the
    /// dissipation and the gravity of the internal motions.
    #[getter]
    fn null_space_torque<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.null_space_torque())
    }

    /// Γ0 (n) of the last step, before the projection.
    #[getter]
    fn unprojected_null_space_torque<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.unprojected_null_space_torque())
    }

    /// x − x_d (3) of the last step.
    #[getter]
    fn position_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.last_command().position_error.as_slice())
    }

    /// δΦ (3) of the last step.
    #[getter]
    fn orientation_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(
            py,
            self.controller.last_command().orientation_error.as_slice(),
        )
    }

    fn __repr__(&self) -> String {
        format!(
            "osc.DextrousCoordination(model={:?}, task={}, split={})",
            self.arm.model.name(),
            args::task_name(&self.controller.decoupling().task().selection),
            self.controller.split()
        )
    }
}

/// The form of Γ0 from its name.
fn gradient_kind(gradient: Option<&Bound<'_, PyAny>>) -> PyResult<NullSpaceGradient> {
    let Some(g) = gradient else {
        return Ok(NullSpaceGradient::default());
    };
    let name = crate::args::text(g, "gradient")?;
    match name.as_ref() {
        "mass_weighted" => Ok(NullSpaceGradient::MassWeighted),
        "unweighted" => Ok(NullSpaceGradient::Unweighted),
        other => Err(osc_error(format!(
            "`gradient` must be \"mass_weighted\" or \"unweighted\", got {other:?}"
        ))),
    }
}

impl LoopController for PyDextrousCoordination {
    type Core = DextrousCoordination;
    type Kind = PoseReferenceKind;

    fn core(&self) -> DextrousCoordination {
        self.controller.clone()
    }

    fn model(&self) -> Option<&Model> {
        Some(&self.arm.model)
    }

    fn kind(&self) -> PoseReferenceKind {
        PoseReferenceKind {
            selection: self.controller.decoupling().task().selection,
        }
    }

    fn restore(&mut self, core: DextrousCoordination) {
        self.controller = core;
    }

    fn frame(&self) -> Option<FrameId> {
        Some(self.controller.decoupling().task().frame)
    }
}

decoupling_getters!(
    PyDextrousCoordination,
    force:
    /// F (m) of the last step.
    state:
    /// The measured task-frame state of the last step.
);

//! `osc.UnifiedMotionForce`: unified motion and force control (§4.4.3-4.4.4, eq. 4.48-4.53).

use nalgebra::Matrix3;
use osc_core::operational::TaskSelection;
use osc_core::operational::controllers::{
    ForceDamping, ForceGains, MotionForceReference, UnifiedMotionForce,
};
use osc_core::operational::selection::{TaskFrameAttachment, TaskFrameSelection};
use pyo3::prelude::*;

use super::{Plant, Posture, array, decoupling_layer, gains, pose_reference, task_arg};
use crate::args;
use crate::arrays;
use crate::errors::{IntoPyResult, osc_error};
use crate::model::PyModel;
use crate::representations::axes_arg;

/// Unified motion and force control of the end-effector frame (§4.4.4), on the full 6-dof
/// task:
///
///     F0 = Λ̂0 Ω F*_motion + μ̂0 + p̂0 + Λ̂0 Ω̄ F*_force + F_sensor      (eq. 4.50-4.52)
///     F*_force = −k_f (F_s − F_d) − k_vf Ḟ_s   (or − k_vf ϑ with damping="velocity")
///     Γ = J0ᵀ F0 + Nᵀ Γ0                                              (eq. 4.53)
///
/// Ω, Ω̄ (eq. 4.39-4.40) come from the task frames: `motion_axes[i]` true means free motion
/// along axis i of `force_frame` (false: force control), `rotation_axes[i]` the same about the
/// axes of `moment_frame`. F*_motion is the trajectory-tracking law.
///
/// Args:
///     model, frame: the robot and the end-effector frame.
///     kp, kv, kp_rot, kv_rot: motion gains (as `TrajectoryTracking`).
///     kf, kvf: force-loop gains; kf_moment, kvf_moment: moment-loop gains (default kf, kvf).
///     motion_axes, rotation_axes: 3 booleans each (default all free).
///     force_frame, moment_frame: task frame orientations (3 × 3, default identity; in the base
///         frame, or in end-effector coordinates with attachment="end_effector").
///     attachment: "base" (default) or "end_effector".
///     damping: "velocity" (default, −k_vf ϑ) or "force_rate" (−k_vf Ḟ_s; Ḟ_s from
///         `sensed_force_rate` or the backward difference over `sample_period`).
///     sample_period: controller period (s) for damping="force_rate".
///     orientation_error, coriolis_compensation, gravity_compensation, estimate,
///         singularity_threshold: as for `TrajectoryTracking`.
#[pyclass(name = "UnifiedMotionForce", module = "osc")]
pub(crate) struct PyUnifiedMotionForce {
    plant: Plant,
    controller: UnifiedMotionForce,
    posture: Option<Posture>,
}

#[pymethods]
impl PyUnifiedMotionForce {
    #[new]
    #[pyo3(signature = (model, frame, kp, kv, kf, kvf, *, kp_rot = None, kv_rot = None, kf_moment = None, kvf_moment = None, motion_axes = None, rotation_axes = None, force_frame = None, moment_frame = None, attachment = None, damping = None, sample_period = None, orientation_error = None, coriolis_compensation = true, gravity_compensation = true, estimate = None, singularity_threshold = Some(1e-6)), text_signature = "(model, frame, kp, kv, kf, kvf, *, kp_rot=None, kv_rot=None, kf_moment=None, kvf_moment=None, motion_axes=None, rotation_axes=None, force_frame=None, moment_frame=None, attachment=None, damping=None, sample_period=None, orientation_error=None, coriolis_compensation=True, gravity_compensation=True, estimate=None, singularity_threshold=1e-06)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: PyRef<'_, PyModel>,
        frame: &Bound<'_, PyAny>,
        kp: f64,
        kv: f64,
        kf: f64,
        kvf: f64,
        kp_rot: Option<f64>,
        kv_rot: Option<f64>,
        kf_moment: Option<f64>,
        kvf_moment: Option<f64>,
        motion_axes: Option<&Bound<'_, PyAny>>,
        rotation_axes: Option<&Bound<'_, PyAny>>,
        force_frame: Option<&Bound<'_, PyAny>>,
        moment_frame: Option<&Bound<'_, PyAny>>,
        attachment: Option<&Bound<'_, PyAny>>,
        damping: Option<&Bound<'_, PyAny>>,
        sample_period: Option<f64>,
        orientation_error: Option<&Bound<'_, PyAny>>,
        coriolis_compensation: bool,
        gravity_compensation: bool,
        estimate: Option<PyRef<'_, PyModel>>,
        singularity_threshold: Option<f64>,
    ) -> PyResult<Self> {
        let plant = Plant::new(&model);
        let task = task_arg(&plant.model, frame, None)?;
        debug_assert_eq!(task.selection, TaskSelection::Pose);
        let (translation, rotation) = gains(kp, kv, kp_rot, kv_rot)?;
        let force_gains = ForceGains::new(kf, kvf).py()?;
        let moment_gains =
            ForceGains::new(kf_moment.unwrap_or(kf), kvf_moment.unwrap_or(kvf)).py()?;
        let motion_axes = motion_axes
            .map(|a| axes_arg(a, "motion_axes"))
            .transpose()?
            .unwrap_or([true; 3]);
        let rotation_axes = rotation_axes
            .map(|a| axes_arg(a, "rotation_axes"))
            .transpose()?
            .unwrap_or([true; 3]);
        let rf = force_frame
            .map(|f| arrays::matrix3(f, "force_frame"))
            .transpose()?
            .unwrap_or_else(Matrix3::identity);
        let rm = moment_frame
            .map(|f| arrays::matrix3(f, "moment_frame"))
            .transpose()?
            .unwrap_or_else(Matrix3::identity);
        let attachment = match attachment {
            None => TaskFrameAttachment::Base,
            Some(a) => match args::text(a, "attachment")?.as_ref() {
                "base" => TaskFrameAttachment::Base,
                "end_effector" => TaskFrameAttachment::EndEffector,
                other => {
                    return Err(osc_error(format!(
                        "`attachment` must be \"base\" or \"end_effector\", got {other:?}"
                    )));
                }
            },
        };
        let selection =
            TaskFrameSelection::new(attachment, &rf, motion_axes, &rm, rotation_axes).py()?;
        let damping = match damping {
            None => ForceDamping::Velocity,
            Some(d) => match args::text(d, "damping")?.as_ref() {
                "velocity" => ForceDamping::Velocity,
                "force_rate" => ForceDamping::ForceRate {
                    sample_period: sample_period.ok_or_else(|| {
                        osc_error("damping=\"force_rate\" needs `sample_period` (s)")
                    })?,
                },
                other => {
                    return Err(osc_error(format!(
                        "`damping` must be \"velocity\" or \"force_rate\", got {other:?}"
                    )));
                }
            },
        };
        let decoupling = decoupling_layer(
            &plant,
            task,
            coriolis_compensation,
            gravity_compensation,
            estimate,
            singularity_threshold,
        )?;
        let controller = UnifiedMotionForce::new(
            decoupling,
            selection,
            translation,
            rotation,
            force_gains,
            moment_gains,
            damping,
        )
        .py()?
        .with_orientation_error(args::orientation_error_kind(orientation_error)?);
        Ok(Self {
            plant,
            controller,
            posture: None,
        })
    }

    /// One control step: Γ (n) for the state (q, q̇), the motion reference and the forces.
    ///
    /// Args:
    ///     q, qd: joint positions and velocities (n).
    ///     position, orientation: the motion reference x_d (3), R_d (3 × 3); only their
    ///         motion-controlled components matter.
    ///     desired_force: F_d = (force; moment) (6, base frame) to apply to the environment.
    ///     sensed_force: F_s (6, base frame), the sensed contact wrench applied by the end
    ///         effector.
    ///     velocity, acceleration, angular_velocity, angular_acceleration: reference
    ///         derivatives (3 each, default 0).
    ///     sensed_force_rate: Ḟ_s (6) for damping="force_rate" (default: backward difference).
    ///     null_space_torque, null_space_acceleration: Γ0 or q̈0 (n).
    ///     out: optional (n,) float64 array for Γ.
    #[pyo3(signature = (q, qd, position, orientation, desired_force, sensed_force, *, velocity = None, acceleration = None, angular_velocity = None, angular_acceleration = None, sensed_force_rate = None, null_space_torque = None, null_space_acceleration = None, out = None))]
    #[allow(clippy::too_many_arguments)]
    fn torque<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        position: &Bound<'py, PyAny>,
        orientation: &Bound<'py, PyAny>,
        desired_force: &Bound<'py, PyAny>,
        sensed_force: &Bound<'py, PyAny>,
        velocity: Option<&Bound<'py, PyAny>>,
        acceleration: Option<&Bound<'py, PyAny>>,
        angular_velocity: Option<&Bound<'py, PyAny>>,
        angular_acceleration: Option<&Bound<'py, PyAny>>,
        sensed_force_rate: Option<&Bound<'py, PyAny>>,
        null_space_torque: Option<&Bound<'py, PyAny>>,
        null_space_acceleration: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let motion = pose_reference(
            &TaskSelection::Pose,
            Some(position),
            velocity,
            acceleration,
            Some(orientation),
            angular_velocity,
            angular_acceleration,
        )?;
        let reference = MotionForceReference {
            motion,
            desired_force: arrays::vector6(desired_force, "desired_force")?,
            sensed_force: arrays::vector6(sensed_force, "sensed_force")?,
            sensed_force_rate: sensed_force_rate
                .map(|r| arrays::vector6(r, "sensed_force_rate"))
                .transpose()?,
        };
        let p = &mut self.plant;
        p.read_state(q, qd)?;
        p.apply_null_space(
            self.controller.decoupling_mut(),
            self.posture.as_mut(),
            null_space_torque,
            null_space_acceleration,
        )?;
        self.controller
            .compute(&p.model, &mut p.data, &p.q, &p.qd, &reference, &mut p.tau)
            .py()?;
        p.output(py, out)
    }

    /// Forgets the previous sensed force (the difference estimate of Ḟ_s restarts at zero).
    fn reset(&mut self) {
        self.controller.reset();
    }

    /// (Ω, Ω̄) (6 × 6 each) of the last step.
    #[getter]
    fn selection_matrices<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let s = self.controller.selection_matrices();
        Ok((
            arrays::output_matrix(py, "omega", 6, 6, None, |r, c| s.omega[(r, c)])?,
            arrays::output_matrix(py, "omega_bar", 6, 6, None, |r, c| s.omega_bar[(r, c)])?,
        ))
    }

    /// F*_force (6) of the last step (before Ω̄).
    #[getter]
    fn force_command<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.force_command().as_slice())
    }

    /// F*_motion (6) of the last step (before Ω).
    #[getter]
    fn motion_command<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.motion_command().acceleration.as_slice())
    }

    fn __repr__(&self) -> String {
        format!(
            "osc.UnifiedMotionForce(model={:?})",
            self.plant.model.name()
        )
    }
}

posture_methods!(
    PyUnifiedMotionForce,
    /// Configures a null-space posture (see `DynamicDecoupling.set_posture`).
);

decoupling_getters!(
    PyUnifiedMotionForce,
    force:
    /// F0 (6) of the last step.
    state:
    /// The measured end-effector state of the last step.
);

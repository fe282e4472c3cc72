//! `osc.UnifiedMotionForce`: unified motion and force control (§4.4.3-4.4.4, eq. 4.48-4.53).

use nalgebra::Matrix3;
use osc_core::controller::SensedWrench;
use osc_core::kinematics::frame_pose;
use osc_core::operational::TaskSelection;
use osc_core::operational::controllers::{ForceDamping, ForceGains, UnifiedMotionForce};
use osc_core::operational::selection::{TaskFrameAttachment, TaskFrameSelection};
use osc_core::spatial::SpatialForce;
use osc_core::{FrameId, Model};
use pyo3::prelude::*;

use super::reference::{MotionForceKind, from_arguments};
use super::{ControlledArm, LoopController, array, decoupling_layer, gains, task_arg};
use crate::args::resolve_frame;
use crate::args::{self, SingularityThreshold};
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
///
/// In `Simulator.run(duration, controller, reference)` the reference has the entries of
/// `torque` other than the sensed force (which comes from the simulator's force/torque sensor):
/// the pose trajectory entries (see `TrajectoryTracking`) and "desired_force" (6,).
#[pyclass(name = "UnifiedMotionForce", module = "osc")]
pub(crate) struct PyUnifiedMotionForce {
    arm: ControlledArm,
    controller: UnifiedMotionForce,
}

/// (𝓕; 𝓜) as a spatial force (moment first).
fn spatial(v: &nalgebra::Vector6<f64>) -> SpatialForce {
    SpatialForce::new(
        v.fixed_rows::<3>(3).into_owned(),
        v.fixed_rows::<3>(0).into_owned(),
    )
}

#[pymethods]
impl PyUnifiedMotionForce {
    #[new]
    #[pyo3(signature = (model, frame, kp, kv, kf, kvf, *, kp_rot = None, kv_rot = None, kf_moment = None, kvf_moment = None, motion_axes = None, rotation_axes = None, force_frame = None, moment_frame = None, attachment = None, damping = None, sample_period = None, orientation_error = None, coriolis_compensation = true, gravity_compensation = true, estimate = None, singularity_threshold = SingularityThreshold::ModelSetting), text_signature = "(model, frame, kp, kv, kf, kvf, *, kp_rot=None, kv_rot=None, kf_moment=None, kvf_moment=None, motion_axes=None, rotation_axes=None, force_frame=None, moment_frame=None, attachment=None, damping=None, sample_period=None, orientation_error=None, coriolis_compensation=True, gravity_compensation=True, estimate=None, singularity_threshold=...)")]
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
        singularity_threshold: SingularityThreshold,
    ) -> PyResult<Self> {
        let arm = ControlledArm::new(&model);
        let task = task_arg(&arm.model, frame, None)?;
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
            .map(|f| arrays::rotation(f, "force_frame"))
            .transpose()?
            .unwrap_or_else(Matrix3::identity);
        let rm = moment_frame
            .map(|f| arrays::rotation(f, "moment_frame"))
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
            &model,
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
        Ok(Self { arm, controller })
    }

    /// One control step: Γ (n) for the state (q, q̇), the motion reference and the forces.
    ///
    /// Args:
    ///     q, qd: joint positions and velocities (n).
    ///     position, orientation: the motion reference x_d (3), R_d (3 × 3); only their
    ///         motion-controlled components matter.
    ///     desired_force: F_d = (force; moment) (6, base frame) to apply to the environment.
    ///     sensed_force: F_s = (force; moment) (6, base-frame axes), the sensed contact wrench
    ///         applied by the end effector, about the operational point (or about the origin
    ///         of `sensor_frame`, from which the controller transports it).
    ///     velocity, acceleration, angular_velocity, angular_acceleration: reference
    ///         derivatives (3 each, default 0).
    ///     sensed_force_rate: Ḟ_s (6, same convention) for damping="force_rate" (default: the
    ///         backward difference).
    ///     sensor_frame: the frame the sensed wrench is taken about (default: the operational
    ///         frame).
    ///     null_space_torque, null_space_acceleration: Γ0 or q̈0 (n).
    ///     out: optional (n,) float64 array for Γ.
    #[pyo3(signature = (q, qd, position, orientation, desired_force, sensed_force, *, velocity = None, acceleration = None, angular_velocity = None, angular_acceleration = None, sensed_force_rate = None, sensor_frame = None, null_space_torque = None, null_space_acceleration = None, out = None))]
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
        sensor_frame: Option<&Bound<'py, PyAny>>,
        null_space_torque: Option<&Bound<'py, PyAny>>,
        null_space_acceleration: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let reference = from_arguments(
            &MotionForceKind,
            &[
                ("position", Some(position)),
                ("velocity", velocity),
                ("acceleration", acceleration),
                ("orientation", Some(orientation)),
                ("angular_velocity", angular_velocity),
                ("angular_acceleration", angular_acceleration),
                ("desired_force", Some(desired_force)),
            ],
        )?;
        let sensed = arrays::vector6(sensed_force, "sensed_force")?;
        let rate = sensed_force_rate
            .map(|r| arrays::vector6(r, "sensed_force_rate"))
            .transpose()?;
        let frame = match sensor_frame {
            Some(f) => resolve_frame(&self.arm.model, f)?,
            None => self.controller.decoupling().task().frame,
        };
        self.arm.read_state(q, qd)?;
        // The sensor's orientation, for the wrench in its own axes.
        let p = &mut self.arm;
        let pose = frame_pose(&p.model, &mut p.data, &p.q, frame).py()?;
        let mut wrench = SensedWrench::from_base_axes(frame, spatial(&sensed), &pose);
        wrench.wrench_rate = rate.map(|r| {
            let w = spatial(&r);
            let rt = pose.rotation.transpose();
            SpatialForce::new(rt * w.angular, rt * w.linear)
        });
        super::tick_with_null_space(
            &mut self.arm,
            &mut self.controller,
            UnifiedMotionForce::decoupling_mut,
            &reference,
            &[wrench],
            (null_space_torque, null_space_acceleration),
        )?;
        self.arm.output(py, out)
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
        format!("osc.UnifiedMotionForce(model={:?})", self.arm.model.name())
    }

    /// F_sensor = (𝓕; 𝓜) (6) of the last step, at the operational point in the base frame.
    #[getter]
    fn sensed_force<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.sensed_force().as_slice())
    }
}

impl LoopController for PyUnifiedMotionForce {
    type Core = UnifiedMotionForce;
    type Kind = MotionForceKind;

    fn core(&self) -> UnifiedMotionForce {
        self.controller.clone()
    }

    fn model(&self) -> Option<&Model> {
        Some(&self.arm.model)
    }

    fn kind(&self) -> MotionForceKind {
        MotionForceKind
    }

    fn restore(&mut self, core: UnifiedMotionForce) {
        self.controller = core;
    }

    fn frame(&self) -> Option<FrameId> {
        Some(self.controller.decoupling().task().frame)
    }
}

posture_methods!(
    PyUnifiedMotionForce,
    |c: &mut UnifiedMotionForce, p| c.decoupling_mut().set_posture(p),
    /// Configures a null-space posture (see `DynamicDecoupling.set_posture`).
);

decoupling_getters!(
    PyUnifiedMotionForce,
    force:
    /// F0 (6) of the last step.
    state:
    /// The measured end-effector state of the last step.
);

//! `osc.TrajectoryTracking`: eq. 4.34 and its orientation analogue (§4.4.5) with dynamic
//! decoupling.

use osc_core::operational::controllers::TrajectoryTracking;
use pyo3::prelude::*;

use super::{Plant, Posture, array, pose_reference, servo_layer};
use crate::args;
use crate::errors::IntoPyResult;
use crate::model::PyModel;

/// Trajectory tracking with dynamic decoupling (§4.3.4, §4.4.5):
///
///     F* = ẍ_d − k_p (x − x_d) − k_v (ẋ − ẋ_d)           (eq. 4.34)
///     M* = ω̇_d − k_p,r δΦ − k_v,r (ω − ω_d)
///
/// then F = Λ̂F* + μ̂ + p̂ and Γ = JᵀF + NᵀΓ0, so that every error obeys ë + k_v ė + k_p e = 0.
///
/// Args:
///     model, frame, task: as for `DynamicDecoupling`.
///     kp, kv: translation gains (s⁻², s⁻¹); kp_rot, kv_rot: rotation gains (default kp, kv).
///     orientation_error: δΦ formula ("euler_parameters", "direction_cosines", "exact").
///     coriolis_compensation, gravity_compensation, estimate, singularity_threshold: as for
///         `DynamicDecoupling`.
#[pyclass(name = "TrajectoryTracking", module = "osc")]
pub(crate) struct PyTrajectoryTracking {
    plant: Plant,
    controller: TrajectoryTracking,
    posture: Option<Posture>,
}

#[pymethods]
impl PyTrajectoryTracking {
    #[new]
    #[pyo3(signature = (model, frame, kp, kv, *, kp_rot = None, kv_rot = None, task = None, orientation_error = None, coriolis_compensation = true, gravity_compensation = true, estimate = None, singularity_threshold = Some(1e-6)), text_signature = "(model, frame, kp, kv, *, kp_rot=None, kv_rot=None, task=None, orientation_error=None, coriolis_compensation=True, gravity_compensation=True, estimate=None, singularity_threshold=1e-06)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: PyRef<'_, PyModel>,
        frame: &Bound<'_, PyAny>,
        kp: f64,
        kv: f64,
        kp_rot: Option<f64>,
        kv_rot: Option<f64>,
        task: Option<&Bound<'_, PyAny>>,
        orientation_error: Option<&Bound<'_, PyAny>>,
        coriolis_compensation: bool,
        gravity_compensation: bool,
        estimate: Option<PyRef<'_, PyModel>>,
        singularity_threshold: Option<f64>,
    ) -> PyResult<Self> {
        let plant = Plant::new(&model);
        let (decoupling, translation, rotation) = servo_layer(
            &plant,
            frame,
            task,
            (kp, kv, kp_rot, kv_rot),
            coriolis_compensation,
            gravity_compensation,
            estimate,
            singularity_threshold,
        )?;
        let controller = TrajectoryTracking::new(decoupling, translation, rotation)
            .with_orientation_error(args::orientation_error_kind(orientation_error)?);
        Ok(Self {
            plant,
            controller,
            posture: None,
        })
    }

    /// One control step: Γ (n) for the state (q, q̇) and the reference at this instant.
    ///
    /// Args:
    ///     q, qd: joint positions and velocities (n).
    ///     position, velocity, acceleration: x_d, ẋ_d, ẍ_d (3 each, base frame; the
    ///         derivatives default to 0).
    ///     orientation: R_d (3 × 3); needed unless task="position".
    ///     angular_velocity, angular_acceleration: ω_d, ω̇_d (3 each, default 0; see
    ///         `osc.angular_motion_from_euler_parameters` to get them from λ_d(t)).
    ///     null_space_torque, null_space_acceleration: Γ0 or q̈0 (n) for the null space
    ///         (default: the posture of `set_posture`, if any).
    ///     out: optional (n,) float64 array for Γ.
    #[pyo3(signature = (q, qd, position, velocity = None, acceleration = None, orientation = None, angular_velocity = None, angular_acceleration = None, *, null_space_torque = None, null_space_acceleration = None, out = None))]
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
        null_space_torque: Option<&Bound<'py, PyAny>>,
        null_space_acceleration: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let reference = pose_reference(
            &self.controller.decoupling().task().selection,
            Some(position),
            velocity,
            acceleration,
            orientation,
            angular_velocity,
            angular_acceleration,
        )?;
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

    /// F*₆ = (F*; M*) (6) of the last step.
    #[getter]
    fn acceleration_command<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.last_command().acceleration.as_slice())
    }

    fn __repr__(&self) -> String {
        format!(
            "osc.TrajectoryTracking(model={:?}, task={})",
            self.plant.model.name(),
            args::task_name(&self.controller.decoupling().task().selection)
        )
    }
}

posture_methods!(
    PyTrajectoryTracking,
    /// Configures a null-space posture (see `DynamicDecoupling.set_posture`).
);

decoupling_getters!(
    PyTrajectoryTracking,
    force:
    /// F (m) of the last step.
    state:
    /// The measured task-frame state of the last step.
);

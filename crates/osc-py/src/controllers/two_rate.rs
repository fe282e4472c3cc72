//! `osc.TwoRateController`: dynamic coefficients at a low rate, the servo at a high rate
//! (§4.4.5).

use osc_core::operational::controllers::TwoRateController;
use pyo3::prelude::*;

use super::{Plant, Posture, array, pose_reference, servo_layer};
use crate::args;
use crate::arrays;
use crate::errors::{IntoPyResult, osc_error};
use crate::model::PyModel;

/// Trajectory tracking with dynamic decoupling split into the two layers of §4.4.5: `refresh(q)`
/// evaluates the configuration-dependent coefficients (Λ̂, J̄, p̂, Â and the coefficient matrix
/// M_μ of μ̂ = M_μ(q)[q̇q̇], eq. 4.17) at a low rate; `torque(...)` is the high-rate servo,
/// which only recomputes the kinematics (x, R, J, ϑ) and μ̂ = M_μ[q̇q̇] from the cached
/// coefficients.
///
/// Args:
///     model, frame, kp, kv, kp_rot, kv_rot, task, orientation_error, coriolis_compensation,
///         gravity_compensation, estimate, singularity_threshold: as for `TrajectoryTracking`.
///     refresh_period: if > 0, `torque` refreshes the coefficients itself at its first call and
///         then every `refresh_period` calls; 0 (default): call `refresh` yourself.
#[pyclass(name = "TwoRateController", module = "osc")]
pub(crate) struct PyTwoRateController {
    plant: Plant,
    controller: TwoRateController,
    posture: Option<Posture>,
    refresh_period: usize,
    calls: usize,
}

#[pymethods]
impl PyTwoRateController {
    #[new]
    #[pyo3(signature = (model, frame, kp, kv, *, kp_rot = None, kv_rot = None, task = None, refresh_period = 0, orientation_error = None, coriolis_compensation = true, gravity_compensation = true, estimate = None, singularity_threshold = Some(1e-6)), text_signature = "(model, frame, kp, kv, *, kp_rot=None, kv_rot=None, task=None, refresh_period=0, orientation_error=None, coriolis_compensation=True, gravity_compensation=True, estimate=None, singularity_threshold=1e-06)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: PyRef<'_, PyModel>,
        frame: &Bound<'_, PyAny>,
        kp: f64,
        kv: f64,
        kp_rot: Option<f64>,
        kv_rot: Option<f64>,
        task: Option<&Bound<'_, PyAny>>,
        refresh_period: usize,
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
        let controller = TwoRateController::new(&plant.model, decoupling, translation, rotation)
            .py()?
            .with_orientation_error(args::orientation_error_kind(orientation_error)?);
        Ok(Self {
            plant,
            controller,
            posture: None,
            refresh_period,
            calls: 0,
        })
    }

    /// The low-rate layer: refreshes every configuration-dependent coefficient at q (n).
    /// O(n⁴) for M_μ; releases the GIL.
    fn refresh(&mut self, py: Python<'_>, q: &Bound<'_, PyAny>) -> PyResult<()> {
        let p = &mut self.plant;
        arrays::read_vector(q, "q", &mut p.q)?;
        let (controller, model, data, q) = (&mut self.controller, &p.model, &mut p.data, &p.q);
        py.detach(|| controller.refresh_coefficients(model, data, q))
            .py()?;
        Ok(())
    }

    /// The high-rate layer: Γ (n) for the state (q, q̇) and the reference (arguments as for
    /// `TrajectoryTracking.torque`), from the cached coefficients.
    ///
    /// Raises:
    ///     OscError: before the first `refresh` (unless refresh_period > 0).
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
        if self.refresh_period > 0 && self.calls.is_multiple_of(self.refresh_period) {
            self.controller
                .refresh_coefficients(&p.model, &mut p.data, &p.q)
                .py()?;
        }
        p.apply_null_space(
            self.controller.decoupling_mut(),
            self.posture.as_mut(),
            null_space_torque,
            null_space_acceleration,
        )?;
        self.controller
            .command(&p.model, &mut p.data, &p.q, &p.qd, &reference, &mut p.tau)
            .map_err(|e| match e {
                osc_core::OscError::InvalidArgument {
                    argument: "self", ..
                } => osc_error(
                    "call refresh(q) before torque(...) (or construct with refresh_period > 0)",
                ),
                other => crate::errors::core_error(other),
            })?;
        self.calls = self.calls.wrapping_add(1);
        p.output(py, out)
    }

    /// The cached M_μ (m × n(n+1)/2) of μ̂ = M_μ[q̇q̇] (eq. 4.17), products in the order
    /// 11, 12, …, 1n, 22, …, nn.
    #[getter]
    fn coriolis_coefficients<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::output_dmatrix(
            py,
            "coriolis_coefficients",
            self.controller.coriolis_coefficients(),
            None,
        )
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
            "osc.TwoRateController(model={:?}, task={}, refresh_period={})",
            self.plant.model.name(),
            args::task_name(&self.controller.decoupling().task().selection),
            self.refresh_period
        )
    }
}

posture_methods!(
    PyTwoRateController,
    /// Configures a null-space posture (see `DynamicDecoupling.set_posture`).
);

decoupling_getters!(
    PyTwoRateController,
    force:
    /// F (m) of the last step.
    state:
    /// The measured task-frame state of the last step.
);

//! `osc.TwoRateController`: dynamic coefficients at a low rate, the servo at a high rate
//! (§4.4.5).

use osc_core::controller::{ControlInput, Controller};
use osc_core::operational::controllers::TwoRateController;
use osc_core::{FrameId, Model};
use pyo3::prelude::*;

use super::reference::{PoseReferenceKind, from_arguments};
use super::{ControlledArm, LoopController, array, servo_layer};
use crate::args::{self, SingularityThreshold};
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
///     refresh_period: period of the low-rate layer (s). In `Simulator.run` the coefficients
///         are refreshed at the first tick and then every `refresh_period` (a whole number of
///         the simulator's servo periods; the simulator's own refresh schedule, if set, wins).
///     servo_period: period of the `torque` calls (s). With both periods, `torque` refreshes
///         the coefficients itself at its first call and then every
///         refresh_period / servo_period calls; without them, call `refresh` yourself. In
///         `Simulator.run` it must equal the simulator's servo period.
///
/// In `Simulator.run(duration, controller, reference)` the reference has the entries of
/// `torque` (see `TrajectoryTracking`).
#[pyclass(name = "TwoRateController", module = "osc")]
pub(crate) struct PyTwoRateController {
    arm: ControlledArm,
    controller: TwoRateController,
    servo_period: Option<f64>,
    /// Calls per refresh of the standalone `torque` (both periods given).
    refresh_calls: Option<usize>,
    calls: usize,
}

/// A period argument (s): finite and positive.
fn period(name: &str, value: Option<f64>) -> PyResult<Option<f64>> {
    match value {
        Some(p) if !(p.is_finite() && p > 0.0) => Err(osc_error(format!(
            "`{name}` must be a finite positive period in seconds, got {p}"
        ))),
        other => Ok(other),
    }
}

#[pymethods]
impl PyTwoRateController {
    #[new]
    #[pyo3(signature = (model, frame, kp, kv, *, kp_rot = None, kv_rot = None, task = None, refresh_period = None, servo_period = None, orientation_error = None, coriolis_compensation = true, gravity_compensation = true, estimate = None, singularity_threshold = SingularityThreshold::ModelSetting), text_signature = "(model, frame, kp, kv, *, kp_rot=None, kv_rot=None, task=None, refresh_period=None, servo_period=None, orientation_error=None, coriolis_compensation=True, gravity_compensation=True, estimate=None, singularity_threshold=...)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: PyRef<'_, PyModel>,
        frame: &Bound<'_, PyAny>,
        kp: f64,
        kv: f64,
        kp_rot: Option<f64>,
        kv_rot: Option<f64>,
        task: Option<&Bound<'_, PyAny>>,
        refresh_period: Option<f64>,
        servo_period: Option<f64>,
        orientation_error: Option<&Bound<'_, PyAny>>,
        coriolis_compensation: bool,
        gravity_compensation: bool,
        estimate: Option<PyRef<'_, PyModel>>,
        singularity_threshold: SingularityThreshold,
    ) -> PyResult<Self> {
        let refresh_period = period("refresh_period", refresh_period)?;
        let servo_period = period("servo_period", servo_period)?;
        let refresh_calls = match (refresh_period, servo_period) {
            (Some(r), Some(s)) => {
                let ratio = r / s;
                let k = ratio.round();
                if !(k >= 1.0) || (ratio - k).abs() > 1e-9 * k {
                    return Err(osc_error(format!(
                        "`refresh_period` must be a whole number of servo periods, got \
                         {r} s / {s} s"
                    )));
                }
                Some(k as usize)
            }
            _ => None,
        };
        let arm = ControlledArm::new(&model);
        let (decoupling, translation, rotation) = servo_layer(
            &model,
            frame,
            task,
            (kp, kv, kp_rot, kv_rot),
            coriolis_compensation,
            gravity_compensation,
            estimate,
            singularity_threshold,
        )?;
        let mut controller = TwoRateController::new(&arm.model, decoupling, translation, rotation)
            .py()?
            .with_orientation_error(args::orientation_error_kind(orientation_error)?);
        if let Some(p) = refresh_period {
            controller = controller.with_refresh_period(p).py()?;
        }
        Ok(Self {
            arm,
            controller,
            servo_period,
            refresh_calls,
            calls: 0,
        })
    }

    /// The low-rate layer: refreshes every configuration-dependent coefficient at q (n).
    /// O(n⁴) for M_μ; releases the GIL.
    fn refresh(&mut self, py: Python<'_>, q: &Bound<'_, PyAny>) -> PyResult<()> {
        let p = &mut self.arm;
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
    ///     OscError: before the first `refresh` (unless both periods were given).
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
        let p = &mut self.arm;
        p.read_state(q, qd)?;
        if let Some(k) = self.refresh_calls
            && self.calls.is_multiple_of(k)
        {
            let input = ControlInput::new(&p.q, &p.qd);
            self.controller
                .refresh(&p.model, &mut p.data, &input)
                .py()?;
        }
        super::tick_with_null_space(
            p,
            &mut self.controller,
            TwoRateController::decoupling_mut,
            &reference,
            &[],
            (null_space_torque, null_space_acceleration),
        )
        .map_err(|e| {
            if e.to_string()
                .contains("refresh_coefficients must be called")
            {
                osc_error(
                    "call refresh(q) before torque(...) (or construct with refresh_period and \
                     servo_period)",
                )
            } else {
                e
            }
        })?;
        self.calls = self.calls.wrapping_add(1);
        p.output(py, out)
    }

    /// The cached M_μ (m × n(n+1)/2) of μ̂ = M_μ[q̇q̇] (eq. 4.17), products in the order
    /// 11, 12, …, 1n, 22, …, nn.
    #[getter]
    fn coriolis_centrifugal_force_coefficients<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Bound<'py, PyAny>> {
        arrays::output_dmatrix(
            py,
            "coriolis_centrifugal_force_coefficients",
            self.controller.coriolis_centrifugal_force_coefficients(),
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

    /// The refresh period (s), or None.
    #[getter]
    fn refresh_period(&self) -> Option<f64> {
        self.controller.refresh_period()
    }

    /// The servo period of the standalone `torque` calls (s), or None.
    #[getter]
    fn servo_period(&self) -> Option<f64> {
        self.servo_period
    }

    fn __repr__(&self) -> String {
        format!(
            "osc.TwoRateController(model={:?}, task={}, refresh_period={:?}, servo_period={:?})",
            self.arm.model.name(),
            args::task_name(&self.controller.decoupling().task().selection),
            self.controller.refresh_period(),
            self.servo_period
        )
    }
}

impl LoopController for PyTwoRateController {
    type Core = TwoRateController;
    type Kind = PoseReferenceKind;

    fn core(&self) -> TwoRateController {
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

    fn restore(&mut self, core: TwoRateController) {
        self.controller = core;
    }

    fn frame(&self) -> Option<FrameId> {
        Some(self.controller.decoupling().task().frame)
    }

    fn prepare(&self, _: &mut TwoRateController, servo_period: f64) -> PyResult<()> {
        match self.servo_period {
            Some(s) if (s - servo_period).abs() > 1e-12 * s => Err(osc_error(format!(
                "the TwoRateController was made for a servo period of {s} s, the simulator's \
                 is {servo_period} s"
            ))),
            _ => Ok(()),
        }
    }
}

posture_methods!(
    PyTwoRateController,
    |c: &mut TwoRateController, p| c.decoupling_mut().set_posture(p),
    /// Configures a null-space posture (see `DynamicDecoupling.set_posture`).
);

decoupling_getters!(
    PyTwoRateController,
    force:
    /// F (m) of the last step.
    state:
    /// The measured task-frame state of the last step.
);

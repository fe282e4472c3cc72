//! Joint-space baselines (chapter 3): `osc.ComputedTorque` (eq. 3.23) and `osc.JointPid`
//! (§3.1.3).

use osc_core::Model;
use osc_core::control::{ComputedTorque, JointPid, JointReference};
use pyo3::prelude::*;

use super::reference::{JointReferenceKind, into_from_arguments};
use super::{ControlledArm, LoopController, array};
use crate::arrays;
use crate::errors::{IntoPyResult, osc_error};
use crate::model::PyModel;

/// A gain argument: a number (broadcast to n) or n numbers.
fn per_joint(obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Vec<f64>> {
    match obj.extract::<f64>() {
        Ok(v) => Ok(vec![v; n]),
        Err(_) => arrays::vector(obj, name, Some(n)),
    }
}

/// The computed-torque controller (dynamic decoupling in joint space, §3.3):
///
///     Γ = Â(q) Γ* + b̂(q, q̇) + ĝ(q)                              (eq. 3.23)
///     Γ* = q̈_d + K_v (q̇_d − q̇) + K_p (q_d − q) [+ K_i ∫(q_d − q) dt]
///
/// evaluated in one recursive Newton–Euler pass. With the robot's own model every joint error
/// obeys ë + k_v ė + k_p e = 0.
///
/// Args:
///     model: the robot (copied).
///     kp, kv: diagonal gains (a number or n numbers, s⁻², s⁻¹).
///     ki: integral gains (with `dt` and optionally `integral_limit`, the bound of |k_i z|).
///     dt: integration period of the integral term (s).
///     estimate: a model with the robot's kinematics and other dynamic parameters, from which
///         Â, b̂, ĝ are taken (e.g. `model.with_scaled_inertias(1.1)`); default: the robot's.
///
/// In `Simulator.run(duration, controller, reference)` the reference has the entries of
/// `torque`: {"q_des", "qd_des", "qdd_des": (n,)}.
#[pyclass(name = "ComputedTorque", module = "osc")]
pub(crate) struct PyComputedTorque {
    arm: ControlledArm,
    controller: ComputedTorque,
    reference: JointReference,
}

#[pymethods]
impl PyComputedTorque {
    #[new]
    #[pyo3(signature = (model, kp, kv, *, ki = None, integral_limit = None, dt = None, estimate = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: PyRef<'_, PyModel>,
        kp: &Bound<'_, PyAny>,
        kv: &Bound<'_, PyAny>,
        ki: Option<&Bound<'_, PyAny>>,
        integral_limit: Option<&Bound<'_, PyAny>>,
        dt: Option<f64>,
        estimate: Option<PyRef<'_, PyModel>>,
    ) -> PyResult<Self> {
        let arm = ControlledArm::new(&model);
        let n = arm.model.dof();
        let kp = per_joint(kp, "kp", n)?;
        let kv = per_joint(kv, "kv", n)?;
        let mut controller = ComputedTorque::new(&arm.model, &kp, &kv).py()?;
        if let Some(ki) = ki {
            let ki = per_joint(ki, "ki", n)?;
            let limit = match integral_limit {
                Some(l) => per_joint(l, "integral_limit", n)?,
                None => vec![f64::INFINITY; n],
            };
            let dt = dt.ok_or_else(|| osc_error("an integral term (`ki`) needs `dt`"))?;
            controller = controller.with_integral(&ki, &limit, dt).py()?;
        }
        if let Some(e) = estimate {
            controller = controller
                .with_estimate_model(&arm.model, e.model.clone())
                .py()?;
        }
        let reference = JointReference::zeros(n);
        Ok(Self {
            arm,
            controller,
            reference,
        })
    }

    /// Gains with both poles of every joint at −ω: k_p = ω², k_v = 2ω (`natural_frequency`: a
    /// number or n numbers, rad/s).
    #[staticmethod]
    fn critically_damped(
        model: PyRef<'_, PyModel>,
        natural_frequency: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let arm = ControlledArm::new(&model);
        let w = per_joint(natural_frequency, "natural_frequency", arm.model.dof())?;
        let controller = ComputedTorque::critically_damped(&arm.model, &w).py()?;
        let reference = JointReference::zeros(w.len());
        Ok(Self {
            arm,
            controller,
            reference,
        })
    }

    /// One control step: Γ (n) for the state (q, q̇) and the reference (q_d, q̇_d, q̈_d; the
    /// derivatives default to 0). Advances the integrator, if any.
    #[pyo3(signature = (q, qd, q_des, qd_des = None, qdd_des = None, *, out = None))]
    #[allow(clippy::too_many_arguments)]
    fn torque<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        q_des: &Bound<'py, PyAny>,
        qd_des: Option<&Bound<'py, PyAny>>,
        qdd_des: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        into_from_arguments(
            &self.kind(),
            &[
                ("q_des", Some(q_des)),
                ("qd_des", qd_des),
                ("qdd_des", qdd_des),
            ],
            &mut self.reference,
        )?;
        self.arm.read_state(q, qd)?;
        self.arm.tick(&mut self.controller, &self.reference, &[])?;
        self.arm.output(py, out)
    }

    /// Zeroes the integrator.
    fn reset(&mut self) {
        self.controller.reset();
    }

    /// Γ* (n) of the last step.
    #[getter]
    fn command<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.command())
    }

    /// The integrator state z ≈ ∫(q_d − q) dt (n).
    #[getter]
    fn integral<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.integral())
    }

    /// K_p (n).
    #[getter]
    fn kp<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.kp())
    }

    /// K_v (n).
    #[getter]
    fn kv<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.kv())
    }

    /// Number of joints n.
    #[getter]
    fn dof(&self) -> usize {
        self.controller.dof()
    }

    fn __repr__(&self) -> String {
        format!(
            "osc.ComputedTorque(model={:?}, dof={})",
            self.arm.model.name(),
            self.controller.dof()
        )
    }
}

impl LoopController for PyComputedTorque {
    type Core = ComputedTorque;
    type Kind = JointReferenceKind;

    fn core(&self) -> ComputedTorque {
        self.controller.clone()
    }

    fn model(&self) -> Option<&Model> {
        Some(&self.arm.model)
    }

    fn kind(&self) -> JointReferenceKind {
        JointReferenceKind {
            dof: self.controller.dof(),
        }
    }

    fn restore(&mut self, core: ComputedTorque) {
        self.controller = core;
    }
}

/// An independent-joint PID controller (§3.1.3): Γ_i = k_p,i e_i + k_i,i z_i + k_v,i ė_i with
/// e = q_d − q, ė = q̇_d − q̇, z ≈ ∫ e dt (rectangle rule, before the output), with optional
/// integrator clamp |k_i z| ≤ integral_limit and output saturation |Γ| ≤ output_limit (with
/// conditional integration).
///
/// Args:
///     kp, ki, kv: gains (numbers or arrays; give `dof` when all are numbers).
///     integral_limit, output_limit: optional bounds (numbers or n numbers).
///     dt: default time step of `torque` (s); in `Simulator.run` the simulator's servo period
///         (which `dt`, if given, must equal).
///     dof: number of joints, when every gain is a number.
///
/// In `Simulator.run(duration, controller, reference)` the reference has the entries of
/// `torque`: {"q_des", "qd_des": (n,)}.
#[pyclass(name = "JointPid", module = "osc")]
pub(crate) struct PyJointPid {
    controller: JointPid,
    dt: Option<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    reference: JointReference,
    tau: Vec<f64>,
}

#[pymethods]
impl PyJointPid {
    #[new]
    #[pyo3(signature = (kp, ki, kv, *, integral_limit = None, output_limit = None, dt = None, dof = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        kp: &Bound<'_, PyAny>,
        ki: &Bound<'_, PyAny>,
        kv: &Bound<'_, PyAny>,
        integral_limit: Option<&Bound<'_, PyAny>>,
        output_limit: Option<&Bound<'_, PyAny>>,
        dt: Option<f64>,
        dof: Option<usize>,
    ) -> PyResult<Self> {
        let n = match dof {
            Some(n) => n,
            None => [kp, ki, kv]
                .iter()
                .find(|g| g.extract::<f64>().is_err())
                .map(|g| arrays::vector(g, "kp", None).map(|v| v.len()))
                .transpose()?
                .ok_or_else(|| osc_error("give `dof` when every gain is a number"))?,
        };
        let (kp, ki, kv) = (
            per_joint(kp, "kp", n)?,
            per_joint(ki, "ki", n)?,
            per_joint(kv, "kv", n)?,
        );
        let mut controller = JointPid::new(&kp, &ki, &kv).py()?;
        if let Some(l) = integral_limit {
            controller = controller
                .with_integral_limit(&per_joint(l, "integral_limit", n)?)
                .py()?;
        }
        if let Some(l) = output_limit {
            controller = controller
                .with_output_limit(&per_joint(l, "output_limit", n)?)
                .py()?;
        }
        if let Some(dt) = dt {
            controller = controller.with_sample_period(dt).py()?;
        }
        Ok(Self {
            controller,
            dt,
            q: vec![0.0; n],
            qd: vec![0.0; n],
            reference: JointReference::zeros(n),
            tau: vec![0.0; n],
        })
    }

    /// One servo tick: advances the integrator by `dt` (default: the constructor's) and
    /// returns Γ (n).
    #[pyo3(signature = (q, qd, q_des, qd_des = None, dt = None, *, out = None))]
    #[allow(clippy::too_many_arguments)]
    fn torque<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        q_des: &Bound<'py, PyAny>,
        qd_des: Option<&Bound<'py, PyAny>>,
        dt: Option<f64>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let dt = dt
            .or(self.dt)
            .ok_or_else(|| osc_error("`dt` is required (per call or in the constructor)"))?;
        into_from_arguments(
            &self.kind(),
            &[("q_des", Some(q_des)), ("qd_des", qd_des)],
            &mut self.reference,
        )?;
        arrays::read_vector(q, "q", &mut self.q)?;
        arrays::read_vector(qd, "qd", &mut self.qd)?;
        self.controller
            .tick(
                &self.q,
                &self.qd,
                self.reference.q.as_slice(),
                self.reference.qd.as_slice(),
                dt,
                &mut self.tau,
            )
            .py()?;
        arrays::output_vector(py, "torque", &self.tau, out)
    }

    /// Zeroes the integrator.
    fn reset(&mut self) {
        self.controller.reset();
    }

    /// The integrator state (n).
    #[getter]
    fn integral<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.integral())
    }

    /// K_v (n), the derivative gains.
    #[getter]
    fn kv<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, self.controller.kv())
    }

    /// Number of joints n.
    #[getter]
    fn dof(&self) -> usize {
        self.controller.dof()
    }

    fn __repr__(&self) -> String {
        format!("osc.JointPid(dof={})", self.controller.dof())
    }
}

impl LoopController for PyJointPid {
    type Core = JointPid;
    type Kind = JointReferenceKind;

    fn core(&self) -> JointPid {
        self.controller.clone()
    }

    fn model(&self) -> Option<&Model> {
        None
    }

    fn kind(&self) -> JointReferenceKind {
        JointReferenceKind {
            dof: self.controller.dof(),
        }
    }

    fn restore(&mut self, core: JointPid) {
        self.controller = core;
    }

    fn prepare(&self, core: &mut JointPid, servo_period: f64) -> PyResult<()> {
        match self.dt {
            Some(dt) if (dt - servo_period).abs() > 1e-12 * dt => Err(osc_error(format!(
                "the JointPid was made with dt = {dt} s, the simulator's servo period is \
                 {servo_period} s"
            ))),
            _ => core.set_sample_period(servo_period).py(),
        }
    }
}

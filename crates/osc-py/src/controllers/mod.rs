//! Controller classes: the operational-space controllers of chapter 4 (§4.3-4.4.5), the task
//! hierarchy of §5.1, the singularity-aware controller of §5.2, the macro/mini coordination of
//! §7.3 and the joint-space baselines of
//! chapter 3. One file per controller; this file holds what they share.
//!
//! Every class wraps one osc-core controller (an [`osc_core::Controller`]) with a copy of the
//! robot model and its workspace ([`ControlledArm`]), so that one call
//! `controller.torque(q, qd, ...)` computes the whole control step in Rust (one crossing of the
//! Python/Rust boundary, no allocation besides the returned array, none with `out=`). The
//! reference arguments of `torque` are the entries of the class's [`reference`] kind, which is
//! also how `Simulator.run(duration, controller, reference)` reads its `reference`; and every
//! class is a [`LoopController`], which `run` copies into the loop and runs in Rust with the GIL
//! released.

/// Adds the `set_posture` and `clear_posture` methods to a controller class that has the fields
/// `arm: ControlledArm` and `controller`, whose null-space posture is set by
/// `$set(&mut self.controller, Option<PostureTask>)` (a second `#[pymethods]` block); the doc
/// comments given are those of `set_posture`.
macro_rules! posture_methods {
    ($class:ty, $set:expr, $(#[$set_doc:meta])*) => {
        #[::pyo3::pymethods]
        impl $class {
            $(#[$set_doc])*
            #[pyo3(signature = (posture, stiffness, damping, *, joint_limit_margin = None, joint_limit_stiffness = 0.0))]
            fn set_posture(
                &mut self,
                posture: &::pyo3::Bound<'_, ::pyo3::PyAny>,
                stiffness: &::pyo3::Bound<'_, ::pyo3::PyAny>,
                damping: f64,
                joint_limit_margin: Option<f64>,
                joint_limit_stiffness: f64,
            ) -> ::pyo3::PyResult<()> {
                let task = $crate::controllers::posture_task(
                    &self.arm.model,
                    posture,
                    stiffness,
                    damping,
                    joint_limit_margin,
                    joint_limit_stiffness,
                )?;
                let set: fn(&mut _, Option<::osc_core::redundancy::PostureTask>) -> ::osc_core::Result<()> = $set;
                $crate::errors::IntoPyResult::py(set(&mut self.controller, Some(task)))
            }

            /// Removes the posture of `set_posture`.
            fn clear_posture(&mut self) -> ::pyo3::PyResult<()> {
                let set: fn(&mut _, Option<::osc_core::redundancy::PostureTask>) -> ::osc_core::Result<()> = $set;
                $crate::errors::IntoPyResult::py(set(&mut self.controller, None))
            }
        }
    };
}

/// Adds the `force`, `state` and `dof` getters to a controller class that has the fields
/// `arm: ControlledArm` and `controller` (wrapping a `DynamicDecoupling`, reached by
/// `controller.decoupling()`), with the doc comments given for `force` and `state`.
macro_rules! decoupling_getters {
    ($class:ty, force: $(#[$force_doc:meta])* state: $(#[$state_doc:meta])*) => {
        #[::pyo3::pymethods]
        impl $class {
            $(#[$force_doc])*
            #[getter]
            fn force<'py>(&self, py: ::pyo3::Python<'py>) -> ::pyo3::Bound<'py, ::pyo3::PyAny> {
                $crate::controllers::array(py, self.controller.decoupling().force())
            }

            $(#[$state_doc])*
            #[getter]
            fn state<'py>(
                &self,
                py: ::pyo3::Python<'py>,
            ) -> ::pyo3::PyResult<::pyo3::Bound<'py, ::pyo3::types::PyDict>> {
                $crate::controllers::state_dict(py, self.controller.decoupling().state())
            }

            /// Number of joints n.
            #[getter]
            fn dof(&self) -> usize {
                self.arm.model.dof()
            }
        }
    };
}

mod decoupling;
mod dextrous_coordination;
mod goal_position;
mod hierarchy;
mod in_loop;
mod joint_space;
mod passive;
pub(crate) mod reference;
mod singularity_aware;
mod tracking;
mod two_rate;
mod unified_force;

pub(crate) use in_loop::{LoopController, LoopVisitor, visit_controller};

use osc_core::controller::{ControlInput, Controller, SensedWrench};
use osc_core::operational::Task;
use osc_core::operational::controllers::{DynamicDecoupling, OperationalState, ServoGains};
use osc_core::redundancy::{JointLimitPotential, PosturePotential, PostureTask};
use osc_core::{Data, Model};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::resolve_frame;
use crate::args::{self, SingularityThreshold};
use crate::arrays;
use crate::errors::{IntoPyResult, osc_error};
use crate::model::PyModel;

/// Registers the controller classes in the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<passive::PyPassiveController>()?;
    m.add_class::<decoupling::PyDynamicDecoupling>()?;
    m.add_class::<goal_position::PyGoalPositionController>()?;
    m.add_class::<tracking::PyTrajectoryTracking>()?;
    m.add_class::<unified_force::PyUnifiedMotionForce>()?;
    m.add_class::<two_rate::PyTwoRateController>()?;
    m.add_class::<hierarchy::PyTaskHierarchy>()?;
    m.add_class::<singularity_aware::PySingularityAwareController>()?;
    m.add_class::<dextrous_coordination::PyDextrousCoordination>()?;
    m.add_class::<joint_space::PyComputedTorque>()?;
    m.add_class::<joint_space::PyJointPid>()?;
    Ok(())
}

/// The arm a controller class commands: its own copy of the robot model, the workspace and the
/// input and output buffers of `torque(q, qd, ...)`.
#[derive(Clone)]
pub(crate) struct ControlledArm {
    pub(crate) model: Model,
    pub(crate) data: Data,
    pub(crate) q: Vec<f64>,
    pub(crate) qd: Vec<f64>,
    pub(crate) tau: Vec<f64>,
    /// Buffer for an explicit null-space input (Γ0 or q̈0).
    null_space: Vec<f64>,
}

impl ControlledArm {
    pub(crate) fn new(model: &PyModel) -> Self {
        let model = model.model.clone();
        let n = model.dof();
        let data = model.create_data();
        Self {
            model,
            data,
            q: vec![0.0; n],
            qd: vec![0.0; n],
            tau: vec![0.0; n],
            null_space: vec![0.0; n],
        }
    }

    /// Reads (q, q̇).
    #[inline]
    pub(crate) fn read_state(
        &mut self,
        q: &Bound<'_, PyAny>,
        qd: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        arrays::read_vector(q, "q", &mut self.q)?;
        arrays::read_vector(qd, "qd", &mut self.qd)
    }

    /// One tick of `controller` at the state of the last `read_state` with the sensed
    /// `wrenches`: Γ into the torque buffer.
    #[inline]
    pub(crate) fn tick<C: Controller<System = Model>>(
        &mut self,
        controller: &mut C,
        reference: &C::Reference,
        wrenches: &[SensedWrench],
    ) -> PyResult<()> {
        let input = ControlInput::new(&self.q, &self.qd).with_wrenches(wrenches);
        controller
            .torque(
                &self.model,
                &mut self.data,
                &input,
                reference,
                &mut self.tau,
            )
            .py()
    }

    /// The torque buffer as the result (a new array, or written into `out`).
    #[inline]
    pub(crate) fn output<'py>(
        &self,
        py: Python<'py>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        arrays::output_vector(py, "torque", &self.tau, out)
    }

    /// Sets the explicit null-space input of one call (`null_space_torque=` Γ0 or
    /// `null_space_acceleration=` q̈0) on `decoupling`; returns whether one was set (the caller
    /// clears it after the call, so that the posture applies again).
    pub(crate) fn explicit_null_space(
        &mut self,
        decoupling: &mut DynamicDecoupling,
        torque: Option<&Bound<'_, PyAny>>,
        acceleration: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<bool> {
        match (torque, acceleration) {
            (Some(_), Some(_)) => Err(osc_error(
                "give `null_space_torque` or `null_space_acceleration`, not both",
            )),
            (Some(t), None) => {
                arrays::read_vector(t, "null_space_torque", &mut self.null_space)?;
                decoupling.set_null_space_torque(&self.null_space).py()?;
                Ok(true)
            }
            (None, Some(a)) => {
                arrays::read_vector(a, "null_space_acceleration", &mut self.null_space)?;
                decoupling
                    .set_null_space_acceleration(&self.null_space)
                    .py()?;
                Ok(true)
            }
            (None, None) => Ok(false),
        }
    }
}

/// One `torque(...)` call of a decoupling-based class: the explicit null-space input of the
/// call (if any) on the decoupling layer reached by `decoupling`, the tick, and the input
/// cleared again.
pub(crate) fn tick_with_null_space<C: Controller<System = Model>>(
    arm: &mut ControlledArm,
    controller: &mut C,
    decoupling: fn(&mut C) -> &mut DynamicDecoupling,
    reference: &C::Reference,
    wrenches: &[SensedWrench],
    null_space: (Option<&Bound<'_, PyAny>>, Option<&Bound<'_, PyAny>>),
) -> PyResult<()> {
    let explicit = arm.explicit_null_space(decoupling(controller), null_space.0, null_space.1)?;
    let result = arm.tick(controller, reference, wrenches);
    if explicit {
        decoupling(controller).clear_null_space();
    }
    result
}

/// The task of a controller from its `frame` and `task=` arguments.
pub(crate) fn task_arg(
    model: &Model,
    frame: &Bound<'_, PyAny>,
    task: Option<&Bound<'_, PyAny>>,
) -> PyResult<Task> {
    Ok(Task {
        frame: resolve_frame(model, frame)?,
        selection: args::task_selection(task)?,
    })
}

/// (k_p, k_v) gains of the translation block and of the rotation block (which default to the
/// translation gains).
pub(crate) fn gains(
    kp: f64,
    kv: f64,
    kp_rot: Option<f64>,
    kv_rot: Option<f64>,
) -> PyResult<(ServoGains, ServoGains)> {
    let translation = ServoGains::new(kp, kv).py()?;
    let rotation = ServoGains::new(kp_rot.unwrap_or(kp), kv_rot.unwrap_or(kv)).py()?;
    Ok((translation, rotation))
}

/// A speed limit: +inf (or None) means "no limit" (`f64::MAX` for the core).
pub(crate) fn speed_limit(name: &str, value: Option<f64>) -> PyResult<f64> {
    match value {
        None => Ok(f64::MAX),
        Some(v) if v == f64::INFINITY => Ok(f64::MAX),
        Some(v) if v.is_finite() && v >= 0.0 => Ok(v),
        Some(v) => Err(osc_error(format!(
            "`{name}` must be non-negative (or inf for no limit), got {v}"
        ))),
    }
}

/// A posture task from the arguments of `set_posture`: q̈0 = −K (q − posture) − k_vq q̇
/// (− ∇V_limits) of §5.1.3–5.1.4.
pub(crate) fn posture_task(
    model: &Model,
    posture: &Bound<'_, PyAny>,
    stiffness: &Bound<'_, PyAny>,
    damping: f64,
    joint_limit_margin: Option<f64>,
    joint_limit_stiffness: f64,
) -> PyResult<PostureTask> {
    let n = model.dof();
    let target = arrays::vector(posture, "posture", Some(n))?;
    arrays::check_finite("posture", &target)?;
    let stiffness = match stiffness.extract::<f64>() {
        Ok(k) => vec![k; n],
        Err(_) => arrays::vector(stiffness, "stiffness", Some(n))?,
    };
    arrays::check_finite("stiffness", &stiffness)?;
    if stiffness.iter().any(|k| *k < 0.0) || !(damping >= 0.0 && damping.is_finite()) {
        return Err(osc_error(
            "posture `stiffness` and `damping` must be finite and non-negative",
        ));
    }
    let mut task =
        PostureTask::new(PosturePotential::new(&target, &stiffness).py()?, damping).py()?;
    if let Some(margin) = joint_limit_margin {
        let limits = JointLimitPotential::new(model, margin, joint_limit_stiffness).py()?;
        task = task.with_joint_limits(limits).py()?;
    }
    Ok(task)
}

/// The dynamic decoupling layer shared by the decoupling-based controllers, built from the
/// common constructor arguments; the singularity threshold defaults to the model's setting.
pub(crate) fn decoupling_layer(
    model: &PyModel,
    task: Task,
    coriolis_compensation: bool,
    gravity_compensation: bool,
    estimate: Option<PyRef<'_, PyModel>>,
    singularity_threshold: SingularityThreshold,
) -> PyResult<DynamicDecoupling> {
    let mut d = DynamicDecoupling::new(&model.model, task)
        .py()?
        .with_coriolis_compensation(coriolis_compensation)
        .with_gravity_compensation(gravity_compensation)
        .with_policy(singularity_threshold.policy(model.policy)?)
        .py()?;
    if let Some(e) = estimate {
        d = d.with_estimate_model(&model.model, e.model.clone()).py()?;
    }
    Ok(d)
}

/// The task, the (translation, rotation) servo gains and the dynamic decoupling layer of the
/// trajectory-following controllers, from their common constructor arguments.
#[allow(clippy::too_many_arguments)]
pub(crate) fn servo_layer(
    model: &PyModel,
    frame: &Bound<'_, PyAny>,
    task: Option<&Bound<'_, PyAny>>,
    (kp, kv, kp_rot, kv_rot): (f64, f64, Option<f64>, Option<f64>),
    coriolis_compensation: bool,
    gravity_compensation: bool,
    estimate: Option<PyRef<'_, PyModel>>,
    singularity_threshold: SingularityThreshold,
) -> PyResult<(DynamicDecoupling, ServoGains, ServoGains)> {
    let task = task_arg(&model.model, frame, task)?;
    let (translation, rotation) = gains(kp, kv, kp_rot, kv_rot)?;
    let decoupling = decoupling_layer(
        model,
        task,
        coriolis_compensation,
        gravity_compensation,
        estimate,
        singularity_threshold,
    )?;
    Ok((decoupling, translation, rotation))
}

/// The measured operational state as a dict (position, rotation, linear_velocity,
/// angular_velocity).
pub(crate) fn state_dict<'py>(
    py: Python<'py>,
    s: &OperationalState,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(
        "position",
        arrays::output_vector(py, "state", s.position.as_slice(), None)?,
    )?;
    d.set_item(
        "rotation",
        arrays::output_matrix3(py, "state", &s.rotation)?,
    )?;
    d.set_item(
        "linear_velocity",
        arrays::output_vector(py, "state", s.linear_velocity.as_slice(), None)?,
    )?;
    d.set_item(
        "angular_velocity",
        arrays::output_vector(py, "state", s.angular_velocity.as_slice(), None)?,
    )?;
    Ok(d)
}

/// A `Vec<f64>` or a slice as a new array (diagnostic getters; no finiteness check needed, the
/// values come from a successful step).
pub(crate) fn array<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyAny> {
    numpy::PyArray1::from_slice(py, values).into_any()
}

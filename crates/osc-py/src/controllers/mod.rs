//! Controller classes: the operational-space controllers of chapter 4 (§4.3-4.4.5), the task
//! hierarchy of §5.1 and the joint-space baselines of chapter 3. One file per controller; this
//! file holds what they share.
//!
//! Every controller owns a copy of the robot model and its workspace, so that one call
//! `controller.torque(q, qd, ...)` computes the whole control step in Rust (one crossing of the
//! Python/Rust boundary, no allocation besides the returned array, none with `out=`).

/// Adds the `set_posture` and `clear_posture` methods to a controller class that has the fields
/// `plant: Plant` and `posture: Option<Posture>` (a second `#[pymethods]` block); the doc
/// comments given are those of `set_posture`.
macro_rules! posture_methods {
    ($class:ty, $(#[$set_doc:meta])*) => {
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
                self.posture = Some($crate::controllers::Posture::new(
                    &self.plant.model,
                    posture,
                    stiffness,
                    damping,
                    joint_limit_margin,
                    joint_limit_stiffness,
                )?);
                Ok(())
            }

            /// Removes the posture of `set_posture`.
            fn clear_posture(&mut self) {
                self.posture = None;
            }
        }
    };
}

/// Adds the `force`, `state` and `dof` getters to a controller class that has the fields
/// `plant: Plant` and `controller` (wrapping a `DynamicDecoupling`, reached by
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
                self.plant.model.dof()
            }
        }
    };
}

mod decoupling;
pub(crate) mod goal_position;
mod hierarchy;
pub(crate) mod joint_space;
mod passive;
mod tracking;
mod two_rate;
mod unified_force;

use nalgebra::{Matrix3, Vector3};
use osc_core::operational::controllers::{DynamicDecoupling, OperationalState, ServoGains};
use osc_core::operational::reference::PoseReference;
use osc_core::operational::{Task, TaskSelection};
use osc_core::redundancy::{JointLimitPotential, NullSpacePotential};
use osc_core::{Data, Model};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args;
use crate::arrays;
use crate::errors::{IntoPyResult, osc_error};
use crate::model::{PyModel, resolve_frame};

/// Registers the controller classes in the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<passive::PyPassiveController>()?;
    m.add_class::<decoupling::PyDynamicDecoupling>()?;
    m.add_class::<goal_position::PyGoalPositionController>()?;
    m.add_class::<tracking::PyTrajectoryTracking>()?;
    m.add_class::<unified_force::PyUnifiedMotionForce>()?;
    m.add_class::<two_rate::PyTwoRateController>()?;
    m.add_class::<hierarchy::PyTaskHierarchy>()?;
    m.add_class::<joint_space::PyComputedTorque>()?;
    m.add_class::<joint_space::PyJointPid>()?;
    Ok(())
}

/// The robot a controller runs on: its own copy of the model, the workspace and the input and
/// output buffers.
pub(crate) struct Plant {
    pub(crate) model: Model,
    pub(crate) data: Data,
    pub(crate) q: Vec<f64>,
    pub(crate) qd: Vec<f64>,
    pub(crate) tau: Vec<f64>,
    /// Buffer for the null-space input (Γ0 or q̈0) of `apply_null_space`.
    null_space: Vec<f64>,
}

impl Plant {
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
            null_space: Vec::new(),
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

    /// The torque buffer as the result (a new array, or written into `out`).
    #[inline]
    pub(crate) fn output<'py>(
        &self,
        py: Python<'py>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        arrays::output_vector(py, "torque", &self.tau, out)
    }

    /// Applies the null-space input of one control step (see [`apply_null_space`]) at the
    /// state of the last `read_state`.
    #[inline]
    fn apply_null_space(
        &mut self,
        decoupling: &mut DynamicDecoupling,
        posture: Option<&mut Posture>,
        null_space_torque: Option<&Bound<'_, PyAny>>,
        null_space_acceleration: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        apply_null_space(
            decoupling,
            posture,
            null_space_torque,
            null_space_acceleration,
            &self.q,
            &self.qd,
            &mut self.null_space,
        )
    }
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

/// Whether a task involves the orientation (and thus needs a reference orientation).
fn uses_orientation(selection: &TaskSelection) -> bool {
    match selection {
        TaskSelection::Position => false,
        TaskSelection::Pose | TaskSelection::Orientation => true,
        TaskSelection::Directions { rows, count } => {
            (0..*count).any(|r| (3..6).any(|c| rows[(r, c)] != 0.0))
        }
    }
}

/// An optional 3-vector (zero when absent).
fn vector3_or_zero(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Vector3<f64>> {
    obj.map(|v| arrays::vector3(v, name))
        .transpose()
        .map(|v| v.unwrap_or_else(Vector3::zeros))
}

/// A pose reference from its Python parts; the orientation may be omitted only for a task
/// that does not involve it.
#[allow(clippy::too_many_arguments)]
pub(crate) fn pose_reference(
    selection: &TaskSelection,
    position: Option<&Bound<'_, PyAny>>,
    velocity: Option<&Bound<'_, PyAny>>,
    acceleration: Option<&Bound<'_, PyAny>>,
    orientation: Option<&Bound<'_, PyAny>>,
    angular_velocity: Option<&Bound<'_, PyAny>>,
    angular_acceleration: Option<&Bound<'_, PyAny>>,
) -> PyResult<PoseReference> {
    let position = vector3_or_zero(position, "position")?;
    let orientation = match orientation {
        Some(r) => arrays::matrix3(r, "orientation")?,
        None if !uses_orientation(selection) => Matrix3::identity(),
        None => {
            return Err(osc_error(
                "`orientation` (3 × 3 rotation matrix) is required for a task that controls \
                 the orientation",
            ));
        }
    };
    PoseReference::new(
        position,
        vector3_or_zero(velocity, "velocity")?,
        vector3_or_zero(acceleration, "acceleration")?,
        orientation,
        vector3_or_zero(angular_velocity, "angular_velocity")?,
        vector3_or_zero(angular_acceleration, "angular_acceleration")?,
    )
    .py()
}

/// A configured posture for the null space of a redundant arm: the joint acceleration
/// q̈0 = −(∇V0(q) + k_vq q̇) with V0 = ½ Σ k_i (q_i − q0_i)² (+ a joint-limit potential),
/// applied as Γ0 = Â q̈0 projected by Nᵀ (§5.1.3-5.1.4).
pub(crate) struct Posture {
    target: Vec<f64>,
    stiffness: Vec<f64>,
    damping: f64,
    limits: Option<JointLimitPotential>,
    acceleration: Vec<f64>,
}

impl Posture {
    /// From the Python arguments of `set_posture`.
    pub(crate) fn new(
        model: &Model,
        posture: &Bound<'_, PyAny>,
        stiffness: &Bound<'_, PyAny>,
        damping: f64,
        joint_limit_margin: Option<f64>,
        joint_limit_stiffness: f64,
    ) -> PyResult<Self> {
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
        let limits = joint_limit_margin
            .map(|margin| JointLimitPotential::new(model, margin, joint_limit_stiffness))
            .transpose()
            .py()?;
        Ok(Self {
            target,
            stiffness,
            damping,
            limits,
            acceleration: vec![0.0; n],
        })
    }

    /// q̈0 = −(∇V0(q) + k_vq q̇) at (q, q̇).
    pub(crate) fn acceleration(&mut self, q: &[f64], qd: &[f64]) -> &[f64] {
        for i in 0..q.len() {
            self.acceleration[i] =
                self.stiffness[i] * (q[i] - self.target[i]) + self.damping * qd[i];
        }
        if let Some(limits) = &self.limits {
            limits.add_gradient(q, &mut self.acceleration);
        }
        for a in self.acceleration.iter_mut() {
            *a = -*a;
        }
        &self.acceleration
    }
}

/// The null-space input of one control step: a torque Γ0, an acceleration q̈0 (Γ0 = Â q̈0), the
/// configured posture, or nothing; applied to a `DynamicDecoupling` before it computes.
pub(crate) fn apply_null_space(
    decoupling: &mut DynamicDecoupling,
    posture: Option<&mut Posture>,
    null_space_torque: Option<&Bound<'_, PyAny>>,
    null_space_acceleration: Option<&Bound<'_, PyAny>>,
    q: &[f64],
    qd: &[f64],
    scratch: &mut Vec<f64>,
) -> PyResult<()> {
    let n = q.len();
    scratch.resize(n, 0.0);
    match (null_space_torque, null_space_acceleration) {
        (Some(_), Some(_)) => Err(osc_error(
            "give `null_space_torque` or `null_space_acceleration`, not both",
        )),
        (Some(t), None) => {
            arrays::read_vector(t, "null_space_torque", scratch)?;
            decoupling.set_null_space_torque(scratch).py()
        }
        (None, Some(a)) => {
            arrays::read_vector(a, "null_space_acceleration", scratch)?;
            decoupling.set_null_space_acceleration(scratch).py()
        }
        // q and q̇ are checked by the core controller afterwards (non-finite values are
        // reported there as `q`/`qd`), so the posture is only evaluated at finite states.
        (None, None) => match posture {
            Some(p) if q.iter().chain(qd).all(|v| v.is_finite()) => {
                let qdd0 = p.acceleration(q, qd);
                decoupling.set_null_space_acceleration(qdd0).py()
            }
            _ => {
                decoupling.clear_null_space();
                Ok(())
            }
        },
    }
}

/// The dynamic decoupling layer shared by the decoupling-based controllers, built from the
/// common constructor arguments.
pub(crate) fn decoupling_layer(
    plant: &Plant,
    task: Task,
    coriolis_compensation: bool,
    gravity_compensation: bool,
    estimate: Option<PyRef<'_, PyModel>>,
    singularity_threshold: Option<f64>,
) -> PyResult<DynamicDecoupling> {
    let mut d = DynamicDecoupling::new(&plant.model, task)
        .py()?
        .with_coriolis_compensation(coriolis_compensation)
        .with_gravity_compensation(gravity_compensation)
        .with_policy(args::inversion_policy(singularity_threshold)?)
        .py()?;
    if let Some(e) = estimate {
        d = d.with_estimate_model(&plant.model, e.model.clone()).py()?;
    }
    Ok(d)
}

/// The task, the (translation, rotation) servo gains and the dynamic decoupling layer of the
/// trajectory-following controllers, from their common constructor arguments.
#[allow(clippy::too_many_arguments)]
pub(crate) fn servo_layer(
    plant: &Plant,
    frame: &Bound<'_, PyAny>,
    task: Option<&Bound<'_, PyAny>>,
    (kp, kv, kp_rot, kv_rot): (f64, f64, Option<f64>, Option<f64>),
    coriolis_compensation: bool,
    gravity_compensation: bool,
    estimate: Option<PyRef<'_, PyModel>>,
    singularity_threshold: Option<f64>,
) -> PyResult<(DynamicDecoupling, ServoGains, ServoGains)> {
    let task = task_arg(&plant.model, frame, task)?;
    let (translation, rotation) = gains(kp, kv, kp_rot, kv_rot)?;
    let decoupling = decoupling_layer(
        plant,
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

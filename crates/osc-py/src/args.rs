//! Parsing of the string and choice arguments: task selections, representations, orientation
//! error formulas, inversion policies.

use std::borrow::Cow;

use nalgebra::Vector6;
use osc_core::operational::controllers::OrientationErrorKind;
use osc_core::operational::{InversionPolicy, TaskSelection};
use osc_core::spatial::representation::{OrientationRepresentation, PositionRepresentation};
use osc_core::{FrameId, Model};
use osc_sim::Integrator;
use osc_sim::actuation::Actuation;
use osc_sim::progress::ProgressMode;
use osc_sim::sensors::{ForceTorqueParameters, ForceTorqueSensor};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyString};

use crate::arrays;
use crate::errors::{IntoPyResult, osc_error, sim_error};

/// The text of a `str` argument.
pub(crate) fn text<'a>(obj: &'a Bound<'_, PyAny>, name: &str) -> PyResult<Cow<'a, str>> {
    let s = obj.cast::<PyString>().map_err(|_| {
        osc_error(format!(
            "`{name}` must be a str, got {}",
            obj.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ))
    })?;
    s.to_cow()
}

/// The task selection of a `task=` argument: `None` or `"pose"` (6 rows [v; ω]), `"position"`
/// (3 rows v), `"orientation"` (3 rows ω), or an (m, 6) array of orthonormal rows.
pub(crate) fn task_selection(task: Option<&Bound<'_, PyAny>>) -> PyResult<TaskSelection> {
    let Some(task) = task else {
        return Ok(TaskSelection::Pose);
    };
    let py = task.py();
    // Fast path: string literals are interned, so identity usually decides.
    if task.is(intern!(py, "pose")) {
        return Ok(TaskSelection::Pose);
    }
    if task.is(intern!(py, "position")) {
        return Ok(TaskSelection::Position);
    }
    if task.is(intern!(py, "orientation")) {
        return Ok(TaskSelection::Orientation);
    }
    if let Ok(s) = task.cast::<PyString>() {
        return match s.to_cow()?.as_ref() {
            "pose" => Ok(TaskSelection::Pose),
            "position" => Ok(TaskSelection::Position),
            "orientation" => Ok(TaskSelection::Orientation),
            other => Err(osc_error(format!(
                "`task` must be \"pose\", \"position\", \"orientation\" or an (m, 6) array of \
                 orthonormal directions, got {other:?}"
            ))),
        };
    }
    let rows = arrays::matrix_any(task, "task", None, Some(6))?;
    let directions: Vec<Vector6<f64>> = rows
        .row_iter()
        .map(|r| Vector6::from_iterator(r.iter().copied()))
        .collect();
    TaskSelection::directions(&directions).map_err(crate::errors::core_error)
}

/// A short name of a task selection, for `repr`.
pub(crate) fn task_name(selection: &TaskSelection) -> String {
    match selection {
        TaskSelection::Pose => "pose".into(),
        TaskSelection::Position => "position".into(),
        TaskSelection::Orientation => "orientation".into(),
        TaskSelection::Directions { count, .. } => format!("{count} directions"),
    }
}

/// `"cartesian"`, `"cylindrical"` or `"spherical"`.
pub(crate) fn position_representation(obj: &Bound<'_, PyAny>) -> PyResult<PositionRepresentation> {
    match text(obj, "position_rep")?.to_ascii_lowercase().as_str() {
        "cartesian" => Ok(PositionRepresentation::Cartesian),
        "cylindrical" => Ok(PositionRepresentation::Cylindrical),
        "spherical" => Ok(PositionRepresentation::Spherical),
        other => Err(osc_error(format!(
            "`position_rep` must be \"cartesian\", \"cylindrical\" or \"spherical\", got {other:?}"
        ))),
    }
}

/// `"direction_cosines"`, `"euler_angles"` (ZXZ) or `"euler_parameters"` (also `"quaternion"`).
pub(crate) fn orientation_representation(
    obj: &Bound<'_, PyAny>,
) -> PyResult<OrientationRepresentation> {
    match text(obj, "orientation_rep")?.to_ascii_lowercase().as_str() {
        "direction_cosines" => Ok(OrientationRepresentation::DirectionCosines),
        "euler_angles" | "zxz" => Ok(OrientationRepresentation::EulerAngles),
        "euler_parameters" | "quaternion" => Ok(OrientationRepresentation::EulerParameters),
        other => Err(osc_error(format!(
            "`orientation_rep` must be \"direction_cosines\", \"euler_angles\" or \
             \"euler_parameters\", got {other:?}"
        ))),
    }
}

/// `"euler_parameters"` (default, eq. 4.61), `"direction_cosines"` (eq. 4.60) or `"exact"`.
pub(crate) fn orientation_error_kind(
    obj: Option<&Bound<'_, PyAny>>,
) -> PyResult<OrientationErrorKind> {
    let Some(obj) = obj else {
        return Ok(OrientationErrorKind::default());
    };
    match text(obj, "orientation_error")?
        .to_ascii_lowercase()
        .as_str()
    {
        "euler_parameters" | "quaternion" => Ok(OrientationErrorKind::EulerParameters),
        "direction_cosines" => Ok(OrientationErrorKind::DirectionCosines),
        "exact" | "rotation_vector" => Ok(OrientationErrorKind::Exact),
        other => Err(osc_error(format!(
            "`orientation_error` must be \"euler_parameters\", \"direction_cosines\" or \
             \"exact\", got {other:?}"
        ))),
    }
}

/// The inversion policy of Λ: `threshold=None` is the exact inverse (an error at a
/// singularity), a number in (0, 1) the damped inverse with that threshold on σ_min/σ_max.
pub(crate) fn inversion_policy(threshold: Option<f64>) -> PyResult<InversionPolicy> {
    match threshold {
        None => Ok(InversionPolicy::Exact),
        Some(t) if t > 0.0 && t < 1.0 => Ok(InversionPolicy::Damped { threshold: t }),
        Some(t) => Err(osc_error(format!(
            "`singularity_threshold` must be in (0, 1) or None (exact inverse), got {t}"
        ))),
    }
}

/// The `singularity_threshold` of an inversion policy (None: the exact inverse).
pub(crate) fn policy_threshold(policy: InversionPolicy) -> Option<f64> {
    match policy {
        InversionPolicy::Damped { threshold } => Some(threshold),
        InversionPolicy::Exact => None,
    }
}

/// A per-call `singularity_threshold=` argument: omitted (or `...`) means the model's setting
/// (`Model.singularity_threshold`), `None` the exact inverse, a number in (0, 1) the damped
/// inverse with that threshold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum SingularityThreshold {
    /// The setting of the model the call is made on.
    ModelSetting,
    /// `None` (exact) or a threshold, validated by [`SingularityThreshold::policy`].
    Given(Option<f64>),
}

impl SingularityThreshold {
    /// Parses the argument (`None`, `...` or a real number; not a bool).
    pub(crate) fn from_arg(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        if obj.is_none() {
            return Ok(Self::Given(None));
        }
        if obj.as_ptr() == pyo3::types::PyEllipsis::get(obj.py()).as_ptr() {
            return Ok(Self::ModelSetting);
        }
        if !obj.is_instance_of::<pyo3::types::PyBool>()
            && let Ok(t) = obj.extract::<f64>()
        {
            return Ok(Self::Given(Some(t)));
        }
        Err(osc_error(format!(
            "`singularity_threshold` must be a number in (0, 1), None (exact inverse) or \
             omitted (the model's setting), got {}",
            obj.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        )))
    }

    /// The inversion policy of a call on a model whose setting is `model_policy`.
    pub(crate) fn policy(self, model_policy: InversionPolicy) -> PyResult<InversionPolicy> {
        match self {
            Self::ModelSetting => Ok(model_policy),
            Self::Given(t) => inversion_policy(t),
        }
    }
}

impl<'a, 'py> FromPyObject<'a, 'py> for SingularityThreshold {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        Self::from_arg(&obj)
    }
}

/// The Python type name of `obj`, for error messages.
pub(crate) fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "object".into())
}

/// A real scalar argument: an int, a float or anything with `__float__` (a numpy scalar), but
/// not a bool or a str; `None` gives `default`. The range (and NaN/inf) is checked by osc-sim.
pub(crate) fn real(obj: Option<&Bound<'_, PyAny>>, name: &str, default: f64) -> PyResult<f64> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(default);
    };
    if obj.is_instance_of::<PyBool>() || obj.is_instance_of::<PyString>() {
        return Err(osc_error(format!(
            "`{name}` must be a real number, got {}",
            type_name(obj)
        )));
    }
    obj.extract::<f64>().map_err(|_| {
        osc_error(format!(
            "`{name}` must be a real number, got {}",
            type_name(obj)
        ))
    })
}

/// A noise seed: a non-negative int (not a bool); `None` gives 0.
pub(crate) fn seed_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<u64> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(0);
    };
    if obj.is_instance_of::<PyBool>() {
        return Err(osc_error("`seed` must be a non-negative int, got bool"));
    }
    obj.extract::<u64>().map_err(|_| {
        osc_error(format!(
            "`seed` must be a non-negative int below 2**64, got {}",
            obj.repr()
                .map(|r| r.to_string())
                .unwrap_or_else(|_| type_name(obj))
        ))
    })
}

/// The integrator named `name`: "rk4", "semi_implicit_euler" or "symplectic_euler" (no
/// "euler": there are two first-order Euler methods here).
pub(crate) fn integrator_arg(obj: &Bound<'_, PyAny>) -> PyResult<Integrator> {
    let name = text(obj, "integrator")?;
    Integrator::from_name(&name).ok_or_else(|| {
        osc_error(format!(
            "`integrator` must be \"rk4\", \"semi_implicit_euler\" or \"symplectic_euler\", \
             got {name:?}"
        ))
    })
}

/// The actuation model named by `actuation` for `model`: None or "model" (effort-limit
/// saturation, the model's friction and limit stops), "no_friction" or "ideal".
pub(crate) fn actuation_arg(
    model: &Model,
    actuation: Option<&Bound<'_, PyAny>>,
) -> PyResult<Actuation> {
    match actuation
        .map(|a| text(a, "actuation"))
        .transpose()?
        .as_deref()
    {
        None | Some("model") => Ok(Actuation::from_model(model)),
        Some("no_friction") => Ok(Actuation::from_model(model).without_friction()),
        Some("ideal") => Ok(Actuation::ideal(model)),
        Some(other) => Err(osc_error(format!(
            "`actuation` must be \"model\", \"no_friction\" or \"ideal\", got {other:?}"
        ))),
    }
}

/// The progress mode named `name` ("auto", "off", "always"; True = "always", False = "off").
pub(crate) fn progress_arg(obj: &Bound<'_, PyAny>) -> PyResult<ProgressMode> {
    if let Ok(b) = obj.extract::<bool>() {
        return Ok(if b {
            ProgressMode::Always
        } else {
            ProgressMode::Off
        });
    }
    let name = text(obj, "progress")?;
    match name.as_ref() {
        "auto" => Ok(ProgressMode::Auto),
        "off" | "never" => Ok(ProgressMode::Off),
        "always" | "on" => Ok(ProgressMode::Always),
        other => Err(osc_error(format!(
            "`progress` must be \"auto\", \"off\" or \"always\", got {other:?}"
        ))),
    }
}

/// A finite positive number or an `osc.OscError` naming it.
pub(crate) fn positive(name: &str, value: f64) -> PyResult<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(osc_error(format!(
            "`{name}` must be finite and positive, got {value}"
        )))
    }
}

/// A force/torque sensor at `frame` (name or index) of `model` from the Python arguments
/// [stiffness, damping, force_noise, moment_noise] (None: the defaults k_s = 1e5 N/m,
/// d_s = 100 N·s/m, no noise) and `seed`.
pub(crate) fn force_torque_sensor_arg(
    model: &Model,
    frame: &Bound<'_, PyAny>,
    [stiffness, damping, force_noise, moment_noise]: [Option<&Bound<'_, PyAny>>; 4],
    seed: Option<&Bound<'_, PyAny>>,
) -> PyResult<ForceTorqueSensor> {
    let id = resolve_frame(model, frame)?;
    let name = &model.frame(id).map_err(crate::errors::core_error)?.name;
    let defaults = ForceTorqueParameters::default();
    let parameters = ForceTorqueParameters {
        stiffness: real(stiffness, "stiffness", defaults.stiffness)?,
        damping: real(damping, "damping", defaults.damping)?,
        force_noise: real(force_noise, "force_noise", 0.0)?,
        moment_noise: real(moment_noise, "moment_noise", 0.0)?,
        seed: seed_arg(seed)?,
    };
    ForceTorqueSensor::new(model, name, parameters).map_err(sim_error)
}

/// The frame of `model` named by `frame`: a `str` name or an `int` index.
pub(crate) fn resolve_frame(model: &Model, frame: &Bound<'_, PyAny>) -> PyResult<FrameId> {
    if let Ok(name) = frame.cast::<PyString>() {
        return model.frame_id(&name.to_cow()?).py();
    }
    if !frame.is_instance_of::<pyo3::types::PyBool>()
        && let Ok(index) = frame.extract::<usize>()
    {
        let id = FrameId(index);
        model.frame(id).py()?;
        return Ok(id);
    }
    if !frame.is_instance_of::<pyo3::types::PyBool>()
        && let Ok(index) = frame.extract::<i64>()
    {
        return Err(osc_error(format!(
            "`frame` index must be ≥ 0 (frames are numbered from 0), got {index}"
        )));
    }
    Err(osc_error(format!(
        "`frame` must be a frame name (str) or index (int), got {}",
        frame
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_default()
    )))
}

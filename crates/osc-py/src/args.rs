//! Parsing of the string and choice arguments: task selections, representations, orientation
//! error formulas, inversion policies.

use std::borrow::Cow;

use nalgebra::Vector6;
use osc_core::operational::controllers::OrientationErrorKind;
use osc_core::operational::{InversionPolicy, TaskSelection};
use osc_core::spatial::representation::{OrientationRepresentation, PositionRepresentation};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::arrays;
use crate::errors::osc_error;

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

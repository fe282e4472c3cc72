//! `Model.from_dh`: Denavit–Hartenberg tables given as Python rows (tuples or dicts).

use nalgebra::{Matrix3, Vector3};
use osc_core::Model;
use osc_core::model::dh::{DhRow, StandardDhRow, from_modified_dh, from_standard_dh};
use osc_core::model::{JointKind, JointLimits};
use osc_core::spatial::{SpatialInertia, Transform};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays;
use crate::errors::{IntoPyResult, osc_error};

/// Keys a dict row may have, for both conventions.
const DYNAMIC_KEYS: [&str; 10] = [
    "type",
    "mass",
    "com",
    "inertia",
    "rotor_inertia",
    "gear_ratio",
    "lower",
    "upper",
    "velocity",
    "effort",
];

/// The convention-independent part of a row.
struct RowCommon {
    kind: JointKind,
    inertia: SpatialInertia,
    rotor_inertia: f64,
    gear_ratio: f64,
    limits: JointLimits,
}

impl Default for RowCommon {
    fn default() -> Self {
        Self {
            kind: JointKind::Revolute,
            inertia: SpatialInertia::zero(),
            rotor_inertia: 0.0,
            gear_ratio: 1.0,
            limits: JointLimits::default(),
        }
    }
}

/// A number from a dict row.
fn number(dict: &Bound<'_, PyDict>, key: &str, row: usize) -> PyResult<Option<f64>> {
    match dict.get_item(key)? {
        None => Ok(None),
        Some(v) => {
            let x = v
                .extract::<f64>()
                .map_err(|_| osc_error(format!("DH row {row}: `{key}` must be a real number")))?;
            if x.is_nan() {
                return Err(osc_error(format!("DH row {row}: `{key}` is NaN")));
            }
            Ok(Some(x))
        }
    }
}

/// A finite number (kinematic and dynamic parameters, not limits).
fn finite(dict: &Bound<'_, PyDict>, key: &str, row: usize) -> PyResult<Option<f64>> {
    let x = number(dict, key, row)?;
    if let Some(v) = x
        && !v.is_finite()
    {
        return Err(osc_error(format!("DH row {row}: `{key}` must be finite")));
    }
    Ok(x)
}

/// The inertia tensor about the COM: 3 × 3 (symmetric) or [Ixx, Iyy, Izz, Ixy, Iyz, Ixz].
fn inertia_tensor(value: &Bound<'_, PyAny>, row: usize) -> PyResult<Matrix3<f64>> {
    let name = format!("rows[{row}]['inertia']");
    let array = arrays::float_array(value, &name)?;
    use numpy::PyUntypedArrayMethods;
    let tensor = if array.ndim() == 1 {
        let v = arrays::vector(value, &name, Some(6))?;
        Matrix3::new(v[0], v[3], v[5], v[3], v[1], v[4], v[5], v[4], v[2])
    } else {
        let m = arrays::matrix(value, &name, 3, 3)?;
        Matrix3::from_fn(|r, c| m[(r, c)])
    };
    arrays::check_finite(&name, tensor.as_slice())?;
    Ok(tensor)
}

/// A link inertia; `strict` also requires the triangle inequalities of the principal moments.
fn link_inertia(
    mass: f64,
    com: Vector3<f64>,
    tensor: Matrix3<f64>,
    strict: bool,
    row: usize,
) -> PyResult<SpatialInertia> {
    let context = |e: osc_core::OscError| osc_error(format!("DH row {row}: {e}"));
    if strict {
        return SpatialInertia::from_com(mass, com, tensor).map_err(context);
    }
    if mass < 0.0 {
        return Err(osc_error(format!("DH row {row}: negative mass {mass}")));
    }
    let scale = tensor.amax().max(1e-300);
    if (tensor - tensor.transpose()).amax() > 1e-9 * scale {
        return Err(osc_error(format!(
            "DH row {row}: the inertia tensor is not symmetric"
        )));
    }
    let sym = (tensor + tensor.transpose()) * 0.5;
    if sym.symmetric_eigenvalues().min() < -1e-9 * scale {
        return Err(osc_error(format!(
            "DH row {row}: the inertia tensor is not positive semi-definite"
        )));
    }
    Ok(SpatialInertia::from_com_unchecked(mass, com, sym))
}

/// The dynamic parameters, type and limits of a dict row.
fn common(dict: &Bound<'_, PyDict>, row: usize, strict: bool) -> PyResult<RowCommon> {
    let mut c = RowCommon::default();
    if let Some(t) = dict.get_item("type")? {
        let t = crate::args::text(&t, "type")?.to_ascii_lowercase();
        c.kind = match t.as_str() {
            "revolute" | "r" => JointKind::Revolute,
            "prismatic" | "p" => JointKind::Prismatic,
            other => {
                return Err(osc_error(format!(
                    "DH row {row}: `type` must be \"revolute\" or \"prismatic\", got {other:?}"
                )));
            }
        };
    }
    let mass = finite(dict, "mass", row)?.unwrap_or(0.0);
    let com = match dict.get_item("com")? {
        Some(v) => arrays::vector3(&v, &format!("rows[{row}]['com']"))?,
        None => Vector3::zeros(),
    };
    arrays::check_finite(&format!("rows[{row}]['com']"), com.as_slice())?;
    let tensor = match dict.get_item("inertia")? {
        Some(v) => inertia_tensor(&v, row)?,
        None => Matrix3::zeros(),
    };
    c.inertia = link_inertia(mass, com, tensor, strict, row)?;
    c.rotor_inertia = finite(dict, "rotor_inertia", row)?.unwrap_or(0.0);
    c.gear_ratio = finite(dict, "gear_ratio", row)?.unwrap_or(1.0);
    let defaults = JointLimits::default();
    c.limits = JointLimits {
        lower: number(dict, "lower", row)?.unwrap_or(defaults.lower),
        upper: number(dict, "upper", row)?.unwrap_or(defaults.upper),
        velocity: number(dict, "velocity", row)?.unwrap_or(defaults.velocity),
        effort: number(dict, "effort", row)?.unwrap_or(defaults.effort),
    };
    Ok(c)
}

/// Rejects keys that neither the convention nor [`DYNAMIC_KEYS`] know (catches typos).
fn check_keys(dict: &Bound<'_, PyDict>, kinematic: &[&str], row: usize) -> PyResult<()> {
    for key in dict.keys() {
        let key = crate::args::text(&key, "key")?;
        if !kinematic.contains(&key.as_ref()) && !DYNAMIC_KEYS.contains(&key.as_ref()) {
            return Err(osc_error(format!(
                "DH row {row}: unknown key {key:?} (expected {} or {})",
                kinematic.join(", "),
                DYNAMIC_KEYS.join(", ")
            )));
        }
    }
    Ok(())
}

fn modified_row(row: &Bound<'_, PyAny>, i: usize, strict: bool) -> PyResult<DhRow> {
    if let Ok(dict) = row.cast::<PyDict>() {
        check_keys(dict, &["alpha", "a", "d", "theta"], i)?;
        let alpha = finite(dict, "alpha", i)?.unwrap_or(0.0);
        let a = finite(dict, "a", i)?.unwrap_or(0.0);
        let d = finite(dict, "d", i)?.unwrap_or(0.0);
        let theta = finite(dict, "theta", i)?.unwrap_or(0.0);
        let c = common(dict, i, strict)?;
        let base = match c.kind {
            JointKind::Revolute => DhRow::revolute(alpha, a, d, theta),
            JointKind::Prismatic => DhRow::prismatic(alpha, a, theta, d),
        };
        return Ok(base
            .with_inertia(c.inertia)
            .with_rotor(c.rotor_inertia, c.gear_ratio)
            .with_limits(c.limits));
    }
    let v = arrays::vector(row, &format!("rows[{i}]"), Some(4))?;
    arrays::check_finite(&format!("rows[{i}]"), &v)?;
    Ok(DhRow::revolute(v[0], v[1], v[2], v[3]))
}

fn standard_row(row: &Bound<'_, PyAny>, i: usize, strict: bool) -> PyResult<StandardDhRow> {
    if let Ok(dict) = row.cast::<PyDict>() {
        check_keys(dict, &["d", "a", "alpha", "theta"], i)?;
        let d = finite(dict, "d", i)?.unwrap_or(0.0);
        let a = finite(dict, "a", i)?.unwrap_or(0.0);
        let alpha = finite(dict, "alpha", i)?.unwrap_or(0.0);
        let theta = finite(dict, "theta", i)?.unwrap_or(0.0);
        let c = common(dict, i, strict)?;
        let base = match c.kind {
            JointKind::Revolute => StandardDhRow::revolute(d, a, alpha, theta),
            JointKind::Prismatic => StandardDhRow::prismatic(theta, a, alpha, d),
        };
        return Ok(base
            .with_inertia(c.inertia)
            .with_rotor(c.rotor_inertia, c.gear_ratio)
            .with_limits(c.limits));
    }
    let v = arrays::vector(row, &format!("rows[{i}]"), Some(4))?;
    arrays::check_finite(&format!("rows[{i}]"), &v)?;
    Ok(StandardDhRow::revolute(v[0], v[1], v[2], v[3]))
}

/// A 4 × 4 homogeneous transform argument.
pub(crate) fn transform_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Transform> {
    let m = arrays::matrix(obj, name, 4, 4)?;
    arrays::check_finite(name, m.as_slice())?;
    let last_row = [m[(3, 0)], m[(3, 1)], m[(3, 2)], m[(3, 3)]];
    if last_row != [0.0, 0.0, 0.0, 1.0] {
        return Err(osc_error(format!(
            "`{name}` is not a homogeneous transform: its last row is {last_row:?}, not [0, 0, 0, 1]"
        )));
    }
    let rotation = Matrix3::from_fn(|r, c| m[(r, c)]);
    let rotation = arrays::validated_rotation(&rotation, name)?;
    Ok(Transform::new(
        rotation,
        Vector3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]),
    ))
}

/// Builds the model of a DH table.
pub(crate) fn model_from_dh(
    rows: &Bound<'_, PyAny>,
    convention: &str,
    tool: Option<&Bound<'_, PyAny>>,
    name: &str,
    strict: bool,
) -> PyResult<Model> {
    let tool = tool.map(|t| transform_arg(t, "tool")).transpose()?;
    let iter = rows
        .try_iter()
        .map_err(|_| osc_error("`rows` must be a sequence of DH rows (tuples or dicts)"))?;
    let items: Vec<Bound<'_, PyAny>> = iter.collect::<PyResult<_>>()?;
    if items.is_empty() {
        return Err(osc_error("`rows` must hold at least one DH row"));
    }
    match convention.to_ascii_lowercase().as_str() {
        "modified" | "craig" => {
            let table = items
                .iter()
                .enumerate()
                .map(|(i, r)| modified_row(r, i, strict))
                .collect::<PyResult<Vec<_>>>()?;
            from_modified_dh(name, &table, tool).py()
        }
        "standard" | "paul" => {
            let table = items
                .iter()
                .enumerate()
                .map(|(i, r)| standard_row(r, i, strict))
                .collect::<PyResult<Vec<_>>>()?;
            from_standard_dh(name, &table, tool).py()
        }
        other => Err(osc_error(format!(
            "`convention` must be \"modified\" or \"standard\", got {other:?}"
        ))),
    }
}

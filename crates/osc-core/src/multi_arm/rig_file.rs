//! Rig description files (JSON): the arms (bundled model name, base placement, grasp frame,
//! grasp placement on the object, nominal joint configuration), the held object (mass, centre
//! of mass, inertia, nominal pose) and gravity. The format is documented in `models/README.md`
//! (section "Multi-arm rigs"); the bundled rigs are `osc_models::RIGS`.
//!
//! ```text
//! {
//!   "name": "two_puma560_box",
//!   "description": "…",
//!   "gravity": [0.0, 0.0, -9.81],
//!   "object": { "mass": 2.0, "com": [0, 0, 0],
//!               "inertia": [ixx, iyy, izz, ixy, ixz, iyz],   // about the COM, object axes
//!               "pose": { "xyz": [..], "rpy": [..] } },       // nominal world_T_O
//!   "arms": [ { "model": "puma560",
//!               "base": { "xyz": [..], "rpy": [..] },          // world_T_base
//!               "grasp_frame": "flange",
//!               "object_to_grasp": { "xyz": [..], "rpy": [..] }, // O_T_grasp
//!               "q": [..] } ]                                   // nominal joint positions
//! }
//! ```
//!
//! Poses are URDF-style: R = Rz(yaw) Ry(pitch) Rx(roll), metres and radians. The models are
//! looked up by name through a caller-supplied resolver (e.g. `osc_models::urdf`), so this
//! crate does not depend on the model crate.

use nalgebra::{DVector, Matrix3, Vector3};
use serde_json::Value;

use super::rig::{MultiArmRig, RigArm, RigObject};
use crate::spatial::{SpatialInertia, Transform};
use crate::{Model, OscError, Result};

/// A parsed rig file: the rig and its nominal state.
#[derive(Debug, Clone)]
pub struct RigFile {
    /// The rig's name.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// The rig.
    pub rig: MultiArmRig,
    /// Nominal stacked joint positions (the arms' `q` in order).
    pub nominal_q: DVector<f64>,
    /// Nominal world_T_O.
    pub nominal_object_pose: Transform,
}

fn err(name: &str, what: impl std::fmt::Display) -> OscError {
    OscError::InvalidModel(format!("rig file `{name}`: {what}"))
}

fn field<'a>(name: &str, v: &'a Value, path: &str, key: &str) -> Result<&'a Value> {
    v.get(key)
        .ok_or_else(|| err(name, format!("{path}: missing `{key}`")))
}

fn number(name: &str, v: &Value, path: &str) -> Result<f64> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        _ => Err(err(
            name,
            format!("{path}: expected a finite number, got {v}"),
        )),
    }
}

fn numbers(name: &str, v: &Value, path: &str, len: Option<usize>) -> Result<Vec<f64>> {
    let a = v.as_array().ok_or_else(|| {
        err(
            name,
            format!("{path}: expected an array of numbers, got {v}"),
        )
    })?;
    if let Some(n) = len
        && a.len() != n
    {
        return Err(err(
            name,
            format!("{path}: expected {n} numbers, got {}", a.len()),
        ));
    }
    a.iter()
        .enumerate()
        .map(|(k, x)| number(name, x, &format!("{path}[{k}]")))
        .collect()
}

fn vec3(name: &str, v: &Value, path: &str) -> Result<[f64; 3]> {
    let x = numbers(name, v, path, Some(3))?;
    Ok([x[0], x[1], x[2]])
}

fn pose(name: &str, v: &Value, path: &str) -> Result<Transform> {
    let xyz = vec3(name, field(name, v, path, "xyz")?, &format!("{path}.xyz"))?;
    let rpy = match v.get("rpy") {
        Some(r) => vec3(name, r, &format!("{path}.rpy"))?,
        None => [0.0; 3],
    };
    Ok(Transform::from_xyz_rpy(xyz, rpy))
}

fn string<'a>(name: &str, v: &'a Value, path: &str) -> Result<&'a str> {
    v.as_str()
        .ok_or_else(|| err(name, format!("{path}: expected a string, got {v}")))
}

/// Parses a rig file. `urdf_of(model_name)` returns the URDF text of a model (e.g.
/// `osc_models::urdf`, or a closure that reads files), `None` for an unknown name.
///
/// Errors: [`OscError::InvalidModel`] for malformed JSON, a missing or mistyped field, a
/// number that is not finite or an array of the wrong length, an unknown model name, a
/// nominal `q` of the wrong length, an inertia that is not physical or a non-positive mass,
/// and everything [`MultiArmRig::new`] rejects; [`OscError::UnknownFrame`] for a grasp frame
/// the arm's model does not have; the URDF errors of the model.
pub fn parse_rig_file<S: AsRef<str>>(
    text: &str,
    urdf_of: impl Fn(&str) -> Option<S>,
) -> Result<RigFile> {
    let root: Value = serde_json::from_str(text)
        .map_err(|e| OscError::InvalidModel(format!("rig file: not valid JSON: {e}")))?;
    let name = root
        .get("name")
        .and_then(Value::as_str)
        .ok_or_else(|| OscError::InvalidModel("rig file: missing string `name`".into()))?
        .to_string();
    let n = name.as_str();
    let description = match root.get("description") {
        Some(d) => string(n, d, "description")?.to_string(),
        None => String::new(),
    };
    let gravity = match root.get("gravity") {
        Some(g) => Vector3::from(vec3(n, g, "gravity")?),
        None => Vector3::new(0.0, 0.0, -9.81),
    };
    let object = field(n, &root, "", "object")?;
    let mass = number(n, field(n, object, "object", "mass")?, "object.mass")?;
    if mass <= 0.0 {
        return Err(err(n, format!("object.mass must be > 0, got {mass}")));
    }
    let com = match object.get("com") {
        Some(c) => Vector3::from(vec3(n, c, "object.com")?),
        None => Vector3::zeros(),
    };
    let i = numbers(
        n,
        field(n, object, "object", "inertia")?,
        "object.inertia",
        Some(6),
    )?;
    let inertia_com = Matrix3::new(i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2]);
    let inertia = SpatialInertia::from_com(mass, com, inertia_com)
        .map_err(|e| err(n, format!("object.inertia: {e}")))?;
    let nominal_object_pose = match object.get("pose") {
        Some(p) => pose(n, p, "object.pose")?,
        None => Transform::identity(),
    };
    let arms_json = field(n, &root, "", "arms")?
        .as_array()
        .ok_or_else(|| err(n, "`arms` must be an array"))?;
    let mut arms = Vec::with_capacity(arms_json.len());
    let mut nominal_q = Vec::new();
    for (k, a) in arms_json.iter().enumerate() {
        let path = format!("arms[{k}]");
        let model_name = string(n, field(n, a, &path, "model")?, &format!("{path}.model"))?;
        let urdf = urdf_of(model_name)
            .ok_or_else(|| err(n, format!("{path}.model: unknown model `{model_name}`")))?;
        let model = Model::from_urdf_str(urdf.as_ref())?;
        let base = pose(n, field(n, a, &path, "base")?, &format!("{path}.base"))?;
        let frame_name = string(
            n,
            field(n, a, &path, "grasp_frame")?,
            &format!("{path}.grasp_frame"),
        )?;
        let grasp_frame = model.frame_id(frame_name)?;
        let object_to_grasp = pose(
            n,
            field(n, a, &path, "object_to_grasp")?,
            &format!("{path}.object_to_grasp"),
        )?;
        let q = match a.get("q") {
            Some(q) => numbers(n, q, &format!("{path}.q"), Some(model.dof()))?,
            None => vec![0.0; model.dof()],
        };
        nominal_q.extend(q);
        arms.push(RigArm {
            model,
            base,
            grasp_frame,
            object_to_grasp,
        });
    }
    let rig = MultiArmRig::new(arms, RigObject { inertia }, gravity).map_err(|e| err(n, e))?;
    Ok(RigFile {
        name,
        description,
        rig,
        nominal_q: DVector::from_vec(nominal_q),
        nominal_object_pose,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const PLANAR: &str = osc_models::PLANAR_3R;

    fn resolver(name: &str) -> Option<&'static str> {
        (name == "planar_3r").then_some(PLANAR)
    }

    fn text(model: &str, frame: &str, mass: &str, q: &str) -> String {
        format!(
            r#"{{"name": "t", "object": {{"mass": {mass}, "inertia": [0.1, 0.1, 0.1, 0, 0, 0]}},
               "arms": [{{"model": "{model}", "base": {{"xyz": [0, 0, 0]}}, "grasp_frame": "{frame}",
                          "object_to_grasp": {{"xyz": [0.1, 0, 0], "rpy": [0, 0, 0.5]}}, "q": {q}}}]}}"#
        )
    }

    #[test]
    fn parses_and_reports_typed_errors() {
        let ok =
            parse_rig_file(&text("planar_3r", "ee", "2.0", "[0.1, 0.2, 0.3]"), resolver).unwrap();
        assert_eq!(ok.rig.arm_count(), 1);
        assert_eq!(ok.nominal_q.as_slice(), &[0.1, 0.2, 0.3]);
        assert!((ok.rig.arm(0).object_to_grasp.translation.x - 0.1).abs() < 1e-15);
        assert_eq!(ok.rig.gravity_acceleration(), Vector3::new(0.0, 0.0, -9.81));
        let e = parse_rig_file(&text("nope", "ee", "2.0", "[0, 0, 0]"), resolver).unwrap_err();
        assert!(
            matches!(&e, OscError::InvalidModel(m) if m.contains("unknown model `nope`")),
            "{e}"
        );
        let e =
            parse_rig_file(&text("planar_3r", "wrist", "2.0", "[0, 0, 0]"), resolver).unwrap_err();
        assert_eq!(e, OscError::UnknownFrame("wrist".into()));
        let e = parse_rig_file(&text("planar_3r", "ee", "-1", "[0, 0, 0]"), resolver).unwrap_err();
        assert!(
            matches!(&e, OscError::InvalidModel(m) if m.contains("object.mass")),
            "{e}"
        );
        let e =
            parse_rig_file(&text("planar_3r", "ee", "\"two\"", "[0, 0, 0]"), resolver).unwrap_err();
        assert!(
            matches!(&e, OscError::InvalidModel(m) if m.contains("finite number")),
            "{e}"
        );
        let e = parse_rig_file(&text("planar_3r", "ee", "2.0", "[0, 0]"), resolver).unwrap_err();
        assert!(
            matches!(&e, OscError::InvalidModel(m) if m.contains("arms[0].q")),
            "{e}"
        );
        let e = parse_rig_file("{", resolver).unwrap_err();
        assert!(
            matches!(&e, OscError::InvalidModel(m) if m.contains("JSON")),
            "{e}"
        );
    }
}

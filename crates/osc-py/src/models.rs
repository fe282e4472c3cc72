//! The robot models bundled with the package: the URDF files of the repository's `models/`
//! directory, embedded in the extension at compile time (so the wheel needs no data files).
//! Exposed as `osc.models.<name>()` by `python/osc/models.py`.

use osc_core::Model;
use pyo3::prelude::*;

use crate::errors::{IntoPyResult, osc_error};
use crate::model::{PyModel, with_optional_gravity_acceleration};

/// (name, URDF text, description) of every bundled model.
const BUNDLED: [(&str, &str, &str); 8] = [
    (
        "puma560",
        include_str!("../../../models/puma560_akb.urdf"),
        "PUMA 560, Armstrong-Khatib-Burdick 1986 parameters (modified DH, link-side rotor \
         inertias); joints j1..j6, frames base_link, link1..link6, flange",
    ),
    (
        "puma560_corke",
        include_str!("../../../models/puma560_corke.urdf"),
        "PUMA 560 of Corke's Robotics Toolbox (standard DH, G^2 Jm rotor inertias, friction); \
         reproduces the toolbox's published M, g and Lambda at qn with frame flange",
    ),
    (
        "panda",
        include_str!("../../../models/panda.urdf"),
        "Franka Emika Panda, 7 dof, with hand and fingers (fixed bodies); frames \
         panda_link0..7, flange, panda_hand, hand_tcp, ...",
    ),
    (
        "panda_nohand",
        include_str!("../../../models/panda_nohand.urdf"),
        "Franka Emika Panda, 7 dof, arm only; frames panda_link0..7, flange, hand_tcp",
    ),
    (
        "planar_3r",
        include_str!("../../../models/planar_3r.urdf"),
        "planar 3R arm of the notes (l = 1, 1, 1; uniform 1 kg rods; planes normal to gravity); \
         frames base_link, link1..link3, ee",
    ),
    (
        "ur5",
        include_str!("../../../models/ur5.urdf"),
        "Universal Robots UR5 (CB); frames base_link ... wrist_3_link, flange, tool0",
    ),
    (
        "rp_manipulator",
        include_str!("../../../models/rp_manipulator.urdf"),
        "RP manipulator of the notes (§3.2 Example 1): revolute j1 about z, prismatic j2 along \
         x; the notes' gravity is along -y (pass gravity_acceleration=(0, -9.81, 0))",
    ),
    (
        "macro_mini",
        include_str!("../../../models/macro_mini.urdf"),
        "macro/mini manipulator of the notes (§7.2): j1 revolute, j2 and j3 prismatic",
    ),
];

/// Loads the bundled model `name` (see `bundled_model_names()`), with an optional gravity
/// acceleration g0 (3, base frame; default (0, 0, -9.81) m/s²).
#[pyfunction]
#[pyo3(signature = (name, *, gravity_acceleration = None))]
pub(crate) fn bundled_model(
    name: &Bound<'_, PyAny>,
    gravity_acceleration: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyModel> {
    let name = crate::args::text(name, "name")?;
    let Some((_, xml, _)) = BUNDLED.iter().find(|(n, _, _)| *n == name) else {
        return Err(osc_error(format!(
            "no bundled model {name:?}; available: {}",
            BUNDLED.map(|b| b.0).join(", ")
        )));
    };
    let model = Model::from_urdf_str(xml).py()?;
    Ok(PyModel::new(with_optional_gravity_acceleration(
        model,
        gravity_acceleration,
    )?))
}

/// The names of the bundled models with a one-line description each.
#[pyfunction]
pub(crate) fn bundled_model_names() -> Vec<(&'static str, &'static str)> {
    BUNDLED.iter().map(|(n, _, d)| (*n, *d)).collect()
}

/// The URDF text of the bundled model `name`.
#[pyfunction]
pub(crate) fn bundled_urdf(name: &Bound<'_, PyAny>) -> PyResult<&'static str> {
    let name = crate::args::text(name, "name")?;
    BUNDLED
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|b| b.1)
        .ok_or_else(|| osc_error(format!("no bundled model {name:?}")))
}

/// Registers the functions of this file in the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(bundled_model, m)?)?;
    m.add_function(wrap_pyfunction!(bundled_model_names, m)?)?;
    m.add_function(wrap_pyfunction!(bundled_urdf, m)?)?;
    Ok(())
}

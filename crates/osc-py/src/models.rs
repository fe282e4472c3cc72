//! The robot models bundled with the package: the URDF texts embedded by the `osc-models`
//! crate at compile time (so the wheel needs no data files). Exposed as `osc.models.<name>()`
//! by `python/osc/models.py`.

use osc_core::Model;
use osc_models::BundledModel;
use pyo3::prelude::*;

use crate::errors::{IntoPyResult, osc_error};
use crate::model::{PyModel, with_optional_gravity_acceleration};

/// The bundled models of `osc_models` offered to Python: every robot (the loader's branching
/// test tree stays a Rust test model).
const PYTHON_MODELS: [&str; 9] = [
    "puma560",
    "puma560_corke",
    "panda",
    "panda_nohand",
    "planar_3r",
    "ur5",
    "rp_manipulator",
    "macro_mini",
    "puma560_gantry",
];

/// The bundled model `name` if Python offers it.
fn find(name: &str) -> Option<&'static BundledModel> {
    PYTHON_MODELS
        .contains(&name)
        .then(|| osc_models::find(name))
        .flatten()
}

/// Loads the bundled model `name` (see `bundled_model_names()`), with an optional gravity
/// acceleration g0 (3, base frame; default (0, 0, -9.81) m/s²).
#[pyfunction]
#[pyo3(signature = (name, *, gravity_acceleration = None))]
pub(crate) fn bundled_model(
    name: &Bound<'_, PyAny>,
    gravity_acceleration: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyModel> {
    let name = crate::args::text(name, "name")?;
    let Some(bundled) = find(&name) else {
        return Err(osc_error(format!(
            "no bundled model {name:?}; available: {}",
            PYTHON_MODELS.join(", ")
        )));
    };
    let model = Model::from_urdf_str(bundled.urdf).py()?;
    Ok(PyModel::new(with_optional_gravity_acceleration(
        model,
        gravity_acceleration,
    )?))
}

/// The names of the bundled models with a one-line description each.
#[pyfunction]
pub(crate) fn bundled_model_names() -> Vec<(&'static str, &'static str)> {
    PYTHON_MODELS
        .iter()
        .filter_map(|n| find(n))
        .map(|m| (m.name, m.description))
        .collect()
}

/// The URDF text of the bundled model `name`.
#[pyfunction]
pub(crate) fn bundled_urdf(name: &Bound<'_, PyAny>) -> PyResult<&'static str> {
    let name = crate::args::text(name, "name")?;
    find(&name)
        .map(|m| m.urdf)
        .ok_or_else(|| osc_error(format!("no bundled model {name:?}")))
}

/// Registers the functions of this file in the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(bundled_model, m)?)?;
    m.add_function(wrap_pyfunction!(bundled_model_names, m)?)?;
    m.add_function(wrap_pyfunction!(bundled_urdf, m)?)?;
    Ok(())
}

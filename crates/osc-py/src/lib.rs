//! Python bindings of osc (`import osc`): robot models, kinematics, dynamics, operational-space
//! dynamics and controllers of Khatib's framework, numpy in, numpy out.
//!
//! The extension module is `osc._native`; the pure-Python package `osc` (python/osc) re-exports
//! it and adds `osc.models`. One file per concern:
//!
//! * `errors.rs`: the `osc.OscError` exception (a `ValueError`) and error conversion;
//! * `arrays.rs`: numpy input conversion/validation and output arrays (`out=`);
//! * `args.rs`: string/choice arguments (task selections, representations, …);
//! * `model.rs`: the `osc.Model` class (constructors, attributes, hidden workspace);
//! * `dh.rs`: `Model.from_dh`;
//! * `models.rs`: the bundled URDF models;
//! * `kinematics.rs`, `dynamics.rs`, `operational.rs`, `redundancy.rs`: the methods of
//!   `osc.Model`;
//! * `representations.rs`: module functions on orientation/position representations;
//! * `controllers/`: the controller classes (one file each);
//! * `simulator.rs` (to come): `osc.Simulator`; register it in [`_native`] below.
//!
//! Every entry point validates its inputs and converts every Rust error into `osc.OscError`;
//! no code path panics on bad input (pyo3 would turn a panic into `PanicException`).

use pyo3::prelude::*;

mod args;
mod arrays;
mod controllers;
mod dh;
mod dynamics;
mod errors;
mod kinematics;
mod model;
mod models;
mod operational;
mod redundancy;
mod representations;

pub use errors::OscError;
pub use model::PyModel;

/// Native core of the `osc` package (see `help(osc)`).
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("OscError", py.get_type::<OscError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<model::PyModel>()?;
    models::register(m)?;
    representations::register(m)?;
    controllers::register(m)?;
    Ok(())
}

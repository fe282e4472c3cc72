//! Python bindings of osc (`import osc`): robot models, kinematics, dynamics, operational-space
//! dynamics and controllers of Khatib's framework, numpy in, numpy out.
//!
//! The extension module is `osc._native`; the pure-Python package `osc` (python/osc) re-exports
//! it and adds `osc.models`. One file per concern:
//!
//! * `errors.rs`: the `osc.OscError` exception (a `ValueError`) and error conversion;
//! * `arrays.rs`: numpy input conversion/validation and output arrays (`out=`);
//! * `args.rs`: the parsers of string, choice and scalar arguments (task selections,
//!   representations, integrators, actuation, sensors, …);
//! * `model.rs`: the `osc.Model` class (constructors, attributes, hidden workspace);
//! * `dh.rs`: `Model.from_dh`;
//! * `models.rs`: the bundled URDF models;
//! * `kinematics.rs`, `dynamics.rs`, `operational.rs`, `redundancy.rs`: the methods of
//!   `osc.Model`;
//! * `representations.rs`: module functions on orientation/position representations;
//! * `singularity.rs`: the singular configurations of §5.2 (`osc.singularities`,
//!   `osc.PumaSingularities`);
//! * `inertial.rs`: the inertial properties of chapter 6 (effective mass and inertia, their
//!   extremes, ellipsoid and belted ellipsoid), methods of `osc.Model`;
//! * `macro_mini.rs`: macro/mini structures of §7.1–7.2 (`osc.MacroMini`);
//! * `multi_arm.rs`: multi-arm systems of chapter 8 (`osc.MultiArmRig`);
//! * `rig_simulator.rs`: `osc.RigSimulator`, the closed-chain simulator of a rig, and
//!   `osc.bundled_rig`;
//! * `multi_arm_dynamics.rs`: the augmented object and minimum-effort distribution
//!   (`osc.AugmentedObject`);
//! * `multi_arm_distribution.rs`: the virtual linkage and minimum-norm grasp wrenches
//!   (`osc.VirtualLinkage`, `osc.minimum_norm_grasp_wrenches`);
//! * `multi_arm_controller.rs`: object tracking with internal forces (`osc.MultiArmTracking`);
//! * `controllers/`: the controller classes (one file each), their references and their place
//!   in the simulators' loop;
//! * `simulator.rs`, `simulator_environment.rs`: `osc.Simulator` (its contact and sensors);
//! * `rapier_simulator.rs`: `osc.RapierSimulator` (the rapier3d-f64 plant, same API and loop);
//! * `rapier_rig.rs`: `osc.RapierRig` (a multi-arm rig on rapier, grasp wrenches read back);
//! * `rig_run.rs`: `RapierRig.run` and `RigSimulator.run` with `osc.MultiArmTracking` (one
//!   GIL-free loop over both plants);
//! * `run.rs`: the `run(duration, controller, reference)` loop of both simulators;
//! * `reports.rs`: readings, contact state and recorded series as Python dicts;
//! * `scenarios.rs`: the functions of `osc.scenarios` (crate osc-scenarios).
//!
//! Every entry point validates its inputs and converts every Rust error into `osc.OscError`;
//! no code path panics on bad input (pyo3 would turn a panic into `PanicException`).

// The doc comments are Python docstrings whose indented formulas rustdoc would take for Rust
// examples; `doctest = false` in Cargo.toml does not stop an explicit `cargo test --doc`, so
// the items are hidden from doctest collection instead (`cfg(doctest)` is set only there).
#[cfg(not(doctest))]
use pyo3::prelude::*;

#[cfg(not(doctest))]
mod args;
#[cfg(not(doctest))]
mod arrays;
#[cfg(not(doctest))]
mod controllers;
#[cfg(not(doctest))]
mod dh;
#[cfg(not(doctest))]
mod dynamics;
#[cfg(not(doctest))]
mod errors;
#[cfg(not(doctest))]
mod inertial;
#[cfg(not(doctest))]
mod kinematics;
#[cfg(not(doctest))]
mod macro_mini;
#[cfg(not(doctest))]
mod model;
#[cfg(not(doctest))]
mod models;
#[cfg(not(doctest))]
mod multi_arm;
#[cfg(not(doctest))]
mod multi_arm_controller;
#[cfg(not(doctest))]
mod multi_arm_distribution;
#[cfg(not(doctest))]
mod multi_arm_dynamics;
#[cfg(not(doctest))]
mod multi_arm_scenarios;
#[cfg(not(doctest))]
mod operational;
#[cfg(not(doctest))]
mod rapier_rig;
#[cfg(not(doctest))]
mod rapier_simulator;
#[cfg(not(doctest))]
mod redundancy;
#[cfg(not(doctest))]
mod reports;
#[cfg(not(doctest))]
mod representations;
#[cfg(not(doctest))]
mod rig_run;
#[cfg(not(doctest))]
mod rig_simulator;
#[cfg(not(doctest))]
mod run;
#[cfg(not(doctest))]
mod scenarios;
#[cfg(not(doctest))]
mod simulator;
#[cfg(not(doctest))]
mod simulator_environment;
#[cfg(not(doctest))]
mod singularity;

#[cfg(not(doctest))]
pub use errors::OscError;
#[cfg(not(doctest))]
pub use model::PyModel;

/// Native core of the `osc` package (see `help(osc)`).
#[cfg(not(doctest))]
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("OscError", py.get_type::<OscError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<model::PyModel>()?;
    models::register(m)?;
    representations::register(m)?;
    singularity::register(m)?;
    macro_mini::register(m)?;
    multi_arm::register(m)?;
    multi_arm_dynamics::register(m)?;
    multi_arm_distribution::register(m)?;
    multi_arm_controller::register(m)?;
    controllers::register(m)?;
    simulator::register(m)?;
    scenarios::register(m)?;
    multi_arm_scenarios::register(m)?;
    rapier_simulator::register(m)?;
    rig_simulator::register(m)?;
    rapier_rig::register(m)?;
    Ok(())
}

//! The robot models bundled in [`osc_models`] (embedded URDF text, no file read at run time),
//! parsed into [`Model`]s with the default gravity (0, 0, −9.81) m/s² of the base frame.
//!
//! ```
//! let panda = osc_sim::models::panda().unwrap();
//! assert_eq!(panda.dof(), 7);
//! assert!(osc_sim::models::load("no such robot").is_err());
//! ```

use osc_core::Model;
use osc_core::multi_arm::{RigFile, parse_rig_file};

use crate::error::{Result, SimError};

/// The bundled model called `name` (one of [`osc_models::NAMES`]).
///
/// `Err(InvalidParameter)` for an unknown name.
pub fn load(name: &str) -> Result<Model> {
    let bundled = osc_models::find(name).ok_or_else(|| SimError::InvalidParameter {
        name: "name",
        reason: format!(
            "no bundled model {name:?}; available: {}",
            osc_models::NAMES.join(", ")
        ),
    })?;
    Ok(Model::from_urdf_str(bundled.urdf)?)
}

/// PUMA 560, Armstrong–Khatib–Burdick parameters ([`osc_models::PUMA560_AKB`]).
pub fn puma560() -> Result<Model> {
    load("puma560")
}

/// PUMA 560 of Corke's Robotics Toolbox ([`osc_models::PUMA560_CORKE`]).
pub fn puma560_corke() -> Result<Model> {
    load("puma560_corke")
}

/// Franka Emika Panda with its hand ([`osc_models::PANDA`]).
pub fn panda() -> Result<Model> {
    load("panda")
}

/// Franka Emika Panda, arm only ([`osc_models::PANDA_NOHAND`]).
pub fn panda_nohand() -> Result<Model> {
    load("panda_nohand")
}

/// Universal Robots UR5 ([`osc_models::UR5`]).
pub fn ur5() -> Result<Model> {
    load("ur5")
}

/// The planar 3R arm of the notes ([`osc_models::PLANAR_3R`]).
pub fn planar_3r() -> Result<Model> {
    load("planar_3r")
}

/// The RP manipulator of the notes ([`osc_models::RP_MANIPULATOR`]); the notes' gravity is
/// along −y (`Model::with_gravity`).
pub fn rp_manipulator() -> Result<Model> {
    load("rp_manipulator")
}

/// The macro/mini manipulator of the notes ([`osc_models::MACRO_MINI`]).
pub fn macro_mini() -> Result<Model> {
    load("macro_mini")
}

/// The PUMA 560 on a 2-axis gantry, a macro/mini rig ([`osc_models::PUMA560_GANTRY`]).
pub fn puma560_gantry() -> Result<Model> {
    load("puma560_gantry")
}

/// The branching test tree of the URDF loader ([`osc_models::BRANCHING_TEST`]).
pub fn branching_test() -> Result<Model> {
    load("branching_test")
}

/// The bundled multi-arm rig called `name` (one of [`osc_models::RIGS`]): the rig, with its
/// arms loaded from the bundled models, and its nominal state (approximately closed; close it
/// with `RigSimulator::assemble`).
///
/// `Err(InvalidParameter)` for an unknown name.
///
/// ```
/// let file = osc_sim::models::rig("two_puma560_box").unwrap();
/// assert_eq!(file.rig.arm_count(), 2);
/// assert!(osc_sim::models::rig("no such rig").is_err());
/// ```
pub fn rig(name: &str) -> Result<RigFile> {
    let json = osc_models::rig(name).ok_or_else(|| SimError::InvalidParameter {
        name: "name",
        reason: format!(
            "no bundled rig {name:?}; available: {}",
            osc_models::RIGS.map(|r| r.name).join(", ")
        ),
    })?;
    Ok(parse_rig_file(json, osc_models::urdf)?)
}

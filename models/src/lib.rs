//! # osc-models
//!
//! The robot models bundled with osc, embedded as URDF text at compile time: a program that
//! uses them reads no file at run time and needs no copy of this repository. The files are the
//! ones of this crate's directory (written by `generate.py`, documented in `README.md`: sources
//! of every number, conventions, joint and frame names).
//!
//! This crate depends on nothing: parse a model with `osc_core::Model::from_urdf_str`, or use
//! the loaders of `osc_sim::models` that do it.
//!
//! ```
//! let panda = osc_models::urdf("panda").unwrap();
//! assert!(panda.contains("panda_joint7"));
//! assert_eq!(osc_models::urdf("panda"), Some(osc_models::PANDA));
//! assert!(osc_models::urdf("no such robot").is_none());
//! assert!(osc_models::NAMES.contains(&"puma560_corke"));
//! ```

/// PUMA 560 with the Armstrong–Khatib–Burdick (1986) parameters, modified (Craig) DH frames,
/// link-side rotor inertias (`puma560_akb.urdf`). Joints `j1`..`j6`; frames `base_link`,
/// `link1`..`link6`, `flange`.
pub const PUMA560_AKB: &str = include_str!("../puma560_akb.urdf");

/// PUMA 560 of Corke's Robotics Toolbox, standard DH, rotor inertias G² Jm, friction
/// (`puma560_corke.urdf`). Joints `j1`..`j6`; frames `base_link`, `link1`..`link6`, `flange`.
pub const PUMA560_CORKE: &str = include_str!("../puma560_corke.urdf");

/// Franka Emika Panda, 7 dof, with the hand and fingers as fixed bodies (`panda.urdf`).
/// Joints `panda_joint1`..`7`; frames `panda_link0`..`7`, `flange`, `panda_hand`,
/// `panda_leftfinger`, `panda_rightfinger`, `hand_tcp`.
pub const PANDA: &str = include_str!("../panda.urdf");

/// Franka Emika Panda, 7 dof, arm only (`panda_nohand.urdf`). Frames `panda_link0`..`7`,
/// `flange`, `hand_tcp`.
pub const PANDA_NOHAND: &str = include_str!("../panda_nohand.urdf");

/// Universal Robots UR5 (CB series), standard DH (`ur5.urdf`). Frames `base_link` ...
/// `wrist_3_link`, `flange`, `tool0`.
pub const UR5: &str = include_str!("../ur5.urdf");

/// The planar 3R arm of the notes (§2.2.4, §5.1.4; l = 1, 1, 1, uniform 1 kg rods) moving in
/// the plane normal to gravity (`planar_3r.urdf`). Frames `base_link`, `link1`..`link3`, `ee`.
pub const PLANAR_3R: &str = include_str!("../planar_3r.urdf");

/// The RP manipulator of the notes (§3.2, Example 1): `j1` revolute about z, `j2` prismatic
/// along x (`rp_manipulator.urdf`). The notes' gravity is along −y.
pub const RP_MANIPULATOR: &str = include_str!("../rp_manipulator.urdf");

/// The macro/mini manipulator of the notes (§7.2, Fig. 7.3): `j1` revolute, `j2` and `j3`
/// prismatic; frame `ee` (`macro_mini.urdf`).
pub const MACRO_MINI: &str = include_str!("../macro_mini.urdf");

/// A PUMA 560 (the AKB model of [`PUMA560_AKB`]) on a 2-axis gantry, a macro/mini rig for
/// §7.3 of the notes (`puma560_gantry.urdf`): `gantry_x`, `gantry_y` prismatic (the macro,
/// 323.45 and 123.45 kg moved), then `j1`..`j6`; frames `base_link`, `carriage_x`,
/// `carriage_y`, `puma_base_link`, `link1`..`link6`, `flange`.
pub const PUMA560_GANTRY: &str = include_str!("../puma560_gantry.urdf");

/// An invented branching tree that exercises the URDF loader: a continuous torso joint, two
/// arms, a non-axis-aligned joint axis, a prismatic joint (`branching_test.urdf`).
pub const BRANCHING_TEST: &str = include_str!("../branching_test.urdf");

/// One bundled model: its name, file, URDF text and a one-line description.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BundledModel {
    /// The name [`urdf`] looks up (also the name of `osc.models.<name>()` in Python).
    pub name: &'static str,
    /// The file in this crate's directory the text was embedded from.
    pub file: &'static str,
    /// The URDF text.
    pub urdf: &'static str,
    /// What the model is, and its frames.
    pub description: &'static str,
}

/// Every bundled model, in the order of [`NAMES`].
pub const MODELS: [BundledModel; 10] = [
    BundledModel {
        name: "puma560",
        file: "puma560_akb.urdf",
        urdf: PUMA560_AKB,
        description: "PUMA 560, Armstrong-Khatib-Burdick 1986 parameters (modified DH, link-side \
                      rotor inertias); joints j1..j6, frames base_link, link1..link6, flange",
    },
    BundledModel {
        name: "puma560_corke",
        file: "puma560_corke.urdf",
        urdf: PUMA560_CORKE,
        description: "PUMA 560 of Corke's Robotics Toolbox (standard DH, G^2 Jm rotor inertias, \
                      friction); reproduces the toolbox's published M, g and Lambda at qn with \
                      frame flange",
    },
    BundledModel {
        name: "panda",
        file: "panda.urdf",
        urdf: PANDA,
        description: "Franka Emika Panda, 7 dof, with hand and fingers (fixed bodies); frames \
                      panda_link0..7, flange, panda_hand, hand_tcp, ...",
    },
    BundledModel {
        name: "panda_nohand",
        file: "panda_nohand.urdf",
        urdf: PANDA_NOHAND,
        description: "Franka Emika Panda, 7 dof, arm only; frames panda_link0..7, flange, hand_tcp",
    },
    BundledModel {
        name: "planar_3r",
        file: "planar_3r.urdf",
        urdf: PLANAR_3R,
        description: "planar 3R arm of the notes (l = 1, 1, 1; uniform 1 kg rods; planes normal \
                      to gravity); frames base_link, link1..link3, ee",
    },
    BundledModel {
        name: "ur5",
        file: "ur5.urdf",
        urdf: UR5,
        description: "Universal Robots UR5 (CB); frames base_link ... wrist_3_link, flange, tool0",
    },
    BundledModel {
        name: "rp_manipulator",
        file: "rp_manipulator.urdf",
        urdf: RP_MANIPULATOR,
        description: "RP manipulator of the notes (§3.2 Example 1): revolute j1 about z, \
                      prismatic j2 along x; the notes' gravity is along -y (pass gravity=(0, \
                      -9.81, 0))",
    },
    BundledModel {
        name: "macro_mini",
        file: "macro_mini.urdf",
        urdf: MACRO_MINI,
        description: "macro/mini manipulator of the notes (§7.2): j1 revolute, j2 and j3 prismatic",
    },
    BundledModel {
        name: "puma560_gantry",
        file: "puma560_gantry.urdf",
        urdf: PUMA560_GANTRY,
        description: "PUMA 560 (AKB) on a 2-axis gantry, a macro/mini rig (§7.3): gantry_x, \
                      gantry_y prismatic (the heavy macro), j1..j6 (the mini); frames \
                      carriage_x, carriage_y, puma_base_link, link1..link6, flange",
    },
    BundledModel {
        name: "branching_test",
        file: "branching_test.urdf",
        urdf: BRANCHING_TEST,
        description: "invented branching tree for the URDF loader (continuous torso joint, two \
                      arms, a skew joint axis, a prismatic joint); 5 dof",
    },
];

/// The names of the bundled models.
pub const NAMES: [&str; MODELS.len()] = {
    let mut names = [""; MODELS.len()];
    let mut i = 0;
    while i < MODELS.len() {
        names[i] = MODELS[i].name;
        i += 1;
    }
    names
};

/// The bundled model called `name` (one of [`NAMES`]), or `None`.
pub fn find(name: &str) -> Option<&'static BundledModel> {
    MODELS.iter().find(|m| m.name == name)
}

/// The bundled model embedded from `file` (e.g. `"puma560_akb.urdf"`), or `None`.
pub fn find_file(file: &str) -> Option<&'static BundledModel> {
    MODELS.iter().find(|m| m.file == file)
}

/// The URDF text of the bundled model called `name` (one of [`NAMES`]), or `None`.
pub fn urdf(name: &str) -> Option<&'static str> {
    find(name).map(|m| m.urdf)
}

/// Two PUMA 560s (AKB) holding a 2 kg box by its end faces (`rigs/two_puma560_box.json`).
pub const RIG_TWO_PUMA560_BOX: &str = include_str!("../rigs/two_puma560_box.json");

/// Three PUMA 560s (AKB) at 120° holding a 3 kg disc plate (`rigs/three_puma560_plate.json`).
pub const RIG_THREE_PUMA560_PLATE: &str = include_str!("../rigs/three_puma560_plate.json");

/// Two Franka Pandas holding a 1 kg box with their `hand_tcp` frames
/// (`rigs/two_panda_box.json`).
pub const RIG_TWO_PANDA_BOX: &str = include_str!("../rigs/two_panda_box.json");

/// One bundled multi-arm rig description (JSON; format in `README.md`, "Multi-arm rigs";
/// parsed by `osc_core::multi_arm::parse_rig_file`, or `osc_sim::models::rig`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BundledRig {
    /// The rig's name (its `name` field).
    pub name: &'static str,
    /// The file in this crate's `rigs/` directory.
    pub file: &'static str,
    /// The JSON text.
    pub json: &'static str,
}

/// Every bundled rig.
pub const RIGS: [BundledRig; 3] = [
    BundledRig {
        name: "two_puma560_box",
        file: "rigs/two_puma560_box.json",
        json: RIG_TWO_PUMA560_BOX,
    },
    BundledRig {
        name: "three_puma560_plate",
        file: "rigs/three_puma560_plate.json",
        json: RIG_THREE_PUMA560_PLATE,
    },
    BundledRig {
        name: "two_panda_box",
        file: "rigs/two_panda_box.json",
        json: RIG_TWO_PANDA_BOX,
    },
];

/// The JSON text of the bundled rig called `name`, or `None`.
pub fn rig(name: &str) -> Option<&'static str> {
    RIGS.iter().find(|r| r.name == name).map(|r| r.json)
}

/// The published parameter files the URDFs were generated from (`reference/`), with their
/// sources and known transcription errors in the companion `.md` files.
pub mod reference {
    /// PUMA 560: Armstrong–Khatib–Burdick 1986 (modified DH) and Corke's toolbox (standard
    /// DH) parameter tables, and the toolbox's published M, g and Λ at qn (`puma560.json`).
    pub const PUMA560_JSON: &str = include_str!("../reference/puma560.json");
    /// Franka Panda and KUKA iiwa: kinematics, limits and identified inertials
    /// (`redundant_7dof.json`).
    pub const REDUNDANT_7DOF_JSON: &str = include_str!("../reference/redundant_7dof.json");
}

//! Chapter 8: multi-arm systems. Several arms rigidly grasp one rigid object; the object's
//! operational point is controlled as one augmented object (§8.1), with the grasp wrenches
//! distributed among the arms and the internal forces of the virtual linkage controlled
//! explicitly.
//!
//! * [`rig`]: the description of a rig — the arms with their base placements and grasp
//!   frames, the held object and where each arm holds it ([`MultiArmRig`]) — and its workspace
//!   ([`RigData`]).
//! * [`rig_file`]: rig description files (JSON; the bundled ones are `osc_models::RIGS`).
//!
//! # Conventions shared by every multi-arm algorithm
//!
//! * **World frame.** Everything is expressed in the rig's world frame. Arm i's model lives in
//!   its own base frame, placed by `world_T_base_i` ([`RigArm::base`]); the rig gives each arm's
//!   model the world gravity rotated into that base frame.
//! * **Object frame.** The object's pose is the pose of its frame O in the world; O's origin is
//!   the operational point x of §8.1 (not necessarily the centre of mass). The object's
//!   inertia ([`RigObject::inertia`]) is expressed in O.
//! * **Grasps.** Arm i holds the object rigidly at its grasp frame ([`RigArm::grasp_frame`], a
//!   frame of its model); [`RigArm::object_to_grasp`] is that frame's pose in O. Loop closure:
//!   `world_T_base_i · base_T_grasp_i(q_i) = world_T_O · O_T_grasp_i` for every arm.
//! * **Stacked vectors.** q, q̇ and Γ of the rig are the arms' vectors concatenated in the
//!   rig's order ([`MultiArmRig::joint_range`]).
//! * **Wrenches.** 6-vectors [f; n] (force first, as the rows [v; ω] of the Jacobians) in world
//!   axes. The *grasp wrench* h_i is the wrench that arm i exerts **on the object**, with its
//!   moment about the grasp point p_i (the origin of the grasp frame); arm i feels −h_i. A
//!   wrench at the operational point has its moment about x.

pub mod rig;
pub mod rig_file;

pub use rig::{MultiArmRig, RigArm, RigData, RigObject};
pub use rig_file::{RigFile, parse_rig_file};

//! Chapter 8: multi-arm systems. Several arms rigidly grasp one rigid object; the object's
//! operational point is controlled as one augmented object (§8.1), with the grasp wrenches
//! distributed among the arms and the internal forces of the virtual linkage controlled
//! explicitly.
//!
//! * [`rig`]: the description of a rig — the arms with their base placements and grasp
//!   frames, the held object and where each arm holds it ([`MultiArmRig`]) — and its workspace
//!   ([`RigData`]).
//! * [`load`]: the load model, Λ_L(C) (eq. 8.2), its transport to x (eq. 8.3–8.4, with the
//!   sign of eq. 8.3 corrected), μ_L, p_L, Lemma 3 (eq. 8.7).
//! * [`augmented`]: the augmented object Λ⊕, μ⊕, p⊕ (Theorem 3, eq. 8.8–8.11) from each
//!   arm's task dynamics at x, and the decoupling force of eq. 8.13 (and its motion/force form).
//! * [`distribution`]: minimum total actuator effort and minimum-norm grasp wrenches.
//! * [`virtual_linkage`]: the grasp matrix G (resultant, tensions, internal moments) and G⁻¹.
//! * [`redundant`]: degrees of redundancy (eq. 8.15), the reflected load and A₊ᵢ
//!   (eq. 8.17–8.19), Theorem 4's inverse (eq. 8.20) and why it is the arm's own J̄.
//! * [`controller`]: [`MultiArmTracking`], object trajectory tracking with commanded internal
//!   forces (eq. 8.13, 8.21).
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

pub mod augmented;
pub mod controller;
mod dense;
pub mod distribution;
mod estimate;
pub mod load;
pub mod redundant;
pub mod rig;
pub mod rig_file;
pub mod virtual_linkage;

pub use augmented::AugmentedObject;
pub use controller::{MultiArmReference, MultiArmTracking, WrenchDistribution};
pub use distribution::{MinimumEffort, minimum_norm_grasp_wrenches};
pub use redundant::{RedundancyDegrees, degrees_of_redundancy, reflected_load};
pub use rig::{MultiArmRig, RigArm, RigData, RigObject};
pub use rig_file::{RigFile, parse_rig_file};
pub use virtual_linkage::VirtualLinkage;

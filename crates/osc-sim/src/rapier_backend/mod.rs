//! The rapier backend: any `osc_core::Model` simulated by rapier3d-f64's reduced-coordinate
//! multibody, the plant for contact-rich scenes and, later, closed kinematic loops
//! (`../shared/notes/crates.md` §2).
//!
//! * [`builder`]: Model → multibody; the joint-frame mapping that makes rapier's link frames
//!   osc's body frames and rapier's joint coordinates osc's q (same sign, no offset).
//! * [`joint_torques`]: joint torques as equal and opposite wrenches on parent and child.
//! * [`plant`]: [`RapierPlant`] — `new(model, dt, substeps)`, `set_state`, `state`, `step`.
//! * [`plant_trait`]: [`RapierPlant`] as a [`crate::Plant`] of the servo loop.
//! * [`colliders`]: a ground plane and a tool ball (density 0) for contact.
//! * [`contact_forces`]: rapier's contact impulses on the tool balls read back after every
//!   step as a [`crate::contact::ContactState`] (F_contact of eq. 4.49, base frame), and the
//!   wrist force/torque sensor fed with it.
//! * `multibody_state`: q, q̇ of one multibody written and read in osc's order.
//! * [`rig`]: [`RapierRig`] — a closed-chain multi-arm rig (ch. 8): each arm a multibody at its
//!   base, the object a free rigid body, every grasp a fixed impulse joint; grasp wrenches read
//!   back from the joint impulses.
//! * [`conversions`]: nalgebra ↔ glam.
//!
//! Errors are the crate's [`crate::SimError`] (backend failures: `SimError::Backend`).

pub mod builder;
pub mod colliders;
pub mod contact_forces;
pub mod conversions;
pub mod joint_torques;
mod multibody_state;
pub mod plant;
pub mod plant_trait;
pub mod rig;

pub use builder::{BuildOptions, MultibodyLayout};
pub use contact_forces::ToolCollider;
pub use plant::{RapierOptions, RapierPlant, TorqueRefresh};
pub use rig::{
    DEFAULT_PGS_ITERATIONS, LoopClosureError, ObjectTrajectory, RapierRig, TrajectoryDifference,
};

//! # osc-core
//!
//! The core of `osc`, an implementation of Khatib's operational space framework following the
//! CS327A lecture notes. Modules follow the chapters of the notes:
//!
//! * [`spatial`]: chapter 1, spatial descriptions and representations.
//! * [`model`]: §1.2, the immutable robot [`Model`] (URDF and modified-DH builders) and the
//!   preallocated [`Data`] workspace.
//! * [`kinematics`]: chapter 2, forward kinematics, the basic Jacobian J0, J̇q̇, generalized
//!   inverses.
//! * [`dynamics`]: chapter 3, joint-space dynamics A(q), b(q, q̇), g(q), Christoffel symbols,
//!   RNEA / CRBA / ABA and the sparse LᵀDL factorisation.
//! * [`controller`]: the one [`Controller`] interface that every controller implements
//!   (measured state and sensed wrenches in, a reference, joint torques out).
//! * [`control`]: §3.1.3 and §3.3, joint-space PID and computed-torque control.
//! * [`operational`]: chapter 4 and §5.1, operational-space dynamics Λ, μ, p, the dynamically
//!   consistent inverse J̄ and null-space projection, and operational-space control.
//! * [`redundancy`]: §5.1, null-space potentials and torques, the combined dissipation of
//!   §5.1.3, and prioritized task hierarchies with dynamically consistent projection.
//!
//! Every per-cycle function takes `&Model` and `&mut Data` and performs no heap allocation.

pub mod control;
pub mod controller;
pub mod dynamics;
mod error;
pub mod kinematics;
pub mod model;
pub mod operational;
pub mod redundancy;
pub mod spatial;

pub use controller::{ControlInput, Controller};
pub use error::{OscError, Result};
pub use model::{Data, FrameId, Model};

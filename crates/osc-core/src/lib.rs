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
//! * [`singularity`]: §5.2, singular configurations, their detection and handling.
//! * [`inertial`]: chapter 6, effective mass and inertia at an operational point, their
//!   extremes, the ellipsoid and the belted ellipsoid.
//! * [`macro_mini`]: §7.1–7.2, macro/mini structures: the composed Jacobian J0 = [V J_M, J_m]
//!   and the decomposition Λ0⁻¹ = Λ_m⁻¹ + Λ̄_C of the reduced inertial properties.
//! * [`multi_arm`]: chapter 8, multi-arm systems: the rig (arms, bases, grasps, held object),
//!   the augmented object and the distribution of its wrench among the arms.
//!
//! Every per-cycle function takes `&Model` and `&mut Data` and performs no heap allocation.
//!
//! # Conventions
//!
//! **Where results go.** One rule decides how a function hands back what it computes:
//!
//! * A joint-space quantity sized by the model has a field of [`Data`] named after the
//!   function, and the function returns a reference to it (valid until the next call that
//!   writes that field): [`dynamics::inverse_dynamics`] → `data.tau`,
//!   [`dynamics::coriolis_centrifugal`] → `data.coriolis_centrifugal`,
//!   [`dynamics::nonlinear_effects`] → `data.nonlinear_effects`, [`dynamics::gravity_torques`]
//!   → `data.gravity_torque`, [`dynamics::kinetic_energy_gradient()`] →
//!   `data.kinetic_energy_gradient`, [`dynamics::forward_dynamics`] → `data.qdd`,
//!   [`dynamics::mass_matrix`] → `data.joint_space.mass_matrix`, the Jacobian functions →
//!   `data.jacobian`. No function writes a field that another function reports (see [`Data`]
//!   for the writers of every field, and which fields form the joint-space model that
//!   operational-space control reads).
//! * A small fixed-size result is returned by value: poses ([`kinematics::frame_pose`]), J̇q̇
//!   ([`kinematics::frame_jacobian_dot_qdot`]), Λ0⁻¹ by recursion, energies.
//! * Anything else — results whose size depends on more than the model (a task dimension, a
//!   representation, velocity products), or that must not replace the model's own (the sum
//!   form of A) — goes into an output the caller allocates once, the last argument `out`
//!   (`&mut [f64]` for vectors, `&mut DMatrix<f64>` for matrices), checked for its shape.
//! * Solves work in place (`x` ← A⁻¹ x).
//! * Objects that own their buffers ([`operational::TaskDynamics`], the task hierarchy, the
//!   controllers) expose their results through getters returning references.
//!
//! **Names with one meaning.**
//!
//! * *gravity*: g(q), the joint torques of gravity (eq. 3.22): [`dynamics::gravity_torques`],
//!   `gravity_torque`, `gravity_compensation`. The operational-space p = J̄ᵀ g is a *force*:
//!   [`operational::TaskDynamics::gravity_force`]. The gravity field itself is an
//!   *acceleration*: [`Model::gravity_acceleration`] (g0).
//! * *coriolis_centrifugal*: b(q, q̇) of eq. 3.14 (joint torques); *nonlinear_effects*:
//!   b + g; the operational-space μ is [`operational::TaskDynamics::coriolis_centrifugal_force`].
//! * *…_coefficients*: a matrix that depends on q only and multiplies a vector of velocity
//!   products — [`dynamics::coriolis_coefficients`] (B of eq. 3.17, n × n(n−1)/2),
//!   [`dynamics::centrifugal_coefficients`] (C of eq. 3.18, n × n),
//!   [`dynamics::coriolis_centrifugal_coefficients`] (B of eq. 4.13, n × n(n+1)/2), and in
//!   operational space [`operational::christoffel_force::coriolis_centrifugal_force_coefficients`]
//!   (M_μ of eq. 4.17, m × n(n+1)/2, μ = M_μ[q̇q̇]); the
//!   *coriolis_matrix* [`dynamics::coriolis_matrix`] is C(q, q̇), with b = C(q, q̇) q̇ and
//!   Ȧ − 2C skew-symmetric.
//! * *mass_matrix*: A(q), the joint-space kinetic energy matrix; *inertia* (of a task): Λ, and
//!   *inertia_inverse*: Λ⁻¹.
//! * *jacobian*: in [`Data`], the basic Jacobian J0 (6 × n, rows [v; ω] in the base frame); of a
//!   task, J = S J0.
//! * *force* is operational (F, μ, p), *torque* is joint space (Γ, g, Γ0).
//! * State arguments are `q`, `qd` (q̇), `qdd` (q̈) and `tau` (Γ) everywhere.

// No panic paths in library code (issue 14): input reaches no `unwrap`, `expect` or `panic!`;
// `scripts/check_lints.sh` (run by `.ci/run`) denies them with clippy. Test code may use them.
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

pub mod control;
pub mod controller;
pub mod dynamics;
mod eigen;
mod error;
pub mod inertial;
pub mod kinematics;
pub mod macro_mini;
pub mod model;
pub mod multi_arm;
pub mod operational;
pub mod redundancy;
pub mod singularity;
pub mod spatial;

pub use controller::{ControlInput, Controller};
pub use error::{OscError, Result};
pub use model::{Data, FrameId, Model};

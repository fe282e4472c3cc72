//! Chapter 2 of the notes: manipulator kinematics.
//!
//! * [`forward_kinematics`] / [`frame_pose`]: T_0i(q) of every body and frame (eq. 1.12).
//! * [`frame_jacobian`] / [`point_jacobian`]: the basic Jacobian J0 of eq. 2.9 / 2.14.
//! * [`frame_jacobian_dot_qdot`]: h = J̇(q, q̇) q̇ of eq. 4.8, and H(q) of eq. 4.16
//!   ([`frame_jacobian_hessian`]).
//! * [`com_jacobians`]: J_vi, J_ωi of eq. 3.10–3.11.
//! * [`geometric_model`]: x = G(q) in a chosen representation (eq. 1.14–1.15) and J = E J0
//!   (eq. 2.16).
//! * [`generalized_inverse`]: the matrix algebra of δx = J δq: rank, consistency (Theorem 1),
//!   pseudo-inverses, null-space projector, general solution (eq. 2.31–2.46).
//! * [`mobility()`]: the end-effector mobility rank J0(q) (§2.1.1).
//! * [`resolved_rate`]: the resolved motion-rate step on J0 (eq. 3.2–3.3), and
//!   [`inverse_kinematics`](mod@inverse_kinematics), which iterates it to solve G(q) = x_d
//!   (§3.1.1).

mod com_jacobian;
pub(crate) mod forward;
pub mod generalized_inverse;
pub mod geometric_model;
pub mod inverse_kinematics;
pub(crate) mod jacobian;
pub(crate) mod jacobian_derivative;
pub(crate) mod jacobian_dot;
mod jacobian_hessian;
mod mobility;
pub mod resolved_rate;
mod velocity;

pub use com_jacobian::com_jacobians;
pub use forward::{forward_kinematics, frame_pose};
pub use jacobian::{
    express_jacobian, frame_jacobian, frame_jacobian_from_kinematics, point_jacobian,
};
pub use jacobian_derivative::point_jacobian_derivatives;
pub use jacobian_dot::frame_jacobian_dot_qdot;
pub use jacobian_hessian::frame_jacobian_hessian;
pub use mobility::mobility;
pub(crate) use velocity::{forward_velocities, joint_force_component};

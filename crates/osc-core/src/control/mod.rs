//! Joint-space control (§3.1.3 and §3.3 of the notes).
//!
//! * [`pid`]: independent-joint PID control (§3.1.3), with integrator clamping (anti-windup)
//!   and optional output saturation.
//! * [`computed_torque`]: dynamic decoupling, the computed-torque method
//!   Γ = Â(q) Γ* + b̂(q, q̇) + ĝ(q) (eq. 3.23), with the PD(+I) servo
//!   Γ* = q̈_d + K_v (q̇_d − q̇) + K_p (q_d − q) (+ K_i ∫(q_d − q) dt) on the decoupled system.
//! * [`joint_reference`]: their reference, a joint trajectory sample (q_d, q̇_d, q̈_d).
//!
//! Both controllers implement [`crate::Controller`], are sized once at construction and
//! allocate nothing per tick.

pub mod computed_torque;
pub mod joint_reference;
pub mod pid;

pub use computed_torque::ComputedTorque;
pub use joint_reference::JointReference;
pub use pid::JointPid;

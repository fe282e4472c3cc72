//! §5.1 of the notes: redundant manipulators.
//!
//! * [`null_space_potential`]: potentials V0(q) for internal motions (a posture, joint-limit
//!   avoidance, sums of them) and the A-weighted null-space torque Γ0 = −A(∇V0 + k_vq q̇) of
//!   §5.1.3–5.1.4, to be projected with the dynamically consistent Nᵀ = I − Jᵀ J̄ᵀ (eq. 5.11).
//! * [`dissipation`]: the combined dissipation Γ_dis = −k_v JᵀΛJ q̇ + Nᵀ(−k_vq A q̇) = −D q̇ of
//!   §5.1.3 and the exact stability condition D ≻ 0 ⇔ k_v, k_vq > 0.
//! * [`hierarchy`]: prioritized task hierarchies with dynamically consistent recursive
//!   projection (higher levels exactly undisturbed by lower ones), and the posture level.
//! * [`posture`]: the joint posture task q̈0 = −(∇V0 + k_vq q̇) that the controllers apply in
//!   the null space.

pub mod dissipation;
pub mod hierarchy;
pub mod null_space_potential;
pub mod posture;

pub use dissipation::{check_dissipation, dissipation_matrix, dissipative_torque};
pub use hierarchy::{HierarchyCommand, TaskHierarchy, posture_torque};
pub use null_space_potential::{
    JointLimitPotential, NullSpacePotential, PosturePotential, PotentialSum, null_space_torque,
};
pub use posture::PostureTask;

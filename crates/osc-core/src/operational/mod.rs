//! Chapter 4 and §5.1 of the notes: operational-space dynamics and control.
//!
//! * [`TaskSelection`] / [`Task`]: which directions of an operational frame a task controls
//!   (the full pose, position or orientation only, or any set of directions, e.g. the range of
//!   a generalized selection matrix Ω).
//! * [`TaskDynamics`]: the operational-space dynamic model of one task, Λ⁻¹ = J A⁻¹ Jᵀ
//!   (eq. 5.1), Λ, the dynamically consistent inverse J̄ = A⁻¹ Jᵀ Λ (eq. 5.6), μ (eq. 5.8),
//!   p (eq. 5.9) and the null-space projection Nᵀ = I − Jᵀ J̄ᵀ (eq. 5.11), computed from the
//!   sparse LᵀDL factor of A without forming A⁻¹, with a documented regularised inverse near
//!   singularities ([`InversionPolicy`], [`TaskConditioning`]).
//! * [`representation_inertia`]: Λ(x) = E⁻ᵀ Λ0 E⁻¹ for a chosen representation (eq. 4.45).
//! * [`recursive_inverse_inertia`](mod@recursive_inverse_inertia): Λ0⁻¹ = J0 A⁻¹ J0ᵀ in O(n)
//!   by a force propagator along the articulated-body recursion, without A (the route to Λ0
//!   alone, and an independent check of [`TaskDynamics`]).
//! * [`christoffel_force`]: μ in the Christoffel form of eq. 4.17, the reference for μ.
//! * [`controllers`]: passive control (eq. 4.19–4.20), dynamic decoupling (eq. 4.21), goal
//!   position with velocity saturation (eq. 4.29–4.33), trajectory tracking (eq. 4.34, 4.60–4.68),
//!   unified motion and force control (eq. 4.48–4.53) and the two-rate scheme of §4.4.5.
//! * [`orientation_error`], [`selection`], [`reference`](mod@reference): δΦ (eq. 4.60–4.61), Ω and Ω̄
//!   (eq. 4.35–4.40), the velocity-saturated goal law (eq. 4.29–4.33) and desired ω, ω̇ from
//!   orientation trajectories (eq. 4.62–4.68).

pub mod christoffel_force;
pub mod controllers;
pub mod orientation_error;
pub mod recursive_inverse_inertia;
pub mod reference;
pub mod representation_inertia;
pub mod selection;
mod task;
mod task_dynamics;

pub use recursive_inverse_inertia::recursive_inverse_inertia;
pub use task::{Task, TaskSelection};
pub(crate) use task_dynamics::cholesky_inverse;
pub use task_dynamics::{InversionPolicy, TaskConditioning, TaskDynamics};

//! Closed-chain multi-arm rigs (ch. 8): N arms of any models, placed by their base transforms,
//! rigidly grasping one free rigid object, integrated on osc-core's joint-space dynamics.
//!
//! * [`state`]: the state (q, q̇, world_T_O, ν) and the object's velocity convention.
//! * [`dynamics`]: the constrained equations, Baumgarte stabilisation, rank loss.
//! * [`projection`]: projection onto the constraint manifold, used by the step and by the
//!   assembly of a consistent initial state.
//! * [`integrator`]: RK4 (Munthe-Kaas on the object's orientation) and semi-implicit Euler.
//! * [`simulator`]: the simulator itself, [`RigSimulator`].
//!
//! ```
//! use nalgebra::Vector6;
//! use osc_sim::rig::{RigSimulator, RigSimulatorConfig};
//!
//! let file = osc_sim::models::rig("two_puma560_box").unwrap();
//! let n = file.rig.dof();
//! let mut sim = RigSimulator::new(file.rig.clone(), RigSimulatorConfig::default()).unwrap();
//! // Close the loops from the stored nominal state.
//! let a = sim
//!     .assemble(0.0, file.nominal_q.as_slice(), &vec![0.0; n], Some(&file.nominal_object_pose), &Vector6::zeros())
//!     .unwrap();
//! assert!(a.position_error < 1e-12);
//! // A wrench on the object and the object's acceleration [a_O; α] at this state.
//! sim.set_external_wrench(&Vector6::new(0.0, 0.0, 5.0, 0.0, 0.0, 0.0)).unwrap();
//! let nu_dot = sim.object_acceleration();
//! sim.step_n(100).unwrap(); // no torques: the arms sag under gravity
//! let h = sim.grasp_wrenches(); // [f; n] of each arm on the object, world axes
//! assert!(sim.constraint_error() < 1e-9 && h.len() == 2 && nu_dot.iter().all(|v| v.is_finite()));
//! ```
//!
//! # The constrained equations
//!
//! Coordinates: the stacked joints q = (q_1, …, q_N) and the object pose (p_O, R_O);
//! velocities ẋ = (q̇, ν), ν = [v_O; ω] in world axes ([`state::RigState`]). Conventions of
//! `osc_core::multi_arm` (world axes, wrenches [f; n], h_i the wrench of arm i on the object
//! with its moment about the grasp point p_i).
//!
//! ```text
//! arm i:   A_i q̈_i + b_i + g_i = Γ_i − J_iᵀ h_i                         (eq. 3.13)
//! object:  M_o ν̇ + b_o = w_g + F_ext + Σ T_iᵀ h_i                        (Newton–Euler at O)
//!          M_o = [[m 1, −m[c]×], [m[c]×, I_O]],  b_o = [m ω×(ω×c); ω × I_O ω],
//!          w_g = [m g0; c × m g0],  c = R_O c_O,  I_O = R_O I_O^O R_Oᵀ (about O)
//! closure: Φ_i = [p_Gi − p_Di; log(R_Gi R_Diᵀ)] = 0,  D_i = world_T_O · O_T_grasp_i,
//!          G_i = world_T_base_i · base_T_grasp_i(q_i)
//!          Φ̇_i = J_i q̇_i − T_i ν,  T_i = [[1, −[r_i]×], [0, 1]],  r_i = p_Di − p_O
//! ```
//!
//! J_i is the grasp frame's basic Jacobian rotated into world axes (so J_iᵀ h_i is the joint
//! torque of the world wrench h_i). With Φ_q = [blockdiag(J_i) | −T] and multipliers λ = −h,
//! the Lagrange equations M ẍ + b = Γ + Φ_qᵀ λ and Φ̈ = −2ζω Φ̇ − ω² Φ (Baumgarte) give
//!
//! ```text
//! K λ = γ − Φ_q M⁻¹ (Γ − b),   K = Φ_q M⁻¹ Φ_qᵀ = blockdiag(J_i A_i⁻¹ J_iᵀ) + T M_o⁻¹ Tᵀ
//! γ_i = −(J̇_i q̇_i − [ω × (ω × r_i); 0]) − 2ζω Φ̇_i − ω² Φ_i
//! ```
//!
//! K is 6N × 6N. A_i⁻¹ J_iᵀ and A_i⁻¹ (Γ_i − b_i − g_i) come from each arm's sparse LᵀDL
//! factor (`data.joint_space.ltdl`); M_o⁻¹ is a 6 × 6 Cholesky; nothing of size
//! (n + 6 + 6N)² is formed. K is positive definite exactly when Φ_q has full row rank. One arm
//! at a singularity keeps it so (T_i is invertible, so a wrench in the null space of J_iᵀ still
//! moves the object); two arms singular in compatible directions, or grasps whose constraints
//! are redundant (coplanar planar arms), make it singular: a typed error or, with
//! [`dynamics::RankLossPolicy::Regularize`], a damped solve.
//!
//! Each step the state is projected back onto Φ = 0, Φ̇ = 0 ([`projection`]) when the
//! violation exceeds the tolerances, and the dynamics is evaluated at the new state, so the
//! grasp wrenches h_i (what a force/torque sensor at each wrist measures, with the opposite
//! sign) and the accelerations are reported at every step.

pub mod dynamics;
pub mod integrator;
pub mod projection;
pub mod simulator;
pub mod state;

pub use dynamics::{BaumgarteGains, RankLossPolicy};
pub use integrator::StageControl;
pub use projection::ProjectionConfig;
pub use simulator::{Assembly, RigSimulator, RigSimulatorConfig};
pub use state::RigState;

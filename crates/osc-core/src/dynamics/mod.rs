//! Chapter 3 of the notes: joint-space dynamics, A(q) q̈ + b(q, q̇) + g(q) = Γ (eq. 3.13).
//!
//! One algorithm per file:
//! * [`rnea`]: inverse dynamics, b(q, q̇), b + g (recursive Newton–Euler).
//! * [`crba`]: the kinetic energy matrix A(q) (composite rigid body algorithm).
//! * [`aba`]: forward dynamics q̈ (articulated body algorithm).
//! * [`gravity`]: g(q) of eq. 3.22 (composite centres of mass, one backward pass).
//! * [`ltdl`]: Featherstone's branch-induced sparse LᵀDL factorisation of A, its solves and
//!   products with A.
//! * [`energy`]: kinetic and potential energy (eq. 3.5, 3.21).
//! * [`kinetic_energy_gradient`](mod@kinetic_energy_gradient): ∂T/∂q at fixed q̇, ½ q̇ᵀ (∂A/∂q_i) q̇ in O(n) (for
//!   integrators in the momenta p = A q̇).
//! * [`joint_space_model`]: the [`JointSpaceModel`] (A, its LᵀDL factor, b + g and g) in one
//!   pass, for chapter 4.
//! * [`mass_matrix_sum`]: A(q) by eq. 3.12, Σ m_i J_viᵀ J_vi + J_ωiᵀ I_Ci J_ωi (test oracle).
//! * [`mass_matrix_derivative`]: ∂A/∂q and Ȧ; [`christoffel`], built on it: the Christoffel
//!   symbols b_i,jk (eq. 3.15), the coefficient matrices B and C (eq. 3.16–3.20, 4.12–4.15)
//!   and C(q, q̇).
//!
//! Rotor inertia (the link-side G² J_m of each joint, [`crate::model::Joint::armature`]) enters
//! A_ii in CRBA, the joint torque in RNEA and the articulated inertia D_i in ABA consistently.

pub mod aba;
pub mod christoffel;
pub mod crba;
pub mod energy;
pub mod gravity;
pub mod joint_space_model;
pub mod kinetic_energy_gradient;
pub mod ltdl;
pub mod mass_matrix_derivative;
pub mod mass_matrix_sum;
pub mod rnea;

pub use aba::forward_dynamics;
pub use christoffel::{
    ChristoffelWorkspace, centrifugal_coefficients, christoffel_symbols,
    coriolis_centrifugal_coefficients, coriolis_coefficients, coriolis_matrix,
};
pub use crba::mass_matrix;
pub use energy::{kinetic_energy, potential_energy};
pub use gravity::gravity_torques;
pub use joint_space_model::{JointSpaceModel, update_joint_space_model};
pub use kinetic_energy_gradient::{
    kinetic_energy_gradient, kinetic_energy_gradient_from_kinematics,
};
pub use ltdl::{
    LtdlFactor, ltdl_factor, ltdl_solve, ltdl_solve_columns, ltdl_solve_l_columns,
    ltdl_solve_lt_columns, mass_matrix_product,
};
pub use mass_matrix_derivative::{
    MassMatrixDerivativeWorkspace, mass_matrix_derivatives, mass_matrix_time_derivative,
};
pub use mass_matrix_sum::mass_matrix_from_com_jacobians;
pub use rnea::{coriolis_centrifugal, inverse_dynamics, nonlinear_effects};

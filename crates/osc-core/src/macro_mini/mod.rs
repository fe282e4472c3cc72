//! Chapter 7 of the notes: kinematics and dynamics of macro/mini structures (§7.1–7.2) and
//! their dextrous dynamic coordination (§7.3, [`DextrousCoordination`]).
//!
//! A serial combination of two manipulators: the *macro* (joints 0 .. n_M, attached to the
//! ground) carries the *mini* (joints n_M .. n). [`MacroMini`] splits any [`crate::Model`] at
//! a joint for one operational frame and task of dimension m, and computes at each state
//!
//! * V (eq. 7.4), J_M(0) (the macro's basic Jacobian at the origin of R_M, the frame of the
//!   macro's last link), J_m(0) (the mini's, in R0) and the composition J0 = [V J_M, J_m]
//!   (eq. 7.3);
//! * A_m = A22, the mini's kinetic energy matrix (Lemma 1, eq. 7.5–7.6);
//! * Λ0⁻¹ = J A⁻¹ Jᵀ, Λ_m(0)⁻¹ = J_m A_m⁻¹ J_mᵀ and Λ̄_C (eq. 7.7–7.8), with
//!   Λ0⁻¹ = Λ_m⁻¹ + Λ̄_C (Lemma 2) and Λ̄_C ⪰ 0 (Theorem 2), and the same for the linear and
//!   angular blocks (eq. 7.14–7.17, Corollary 2.1) by [`MacroMini::block`].
//!
//! [`ThreeDofExample`] builds the 3-dof arm of the notes' example (Fig. 7.3).
//! [`DextrousCoordination`] controls a macro/mini system as one redundant arm with the
//! null-space pull of the mini joints to mid-range (eq. 7.19–7.21).
//!
//! # Lemma 2 from the LᵀDL factor
//!
//! Featherstone's factor A = Lᵀ D L (L unit lower triangular, factored from the leaves) has the
//! property that makes Lemma 1 and Lemma 2 cheap. Partition L, D like A (macro block 1, mini
//! block 2). Since (LᵀDL)_ij = Σ_k L_ki D_k L_kj and L_ki = 0 for k < i:
//!
//! ```text
//! A22 = L22ᵀ D2 L22                         (the mini's own factor: Lemma 1)
//! A21 = L22ᵀ D2 L21,  A22⁻¹ A21 = L22⁻¹ L21
//! A11 − A12 A22⁻¹ A21 = L11ᵀ D1 L11        (the Schur complement, Ā11⁻¹ of eq. 7.10)
//! ```
//!
//! With the one half solve Y = L⁻ᵀ Jᵀ that every Λ⁻¹ of the crate uses
//! ([`crate::operational::TaskDynamics`]), Λ0⁻¹ = Yᵀ D⁻¹ Y = Σ_k y_k y_kᵀ / D_k over the rows y_k
//! of Y, and the two halves of the sum are the two terms of eq. 7.7:
//!
//! ```text
//! Y2 = L22⁻ᵀ J_mᵀ                 ⇒  Σ_{k ≥ n_M} y_k y_kᵀ / D_k = J_m A22⁻¹ J_mᵀ = Λ_m⁻¹
//! Y1 = L11⁻ᵀ (J_Mᵀ Vᵀ − L21ᵀ Y2)   ⇒  Σ_{k < n_M} y_k y_kᵀ / D_k
//!                                      = (V J_M − J_m A22⁻¹ A21) Ā11 (V J_M − J_m A22⁻¹ A21)ᵀ = Λ̄_C
//! ```
//!
//! (Ā11 = L11⁻¹ D1⁻¹ L11⁻ᵀ.) So Λ̄_C = C Cᵀ with C = Y1ᵀ D1^(-1/2): the non-negative
//! definiteness of Step 2 of Theorem 2 is the sign of the macro's pivots D_k > 0. Neither A⁻¹,
//! A22⁻¹ nor the Schur complement is formed.
//!
//! # Theorem 2, in general
//!
//! The split may be anywhere: moving it one joint toward the base moves that joint's term
//! y_k y_kᵀ / D_k from Λ̄_C's sum into the mini's, so Λ_m⁻¹ grows by a non-negative matrix and
//! the mini's effective mass 1/(uᵀ Λ_m⁻¹ u) along any u never increases, down to the whole
//! arm's (Λ0) — the inertial properties of a redundant manipulator are bounded above by those
//! of the smallest distal set of joints that spans the operational space.
//!
//! Equality (the notes: "for mechanisms that involve only prismatic joints") holds when every
//! body only translates and the mini's axes are mutually orthogonal (a Cartesian mini on any
//! prismatic macro): then the kinetic energy at a given end-effector velocity is smallest with
//! the macro at rest, so Λ̄_C = 0 and Λ0 = Λ_m. With a prismatic mini whose axes are not
//! orthogonal, Λ̄_C ≠ 0 in general (a 0.5 rad skew gives |Λ̄_C| ≈ 2.4e-3 |Λ0⁻¹| in the tests), so
//! the inequality is strict there.
//!
//! # Assumption (7.1)
//!
//! The notes assume n_M ≥ 1 and n_m = m (the mini has the full freedom to move in the
//! operational space). [`MacroMini::new`] enforces n_M ≥ 1 and n_m ≥ m: a 3-dof mini is
//! accepted for a 3-dimensional task (position or orientation alone), not for a full pose. At a
//! singularity of the mini, Λ_m⁻¹ loses rank and Λ_m does not exist
//! ([`MacroMini::mini_inertia`] reports it); its inverse and the decomposition always do.

mod coordination;
mod decomposition;
mod three_dof;

pub use coordination::{DextrousCoordination, NullSpaceGradient};
pub use decomposition::{BlockDecomposition, MacroMini, OperationalBlock};
pub use three_dof::ThreeDofExample;

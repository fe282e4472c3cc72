//! Redundant arms in a multi-arm system (§8.2–8.4): degrees of redundancy (eq. 8.15), the
//! load reflected on each arm (eq. 8.17–8.19) and the dynamically consistent inverse of
//! Theorem 4 (eq. 8.20).
//!
//! # Degrees of redundancy (§8.2)
//!
//! With m_i = rank J_i the freedoms of effector i and m ≤ min_i m_i those of the connected
//! object (eq. 8.15; [`degrees_of_redundancy`] reports the bound min_i m_i), arm i has n_i − m
//! degrees of redundancy. The closed chain of N arms rigidly holding the free object has
//! n_s = Σ n_i + 6 − 6N freedoms when the 6N loop-closure constraints are independent, and
//! n_s − m degrees of redundancy.
//!
//! # Theorem 4 and the identity J̄_i(A₊ᵢ) = A_i⁻¹ J_iᵀ Λ_i
//!
//! Arm i carries the object and the other arms as a load reflected at x,
//! Λ_load,i = Λ⊕ − Λ_i (eq. 8.19), so by Lemma 4 its joint-space kinetic energy matrix is
//! A₊ᵢ = A_i + J_iᵀ Λ_load,i J_i, and Theorem 4's inverse is
//! J̄_i = A₊ᵢ⁻¹ J_iᵀ (J_i A₊ᵢ⁻¹ J_iᵀ)⁻¹ (eq. 8.20). When the load is reflected at the same
//! operational point as J_i (here: x for every arm),
//!
//! ```text
//! A₊ᵢ (A_i⁻¹ J_iᵀ Λ_i) = J_iᵀ Λ_i + J_iᵀ Λ_load J_i A_i⁻¹ J_iᵀ Λ_i
//!                      = J_iᵀ Λ_i + J_iᵀ Λ_load Λ_i⁻¹ Λ_i = J_iᵀ (Λ_i + Λ_load),
//! ⇒ A_i⁻¹ J_iᵀ Λ_i = A₊ᵢ⁻¹ J_iᵀ Λ₊,   Λ₊ = Λ_i + Λ_load = Λ⊕.
//! ```
//!
//! Multiplying by J_i: I = J_i A₊ᵢ⁻¹ J_iᵀ Λ₊, so (J_i A₊ᵢ⁻¹ J_iᵀ)⁻¹ = Λ₊ (Lemma 3 in joint
//! space), and therefore J̄_i(A₊ᵢ) = A₊ᵢ⁻¹ J_iᵀ Λ₊ = A_i⁻¹ J_iᵀ Λ_i: the single arm's
//! dynamically consistent inverse. The null-space torques of eq. 8.21,
//! Γ_i = J_iᵀ F_i + [I − J_iᵀ J̄_iᵀ] Γ_i0, use the projector that each arm's own
//! [`crate::operational::TaskDynamics`] at x provides ([`super::AugmentedObject::arm_dynamics`];
//! the projector does not depend on the point or the axes of J_i). The functions below compute
//! the left side densely, as the reference the tests compare with.

use nalgebra::{DMatrix, Matrix6, Matrix6xX};

use super::augmented::AugmentedObject;
use super::rig::MultiArmRig;
use crate::error::check_output_shape;
use crate::{OscError, Result};

/// Degrees of freedom and redundancy of a rig at its current state (module docs).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RedundancyDegrees {
    /// n_i of each arm.
    pub arm_dof: Vec<usize>,
    /// m_i = rank J_i of each effector.
    pub effector_dof: Vec<usize>,
    /// m = min_i m_i, the bound of eq. 8.15 on the object's freedoms.
    pub object_dof: usize,
    /// n_i − m of each arm.
    pub arm_redundancy: Vec<usize>,
    /// n_s = Σ n_i + 6 − 6N (independent loop closures).
    pub system_dof: usize,
    /// n_s − m.
    pub system_redundancy: usize,
}

/// The degrees of redundancy of `rig` (eq. 8.15), with the ranks of the J_i of `augmented`
/// (updated at the state of interest; singular values below `tolerance` times the largest
/// count as zero). Diagnostic: computes an SVD per arm and allocates.
pub fn degrees_of_redundancy(
    rig: &MultiArmRig,
    augmented: &AugmentedObject,
    tolerance: f64,
) -> Result<RedundancyDegrees> {
    if !(tolerance > 0.0 && tolerance < 1.0) {
        return Err(OscError::InvalidArgument {
            argument: "tolerance",
            reason: format!("must be in (0, 1), got {tolerance}"),
        });
    }
    let arm_dof: Vec<usize> = rig.arms().iter().map(|a| a.model.dof()).collect();
    let effector_dof: Vec<usize> = (0..rig.arm_count())
        .map(|i| {
            let s = augmented
                .arm_jacobian(i)
                .clone()
                .svd(false, false)
                .singular_values;
            let max = s.max();
            s.iter().filter(|v| **v > tolerance * max).count()
        })
        .collect();
    let object_dof = effector_dof.iter().copied().min().unwrap_or(0);
    let total: usize = arm_dof.iter().sum();
    let system_dof = (total + 6).saturating_sub(6 * rig.arm_count());
    Ok(RedundancyDegrees {
        arm_redundancy: arm_dof
            .iter()
            .map(|n| n.saturating_sub(object_dof))
            .collect(),
        system_redundancy: system_dof.saturating_sub(object_dof),
        arm_dof,
        effector_dof,
        object_dof,
        system_dof,
    })
}

/// Λ_load,i = Λ⊕ − Λ_i = Λ_L + Σ_{k≠i} Λ_k: the load that arm `i` carries, reflected at x
/// (world axes, eq. 8.19).
pub fn reflected_load(augmented: &AugmentedObject, i: usize) -> Matrix6<f64> {
    augmented.inertia() - augmented.arm_inertia(i)
}

/// A₊ = A + Jᵀ Λ_load J (Lemma 4, eq. 8.17; eq. 8.19 with the reflected load), into `out`
/// (n × n). `a` is A (n × n), `jacobian` the arm's J at the point where `load` is expressed
/// (same axes).
pub fn loaded_mass_matrix(
    a: &DMatrix<f64>,
    jacobian: &Matrix6xX<f64>,
    load: &Matrix6<f64>,
    out: &mut DMatrix<f64>,
) -> Result<()> {
    let n = jacobian.ncols();
    check_output_shape(out, n, n)?;
    if a.nrows() != n || a.ncols() != n {
        return Err(OscError::DimensionMismatch {
            argument: "a (rows × columns)",
            expected: n * n,
            actual: a.nrows() * a.ncols(),
        });
    }
    for c in 0..n {
        let lj = load * jacobian.fixed_view::<6, 1>(0, c);
        for r in 0..n {
            out[(r, c)] = a[(r, c)] + jacobian.fixed_view::<6, 1>(0, r).dot(&lj);
        }
    }
    Ok(())
}

/// J̄ = A₊⁻¹ Jᵀ (J A₊⁻¹ Jᵀ)⁻¹ (Theorem 4, eq. 8.20), dense, into `out` (n × 6). The reference
/// computation (allocates); module docs for why it equals the arm's own A⁻¹ Jᵀ Λ.
///
/// Errors: [`OscError::SingularMatrix`] if A₊ or J A₊⁻¹ Jᵀ is not positive definite.
pub fn multi_arm_consistent_inverse(
    a_plus: &DMatrix<f64>,
    jacobian: &Matrix6xX<f64>,
    out: &mut DMatrix<f64>,
) -> Result<()> {
    let n = jacobian.ncols();
    check_output_shape(out, n, 6)?;
    let chol = a_plus
        .clone()
        .cholesky()
        .ok_or(OscError::SingularMatrix { what: "A₊ᵢ" })?;
    let jt = DMatrix::from_fn(n, 6, |r, c| jacobian[(c, r)]);
    let a_inv_jt = chol.solve(&jt);
    let lambda_inv = DMatrix::from_fn(6, 6, |r, c| {
        jacobian.row(r).dot(&a_inv_jt.column(c).transpose())
    });
    let lambda = lambda_inv
        .cholesky()
        .ok_or(OscError::SingularMatrix {
            what: "J A₊⁻¹ Jᵀ"
        })?
        .inverse();
    out.copy_from(&(a_inv_jt * lambda));
    Ok(())
}

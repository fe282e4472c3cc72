//! The combined dissipation of a redundant manipulator under operational-space control
//! (§5.1.3, eq. 5.12–5.14).
//!
//! Operational dissipation −k_v Λ ẋ alone damps only the end effector: its joint torque
//! −k_v Jᵀ Λ J q̇ has the rank-m matrix k_v JᵀΛJ, and internal motions (J q̇ = 0) are not
//! damped. §5.1.3 adds A-weighted joint damping −k_vq A q̇, selected from the dynamically
//! consistent null space so that it does not disturb the end effector:
//!
//! Γ_dis = −k_v Jᵀ Λ J q̇ + Nᵀ(−k_vq A q̇) = −D(q) q̇,  D = (k_v − k_vq) JᵀΛJ + k_vq A,
//!
//! using Nᵀ A = A − Jᵀ J̄ᵀ A = A − JᵀΛJ.

use nalgebra::DMatrix;

use crate::error::{check_len, check_output_shape, check_vector};
use crate::operational::TaskDynamics;
use crate::{Data, Model, OscError, Result};

/// Γ_dis = −k_v Jᵀ Λ J q̇ + Nᵀ(−k_vq A q̇) = −D(q) q̇ (§5.1.3), written to `out` (n).
///
/// `task` must have been updated at the current state, and `data` must hold A(q)
/// ([`crate::dynamics::update_joint_space_model`]). Any finite gains are accepted; use
/// [`check_dissipation`] to validate them. No allocation.
pub fn dissipative_torque(
    model: &Model,
    data: &Data,
    task: &TaskDynamics,
    k_v: f64,
    k_vq: f64,
    qd: &[f64],
    out: &mut [f64],
) -> Result<()> {
    let n = check_common(model, data, task, k_v, k_vq)?;
    check_vector("qd", qd, n)?;
    check_len("out", out, n)?;
    let (m, j, jbar, lambda) = (
        task.dim(),
        task.jacobian(),
        task.dynamically_consistent_inverse(),
        task.inertia(),
    );
    // out = −k_vq A q̇.
    let a = &data.joint_space.mass_matrix;
    for (r, o) in out.iter_mut().enumerate() {
        let mut s = 0.0;
        for c in 0..n {
            s += a[(r, c)] * qd[c];
        }
        *o = -k_vq * s;
    }
    // out ← Nᵀ out = out − Jᵀ (J̄ᵀ out) (eq. 5.11).
    let mut projected = [0.0; 6];
    for (r, p) in projected.iter_mut().enumerate().take(m) {
        *p = (0..n).map(|k| jbar[(k, r)] * out[k]).sum();
    }
    // ẋ = J q̇ and the operational dissipation −k_v Λ ẋ.
    let mut xd = [0.0; 6];
    for (r, v) in xd.iter_mut().enumerate().take(m) {
        *v = (0..n).map(|k| j[(r, k)] * qd[k]).sum();
    }
    let mut force = [0.0; 6];
    for (r, f) in force.iter_mut().enumerate().take(m) {
        *f = -k_v * (0..m).map(|k| lambda[(r, k)] * xd[k]).sum::<f64>();
    }
    // out ← out − Jᵀ J̄ᵀ out + Jᵀ F_dis.
    for (c, o) in out.iter_mut().enumerate() {
        let mut s = 0.0;
        for r in 0..m {
            s += j[(r, c)] * (force[r] - projected[r]);
        }
        *o += s;
    }
    Ok(())
}

/// Checks that the combined dissipation of §5.1.3 makes a redundant manipulator
/// asymptotically stable: D(q) = (k_v − k_vq) JᵀΛJ + k_vq A ≻ 0 ⇔ k_v > 0 and k_vq > 0.
///
/// The notes leave it at "an appropriate selection of k_v and k_vq"; the condition is exact.
/// Proof. Let A^{1/2} be the symmetric positive-definite square root of A and
/// B = J A^{−1/2} (m × n, full row rank m < n for a redundant task outside singularities).
/// Then Λ = (J A⁻¹ Jᵀ)⁻¹ = (B Bᵀ)⁻¹ and
///
/// JᵀΛJ = A^{1/2} Bᵀ (B Bᵀ)⁻¹ B A^{1/2} = A^{1/2} P A^{1/2},  P = Bᵀ (B Bᵀ)⁻¹ B,
///
/// where P is symmetric and P² = P: the orthogonal projector onto the range of Bᵀ (rank m).
/// Hence
///
/// D = A^{1/2} [(k_v − k_vq) P + k_vq I] A^{1/2} = A^{1/2} [k_v P + k_vq (I − P)] A^{1/2}.
///
/// D is congruent to the bracket, whose eigenvalues are k_v (on range P, m-fold) and k_vq (on
/// its orthogonal complement, (n − m)-fold, non-empty since m < n). By Sylvester's law of
/// inertia D ≻ 0 iff both are positive. (More: A⁻¹D = A^{−1/2}[…]A^{1/2} has exactly the
/// eigenvalues k_v and k_vq; along internal motions J q̇ = 0 the damping is k_vq A.) ∎
///
/// With the damped Λ of [`crate::operational::InversionPolicy::Damped`] near singularities,
/// P = Bᵀ Λ_damped B is no longer a projector but its eigenvalues lie in [0, 1], so the bracket
/// has eigenvalues k_vq + (k_v − k_vq) σ, σ ∈ [0, 1], still positive when k_v, k_vq > 0. For a
/// non-redundant task (m = n, P = I) only k_v matters, but this check still asks for both.
pub fn check_dissipation(k_v: f64, k_vq: f64) -> Result<()> {
    if !(k_v > 0.0 && k_v.is_finite()) {
        return Err(OscError::InvalidArgument {
            argument: "k_v",
            reason: format!(
                "D = (k_v − k_vq) JᵀΛJ + k_vq A is positive definite only for k_v > 0, got {k_v}"
            ),
        });
    }
    if !(k_vq > 0.0 && k_vq.is_finite()) {
        return Err(OscError::InvalidArgument {
            argument: "k_vq",
            reason: format!(
                "D = (k_v − k_vq) JᵀΛJ + k_vq A is positive definite only for k_vq > 0, got {k_vq}"
            ),
        });
    }
    Ok(())
}

/// The dissipation matrix D(q) = (k_v − k_vq) JᵀΛJ + k_vq A of §5.1.3, written to `out`
/// (n × n), so that [`dissipative_torque`] = −D q̇. For tests and analysis; no allocation.
pub fn dissipation_matrix(
    model: &Model,
    data: &Data,
    task: &TaskDynamics,
    k_v: f64,
    k_vq: f64,
    out: &mut DMatrix<f64>,
) -> Result<()> {
    let n = check_common(model, data, task, k_v, k_vq)?;
    check_output_shape(out, n, n)?;
    let (m, j, lambda) = (task.dim(), task.jacobian(), task.inertia());
    let mut lambda_j = [0.0; 6];
    for c in 0..n {
        // Column c of Λ J.
        for (r, v) in lambda_j.iter_mut().enumerate().take(m) {
            *v = (0..m).map(|k| lambda[(r, k)] * j[(k, c)]).sum();
        }
        for r in 0..n {
            let jt_lambda_j: f64 = (0..m).map(|k| j[(k, r)] * lambda_j[k]).sum();
            out[(r, c)] = (k_v - k_vq) * jt_lambda_j + k_vq * data.joint_space.mass_matrix[(r, c)];
        }
    }
    Ok(())
}

fn check_common(
    model: &Model,
    data: &Data,
    task: &TaskDynamics,
    k_v: f64,
    k_vq: f64,
) -> Result<usize> {
    model.check_data(data)?;
    let n = model.dof();
    if task.jacobian().ncols() != n {
        return Err(OscError::WorkspaceMismatch {
            model_dof: n,
            data_dof: task.jacobian().ncols(),
        });
    }
    check_vector("k_v", &[k_v], 1)?;
    check_vector("k_vq", &[k_vq], 1)?;
    Ok(n)
}

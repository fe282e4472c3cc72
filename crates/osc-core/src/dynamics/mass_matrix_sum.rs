//! The kinetic energy matrix as the sum over the links of eq. 3.12.
//!
//! A(q) = Σ_i (m_i J_viᵀ J_vi + J_ωiᵀ I_Ci J_ωi) + diag(G²J_m): every link contributes the
//! kinetic energy of its centre-of-mass translation and of its rotation (eq. 3.6), with J_vi and
//! J_ωi the centre-of-mass Jacobians of eq. 3.10–3.11 and I_Ci the inertia tensor about the
//! centre of mass expressed in the base frame R0. This is O(n³) where the composite rigid body
//! algorithm ([`crate::dynamics::mass_matrix`]) is O(n²); it exists as an independent reference
//! for CRBA and as the literal formula of the notes.

use nalgebra::{DMatrix, Matrix3, Matrix6xX, Vector3};

use crate::error::{check_output_shape, check_vector};
use crate::kinematics::forward::body_poses_into;
use crate::kinematics::jacobian::fill_point_jacobian;
use crate::{Data, Model, Result};

/// A(q) = Σ_i (m_i J_viᵀ J_vi + J_ωiᵀ I_Ci J_ωi) (eq. 3.12) plus the rotor inertias G²J_m on
/// the diagonal, written to `out` (n × n, symmetric).
///
/// I_Ci = R_0i I_Ci^(i) R_0iᵀ is the tensor about the centre of mass rotated from the body
/// frame to the base frame. Uses `data`'s private scratch only; performs no heap allocation.
///
/// Errors: [`OscError::WorkspaceMismatch`](crate::OscError::WorkspaceMismatch) when `data` belongs to another model,
/// [`OscError::DimensionMismatch`](crate::OscError::DimensionMismatch) / [`OscError::NonFinite`](crate::OscError::NonFinite) for a bad `q`, and
/// [`OscError::DimensionMismatch`](crate::OscError::DimensionMismatch) when `out` is not n × n.
pub fn mass_matrix_from_com_jacobians(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    out: &mut DMatrix<f64>,
) -> Result<()> {
    model.check_data(data)?;
    let n = model.dof();
    check_vector("q", q, n)?;
    check_output_shape(out, n, n)?;
    let s = &mut data.scratch;
    body_poses_into(model, q, &mut s.joint_transforms, &mut s.body_poses);
    out.fill(0.0);
    for i in 0..n {
        let inertia = &model.inertias[i];
        let pose = s.body_poses[i];
        let com_local = inertia.com();
        let com = pose.transform_point(&com_local);
        let inertia_com = pose.rotation * inertia.inertia_com() * pose.rotation.transpose();
        fill_point_jacobian(
            model,
            &s.body_poses,
            Some(i),
            &com,
            s.jacobian.as_mut_slice(),
        );
        add_link_term(
            out,
            &s.jacobian,
            model.support(i),
            inertia.mass,
            &inertia_com,
        );
    }
    for (i, joint) in model.joints.iter().enumerate() {
        out[(i, i)] += joint.armature;
    }
    Ok(())
}

/// out += m J_vᵀ J_v + J_ωᵀ I J_ω, visiting only the columns of the joints that move the link
/// (the others are zero, eq. 3.9).
fn add_link_term(
    out: &mut DMatrix<f64>,
    jacobian: &Matrix6xX<f64>,
    support: &[usize],
    mass: f64,
    inertia: &Matrix3<f64>,
) {
    let linear = |c: usize| Vector3::new(jacobian[(0, c)], jacobian[(1, c)], jacobian[(2, c)]);
    let angular = |c: usize| Vector3::new(jacobian[(3, c)], jacobian[(4, c)], jacobian[(5, c)]);
    for (s, &a) in support.iter().enumerate() {
        let (va, wa) = (linear(a), angular(a));
        let iwa = inertia * wa;
        for &b in &support[s..] {
            let value = mass * va.dot(&linear(b)) + iwa.dot(&angular(b));
            out[(a, b)] += value;
            if a != b {
                out[(b, a)] += value;
            }
        }
    }
}

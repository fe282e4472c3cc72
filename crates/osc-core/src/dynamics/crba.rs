//! The composite rigid body algorithm, in the base frame.
//!
//! A_ij = S_iᵀ I^c_j S_j for j an ancestor of i (eq. 3.12 summed over the bodies that both
//! joints move). Everything is expressed in the base frame (Pinocchio's "world" convention):
//! each body inertia is transformed there once, the composite inertias are plain sums
//! I^c_λ(i) += I^c_i, and each joint's motion subspace S_i becomes a 6-vector s_i of the base
//! frame (a column of the basic Jacobian at the base origin), so that an entry A_ij is one
//! 6-dot product s_jᵀ (I^c_i s_i) — no transform per (i, ancestor) pair as in the body-frame
//! formulation. The composites also hold, per joint, the mass and first moment of the subtree
//! it carries: [`super::gravity`] reads g(q) off them.

use nalgebra::DMatrix;

use crate::error::check_vector;
use crate::kinematics::forward::update_body_poses;
use crate::model::{JointAxis, JointKind};
use crate::spatial::{SpatialInertia, SpatialMotion, Transform};
use crate::{Data, Model, Result};

/// The joint-space kinetic energy matrix A(q) (eq. 3.5, 3.12) by the composite rigid body
/// algorithm, rotor inertias included on the diagonal, written to `data.joint_space.mass_matrix`
/// (full, symmetric): it recomputes that part of the joint-space model (and the kinematic
/// state's `data.joint_transforms` and `data.body_poses`, at q).
pub fn mass_matrix<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d DMatrix<f64>> {
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    update_body_poses(model, data, q);
    crba(
        model,
        &data.body_poses,
        &mut data.scratch.composite_inertias,
        &mut data.scratch.motion_subspaces,
        &mut data.joint_space.mass_matrix,
    );
    Ok(&data.joint_space.mass_matrix)
}

/// The motion subspace of joint i in the base frame, at the base origin, from the body pose
/// T_0i: s = [z; o × z] for a revolute joint of axis z through o, [0; z] for a prismatic one.
#[inline]
fn base_motion_subspace(kind: JointKind, axis: &JointAxis, pose: &Transform) -> SpatialMotion {
    let z = axis.rotated(&pose.rotation);
    match kind {
        JointKind::Revolute => SpatialMotion::new(z, pose.translation.cross(&z)),
        JointKind::Prismatic => SpatialMotion::new(nalgebra::Vector3::zeros(), z),
    }
}

/// CRBA from the body poses `poses` into `out`: the base-frame motion subspaces s_i (into
/// `subspaces`) and composite inertias I^c_i (backward sum, into `composite`), then
/// F = I^c_i s_i, A_ii = s_iᵀ F + rotor inertia and A_ij = s_jᵀ F for every ancestor j.
#[inline]
pub(crate) fn crba(
    model: &Model,
    poses: &[Transform],
    composite: &mut [SpatialInertia],
    subspaces: &mut [SpatialMotion],
    out: &mut DMatrix<f64>,
) {
    let n = model.dof();
    for i in 0..n {
        let joint = &model.joints[i];
        composite[i] = model.inertias[i].transformed(&poses[i]);
        subspaces[i] = base_motion_subspace(joint.kind, &joint.axis, &poses[i]);
    }
    if model
        .parents
        .iter()
        .enumerate()
        .any(|(i, p)| *p != i.checked_sub(1))
    {
        out.fill(0.0); // a branching tree leaves zeros between branches
    }
    let a = out.as_mut_slice(); // column-major: A_ji at a[i n + j]
    for i in (0..n).rev() {
        let f = composite[i].mul_motion(&subspaces[i]);
        let support = model.support(i);
        for &j in &support[..support.len() - 1] {
            let aij = subspaces[j].dot(&f);
            a[i * n + j] = aij;
            a[j * n + i] = aij;
        }
        a[i * n + i] = subspaces[i].dot(&f) + model.joints[i].armature;
        if let Some(p) = model.parents[i] {
            let c = composite[i];
            composite[p] += c;
        }
    }
}

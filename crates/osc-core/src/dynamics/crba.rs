//! The composite rigid body algorithm.

use nalgebra::DMatrix;

use crate::error::check_vector;
use crate::kinematics::forward::update_joint_transforms;
use crate::kinematics::joint_force_component;
use crate::spatial::{SpatialInertia, Transform};
use crate::{Data, Model, Result};

/// The joint-space kinetic energy matrix A(q) (eq. 3.5, 3.12) by the composite rigid body
/// algorithm, rotor inertias included on the diagonal, written to `data.joint_space.mass_matrix`
/// (full, symmetric): it recomputes that part of the joint-space model (and the kinematic
/// state's `data.joint_transforms`, at q).
pub fn mass_matrix<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d DMatrix<f64>> {
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    update_joint_transforms(model, data, q);
    crba(
        model,
        &data.joint_transforms,
        &mut data.scratch.composite_inertias,
        &mut data.joint_space.mass_matrix,
    );
    Ok(&data.joint_space.mass_matrix)
}

/// CRBA from the parent-to-body transforms `transforms` into `out`: composite inertias I^c_i
/// (backward sum, in `composite`), then F = I^c_i S_i, A_ii = S_iᵀ F, and A_ij = S_jᵀ X F
/// carried up to every ancestor j.
#[inline]
pub(crate) fn crba(
    model: &Model,
    transforms: &[Transform],
    composite: &mut [SpatialInertia],
    out: &mut DMatrix<f64>,
) {
    let n = model.dof();
    composite.copy_from_slice(&model.inertias);
    if model
        .parents
        .iter()
        .enumerate()
        .any(|(i, p)| *p != i.checked_sub(1))
    {
        out.fill(0.0); // a branching tree leaves zeros between branches
    }
    for i in (0..n).rev() {
        let joint = &model.joints[i];
        let mut f = composite[i].mul_motion(&joint.motion_subspace());
        out[(i, i)] = joint_force_component(joint, &f) + joint.armature;
        let mut j = i;
        while let Some(p) = model.parents[j] {
            f = transforms[j].act_force(&f);
            j = p;
            let aij = joint_force_component(&model.joints[j], &f);
            out[(i, j)] = aij;
            out[(j, i)] = aij;
        }
        if let Some(p) = model.parents[i] {
            let moved = composite[i].transformed(&transforms[i]);
            composite[p] += moved;
        }
    }
}

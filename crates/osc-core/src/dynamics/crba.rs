//! The composite rigid body algorithm.

use nalgebra::DMatrix;

use crate::error::check_vector;
use crate::kinematics::forward::update_joint_transforms;
use crate::kinematics::joint_force_component;
use crate::{Data, Model, Result};

/// The joint-space kinetic energy matrix A(q) (eq. 3.5, 3.12) by the composite rigid body
/// algorithm, rotor inertias included on the diagonal, written to `data.mass_matrix` (full,
/// symmetric).
pub fn mass_matrix<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d DMatrix<f64>> {
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    update_joint_transforms(model, data, q);
    crba(model, data);
    Ok(&data.mass_matrix)
}

/// CRBA from the current `data.joint_transforms`: composite inertias I^c_i (backward sum), then
/// F = I^c_i S_i, A_ii = S_iᵀ F, and A_ij = S_jᵀ X F carried up to every ancestor j.
pub(crate) fn crba(model: &Model, data: &mut Data) {
    let n = model.dof();
    data.composite_inertias.copy_from_slice(&model.inertias);
    if model
        .parents
        .iter()
        .enumerate()
        .any(|(i, p)| *p != i.checked_sub(1))
    {
        data.mass_matrix.fill(0.0); // a branching tree leaves zeros between branches
    }
    for i in (0..n).rev() {
        let joint = &model.joints[i];
        let mut f = data.composite_inertias[i].mul_motion(&joint.motion_subspace());
        data.mass_matrix[(i, i)] = joint_force_component(joint, &f) + joint.armature;
        let mut j = i;
        while let Some(p) = model.parents[j] {
            f = data.joint_transforms[j].act_force(&f);
            j = p;
            let aij = joint_force_component(&model.joints[j], &f);
            data.mass_matrix[(i, j)] = aij;
            data.mass_matrix[(j, i)] = aij;
        }
        if let Some(p) = model.parents[i] {
            let moved = data.composite_inertias[i].transformed(&data.joint_transforms[i]);
            data.composite_inertias[p] += moved;
        }
    }
}

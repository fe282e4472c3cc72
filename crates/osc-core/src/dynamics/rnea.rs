//! The recursive Newton–Euler algorithm.

use nalgebra::DVector;

use crate::error::check_vector;
use crate::kinematics::forward::update_joint_transforms;
use crate::kinematics::{forward_velocities, joint_force_component};
use crate::spatial::SpatialMotion;
use crate::{Data, Model, Result};

/// Inverse dynamics Γ = A(q) q̈ + b(q, q̇) + g(q) (eq. 3.13), by the recursive Newton–Euler
/// algorithm, written to `data.tau`.
pub fn inverse_dynamics<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<&'d DVector<f64>> {
    check_inputs(model, data, q, qd)?;
    check_vector("qdd", qdd, model.dof())?;
    rnea(model, data, q, qd, Some(qdd), true);
    data.tau.copy_from(&data.bias);
    Ok(&data.tau)
}

/// b(q, q̇) + g(q): the joint torques at q̈ = 0, written to `data.bias`.
pub fn nonlinear_effects<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<&'d DVector<f64>> {
    check_inputs(model, data, q, qd)?;
    rnea(model, data, q, qd, None, true);
    Ok(&data.bias)
}

/// b(q, q̇), the centrifugal and Coriolis forces of eq. 3.14 (RNEA with q̈ = 0 and no gravity),
/// written to `data.bias`.
pub fn coriolis_centrifugal<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<&'d DVector<f64>> {
    check_inputs(model, data, q, qd)?;
    rnea(model, data, q, qd, None, false);
    Ok(&data.bias)
}

fn check_inputs(model: &Model, data: &Data, q: &[f64], qd: &[f64]) -> Result<()> {
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    check_vector("qd", qd, model.dof())
}

/// RNEA into `data.bias`: forward pass for v_i, a_i (a_0 = −g when `with_gravity`), then
/// f_i = I_i a_i + v_i ×* I_i v_i, Γ_i = S_iᵀ f_i (+ rotor term), f_λ(i) += X_i f_i.
pub(crate) fn rnea(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: Option<&[f64]>,
    with_gravity: bool,
) {
    update_joint_transforms(model, data, q);
    rnea_from_transforms(model, data, qd, qdd, with_gravity);
}

/// RNEA from the current `data.joint_transforms` (no kinematics update).
pub(crate) fn rnea_from_transforms(
    model: &Model,
    data: &mut Data,
    qd: &[f64],
    qdd: Option<&[f64]>,
    with_gravity: bool,
) {
    let a0 = if with_gravity {
        SpatialMotion::new(nalgebra::Vector3::zeros(), -model.gravity)
    } else {
        SpatialMotion::zeros()
    };
    forward_velocities(model, data, qd, qdd, &a0);
    for i in 0..model.dof() {
        let inertia = &model.inertias[i];
        let v = &data.velocities[i];
        data.forces[i] =
            inertia.mul_motion(&data.accelerations[i]) + v.cross_force(&inertia.mul_motion(v));
    }
    for i in (0..model.dof()).rev() {
        let joint = &model.joints[i];
        let f = data.forces[i];
        let rotor = qdd.map_or(0.0, |a| joint.armature * a[i]);
        data.bias[i] = joint_force_component(joint, &f) + rotor;
        if let Some(p) = model.parents[i] {
            let fp = data.joint_transforms[i].act_force(&f);
            data.forces[p] += fp;
        }
    }
}

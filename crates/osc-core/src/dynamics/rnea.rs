//! The recursive Newton–Euler algorithm.

use nalgebra::DVector;

use crate::error::check_vector;
use crate::kinematics::forward::joint_transforms_into;
use crate::kinematics::{forward_velocities, joint_force_component};
use crate::model::Scratch;
use crate::spatial::{SpatialForce, SpatialMotion, Transform};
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
    let Data { scratch, tau, .. } = data;
    rnea_at(model, scratch, q, qd, Some(qdd), true, tau);
    Ok(&data.tau)
}

/// b(q, q̇) + g(q): the joint torques at q̈ = 0, written to `data.nonlinear_effects`.
pub fn nonlinear_effects<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<&'d DVector<f64>> {
    check_inputs(model, data, q, qd)?;
    let Data {
        scratch,
        nonlinear_effects,
        ..
    } = data;
    rnea_at(model, scratch, q, qd, None, true, nonlinear_effects);
    Ok(&data.nonlinear_effects)
}

/// b(q, q̇), the centrifugal and Coriolis forces of eq. 3.14 (RNEA with q̈ = 0 and no gravity),
/// written to `data.coriolis_centrifugal`.
pub fn coriolis_centrifugal<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<&'d DVector<f64>> {
    check_inputs(model, data, q, qd)?;
    let Data {
        scratch,
        coriolis_centrifugal,
        ..
    } = data;
    rnea_at(model, scratch, q, qd, None, false, coriolis_centrifugal);
    Ok(&data.coriolis_centrifugal)
}

/// The joint transforms at q and the RNEA into `out`, in the private buffers of `scratch`.
fn rnea_at(
    model: &Model,
    scratch: &mut Scratch,
    q: &[f64],
    qd: &[f64],
    qdd: Option<&[f64]>,
    with_gravity: bool,
    out: &mut DVector<f64>,
) {
    joint_transforms_into(model, q, &mut scratch.joint_transforms);
    rnea(
        model,
        &scratch.joint_transforms,
        &mut scratch.velocities,
        &mut scratch.accelerations,
        &mut scratch.forces,
        qd,
        qdd,
        with_gravity,
        out,
    );
}

fn check_inputs(model: &Model, data: &Data, q: &[f64], qd: &[f64]) -> Result<()> {
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    check_vector("qd", qd, model.dof())
}

/// RNEA from the parent-to-body transforms `transforms` into `out`: forward pass for v_i, a_i
/// (a_0 = −g when `with_gravity`) into `velocities`, `accelerations`, then
/// f_i = I_i a_i + v_i ×* I_i v_i, Γ_i = S_iᵀ f_i (+ rotor term), f_λ(i) += X_i f_i with the
/// body wrenches in `forces`.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn rnea(
    model: &Model,
    transforms: &[Transform],
    velocities: &mut [SpatialMotion],
    accelerations: &mut [SpatialMotion],
    forces: &mut [SpatialForce],
    qd: &[f64],
    qdd: Option<&[f64]>,
    with_gravity: bool,
    out: &mut DVector<f64>,
) {
    let a0 = if with_gravity {
        SpatialMotion::new(nalgebra::Vector3::zeros(), -model.gravity_acceleration)
    } else {
        SpatialMotion::zeros()
    };
    forward_velocities(model, transforms, qd, qdd, &a0, velocities, accelerations);
    for i in 0..model.dof() {
        let inertia = &model.inertias[i];
        let v = &velocities[i];
        forces[i] = inertia.mul_motion(&accelerations[i]) + v.cross_force(&inertia.mul_motion(v));
    }
    for i in (0..model.dof()).rev() {
        let joint = &model.joints[i];
        let f = forces[i];
        let rotor = qdd.map_or(0.0, |a| joint.armature * a[i]);
        out[i] = joint_force_component(joint, &f) + rotor;
        if let Some(p) = model.parents[i] {
            let fp = transforms[i].act_force(&f);
            forces[p] += fp;
        }
    }
}

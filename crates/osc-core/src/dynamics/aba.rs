//! The articulated body algorithm.

use nalgebra::{DVector, Vector3, Vector6};

use crate::error::check_vector;
use crate::kinematics::forward::joint_transforms_into;
use crate::model::{JointKind, Scratch};
use crate::spatial::{SpatialForce, SpatialMotion};
use crate::{Data, Model, OscError, Result};

/// Forward dynamics q̈ = A⁻¹(Γ − b − g) by the articulated body algorithm (O(n), no A formed),
/// rotor inertias included, written to `data.qdd`.
///
/// Returns [`OscError::SingularMatrix`] when a joint moves no inertia at all (a massless chain
/// end without rotor inertia), where A is singular.
pub fn forward_dynamics<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<&'d DVector<f64>> {
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    check_vector("qd", qd, model.dof())?;
    check_vector("tau", tau, model.dof())?;
    let Data { scratch, qdd, .. } = data;
    joint_transforms_into(model, q, &mut scratch.joint_transforms);
    aba(model, scratch, qd, tau, qdd)?;
    Ok(&data.qdd)
}

/// U = I S for a unit joint axis: a combination of three columns of I.
#[inline]
fn inertia_times_subspace(
    inertia: &nalgebra::Matrix6<f64>,
    kind: JointKind,
    axis: &Vector3<f64>,
) -> Vector6<f64> {
    let offset = match kind {
        JointKind::Revolute => 0,
        JointKind::Prismatic => 3,
    };
    inertia.fixed_columns::<3>(offset) * axis
}

#[inline]
fn subspace_dot(kind: JointKind, axis: &Vector3<f64>, v: &Vector6<f64>) -> f64 {
    match kind {
        JointKind::Revolute => axis.dot(&v.fixed_rows::<3>(0)),
        JointKind::Prismatic => axis.dot(&v.fixed_rows::<3>(3)),
    }
}

/// ABA from the parent-to-body transforms in `data.joint_transforms`, q̈ into `out`.
fn aba(
    model: &Model,
    data: &mut Scratch,
    qd: &[f64],
    tau: &[f64],
    out: &mut DVector<f64>,
) -> Result<()> {
    let n = model.dof();
    // Pass 1: velocities, velocity-product accelerations c_i (kept in data.accelerations),
    // rigid-body articulated inertias and bias forces.
    for i in 0..n {
        let joint = &model.joints[i];
        let x = &data.joint_transforms[i];
        let vj = joint.motion_subspace() * qd[i];
        let v = match model.parents[i] {
            Some(p) => x.act_inv_motion(&data.velocities[p]) + vj,
            None => vj,
        };
        data.velocities[i] = v;
        data.accelerations[i] = v.cross_motion(&vj);
        let inertia = &model.inertias[i];
        data.articulated_inertias[i] = inertia.to_matrix();
        data.articulated_bias[i] = v.cross_force(&inertia.mul_motion(&v)).to_vector();
    }
    // Pass 2: articulated inertias, from the leaves to the base.
    for i in (0..n).rev() {
        let joint = &model.joints[i];
        let axis = joint.axis.vector();
        let ia = data.articulated_inertias[i];
        let u = inertia_times_subspace(&ia, joint.kind, &axis);
        let d = subspace_dot(joint.kind, &axis, &u) + joint.armature;
        if !(d > f64::EPSILON * (1.0 + ia.amax())) {
            return Err(OscError::SingularMatrix {
                what: "joint-space inertia A(q) (a joint moves no inertia)",
            });
        }
        let d_inv = 1.0 / d;
        let u_scalar = tau[i] - subspace_dot(joint.kind, &axis, &data.articulated_bias[i]);
        data.aba_u[i] = u;
        data.aba_d_inv[i] = d_inv;
        data.aba_u_scalar[i] = u_scalar;
        if let Some(p) = model.parents[i] {
            let c = data.accelerations[i].to_vector();
            let ia_reduced = ia - u * u.transpose() * d_inv;
            let pa = data.articulated_bias[i] + ia_reduced * c + u * (u_scalar * d_inv);
            let x = &data.joint_transforms[i];
            let ia_parent = x.act_inertia_matrix(&ia_reduced);
            let pa_parent = x.act_force(&SpatialForce::from_vector(&pa)).to_vector();
            data.articulated_inertias[p] += ia_parent;
            data.articulated_bias[p] += pa_parent;
        }
    }
    // Pass 3: accelerations, from the base to the leaves (a_0 = −g).
    let a0 = SpatialMotion::new(Vector3::zeros(), -model.gravity_acceleration);
    for i in 0..n {
        let joint = &model.joints[i];
        let x = &data.joint_transforms[i];
        let a_parent = match model.parents[i] {
            Some(p) => data.accelerations[p],
            None => a0,
        };
        let a_prime = x.act_inv_motion(&a_parent) + data.accelerations[i];
        let a_vec = a_prime.to_vector();
        let qdd = (data.aba_u_scalar[i] - data.aba_u[i].dot(&a_vec)) * data.aba_d_inv[i];
        out[i] = qdd;
        data.accelerations[i] = a_prime + joint.motion_subspace() * qdd;
    }
    Ok(())
}

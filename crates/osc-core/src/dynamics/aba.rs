//! The articulated body algorithm.

use nalgebra::{DVector, Vector3, Vector6};

use crate::error::check_vector;
use crate::kinematics::forward::joint_transforms_into;
use crate::model::{JointAxis, JointKind, Scratch};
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

/// U = I S for a unit joint axis: one column of I for a coordinate axis, else a combination of
/// three.
#[inline]
fn inertia_times_subspace(
    inertia: &nalgebra::Matrix6<f64>,
    kind: JointKind,
    axis: &JointAxis,
) -> Vector6<f64> {
    let offset = match kind {
        JointKind::Revolute => 0,
        JointKind::Prismatic => 3,
    };
    match axis {
        JointAxis::X => inertia.column(offset).into_owned(),
        JointAxis::Y => inertia.column(offset + 1).into_owned(),
        JointAxis::Z => inertia.column(offset + 2).into_owned(),
        JointAxis::General(u) => inertia.fixed_columns::<3>(offset) * u.into_inner(),
    }
}

/// Sᵀ v for a unit joint axis.
#[inline]
fn subspace_dot(kind: JointKind, axis: &JointAxis, v: &Vector6<f64>) -> f64 {
    match kind {
        JointKind::Revolute => axis.dot(&v.fixed_rows::<3>(0).into_owned()),
        JointKind::Prismatic => axis.dot(&v.fixed_rows::<3>(3).into_owned()),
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
        inertia.write_matrix(&mut data.articulated_inertias[i]);
        data.articulated_bias[i] = v.cross_force(&inertia.mul_motion(&v)).to_vector();
    }
    // Pass 2: articulated inertias, from the leaves to the base.
    for i in (0..n).rev() {
        let joint = &model.joints[i];
        let ia = &data.articulated_inertias[i];
        let u = inertia_times_subspace(ia, joint.kind, &joint.axis);
        let d = subspace_dot(joint.kind, &joint.axis, &u) + joint.armature;
        // Iᵃ ⪰ 0: its largest entry is on the diagonal.
        let scale = (0..6).fold(0.0f64, |m, k| m.max(ia[(k, k)]));
        if !(d > f64::EPSILON * (1.0 + scale)) {
            return Err(OscError::SingularMatrix {
                what: "joint-space inertia A(q) (a joint moves no inertia)",
            });
        }
        let d_inv = 1.0 / d;
        let u_scalar = tau[i] - subspace_dot(joint.kind, &joint.axis, &data.articulated_bias[i]);
        data.aba_u[i] = u;
        data.aba_d_inv[i] = d_inv;
        data.aba_u_scalar[i] = u_scalar;
        if let Some(p) = model.parents[i] {
            let c = data.accelerations[i].to_vector();
            // pᵃ + (Iᵃ − U Uᵀ/d) c + U u/d = pᵃ + Iᵃ c + U (u − Uᵀc)/d, then Iᵃ − U Uᵀ/d in
            // place (its lower triangle: the parent transform reads no more; pass 3 needs
            // only U, d and u).
            let pa = data.articulated_bias[i]
                + data.articulated_inertias[i] * c
                + u * ((u_scalar - u.dot(&c)) * d_inv);
            let (parents, rest) = data.articulated_inertias.split_at_mut(i);
            let ia_reduced = &mut rest[0];
            for col in 0..6 {
                let scaled = u[col] * d_inv;
                for row in col..6 {
                    ia_reduced[(row, col)] -= u[row] * scaled;
                }
            }
            let x = &data.joint_transforms[i];
            x.add_act_inertia_matrix(ia_reduced, &mut parents[p]);
            data.articulated_bias[p] += x.act_force(&SpatialForce::from_vector(&pa)).to_vector();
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

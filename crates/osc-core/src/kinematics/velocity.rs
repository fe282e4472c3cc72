use crate::Model;
use crate::model::Joint;
use crate::spatial::{SpatialMotion, Transform};

/// The forward pass shared by RNEA, ∂T/∂q, the kinetic energy and J̇q̇: body spatial velocities
/// v_i and accelerations a_i in body coordinates,
///
/// v_i = X_i⁻¹ v_λ(i) + S_i q̇_i,   a_i = X_i⁻¹ a_λ(i) + S_i q̈_i + v_i × S_i q̇_i,
///
/// with a_0 = `base_acceleration` (−g for inverse dynamics: the fictitious upward acceleration
/// that accounts for gravity) and q̈ = 0 when `qdd` is `None`, from the parent-to-body
/// transforms `transforms`, into `velocities` and `accelerations`.
#[inline]
pub(crate) fn forward_velocities(
    model: &Model,
    transforms: &[Transform],
    qd: &[f64],
    qdd: Option<&[f64]>,
    base_acceleration: &SpatialMotion,
    velocities: &mut [SpatialMotion],
    accelerations: &mut [SpatialMotion],
) {
    for i in 0..model.dof() {
        let x = &transforms[i];
        let (v_parent, a_parent) = match model.parents[i] {
            Some(p) => (velocities[p], accelerations[p]),
            None => (SpatialMotion::zeros(), *base_acceleration),
        };
        let joint = &model.joints[i];
        let s = joint.motion_subspace();
        let vj = s * qd[i];
        let v = x.act_inv_motion(&v_parent) + vj;
        let mut a = x.act_inv_motion(&a_parent) + v.cross_motion(&vj);
        if let Some(qdd) = qdd {
            a = a + s * qdd[i];
        }
        velocities[i] = v;
        accelerations[i] = a;
    }
}

/// `S · f`: the component of a body wrench along the joint's motion subspace.
#[inline]
pub(crate) fn joint_force_component(joint: &Joint, f: &crate::spatial::SpatialForce) -> f64 {
    match joint.kind {
        crate::model::JointKind::Revolute => joint.axis.dot(&f.angular),
        crate::model::JointKind::Prismatic => joint.axis.dot(&f.linear),
    }
}

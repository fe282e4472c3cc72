//! The gravity vector g(q).

use nalgebra::{DVector, Vector3};

use crate::error::check_vector;
use crate::kinematics::forward::body_poses_into;
use crate::model::JointKind;
use crate::spatial::{SpatialInertia, Transform};
use crate::{Data, Model, Result};

/// g(q) = −Σ J_viᵀ (m_i g0) (eq. 3.22): the joint torques that hold the arm against gravity,
/// written to `data.gravity_torque`.
///
/// One backward pass accumulates the mass m_c and first moment h_c of the subtree carried by
/// every joint, in the base frame; then g_i = z_i · ((h_c − m_c o_i) × (−g0)) for a revolute joint
/// and g_i = −z_i · (m_c g0) for a prismatic one.
pub fn gravity_torques<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
) -> Result<&'d DVector<f64>> {
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    let Data {
        scratch,
        gravity_torque,
        ..
    } = data;
    body_poses_into(
        model,
        q,
        &mut scratch.joint_transforms,
        &mut scratch.body_poses,
    );
    gravity(
        model,
        &scratch.body_poses,
        &mut scratch.subtree_masses,
        &mut scratch.subtree_first_moments,
        gravity_torque,
    );
    Ok(&data.gravity_torque)
}

/// g(q) from the body poses `poses` into `out`, with the subtree masses and first moments (base
/// frame) accumulated in `masses` and `moments`.
#[inline]
pub(crate) fn gravity(
    model: &Model,
    poses: &[Transform],
    masses: &mut [f64],
    moments: &mut [Vector3<f64>],
    out: &mut DVector<f64>,
) {
    for i in 0..model.dof() {
        let pose = &poses[i];
        let mass = model.inertias[i].mass;
        masses[i] = mass;
        moments[i] = pose.rotation * model.inertias[i].first_moment + pose.translation * mass;
    }
    for i in (0..model.dof()).rev() {
        let (m, h) = (masses[i], moments[i]);
        out[i] = joint_gravity_torque(model, i, &poses[i], m, &h);
        if let Some(p) = model.parents[i] {
            masses[p] += m;
            moments[p] += h;
        }
    }
}

/// g(q) from the base-frame composite inertias of CRBA ([`super::crba`]), which hold the mass
/// and first moment of the subtree every joint carries: no pass of its own.
#[inline]
pub(crate) fn gravity_from_composites(
    model: &Model,
    poses: &[Transform],
    composites: &[SpatialInertia],
    out: &mut DVector<f64>,
) {
    for (i, c) in composites.iter().enumerate().take(model.dof()) {
        out[i] = joint_gravity_torque(model, i, &poses[i], c.mass, &c.first_moment);
    }
}

/// g_i from the mass m and first moment h (base frame) of the subtree joint i carries:
/// z_i · ((h − m o_i) × (−g0)) for a revolute joint, −z_i · (m g0) for a prismatic one.
#[inline]
fn joint_gravity_torque(
    model: &Model,
    i: usize,
    pose: &Transform,
    m: f64,
    h: &Vector3<f64>,
) -> f64 {
    let g0 = model.gravity_acceleration;
    let joint = &model.joints[i];
    let z = joint.axis.rotated(&pose.rotation);
    match joint.kind {
        JointKind::Revolute => z.dot(&(h - pose.translation * m).cross(&(-g0))),
        JointKind::Prismatic => -z.dot(&(g0 * m)),
    }
}

//! The gravity vector g(q).

use nalgebra::DVector;

use crate::error::check_vector;
use crate::kinematics::forward::update_body_poses;
use crate::model::JointKind;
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
    update_body_poses(model, data, q);
    gravity(model, data);
    Ok(&data.gravity_torque)
}

pub(crate) fn gravity(model: &Model, data: &mut Data) {
    let g0 = model.gravity;
    // composite_inertias[i].mass / .first_moment hold the subtree mass and the subtree first
    // moment in the base frame (the rotational part is not used here).
    for i in 0..model.dof() {
        let pose = &data.body_poses[i];
        let c = &mut data.composite_inertias[i];
        c.mass = model.inertias[i].mass;
        c.first_moment = pose.rotation * model.inertias[i].first_moment + pose.translation * c.mass;
    }
    for i in (0..model.dof()).rev() {
        let (m, h) = (
            data.composite_inertias[i].mass,
            data.composite_inertias[i].first_moment,
        );
        let pose = &data.body_poses[i];
        let joint = &model.joints[i];
        let z = pose.rotation * joint.axis.vector();
        data.gravity_torque[i] = match joint.kind {
            JointKind::Revolute => z.dot(&(h - pose.translation * m).cross(&(-g0))),
            JointKind::Prismatic => -z.dot(&(g0 * m)),
        };
        if let Some(p) = model.parents[i] {
            data.composite_inertias[p].mass += m;
            data.composite_inertias[p].first_moment += h;
        }
    }
}

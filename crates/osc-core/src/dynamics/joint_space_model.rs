//! Everything joint-space that the operational-space layer needs, in one pass.

use crate::error::check_vector;
use crate::kinematics::forward::{update_body_poses, update_frame_poses};
use crate::{Data, Model, Result};

use super::{crba::crba, gravity::gravity, ltdl::ltdl_factor, rnea::rnea_from_transforms};

/// Updates, at (q, q̇), everything of the joint-space dynamic model that operational-space
/// control is built from, sharing one forward-kinematics pass:
///
/// * `data.body_poses`, `data.frame_poses` (FK);
/// * `data.mass_matrix` = A(q) (CRBA) and its LᵀDL factor in `data.ltdl`;
/// * `data.bias` = b(q, q̇) + g(q) (RNEA at q̈ = 0), with `data.velocities` and
///   `data.accelerations` (the latter include the fictitious base acceleration −g);
/// * `data.gravity_torque` = g(q) (eq. 3.22).
///
/// No allocation. Fails only on bad input or a singular A.
pub fn update_joint_space_model(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<()> {
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    check_vector("qd", qd, model.dof())?;
    update_body_poses(model, data, q);
    update_frame_poses(model, data);
    crba(model, data);
    ltdl_factor(model, data)?;
    rnea_from_transforms(model, data, qd, None, true);
    gravity(model, data);
    Ok(())
}

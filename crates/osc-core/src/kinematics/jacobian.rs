use nalgebra::{Matrix3, Matrix6xX, Vector3};

use super::forward::{pose_of_frame, update_body_poses};
use crate::error::{check_finite, check_vector};
use crate::model::JointKind;
use crate::spatial::Transform;
use crate::{Data, FrameId, Model, OscError, Result};

/// The basic Jacobian J0(q) of the origin of frame `frame` (eq. 2.9 / 2.14): 6 × n, rows
/// [v; ω] expressed in the base frame R0. Column i is [z_i × p_i(n+1); z_i] for a revolute joint
/// and [z_i; 0] for a prismatic one; columns of joints that do not move the frame are zero.
pub fn frame_jacobian<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    frame: FrameId,
) -> Result<&'d Matrix6xX<f64>> {
    model.frame(frame)?;
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    update_body_poses(model, data, q);
    Ok(frame_jacobian_from_kinematics(model, data, frame))
}

/// As [`frame_jacobian`], from the body poses of the kinematic state (`data.body_poses`, left by
/// the last kinematics function that takes q or by
/// [`crate::dynamics::update_joint_space_model`]; no FK, no checks on q). The dynamics
/// algorithms never update the body poses, so call [`crate::kinematics::forward_kinematics`]
/// first when in doubt.
pub fn frame_jacobian_from_kinematics<'d>(
    model: &Model,
    data: &'d mut Data,
    frame: FrameId,
) -> &'d Matrix6xX<f64> {
    let pose = pose_of_frame(model, data, frame);
    let body = model.frames[frame.0].body;
    fill_point_jacobian(
        model,
        &data.body_poses,
        body,
        &pose.translation,
        data.jacobian.as_mut_slice(),
    );
    &data.jacobian
}

/// The basic Jacobian of a point fixed to body `body` (`None`: the base), given by its
/// coordinates `point` in the body frame. Rows [v; ω] in the base frame.
pub fn point_jacobian<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    body: Option<usize>,
    point: &Vector3<f64>,
) -> Result<&'d Matrix6xX<f64>> {
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    check_finite("point", point.as_slice())?;
    if let Some(b) = body
        && b >= model.dof()
    {
        return Err(OscError::IndexOutOfRange {
            kind: "body",
            index: b,
            len: model.dof(),
        });
    }
    update_body_poses(model, data, q);
    let p = match body {
        Some(b) => data.body_poses[b].transform_point(point),
        None => *point,
    };
    fill_point_jacobian(
        model,
        &data.body_poses,
        body,
        &p,
        data.jacobian.as_mut_slice(),
    );
    Ok(&data.jacobian)
}

/// Writes the basic Jacobian of the world point `p` carried by `body` to `out` (6 × n,
/// column-major: column j at `out[6 j..6 j + 6]`), from the body poses `body_poses`.
#[inline]
pub(crate) fn fill_point_jacobian(
    model: &Model,
    body_poses: &[Transform],
    body: Option<usize>,
    p: &Vector3<f64>,
    out: &mut [f64],
) {
    out.fill(0.0);
    let Some(b) = body else { return };
    for &j in model.support(b) {
        let pose = &body_poses[j];
        let joint = &model.joints[j];
        let z = joint.axis.rotated(&pose.rotation);
        let col = &mut out[6 * j..6 * j + 6];
        match joint.kind {
            JointKind::Revolute => {
                let v = z.cross(&(p - pose.translation));
                col[0] = v.x;
                col[1] = v.y;
                col[2] = v.z;
                col[3] = z.x;
                col[4] = z.y;
                col[5] = z.z;
            }
            JointKind::Prismatic => {
                col[0] = z.x;
                col[1] = z.y;
                col[2] = z.z;
            }
        }
    }
}

/// Re-expresses a basic Jacobian given in the base frame in another frame whose orientation in
/// the base frame is `rotation` (both blocks are multiplied by rotationᵀ).
pub fn express_jacobian(jacobian: &mut Matrix6xX<f64>, rotation: &Matrix3<f64>) {
    let rt = rotation.transpose();
    for mut col in jacobian.column_iter_mut() {
        let v = rt * Vector3::new(col[0], col[1], col[2]);
        let w = rt * Vector3::new(col[3], col[4], col[5]);
        col[0] = v.x;
        col[1] = v.y;
        col[2] = v.z;
        col[3] = w.x;
        col[4] = w.y;
        col[5] = w.z;
    }
}

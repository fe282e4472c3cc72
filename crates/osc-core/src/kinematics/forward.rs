use crate::error::check_vector;
use crate::{Data, FrameId, Model, Result, spatial::Transform};

/// Forward kinematics: T_0i(q) = T_01(q1) T_12(q2) … (eq. 1.12) for every body, and the pose of
/// every named frame, written to `data.joint_transforms`, `data.body_poses` and
/// `data.frame_poses` (the kinematic state of [`Data`]).
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    update_body_poses(model, data, q);
    update_frame_poses(model, data);
    Ok(())
}

/// The pose T_0f(q) of frame `frame` in the base frame (eq. 1.12–1.13). Updates
/// `data.joint_transforms` and `data.body_poses` (not `data.frame_poses`).
pub fn frame_pose(model: &Model, data: &mut Data, q: &[f64], frame: FrameId) -> Result<Transform> {
    model.frame(frame)?;
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    update_body_poses(model, data, q);
    Ok(pose_of_frame(model, data, frame))
}

/// Parent-to-body transforms and body poses T_0i of the kinematic state (no checks).
#[inline]
pub(crate) fn update_body_poses(model: &Model, data: &mut Data, q: &[f64]) {
    body_poses_into(model, q, &mut data.joint_transforms, &mut data.body_poses);
}

/// T_(i−1)i(q_i) into `transforms` (no checks).
#[inline]
pub(crate) fn joint_transforms_into(model: &Model, q: &[f64], transforms: &mut [Transform]) {
    for i in 0..model.dof() {
        transforms[i] = model.joints[i].transform(q[i]);
    }
}

/// T_(i−1)i(q_i) into `transforms` and T_0i into `poses` (no checks).
#[inline]
pub(crate) fn body_poses_into(
    model: &Model,
    q: &[f64],
    transforms: &mut [Transform],
    poses: &mut [Transform],
) {
    for i in 0..model.dof() {
        let x = model.joints[i].transform(q[i]);
        transforms[i] = x;
        poses[i] = match model.parents[i] {
            Some(p) => poses[p] * x,
            None => x,
        };
    }
}

/// Frame poses from the body poses.
pub(crate) fn update_frame_poses(model: &Model, data: &mut Data) {
    for (k, frame) in model.frames.iter().enumerate() {
        data.frame_poses[k] = match frame.body {
            Some(b) => data.body_poses[b] * frame.placement,
            None => frame.placement,
        };
    }
}

/// Pose of one frame from the body poses.
#[inline]
pub(crate) fn pose_of_frame(model: &Model, data: &Data, frame: FrameId) -> Transform {
    let f = &model.frames[frame.0];
    match f.body {
        Some(b) => data.body_poses[b] * f.placement,
        None => f.placement,
    }
}

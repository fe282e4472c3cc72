use nalgebra::Vector6;

use super::forward::update_body_poses;
use super::velocity::forward_velocities;
use crate::error::check_vector;
use crate::spatial::{SpatialMotion, Transform};
use crate::{Data, FrameId, Model, Result};

/// h(q, q̇) = J̇(q, q̇) q̇ of eq. 4.8 for the origin of frame `frame`: [classical linear
/// acceleration; angular acceleration] of the frame when q̈ = 0, in the base frame.
///
/// Computed by the forward velocity/acceleration recursion with q̈ = 0 and no gravity (one
/// O(n) pass), then the classical acceleration of the point: a_p = a_lin + ω̇ × r + ω × v_p.
/// Updates the kinematic state's `data.joint_transforms` and `data.body_poses` at q; the body
/// velocities and accelerations of the pass are private scratch.
pub fn frame_jacobian_dot_qdot(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    frame: FrameId,
) -> Result<Vector6<f64>> {
    let f = model.frame(frame)?;
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    check_vector("qd", qd, model.dof())?;
    if f.body.is_none() {
        return Ok(Vector6::zeros());
    }
    update_body_poses(model, data, q);
    let s = &mut data.scratch;
    forward_velocities(
        model,
        &data.joint_transforms,
        qd,
        None,
        &SpatialMotion::zeros(),
        &mut s.velocities,
        &mut s.accelerations,
    );
    Ok(frame_bias_acceleration(
        model,
        &data.body_poses,
        &s.velocities,
        &s.accelerations,
        frame,
        false,
    ))
}

/// J̇q̇ of a frame from the body velocities and accelerations of a forward pass at q̈ = 0 and
/// the body poses at the same q. When `includes_gravity`, the accelerations came from a pass
/// with base acceleration −g (RNEA), whose contribution, the uniform linear acceleration −g, is
/// removed here.
#[inline]
pub(crate) fn frame_bias_acceleration(
    model: &Model,
    body_poses: &[Transform],
    velocities: &[SpatialMotion],
    accelerations: &[SpatialMotion],
    frame: FrameId,
    includes_gravity: bool,
) -> Vector6<f64> {
    let f = &model.frames[frame.0];
    let Some(body) = f.body else {
        return Vector6::zeros();
    };
    let v = &velocities[body];
    let a = &accelerations[body];
    let rot = &body_poses[body].rotation;
    let r = &f.placement.translation;
    let mut a_linear = a.linear;
    if includes_gravity {
        a_linear += rot.tr_mul(&model.gravity_acceleration);
    }
    let v_point = v.linear + v.angular.cross(r);
    let a_point = a_linear + a.angular.cross(r) + v.angular.cross(&v_point);
    let lin = rot * a_point;
    let ang = rot * a.angular;
    Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
}

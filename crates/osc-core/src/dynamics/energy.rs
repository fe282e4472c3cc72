//! Kinetic and potential energy.

use crate::error::check_vector;
use crate::kinematics::forward::{body_poses_into, joint_transforms_into};
use crate::kinematics::forward_velocities;
use crate::spatial::SpatialMotion;
use crate::{Data, Model, Result};

/// Kinetic energy T = ½ q̇ᵀ A(q) q̇ (eq. 3.5), computed as Σ ½ v_iᵀ I_i v_i (eq. 3.6) plus the
/// rotor terms ½ G²J_m q̇_i². Uses private scratch only.
pub fn kinetic_energy(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> Result<f64> {
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    check_vector("qd", qd, model.dof())?;
    let s = &mut data.scratch;
    joint_transforms_into(model, q, &mut s.joint_transforms);
    forward_velocities(
        model,
        &s.joint_transforms,
        qd,
        None,
        &SpatialMotion::zeros(),
        &mut s.velocities,
        &mut s.accelerations,
    );
    let links: f64 = (0..model.dof())
        .map(|i| model.inertias[i].kinetic_energy(&s.velocities[i]))
        .sum();
    let rotors: f64 = model
        .joints
        .iter()
        .zip(qd)
        .map(|(j, v)| 0.5 * j.armature * v * v)
        .sum();
    Ok(links + rotors)
}

/// Potential energy U(q) = −Σ m_i p_Ciᵀ g0 (eq. 3.21). Uses private scratch only.
pub fn potential_energy(model: &Model, data: &mut Data, q: &[f64]) -> Result<f64> {
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    let s = &mut data.scratch;
    body_poses_into(model, q, &mut s.joint_transforms, &mut s.body_poses);
    Ok((0..model.dof())
        .map(|i| {
            let pose = &s.body_poses[i];
            let inertia = &model.inertias[i];
            let h_world = pose.rotation * inertia.first_moment + pose.translation * inertia.mass;
            -h_world.dot(&model.gravity_acceleration)
        })
        .sum())
}

//! Kinetic and potential energy.

use crate::error::check_vector;
use crate::kinematics::forward::update_body_poses;
use crate::kinematics::forward_velocities;
use crate::spatial::SpatialMotion;
use crate::{Data, Model, Result};

/// Kinetic energy T = ½ q̇ᵀ A(q) q̇ (eq. 3.5), computed as Σ ½ v_iᵀ I_i v_i (eq. 3.6) plus the
/// rotor terms ½ G²J_m q̇_i².
pub fn kinetic_energy(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> Result<f64> {
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    check_vector("qd", qd, model.dof())?;
    update_body_poses(model, data, q);
    forward_velocities(model, data, qd, None, &SpatialMotion::zeros());
    let links: f64 = (0..model.dof())
        .map(|i| model.inertias[i].kinetic_energy(&data.velocities[i]))
        .sum();
    let rotors: f64 = model
        .joints
        .iter()
        .zip(qd)
        .map(|(j, v)| 0.5 * j.armature * v * v)
        .sum();
    Ok(links + rotors)
}

/// Potential energy U(q) = −Σ m_i p_Ciᵀ g0 (eq. 3.21).
pub fn potential_energy(model: &Model, data: &mut Data, q: &[f64]) -> Result<f64> {
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    update_body_poses(model, data, q);
    Ok((0..model.dof())
        .map(|i| {
            let pose = &data.body_poses[i];
            let inertia = &model.inertias[i];
            let h_world = pose.rotation * inertia.first_moment + pose.translation * inertia.mass;
            -h_world.dot(&model.gravity)
        })
        .sum())
}

//! The gradient of the kinetic energy with respect to the configuration, ∂T/∂q at fixed q̇.
//!
//! With T = ½ q̇ᵀ A(q) q̇ (eq. 3.5), component i is
//!
//! ∂T/∂q_i = ½ q̇ᵀ (∂A/∂q_i) q̇,
//!
//! the term of Lagrange's equations d/dt(∂T/∂q̇) − ∂T/∂q + ∂U/∂q = Γ (eq. 3.3) that is not
//! part of d/dt(A q̇). It is what a symplectic integrator in the momenta p = A q̇ needs
//! (ṗ = ∂T/∂q − g + Γ), and it relates the Christoffel terms to Ȧ:
//! b(q, q̇) = Ȧ q̇ − ∂T/∂q (compare eq. 3.14–3.15).
//!
//! **Recursion (O(n)).** A joint i moves every body of its subtree with the spatial velocity
//! S_i q̇_i, so a motion vector fixed to such a body changes as ∂S_j/∂q_i = S_i × S_j and a body
//! inertia (base frame) as ∂I_b/∂q_i = S_i ×* I_b − I_b S_i ×. Differentiating
//! T = Σ_b ½ v_bᵀ I_b v_b with v_b = Σ_{j ∈ path(b)} S_j q̇_j, the velocity and inertia terms
//! combine into
//!
//! ∂T/∂q_i = −S_iᵀ (v_λ(i) ×* H_i) = −S_iᵀ (v_i ×* H_i),
//!
//! where H_i = Σ_{b ∈ subtree(i)} I_b v_b is the spatial momentum of the subtree of joint i and
//! v_λ(i) the velocity of its parent (the two forms agree because S_iᵀ (S_i ×* f) = 0). One
//! forward pass for the body velocities and one backward pass accumulating H_i give the whole
//! gradient, in each body's own frame. Rotor inertia (½ G²J_m q̇_i²) does not depend on q and
//! adds nothing.

use nalgebra::DVector;

use crate::error::check_vector;
use crate::kinematics::forward::joint_transforms_into;
use crate::kinematics::{forward_velocities, joint_force_component};
use crate::spatial::{SpatialForce, SpatialMotion, Transform};
use crate::{Data, Model, Result};

/// ∂T/∂q (q, q̇) = [½ q̇ᵀ (∂A/∂q_i) q̇]_i (module docs), written to
/// `data.kinetic_energy_gradient`. O(n), no allocation.
pub fn kinetic_energy_gradient<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<&'d DVector<f64>> {
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    check_vector("qd", qd, model.dof())?;
    let Data {
        scratch,
        kinetic_energy_gradient,
        ..
    } = data;
    joint_transforms_into(model, q, &mut scratch.joint_transforms);
    gradient(
        model,
        &scratch.joint_transforms,
        &mut scratch.velocities,
        &mut scratch.accelerations,
        &mut scratch.forces,
        qd,
        kinetic_energy_gradient,
    );
    Ok(&data.kinetic_energy_gradient)
}

/// As [`kinetic_energy_gradient`], at the configuration of the kinematic state
/// (`data.joint_transforms`, left by the last kinematics function that takes q,
/// [`crate::dynamics::mass_matrix`] or [`crate::dynamics::update_joint_space_model`]), without
/// recomputing the joint transforms: for iterations in q̇ at a fixed q, such as the implicit
/// symplectic step. Checks `data` and q̇ only.
pub fn kinetic_energy_gradient_from_kinematics<'d>(
    model: &Model,
    data: &'d mut Data,
    qd: &[f64],
) -> Result<&'d DVector<f64>> {
    model.check_data(data)?;
    check_vector("qd", qd, model.dof())?;
    let Data {
        joint_transforms,
        scratch,
        kinetic_energy_gradient,
        ..
    } = data;
    gradient(
        model,
        joint_transforms,
        &mut scratch.velocities,
        &mut scratch.accelerations,
        &mut scratch.forces,
        qd,
        kinetic_energy_gradient,
    );
    Ok(&data.kinetic_energy_gradient)
}

/// ∂T/∂q from the parent-to-body transforms `transforms` into `out`, with the body velocities
/// (and the unused accelerations of the shared forward pass) and the subtree momenta H_i in the
/// given buffers.
#[inline]
fn gradient(
    model: &Model,
    transforms: &[Transform],
    velocities: &mut [SpatialMotion],
    accelerations: &mut [SpatialMotion],
    momenta: &mut [SpatialForce],
    qd: &[f64],
    out: &mut DVector<f64>,
) {
    forward_velocities(
        model,
        transforms,
        qd,
        None,
        &SpatialMotion::zeros(),
        velocities,
        accelerations,
    );
    for i in 0..model.dof() {
        momenta[i] = model.inertias[i].mul_motion(&velocities[i]);
    }
    for i in (0..model.dof()).rev() {
        let momentum = momenta[i];
        let torque = velocities[i].cross_force(&momentum);
        out[i] = -joint_force_component(&model.joints[i], &torque);
        if let Some(p) = model.parents[i] {
            let carried = transforms[i].act_force(&momentum);
            momenta[p] += carried;
        }
    }
}

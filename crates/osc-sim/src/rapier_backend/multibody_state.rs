//! Joint state (q, q̇) of one multibody in osc's order, written and read through rapier's joint
//! coordinates and generalized velocities (`../shared/notes/crates.md` §2.2), shared by the
//! single-arm [`super::RapierPlant`] and the closed-chain [`super::rig::RapierRig`].

use nalgebra::DVector;
use rapier3d_f64::math::Vector;
use rapier3d_f64::prelude::{Multibody, RigidBodySet};

use super::builder::{MultibodyLayout, missing};
use crate::error::Result;

/// Sets the joint coordinates to `q` and the generalized velocities to `qd` (osc order,
/// lengths checked by the caller), then the link poses (forward kinematics), the rigid bodies'
/// poses and world mass properties, and their velocities (COM Jacobian × q̇, so that collision
/// prediction and the joint solver see consistent body velocities). `displacement` is scratch
/// of length n. Allocates (one generalized-velocity copy); not for the hot path.
pub(crate) fn write_joint_state(
    mb: &mut Multibody,
    bodies: &mut RigidBodySet,
    layout: &MultibodyLayout,
    q: &[f64],
    qd: &[f64],
    displacement: &mut [f64],
) -> Result<()> {
    let n = layout.bodies.len();
    // Coordinates are only writable by increments: first back to exactly 0, then to q
    // (x + (−x) = 0 and 0 + q = q are exact in floating point).
    for i in 0..n {
        let link = mb
            .link(layout.link_ids[i])
            .ok_or_else(|| missing("multibody link"))?;
        displacement[layout.dofs[i]] = -link.joint.coords()[layout.coords[i]];
    }
    mb.apply_displacements(displacement);
    for (&dof, &qi) in layout.dofs.iter().zip(q) {
        displacement[dof] = qi;
    }
    mb.apply_displacements(displacement);
    {
        let mut v = mb.generalized_velocity_mut();
        for (&dof, &qdi) in layout.dofs.iter().zip(qd) {
            v[dof] = qdi;
        }
    }
    mb.forward_kinematics(bodies, false);
    mb.update_rigid_bodies(bodies, true);
    let velocities: DVector<f64> = mb.generalized_velocity().into_owned();
    for i in 0..n {
        let twist = mb.body_jacobian(layout.link_ids[i]) * &velocities;
        if let Some(rb) = bodies.get_mut(layout.bodies[i]) {
            rb.set_linvel(Vector::new(twist[0], twist[1], twist[2]), true);
            rb.set_angvel(Vector::new(twist[3], twist[4], twist[5]), true);
        }
    }
    Ok(())
}

/// Copies q (joint coordinates) and q̇ (generalized velocities, never the lagging rigid-body
/// velocities, GOTCHA 3) out of the multibody, in osc order. No allocation.
pub(crate) fn read_joint_state(
    mb: &Multibody,
    layout: &MultibodyLayout,
    q: &mut [f64],
    qd: &mut [f64],
) -> Result<()> {
    let velocities = mb.generalized_velocity();
    for i in 0..layout.bodies.len() {
        let link = mb
            .link(layout.link_ids[i])
            .ok_or_else(|| missing("multibody link"))?;
        q[i] = link.joint.coords()[layout.coords[i]];
        qd[i] = velocities[layout.dofs[i]];
    }
    Ok(())
}

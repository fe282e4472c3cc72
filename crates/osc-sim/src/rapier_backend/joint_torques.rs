//! Joint torques Γ as equal and opposite actions on the two bodies of every joint
//! (`../shared/notes/crates.md` §2.3).
//!
//! rapier's multibody has no generalized-force input: it maps each link's wrench (force at the
//! COM, torque) to generalized forces with the transposed COM Jacobian, Σᵢ Jᵢᵀ wᵢ (the
//! principle of virtual work, eq. 3.25 of the notes read backwards). A joint torque is
//! therefore applied as an action–reaction pair:
//!
//! * revolute joint j, world axis a: torque Γⱼ a on the child, −Γⱼ a on the parent. A couple
//!   does work only on the relative rotation of the two bodies, so Jᵀ maps it to exactly Γⱼ on
//!   dof j and to zero on every other dof;
//! * prismatic joint j: force Fⱼ a on the child at its COM c_child, and −Fⱼ a on the parent
//!   *at the same point* c_child (force −Fⱼ a at the parent's COM plus the moment
//!   (c_child − c_parent) × (−Fⱼ a)). The two forces must be collinear: opposite forces at the
//!   two different COMs would add a spurious moment on the upstream dofs.
//!
//! The action on the fixed base is dropped (rapier ignores forces on fixed bodies anyway). All
//! joints are first accumulated into one net wrench per body; user forces persist in rapier
//! across steps, so every body's force and torque are reset before the new ones are added.

use nalgebra::Vector3;
use osc_core::Model;
use osc_core::model::JointKind;
use rapier3d_f64::prelude::{Multibody, RigidBodySet};

use super::builder::MultibodyLayout;
use super::conversions::{rotation_from_rapier, vector_from_rapier, vector_to_rapier};

/// Preallocated per-body net wrenches (world frame, about each body's COM).
#[derive(Debug, Clone)]
pub struct JointWrenches {
    forces: Vec<Vector3<f64>>,
    torques: Vec<Vector3<f64>>,
}

impl JointWrenches {
    /// Zero wrenches for `n` bodies.
    pub fn new(n: usize) -> Self {
        Self {
            forces: vec![Vector3::zeros(); n],
            torques: vec![Vector3::zeros(); n],
        }
    }

    /// The net force on body i (world frame, applied at its COM).
    pub fn force(&self, i: usize) -> Vector3<f64> {
        self.forces[i]
    }

    /// The net torque on body i (world frame, about its COM).
    pub fn torque(&self, i: usize) -> Vector3<f64> {
        self.torques[i]
    }

    /// Accumulates the action–reaction pairs of every joint torque `tau` (length n, checked by
    /// the caller) at the multibody's current link poses.
    pub fn compute(
        &mut self,
        model: &Model,
        layout: &MultibodyLayout,
        multibody: &Multibody,
        tau: &[f64],
    ) {
        self.forces.fill(Vector3::zeros());
        self.torques.fill(Vector3::zeros());
        let pose = |i: usize| {
            multibody
                .link(layout.link_ids[i])
                .map(|link| *link.local_to_world())
                .unwrap_or_default()
        };
        for (j, joint) in model.joints().iter().enumerate() {
            let child_pose = pose(j);
            let axis = rotation_from_rapier(child_pose.rotation) * joint.axis.vector();
            let action = axis * tau[j];
            let parent = model.parent(j);
            match joint.kind {
                JointKind::Revolute => {
                    self.torques[j] += action;
                    if let Some(p) = parent {
                        self.torques[p] -= action;
                    }
                }
                JointKind::Prismatic => {
                    self.forces[j] += action;
                    if let Some(p) = parent {
                        let com_child = vector_from_rapier(
                            child_pose.transform_point(vector_to_rapier(&layout.local_coms[j])),
                        );
                        let com_parent = vector_from_rapier(
                            pose(p).transform_point(vector_to_rapier(&layout.local_coms[p])),
                        );
                        self.forces[p] -= action;
                        self.torques[p] -= (com_child - com_parent).cross(&action);
                    }
                }
            }
        }
    }

    /// Replaces the user force and torque of every body by its accumulated wrench.
    pub fn apply(&self, layout: &MultibodyLayout, bodies: &mut RigidBodySet) {
        for (i, handle) in layout.bodies.iter().enumerate() {
            if let Some(rb) = bodies.get_mut(*handle) {
                rb.reset_forces(true);
                rb.reset_torques(true);
                rb.add_force(vector_to_rapier(&self.forces[i]), true);
                rb.add_torque(vector_to_rapier(&self.torques[i]), true);
            }
        }
    }
}

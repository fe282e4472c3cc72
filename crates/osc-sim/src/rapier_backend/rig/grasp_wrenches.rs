//! Grasp wrenches read back from rapier's fixed impulse joints.
//!
//! # What rapier stores (rapier3d-f64 0.36.1, read in the source)
//!
//! A fixed impulse joint between a multibody link (body 1, the arm's grasp link) and a free
//! rigid body (body 2, the object) is solved as six *generic* scalar constraints
//! (`dynamics/solver/joint_constraint/generic_joint_constraint{,_builder}.rs`), rebuilt at the
//! start of **every substep** with their impulse reset to 0 (`lock_jacobians_generic`), never
//! orthogonalised (`ORTHOGONALIZE = false` in `finalize_generic_constraints`). After the last
//! substep of a rapier step, `writeback_impulses` stores each row's impulse λ in
//! `ImpulseJoint::impulses[k]` (`WritebackId::Dof(k)`, k = 0..3 linear, 3..6 angular): the
//! impulse of the **last substep only** (unlike contacts, whose impulses are summed over the
//! substeps, see [`crate::rapier_backend::contact_forces`]).
//!
//! With the joint frames in the world at the start of that substep, F₁ = pose₁ · frame₁ (the
//! arm's grasp frame) and F₂ = pose₂ · frame₂ (the object's grasp placement), rotations q₁, q₂:
//!
//! ```text
//! linear row k:   body 1 receives +λ_k b_k at F₁'s origin, body 2 receives −λ_k b_k at F₂'s
//!                 origin p₂ (lever arm r₂ = p₂ − c₂ in cmat2_basis),  b_k = column k of R(q₁);
//! angular row k:  body 1 receives the torque +λ_k a_k, body 2 −λ_k a_k,
//!                 a_k = column k of  s · D(q₁, q₂)ᵀ,   s = sign(q₁ · q₂),
//!                 D = ½ (v₁ v₂ᵀ + w₁w₂ I − [v₁w₂ + v₂w₁]× + [v₁]×[v₂]×)   (diff_conj1_2)
//! ```
//!
//! (the solver adds +Δλ M⁻¹J₁ to body 1's velocity and −Δλ M⁻¹J₂ to body 2's). For aligned
//! frames D = ½ R(q₁)ᵀ, so a_k = ½ b_k: the angular impulses are **twice** the torque impulse's
//! components in the grasp axes — reading them as moments would be wrong by a factor 2.
//!
//! # The grasp wrench h_i (convention of `osc_core::multi_arm`)
//!
//! The wrench that arm i exerts **on the object**, [f; n] in world axes, moment about the
//! object's grasp point p_i (F₂'s origin after the step):
//!
//! ```text
//! f = −(1/T) Σ_substeps B λ_lin,    n = −(1/T) Σ_substeps (A λ_ang + (p₂ − p_i) × B λ_lin)
//! ```
//!
//! * [`TorqueRefresh::PerSubstep`](crate::rapier_backend::TorqueRefresh): every rapier step is one
//!   substep; B, A, p₂ are taken from the poses before each rapier step (exactly those the
//!   solver used) and the sum runs over the plant step, T = dt: h_i is the **mean wrench over
//!   the plant step**, exact up to rounding (the object's momentum balance in
//!   `tests/rapier_rig.rs` checks it to 1e-9 relative);
//! * [`TorqueRefresh::PerStep`](crate::rapier_backend::TorqueRefresh): only the last substep's
//!   impulse exists; B, A, p₂ are taken from the poses after the step (they differ from the
//!   solver's by one substep of motion, O(ω h)) and T = h = dt / substeps: h_i is the wrench of
//!   the **last substep**.
//!
//! Arm i feels −h_i at its grasp frame (whose origin differs from p_i by the loop-closure error).

use nalgebra::{Matrix3, Vector3, Vector6};
use rapier3d_f64::math::Pose;
use rapier3d_f64::prelude::{ImpulseJointHandle, PhysicsWorld, RigidBodyHandle};

use super::super::builder::missing;
use super::super::conversions::{rotation_from_rapier, vector_from_rapier};
use crate::error::Result;

/// One grasp: the fixed impulse joint, its two bodies and its two local frames.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GraspJoint {
    /// The fixed impulse joint.
    pub joint: ImpulseJointHandle,
    /// Body 1: the rigid body of the arm's grasp link (or the arm's fixed base).
    pub arm_body: RigidBodyHandle,
    /// Body 2: the object.
    pub object: RigidBodyHandle,
    /// The grasp frame in body 1's frame (the model frame's placement on its body).
    pub frame1: Pose,
    /// The grasp placement in the object frame O (`O_T_grasp`).
    pub frame2: Pose,
}

impl GraspJoint {
    /// The two joint frames in the world, F₁ (the arm's grasp frame) and F₂ (the object's
    /// grasp placement), at the rigid bodies' current poses.
    pub fn world_frames(&self, world: &PhysicsWorld) -> Result<(Pose, Pose)> {
        let body = |h: RigidBodyHandle| {
            world
                .bodies
                .get(h)
                .map(|rb| *rb.position())
                .ok_or_else(|| missing("rigid body"))
        };
        Ok((
            body(self.arm_body)? * self.frame1,
            body(self.object)? * self.frame2,
        ))
    }
}

/// The row bases rapier builds for one grasp from the joint frames (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RowBases {
    /// B: column k is the direction of linear row k (world).
    pub linear: Matrix3<f64>,
    /// A: column k is the torque direction of angular row k (world), ½ B for aligned frames.
    pub angular: Matrix3<f64>,
    /// p₂: where the linear rows act on the object (world).
    pub point: Vector3<f64>,
}

impl Default for RowBases {
    fn default() -> Self {
        Self {
            linear: Matrix3::identity(),
            angular: Matrix3::identity() * 0.5,
            point: Vector3::zeros(),
        }
    }
}

impl RowBases {
    /// The bases of rapier's `JointConstraintHelper::new` for frames F₁, F₂.
    pub fn new(f1: &Pose, f2: &Pose) -> Self {
        let (q1, q2) = (f1.rotation, f2.rotation);
        let v1 = Vector3::new(q1.x, q1.y, q1.z);
        let v2 = Vector3::new(q2.x, q2.y, q2.z);
        let (w1, w2) = (q1.w, q2.w);
        let d = (v1 * v2.transpose() + Matrix3::identity() * (w1 * w2)
            - (v1 * w2 + v2 * w1).cross_matrix()
            + v1.cross_matrix() * v2.cross_matrix())
            * 0.5;
        let sign = if q1.dot(q2) >= 0.0 { 1.0 } else { -1.0 };
        Self {
            linear: rotation_from_rapier(q1),
            angular: d.transpose() * sign,
            point: vector_from_rapier(f2.translation),
        }
    }
}

/// Per-grasp sums over a plant step and the grasp wrenches of the last completed step.
#[derive(Debug, Clone)]
pub(crate) struct GraspWrenchReadback {
    /// Σ impulse of force on the object (N·s, world).
    force: Vec<Vector3<f64>>,
    /// Σ angular impulse on the object about the world origin (N·m·s).
    moment: Vec<Vector3<f64>>,
    /// The row bases of the rapier step about to be taken (PerSubstep) or just taken (PerStep).
    pub bases: Vec<RowBases>,
    /// h_i of the last completed step.
    wrenches: Vec<Vector6<f64>>,
}

impl GraspWrenchReadback {
    /// Zero sums and wrenches for `n` grasps.
    pub fn new(n: usize) -> Self {
        Self {
            force: vec![Vector3::zeros(); n],
            moment: vec![Vector3::zeros(); n],
            bases: vec![RowBases::default(); n],
            wrenches: vec![Vector6::zeros(); n],
        }
    }

    /// The grasp wrenches h_i of the last completed step (zero before the first step and after
    /// a state was set).
    pub fn wrenches(&self) -> &[Vector6<f64>] {
        &self.wrenches
    }

    /// Forgets everything (after a state was set by hand).
    pub fn reset(&mut self) {
        self.begin_step();
        self.wrenches.fill(Vector6::zeros());
    }

    /// Zeroes the sums at the start of a plant step.
    pub fn begin_step(&mut self) {
        self.force.fill(Vector3::zeros());
        self.moment.fill(Vector3::zeros());
    }

    /// Stores the row bases of every grasp at the current poses.
    pub fn capture_bases(&mut self, world: &PhysicsWorld, grasps: &[GraspJoint]) -> Result<()> {
        for (bases, grasp) in self.bases.iter_mut().zip(grasps) {
            let (f1, f2) = grasp.world_frames(world)?;
            *bases = RowBases::new(&f1, &f2);
        }
        Ok(())
    }

    /// Adds the impulses that rapier wrote back in its last step, in the captured bases.
    pub fn accumulate(&mut self, world: &PhysicsWorld, grasps: &[GraspJoint]) -> Result<()> {
        for (i, grasp) in grasps.iter().enumerate() {
            let joint = world
                .impulse_joints
                .get(grasp.joint)
                .ok_or_else(|| missing("grasp joint"))?;
            let l = &joint.impulses;
            let linear = Vector3::new(l[0], l[1], l[2]);
            let angular = Vector3::new(l[3], l[4], l[5]);
            let b = &self.bases[i];
            let force = -(b.linear * linear);
            let torque = -(b.angular * angular);
            self.force[i] += force;
            self.moment[i] += torque + b.point.cross(&force);
        }
        Ok(())
    }

    /// Turns the sums into h_i = [f; n] (mean over `duration`, moment about each object grasp
    /// point at the current poses).
    pub fn finish(
        &mut self,
        world: &PhysicsWorld,
        grasps: &[GraspJoint],
        duration: f64,
    ) -> Result<()> {
        for (i, grasp) in grasps.iter().enumerate() {
            let (_, f2) = grasp.world_frames(world)?;
            let p = vector_from_rapier(f2.translation);
            let f = self.force[i] / duration;
            let n = (self.moment[i] - p.cross(&self.force[i])) / duration;
            self.wrenches[i] = Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z);
        }
        Ok(())
    }
}

//! The augmented object of §8.1 (Theorem 3): the object and the N arms seen at the common
//! operational point x,
//!
//! ```text
//! Λ⊕ = Λ_L + Σ Λ_i (eq. 8.8),  μ⊕ = μ_L + Σ μ_i (eq. 8.10),  p⊕ = p_L + Σ p_i (eq. 8.11),
//! Λ⊕ ẍ + μ⊕ + p⊕ = F⊕ = Σ F_i (eq. 8.9, 8.12),  Γ_i = J_iᵀ F_i,
//! ```
//!
//! all in world axes, ẍ = [a; α] the classical linear acceleration of x and the angular
//! acceleration of the object.
//!
//! # Each arm at the operational point
//!
//! Λ_i, μ_i, p_i are those of arm i *unconnected*, for the operational point x (the origin of
//! the object frame O), which is fixed in arm i's grasping body (rigid grasp). The task
//! machinery ([`crate::operational::Task`]) works on the frames of a model, and a rig's arm
//! models are immutable and do not know the object, so no frame sits at x. Instead the task is
//! set at x directly: the point Jacobian of x on the grasping body (the same
//! `fill_point_jacobian` the tasks use) and J̇q̇ of x from the RNEA body velocities and
//! accelerations of [`crate::dynamics::update_joint_space_model`],
//!
//! ```text
//! a_x = a_body + α × r + ω × (ω × r)   (r: x in the body frame, q̈ = 0, gravity removed),
//! ```
//!
//! go to the arm's [`TaskDynamics`] (a full-pose task on the grasp frame, so its unit scaling
//! applies), which computes Λ_i, J̄_i, μ_i = J̄_iᵀ b_i − Λ_i J̇_i q̇_i and p_i = J̄_iᵀ g_i at x.
//! This is exact: the velocity terms of the transport from the grasp frame to x (the
//! ω × (ω × r) and α × r parts of a rigid-body transport of J̇q̇) are inside J̇q̇ of x, so μ_i
//! needs no correction. (Transporting Λ, μ, p of the grasp frame instead would give the same
//! Λ_i = T⁻ᵀ Λ_p T⁻¹ with T = [I −r̂; 0 I], but μ_i would pick up Λ_i (ω × (ω × r)).)
//!
//! Each arm's quantities come out in its base axes and are rotated to world axes with
//! R6 = diag(R, R), R = world_R_base: Λ ← R6 Λ R6ᵀ, μ ← R6 μ, p ← R6 p, J ← R6 J (the base is
//! fixed, so no velocity term appears; the arm's model has the world gravity in base axes).
//!
//! # The object state
//!
//! The object pose world_T_O = world_T_base_0 · base_T_grasp_0(q_0) · (O_T_grasp_0)⁻¹ and its
//! velocity [v; ω] = J_0 q̇_0 come from the first arm (on a closed rig every arm gives the same).
//! The grasp points p_i = world_T_O · O_T_grasp_i are taken from the object geometry.

use nalgebra::{Matrix3, Matrix6, Matrix6xX, Vector3, Vector6};

use super::load::{load_bias_forces, load_inertia_at_point};
use super::rig::{MultiArmRig, RigData};
use crate::dynamics::update_joint_space_model;
use crate::error::check_vector;
use crate::kinematics::jacobian::fill_point_jacobian;
use crate::operational::selection::SelectionMatrices;
use crate::operational::{InversionPolicy, Task, TaskDynamics, TaskSelection};
use crate::spatial::Transform;
use crate::{OscError, Result};

/// One arm of the augmented object: its task dynamics at x and those quantities in world axes.
#[derive(Debug, Clone)]
struct ArmAtPoint {
    dynamics: TaskDynamics,
    /// (O_T_grasp)⁻¹: the object frame in the grasp frame.
    grasp_to_object: Transform,
    body: usize,
    jacobian_base: Matrix6xX<f64>,
    jacobian: Matrix6xX<f64>,
    inertia: Matrix6<f64>,
    coriolis_centrifugal: Vector6<f64>,
    gravity: Vector6<f64>,
    grasp_point: Vector3<f64>,
}

/// The augmented-object model of a [`MultiArmRig`] (module docs). Built once with
/// [`AugmentedObject::new`]; [`AugmentedObject::update`] recomputes it at a rig state without
/// allocating.
#[derive(Debug, Clone)]
pub struct AugmentedObject {
    arms: Vec<ArmAtPoint>,
    pose: Transform,
    twist: Vector6<f64>,
    load_inertia: Matrix6<f64>,
    load_coriolis_centrifugal: Vector6<f64>,
    load_gravity: Vector6<f64>,
    inertia: Matrix6<f64>,
    coriolis_centrifugal: Vector6<f64>,
    gravity: Vector6<f64>,
}

/// R6 M R6ᵀ for R6 = diag(R, R).
fn rotate_inertia(r: &Matrix3<f64>, m: &Matrix6<f64>) -> Matrix6<f64> {
    let mut r6 = Matrix6::zeros();
    r6.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    r6.fixed_view_mut::<3, 3>(3, 3).copy_from(r);
    r6 * m * r6.transpose()
}

/// R6 v.
pub(crate) fn rotate_wrench(r: &Matrix3<f64>, v: &Vector6<f64>) -> Vector6<f64> {
    let a = r * v.fixed_rows::<3>(0);
    let b = r * v.fixed_rows::<3>(3);
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

impl AugmentedObject {
    /// The workspace for `rig`, with the default [`InversionPolicy`] for each arm's Λ_i.
    ///
    /// Errors: [`OscError::InvalidModel`] if a grasp frame is attached to an arm's fixed base
    /// (it cannot hold a moving object).
    pub fn new(rig: &MultiArmRig) -> Result<Self> {
        Self::with_policy(rig, InversionPolicy::default())
    }

    /// The same with another inversion policy for each arm's Λ_i.
    pub fn with_policy(rig: &MultiArmRig, policy: InversionPolicy) -> Result<Self> {
        let mut arms = Vec::with_capacity(rig.arm_count());
        for (i, arm) in rig.arms().iter().enumerate() {
            let frame = arm.model.frame(arm.grasp_frame)?;
            let Some(body) = frame.body else {
                return Err(OscError::InvalidModel(format!(
                    "rig arm {i}: grasp frame `{}` is attached to the fixed base",
                    frame.name
                )));
            };
            let task = Task {
                frame: arm.grasp_frame,
                selection: TaskSelection::Pose,
            };
            let n = arm.model.dof();
            arms.push(ArmAtPoint {
                dynamics: TaskDynamics::new(&arm.model, task)?.with_policy(policy)?,
                grasp_to_object: arm.object_to_grasp.inverse(),
                body,
                jacobian_base: Matrix6xX::zeros(n),
                jacobian: Matrix6xX::zeros(n),
                inertia: Matrix6::zeros(),
                coriolis_centrifugal: Vector6::zeros(),
                gravity: Vector6::zeros(),
                grasp_point: Vector3::zeros(),
            });
        }
        Ok(Self {
            arms,
            pose: Transform::identity(),
            twist: Vector6::zeros(),
            load_inertia: Matrix6::zeros(),
            load_coriolis_centrifugal: Vector6::zeros(),
            load_gravity: Vector6::zeros(),
            inertia: Matrix6::zeros(),
            coriolis_centrifugal: Vector6::zeros(),
            gravity: Vector6::zeros(),
        })
    }

    /// Number of arms N.
    pub fn arm_count(&self) -> usize {
        self.arms.len()
    }

    fn check(&self, rig: &MultiArmRig, data: &RigData) -> Result<()> {
        if rig.arm_count() != self.arms.len() || data.arms.len() != self.arms.len() {
            return Err(OscError::DimensionMismatch {
                argument: "rig arms",
                expected: self.arms.len(),
                actual: rig.arm_count().min(data.arms.len()),
            });
        }
        Ok(())
    }

    /// Recomputes the model at the rig state (q, q̇) (stacked in the rig's order): each arm's
    /// joint-space model ([`update_joint_space_model`] into `data.arms[i]`), its Λ_i, μ_i,
    /// p_i and J_i at x in world axes, the object pose and velocity, Λ_L, μ_L, p_L and the sums
    /// Λ⊕, μ⊕, p⊕. No allocation.
    ///
    /// Errors: wrong sizes or non-finite input, a singular A_i, or (with
    /// [`InversionPolicy::Exact`]) a singular Λ_i⁻¹.
    pub fn update(
        &mut self,
        rig: &MultiArmRig,
        data: &mut RigData,
        q: &[f64],
        qd: &[f64],
    ) -> Result<()> {
        self.check(rig, data)?;
        check_vector("q", q, rig.dof())?;
        check_vector("qd", qd, rig.dof())?;
        for (i, arm) in self.arms.iter_mut().enumerate() {
            let spec = rig.arm(i);
            let model = &spec.model;
            let d = &mut data.arms[i];
            let range = rig.joint_range(i);
            update_joint_space_model(model, d, &q[range.clone()], &qd[range])?;
            // x in base coordinates and in the grasping body's frame.
            let base_t_x = d.frame_poses[spec.grasp_frame.0].compose(&arm.grasp_to_object);
            let x = base_t_x.translation;
            let body_pose = &d.body_poses[arm.body];
            let r = body_pose.inverse_transform_point(&x);
            fill_point_jacobian(
                model,
                &d.body_poses,
                Some(arm.body),
                &x,
                arm.jacobian_base.as_mut_slice(),
            );
            // J̇q̇ of x (classical acceleration at q̈ = 0; the RNEA pass carries −g).
            let v = &d.joint_space.velocities[arm.body];
            let a = &d.joint_space.accelerations[arm.body];
            let rot = &body_pose.rotation;
            let a_linear = a.linear + rot.tr_mul(&model.gravity_acceleration());
            let v_point = v.linear + v.angular.cross(&r);
            let a_point = a_linear + a.angular.cross(&r) + v.angular.cross(&v_point);
            let lin = rot * a_point;
            let ang = rot * a.angular;
            let bias = Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z);
            arm.dynamics.update_with_pose_jacobian(
                model,
                d,
                arm.jacobian_base.as_slice(),
                &bias,
            )?;
            let rb = &spec.base.rotation;
            let mut lambda = Matrix6::zeros();
            lambda.copy_from(&arm.dynamics.inertia());
            arm.inertia = rotate_inertia(rb, &lambda);
            let mu: Vector6<f64> =
                Vector6::from_column_slice(arm.dynamics.coriolis_centrifugal_force().as_slice());
            let p: Vector6<f64> =
                Vector6::from_column_slice(arm.dynamics.gravity_force().as_slice());
            arm.coriolis_centrifugal = rotate_wrench(rb, &mu);
            arm.gravity = rotate_wrench(rb, &p);
            for c in 0..model.dof() {
                let col: Vector6<f64> = arm.jacobian_base.fixed_view::<6, 1>(0, c).into_owned();
                arm.jacobian
                    .fixed_view_mut::<6, 1>(0, c)
                    .copy_from(&rotate_wrench(rb, &col));
            }
            if i == 0 {
                self.pose = spec.base.compose(&base_t_x);
                let qd0 = &qd[rig.joint_range(0)];
                let mut twist = Vector6::zeros();
                for (c, qdc) in qd0.iter().enumerate() {
                    twist += arm.jacobian.fixed_view::<6, 1>(0, c) * *qdc;
                }
                self.twist = twist;
            }
        }
        for (i, arm) in self.arms.iter_mut().enumerate() {
            arm.grasp_point = self
                .pose
                .transform_point(&rig.arm(i).object_to_grasp.translation);
        }
        // The load at x (eq. 8.4 in world axes, μ_L, p_L).
        let inertia = &rig.object().inertia;
        let ro = &self.pose.rotation;
        self.load_inertia = load_inertia_at_point(inertia, ro);
        let r = ro * inertia.com();
        let i_com = ro * inertia.inertia_com() * ro.transpose();
        let omega = Vector3::new(self.twist[3], self.twist[4], self.twist[5]);
        let (mu_l, p_l) = load_bias_forces(
            inertia.mass,
            &i_com,
            &r,
            &omega,
            &rig.gravity_acceleration(),
        );
        self.load_coriolis_centrifugal = mu_l;
        self.load_gravity = p_l;
        self.inertia = self.load_inertia;
        self.coriolis_centrifugal = mu_l;
        self.gravity = p_l;
        for arm in &self.arms {
            self.inertia += arm.inertia;
            self.coriolis_centrifugal += arm.coriolis_centrifugal;
            self.gravity += arm.gravity;
        }
        Ok(())
    }

    /// Λ⊕ = Λ_L + Σ Λ_i (eq. 8.8, 8.16), world axes, [v; ω] of x.
    pub fn inertia(&self) -> &Matrix6<f64> {
        &self.inertia
    }

    /// μ⊕ = μ_L + Σ μ_i (eq. 8.10).
    pub fn coriolis_centrifugal_force(&self) -> &Vector6<f64> {
        &self.coriolis_centrifugal
    }

    /// p⊕ = p_L + Σ p_i (eq. 8.11).
    pub fn gravity_force(&self) -> &Vector6<f64> {
        &self.gravity
    }

    /// Λ_L(0) of the object at x in world axes (eq. 8.4).
    pub fn load_inertia(&self) -> &Matrix6<f64> {
        &self.load_inertia
    }

    /// μ_L of the object (the ω × I ω terms, [`super::load`]).
    pub fn load_coriolis_centrifugal_force(&self) -> &Vector6<f64> {
        &self.load_coriolis_centrifugal
    }

    /// p_L of the object (gravity).
    pub fn load_gravity_force(&self) -> &Vector6<f64> {
        &self.load_gravity
    }

    /// Λ_i of arm `i` alone at x, world axes.
    pub fn arm_inertia(&self, i: usize) -> &Matrix6<f64> {
        &self.arms[i].inertia
    }

    /// μ_i of arm `i` at x, world axes.
    pub fn arm_coriolis_centrifugal_force(&self, i: usize) -> &Vector6<f64> {
        &self.arms[i].coriolis_centrifugal
    }

    /// p_i of arm `i` at x, world axes.
    pub fn arm_gravity_force(&self, i: usize) -> &Vector6<f64> {
        &self.arms[i].gravity
    }

    /// J_i: arm `i`'s Jacobian of x (6 × n_i, rows [v; ω] in world axes).
    pub fn arm_jacobian(&self, i: usize) -> &Matrix6xX<f64> {
        &self.arms[i].jacobian
    }

    /// Arm `i`'s task dynamics at x, in its **base** axes (J̄_i, Nᵀ, conditioning).
    pub fn arm_dynamics(&self, i: usize) -> &TaskDynamics {
        &self.arms[i].dynamics
    }

    /// The grasp point p_i (origin of arm `i`'s grasp frame) in the world.
    pub fn grasp_point(&self, i: usize) -> &Vector3<f64> {
        &self.arms[i].grasp_point
    }

    /// world_T_O, the object pose (from the first arm).
    pub fn pose(&self) -> &Transform {
        &self.pose
    }

    /// The object velocity [v; ω] at x, world axes (J_0 q̇_0).
    pub fn twist(&self) -> &Vector6<f64> {
        &self.twist
    }

    /// F⊕ = Λ⊕ F* + μ⊕ + p⊕ (eq. 8.13 with perfect estimates): the resultant wrench at x that
    /// makes the augmented object a unit mass, unit inertia I ẍ = F* (eq. 8.14).
    pub fn decoupling_force(&self, f_star: &Vector6<f64>) -> Vector6<f64> {
        self.inertia * f_star + self.coriolis_centrifugal + self.gravity
    }

    /// Motion/force control of the augmented object against the environment (§4.4.3 on the
    /// augmented object, eq. 4.50–4.52 with Λ⊕, μ⊕, p⊕):
    ///
    /// ```text
    /// F⊕ = Λ⊕ Ω F*_motion + μ⊕ + p⊕ + Λ⊕ Ω̄ F*_force + Ω̄ F_feedforward,
    /// ```
    ///
    /// Ω, Ω̄ from [`SelectionMatrices`] in world axes; F*_force is the force loop's input (e.g.
    /// −k_f (F_s − F_d) − k_vf Ḟ_s) and F_feedforward the desired contact wrench F_d.
    pub fn motion_force_decoupling_force(
        &self,
        selection: &SelectionMatrices,
        f_star_motion: &Vector6<f64>,
        f_star_force: &Vector6<f64>,
        force_feedforward: &Vector6<f64>,
    ) -> Vector6<f64> {
        self.inertia * (selection.motion_part(f_star_motion) + selection.force_part(f_star_force))
            + self.coriolis_centrifugal
            + self.gravity
            + selection.force_part(force_feedforward)
    }

    /// Γ_i = J_iᵀ F (eq. 8.12 onwards) for an operational force `force` of arm `i` at x (world
    /// axes), written to `out` (n_i).
    pub fn arm_torque(&self, i: usize, force: &Vector6<f64>, out: &mut [f64]) -> Result<()> {
        let j = &self.arms[i].jacobian;
        crate::error::check_len("out", out, j.ncols())?;
        for (c, o) in out.iter_mut().enumerate() {
            *o = j.fixed_view::<6, 1>(0, c).dot(force);
        }
        Ok(())
    }
}

//! [`RapierRig`]: a closed-chain multi-arm rig (ch. 8, `osc_core::multi_arm`) on rapier.
//!
//! * every arm is a reduced-coordinate multibody built by the single-arm builder
//!   ([`super::builder`]) with its fixed base placed at `world_T_base`;
//! * the object is a free dynamic rigid body whose body frame **is** the object frame O, with
//!   the rig object's mass, COM and inertia (given in O);
//! * every grasp is a fixed impulse joint between the rigid body of the arm's grasp link (frame 1
//!   = the grasp frame's placement on that body) and the object (frame 2 = `O_T_grasp`), so the
//!   loop closes where `osc_core::multi_arm` says it does;
//! * joint torques go through the single-arm action–reaction wrenches
//!   ([`super::joint_torques`]), the state through the same functions as the single-arm plant;
//! * the grasp wrenches h_i are read back from the joints' impulses ([`grasp_wrenches`]);
//! * [`open_loop`]: a recorded open-loop run ([`ObjectTrajectory`]), to compare with another
//!   simulator of the same rig.
//!
//! rapier's joints are velocity-level constraints with a position correction (ERP ≈ 1 per
//! substep for the default joint softness), solved by projected Gauss–Seidel
//! ([`DEFAULT_PGS_ITERATIONS`] sweeps per substep): the loop does not close exactly. The
//! loop-closure error ([`RapierRig::loop_closure_error`]) measured in `tests/rapier_rig.rs`
//! over 3 s of motion at 1 kHz: two PUMAs and a box ≤ 5.2e-6 m / 1.5e-5 rad with 4 substeps,
//! ≤ 8.3e-7 m / 2.4e-6 rad with 10; three PUMAs and a plate ≤ 9.7e-5 m / 2.2e-4 rad (falling
//! limp) and ≤ 1.8e-6 m (shaken while held) with 4 substeps, ≤ 1.0e-5 m with 10.
//!
//! Actuation is ideal (the joints receive exactly the commanded torques); there are no
//! colliders (no contact, no self-collision). rapier allocates inside its step (its
//! multibody LU and constraint buffers), so a step is not allocation-free (the rig's own
//! per-step bookkeeping uses preallocated buffers only; not separated by a counting-allocator
//! test, since rapier's allocations would dominate it).

pub mod grasp_wrenches;
pub mod open_loop;

use nalgebra::{Vector3, Vector6};
use osc_core::multi_arm::MultiArmRig;
use osc_core::spatial::Transform;
use rapier3d_f64::prelude::{FixedJointBuilder, PhysicsWorld, RigidBodyBuilder, RigidBodyHandle};

use super::builder::{MultibodyLayout, insert_model, mass_properties, missing, prepare_multibody};
use super::conversions::{
    transform_from_rapier, transform_to_rapier, vector_from_rapier, vector_to_rapier,
};
use super::joint_torques::JointWrenches;
use super::multibody_state::{read_joint_state, write_joint_state};
use super::plant::{RapierOptions, TorqueRefresh, check_options, configure_steps, multibody_of};
use crate::error::{Result, SimError, check_vector};
use grasp_wrenches::{GraspJoint, GraspWrenchReadback};
pub use open_loop::{ObjectTrajectory, TrajectoryDifference};

/// rapier's PGS iterations per substep used by a new [`RapierRig`]: 16, not rapier's default 1.
/// Measured at 1 kHz × 4 (`tests/rapier_rig.rs`): with one Gauss–Seidel sweep per substep the
/// 18 grasp rows of three PUMAs holding a plate at rest (gravity-compensating torques) blow up
/// within 0.3 s (grasp forces of 1e6 N, the plate drifting 0.4 m); with 4 sweeps the rig holds
/// still but blows up after about 1.2 s of motion (joint rates of 100 rad/s, the loop open by
/// mm); with 16 sweeps it stays closed to about 2e-6 m over 3 s of motion.
pub const DEFAULT_PGS_ITERATIONS: usize = 16;

/// The loop-closure error of one grasp: the distance between the arm's grasp frame and the
/// object's grasp placement `world_T_O · O_T_grasp`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoopClosureError {
    /// |p_arm − p_object| (m).
    pub position: f64,
    /// The angle of R_armᵀ R_object (rad).
    pub orientation: f64,
}

impl LoopClosureError {
    /// The entry-wise maximum of two errors.
    pub fn max(self, other: Self) -> Self {
        Self {
            position: self.position.max(other.position),
            orientation: self.orientation.max(other.orientation),
        }
    }
}

/// One arm in the rapier world.
#[derive(Debug, Clone)]
struct ArmSlot {
    layout: MultibodyLayout,
    wrenches: JointWrenches,
    displacement: Vec<f64>,
}

/// A [`MultiArmRig`] simulated by rapier: N multibody arms, a free object, N fixed grasp joints.
pub struct RapierRig {
    rig: MultiArmRig,
    options: RapierOptions,
    world: PhysicsWorld,
    arms: Vec<ArmSlot>,
    object: RigidBodyHandle,
    grasps: Vec<GraspJoint>,
    readback: GraspWrenchReadback,
    q: Vec<f64>,
    qd: Vec<f64>,
    backup_q: Vec<f64>,
    backup_qd: Vec<f64>,
    backup_object: (Transform, Vector3<f64>, Vector3<f64>),
    start_time: f64,
    step_count: u64,
}

impl std::fmt::Debug for RapierRig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RapierRig")
            .field("arms", &self.rig.arm_count())
            .field("options", &self.options)
            .field("time", &self.time())
            .field("q", &self.q)
            .finish_non_exhaustive()
    }
}

/// The angle θ of the rotation R (rad), accurate for small angles: with s = vee(R − Rᵀ),
/// sin θ = |s| / 2 and cos θ = (tr R − 1) / 2, so θ = atan2(|s|, tr R − 1).
pub(crate) fn rotation_angle(r: &nalgebra::Matrix3<f64>) -> f64 {
    let s = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    s.norm().atan2(r.trace() - 1.0)
}

impl RapierRig {
    /// Builds `rig` in a new rapier world (gravity: the rig's world gravity), stepped by
    /// `options.dt` in `options.substeps` substeps (`options.torque_refresh`,
    /// `options.model_damping` and `options.build` as for [`super::RapierPlant`]), in the state
    /// ([`RapierRig::set_state`]) `q0` at rest, t = 0.
    ///
    /// Errors: bad `dt`/`substeps`, `q0` of the wrong length or non-finite, an arm that
    /// rapier cannot build.
    pub fn new(rig: &MultiArmRig, options: RapierOptions, q0: &[f64]) -> Result<Self> {
        check_options(&options)?;
        check_vector("q0", q0, rig.dof())?;
        let mut world = PhysicsWorld::new();
        world.gravity = vector_to_rapier(&rig.gravity_acceleration());
        configure_steps(&mut world, &options);
        world.integration_parameters.num_internal_pgs_iterations = DEFAULT_PGS_ITERATIONS;
        let mut arms = Vec::with_capacity(rig.arm_count());
        for arm in rig.arms() {
            let mut layout = insert_model(&arm.model, &mut world, &options.build)?;
            prepare_multibody(
                &arm.model,
                &mut world,
                &mut layout,
                &arm.base,
                options.model_damping,
            )?;
            let n = arm.model.dof();
            arms.push(ArmSlot {
                layout,
                wrenches: JointWrenches::new(n),
                displacement: vec![0.0; n],
            });
        }
        let inertia = &rig.object().inertia;
        let object = world.insert_body(
            RigidBodyBuilder::dynamic()
                .additional_mass_properties(mass_properties(
                    inertia.mass,
                    &inertia.com(),
                    &inertia.inertia_com(),
                ))
                .can_sleep(false),
        );
        {
            let PhysicsWorld {
                bodies, colliders, ..
            } = &mut world;
            bodies
                .get_mut(object)
                .ok_or_else(|| missing("object body"))?
                .recompute_mass_properties_from_colliders(colliders);
        }
        let mut grasps = Vec::with_capacity(rig.arm_count());
        for (arm, slot) in rig.arms().iter().zip(&arms) {
            let frame = arm.model.frame(arm.grasp_frame)?;
            let arm_body = match frame.body {
                Some(b) => slot.layout.bodies[b],
                None => slot.layout.base,
            };
            let frame1 = transform_to_rapier(&frame.placement);
            let frame2 = transform_to_rapier(&arm.object_to_grasp);
            let joint = world.insert_impulse_joint(
                arm_body,
                object,
                FixedJointBuilder::new()
                    .local_frame1(frame1)
                    .local_frame2(frame2)
                    .build(),
            );
            grasps.push(GraspJoint {
                joint,
                arm_body,
                object,
                frame1,
                frame2,
            });
        }
        let dof = rig.dof();
        let mut sim = Self {
            rig: rig.clone(),
            options,
            world,
            arms,
            object,
            readback: GraspWrenchReadback::new(grasps.len()),
            grasps,
            q: vec![0.0; dof],
            qd: vec![0.0; dof],
            backup_q: vec![0.0; dof],
            backup_qd: vec![0.0; dof],
            backup_object: (Transform::identity(), Vector3::zeros(), Vector3::zeros()),
            start_time: 0.0,
            step_count: 0,
        };
        sim.set_state(q0, &vec![0.0; dof])?;
        Ok(sim)
    }

    /// The simulated rig.
    pub fn rig(&self) -> &MultiArmRig {
        &self.rig
    }

    /// The options the rig was built with.
    pub fn options(&self) -> &RapierOptions {
        &self.options
    }

    /// Step length dt (s).
    pub fn dt(&self) -> f64 {
        self.options.dt
    }

    /// Simulated time t = t₀ + s dt (s steps since the last [`RapierRig::set_state`]).
    pub fn time(&self) -> f64 {
        self.start_time + self.step_count as f64 * self.options.dt
    }

    /// The stacked joint positions q (rig order, [`MultiArmRig::joint_range`]).
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// The stacked joint velocities q̇ (rapier's generalized velocities).
    pub fn qd(&self) -> &[f64] {
        &self.qd
    }

    /// Arm i's q.
    pub fn arm_q(&self, i: usize) -> &[f64] {
        &self.q[self.rig.joint_range(i)]
    }

    /// Arm i's q̇.
    pub fn arm_qd(&self, i: usize) -> &[f64] {
        &self.qd[self.rig.joint_range(i)]
    }

    fn object_body(&self) -> Result<&rapier3d_f64::prelude::RigidBody> {
        self.world
            .bodies
            .get(self.object)
            .ok_or_else(|| missing("object body"))
    }

    /// The object's pose world_T_O (rapier's body frame of the object is O).
    pub fn object_pose(&self) -> Result<Transform> {
        Ok(transform_from_rapier(self.object_body()?.position()))
    }

    /// The object's twist [v; ω] in world axes, v the velocity of O's origin (the operational
    /// point; rapier's `linvel` is the COM's: v = v_c + ω × (x − c)).
    pub fn object_twist(&self) -> Result<Vector6<f64>> {
        let rb = self.object_body()?;
        let pose = transform_from_rapier(rb.position());
        let c = pose.transform_point(&self.rig.object().inertia.com());
        let w = vector_from_rapier(rb.angvel());
        let v = vector_from_rapier(rb.linvel()) + w.cross(&(pose.translation - c));
        Ok(Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z))
    }

    /// The grasp wrenches h_i of the last step: what arm i exerts **on the object**, [f; n] in
    /// world axes, moment about the object's grasp point p_i (conventions of
    /// `osc_core::multi_arm`; how they are read from rapier: [`grasp_wrenches`]). Zero before
    /// the first step and after [`RapierRig::set_state`].
    pub fn grasp_wrenches(&self) -> &[Vector6<f64>] {
        self.readback.wrenches()
    }

    /// The world pose of arm i's grasp frame (rapier's body pose × the frame's placement).
    pub fn arm_grasp_pose(&self, i: usize) -> Result<Transform> {
        let (f1, _) = self.grasp(i)?.world_frames(&self.world)?;
        Ok(transform_from_rapier(&f1))
    }

    /// The world pose of the object's grasp placement for arm i, world_T_O · O_T_grasp_i.
    pub fn object_grasp_pose(&self, i: usize) -> Result<Transform> {
        let (_, f2) = self.grasp(i)?.world_frames(&self.world)?;
        Ok(transform_from_rapier(&f2))
    }

    fn grasp(&self, i: usize) -> Result<&GraspJoint> {
        self.grasps
            .get(i)
            .ok_or_else(|| SimError::InvalidParameter {
                name: "arm",
                reason: format!("the rig has {} arms, got index {i}", self.grasps.len()),
            })
    }

    /// The loop-closure error of grasp i at the current poses.
    pub fn loop_closure_error(&self, i: usize) -> Result<LoopClosureError> {
        let (f1, f2) = self.grasp(i)?.world_frames(&self.world)?;
        let (t1, t2) = (transform_from_rapier(&f1), transform_from_rapier(&f2));
        Ok(LoopClosureError {
            position: (t1.translation - t2.translation).norm(),
            orientation: rotation_angle(&(t1.rotation.transpose() * t2.rotation)),
        })
    }

    /// The largest loop-closure error over the grasps (position and orientation separately).
    pub fn max_loop_closure_error(&self) -> Result<LoopClosureError> {
        (0..self.grasps.len()).try_fold(LoopClosureError::default(), |acc, i| {
            Ok(acc.max(self.loop_closure_error(i)?))
        })
    }

    /// Sets the arms' state (stacked q, q̇) and the object's state from arm 0's grasp:
    /// world_T_O = world_T_grasp₀ · O_T_grasp₀⁻¹ and the object moving rigidly with that grasp
    /// frame. The other arms' grasps are not corrected: for an inconsistent q the fixed joints
    /// pull the loop closed during the next steps ([`RapierRig::loop_closure_error`] tells how
    /// far it is). Keeps the time; the step count restarts; the grasp wrenches are reset.
    pub fn set_state(&mut self, q: &[f64], qd: &[f64]) -> Result<()> {
        let dof = self.rig.dof();
        check_vector("q", q, dof)?;
        check_vector("qd", qd, dof)?;
        self.start_time = self.time();
        self.step_count = 0;
        self.write_arms(q, qd)?;
        let grasp = self.grasps[0];
        let arm_rb = self
            .world
            .bodies
            .get(grasp.arm_body)
            .ok_or_else(|| missing("rigid body"))?;
        let arm_pose = transform_from_rapier(arm_rb.position());
        let arm_com = vector_from_rapier(arm_rb.center_of_mass());
        let (v_com, w) = if arm_rb.is_dynamic() {
            (
                vector_from_rapier(arm_rb.linvel()),
                vector_from_rapier(arm_rb.angvel()),
            )
        } else {
            (Vector3::zeros(), Vector3::zeros())
        };
        let grasp_world = arm_pose * transform_from_rapier(&grasp.frame1);
        let pose = grasp_world * self.rig.arm(0).object_to_grasp.inverse();
        let c = pose.transform_point(&self.rig.object().inertia.com());
        // The object's COM moves with the grasp link: v_c = v_link_com + ω × (c − c_link).
        let v = v_com + w.cross(&(c - arm_com));
        self.write_object(&pose, &v, &w)?;
        self.read_state()?;
        self.readback.reset();
        Ok(())
    }

    fn write_arms(&mut self, q: &[f64], qd: &[f64]) -> Result<()> {
        let PhysicsWorld {
            bodies,
            multibody_joints,
            ..
        } = &mut self.world;
        for (i, slot) in self.arms.iter_mut().enumerate() {
            let range = self.rig.joint_range(i);
            let (mb, _) = multibody_joints
                .get_mut(slot.layout.joints[0])
                .ok_or_else(|| missing("multibody"))?;
            write_joint_state(
                mb,
                bodies,
                &slot.layout,
                &q[range.clone()],
                &qd[range],
                &mut slot.displacement,
            )?;
        }
        Ok(())
    }

    /// Object pose world_T_O and COM velocity v_c, angular velocity ω.
    fn write_object(
        &mut self,
        pose: &Transform,
        v_com: &Vector3<f64>,
        w: &Vector3<f64>,
    ) -> Result<()> {
        let rb = self
            .world
            .bodies
            .get_mut(self.object)
            .ok_or_else(|| missing("object body"))?;
        rb.set_position(transform_to_rapier(pose), true);
        rb.set_linvel(vector_to_rapier(v_com), true);
        rb.set_angvel(vector_to_rapier(w), true);
        Ok(())
    }

    fn read_state(&mut self) -> Result<()> {
        for (i, slot) in self.arms.iter().enumerate() {
            let range = self.rig.joint_range(i);
            let mb = multibody_of(&self.world, &slot.layout)?;
            let (q, qd) = (&mut self.q[range.clone()], &mut self.qd[range]);
            read_joint_state(mb, &slot.layout, q, qd)?;
        }
        Ok(())
    }

    /// Applies the joint torques `tau` (stacked) and the object wrench at the current poses.
    fn apply_actions(&mut self, tau: &[f64], object_wrench: &Vector6<f64>) -> Result<()> {
        for (i, (arm, slot)) in self.rig.arms().iter().zip(&mut self.arms).enumerate() {
            let mb = multibody_of(&self.world, &slot.layout)?;
            slot.wrenches
                .compute(&arm.model, &slot.layout, mb, &tau[self.rig.joint_range(i)]);
            slot.wrenches.apply(&slot.layout, &mut self.world.bodies);
        }
        let rb = self
            .world
            .bodies
            .get_mut(self.object)
            .ok_or_else(|| missing("object body"))?;
        let x = vector_from_rapier(rb.position().translation);
        let c = vector_from_rapier(rb.center_of_mass());
        let f = object_wrench.fixed_rows::<3>(0).into_owned();
        // [f; n] with n about x → force f at the COM and the torque n + (x − c) × f.
        let n = object_wrench.fixed_rows::<3>(3) + (x - c).cross(&f);
        rb.reset_forces(true);
        rb.reset_torques(true);
        rb.add_force(vector_to_rapier(&f), true);
        rb.add_torque(vector_to_rapier(&n), true);
        Ok(())
    }

    /// Advances by dt with the stacked joint torques `tau` (rig order, held over the step) and
    /// an optional wrench on the object ([f; n] in world axes, moment about O's origin, held in
    /// world axes), gravity on everything. Afterwards [`RapierRig::grasp_wrenches`] holds the
    /// step's grasp wrenches. If the state becomes non-finite, the state from before the step
    /// is restored and [`SimError::Diverged`] returned.
    pub fn step(&mut self, tau: &[f64], object_wrench: Option<&Vector6<f64>>) -> Result<()> {
        check_vector("tau", tau, self.rig.dof())?;
        let wrench = object_wrench.copied().unwrap_or_else(Vector6::zeros);
        check_vector("object_wrench", wrench.as_slice(), 6)?;
        self.backup_q.copy_from_slice(&self.q);
        self.backup_qd.copy_from_slice(&self.qd);
        {
            let rb = self.object_body()?;
            self.backup_object = (
                transform_from_rapier(rb.position()),
                vector_from_rapier(rb.linvel()),
                vector_from_rapier(rb.angvel()),
            );
        }
        self.readback.begin_step();
        match self.options.torque_refresh {
            TorqueRefresh::PerStep => {
                self.apply_actions(tau, &wrench)?;
                self.world.step();
                self.readback.capture_bases(&self.world, &self.grasps)?;
                self.readback.accumulate(&self.world, &self.grasps)?;
            }
            TorqueRefresh::PerSubstep => {
                for _ in 0..self.options.substeps {
                    self.apply_actions(tau, &wrench)?;
                    self.readback.capture_bases(&self.world, &self.grasps)?;
                    self.world.step();
                    self.readback.accumulate(&self.world, &self.grasps)?;
                }
            }
        }
        self.read_state()?;
        let duration = match self.options.torque_refresh {
            TorqueRefresh::PerStep => self.options.dt / self.options.substeps as f64,
            TorqueRefresh::PerSubstep => self.options.dt,
        };
        let bad = self
            .q
            .iter()
            .position(|v| !v.is_finite())
            .map(|j| ("q", j))
            .or_else(|| {
                self.qd
                    .iter()
                    .position(|v| !v.is_finite())
                    .map(|j| ("qd", j))
            });
        let object_bad = {
            let rb = self.object_body()?;
            let p = rb.position().translation;
            !(p.is_finite() && rb.linvel().is_finite() && rb.angvel().is_finite())
        };
        if bad.is_some() || object_bad {
            let time = self.time();
            let (quantity, joint) = bad.unwrap_or(("object", 0));
            let (q, qd) = (self.backup_q.clone(), self.backup_qd.clone());
            let (pose, v, w) = self.backup_object;
            self.write_arms(&q, &qd)?;
            self.write_object(&pose, &v, &w)?;
            self.read_state()?;
            self.readback.reset();
            return Err(SimError::Diverged {
                time,
                quantity,
                joint,
            });
        }
        self.readback.finish(&self.world, &self.grasps, duration)?;
        self.step_count += 1;
        Ok(())
    }

    /// The rapier world (read-only: changing it breaks the rig's invariants).
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// rapier's projected Gauss–Seidel iterations per substep
    /// (`IntegrationParameters::num_internal_pgs_iterations`).
    pub fn pgs_iterations(&self) -> usize {
        self.world
            .integration_parameters
            .num_internal_pgs_iterations
    }

    /// Sets rapier's PGS iterations per substep (≥ 1; [`DEFAULT_PGS_ITERATIONS`] by default).
    pub fn set_pgs_iterations(&mut self, iterations: usize) -> Result<()> {
        if iterations == 0 {
            return Err(SimError::InvalidParameter {
                name: "pgs_iterations",
                reason: "must be at least 1".into(),
            });
        }
        self.world
            .integration_parameters
            .num_internal_pgs_iterations = iterations;
        Ok(())
    }

    /// The object's rigid body.
    pub fn object_handle(&self) -> RigidBodyHandle {
        self.object
    }
}

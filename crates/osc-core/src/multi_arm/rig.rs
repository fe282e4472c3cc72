//! The description of a multi-arm rig (ch. 8): arms placed in a world frame, each holding one
//! rigid object at a grasp frame. Conventions in the [module docs](super).

use std::ops::Range;

use nalgebra::Vector3;

use crate::controller::ControlledSystem;
use crate::error::check_vector;
use crate::kinematics::frame_pose;
use crate::spatial::{SpatialInertia, Transform};
use crate::{Data, FrameId, Model, OscError, Result};

/// One arm of a rig.
#[derive(Debug, Clone, PartialEq)]
pub struct RigArm {
    /// The arm's model, with gravity expressed in its base frame (set by [`MultiArmRig::new`]).
    pub model: Model,
    /// `world_T_base`: the arm's base frame in the world.
    pub base: Transform,
    /// The frame of the arm's model that holds the object (e.g. the flange or a tool frame).
    pub grasp_frame: FrameId,
    /// `O_T_grasp`: the pose of that grasp frame in the object frame O.
    pub object_to_grasp: Transform,
}

/// The rigid object the arms hold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigObject {
    /// Spatial inertia of the object, expressed in its frame O (whose origin is the operational
    /// point x).
    pub inertia: SpatialInertia,
}

/// N arms rigidly grasping one rigid object (ch. 8). Immutable, like [`Model`]; the per-cycle
/// state lives in [`RigData`].
#[derive(Debug, Clone, PartialEq)]
pub struct MultiArmRig {
    arms: Vec<RigArm>,
    object: RigObject,
    gravity_acceleration: Vector3<f64>,
    offsets: Vec<usize>,
}

impl MultiArmRig {
    /// A rig from its arms, object and the world gravity acceleration g0 (m/s², world axes).
    ///
    /// Each arm's model is given g0 rotated into its base frame, `Rᵀ_base g0`, whatever gravity
    /// it had.
    ///
    /// Errors: [`OscError::InvalidModel`] for no arm, an arm without joints, a grasp frame that
    /// the arm's model does not have, non-finite or non-orthonormal transforms, a non-finite
    /// gravity, or an object with non-positive mass.
    pub fn new(
        arms: Vec<RigArm>,
        object: RigObject,
        gravity_acceleration: Vector3<f64>,
    ) -> Result<Self> {
        if arms.is_empty() {
            return Err(OscError::InvalidModel(
                "a rig needs at least one arm".into(),
            ));
        }
        if gravity_acceleration.iter().any(|v| !v.is_finite()) {
            return Err(OscError::InvalidModel(
                "non-finite rig gravity acceleration".into(),
            ));
        }
        let mass = object.inertia.mass;
        if !(mass.is_finite() && mass > 0.0) {
            return Err(OscError::InvalidModel(format!(
                "the rig's object must have a positive finite mass, got {mass}"
            )));
        }
        let mut offsets = Vec::with_capacity(arms.len() + 1);
        offsets.push(0);
        let mut placed = Vec::with_capacity(arms.len());
        for (i, arm) in arms.into_iter().enumerate() {
            if arm.model.dof() == 0 {
                return Err(OscError::InvalidModel(format!("rig arm {i} has no joints")));
            }
            arm.model.frame(arm.grasp_frame).map_err(|_| {
                OscError::InvalidModel(format!(
                    "rig arm {i} ({}): grasp frame {} is not a frame of the model",
                    arm.model.name(),
                    arm.grasp_frame.0
                ))
            })?;
            check_transform(i, "base", &arm.base)?;
            check_transform(i, "object_to_grasp", &arm.object_to_grasp)?;
            let gravity_in_base = arm.base.rotation.transpose() * gravity_acceleration;
            let model = arm.model.with_gravity_acceleration(gravity_in_base)?;
            offsets.push(offsets[i] + model.dof());
            placed.push(RigArm { model, ..arm });
        }
        Ok(Self {
            arms: placed,
            object,
            gravity_acceleration,
            offsets,
        })
    }

    /// A rig whose loops close at the stacked configuration `q` with the object frame at
    /// `world_to_object` (world_T_O): each arm's `object_to_grasp` is replaced by
    /// `world_T_O⁻¹ · world_T_base · base_T_grasp(q_i)`, so `q` and that object pose are a
    /// consistent state of the closed chain.
    ///
    /// Errors: those of [`MultiArmRig::new`]; [`OscError::DimensionMismatch`] /
    /// [`OscError::InvalidArgument`] for a `q` of the wrong length or with non-finite entries;
    /// [`OscError::InvalidArgument`] for a non-rigid `world_to_object`.
    pub fn from_configuration(
        arms: Vec<RigArm>,
        object: RigObject,
        gravity_acceleration: Vector3<f64>,
        q: &[f64],
        world_to_object: &Transform,
    ) -> Result<Self> {
        let mut rig = Self::new(arms, object, gravity_acceleration)?;
        check_vector("q", q, rig.dof())?;
        check_transform(0, "world_to_object", world_to_object).map_err(|_| {
            OscError::InvalidArgument {
                argument: "world_to_object",
                reason: "not a finite rigid transform".into(),
            }
        })?;
        let object_inverse = world_to_object.inverse();
        let mut poses = vec![Transform::identity(); rig.arm_count()];
        rig.grasp_poses(&mut rig.create_data(), q, &mut poses)?;
        for (arm, pose) in rig.arms.iter_mut().zip(&poses) {
            arm.object_to_grasp = object_inverse * *pose;
        }
        Ok(rig)
    }

    /// world_T_grasp of every arm at the stacked configuration `q` (into `out`, one per arm):
    /// `world_T_base · base_T_grasp(q_i)`. No allocation.
    ///
    /// Errors: [`OscError::DimensionMismatch`] / [`OscError::InvalidArgument`] for a `q` of the
    /// wrong length or with non-finite entries, [`OscError::InvalidArgument`] for an `out`
    /// without one entry per arm; [`OscError::WorkspaceMismatch`] for a
    /// workspace of another rig.
    pub fn grasp_poses(&self, data: &mut RigData, q: &[f64], out: &mut [Transform]) -> Result<()> {
        check_vector("q", q, self.dof())?;
        if out.len() != self.arms.len() || data.arms.len() != self.arms.len() {
            return Err(OscError::InvalidArgument {
                argument: "out",
                reason: format!(
                    "expected one pose and one workspace per arm ({}), got {} and {}",
                    self.arms.len(),
                    out.len(),
                    data.arms.len()
                ),
            });
        }
        for (i, (arm, pose)) in self.arms.iter().zip(out.iter_mut()).enumerate() {
            let local = frame_pose(
                &arm.model,
                &mut data.arms[i],
                &q[self.joint_range(i)],
                arm.grasp_frame,
            )?;
            *pose = arm.base * local;
        }
        Ok(())
    }

    /// The largest loop-closure error at the stacked configuration `q` and object pose
    /// `world_to_object`: (position error in m, orientation error in rad) over the arms, between
    /// each arm's grasp frame and its placement `world_T_O · O_T_grasp` on the object. `poses`
    /// (one per arm) receives the arms' grasp poses. No allocation.
    pub fn closure_error(
        &self,
        data: &mut RigData,
        q: &[f64],
        world_to_object: &Transform,
        poses: &mut [Transform],
    ) -> Result<(f64, f64)> {
        self.grasp_poses(data, q, poses)?;
        let mut worst = (0.0_f64, 0.0_f64);
        for (arm, pose) in self.arms.iter().zip(poses.iter()) {
            let target = *world_to_object * arm.object_to_grasp;
            let dp = (pose.translation - target.translation).norm();
            let r = target.rotation.transpose() * pose.rotation;
            let sin = 0.5
                * Vector3::new(
                    r[(2, 1)] - r[(1, 2)],
                    r[(0, 2)] - r[(2, 0)],
                    r[(1, 0)] - r[(0, 1)],
                )
                .norm();
            let angle = sin.atan2(0.5 * (r.trace() - 1.0));
            worst = (worst.0.max(dp), worst.1.max(angle));
        }
        Ok(worst)
    }

    /// The arms, in the rig's order.
    pub fn arms(&self) -> &[RigArm] {
        &self.arms
    }

    /// Arm `i`.
    pub fn arm(&self, i: usize) -> &RigArm {
        &self.arms[i]
    }

    /// Number of arms N.
    pub fn arm_count(&self) -> usize {
        self.arms.len()
    }

    /// The held object.
    pub fn object(&self) -> &RigObject {
        &self.object
    }

    /// World gravity acceleration g0 (world axes).
    pub fn gravity_acceleration(&self) -> Vector3<f64> {
        self.gravity_acceleration
    }

    /// Total number of joints, Σ nᵢ.
    pub fn dof(&self) -> usize {
        // `offsets` has N + 1 entries (N ≥ 1), the last being Σ nᵢ.
        self.offsets.last().copied().unwrap_or(0)
    }

    /// Where arm `i`'s joints sit in the rig's stacked q, q̇ and Γ.
    pub fn joint_range(&self, i: usize) -> Range<usize> {
        self.offsets[i]..self.offsets[i + 1]
    }

    /// A new workspace for this rig.
    pub fn create_data(&self) -> RigData {
        RigData {
            arms: self.arms.iter().map(|a| a.model.create_data()).collect(),
        }
    }
}

fn check_transform(arm: usize, what: &str, x: &Transform) -> Result<()> {
    let finite = x
        .rotation
        .iter()
        .chain(x.translation.iter())
        .all(|v| v.is_finite());
    let orthonormal = (x.rotation.transpose() * x.rotation - nalgebra::Matrix3::identity())
        .abs()
        .max()
        < 1e-9
        && x.rotation.determinant() > 0.0;
    if finite && orthonormal {
        Ok(())
    } else {
        Err(OscError::InvalidModel(format!(
            "rig arm {arm}: `{what}` is not a finite rigid transform"
        )))
    }
}

/// The per-cycle workspace of a [`MultiArmRig`]: one [`Data`] per arm, in the rig's order.
#[derive(Debug, Clone)]
pub struct RigData {
    /// Arm i's workspace.
    pub arms: Vec<Data>,
}

impl ControlledSystem for MultiArmRig {
    type Workspace = RigData;
    fn dof(&self) -> usize {
        MultiArmRig::dof(self)
    }
    fn create_workspace(&self) -> RigData {
        self.create_data()
    }
}

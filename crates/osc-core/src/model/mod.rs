//! §1.2 of the notes: the robot model.
//!
//! A [`Model`] is immutable: the kinematic tree (one degree of freedom per joint, revolute or
//! prismatic, ε_i of eq. 1.9), the inertia of every link, rotor inertias, limits, named frames
//! (operational points, T_n(n+1) of eq. 1.12) and gravity. A [`Data`] is the preallocated
//! workspace that every per-cycle algorithm writes into (Pinocchio's Model/Data split).
//!
//! Builders: [`ModelBuilder`] (programmatic), [`dh::DhRow`] tables (modified Denavit–Hartenberg,
//! eq. 1.8) and [`urdf`] files.

mod builder;
mod data;
pub mod dh;
mod joint;
mod sin_cos;
mod support;
pub mod urdf;

pub use builder::{MAX_INERTIA_ENTRY, MAX_LINK_MASS, MAX_PLACEMENT_OFFSET, ModelBuilder};
pub use data::Data;
pub(crate) use data::Scratch;
pub use joint::{Joint, JointAxis, JointKind, JointLimits};
pub(crate) use sin_cos::sin_cos;

use nalgebra::Vector3;

use crate::spatial::{SpatialInertia, Transform};
use crate::{OscError, Result};

/// The gravity acceleration g0 used by default: (0, 0, −9.81) m/s², as in Pinocchio and
/// Corke's toolbox.
pub const DEFAULT_GRAVITY_ACCELERATION: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

/// Index of a named frame of a [`Model`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FrameId(pub usize);

/// A named frame rigidly attached to a body (or to the fixed base).
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub name: String,
    /// The body the frame is attached to: `Some(i)` for the body moved by joint i, `None` for
    /// the fixed base.
    pub body: Option<usize>,
    /// Placement of the frame in the body frame.
    pub placement: Transform,
}

/// An immutable kinematic tree of rigid bodies with one-dof joints.
///
/// Joint i moves body i; its parent body is `parents[i]` (`None`: the fixed base) and always has
/// a smaller index, so a forward loop visits parents before children. Body i's frame is the
/// frame of joint i: `T_parent,i(q_i) = placement_i · X_J(q_i)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub(crate) name: String,
    pub(crate) joints: Vec<Joint>,
    pub(crate) parents: Vec<Option<usize>>,
    pub(crate) inertias: Vec<SpatialInertia>,
    pub(crate) frames: Vec<Frame>,
    pub(crate) gravity_acceleration: Vector3<f64>,
    /// The bodies on the path from the base to each body, in increasing order, itself included.
    pub(crate) supports: support::Supports,
    /// What a loader changed or interpreted on the way (see [`Model::warnings`]).
    pub(crate) warnings: Vec<String>,
}

impl Model {
    /// Robot name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// What the loader changed or interpreted while building the model, one sentence each:
    /// an inertia tensor repaired from a rounding-level violation, a `<mimic>` joint loaded as
    /// an independent joint (see [`urdf`]). Empty for a model taken exactly as written.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Number of degrees of freedom n (= number of joints = length of q).
    #[inline]
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joints, in the order of q.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Joint names, in the order of q.
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.joints.iter().map(|j| j.name.as_str())
    }

    /// Parent body of body i (`None`: the fixed base).
    #[inline]
    pub fn parent(&self, i: usize) -> Option<usize> {
        self.parents[i]
    }

    /// Parent of every body.
    pub fn parents(&self) -> &[Option<usize>] {
        &self.parents
    }

    /// Bodies from the base to body i (i included), in increasing order.
    pub fn support(&self, i: usize) -> &[usize] {
        self.supports.of(i)
    }

    /// True when body `ancestor` is on the path from the base to body `body` (or is `body`).
    #[inline]
    pub fn is_ancestor(&self, ancestor: usize, body: usize) -> bool {
        self.supports.of(body).binary_search(&ancestor).is_ok()
    }

    /// Inertia of body i in its own frame (including merged fixed children).
    pub fn inertia(&self, i: usize) -> &SpatialInertia {
        &self.inertias[i]
    }

    /// All body inertias.
    pub fn inertias(&self) -> &[SpatialInertia] {
        &self.inertias
    }

    /// Named frames.
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// Frame by id.
    pub fn frame(&self, id: FrameId) -> Result<&Frame> {
        self.frames.get(id.0).ok_or(OscError::IndexOutOfRange {
            kind: "frame",
            index: id.0,
            len: self.frames.len(),
        })
    }

    /// The id of the frame called `name`.
    pub fn frame_id(&self, name: &str) -> Result<FrameId> {
        self.frames
            .iter()
            .position(|f| f.name == name)
            .map(FrameId)
            .ok_or_else(|| OscError::UnknownFrame(name.to_string()))
    }

    /// Frame names, in id order.
    pub fn frame_names(&self) -> impl Iterator<Item = &str> {
        self.frames.iter().map(|f| f.name.as_str())
    }

    /// Gravity acceleration vector in the base frame.
    #[inline]
    pub fn gravity_acceleration(&self) -> Vector3<f64> {
        self.gravity_acceleration
    }

    /// A copy of this model with another gravity acceleration g0 (base frame, m/s²).
    pub fn with_gravity_acceleration(mut self, gravity: Vector3<f64>) -> Result<Self> {
        if gravity.iter().any(|v| !v.is_finite()) {
            return Err(OscError::InvalidModel(
                "non-finite gravity acceleration".into(),
            ));
        }
        self.gravity_acceleration = gravity;
        Ok(self)
    }

    /// Rotor inertias reflected to the link side (G² J_m per joint), added to A_ii.
    pub fn armature(&self) -> impl Iterator<Item = f64> + '_ {
        self.joints.iter().map(|j| j.armature)
    }

    /// Total mass of the moving bodies.
    pub fn total_mass(&self) -> f64 {
        self.inertias.iter().map(|i| i.mass).sum()
    }

    /// A new workspace for this model.
    pub fn create_data(&self) -> Data {
        Data::new(self)
    }

    /// A copy of the model with every link's inertial parameters transformed by `f`
    /// (used to build perturbed models for estimates Â, b̂, ĝ).
    pub fn map_inertias(
        &self,
        mut f: impl FnMut(usize, &SpatialInertia) -> SpatialInertia,
    ) -> Model {
        let mut m = self.clone();
        for (i, inertia) in m.inertias.iter_mut().enumerate() {
            *inertia = f(i, inertia);
        }
        m
    }

    /// Checks that `data` was created for a model of this size.
    #[inline]
    pub(crate) fn check_data(&self, data: &Data) -> Result<()> {
        if data.dof != self.dof() || data.frame_poses.len() != self.frames.len() {
            return Err(OscError::WorkspaceMismatch {
                model_dof: self.dof(),
                data_dof: data.dof,
            });
        }
        Ok(())
    }
}

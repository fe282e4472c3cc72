use std::collections::HashSet;

use nalgebra::Vector3;

use super::{DEFAULT_GRAVITY_ACCELERATION, Frame, Joint, JointAxis, JointKind, JointLimits, Model};
use crate::spatial::{SpatialInertia, Transform};
use crate::{OscError, Result};

/// The largest link mass a model may have (kg). Heavier links are a units or typing error
/// (`mass="1e308"` would make A(q) overflow and every other link's inertia vanish in it).
pub const MAX_LINK_MASS: f64 = 1e9;

/// The largest coordinate of a joint or frame placement (m): a larger offset is a units or
/// typing error, and offsets near f64's range (1e308) make A(q) overflow to infinity.
pub const MAX_PLACEMENT_OFFSET: f64 = 1e6;

/// The largest entry of a body's rotational inertia about its frame origin (kg·m²) and of its
/// first moment (kg·m): a link of [`MAX_LINK_MASS`] with its centre of mass
/// [`MAX_PLACEMENT_OFFSET`] away.
pub const MAX_INERTIA_ENTRY: f64 = MAX_LINK_MASS * MAX_PLACEMENT_OFFSET * MAX_PLACEMENT_OFFSET;
const MAX_FIRST_MOMENT_ENTRY: f64 = MAX_LINK_MASS * MAX_PLACEMENT_OFFSET;

/// Builds a [`Model`] joint by joint.
///
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use osc_core::model::{JointKind, ModelBuilder};
/// use osc_core::spatial::{SpatialInertia, Transform};
///
/// let rod = SpatialInertia::from_com(1.0, Vector3::new(0.5, 0.0, 0.0),
///     Matrix3::from_diagonal(&Vector3::new(0.0, 1.0 / 12.0, 1.0 / 12.0))).unwrap();
/// let mut b = ModelBuilder::new("pendulum");
/// let j = b.add_joint("shoulder", JointKind::Revolute, None, Transform::identity(),
///     Vector3::z(), rod).unwrap();
/// b.add_frame("tip", Some(j), Transform::from_translation(Vector3::new(1.0, 0.0, 0.0))).unwrap();
/// let model = b.build().unwrap();
/// assert_eq!(model.dof(), 1);
/// ```
#[derive(Debug, Clone)]
pub struct ModelBuilder {
    name: String,
    joints: Vec<Joint>,
    parents: Vec<Option<usize>>,
    inertias: Vec<SpatialInertia>,
    frames: Vec<Frame>,
    gravity_acceleration: Vector3<f64>,
    warnings: Vec<String>,
    /// The names used so far (duplicate checks in O(1): a 10⁴-link chain loads in linear time).
    joint_names: HashSet<String>,
    frame_names: HashSet<String>,
}

impl ModelBuilder {
    /// An empty model with default gravity (0, 0, −9.81) m/s² and no frames.
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            joints: Vec::new(),
            parents: Vec::new(),
            inertias: Vec::new(),
            frames: Vec::new(),
            gravity_acceleration: DEFAULT_GRAVITY_ACCELERATION,
            warnings: Vec::new(),
            joint_names: HashSet::new(),
            frame_names: HashSet::new(),
        }
    }

    /// Adds a joint moving a new body with inertia `inertia` (in the joint frame) and returns the
    /// body index. `parent` must be an already added body (or `None` for the base).
    pub fn add_joint(
        &mut self,
        name: impl Into<String>,
        kind: JointKind,
        parent: Option<usize>,
        placement: Transform,
        axis: Vector3<f64>,
        inertia: SpatialInertia,
    ) -> Result<usize> {
        let name = name.into();
        if let Some(p) = parent {
            if p >= self.joints.len() {
                return Err(OscError::InvalidModel(format!(
                    "joint `{name}`: parent body {p} does not exist yet"
                )));
            }
        }
        if self.joint_names.contains(&name) {
            return Err(OscError::InvalidModel(format!(
                "duplicate joint name `{name}`"
            )));
        }
        let axis = JointAxis::from_vector(axis).ok_or_else(|| {
            OscError::InvalidModel(format!("joint `{name}`: zero or non-finite axis"))
        })?;
        check_transform(&name, &placement)?;
        self.joint_names.insert(name.clone());
        self.joints.push(Joint {
            name,
            kind,
            axis,
            placement,
            limits: JointLimits::default(),
            armature: 0.0,
            damping: 0.0,
            friction: 0.0,
        });
        self.parents.push(parent);
        self.inertias.push(inertia);
        Ok(self.joints.len() - 1)
    }

    /// Sets the limits of joint `joint`.
    pub fn set_limits(&mut self, joint: usize, limits: JointLimits) -> Result<()> {
        let j = self.joint_mut(joint)?;
        if limits.lower.is_nan() || limits.upper.is_nan() || limits.lower > limits.upper {
            return Err(OscError::InvalidModel(format!(
                "joint `{}`: lower limit {} above upper limit {}",
                j.name, limits.lower, limits.upper
            )));
        }
        if !(limits.velocity >= 0.0) || !(limits.effort >= 0.0) {
            return Err(OscError::InvalidModel(format!(
                "joint `{}`: negative velocity or effort limit",
                j.name
            )));
        }
        j.limits = limits;
        Ok(())
    }

    /// Sets the link-side rotor inertia (G² J_m) of joint `joint`.
    pub fn set_armature(&mut self, joint: usize, armature: f64) -> Result<()> {
        if !(armature >= 0.0) || !armature.is_finite() {
            return Err(OscError::InvalidModel(format!(
                "armature {armature} must be finite and ≥ 0"
            )));
        }
        self.joint_mut(joint)?.armature = armature;
        Ok(())
    }

    /// Sets the link-side rotor inertia from motor inertia J_m and gear ratio G: G² J_m.
    pub fn set_rotor(&mut self, joint: usize, rotor_inertia: f64, gear_ratio: f64) -> Result<()> {
        self.set_armature(joint, gear_ratio * gear_ratio * rotor_inertia)
    }

    /// Sets viscous and Coulomb friction (link side) of joint `joint` (used by simulators).
    pub fn set_friction(&mut self, joint: usize, damping: f64, friction: f64) -> Result<()> {
        if !(damping >= 0.0) || !(friction >= 0.0) || !damping.is_finite() || !friction.is_finite()
        {
            return Err(OscError::InvalidModel(
                "friction coefficients must be finite and ≥ 0".into(),
            ));
        }
        let j = self.joint_mut(joint)?;
        j.damping = damping;
        j.friction = friction;
        Ok(())
    }

    /// Adds inertia to an existing body (e.g. a link merged through a fixed joint).
    pub fn add_inertia(&mut self, body: usize, inertia: SpatialInertia) -> Result<()> {
        let len = self.inertias.len();
        let target = self
            .inertias
            .get_mut(body)
            .ok_or(OscError::IndexOutOfRange {
                kind: "body",
                index: body,
                len,
            })?;
        *target += inertia;
        Ok(())
    }

    /// Adds a named frame rigidly attached to `body` (`None`: the base).
    pub fn add_frame(
        &mut self,
        name: impl Into<String>,
        body: Option<usize>,
        placement: Transform,
    ) -> Result<()> {
        let name = name.into();
        if let Some(b) = body {
            if b >= self.joints.len() {
                return Err(OscError::InvalidModel(format!(
                    "frame `{name}`: body {b} does not exist"
                )));
            }
        }
        if self.frame_names.contains(&name) {
            return Err(OscError::InvalidModel(format!(
                "duplicate frame name `{name}`"
            )));
        }
        check_transform(&name, &placement)?;
        self.frame_names.insert(name.clone());
        self.frames.push(Frame {
            name,
            body,
            placement,
        });
        Ok(())
    }

    /// Sets the gravity acceleration g0 (base frame, m/s²).
    pub fn set_gravity_acceleration(&mut self, gravity: Vector3<f64>) -> Result<()> {
        if gravity.iter().any(|v| !v.is_finite()) {
            return Err(OscError::InvalidModel(
                "non-finite gravity acceleration".into(),
            ));
        }
        self.gravity_acceleration = gravity;
        Ok(())
    }

    /// Number of bodies added so far.
    pub fn body_count(&self) -> usize {
        self.joints.len()
    }

    /// Finishes the model.
    pub fn build(self) -> Result<Model> {
        let supports = super::support::Supports::new(&self.parents);
        for (inertia, joint) in self.inertias.iter().zip(&self.joints) {
            let ok = inertia.mass.is_finite()
                && inertia.mass >= 0.0
                && inertia.first_moment.iter().all(|v| v.is_finite())
                && inertia.inertia_origin.iter().all(|v| v.is_finite());
            if !ok {
                return Err(OscError::InvalidModel(format!(
                    "body moved by joint `{}`: negative or non-finite inertia",
                    joint.name
                )));
            }
            let plausible = inertia.mass <= MAX_LINK_MASS
                && inertia.first_moment.amax() <= MAX_FIRST_MOMENT_ENTRY
                && inertia.inertia_origin.amax() <= MAX_INERTIA_ENTRY;
            if !plausible {
                return Err(OscError::InvalidModel(format!(
                    "body moved by joint `{}`: inertia out of range (mass {:e} kg, at most \
                     {MAX_LINK_MASS:e} kg; inertia entries at most {MAX_INERTIA_ENTRY:e} kg·m²)",
                    joint.name, inertia.mass
                )));
            }
        }
        Ok(Model {
            name: self.name,
            joints: self.joints,
            parents: self.parents,
            inertias: self.inertias,
            frames: self.frames,
            gravity_acceleration: self.gravity_acceleration,
            supports,
            warnings: self.warnings,
        })
    }

    /// Records what a loader changed or interpreted (reported by [`Model::warnings`]).
    pub fn add_warning(&mut self, warning: impl Into<String>) -> &mut Self {
        self.warnings.push(warning.into());
        self
    }

    fn joint_mut(&mut self, joint: usize) -> Result<&mut Joint> {
        let len = self.joints.len();
        self.joints.get_mut(joint).ok_or(OscError::IndexOutOfRange {
            kind: "joint",
            index: joint,
            len,
        })
    }
}

fn check_transform(name: &str, t: &Transform) -> Result<()> {
    let finite = t
        .rotation
        .iter()
        .chain(t.translation.iter())
        .all(|v| v.is_finite());
    let orthonormal = (t.rotation.transpose() * t.rotation - nalgebra::Matrix3::identity()).amax()
        < 1e-9
        && (t.rotation.determinant() - 1.0).abs() < 1e-9;
    if !finite || !orthonormal {
        return Err(OscError::InvalidModel(format!(
            "`{name}`: placement is not a rigid transformation"
        )));
    }
    let offset = t.translation.amax();
    if offset > MAX_PLACEMENT_OFFSET {
        return Err(OscError::InvalidModel(format!(
            "`{name}`: placement offset {offset:e} m is out of range (at most \
             {MAX_PLACEMENT_OFFSET:e} m)"
        )));
    }
    Ok(())
}

//! `osc_core::Model` → rapier reduced-coordinate multibody (recipe of
//! `../shared/notes/crates.md` §2.1 and §2.9, written for a `Model` instead of a URDF file).
//!
//! # Frames and coordinates
//!
//! osc's body i frame is joint i's frame: `T_parent,i(q) = placement_i · X_J(q_i)` with
//! `X_J = Rot(axis, q)` (revolute) or `Trans(axis · q)` (prismatic), the axis given in the joint
//! frame (`Joint::transform`). A rapier multibody joint moves along or about the **local X**
//! axis of its joint frames: `body_to_parent = frame1 · X_rapier(c) · frame2⁻¹`, with
//! `X_rapier = Rx(c[3])` (revolute) or `Tx(c[0])` (prismatic), `c = MultibodyJoint::coords()`.
//! With `B` a rotation taking +X onto the osc axis (B x̂ = a), the choice
//!
//! * `frame1 = placement_i · B` (in the parent body frame),
//! * `frame2 = B` (in the child body frame, no translation),
//!
//! gives `body_to_parent = placement_i · B Rx(c) Bᵀ = placement_i · Rot(a, c)`, and likewise
//! `placement_i · Trans(a c)` for a prismatic joint. Hence
//!
//! * the rapier link frame (the pose of the rigid body) **is** osc's body frame,
//! * `q_i = coords()[3]` for a revolute joint and `coords()[0]` for a prismatic one, same sign,
//!   no offset, angles accumulated (not wrapped), exactly as osc's q,
//! * the body's COM and inertia are given to rapier in that same frame, unchanged.
//!
//! The same `B` on both sides matters: a frame2 that differs from frame1's rotation by a twist
//! about the axis would make the rest pose differ from osc's by that twist.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use osc_core::Model;
use osc_core::model::JointKind;
use osc_core::spatial::Transform;
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::prelude::{
    GenericJointBuilder, JointAxesMask, JointAxis, MassProperties, MultibodyJointHandle,
    PhysicsWorld, RigidBodyBuilder, RigidBodyHandle,
};

use super::conversions::{rotation_to_rapier, transform_to_rapier, vector_to_rapier};
use crate::error::Result;
use osc_core::OscError;

/// Principal moments below this fraction of the largest one are raised to it (only when the
/// largest is non-zero). rapier stores the *inverse* principal inertia, maps a zero moment to a
/// zero inverse, and then inverts the world-frame inverse inertia by cofactors: one zero moment
/// (a slender rod) makes that determinant zero and rapier silently drops the *whole* rotational
/// inertia of the link. The floor keeps the inverse finite; the round trip through the inverse
/// then costs about `ε / ratio` ≈ 2e-10 relative accuracy on the other moments.
pub const PRINCIPAL_INERTIA_FLOOR_RATIO: f64 = 1e-6;

/// Build-time options of the multibody.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BuildOptions {
    /// Give rapier the model's position limits (`Joint::limits.lower/upper`, when both are
    /// finite) as rapier joint limits (velocity-level constraints). Default `false`: the model
    /// dynamics without stops, as in osc-core's ABA; the simulator's own spring–damper stops can
    /// then be added as torques.
    pub joint_limits: bool,
}

/// Where every osc body and joint ended up in the rapier world.
#[derive(Debug, Clone)]
pub struct MultibodyLayout {
    /// The fixed base (root link 0 of the multibody).
    pub base: RigidBodyHandle,
    /// Rigid body of osc body i.
    pub bodies: Vec<RigidBodyHandle>,
    /// Multibody joint of osc joint i (rapier uses the child body's handle as joint handle).
    pub joints: Vec<MultibodyJointHandle>,
    /// rapier link id of osc body i inside the multibody.
    pub link_ids: Vec<usize>,
    /// Index of joint i's degree of freedom in rapier's generalized coordinates (its
    /// `assembly_id`), valid once the free root has been collapsed.
    pub dofs: Vec<usize>,
    /// Which entry of `MultibodyJoint::coords()` holds q_i: 3 (angular X) for a revolute joint,
    /// 0 (linear X) for a prismatic one.
    pub coords: Vec<usize>,
    /// Centre of mass of body i in its own frame, exactly as given to rapier.
    pub local_coms: Vec<Vector3<f64>>,
}

/// The rotation B taking +X onto the unit axis `axis` (the minimal-arc rotation, as rapier's own
/// `GenericJoint::complete_ang_frame`).
fn axis_basis(axis: &Vector3<f64>) -> Rotation {
    Rotation::from_rotation_arc(Vector::X, vector_to_rapier(axis))
}

/// Mass properties of one body for rapier: mass, COM and the principal frame of the inertia
/// tensor about the COM (both in the body frame), from a nalgebra symmetric eigendecomposition.
pub(crate) fn mass_properties(
    mass: f64,
    com: &Vector3<f64>,
    inertia_com: &Matrix3<f64>,
) -> MassProperties {
    let sym = (inertia_com + inertia_com.transpose()) * 0.5;
    let eigen = SymmetricEigen::new(sym);
    let mut axes = eigen.eigenvectors;
    if axes.determinant() < 0.0 {
        axes.column_mut(2).neg_mut(); // a rotation, not a reflection
    }
    let largest = eigen.eigenvalues.max();
    let moments = eigen.eigenvalues.map(|m| {
        if largest > 0.0 {
            m.max(largest * PRINCIPAL_INERTIA_FLOOR_RATIO)
        } else {
            0.0
        }
    });
    MassProperties::with_principal_inertia_frame(
        vector_to_rapier(com),
        mass,
        vector_to_rapier(&moments),
        rotation_to_rapier(&axes),
    )
}

/// Inserts the fixed base and one dynamic rigid body (no collider, `can_sleep(false)`) and one
/// multibody joint per osc joint into `world`, in q order (parents before children).
///
/// The returned layout's `dofs` are only meaningful after the multibody's free root has been
/// collapsed (see [`super::plant::RapierPlant`]); this function leaves `dofs` empty.
pub fn insert_model(
    model: &Model,
    world: &mut PhysicsWorld,
    options: &BuildOptions,
) -> Result<MultibodyLayout> {
    let n = model.dof();
    if n == 0 {
        return Err(
            OscError::InvalidModel("a model without joints has no multibody".into()).into(),
        );
    }
    let base = world.insert_body(RigidBodyBuilder::fixed());
    let mut bodies = Vec::with_capacity(n);
    let mut joints = Vec::with_capacity(n);
    let mut coords = Vec::with_capacity(n);
    let mut local_coms = Vec::with_capacity(n);
    for (i, joint) in model.joints().iter().enumerate() {
        let inertia = model.inertia(i);
        let com = inertia.com();
        let body = world.insert_body(
            RigidBodyBuilder::dynamic()
                .additional_mass_properties(mass_properties(
                    inertia.mass,
                    &com,
                    &inertia.inertia_com(),
                ))
                .can_sleep(false),
        );
        let parent = match model.parent(i) {
            Some(p) => bodies[p],
            None => base,
        };
        let basis = Pose::from_rotation(axis_basis(&joint.axis.vector()));
        let (locked, free_axis, coord) = match joint.kind {
            JointKind::Revolute => (JointAxesMask::LOCKED_REVOLUTE_AXES, JointAxis::AngX, 3),
            JointKind::Prismatic => (JointAxesMask::LOCKED_PRISMATIC_AXES, JointAxis::LinX, 0),
        };
        let mut builder = GenericJointBuilder::new(locked)
            .local_frame1(transform_to_rapier(&joint.placement) * basis)
            .local_frame2(basis);
        let limits = joint.limits;
        if options.joint_limits && limits.lower.is_finite() && limits.upper.is_finite() {
            builder = builder.limits(free_axis, [limits.lower, limits.upper]);
        }
        let handle = world
            .insert_multibody_joint(parent, body, builder.build())
            .ok_or_else(|| crate::SimError::Backend {
                backend: "rapier",
                message: format!(
                    "rapier refused the multibody joint `{}` (a loop or a second parent)",
                    joint.name
                ),
            })?;
        bodies.push(body);
        joints.push(handle);
        coords.push(coord);
        local_coms.push(com);
    }
    let link_ids = joints
        .iter()
        .map(|h| {
            world
                .multibody_joints
                .get(*h)
                .map(|(_, link)| link)
                .ok_or_else(|| missing("multibody joint"))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(MultibodyLayout {
        base,
        bodies,
        joints,
        link_ids,
        dofs: Vec::new(),
        coords,
        local_coms,
    })
}

/// Makes a multibody inserted by [`insert_model`] ready to be stepped and written
/// (`../shared/notes/crates.md` §2, "GOTCHA"s), and fills `layout.dofs`:
///
/// * the fixed base is placed at `base` (world_T_base; the identity for a single-arm plant)
///   before the root is collapsed, which reads the root pose from that rigid body;
/// * the builder's mass properties are moved into the bodies' local mass properties (rapier
///   does it only when a step handles user changes; until then the links are massless with
///   their COMs at the origin, which would corrupt the Jacobians of the first forward
///   kinematics and any M(q) read before stepping);
/// * GOTCHA 1: the 6-dof free root becomes the fixed base (`forward_kinematics(bodies, true)`);
/// * GOTCHA 2: rapier's default damping (0.1 on every angular dof) is zeroed, or replaced by the
///   model's `Joint::damping` when `model_damping`; `Joint::armature` goes to rapier's armature.
pub(crate) fn prepare_multibody(
    model: &Model,
    world: &mut PhysicsWorld,
    layout: &mut MultibodyLayout,
    base: &Transform,
    model_damping: bool,
) -> Result<()> {
    let n = model.dof();
    let PhysicsWorld {
        bodies,
        colliders,
        multibody_joints,
        ..
    } = world;
    bodies
        .get_mut(layout.base)
        .ok_or_else(|| missing("base body"))?
        .set_position(transform_to_rapier(base), true);
    for handle in &layout.bodies {
        if let Some(rb) = bodies.get_mut(*handle) {
            rb.recompute_mass_properties_from_colliders(colliders);
        }
    }
    let (mb, _) = multibody_joints
        .get_mut(layout.joints[0])
        .ok_or_else(|| missing("multibody"))?;
    mb.forward_kinematics(bodies, true);
    if mb.ndofs() != n {
        return Err(crate::SimError::Backend {
            backend: "rapier",
            message: format!(
                "the multibody has {} dofs after collapsing its root, expected {n}",
                mb.ndofs()
            ),
        });
    }
    layout.dofs = layout
        .link_ids
        .iter()
        .map(|id| mb.link(*id).map(|l| l.assembly_id()))
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| missing("multibody link"))?;
    mb.damping_mut().fill(0.0);
    mb.armature_mut().fill(0.0);
    for (i, joint) in model.joints().iter().enumerate() {
        let dof = layout.dofs[i];
        mb.armature_mut()[dof] = joint.armature;
        if model_damping {
            mb.damping_mut()[dof] = joint.damping;
        }
    }
    Ok(())
}

/// The error for a rapier object that the plant created and that is gone (never expected).
pub(crate) fn missing(what: &str) -> crate::SimError {
    crate::SimError::Backend {
        backend: "rapier",
        message: format!("a {what} of the plant is missing"),
    }
}

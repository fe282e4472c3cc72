//! Everything joint-space that the operational-space layer needs, in one pass.

use nalgebra::{DMatrix, DVector};

use crate::error::check_vector;
use crate::kinematics::forward::{update_body_poses, update_frame_poses};
use crate::spatial::SpatialMotion;
use crate::{Data, Model, Result};

use super::{crba::crba, gravity::gravity_from_composites, ltdl::LtdlFactor, rnea::rnea};

/// The joint-space dynamic model A(q) q̈ + b(q, q̇) + g(q) = Γ (eq. 3.13) at one state (q, q̇):
/// what [`update_joint_space_model`] computes and what operational-space control
/// ([`crate::operational::TaskDynamics`], the task hierarchy, the null-space and posture
/// torques) is built from. Owned by [`Data`] as `data.joint_space`.
///
/// Only [`update_joint_space_model`] writes all of it (at one state);
/// [`crate::dynamics::mass_matrix`] recomputes `mass_matrix` and
/// [`crate::dynamics::ltdl_factor`] recomputes `ltdl` from it. No other function writes any
/// field: [`crate::dynamics::nonlinear_effects`], [`crate::dynamics::gravity_torques`] and the
/// rest report their results in their own fields of [`Data`].
#[derive(Debug, Clone)]
pub struct JointSpaceModel {
    /// A(q) (n × n, full, symmetric; CRBA, rotor inertias included).
    pub mass_matrix: DMatrix<f64>,
    /// The LᵀDL factor of `mass_matrix`.
    pub ltdl: LtdlFactor,
    /// b(q, q̇) + g(q) (RNEA at q̈ = 0).
    pub nonlinear_effects: DVector<f64>,
    /// g(q) (eq. 3.22).
    pub gravity_torque: DVector<f64>,
    /// Body spatial velocities v_i of the RNEA pass, in body coordinates.
    pub velocities: Vec<SpatialMotion>,
    /// Body spatial accelerations of the RNEA pass at q̈ = 0, in body coordinates; they include
    /// the fictitious base acceleration −g (J̇q̇ of a frame removes it).
    pub accelerations: Vec<SpatialMotion>,
}

impl JointSpaceModel {
    /// Storage for an n-dof model.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            mass_matrix: DMatrix::zeros(n, n),
            ltdl: LtdlFactor::new(n),
            nonlinear_effects: DVector::zeros(n),
            gravity_torque: DVector::zeros(n),
            velocities: vec![SpatialMotion::zeros(); n],
            accelerations: vec![SpatialMotion::zeros(); n],
        }
    }
}

/// Updates, at (q, q̇), everything of the joint-space dynamic model that operational-space
/// control is built from, sharing one forward-kinematics pass:
///
/// * the kinematic state `data.joint_transforms`, `data.body_poses`, `data.frame_poses` (FK);
/// * `data.joint_space` ([`JointSpaceModel`]): A(q) (CRBA) and its LᵀDL factor, b(q, q̇) +
///   g(q) (RNEA at q̈ = 0) with the body velocities and accelerations of that pass, and g(q)
///   (eq. 3.22).
///
/// No allocation. Fails only on bad input or a singular A.
pub fn update_joint_space_model(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<()> {
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    check_vector("qd", qd, model.dof())?;
    update_body_poses(model, data, q);
    update_frame_poses(model, data);
    let (js, scratch) = (&mut data.joint_space, &mut data.scratch);
    crba(
        model,
        &data.body_poses,
        &mut scratch.composite_inertias,
        &mut scratch.motion_subspaces,
        &mut js.mass_matrix,
    );
    js.ltdl.factor(model, &js.mass_matrix)?;
    rnea(
        model,
        &data.joint_transforms,
        &mut js.velocities,
        &mut js.accelerations,
        &mut scratch.forces,
        qd,
        None,
        true,
        &mut js.nonlinear_effects,
    );
    // g(q) off the CRBA composites (subtree masses and first moments, base frame).
    gravity_from_composites(
        model,
        &data.body_poses,
        &scratch.composite_inertias,
        &mut js.gravity_torque,
    );
    Ok(())
}

use nalgebra::{DVector, Matrix6, Matrix6xX, Vector3, Vector6};

use super::Model;
use crate::dynamics::JointSpaceModel;
use crate::spatial::{SpatialForce, SpatialInertia, SpatialMotion, Transform};

/// The preallocated workspace of every per-cycle algorithm (Pinocchio's `Data`).
///
/// Create it once with [`Model::create_data`]; the algorithms of [`crate::kinematics`] and
/// [`crate::dynamics`] then write their results into it without allocating. Results are
/// returned as references into the workspace and stay valid until the next call that
/// overwrites them. Every field has one meaning and a fixed set of writers, so that no
/// function changes a result it did not compute:
///
/// **Kinematic state** — the configuration q of the last kinematics call:
///
/// | field | holds | written by |
/// |---|---|---|
/// | `joint_transforms` | T_(i−1)i(q_i) (eq. 1.12) | every [`crate::kinematics`] function that takes q, [`crate::dynamics::update_joint_space_model`], [`crate::dynamics::mass_matrix`] |
/// | `body_poses` | T_0i(q) | every [`crate::kinematics`] function that takes q, `update_joint_space_model` |
/// | `frame_poses` | T_0f(q) of the named frames | [`crate::kinematics::forward_kinematics`], `update_joint_space_model` |
///
/// **The joint-space model** at (q, q̇), `joint_space` (a [`JointSpaceModel`]: A, its LᵀDL
/// factor, b + g, g and the body velocities and accelerations of the RNEA pass), written by
/// `update_joint_space_model` — A also by [`crate::dynamics::mass_matrix`] and the factor by
/// [`crate::dynamics::ltdl_factor`], which recompute that part of the model — and read by
/// [`crate::operational::TaskDynamics`], the task hierarchy, the null-space and posture
/// torques and the LᵀDL solves and products. The consumers of the model also read the
/// kinematic state (`body_poses`, `frame_poses`): a kinematics call at another q in between is
/// the caller's responsibility; every other function leaves both alone.
///
/// **Results**, each written only by the function it is named after (which returns it):
///
/// | field | holds | written by |
/// |---|---|---|
/// | `tau` | Γ = A q̈ + b + g (eq. 3.13) | [`crate::dynamics::inverse_dynamics`] |
/// | `coriolis_centrifugal` | b(q, q̇) (eq. 3.14) | [`crate::dynamics::coriolis_centrifugal`] |
/// | `nonlinear_effects` | b(q, q̇) + g(q) | [`crate::dynamics::nonlinear_effects`] |
/// | `gravity_torque` | g(q) (eq. 3.22) | [`crate::dynamics::gravity_torques`] |
/// | `kinetic_energy_gradient` | ∂T/∂q | [`crate::dynamics::kinetic_energy_gradient()`] and `…_from_kinematics` |
/// | `qdd` | q̈ = A⁻¹(Γ − b − g) | [`crate::dynamics::forward_dynamics`] |
/// | `jacobian` | J0 (6 × n, [v; ω]) | [`crate::kinematics::frame_jacobian`], `frame_jacobian_from_kinematics`, `point_jacobian`, `com_jacobians` |
///
/// The dynamics functions other than those named above (RNEA, ABA, g, the energies, ∂T/∂q,
/// ∂A/∂q, the Christoffel forms, the sum form of A, Λ0⁻¹ by recursion) evaluate their own
/// kinematics in private scratch buffers, which no function reports as a result.
#[derive(Debug, Clone)]
pub struct Data {
    pub(crate) dof: usize,
    /// Parent-to-body transforms T_(i−1)i at the q of the kinematic state.
    pub joint_transforms: Vec<Transform>,
    /// Body poses T_0i in the base frame at the q of the kinematic state.
    pub body_poses: Vec<Transform>,
    /// Poses of the named frames in the base frame, at the q of the last
    /// [`crate::kinematics::forward_kinematics`] or
    /// [`crate::dynamics::update_joint_space_model`].
    pub frame_poses: Vec<Transform>,
    /// The joint-space model at (q, q̇) of the last
    /// [`crate::dynamics::update_joint_space_model`].
    pub joint_space: JointSpaceModel,
    /// Γ of [`crate::dynamics::inverse_dynamics`].
    pub tau: DVector<f64>,
    /// b(q, q̇) of [`crate::dynamics::coriolis_centrifugal`].
    pub coriolis_centrifugal: DVector<f64>,
    /// b(q, q̇) + g(q) of [`crate::dynamics::nonlinear_effects`].
    pub nonlinear_effects: DVector<f64>,
    /// g(q) of [`crate::dynamics::gravity_torques`].
    pub gravity_torque: DVector<f64>,
    /// ∂T/∂q of [`crate::dynamics::kinetic_energy_gradient()`].
    pub kinetic_energy_gradient: DVector<f64>,
    /// q̈ of [`crate::dynamics::forward_dynamics`].
    pub qdd: DVector<f64>,
    /// The basic Jacobian of the last Jacobian function (6 × n, [v; ω]).
    pub jacobian: Matrix6xX<f64>,
    pub(crate) scratch: Scratch,
}

/// Private buffers of the algorithms that must not touch the kinematic state or the
/// joint-space model. No field is anybody's result.
#[derive(Debug, Clone)]
pub(crate) struct Scratch {
    pub(crate) joint_transforms: Vec<Transform>,
    pub(crate) body_poses: Vec<Transform>,
    pub(crate) velocities: Vec<SpatialMotion>,
    pub(crate) accelerations: Vec<SpatialMotion>,
    /// Body wrenches of a backward pass (RNEA, ∂T/∂q momenta).
    pub(crate) forces: Vec<SpatialForce>,
    /// Composite inertias of CRBA (base frame).
    pub(crate) composite_inertias: Vec<SpatialInertia>,
    /// Joint motion subspaces in the base frame (CRBA).
    pub(crate) motion_subspaces: Vec<SpatialMotion>,
    /// Subtree masses and first moments (base frame) of the gravity pass.
    pub(crate) subtree_masses: Vec<f64>,
    pub(crate) subtree_first_moments: Vec<Vector3<f64>>,
    pub(crate) jacobian: Matrix6xX<f64>,
    // Articulated-body algorithm.
    pub(crate) articulated_inertias: Vec<Matrix6<f64>>,
    pub(crate) articulated_bias: Vec<Vector6<f64>>,
    pub(crate) aba_u: Vec<Vector6<f64>>,
    pub(crate) aba_d_inv: Vec<f64>,
    pub(crate) aba_u_scalar: Vec<f64>,
}

impl Scratch {
    fn new(n: usize) -> Self {
        Self {
            joint_transforms: vec![Transform::identity(); n],
            body_poses: vec![Transform::identity(); n],
            velocities: vec![SpatialMotion::zeros(); n],
            accelerations: vec![SpatialMotion::zeros(); n],
            forces: vec![SpatialForce::zeros(); n],
            composite_inertias: vec![SpatialInertia::zero(); n],
            motion_subspaces: vec![SpatialMotion::zeros(); n],
            subtree_masses: vec![0.0; n],
            subtree_first_moments: vec![Vector3::zeros(); n],
            jacobian: Matrix6xX::zeros(n),
            articulated_inertias: vec![Matrix6::zeros(); n],
            articulated_bias: vec![Vector6::zeros(); n],
            aba_u: vec![Vector6::zeros(); n],
            aba_d_inv: vec![0.0; n],
            aba_u_scalar: vec![0.0; n],
        }
    }
}

impl Data {
    /// A workspace sized for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.dof();
        Self {
            dof: n,
            joint_transforms: vec![Transform::identity(); n],
            body_poses: vec![Transform::identity(); n],
            frame_poses: vec![Transform::identity(); model.frames().len()],
            joint_space: JointSpaceModel::new(n),
            tau: DVector::zeros(n),
            coriolis_centrifugal: DVector::zeros(n),
            nonlinear_effects: DVector::zeros(n),
            gravity_torque: DVector::zeros(n),
            kinetic_energy_gradient: DVector::zeros(n),
            qdd: DVector::zeros(n),
            jacobian: Matrix6xX::zeros(n),
            scratch: Scratch::new(n),
        }
    }

    /// Number of degrees of freedom this workspace was sized for.
    pub fn dof(&self) -> usize {
        self.dof
    }
}

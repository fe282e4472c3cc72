use nalgebra::{DMatrix, DVector, Matrix6, Matrix6xX, Vector6};

use super::Model;
use crate::spatial::{SpatialForce, SpatialInertia, SpatialMotion, Transform};

/// The preallocated workspace of every per-cycle algorithm (Pinocchio's `Data`).
///
/// Create it once with [`Model::create_data`]; the algorithms of [`crate::kinematics`] and
/// [`crate::dynamics`] then write their results into it without allocating. Results are
/// returned as references into the workspace and stay valid until the next call that
/// overwrites them.
#[derive(Debug, Clone)]
pub struct Data {
    pub(crate) dof: usize,
    /// Parent-to-body transforms at the last q (T_(i−1)i of eq. 1.12); every algorithm updates them.
    pub joint_transforms: Vec<Transform>,
    /// Body poses in the base frame (T_0i), updated by the kinematics functions, `gravity_torques`
    /// and the energies; the body-coordinate algorithms (RNEA, CRBA, ABA) do not need them.
    pub body_poses: Vec<Transform>,
    /// Poses of the named frames in the base frame at the last q.
    pub frame_poses: Vec<Transform>,
    /// Body spatial velocities, in body coordinates.
    pub velocities: Vec<SpatialMotion>,
    /// Body spatial accelerations, in body coordinates.
    pub accelerations: Vec<SpatialMotion>,
    /// Body wrenches of the recursive Newton–Euler backward pass, in body coordinates.
    pub forces: Vec<SpatialForce>,
    /// Composite inertias of the composite rigid body algorithm, in body coordinates.
    pub composite_inertias: Vec<SpatialInertia>,
    /// Joint-space kinetic energy matrix A(q).
    pub mass_matrix: DMatrix<f64>,
    /// Output of inverse dynamics.
    pub tau: DVector<f64>,
    /// Output of b(q, q̇) (centrifugal and Coriolis), g(q) or b + g.
    pub bias: DVector<f64>,
    /// Output of g(q).
    pub gravity_torque: DVector<f64>,
    /// Output of forward dynamics q̈.
    pub ddq: DVector<f64>,
    /// Basic Jacobian output (6 × n, [v; ω]).
    pub jacobian: Matrix6xX<f64>,
    /// Branch-induced sparse LᵀDL factor of A: D on the diagonal, L strictly below the
    /// diagonal (unit lower triangular, row i non-zero only at ancestors of i).
    pub ltdl: DMatrix<f64>,
    // Articulated-body algorithm.
    pub(crate) articulated_inertias: Vec<Matrix6<f64>>,
    pub(crate) articulated_bias: Vec<Vector6<f64>>,
    pub(crate) aba_u: Vec<Vector6<f64>>,
    pub(crate) aba_d_inv: Vec<f64>,
    pub(crate) aba_u_scalar: Vec<f64>,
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
            velocities: vec![SpatialMotion::zeros(); n],
            accelerations: vec![SpatialMotion::zeros(); n],
            forces: vec![SpatialForce::zeros(); n],
            composite_inertias: vec![SpatialInertia::zero(); n],
            mass_matrix: DMatrix::zeros(n, n),
            tau: DVector::zeros(n),
            bias: DVector::zeros(n),
            gravity_torque: DVector::zeros(n),
            ddq: DVector::zeros(n),
            jacobian: Matrix6xX::zeros(n),
            ltdl: DMatrix::zeros(n, n),
            articulated_inertias: vec![Matrix6::zeros(); n],
            articulated_bias: vec![Vector6::zeros(); n],
            aba_u: vec![Vector6::zeros(); n],
            aba_d_inv: vec![0.0; n],
            aba_u_scalar: vec![0.0; n],
        }
    }

    /// Number of degrees of freedom this workspace was sized for.
    pub fn dof(&self) -> usize {
        self.dof
    }
}

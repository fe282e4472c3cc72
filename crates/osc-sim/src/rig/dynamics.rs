//! The constrained dynamics of a closed-chain rig at one state: the arms' joint-space models,
//! the object's Newton–Euler equations and the loop-closure constraints, solved as a Schur
//! complement on the 6N constraint rows (module docs of [`super`] for the equations).

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3, Vector6};
use osc_core::OscError;
use osc_core::dynamics::{ltdl_solve_l_columns, ltdl_solve_lt_columns, update_joint_space_model};
use osc_core::multi_arm::{MultiArmRig, RigData};
use osc_core::operational::{Task, TaskDynamics, TaskSelection};
use osc_core::spatial::{Transform, rotation_vector, skew};

use crate::error::{Result, SimError};

/// Baumgarte stabilisation of the loop-closure constraints: the constrained accelerations
/// satisfy Φ̈ + 2ζω Φ̇ + ω² Φ = 0 instead of Φ̈ = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaumgarteGains {
    /// ω (1/s), ≥ 0. 0 switches the stabilisation off (Φ̈ = 0).
    pub frequency: f64,
    /// ζ, ≥ 0 (1: critically damped).
    pub damping_ratio: f64,
}

impl Default for BaumgarteGains {
    /// ω = 20 /s, ζ = 1: a violation decays in ~0.2 s, and at the 1 ms step h ω = 0.02 keeps
    /// the added stiffness far from the integrators' stability limits.
    fn default() -> Self {
        Self {
            frequency: 20.0,
            damping_ratio: 1.0,
        }
    }
}

/// What the solve of the 6N × 6N constraint system does when K = Φ_q M⁻¹ Φ_qᵀ loses rank
/// (redundant constraints: two arms singular in compatible directions, a degenerate grasp).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RankLossPolicy {
    /// [`SimError::Core`]`(`[`OscError::SingularMatrix`]`)`; the simulator keeps its state.
    Error,
    /// Solve (K + ε diag(K)) λ = r instead (relative Tikhonov damping ε > 0): the constraint
    /// wrenches along the redundant directions are then the damped least-squares ones (they
    /// are not determined by rigid-body mechanics), the motion stays consistent.
    Regularize(f64),
}

/// A pivot of the Cholesky factor of K smaller than this fraction of its diagonal entry
/// (Jacobi-scaled, so unit-free) is a lost rank.
pub const RANK_TOLERANCE: f64 = 1e-10;

/// One arm's block of the constrained dynamics.
#[derive(Debug, Clone)]
pub(crate) struct ArmBlock {
    /// J and J̇q̇ of the grasp frame (update_kinematics only).
    pub task: TaskDynamics,
    /// R_base (world_T_base rotation).
    pub base: Transform,
    /// J_i in world axes (6 × n).
    pub jacobian: DMatrix<f64>,
    /// Y_i = L_i⁻ᵀ J_iᵀ (n × 6), the half solve with arm i's factor A_i = L_iᵀ D_i L_i.
    pub half_solve: DMatrix<f64>,
    /// W_i = D_i⁻¹ Y_i (n × 6).
    pub scaled_half_solve: DMatrix<f64>,
    /// Scratch: z = L⁻ᵀ (Γ − b − g), then the argument of the second half solve.
    pub z: DVector<f64>,
    /// J_i A_i⁻¹ J_iᵀ (world axes).
    pub inertia_inverse: Matrix6<f64>,
    /// J̇_i q̇_i, world axes.
    pub bias: Vector6<f64>,
    /// q̈ of the arm alone, A⁻¹ (Γ − b − g); then the constrained q̈.
    pub qdd: DVector<f64>,
    /// World pose of the grasp frame on the arm side.
    pub grasp_pose: Transform,
}

/// Workspace of the constrained dynamics (every buffer sized once).
#[derive(Debug, Clone)]
pub struct ConstrainedDynamics {
    pub(crate) data: RigData,
    pub(crate) arms: Vec<ArmBlock>,
    /// M_o in world axes, [v; ω] layout.
    pub(crate) object_mass: Matrix6<f64>,
    pub(crate) object_mass_inv: Matrix6<f64>,
    /// b_o = [m ω×(ω×c); ω × I_O ω] and the gravity wrench [m g; m c × g] (world, at O).
    pub(crate) object_bias: Vector6<f64>,
    pub(crate) object_gravity: Vector6<f64>,
    /// r_i = p_i − p_O of the object-side grasp points (world).
    pub(crate) lever: Vec<Vector3<f64>>,
    /// P_i = M_o⁻¹ T_iᵀ.
    pub(crate) p_blocks: Vec<Matrix6<f64>>,
    /// K (6N × 6N); after the factorisation its Cholesky factor U (K = Uᵀ U) in the upper
    /// triangle, K itself still in the strict lower one.
    pub(crate) k: DMatrix<f64>,
    /// Rank-loss regularisation used by the last factorisation (0: none).
    pub(crate) regularization_used: f64,
    /// Φ_i (pose errors), Φ̇_i (velocity errors), stacked 6N.
    pub(crate) phi: DVector<f64>,
    pub(crate) phi_dot: DVector<f64>,
    /// Right-hand side, then λ (6N).
    pub(crate) lambda: DVector<f64>,
    /// ν̇ = [a_O; α].
    pub(crate) object_acceleration: Vector6<f64>,
    /// Scratch for K's diagonal.
    diag: DVector<f64>,
    pub(crate) policy: RankLossPolicy,
    pub(crate) gains: BaumgarteGains,
}

impl ConstrainedDynamics {
    /// Buffers for `rig`.
    pub fn new(rig: &MultiArmRig, gains: BaumgarteGains, policy: RankLossPolicy) -> Result<Self> {
        check_gains(&gains)?;
        check_policy(&policy)?;
        let n_arms = rig.arm_count();
        let mut arms = Vec::with_capacity(n_arms);
        for arm in rig.arms() {
            let n = arm.model.dof();
            let task = Task {
                frame: arm.grasp_frame,
                selection: TaskSelection::Pose,
            };
            arms.push(ArmBlock {
                task: TaskDynamics::new(&arm.model, task)?,
                base: arm.base,
                jacobian: DMatrix::zeros(6, n),
                half_solve: DMatrix::zeros(n, 6),
                scaled_half_solve: DMatrix::zeros(n, 6),
                z: DVector::zeros(n),
                bias: Vector6::zeros(),
                inertia_inverse: Matrix6::zeros(),
                qdd: DVector::zeros(n),
                grasp_pose: Transform::identity(),
            });
        }
        let m = 6 * n_arms;
        Ok(Self {
            data: rig.create_data(),
            arms,
            object_mass: Matrix6::identity(),
            object_mass_inv: Matrix6::identity(),
            object_bias: Vector6::zeros(),
            object_gravity: Vector6::zeros(),
            lever: vec![Vector3::zeros(); n_arms],
            p_blocks: vec![Matrix6::zeros(); n_arms],
            k: DMatrix::zeros(m, m),
            regularization_used: 0.0,
            phi: DVector::zeros(m),
            phi_dot: DVector::zeros(m),
            lambda: DVector::zeros(m),
            object_acceleration: Vector6::zeros(),
            diag: DVector::zeros(m),
            policy,
            gains,
        })
    }

    /// Everything that depends on the state but not on the applied forces, at (q, q̇, world_T_O,
    /// ν): per arm the joint-space model (FK, CRBA, LᵀDL, b + g), J_i and J̇_i q̇_i of the grasp
    /// frame in world axes, X_i = A_i⁻¹ J_iᵀ; the object's M_o, b_o and gravity wrench; Φ, Φ̇;
    /// K = Φ_q M⁻¹ Φ_qᵀ and its Cholesky factor. No allocation.
    pub(crate) fn update_model(
        &mut self,
        rig: &MultiArmRig,
        q: &[f64],
        qd: &[f64],
        object_pose: &Transform,
        object_velocity: &Vector6<f64>,
    ) -> Result<()> {
        self.update_kinematics(rig, q, qd, object_pose, object_velocity, true)?;
        self.factor_constraint_matrix()
    }

    /// The kinematic part of [`Self::update_model`] (and, when `dynamics`, the joint-space
    /// models, X_i, M_o and b_o).
    pub(crate) fn update_kinematics(
        &mut self,
        rig: &MultiArmRig,
        q: &[f64],
        qd: &[f64],
        object_pose: &Transform,
        object_velocity: &Vector6<f64>,
        dynamics: bool,
    ) -> Result<()> {
        let object = rig.object().inertia;
        let r_o = object_pose.rotation;
        let omega = Vector3::new(object_velocity[3], object_velocity[4], object_velocity[5]);
        let v_o = Vector3::new(object_velocity[0], object_velocity[1], object_velocity[2]);
        for (i, arm) in rig.arms().iter().enumerate() {
            let range = rig.joint_range(i);
            let (qi, qdi) = (&q[range.clone()], &qd[range]);
            let block = &mut self.arms[i];
            let data = &mut self.data.arms[i];
            update_joint_space_model(&arm.model, data, qi, qdi)?;
            block.task.update_kinematics(&arm.model, data)?;
            let rb = &block.base.rotation;
            let jb = block.task.jacobian();
            for c in 0..arm.model.dof() {
                let lin = rb * Vector3::new(jb[(0, c)], jb[(1, c)], jb[(2, c)]);
                let ang = rb * Vector3::new(jb[(3, c)], jb[(4, c)], jb[(5, c)]);
                for r in 0..3 {
                    block.jacobian[(r, c)] = lin[r];
                    block.jacobian[(r + 3, c)] = ang[r];
                }
            }
            let hb = block.task.bias_acceleration();
            let lin = rb * Vector3::new(hb[0], hb[1], hb[2]);
            let ang = rb * Vector3::new(hb[3], hb[4], hb[5]);
            block.bias = Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z);
            block.grasp_pose = block.base * data.frame_poses[arm.grasp_frame.0];
            // Constraint errors: Φ_i = [p_G − p_D; log(R_G R_Dᵀ)], Φ̇_i = J_i q̇_i − T_i ν.
            let target = object_pose * &arm.object_to_grasp;
            let dp = block.grasp_pose.translation - target.translation;
            let dr = rotation_vector(&(block.grasp_pose.rotation * target.rotation.transpose()))?;
            let r = target.translation - object_pose.translation;
            self.lever[i] = r;
            let mut vel = Vector6::<f64>::zeros();
            for c in 0..arm.model.dof() {
                for k in 0..6 {
                    vel[k] += block.jacobian[(k, c)] * qdi[c];
                }
            }
            let v_target = v_o + omega.cross(&r);
            for k in 0..3 {
                self.phi[6 * i + k] = dp[k];
                self.phi[6 * i + 3 + k] = dr[k];
                self.phi_dot[6 * i + k] = vel[k] - v_target[k];
                self.phi_dot[6 * i + 3 + k] = vel[k + 3] - omega[k];
            }
            if dynamics {
                // Y = L⁻ᵀ J_wᵀ, W = D⁻¹ Y, J_i A_i⁻¹ J_iᵀ = Yᵀ W (eq. 5.1 with the world Jacobian).
                block.half_solve.tr_copy_from(&block.jacobian);
                ltdl_solve_lt_columns(&arm.model, data, &mut block.half_solve)?;
                let ltdl = &data.joint_space.ltdl;
                for c in 0..6 {
                    for k in 0..arm.model.dof() {
                        block.scaled_half_solve[(k, c)] =
                            block.half_solve[(k, c)] / ltdl.diagonal(k);
                    }
                }
                block.inertia_inverse.gemm_tr(
                    1.0,
                    &block.half_solve,
                    &block.scaled_half_solve,
                    0.0,
                );
            }
        }
        if dynamics {
            // M_o = [[m 1, −m[c]×], [m[c]×, I_O]] (world axes, c = R c_O, I_O about O).
            let m = object.mass;
            let c = r_o * object.com();
            let io = r_o * object.inertia_origin * r_o.transpose();
            let mc = skew(&c) * m;
            let mo = &mut self.object_mass;
            mo.fill(0.0);
            mo.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(Matrix3::identity() * m));
            mo.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-mc));
            mo.fixed_view_mut::<3, 3>(3, 0).copy_from(&mc);
            mo.fixed_view_mut::<3, 3>(3, 3).copy_from(&io);
            self.object_mass_inv = mo
                .cholesky()
                .ok_or(SimError::Core(OscError::SingularMatrix {
                    what: "the object's spatial inertia",
                }))?
                .inverse();
            let f = omega.cross(&omega.cross(&c)) * m;
            let n = omega.cross(&(io * omega));
            self.object_bias = Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z);
            let g = rig.gravity_acceleration();
            let fg = g * m;
            let ng = c.cross(&fg);
            self.object_gravity = Vector6::new(fg.x, fg.y, fg.z, ng.x, ng.y, ng.z);
        }
        Ok(())
    }

    /// K = blockdiag(J_i A_i⁻¹ J_iᵀ) + T M_o⁻¹ Tᵀ (K_ij = δ_ij J_i A_i⁻¹ J_iᵀ + T_i P_j),
    /// factored in place (Cholesky), with the rank-loss policy.
    fn factor_constraint_matrix(&mut self) -> Result<()> {
        let n_arms = self.arms.len();
        for j in 0..n_arms {
            self.p_blocks[j] = self.object_mass_inv * transport_t(&self.lever[j]);
        }
        for i in 0..n_arms {
            let ti = transport(&self.lever[i]);
            for j in i..n_arms {
                let mut block = ti * self.p_blocks[j];
                if i == j {
                    block += self.arms[i].inertia_inverse;
                }
                self.k
                    .fixed_view_mut::<6, 6>(6 * i, 6 * j)
                    .copy_from(&block);
                if j != i {
                    self.k
                        .fixed_view_mut::<6, 6>(6 * j, 6 * i)
                        .copy_from(&block.transpose());
                }
            }
        }
        for d in 0..6 * n_arms {
            self.diag[d] = self.k[(d, d)];
        }
        self.regularization_used = 0.0;
        if cholesky_in_place(&mut self.k, &self.diag, 0.0) {
            return Ok(());
        }
        match self.policy {
            RankLossPolicy::Error => Err(SimError::Core(OscError::SingularMatrix {
                what: "the closed-chain constraint matrix Φ_q M⁻¹ Φ_qᵀ (redundant grasp \
                       constraints: arms singular in compatible directions or a degenerate \
                       grasp)",
            })),
            RankLossPolicy::Regularize(eps) => {
                // The factorisation overwrote K's upper triangle: rebuild it from the lower
                // triangle (untouched); the diagonal comes from `diag`.
                let m = 6 * n_arms;
                for c in 0..m {
                    for r in c + 1..m {
                        self.k[(c, r)] = self.k[(r, c)];
                    }
                }
                self.regularization_used = eps;
                if cholesky_in_place(&mut self.k, &self.diag, eps) {
                    Ok(())
                } else {
                    Err(SimError::Core(OscError::SingularMatrix {
                        what: "the regularised closed-chain constraint matrix",
                    }))
                }
            }
        }
    }

    /// K⁻¹ (rows of the last factorisation) applied in place.
    #[allow(dead_code)]
    pub(crate) fn solve_k(&self, x: &mut DVector<f64>) {
        solve_factored(&self.k, x);
    }

    /// The constrained accelerations and multipliers at the state of the last
    /// [`Self::update_model`], for joint torques `tau` (stacked) and an external wrench
    /// `external` on the object (at O, world axes):
    ///
    /// ```text
    /// q̈_i⁰ = A_i⁻¹ (Γ_i − b_i − g_i),   ν̇⁰ = M_o⁻¹ (w_g + F_ext − b_o)
    /// K λ = γ − Φ_q ẍ⁰,   γ_i = −(J̇_i q̇_i − [ω × (ω × r_i); 0]) − 2ζω Φ̇_i − ω² Φ_i
    /// q̈_i = q̈_i⁰ + X_i λ_i,   ν̇ = ν̇⁰ − Σ P_i λ_i,   h_i = −λ_i
    /// ```
    pub(crate) fn solve(
        &mut self,
        rig: &MultiArmRig,
        tau: &[f64],
        external: &Vector6<f64>,
        object_velocity: &Vector6<f64>,
    ) -> Result<()> {
        let omega = Vector3::new(object_velocity[3], object_velocity[4], object_velocity[5]);
        let free = self.object_mass_inv * (self.object_gravity + external - self.object_bias);
        let (two_zeta_w, w2) = (
            2.0 * self.gains.damping_ratio * self.gains.frequency,
            self.gains.frequency * self.gains.frequency,
        );
        for (i, arm) in rig.arms().iter().enumerate() {
            let range = rig.joint_range(i);
            let block = &mut self.arms[i];
            let data = &self.data.arms[i];
            let nle = &data.joint_space.nonlinear_effects;
            for (k, j) in range.enumerate() {
                block.z[k] = tau[j] - nle[k];
            }
            // z = L⁻ᵀ (Γ − b − g); J_i q̈_i⁰ = J A⁻¹ (Γ − b − g) = Wᵀ z.
            ltdl_solve_lt_columns(&arm.model, data, &mut block.z)?;
            let mut jq = Vector6::<f64>::zeros();
            jq.gemv_tr(1.0, &block.scaled_half_solve, &block.z, 0.0);
            let r = self.lever[i];
            let centripetal = omega.cross(&omega.cross(&r));
            let tf = transport(&r) * free;
            for k in 0..6 {
                let tdot_nu = if k < 3 { centripetal[k] } else { 0.0 };
                let gamma = -(block.bias[k] - tdot_nu)
                    - two_zeta_w * self.phi_dot[6 * i + k]
                    - w2 * self.phi[6 * i + k];
                self.lambda[6 * i + k] = gamma - (jq[k] - tf[k]);
            }
        }
        solve_factored(&self.k, &mut self.lambda);
        let mut nu_dot = free;
        for (i, arm) in rig.arms().iter().enumerate() {
            let li = self.lambda.fixed_rows::<6>(6 * i).into_owned();
            let block = &mut self.arms[i];
            let data = &self.data.arms[i];
            // q̈_i = A⁻¹ (Γ − b − g + J_iᵀ λ_i) = L⁻¹ D⁻¹ (z + Y λ_i).
            block.z.gemv(1.0, &block.half_solve, &li, 1.0);
            let ltdl = &data.joint_space.ltdl;
            for k in 0..block.z.len() {
                block.qdd[k] = block.z[k] / ltdl.diagonal(k);
            }
            ltdl_solve_l_columns(&arm.model, data, &mut block.qdd)?;
            nu_dot -= self.p_blocks[i] * li;
        }
        self.object_acceleration = nu_dot;
        if self.lambda.iter().any(|v| !v.is_finite()) {
            return Err(SimError::Core(OscError::NonFinite {
                argument: "grasp wrench",
                index: self.lambda.iter().position(|v| !v.is_finite()).unwrap_or(0),
            }));
        }
        Ok(())
    }

    /// The grasp wrench h_i = −λ_i of the last [`Self::solve`] (what arm i exerts on the
    /// object, moment about the grasp point, world axes).
    pub(crate) fn grasp_wrench(&self, i: usize) -> Vector6<f64> {
        -self.lambda.fixed_rows::<6>(6 * i).into_owned()
    }

    /// The largest |Φ| component of the last update (m and rad).
    pub(crate) fn position_error(&self) -> f64 {
        self.phi.amax()
    }

    /// The largest |Φ̇| component of the last update (m/s and rad/s).
    pub(crate) fn velocity_error(&self) -> f64 {
        self.phi_dot.amax()
    }
}

/// T_i = [[1, −[r]×], [0, 1]]: ν ↦ the twist of the grasp point p_i = p_O + r.
pub(crate) fn transport(r: &Vector3<f64>) -> Matrix6<f64> {
    let mut t = Matrix6::identity();
    t.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(r)));
    t
}

/// T_iᵀ = [[1, 0], [[r]×, 1]]: a wrench [f; n] at p_i ↦ the same wrench at O, [f; n + r × f].
pub(crate) fn transport_t(r: &Vector3<f64>) -> Matrix6<f64> {
    let mut t = Matrix6::identity();
    t.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(r));
    t
}

/// In-place Cholesky K + ε diag(K) = Uᵀ U of the symmetric K, U upper triangular, written to
/// the upper triangle (column j of U is contiguous in the column-major storage); the strict
/// lower triangle is left alone. False when a pivot is below [`RANK_TOLERANCE`] times its
/// (regularised) diagonal entry, or not finite.
fn cholesky_in_place(k: &mut DMatrix<f64>, diag: &DVector<f64>, eps: f64) -> bool {
    let m = k.nrows();
    let a = k.as_mut_slice();
    for j in 0..m {
        let (left, right) = a.split_at_mut(j * m);
        let col_j = &mut right[..=j];
        for i in 0..j {
            let col_i = &left[i * m..i * m + i + 1];
            let dot: f64 = col_i[..i].iter().zip(&col_j[..i]).map(|(x, y)| x * y).sum();
            col_j[i] = (col_j[i] - dot) / col_i[i];
        }
        let dj = diag[j] * (1.0 + eps);
        let s = dj - col_j[..j].iter().map(|x| x * x).sum::<f64>();
        if !(s.is_finite() && s > RANK_TOLERANCE * dj) {
            return false;
        }
        col_j[j] = s.sqrt();
    }
    true
}

fn check_gains(g: &BaumgarteGains) -> Result<()> {
    crate::error::check_non_negative("baumgarte frequency", g.frequency)?;
    crate::error::check_non_negative("baumgarte damping ratio", g.damping_ratio)
}

fn check_policy(p: &RankLossPolicy) -> Result<()> {
    match p {
        RankLossPolicy::Error => Ok(()),
        RankLossPolicy::Regularize(e) => {
            crate::error::check_positive("rank-loss regularization", *e)
        }
    }
}

/// x ← (Uᵀ U)⁻¹ x for the Cholesky factor U in the upper triangle of `u`.
pub(crate) fn solve_factored(u: &DMatrix<f64>, x: &mut DVector<f64>) {
    let m = u.nrows();
    let a = u.as_slice();
    let x = x.as_mut_slice();
    // Uᵀ y = b: y_j = (b_j − U[0..j, j] · y[0..j]) / U_jj.
    for j in 0..m {
        let col = &a[j * m..j * m + j + 1];
        let dot: f64 = col[..j].iter().zip(&x[..j]).map(|(c, y)| c * y).sum();
        x[j] = (x[j] - dot) / col[j];
    }
    // U x = y, column by column from the last.
    for j in (0..m).rev() {
        let col = &a[j * m..j * m + j + 1];
        let v = x[j] / col[j];
        x[j] = v;
        for (xi, c) in x[..j].iter_mut().zip(&col[..j]) {
            *xi -= c * v;
        }
    }
}

use nalgebra::{DMatrix, DMatrixView, DVector, Matrix6, Matrix6xX, Vector6};

use super::Task;
use crate::error::{check_len, check_output_shape, check_vector};
use crate::{Data, Model, OscError, Result};

/// How Λ = (Λ⁻¹)⁻¹ is obtained when Λ⁻¹ = J A⁻¹ Jᵀ is ill-conditioned (near a kinematic
/// singularity of the task, where Λ⁻¹ loses rank and Λ blows up).
///
/// The principled strategy of §5.2 (separating the singular directions) belongs to the
/// singularity module; this enum is where it plugs in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InversionPolicy {
    /// Cholesky inverse while the lower bound σ̂_min/σ̂_max = 1/(‖Λ‖_F ‖Λ⁻¹‖_F) of
    /// σ_min/σ_max is above `threshold`; below it, the damped inverse
    /// Λ = V diag(σ/(σ² + ε²)) Vᵀ = (Λ⁻¹ + ε² Λ)⁻¹ (Λ⁻¹ = V diag(σ) Vᵀ) with the variable
    /// damping ε² = max(0, σ0² − σ̂_min²), σ0 = `threshold` · σ̂_max (the usual damping schedule
    /// of damped least squares, with the Frobenius-norm estimates σ̂_max = ‖Λ⁻¹‖_F ∈
    /// [σ_max, √m σ_max] and σ̂_min = 1/‖Λ‖_F ∈ [σ_min/√m, σ_min], 0 where Λ⁻¹ is singular to
    /// working precision). ε = 0, the exact inverse, while σ̂_min ≥ σ0, and ε = σ0 at a
    /// singularity, so Λ is a continuous function of Λ⁻¹ (no jump where the policy switches
    /// paths), bounded by about 1/σ0; along directions with σ ≫ ε it equals the exact inverse.
    /// An eigen-decomposition is computed only where Λ⁻¹ is singular to working precision.
    Damped { threshold: f64 },
    /// Always the exact Cholesky inverse; a Λ⁻¹ that is not positive definite to working
    /// precision (Cholesky fails, or 1/(‖Λ‖_F ‖Λ⁻¹‖_F) ≤ machine epsilon) is an error
    /// ([`OscError::SingularMatrix`]), never inf or NaN.
    Exact,
}

impl Default for InversionPolicy {
    fn default() -> Self {
        InversionPolicy::Damped { threshold: 1e-6 }
    }
}

/// Conditioning of the last Λ⁻¹ that was inverted.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TaskConditioning {
    /// Estimate of 1/cond(S) = σ_min/σ_max of the unit-scaled S = W Λ⁻¹ W,
    /// W = diag(Λ⁻¹_ii)^(-1/2) (unit-invariant; diagonals below ε_mach max_j Λ⁻¹_jj, rounding
    /// noise of a zero row of J, are floored there): when S has a Cholesky factor, the cheap
    /// lower bound 1/(‖S⁻¹‖_F ‖S‖_F), which lies in [1/(m cond), 1/cond] (λ_max ≤ ‖·‖_F ≤ √m λ_max
    /// for a symmetric matrix); when the eigen-decomposition was computed (`eigenvalue_range`
    /// is `Some`), σ_min/σ_max itself.
    pub reciprocal_condition_estimate: f64,
    /// Smallest and largest eigenvalue of the scaled S, when the damped path computed them (only where
    /// Λ⁻¹ is singular to working precision; otherwise `None`, see
    /// [`TaskDynamics::inertia_inverse_eigenvalues`]).
    pub eigenvalue_range: Option<(f64, f64)>,
    /// True when Λ is the regularised (damped) inverse rather than the exact one.
    pub regularized: bool,
}

/// The operational-space dynamic model of one task at the current state:
///
/// Λ⁻¹ = J A⁻¹ Jᵀ (eq. 5.1), Λ, J̄ = A⁻¹ Jᵀ Λ (eq. 5.6), μ = J̄ᵀ b − Λ J̇ q̇ (eq. 5.8),
/// p = J̄ᵀ g (eq. 5.9), with Nᵀ = I − Jᵀ J̄ᵀ (eq. 5.11) applied on demand.
///
/// Usage per control cycle: [`crate::dynamics::update_joint_space_model`] once, then
/// [`TaskDynamics::update`] for every task (they share A's factorisation). The update only
/// reads `data` (the joint-space model `data.joint_space` and the body and frame poses of the
/// kinematic state), so a call in between that leaves those alone (see [`Data`]) changes
/// nothing. No allocation: every buffer is sized at construction.
///
/// Λ⁻¹ is computed symmetrically from the sparse factor A = LᵀDL: with Y = L⁻ᵀ Jᵀ,
/// Λ⁻¹ = Yᵀ D⁻¹ Y and A⁻¹ Jᵀ = L⁻¹ D⁻¹ Y; A⁻¹ is never formed.
#[derive(Debug, Clone)]
pub struct TaskDynamics {
    task: Task,
    m: usize,
    n: usize,
    policy: InversionPolicy,
    /// J0 of the task frame (6 × n), for the selections other than the full pose.
    basic_jacobian: Matrix6xX<f64>,
    jacobian: DMatrix<f64>,
    bias_acceleration: DVector<f64>,
    /// Row k of Jᵀ, then of D⁻¹ Y (Y = L⁻ᵀ Jᵀ) and then of A⁻¹ Jᵀ = L⁻¹ D⁻¹ Y (padded to 6).
    solve_rows: Vec<Vector6<f64>>,
    a_inv_jt: DMatrix<f64>,
    dyn_inverse: DMatrix<f64>,
    inertia_inverse: Matrix6<f64>,
    inertia: Matrix6<f64>,
    coriolis_centrifugal_force: DVector<f64>,
    gravity_force: DVector<f64>,
    conditioning: TaskConditioning,
    /// |a_v|² of each task row (1: linear, 0: angular), for the unit scaling of `invert`.
    linear_fraction: [f64; 6],
    /// True after `update_with_jacobian` (rows of unknown units), false after `update`.
    custom_jacobian: bool,
}

impl TaskDynamics {
    /// Buffers for `task` on `model`, with the default [`InversionPolicy`].
    pub fn new(model: &Model, task: Task) -> Result<Self> {
        model.frame(task.frame)?;
        let (m, n) = (task.dim(), model.dof());
        Ok(Self {
            task,
            m,
            n,
            policy: InversionPolicy::default(),
            basic_jacobian: Matrix6xX::zeros(n),
            jacobian: DMatrix::zeros(m, n),
            bias_acceleration: DVector::zeros(m),
            solve_rows: vec![Vector6::zeros(); n],
            a_inv_jt: DMatrix::zeros(n, m),
            dyn_inverse: DMatrix::zeros(n, m),
            inertia_inverse: Matrix6::identity(),
            inertia: Matrix6::identity(),
            coriolis_centrifugal_force: DVector::zeros(m),
            gravity_force: DVector::zeros(m),
            conditioning: TaskConditioning::default(),
            linear_fraction: linear_fractions(&task),
            custom_jacobian: false,
        })
    }

    /// The same with another inversion policy.
    pub fn with_policy(mut self, policy: InversionPolicy) -> Result<Self> {
        if let InversionPolicy::Damped { threshold } = policy {
            if !(threshold > 0.0 && threshold < 1.0) {
                return Err(OscError::InvalidArgument {
                    argument: "threshold",
                    reason: format!("must be in (0, 1), got {threshold}"),
                });
            }
        }
        self.policy = policy;
        Ok(self)
    }

    /// The task.
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// Task dimension m.
    pub fn dim(&self) -> usize {
        self.m
    }

    /// Recomputes the task model from the joint-space model in `data` (which
    /// [`crate::dynamics::update_joint_space_model`] must have updated at the current state):
    /// J and J̇q̇ of the task from the body and frame poses and the RNEA velocities, then
    /// Λ⁻¹, Λ, A⁻¹Jᵀ, J̄, μ and p. Reads `data` only. The same as
    /// [`Self::update_kinematics`] followed by [`Self::update_dynamics`].
    pub fn update(&mut self, model: &Model, data: &Data) -> Result<TaskConditioning> {
        self.update_kinematics(model, data)?;
        self.update_from_jacobian_buffers(model, data)
    }

    /// The first stage of [`Self::update`]: J and J̇q̇ of the task only (for a caller that
    /// decides from J whether it needs Λ at all, as the singularity-aware controller does).
    pub fn update_kinematics(&mut self, model: &Model, data: &Data) -> Result<()> {
        self.check(model, data)?;
        self.custom_jacobian = false;
        self.task.fill_jacobian_and_bias(
            model,
            data,
            self.basic_jacobian.as_mut_slice(),
            self.jacobian.as_mut_slice(),
            self.bias_acceleration.as_mut_slice(),
        )
    }

    /// The second stage of [`Self::update`]: Λ⁻¹, Λ, A⁻¹Jᵀ, J̄, μ and p from the J and J̇q̇ of
    /// the last [`Self::update_kinematics`] (or [`Self::update_with_jacobian`]) and the
    /// joint-space model in `data`.
    pub fn update_dynamics(&mut self, model: &Model, data: &Data) -> Result<TaskConditioning> {
        self.check(model, data)?;
        self.update_from_jacobian_buffers(model, data)
    }

    /// Recomputes the task model for a task Jacobian J (m × n) and bias acceleration J̇q̇ (m)
    /// given by the caller (any task: a centre of mass, a projected lower-priority task, …).
    pub fn update_with_jacobian(
        &mut self,
        model: &Model,
        data: &Data,
        jacobian: DMatrixView<f64>,
        bias_acceleration: &[f64],
    ) -> Result<TaskConditioning> {
        self.check(model, data)?;
        if jacobian.nrows() != self.m || jacobian.ncols() != self.n {
            return Err(OscError::DimensionMismatch {
                argument: "jacobian (rows × columns)",
                expected: self.m * self.n,
                actual: jacobian.nrows() * jacobian.ncols(),
            });
        }
        check_vector("bias_acceleration", bias_acceleration, self.m)?;
        if let Some(i) = jacobian.iter().position(|v| !v.is_finite()) {
            return Err(OscError::NonFinite {
                argument: "jacobian",
                index: i,
            });
        }
        self.jacobian.copy_from(&jacobian);
        self.custom_jacobian = true;
        self.bias_acceleration.copy_from_slice(bias_acceleration);
        self.update_from_jacobian_buffers(model, data)
    }

    /// [`Self::update_with_jacobian`] for a full-pose task (m = 6) whose Jacobian rows are
    /// [v; ω] of a point other than the task frame's origin (column-major 6 × n `jacobian`,
    /// e.g. a point rigidly attached to the task frame's body), keeping the unit scaling of a
    /// pose task in the inversion (the rows' units are known). Used by the multi-arm augmented
    /// object, whose operational point is fixed in every grasping body.
    pub(crate) fn update_with_pose_jacobian(
        &mut self,
        model: &Model,
        data: &Data,
        jacobian: &[f64],
        bias_acceleration: &Vector6<f64>,
    ) -> Result<TaskConditioning> {
        self.check(model, data)?;
        if self.m != 6 {
            return Err(OscError::InvalidArgument {
                argument: "task",
                reason: format!("a pose Jacobian needs a 6-dimensional task, got {}", self.m),
            });
        }
        check_vector("jacobian", jacobian, 6 * self.n)?;
        check_vector("bias_acceleration", bias_acceleration.as_slice(), 6)?;
        self.jacobian.as_mut_slice().copy_from_slice(jacobian);
        self.bias_acceleration
            .as_mut_slice()
            .copy_from_slice(bias_acceleration.as_slice());
        self.custom_jacobian = false;
        self.update_from_jacobian_buffers(model, data)
    }

    fn check(&self, model: &Model, data: &Data) -> Result<()> {
        model.check_data(data)?;
        if model.dof() != self.n {
            return Err(OscError::WorkspaceMismatch {
                model_dof: model.dof(),
                data_dof: self.n,
            });
        }
        Ok(())
    }

    fn update_from_jacobian_buffers(
        &mut self,
        model: &Model,
        data: &Data,
    ) -> Result<TaskConditioning> {
        let (m, n) = (self.m, self.n);
        // The solves with the factor A = Lᵀ D L run on the rows of Y = L⁻ᵀ Jᵀ (n × m), i.e.
        // on the columns of J: row k of Y is an m-vector (padded to 6), so that every step of
        // the sparse solves is one fixed-size axpy.
        let factor = &data.joint_space.ltdl;
        let jacobian = self.jacobian.as_slice();
        for (k, y) in self.solve_rows.iter_mut().enumerate() {
            *y = Vector6::zeros();
            y.as_mut_slice()[..m].copy_from_slice(&jacobian[k * m..(k + 1) * m]);
        }
        // Y = L⁻ᵀ Jᵀ, W = D⁻¹ Y (into `solve_rows`) and Λ⁻¹ = Yᵀ D⁻¹ Y (eq. 5.1), padded with
        // the identity.
        let mut lambda_inv = factor.inverse_inertia_rows(model, &mut self.solve_rows);
        for i in m..6 {
            lambda_inv[(i, i)] = 1.0;
        }
        self.inertia_inverse = lambda_inv;
        // A⁻¹ Jᵀ = L⁻¹ W.
        factor.solve_l_rows(model, &mut self.solve_rows);
        {
            let out = self.a_inv_jt.as_mut_slice();
            for (k, x) in self.solve_rows.iter().enumerate() {
                for c in 0..m {
                    out[c * n + k] = x[c];
                }
            }
        }
        self.conditioning = self.invert()?;
        // J̄ = A⁻¹ Jᵀ Λ (eq. 5.6): row k of J̄ is Λ x_k (Λ symmetric); p = J̄ᵀ g (eq. 5.9) and
        // μ = J̄ᵀ b − Λ J̇q̇ (eq. 5.8), with b = (b + g) − g from the joint-space model.
        let (mut jbar_g, mut jbar_bg) = (Vector6::zeros(), Vector6::zeros());
        let js = &data.joint_space;
        {
            let out = self.dyn_inverse.as_mut_slice();
            for (k, x) in self.solve_rows.iter().enumerate() {
                let row = self.inertia * x;
                for c in 0..m {
                    out[c * n + k] = row[c];
                }
                jbar_g.axpy(js.gravity_torque[k], &row, 1.0);
                jbar_bg.axpy(js.nonlinear_effects[k], &row, 1.0);
            }
        }
        for c in 0..m {
            let mut lh = 0.0;
            for k in 0..m {
                lh += self.inertia[(c, k)] * self.bias_acceleration[k];
            }
            self.gravity_force[c] = jbar_g[c];
            self.coriolis_centrifugal_force[c] = (jbar_bg[c] - jbar_g[c]) - lh;
        }
        Ok(self.conditioning)
    }

    /// Λ from Λ⁻¹ under the inversion policy.
    ///
    /// With the estimates σ̂_max = ‖Λ⁻¹‖_F ∈ [σ_max, √m σ_max] and σ̂_min = 1/‖Λ‖_F ∈
    /// [σ_min/√m, σ_min] (0 when Cholesky fails, i.e. Λ⁻¹ is singular to working precision),
    /// σ0 = threshold · σ̂_max and ε² = max(0, σ0² − σ̂_min²):
    /// * ε = 0: the exact Λ from the Cholesky factor;
    /// * ε > 0, Cholesky succeeded: Λ = (Λ⁻¹ + ε² Λ)⁻¹ = V diag(σ/(σ² + ε²)) Vᵀ by a second
    ///   Cholesky inverse (no eigen-decomposition; accurate, since it never squares Λ⁻¹);
    /// * Cholesky failed: the same function from the eigen-decomposition of Λ⁻¹.
    ///
    /// Both estimates are continuous functions of Λ⁻¹ and ε → 0 where the paths meet, so Λ is
    /// continuous across every switch.
    ///
    /// The conditioning test and the damping act on the unit-scaled matrix S = W Λ⁻¹ W, and
    /// Λ = W S⁻¹ W. Λ⁻¹ of a pose task mixes units (1/kg for forces, 1/(kg·m²) for moments), so
    /// an unscaled condition number flags ordinary poses of an arm with a light wrist as
    /// near-singular. W has one weight per unit block, not per row: w_v = (mean of the linear
    /// diagonal entries of Λ⁻¹)^(-1/2) for the rows of the task that select linear motion and
    /// w_ω likewise for angular rows. A row of a `Directions` task that mixes both, a = (a_v, a_ω),
    /// enters the linear mean with weight |a_v|² and the angular one with |a_ω|², and gets
    /// 1/w² = |a_v|²/w_v² + |a_ω|²/w_ω². A per-row (Jacobi) scaling would be unit-invariant too,
    /// but it rescales away a singular direction that lies along a task axis (the PUMA wrist at
    /// qz) and leaks commands across directions near it. For a caller-supplied Jacobian
    /// ([`TaskDynamics::update_with_jacobian`]) the rows' units are unknown and W = I.
    fn invert(&mut self) -> Result<TaskConditioning> {
        let m = self.m;
        let mut w = [1.0f64; 6];
        if !self.custom_jacobian {
            let (mut sum_v, mut count_v, mut sum_w, mut count_w) = (0.0, 0.0, 0.0, 0.0);
            for i in 0..m {
                let lin = self.linear_fraction[i];
                let d = self.inertia_inverse[(i, i)];
                sum_v += lin * d;
                count_v += lin;
                sum_w += (1.0 - lin) * d;
                count_w += 1.0 - lin;
            }
            let block_mean = |sum: f64, count: f64| {
                if count > 0.0 && sum > 0.0 && sum.is_finite() {
                    sum / count
                } else {
                    0.0
                }
            };
            let (mean_v, mean_w) = (block_mean(sum_v, count_v), block_mean(sum_w, count_w));
            for (i, wi) in w.iter_mut().enumerate().take(m) {
                let lin = self.linear_fraction[i];
                let d = lin * mean_v + (1.0 - lin) * mean_w;
                if d > 0.0 && d.is_finite() {
                    *wi = 1.0 / d.sqrt();
                }
            }
        }
        let mut scaled = self.inertia_inverse;
        for j in 0..m {
            for i in 0..m {
                scaled[(i, j)] *= w[i] * w[j];
            }
        }
        let result = self.invert_scaled(&scaled);
        for j in 0..m {
            for i in 0..m {
                self.inertia[(i, j)] *= w[i] * w[j];
            }
        }
        result
    }

    /// Λ (scaled) into `self.inertia` from the scaled Λ⁻¹ `scaled`, under the inversion policy.
    fn invert_scaled(&mut self, scaled: &Matrix6<f64>) -> Result<TaskConditioning> {
        let m = self.m;
        let exact = matches!(self.policy, InversionPolicy::Exact);
        let threshold = match self.policy {
            InversionPolicy::Damped { threshold } => threshold,
            InversionPolicy::Exact => 0.0,
        };
        let mut norm2_inv = 0.0;
        for j in 0..m {
            for i in 0..m {
                norm2_inv += scaled[(i, j)] * scaled[(i, j)];
            }
        }
        let sigma_max = norm2_inv.sqrt();
        let sigma0 = threshold * sigma_max;
        if let Some(inverse) = cholesky_inverse(scaled, m) {
            let mut norm2 = 0.0;
            for j in 0..m {
                for i in 0..m {
                    norm2 += inverse[(i, j)] * inverse[(i, j)];
                }
            }
            let sigma_min = 1.0 / norm2.sqrt();
            // σ̂_min/σ̂_max ≤ σ_min/σ_max: above `threshold` (and machine epsilon), the exact Λ.
            let bound = sigma_min / sigma_max;
            let bound = if bound.is_finite() { bound } else { 0.0 };
            if bound > threshold.max(f64::EPSILON) {
                self.inertia = inverse;
                return Ok(TaskConditioning {
                    reciprocal_condition_estimate: bound,
                    eigenvalue_range: None,
                    regularized: false,
                });
            }
            if !exact && bound > f64::EPSILON {
                let eps2 = (sigma0 * sigma0 - sigma_min * sigma_min).max(0.0);
                let mut damped_inverse = *scaled;
                for j in 0..m {
                    for i in 0..m {
                        damped_inverse[(i, j)] += eps2 * inverse[(i, j)];
                    }
                }
                if let Some(damped) = cholesky_inverse(&damped_inverse, m) {
                    self.inertia = damped;
                    return Ok(TaskConditioning {
                        reciprocal_condition_estimate: bound,
                        eigenvalue_range: None,
                        regularized: eps2 > 0.0,
                    });
                }
            }
        }
        if exact {
            return Err(OscError::SingularMatrix {
                what: "task inertia inverse Λ⁻¹",
            });
        }
        // Λ⁻¹ singular to working precision (σ̂_min = 0, ε = σ0): damped inverse of the m × m
        // block from the eigen-decomposition (the identity padding maps to itself).
        let eig = crate::eigen::symmetric_eigen("task inertia inverse Λ⁻¹", &scaled)?;
        let mut sigma = eig.eigenvalues;
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for i in 0..6 {
            sigma[i] = sigma[i].max(0.0);
        }
        let block = |i: usize| eig.eigenvectors.column(i).rows(m, 6 - m).amax() < 0.5;
        for i in (0..6).filter(|&i| block(i)) {
            lo = lo.min(sigma[i]);
            hi = hi.max(sigma[i]);
        }
        let eps2 = sigma0 * sigma0;
        let damped = sigma.map(|s| {
            if s > 0.0 || eps2 > 0.0 {
                s / (s * s + eps2)
            } else {
                0.0
            }
        });
        self.inertia =
            eig.eigenvectors * Matrix6::from_diagonal(&damped) * eig.eigenvectors.transpose();
        Ok(TaskConditioning {
            reciprocal_condition_estimate: if hi > 0.0 { lo / hi } else { 0.0 },
            eigenvalue_range: Some((lo, hi)),
            regularized: true,
        })
    }

    /// The task Jacobian J = S J0 (m × n).
    pub fn jacobian(&self) -> &DMatrix<f64> {
        &self.jacobian
    }

    /// J̇ q̇ of the task (m), eq. 4.8.
    pub fn bias_acceleration(&self) -> &DVector<f64> {
        &self.bias_acceleration
    }

    /// Λ⁻¹ = J A⁻¹ Jᵀ (eq. 5.1), m × m.
    pub fn inertia_inverse(
        &self,
    ) -> nalgebra::MatrixView<'_, f64, nalgebra::Dyn, nalgebra::Dyn, nalgebra::U1, nalgebra::U6>
    {
        self.inertia_inverse.view((0, 0), (self.m, self.m))
    }

    /// Λ, the task (pseudo-)kinetic energy matrix, m × m (eq. 4.44, 5.1).
    pub fn inertia(
        &self,
    ) -> nalgebra::MatrixView<'_, f64, nalgebra::Dyn, nalgebra::Dyn, nalgebra::U1, nalgebra::U6>
    {
        self.inertia.view((0, 0), (self.m, self.m))
    }

    /// A⁻¹ Jᵀ (n × m).
    pub fn mass_inverse_jacobian_transpose(&self) -> &DMatrix<f64> {
        &self.a_inv_jt
    }

    /// The dynamically consistent generalized inverse J̄ = A⁻¹ Jᵀ Λ (eq. 5.6), n × m.
    pub fn dynamically_consistent_inverse(&self) -> &DMatrix<f64> {
        &self.dyn_inverse
    }

    /// μ = J̄ᵀ b − Λ J̇ q̇, the centrifugal and Coriolis forces in operational space (eq. 5.8,
    /// 4.9); the joint-space b(q, q̇) is [`crate::dynamics::coriolis_centrifugal`].
    pub fn coriolis_centrifugal_force(&self) -> &DVector<f64> {
        &self.coriolis_centrifugal_force
    }

    /// p = J̄ᵀ g, the gravity forces in operational space (eq. 5.9, 4.10); the joint-space g(q)
    /// is [`crate::dynamics::gravity_torques`].
    pub fn gravity_force(&self) -> &DVector<f64> {
        &self.gravity_force
    }

    /// Conditioning of the last inversion.
    pub fn conditioning(&self) -> TaskConditioning {
        self.conditioning
    }

    /// Eigenvalues of Λ⁻¹ in increasing order (diagnostic: computes an eigen-decomposition).
    pub fn inertia_inverse_eigenvalues(&self, out: &mut [f64]) -> Result<()> {
        check_len("out", out, self.m)?;
        let eig = crate::eigen::symmetric_eigen("task inertia inverse Λ⁻¹", &self.inertia_inverse)?;
        let mut k = 0;
        for i in 0..6 {
            if eig.eigenvectors.column(i).rows(self.m, 6 - self.m).amax() < 0.5 && k < self.m {
                out[k] = eig.eigenvalues[i];
                k += 1;
            }
        }
        out.sort_by(|a, b| a.total_cmp(b));
        Ok(())
    }

    /// Operational force of dynamic decoupling F = Λ F* + μ + p (eq. 4.21 with exact
    /// estimates), written to `out` (m).
    pub fn decoupling_force(&self, f_star: &[f64], out: &mut [f64]) -> Result<()> {
        check_vector("f_star", f_star, self.m)?;
        check_len("out", out, self.m)?;
        for (r, o) in out.iter_mut().enumerate() {
            let mut s = self.coriolis_centrifugal_force[r] + self.gravity_force[r];
            for k in 0..self.m {
                s += self.inertia[(r, k)] * f_star[k];
            }
            *o = s;
        }
        Ok(())
    }

    /// Γ = Jᵀ F (eq. 4.18, 5.2), written to `out` (n).
    pub fn joint_torque(&self, force: &[f64], out: &mut [f64]) -> Result<()> {
        check_vector("force", force, self.m)?;
        check_len("out", out, self.n)?;
        for (c, o) in out.iter_mut().enumerate() {
            let mut s = 0.0;
            for r in 0..self.m {
                s += self.jacobian[(r, c)] * force[r];
            }
            *o = s;
        }
        Ok(())
    }

    /// Adds Nᵀ Γ0 = Γ0 − Jᵀ (J̄ᵀ Γ0) (eq. 5.11) to `out` (n), without forming Nᵀ.
    pub fn add_null_space_torque(&self, gamma0: &[f64], out: &mut [f64]) -> Result<()> {
        check_vector("gamma0", gamma0, self.n)?;
        check_len("out", out, self.n)?;
        let mut projected = [0.0; 6];
        for (r, p) in projected.iter_mut().enumerate().take(self.m) {
            *p = (0..self.n)
                .map(|k| self.dyn_inverse[(k, r)] * gamma0[k])
                .sum();
        }
        for (c, o) in out.iter_mut().enumerate() {
            let mut s = gamma0[c];
            for r in 0..self.m {
                s -= self.jacobian[(r, c)] * projected[r];
            }
            *o += s;
        }
        Ok(())
    }

    /// The dynamically consistent null-space projector Nᵀ = I − Jᵀ J̄ᵀ (eq. 5.11), n × n.
    pub fn null_space_projector(&self, out: &mut DMatrix<f64>) -> Result<()> {
        check_output_shape(out, self.n, self.n)?;
        for r in 0..self.n {
            for c in 0..self.n {
                let mut s = if r == c { 1.0 } else { 0.0 };
                for k in 0..self.m {
                    s -= self.jacobian[(k, r)] * self.dyn_inverse[(c, k)];
                }
                out[(r, c)] = s;
            }
        }
        Ok(())
    }
}

/// The inverse of the leading m × m block of the symmetric `a` by its Cholesky factor,
/// a = L Lᵀ, a⁻¹ = L⁻ᵀ L⁻¹, padded with the identity to 6 × 6; `None` when a pivot is not
/// positive (or not finite). Fixed-size loops over the m × m block only.
pub(crate) fn cholesky_inverse(a: &Matrix6<f64>, m: usize) -> Option<Matrix6<f64>> {
    // One instance per task dimension, so that every loop has constant bounds and unrolls.
    match m {
        1 => cholesky_inverse_of::<1>(a),
        2 => cholesky_inverse_of::<2>(a),
        3 => cholesky_inverse_of::<3>(a),
        4 => cholesky_inverse_of::<4>(a),
        5 => cholesky_inverse_of::<5>(a),
        _ => cholesky_inverse_of::<6>(a),
    }
}

/// [`cholesky_inverse`] for the leading M × M block.
#[inline]
fn cholesky_inverse_of<const M: usize>(a: &Matrix6<f64>) -> Option<Matrix6<f64>> {
    // L (lower triangle), column by column.
    let mut l = [[0.0f64; M]; M];
    for j in 0..M {
        let mut d = a[(j, j)];
        for x in &l[j][..j] {
            d -= x * x;
        }
        if !(d > 0.0) || !d.is_finite() {
            return None;
        }
        let ljj = d.sqrt();
        l[j][j] = ljj;
        let inv = 1.0 / ljj;
        for i in j + 1..M {
            let mut s = a[(i, j)];
            for (x, y) in l[i][..j].iter().zip(&l[j][..j]) {
                s -= x * y;
            }
            l[i][j] = s * inv;
        }
    }
    // L⁻¹ (lower triangle), row by row.
    let mut li = [[0.0f64; M]; M];
    for i in 0..M {
        li[i][i] = 1.0 / l[i][i];
        for j in 0..i {
            let mut s = 0.0;
            for k in j..i {
                s += l[i][k] * li[k][j];
            }
            li[i][j] = -s * li[i][i];
        }
    }
    // a⁻¹ = L⁻ᵀ L⁻¹: (a⁻¹)_ij = Σ_{k ≥ max(i, j)} (L⁻¹)_ki (L⁻¹)_kj.
    let mut out = Matrix6::identity();
    for i in 0..M {
        for j in 0..=i {
            let mut s = 0.0;
            for row in li.iter().skip(i) {
                s += row[i] * row[j];
            }
            out[(i, j)] = s;
            out[(j, i)] = s;
        }
    }
    Some(out)
}

/// |a_v|² of every row of the task's selection S (rows are unit vectors of [v; ω]).
fn linear_fractions(task: &Task) -> [f64; 6] {
    let s = task.selection.matrix();
    let mut out = [0.0; 6];
    for (i, o) in out.iter_mut().enumerate().take(task.dim()) {
        *o = (0..3)
            .map(|k| s[(i, k)] * s[(i, k)])
            .sum::<f64>()
            .clamp(0.0, 1.0);
    }
    out
}

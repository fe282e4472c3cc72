use nalgebra::{DMatrix, DMatrixView, DVector, Matrix6};

use super::Task;
use crate::dynamics::ltdl::{solve_d, solve_l, solve_lt};
use crate::error::check_vector;
use crate::kinematics::jacobian::fill_point_jacobian;
use crate::kinematics::jacobian_dot::frame_bias_acceleration;
use crate::{Data, Model, OscError, Result};

/// How Λ = (Λ⁻¹)⁻¹ is obtained when Λ⁻¹ = J A⁻¹ Jᵀ is ill-conditioned (near a kinematic
/// singularity of the task, where Λ⁻¹ loses rank and Λ blows up).
///
/// The principled strategy of §5.2 (separating the singular directions) belongs to the
/// singularity module; this enum is where it plugs in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InversionPolicy {
    /// Cholesky inverse while the conditioning estimate is above `threshold`; below it (or
    /// when Cholesky fails), the damped inverse Λ = V diag(σ/(σ² + ε²)) Vᵀ of the eigen-
    /// decomposition Λ⁻¹ = V diag(σ) Vᵀ with ε = `threshold` · σ_max. Λ stays finite and
    /// continuous; along directions with σ ≫ ε it equals the exact inverse.
    Damped { threshold: f64 },
    /// Always the exact Cholesky inverse; a non-positive-definite Λ⁻¹ is an error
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
    /// Cheap estimate of 1/cond(Λ⁻¹) from the Cholesky pivots: (min L_ii / max L_ii)².
    /// It is within a factor of m of the true reciprocal condition number for well-scaled
    /// problems and 0 when Cholesky fails.
    pub reciprocal_condition_estimate: f64,
    /// Smallest and largest eigenvalue of Λ⁻¹, when the regularised path computed them
    /// (otherwise `None`; see [`TaskDynamics::inertia_inverse_eigenvalues`]).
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
/// [`TaskDynamics::update`] for every task (they share A's factorisation). No allocation:
/// every buffer is sized at construction.
///
/// Λ⁻¹ is computed symmetrically from the sparse factor A = LᵀDL: with Y = L⁻ᵀ Jᵀ,
/// Λ⁻¹ = Yᵀ D⁻¹ Y and A⁻¹ Jᵀ = L⁻¹ D⁻¹ Y; A⁻¹ is never formed.
#[derive(Debug, Clone)]
pub struct TaskDynamics {
    task: Task,
    m: usize,
    n: usize,
    policy: InversionPolicy,
    jacobian: DMatrix<f64>,
    bias_acceleration: DVector<f64>,
    half_solve: DMatrix<f64>,
    a_inv_jt: DMatrix<f64>,
    dyn_inverse: DMatrix<f64>,
    inertia_inverse: Matrix6<f64>,
    inertia: Matrix6<f64>,
    coriolis: DVector<f64>,
    gravity: DVector<f64>,
    conditioning: TaskConditioning,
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
            jacobian: DMatrix::zeros(m, n),
            bias_acceleration: DVector::zeros(m),
            half_solve: DMatrix::zeros(n, m),
            a_inv_jt: DMatrix::zeros(n, m),
            dyn_inverse: DMatrix::zeros(n, m),
            inertia_inverse: Matrix6::identity(),
            inertia: Matrix6::identity(),
            coriolis: DVector::zeros(m),
            gravity: DVector::zeros(m),
            conditioning: TaskConditioning::default(),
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
    /// [`crate::dynamics::update_joint_space_model`] must have updated at the current state).
    pub fn update(&mut self, model: &Model, data: &mut Data) -> Result<TaskConditioning> {
        self.check(model, data)?;
        let body = model.frames[self.task.frame.0].body;
        let point = data.frame_poses[self.task.frame.0].translation;
        fill_point_jacobian(model, data, body, &point);
        let j0 = &data.jacobian;
        let selection = &self.task.selection;
        let mut col6 = [0.0; 6];
        for c in 0..self.n {
            col6.copy_from_slice(j0.column(c).as_slice());
            for r in 0..self.m {
                self.jacobian[(r, c)] = selection.select(r, &col6);
            }
        }
        let h0 = frame_bias_acceleration(model, data, self.task.frame, true);
        for r in 0..self.m {
            self.bias_acceleration[r] = selection.select(r, h0.as_slice());
        }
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
        self.bias_acceleration.copy_from_slice(bias_acceleration);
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
        // Y = L⁻ᵀ Jᵀ.
        for r in 0..m {
            for c in 0..n {
                self.half_solve[(c, r)] = self.jacobian[(r, c)];
            }
        }
        solve_lt(model, data, &mut self.half_solve);
        // Λ⁻¹ = Yᵀ D⁻¹ Y (eq. 5.1), padded with the identity to 6 × 6.
        self.inertia_inverse = Matrix6::identity();
        for i in 0..m {
            for j in 0..=i {
                let mut s = 0.0;
                for k in 0..n {
                    s += self.half_solve[(k, i)] * self.half_solve[(k, j)] / data.ltdl[(k, k)];
                }
                self.inertia_inverse[(i, j)] = s;
                self.inertia_inverse[(j, i)] = s;
            }
        }
        // A⁻¹ Jᵀ = L⁻¹ D⁻¹ Y.
        self.a_inv_jt.copy_from(&self.half_solve);
        solve_d(data, &mut self.a_inv_jt);
        solve_l(model, data, &mut self.a_inv_jt);
        self.conditioning = self.invert()?;
        // J̄ = A⁻¹ Jᵀ Λ (eq. 5.6).
        for r in 0..n {
            for c in 0..m {
                let mut s = 0.0;
                for k in 0..m {
                    s += self.a_inv_jt[(r, k)] * self.inertia[(k, c)];
                }
                self.dyn_inverse[(r, c)] = s;
            }
        }
        // p = J̄ᵀ g (eq. 5.9); μ = J̄ᵀ b − Λ J̇q̇ (eq. 5.8), with b = (b + g) − g from `data`.
        for c in 0..m {
            let (mut jb, mut jg) = (0.0, 0.0);
            for k in 0..n {
                let jbar = self.dyn_inverse[(k, c)];
                jg += jbar * data.gravity_torque[k];
                jb += jbar * (data.bias[k] - data.gravity_torque[k]);
            }
            let mut lh = 0.0;
            for k in 0..m {
                lh += self.inertia[(c, k)] * self.bias_acceleration[k];
            }
            self.gravity[c] = jg;
            self.coriolis[c] = jb - lh;
        }
        Ok(self.conditioning)
    }

    /// Λ from Λ⁻¹ under the inversion policy.
    fn invert(&mut self) -> Result<TaskConditioning> {
        let m = self.m;
        let cholesky = nalgebra::Cholesky::new(self.inertia_inverse);
        let estimate = cholesky.as_ref().map_or(0.0, |c| {
            let l = c.l_dirty();
            let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
            for i in 0..m {
                lo = lo.min(l[(i, i)]);
                hi = hi.max(l[(i, i)]);
            }
            if hi > 0.0 { (lo / hi).powi(2) } else { 0.0 }
        });
        let threshold = match self.policy {
            InversionPolicy::Damped { threshold } => threshold,
            InversionPolicy::Exact => 0.0,
        };
        if let Some(c) = cholesky {
            if estimate > threshold || matches!(self.policy, InversionPolicy::Exact) {
                if !(estimate > 0.0) {
                    return Err(OscError::SingularMatrix {
                        what: "task inertia inverse Λ⁻¹",
                    });
                }
                self.inertia = c.inverse();
                return Ok(TaskConditioning {
                    reciprocal_condition_estimate: estimate,
                    eigenvalue_range: None,
                    regularized: false,
                });
            }
        } else if matches!(self.policy, InversionPolicy::Exact) {
            return Err(OscError::SingularMatrix {
                what: "task inertia inverse Λ⁻¹",
            });
        }
        // Damped inverse of the m × m block (the identity padding maps to itself).
        let eig = self.inertia_inverse.symmetric_eigen();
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
        let eps = threshold * hi;
        let damped = sigma.map(|s| {
            if s > 0.0 || eps > 0.0 {
                s / (s * s + eps * eps)
            } else {
                0.0
            }
        });
        self.inertia =
            eig.eigenvectors * Matrix6::from_diagonal(&damped) * eig.eigenvectors.transpose();
        Ok(TaskConditioning {
            reciprocal_condition_estimate: estimate,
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

    /// μ = J̄ᵀ b − Λ J̇ q̇, centrifugal and Coriolis forces in operational space (eq. 5.8, 4.9).
    pub fn coriolis_centrifugal(&self) -> &DVector<f64> {
        &self.coriolis
    }

    /// p = J̄ᵀ g, gravity forces in operational space (eq. 5.9, 4.10).
    pub fn gravity(&self) -> &DVector<f64> {
        &self.gravity
    }

    /// Conditioning of the last inversion.
    pub fn conditioning(&self) -> TaskConditioning {
        self.conditioning
    }

    /// Eigenvalues of Λ⁻¹ in increasing order (diagnostic: computes an eigen-decomposition).
    pub fn inertia_inverse_eigenvalues(&self, out: &mut [f64]) -> Result<()> {
        if out.len() != self.m {
            return Err(OscError::DimensionMismatch {
                argument: "out",
                expected: self.m,
                actual: out.len(),
            });
        }
        let eig = self.inertia_inverse.symmetric_eigen();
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
            let mut s = self.coriolis[r] + self.gravity[r];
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
        crate::error::check_output_shape(out, self.n, self.n)?;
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

fn check_len(argument: &'static str, out: &[f64], expected: usize) -> Result<()> {
    if out.len() != expected {
        return Err(OscError::DimensionMismatch {
            argument,
            expected,
            actual: out.len(),
        });
    }
    Ok(())
}

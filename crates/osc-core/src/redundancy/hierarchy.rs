//! A hierarchy of operational tasks with dynamically consistent recursive projection
//! (§5.1.2 applied level by level: the prioritized formulation of Khatib and Sentis).
//!
//! # Formulation
//!
//! Levels k = 1 … L, each an operational task with Jacobian J_k (m_k × n) and bias J̇_k q̇,
//! commanded with a desired task acceleration F_k*. With P_0 = I, level k uses
//!
//! * the projected Jacobian J_k|prec = J_k P_{k−1};
//! * Λ_k|prec = (J_k|prec A⁻¹ J_k|precᵀ)⁻¹ and J̄_k|prec = A⁻¹ J_k|precᵀ Λ_k|prec (eq. 5.1,
//!   5.6 for the projected task), N_k|prec = I − J̄_k|prec J_k|prec;
//! * P_k = P_{k−1} N_k|prec = N_1 N_2|1 ⋯ N_k|prec, which equals the dynamically consistent
//!   null-space projector I − J̄ J of the stacked Jacobian J = [J_1; …; J_k] when the stack has
//!   full row rank;
//!
//! and the joint torque is
//!
//! Γ = Σ_k J_k|precᵀ F_k + P_Lᵀ Γ0,
//! F_k = Λ_k|prec (F_k* − J̇_k q̇ − J_k A⁻¹(Γ_prec,k − b − g)),  Γ_prec,k = Σ_{i<k} J_i|precᵀ F_i.
//!
//! For k = 1 this is F_1 = Λ_1 F_1* + μ_1 + p_1 (eq. 4.21 with eq. 5.8–5.9). Each N_k|prec is
//! eq. 5.11 for the projected task, so (with N for any of them) A⁻¹ Nᵀ = N A⁻¹, and in exact
//! arithmetic the factors commute, P_k is idempotent and A⁻¹ P_kᵀ = P_k A⁻¹.
//!
//! **(a) Dynamic consistency.** A torque J_l|precᵀ F_l of a level l > k (or P_Lᵀ Γ0) adds
//! A⁻¹ P_{l−1}ᵀ J_lᵀ F_l = P_{l−1} A⁻¹ J_lᵀ F_l to q̈, and J_k P_{l−1} = J_k|prec N_k|prec ⋯ = 0
//! because J_k|prec N_k|prec = (I − J_k|prec J̄_k|prec) J_k|prec = 0 when Λ_k|prec is the exact
//! inverse. So lower levels never change the task acceleration ẍ_k = J_k q̈ + J̇_k q̇ of a
//! higher one. (By induction, level k only needs its own Λ_k|prec and those above it exact: a
//! damped inverse at a conflicting level l disturbs level l alone, never the levels above.)
//!
//! **(b) Tracking.** With q̈ = A⁻¹(Γ − b − g) and (a),
//! ẍ_k = J̇_k q̇ + J_k A⁻¹(Γ_prec,k − b − g) + J_k A⁻¹ J_k|precᵀ F_k, and
//! J_k A⁻¹ P_{k−1}ᵀ J_kᵀ = J_k P_{k−1} A⁻¹ P_{k−1}ᵀ J_kᵀ = Λ_k|prec⁻¹, so ẍ_k = F_k*: each level
//! achieves its command, corrected for the acceleration that the higher levels already
//! produce, whenever J_k|prec has full row rank (the command is achievable without disturbing
//! the levels above). When it has not (a conflicting level), Λ_k|prec is the damped inverse of
//! the [`InversionPolicy`]: the level achieves the part of F_k* in the range of Λ_k|prec⁻¹
//! (shrunk by σ²/(σ² + ε²)) and nothing else, and the levels above are untouched. A level
//! with no motion left at all (Λ_k|prec⁻¹ zero up to rounding: its authority
//! tr Λ_k|prec⁻¹ / tr Λ_k⁻¹ at or below the policy's threshold, see
//! [`TaskHierarchy::authority`]) is dropped for the cycle: F_k = 0 and N_k|prec = I.
//!
//! **Posture as the last level.** A joint-space level (J = I, n > 6 rows, so not a
//! [`Task`]) with desired acceleration q̈* reduces to the null-space torque
//! Γ0 = A q̈* + b + g: with J|prec = P_L and the generalized inverse PᵀAP of P A⁻¹ Pᵀ,
//! its torque Pᵀ PᵀAP (q̈* − A⁻¹(Γ_prec − b − g)) equals P_Lᵀ(A q̈* + b + g) (using Pᵀ A = A P,
//! P² = P and Pᵀ Γ_prec = 0), and it gives P_L q̈ = P_L q̈*. [`posture_torque`] forms that Γ0.
//!
//! # Computation
//!
//! Per cycle (no allocation): q̈_acc = A⁻¹(−b − g) by the LᵀDL factor; then for each level,
//! J_k and J̇_k q̇ from the kinematics in `data`, J_k|prec = J_k N_1 ⋯ N_{k−1}|prec applied as
//! X ← X − (X J̄_i|prec) J_i|prec (never forming an n × n matrix),
//! [`TaskDynamics::update_with_jacobian`] for Λ_k|prec, A⁻¹ J_k|precᵀ and J̄_k|prec, F_k, and
//! Γ += J_k|precᵀ F_k, q̈_acc += A⁻¹ J_k|precᵀ F_k; finally P_Lᵀ Γ0 = N_Lᵀ ⋯ N_1ᵀ Γ0.

use nalgebra::{DMatrix, DVector, Matrix6xX, Vector6};

use super::PostureTask;
use crate::controller::{ControlInput, Controller};
use crate::dynamics::update_joint_space_model;
use crate::error::{check_len, check_vector};
use crate::operational::{InversionPolicy, Task, TaskConditioning, TaskDynamics};
use crate::{Data, Model, OscError, Result};

/// One level of the hierarchy and its buffers.
#[derive(Debug, Clone)]
struct Level {
    task: Task,
    m: usize,
    /// J_k (m × n).
    jacobian: DMatrix<f64>,
    /// J̇_k q̇ (first m entries).
    bias_acceleration: [f64; 6],
    /// J_k|prec = J_k P_{k−1} (m × n).
    projected: DMatrix<f64>,
    /// The model of the projected task: Λ_k|prec, A⁻¹ J_k|precᵀ, J̄_k|prec.
    dynamics: TaskDynamics,
    /// F_k (first m entries).
    force: [f64; 6],
    conditioning: TaskConditioning,
    /// L⁻ᵀ J_kᵀ (n × m), for tr(J_k A⁻¹ J_kᵀ).
    half_solve: DMatrix<f64>,
    /// ρ_k = tr Λ_k|prec⁻¹ / tr Λ_k⁻¹.
    authority: f64,
    /// False when the level has no motion left (ρ_k at or below the cut): F_k = 0, N_k|prec = I.
    active: bool,
}

/// A prioritized hierarchy of operational tasks with dynamically consistent recursive
/// null-space projection (see the [module documentation](self) for the formulation and its
/// proof): level 1 is tracked exactly, level k exactly whenever that does not disturb levels
/// 1 … k−1, and nothing below a level changes its acceleration.
///
/// ```
/// use osc_core::dynamics::update_joint_space_model;
/// use osc_core::operational::{Task, TaskSelection};
/// use osc_core::redundancy::{TaskHierarchy, posture_torque};
/// use osc_core::Model;
///
/// let model = Model::from_urdf_str(osc_models::PANDA)?;
/// let mut data = model.create_data();
/// let position = Task::new(&model, "flange", TaskSelection::Position)?;
/// let orientation = Task::new(&model, "flange", TaskSelection::Orientation)?;
/// let mut hierarchy = TaskHierarchy::new(&model, &[position, orientation])?;
///
/// let (q, qd) = ([0.0, -0.3, 0.0, -2.0, 0.0, 1.7, 0.8], [0.0; 7]);
/// update_joint_space_model(&model, &mut data, &q, &qd)?;
/// // Posture as the last level: q̈* = −k_p (q − q_posture) − k_v q̇, Γ0 = A q̈* + b + g.
/// let posture_acceleration: Vec<f64> = q.iter().map(|q| -10.0 * (q - 0.1)).collect();
/// let mut gamma0 = [0.0; 7];
/// posture_torque(&model, &data, &posture_acceleration, &mut gamma0)?;
/// let (f1, f2) = ([0.0, 0.0, 0.5], [0.0; 3]); // desired ẍ of each level
/// let mut tau = [0.0; 7];
/// hierarchy.torque_from_joint_space_model(&model, &mut data, &[&f1, &f2], Some(&gamma0), &mut tau)?;
/// # Ok::<(), osc_core::OscError>(())
/// ```
///
/// As a [`Controller`] (reference [`HierarchyCommand`]) a tick updates the joint-space model
/// at the measured state and applies the optional posture level ([`Self::with_posture`]):
/// Γ0 = A q̈* + b + g with q̈* = −(∇V0 + k_vq q̇) ([`posture_torque`]), projected by P_Lᵀ.
#[derive(Debug, Clone)]
pub struct TaskHierarchy {
    n: usize,
    policy: InversionPolicy,
    levels: Vec<Level>,
    posture: Option<PostureTask>,
    posture_torque: Vec<f64>,
    /// A⁻¹(Γ_prec − b − g) of the levels processed so far.
    acceleration: DVector<f64>,
    /// Scratch for P_Lᵀ Γ0.
    projected_torque: Vec<f64>,
    /// Scratch for J0 of a level's frame (6 × n).
    basic_jacobian: Matrix6xX<f64>,
}

impl TaskHierarchy {
    /// A hierarchy with `tasks[0]` the highest priority, buffers sized for `model`; every level
    /// uses the default [`InversionPolicy`] (damped near singular or conflicting levels).
    pub fn new(model: &Model, tasks: &[Task]) -> Result<Self> {
        if tasks.is_empty() {
            return Err(OscError::InvalidArgument {
                argument: "tasks",
                reason: "a task hierarchy needs at least one task".into(),
            });
        }
        let n = model.dof();
        let levels = tasks
            .iter()
            .map(|task| {
                let m = task.dim();
                Ok(Level {
                    task: *task,
                    m,
                    jacobian: DMatrix::zeros(m, n),
                    bias_acceleration: [0.0; 6],
                    projected: DMatrix::zeros(m, n),
                    dynamics: TaskDynamics::new(model, *task)?,
                    force: [0.0; 6],
                    conditioning: TaskConditioning::default(),
                    half_solve: DMatrix::zeros(n, m),
                    authority: 0.0,
                    active: false,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            n,
            policy: InversionPolicy::default(),
            levels,
            acceleration: DVector::zeros(n),
            projected_torque: vec![0.0; n],
            posture: None,
            posture_torque: vec![0.0; n],
            basic_jacobian: Matrix6xX::zeros(n),
        })
    }

    /// The same with a posture as the lowest level (see the type documentation).
    ///
    /// Errors: [`OscError::DimensionMismatch`] for a posture of another number of joints.
    pub fn with_posture(mut self, posture: PostureTask) -> Result<Self> {
        self.set_posture(Some(posture))?;
        Ok(self)
    }

    /// Sets or removes the posture level.
    ///
    /// Errors: [`OscError::DimensionMismatch`] for a posture of another number of joints.
    pub fn set_posture(&mut self, posture: Option<PostureTask>) -> Result<()> {
        if let Some(p) = &posture {
            p.check_dof(self.n)?;
        }
        self.posture = posture;
        Ok(())
    }

    /// The posture level, if any.
    pub fn posture(&self) -> Option<&PostureTask> {
        self.posture.as_ref()
    }

    /// The task dimensions m_k, level by level.
    pub fn dims(&self) -> impl Iterator<Item = usize> + '_ {
        self.levels.iter().map(|l| l.m)
    }

    /// The same with another inversion policy for Λ_k|prec at every level (it also sets the
    /// cut below which a level counts as fully conflicting, see [`Self::authority`]).
    pub fn with_policy(mut self, policy: InversionPolicy) -> Result<Self> {
        for level in &mut self.levels {
            level.dynamics = level.dynamics.clone().with_policy(policy)?;
        }
        self.policy = policy;
        Ok(self)
    }

    /// Number of levels L.
    pub fn len(&self) -> usize {
        self.levels.len()
    }

    /// Always false: a hierarchy has at least one level.
    pub fn is_empty(&self) -> bool {
        self.levels.is_empty()
    }

    /// The task of level `k` (0-based: 0 is the highest priority).
    pub fn task(&self, k: usize) -> Result<&Task> {
        Ok(&self.level(k)?.task)
    }

    /// J_k of the last torque (m_k × n).
    pub fn task_jacobian(&self, k: usize) -> Result<&DMatrix<f64>> {
        Ok(&self.level(k)?.jacobian)
    }

    /// J̇_k q̇ of the last the last torque (m_k).
    pub fn task_bias_acceleration(&self, k: usize) -> Result<&[f64]> {
        let level = self.level(k)?;
        Ok(&level.bias_acceleration[..level.m])
    }

    /// The projected Jacobian J_k|prec = J_k P_{k−1} of the last the last torque.
    pub fn projected_jacobian(&self, k: usize) -> Result<&DMatrix<f64>> {
        Ok(&self.level(k)?.projected)
    }

    /// The operational model of the projected level k (Λ_k|prec, J̄_k|prec, A⁻¹ J_k|precᵀ).
    /// Its μ and p are those of J_k|prec with J̇_k q̇ as bias, not used by the hierarchy.
    pub fn level_dynamics(&self, k: usize) -> Result<&TaskDynamics> {
        Ok(&self.level(k)?.dynamics)
    }

    /// The operational force F_k of the last the last torque (m_k).
    pub fn force(&self, k: usize) -> Result<&[f64]> {
        let level = self.level(k)?;
        Ok(&level.force[..level.m])
    }

    /// Conditioning of Λ_k|prec⁻¹ at the last the last torque; `regularized` flags a
    /// singular or conflicting level.
    pub fn conditioning(&self, k: usize) -> Result<TaskConditioning> {
        Ok(self.level(k)?.conditioning)
    }

    /// The authority ρ_k = tr Λ_k|prec⁻¹ / tr Λ_k⁻¹ ∈ [0, 1] of level k at the last
    /// the last torque: how much of the task's inverse inertia J_k A⁻¹ J_kᵀ survives the
    /// projection into the null space of the higher levels (P A⁻¹ Pᵀ ≼ A⁻¹, so ρ_k ≤ 1; ρ_1 = 1).
    ///
    /// The damped inverse of Λ_k|prec⁻¹ is relative to its own largest eigenvalue, so it cannot
    /// tell a level with no motion left (Λ_k|prec⁻¹ = 0 up to rounding) from a small but
    /// well-conditioned one, and would invert the rounding noise. The hierarchy therefore
    /// drops a level whose authority is at or below the cut, the threshold of
    /// [`InversionPolicy::Damped`] (√ε for [`InversionPolicy::Exact`], which reports
    /// [`OscError::SingularMatrix`] instead): F_k = 0, N_k|prec = I, `regularized` set.
    pub fn authority(&self, k: usize) -> Result<f64> {
        Ok(self.level(k)?.authority)
    }

    /// Whether level k took part in the last the last torque (see [`Self::authority`]).
    pub fn is_active(&self, k: usize) -> Result<bool> {
        Ok(self.level(k)?.active)
    }

    fn level(&self, k: usize) -> Result<&Level> {
        self.levels.get(k).ok_or(OscError::IndexOutOfRange {
            kind: "hierarchy level",
            index: k,
            len: self.levels.len(),
        })
    }

    /// The joint torque Γ = Σ_k J_k|precᵀ F_k + P_Lᵀ Γ0 of the prioritized formulation, written
    /// to `out` (n), for the desired task accelerations `f_stars[k]` (m_k each, one per level)
    /// and an optional torque `gamma0` (n) for the remaining null space (e.g. a
    /// [`posture_torque`] or a [`super::null_space_torque`]).
    ///
    /// `data` must hold the joint-space model at the current state
    /// ([`crate::dynamics::update_joint_space_model`]); it is only read. No allocation.
    pub fn torque_from_joint_space_model(
        &mut self,
        model: &Model,
        data: &Data,
        f_stars: &[&[f64]],
        gamma0: Option<&[f64]>,
        out: &mut [f64],
    ) -> Result<()> {
        if f_stars.len() != self.levels.len() {
            return Err(OscError::DimensionMismatch {
                argument: "f_stars (one per level)",
                expected: self.levels.len(),
                actual: f_stars.len(),
            });
        }
        for (level, f_star) in self.levels.iter().zip(f_stars) {
            check_len("f_star", f_star, level.m)?;
        }
        self.project(model, data, |k| f_stars[k], gamma0, out)
    }

    /// The body of [`Self::torque_from_joint_space_model`], with the command of level k the
    /// first m_k entries of `f_star_of(k)` (k < the number of levels; at least m_k entries).
    fn project<'f>(
        &mut self,
        model: &Model,
        data: &Data,
        f_star_of: impl Fn(usize) -> &'f [f64],
        gamma0: Option<&[f64]>,
        out: &mut [f64],
    ) -> Result<()> {
        model.check_data(data)?;
        let n = self.n;
        if model.dof() != n {
            return Err(OscError::WorkspaceMismatch {
                model_dof: model.dof(),
                data_dof: n,
            });
        }
        for (k, level) in self.levels.iter().enumerate() {
            let f = f_star_of(k);
            check_vector("f_star", &f[..level.m.min(f.len())], level.m)?;
        }
        if let Some(g0) = gamma0 {
            check_vector("gamma0", g0, n)?;
        }
        check_len("out", out, n)?;

        // q̈_acc = A⁻¹(−b − g).
        let factor = &data.joint_space.ltdl;
        for (a, b) in self
            .acceleration
            .iter_mut()
            .zip(data.joint_space.nonlinear_effects.iter())
        {
            *a = -b;
        }
        factor.solve_in_place(model, &mut self.acceleration);
        out.fill(0.0);

        for k in 0..self.levels.len() {
            let (higher, rest) = self.levels.split_at_mut(k);
            let level = &mut rest[0];
            let m = level.m;
            let f_star = &f_star_of(k)[..m];
            level.task.fill_jacobian_and_bias(
                model,
                data,
                self.basic_jacobian.as_mut_slice(),
                level.jacobian.as_mut_slice(),
                &mut level.bias_acceleration,
            )?;
            // J_k|prec = J_k N_1 N_2|1 ⋯ N_{k−1}|prec.
            level.projected.copy_from(&level.jacobian);
            for h in higher.iter().filter(|h| h.active) {
                project_rows(&mut level.projected, m, h, n);
            }
            level.conditioning = level.dynamics.update_with_jacobian(
                model,
                data,
                level.projected.as_view(),
                &level.bias_acceleration[..m],
            )?;
            // ρ_k = tr Λ_k|prec⁻¹ / tr(J_k A⁻¹ J_kᵀ), the latter = Σ (L⁻ᵀ J_kᵀ)² / D.
            for r in 0..m {
                for c in 0..n {
                    level.half_solve[(c, r)] = level.jacobian[(r, c)];
                }
            }
            factor.solve_lt_in_place(model, &mut level.half_solve);
            let mut raw_trace = 0.0;
            for r in 0..m {
                for c in 0..n {
                    raw_trace += level.half_solve[(c, r)].powi(2) / factor.diagonal(c);
                }
            }
            let lambda_inv = level.dynamics.inertia_inverse();
            let projected_trace: f64 = (0..m).map(|i| lambda_inv[(i, i)]).sum();
            level.authority = if raw_trace > 0.0 {
                (projected_trace / raw_trace).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let cut = match self.policy {
                InversionPolicy::Damped { threshold } => threshold,
                InversionPolicy::Exact => f64::EPSILON.sqrt(),
            };
            level.active = level.authority > cut;
            if !level.active {
                if matches!(self.policy, InversionPolicy::Exact) {
                    return Err(OscError::SingularMatrix {
                        what: "projected task inertia inverse Λ_k|prec⁻¹ (no motion left)",
                    });
                }
                level.force = [0.0; 6];
                level.conditioning.regularized = true;
                level.conditioning.reciprocal_condition_estimate = 0.0;
                continue;
            }
            // F_k = Λ_k|prec (F_k* − J̇_k q̇ − J_k q̈_acc).
            let mut rhs = [0.0; 6];
            for (r, v) in rhs.iter_mut().enumerate().take(m) {
                let mut s = f_star[r] - level.bias_acceleration[r];
                for c in 0..n {
                    s -= level.jacobian[(r, c)] * self.acceleration[c];
                }
                *v = s;
            }
            let lambda = level.dynamics.inertia();
            for r in 0..m {
                level.force[r] = (0..m).map(|c| lambda[(r, c)] * rhs[c]).sum();
            }
            // Γ += J_k|precᵀ F_k, q̈_acc += A⁻¹ J_k|precᵀ F_k.
            let a_inv_jt = level.dynamics.mass_inverse_jacobian_transpose();
            for c in 0..n {
                let (mut tau, mut acc) = (0.0, 0.0);
                for r in 0..m {
                    tau += level.projected[(r, c)] * level.force[r];
                    acc += a_inv_jt[(c, r)] * level.force[r];
                }
                out[c] += tau;
                self.acceleration[c] += acc;
            }
        }

        if let Some(g0) = gamma0 {
            // P_Lᵀ Γ0 = N_Lᵀ ⋯ N_1ᵀ Γ0, N_iᵀ v = v − J_i|precᵀ (J̄_i|precᵀ v).
            let v = &mut self.projected_torque;
            v.copy_from_slice(g0);
            for level in self.levels.iter().filter(|l| l.active) {
                let jbar = level.dynamics.dynamically_consistent_inverse();
                let mut w = [0.0; 6];
                for (s, ws) in w.iter_mut().enumerate().take(level.m) {
                    *ws = (0..n).map(|c| jbar[(c, s)] * v[c]).sum();
                }
                for (c, vc) in v.iter_mut().enumerate() {
                    for (s, ws) in w.iter().enumerate().take(level.m) {
                        *vc -= level.projected[(s, c)] * ws;
                    }
                }
            }
            for (o, v) in out.iter_mut().zip(v.iter()) {
                *o += v;
            }
        }
        Ok(())
    }
}

/// The null-space torque of a joint-space posture level with desired acceleration q̈*,
/// Γ0 = A q̈* + b + g, written to `out` (n), from the joint-space model in `data`
/// ([`crate::dynamics::update_joint_space_model`]; unlike
/// [`crate::dynamics::inverse_dynamics`] it leaves `data` untouched).
///
/// Projected by the null space P_Lᵀ of a [`TaskHierarchy`] (its `gamma0`) or by Nᵀ of one
/// task, it is the bottom level J = I of the hierarchy (see the module documentation) and
/// gives P_L q̈ = P_L q̈*: the posture acceleration is achieved in the null space of the tasks
/// and the tasks are not disturbed. E.g. q̈* = −k_p (q − q_posture) − k_v q̇.
pub fn posture_torque(
    model: &Model,
    data: &Data,
    posture_acceleration: &[f64],
    out: &mut [f64],
) -> Result<()> {
    model.check_data(data)?;
    let n = model.dof();
    check_vector("posture_acceleration", posture_acceleration, n)?;
    check_len("out", out, n)?;
    let js = &data.joint_space;
    for (r, o) in out.iter_mut().enumerate() {
        let row = js.mass_matrix.row(r);
        *o = js.nonlinear_effects[r]
            + row
                .iter()
                .zip(posture_acceleration)
                .map(|(a, v)| a * v)
                .sum::<f64>();
    }
    Ok(())
}

/// X ← X N_h|prec = X − (X J̄_h|prec) J_h|prec for the first `m` rows of X (m × n).
fn project_rows(x: &mut DMatrix<f64>, m: usize, h: &Level, n: usize) {
    let jbar = h.dynamics.dynamically_consistent_inverse();
    let mut t = [[0.0; 6]; 6];
    for (r, tr) in t.iter_mut().enumerate().take(m) {
        for (s, ts) in tr.iter_mut().enumerate().take(h.m) {
            *ts = (0..n).map(|c| x[(r, c)] * jbar[(c, s)]).sum();
        }
    }
    for (r, tr) in t.iter().enumerate().take(m) {
        for c in 0..n {
            let mut s = 0.0;
            for (i, ti) in tr.iter().enumerate().take(h.m) {
                s += ti * h.projected[(i, c)];
            }
            x[(r, c)] -= s;
        }
    }
}

/// The command of a [`TaskHierarchy`] at one tick: the desired task acceleration F_k* of every
/// level (first m_k entries of each 6-vector), highest priority first.
#[derive(Debug, Clone, PartialEq)]
pub struct HierarchyCommand {
    /// F_k*, one per level.
    pub accelerations: Vec<Vector6<f64>>,
}

impl HierarchyCommand {
    /// Zero commands for `levels` levels.
    pub fn zeros(levels: usize) -> Self {
        Self {
            accelerations: vec![Vector6::zeros(); levels],
        }
    }

    /// The commands F_k* (m_k ≤ 6 entries each, the rest zero).
    ///
    /// Errors: [`OscError::DimensionMismatch`] for more than 6 entries,
    /// [`OscError::NonFinite`].
    pub fn new(accelerations: &[&[f64]]) -> Result<Self> {
        let mut c = Self::zeros(accelerations.len());
        for (a, v) in c.accelerations.iter_mut().zip(accelerations) {
            if v.len() > 6 {
                return Err(OscError::DimensionMismatch {
                    argument: "accelerations (per level)",
                    expected: 6,
                    actual: v.len(),
                });
            }
            crate::error::check_finite("accelerations", v)?;
            a.as_mut_slice()[..v.len()].copy_from_slice(v);
        }
        Ok(c)
    }
}

impl Controller for TaskHierarchy {
    type System = Model;
    type Reference = HierarchyCommand;

    /// Γ of the prioritized formulation for the state of `input` and the level commands: the
    /// joint-space model at (q, q̇) ([`update_joint_space_model`] into `data`), the posture
    /// level if configured, then [`Self::torque_from_joint_space_model`].
    ///
    /// Errors: [`OscError::DimensionMismatch`] for a command with another number of levels;
    /// otherwise as [`update_joint_space_model`] and
    /// [`Self::torque_from_joint_space_model`].
    fn torque(
        &mut self,
        model: &Model,
        data: &mut Data,
        input: &ControlInput<'_>,
        reference: &HierarchyCommand,
        out: &mut [f64],
    ) -> Result<()> {
        if reference.accelerations.len() != self.levels.len() {
            return Err(OscError::DimensionMismatch {
                argument: "accelerations (one per level)",
                expected: self.levels.len(),
                actual: reference.accelerations.len(),
            });
        }
        if model.dof() != self.n {
            return Err(OscError::WorkspaceMismatch {
                model_dof: model.dof(),
                data_dof: self.n,
            });
        }
        input.check(self.n)?;
        check_len("out", out, self.n)?;
        update_joint_space_model(model, data, input.q, input.qd)?;
        let gamma0 = match &mut self.posture {
            Some(p) => {
                let qdd = p.acceleration(input.q, input.qd)?;
                posture_torque(model, data, qdd, &mut self.posture_torque)?;
                true
            }
            None => false,
        };
        // Lend the posture torque to `project` (which borrows the whole hierarchy).
        let posture = std::mem::take(&mut self.posture_torque);
        let result = self.project(
            model,
            data,
            |k| reference.accelerations[k].as_slice(),
            gamma0.then_some(posture.as_slice()),
            out,
        );
        self.posture_torque = posture;
        result
    }
}

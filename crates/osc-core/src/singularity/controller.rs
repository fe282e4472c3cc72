//! Goal-position control with the singularity strategy of §5.2 (eq. 4.29–4.33 with
//! eq. 5.17–5.18).

use nalgebra::{DMatrix, DVector, Matrix6xX, Vector6};

use super::analysis::{SingularDirection, SingularityAnalysis};
use super::complement_basis;
use crate::controller::{ControlInput, Controller};
use crate::dynamics::update_joint_space_model;
use crate::error::check_len;
use crate::operational::controllers::{OrientationErrorKind, ServoGains, check_gain};
use crate::operational::controllers::{goal_force, select, state_from_kinematics};
use crate::operational::reference::PoseSetPoint;
use crate::operational::{Task, TaskDynamics, TaskSelection};
use crate::redundancy::PostureTask;
use crate::{Data, Model, OscError, Result};

/// The gains of the null-space handling of the singular directions (eq. 5.18) and the blending
/// band.
///
/// Along the null motion z_i paired with singular direction i the potential is
/// V0 = ½ k_p (t − t*_i)², t the displacement along z_i and t*_i its target
/// ([`SingularDirection::target`]), applied in the velocity-servo form of the goal-position law:
/// q̈0 = −k_vq (q̇ − ν q̇_d), q̇_d = (k_p/k_vq) Σ_i t*_i z_i, ν = min(1, q̇_max/|q̇_d|), i.e.
/// Γ0 = −A(∇V0 + k_vq q̇) of eq. 5.18 with ∇V0 = −ν k_p Σ t*_i z_i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingularityHandling {
    stiffness: f64,
    damping: f64,
    max_rate: f64,
    band: f64,
}

impl Default for SingularityHandling {
    /// k_p = 25 s⁻², k_vq = 10 s⁻¹, q̇_max = 1 rad/s, band b = 0.5.
    fn default() -> Self {
        Self {
            stiffness: 25.0,
            damping: 10.0,
            max_rate: 1.0,
            band: 0.5,
        }
    }
}

impl SingularityHandling {
    /// k_p (s⁻²) and k_vq (s⁻¹, > 0) of the null-motion servo, the rate limit q̇_max (rad/s,
    /// > 0) and the blending band b ∈ (0, 1] (η_in = (1 − b) η).
    ///
    /// Errors: [`OscError::InvalidArgument`], [`OscError::NonFinite`].
    pub fn new(stiffness: f64, damping: f64, max_rate: f64, band: f64) -> Result<Self> {
        check_gain("stiffness", stiffness)?;
        check_gain("damping", damping)?;
        check_gain("max_rate", max_rate)?;
        if damping == 0.0 || max_rate == 0.0 {
            return Err(OscError::InvalidArgument {
                argument: "damping",
                reason: "the damping and the rate limit of the singularity handling must be \
                         positive"
                    .into(),
            });
        }
        if !(band > 0.0 && band <= 1.0) {
            return Err(OscError::InvalidArgument {
                argument: "band",
                reason: format!("must be in (0, 1], got {band}"),
            });
        }
        Ok(Self {
            stiffness,
            damping,
            max_rate,
            band,
        })
    }

    /// k_p.
    pub fn stiffness(&self) -> f64 {
        self.stiffness
    }

    /// k_vq.
    pub fn damping(&self) -> f64 {
        self.damping
    }

    /// q̇_max.
    pub fn max_rate(&self) -> f64 {
        self.max_rate
    }

    /// b.
    pub fn band(&self) -> f64 {
        self.band
    }
}

/// What the last torque did about singularities.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SingularityReport {
    /// Number k of singular directions inside their neighbourhoods.
    pub count: usize,
    /// Those directions (first `count`), most singular first.
    pub directions: [SingularDirection; 6],
    /// The blend weights w_0 (full task) .. w_k (all k dropped), first `count + 1`.
    pub weights: [f64; 7],
    /// t*_i of each direction's potential (first `count`).
    pub targets: [f64; 6],
    /// Whether each direction's goal is reachable along its null motion (Type 1: false when the
    /// goal lies beyond the reach along the singular direction; first `count`).
    pub reachable: [bool; 6],
    /// The part of the weighted task error along the unreachable directions, |Σ d_i d_iᵀ W e|
    /// over the directions with `reachable` false (0 if all are reachable).
    pub unreachable_error: f64,
}

/// Goal-position control (§4.3.3) of a pose (or position, orientation, …) task with the
/// singularity strategy of §5.2 (module docs):
///
/// ```text
/// F* = goal-position law of eq. 4.29–4.33 (as GoalPositionController),
/// Γ  = Σ_j w_j Γ_j,   Γ_j = J_jᵀ(Λ_j F*_j + μ_j + p_j) + N_jᵀ Γ0_j,
/// J_j = K_jᵀ W J,     F*_j = K_jᵀ W F*,     Γ0_j = A q̈0_j + b + g,
/// ```
///
/// with K_j an orthonormal basis of the weighted task space without the j most singular
/// directions (Γ_0 is the full task), the weights w_j of the module docs, and q̈0_j the
/// posture's q̈0 (if any) plus the handling of the j dropped directions
/// ([`SingularityHandling`]). Γ0 carries b + g so that the null space is compensated too
/// (the reduced task is redundant). Away from every neighbourhood (k = 0) this is the
/// goal-position controller with exact Λ.
///
/// The singular directions come from a [`SingularityAnalysis`] (numeric, any arm; or the
/// closed-form PUMA 560). [`Self::report`] tells what happened at the last torque: which
/// directions were inside their neighbourhood, their type, the blend and whether each goal
/// was reachable. No allocation per cycle. The controller screens its analysis
/// ([`SingularityAnalysis::with_screening`]): a state certainly outside every neighbourhood
/// skips the SVD (same torque, less work).
#[derive(Debug, Clone)]
pub struct SingularityAwareController {
    task: Task,
    n: usize,
    m: usize,
    analysis: SingularityAnalysis,
    full: TaskDynamics,
    /// reduced[d − 1]: the reduced task of dimension d (1 ≤ d < m).
    reduced: Vec<TaskDynamics>,
    translation: ServoGains,
    rotation: ServoGains,
    v_max: f64,
    omega_max: f64,
    orientation_error: OrientationErrorKind,
    handling: SingularityHandling,
    posture: Option<PostureTask>,
    /// J0 of the task frame (for the measured twist).
    jacobian0: Matrix6xX<f64>,
    reduced_jacobian: DMatrix<f64>,
    torque_j: DVector<f64>,
    gamma0: DVector<f64>,
    qdd0: DVector<f64>,
    task_error: [f64; 6],
    report: SingularityReport,
}

impl SingularityAwareController {
    /// Goal-position control of `analysis`'s task with the translation gains (k_p, k_v) and
    /// speed limit `v_max` (m/s), the rotation gains and `omega_max` (rad/s) (`f64::MAX`: no
    /// limit), the default [`SingularityHandling`] and no posture.
    ///
    /// Errors: [`OscError::InvalidArgument`], [`OscError::NonFinite`] for bad limits.
    pub fn new(
        model: &Model,
        analysis: SingularityAnalysis,
        translation: ServoGains,
        v_max: f64,
        rotation: ServoGains,
        omega_max: f64,
    ) -> Result<Self> {
        check_gain("v_max", v_max)?;
        check_gain("omega_max", omega_max)?;
        let task = *analysis.task();
        let (n, m) = (model.dof(), task.dim());
        let mut reduced = Vec::with_capacity(m.saturating_sub(1));
        for d in 1..m {
            let axes: Vec<Vector6<f64>> = (0..d)
                .map(|i| {
                    let mut e = Vector6::zeros();
                    e[i] = 1.0;
                    e
                })
                .collect();
            let t = Task {
                frame: task.frame,
                selection: TaskSelection::directions(&axes)?,
            };
            reduced.push(TaskDynamics::new(model, t)?);
        }
        Ok(Self {
            task,
            n,
            m,
            analysis: analysis.with_screening(true),
            full: TaskDynamics::new(model, task)?,
            reduced,
            translation,
            rotation,
            v_max,
            omega_max,
            orientation_error: OrientationErrorKind::default(),
            handling: SingularityHandling::default(),
            posture: None,
            jacobian0: Matrix6xX::zeros(n),
            reduced_jacobian: DMatrix::zeros(m, n),
            torque_j: DVector::zeros(n),
            gamma0: DVector::zeros(n),
            qdd0: DVector::zeros(n),
            task_error: [0.0; 6],
            report: SingularityReport::default(),
        })
    }

    /// The same with other handling gains.
    pub fn with_handling(mut self, handling: SingularityHandling) -> Self {
        self.handling = handling;
        self
    }

    /// The same with a null-space posture (redundant arms): its q̈0 is added to every Γ0_j.
    ///
    /// Errors: [`OscError::DimensionMismatch`] for a posture of another number of joints.
    pub fn with_posture(mut self, posture: PostureTask) -> Result<Self> {
        posture.check_dof(self.n)?;
        self.posture = Some(posture);
        Ok(self)
    }

    /// Sets or (`None`) removes the null-space posture.
    ///
    /// Errors: [`OscError::DimensionMismatch`] for a posture of another number of joints.
    pub fn set_posture(&mut self, posture: Option<PostureTask>) -> Result<()> {
        if let Some(p) = &posture {
            p.check_dof(self.n)?;
        }
        self.posture = posture;
        Ok(())
    }

    /// The formula for δΦ.
    pub fn with_orientation_error(mut self, kind: OrientationErrorKind) -> Self {
        self.orientation_error = kind;
        self
    }

    /// The handling gains.
    pub fn handling(&self) -> &SingularityHandling {
        &self.handling
    }

    /// The analysis of the last torque.
    pub fn analysis(&self) -> &SingularityAnalysis {
        &self.analysis
    }

    /// The full task's dynamics: J and J̇q̇ of the last torque; Λ, J̄, μ and p of the last
    /// torque in which the full task took part (weight w_0 > 0; deep inside a neighbourhood
    /// they are not computed).
    pub fn task_dynamics(&self) -> &TaskDynamics {
        &self.full
    }

    /// The reduced task's dynamics of dimension `dim` (1 ≤ dim < m) at the last torque that
    /// used it.
    pub fn reduced_task_dynamics(&self, dim: usize) -> Option<&TaskDynamics> {
        dim.checked_sub(1).and_then(|i| self.reduced.get(i))
    }

    /// What the last torque did about singularities.
    pub fn report(&self) -> &SingularityReport {
        &self.report
    }

    /// The full task's dynamics and its Γ_0 (into `out`) with Γ0 = A q̈0_posture + b + g
    /// projected (eq. 5.11).
    fn full_task_torque(
        &mut self,
        model: &Model,
        data: &Data,
        qd: &[f64],
        f_star: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        let m = self.m;
        self.full.update_dynamics(model, data)?;
        let mut force = [0.0; 6];
        self.full.decoupling_force(f_star, &mut force[..m])?;
        self.full.joint_torque(&force[..m], out)?;
        if self.n > m {
            self.fill_gamma0(data, qd, 0);
            self.full
                .add_null_space_torque(self.gamma0.as_slice(), out)?;
        }
        Ok(())
    }

    /// gamma0 = A (q̈0_posture + handling of the first `dropped` directions) + b + g.
    fn fill_gamma0(&mut self, data: &Data, qd: &[f64], dropped: usize) {
        let js = &data.joint_space;
        self.qdd0.fill(0.0);
        if let Some(p) = &self.posture {
            for (a, p) in self.qdd0.iter_mut().zip(p.last_acceleration()) {
                *a += p;
            }
        }
        if dropped > 0 {
            // q̈0 = ν k_p Σ t*_i z_i − k_vq q̇ (the velocity is added by the caller's q̇ term).
            let h = &self.handling;
            let mut rate2 = 0.0;
            for r in 0..self.n {
                let v: f64 = (0..self.report.count)
                    .map(|i| self.report.targets[i] * self.analysis.null_motion(i)[r])
                    .sum();
                rate2 += (h.stiffness / h.damping * v).powi(2);
            }
            let nu = if rate2.sqrt() > h.max_rate {
                h.max_rate / rate2.sqrt()
            } else {
                1.0
            };
            for r in 0..self.n {
                let v: f64 = (0..dropped)
                    .map(|i| self.report.targets[i] * self.analysis.null_motion(i)[r])
                    .sum();
                self.qdd0[r] += nu * h.stiffness * v - h.damping * qd[r];
            }
        }
        self.gamma0.gemv(1.0, &js.mass_matrix, &self.qdd0, 0.0);
        for (g, b) in self.gamma0.iter_mut().zip(js.nonlinear_effects.iter()) {
            *g += b;
        }
    }
}

/// smoothstep of (r − lo)/(hi − lo), clamped to [0, 1].
fn smoothstep(r: f64, lo: f64, hi: f64) -> f64 {
    let t = ((r - lo) / (hi - lo)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

impl Controller for SingularityAwareController {
    type System = Model;
    type Reference = PoseSetPoint;

    /// Γ for the state of `input` and the goal pose, written to `out` (n).
    ///
    /// Errors: [`OscError::WorkspaceMismatch`], [`OscError::DimensionMismatch`],
    /// [`OscError::NonFinite`], [`OscError::InvalidArgument`] for a goal orientation that is
    /// not a rotation, [`OscError::SingularMatrix`], [`OscError::NoConvergence`].
    fn torque(
        &mut self,
        model: &Model,
        data: &mut Data,
        input: &ControlInput<'_>,
        goal: &PoseSetPoint,
        out: &mut [f64],
    ) -> Result<()> {
        model.check_data(data)?;
        if model.dof() != self.n {
            return Err(OscError::WorkspaceMismatch {
                model_dof: model.dof(),
                data_dof: self.n,
            });
        }
        input.check(self.n)?;
        check_len("out", out, self.n)?;
        let (q, qd) = (input.q, input.qd);
        let (n, m) = (self.n, self.m);
        update_joint_space_model(model, data, q, qd)?;
        // J and J̇q̇ now; Λ, J̄, μ, p only if the full task takes part (w_0 > 0).
        self.full.update_kinematics(model, data)?;
        if let Some(p) = &mut self.posture {
            p.acceleration(q, qd)?;
        }
        // The measured operational state and the goal-position command (as GoalPositionController).
        let pose = state_from_kinematics(model, data, qd, self.task.frame, &mut self.jacobian0);
        let (v, w) = (pose.linear_velocity, pose.angular_velocity);
        let delta_phi = self
            .orientation_error
            .delta_phi(&pose.rotation, &goal.orientation)?;
        let mut e6 = Vector6::zeros();
        e6.fixed_rows_mut::<3>(0)
            .copy_from(&(pose.position - goal.position));
        e6.fixed_rows_mut::<3>(3).copy_from(&delta_phi);
        let (f6, _, _) = goal_force(
            (&self.translation, self.v_max),
            (&self.rotation, self.omega_max),
            (&pose.position, &v, &goal.position),
            &w,
            || Ok(delta_phi),
        )?;
        let (e, f_star) = (
            select(&self.task.selection, &e6),
            select(&self.task.selection, &f6),
        );
        self.task_error = e;
        // The singular directions inside their neighbourhoods.
        let k = self.analysis.update_from_kinematics(
            model,
            data,
            q,
            Some(self.full.jacobian().as_view()),
        )?;
        self.report = SingularityReport {
            count: k,
            ..SingularityReport::default()
        };
        if k == 0 {
            self.report.weights[0] = 1.0;
            return self.full_task_torque(model, data, qd, &f_star[..m], out);
        }
        let mut weights = [1.0; 6];
        weights[..m].copy_from_slice(self.analysis.detector().weights());
        let (mut ew, mut fw) = ([0.0; 6], [0.0; 6]);
        for r in 0..m {
            ew[r] = weights[r] * e[r];
            fw[r] = weights[r] * f_star[r];
        }
        let eta = self.analysis.threshold();
        let eta_in = (1.0 - self.handling.band) * eta;
        let mut beta = [1.0; 6];
        let mut unreachable = Vector6::zeros();
        for (i, d) in self.analysis.directions().iter().enumerate() {
            self.report.directions[i] = *d;
            let (t, ok) = d.target(&ew[..m], &fw[..m]);
            self.report.targets[i] = t;
            self.report.reachable[i] = ok;
            if !ok {
                let along: f64 = (0..m).map(|r| d.weighted_direction[r] * ew[r]).sum();
                unreachable += d.weighted_direction * along;
            }
            beta[i] = smoothstep(d.ratio, eta_in, eta);
        }
        self.report.unreachable_error = unreachable.norm();
        // w_0 = β_1, w_j = β_{j+1} − β_j, w_k = 1 − β_k (β non-decreasing: most singular first).
        let mut wsum = [0.0; 7];
        wsum[0] = beta[0];
        for j in 1..k {
            wsum[j] = (beta[j] - beta[j - 1]).max(0.0);
        }
        wsum[k] = 1.0 - beta[k - 1];
        self.report.weights = wsum;
        out.fill(0.0);
        if wsum[0] > 0.0 {
            let mut t = std::mem::take(&mut self.torque_j);
            self.full_task_torque(model, data, qd, &f_star[..m], t.as_mut_slice())?;
            for (o, t) in out.iter_mut().zip(t.iter()) {
                *o += wsum[0] * t;
            }
            self.torque_j = t;
        }
        let mut dropped_dirs = [Vector6::zeros(); 6];
        for j in 1..=k {
            if wsum[j] <= 0.0 {
                continue;
            }
            for (i, dd) in dropped_dirs.iter_mut().enumerate().take(j) {
                *dd = self.analysis.directions()[i].weighted_direction;
            }
            let mut basis = [Vector6::zeros(); 6];
            let rows = complement_basis(&dropped_dirs[..j], m, &mut basis);
            self.fill_gamma0(data, qd, j);
            let mut t = std::mem::take(&mut self.torque_j);
            if rows == 0 {
                t.copy_from(&self.gamma0);
            } else {
                let jac = self.full.jacobian();
                let bias = self.full.bias_acceleration();
                let mut bias_j = [0.0; 6];
                let mut fj = [0.0; 6];
                for (r, b) in basis.iter().enumerate().take(rows) {
                    for c in 0..n {
                        self.reduced_jacobian[(r, c)] =
                            (0..m).map(|i| b[i] * weights[i] * jac[(i, c)]).sum();
                    }
                    bias_j[r] = (0..m).map(|i| b[i] * weights[i] * bias[i]).sum();
                    fj[r] = (0..m).map(|i| b[i] * fw[i]).sum();
                }
                let td = &mut self.reduced[rows - 1];
                td.update_with_jacobian(
                    model,
                    data,
                    self.reduced_jacobian.view((0, 0), (rows, n)),
                    &bias_j[..rows],
                )?;
                let mut force = [0.0; 6];
                td.decoupling_force(&fj[..rows], &mut force[..rows])?;
                td.joint_torque(&force[..rows], t.as_mut_slice())?;
                td.add_null_space_torque(self.gamma0.as_slice(), t.as_mut_slice())?;
            }
            for (o, t) in out.iter_mut().zip(t.iter()) {
                *o += wsum[j] * t;
            }
            self.torque_j = t;
        }
        Ok(())
    }

    fn task_error(&self) -> &[f64] {
        &self.task_error[..self.m]
    }
}

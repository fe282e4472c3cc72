//! Dynamic decoupling of the end effector (§4.3.2): F = Λ̂F* + μ̂ + p̂ (eq. 4.21),
//! Γ = JᵀF (eq. 4.18), plus a null-space torque NᵀΓ0 (eq. 5.11) for redundant arms. The
//! building block of the goal-position, trajectory-tracking, unified and two-rate controllers.

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6xX, Vector3, Vector6};

use crate::dynamics::update_joint_space_model;
use crate::error::{check_len, check_vector};
use crate::kinematics::{forward_kinematics, frame_jacobian_from_kinematics};
use crate::operational::{InversionPolicy, Task, TaskConditioning, TaskDynamics, TaskSelection};
use crate::{Data, FrameId, Model, OscError, Result};

/// The measured operational state of a task frame: the pose (x_p, R) and the velocities
/// ϑ = (v; ω) = J0 q̇ (eq. 4.43) of its origin, all in the base frame R0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperationalState {
    /// x_p, position of the frame origin.
    pub position: Vector3<f64>,
    /// R, orientation of the frame (columns s1, s2, s3).
    pub rotation: Matrix3<f64>,
    /// v, linear velocity of the frame origin.
    pub linear_velocity: Vector3<f64>,
    /// ω, angular velocity of the frame.
    pub angular_velocity: Vector3<f64>,
}

impl Default for OperationalState {
    fn default() -> Self {
        Self {
            position: Vector3::zeros(),
            rotation: Matrix3::identity(),
            linear_velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
        }
    }
}

impl OperationalState {
    /// ϑ = (v; ω), the 6-vector of eq. 4.43.
    #[inline]
    pub fn twist(&self) -> Vector6<f64> {
        let mut t = Vector6::zeros();
        t.fixed_rows_mut::<3>(0).copy_from(&self.linear_velocity);
        t.fixed_rows_mut::<3>(3).copy_from(&self.angular_velocity);
        t
    }
}

/// A second model, with the same kinematics as the robot and perturbed dynamic parameters
/// (e.g. from [`Model::map_inertias`]), from which a controller takes its estimates Λ̂, μ̂, p̂
/// and ĝ (eq. 4.22–4.26), with its own workspace.
#[derive(Debug, Clone)]
pub(super) struct EstimateModel {
    pub(super) model: Model,
    pub(super) data: Data,
}

impl EstimateModel {
    /// `estimate` as the dynamic model of `plant`, whose kinematics it must share.
    pub(super) fn new(plant: &Model, estimate: Model) -> Result<Self> {
        check_same_kinematics(plant, &estimate)?;
        let data = estimate.create_data();
        Ok(Self {
            model: estimate,
            data,
        })
    }
}

/// Checks that `estimate` has the kinematics of `plant`: same tree, joint types, axes and
/// placements, and the same frames. Inertias, rotor inertias, friction, limits and gravity may
/// differ.
fn check_same_kinematics(plant: &Model, estimate: &Model) -> Result<()> {
    let mismatch = |reason: String| {
        Err(OscError::InvalidArgument {
            argument: "estimate",
            reason,
        })
    };
    if plant.dof() != estimate.dof() || plant.parents() != estimate.parents() {
        return mismatch(format!(
            "the estimate model must have the robot's kinematic tree ({} dof, got {})",
            plant.dof(),
            estimate.dof()
        ));
    }
    for (i, (a, b)) in plant.joints().iter().zip(estimate.joints()).enumerate() {
        if a.kind != b.kind || a.axis != b.axis || a.placement != b.placement {
            return mismatch(format!("joint {i} differs in type, axis or placement"));
        }
    }
    if plant.frames().len() != estimate.frames().len() {
        return mismatch("the estimate model must have the robot's frames".into());
    }
    for (a, b) in plant.frames().iter().zip(estimate.frames()) {
        if a.body != b.body || a.placement != b.placement {
            return mismatch(format!("frame `{}` differs", a.name));
        }
    }
    Ok(())
}

/// Checks the per-cycle inputs of a controller: `model`/`data` of `n` dof, q, q̇ (n) and the
/// output `out` (n).
pub(super) fn check_cycle(
    model: &Model,
    data: &Data,
    n: usize,
    q: &[f64],
    qd: &[f64],
    out: &[f64],
) -> Result<()> {
    model.check_data(data)?;
    if model.dof() != n {
        return Err(OscError::WorkspaceMismatch {
            model_dof: model.dof(),
            data_dof: n,
        });
    }
    check_vector("q", q, n)?;
    check_vector("qd", qd, n)?;
    check_len("out", out, n)
}

/// Forward kinematics at q on (`model`, `data`), the basic Jacobian J0 of `frame` copied into
/// `jacobian0`, and the state (x_p, R, ϑ = J0 q̇). O(n); the inputs must have been checked.
pub(super) fn measure_state(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    frame: FrameId,
    jacobian0: &mut Matrix6xX<f64>,
) -> Result<OperationalState> {
    forward_kinematics(model, data, q)?;
    jacobian0.copy_from(frame_jacobian_from_kinematics(model, data, frame));
    let pose = &data.frame_poses[frame.0];
    let mut twist = [0.0; 6];
    for (c, qdc) in qd.iter().enumerate() {
        for (r, t) in twist.iter_mut().enumerate() {
            *t += jacobian0[(r, c)] * qdc;
        }
    }
    Ok(OperationalState {
        position: pose.translation,
        rotation: pose.rotation,
        linear_velocity: Vector3::new(twist[0], twist[1], twist[2]),
        angular_velocity: Vector3::new(twist[3], twist[4], twist[5]),
    })
}

/// The task components S x₆ of an operational 6-vector (first `selection.dim()` entries).
#[inline]
pub(super) fn select(selection: &TaskSelection, x: &Vector6<f64>) -> [f64; 6] {
    let mut out = [0.0; 6];
    for (r, o) in out.iter_mut().enumerate().take(selection.dim()) {
        *o = selection.select(r, x.as_slice());
    }
    out
}

/// Γ = Jᵀ F with J = S J0 (eq. 4.18): Γ_c = Σ_r F_r (S_r J0[:, c]), written to `out` (n).
pub(super) fn selected_jacobian_transpose_mul(
    selection: &TaskSelection,
    jacobian0: &Matrix6xX<f64>,
    force: &[f64],
    out: &mut [f64],
) {
    let mut col = [0.0; 6];
    for (c, o) in out.iter_mut().enumerate() {
        col.copy_from_slice(jacobian0.column(c).as_slice());
        *o = force
            .iter()
            .enumerate()
            .map(|(r, f)| f * selection.select(r, &col))
            .sum();
    }
}

/// What the null-space input holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum NullSpaceInput {
    /// No null-space torque.
    None,
    /// Γ0 itself.
    Torque,
    /// q̈0, with Γ0 = Â q̈0.
    Acceleration,
}

/// Dynamic decoupling of a task (§4.3.2):
///
/// ```text
/// F = Λ̂(x) F* + μ̂(x, ẋ) + p̂(x)   (eq. 4.21),      Γ = Jᵀ(q) F + Nᵀ(q) Γ0   (eq. 4.18, 5.11),
/// ```
///
/// with Nᵀ = I − Jᵀ J̄ᵀ the dynamically consistent null-space projector (§5.1) and Γ0 a
/// null-space torque supplied by the caller (posture, joint limits, dissipation: see the
/// redundancy module). With exact estimates the end effector behaves as the unit mass
/// I ẍ = F* (eq. 4.27), whatever Γ0; with estimates it obeys ẍ = G F* + η (eq. 4.22–4.26),
/// G = Λ⁻¹Λ̂, η = Λ⁻¹(μ̃ + p̃).
///
/// **Estimates.** By default Λ̂, μ̂, p̂ are those of the model passed to each call (exact
/// decoupling when it is the robot's model). [`Self::with_estimate_model`] holds instead a
/// second model with the same kinematics and other dynamic parameters (e.g. built with
/// [`Model::map_inertias`]) and takes Λ̂, μ̂, p̂ and Â from it. μ̂ can be switched off
/// ([`Self::with_coriolis_compensation`]): the notes advise it when μ̂ is poor, since a bad μ̂
/// can destabilise the damping (end of §4.3.2). p̂ can be switched off too.
///
/// **Cycle.** [`Self::compute`] = [`Self::update`] (the dynamic estimate and the measured state
/// at (q, q̇)) followed by [`Self::torque`] (F and Γ for a given F*). The other controllers call
/// the two halves themselves. The kinematics (x, R, J, ϑ = J q̇) always come from the model and
/// workspace passed to the call; the dynamics from the estimate model if one is held. Without
/// an estimate model, `data` receives the full joint-space model at (q, q̇)
/// ([`update_joint_space_model`]); with one, `data` receives forward kinematics only.
///
/// No allocation after construction.
#[derive(Debug, Clone)]
pub struct DynamicDecoupling {
    task: Task,
    n: usize,
    dynamics: TaskDynamics,
    estimate: Option<EstimateModel>,
    coriolis_compensation: bool,
    gravity_compensation: bool,
    mass_matrix: DMatrix<f64>,
    jacobian0: Matrix6xX<f64>,
    state: OperationalState,
    null_space: NullSpaceInput,
    null_space_input: DVector<f64>,
    gamma0: DVector<f64>,
    zero_velocity: DVector<f64>,
    f_star: [f64; 6],
    force: [f64; 6],
    model_ready: bool,
    state_ready: bool,
}

impl DynamicDecoupling {
    /// Decoupling of `task` on `model`, with the model's own dynamics as estimates, μ̂ and p̂
    /// on, no null-space torque and the default [`InversionPolicy`].
    ///
    /// Errors: [`OscError::IndexOutOfRange`] for a frame the model does not have.
    pub fn new(model: &Model, task: Task) -> Result<Self> {
        let n = model.dof();
        let dynamics = TaskDynamics::new(model, task)?;
        Ok(Self {
            task,
            n,
            dynamics,
            estimate: None,
            coriolis_compensation: true,
            gravity_compensation: true,
            mass_matrix: DMatrix::zeros(n, n),
            jacobian0: Matrix6xX::zeros(n),
            state: OperationalState::default(),
            null_space: NullSpaceInput::None,
            null_space_input: DVector::zeros(n),
            gamma0: DVector::zeros(n),
            zero_velocity: DVector::zeros(n),
            f_star: [0.0; 6],
            force: [0.0; 6],
            model_ready: false,
            state_ready: false,
        })
    }

    /// Takes Λ̂, μ̂, p̂ (and Â for [`Self::set_null_space_acceleration`]) from `estimate`, a
    /// model with the kinematics of `model` (the robot) and other dynamic parameters, e.g.
    /// `model.map_inertias(|_, i| scaled(i))` (eq. 4.22–4.26).
    ///
    /// Errors: [`OscError::InvalidArgument`] if the kinematics differ (tree, joint types, axes,
    /// placements or frames).
    pub fn with_estimate_model(mut self, model: &Model, estimate: Model) -> Result<Self> {
        self.check_model(model)?;
        self.estimate = Some(EstimateModel::new(model, estimate)?);
        self.model_ready = false;
        Ok(self)
    }

    /// Switches μ̂ in eq. 4.21 on (default) or off (§4.3.2: better no μ̂ than a poor one).
    pub fn with_coriolis_compensation(mut self, on: bool) -> Self {
        self.coriolis_compensation = on;
        self
    }

    /// Switches p̂ in eq. 4.21 on (default) or off.
    pub fn with_gravity_compensation(mut self, on: bool) -> Self {
        self.gravity_compensation = on;
        self
    }

    /// The inversion policy for Λ̂ = (J Â⁻¹ Jᵀ)⁻¹ near singularities.
    ///
    /// Errors: as [`TaskDynamics::with_policy`].
    pub fn with_policy(mut self, policy: InversionPolicy) -> Result<Self> {
        self.dynamics = self.dynamics.clone().with_policy(policy)?;
        Ok(self)
    }

    /// The task.
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// Task dimension m.
    pub fn dim(&self) -> usize {
        self.task.dim()
    }

    /// Number of joints n.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// Whether μ̂ is compensated.
    pub fn coriolis_compensation(&self) -> bool {
        self.coriolis_compensation
    }

    /// Whether p̂ is compensated.
    pub fn gravity_compensation(&self) -> bool {
        self.gravity_compensation
    }

    /// The estimate model, if one is held.
    pub fn estimate_model(&self) -> Option<&Model> {
        self.estimate.as_ref().map(|e| &e.model)
    }

    /// Γ0 (n) to be projected into the dynamically consistent null space, Γ += NᵀΓ0, from the
    /// next [`Self::torque`] on (until changed or cleared).
    ///
    /// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`].
    pub fn set_null_space_torque(&mut self, gamma0: &[f64]) -> Result<()> {
        check_vector("gamma0", gamma0, self.n)?;
        self.null_space_input.copy_from_slice(gamma0);
        self.null_space = NullSpaceInput::Torque;
        Ok(())
    }

    /// A null-space input given as a joint acceleration q̈0: Γ0 = Â q̈0 with Â the mass matrix
    /// (estimate) of the last [`Self::update_model`], then Γ += NᵀΓ0. For instance the posture
    /// torque Γ0 = −Â(k_p(q − q0) + k_v q̇) of §5.1 is q̈0 = −k_p(q − q0) − k_v q̇.
    ///
    /// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`].
    pub fn set_null_space_acceleration(&mut self, qdd0: &[f64]) -> Result<()> {
        check_vector("qdd0", qdd0, self.n)?;
        self.null_space_input.copy_from_slice(qdd0);
        self.null_space = NullSpaceInput::Acceleration;
        Ok(())
    }

    /// No null-space torque.
    pub fn clear_null_space(&mut self) {
        self.null_space = NullSpaceInput::None;
    }

    /// [`Self::update_model`] and [`Self::update_state`] at (q, q̇).
    ///
    /// Errors: as those two.
    pub fn update(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
    ) -> Result<TaskConditioning> {
        let conditioning = self.update_model(model, data, q, qd)?;
        self.update_state(model, data, q, qd)?;
        Ok(conditioning)
    }

    /// The dynamic estimates at (q, q̇): the joint-space model of the estimate (or of `model`
    /// in `data` when none is held), then Λ̂, J̄, μ̂, p̂ of the task ([`TaskDynamics::update`])
    /// and a copy of Â.
    ///
    /// Errors: [`OscError::WorkspaceMismatch`], [`OscError::DimensionMismatch`],
    /// [`OscError::NonFinite`], [`OscError::SingularMatrix`].
    pub fn update_model(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
    ) -> Result<TaskConditioning> {
        self.refresh(model, data, q, Some(qd))
    }

    /// [`Self::update_model`] at (q, q̇ = 0): the configuration-dependent coefficients only
    /// (μ̂ of the task is then zero).
    pub(super) fn update_configuration(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
    ) -> Result<TaskConditioning> {
        self.refresh(model, data, q, None)
    }

    /// The body of [`Self::update_model`]; `qd = None` stands for q̇ = 0.
    fn refresh(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: Option<&[f64]>,
    ) -> Result<TaskConditioning> {
        self.check_model(model)?;
        model.check_data(data)?;
        let qd = qd.unwrap_or(self.zero_velocity.as_slice());
        let (m, d) = match &mut self.estimate {
            Some(e) => (&e.model, &mut e.data),
            None => (model, data),
        };
        update_joint_space_model(m, d, q, qd)?;
        let conditioning = self.dynamics.update(m, d)?;
        self.mass_matrix.copy_from(&d.joint_space.mass_matrix);
        self.model_ready = true;
        Ok(conditioning)
    }

    /// Runs `f` on the model and workspace the dynamic estimates come from (the estimate model,
    /// or `model`/`data`) and the task dynamics.
    pub(super) fn with_dynamics<R>(
        &mut self,
        model: &Model,
        data: &mut Data,
        f: impl FnOnce(&Model, &mut Data, &TaskDynamics) -> R,
    ) -> R {
        match &mut self.estimate {
            Some(e) => f(&e.model, &mut e.data, &self.dynamics),
            None => f(model, data, &self.dynamics),
        }
    }

    /// The measured state at (q, q̇): forward kinematics on (`model`, `data`), J0 of the task
    /// frame and ϑ = J0 q̇. O(n), no dynamics.
    ///
    /// Errors: [`OscError::WorkspaceMismatch`], [`OscError::DimensionMismatch`],
    /// [`OscError::NonFinite`].
    pub fn update_state(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
    ) -> Result<&OperationalState> {
        self.check_model(model)?;
        model.check_data(data)?;
        check_vector("q", q, self.n)?;
        check_vector("qd", qd, self.n)?;
        self.state = measure_state(model, data, q, qd, self.task.frame, &mut self.jacobian0)?;
        self.state_ready = true;
        Ok(&self.state)
    }

    /// The state measured by the last [`Self::update_state`].
    pub fn state(&self) -> &OperationalState {
        &self.state
    }

    /// The basic Jacobian J0 (6 × n) of the task frame at the last [`Self::update_state`].
    pub fn basic_jacobian(&self) -> &Matrix6xX<f64> {
        &self.jacobian0
    }

    /// The task dynamics of the estimate (Λ̂, J̄, μ̂, p̂) at the last [`Self::update_model`].
    pub fn task_dynamics(&self) -> &TaskDynamics {
        &self.dynamics
    }

    /// Â, the estimate's mass matrix at the last [`Self::update_model`].
    pub fn mass_matrix_estimate(&self) -> &DMatrix<f64> {
        &self.mass_matrix
    }

    /// F* of the last [`Self::torque`] (m).
    pub fn acceleration_command(&self) -> &[f64] {
        &self.f_star[..self.dim()]
    }

    /// F of the last [`Self::torque`] (m).
    pub fn force(&self) -> &[f64] {
        &self.force[..self.dim()]
    }

    /// Γ = JᵀF + NᵀΓ0 with F = Λ̂F* + μ̂ + p̂ (eq. 4.21, 4.18, 5.11), from the estimates of
    /// the last [`Self::update_model`] and the Jacobian of the last [`Self::update_state`].
    /// `f_star` has m entries; Γ is written to `out` (n).
    ///
    /// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`],
    /// [`OscError::InvalidArgument`] before the first update.
    pub fn torque(&mut self, f_star: &[f64], out: &mut [f64]) -> Result<()> {
        self.apply(f_star, None, None, out)
    }

    /// As [`Self::torque`] with an operational force added to F:
    /// F = Λ̂F* + μ̂ + p̂ + `additional_force` (m), e.g. the sensed contact force of eq. 4.52.
    ///
    /// Errors: as [`Self::torque`].
    pub fn torque_with_force(
        &mut self,
        f_star: &[f64],
        additional_force: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        self.apply(f_star, Some(additional_force), None, out)
    }

    /// [`Self::update`] at (q, q̇) then [`Self::torque`] for F* = `f_star` (m).
    ///
    /// Errors: as those two.
    pub fn compute(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
        f_star: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        check_cycle(model, data, self.n, q, qd, out)?;
        self.update(model, data, q, qd)?;
        self.torque(f_star, out)
    }

    /// F = Λ̂F* + μ + p̂ + extra and Γ = JᵀF + NᵀΓ0, with μ = μ̂ of the task dynamics or the
    /// given `coriolis` (m) (and neither if μ̂ compensation is off).
    pub(super) fn apply(
        &mut self,
        f_star: &[f64],
        additional_force: Option<&[f64]>,
        coriolis: Option<&[f64]>,
        out: &mut [f64],
    ) -> Result<()> {
        let m = self.dim();
        check_vector("f_star", f_star, m)?;
        if let Some(extra) = additional_force {
            check_vector("additional_force", extra, m)?;
        }
        if let Some(mu) = coriolis {
            check_vector("coriolis", mu, m)?;
        }
        check_len("out", out, self.n)?;
        if !(self.model_ready && self.state_ready) {
            return Err(OscError::InvalidArgument {
                argument: "self",
                reason: "update the dynamic model and the state before computing torques".into(),
            });
        }
        let lambda = self.dynamics.inertia();
        let mu = coriolis.unwrap_or(self.dynamics.coriolis_centrifugal_force().as_slice());
        let p = self.dynamics.gravity_force();
        for r in 0..m {
            let mut f: f64 = (0..m).map(|k| lambda[(r, k)] * f_star[k]).sum();
            if self.coriolis_compensation {
                f += mu[r];
            }
            if self.gravity_compensation {
                f += p[r];
            }
            if let Some(extra) = additional_force {
                f += extra[r];
            }
            self.force[r] = f;
            self.f_star[r] = f_star[r];
        }
        selected_jacobian_transpose_mul(
            &self.task.selection,
            &self.jacobian0,
            &self.force[..m],
            out,
        );
        match self.null_space {
            NullSpaceInput::None => {}
            NullSpaceInput::Torque => {
                self.gamma0.copy_from(&self.null_space_input);
            }
            NullSpaceInput::Acceleration => {
                self.gamma0
                    .gemv(1.0, &self.mass_matrix, &self.null_space_input, 0.0);
            }
        }
        if self.null_space != NullSpaceInput::None {
            self.dynamics
                .add_null_space_torque(self.gamma0.as_slice(), out)?;
        }
        Ok(())
    }

    fn check_model(&self, model: &Model) -> Result<()> {
        if model.dof() != self.n {
            return Err(OscError::WorkspaceMismatch {
                model_dof: model.dof(),
                data_dof: self.n,
            });
        }
        Ok(())
    }
}

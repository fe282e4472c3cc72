//! Dynamic decoupling of the end effector (§4.3.2): F = Λ̂F* + μ̂ + p̂ (eq. 4.21),
//! Γ = JᵀF (eq. 4.18), plus a null-space torque NᵀΓ0 (eq. 5.11) for redundant arms. The
//! building block of the goal-position, trajectory-tracking, unified and two-rate controllers.

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6xX, Vector3, Vector6};

use crate::controller::{ControlInput, Controller, EstimateModel};
use crate::dynamics::update_joint_space_model;
use crate::error::{check_len, check_vector};
use crate::kinematics::{forward_kinematics, frame_jacobian_from_kinematics};
use crate::operational::{InversionPolicy, Task, TaskConditioning, TaskDynamics, TaskSelection};
use crate::redundancy::PostureTask;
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

/// Checks the per-cycle inputs of a controller: `model`/`data` of `n` dof, the input (q, q̇ of
/// n finite entries, finite time and wrenches) and the output `out` (n).
pub(super) fn check_cycle(
    model: &Model,
    data: &Data,
    n: usize,
    input: &ControlInput<'_>,
    out: &[f64],
) -> Result<()> {
    model.check_data(data)?;
    if model.dof() != n {
        return Err(OscError::WorkspaceMismatch {
            model_dof: model.dof(),
            data_dof: n,
        });
    }
    input.check(n)?;
    check_len("out", out, n)
}

/// Forward kinematics at q on (`model`, `data`), then [`state_from_kinematics`]. O(n); the
/// inputs must have been checked.
pub(super) fn measure_state(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    frame: FrameId,
    jacobian0: &mut Matrix6xX<f64>,
) -> Result<OperationalState> {
    forward_kinematics(model, data, q)?;
    Ok(state_from_kinematics(model, data, qd, frame, jacobian0))
}

/// The basic Jacobian J0 of `frame` at the kinematic state in `data` (forward kinematics done),
/// copied into `jacobian0`, and the state (x_p, R, ϑ = J0 q̇). O(n); the inputs must have been
/// checked.
pub(crate) fn state_from_kinematics(
    model: &Model,
    data: &mut Data,
    qd: &[f64],
    frame: FrameId,
    jacobian0: &mut Matrix6xX<f64>,
) -> OperationalState {
    jacobian0.copy_from(frame_jacobian_from_kinematics(model, data, frame));
    let pose = &data.frame_poses[frame.0];
    let mut twist = [0.0; 6];
    for (c, qdc) in qd.iter().enumerate() {
        for (r, t) in twist.iter_mut().enumerate() {
            *t += jacobian0[(r, c)] * qdc;
        }
    }
    OperationalState {
        position: pose.translation,
        rotation: pose.rotation,
        linear_velocity: Vector3::new(twist[0], twist[1], twist[2]),
        angular_velocity: Vector3::new(twist[3], twist[4], twist[5]),
    }
}

/// The task components S x₆ of an operational 6-vector (first `selection.dim()` entries).
#[inline]
pub(crate) fn select(selection: &TaskSelection, x: &Vector6<f64>) -> [f64; 6] {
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

/// The explicit null-space input set by the caller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum NullSpaceInput {
    /// None: Γ0 comes from the posture task, if one is configured.
    None,
    /// Γ0 itself.
    Torque,
    /// q̈0, with Γ0 = Â q̈0.
    Acceleration,
}

/// The command of dynamic decoupling at one tick (its [`Controller::Reference`]): F*, the
/// input of the decoupled unit-mass system I ẍ = F* (eq. 4.27), and an operational force added
/// to F (e.g. a sensed contact force, eq. 4.52). Only the first m entries (the task dimension)
/// are used; in the task's coordinates S x₆.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TaskCommand {
    /// F* (first m entries).
    pub acceleration: Vector6<f64>,
    /// The force added to F = Λ̂F* + μ̂ + p̂ (first m entries; zero for none).
    pub force: Vector6<f64>,
}

impl TaskCommand {
    /// F* = `acceleration` (m ≤ 6 entries, the rest zero) and no added force.
    ///
    /// Errors: [`OscError::DimensionMismatch`] for more than 6 entries, [`OscError::NonFinite`].
    pub fn new(acceleration: &[f64]) -> Result<Self> {
        let mut c = Self::default();
        c.set_acceleration(acceleration)?;
        Ok(c)
    }

    /// Sets F* (m ≤ 6 entries, the rest zero).
    ///
    /// Errors: [`OscError::DimensionMismatch`] for more than 6 entries, [`OscError::NonFinite`].
    pub fn set_acceleration(&mut self, acceleration: &[f64]) -> Result<()> {
        fill_six("acceleration", acceleration, &mut self.acceleration)
    }

    /// Sets the added force (m ≤ 6 entries, the rest zero).
    ///
    /// Errors: as [`Self::set_acceleration`].
    pub fn set_force(&mut self, force: &[f64]) -> Result<()> {
        fill_six("force", force, &mut self.force)
    }
}

/// `out` = `values` padded with zeros to 6 entries.
fn fill_six(argument: &'static str, values: &[f64], out: &mut Vector6<f64>) -> Result<()> {
    if values.len() > 6 {
        return Err(OscError::DimensionMismatch {
            argument,
            expected: 6,
            actual: values.len(),
        });
    }
    crate::error::check_finite(argument, values)?;
    out.fill(0.0);
    out.as_mut_slice()[..values.len()].copy_from_slice(values);
    Ok(())
}

/// Dynamic decoupling of a task (§4.3.2):
///
/// ```text
/// F = Λ̂(x) F* + μ̂(x, ẋ) + p̂(x)   (eq. 4.21),      Γ = Jᵀ(q) F + Nᵀ(q) Γ0   (eq. 4.18, 5.11),
/// ```
///
/// with Nᵀ = I − Jᵀ J̄ᵀ the dynamically consistent null-space projector (§5.1) and Γ0 a
/// null-space torque: from a configured [`PostureTask`] (Γ0 = Â q̈0 with
/// q̈0 = −(∇V0 + k_vq q̇), §5.1.3–5.1.4), or given explicitly by the caller
/// ([`Self::set_null_space_torque`], [`Self::set_null_space_acceleration`], which take
/// precedence over the posture until [`Self::clear_null_space`]). With exact estimates the end
/// effector behaves as the unit mass I ẍ = F* (eq. 4.27), whatever Γ0; with estimates it obeys
/// ẍ = G F* + η (eq. 4.22–4.26), G = Λ⁻¹Λ̂, η = Λ⁻¹(μ̃ + p̃).
///
/// **Estimates.** By default Λ̂, μ̂, p̂ are those of the model passed to each call (exact
/// decoupling when it is the robot's model). [`Self::with_estimate_model`] holds instead a
/// second model with the same kinematics and other dynamic parameters (e.g. built with
/// [`Model::map_inertias`]) and takes Λ̂, μ̂, p̂ and Â from it. μ̂ can be switched off
/// ([`Self::with_coriolis_compensation`]): the notes advise it when μ̂ is poor, since a bad μ̂
/// can destabilise the damping (end of §4.3.2). p̂ can be switched off too.
///
/// **Cycle.** As a [`Controller`] (reference [`TaskCommand`]): [`Self::update`] (the dynamic
/// estimate and the measured state at (q, q̇)) followed by [`Self::decoupled_torque`] (F and Γ
/// for the given F*). The other controllers call the two halves themselves. The kinematics
/// (x, R, J, ϑ = J q̇) always come from the model and workspace passed to the call; the
/// dynamics from the estimate model if one is held. Without an estimate model, `data` receives
/// the full joint-space model at (q, q̇) ([`update_joint_space_model`]); with one, `data`
/// receives forward kinematics only.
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
    posture: Option<PostureTask>,
    /// True when the posture's q̈0 was evaluated at the state of the last `update_state`.
    posture_ready: bool,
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
            posture: None,
            posture_ready: false,
            gamma0: DVector::zeros(n),
            zero_velocity: DVector::zeros(n),
            f_star: [0.0; 6],
            force: [0.0; 6],
            model_ready: false,
            state_ready: false,
        })
    }

    /// Takes Λ̂, μ̂, p̂ (and Â for the null-space acceleration) from `estimate`, a model with the
    /// kinematics of `model` (the robot) and other dynamic parameters, e.g.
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

    /// The same with the null-space posture task `posture` (see [`Self::set_posture`]).
    ///
    /// Errors: as [`Self::set_posture`].
    pub fn with_posture(mut self, posture: PostureTask) -> Result<Self> {
        self.set_posture(Some(posture))?;
        Ok(self)
    }

    /// Sets (or removes) the null-space posture: when no explicit null-space input is set,
    /// Γ0 = Â q̈0 with q̈0 = −(∇V0 + k_vq q̇) at the state of each [`Self::update_state`].
    ///
    /// Errors: [`OscError::DimensionMismatch`] for a posture of another number of joints.
    pub fn set_posture(&mut self, posture: Option<PostureTask>) -> Result<()> {
        if let Some(p) = &posture {
            p.check_dof(self.n)?;
        }
        self.posture = posture;
        self.posture_ready = false;
        Ok(())
    }

    /// The null-space posture, if any.
    pub fn posture(&self) -> Option<&PostureTask> {
        self.posture.as_ref()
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
    /// next [`Self::decoupled_torque`] on (until changed or cleared; it takes precedence over
    /// the posture).
    ///
    /// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`].
    pub fn set_null_space_torque(&mut self, gamma0: &[f64]) -> Result<()> {
        check_vector("gamma0", gamma0, self.n)?;
        self.null_space_input.copy_from_slice(gamma0);
        self.null_space = NullSpaceInput::Torque;
        Ok(())
    }

    /// A null-space input given as a joint acceleration q̈0: Γ0 = Â q̈0 with Â the mass matrix
    /// (estimate) of the last [`Self::update_model`], then Γ += NᵀΓ0 (until changed or
    /// cleared; it takes precedence over the posture). For instance the posture torque
    /// Γ0 = −Â(k_p(q − q0) + k_v q̇) of §5.1 is q̈0 = −k_p(q − q0) − k_v q̇.
    ///
    /// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`].
    pub fn set_null_space_acceleration(&mut self, qdd0: &[f64]) -> Result<()> {
        check_vector("qdd0", qdd0, self.n)?;
        self.null_space_input.copy_from_slice(qdd0);
        self.null_space = NullSpaceInput::Acceleration;
        Ok(())
    }

    /// No explicit null-space input (the posture, if any, applies again).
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
        let (m, d) = EstimateModel::select(&mut self.estimate, model, data);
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
        let (m, d) = EstimateModel::select(&mut self.estimate, model, data);
        f(m, d, &self.dynamics)
    }

    /// The measured state at (q, q̇): forward kinematics on (`model`, `data`), J0 of the task
    /// frame and ϑ = J0 q̇ (O(n), no dynamics); and the posture's q̈0 at (q, q̇), if a posture
    /// is configured.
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
        self.posture_ready = false;
        if let Some(p) = &mut self.posture {
            p.acceleration(q, qd)?;
            self.posture_ready = true;
        }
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

    /// F* of the last torque (m).
    pub fn acceleration_command(&self) -> &[f64] {
        &self.f_star[..self.dim()]
    }

    /// F of the last torque (m).
    pub fn force(&self) -> &[f64] {
        &self.force[..self.dim()]
    }

    /// Γ0 of the last torque (n; zero when there was no null-space input).
    pub fn null_space_torque(&self) -> &[f64] {
        self.gamma0.as_slice()
    }

    /// Γ = JᵀF + NᵀΓ0 with F = Λ̂F* + μ̂ + p̂ (+ `additional_force`) (eq. 4.21, 4.18, 5.11),
    /// from the estimates of the last [`Self::update_model`] and the Jacobian of the last
    /// [`Self::update_state`]. `f_star` and `additional_force` have m entries; Γ is written to
    /// `out` (n).
    ///
    /// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`],
    /// [`OscError::InvalidArgument`] before the first update.
    pub fn decoupled_torque(
        &mut self,
        f_star: &[f64],
        additional_force: Option<&[f64]>,
        out: &mut [f64],
    ) -> Result<()> {
        self.apply(f_star, additional_force, None, out)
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
        let source = match self.null_space {
            NullSpaceInput::None if self.posture_ready => NullSpaceInput::Acceleration,
            other => other,
        };
        match source {
            NullSpaceInput::None => {
                self.gamma0.fill(0.0);
                return Ok(());
            }
            NullSpaceInput::Torque => {
                self.gamma0.copy_from(&self.null_space_input);
            }
            NullSpaceInput::Acceleration => {
                let qdd0 = match (self.null_space, &self.posture) {
                    (NullSpaceInput::None, Some(p)) => p.last_acceleration(),
                    _ => self.null_space_input.as_slice(),
                };
                let qdd0 = nalgebra::DVectorView::from_slice(qdd0, self.n);
                self.gamma0.gemv(1.0, &self.mass_matrix, &qdd0, 0.0);
            }
        }
        self.dynamics
            .add_null_space_torque(self.gamma0.as_slice(), out)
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

/// F* and the added force of the [`TaskCommand`] (first m entries each).
impl Controller for DynamicDecoupling {
    type System = Model;
    type Reference = TaskCommand;

    fn torque(
        &mut self,
        model: &Model,
        data: &mut Data,
        input: &ControlInput<'_>,
        reference: &TaskCommand,
        out: &mut [f64],
    ) -> Result<()> {
        check_cycle(model, data, self.n, input, out)?;
        self.update(model, data, input.q, input.qd)?;
        let m = self.dim();
        self.apply(
            &reference.acceleration.as_slice()[..m],
            Some(&reference.force.as_slice()[..m]),
            None,
            out,
        )
    }
}

//! Passive end-effector control (§4.3.1): the gradient of an attractive potential, gravity
//! compensation and dissipation, eq. 4.19–4.20.

use nalgebra::{Matrix6xX, Vector6};

use super::decoupling::{
    OperationalState, check_cycle, measure_state, select, selected_jacobian_transpose_mul,
};
use super::{OrientationErrorKind, ServoGains};
use crate::controller::{ControlInput, Controller, EstimateModel};
use crate::dynamics::gravity_torques;
use crate::operational::Task;
use crate::operational::reference::PoseSetPoint;
use crate::{Data, Model, OscError, Result};

/// The passive controller of §4.3.1:
///
/// ```text
/// Γ = Jᵀ F + ĝ(q),   F = −∇U_goal + F_s = (−k_p (x_p − x_goal) − k_v v;  −k_p,r δΦ − k_v,r ω),
/// ```
///
/// with U_goal = ½k_p(x − x_goal)ᵀ(x − x_goal), the dissipative force F_s = −k_v ẋ
/// (F_sᵀẋ < 0 for ẋ ≠ 0 when k_v > 0, eq. 4.20) and, for orientation, the potential on the
/// instantaneous angular error δΦ ([`OrientationErrorKind`]). F is applied along the task
/// directions: F_task = S F₆, Γ = (S J0)ᵀ F_task.
///
/// With perfect gravity compensation the closed loop is the conservative system of eq. 4.19
/// plus dissipation: the end effector converges to the goal, but with the arm's own,
/// configuration-dependent inertia (no decoupling, "its dynamic performance is very limited").
///
/// ĝ is the joint-space gravity torque of the estimate model (or of the robot's model): for a
/// non-redundant task it equals Jᵀp̂ (p = J⁻ᵀg, eq. 4.10), for a redundant arm it also holds the
/// arm's posture against gravity, as §5.1.3 assumes. It can be switched off
/// ([`Self::with_gravity_compensation`]): the arm then sags until k_p(x − x_goal) balances
/// gravity and does not reach the goal.
///
/// The reference is a [`PoseSetPoint`] (the goal). Per cycle: forward kinematics, J0 and
/// g(q), O(n); no allocation.
#[derive(Debug, Clone)]
pub struct PassiveController {
    task: Task,
    n: usize,
    translation: ServoGains,
    rotation: ServoGains,
    orientation_error: OrientationErrorKind,
    gravity_compensation: bool,
    estimate: Option<EstimateModel>,
    jacobian0: Matrix6xX<f64>,
    state: OperationalState,
    force: [f64; 6],
}

impl PassiveController {
    /// A passive controller of `task` on `model` with the translation gains (k_p, k_v) and the
    /// rotation gains (k_p,r, k_v,r), ĝ from `model`, δΦ from Euler parameters (eq. 4.61).
    ///
    /// Errors: [`OscError::IndexOutOfRange`] for an unknown frame.
    pub fn new(
        model: &Model,
        task: Task,
        translation: ServoGains,
        rotation: ServoGains,
    ) -> Result<Self> {
        model.frame(task.frame)?;
        let n = model.dof();
        Ok(Self {
            task,
            n,
            translation,
            rotation,
            orientation_error: OrientationErrorKind::default(),
            gravity_compensation: true,
            estimate: None,
            jacobian0: Matrix6xX::zeros(n),
            state: OperationalState::default(),
            force: [0.0; 6],
        })
    }

    /// Takes ĝ from `estimate`, a model with the kinematics of `model` and other dynamic
    /// parameters.
    ///
    /// Errors: [`OscError::InvalidArgument`] if the kinematics differ.
    pub fn with_estimate_model(mut self, model: &Model, estimate: Model) -> Result<Self> {
        if model.dof() != self.n {
            return Err(OscError::WorkspaceMismatch {
                model_dof: model.dof(),
                data_dof: self.n,
            });
        }
        self.estimate = Some(EstimateModel::new(model, estimate)?);
        Ok(self)
    }

    /// Switches the gravity compensation ĝ on (default) or off.
    pub fn with_gravity_compensation(mut self, on: bool) -> Self {
        self.gravity_compensation = on;
        self
    }

    /// The formula for δΦ.
    pub fn with_orientation_error(mut self, kind: OrientationErrorKind) -> Self {
        self.orientation_error = kind;
        self
    }

    /// The task.
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// The state measured by the last torque.
    pub fn state(&self) -> &OperationalState {
        &self.state
    }

    /// F_task = S F₆ of the last torque (m).
    pub fn force(&self) -> &[f64] {
        &self.force[..self.task.dim()]
    }
}

impl Controller for PassiveController {
    type System = Model;
    type Reference = PoseSetPoint;

    /// Γ = JᵀF + ĝ for the state of `input` and the goal pose, written to `out` (n). `data`
    /// receives forward kinematics (and g(q) when ĝ comes from `model`).
    ///
    /// Errors: [`OscError::WorkspaceMismatch`], [`OscError::DimensionMismatch`],
    /// [`OscError::NonFinite`], [`OscError::InvalidArgument`] for a goal orientation that is
    /// not a rotation.
    fn torque(
        &mut self,
        model: &Model,
        data: &mut Data,
        input: &ControlInput<'_>,
        goal: &PoseSetPoint,
        out: &mut [f64],
    ) -> Result<()> {
        check_cycle(model, data, self.n, input, out)?;
        let (q, qd) = (input.q, input.qd);
        self.state = measure_state(model, data, q, qd, self.task.frame, &mut self.jacobian0)?;
        let s = &self.state;
        let delta_phi = self
            .orientation_error
            .delta_phi(&s.rotation, &goal.orientation)?;
        let f_linear = -self.translation.kp() * (s.position - goal.position)
            - self.translation.kv() * s.linear_velocity;
        let moment = -self.rotation.kp() * delta_phi - self.rotation.kv() * s.angular_velocity;
        let mut f6 = Vector6::zeros();
        f6.fixed_rows_mut::<3>(0).copy_from(&f_linear);
        f6.fixed_rows_mut::<3>(3).copy_from(&moment);
        self.force = select(&self.task.selection, &f6);
        let m = self.task.dim();
        selected_jacobian_transpose_mul(
            &self.task.selection,
            &self.jacobian0,
            &self.force[..m],
            out,
        );
        if self.gravity_compensation {
            let (gm, gd) = EstimateModel::select(&mut self.estimate, model, data);
            let g = gravity_torques(gm, gd, q)?;
            for (o, gi) in out.iter_mut().zip(g.iter()) {
                *o += gi;
            }
        }
        Ok(())
    }
}

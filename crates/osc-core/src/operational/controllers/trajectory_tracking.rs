//! Trajectory tracking (§4.3.4 and §4.4.5, "Trajectory Tracking"): eq. 4.34 for position and
//! its analogue on ω for orientation.

use nalgebra::{Vector3, Vector6};

use super::decoupling::{DynamicDecoupling, OperationalState, check_cycle, select};
use super::{OrientationErrorKind, ServoGains};
use crate::controller::{ControlInput, Controller};
use crate::operational::reference::PoseReference;
use crate::{Data, Model, Result};

/// The input of the decoupled end effector for trajectory tracking and the errors it was
/// computed from.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrackingCommand {
    /// F*₆ = (𝓕*; 𝓜*), linear part first, in R0.
    pub acceleration: Vector6<f64>,
    /// x_p − x_pd.
    pub position_error: Vector3<f64>,
    /// δΦ (R = exp(δΦ̂) R_d).
    pub orientation_error: Vector3<f64>,
}

impl TrackingCommand {
    /// (x_p − x_pd; δΦ) as 6 numbers, the task error a loop records.
    pub(crate) fn errors(&self) -> [f64; 6] {
        let (e, p) = (&self.position_error, &self.orientation_error);
        [e.x, e.y, e.z, p.x, p.y, p.z]
    }
}

/// The trajectory-tracking input of the decoupled end effector (§4.4.5):
///
/// ```text
/// 𝓕* = ẍ_pd − k_p (x_p − x_pd) − k_v (ẋ_p − ẋ_pd)     (eq. 4.34 with E_p = I),
/// 𝓜* = ω̇_d − k_p,r δΦ − k_v,r (ω − ω_d),
/// ```
///
/// with δΦ from `kind` (eq. 4.60, eq. 4.61 or the exact rotation vector). With I ϑ̇ = F* the
/// closed loop is ë + k_v ė + k_p e = 0 for position and
/// (ω̇ − ω̇_d) + k_v,r(ω − ω_d) + k_p,r δΦ = 0 for orientation.
///
/// Errors: [`crate::OscError::InvalidArgument`] if the reference orientation is not a
/// rotation.
pub fn tracking_acceleration(
    state: &OperationalState,
    reference: &PoseReference,
    translation: &ServoGains,
    rotation: &ServoGains,
    kind: OrientationErrorKind,
) -> Result<TrackingCommand> {
    let position_error = state.position - reference.position;
    let orientation_error = kind.delta_phi(&state.rotation, &reference.orientation)?;
    let f = reference.acceleration
        - translation.kp() * position_error
        - translation.kv() * (state.linear_velocity - reference.velocity);
    let m = reference.angular_acceleration
        - rotation.kp() * orientation_error
        - rotation.kv() * (state.angular_velocity - reference.angular_velocity);
    let mut acceleration = Vector6::zeros();
    acceleration.fixed_rows_mut::<3>(0).copy_from(&f);
    acceleration.fixed_rows_mut::<3>(3).copy_from(&m);
    Ok(TrackingCommand {
        acceleration,
        position_error,
        orientation_error,
    })
}

/// Trajectory tracking with dynamic decoupling: F* from [`tracking_acceleration`] (its task
/// components S F*₆), then F = Λ̂F* + μ̂ + p̂ and Γ = JᵀF + NᵀΓ0 by the [`DynamicDecoupling`] it
/// owns (configure estimates, μ̂ and the null-space torque there).
///
/// The reference is a [`PoseReference`]: x_pd, ẋ_pd, ẍ_pd and R_d, ω_d, ω̇_d (the latter from
/// direction-cosine or Euler-parameter trajectories by eq. 4.62–4.68, see
/// [`PoseReference::from_direction_cosines`], [`PoseReference::from_euler_parameters`]).
/// No allocation per cycle.
#[derive(Debug, Clone)]
pub struct TrajectoryTracking {
    decoupling: DynamicDecoupling,
    translation: ServoGains,
    rotation: ServoGains,
    orientation_error: OrientationErrorKind,
    last: TrackingCommand,
    errors: [f64; 6],
}

impl TrajectoryTracking {
    /// Tracking on `decoupling`'s task with the translation gains (k_p, k_v) and the rotation
    /// gains (k_p,r, k_v,r); δΦ from Euler parameters (eq. 4.61) unless changed.
    pub fn new(
        decoupling: DynamicDecoupling,
        translation: ServoGains,
        rotation: ServoGains,
    ) -> Self {
        Self {
            decoupling,
            translation,
            rotation,
            orientation_error: OrientationErrorKind::default(),
            last: TrackingCommand::default(),
            errors: [0.0; 6],
        }
    }

    /// The formula for δΦ: direction cosines (eq. 4.60), Euler parameters (eq. 4.61) or exact.
    pub fn with_orientation_error(mut self, kind: OrientationErrorKind) -> Self {
        self.orientation_error = kind;
        self
    }

    /// The decoupling layer.
    pub fn decoupling(&self) -> &DynamicDecoupling {
        &self.decoupling
    }

    /// The decoupling layer, e.g. to set the null-space torque for the next cycle.
    pub fn decoupling_mut(&mut self) -> &mut DynamicDecoupling {
        &mut self.decoupling
    }

    /// F*₆ and the errors of the last torque.
    pub fn last_command(&self) -> &TrackingCommand {
        &self.last
    }
}

impl Controller for TrajectoryTracking {
    type System = Model;
    type Reference = PoseReference;

    /// Γ for the state of `input` and the reference, written to `out` (n).
    ///
    /// Errors: as [`DynamicDecoupling::update`] and [`tracking_acceleration`].
    fn torque(
        &mut self,
        model: &Model,
        data: &mut Data,
        input: &ControlInput<'_>,
        reference: &PoseReference,
        out: &mut [f64],
    ) -> Result<()> {
        check_cycle(model, data, self.decoupling.dof(), input, out)?;
        self.decoupling.update(model, data, input.q, input.qd)?;
        self.last = tracking_acceleration(
            self.decoupling.state(),
            reference,
            &self.translation,
            &self.rotation,
            self.orientation_error,
        )?;
        self.errors = self.last.errors();
        let f_star = select(&self.decoupling.task().selection, &self.last.acceleration);
        let m = self.decoupling.dim();
        self.decoupling.decoupled_torque(&f_star[..m], None, out)
    }

    /// (x_p − x_pd; δΦ) of the last torque (δΦ by the configured formula).
    fn task_error(&self) -> &[f64] {
        &self.errors
    }
}

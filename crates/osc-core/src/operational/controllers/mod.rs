//! Operational-space controllers of chapter 4 of the notes (§4.3 end-effector motion control,
//! §4.4 active force control, §4.4.5 implementation).
//!
//! | controller | file | notes |
//! |---|---|---|
//! | [`PassiveController`] | `passive.rs` | attractive potential + ĝ + dissipation, eq. 4.19–4.20 |
//! | [`DynamicDecoupling`] | `decoupling.rs` | F = Λ̂F* + μ̂ + p̂ (eq. 4.21), Γ = JᵀF (eq. 4.18) [+ NᵀΓ0, eq. 5.11] |
//! | [`GoalPositionController`] | `goal_position.rs` | velocity-saturated goal law, eq. 4.29–4.33 |
//! | [`TrajectoryTracking`] | `trajectory_tracking.rs` | eq. 4.34 and 𝓜* = ω̇_d − k_p δΦ − k_v(ω − ω_d) (§4.4.5) |
//! | [`UnifiedMotionForce`] | `unified_force.rs` | unified motion and force control, eq. 4.48–4.53 |
//! | [`TwoRateController`] | `two_rate.rs` | low-rate coefficients, high-rate servo (§4.4.5) |
//!
//! [`DynamicDecoupling`] is the building block: the goal-position, trajectory-tracking and
//! unified controllers compute an input F* of the decoupled end effector and hand it to a
//! `DynamicDecoupling` they own (which the caller configures: estimate model, μ̂ on/off,
//! null-space torque); the two-rate controller drives the same object from cached coefficients.
//!
//! ## Conventions shared by all controllers
//!
//! * Every controller implements [`crate::Controller`]: per tick,
//!   `controller.torque(&model, &mut data, &input, &reference, &mut out)` with the robot
//!   [`Model`](crate::Model) (kinematics, and the dynamic estimates unless the controller holds
//!   an estimate model, see [`DynamicDecoupling::with_estimate_model`]), its
//!   [`Data`](crate::Data) workspace, the measured [`ControlInput`](crate::ControlInput) (q, q̇
//!   and, for force control, the sensed wrench) and the reference of its kind
//!   ([`PoseSetPoint`](super::reference::PoseSetPoint),
//!   [`PoseReference`](super::reference::PoseReference), [`TaskCommand`],
//!   [`MotionForceReference`]); the joint torques Γ are written into `out` (n). No `torque`
//!   allocates.
//! * Operational vectors are 6-vectors (linear part first) in the base frame R0: positions and
//!   linear velocities of the origin of the task frame, δΦ and ω, forces 𝓕 and moments 𝓜
//!   (eq. 4.43, 4.46). A [`Task`](super::Task) selects m of these directions through its
//!   [`TaskSelection`](super::TaskSelection) S: the task input is S F*₆ and the task Jacobian is
//!   J = S J0.
//! * The redundancy of the arm is used by a null-space posture task
//!   ([`crate::redundancy::PostureTask`], [`DynamicDecoupling::with_posture`]) or an explicit
//!   null-space torque, projected by the dynamically consistent Nᵀ (eq. 5.11).
//! * Gains are scalars per block (translation, rotation) of the decoupled unit-mass system:
//!   k_p in s⁻², k_v in s⁻¹ ([`ServoGains`]). Negative or non-finite gains and speed limits are
//!   rejected with [`OscError::InvalidArgument`] / [`OscError::NonFinite`].
//! * The instantaneous angular error δΦ (R = exp(δΦ̂) R_d) is selectable
//!   ([`OrientationErrorKind`]): direction cosines (eq. 4.60), Euler parameters (eq. 4.61) or
//!   the exact rotation vector; see [`super::orientation_error`].

mod decoupling;
mod goal_position;
mod passive;
mod trajectory_tracking;
mod two_rate;
mod unified_force;

pub use decoupling::{DynamicDecoupling, OperationalState, TaskCommand};
pub(crate) use decoupling::{select, state_from_kinematics};
pub use goal_position::GoalPositionController;
pub(crate) use goal_position::goal_force;
pub use passive::PassiveController;
pub use trajectory_tracking::{TrackingCommand, TrajectoryTracking, tracking_acceleration};
pub use two_rate::TwoRateController;
pub use unified_force::{ForceDamping, ForceGains, MotionForceReference, UnifiedMotionForce};

use nalgebra::{Matrix3, Vector3};

use super::orientation_error::{
    orientation_error, orientation_error_direction_cosines,
    orientation_error_euler_parameters_shortest,
};
use crate::error::check_finite;
use crate::spatial::representation::{DirectionCosines, EulerParameters};
use crate::{OscError, Result};

/// Proportional and derivative gains (k_p, k_v) of one block (translation or rotation) of the
/// decoupled unit-mass end effector, I ẍ = F* (eq. 4.27): the closed loop of eq. 4.34 is
/// ë + k_v ė + k_p e = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoGains {
    kp: f64,
    kv: f64,
}

impl ServoGains {
    /// Gains k_p (s⁻²) and k_v (s⁻¹), both finite and ≥ 0.
    ///
    /// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] for a negative gain.
    pub fn new(kp: f64, kv: f64) -> Result<Self> {
        check_gain("kp", kp)?;
        check_gain("kv", kv)?;
        Ok(Self { kp, kv })
    }

    /// Critically damped gains with both closed-loop poles at −ω: k_p = ω², k_v = 2ω.
    ///
    /// Errors: as [`ServoGains::new`] (ω finite and ≥ 0).
    pub fn critically_damped(natural_frequency: f64) -> Result<Self> {
        check_gain("natural_frequency", natural_frequency)?;
        Self::new(
            natural_frequency * natural_frequency,
            2.0 * natural_frequency,
        )
    }

    /// Zero gains (the block is not servoed).
    pub const fn zero() -> Self {
        Self { kp: 0.0, kv: 0.0 }
    }

    /// k_p.
    #[inline]
    pub fn kp(&self) -> f64 {
        self.kp
    }

    /// k_v.
    #[inline]
    pub fn kv(&self) -> f64 {
        self.kv
    }
}

/// Which formula gives the instantaneous angular error δΦ between the actual orientation R and
/// the desired R_d (R = exp(δΦ̂) R_d, δΦ in R0). All three agree to O(θ³) for small errors;
/// they differ in magnitude for large ones (see [`super::orientation_error`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum OrientationErrorKind {
    /// Eq. 4.60, δΦ = −½(ŝ1 s1d + ŝ2 s2d + ŝ3 s3d) = sin θ · û.
    DirectionCosines,
    /// Eq. 4.61, δΦ = −2λ̌ᵀ(λ) λ_d with the sign of λ_d giving the short way:
    /// 2 sin(θ/2) · û, monotonic in θ ∈ [0, π].
    #[default]
    EulerParameters,
    /// The exact rotation vector θ û = log(R R_dᵀ).
    Exact,
}

impl OrientationErrorKind {
    /// δΦ for the actual orientation `r` and the desired `r_d` (rotation matrices in R0).
    ///
    /// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] if either is not a
    /// rotation matrix.
    pub fn delta_phi(self, r: &Matrix3<f64>, r_d: &Matrix3<f64>) -> Result<Vector3<f64>> {
        match self {
            OrientationErrorKind::DirectionCosines => orientation_error_direction_cosines(
                &DirectionCosines::from_rotation(r),
                &DirectionCosines::from_rotation(r_d),
            ),
            OrientationErrorKind::EulerParameters => orientation_error_euler_parameters_shortest(
                &EulerParameters::from_rotation(r)?,
                &EulerParameters::from_rotation(r_d)?,
            ),
            OrientationErrorKind::Exact => orientation_error(r, r_d),
        }
    }
}

/// A gain or limit: finite and ≥ 0.
pub(crate) fn check_gain(argument: &'static str, value: f64) -> Result<()> {
    check_finite(argument, &[value])?;
    if value < 0.0 {
        return Err(OscError::InvalidArgument {
            argument,
            reason: format!("must be non-negative, got {}", crate::error::number(value)),
        });
    }
    Ok(())
}

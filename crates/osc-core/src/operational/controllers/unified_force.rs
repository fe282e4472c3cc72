//! Unified motion and force control (§4.4.3–4.4.4, eq. 4.48–4.53).

use nalgebra::Vector6;

use super::decoupling::{DynamicDecoupling, check_cycle};
use super::trajectory_tracking::{TrackingCommand, tracking_acceleration};
use super::{OrientationErrorKind, ServoGains, check_gain};
use crate::controller::{ControlInput, Controller};
use crate::error::check_finite;
use crate::operational::TaskSelection;
use crate::operational::reference::PoseReference;
use crate::operational::selection::{SelectionMatrices, TaskFrameSelection};
use crate::{Data, Model, OscError, Result};

/// Gains (k_f, k_vf) of the force loop of one block (forces or moments) of eq. 4.48.
///
/// For a contact of stiffness k_s along a force-controlled direction the closed loop is
/// f̈_s + k_s k_vf ḟ_s + k_s k_f (f_s − f_d) = 0 ([`ForceDamping::ForceRate`]), or
/// z̈ + k_vf ż + k_s k_f (z − z_d) = 0 in the penetration z = f_s/k_s
/// ([`ForceDamping::Velocity`]): choose k_f = ω_f²/k_s and k_vf = 2ζω_f/k_s, resp. 2ζω_f.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceGains {
    kf: f64,
    kvf: f64,
}

impl ForceGains {
    /// k_f ((m/s²)/N, or (rad/s²)/(N·m) for moments) and k_vf (the unit depends on the
    /// [`ForceDamping`]), finite and ≥ 0.
    ///
    /// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] for a negative gain.
    pub fn new(kf: f64, kvf: f64) -> Result<Self> {
        check_gain("kf", kf)?;
        check_gain("kvf", kvf)?;
        Ok(Self { kf, kvf })
    }

    /// Zero gains.
    pub const fn zero() -> Self {
        Self { kf: 0.0, kvf: 0.0 }
    }

    /// k_f.
    pub fn kf(&self) -> f64 {
        self.kf
    }

    /// k_vf.
    pub fn kvf(&self) -> f64 {
        self.kvf
    }
}

/// The damping term of the force loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ForceDamping {
    /// The mass–spring law of eq. 4.48 generalised: F*_force = −k_f(F_s − F_d) − k_vf Ḟ_s.
    /// Ḟ_s is the sensor's rate ([`crate::controller::SensedWrench::wrench_rate`]) when it
    /// provides one, otherwise the backward difference (F_s(k) − F_s(k−1)) / `sample_period` of
    /// the sensed forces of successive calls (zero at the first call and after
    /// [`UnifiedMotionForce::reset`]). The difference amplifies sensor noise by
    /// 1/`sample_period`; filter the sensor or supply a rate.
    ForceRate {
        /// The sampling period (s) of the controller, for the difference estimate.
        sample_period: f64,
    },
    /// The common variant F*_force = −k_f(F_s − F_d) − k_vf ϑ: velocity damping along the
    /// force-controlled directions (ϑ = (v; ω) = J0 q̇). For a spring contact, ḟ_s = k_s ż, so it
    /// is the rate form with k_vf/k_s in place of k_vf, but it needs no force derivative and it
    /// also damps the approach before contact.
    Velocity,
}

/// The reference of the unified controller at one instant, in R0. The sensed contact force
/// F_sensor is not part of it: it is measured ([`ControlInput::wrenches`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionForceReference {
    /// The motion reference; only its components in the motion directions (Ω) matter.
    pub motion: PoseReference,
    /// F_d = (𝓕_d; 𝓜_d), the force and moment the end effector is to apply to the
    /// environment; only the force-controlled components (Ω̄) matter.
    pub desired_force: Vector6<f64>,
}

/// Unified motion and force control of the end-effector frame (§4.4.4), on the full 6-dof task
/// (Λ0, J0, μ0, p0 of eq. 4.47):
///
/// ```text
/// F0 = F_motion + F_active-force                                   (eq. 4.50)
/// F_motion = Λ̂0 Ω F*_motion + μ̂0 + p̂0                              (eq. 4.51)
/// F_active-force = Λ̂0 Ω̄ F*_force + F_sensor                        (eq. 4.52)
/// Γ = J0ᵀ F0 (+ Nᵀ Γ0 for a redundant arm)                          (eq. 4.53)
/// ```
///
/// Ω, Ω̄ are the generalized selection matrices of the task frames S_F, S_M (eq. 4.39–4.40,
/// [`TaskFrameSelection`], re-evaluated every cycle for frames attached to the end effector);
/// F*_motion is the trajectory-tracking input ([`tracking_acceleration`]); F*_force is the force
/// loop generalised from the mass–spring model (eq. 4.48, with Λ̂0 in the role of m):
/// F*_force = −k_f(F_s − F_d) − k_vf Ḟ_s, or with velocity damping ([`ForceDamping`]); forces
/// and moments have their own [`ForceGains`].
///
/// With perfect estimates and sensing (F_sensor = F_contact) the closed loop splits into
/// Ω ϑ̇ = Ω F*_motion and Ω̄ ϑ̇ = Ω̄ F*_force (eq. 4.54–4.55).
///
/// **Sensing.** F_sensor is the first wrench of the [`ControlInput`] (the wrist sensor; zero
/// when the input has none): the force and moment of the end effector on the environment about
/// the sensor origin p_s, transported to the operational point p, 𝓕 = f, 𝓜 = m_s + (p_s − p) × f
/// (both points from the forward kinematics at the measured q). Its rate, when the sensor
/// reports one, is transported the same way (neglecting the rotation of the sensor axes over a
/// tick and the velocity of p_s − p, which is fixed in the last body).
///
/// The [`DynamicDecoupling`] it owns must have the [`TaskSelection::Pose`] task. No allocation
/// per cycle.
#[derive(Debug, Clone)]
pub struct UnifiedMotionForce {
    decoupling: DynamicDecoupling,
    selection: TaskFrameSelection,
    translation: ServoGains,
    rotation: ServoGains,
    force_gains: ForceGains,
    moment_gains: ForceGains,
    damping: ForceDamping,
    orientation_error: OrientationErrorKind,
    previous_sensed_force: Option<Vector6<f64>>,
    matrices: SelectionMatrices,
    motion: TrackingCommand,
    force_command: Vector6<f64>,
    force_rate: Vector6<f64>,
    sensed_force: Vector6<f64>,
}

impl UnifiedMotionForce {
    /// The unified controller on `decoupling` (full pose task) for the task specification
    /// `selection`, with motion gains `translation`, `rotation` (as in
    /// [`super::TrajectoryTracking`]), force-loop gains for forces and moments and the damping
    /// term `damping`.
    ///
    /// Errors: [`OscError::InvalidArgument`] if the task is not the full pose, or for a
    /// non-positive sample period; [`OscError::NonFinite`].
    pub fn new(
        decoupling: DynamicDecoupling,
        selection: TaskFrameSelection,
        translation: ServoGains,
        rotation: ServoGains,
        force_gains: ForceGains,
        moment_gains: ForceGains,
        damping: ForceDamping,
    ) -> Result<Self> {
        if decoupling.task().selection != TaskSelection::Pose {
            return Err(OscError::InvalidArgument {
                argument: "decoupling",
                reason: "unified motion and force control works on the full 6-dof task (Pose)"
                    .into(),
            });
        }
        if let ForceDamping::ForceRate { sample_period } = damping {
            check_finite("sample_period", &[sample_period])?;
            if sample_period <= 0.0 {
                return Err(OscError::InvalidArgument {
                    argument: "sample_period",
                    reason: format!("must be positive, got {sample_period}"),
                });
            }
        }
        Ok(Self {
            decoupling,
            selection,
            translation,
            rotation,
            force_gains,
            moment_gains,
            damping,
            orientation_error: OrientationErrorKind::default(),
            previous_sensed_force: None,
            matrices: SelectionMatrices::free_motion(),
            motion: TrackingCommand::default(),
            force_command: Vector6::zeros(),
            force_rate: Vector6::zeros(),
            sensed_force: Vector6::zeros(),
        })
    }

    /// The formula for δΦ of the motion loop.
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

    /// Forgets the previous sensed force (the difference estimate of Ḟ_s restarts at zero).
    pub fn reset(&mut self) {
        self.previous_sensed_force = None;
    }

    /// (Ω, Ω̄) of the last torque.
    pub fn selection_matrices(&self) -> &SelectionMatrices {
        &self.matrices
    }

    /// F*_motion and the motion errors of the last torque.
    pub fn motion_command(&self) -> &TrackingCommand {
        &self.motion
    }

    /// F*_force of the last torque (before Ω̄).
    pub fn force_command(&self) -> &Vector6<f64> {
        &self.force_command
    }

    /// Ḟ_s used by the last torque ([`ForceDamping::ForceRate`]; zero otherwise).
    pub fn force_rate(&self) -> &Vector6<f64> {
        &self.force_rate
    }

    /// F_sensor = (𝓕_s; 𝓜_s) at the operational point, in R0, of the last torque.
    pub fn sensed_force(&self) -> &Vector6<f64> {
        &self.sensed_force
    }
}

/// F_sensor and its rate (if the sensor reports one) at the operational point, in R0, from the
/// first wrench of `input` and the frame poses in `data` (module docs of the type).
fn sensed_at_operational_point(
    model: &Model,
    data: &Data,
    input: &ControlInput<'_>,
    operational_frame: crate::FrameId,
) -> Result<(Vector6<f64>, Option<Vector6<f64>>)> {
    let Some(w) = input.wrench() else {
        return Ok((Vector6::zeros(), None));
    };
    model.frame(w.frame)?;
    let sensor = &data.frame_poses[w.frame.0];
    let point = data.frame_poses[operational_frame.0].translation;
    let (force, moment) = w.at_point(&sensor.translation, &point);
    let mut sensed = Vector6::zeros();
    sensed.fixed_rows_mut::<3>(0).copy_from(&force);
    sensed.fixed_rows_mut::<3>(3).copy_from(&moment);
    let rate = w.wrench_rate.map(|r| {
        let (f_rate, m_rate) = (sensor.rotation * r.linear, sensor.rotation * r.angular);
        let mut v = Vector6::zeros();
        v.fixed_rows_mut::<3>(0).copy_from(&f_rate);
        v.fixed_rows_mut::<3>(3)
            .copy_from(&(m_rate + (sensor.translation - point).cross(&f_rate)));
        v
    });
    Ok((sensed, rate))
}

impl Controller for UnifiedMotionForce {
    type System = Model;
    type Reference = MotionForceReference;

    /// Γ of eq. 4.53 for the state and sensed wrench of `input` and the reference, written to
    /// `out` (n).
    ///
    /// Errors: as [`DynamicDecoupling::update`]; [`OscError::NonFinite`] for non-finite forces;
    /// [`OscError::InvalidArgument`] for a reference orientation that is not a rotation;
    /// [`OscError::IndexOutOfRange`] for a sensor frame the model does not have.
    fn torque(
        &mut self,
        model: &Model,
        data: &mut Data,
        input: &ControlInput<'_>,
        reference: &MotionForceReference,
        out: &mut [f64],
    ) -> Result<()> {
        check_cycle(model, data, self.decoupling.dof(), input, out)?;
        check_finite("desired_force", reference.desired_force.as_slice())?;
        self.decoupling.update(model, data, input.q, input.qd)?;
        let (sensed, sensed_rate) =
            sensed_at_operational_point(model, data, input, self.decoupling.task().frame)?;
        let state = *self.decoupling.state();
        let motion = tracking_acceleration(
            &state,
            &reference.motion,
            &self.translation,
            &self.rotation,
            self.orientation_error,
        )?;
        let matrices = self.selection.matrices(&state.rotation)?;
        let (damped, rate) = match self.damping {
            ForceDamping::ForceRate { sample_period } => {
                let rate = sensed_rate.unwrap_or_else(|| {
                    self.previous_sensed_force
                        .map_or(Vector6::zeros(), |p| (sensed - p) / sample_period)
                });
                (rate, rate)
            }
            ForceDamping::Velocity => (state.twist(), Vector6::zeros()),
        };
        let error = sensed - reference.desired_force;
        let mut force_command = Vector6::zeros();
        for i in 0..6 {
            let gains = if i < 3 {
                &self.force_gains
            } else {
                &self.moment_gains
            };
            force_command[i] = -gains.kf() * error[i] - gains.kvf() * damped[i];
        }
        let f_star = matrices.omega * motion.acceleration + matrices.omega_bar * force_command;
        self.decoupling
            .decoupled_torque(f_star.as_slice(), Some(sensed.as_slice()), out)?;
        self.previous_sensed_force = Some(sensed);
        self.matrices = matrices;
        self.motion = motion;
        self.force_command = force_command;
        self.force_rate = rate;
        self.sensed_force = sensed;
        Ok(())
    }
}

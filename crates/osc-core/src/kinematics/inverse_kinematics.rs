//! §3.1.1 of the notes: iterative inverse kinematics, G(q) = x_d solved by repeated
//! resolved motion-rate steps ([`super::resolved_rate`]).

use nalgebra::Vector3;

use super::frame_pose;
use super::generalized_inverse::check_tolerance;
use super::resolved_rate::{RateInverse, ResolvedRateWorkspace, rate_step};
use crate::error::{check_finite, check_vector};
use crate::spatial::{Transform, rotation_vector_unchecked};
use crate::{Data, FrameId, Model, OscError, Result};

/// Settings of [`inverse_kinematics`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseKinematicsOptions {
    /// Largest number of resolved-rate steps.
    pub max_iterations: usize,
    /// Convergence: ‖p_d − p‖ ≤ this (model length unit).
    pub position_tolerance: f64,
    /// Convergence: the angle of R_d Rᵀ ≤ this (rad).
    pub orientation_tolerance: f64,
    /// The position error fed to one step is shortened to this length (keeps every step in the
    /// range where the linear model δx0 = J0 δq holds).
    pub max_linear_step: f64,
    /// The rotation error fed to one step is shortened to this angle (rad).
    pub max_angular_step: f64,
    /// Every step δq is scaled down so that max_i |δq_i| ≤ this (rad or length unit); bounds
    /// the motion near singular configurations.
    pub max_joint_step: f64,
    /// How J0 is inverted at every step.
    pub inverse: RateInverse,
    /// Gain k of the null-space motion δq0 = k (q_posture − q) when a posture is given.
    pub null_space_gain: f64,
}

impl Default for InverseKinematicsOptions {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            position_tolerance: 1e-10,
            orientation_tolerance: 1e-10,
            max_linear_step: 0.1,
            max_angular_step: 0.3,
            max_joint_step: 0.3,
            inverse: RateInverse::PseudoInverse { tolerance: 1e-6 },
            null_space_gain: 0.1,
        }
    }
}

/// What [`inverse_kinematics`] reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseKinematicsSolution {
    /// Resolved-rate steps taken.
    pub iterations: usize,
    /// Final ‖p_d − p‖.
    pub position_error: f64,
    /// Final rotation angle between the target and the reached orientation (rad).
    pub orientation_error: f64,
}

/// Iterative inverse kinematics: solves G(q) = x_d for the pose `target` of frame `frame` (in
/// the base frame) by repeated [`super::resolved_rate::resolved_motion_rate_step`]s (§3.1.1), starting from the
/// configuration in `q` and leaving the solution there.
///
/// Each iteration computes the pose error δx0 = (p_d − p; δΦ), with δΦ the rotation vector of
/// R_d Rᵀ (so that exp(δΦ̂) R = R_d), shortens it to `max_linear_step` / `max_angular_step`,
/// takes one step and scales it to `max_joint_step`. With `posture` = Some(q_p) and a redundant
/// arm (n > 6, or a rank-deficient J0), the null-space motion δq0 = k (q_p − q) of eq. 3.3
/// pulls the arm towards q_p without disturbing the end effector (ignored with the damped
/// inverse and on the square exact path).
///
/// For an arm that cannot produce every spatial motion (e.g. a planar arm) the target must be
/// compatible with its mobility, or the iteration does not converge. Joint limits are not
/// enforced.
///
/// No allocation.
///
/// Errors: [`OscError::NoConvergence`] (with the last ‖(δp; δΦ)‖ as residual) when the
/// tolerances are not met within `max_iterations` — the target is out of reach, or the start
/// is too far for the chosen step sizes; `q` then holds the last iterate.
/// [`OscError::InvalidArgument`] for bad options, and the errors of
/// [`super::resolved_rate::resolved_motion_rate_step`] (e.g. [`OscError::SingularMatrix`] on the square exact path).
#[allow(clippy::too_many_arguments)]
pub fn inverse_kinematics(
    model: &Model,
    data: &mut Data,
    frame: FrameId,
    target: &Transform,
    q: &mut [f64],
    posture: Option<&[f64]>,
    options: &InverseKinematicsOptions,
    ws: &mut ResolvedRateWorkspace,
) -> Result<InverseKinematicsSolution> {
    ws.check(model)?;
    check_options(options)?;
    check_finite("target rotation", target.rotation.as_slice())?;
    check_finite("target translation", target.translation.as_slice())?;
    check_vector("q", q, model.dof())?;
    if let Some(p) = posture {
        check_vector("posture", p, model.dof())?;
    }
    let use_null_space = posture.is_some()
        && !matches!(options.inverse, RateInverse::Damped { .. })
        && !(model.dof() == 6 && matches!(options.inverse, RateInverse::Exact { .. }));
    let mut iterations = 0;
    loop {
        let pose = frame_pose(model, data, q, frame)?;
        let dp = target.translation - pose.translation;
        let dphi = rotation_vector_unchecked(&(target.rotation * pose.rotation.transpose()));
        let (ep, er) = (dp.norm(), dphi.norm());
        if ep <= options.position_tolerance && er <= options.orientation_tolerance {
            return Ok(InverseKinematicsSolution {
                iterations,
                position_error: ep,
                orientation_error: er,
            });
        }
        if iterations == options.max_iterations {
            return Err(OscError::NoConvergence {
                what: "inverse kinematics",
                iterations,
                residual: (ep * ep + er * er).sqrt(),
            });
        }
        let dp = shorten(dp, options.max_linear_step);
        let dphi = shorten(dphi, options.max_angular_step);
        let dx0 = [dp.x, dp.y, dp.z, dphi.x, dphi.y, dphi.z];
        let dq0 = match posture {
            Some(p) if use_null_space => {
                for ((d, pi), qi) in ws.null_motion.iter_mut().zip(p).zip(q.iter()) {
                    *d = options.null_space_gain * (pi - qi);
                }
                Some(ws.null_motion.as_slice())
            }
            _ => None,
        };
        rate_step(
            model,
            data,
            q,
            frame,
            &dx0,
            dq0,
            options.inverse,
            &mut ws.buffers,
            &mut ws.step,
        )?;
        let largest = ws.step.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let scale = if largest > options.max_joint_step {
            options.max_joint_step / largest
        } else {
            1.0
        };
        for (qi, d) in q.iter_mut().zip(&ws.step) {
            *qi += scale * d;
        }
        iterations += 1;
    }
}

/// `v` shortened to length `max` if it is longer.
#[inline]
fn shorten(v: Vector3<f64>, max: f64) -> Vector3<f64> {
    let n = v.norm();
    if n > max { v * (max / n) } else { v }
}

fn check_options(o: &InverseKinematicsOptions) -> Result<()> {
    let positive = [
        ("position_tolerance", o.position_tolerance),
        ("orientation_tolerance", o.orientation_tolerance),
        ("max_linear_step", o.max_linear_step),
        ("max_angular_step", o.max_angular_step),
        ("max_joint_step", o.max_joint_step),
    ];
    for (argument, value) in positive {
        if !value.is_finite() || value <= 0.0 {
            return Err(OscError::InvalidArgument {
                argument,
                reason: format!(
                    "must be finite and > 0, got {}",
                    crate::error::number(value)
                ),
            });
        }
    }
    if !o.null_space_gain.is_finite() || o.null_space_gain < 0.0 {
        return Err(OscError::InvalidArgument {
            argument: "null_space_gain",
            reason: format!("must be finite and ≥ 0, got {}", o.null_space_gain),
        });
    }
    match o.inverse {
        RateInverse::Exact { tolerance } | RateInverse::PseudoInverse { tolerance } => {
            check_tolerance(tolerance)
        }
        RateInverse::Damped { lambda } if !lambda.is_finite() || lambda < 0.0 => {
            Err(OscError::InvalidArgument {
                argument: "lambda",
                reason: format!("the damping factor must be finite and ≥ 0, got {lambda}"),
            })
        }
        RateInverse::Damped { .. } => Ok(()),
    }
}

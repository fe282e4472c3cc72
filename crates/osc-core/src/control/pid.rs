//! Independent-joint PID control (§3.1.3 of the notes).

use nalgebra::DVector;

use crate::error::{check_len, check_vector};
use crate::{OscError, Result};

/// An independent-joint PID controller (§3.1.3): every joint i is servoed on its own,
///
/// Γ_i = k_p,i e_i + k_i,i z_i + k_d,i ė_i,  e = q_d − q,  ė = q̇_d − q̇,  z_i ≈ ∫ e_i dt,
///
/// ignoring the dynamic coupling between joints (the gains are tuned for an average
/// configuration, and disturbance rejection relies on large gains and high servo rates).
///
/// The integrator is a rectangle rule evaluated before the output: at every call
/// z ← clamp(z + e dt), then Γ is computed with the new z. Two anti-windup mechanisms:
///
/// * **integrator clamp** ([`JointPid::with_integral_limit`]): the integral contribution is
///   bounded, |k_i,i z_i| ≤ limit_i (the state z_i itself is clamped to ±limit_i / k_i,i);
/// * **output saturation** ([`JointPid::with_output_limit`]): |Γ_i| ≤ limit_i, with conditional
///   integration — while Γ_i is saturated and e_i pushes further into the saturation the
///   integrator is frozen.
///
/// Both limits default to +∞. Sized once; [`JointPid::compute`] does not allocate.
#[derive(Debug, Clone, PartialEq)]
pub struct JointPid {
    kp: DVector<f64>,
    ki: DVector<f64>,
    kd: DVector<f64>,
    integral_limit: DVector<f64>,
    output_limit: DVector<f64>,
    integral: DVector<f64>,
}

impl JointPid {
    /// A PID controller with per-joint gains (all of the same length n, finite and ≥ 0), zero
    /// integrator state and no limits.
    ///
    /// Errors: [`OscError::DimensionMismatch`] for lengths that differ, [`OscError::NonFinite`],
    /// [`OscError::InvalidArgument`] for a negative gain.
    pub fn new(kp: &[f64], ki: &[f64], kd: &[f64]) -> Result<Self> {
        let n = kp.len();
        check_gains("kp", kp, n)?;
        check_gains("ki", ki, n)?;
        check_gains("kd", kd, n)?;
        Ok(Self {
            kp: DVector::from_column_slice(kp),
            ki: DVector::from_column_slice(ki),
            kd: DVector::from_column_slice(kd),
            integral_limit: DVector::from_element(n, f64::INFINITY),
            output_limit: DVector::from_element(n, f64::INFINITY),
            integral: DVector::zeros(n),
        })
    }

    /// Bounds the integral contribution |k_i,i z_i| ≤ `limits[i]` (torque units, ≥ 0, +∞ for
    /// none).
    ///
    /// Errors: [`OscError::DimensionMismatch`], [`OscError::InvalidArgument`] for a negative or
    /// NaN limit.
    pub fn with_integral_limit(mut self, limits: &[f64]) -> Result<Self> {
        check_limits("integral_limit", limits, self.dof())?;
        self.integral_limit.copy_from_slice(limits);
        self.clamp_integral();
        Ok(self)
    }

    /// Saturates the output |Γ_i| ≤ `limits[i]` (≥ 0, +∞ for none; e.g. the joint effort
    /// limits), with conditional integration.
    ///
    /// Errors: [`OscError::DimensionMismatch`], [`OscError::InvalidArgument`] for a negative or
    /// NaN limit.
    pub fn with_output_limit(mut self, limits: &[f64]) -> Result<Self> {
        check_limits("output_limit", limits, self.dof())?;
        self.output_limit.copy_from_slice(limits);
        Ok(self)
    }

    /// Number of joints n.
    pub fn dof(&self) -> usize {
        self.kp.len()
    }

    /// Replaces the gains (the integrator state is kept, then re-clamped).
    ///
    /// Errors: as [`JointPid::new`]; on error nothing changes.
    pub fn set_gains(&mut self, kp: &[f64], ki: &[f64], kd: &[f64]) -> Result<()> {
        let n = self.dof();
        check_gains("kp", kp, n)?;
        check_gains("ki", ki, n)?;
        check_gains("kd", kd, n)?;
        self.kp.copy_from_slice(kp);
        self.ki.copy_from_slice(ki);
        self.kd.copy_from_slice(kd);
        self.clamp_integral();
        Ok(())
    }

    /// Proportional gains k_p.
    pub fn kp(&self) -> &[f64] {
        self.kp.as_slice()
    }

    /// Integral gains k_i.
    pub fn ki(&self) -> &[f64] {
        self.ki.as_slice()
    }

    /// Derivative gains k_d.
    pub fn kd(&self) -> &[f64] {
        self.kd.as_slice()
    }

    /// The integrator state z ≈ ∫(q_d − q) dt.
    pub fn integral(&self) -> &[f64] {
        self.integral.as_slice()
    }

    /// Zeroes the integrator.
    pub fn reset(&mut self) {
        self.integral.fill(0.0);
    }

    /// One servo tick: advances the integrator by `dt` and writes the joint torques
    /// Γ = K_p e + K_i z + K_d ė to `out` (all vectors of length n).
    ///
    /// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`],
    /// [`OscError::InvalidArgument`] for dt ≤ 0 or non-finite. On error the state is unchanged.
    pub fn compute(
        &mut self,
        q: &[f64],
        qd: &[f64],
        q_des: &[f64],
        qd_des: &[f64],
        dt: f64,
        out: &mut [f64],
    ) -> Result<()> {
        let n = self.dof();
        check_vector("q", q, n)?;
        check_vector("qd", qd, n)?;
        check_vector("q_des", q_des, n)?;
        check_vector("qd_des", qd_des, n)?;
        check_len("out", out, n)?;
        if !dt.is_finite() || dt <= 0.0 {
            return Err(OscError::InvalidArgument {
                argument: "dt",
                reason: format!("the time step must be finite and > 0, got {dt}"),
            });
        }
        for i in 0..n {
            let e = q_des[i] - q[i];
            let ed = qd_des[i] - qd[i];
            let (kp, ki, kd) = (self.kp[i], self.ki[i], self.kd[i]);
            let z_old = self.integral[i];
            let z_new = if ki > 0.0 {
                clamp_state(z_old + e * dt, self.integral_limit[i] / ki)
            } else {
                z_old
            };
            let limit = self.output_limit[i];
            let unsaturated = kp * e + ki * z_new + kd * ed;
            let (z, tau) = if unsaturated.abs() > limit && e * unsaturated > 0.0 {
                // Saturated and integrating further into the saturation: freeze z.
                (z_old, (kp * e + ki * z_old + kd * ed).clamp(-limit, limit))
            } else {
                (z_new, unsaturated.clamp(-limit, limit))
            };
            self.integral[i] = z;
            out[i] = tau;
        }
        Ok(())
    }

    fn clamp_integral(&mut self) {
        for i in 0..self.dof() {
            if self.ki[i] > 0.0 {
                self.integral[i] =
                    clamp_state(self.integral[i], self.integral_limit[i] / self.ki[i]);
            }
        }
    }
}

/// `z` clamped to [−bound, bound] (bound may be +∞).
#[inline]
fn clamp_state(z: f64, bound: f64) -> f64 {
    z.clamp(-bound, bound)
}

/// Gains: length n, finite, ≥ 0.
pub(crate) fn check_gains(argument: &'static str, gains: &[f64], n: usize) -> Result<()> {
    check_vector(argument, gains, n)?;
    if let Some(g) = gains.iter().find(|g| **g < 0.0) {
        return Err(OscError::InvalidArgument {
            argument,
            reason: format!("gains must be ≥ 0, got {g}"),
        });
    }
    Ok(())
}

/// Limits: length n, ≥ 0 (+∞ allowed), not NaN.
pub(crate) fn check_limits(argument: &'static str, limits: &[f64], n: usize) -> Result<()> {
    if limits.len() != n {
        return Err(OscError::DimensionMismatch {
            argument,
            expected: n,
            actual: limits.len(),
        });
    }
    if let Some(l) = limits.iter().find(|l| l.is_nan() || **l < 0.0) {
        return Err(OscError::InvalidArgument {
            argument,
            reason: format!("limits must be ≥ 0 (or +∞), got {l}"),
        });
    }
    Ok(())
}

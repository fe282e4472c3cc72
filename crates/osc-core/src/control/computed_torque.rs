//! Joint-space dynamic control: the computed-torque method (§3.3 of the notes, eq. 3.23).

use nalgebra::{DVector, DVectorView, DVectorViewMut};

use super::pid::{check_gains, check_limits};
use crate::dynamics::{inverse_dynamics, mass_matrix, nonlinear_effects};
use crate::error::{check_len, check_vector};
use crate::{Data, Model, OscError, Result};

/// A joint-space reference: desired positions q_d, velocities q̇_d and accelerations q̈_d
/// (each of length n).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointReference<'a> {
    /// q_d.
    pub q: &'a [f64],
    /// q̇_d.
    pub qd: &'a [f64],
    /// q̈_d.
    pub qdd: &'a [f64],
}

/// The computed-torque controller (dynamic decoupling, §3.3):
///
/// Γ = Â(q) Γ* + b̂(q, q̇) + ĝ(q)  (eq. 3.23),
/// Γ* = q̈_d + K_v (q̇_d − q̇) + K_p (q_d − q) [+ K_i ∫(q_d − q) dt],
///
/// with diagonal gains. Â, b̂ and ĝ are those of the model given at construction: the plant's
/// own model for exact decoupling (then q̈ = Γ* and every joint error obeys
/// ë + k_v ė + k_p e = 0), or a perturbed copy (e.g. built with [`Model::map_inertias`]) to
/// study robustness. Rotor inertias of the model enter Â as in the dynamics module.
///
/// [`ComputedTorque::compute`] evaluates eq. 3.23 in one recursive Newton–Euler pass: the
/// inverse dynamics at q̈ = Γ* is exactly Â Γ* + b̂ + ĝ (eq. 3.13), in O(n) and without forming
/// Â. [`ComputedTorque::compute_explicit`] forms Â (CRBA) and b̂ + ĝ (RNEA) and multiplies; the
/// two agree to rounding.
///
/// The optional integral term ([`ComputedTorque::with_integral`]) uses the same rectangle
/// integrator and clamp as [`super::JointPid`]: z ← clamp(z + e dt) before Γ* is evaluated,
/// |k_i,i z_i| ≤ limit_i (acceleration units). It removes the steady-state error caused by
/// wrong estimates (e.g. ĝ ≠ g).
///
/// Owns its [`Data`]; sized once; `compute` does not allocate.
#[derive(Debug, Clone)]
pub struct ComputedTorque {
    model: Model,
    data: Data,
    kp: DVector<f64>,
    kv: DVector<f64>,
    ki: DVector<f64>,
    integral_limit: DVector<f64>,
    integral: DVector<f64>,
    /// Integration period of the integral term (0: no integral term).
    dt: f64,
    /// Γ* of the last call.
    command: DVector<f64>,
}

impl ComputedTorque {
    /// A computed-torque controller on `model` (the estimates Â, b̂, ĝ) with proportional and
    /// derivative gains K_p = diag(`kp`), K_v = diag(`kv`) (length n, finite, ≥ 0).
    ///
    /// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`],
    /// [`OscError::InvalidArgument`] for a negative gain.
    pub fn new(model: Model, kp: &[f64], kv: &[f64]) -> Result<Self> {
        let n = model.dof();
        check_gains("kp", kp, n)?;
        check_gains("kv", kv, n)?;
        let data = model.create_data();
        Ok(Self {
            model,
            data,
            kp: DVector::from_column_slice(kp),
            kv: DVector::from_column_slice(kv),
            ki: DVector::zeros(n),
            integral_limit: DVector::from_element(n, f64::INFINITY),
            integral: DVector::zeros(n),
            dt: 0.0,
            command: DVector::zeros(n),
        })
    }

    /// Gains placing both poles of every decoupled joint at −ω_i (critical damping):
    /// k_p = ω², k_v = 2ω, so that e(t) = (e_0 + (ė_0 + ω e_0) t) e^(−ω t).
    ///
    /// Errors: as [`ComputedTorque::new`] (ω must be finite and ≥ 0).
    pub fn critically_damped(model: Model, natural_frequency: &[f64]) -> Result<Self> {
        check_gains("natural_frequency", natural_frequency, model.dof())?;
        let mut c = Self::new(
            model,
            &vec![0.0; natural_frequency.len()],
            &vec![0.0; natural_frequency.len()],
        )?;
        for (i, w) in natural_frequency.iter().enumerate() {
            c.kp[i] = w * w;
            c.kv[i] = 2.0 * w;
        }
        Ok(c)
    }

    /// Adds the integral term K_i ∫(q_d − q) dt to Γ*, integrated with period `dt` at every
    /// call, its contribution bounded by |k_i,i z_i| ≤ `integral_limit[i]` (+∞ for none).
    ///
    /// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`],
    /// [`OscError::InvalidArgument`] for negative gains or limits, or dt ≤ 0.
    pub fn with_integral(mut self, ki: &[f64], integral_limit: &[f64], dt: f64) -> Result<Self> {
        let n = self.model.dof();
        check_gains("ki", ki, n)?;
        check_limits("integral_limit", integral_limit, n)?;
        if !dt.is_finite() || dt <= 0.0 {
            return Err(OscError::InvalidArgument {
                argument: "dt",
                reason: format!("the integration period must be finite and > 0, got {dt}"),
            });
        }
        self.ki.copy_from_slice(ki);
        self.integral_limit.copy_from_slice(integral_limit);
        self.dt = dt;
        Ok(self)
    }

    /// The model providing Â, b̂, ĝ.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Number of joints n.
    pub fn dof(&self) -> usize {
        self.model.dof()
    }

    /// K_p (diagonal).
    pub fn kp(&self) -> &[f64] {
        self.kp.as_slice()
    }

    /// K_v (diagonal).
    pub fn kv(&self) -> &[f64] {
        self.kv.as_slice()
    }

    /// K_i (diagonal; zero without an integral term).
    pub fn ki(&self) -> &[f64] {
        self.ki.as_slice()
    }

    /// The integrator state z ≈ ∫(q_d − q) dt.
    pub fn integral(&self) -> &[f64] {
        self.integral.as_slice()
    }

    /// Γ*, the input of the decoupled system, of the last call.
    pub fn command(&self) -> &[f64] {
        self.command.as_slice()
    }

    /// Zeroes the integrator.
    pub fn reset(&mut self) {
        self.integral.fill(0.0);
    }

    /// The joint torques Γ of eq. 3.23 for the state (q, q̇) and the reference, written to
    /// `out`, as Γ = RNEA(q, q̇, q̈ = Γ*) = Â Γ* + b̂ + ĝ. Advances the integrator (if any) by dt.
    /// No allocation.
    ///
    /// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`]. On error the integrator
    /// is unchanged.
    pub fn compute(
        &mut self,
        q: &[f64],
        qd: &[f64],
        reference: &JointReference<'_>,
        out: &mut [f64],
    ) -> Result<()> {
        self.check(q, qd, reference, out)?;
        self.update_command(q, qd, reference);
        let tau = inverse_dynamics(&self.model, &mut self.data, q, qd, self.command.as_slice())?;
        out.copy_from_slice(tau.as_slice());
        Ok(())
    }

    /// As [`ComputedTorque::compute`], but evaluating eq. 3.23 literally: Â(q) by the composite
    /// rigid body algorithm, b̂ + ĝ by RNEA at q̈ = 0, then Γ = Â Γ* + (b̂ + ĝ). O(n²); for
    /// cross-checking and for users who need Â anyway. No allocation.
    ///
    /// Errors: as [`ComputedTorque::compute`].
    pub fn compute_explicit(
        &mut self,
        q: &[f64],
        qd: &[f64],
        reference: &JointReference<'_>,
        out: &mut [f64],
    ) -> Result<()> {
        self.check(q, qd, reference, out)?;
        self.update_command(q, qd, reference);
        mass_matrix(&self.model, &mut self.data, q)?;
        nonlinear_effects(&self.model, &mut self.data, q, qd)?;
        let n = self.model.dof();
        let mut tau = DVectorViewMut::from_slice(out, n);
        tau.copy_from(&self.data.nonlinear_effects);
        tau.gemv(
            1.0,
            &self.data.joint_space.mass_matrix,
            &DVectorView::from_slice(self.command.as_slice(), n),
            1.0,
        );
        Ok(())
    }

    fn check(
        &self,
        q: &[f64],
        qd: &[f64],
        reference: &JointReference<'_>,
        out: &[f64],
    ) -> Result<()> {
        let n = self.model.dof();
        check_vector("q", q, n)?;
        check_vector("qd", qd, n)?;
        check_vector("reference.q", reference.q, n)?;
        check_vector("reference.qd", reference.qd, n)?;
        check_vector("reference.qdd", reference.qdd, n)?;
        check_len("out", out, n)?;
        Ok(())
    }

    /// Γ* = q̈_d + K_v ė + K_p e + K_i z, after z ← clamp(z + e dt).
    fn update_command(&mut self, q: &[f64], qd: &[f64], reference: &JointReference<'_>) {
        for i in 0..self.model.dof() {
            let e = reference.q[i] - q[i];
            let ed = reference.qd[i] - qd[i];
            let ki = self.ki[i];
            if ki > 0.0 && self.dt > 0.0 {
                let bound = self.integral_limit[i] / ki;
                self.integral[i] = (self.integral[i] + e * self.dt).clamp(-bound, bound);
            }
            self.command[i] =
                reference.qdd[i] + self.kv[i] * ed + self.kp[i] * e + ki * self.integral[i];
        }
    }
}

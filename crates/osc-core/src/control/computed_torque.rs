//! Joint-space dynamic control: the computed-torque method (§3.3 of the notes, eq. 3.23).

use nalgebra::{DVector, DVectorView, DVectorViewMut};

use super::JointReference;
use super::pid::{check_gains, check_limits};
use crate::controller::{ControlInput, Controller, EstimateModel};
use crate::dynamics::{inverse_dynamics, mass_matrix, nonlinear_effects};
use crate::error::check_len;
use crate::{Data, Model, OscError, Result};

/// The computed-torque controller (dynamic decoupling, §3.3):
///
/// Γ = Â(q) Γ* + b̂(q, q̇) + ĝ(q)  (eq. 3.23),
/// Γ* = q̈_d + K_v (q̇_d − q̇) + K_p (q_d − q) [+ K_i ∫(q_d − q) dt],
///
/// with diagonal gains. Â, b̂ and ĝ are those of the model passed to each call (exact
/// decoupling when it is the robot's own model: then q̈ = Γ* and every joint error obeys
/// ë + k_v ė + k_p e = 0), or of an estimate model held by the controller
/// ([`Self::with_estimate_model`], e.g. a copy built with [`Model::map_inertias`]) to study
/// robustness. Rotor inertias of the model enter Â as in the dynamics module.
///
/// As a [`Controller`] (reference [`JointReference`]) it evaluates eq. 3.23 in one recursive
/// Newton–Euler pass: the inverse dynamics at q̈ = Γ* is exactly Â Γ* + b̂ + ĝ (eq. 3.13), in
/// O(n) and without forming Â. [`ComputedTorque::torque_explicit`] forms Â (CRBA) and b̂ + ĝ
/// (RNEA) and multiplies; the two agree to rounding.
///
/// The optional integral term ([`ComputedTorque::with_integral`]) uses the same rectangle
/// integrator and clamp as [`super::JointPid`]: z ← clamp(z + e dt) before Γ* is evaluated,
/// |k_i,i z_i| ≤ limit_i (acceleration units). It removes the steady-state error caused by
/// wrong estimates (e.g. ĝ ≠ g).
///
/// Sized once; a control step does not allocate.
#[derive(Debug, Clone)]
pub struct ComputedTorque {
    n: usize,
    estimate: Option<EstimateModel>,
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
    /// A computed-torque controller for `model` with proportional and derivative gains
    /// K_p = diag(`kp`), K_v = diag(`kv`) (length n, finite, ≥ 0).
    ///
    /// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`],
    /// [`OscError::InvalidArgument`] for a negative gain.
    pub fn new(model: &Model, kp: &[f64], kv: &[f64]) -> Result<Self> {
        let n = model.dof();
        check_gains("kp", kp, n)?;
        check_gains("kv", kv, n)?;
        Ok(Self {
            n,
            estimate: None,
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
    pub fn critically_damped(model: &Model, natural_frequency: &[f64]) -> Result<Self> {
        check_gains("natural_frequency", natural_frequency, model.dof())?;
        let kp: Vec<f64> = natural_frequency.iter().map(|w| w * w).collect();
        let kv: Vec<f64> = natural_frequency.iter().map(|w| 2.0 * w).collect();
        Self::new(model, &kp, &kv)
    }

    /// Takes Â, b̂ and ĝ from `estimate`, a model with the kinematics of `model` (the robot)
    /// and other dynamic parameters, instead of the model passed to each call.
    ///
    /// Errors: [`OscError::WorkspaceMismatch`] for another number of joints,
    /// [`OscError::InvalidArgument`] if the kinematics differ.
    pub fn with_estimate_model(mut self, model: &Model, estimate: Model) -> Result<Self> {
        self.check_model(model)?;
        self.estimate = Some(EstimateModel::new(model, estimate)?);
        Ok(self)
    }

    /// The estimate model, if one is held.
    pub fn estimate_model(&self) -> Option<&Model> {
        self.estimate.as_ref().map(|e| &e.model)
    }

    /// Adds the integral term K_i ∫(q_d − q) dt to Γ*, integrated with period `dt` at every
    /// call, its contribution bounded by |k_i,i z_i| ≤ `integral_limit[i]` (+∞ for none).
    ///
    /// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`],
    /// [`OscError::InvalidArgument`] for negative gains or limits, or dt ≤ 0.
    pub fn with_integral(mut self, ki: &[f64], integral_limit: &[f64], dt: f64) -> Result<Self> {
        let n = self.n;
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

    /// Number of joints n.
    pub fn dof(&self) -> usize {
        self.n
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

    /// As [`Controller::torque`], but evaluating eq. 3.23 literally: Â(q) by the composite
    /// rigid body algorithm, b̂ + ĝ by RNEA at q̈ = 0, then Γ = Â Γ* + (b̂ + ĝ). O(n²); for
    /// cross-checking and for users who need Â anyway. No allocation.
    ///
    /// Errors: as [`Controller::torque`].
    pub fn torque_explicit(
        &mut self,
        model: &Model,
        data: &mut Data,
        input: &ControlInput<'_>,
        reference: &JointReference,
        out: &mut [f64],
    ) -> Result<()> {
        self.check(model, data, input, reference, out)?;
        self.update_command(input.q, input.qd, reference);
        let (m, d) = EstimateModel::select(&mut self.estimate, model, data);
        mass_matrix(m, d, input.q)?;
        nonlinear_effects(m, d, input.q, input.qd)?;
        let n = self.n;
        let mut tau = DVectorViewMut::from_slice(out, n);
        tau.copy_from(&d.nonlinear_effects);
        tau.gemv(
            1.0,
            &d.joint_space.mass_matrix,
            &DVectorView::from_slice(self.command.as_slice(), n),
            1.0,
        );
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

    fn check(
        &self,
        model: &Model,
        data: &Data,
        input: &ControlInput<'_>,
        reference: &JointReference,
        out: &[f64],
    ) -> Result<()> {
        self.check_model(model)?;
        model.check_data(data)?;
        input.check(self.n)?;
        reference.check(self.n)?;
        check_len("out", out, self.n)
    }

    /// Γ* = q̈_d + K_v ė + K_p e + K_i z, after z ← clamp(z + e dt).
    fn update_command(&mut self, q: &[f64], qd: &[f64], reference: &JointReference) {
        for i in 0..self.n {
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

impl Controller for ComputedTorque {
    type System = Model;
    type Reference = JointReference;

    /// The joint torques Γ of eq. 3.23 for the state of `input` and the reference, written to
    /// `out`, as Γ = RNEA(q, q̇, q̈ = Γ*) = Â Γ* + b̂ + ĝ. Advances the integrator (if any) by dt.
    /// No allocation.
    ///
    /// Errors: [`OscError::WorkspaceMismatch`], [`OscError::DimensionMismatch`],
    /// [`OscError::NonFinite`]. On error the integrator is unchanged.
    fn torque(
        &mut self,
        model: &Model,
        data: &mut Data,
        input: &ControlInput<'_>,
        reference: &JointReference,
        out: &mut [f64],
    ) -> Result<()> {
        self.check(model, data, input, reference, out)?;
        self.update_command(input.q, input.qd, reference);
        let (m, d) = EstimateModel::select(&mut self.estimate, model, data);
        let tau = inverse_dynamics(m, d, input.q, input.qd, self.command.as_slice())?;
        out.copy_from_slice(tau.as_slice());
        Ok(())
    }
}

//! The two-rate implementation of §4.4.5: dynamic coefficients at a low rate, the servo at a
//! high rate.

use nalgebra::{DMatrix, DVector};

use super::decoupling::{DynamicDecoupling, check_cycle, select};
use super::trajectory_tracking::{TrackingCommand, tracking_acceleration};
use super::{OrientationErrorKind, ServoGains};
use crate::controller::{ControlInput, Controller};
use crate::error::{check_finite, check_vector};
use crate::operational::TaskConditioning;
use crate::operational::christoffel_force::{
    ChristoffelForceWorkspace, coriolis_centrifugal_force_coefficients,
    coriolis_centrifugal_force_from_coefficients,
};
use crate::operational::reference::PoseReference;
use crate::{Data, Model, OscError, Result};

/// Trajectory tracking with dynamic decoupling, split into the two layers of §4.4.5: "a low
/// rate dynamic parameter evaluation layer, that updates the dynamic parameters, and a high
/// rate servo control layer that computes the command vector using the updated dynamic
/// coefficients", the velocity dependence being factored out as μ = M_μ(q) [q̇q̇] (eq. 4.17).
///
/// **Low rate**, [`Self::refresh_coefficients`] at q (the velocity is not used): the joint-space
/// model of the estimate at (q, q̇ = 0), then the configuration-dependent coefficients
/// J (and J0), Λ̂, J̄ (hence Nᵀ = I − JᵀJ̄ᵀ), p̂, Â, and the coefficient matrix
/// M_μ = J̄ᵀB − Λ̂H (m × n(n+1)/2) of μ̂ = M_μ[q̇q̇]
/// ([`coriolis_centrifugal_force_coefficients`]: Christoffel symbols B of eq. 4.13, Jacobian Hessian H of
/// eq. 4.16). O(n⁴) for M_μ.
///
/// **High rate**, [`Controller::torque`] at (q, q̇), exactly:
/// 1. forward kinematics at q and the basic Jacobian J0(q) of the task frame (O(n)), giving
///    x_p, R and ϑ = J0 q̇ — the measured task state;
/// 2. F* from the trajectory-tracking law ([`tracking_acceleration`]) and its task components;
/// 3. the products [q̇q̇] = (q̇_i q̇_j, i ≤ j) and μ̂ = M_μ[q̇q̇] with the cached M_μ (m·n(n+1)/2
///    multiply-adds);
/// 4. F = Λ̂F* + μ̂ + p̂ with the cached Λ̂, p̂;
/// 5. Γ = JᵀF with the fresh J = S J0 of step 1, plus NᵀΓ0 with the cached J, J̄ (and the cached
///    Â for a null-space acceleration).
///
/// No mass matrix, factorisation, Λ̂, μ̂ (other than step 3) or p̂ is recomputed at the high rate.
/// Refreshed at every step it gives the torques of the single-rate [`super::TrajectoryTracking`]
/// (to rounding: M_μ[q̇q̇] and J̄ᵀb − ΛJ̇q̇ are two evaluations of μ).
///
/// The owned [`DynamicDecoupling`] provides the estimates (its estimate model, μ̂ and p̂
/// switches and null-space torque apply; its `update_*` methods are called by this type). No
/// allocation in [`Controller::torque`].
///
/// As a [`Controller`], [`Controller::refresh`] is the low-rate layer at the measured q and
/// [`Controller::refresh_period`] the period given by [`Self::with_refresh_period`] (if any); a
/// loop with its own refresh schedule may use another.
#[derive(Debug, Clone)]
pub struct TwoRateController {
    decoupling: DynamicDecoupling,
    translation: ServoGains,
    rotation: ServoGains,
    orientation_error: OrientationErrorKind,
    workspace: ChristoffelForceWorkspace,
    coefficients: DMatrix<f64>,
    products: Vec<f64>,
    coriolis: DVector<f64>,
    refreshed: bool,
    refresh_period: Option<f64>,
    last: TrackingCommand,
    errors: [f64; 6],
}

impl TwoRateController {
    /// A two-rate controller on `decoupling`'s task and estimates with the tracking gains
    /// `translation`, `rotation`; δΦ from Euler parameters (eq. 4.61) unless changed.
    ///
    /// `model` is the robot (it sizes the Christoffel workspace).
    ///
    /// Errors: [`OscError::WorkspaceMismatch`] if `model` and `decoupling` differ in size.
    pub fn new(
        model: &Model,
        decoupling: DynamicDecoupling,
        translation: ServoGains,
        rotation: ServoGains,
    ) -> Result<Self> {
        let n = model.dof();
        if decoupling.dof() != n {
            return Err(OscError::WorkspaceMismatch {
                model_dof: n,
                data_dof: decoupling.dof(),
            });
        }
        let m = decoupling.dim();
        let pairs = n * (n + 1) / 2;
        Ok(Self {
            decoupling,
            translation,
            rotation,
            orientation_error: OrientationErrorKind::default(),
            workspace: ChristoffelForceWorkspace::new(model),
            coefficients: DMatrix::zeros(m, pairs),
            products: vec![0.0; pairs],
            coriolis: DVector::zeros(m),
            refreshed: false,
            refresh_period: None,
            last: TrackingCommand::default(),
            errors: [0.0; 6],
        })
    }

    /// The formula for δΦ.
    pub fn with_orientation_error(mut self, kind: OrientationErrorKind) -> Self {
        self.orientation_error = kind;
        self
    }

    /// The period (s, > 0) at which a loop should call the low-rate layer
    /// ([`Controller::refresh_period`]).
    ///
    /// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] for a period ≤ 0.
    pub fn with_refresh_period(mut self, period: f64) -> Result<Self> {
        check_finite("refresh_period", &[period])?;
        if period <= 0.0 {
            return Err(OscError::InvalidArgument {
                argument: "refresh_period",
                reason: format!("must be positive, got {period}"),
            });
        }
        self.refresh_period = Some(period);
        Ok(self)
    }

    /// The decoupling layer (estimates and cached coefficients).
    pub fn decoupling(&self) -> &DynamicDecoupling {
        &self.decoupling
    }

    /// The decoupling layer, e.g. to set the null-space torque for the next cycle.
    pub fn decoupling_mut(&mut self) -> &mut DynamicDecoupling {
        &mut self.decoupling
    }

    /// The cached M_μ (m × n(n+1)/2) of μ̂ = M_μ[q̇q̇], eq. 4.17.
    pub fn coriolis_centrifugal_force_coefficients(&self) -> &DMatrix<f64> {
        &self.coefficients
    }

    /// F*₆ and the errors of the last torque.
    pub fn last_command(&self) -> &TrackingCommand {
        &self.last
    }

    /// The low-rate layer: all configuration-dependent coefficients at q (see the type
    /// documentation). Uses `data` (or the estimate model's workspace) for the joint-space
    /// model. M_μ is only computed when μ̂ compensation is on.
    ///
    /// Errors: as [`DynamicDecoupling::update_model`].
    pub fn refresh_coefficients(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
    ) -> Result<TaskConditioning> {
        check_vector("q", q, self.decoupling.dof())?;
        let conditioning = self.decoupling.update_configuration(model, data, q)?;
        if self.decoupling.coriolis_compensation() {
            let (ws, coefficients) = (&mut self.workspace, &mut self.coefficients);
            self.decoupling.with_dynamics(model, data, |m, d, task| {
                coriolis_centrifugal_force_coefficients(m, d, ws, task, q, coefficients)
            })?;
        }
        self.refreshed = true;
        Ok(conditioning)
    }

    /// The high-rate layer for a given task input F* (m) instead of the tracking law:
    /// Γ = Jᵀ(Λ̂F* + M_μ[q̇q̇] + p̂) + NᵀΓ0 from the cached coefficients.
    ///
    /// Errors: [`OscError::InvalidArgument`] before the first [`Self::refresh_coefficients`];
    /// [`OscError::WorkspaceMismatch`], [`OscError::DimensionMismatch`],
    /// [`OscError::NonFinite`].
    pub fn command_with_acceleration(
        &mut self,
        model: &Model,
        data: &mut Data,
        input: &ControlInput<'_>,
        f_star: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        self.measure(model, data, input, out)?;
        self.apply(input.qd, f_star, out)
    }

    /// Step 1 of the high-rate path, after the checks.
    fn measure(
        &mut self,
        model: &Model,
        data: &mut Data,
        input: &ControlInput<'_>,
        out: &[f64],
    ) -> Result<()> {
        check_cycle(model, data, self.decoupling.dof(), input, out)?;
        let (q, qd) = (input.q, input.qd);
        if !self.refreshed {
            return Err(OscError::InvalidArgument {
                argument: "self",
                reason: "refresh_coefficients must be called before the first torque".into(),
            });
        }
        self.decoupling.update_state(model, data, q, qd)?;
        Ok(())
    }

    /// Steps 3–5 of the high-rate path.
    fn apply(&mut self, qd: &[f64], f_star: &[f64], out: &mut [f64]) -> Result<()> {
        if self.decoupling.coriolis_compensation() {
            coriolis_centrifugal_force_from_coefficients(
                &self.coefficients,
                qd,
                &mut self.products,
                &mut self.coriolis,
            )?;
        } else {
            self.coriolis.fill(0.0);
        }
        self.decoupling
            .apply(f_star, None, Some(self.coriolis.as_slice()), out)
    }
}

impl Controller for TwoRateController {
    type System = Model;
    type Reference = PoseReference;

    /// The high-rate layer: Γ for the state of `input` and the tracking reference from the
    /// cached coefficients, written to `out` (n). `data` receives forward kinematics only.
    ///
    /// Errors: [`OscError::InvalidArgument`] before the first refresh; otherwise as
    /// [`Self::command_with_acceleration`] and [`tracking_acceleration`].
    fn torque(
        &mut self,
        model: &Model,
        data: &mut Data,
        input: &ControlInput<'_>,
        reference: &PoseReference,
        out: &mut [f64],
    ) -> Result<()> {
        self.measure(model, data, input, out)?;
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
        self.apply(input.qd, &f_star[..m], out)
    }

    /// The low-rate layer at the measured q ([`Self::refresh_coefficients`]).
    fn refresh(&mut self, model: &Model, data: &mut Data, input: &ControlInput<'_>) -> Result<()> {
        self.refresh_coefficients(model, data, input.q).map(|_| ())
    }

    fn refresh_period(&self) -> Option<f64> {
        self.refresh_period
    }

    /// (x_p − x_pd; δΦ) of the last torque.
    fn task_error(&self) -> &[f64] {
        &self.errors
    }
}

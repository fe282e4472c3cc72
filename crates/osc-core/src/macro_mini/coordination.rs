//! Dextrous dynamic coordination of a macro/mini manipulator (§7.3, eq. 7.19–7.21).
//!
//! The macro and the mini are controlled together as one redundant system (§7.3): the end
//! effector by operational-space control of the whole arm (eq. 5.7, the trajectory-tracking law
//! of §4.3.4 through a [`DynamicDecoupling`]), which, by minimising the instantaneous kinetic
//! energy, carries out the task essentially with the fast, light mini. Left alone, the mini then
//! runs into its joint limits. The coordination adds, in the dynamically consistent null space
//! (eq. 5.11), the attraction of the mini's joints to their mid-range:
//!
//! ```text
//! V_Dextrous(q) = k_d Σ_{i ≥ split} (q_i − (q̄_i + q_i)/2)²                       (eq. 7.19)
//! Γ_Dextrous = −∇V_Dextrous                                                     (eq. 7.20)
//! Γ_nd = [I − Jᵀ J̄ᵀ] Γ_Dextrous                                                   (eq. 7.21)
//! ```
//!
//! (the bounds q̄_i, q_i are the mini's joint limits, or a working range inside them), plus the
//! joint-limit avoidance the notes mention (a [`JointLimitPotential`]) and the joint dissipation
//! −k_vq A q̇ of §5.1.3, without which the internal motion that V_Dextrous starts is undamped
//! (the operational damping −k_v Λ ẋ does not see it) and the mini oscillates about mid-range
//! instead of converging. The potential is a [`PosturePotential`] whose target is the
//! mid-range, with stiffness 2 k_d on the mini joints and 0 on the macro joints
//! (½ · 2k_d (q − q_mid)² = k_d (q − q_mid)²).
//!
//! **Two forms of Γ0** ([`NullSpaceGradient`]). Eq. 7.20 is the plain gradient, in torque units
//! (k_d in N·m/rad² per joint); the singularity section of the same notes weights the gradient
//! by the kinetic energy matrix, Γ0 = −A(∇V0 + k_vq q̇) (eq. 5.18). Both are offered:
//!
//! * [`NullSpaceGradient::Unweighted`] (the default, eq. 7.20 as printed): Γ0 = −∇V − k_vq A q̇.
//! * [`NullSpaceGradient::MassWeighted`] (eq. 5.18): Γ0 = −A(∇V + k_vq q̇).
//!
//! They differ in how much of the potential reaches the heavy macro. What V asks for is an
//! internal motion in which the macro moves by d while the mini moves back to mid-range
//! (J_M d + J_m Δq_m = 0). In the unweighted form the mini torque τ_m = −∇V projected by Nᵀ puts
//! on the macro the force −J_Mᵀ Λ J A⁻¹ τ — minus the task force that τ_m would exert — so the
//! macro is pushed with a force of the size of the static equivalent of τ_m, and the internal
//! motion has a stiffness ≈ 2 k_d / (lever arm)² on the macro's mass M (with −k_vq A q̇ giving it
//! the damping rate k_vq). In the weighted form the internal acceleration is −N ∇V with
//! N = I − J̄J, and J̄ (the kinetic-energy-minimising inverse) attributes J ∇V almost entirely
//! to the light mini: the macro's share of −N∇V is reduced by about the ratio of the mini's
//! effective mass to M, and the return to mid-range becomes over-damped and slow (on the
//! PUMA-on-a-gantry scenario, 0.53 of the working range is left after 5 s with k_d = 8 s⁻²,
//! against 0.00 with the unweighted k_d = 160 N·m/rad²). The weighted form suits internal motions
//! of the mini alone (its own self-motion) with rates set in s⁻².
//!
//! **Gravity of the internal motions.** With p̂ = J̄ᵀ ĝ in F, the torque Jᵀ p̂ compensates only
//! the task part of gravity; the controller also projects ĝ with the rest of Γ0, so that
//! Jᵀ p̂ + Nᵀ ĝ = ĝ (eq. 5.11) holds all of the arm up (switched with the decoupling's gravity
//! compensation).
//!
//! Whatever Γ0, J A⁻¹ Nᵀ Γ0 = 0 (eq. 5.5 with J̄ of eq. 5.6): the null-space torques leave the
//! end effector's dynamics untouched, so that with exact estimates and no saturation the end
//! effector moves as with the plain whole-system controller.

use crate::controller::{ControlInput, Controller};
use crate::error::{check_len, check_vector};
use crate::operational::controllers::{
    DynamicDecoupling, OrientationErrorKind, ServoGains, TrackingCommand, check_gain, select,
    tracking_acceleration,
};
use crate::operational::reference::PoseReference;
use crate::redundancy::{
    JointLimitPotential, NullSpacePotential, PosturePotential, null_space_torque,
};
use crate::{Data, Model, OscError, Result};

/// The form of the null-space torque Γ0 before its projection by Nᵀ (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum NullSpaceGradient {
    /// Γ0 = −∇V − k_vq A q̇: the gradient of eq. 7.20 as printed, with §5.1.3's A-weighted
    /// dissipation. Stiffnesses in torque units (N·m/rad, N/m). The default.
    #[default]
    Unweighted,
    /// Γ0 = −A(∇V + k_vq q̇) (eq. 5.18): the internal motion obeys N q̈ = −N(∇V + k_vq q̇),
    /// stiffnesses in s⁻² (module docs: weak on a heavy macro).
    MassWeighted,
}

/// Dextrous dynamic coordination of a macro/mini manipulator (§7.3): whole-system
/// trajectory tracking (eq. 4.34 through eq. 5.7) plus Γ_nd = Nᵀ Γ0 with Γ0 the mid-range
/// attraction of the mini joints (eq. 7.19–7.21), optional joint-limit avoidance, the joint
/// dissipation −k_vq A q̇ (§5.1.3) and the gravity of the internal motions (module docs).
///
/// The split between the two arms is the index of the first mini joint: joints `0..split`
/// are the macro, `split..n` the mini (1 ≤ split < n). The reference is a [`PoseReference`] (a
/// step is a reference with zero velocity and acceleration); the task (frame, position or pose)
/// and the μ̂/p̂ switches are those of the [`DynamicDecoupling`] given to [`Self::new`], which
/// must use the model passed to each call as its estimate (no estimate model) and have no
/// posture of its own. With k_d = 0, no limit potential and k_vq = 0 the torque is that of the
/// plain whole-system controller plus Nᵀ ĝ. No allocation per torque.
#[derive(Debug, Clone)]
pub struct DextrousCoordination {
    decoupling: DynamicDecoupling,
    translation: ServoGains,
    rotation: ServoGains,
    orientation_error: OrientationErrorKind,
    split: usize,
    k_d: f64,
    lower: Vec<f64>,
    upper: Vec<f64>,
    mid_range: PosturePotential,
    limits: Option<JointLimitPotential>,
    k_vq: f64,
    gradient: NullSpaceGradient,
    last: TrackingCommand,
    errors: [f64; 6],
    gamma0: Vec<f64>,
    scratch: Vec<f64>,
    null_space: Vec<f64>,
}

/// The potential of Γ0 for [`null_space_torque`]: the mid-range attraction and, if any, the
/// joint-limit avoidance (borrowed, no allocation).
struct Potentials<'a> {
    mid_range: &'a PosturePotential,
    limits: Option<&'a JointLimitPotential>,
}

impl NullSpacePotential for Potentials<'_> {
    fn value(&self, q: &[f64]) -> f64 {
        self.mid_range.value(q) + self.limits.map_or(0.0, |l| l.value(q))
    }

    fn add_gradient(&self, q: &[f64], out: &mut [f64]) {
        self.mid_range.add_gradient(q, out);
        if let Some(l) = self.limits {
            l.add_gradient(q, out);
        }
    }

    fn dof(&self) -> Option<usize> {
        self.mid_range.dof()
    }
}

/// V = 0: with [`null_space_torque`] it gives the dissipation −k_vq A q̇ alone.
struct NoPotential;

impl NullSpacePotential for NoPotential {
    fn value(&self, _: &[f64]) -> f64 {
        0.0
    }

    fn add_gradient(&self, _: &[f64], _: &mut [f64]) {}
}

impl DextrousCoordination {
    /// Coordination of `model` split at `split` (index of the first mini joint), with the task,
    /// switches and inversion policy of `decoupling` and the tracking gains (k_p, k_v) of the
    /// translation and of the rotation. The mid-range bounds are the model's position limits of
    /// the mini joints; k_d = 0 and k_vq = 0 until set, no limit avoidance, Γ0 unweighted (eq. 7.20).
    ///
    /// Errors: [`OscError::InvalidArgument`] for a split outside 1 ≤ split < n, a mini joint
    /// without finite position limits (its mid-range is undefined), a decoupling with an
    /// estimate model or a posture;
    /// [`OscError::WorkspaceMismatch`] for a decoupling of another number of joints.
    pub fn new(
        model: &Model,
        decoupling: DynamicDecoupling,
        split: usize,
        translation: ServoGains,
        rotation: ServoGains,
    ) -> Result<Self> {
        let n = model.dof();
        check_split(n, split)?;
        if decoupling.dof() != n {
            return Err(OscError::WorkspaceMismatch {
                model_dof: n,
                data_dof: decoupling.dof(),
            });
        }
        if decoupling.estimate_model().is_some() {
            return Err(OscError::InvalidArgument {
                argument: "decoupling",
                reason: "the coordination takes A, g and Λ from the model of each call; a \
                         decoupling with an estimate model is not supported"
                    .into(),
            });
        }
        if decoupling.posture().is_some() {
            return Err(OscError::InvalidArgument {
                argument: "decoupling",
                reason: "the coordination sets the null-space torque itself; remove the \
                         decoupling's posture"
                    .into(),
            });
        }
        let (mut lower, mut upper) = (Vec::with_capacity(n - split), Vec::with_capacity(n - split));
        for (i, joint) in model.joints().iter().enumerate().skip(split) {
            let (lo, hi) = (joint.limits.lower, joint.limits.upper);
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(OscError::InvalidArgument {
                    argument: "model",
                    reason: format!(
                        "mini joint {i} has no finite position limits [{lo}, {hi}], so its \
                         mid-range (eq. 7.19) is undefined"
                    ),
                });
            }
            lower.push(lo);
            upper.push(hi);
        }
        let mut decoupling = decoupling;
        decoupling.clear_null_space();
        let mut s = Self {
            decoupling,
            translation,
            rotation,
            orientation_error: OrientationErrorKind::default(),
            split,
            k_d: 0.0,
            lower,
            upper,
            mid_range: PosturePotential::uniform(&vec![0.0; n], 0.0)?,
            limits: None,
            k_vq: 0.0,
            gradient: NullSpaceGradient::default(),
            last: TrackingCommand::default(),
            errors: [0.0; 6],
            gamma0: vec![0.0; n],
            scratch: vec![0.0; n],
            null_space: vec![0.0; n],
        };
        s.rebuild_potential()?;
        Ok(s)
    }

    /// The gain k_d of eq. 7.19 (≥ 0; N·m/rad² or s⁻² by the [`NullSpaceGradient`] form).
    ///
    /// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] for k_d < 0.
    pub fn with_mid_range_gain(mut self, k_d: f64) -> Result<Self> {
        check_gain("k_d", k_d)?;
        self.k_d = k_d;
        self.rebuild_potential()?;
        Ok(self)
    }

    /// The bounds (q_i, q̄_i) of eq. 7.19 for the mini joints (n − split entries each): a
    /// working range inside the joint limits, e.g. centred on a dexterous posture when the
    /// mid-range of the limits is a singular one.
    ///
    /// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`],
    /// [`OscError::InvalidArgument`] unless lower < upper.
    pub fn with_working_range(mut self, lower: &[f64], upper: &[f64]) -> Result<Self> {
        let nm = self.lower.len();
        check_vector("lower", lower, nm)?;
        check_vector("upper", upper, nm)?;
        if let Some(i) = (0..nm).find(|&i| lower[i] >= upper[i]) {
            return Err(OscError::InvalidArgument {
                argument: "upper",
                reason: format!(
                    "mini joint {}: the range needs lower < upper, got [{}, {}]",
                    self.split + i,
                    lower[i],
                    upper[i]
                ),
            });
        }
        self.lower.copy_from_slice(lower);
        self.upper.copy_from_slice(upper);
        self.rebuild_potential()?;
        Ok(self)
    }

    /// Joint-limit avoidance (the "artificial potential field" of §7.3), added to V.
    ///
    /// Errors: [`OscError::DimensionMismatch`] for a potential of another number of joints.
    pub fn with_joint_limit_avoidance(mut self, limits: JointLimitPotential) -> Result<Self> {
        let n = self.gamma0.len();
        if let Some(d) = limits.dof()
            && d != n
        {
            return Err(OscError::DimensionMismatch {
                argument: "limits (joints)",
                expected: n,
                actual: d,
            });
        }
        self.limits = Some(limits);
        Ok(self)
    }

    /// The joint dissipation gain k_vq of −k_vq A q̇ (§5.1.3; s⁻¹, ≥ 0).
    ///
    /// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] for k_vq < 0.
    pub fn with_dissipation(mut self, k_vq: f64) -> Result<Self> {
        check_gain("k_vq", k_vq)?;
        self.k_vq = k_vq;
        Ok(self)
    }

    /// The form of Γ0 (eq. 7.20 or eq. 5.18).
    pub fn with_gradient(mut self, gradient: NullSpaceGradient) -> Self {
        self.gradient = gradient;
        self
    }

    /// The formula for δΦ of a pose task (Euler parameters, eq. 4.61, by default).
    pub fn with_orientation_error(mut self, kind: OrientationErrorKind) -> Self {
        self.orientation_error = kind;
        self
    }

    /// Index of the first mini joint.
    pub fn split(&self) -> usize {
        self.split
    }

    /// k_d.
    pub fn mid_range_gain(&self) -> f64 {
        self.k_d
    }

    /// k_vq.
    pub fn dissipation(&self) -> f64 {
        self.k_vq
    }

    /// The form of Γ0.
    pub fn gradient(&self) -> NullSpaceGradient {
        self.gradient
    }

    /// The mid-range posture (n entries; the macro entries are 0 and carry no stiffness).
    pub fn mid_range(&self) -> &[f64] {
        self.mid_range.posture()
    }

    /// The bounds (lower, upper) of eq. 7.19 for the mini joints.
    pub fn working_range(&self) -> (&[f64], &[f64]) {
        (&self.lower, &self.upper)
    }

    /// V_Dextrous(q) of eq. 7.19.
    pub fn mid_range_potential(&self, q: &[f64]) -> f64 {
        self.mid_range.value(q)
    }

    /// The decoupling layer.
    pub fn decoupling(&self) -> &DynamicDecoupling {
        &self.decoupling
    }

    /// Γ0 of the last torque, before the projection (n).
    pub fn unprojected_null_space_torque(&self) -> &[f64] {
        &self.gamma0
    }

    /// Nᵀ Γ0 of the last torque (n): Γ_nd of eq. 7.21 with the limit avoidance, the
    /// dissipation and the gravity of the internal motions.
    pub fn null_space_torque(&self) -> &[f64] {
        &self.null_space
    }

    /// F*₆ and the errors of the last torque.
    pub fn last_command(&self) -> &TrackingCommand {
        &self.last
    }

    /// The posture potential with target (q̄ + q)/2 and stiffness 2 k_d on the mini joints.
    fn rebuild_potential(&mut self) -> Result<()> {
        let n = self.gamma0.len();
        let mut target = vec![0.0; n];
        let mut stiffness = vec![0.0; n];
        for (k, (lo, hi)) in self.lower.iter().zip(&self.upper).enumerate() {
            target[self.split + k] = 0.5 * (lo + hi);
            stiffness[self.split + k] = 2.0 * self.k_d;
        }
        self.mid_range = PosturePotential::new(&target, &stiffness)?;
        Ok(())
    }

    /// Γ0 at (q, q̇) into `self.gamma0`; `data` holds the joint-space model at (q, q̇).
    fn compute_gamma0(&mut self, model: &Model, data: &Data, q: &[f64], qd: &[f64]) -> Result<()> {
        let potentials = Potentials {
            mid_range: &self.mid_range,
            limits: self.limits.as_ref(),
        };
        match self.gradient {
            NullSpaceGradient::MassWeighted => {
                null_space_torque(model, data, &potentials, self.k_vq, q, qd, &mut self.gamma0)?;
            }
            NullSpaceGradient::Unweighted => {
                null_space_torque(
                    model,
                    data,
                    &NoPotential,
                    self.k_vq,
                    q,
                    qd,
                    &mut self.gamma0,
                )?;
                potentials.gradient(q, &mut self.scratch);
                for (g, d) in self.gamma0.iter_mut().zip(&self.scratch) {
                    *g -= d;
                }
            }
        }
        if self.decoupling.gravity_compensation() {
            for (g, gq) in self
                .gamma0
                .iter_mut()
                .zip(data.joint_space.gravity_torque.iter())
            {
                *g += gq;
            }
        }
        Ok(())
    }
}

impl Controller for DextrousCoordination {
    type System = Model;
    type Reference = PoseReference;

    /// Γ = Jᵀ(Λ F* + μ + p) + Nᵀ Γ0 for the state of `input` and the reference sample, written to
    /// `out` (n).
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
        model.check_data(data)?;
        let n = self.gamma0.len();
        if model.dof() != n {
            return Err(OscError::WorkspaceMismatch {
                model_dof: model.dof(),
                data_dof: n,
            });
        }
        input.check(n)?;
        check_len("out", out, n)?;
        self.decoupling.update(model, data, input.q, input.qd)?;
        self.compute_gamma0(model, data, input.q, input.qd)?;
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
        self.decoupling.decoupled_torque(&f_star[..m], None, out)?;
        self.null_space.fill(0.0);
        self.decoupling
            .task_dynamics()
            .add_null_space_torque(&self.gamma0, &mut self.null_space)?;
        for (o, t) in out.iter_mut().zip(&self.null_space) {
            *o += t;
        }
        Ok(())
    }

    /// (x_p − x_pd; δΦ) of the last torque.
    fn task_error(&self) -> &[f64] {
        &self.errors
    }
}

/// 1 ≤ split < n.
fn check_split(n: usize, split: usize) -> Result<()> {
    if split == 0 || split >= n {
        return Err(OscError::InvalidArgument {
            argument: "split",
            reason: format!(
                "the index of the first mini joint must satisfy 1 ≤ split < n = {n} (a macro and \
                 a mini of at least one joint each), got {split}"
            ),
        });
    }
    Ok(())
}

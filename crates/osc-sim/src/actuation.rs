//! Actuation and joint effects: torque saturation, viscous and Coulomb friction, joint-limit
//! stops.
//!
//! The torque that reaches joint i of the simulated arm is
//!
//! Γ_i = sat_i(Γ_cmd,i) + Γ_friction,i(q̇_i) + Γ_stop,i(q_i, q̇_i) (+ the contact torques),
//!
//! where only the motor command is saturated (friction, stops and contact are physical forces,
//! not motor torques). Rotor inertia is not handled here: it is part of the model's A (the
//! link-side G²J_m of `Joint::armature`, added to A_ii by osc-core's ABA).
//!
//! Every effect can be switched off on its own; [`Actuation::from_model`] switches all of them on
//! with the model's parameters and [`Actuation::ideal`] switches all of them off.

use crate::error::{Result, SimError, check_non_negative, check_positive};
use osc_core::Model;
use osc_core::dynamics::mass_matrix;

/// Torque (force) saturation of the motor command at ±`limits[i]` (∞: no limit).
#[derive(Debug, Clone, PartialEq)]
pub struct TorqueSaturation {
    /// Whether the command is clamped.
    pub enabled: bool,
    /// |Γ_i| ≤ `limits[i]` (N·m or N); `f64::INFINITY` means unbounded.
    pub limits: Vec<f64>,
}

/// Link-side joint friction Γ_friction,i = −B_i q̇_i − F_c,i tanh(q̇_i / v_s).
///
/// **Coulomb model.** The discontinuous −F_c sign(q̇) is regularised by a hyperbolic tangent
/// with velocity scale v_s = `velocity_scale`: the friction torque reaches 76 % of F_c at
/// |q̇| = v_s and 99.9 % at 4 v_s, and is smooth, so the fixed-step integrators see a
/// Lipschitz right-hand side. The price is creep: a joint loaded by a torque τ < F_c does not
/// stick but slides at v_s · atanh(τ/F_c). Near q̇ = 0 the regularised friction acts as a
/// viscous damper of coefficient F_c/v_s; an explicit step stays stable only while
/// h (B_i + F_c,i/v_s) (A⁻¹)_ii ≲ 2 (RK4: ≲ 2.8), which is why v_s cannot be made arbitrarily
/// small at a given step h. The default v_s = 0.05 rad/s (m/s) keeps Corke's PUMA friction
/// (link-side F_c up to 26 N·m) stable at h = 1 ms.
#[derive(Debug, Clone, PartialEq)]
pub struct JointFriction {
    /// Whether the viscous term −B q̇ is applied.
    pub viscous_enabled: bool,
    /// Whether the Coulomb term −F_c tanh(q̇/v_s) is applied.
    pub coulomb_enabled: bool,
    /// Viscous coefficients B_i (N·m·s/rad or N·s/m), link side.
    pub viscous: Vec<f64>,
    /// Coulomb levels F_c,i (N·m or N), link side.
    pub coulomb: Vec<f64>,
    /// The velocity scale v_s of the tanh regularisation (rad/s or m/s), > 0.
    pub velocity_scale: f64,
}

/// Default tanh velocity scale of the Coulomb friction (rad/s or m/s).
pub const DEFAULT_COULOMB_VELOCITY_SCALE: f64 = 0.05;

/// Joint-limit stops: a stiff unilateral spring–damper beyond `lower` / `upper`,
///
/// Γ_stop,i = min(0, −k_i (q_i − upper_i) − d_i q̇_i) for q_i > upper_i,
/// Γ_stop,i = max(0, −k_i (q_i − lower_i) − d_i q̇_i) for q_i < lower_i, 0 inside the range.
///
/// The clamp makes the stop push only (the damper never pulls a joint that is leaving the stop
/// back into it). The gains are per joint. An explicit step is stable while
/// h √(k_i (A⁻¹)_ii) ≲ 2 and h d_i (A⁻¹)_ii ≲ 2, so one pair of gains cannot suit a PUMA
/// shoulder (A_ii ≈ 10 kg·m²) and a Panda wrist (≈ 0.01 kg·m²) at once: the defaults
/// ([`LimitStops::from_frequency`] with [`DEFAULT_STOP_FREQUENCY`] and
/// [`DEFAULT_STOP_DAMPING_RATIO`]) scale them with the diagonal A_ii(0) of the mass matrix at
/// q = 0, k_i = A_ii ω², d_i = 2 ζ A_ii ω: a stop of natural frequency about ω whatever the
/// joint, stable for h ≤ 2 ms.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitStops {
    /// Whether the stops act.
    pub enabled: bool,
    /// Lower limits (−∞: none).
    pub lower: Vec<f64>,
    /// Upper limits (+∞: none).
    pub upper: Vec<f64>,
    /// Spring stiffness k_i (N·m/rad or N/m), ≥ 0.
    pub stiffness: Vec<f64>,
    /// Damping d_i (N·m·s/rad or N·s/m), ≥ 0.
    pub damping: Vec<f64>,
}

/// Default natural frequency ω of the joint stops (rad/s): 150 rad/s ≈ 24 Hz, h ω = 0.15 at 1 ms.
pub const DEFAULT_STOP_FREQUENCY: f64 = 150.0;
/// Default damping ratio ζ of the joint stops.
pub const DEFAULT_STOP_DAMPING_RATIO: f64 = 0.7;

impl LimitStops {
    /// Stops at the model's position limits with k_i = A_ii ω², d_i = 2 ζ A_ii ω, A_ii the
    /// diagonal of the mass matrix at q = 0 (rotor inertia included; floored at 10⁻⁶), enabled.
    pub fn from_frequency(model: &Model, frequency: f64, damping_ratio: f64) -> Result<Self> {
        check_positive("frequency", frequency)?;
        check_non_negative("damping_ratio", damping_ratio)?;
        let n = model.dof();
        let mut data = model.create_data();
        let a = mass_matrix(model, &mut data, &vec![0.0; n])?;
        let diag: Vec<f64> = (0..n).map(|i| a[(i, i)].max(1e-6)).collect();
        let joints = model.joints();
        Ok(Self {
            enabled: true,
            lower: joints.iter().map(|j| j.limits.lower).collect(),
            upper: joints.iter().map(|j| j.limits.upper).collect(),
            stiffness: diag.iter().map(|m| m * frequency * frequency).collect(),
            damping: diag
                .iter()
                .map(|m| 2.0 * damping_ratio * m * frequency)
                .collect(),
        })
    }

    /// The same stiffness and damping on every joint.
    pub fn set_uniform_gains(&mut self, stiffness: f64, damping: f64) {
        self.stiffness.fill(stiffness);
        self.damping.fill(damping);
    }
}

/// All joint-level effects of the simulated arm.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuation {
    /// Saturation of the motor command.
    pub saturation: TorqueSaturation,
    /// Joint friction.
    pub friction: JointFriction,
    /// Joint-limit stops.
    pub stops: LimitStops,
}

impl Actuation {
    /// Every effect on, with the parameters of `model`: effort limits `Joint::limits.effort`,
    /// viscous `Joint::damping`, Coulomb `Joint::friction` (v_s =
    /// [`DEFAULT_COULOMB_VELOCITY_SCALE`]), stops at `Joint::limits.lower/upper` with the default
    /// gains of [`LimitStops::from_frequency`].
    pub fn from_model(model: &Model) -> Self {
        let joints = model.joints();
        let stops =
            LimitStops::from_frequency(model, DEFAULT_STOP_FREQUENCY, DEFAULT_STOP_DAMPING_RATIO)
                .unwrap_or_else(|_| LimitStops {
                    // Unreachable for a built model (CRBA at q = 0 cannot fail); unit-inertia gains.
                    enabled: true,
                    lower: joints.iter().map(|j| j.limits.lower).collect(),
                    upper: joints.iter().map(|j| j.limits.upper).collect(),
                    stiffness: vec![DEFAULT_STOP_FREQUENCY.powi(2); joints.len()],
                    damping: vec![
                        2.0 * DEFAULT_STOP_DAMPING_RATIO * DEFAULT_STOP_FREQUENCY;
                        joints.len()
                    ],
                });
        Self {
            saturation: TorqueSaturation {
                enabled: true,
                limits: joints.iter().map(|j| j.limits.effort).collect(),
            },
            friction: JointFriction {
                viscous_enabled: true,
                coulomb_enabled: true,
                viscous: joints.iter().map(|j| j.damping).collect(),
                coulomb: joints.iter().map(|j| j.friction).collect(),
                velocity_scale: DEFAULT_COULOMB_VELOCITY_SCALE,
            },
            stops,
        }
    }

    /// The model's parameters with every effect switched off: the plant is exactly
    /// A q̈ + b + g = Γ_cmd.
    pub fn ideal(model: &Model) -> Self {
        let mut a = Self::from_model(model);
        a.saturation.enabled = false;
        a.friction.viscous_enabled = false;
        a.friction.coulomb_enabled = false;
        a.stops.enabled = false;
        a
    }

    /// The same with friction (viscous and Coulomb) switched off; the other effects unchanged.
    pub fn without_friction(mut self) -> Self {
        self.friction.viscous_enabled = false;
        self.friction.coulomb_enabled = false;
        self
    }

    /// Checks the lengths (`dof` joints) and ranges of every parameter.
    pub fn validate(&self, dof: usize) -> Result<()> {
        let lens = [
            ("saturation.limits", self.saturation.limits.len()),
            ("friction.viscous", self.friction.viscous.len()),
            ("friction.coulomb", self.friction.coulomb.len()),
            ("stops.lower", self.stops.lower.len()),
            ("stops.upper", self.stops.upper.len()),
            ("stops.stiffness", self.stops.stiffness.len()),
            ("stops.damping", self.stops.damping.len()),
        ];
        for (name, len) in lens {
            crate::error::check_length(name, len, dof)?;
        }
        for &l in &self.saturation.limits {
            if !(l >= 0.0) {
                return Err(invalid(
                    "saturation.limits",
                    format!("must be ≥ 0, got {l}"),
                ));
            }
        }
        for &b in &self.friction.viscous {
            check_non_negative("friction.viscous", b)?;
        }
        for &c in &self.friction.coulomb {
            check_non_negative("friction.coulomb", c)?;
        }
        check_positive("friction.velocity_scale", self.friction.velocity_scale)?;
        for (&lo, &up) in self.stops.lower.iter().zip(&self.stops.upper) {
            if lo.is_nan()
                || up.is_nan()
                || lo > up
                || lo == f64::INFINITY
                || up == f64::NEG_INFINITY
            {
                return Err(invalid(
                    "stops.lower/upper",
                    format!("need lower ≤ upper, got [{lo}, {up}]"),
                ));
            }
        }
        for (&k, &d) in self.stops.stiffness.iter().zip(&self.stops.damping) {
            check_non_negative("stops.stiffness", k)?;
            check_non_negative("stops.damping", d)?;
        }
        Ok(())
    }

    /// The motor command after saturation: out_i = clamp(command_i, −limit_i, limit_i).
    /// Lengths must match (checked by the caller).
    #[inline]
    pub fn saturate(&self, command: &[f64], out: &mut [f64]) {
        if self.saturation.enabled {
            for ((o, &c), &l) in out.iter_mut().zip(command).zip(&self.saturation.limits) {
                *o = c.clamp(-l, l);
            }
        } else {
            out.copy_from_slice(command);
        }
    }

    /// The friction torque of joint i at velocity `qd`: −B q̇ − F_c tanh(q̇/v_s) (the switched-on
    /// terms only).
    #[inline]
    pub fn friction_torque(&self, joint: usize, qd: f64) -> f64 {
        let f = &self.friction;
        let mut tau = 0.0;
        if f.viscous_enabled {
            tau -= f.viscous[joint] * qd;
        }
        if f.coulomb_enabled && f.coulomb[joint] > 0.0 {
            tau -= f.coulomb[joint] * (qd / f.velocity_scale).tanh();
        }
        tau
    }

    /// The stop torque of joint i at (q, q̇) (0 inside the range or when the stops are off).
    #[inline]
    pub fn stop_torque(&self, joint: usize, q: f64, qd: f64) -> f64 {
        let s = &self.stops;
        if !s.enabled {
            return 0.0;
        }
        let (lo, up) = (s.lower[joint], s.upper[joint]);
        let (k, d) = (s.stiffness[joint], s.damping[joint]);
        if q > up {
            (-k * (q - up) - d * qd).min(0.0)
        } else if q < lo {
            (-k * (q - lo) - d * qd).max(0.0)
        } else {
            0.0
        }
    }

    /// Adds the friction and stop torques at (q, q̇) to `tau` (lengths checked by the caller).
    #[inline]
    pub fn add_passive_torques(&self, q: &[f64], qd: &[f64], tau: &mut [f64]) {
        let friction_on = self.friction.viscous_enabled || self.friction.coulomb_enabled;
        if !friction_on && !self.stops.enabled {
            return;
        }
        for i in 0..tau.len() {
            tau[i] += self.friction_torque(i, qd[i]) + self.stop_torque(i, q[i], qd[i]);
        }
    }
}

fn invalid(name: &'static str, reason: String) -> SimError {
    SimError::InvalidParameter { name, reason }
}

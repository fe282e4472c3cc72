//! A joint posture task for the null space of a redundant arm (§5.1.3–5.1.4): the joint
//! acceleration q̈0 = −(∇V0(q) + k_vq q̇) of the potential V0 = ½ Σ k_i (q_i − q_i,0)² (plus an
//! optional joint-limit potential) with the joint dissipation of §5.1.3.
//!
//! A controller turns it into a null-space torque: Γ0 = Â q̈0 = −Â(∇V0 + k_vq q̇) projected by
//! Nᵀ (the dynamic-decoupling controllers, eq. 5.11), or, as the lowest level of a
//! [`super::TaskHierarchy`], Γ0 = A q̈0 + b + g projected by P_Lᵀ ([`super::posture_torque`]).

use super::null_space_potential::{JointLimitPotential, NullSpacePotential, PosturePotential};
use crate::error::check_vector;
use crate::{OscError, Result};

/// A posture (and optional joint-limit avoidance) for the null space: q̈0 = −(∇V0 + k_vq q̇).
#[derive(Debug, Clone, PartialEq)]
pub struct PostureTask {
    posture: PosturePotential,
    limits: Option<JointLimitPotential>,
    damping: f64,
    acceleration: Vec<f64>,
}

impl PostureTask {
    /// The posture potential `posture` (target and stiffnesses k_i, s⁻²) with the joint
    /// damping k_vq = `damping` (s⁻¹, ≥ 0).
    ///
    /// Errors: [`OscError::InvalidArgument`] for a negative or non-finite damping.
    pub fn new(posture: PosturePotential, damping: f64) -> Result<Self> {
        if !(damping >= 0.0 && damping.is_finite()) {
            return Err(OscError::InvalidArgument {
                argument: "damping",
                reason: format!("must be non-negative and finite, got {damping}"),
            });
        }
        let n = posture.posture().len();
        Ok(Self {
            posture,
            limits: None,
            damping,
            acceleration: vec![0.0; n],
        })
    }

    /// Gains (k_p, k_v) = (`stiffness`, `damping`) on every joint towards `target`.
    ///
    /// Errors: as [`PosturePotential::uniform`] and [`Self::new`].
    pub fn uniform(target: &[f64], stiffness: f64, damping: f64) -> Result<Self> {
        Self::new(PosturePotential::uniform(target, stiffness)?, damping)
    }

    /// The same, also pushed away from the joint limits by `limits` (added to V0).
    ///
    /// Errors: [`OscError::DimensionMismatch`] if `limits` is for another number of joints.
    pub fn with_joint_limits(mut self, limits: JointLimitPotential) -> Result<Self> {
        if let Some(n) = limits.dof()
            && n != self.dof()
        {
            return Err(OscError::DimensionMismatch {
                argument: "limits (joints)",
                expected: self.dof(),
                actual: n,
            });
        }
        self.limits = Some(limits);
        Ok(self)
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.acceleration.len()
    }

    /// Checks that the posture is for an arm of `n` joints.
    ///
    /// Errors: [`OscError::DimensionMismatch`] otherwise.
    pub fn check_dof(&self, n: usize) -> Result<()> {
        if self.dof() != n {
            return Err(OscError::DimensionMismatch {
                argument: "posture (joints)",
                expected: n,
                actual: self.dof(),
            });
        }
        Ok(())
    }

    /// The posture potential.
    pub fn posture(&self) -> &PosturePotential {
        &self.posture
    }

    /// The joint-limit potential, if any.
    pub fn joint_limits(&self) -> Option<&JointLimitPotential> {
        self.limits.as_ref()
    }

    /// k_vq.
    pub fn damping(&self) -> f64 {
        self.damping
    }

    /// V0(q) (posture and joint limits).
    pub fn potential(&self, q: &[f64]) -> f64 {
        self.posture.value(q) + self.limits.as_ref().map_or(0.0, |l| l.value(q))
    }

    /// q̈0 of the last [`Self::acceleration`] (zeros before the first).
    pub fn last_acceleration(&self) -> &[f64] {
        &self.acceleration
    }

    /// q̈0 = −(∇V0(q) + k_vq q̇) at (q, q̇) (n each). No allocation.
    ///
    /// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`].
    pub fn acceleration(&mut self, q: &[f64], qd: &[f64]) -> Result<&[f64]> {
        let n = self.dof();
        check_vector("q", q, n)?;
        check_vector("qd", qd, n)?;
        let a = &mut self.acceleration;
        self.posture.gradient(q, a);
        for (a, v) in a.iter_mut().zip(qd) {
            *a += self.damping * v;
        }
        if let Some(l) = &self.limits {
            l.add_gradient(q, a);
        }
        for a in a.iter_mut() {
            *a = -*a;
        }
        Ok(&self.acceleration)
    }
}

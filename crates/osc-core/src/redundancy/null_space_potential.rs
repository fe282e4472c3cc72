//! Null-space potentials and the null-space torque Γ0 = −A(q)(∇V0 + k_vq q̇) (§5.1.3, §5.1.4).
//!
//! §5.1.4 of the notes drives internal motions of a redundant arm with the gradient of an
//! attractive potential V0(q), weighted by the kinetic energy matrix, Γ0 = −A(q)∇V0, and §5.1.3
//! adds the joint dissipation −k_vq A(q) q̇ that asymptotically stabilises those motions. The
//! torque is meant to be projected with the dynamically consistent Nᵀ = I − Jᵀ J̄ᵀ (eq. 5.11):
//! weighting by A makes the null-space part of q̈ the projected joint-space command,
//! N q̈ = N A⁻¹ Nᵀ Γ0 + … = −N(∇V0 + k_vq q̇) + …, because N A⁻¹ Nᵀ = N A⁻¹.

use crate::error::{check_len, check_vector};
use crate::{Data, Model, OscError, Result};

/// A potential V0(q) on joint space whose negative gradient drives null-space motion.
///
/// Implementations must make [`NullSpacePotential::add_gradient`] the exact gradient of
/// [`NullSpacePotential::value`] (the tests compare them by finite differences). Inputs are
/// checked by the callers ([`null_space_torque`]); `q` has the model's dof.
pub trait NullSpacePotential {
    /// V0(q).
    fn value(&self, q: &[f64]) -> f64;

    /// Adds ∇V0(q) to `out` (same length as `q`).
    fn add_gradient(&self, q: &[f64], out: &mut [f64]);

    /// Writes ∇V0(q) to `out` (same length as `q`).
    fn gradient(&self, q: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        self.add_gradient(q, out);
    }

    /// The number of joints the potential is defined for (`None`: any), checked by
    /// [`null_space_torque`] against the model.
    fn dof(&self) -> Option<usize> {
        None
    }
}

/// The posture potential V0 = ½ Σ k_i (q_i − q_i,posture)².
#[derive(Debug, Clone, PartialEq)]
pub struct PosturePotential {
    posture: Vec<f64>,
    stiffness: Vec<f64>,
}

impl PosturePotential {
    /// A posture potential with one stiffness k_i ≥ 0 per joint.
    pub fn new(posture: &[f64], stiffness: &[f64]) -> Result<Self> {
        check_vector("posture", posture, posture.len())?;
        check_vector("stiffness", stiffness, posture.len())?;
        if let Some(k) = stiffness.iter().find(|k| **k < 0.0) {
            return Err(OscError::InvalidArgument {
                argument: "stiffness",
                reason: format!(
                    "stiffnesses must be non-negative, got {}",
                    crate::error::number(*k)
                ),
            });
        }
        Ok(Self {
            posture: posture.to_vec(),
            stiffness: stiffness.to_vec(),
        })
    }

    /// A posture potential with the same stiffness k ≥ 0 on every joint.
    pub fn uniform(posture: &[f64], stiffness: f64) -> Result<Self> {
        Self::new(posture, &vec![stiffness; posture.len()])
    }

    /// The posture q_posture.
    pub fn posture(&self) -> &[f64] {
        &self.posture
    }

    /// The stiffnesses k_i.
    pub fn stiffness(&self) -> &[f64] {
        &self.stiffness
    }
}

impl NullSpacePotential for PosturePotential {
    fn value(&self, q: &[f64]) -> f64 {
        q.iter()
            .zip(&self.posture)
            .zip(&self.stiffness)
            .map(|((q, p), k)| 0.5 * k * (q - p) * (q - p))
            .sum()
    }

    fn add_gradient(&self, q: &[f64], out: &mut [f64]) {
        for (((o, q), p), k) in out
            .iter_mut()
            .zip(q)
            .zip(&self.posture)
            .zip(&self.stiffness)
        {
            *o += k * (q - p);
        }
    }

    fn dof(&self) -> Option<usize> {
        Some(self.posture.len())
    }
}

/// Joint-limit avoidance: V0 = ½ k Σ_i d_i², with d_i the depth of q_i into the margin band
/// next to each limit,
///
/// d_i = max(0, (q_lo,i + margin) − q_i) + max(0, q_i − (q_hi,i − margin)).
///
/// V0 is zero inside [q_lo + margin, q_hi − margin] and grows quadratically in the bands and
/// beyond the limits: a C¹ penalty, not a barrier, so it stays finite (and its gradient
/// bounded by k · (margin + overshoot)) when a joint reaches or passes a limit, which a
/// simulation or a disturbed robot can do. Sides whose limit is infinite (unbounded joints, or
/// a missing URDF limit) are ignored. When the range is narrower than two margins, the margin
/// of that joint is reduced to half the range (the free zone shrinks to the midpoint).
#[derive(Debug, Clone, PartialEq)]
pub struct JointLimitPotential {
    /// Activation thresholds q_lo + margin (−∞ when unbounded below).
    lower: Vec<f64>,
    /// Activation thresholds q_hi − margin (+∞ when unbounded above).
    upper: Vec<f64>,
    stiffness: f64,
}

impl JointLimitPotential {
    /// From the position limits of `model`, with a margin (rad or m, > 0) and a stiffness
    /// k ≥ 0. Prismatic and revolute joints are treated alike.
    pub fn new(model: &Model, margin: f64, stiffness: f64) -> Result<Self> {
        if !(margin > 0.0 && margin.is_finite()) {
            return Err(OscError::InvalidArgument {
                argument: "margin",
                reason: format!("must be positive and finite, got {margin}"),
            });
        }
        if !(stiffness >= 0.0 && stiffness.is_finite()) {
            return Err(OscError::InvalidArgument {
                argument: "stiffness",
                reason: format!("must be non-negative and finite, got {stiffness}"),
            });
        }
        let n = model.dof();
        let (mut lower, mut upper) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for joint in model.joints() {
            let (lo, hi) = (joint.limits.lower, joint.limits.upper);
            let m = if lo.is_finite() && hi.is_finite() {
                margin.min(0.5 * (hi - lo).max(0.0))
            } else {
                margin
            };
            lower.push(if lo.is_finite() {
                lo + m
            } else {
                f64::NEG_INFINITY
            });
            upper.push(if hi.is_finite() {
                hi - m
            } else {
                f64::INFINITY
            });
        }
        Ok(Self {
            lower,
            upper,
            stiffness,
        })
    }

    /// Signed depth into the margin bands: d_i < 0 below, > 0 above, 0 in the free zone.
    #[inline]
    fn depth(&self, i: usize, q: f64) -> f64 {
        if q < self.lower[i] {
            q - self.lower[i]
        } else if q > self.upper[i] {
            q - self.upper[i]
        } else {
            0.0
        }
    }

    /// The free zone [q_lo + margin, q_hi − margin] of joint i (infinite ends when unbounded).
    pub fn free_zone(&self, i: usize) -> Option<(f64, f64)> {
        Some((*self.lower.get(i)?, *self.upper.get(i)?))
    }

    /// The stiffness k.
    pub fn stiffness(&self) -> f64 {
        self.stiffness
    }
}

impl NullSpacePotential for JointLimitPotential {
    fn value(&self, q: &[f64]) -> f64 {
        (0..q.len().min(self.lower.len()))
            .map(|i| {
                let d = self.depth(i, q[i]);
                0.5 * self.stiffness * d * d
            })
            .sum()
    }

    fn add_gradient(&self, q: &[f64], out: &mut [f64]) {
        for i in 0..q.len().min(self.lower.len()) {
            out[i] += self.stiffness * self.depth(i, q[i]);
        }
    }

    fn dof(&self) -> Option<usize> {
        Some(self.lower.len())
    }
}

/// The sum of potentials, V0 = Σ_j V_j (e.g. a posture and joint-limit avoidance).
#[derive(Default)]
pub struct PotentialSum {
    terms: Vec<Box<dyn NullSpacePotential + Send + Sync>>,
}

impl PotentialSum {
    /// The empty sum (V0 = 0).
    pub fn new() -> Self {
        Self::default()
    }

    /// The sum with one more term; fails when the term is defined for another number of
    /// joints than the terms already in the sum.
    pub fn with(mut self, term: impl NullSpacePotential + Send + Sync + 'static) -> Result<Self> {
        if let (Some(have), Some(new)) = (self.dof(), term.dof())
            && have != new
        {
            return Err(OscError::DimensionMismatch {
                argument: "potential term (joints)",
                expected: have,
                actual: new,
            });
        }
        self.terms.push(Box::new(term));
        Ok(self)
    }

    /// Number of terms.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// True when the sum has no term.
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }
}

impl std::fmt::Debug for PotentialSum {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PotentialSum")
            .field("terms", &self.terms.len())
            .finish()
    }
}

impl NullSpacePotential for PotentialSum {
    fn value(&self, q: &[f64]) -> f64 {
        self.terms.iter().map(|t| t.value(q)).sum()
    }

    fn add_gradient(&self, q: &[f64], out: &mut [f64]) {
        for t in &self.terms {
            t.add_gradient(q, out);
        }
    }

    fn dof(&self) -> Option<usize> {
        self.terms.iter().find_map(|t| t.dof())
    }
}

/// The null-space torque Γ0 = −A(q)(∇V0(q) + k_vq q̇), written to `out` (n): the A-weighted
/// gradient of §5.1.4 (Γ0 = −A∇V0) plus the A-weighted joint dissipation −k_vq A q̇ of §5.1.3.
/// Project it with [`crate::operational::TaskDynamics::add_null_space_torque`] (Nᵀ Γ0,
/// eq. 5.11) so that it produces no task acceleration.
///
/// `data` must hold the joint-space model at `q`
/// ([`crate::dynamics::update_joint_space_model`]). The product A v is applied in place
/// through the sparse factor A = LᵀDL of the joint-space model (as
/// [`crate::dynamics::mass_matrix_product`]): v = ∇V0 + k_vq q̇ is formed in `out`, then
/// `out` ← −Lᵀ(D(L v)), in O(n · depth) operations and without allocating. k_vq ≥ 0.
pub fn null_space_torque(
    model: &Model,
    data: &Data,
    potential: &(impl NullSpacePotential + ?Sized),
    k_vq: f64,
    q: &[f64],
    qd: &[f64],
    out: &mut [f64],
) -> Result<()> {
    model.check_data(data)?;
    let n = model.dof();
    check_vector("q", q, n)?;
    check_vector("qd", qd, n)?;
    check_len("out", out, n)?;
    if let Some(d) = potential.dof()
        && d != n
    {
        return Err(OscError::DimensionMismatch {
            argument: "potential (joints)",
            expected: n,
            actual: d,
        });
    }
    if !(k_vq >= 0.0 && k_vq.is_finite()) {
        return Err(OscError::InvalidArgument {
            argument: "k_vq",
            reason: format!("must be non-negative and finite, got {k_vq}"),
        });
    }
    potential.gradient(q, out);
    for (o, v) in out.iter_mut().zip(qd) {
        *o += k_vq * v;
    }
    data.joint_space.ltdl.multiply_in_place(model, out);
    for o in out.iter_mut() {
        *o = -*o;
    }
    Ok(())
}

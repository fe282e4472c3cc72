//! Distributing a wrench among the arms (§8.1, after eq. 8.14): the notes name minimum total
//! actuator effort (Khatib 1988), minimum contact (grasp) wrenches, and explicit internal
//! forces ([`super::virtual_linkage`]).
//!
//! # (i) Minimum total actuator effort
//!
//! The arms apply operational forces F_i at x with Γ_i = J_iᵀ F_i (J_i at x, world axes).
//! Among all F_1 … F_N with Σ F_i = F (eq. 8.12), minimise the total effort ½ Σ |Γ_i|²:
//!
//! ```text
//! L = ½ Σ F_iᵀ M_i F_i − λᵀ (Σ F_i − F),   M_i = J_i J_iᵀ (6 × 6),
//! ∂L/∂F_i = M_i F_i − λ = 0  ⇒  F_i = M_i⁻¹ λ,   λ = (Σ_k M_k⁻¹)⁻¹ F.
//! ```
//!
//! M_i is invertible where arm i is not singular (for a redundant arm M_i = J_i J_iᵀ is still
//! 6 × 6). The joint torques of revolute arms all have units N·m, so the cost is unit-
//! consistent. This distributes *any* wrench at x: the whole F⊕ of eq. 8.13, or (in the
//! controller) only what the object needs, Λ_L F* + μ_L + p_L.
//!
//! # (ii) Minimum-norm grasp wrenches
//!
//! Among the grasp wrenches h = [h_1; …; h_N] (moments about the grasp points, [module
//! docs](super)) whose resultant at x is W h = F with W_i = [I 0; (p_i − x)^ I], minimise
//! ½ |h|²:
//!
//! ```text
//! h = Wᵀ (W Wᵀ)⁻¹ F,   W Wᵀ = Σ_i [I  r̂_iᵀ; r̂_i  I + r̂_i r̂_iᵀ],  r_i = p_i − x,
//! h_i = [λ_f + λ_n × r_i; λ_n],   λ = (W Wᵀ)⁻¹ F.
//! ```
//!
//! |h|² adds N² and (N·m)², so this depends on the unit of length (it is the classical
//! "minimum contact wrench" criterion); the virtual linkage's G⁻¹ with zero internal forces is
//! the unit-consistent alternative (minimum-norm *forces*, moments carried by the forces).

use nalgebra::{Cholesky, Matrix6, Matrix6xX, Vector3, Vector6};

use super::augmented::AugmentedObject;
use super::rig::MultiArmRig;
use crate::error::{check_len, check_vector};
use crate::spatial::skew;
use crate::{OscError, Result};

/// h = Wᵀ (W Wᵀ)⁻¹ F: the minimum-norm grasp wrenches (6N, into `out`, [f_i; n_i] with the
/// moment about p_i) whose resultant at `x` is `wrench` (module docs (ii)). No allocation.
///
/// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`],
/// [`OscError::SingularMatrix`] (no grasp point).
pub fn minimum_norm_grasp_wrenches(
    points: &[Vector3<f64>],
    x: &Vector3<f64>,
    wrench: &Vector6<f64>,
    out: &mut [f64],
) -> Result<()> {
    check_len("out", out, 6 * points.len())?;
    check_vector("wrench", wrench.as_slice(), 6)?;
    check_vector("x", x.as_slice(), 3)?;
    let mut wwt = Matrix6::zeros();
    for (i, p) in points.iter().enumerate() {
        check_vector("points", p.as_slice(), 3).map_err(|_| OscError::NonFinite {
            argument: "points",
            index: i,
        })?;
        let rx = skew(&(p - x));
        let mut block = Matrix6::identity();
        block
            .fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&rx.transpose());
        block.fixed_view_mut::<3, 3>(3, 0).copy_from(&rx);
        block
            .fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(nalgebra::Matrix3::identity() + rx * rx.transpose()));
        wwt += block;
    }
    let chol = Cholesky::new(wwt).ok_or(OscError::SingularMatrix { what: "W Wᵀ" })?;
    let lambda = chol.solve(wrench);
    let lf = lambda.fixed_rows::<3>(0).into_owned();
    let ln = lambda.fixed_rows::<3>(3).into_owned();
    for (i, p) in points.iter().enumerate() {
        let f = lf + ln.cross(&(p - x));
        out[6 * i..6 * i + 3].copy_from_slice(f.as_slice());
        out[6 * i + 3..6 * i + 6].copy_from_slice(ln.as_slice());
    }
    Ok(())
}

/// M = J Jᵀ (6 × 6) of a 6 × n Jacobian, the metric of the minimum-effort distribution
/// (module docs (i)), without allocation.
pub fn jacobian_gram(j: &Matrix6xX<f64>) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    for c in 0..j.ncols() {
        let col = j.fixed_view::<6, 1>(0, c);
        m += col * col.transpose();
    }
    m
}

/// Relative pivot bound of the arms' J_i J_iᵀ in [`MinimumEffort::distribute`].
const GRAM_PIVOT_TOLERANCE: f64 = 1e-12;

/// The minimum-total-effort distribution (module docs (i)): a workspace built once for a rig.
#[derive(Debug, Clone)]
pub struct MinimumEffort {
    gram_inverses: Vec<Matrix6<f64>>,
    forces: Vec<Vector6<f64>>,
}

impl MinimumEffort {
    /// The workspace for `arms` arms.
    pub fn new(arms: usize) -> Self {
        Self {
            gram_inverses: vec![Matrix6::zeros(); arms],
            forces: vec![Vector6::zeros(); arms],
        }
    }

    /// F_i = M_i⁻¹ (Σ M_k⁻¹)⁻¹ F for the Jacobians `jacobians` (J_i at x, world axes): the
    /// operational forces at x, one per arm ([`Self::forces`]), with Σ F_i = `wrench` and
    /// minimum ½ Σ |J_iᵀ F_i|². No allocation.
    ///
    /// Errors: [`OscError::DimensionMismatch`] for a wrong number of Jacobians,
    /// [`OscError::SingularMatrix`] where an arm is singular (M_i not invertible).
    /// Errors: [`OscError::SingularMatrix`] for an arm whose J_i J_iᵀ has a Cholesky pivot
    /// below 1e-12 of its largest diagonal entry (the arm is singular at its grasp).
    pub fn distribute<'a>(
        &mut self,
        jacobians: impl IntoIterator<Item = &'a Matrix6xX<f64>>,
        wrench: &Vector6<f64>,
    ) -> Result<&[Vector6<f64>]> {
        check_vector("wrench", wrench.as_slice(), 6)?;
        let mut count = 0;
        let mut sum = Matrix6::zeros();
        for j in jacobians {
            if count >= self.gram_inverses.len() {
                count += 1;
                continue;
            }
            let gram = jacobian_gram(j);
            let singular = OscError::SingularMatrix {
                what: "J_i J_iᵀ of an arm (minimum-effort distribution)",
            };
            let chol = Cholesky::new(gram).ok_or(singular.clone())?;
            // A Cholesky factor exists down to round-off (σ_min(J) ≈ 1e-17 at a PUMA's wrist
            // lock): reject a pivot below 1e-12 of the largest diagonal entry of J Jᵀ, where
            // (J Jᵀ)⁻¹ is meaningless.
            let pivots = chol.l_dirty().diagonal();
            let smallest = pivots.iter().fold(f64::INFINITY, |m, v| m.min(v * v));
            if !(smallest > GRAM_PIVOT_TOLERANCE * gram.diagonal().max()) {
                return Err(singular);
            }
            let inv = chol.inverse();
            sum += inv;
            self.gram_inverses[count] = inv;
            count += 1;
        }
        if count != self.gram_inverses.len() {
            return Err(OscError::DimensionMismatch {
                argument: "jacobians",
                expected: self.gram_inverses.len(),
                actual: count,
            });
        }
        let lambda = Cholesky::new(sum)
            .ok_or(OscError::SingularMatrix {
                what: "Σ (J_i J_iᵀ)⁻¹",
            })?
            .solve(wrench);
        for (f, m) in self.forces.iter_mut().zip(&self.gram_inverses) {
            *f = m * lambda;
        }
        Ok(&self.forces)
    }

    /// The forces F_i of the last [`Self::distribute`].
    pub fn forces(&self) -> &[Vector6<f64>] {
        &self.forces
    }

    /// Per-arm joint torques that apply the object wrench `wrench` (at x, world axes) through
    /// the arms, split with minimum total effort: Γ_i = J_iᵀ F_i (stacked in the rig's order,
    /// into `out`, rig.dof()). With `augmented` updated at the rig state. At rest with g = 0
    /// these torques give the object ẍ = Λ⊕⁻¹ `wrench` (Theorem 3), whatever the split.
    pub fn torques(
        &mut self,
        rig: &MultiArmRig,
        augmented: &AugmentedObject,
        wrench: &Vector6<f64>,
        out: &mut [f64],
    ) -> Result<()> {
        check_len("out", out, rig.dof())?;
        let n = augmented.arm_count();
        self.distribute((0..n).map(|i| augmented.arm_jacobian(i)), wrench)?;
        for i in 0..n {
            let f = self.forces[i];
            augmented.arm_torque(i, &f, &mut out[rig.joint_range(i)])?;
        }
        Ok(())
    }
}

//! Projection onto the constraint manifold and assembly of a consistent initial state.
//!
//! Both use the constraint matrix K = Φ_q M⁻¹ Φ_qᵀ of the constrained dynamics (already
//! factored at the state), so they cost a few solves:
//!
//! ```text
//! positions (one Gauss–Newton step, metric M):  δx = −M⁻¹ Φ_qᵀ K⁻¹ Φ
//! velocities (M-orthogonal projection):         ẋ ← ẋ − M⁻¹ Φ_qᵀ K⁻¹ (Φ_q ẋ)
//! ```
//!
//! with x = (q, object pose) and ẋ = (q̇, ν). δx is the smallest correction in the kinetic
//! metric that removes Φ to first order; the velocity projection removes exactly the
//! constraint-violating component of ẋ in the metric of M, so it changes the kinetic energy by
//! −½ (Φ_q ẋ)ᵀ K⁻¹ (Φ_q ẋ) only (second order in the violation). For the object part
//! δx = (δp, δθ): p ← p + δp, R ← exp([δθ]×) R.

use nalgebra::{DVector, Vector3, Vector6};
use osc_core::multi_arm::MultiArmRig;
use osc_core::spatial::Transform;

use osc_core::dynamics::ltdl_solve;

use super::dynamics::{ConstrainedDynamics, solve_factored};
use super::state::exp_so3;

/// When and how the simulator projects the state back onto the constraint manifold after each
/// step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProjectionConfig {
    /// Project positions when some |Φ| component exceeds this (m, rad).
    pub position_tolerance: f64,
    /// Project velocities when some |Φ̇| component exceeds this (m/s, rad/s).
    pub velocity_tolerance: f64,
    /// Gauss–Newton iterations before [`crate::SimError::NotConverged`].
    pub max_iterations: usize,
}

impl Default for ProjectionConfig {
    /// 1e-12 (m, rad, m/s, rad/s), 5 iterations (one is nearly always enough: the drift of
    /// one step is far inside the quadratic convergence region).
    fn default() -> Self {
        Self {
            position_tolerance: 1e-12,
            velocity_tolerance: 1e-12,
            max_iterations: 5,
        }
    }
}

impl ConstrainedDynamics {
    /// One Gauss–Newton correction of the positions with the factor of the last update:
    /// q_i ← q_i − X_i μ_i, (δp, δθ) = Σ P_i μ_i, μ = K⁻¹ Φ. Returns the largest |δx| entry.
    pub(crate) fn correct_positions(
        &mut self,
        rig: &MultiArmRig,
        q: &mut [f64],
        pose: &mut Transform,
        scratch: &mut DVector<f64>,
        max_step: f64,
    ) -> f64 {
        scratch.copy_from(&self.phi);
        solve_factored(&self.k, scratch);
        let (dq_max, dobj) = self.apply_correction(rig, scratch, q, 1.0);
        let size = dq_max.max(dobj.amax());
        let scale = if size > max_step {
            max_step / size
        } else {
            1.0
        };
        if scale < 1.0 {
            // Undo and redo with the limited step (rare: assembly from far away).
            self.apply_correction(rig, scratch, q, scale - 1.0);
        }
        let d = dobj * scale;
        pose.translation += Vector3::new(d[0], d[1], d[2]);
        pose.rotation = exp_so3(&Vector3::new(d[3], d[4], d[5])) * pose.rotation;
        size * scale
    }

    /// The M-orthogonal projection of (q̇, ν) with the factor of the last update.
    pub(crate) fn project_velocities(
        &mut self,
        rig: &MultiArmRig,
        qd: &mut [f64],
        velocity: &mut Vector6<f64>,
        scratch: &mut DVector<f64>,
    ) {
        scratch.copy_from(&self.phi_dot);
        solve_factored(&self.k, scratch);
        let (_, dobj) = self.apply_correction(rig, scratch, qd, 1.0);
        *velocity += dobj;
    }

    /// x_i ← x_i − s X_i μ_i for every arm (X_i μ_i = A_i⁻¹ J_iᵀ μ_i by one LᵀDL solve);
    /// returns (max |s X_i μ_i|, s Σ P_i μ_i).
    fn apply_correction(
        &mut self,
        rig: &MultiArmRig,
        mu: &DVector<f64>,
        x: &mut [f64],
        s: f64,
    ) -> (f64, Vector6<f64>) {
        let mut dmax = 0.0_f64;
        let mut dobj = Vector6::zeros();
        for (i, arm) in rig.arms().iter().enumerate() {
            let mui = mu.fixed_rows::<6>(6 * i).into_owned();
            let block = &mut self.arms[i];
            block.z.gemv_tr(1.0, &block.jacobian, &mui, 0.0);
            // The factor is valid (the state was just evaluated), so the solve cannot fail on
            // its input; a failure leaves the correction at zero for this arm.
            if ltdl_solve(&arm.model, &self.data.arms[i], block.z.as_mut_slice()).is_err() {
                block.z.fill(0.0);
            }
            for (k, j) in rig.joint_range(i).enumerate() {
                let d = s * block.z[k];
                x[j] -= d;
                dmax = dmax.max(d.abs());
            }
            dobj += self.p_blocks[i] * mui * s;
        }
        (dmax, dobj)
    }
}

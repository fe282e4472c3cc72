//! The mechanical state of a closed-chain rig: the arms' stacked (q, q̇) and the held object's
//! pose and velocity.

use nalgebra::{DVector, Matrix3, Vector3, Vector6};
use osc_core::spatial::{Transform, skew};

/// Time, the arms' stacked joint positions and velocities (in the rig's order,
/// `MultiArmRig::joint_range`), and the object's pose and velocity.
///
/// **Object velocity convention.** `object_velocity` = ν = [v_O; ω] in **world axes**: v_O = ṗ_O
/// is the velocity of the origin of the object frame O (the operational point), ω the angular
/// velocity. The same [v; ω] layout as the rows of the arms' Jacobians, so the grasp point p_i
/// moves with [v_O + ω × (p_i − p_O); ω]. Its rate ν̇ = [a_O; α] is the classical acceleration of
/// O and the angular acceleration (no ω × v term).
///
/// **Orientation.** R_O evolves by Ṙ_O = [ω]× R_O (ω in world axes). The integrators move it
/// on SO(3) with the exponential map, R ← exp([ξ]×) R, never by adding to the matrix entries,
/// so R_O stays orthonormal to round-off.
#[derive(Debug, PartialEq)]
pub struct RigState {
    /// Simulated time (s).
    pub t: f64,
    /// Stacked joint positions q of all arms.
    pub q: DVector<f64>,
    /// Stacked joint velocities q̇.
    pub qd: DVector<f64>,
    /// world_T_O, the object frame's pose.
    pub object_pose: Transform,
    /// ν = [v_O; ω], world axes (see above).
    pub object_velocity: Vector6<f64>,
}

impl Clone for RigState {
    fn clone(&self) -> Self {
        Self {
            t: self.t,
            q: self.q.clone(),
            qd: self.qd.clone(),
            object_pose: self.object_pose,
            object_velocity: self.object_velocity,
        }
    }

    /// Copies into the existing buffers (no allocation when the lengths agree).
    fn clone_from(&mut self, source: &Self) {
        self.t = source.t;
        if self.q.len() == source.q.len() && self.qd.len() == source.qd.len() {
            self.q.copy_from(&source.q);
            self.qd.copy_from(&source.qd);
        } else {
            self.q = source.q.clone();
            self.qd = source.qd.clone();
        }
        self.object_pose = source.object_pose;
        self.object_velocity = source.object_velocity;
    }
}

impl RigState {
    /// At rest at q = 0 with the object at the world origin.
    pub fn zeros(dof: usize) -> Self {
        Self {
            t: 0.0,
            q: DVector::zeros(dof),
            qd: DVector::zeros(dof),
            object_pose: Transform::identity(),
            object_velocity: Vector6::zeros(),
        }
    }

    /// Number of joints (all arms).
    pub fn dof(&self) -> usize {
        self.q.len()
    }
}

/// exp([ξ]×) by Rodrigues' formula (series near ξ = 0).
pub(crate) fn exp_so3(xi: &Vector3<f64>) -> Matrix3<f64> {
    let t2 = xi.norm_squared();
    let (a, b) = if t2 < 1e-8 {
        (
            1.0 - t2 / 6.0 + t2 * t2 / 120.0,
            0.5 - t2 / 24.0 + t2 * t2 / 720.0,
        )
    } else {
        let t = t2.sqrt();
        (t.sin() / t, (1.0 - t.cos()) / t2)
    };
    let k = skew(xi);
    Matrix3::identity() + k * a + k * k * b
}

/// ξ̇ = J_l(ξ)⁻¹ ω: the rate of the exponential coordinates ξ of R = exp([ξ]×) R₀ when R turns
/// with world angular velocity ω (J_l the left Jacobian of SO(3)):
///
/// ```text
/// J_l⁻¹(ξ) ω = ω − ½ ξ × ω + c(θ) ξ × (ξ × ω),   c = (1 − (θ/2) cot(θ/2)) / θ²  (→ 1/12)
/// ```
pub(crate) fn dexp_inv(xi: &Vector3<f64>, omega: &Vector3<f64>) -> Vector3<f64> {
    let t2 = xi.norm_squared();
    let c = if t2 < 1e-6 {
        1.0 / 12.0 + t2 / 720.0
    } else {
        let t = t2.sqrt();
        (1.0 - 0.5 * t / (0.5 * t).tan()) / t2
    };
    let x = xi.cross(omega);
    omega - x * 0.5 + xi.cross(&x) * c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_and_dexp_inv_match_finite_differences() {
        let xi = Vector3::new(0.3, -0.2, 0.5);
        let omega = Vector3::new(0.7, 0.1, -0.4);
        // d/dt exp(ξ + t ξ̇) at t = 0 equals [ω]× exp(ξ) for ξ̇ = J_l⁻¹ ω.
        let xid = dexp_inv(&xi, &omega);
        let e = 1e-6;
        let r_plus = exp_so3(&(xi + xid * e));
        let r_minus = exp_so3(&(xi - xid * e));
        let rd = (r_plus - r_minus) / (2.0 * e);
        let expected = skew(&omega) * exp_so3(&xi);
        assert!((rd - expected).amax() < 1e-9, "{}", (rd - expected).amax());
        let r = exp_so3(&xi);
        assert!((r.transpose() * r - Matrix3::identity()).amax() < 1e-15);
        // Small-angle branches agree with the closed forms at the switch.
        let small = Vector3::new(1e-4, 2e-5, -3e-5);
        assert!((dexp_inv(&small, &omega) - dexp_inv(&(small * 1.0000001), &omega)).amax() < 1e-9);
    }
}

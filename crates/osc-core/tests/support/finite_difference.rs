//! Central finite differences, (f(q + h d) − f(q − h d)) / 2h: displaced configurations, and
//! the Jacobian of a pose by differences of forward kinematics.

use nalgebra::{Matrix3, Matrix6xX, Vector3};

/// q + h e_k.
pub fn shifted(q: &[f64], k: usize, h: f64) -> Vec<f64> {
    let mut out = q.to_vec();
    out[k] += h;
    out
}

/// q + h q̇ (a step along the velocity `qd`).
pub fn along(q: &[f64], qd: &[f64], h: f64) -> Vec<f64> {
    q.iter().zip(qd).map(|(a, b)| a + h * b).collect()
}

/// log(R_plus R_minusᵀ) / (2h): the angular velocity that turns R_minus into R_plus.
///
/// The logarithm is taken as θ u with sin θ u = vee(R − Rᵀ)/2 and cos θ = (tr R − 1)/2,
/// θ = atan2(sin, cos): accurate for the tiny angles of a finite difference, where the acos of
/// the trace (as in `Rotation3::scaled_axis`) loses half the digits.
pub fn rotation_rate(plus: &Matrix3<f64>, minus: &Matrix3<f64>, h: f64) -> Vector3<f64> {
    let r = plus * minus.transpose();
    let sin_axis = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) * 0.5;
    let sin = sin_axis.norm();
    let cos = 0.5 * (r.trace() - 1.0);
    if sin == 0.0 {
        return Vector3::zeros();
    }
    sin_axis * (sin.atan2(cos) / sin) / (2.0 * h)
}

/// The 6 × n Jacobian [v; ω] of a pose map q ↦ (p(q), R(q)) by central differences with step
/// `h`: column k is ((p(q + h e_k) − p(q − h e_k)) / 2h; [`rotation_rate`] of R(q ± h e_k)).
pub fn pose_jacobian_fd(
    q: &[f64],
    h: f64,
    mut pose: impl FnMut(&[f64]) -> (Vector3<f64>, Matrix3<f64>),
) -> Matrix6xX<f64> {
    let mut fd = Matrix6xX::zeros(q.len());
    for k in 0..q.len() {
        let (p_up, r_up) = pose(&shifted(q, k, h));
        let (p_down, r_down) = pose(&shifted(q, k, -h));
        fd.fixed_view_mut::<3, 1>(0, k)
            .copy_from(&((p_up - p_down) / (2.0 * h)));
        fd.fixed_view_mut::<3, 1>(3, k)
            .copy_from(&rotation_rate(&r_up, &r_down, h));
    }
    fd
}

//! The instantaneous angular error δΦ between the actual and the desired end-effector
//! orientation (§4.4.5, eq. 4.56–4.61).
//!
//! The notes define δΦ through the orientation coordinates: δx_r = x_r − x_rd (eq. 4.56) is
//! mapped to an "elementary rotation" by the left inverse of E_r, δΦ = E_r⁺(x_r) δx_r
//! (eq. 4.59). Written out for direction cosines this is eq. 4.60, for Euler parameters
//! eq. 4.61. Both are first-order formulas; this module also provides the exact error
//! [`orientation_error`], the rotation vector of R R_dᵀ, as the reference they approximate.
//!
//! ## Convention
//!
//! Every δΦ here is expressed in the base frame R0 and has the sign of the notes: it is the
//! small rotation that takes the *desired* orientation to the *actual* one,
//!
//! ```text
//! R = exp(δΦ̂) R_d,
//! ```
//!
//! so that the goal-position servo 𝓜* = −k_p δΦ − k_v ω (§4.4.5) rotates the end effector back
//! towards R_d. Writing R R_dᵀ = exp(θ û) with θ ∈ [0, π] and û a unit axis, the three errors
//! are, exactly and for every θ:
//!
//! | function | formula | value |
//! |---|---|---|
//! | [`orientation_error`] | log(R R_dᵀ) | θ û |
//! | [`orientation_error_direction_cosines`] | eq. 4.60 | sin θ · û |
//! | [`orientation_error_euler_parameters`] | eq. 4.61 | ±2 sin(θ/2) · û (sign of λ·λ_d) |
//!
//! All three agree with θ û to O(θ³) (sin θ = θ − θ³/6, 2 sin(θ/2) = θ − θ³/24). For large
//! errors they are different functions of θ with the same direction:
//!
//! * eq. 4.60 grows only up to θ = π/2 and then decreases to zero at θ = π, where the
//!   goal-position servo has an (unstable) equilibrium;
//! * eq. 4.61 grows monotonically on [0, π] *provided λ and λ_d lie in the same hemisphere*
//!   (λ·λ_d ≥ 0). For λ·λ_d < 0 it points the long way round (it is then the error of the
//!   rotation by 2π − θ about −û). [`orientation_error_euler_parameters_shortest`] picks the sign
//!   of λ_d that gives the short way.
//!
//! Everything works on fixed-size nalgebra types and never allocates (the error path formats a
//! message).

use nalgebra::{Matrix3, Vector3};

use crate::error::check_finite;
use crate::spatial::representation::{
    DirectionCosines, EULER_PARAMETERS_NORMALITY_TOLERANCE, EulerParameters, ROTATION_TOLERANCE,
    check_rotation,
};
use crate::spatial::rotation_vector_unchecked;
use crate::{OscError, Result};

/// Checks that `lambda` is finite and unit within [`EULER_PARAMETERS_NORMALITY_TOLERANCE`]
/// (eq. 1.24) and returns it normalised.
pub(crate) fn unit_euler_parameters(
    argument: &'static str,
    lambda: &EulerParameters,
) -> Result<EulerParameters> {
    check_finite(argument, &lambda.to_array())?;
    if !lambda.is_normalized(EULER_PARAMETERS_NORMALITY_TOLERANCE) {
        return Err(OscError::InvalidArgument {
            argument,
            reason: format!(
                "Euler parameters must satisfy λ0² + λ1² + λ2² + λ3² = 1 (eq. 1.24), got {}",
                lambda.norm_squared()
            ),
        });
    }
    lambda.normalized()
}

/// The exact orientation error: the rotation vector θ û ∈ ℝ³, |θ| ≤ π, with
/// R = exp(θ û^) R_d, i.e. θ û = log(R R_dᵀ), in the base frame.
///
/// This is the reference that eq. 4.60 and eq. 4.61 approximate to first order (see the
/// [module documentation](self)): [`crate::spatial::rotation_vector`] of R R_dᵀ.
///
/// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] if `r` or `r_d` is not a
/// rotation matrix within [`ROTATION_TOLERANCE`].
pub fn orientation_error(r: &Matrix3<f64>, r_d: &Matrix3<f64>) -> Result<Vector3<f64>> {
    check_rotation("r", r, ROTATION_TOLERANCE)?;
    check_rotation("r_d", r_d, ROTATION_TOLERANCE)?;
    Ok(rotation_vector_unchecked(&(r * r_d.transpose())))
}

/// δΦ from direction cosines, eq. 4.60:
/// δΦ = ½E_rᵀ(x_r)(x_r − x_rd) = −½(ŝ1 s1d + ŝ2 s2d + ŝ3 s3d) = ½ Σ s_id × s_i,
/// using E_rᵀ(x_r) x_r = 0.
///
/// Exactly, δΦ = sin θ · û where θ û = log(R R_dᵀ) (because Σ_i s_id × (Q s_id) =
/// (q32 − q23, q13 − q31, q21 − q12) = 2 sin θ û for Q = R R_dᵀ and any orthonormal basis s_id).
/// It agrees with the true small rotation to O(θ³) and keeps the direction û for all
/// θ ∈ (0, π), but its magnitude decreases for θ > π/2 and vanishes at θ = π.
///
/// `x_r` is the actual, `x_rd` the desired orientation.
///
/// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] if either is not a rotation
/// matrix within [`ROTATION_TOLERANCE`] (E_r⁺ = ½E_rᵀ is a left inverse only for orthonormal
/// direction cosines, eq. 2.42).
pub fn orientation_error_direction_cosines(
    x_r: &DirectionCosines,
    x_rd: &DirectionCosines,
) -> Result<Vector3<f64>> {
    check_rotation("x_r", &x_r.to_matrix(), ROTATION_TOLERANCE)?;
    check_rotation("x_rd", &x_rd.to_matrix(), ROTATION_TOLERANCE)?;
    let sum = x_r.s1().cross(&x_rd.s1()) + x_r.s2().cross(&x_rd.s2()) + x_r.s3().cross(&x_rd.s3());
    Ok(-0.5 * sum)
}

/// δΦ from Euler parameters exactly as eq. 4.61 prints it:
/// δΦ = 2λ̌ᵀ(λ)(λ − λ_d) = −2λ̌ᵀ(λ) λ_d, using λ̌ᵀλ = 0.
///
/// Sign convention (checked against the true small rotation R = exp(δΦ̂) R_d in the tests):
/// since λ̇ = ½λ̌ω (eq. 2.28) with ω in R0, λ̌ᵀ(λ) μ is the vector part of the quaternion
/// product μ ⊗ λ⁻¹, so δΦ = 2 vec(λ ⊗ λ_d⁻¹) where λ ⊗ λ_d⁻¹ are Euler parameters of R R_dᵀ.
/// Hence, exactly, δΦ = 2 sin(θ/2) û · sgn(λ·λ_d) with θ û = log(R R_dᵀ), θ ∈ [0, π]:
///
/// * for λ·λ_d ≥ 0 (same hemisphere, e.g. both tracked continuously with an
///   [`EulerParameterTracker`](crate::spatial::representation::EulerParameterTracker) from
///   nearby starts) it is the short-way error, positive along û, exact to O(θ³);
/// * for λ·λ_d < 0 it is the error of the long way round (the rotation by 2π − θ about −û).
///   Use [`orientation_error_euler_parameters_shortest`] when the signs are not controlled.
///
/// `lambda` is the actual, `lambda_d` the desired orientation; both are normalised first.
///
/// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] if either violates eq. 1.24
/// by more than [`EULER_PARAMETERS_NORMALITY_TOLERANCE`].
pub fn orientation_error_euler_parameters(
    lambda: &EulerParameters,
    lambda_d: &EulerParameters,
) -> Result<Vector3<f64>> {
    let lambda = unit_euler_parameters("lambda", lambda)?;
    let lambda_d = unit_euler_parameters("lambda_d", lambda_d)?;
    Ok(-2.0 * lambda.lambda_check().transpose() * lambda_d.to_vector())
}

/// Eq. 4.61 with the sign of λ_d chosen so that λ·λ_d ≥ 0: δΦ = 2 sin(θ/2) û, the short-way
/// error with θ ∈ [0, π], θ û = log(R R_dᵀ). Its magnitude increases monotonically with θ.
/// At θ = π (λ·λ_d = 0) both signs are equally short; λ_d is used as given.
///
/// Errors: as [`orientation_error_euler_parameters`].
pub fn orientation_error_euler_parameters_shortest(
    lambda: &EulerParameters,
    lambda_d: &EulerParameters,
) -> Result<Vector3<f64>> {
    if lambda.dot(lambda_d) < 0.0 {
        orientation_error_euler_parameters(lambda, &-*lambda_d)
    } else {
        orientation_error_euler_parameters(lambda, lambda_d)
    }
}

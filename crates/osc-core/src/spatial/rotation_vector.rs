//! The rotation vector θ û of a rotation matrix: the inverse of the exponential map
//! R = exp(θ û^) (the axis and angle of §1.1.2, as one vector).

use nalgebra::{Matrix3, Vector3};

use crate::Result;
use crate::spatial::representation::{EulerParameters, ROTATION_TOLERANCE, check_rotation};

/// The rotation vector θ û (θ ∈ [0, π]) of the rotation matrix `r`: the inverse of the
/// exponential map, exp(θ û^) = r.
///
/// Computed through the Euler parameters of `r` ([`EulerParameters::from_rotation`],
/// Table 1.1, robust for every angle including π): with (λ0, λ_v) = (cos θ/2, û sin θ/2),
/// λ0 ≥ 0, θ = 2 atan2(|λ_v|, λ0) and θ û = θ λ_v / |λ_v|. At θ = π exactly both ±π û are
/// correct; one of them is returned.
///
/// Errors: [`crate::OscError::NonFinite`], [`crate::OscError::InvalidArgument`] if `r` is not
/// a rotation matrix within [`ROTATION_TOLERANCE`].
pub fn rotation_vector(r: &Matrix3<f64>) -> Result<Vector3<f64>> {
    check_rotation("r", r, ROTATION_TOLERANCE)?;
    Ok(rotation_vector_unchecked(r))
}

/// [`rotation_vector`] without the checks (`r` finite and orthonormal).
pub(crate) fn rotation_vector_unchecked(r: &Matrix3<f64>) -> Vector3<f64> {
    // `from_rotation` only fails on non-finite input, which the callers have excluded.
    let lambda = EulerParameters::from_rotation(r).unwrap_or(EulerParameters::IDENTITY);
    let v = lambda.vector_part();
    let n = v.norm();
    if n == 0.0 {
        return Vector3::zeros();
    }
    // atan2 is accurate for every θ ∈ [0, π]; dividing by n does not cancel.
    v * (2.0 * n.atan2(lambda.l0) / n)
}

//! Effective mass, inertia and σ_w from a block of Λ0⁻¹ (eq. 6.3–6.5).

use nalgebra::{Matrix3, Matrix6, SMatrix, SVector, Vector3, Vector6};

use crate::error::check_finite;
use crate::{OscError, Result};

/// 1/m_u(Λ_v) = uᵀ Λ_v⁻¹ u (eq. 6.3): the effective mass along the direction `u` (any non-zero
/// vector; it is normalised) from the 3 × 3 Λ_v⁻¹ (`inverse`, symmetric; only its symmetric
/// part enters).
///
/// Errors: a non-finite `inverse` or `u`, a zero `u` ([`OscError::InvalidArgument`]), and
/// [`OscError::SingularMatrix`] when uᵀ Λ_v⁻¹ u is not positive to working precision (≤ 8 ε
/// trace Λ_v⁻¹: the point cannot accelerate along u, the effective mass is unbounded).
pub fn effective_mass_from_inverse(inverse: &Matrix3<f64>, u: &Vector3<f64>) -> Result<f64> {
    reciprocal_form(
        inverse,
        u,
        "direction",
        "uᵀ Λ_v⁻¹ u (no acceleration along u)",
    )
}

/// 1/I_u(Λ_ω) = uᵀ Λ_ω⁻¹ u (eq. 6.4): the effective inertia about `u` from the 3 × 3 Λ_ω⁻¹;
/// as [`effective_mass_from_inverse`].
pub fn effective_inertia_from_inverse(inverse: &Matrix3<f64>, u: &Vector3<f64>) -> Result<f64> {
    reciprocal_form(
        inverse,
        u,
        "direction",
        "uᵀ Λ_ω⁻¹ u (no angular acceleration about u)",
    )
}

/// σ_w(Λ0) = 1/(wᵀ Λ0⁻¹ w) (eq. 6.5): the effective inertial property along the 6-vector `w`
/// ([v; ω] order, normalised: the notes' unit vector of the 6-dimensional space, which mixes
/// metres and radians) from the 6 × 6 Λ0⁻¹; errors as [`effective_mass_from_inverse`].
pub fn effective_inertial_property_from_inverse(
    inverse: &Matrix6<f64>,
    w: &Vector6<f64>,
) -> Result<f64> {
    reciprocal_form(
        inverse,
        w,
        "direction",
        "wᵀ Λ0⁻¹ w (no acceleration along w)",
    )
}

/// 1/(ûᵀ M û), û = u/‖u‖, with the checks of [`effective_mass_from_inverse`].
pub(crate) fn reciprocal_form<const D: usize>(
    inverse: &SMatrix<f64, D, D>,
    u: &SVector<f64, D>,
    argument: &'static str,
    what: &'static str,
) -> Result<f64> {
    check_finite("inverse", inverse.as_slice())?;
    let u = unit_direction(argument, u)?;
    let s = u.dot(&(inverse * u));
    let trace = inverse.trace();
    if !(s > 8.0 * f64::EPSILON * trace.max(0.0)) || !(s > 0.0) {
        return Err(OscError::SingularMatrix { what });
    }
    Ok(1.0 / s)
}

/// `u`/‖u‖, or an error for a non-finite or zero `u`.
pub(crate) fn unit_direction<const D: usize>(
    argument: &'static str,
    u: &SVector<f64, D>,
) -> Result<SVector<f64, D>> {
    check_finite(argument, u.as_slice())?;
    let norm = u.norm();
    if !(norm > 0.0 && norm.is_finite()) {
        return Err(OscError::InvalidArgument {
            argument,
            reason: format!("must be a non-zero direction, got norm {norm:e}"),
        });
    }
    Ok(u / norm)
}

//! The extremes of the effective mass (inertia) over all directions: the eigen-pairs of a
//! 3 × 3 block of Λ0⁻¹.

use nalgebra::{Matrix3, Vector3};

use crate::error::check_finite;
use crate::{OscError, Result};

/// The principal axes of a 3 × 3 block Λ⁻¹ (Λ_v⁻¹ or Λ_ω⁻¹): the effective mass (inertia)
/// along each eigenvector, 1/λ_i (eq. 6.3/6.4 at u = e_i), in increasing order. m_u lies
/// between the first and the last for every direction u; the ellipsoid's semi-axes are √(1/λ_i)
/// along e_i, the belted ellipsoid's 1/λ_i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrincipalAxes {
    /// Effective masses (inertias) along the principal directions, increasing.
    pub values: Vector3<f64>,
    /// The principal directions (unit columns, in the order of `values`; the sign makes the
    /// largest-magnitude component of each positive, so that it is deterministic).
    pub directions: Matrix3<f64>,
}

impl PrincipalAxes {
    /// The smallest effective mass (inertia) over all directions, and its direction.
    pub fn minimum(&self) -> (f64, Vector3<f64>) {
        (self.values[0], self.directions.column(0).into_owned())
    }

    /// The largest effective mass (inertia) over all directions, and its direction.
    pub fn maximum(&self) -> (f64, Vector3<f64>) {
        (self.values[2], self.directions.column(2).into_owned())
    }
}

/// The [`PrincipalAxes`] of the symmetric 3 × 3 `inverse` (its symmetric part) by a symmetric
/// eigen-decomposition (fixed size: no allocation).
///
/// Errors: a non-finite `inverse`; [`OscError::SingularMatrix`] when its smallest eigenvalue is
/// not positive to working precision (≤ 8 ε λ_max: an unbounded effective mass along the
/// corresponding direction, at a singular configuration of the block).
pub fn principal_axes_from_inverse(inverse: &Matrix3<f64>) -> Result<PrincipalAxes> {
    check_finite("inverse", inverse.as_slice())?;
    let symmetric = (inverse + inverse.transpose()) * 0.5;
    let eig = crate::eigen::symmetric_eigen("inverse", &symmetric)?;
    // Decreasing eigenvalues of Λ⁻¹ = increasing effective values.
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let largest = eig.eigenvalues[order[0]];
    let smallest = eig.eigenvalues[order[2]];
    if !(largest > 0.0) || !(smallest > 8.0 * f64::EPSILON * largest) {
        return Err(OscError::SingularMatrix {
            what: "the 3 × 3 block of Λ0⁻¹ (unbounded effective mass or inertia along a direction)",
        });
    }
    let mut values = Vector3::zeros();
    let mut directions = Matrix3::zeros();
    for (k, &i) in order.iter().enumerate() {
        values[k] = 1.0 / eig.eigenvalues[i];
        let mut e = eig.eigenvectors.column(i).into_owned();
        e /= e.norm();
        if e[e.iamax()] < 0.0 {
            e = -e;
        }
        directions.set_column(k, &e);
    }
    Ok(PrincipalAxes { values, directions })
}

//! The ellipsoid vᵀ Λ⁻¹ v = 1 and the belted ellipsoid (eq. 6.8) as vertex grids, and the map
//! of the effective mass over a sphere of directions.

use nalgebra::{Matrix3, Vector3};

use super::DirectionGrid;
use crate::error::{check_finite, check_len};
use crate::{OscError, Result};

/// Which surface [`ellipsoid_surface`] draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EllipsoidKind {
    /// vᵀ Λ⁻¹ v = 1 (Fig. 6.2): radius √m_u along u.
    Ellipsoid,
    /// wᵀ Λ⁻¹ w / √(wᵀ w) = 1 (eq. 6.8, Fig. 6.3–6.4): w = ‖v‖ v for v on the ellipsoid, radius
    /// m_u along u.
    Belted,
}

/// The effective mass (or inertia) m_u = 1/(uᵀ Λ⁻¹ u) (eq. 6.3/6.4) of the 3 × 3 `inverse` at
/// every direction of `grid`, into `out` (grid.len()). Errors as
/// [`super::effective_mass_from_inverse`]; `out` is left partly written on error.
pub fn sphere_map(inverse: &Matrix3<f64>, grid: &DirectionGrid, out: &mut [f64]) -> Result<()> {
    check_len("out", out, grid.len())?;
    let form = UnitForm::new(inverse)?;
    for (o, u) in out.iter_mut().zip(grid.directions()) {
        *o = form.reciprocal(u, "uᵀ Λ⁻¹ u (no acceleration along u)")?;
    }
    Ok(())
}

/// 1/(uᵀ M u) for the unit vectors of a grid, with the checks of
/// [`super::effective_mass_from_inverse`] done once for M (the directions are unit by
/// construction).
struct UnitForm<'a> {
    inverse: &'a Matrix3<f64>,
    floor: f64,
}

impl<'a> UnitForm<'a> {
    fn new(inverse: &'a Matrix3<f64>) -> Result<Self> {
        check_finite("inverse", inverse.as_slice())?;
        Ok(Self {
            inverse,
            floor: 8.0 * f64::EPSILON * inverse.trace().max(0.0),
        })
    }

    #[inline]
    fn reciprocal(&self, u: &Vector3<f64>, what: &'static str) -> Result<f64> {
        let s = u.dot(&(self.inverse * u));
        if !(s > self.floor) || !(s > 0.0) {
            return Err(OscError::SingularMatrix { what });
        }
        Ok(1.0 / s)
    }
}

/// The vertices `centre` + `scale` r(u) u of the ellipsoid (r = √m_u) or belted ellipsoid
/// (r = m_u) of the 3 × 3 `inverse` (Λ_v⁻¹ or Λ_ω⁻¹) over the directions u of `grid`, into
/// `out` (grid.len(), row by row: a (rows × cols) latitude/longitude mesh). `scale` (> 0)
/// converts the radius (√kg or kg for the linear block, √(kg m²) or kg m² for the angular
/// one) into the length unit of `centre`.
///
/// Errors: a non-finite `centre`, a `scale` that is not positive and finite, a wrong `out`
/// length, and those of [`sphere_map`] (an unbounded radius).
pub fn ellipsoid_surface(
    inverse: &Matrix3<f64>,
    kind: EllipsoidKind,
    grid: &DirectionGrid,
    centre: &Vector3<f64>,
    scale: f64,
    out: &mut [Vector3<f64>],
) -> Result<()> {
    check_finite("centre", centre.as_slice())?;
    if !(scale > 0.0 && scale.is_finite()) {
        return Err(OscError::InvalidArgument {
            argument: "scale",
            reason: format!("must be positive and finite, got {scale}"),
        });
    }
    if out.len() != grid.len() {
        return Err(OscError::DimensionMismatch {
            argument: "out",
            expected: grid.len(),
            actual: out.len(),
        });
    }
    let form = UnitForm::new(inverse)?;
    for (o, u) in out.iter_mut().zip(grid.directions()) {
        let m = form.reciprocal(u, "uᵀ Λ⁻¹ u (unbounded radius along u)")?;
        let r = match kind {
            EllipsoidKind::Ellipsoid => m.sqrt(),
            EllipsoidKind::Belted => m,
        };
        *o = centre + u * (scale * r);
    }
    Ok(())
}

//! The kinetic energy matrix in a chosen set of operational coordinates (§4.4.2).

use nalgebra::{DMatrix, Matrix6};

use crate::error::check_output_shape;
use crate::{OscError, Result};

/// Λ(x) = E⁻ᵀ(x) Λ0 E⁻¹(x) (eq. 4.45) for the representation x with matrix E (m × 6), given
/// its left inverse E⁺ (6 × m, from
/// [`crate::spatial::representation::representation_left_inverse`]); for a square E,
/// E⁺ = E⁻¹. Written to `out` (m × m). Redundant representations (direction cosines, Euler
/// parameters) give a singular Λ(x) of rank 6: the kinetic energy ½ ẋᵀ Λ(x) ẋ is still
/// exact for every feasible ẋ = E ϑ.
pub fn task_inertia_in_representation(
    lambda0: &Matrix6<f64>,
    e_left_inverse: &DMatrix<f64>,
    out: &mut DMatrix<f64>,
) -> Result<()> {
    if e_left_inverse.nrows() != 6 {
        return Err(OscError::DimensionMismatch {
            argument: "e_left_inverse (rows)",
            expected: 6,
            actual: e_left_inverse.nrows(),
        });
    }
    let m = e_left_inverse.ncols();
    check_output_shape(out, m, m)?;
    for i in 0..m {
        for j in 0..m {
            let mut s = 0.0;
            for a in 0..6 {
                let ea = e_left_inverse[(a, i)];
                if ea == 0.0 {
                    continue;
                }
                for b in 0..6 {
                    s += ea * lambda0[(a, b)] * e_left_inverse[(b, j)];
                }
            }
            out[(i, j)] = s;
        }
    }
    Ok(())
}

/// F0 = Eᵀ(x) F (eq. 4.46): the forces and moments [𝓕; 𝓜] equivalent to a generalized
/// operational force F of the representation x (E is m × 6; `out` has 6 entries).
pub fn basic_force_from_representation(
    e: &DMatrix<f64>,
    force: &[f64],
    out: &mut [f64; 6],
) -> Result<()> {
    if e.ncols() != 6 {
        return Err(OscError::DimensionMismatch {
            argument: "e (columns)",
            expected: 6,
            actual: e.ncols(),
        });
    }
    crate::error::check_vector("force", force, e.nrows())?;
    for (c, o) in out.iter_mut().enumerate() {
        *o = (0..e.nrows()).map(|r| e[(r, c)] * force[r]).sum();
    }
    Ok(())
}

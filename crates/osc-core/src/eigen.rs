//! The symmetric eigen-decomposition with an iteration cap: the one iterative dense kernel of
//! the per-cycle code outside the SVD (`singularity::svd`, capped there).
//!
//! nalgebra's `symmetric_eigen()` iterates until convergence with no bound (`try_new(m, ε, 0)`);
//! in a real-time loop a data-dependent loop without a cap is a fault. Here the implicit QR
//! sweeps are capped at [`MAX_SWEEPS`] (a 6 × 6 matrix converges in well under 30; a non-finite
//! input is rejected before), and failing to converge is [`OscError::NoConvergence`].

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, DimDiff, DimSub, OMatrix, SymmetricEigen, U1};

use crate::{OscError, Result};

/// The cap on implicit QR sweeps of [`symmetric_eigen`].
pub const MAX_SWEEPS: usize = 1000;

/// Eigen-decomposition of the symmetric D × D matrix `m` (its lower triangle is read), at most
/// [`MAX_SWEEPS`] sweeps. Errors: [`OscError::InvalidArgument`] (named `what`) for a
/// non-finite entry, [`OscError::NoConvergence`] past the cap. No allocation for fixed sizes.
pub(crate) fn symmetric_eigen<D: DimSub<U1>>(
    what: &'static str,
    m: &OMatrix<f64, D, D>,
) -> Result<SymmetricEigen<f64, D>>
where
    DefaultAllocator: Allocator<D, D> + Allocator<DimDiff<D, U1>> + Allocator<D>,
{
    if m.iter().any(|v| !v.is_finite()) {
        return Err(OscError::InvalidArgument {
            argument: what,
            reason: "an eigen-decomposition of a matrix with non-finite entries".into(),
        });
    }
    SymmetricEigen::try_new(m.clone(), f64::EPSILON, MAX_SWEEPS).ok_or(OscError::NoConvergence {
        what,
        iterations: MAX_SWEEPS,
        residual: f64::NAN,
    })
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix3, Matrix6};

    use super::*;

    #[test]
    fn decomposes_and_rejects_non_finite_input() {
        let mut a = Matrix6::from_fn(|r, c| ((r * 7 + c * 3) % 11) as f64 - 5.0);
        a = a + a.transpose();
        let eig = symmetric_eigen("a", &a).unwrap();
        let rebuilt = eig.eigenvectors
            * Matrix6::from_diagonal(&eig.eigenvalues)
            * eig.eigenvectors.transpose();
        assert!((rebuilt - a).amax() < 1e-12, "{}", (rebuilt - a).amax());
        // Repeated eigenvalues (a projector) converge too.
        let p = Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.5, 0.5, 0.0, 0.5, 0.5);
        let eig = symmetric_eigen("p", &p).unwrap();
        let mut e: Vec<f64> = eig.eigenvalues.iter().copied().collect();
        e.sort_by(f64::total_cmp);
        assert!((e[0]).abs() < 1e-15 && (e[1] - 1.0).abs() < 1e-15 && (e[2] - 1.0).abs() < 1e-15);
        let mut bad = a;
        bad[(2, 3)] = f64::NAN;
        match symmetric_eigen("bad", &bad) {
            Err(OscError::InvalidArgument {
                argument: "bad", ..
            }) => {}
            other => panic!("{other:?}"),
        }
    }
}

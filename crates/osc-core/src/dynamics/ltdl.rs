//! Featherstone's branch-induced sparse LᵀDL factorisation of the kinetic energy matrix.
//!
//! A = Lᵀ D L with L unit lower triangular and D diagonal. Because A_ij = 0 unless i and j lie
//! on one branch of the tree, L has the sparsity of the parent array: row k of L is non-zero
//! only at the ancestors of k. Factor and solves visit ancestors only, so a chain costs what a
//! dense Cholesky costs and a tree less; the factor overwrites a copy of A in `data.ltdl`
//! (D on the diagonal, L strictly below) and nothing is allocated. A⁻¹ is never formed: use
//! [`ltdl_solve`] for A⁻¹x and [`ltdl_solve_columns`] for A⁻¹Jᵀ-style block solves, or the
//! half solves [`ltdl_solve_lt_columns`] / [`ltdl_solve_l_columns`] to build J A⁻¹ Jᵀ =
//! (L⁻ᵀJᵀ)ᵀ D⁻¹ (L⁻ᵀJᵀ) symmetrically.

use nalgebra::{Dim, Matrix, StorageMut};

use crate::error::check_vector;
use crate::{Data, Model, OscError, Result};

/// Factors `data.mass_matrix` (computed by [`crate::dynamics::mass_matrix`]) into
/// `data.ltdl`. Fails with [`OscError::SingularMatrix`] when a pivot is not positive.
pub fn ltdl_factor(model: &Model, data: &mut Data) -> Result<()> {
    model.check_data(data)?;
    let n = model.dof();
    data.ltdl.copy_from(&data.mass_matrix);
    let h = &mut data.ltdl;
    for k in (0..n).rev() {
        let pivot = h[(k, k)];
        if !(pivot > 0.0) || !pivot.is_finite() {
            return Err(OscError::SingularMatrix {
                what: "joint-space inertia A(q) (LᵀDL pivot)",
            });
        }
        let mut i = model.parents[k];
        while let Some(ii) = i {
            let a = h[(k, ii)] / pivot;
            let mut j = Some(ii);
            while let Some(jj) = j {
                h[(ii, jj)] -= a * h[(k, jj)];
                j = model.parents[jj];
            }
            h[(k, ii)] = a;
            i = model.parents[ii];
        }
    }
    Ok(())
}

/// Solves A x = b in place (`x` holds b on entry) with the factor in `data.ltdl`.
pub fn ltdl_solve(model: &Model, data: &Data, x: &mut [f64]) -> Result<()> {
    model.check_data(data)?;
    check_vector("b", x, model.dof())?;
    let mut v = nalgebra::DVectorViewMut::from_slice(x, model.dof());
    solve_lt(model, data, &mut v);
    solve_d(data, &mut v);
    solve_l(model, data, &mut v);
    Ok(())
}

/// Solves A X = B in place for every column of `x` (n rows): X = A⁻¹ B, e.g. A⁻¹ Jᵀ.
pub fn ltdl_solve_columns<C: Dim, S: StorageMut<f64, nalgebra::Dyn, C>>(
    model: &Model,
    data: &Data,
    x: &mut Matrix<f64, nalgebra::Dyn, C, S>,
) -> Result<()> {
    check_rows(model, data, x.nrows())?;
    solve_lt(model, data, x);
    solve_d(data, x);
    solve_l(model, data, x);
    Ok(())
}

/// X ← L⁻ᵀ X for every column (the first half of a solve).
pub fn ltdl_solve_lt_columns<C: Dim, S: StorageMut<f64, nalgebra::Dyn, C>>(
    model: &Model,
    data: &Data,
    x: &mut Matrix<f64, nalgebra::Dyn, C, S>,
) -> Result<()> {
    check_rows(model, data, x.nrows())?;
    solve_lt(model, data, x);
    Ok(())
}

/// X ← L⁻¹ X for every column (the second half of a solve).
pub fn ltdl_solve_l_columns<C: Dim, S: StorageMut<f64, nalgebra::Dyn, C>>(
    model: &Model,
    data: &Data,
    x: &mut Matrix<f64, nalgebra::Dyn, C, S>,
) -> Result<()> {
    check_rows(model, data, x.nrows())?;
    solve_l(model, data, x);
    Ok(())
}

/// D_ii of the factor.
#[inline]
pub fn ltdl_diagonal(data: &Data, i: usize) -> f64 {
    data.ltdl[(i, i)]
}

fn check_rows(model: &Model, data: &Data, rows: usize) -> Result<()> {
    model.check_data(data)?;
    if rows != model.dof() {
        return Err(OscError::DimensionMismatch {
            argument: "right-hand side rows",
            expected: model.dof(),
            actual: rows,
        });
    }
    Ok(())
}

/// Lᵀ y = b, from the leaves to the base.
#[inline]
pub(crate) fn solve_lt<C: Dim, S: StorageMut<f64, nalgebra::Dyn, C>>(
    model: &Model,
    data: &Data,
    x: &mut Matrix<f64, nalgebra::Dyn, C, S>,
) {
    let h = &data.ltdl;
    for c in 0..x.ncols() {
        for i in (0..model.dof()).rev() {
            let xi = x[(i, c)];
            let mut j = model.parents[i];
            while let Some(jj) = j {
                x[(jj, c)] -= h[(i, jj)] * xi;
                j = model.parents[jj];
            }
        }
    }
}

#[inline]
pub(crate) fn solve_d<C: Dim, S: StorageMut<f64, nalgebra::Dyn, C>>(
    data: &Data,
    x: &mut Matrix<f64, nalgebra::Dyn, C, S>,
) {
    for c in 0..x.ncols() {
        for i in 0..x.nrows() {
            x[(i, c)] /= data.ltdl[(i, i)];
        }
    }
}

/// L x = y, from the base to the leaves.
#[inline]
pub(crate) fn solve_l<C: Dim, S: StorageMut<f64, nalgebra::Dyn, C>>(
    model: &Model,
    data: &Data,
    x: &mut Matrix<f64, nalgebra::Dyn, C, S>,
) {
    let h = &data.ltdl;
    for c in 0..x.ncols() {
        for i in 0..model.dof() {
            let mut acc = x[(i, c)];
            let mut j = model.parents[i];
            while let Some(jj) = j {
                acc -= h[(i, jj)] * x[(jj, c)];
                j = model.parents[jj];
            }
            x[(i, c)] = acc;
        }
    }
}

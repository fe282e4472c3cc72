//! Featherstone's branch-induced sparse LᵀDL factorisation of the kinetic energy matrix, and
//! everything computed with it: solves with A, the half solves of Λ⁻¹ = J A⁻¹ Jᵀ and products
//! with A.
//!
//! A = Lᵀ D L with L unit lower triangular and D diagonal. Because A_ij = 0 unless i and j lie
//! on one branch of the tree, L has the sparsity of the parent array: row k of L is non-zero
//! only at the ancestors of k. Factor, solves and products visit ancestors only, so a chain
//! costs what a dense Cholesky costs and a tree less; nothing is allocated. The factor is an
//! [`LtdlFactor`], owned by the joint-space model of a [`Data`]
//! (`data.joint_space.ltdl`, see [`crate::dynamics::JointSpaceModel`]). A⁻¹ is never formed:
//!
//! * [`ltdl_solve`] for A⁻¹x and [`ltdl_solve_columns`] for A⁻¹Jᵀ-style block solves;
//! * the half solves [`ltdl_solve_lt_columns`] / [`ltdl_solve_l_columns`] to build
//!   J A⁻¹ Jᵀ = (L⁻ᵀJᵀ)ᵀ D⁻¹ (L⁻ᵀJᵀ) symmetrically (and, crate-internally, the same on the
//!   row layout of [`crate::operational::TaskDynamics`]);
//! * [`mass_matrix_product`] for A v = Lᵀ D L v.

use nalgebra::{DMatrix, Dim, Dyn, Matrix, StorageMut, Vector6};

use crate::error::{check_len, check_vector};
use crate::{Data, Model, OscError, Result};

/// The LᵀDL factor of A(q) for one model: D on the diagonal of an n × n matrix, L strictly
/// below it (row i non-zero only at the ancestors of i).
///
/// Written by [`ltdl_factor`] and [`crate::dynamics::update_joint_space_model`]; read by the
/// functions of this module.
#[derive(Debug, Clone, PartialEq)]
pub struct LtdlFactor {
    packed: DMatrix<f64>,
}

impl LtdlFactor {
    /// Storage for an n-dof model (all zero: not a factor until [`ltdl_factor`] runs).
    pub fn new(dof: usize) -> Self {
        Self {
            packed: DMatrix::zeros(dof, dof),
        }
    }

    /// The factor as stored: D_ii at (i, i), L_ij (j < i) at (i, j), zeros above the diagonal.
    pub fn packed(&self) -> &DMatrix<f64> {
        &self.packed
    }

    /// D_ii.
    #[inline]
    pub fn diagonal(&self, i: usize) -> f64 {
        self.packed[(i, i)]
    }

    /// Factors A (`mass_matrix`, n × n, symmetric) into `self`. Fails with
    /// [`OscError::SingularMatrix`] when a pivot is not positive.
    pub(crate) fn factor(&mut self, model: &Model, mass_matrix: &DMatrix<f64>) -> Result<()> {
        let n = model.dof();
        self.packed.copy_from(mass_matrix);
        let h = &mut self.packed;
        for k in (0..n).rev() {
            let pivot = h[(k, k)];
            if !(pivot > 0.0 && pivot.is_finite()) {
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

    /// X ← A⁻¹ X for every column of `x` (n rows; no checks).
    #[inline]
    pub(crate) fn solve_in_place<C: Dim, S: StorageMut<f64, Dyn, C>>(
        &self,
        model: &Model,
        x: &mut Matrix<f64, Dyn, C, S>,
    ) {
        self.solve_lt_in_place(model, x);
        self.solve_d_in_place(x);
        self.solve_l_in_place(model, x);
    }

    /// Lᵀ Y = X for every column, from the leaves to the base (no checks).
    #[inline]
    pub(crate) fn solve_lt_in_place<C: Dim, S: StorageMut<f64, Dyn, C>>(
        &self,
        model: &Model,
        x: &mut Matrix<f64, Dyn, C, S>,
    ) {
        let h = &self.packed;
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

    /// X ← D⁻¹ X for every column (no checks).
    #[inline]
    fn solve_d_in_place<C: Dim, S: StorageMut<f64, Dyn, C>>(&self, x: &mut Matrix<f64, Dyn, C, S>) {
        for c in 0..x.ncols() {
            for i in 0..x.nrows() {
                x[(i, c)] /= self.packed[(i, i)];
            }
        }
    }

    /// L X = Y for every column, from the base to the leaves (no checks).
    #[inline]
    pub(crate) fn solve_l_in_place<C: Dim, S: StorageMut<f64, Dyn, C>>(
        &self,
        model: &Model,
        x: &mut Matrix<f64, Dyn, C, S>,
    ) {
        let h = &self.packed;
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

    /// The half solve Y = L⁻ᵀ Jᵀ on the row layout of [`crate::operational::TaskDynamics`]:
    /// `rows[k]` holds row k of Jᵀ (column k of J, padded to 6) on entry and row k of Y on
    /// return. Lᵀ Y = Jᵀ from the leaves to the base; every step is one fixed-size axpy.
    #[inline]
    pub(crate) fn solve_lt_rows(&self, model: &Model, rows: &mut [Vector6<f64>]) {
        let n = model.dof();
        let l = self.packed.as_slice(); // L_ka at l[a n + k]
        for k in (0..n).rev() {
            let yk = rows[k];
            let support = model.support(k);
            for &a in &support[..support.len() - 1] {
                rows[a].axpy(-l[a * n + k], &yk, 1.0);
            }
        }
    }

    /// J A⁻¹ Jᵀ = Yᵀ D⁻¹ Y (Y = L⁻ᵀ Jᵀ, eq. 5.1) on the row layout of [`Self::solve_lt_rows`]:
    /// `rows[k]` holds column k of J (padded to 6) on entry and row k of W = D⁻¹ Y on return
    /// (so that [`Self::solve_l_rows`] then gives A⁻¹ Jᵀ). The padding rows and columns of the
    /// result are zero. A⁻¹ is never formed.
    #[inline]
    pub(crate) fn inverse_inertia_rows(
        &self,
        model: &Model,
        rows: &mut [Vector6<f64>],
    ) -> nalgebra::Matrix6<f64> {
        self.solve_lt_rows(model, rows);
        let mut out = nalgebra::Matrix6::zeros();
        for (k, y) in rows.iter_mut().enumerate() {
            let w = *y / self.diagonal(k);
            out.ger(1.0, y, &w, 1.0);
            *y = w;
        }
        out
    }

    /// The second half solve X = L⁻¹ W on the same row layout: `rows[k]` holds row k of W on
    /// entry and row k of X on return. L X = W from the base to the leaves.
    #[inline]
    pub(crate) fn solve_l_rows(&self, model: &Model, rows: &mut [Vector6<f64>]) {
        let n = model.dof();
        let l = self.packed.as_slice();
        for k in 0..n {
            let support = model.support(k);
            let mut x = rows[k];
            for &a in &support[..support.len() - 1] {
                x.axpy(-l[a * n + k], &rows[a], 1.0);
            }
            rows[k] = x;
        }
    }

    /// x ← A x = Lᵀ D L x (no checks).
    #[inline]
    pub(crate) fn multiply_in_place(&self, model: &Model, x: &mut [f64]) {
        let h = &self.packed;
        let n = model.dof();
        // y = L x, from the leaves down: (L x)_i uses x_j of ancestors j < i, not yet overwritten.
        for i in (0..n).rev() {
            let mut acc = x[i];
            let mut j = model.parents[i];
            while let Some(jj) = j {
                acc += h[(i, jj)] * x[jj];
                j = model.parents[jj];
            }
            x[i] = acc;
        }
        // y ← D y.
        for (i, xi) in x.iter_mut().enumerate() {
            *xi *= h[(i, i)];
        }
        // y ← Lᵀ y, scattering each entry to its ancestors from the base up: x_i still holds
        // y_i when visited, since only its descendants (larger indices, visited later) add to it.
        for i in 0..n {
            let xi = x[i];
            let mut j = model.parents[i];
            while let Some(jj) = j {
                x[jj] += h[(i, jj)] * xi;
                j = model.parents[jj];
            }
        }
    }
}

/// Factors `data.joint_space.mass_matrix` (computed by [`crate::dynamics::mass_matrix`]) into
/// `data.joint_space.ltdl`. Fails with [`OscError::SingularMatrix`] when a pivot is not
/// positive.
pub fn ltdl_factor(model: &Model, data: &mut Data) -> Result<()> {
    model.check_data(data)?;
    let js = &mut data.joint_space;
    js.ltdl.factor(model, &js.mass_matrix)
}

/// Solves A x = b in place (`x` holds b on entry) with the factor in `data.joint_space.ltdl`.
pub fn ltdl_solve(model: &Model, data: &Data, x: &mut [f64]) -> Result<()> {
    model.check_data(data)?;
    check_vector("b", x, model.dof())?;
    let mut v = nalgebra::DVectorViewMut::from_slice(x, model.dof());
    data.joint_space.ltdl.solve_in_place(model, &mut v);
    Ok(())
}

/// Solves A X = B in place for every column of `x` (n rows): X = A⁻¹ B, e.g. A⁻¹ Jᵀ.
pub fn ltdl_solve_columns<C: Dim, S: StorageMut<f64, Dyn, C>>(
    model: &Model,
    data: &Data,
    x: &mut Matrix<f64, Dyn, C, S>,
) -> Result<()> {
    check_rows(model, data, x.nrows())?;
    data.joint_space.ltdl.solve_in_place(model, x);
    Ok(())
}

/// X ← L⁻ᵀ X for every column (the first half of a solve).
pub fn ltdl_solve_lt_columns<C: Dim, S: StorageMut<f64, Dyn, C>>(
    model: &Model,
    data: &Data,
    x: &mut Matrix<f64, Dyn, C, S>,
) -> Result<()> {
    check_rows(model, data, x.nrows())?;
    data.joint_space.ltdl.solve_lt_in_place(model, x);
    Ok(())
}

/// X ← L⁻¹ X for every column (the second half of a solve).
pub fn ltdl_solve_l_columns<C: Dim, S: StorageMut<f64, Dyn, C>>(
    model: &Model,
    data: &Data,
    x: &mut Matrix<f64, Dyn, C, S>,
) -> Result<()> {
    check_rows(model, data, x.nrows())?;
    data.joint_space.ltdl.solve_l_in_place(model, x);
    Ok(())
}

/// `out` = A v = Lᵀ D L v with the factor in `data.joint_space.ltdl`, in O(n · depth)
/// operations and without allocating (A itself is not read).
pub fn mass_matrix_product(model: &Model, data: &Data, v: &[f64], out: &mut [f64]) -> Result<()> {
    model.check_data(data)?;
    check_vector("v", v, model.dof())?;
    check_len("out", out, model.dof())?;
    out.copy_from_slice(v);
    data.joint_space.ltdl.multiply_in_place(model, out);
    Ok(())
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

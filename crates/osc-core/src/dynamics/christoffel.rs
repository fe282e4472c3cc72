//! Christoffel symbols and the matrix forms of the centrifugal and Coriolis vector b(q, q̇).
//!
//! With a_ijk = ∂a_ij/∂q_k (from [`super::mass_matrix_derivative`]), the Christoffel symbols of
//! the first kind are b_i,jk = ½ (a_ijk + a_ikj − a_jki) (eq. 3.15, 4.15), and
//!
//! b_i(q, q̇) = Σ_j Σ_k b_i,jk q̇_j q̇_k,
//!
//! which the notes write in three ways. The names say which matrix is meant: a
//! `…_coefficients` matrix depends on q only and multiplies a vector of velocity products; the
//! `coriolis_matrix` C(q, q̇) depends on q̇ too and multiplies q̇.
//! * b = B(q)[q̇q̇] + C(q)[q̇²] (eq. 3.16), with B the n × n(n−1)/2 matrix of the Coriolis
//!   coefficients of eq. 3.17 ([`coriolis_coefficients`]) times the products q̇_j q̇_k, j < k,
//!   of eq. 3.20 ([`velocity_products`]), and C the n × n matrix of the centrifugal
//!   coefficients of eq. 3.18 ([`centrifugal_coefficients`]) times the squares of eq. 3.19
//!   ([`velocity_squares`]);
//! * b = B(q)[q̇q̇] (eq. 4.12) with the n × n(n+1)/2 matrix of eq. 4.13 that holds both kinds of
//!   coefficients ([`coriolis_centrifugal_coefficients`]) times the products q̇_j q̇_k, j ≤ k, of
//!   eq. 4.14 ([`velocity_products_full`]);
//! * b = C(q, q̇) q̇ with C_ij = Σ_k b_i,jk q̇_k ([`coriolis_matrix`]), the factorisation for
//!   which Ȧ − 2C(q, q̇) is skew-symmetric.
//!
//! Indices are 0-based: the notes' b_1,12 is `symbol(0, 0, 1)`. All functions write into a
//! preallocated [`ChristoffelWorkspace`] and caller-provided outputs and do not allocate.
//! Computing the symbols costs O(n⁴) for a chain; this is the analysis form of b, the recursive
//! Newton–Euler algorithm ([`crate::dynamics::coriolis_centrifugal`]) is the O(n) one.

use nalgebra::DMatrix;

use super::mass_matrix_derivative::MassMatrixDerivativeWorkspace;
use crate::error::{check_finite, check_len, check_output_shape, check_vector};
use crate::{Data, Model, OscError, Result};

/// Preallocated buffers for the Christoffel symbols and the ∂A/∂q they are built from (n³
/// numbers each, plus the Jacobian derivatives of a [`MassMatrixDerivativeWorkspace`]).
///
/// Create it once per model with [`ChristoffelWorkspace::new`]; [`christoffel_symbols`] and the
/// functions built on it overwrite it on every call.
#[derive(Debug, Clone)]
pub struct ChristoffelWorkspace {
    /// ∂A/∂q_k and its scratch.
    derivatives: MassMatrixDerivativeWorkspace,
    /// b_i,jk at index (i n + j) n + k.
    symbols: Vec<f64>,
}

impl ChristoffelWorkspace {
    /// A workspace sized for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.dof();
        Self {
            derivatives: MassMatrixDerivativeWorkspace::new(model),
            symbols: vec![0.0; n * n * n],
        }
    }

    /// Number of degrees of freedom this workspace was sized for.
    pub fn dof(&self) -> usize {
        self.derivatives.dof()
    }

    /// The Christoffel symbol b_i,jk (eq. 3.15, 0-based indices) of the last
    /// [`christoffel_symbols`] call (or of a function that calls it). b_i,jk = b_i,kj.
    pub fn symbol(&self, i: usize, j: usize, k: usize) -> Result<f64> {
        let n = self.dof();
        for index in [i, j, k] {
            if index >= n {
                return Err(OscError::IndexOutOfRange {
                    kind: "Christoffel symbol",
                    index,
                    len: n,
                });
            }
        }
        Ok(self.symbols[(i * n + j) * n + k])
    }

    /// All symbols of the last computation, b_i,jk at index (i n + j) n + k.
    pub fn symbols(&self) -> &[f64] {
        &self.symbols
    }

    /// ∂A/∂q_k (0-based k) of the last computation of the symbols (or of a function that
    /// computes them).
    pub fn mass_matrix_derivative(&self, k: usize) -> Result<&DMatrix<f64>> {
        self.derivatives.mass_matrix_derivative(k)
    }

    /// b_i,jk = ½ (a_ijk + a_ikj − a_jki) (eq. 3.15) from the ∂A/∂q_k of `derivatives`.
    fn update_symbols(&mut self) {
        let n = self.dof();
        let da = self.derivatives.mass_matrix_derivatives();
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    self.symbols[(i * n + j) * n + k] =
                        0.5 * (da[k][(i, j)] + da[j][(i, k)] - da[i][(j, k)]);
                }
            }
        }
    }

    #[inline]
    fn b(&self, i: usize, j: usize, k: usize) -> f64 {
        let n = self.dof();
        self.symbols[(i * n + j) * n + k]
    }
}

/// Computes every Christoffel symbol b_i,jk = ½ (a_ijk + a_ikj − a_jki) at q (eq. 3.15), with
/// a_ijk = ∂a_ij/∂q_k, into `workspace` (read them with [`ChristoffelWorkspace::symbol`]); the
/// ∂A/∂q_k are left there as well. No allocation.
///
/// Errors: [`OscError::WorkspaceMismatch`] when `data` or `workspace` belongs to a model of
/// another size, [`OscError::DimensionMismatch`] / [`OscError::NonFinite`] for a bad `q`.
pub fn christoffel_symbols(
    model: &Model,
    data: &mut Data,
    workspace: &mut ChristoffelWorkspace,
    q: &[f64],
) -> Result<()> {
    workspace.derivatives.update(model, data, q)?;
    workspace.update_symbols();
    Ok(())
}

/// Number of distinct products q̇_j q̇_k with j < k: n(n−1)/2, the length of [q̇q̇] in eq. 3.20
/// and the number of columns of B in eq. 3.17.
pub fn coriolis_pair_count(n: usize) -> usize {
    n * n.saturating_sub(1) / 2
}

/// Number of products q̇_j q̇_k with j ≤ k: n(n+1)/2, the length of [q̇q̇] in eq. 4.14 and the
/// number of columns of B in eq. 4.13.
pub fn velocity_product_count(n: usize) -> usize {
    n * (n + 1) / 2
}

/// The matrix B(q) of the Coriolis coefficients, eq. 3.17 (n × n(n−1)/2): column (j, k), j < k,
/// holds 2 b_i,jk, in the order of eq. 3.20 (12, 13, …, 1n, 23, …, (n−1)n). Written to `out`;
/// the symbols are recomputed at q into `workspace`.
///
/// Errors as [`christoffel_symbols`], plus [`OscError::DimensionMismatch`] for the shape of
/// `out`.
pub fn coriolis_coefficients(
    model: &Model,
    data: &mut Data,
    workspace: &mut ChristoffelWorkspace,
    q: &[f64],
    out: &mut DMatrix<f64>,
) -> Result<()> {
    let n = model.dof();
    check_output_shape(out, n, coriolis_pair_count(n))?;
    christoffel_symbols(model, data, workspace, q)?;
    for i in 0..n {
        let mut column = 0;
        for j in 0..n {
            for k in j + 1..n {
                out[(i, column)] = 2.0 * workspace.b(i, j, k);
                column += 1;
            }
        }
    }
    Ok(())
}

/// The matrix C(q) of the centrifugal coefficients, eq. 3.18 (n × n): C_ij = b_i,jj. Written to `out`; the
/// symbols are recomputed at q into `workspace`.
///
/// Errors as [`christoffel_symbols`], plus [`OscError::DimensionMismatch`] for the shape of
/// `out`.
pub fn centrifugal_coefficients(
    model: &Model,
    data: &mut Data,
    workspace: &mut ChristoffelWorkspace,
    q: &[f64],
    out: &mut DMatrix<f64>,
) -> Result<()> {
    let n = model.dof();
    check_output_shape(out, n, n)?;
    christoffel_symbols(model, data, workspace, q)?;
    for i in 0..n {
        for j in 0..n {
            out[(i, j)] = workspace.b(i, j, j);
        }
    }
    Ok(())
}

/// The matrix B(q) of the centrifugal and Coriolis coefficients, eq. 4.13 (n × n(n+1)/2), for
/// which b = B(q)[q̇q̇] (eq. 4.12) with the products of eq. 4.14: column (j, k), j ≤ k, in the
/// order 11, 12, …, 1n, 22, 23, …, nn, holds b_i,jj when j = k and 2 b_i,jk when j < k.
/// Written to `out`; the symbols are recomputed at q into `workspace`.
///
/// Errors as [`christoffel_symbols`], plus [`OscError::DimensionMismatch`] for the shape of
/// `out`.
pub fn coriolis_centrifugal_coefficients(
    model: &Model,
    data: &mut Data,
    workspace: &mut ChristoffelWorkspace,
    q: &[f64],
    out: &mut DMatrix<f64>,
) -> Result<()> {
    let n = model.dof();
    check_output_shape(out, n, velocity_product_count(n))?;
    christoffel_symbols(model, data, workspace, q)?;
    for i in 0..n {
        let mut column = 0;
        for j in 0..n {
            out[(i, column)] = workspace.b(i, j, j);
            column += 1;
            for k in j + 1..n {
                out[(i, column)] = 2.0 * workspace.b(i, j, k);
                column += 1;
            }
        }
    }
    Ok(())
}

/// The velocity-dependent matrix C(q, q̇) with C_ij = Σ_k b_i,jk q̇_k (eq. 3.15), so that
/// b(q, q̇) = C(q, q̇) q̇ and Ȧ − 2 C(q, q̇) is skew-symmetric. Written to `out` (n × n); the
/// symbols are recomputed at q into `workspace`.
///
/// Errors as [`christoffel_symbols`], plus a bad `qd` and [`OscError::DimensionMismatch`] for
/// the shape of `out`.
pub fn coriolis_matrix(
    model: &Model,
    data: &mut Data,
    workspace: &mut ChristoffelWorkspace,
    q: &[f64],
    qd: &[f64],
    out: &mut DMatrix<f64>,
) -> Result<()> {
    let n = model.dof();
    check_vector("qd", qd, n)?;
    check_output_shape(out, n, n)?;
    christoffel_symbols(model, data, workspace, q)?;
    for i in 0..n {
        for j in 0..n {
            out[(i, j)] = (0..n).map(|k| workspace.b(i, j, k) * qd[k]).sum();
        }
    }
    Ok(())
}

/// [q̇q̇] of eq. 3.20: q̇_j q̇_k for j < k in the order 12, 13, …, 1n, 23, …, (n−1)n, written
/// to `out` (length n(n−1)/2 with n = `qd.len()`).
pub fn velocity_products(qd: &[f64], out: &mut [f64]) -> Result<()> {
    check_finite("qd", qd)?;
    let n = qd.len();
    check_len("out", out, coriolis_pair_count(n))?;
    let mut index = 0;
    for j in 0..n {
        for k in j + 1..n {
            out[index] = qd[j] * qd[k];
            index += 1;
        }
    }
    Ok(())
}

/// [q̇²] of eq. 3.19: (q̇_1², …, q̇_n²), written to `out` (length n = `qd.len()`).
pub fn velocity_squares(qd: &[f64], out: &mut [f64]) -> Result<()> {
    check_finite("qd", qd)?;
    check_len("out", out, qd.len())?;
    for (o, v) in out.iter_mut().zip(qd) {
        *o = v * v;
    }
    Ok(())
}

/// [q̇q̇] of eq. 4.14: q̇_j q̇_k for j ≤ k in the order 11, 12, …, 1n, 22, …, nn, written to
/// `out` (length n(n+1)/2 with n = `qd.len()`).
pub fn velocity_products_full(qd: &[f64], out: &mut [f64]) -> Result<()> {
    check_finite("qd", qd)?;
    let n = qd.len();
    check_len("out", out, velocity_product_count(n))?;
    let mut index = 0;
    for j in 0..n {
        for k in j..n {
            out[index] = qd[j] * qd[k];
            index += 1;
        }
    }
    Ok(())
}

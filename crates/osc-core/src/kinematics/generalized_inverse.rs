//! §2.2 of the notes: the matrix algebra of δx = J δq (eq. 2.31, 3.1) for any m × n matrix J.
//!
//! * [`singular_values`], [`rank`]: the rank of J (for the end-effector mobility rank J0 of
//!   §2.1.1 see [`crate::kinematics::mobility()`]).
//! * [`is_consistent`]: Theorem 1, rank J = rank (J | δx) (eq. 2.34).
//! * [`pseudo_inverse`] (Moore–Penrose, any rank, by SVD), [`right_pseudo_inverse`]
//!   (Jᵀ(JJᵀ)⁻¹ by Cholesky, full row rank) and [`damped_pseudo_inverse`]
//!   (Jᵀ(JJᵀ + λ²I)⁻¹, the regularised fallback).
//! * [`null_space_projector`] I − J#J and [`general_solution`]
//!   δq = J#δx + (I − J#J)δq0 (eq. 2.46, 3.3).
//!
//! Their use on the basic Jacobian of a frame is elsewhere: the resolved motion-rate step in
//! [`crate::kinematics::resolved_rate`], iterative inverse kinematics in
//! [`crate::kinematics::inverse_kinematics`](mod@crate::kinematics::inverse_kinematics).
//!
//! Matrices are dynamically sized. Inputs are anything that converts into a [`DMatrixView`]
//! (`&DMatrix<f64>`, `&Matrix6xX<f64>`, `&j.rows(0, 2)`, …); outputs go into matrices and slices
//! the caller allocates once. The SVD and Cholesky factorisations run in place in a
//! [`GeneralizedInverseWorkspace`] sized (m, n) once (faer's low-level routines on a `MemBuffer`),
//! so **no function of this module allocates after its workspace has been created**.
//!
//! Cost, for a 6 × 7 Jacobian: an SVD ([`pseudo_inverse`], [`rank`], [`is_consistent`]) is several
//! times more expensive than a Cholesky solve ([`right_pseudo_inverse`],
//! [`damped_pseudo_inverse`]); prefer the latter in a servo loop when the rank is known.

use faer::diag::DiagMut;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt;
use faer::linalg::svd::{self, ComputeSvdVectors};
use faer::{MatMut, MatRef, Par};
use nalgebra::{DMatrix, DMatrixView, DVectorView, DVectorViewMut};

use crate::error::{check_len, check_vector};
use crate::{OscError, Result};

/// Default relative rank tolerance: singular values σ_i ≤ 1e-10 · σ_max count as zero.
pub const DEFAULT_RANK_TOLERANCE: f64 = 1e-10;

/// [`right_pseudo_inverse`] reports JJᵀ as singular when a Cholesky pivot is below this fraction
/// of the largest diagonal entry of JJᵀ (roughly σ_min/σ_max < 1e-6).
pub const RIGHT_INVERSE_PIVOT_TOLERANCE: f64 = 1e-12;

/// Preallocated storage for the factorisations of an m × n matrix J.
///
/// Holds the thin SVD J = U Σ Vᵀ of the last [`pseudo_inverse`] call, the Gram matrix JJᵀ and
/// its Cholesky factor, the augmented matrix (J | δx) of [`is_consistent`] and the faer scratch
/// memory. Create it once, off the control loop, with [`GeneralizedInverseWorkspace::new`].
pub struct GeneralizedInverseWorkspace {
    rows: usize,
    cols: usize,
    /// σ_1 ≥ σ_2 ≥ … ≥ σ_k, k = min(m, n).
    singular_values: Vec<f64>,
    /// Left singular vectors, m × k.
    u: DMatrix<f64>,
    /// Right singular vectors, n × k.
    v: DMatrix<f64>,
    /// (J | δx), m × (n + 1).
    augmented: DMatrix<f64>,
    /// Singular values of (J | δx), min(m, n + 1).
    augmented_singular_values: Vec<f64>,
    /// JJᵀ (+ λ²I) and then its Cholesky factor L (lower triangle), m × m.
    gram: DMatrix<f64>,
    /// Right-hand side J of (JJᵀ) X = J, m × n.
    rhs: DMatrix<f64>,
    /// faer scratch memory.
    buffer: MemBuffer,
}

impl std::fmt::Debug for GeneralizedInverseWorkspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GeneralizedInverseWorkspace")
            .field("rows", &self.rows)
            .field("cols", &self.cols)
            .field("singular_values", &self.singular_values)
            .finish_non_exhaustive()
    }
}

impl GeneralizedInverseWorkspace {
    /// A workspace for m × n matrices (allocates; call once).
    pub fn new(rows: usize, cols: usize) -> Self {
        let k = rows.min(cols);
        let par = Par::Seq;
        let req = StackReq::any_of(&[
            svd::svd_scratch::<f64>(
                rows,
                cols,
                ComputeSvdVectors::Thin,
                ComputeSvdVectors::Thin,
                par,
                Default::default(),
            ),
            svd::svd_scratch::<f64>(
                rows,
                cols,
                ComputeSvdVectors::No,
                ComputeSvdVectors::No,
                par,
                Default::default(),
            ),
            svd::svd_scratch::<f64>(
                rows,
                cols + 1,
                ComputeSvdVectors::No,
                ComputeSvdVectors::No,
                par,
                Default::default(),
            ),
            llt::factor::cholesky_in_place_scratch::<f64>(rows, par, Default::default()),
            llt::solve::solve_in_place_scratch::<f64>(rows, cols, par),
        ]);
        Self {
            rows,
            cols,
            singular_values: vec![0.0; k],
            u: DMatrix::zeros(rows, k),
            v: DMatrix::zeros(cols, k),
            augmented: DMatrix::zeros(rows, cols + 1),
            augmented_singular_values: vec![0.0; rows.min(cols + 1)],
            gram: DMatrix::zeros(rows, rows),
            rhs: DMatrix::zeros(rows, cols),
            buffer: MemBuffer::new(req),
        }
    }

    /// Number of rows m of the matrices this workspace was sized for.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns n of the matrices this workspace was sized for.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// The singular values σ_1 ≥ … ≥ σ_k of the last SVD ([`singular_values`], [`rank`],
    /// [`pseudo_inverse`]).
    pub fn last_singular_values(&self) -> &[f64] {
        &self.singular_values
    }

    /// The thin SVD factors (U, V) of the last [`pseudo_inverse`] call: J = U diag(σ) Vᵀ.
    pub fn last_singular_vectors(&self) -> (&DMatrix<f64>, &DMatrix<f64>) {
        (&self.u, &self.v)
    }

    fn check_input(&self, j: &DMatrixView<'_, f64>) -> Result<()> {
        check_shape("J", j.nrows(), j.ncols(), self.rows, self.cols)?;
        check_matrix_finite("J", j)
    }
}

/// The singular values σ_1 ≥ … ≥ σ_k (k = min(m, n)) of the m × n matrix `j`.
///
/// Errors: [`OscError::DimensionMismatch`] if `j` is not the workspace size,
/// [`OscError::NonFinite`], [`OscError::NoConvergence`] if the SVD iteration fails.
pub fn singular_values<'a, 'w>(
    j: impl Into<DMatrixView<'a, f64>>,
    ws: &'w mut GeneralizedInverseWorkspace,
) -> Result<&'w [f64]> {
    let j = j.into();
    ws.check_input(&j)?;
    svd_values(&j, ws)?;
    Ok(&ws.singular_values)
}

/// The numerical rank of `j`: the number of singular values σ_i > `tol` · σ_max.
///
/// `tol` is relative (0 ≤ tol < 1, e.g. [`DEFAULT_RANK_TOLERANCE`]); a zero matrix has rank 0.
///
/// Errors: as [`singular_values`], and [`OscError::InvalidArgument`] for a bad `tol`.
pub fn rank<'a>(
    j: impl Into<DMatrixView<'a, f64>>,
    tol: f64,
    ws: &mut GeneralizedInverseWorkspace,
) -> Result<usize> {
    check_tolerance(tol)?;
    let j = j.into();
    ws.check_input(&j)?;
    svd_values(&j, ws)?;
    Ok(count_above(
        &ws.singular_values,
        threshold(&ws.singular_values, tol),
    ))
}

/// Theorem 1 (eq. 2.34): δx = J δq has a solution if and only if rank J = rank (J | δx).
///
/// Both ranks are counted with the same absolute threshold `tol` · σ_max(J), after scaling δx
/// to the length σ_max(J) (scaling a column does not change the rank of (J | δx), and it makes
/// the test independent of the size of δx). By the interlacing of singular values rank (J | δx)
/// ≥ rank J always; the system is reported consistent when they are equal, i.e. when the part of
/// δx/‖δx‖ outside the range of J is of the order of `tol` or smaller. δx = 0 is always
/// consistent; for J = 0 only δx = 0 is.
///
/// Errors: as [`rank`], and [`OscError::DimensionMismatch`] if `dx` does not have m entries.
pub fn is_consistent<'a>(
    j: impl Into<DMatrixView<'a, f64>>,
    dx: &[f64],
    tol: f64,
    ws: &mut GeneralizedInverseWorkspace,
) -> Result<bool> {
    check_tolerance(tol)?;
    let j = j.into();
    ws.check_input(&j)?;
    check_vector("dx", dx, ws.rows)?;
    let dx_norm = dx.iter().map(|v| v * v).sum::<f64>().sqrt();
    if dx_norm == 0.0 {
        return Ok(true);
    }
    svd_values(&j, ws)?;
    let sigma_max = ws.singular_values.first().copied().unwrap_or(0.0);
    if sigma_max == 0.0 {
        return Ok(false);
    }
    let absolute = tol * sigma_max;
    let rank_j = count_above(&ws.singular_values, absolute);

    let n = ws.cols;
    ws.augmented.columns_mut(0, n).copy_from(&j);
    let scale = sigma_max / dx_norm;
    for (a, d) in ws.augmented.column_mut(n).iter_mut().zip(dx) {
        *a = d * scale;
    }
    {
        let a = faer_ref(&ws.augmented.as_view());
        let s = DiagMut::from_slice_mut(&mut ws.augmented_singular_values);
        let stack = MemStack::new(&mut ws.buffer);
        svd::svd(a, s, None, None, Par::Seq, stack, Default::default())
            .map_err(|_| svd_failure())?;
    }
    let rank_augmented = count_above(&ws.augmented_singular_values, absolute);
    Ok(rank_j == rank_augmented)
}

/// The Moore–Penrose pseudo-inverse J⁺ (n × m) of the m × n matrix `j`, for any rank, written to
/// `out`: with the thin SVD J = U Σ Vᵀ, J⁺ = Σ_{σ_i > tol·σ_max} v_i u_iᵀ / σ_i. Returns the rank
/// used. J⁺ satisfies the four Penrose conditions J J⁺ J = J, J⁺ J J⁺ = J⁺, (J J⁺)ᵀ = J J⁺,
/// (J⁺ J)ᵀ = J⁺ J, and J⁺δx is the least-squares solution of δx = J δq of least norm (for a full
/// row rank J it is the right inverse Jᵀ(JJᵀ)⁻¹ of §2.2.4).
///
/// The SVD factors stay in the workspace ([`GeneralizedInverseWorkspace::last_singular_vectors`]).
///
/// Errors: as [`rank`], and [`OscError::DimensionMismatch`] if `out` is not n × m.
pub fn pseudo_inverse<'a>(
    j: impl Into<DMatrixView<'a, f64>>,
    tol: f64,
    out: &mut DMatrix<f64>,
    ws: &mut GeneralizedInverseWorkspace,
) -> Result<usize> {
    check_tolerance(tol)?;
    let j = j.into();
    ws.check_input(&j)?;
    check_shape("out", out.nrows(), out.ncols(), ws.cols, ws.rows)?;
    {
        let a = faer_ref(&j);
        let s = DiagMut::from_slice_mut(&mut ws.singular_values);
        let u = faer_mut(&mut ws.u);
        let v = faer_mut(&mut ws.v);
        let stack = MemStack::new(&mut ws.buffer);
        svd::svd(a, s, Some(u), Some(v), Par::Seq, stack, Default::default())
            .map_err(|_| svd_failure())?;
    }
    let r = count_above(&ws.singular_values, threshold(&ws.singular_values, tol));
    out.fill(0.0);
    for i in 0..r {
        out.ger(
            1.0 / ws.singular_values[i],
            &ws.v.column(i),
            &ws.u.column(i),
            1.0,
        );
    }
    Ok(r)
}

/// The right inverse J⁺ = Jᵀ(JJᵀ)⁻¹ of a full-row-rank m × n matrix (§2.2.4, Example 4),
/// written to `out` (n × m), by a Cholesky factorisation of JJᵀ: the fast path when rank J = m
/// is known (no SVD). Equal to the Moore–Penrose [`pseudo_inverse`] in that case.
///
/// Errors: [`OscError::SingularMatrix`] when JJᵀ is singular or nearly so (a Cholesky pivot
/// below [`RIGHT_INVERSE_PIVOT_TOLERANCE`] times the largest diagonal entry of JJᵀ): J has lost
/// row rank — use [`pseudo_inverse`] or [`damped_pseudo_inverse`] there. Also
/// [`OscError::DimensionMismatch`], [`OscError::NonFinite`].
pub fn right_pseudo_inverse<'a>(
    j: impl Into<DMatrixView<'a, f64>>,
    out: &mut DMatrix<f64>,
    ws: &mut GeneralizedInverseWorkspace,
) -> Result<()> {
    let j = j.into();
    ws.check_input(&j)?;
    check_shape("out", out.nrows(), out.ncols(), ws.cols, ws.rows)?;
    gram_into(&j, &mut ws.gram);
    cholesky_solve_transposed(&j, ws, true, out)
}

/// The damped least-squares inverse J^λ = Jᵀ(JJᵀ + λ²I)⁻¹ (n × m), written to `out`.
///
/// The regularised fallback near singular configurations: J^λ δx minimises
/// ‖J δq − δx‖² + λ²‖δq‖², so joint motions stay bounded (by ‖δx‖/(2λ)) where J loses rank, at
/// the price of a tracking error in the nearly singular directions. For λ = 0 it is
/// [`right_pseudo_inverse`] (with its error at singular J). J^λ is not a generalized inverse
/// (J J^λ J ≠ J for λ > 0), so I − J^λ J is not a null-space projector.
///
/// Errors: [`OscError::InvalidArgument`] for a negative or non-finite λ, and as
/// [`right_pseudo_inverse`].
pub fn damped_pseudo_inverse<'a>(
    j: impl Into<DMatrixView<'a, f64>>,
    lambda: f64,
    out: &mut DMatrix<f64>,
    ws: &mut GeneralizedInverseWorkspace,
) -> Result<()> {
    if !lambda.is_finite() || lambda < 0.0 {
        return Err(OscError::InvalidArgument {
            argument: "lambda",
            reason: format!("the damping factor must be finite and ≥ 0, got {lambda}"),
        });
    }
    let j = j.into();
    ws.check_input(&j)?;
    check_shape("out", out.nrows(), out.ncols(), ws.cols, ws.rows)?;
    gram_into(&j, &mut ws.gram);
    for i in 0..ws.rows {
        ws.gram[(i, i)] += lambda * lambda;
    }
    cholesky_solve_transposed(&j, ws, lambda == 0.0, out)
}

/// The null-space projector N = I − J#J (eq. 2.46, 3.3), written to `out` (n × n).
///
/// For a generalized inverse J# (J J# J = J) every N δq0 is in the null space of J:
/// J N = J − J J# J = 0. With the Moore–Penrose J⁺, N is the orthogonal projector onto N(J)
/// (symmetric and idempotent). No allocation, no workspace.
///
/// Errors: [`OscError::DimensionMismatch`] unless `j` is m × n, `j_sharp` n × m and `out` n × n;
/// [`OscError::NonFinite`].
pub fn null_space_projector<'a, 'b>(
    j: impl Into<DMatrixView<'a, f64>>,
    j_sharp: impl Into<DMatrixView<'b, f64>>,
    out: &mut DMatrix<f64>,
) -> Result<()> {
    let j = j.into();
    let j_sharp = j_sharp.into();
    let (m, n) = j.shape();
    check_shape("J#", j_sharp.nrows(), j_sharp.ncols(), n, m)?;
    check_shape("out", out.nrows(), out.ncols(), n, n)?;
    check_matrix_finite("J", &j)?;
    check_matrix_finite("J#", &j_sharp)?;
    // Column by column (gemv): nalgebra's dynamic gemm allocates packing buffers.
    for (k, j_k) in j.column_iter().enumerate() {
        let mut column = out.column_mut(k);
        column.gemv(-1.0, &j_sharp, &j_k, 0.0);
        column[k] += 1.0;
    }
    Ok(())
}

/// The general solution δq = J#δx + N δq0 of δx = J δq (eq. 2.46, 3.3), with N = I − J#J from
/// [`null_space_projector`] and an arbitrary δq0, written to `out` (length n). No allocation.
///
/// Errors: [`OscError::DimensionMismatch`] unless `j_sharp` is n × m, `projector` n × n, `dx` of
/// length m and `dq0`, `out` of length n; [`OscError::NonFinite`].
pub fn general_solution<'a, 'b>(
    j_sharp: impl Into<DMatrixView<'a, f64>>,
    projector: impl Into<DMatrixView<'b, f64>>,
    dx: &[f64],
    dq0: &[f64],
    out: &mut [f64],
) -> Result<()> {
    let j_sharp = j_sharp.into();
    let projector = projector.into();
    let (n, m) = j_sharp.shape();
    check_shape("projector", projector.nrows(), projector.ncols(), n, n)?;
    check_matrix_finite("J#", &j_sharp)?;
    check_matrix_finite("projector", &projector)?;
    check_vector("dx", dx, m)?;
    check_vector("dq0", dq0, n)?;
    check_len("out", out, n)?;
    let mut result = DVectorViewMut::from_slice(out, n);
    result.gemv(1.0, &j_sharp, &DVectorView::from_slice(dx, m), 0.0);
    result.gemv(1.0, &projector, &DVectorView::from_slice(dq0, n), 1.0);
    Ok(())
}

/// JJᵀ into `gram` (m × m) as a sum of outer products of the columns of J (no transpose formed).
fn gram_into(j: &DMatrixView<'_, f64>, gram: &mut DMatrix<f64>) {
    gram.fill(0.0);
    for col in j.column_iter() {
        gram.ger(1.0, &col, &col, 1.0);
    }
}

/// Factors `ws.gram` = L Lᵀ in place, solves (L Lᵀ) X = J and writes Xᵀ = Jᵀ (L Lᵀ)⁻¹ to `out`.
fn cholesky_solve_transposed(
    j: &DMatrixView<'_, f64>,
    ws: &mut GeneralizedInverseWorkspace,
    check_pivots: bool,
    out: &mut DMatrix<f64>,
) -> Result<()> {
    let singular = OscError::SingularMatrix {
        what: "JJᵀ (the Jacobian has lost row rank)",
    };
    let largest_diagonal = (0..ws.rows).fold(0.0_f64, |m, i| m.max(ws.gram[(i, i)].abs()));
    {
        let stack = MemStack::new(&mut ws.buffer);
        let a = faer_mut(&mut ws.gram);
        llt::factor::cholesky_in_place(a, Default::default(), Par::Seq, stack, Default::default())
            .map_err(|_| singular.clone())?;
    }
    if check_pivots {
        let smallest_pivot = (0..ws.rows)
            .map(|i| ws.gram[(i, i)] * ws.gram[(i, i)])
            .fold(f64::INFINITY, f64::min);
        if !largest_diagonal.is_finite()
            || largest_diagonal <= 0.0
            || smallest_pivot <= RIGHT_INVERSE_PIVOT_TOLERANCE * largest_diagonal
        {
            return Err(singular);
        }
    }
    ws.rhs.copy_from(j);
    {
        let stack = MemStack::new(&mut ws.buffer);
        let l = faer_ref(&ws.gram.as_view());
        let rhs = faer_mut(&mut ws.rhs);
        llt::solve::solve_in_place(l, rhs, Par::Seq, stack);
    }
    out.tr_copy_from(&ws.rhs);
    Ok(())
}

/// Singular values only (no vectors) into `ws.singular_values`.
fn svd_values(j: &DMatrixView<'_, f64>, ws: &mut GeneralizedInverseWorkspace) -> Result<()> {
    let a = faer_ref(j);
    let s = DiagMut::from_slice_mut(&mut ws.singular_values);
    let stack = MemStack::new(&mut ws.buffer);
    svd::svd(a, s, None, None, Par::Seq, stack, Default::default()).map_err(|_| svd_failure())
}

fn svd_failure() -> OscError {
    OscError::NoConvergence {
        what: "singular value decomposition",
        iterations: 0,
        residual: f64::NAN,
    }
}

/// tol · σ_max for singular values sorted in decreasing order.
#[inline]
fn threshold(singular_values: &[f64], tol: f64) -> f64 {
    tol * singular_values.first().copied().unwrap_or(0.0)
}

/// Number of singular values strictly above `threshold` (a zero matrix has rank 0 for every
/// threshold ≥ 0).
#[inline]
fn count_above(singular_values: &[f64], threshold: f64) -> usize {
    singular_values.iter().filter(|&&s| s > threshold).count()
}

pub(super) fn check_tolerance(tol: f64) -> Result<()> {
    if !(0.0..1.0).contains(&tol) {
        return Err(OscError::InvalidArgument {
            argument: "tol",
            reason: format!("the relative rank tolerance must be in [0, 1), got {tol}"),
        });
    }
    Ok(())
}

fn check_shape(
    argument: &'static str,
    rows: usize,
    cols: usize,
    expected_rows: usize,
    expected_cols: usize,
) -> Result<()> {
    if rows != expected_rows {
        return Err(OscError::DimensionMismatch {
            argument: shape_name(argument, true),
            expected: expected_rows,
            actual: rows,
        });
    }
    if cols != expected_cols {
        return Err(OscError::DimensionMismatch {
            argument: shape_name(argument, false),
            expected: expected_cols,
            actual: cols,
        });
    }
    Ok(())
}

/// "`J` (rows)" style argument names for the error messages.
fn shape_name(argument: &'static str, rows: bool) -> &'static str {
    match (argument, rows) {
        ("J", true) => "J (rows)",
        ("J", false) => "J (columns)",
        ("J#", true) => "J# (rows)",
        ("J#", false) => "J# (columns)",
        ("out", true) => "out (rows)",
        ("out", false) => "out (columns)",
        ("projector", true) => "projector (rows)",
        ("projector", false) => "projector (columns)",
        (other, _) => other,
    }
}

fn check_matrix_finite(argument: &'static str, m: &DMatrixView<'_, f64>) -> Result<()> {
    match m.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(OscError::NonFinite { argument, index }),
        None => Ok(()),
    }
}

/// A faer view of a nalgebra view (column-major with unit row stride).
#[inline]
fn faer_ref<'a>(m: &DMatrixView<'a, f64>) -> MatRef<'a, f64> {
    let (rs, cs) = m.strides();
    // SAFETY: the nalgebra view guarantees that `nrows × ncols` elements at these strides are
    // valid for reads for the lifetime 'a of the view.
    unsafe { MatRef::from_raw_parts(m.as_ptr(), m.nrows(), m.ncols(), rs as isize, cs as isize) }
}

/// A faer mutable view of an owned nalgebra matrix (contiguous, column-major).
#[inline]
fn faer_mut(m: &mut DMatrix<f64>) -> MatMut<'_, f64> {
    let (r, c) = m.shape();
    MatMut::from_column_major_slice_mut(m.as_mut_slice(), r, c)
}

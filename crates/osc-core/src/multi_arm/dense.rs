//! The LU factorisation with partial pivoting of a small dense square matrix (the virtual
//! linkage's K × K member Gram matrix BᵀB, K ≤ 6), in preallocated storage: factor once per
//! update (n³/3 multiply-adds), then solve per right-hand side (n²) or form the inverse.

use nalgebra::DMatrix;

/// P A = L U, stored in place: U on and above the diagonal, L (unit diagonal) below it, the
/// row swaps in `pivots`. Built for one size; [`DenseLu::factor`] refactors without
/// allocation.
#[derive(Debug, Clone)]
pub(crate) struct DenseLu {
    /// Column-major n × n: the L and U factors after a successful [`DenseLu::factor`].
    lu: Vec<f64>,
    /// Row i was swapped with row `pivots[i]` at elimination step i.
    pivots: Vec<usize>,
    n: usize,
}

impl DenseLu {
    /// Storage for an n × n matrix.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            lu: vec![0.0; n * n],
            pivots: vec![0; n],
            n,
        }
    }

    /// Factors `a` (n × n). Returns false (the factor is then unusable) when `a` has a
    /// non-finite entry or a pivot falls below 1e-12 times its largest entry: singular to
    /// working precision.
    pub(crate) fn factor(&mut self, a: &DMatrix<f64>) -> bool {
        let n = self.n;
        debug_assert!(a.nrows() == n && a.ncols() == n);
        self.lu.copy_from_slice(a.as_slice());
        // On the slice: nalgebra's element iterator costs several times more here.
        let mut scale = 0.0f64;
        for v in &self.lu {
            if !v.is_finite() {
                return false;
            }
            scale = scale.max(v.abs());
        }
        if !(scale > 0.0) {
            return false;
        }
        let lu = &mut self.lu[..];
        for k in 0..n {
            let (mut pivot, mut best) = (k, 0.0f64);
            for r in k..n {
                let v = lu[k * n + r].abs();
                if v > best {
                    best = v;
                    pivot = r;
                }
            }
            if !(best > 1e-12 * scale) {
                return false;
            }
            self.pivots[k] = pivot;
            if pivot != k {
                for c in 0..n {
                    lu.swap(c * n + k, c * n + pivot);
                }
            }
            let d = 1.0 / lu[k * n + k];
            for r in k + 1..n {
                lu[k * n + r] *= d;
            }
            // Trailing update, column by column (contiguous in column-major storage).
            let (head, tail) = lu.split_at_mut((k + 1) * n);
            let l_col = &head[k * n + k + 1..k * n + n];
            for c in 0..n - k - 1 {
                let col = &mut tail[c * n..(c + 1) * n];
                let u = col[k];
                if u != 0.0 {
                    for (x, l) in col[k + 1..].iter_mut().zip(l_col) {
                        *x -= l * u;
                    }
                }
            }
        }
        true
    }

    /// x ← A⁻¹ x for the factored A (`x` of length n).
    pub(crate) fn solve_in_place(&self, x: &mut [f64]) {
        let n = self.n;
        debug_assert!(x.len() == n);
        let lu = &self.lu[..];
        for k in 0..n {
            x.swap(k, self.pivots[k]);
        }
        // L y = P b, column-oriented.
        for k in 0..n {
            let xk = x[k];
            if xk != 0.0 {
                for (xi, l) in x[k + 1..].iter_mut().zip(&lu[k * n + k + 1..k * n + n]) {
                    *xi -= l * xk;
                }
            }
        }
        // U x = y, column-oriented.
        for k in (0..n).rev() {
            x[k] /= lu[k * n + k];
            let xk = x[k];
            if xk != 0.0 {
                for (xi, u) in x[..k].iter_mut().zip(&lu[k * n..k * n + k]) {
                    *xi -= u * xk;
                }
            }
        }
    }

    /// `out` ← A⁻¹ for the factored A, column by column (n solves).
    pub(crate) fn inverse_into(&self, out: &mut DMatrix<f64>) {
        let n = self.n;
        debug_assert!(out.nrows() == n && out.ncols() == n);
        out.fill(0.0);
        for (c, col) in out.as_mut_slice().chunks_exact_mut(n).enumerate() {
            col[c] = 1.0;
            self.solve_in_place(col);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_and_inverts_a_matrix_that_needs_pivoting() {
        // A zero leading entry forces a row swap; entries spread over three decades.
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                0.0, 2.0, -1.0, 3.0, //
                4.0, 1.0, 0.5, -2.0, //
                -1.0, 0.0, 3.0, 1.0, //
                2.0, -3.0, 1.0, 0.01,
            ],
        );
        let mut lu = DenseLu::new(4);
        assert!(lu.factor(&a));
        let x_true = [1.0, -2.0, 0.5, 3.0];
        let mut x = (&a * nalgebra::DVector::from_column_slice(&x_true))
            .as_slice()
            .to_vec();
        lu.solve_in_place(&mut x);
        for (x, t) in x.iter().zip(x_true) {
            assert!((x - t).abs() < 1e-14, "{x} vs {t}");
        }
        let mut inv = DMatrix::zeros(4, 4);
        lu.inverse_into(&mut inv);
        let err = (&a * &inv - DMatrix::<f64>::identity(4, 4)).amax();
        assert!(err < 1e-14, "A A⁻¹ − I = {err:e}");
    }

    #[test]
    fn rejects_singular_and_non_finite_matrices() {
        let mut lu = DenseLu::new(3);
        let singular =
            DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 1.0]);
        assert!(!lu.factor(&singular));
        assert!(!lu.factor(&DMatrix::zeros(3, 3)));
        let mut bad = DMatrix::<f64>::identity(3, 3);
        bad[(1, 2)] = f64::NAN;
        assert!(!lu.factor(&bad));
    }
}

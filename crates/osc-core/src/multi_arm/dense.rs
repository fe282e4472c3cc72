//! In-place Gauss–Jordan inversion of a small dense matrix into a preallocated output (the
//! grasp matrix of the virtual linkage, 12 × 12 to 24 × 24), without allocation.

use nalgebra::DMatrix;

/// `inv` ← `a`⁻¹ by Gauss–Jordan elimination with partial pivoting; `a` is destroyed. Returns
/// false (and leaves `inv` unspecified) when a pivot falls below 1e-12 times the largest
/// entry of `a` (singular to working precision). Both square of the same size.
pub(crate) fn invert_in_place(a: &mut DMatrix<f64>, inv: &mut DMatrix<f64>) -> bool {
    let n = a.nrows();
    debug_assert!(a.ncols() == n && inv.nrows() == n && inv.ncols() == n);
    let scale = a.amax();
    if !(scale > 0.0 && scale.is_finite()) {
        return false;
    }
    inv.fill(0.0);
    inv.fill_diagonal(1.0);
    for col in 0..n {
        let mut pivot = col;
        let mut best = a[(col, col)].abs();
        for r in col + 1..n {
            if a[(r, col)].abs() > best {
                best = a[(r, col)].abs();
                pivot = r;
            }
        }
        if !(best > 1e-12 * scale) {
            return false;
        }
        if pivot != col {
            a.swap_rows(pivot, col);
            inv.swap_rows(pivot, col);
        }
        let d = 1.0 / a[(col, col)];
        for c in 0..n {
            a[(col, c)] *= d;
            inv[(col, c)] *= d;
        }
        for r in 0..n {
            if r == col {
                continue;
            }
            let f = a[(r, col)];
            if f == 0.0 {
                continue;
            }
            for c in 0..n {
                a[(r, c)] -= f * a[(col, c)];
                inv[(r, c)] -= f * inv[(col, c)];
            }
        }
    }
    true
}

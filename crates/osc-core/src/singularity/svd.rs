//! The singular value decomposition of a wide task matrix M (m × n, m ≤ 6 ≤ … , m ≤ n) without
//! allocation: M = L Q₁ᵀ by Householder reflections on the rows (an LQ factorisation of M, i.e.
//! QR of Mᵀ), then the SVD of the small m × m factor L = U Σ Ṽᵀ, so that
//! M = U Σ (Q₁ Ṽ)ᵀ with the right singular vectors V = Q₁ Ṽ (n × m); a square M goes to the
//! small SVD directly. Accurate for small singular values: nothing is squared (unlike the
//! eigen-decomposition of M Mᵀ).
//!
//! The small SVD ([`SmallSvd`]) is one-sided Jacobi (Hestenes): plane rotations of column
//! pairs of A (k × k, k ≤ 6) until all columns are orthogonal, A V = U Σ, accumulating V. It
//! needs no bidiagonalisation and runs on the stack; for 6 × 6 it converges in a few sweeps
//! and computes the small singular values to high relative accuracy (Demmel & Veselić, 1992).
//! The column of A V for a σ near rounding level carries no direction, so the left vectors are
//! taken in descending σ and each one is re-orthogonalised against those before it; one that
//! is lost in that step is completed by the unit axis least covered so far.

use nalgebra::{DMatrix, Matrix6, Vector6};

use crate::{OscError, Result};

/// The SVD A = U Σ Vᵀ of the leading k × k block of a 6 × 6 matrix (one-sided Jacobi, module
/// docs): σ descending, U and V orthogonal on that block (zero elsewhere).
#[derive(Debug, Clone, Copy)]
pub(crate) struct SmallSvd {
    pub(crate) singular_values: [f64; 6],
    pub(crate) left: Matrix6<f64>,
    pub(crate) right: Matrix6<f64>,
}

impl SmallSvd {
    /// At most this many sweeps (6 × 6 converges in 5–8).
    const MAX_SWEEPS: usize = 60;

    /// Decomposes the leading k × k block of `a` (k ≤ 6).
    ///
    /// Errors: [`OscError::NoConvergence`] if the sweeps do not converge (not expected for
    /// finite input), [`OscError::NonFinite`] for a non-finite entry.
    pub(crate) fn new(a: &Matrix6<f64>, k: usize) -> Result<Self> {
        let k = k.min(6);
        let mut cols = [Vector6::<f64>::zeros(); 6];
        for (c, col) in cols.iter_mut().enumerate().take(k) {
            for r in 0..k {
                let v = a[(r, c)];
                if !v.is_finite() {
                    return Err(OscError::NonFinite {
                        argument: "matrix of the singular value decomposition",
                        index: r + 6 * c,
                    });
                }
                col[r] = v;
            }
        }
        let mut v = [Vector6::<f64>::zeros(); 6];
        for (i, col) in v.iter_mut().enumerate().take(k) {
            col[i] = 1.0;
        }
        // Columns count as orthogonal when |a_pᵀa_q| ≤ k ε |a_p||a_q|, the rounding level of the
        // dot product itself (a tighter test can cycle on rounding); a column below k ε ‖A‖_F is
        // rounding noise, orthogonal to everything (its direction is random, so rotating it
        // would only spend sweeps).
        let tolerance = 2.0 * k as f64 * f64::EPSILON;
        let frobenius2: f64 = cols.iter().map(|c| c.norm_squared()).sum();
        let negligible2 = tolerance * tolerance * frobenius2;
        let tolerance2 = tolerance * tolerance;
        // Round-robin order (the circle method): each round rotates ⌈k/2⌉ disjoint pairs, whose
        // independent rotations the processor overlaps; every pair once per sweep.
        let players = k + k % 2;
        let mut seat = [0usize, 1, 2, 3, 4, 5];
        let mut norms2 = [0.0f64; 6];
        let mut converged = k < 2;
        for _ in 0..Self::MAX_SWEEPS {
            if converged {
                break;
            }
            for (n2, c) in norms2.iter_mut().zip(&cols).take(k) {
                *n2 = c.norm_squared();
            }
            let mut rotated = false;
            for _ in 0..players - 1 {
                for i in 0..players / 2 {
                    let (p, q) = (seat[i], seat[players - 1 - i]);
                    if p >= k || q >= k {
                        continue;
                    }
                    let (alpha, beta) = (norms2[p], norms2[q]);
                    if alpha <= negligible2 || beta <= negligible2 {
                        continue;
                    }
                    let gamma = cols[p].dot(&cols[q]);
                    if gamma * gamma <= tolerance2 * alpha * beta {
                        continue;
                    }
                    rotated = true;
                    // The rotation that zeroes the (p, q) entry of AᵀA (Rutishauser's form);
                    // the squared norms move by ∓ t γ.
                    let zeta = (beta - alpha) / (2.0 * gamma);
                    let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                    let c = 1.0 / (1.0 + t * t).sqrt();
                    let s = c * t;
                    let (x, y) = (cols[p], cols[q]);
                    cols[p] = x * c - y * s;
                    cols[q] = x * s + y * c;
                    let (x, y) = (v[p], v[q]);
                    v[p] = x * c - y * s;
                    v[q] = x * s + y * c;
                    norms2[p] = alpha - t * gamma;
                    norms2[q] = beta + t * gamma;
                }
                seat[1..players].rotate_right(1);
            }
            converged = !rotated;
        }
        if !converged {
            return Err(OscError::NoConvergence {
                what: "singular value decomposition (Jacobi sweeps)",
                iterations: Self::MAX_SWEEPS,
                residual: f64::NAN,
            });
        }
        let mut norms = [0.0f64; 6];
        for (nrm, c) in norms.iter_mut().zip(&cols).take(k) {
            *nrm = c.norm();
        }
        let mut order = [0usize, 1, 2, 3, 4, 5];
        order[..k].sort_by(|&x, &y| norms[y].total_cmp(&norms[x]));
        let mut out = Self {
            singular_values: [0.0; 6],
            left: Matrix6::zeros(),
            right: Matrix6::zeros(),
        };
        let mut placed = [Vector6::<f64>::zeros(); 6];
        for (slot, &src) in order[..k].iter().enumerate() {
            let sigma = norms[src];
            out.singular_values[slot] = sigma;
            out.right.set_column(slot, &v[src]);
            let mut u = if sigma > 0.0 {
                cols[src] / sigma
            } else {
                Vector6::zeros()
            };
            let mut norm = orthogonalize(&mut u, &placed[..slot]);
            if norm < 0.5 {
                // Lost in rounding: the unit axis least covered by the vectors placed so far.
                let coverage = |r: usize| placed[..slot].iter().map(|p| p[r] * p[r]).sum::<f64>();
                let axis = (0..k)
                    .min_by(|&x, &y| coverage(x).total_cmp(&coverage(y)))
                    .unwrap_or(0);
                u = Vector6::zeros();
                u[axis] = 1.0;
                norm = orthogonalize(&mut u, &placed[..slot]);
            }
            u /= norm;
            placed[slot] = u;
            out.left.set_column(slot, &u);
        }
        Ok(out)
    }
}

/// u ← u minus its parts along the orthonormal `basis` (twice, for orthogonality to rounding);
/// returns |u|.
fn orthogonalize(u: &mut Vector6<f64>, basis: &[Vector6<f64>]) -> f64 {
    for _ in 0..2 {
        for b in basis {
            let c = b.dot(u);
            *u -= b * c;
        }
    }
    u.norm()
}

/// Workspace and result of the SVD of an m × n matrix (m ≤ 6, m ≤ n).
#[derive(Debug, Clone)]
pub(crate) struct WideSvd {
    m: usize,
    n: usize,
    /// Mᵀ (n × m) reduced in place: the Householder vectors below the diagonal, R above.
    reflectors: DMatrix<f64>,
    betas: [f64; 6],
    /// σ_1 ≥ … ≥ σ_m.
    singular_values: [f64; 6],
    /// Columns u_i (first m entries; the rest zero).
    left: Matrix6<f64>,
    /// Columns v_i = Q₁ ṽ_i (n × m).
    right: DMatrix<f64>,
}

impl WideSvd {
    pub(crate) fn new(m: usize, n: usize) -> Result<Self> {
        if m == 0 || m > 6 || n < m {
            return Err(OscError::InvalidArgument {
                argument: "task",
                reason: format!(
                    "the singularity analysis of a task of dimension {m} needs 1 ≤ m ≤ 6 and at \
                     least m joints (the arm has {n})"
                ),
            });
        }
        Ok(Self {
            m,
            n,
            reflectors: DMatrix::zeros(n, m),
            betas: [0.0; 6],
            singular_values: [0.0; 6],
            left: Matrix6::zeros(),
            right: DMatrix::zeros(n, m),
        })
    }

    /// Decomposes M given row by row through `entry(r, c)`. No allocation.
    ///
    /// Errors: [`OscError::NoConvergence`] if the Jacobi sweeps fail (not expected for finite
    /// input), [`OscError::NonFinite`].
    pub(crate) fn decompose(&mut self, entry: impl Fn(usize, usize) -> f64) -> Result<()> {
        let (m, n) = (self.m, self.n);
        if n == m {
            // Square: the small SVD of M itself (no reflections needed).
            let mut small = Matrix6::<f64>::zeros();
            for c in 0..n {
                for r in 0..m {
                    small[(r, c)] = entry(r, c);
                }
            }
            let svd = SmallSvd::new(&small, m)?;
            self.left.fill(0.0);
            for slot in 0..m {
                self.singular_values[slot] = svd.singular_values[slot];
                for r in 0..m {
                    self.left[(r, slot)] = svd.left[(r, slot)];
                    self.right[(r, slot)] = svd.right[(r, slot)];
                }
            }
            for slot in m..6 {
                self.singular_values[slot] = 0.0;
            }
            return Ok(());
        }
        for c in 0..n {
            for r in 0..m {
                self.reflectors[(c, r)] = entry(r, c);
            }
        }
        // Householder QR of Mᵀ (n × m): H_k = I − β_k w_k w_kᵀ, w_k[k] = 1, stored below k.
        for k in 0..m {
            let mut norm2 = 0.0;
            for i in k..n {
                norm2 += self.reflectors[(i, k)].powi(2);
            }
            let norm = norm2.sqrt();
            let x0 = self.reflectors[(k, k)];
            if norm == 0.0 {
                self.betas[k] = 0.0;
                continue;
            }
            let alpha = if x0 >= 0.0 { -norm } else { norm };
            let w0 = x0 - alpha;
            // w = (x − α e1)/w0, β = −w0/α (so that H x = α e1).
            for i in k + 1..n {
                self.reflectors[(i, k)] /= w0;
            }
            self.betas[k] = -w0 / alpha;
            self.reflectors[(k, k)] = alpha;
            for j in k + 1..m {
                let mut s = self.reflectors[(k, j)];
                for i in k + 1..n {
                    s += self.reflectors[(i, k)] * self.reflectors[(i, j)];
                }
                s *= self.betas[k];
                self.reflectors[(k, j)] -= s;
                for i in k + 1..n {
                    let w = self.reflectors[(i, k)];
                    self.reflectors[(i, j)] -= s * w;
                }
            }
        }
        // L = Rᵀ (R m × m upper): M = Rᵀ Q₁ᵀ.
        let mut small = Matrix6::<f64>::zeros();
        for i in 0..m {
            for j in 0..=i {
                small[(i, j)] = self.reflectors[(j, i)];
            }
        }
        let svd = SmallSvd::new(&small, m)?;
        self.left.fill(0.0);
        for slot in 0..m {
            self.singular_values[slot] = svd.singular_values[slot];
            for r in 0..m {
                self.left[(r, slot)] = svd.left[(r, slot)];
            }
            // ṽ (m entries, padded with zeros to n), then Q ṽ = H_0 … H_{m−1} ṽ.
            for r in 0..n {
                self.right[(r, slot)] = if r < m { svd.right[(r, slot)] } else { 0.0 };
            }
        }
        for slot in m..6 {
            self.singular_values[slot] = 0.0;
        }
        for col in 0..m {
            for k in (0..m).rev() {
                self.apply_reflector(k, col);
            }
        }
        Ok(())
    }

    /// Column `col` of `right` ← H_k times it.
    fn apply_reflector(&mut self, k: usize, col: usize) {
        let beta = self.betas[k];
        if beta == 0.0 {
            return;
        }
        let n = self.n;
        let mut s = self.right[(k, col)];
        for i in k + 1..n {
            s += self.reflectors[(i, k)] * self.right[(i, col)];
        }
        s *= beta;
        self.right[(k, col)] -= s;
        for i in k + 1..n {
            self.right[(i, col)] -= s * self.reflectors[(i, k)];
        }
    }

    /// σ_1 ≥ … ≥ σ_m.
    pub(crate) fn singular_values(&self) -> &[f64] {
        &self.singular_values[..self.m]
    }

    /// u_i (first m entries).
    pub(crate) fn left(&self, i: usize) -> Vector6<f64> {
        self.left.column(i).into_owned()
    }

    /// v_i (n).
    pub(crate) fn right(&self, i: usize) -> nalgebra::DVectorView<'_, f64> {
        self.right.column(i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    /// A = U Σ Vᵀ with orthogonal U, V and σ descending equal to nalgebra's, for every k ≤ 6,
    /// on random matrices of full rank, of rank k − 1 and k − 2 (rank-one terms removed), and
    /// with rows scaled over eight decades.
    #[test]
    fn small_svd_reconstructs_and_matches_nalgebra() {
        let mut seed = 11u64;
        for trial in 0..600usize {
            let k = 1 + trial % 6;
            let mut a = Matrix6::<f64>::zeros();
            let rank = match (trial / 6) % 3 {
                0 => k,
                1 => k.saturating_sub(1),
                _ => k.saturating_sub(2),
            };
            for _ in 0..rank {
                let (mut x, mut y) = (Vector6::zeros(), Vector6::zeros());
                for r in 0..k {
                    x[r] = lcg(&mut seed);
                    y[r] = lcg(&mut seed);
                }
                a += x * y.transpose();
            }
            if trial % 5 == 0 {
                for r in 0..k {
                    let scale = 10f64.powi(-(r as i32 * 8) / k.max(1) as i32);
                    for c in 0..k {
                        a[(r, c)] *= scale;
                    }
                }
            }
            let svd = SmallSvd::new(&a, k).unwrap();
            let block = a.view((0, 0), (k, k)).into_owned();
            let reference = block.clone().svd(false, false).singular_values;
            let mut expected: Vec<f64> = reference.iter().copied().collect();
            expected.sort_by(|x, y| y.total_cmp(x));
            let scale = expected[0].max(1e-300);
            for i in 0..k {
                assert!(
                    (svd.singular_values[i] - expected[i]).abs() <= 1e-13 * scale,
                    "trial {trial}: σ_{i} {} vs {}",
                    svd.singular_values[i],
                    expected[i]
                );
                if i > 0 {
                    assert!(svd.singular_values[i] <= svd.singular_values[i - 1]);
                }
            }
            let u = svd.left.view((0, 0), (k, k)).into_owned();
            let v = svd.right.view((0, 0), (k, k)).into_owned();
            let eye = nalgebra::DMatrix::<f64>::identity(k, k);
            assert!(
                (u.transpose() * &u - &eye).amax() < 1e-13,
                "trial {trial}: UᵀU"
            );
            assert!(
                (v.transpose() * &v - &eye).amax() < 1e-13,
                "trial {trial}: VᵀV"
            );
            let sigma =
                nalgebra::DMatrix::from_fn(
                    k,
                    k,
                    |i, j| {
                        if i == j { svd.singular_values[i] } else { 0.0 }
                    },
                );
            let rebuilt = &u * sigma * v.transpose();
            assert!(
                (rebuilt - block).amax() <= 1e-13 * scale,
                "trial {trial}: U Σ Vᵀ ≠ A"
            );
        }
    }

    /// The left vector of a zero singular value is the complement of the others (exactly
    /// determined), and the zero matrix gives an orthogonal U.
    #[test]
    fn small_svd_left_vector_of_a_null_singular_value() {
        let mut a = Matrix6::<f64>::zeros();
        // Rows 0..2 independent, row 3 = row 0 + row 1: left null vector (1, 1, 0, −1)/√3.
        let rows = [
            [1.0, 2.0, 0.5, -1.0],
            [0.0, 1.0, 3.0, 2.0],
            [2.0, -1.0, 1.0, 0.5],
        ];
        for (r, row) in rows.iter().enumerate() {
            for c in 0..4 {
                a[(r, c)] = row[c];
            }
        }
        for c in 0..4 {
            a[(3, c)] = rows[0][c] + rows[1][c];
        }
        let svd = SmallSvd::new(&a, 4).unwrap();
        assert!(svd.singular_values[3] < 1e-14);
        let u = svd.left.column(3);
        let expected = [1.0, 1.0, 0.0, -1.0].map(|x: f64| x / 3f64.sqrt());
        let dot: f64 = (0..4).map(|r| u[r] * expected[r]).sum();
        assert!((dot.abs() - 1.0).abs() < 1e-12, "u_4 = {u}");
        let zero = SmallSvd::new(&Matrix6::zeros(), 6).unwrap();
        assert!((zero.left.transpose() * zero.left - Matrix6::identity()).amax() < 1e-15);
        assert!(zero.singular_values.iter().all(|&s| s == 0.0));
    }

    /// The wide SVD (LQ + small SVD, or the small SVD alone when square) reconstructs M with
    /// orthonormal U and V, for m × n of 6 × 6, 6 × 7, 3 × 7, 1 × 4 and rank-deficient M.
    #[test]
    fn wide_svd_reconstructs() {
        let mut seed = 3u64;
        for (m, n) in [(6, 6), (6, 7), (3, 7), (1, 4), (3, 3)] {
            for trial in 0..50 {
                let mut a = nalgebra::DMatrix::<f64>::zeros(m, n);
                let rank = if trial % 2 == 0 { m } else { m - 1 };
                for _ in 0..rank {
                    let x = nalgebra::DVector::from_fn(m, |_, _| lcg(&mut seed));
                    let y = nalgebra::DVector::from_fn(n, |_, _| lcg(&mut seed));
                    a += x * y.transpose();
                }
                let mut svd = WideSvd::new(m, n).unwrap();
                svd.decompose(|r, c| a[(r, c)]).unwrap();
                let sigma = svd.singular_values();
                let mut rebuilt = nalgebra::DMatrix::<f64>::zeros(m, n);
                for i in 0..m {
                    let u = svd.left(i);
                    let v = svd.right(i);
                    assert!((u.norm() - 1.0).abs() < 1e-13 && (v.norm() - 1.0).abs() < 1e-13);
                    for j in 0..i {
                        assert!(u.dot(&svd.left(j)).abs() < 1e-13, "{m}×{n}: U");
                        assert!(v.dot(&svd.right(j)).abs() < 1e-13, "{m}×{n}: V");
                    }
                    for r in 0..m {
                        for c in 0..n {
                            rebuilt[(r, c)] += sigma[i] * u[r] * v[c];
                        }
                    }
                }
                assert!(
                    (rebuilt - &a).amax() < 1e-13 * a.amax().max(1.0),
                    "{m}×{n}: U Σ Vᵀ"
                );
            }
        }
    }

    #[test]
    fn small_svd_rejects_non_finite_input() {
        let mut a = Matrix6::<f64>::identity();
        a[(2, 1)] = f64::NAN;
        assert!(matches!(
            SmallSvd::new(&a, 3),
            Err(OscError::NonFinite { .. })
        ));
    }
}

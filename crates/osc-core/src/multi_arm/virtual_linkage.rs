//! The virtual linkage (Williams & Khatib 1993): the grasp matrix G that maps the N grasp
//! wrenches applied to the object to [resultant at x; internal forces; internal moments], and
//! its inverse.
//!
//! # Layout and conventions
//!
//! The grasp wrenches are stacked h = [h_1; …; h_N], h_i = [f_i; n_i]: what arm i exerts **on
//! the object**, world axes, moment about the grasp point p_i ([module docs](super)). The image
//! is the 6N-vector
//!
//! ```text
//! G h = [ F_R (6) ; t (K) ; m (6N − 6 − K) ],
//! F_R = Σ [f_i; n_i + (p_i − x) × f_i]          (resultant at the operational point x),
//! ```
//!
//! # Internal forces: tensions of the members (K = N(N − 1)/2)
//!
//! Member (i, j), i < j, in the order (1,2), (1,3), …, (2,3), … joins p_i and p_j, with unit
//! vector e_ij = (p_j − p_i)/|p_j − p_i|. A tension t_ij > 0 is the pair of grasp forces
//! f_i = −t_ij e_ij, f_j = +t_ij e_ij: **positive = the arms pull the object apart (tension),
//! negative = they squeeze it (compression)**. Such pairs have zero resultant force and zero
//! moment about any point. Let B (3N × K) hold these unit patterns as columns. The zero-
//! resultant force sets, null(W_f) of the force part W_f = [I …; (p_i − x)^ …] (6 × 3N) of the
//! resultant, have dimension 3N − 6 for N ≥ 3 non-collinear points (3N − 5 = 1 for N = 2),
//! and B spans it exactly when K equals that dimension: N = 2 (K = 1), N = 3 (K = 3, points
//! not collinear) and N = 4 (K = 6, points not coplanar). For N ≥ 5 the complete graph has
//! more members than internal force freedoms (a statically indeterminate truss): not supported.
//!
//! The tensions of a general force set are the member coordinates of its component in
//! null(W_f) orthogonal to the resultant-producing forces range(W_fᵀ):
//!
//! ```text
//! t = (BᵀB)⁻¹ Bᵀ f,   (Bᵀ f)_ij = e_ij · (f_j − f_i).
//! ```
//!
//! This is independent of x, exact on pure member forces (a pair along member (i, j) with
//! magnitude F gives t_ij = F and every other tension 0), and for N = 2 it is the familiar
//! t = ½ e · (f_2 − f_1). Equivalently: with t = 0 and no internal moments, G⁻¹ distributes the
//! resultant over the forces in the minimum-norm way (f_i = a + b × (p_i − p̄), p̄ the centroid
//! of the grasp points), the statically "neutral" share of each grasp.
//!
//! # Internal moments
//!
//! * N ≥ 3: the 3N grasp moments themselves, m = [n_1; …; n_N]: the moments at the joints of
//!   the virtual linkage. The forces then carry the whole resultant moment
//!   Σ (p_i − x) × f_i = n_R − Σ n_i, which they can since W_f has full rank.
//! * N = 2: forces at two points cannot produce a moment about the line e = e_12, so one
//!   moment component belongs to the resultant. With an orthonormal (u, w) ⊥ e (u = e × a
//!   normalised, a the coordinate axis least aligned with e, w = e × u), the five internal
//!   moments are the bending moments [u·n_1, w·n_1, u·n_2, w·n_2] and the twist
//!   ½ e·(n_2 − n_1) (positive: arm 2 turns the object about +e, arm 1 about −e).
//!
//! G is then square (6N × 6N) and invertible for distinct grasp points in general position.
//!
//! # Applying G⁻¹ without a 6N × 6N solve
//!
//! G has the block form [[W_f, W_n], [T_f, 0], [0, M_n]] on the forces f and moments n, with
//! W_f = [I …; r̂_i …] (r_i = p_i − x), W_n = [0 …; I …], T_f = (BᵀB)⁻¹Bᵀ and M_n the internal
//! moment rows. Since B spans null(W_f), which is orthogonal to range(W_fᵀ), T_f W_fᵀ = 0,
//! T_f B = I and W_f B = 0. [`VirtualLinkage::grasp_wrenches`] solves G [f; n] = [F_R; t; m]
//! by these identities:
//!
//! * N ≥ 3: n_i = m_i; f = W_fᵀ y + B t with (W_f W_fᵀ) y = F_R − W_n m, a 6 × 6 symmetric
//!   positive definite system (non-collinear points), i.e. f_i = y_f + y_n × r_i + Σ ± t_ij e_ij.
//! * N = 2: W_f has rank 5 (no moment about e). With the bending moments b and the twist τ,
//!   n_1 = u b_1 + w b_2 − τ e + ν e, n_2 = u b_3 + w b_4 + τ e + ν e, where ν makes the e
//!   component of the resultant moment right (e·Σ r_i × f_i = e·(r_2 × f_R), whatever f);
//!   then f_1 = ½ f_R − t e − g, f_2 = ½ f_R + t e + g with g = (z × e)/L, L = |p_2 − p_1| and
//!   z = n_R − n_1 − n_2 − r̄ × f_R (r̄ the midpoint's offset), which solves L e × g = z, g ⟂ e.
//!
//! G itself is assembled by [`VirtualLinkage::update`] (for [`VirtualLinkage::grasp_matrix`]
//! and [`VirtualLinkage::internal_forces`]); the tests check G · G⁻¹ = I with G⁻¹ from the
//! closed form above ([`VirtualLinkage::grasp_matrix_inverse`]). Coincident grasp points,
//! collinear points for N = 3 or coplanar ones for N = 4 give [`OscError::SingularMatrix`].

use nalgebra::{Cholesky, DMatrix, Matrix3, Matrix6, U6, Vector3, Vector6};

use super::dense::DenseLu;
use crate::error::{check_len, check_vector};
use crate::spatial::skew;
use crate::{OscError, Result};

/// The grasp matrix G of the virtual linkage and its inverse for N = 2, 3 or 4 grasps (module
/// docs). Built once with [`VirtualLinkage::new`]; [`VirtualLinkage::update`] recomputes G
/// and what its inverse needs for the current grasp points without allocation.
#[derive(Debug, Clone)]
pub struct VirtualLinkage {
    grasps: usize,
    members: Vec<(usize, usize)>,
    grasp_matrix: DMatrix<f64>,
    /// Whether the last [`Self::update`] succeeded (G⁻¹ can be applied).
    factored: bool,
    /// r_i = p_i − x of the last update.
    offsets: Vec<Vector3<f64>>,
    /// N = 2: the grasp separation L = |p_2 − p_1|.
    separation: f64,
    /// N = 2: the bending axes (u, w) ⟂ e.
    bending_axes: (Vector3<f64>, Vector3<f64>),
    /// N ≥ 3: the Cholesky factor of W_f W_fᵀ (module docs).
    resultant_metric: Option<Cholesky<f64, U6>>,
    /// The members' Gram matrix BᵀB (K × K), its factors and inverse (tension rows of G).
    gram: DMatrix<f64>,
    gram_factor: DenseLu,
    gram_inverse: DMatrix<f64>,
    directions: Vec<Vector3<f64>>,
}

impl VirtualLinkage {
    /// The workspace for `grasps` grasps.
    ///
    /// Errors: [`OscError::InvalidArgument`] unless `grasps` is 2, 3 or 4.
    pub fn new(grasps: usize) -> Result<Self> {
        if !(2..=4).contains(&grasps) {
            return Err(OscError::InvalidArgument {
                argument: "grasps",
                reason: format!(
                    "the virtual linkage is defined for 2, 3 or 4 grasps (a complete graph of \
                     members with as many tensions as internal force freedoms), got {grasps}"
                ),
            });
        }
        let mut members = Vec::new();
        for i in 0..grasps {
            for j in i + 1..grasps {
                members.push((i, j));
            }
        }
        let k = members.len();
        let n = 6 * grasps;
        Ok(Self {
            grasps,
            grasp_matrix: DMatrix::zeros(n, n),
            factored: false,
            offsets: vec![Vector3::zeros(); grasps],
            separation: 0.0,
            bending_axes: (Vector3::zeros(), Vector3::zeros()),
            resultant_metric: None,
            gram: DMatrix::zeros(k, k),
            gram_factor: DenseLu::new(k),
            gram_inverse: DMatrix::zeros(k, k),
            directions: vec![Vector3::zeros(); k],
            members,
        })
    }

    /// Number of grasps N.
    pub fn grasps(&self) -> usize {
        self.grasps
    }

    /// The members (i, j), i < j, in the order of the tensions.
    pub fn members(&self) -> &[(usize, usize)] {
        &self.members
    }

    /// Number of tensions K = N(N − 1)/2.
    pub fn tension_count(&self) -> usize {
        self.members.len()
    }

    /// Number of internal quantities 6N − 6 (tensions, then internal moments).
    pub fn internal_dim(&self) -> usize {
        6 * self.grasps - 6
    }

    /// Recomputes G and its LU factors for the grasp points `points` (world) and the
    /// operational point `x`.
    ///
    /// Errors: [`OscError::DimensionMismatch`] for a wrong number of points,
    /// [`OscError::NonFinite`], [`OscError::SingularMatrix`] for coincident grasp points or a
    /// degenerate arrangement (module docs).
    pub fn update(&mut self, points: &[Vector3<f64>], x: &Vector3<f64>) -> Result<()> {
        self.factored = false;
        let n_g = self.grasps;
        if points.len() != n_g {
            return Err(OscError::DimensionMismatch {
                argument: "points",
                expected: n_g,
                actual: points.len(),
            });
        }
        for (i, p) in points.iter().enumerate() {
            if p.iter().any(|v| !v.is_finite()) {
                return Err(OscError::NonFinite {
                    argument: "points",
                    index: i,
                });
            }
        }
        check_vector("x", x.as_slice(), 3)?;
        let mut extent = 0.0f64;
        for p in points {
            extent = extent.max((p - points[0]).norm());
        }
        for (k, &(i, j)) in self.members.iter().enumerate() {
            let d = points[j] - points[i];
            let len = d.norm();
            if !(len > 1e-9 * extent.max(1e-3)) {
                return Err(OscError::SingularMatrix {
                    what: "grasp matrix G (coincident grasp points)",
                });
            }
            self.directions[k] = d / len;
            if k == 0 {
                self.separation = len;
            }
        }
        for (r, p) in self.offsets.iter_mut().zip(points) {
            *r = p - x;
        }
        let g = &mut self.grasp_matrix;
        g.fill(0.0);
        // Resultant at x.
        for (i, p) in points.iter().enumerate() {
            let rx = skew(&(p - x));
            for r in 0..3 {
                g[(r, 6 * i + r)] = 1.0;
                g[(3 + r, 6 * i + 3 + r)] = 1.0;
                for c in 0..3 {
                    g[(3 + r, 6 * i + c)] = rx[(r, c)];
                }
            }
        }
        // Tensions t = (BᵀB)⁻¹ Bᵀ f.
        let k_count = self.members.len();
        let pattern =
            |k: usize, grasp: usize, members: &[(usize, usize)], dirs: &[Vector3<f64>]| {
                let (i, j) = members[k];
                if grasp == i {
                    -dirs[k]
                } else if grasp == j {
                    dirs[k]
                } else {
                    Vector3::zeros()
                }
            };
        for k in 0..k_count {
            for l in 0..k_count {
                let mut s = 0.0;
                for grasp in 0..n_g {
                    s += pattern(k, grasp, &self.members, &self.directions).dot(&pattern(
                        l,
                        grasp,
                        &self.members,
                        &self.directions,
                    ));
                }
                self.gram[(k, l)] = s;
            }
        }
        if !self.gram_factor.factor(&self.gram) {
            return Err(OscError::SingularMatrix {
                what: "grasp matrix G (degenerate grasp arrangement)",
            });
        }
        self.gram_factor.inverse_into(&mut self.gram_inverse);
        for k in 0..k_count {
            for grasp in 0..n_g {
                let mut row = Vector3::zeros();
                for l in 0..k_count {
                    row += self.gram_inverse[(k, l)]
                        * pattern(l, grasp, &self.members, &self.directions);
                }
                for c in 0..3 {
                    g[(6 + k, 6 * grasp + c)] = row[c];
                }
            }
        }
        // Internal moments.
        let base = 6 + k_count;
        if n_g == 2 {
            let e = self.directions[0];
            let (u, w) = perpendicular_basis(&e);
            self.bending_axes = (u, w);
            for c in 0..3 {
                g[(base, 3 + c)] = u[c];
                g[(base + 1, 3 + c)] = w[c];
                g[(base + 2, 9 + c)] = u[c];
                g[(base + 3, 9 + c)] = w[c];
                g[(base + 4, 3 + c)] = -0.5 * e[c];
                g[(base + 4, 9 + c)] = 0.5 * e[c];
            }
        } else {
            for grasp in 0..n_g {
                for c in 0..3 {
                    g[(base + 3 * grasp + c, 6 * grasp + 3 + c)] = 1.0;
                }
            }
        }
        if n_g >= 3 {
            // W_f W_fᵀ = [[N I, −Σ r̂_i], [Σ r̂_i, −Σ r̂_i²]].
            let mut sum = Matrix3::zeros();
            let mut sum_sq = Matrix3::zeros();
            for r in &self.offsets {
                let rx = skew(r);
                sum += rx;
                sum_sq -= rx * rx;
            }
            let mut metric = Matrix6::zeros();
            metric
                .fixed_view_mut::<3, 3>(0, 0)
                .fill_diagonal(n_g as f64);
            metric.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-sum));
            metric.fixed_view_mut::<3, 3>(3, 0).copy_from(&sum);
            metric.fixed_view_mut::<3, 3>(3, 3).copy_from(&sum_sq);
            let scale = metric.diagonal().max();
            let factor = Cholesky::new(metric)
                .filter(|c| c.l_dirty().diagonal().min() > 1e-6 * scale.sqrt());
            if factor.is_none() {
                return Err(OscError::SingularMatrix {
                    what: "grasp matrix G (collinear grasp points)",
                });
            }
            self.resultant_metric = factor;
        }
        self.factored = true;
        Ok(())
    }

    /// G (6N × 6N) of the last [`Self::update`].
    pub fn grasp_matrix(&self) -> &DMatrix<f64> {
        &self.grasp_matrix
    }

    /// G⁻¹ (6N × 6N) of the last [`Self::update`], column by column with
    /// [`Self::grasp_wrenches`] (a new matrix: for analysis).
    ///
    /// Errors: [`OscError::SingularMatrix`] when no update has succeeded yet.
    pub fn grasp_matrix_inverse(&self) -> Result<DMatrix<f64>> {
        self.check_factored()?;
        let n = 6 * self.grasps;
        let mut inverse = DMatrix::zeros(n, n);
        let mut unit = vec![0.0; n];
        for (c, column) in inverse.as_mut_slice().chunks_exact_mut(n).enumerate() {
            unit.fill(0.0);
            unit[c] = 1.0;
            let resultant = Vector6::from_column_slice(&unit[..6]);
            self.grasp_wrenches(&resultant, &unit[6..], column)?;
        }
        Ok(inverse)
    }

    fn check_factored(&self) -> Result<()> {
        if self.factored {
            Ok(())
        } else {
            Err(OscError::SingularMatrix {
                what: "grasp matrix G (no successful update(points, x) yet)",
            })
        }
    }

    /// [t; m] = rows 6.. of G h: the internal forces and moments of the grasp wrenches `h`
    /// (6N), written to `out` (6N − 6).
    pub fn internal_forces(&self, h: &[f64], out: &mut [f64]) -> Result<()> {
        let n = 6 * self.grasps;
        check_vector("h", h, n)?;
        check_len("out", out, n - 6)?;
        for (r, o) in out.iter_mut().enumerate() {
            *o = (0..n).map(|c| self.grasp_matrix[(6 + r, c)] * h[c]).sum();
        }
        Ok(())
    }

    /// h = G⁻¹ [resultant; internal]: the grasp wrenches (6N, into `out`) that apply
    /// `resultant` at x and hold the internal forces and moments `internal` (6N − 6), by the
    /// block structure of G (module docs: no 6N × 6N solve).
    ///
    /// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`], and
    /// [`OscError::SingularMatrix`] when no update has succeeded yet.
    pub fn grasp_wrenches(
        &self,
        resultant: &Vector6<f64>,
        internal: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        let n = 6 * self.grasps;
        check_vector("resultant", resultant.as_slice(), 6)?;
        check_vector("internal", internal, n - 6)?;
        check_len("out", out, n)?;
        self.check_factored()?;
        let f_r = resultant.fixed_rows::<3>(0).into_owned();
        let n_r = resultant.fixed_rows::<3>(3).into_owned();
        let k_count = self.members.len();
        let (tensions, moments) = internal.split_at(k_count);
        let mut put = |i: usize, f: &Vector3<f64>, n: &Vector3<f64>| {
            out[6 * i..6 * i + 3].copy_from_slice(f.as_slice());
            out[6 * i + 3..6 * i + 6].copy_from_slice(n.as_slice());
        };
        if self.grasps == 2 {
            let e = self.directions[0];
            let (u, w) = self.bending_axes;
            let m = moments;
            let t = tensions[0];
            let (r1, r2) = (self.offsets[0], self.offsets[1]);
            let n1 = u * m[0] + w * m[1] - e * m[4];
            let n2 = u * m[2] + w * m[3] + e * m[4];
            let nu = 0.5 * (e.dot(&(n_r - n1 - n2)) - e.dot(&r2.cross(&f_r)));
            let (n1, n2) = (n1 + e * nu, n2 + e * nu);
            let z = n_r - n1 - n2 - (0.5 * (r1 + r2)).cross(&f_r);
            let g = z.cross(&e) / self.separation;
            put(0, &(0.5 * f_r - e * t - g), &n1);
            put(1, &(0.5 * f_r + e * t + g), &n2);
        } else {
            // Set by every successful update with N ≥ 3 (checked above).
            let Some(metric) = self.resultant_metric.as_ref() else {
                return Err(OscError::SingularMatrix {
                    what: "grasp matrix G (no successful update(points, x) yet)",
                });
            };
            let mut c_n = n_r;
            for i in 0..self.grasps {
                c_n -= Vector3::from_column_slice(&moments[3 * i..3 * i + 3]);
            }
            let y = metric.solve(&Vector6::new(f_r.x, f_r.y, f_r.z, c_n.x, c_n.y, c_n.z));
            let y_f = y.fixed_rows::<3>(0).into_owned();
            let y_n = y.fixed_rows::<3>(3).into_owned();
            for (i, r) in self.offsets.iter().enumerate() {
                let mut f = y_f + y_n.cross(r);
                for (k, &(a, b)) in self.members.iter().enumerate() {
                    if a == i {
                        f -= self.directions[k] * tensions[k];
                    } else if b == i {
                        f += self.directions[k] * tensions[k];
                    }
                }
                let n = Vector3::from_column_slice(&moments[3 * i..3 * i + 3]);
                put(i, &f, &n);
            }
        }
        Ok(())
    }
}

/// (u, w) orthonormal and perpendicular to the unit vector `e`, right-handed (e, u, w):
/// u = e × a normalised, a the coordinate axis least aligned with e, w = e × u.
fn perpendicular_basis(e: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let i = e.iamin();
    let a = Matrix3::<f64>::identity().column(i).into_owned();
    let u = e.cross(&a).normalize();
    let w = e.cross(&u);
    (u, w)
}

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
//! [`VirtualLinkage::update`] factors it (LU with partial pivoting, in preallocated storage)
//! and [`VirtualLinkage::grasp_wrenches`] applies G⁻¹ by a solve; the explicit G⁻¹ is formed
//! only on request ([`VirtualLinkage::grasp_matrix_inverse`]). Coincident grasp points,
//! collinear points for N = 3 or coplanar ones for N = 4 give [`OscError::SingularMatrix`].

use nalgebra::{DMatrix, Matrix3, Vector3, Vector6};

use super::dense::DenseLu;
use crate::error::{check_len, check_vector};
use crate::spatial::skew;
use crate::{OscError, Result};

/// The grasp matrix G of the virtual linkage and its inverse for N = 2, 3 or 4 grasps (module
/// docs). Built once with [`VirtualLinkage::new`]; [`VirtualLinkage::update`] recomputes G
/// and its factorisation for the current grasp points without allocation.
#[derive(Debug, Clone)]
pub struct VirtualLinkage {
    grasps: usize,
    members: Vec<(usize, usize)>,
    grasp_matrix: DMatrix<f64>,
    /// The LU factors of G (of the last successful update).
    grasp_factor: DenseLu,
    /// Whether the last [`Self::update`] succeeded (the factors are usable).
    factored: bool,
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
            grasp_factor: DenseLu::new(n),
            factored: false,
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
        if !self.grasp_factor.factor(&self.grasp_matrix) {
            return Err(OscError::SingularMatrix {
                what: "grasp matrix G (degenerate grasp arrangement)",
            });
        }
        self.factored = true;
        Ok(())
    }

    /// G (6N × 6N) of the last [`Self::update`].
    pub fn grasp_matrix(&self) -> &DMatrix<f64> {
        &self.grasp_matrix
    }

    /// G⁻¹ (6N × 6N) of the last [`Self::update`], formed from the factors (6N solves, a new
    /// matrix: for analysis; the control path uses [`Self::grasp_wrenches`]).
    ///
    /// Errors: [`OscError::SingularMatrix`] when no update has succeeded yet.
    pub fn grasp_matrix_inverse(&self) -> Result<DMatrix<f64>> {
        self.check_factored()?;
        let n = 6 * self.grasps;
        let mut inverse = DMatrix::zeros(n, n);
        self.grasp_factor.inverse_into(&mut inverse);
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
    /// `resultant` at x and hold the internal forces and moments `internal` (6N − 6), by a
    /// solve with the factors of G.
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
        out[..6].copy_from_slice(resultant.as_slice());
        out[6..].copy_from_slice(internal);
        self.grasp_factor.solve_in_place(out);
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

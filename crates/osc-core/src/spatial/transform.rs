use nalgebra::{Matrix3, Matrix4, Matrix6, Vector3};

use super::{SpatialForce, SpatialMotion, skew};
use crate::{OscError, Result};

/// A coordinate transformation between two frames R and R′ (§1.1): `p = S p′ + d` (eq. 1.4).
///
/// `rotation` is S, whose columns are the unit vectors of R′ expressed in R (eq. 1.1), and
/// `translation` is d, the origin of R′ in R. As a 4×4 matrix this is the homogeneous
/// transformation T of eq. 1.5.
///
/// The same object acts on spatial vectors: [`Transform::act_motion`] maps a spatial velocity
/// expressed in R′ (at the origin of R′) to R, and [`Transform::act_force`] does the same for
/// a wrench.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Rotation matrix S (orthonormal).
    pub rotation: Matrix3<f64>,
    /// Translation d: the origin of the child frame in the parent frame.
    pub translation: Vector3<f64>,
}

impl Default for Transform {
    fn default() -> Self {
        Self::identity()
    }
}

impl Transform {
    /// The identity transformation.
    #[inline]
    pub fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A transformation from its rotation S and translation d.
    #[inline]
    pub fn new(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// A pure translation.
    #[inline]
    pub fn from_translation(translation: Vector3<f64>) -> Self {
        Self::new(Matrix3::identity(), translation)
    }

    /// A pure rotation.
    #[inline]
    pub fn from_rotation(rotation: Matrix3<f64>) -> Self {
        Self::new(rotation, Vector3::zeros())
    }

    /// The URDF convention: translation `xyz`, then rotation R = Rz(yaw)·Ry(pitch)·Rx(roll).
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let (sr, cr) = rpy[0].sin_cos();
        let (sp, cp) = rpy[1].sin_cos();
        let (sy, cy) = rpy[2].sin_cos();
        let rotation = Matrix3::new(
            cy * cp,
            cy * sp * sr - sy * cr,
            cy * sp * cr + sy * sr,
            sy * cp,
            sy * sp * sr + cy * cr,
            sy * sp * cr - cy * sr,
            -sp,
            cp * sr,
            cp * cr,
        );
        Self::new(rotation, Vector3::from(xyz))
    }

    /// Rotation about `axis` (unit vector) by `angle` (Rodrigues' formula).
    pub fn rotation_about(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
        let (s, c) = angle.sin_cos();
        let k = skew(axis);
        Matrix3::identity() + k * s + k * k * (1.0 - c)
    }

    /// The modified (Craig) Denavit–Hartenberg transformation T_(i−1)i of eq. 1.8:
    /// Rx(α_{i−1}) · Tx(a_{i−1}) · Rz(θ_i) · Tz(ρ_i).
    pub fn modified_dh(alpha_prev: f64, a_prev: f64, theta: f64, rho: f64) -> Self {
        let (st, ct) = theta.sin_cos();
        let (sa, ca) = alpha_prev.sin_cos();
        let rotation = Matrix3::new(ct, -st, 0.0, st * ca, ct * ca, -sa, st * sa, ct * sa, ca);
        Self::new(rotation, Vector3::new(a_prev, -rho * sa, rho * ca))
    }

    /// From a 4×4 homogeneous matrix (eq. 1.5). The upper-left block must be a rotation
    /// (orthonormal, determinant +1, to 1e-9) and the last row (0 0 0 1).
    pub fn from_homogeneous(t: &Matrix4<f64>) -> Result<Self> {
        if t.iter().any(|v| !v.is_finite()) {
            return Err(OscError::NonFinite {
                argument: "homogeneous matrix",
                index: t.iter().position(|v| !v.is_finite()).unwrap_or(0),
            });
        }
        let rotation: Matrix3<f64> = t.fixed_view::<3, 3>(0, 0).into_owned();
        let last_row_ok =
            t[(3, 0)] == 0.0 && t[(3, 1)] == 0.0 && t[(3, 2)] == 0.0 && t[(3, 3)] == 1.0;
        let orthonormal = (rotation.transpose() * rotation - Matrix3::identity()).amax() < 1e-9
            && (rotation.determinant() - 1.0).abs() < 1e-9;
        if !last_row_ok || !orthonormal {
            return Err(OscError::InvalidArgument {
                argument: "homogeneous matrix",
                reason: "not a rigid transformation (orthonormal S with det +1, last row 0 0 0 1)"
                    .into(),
            });
        }
        Ok(Self::new(rotation, t.fixed_view::<3, 1>(0, 3).into_owned()))
    }

    /// The 4×4 homogeneous matrix T of eq. 1.5.
    pub fn to_homogeneous(&self) -> Matrix4<f64> {
        let mut t = Matrix4::identity();
        t.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        t.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        t
    }

    /// The closed-form inverse of eq. 1.6: T⁻¹ = [Sᵀ, −Sᵀd; 0, 1].
    #[inline]
    pub fn inverse(&self) -> Self {
        let rt = self.rotation.transpose();
        Self::new(rt, -(rt * self.translation))
    }

    /// Composition: `self * other` maps R″ → R when `self` maps R′ → R and `other` R″ → R′.
    #[inline]
    pub fn compose(&self, other: &Self) -> Self {
        Self::new(
            self.rotation * other.rotation,
            self.rotation * other.translation + self.translation,
        )
    }

    /// `p = S p′ + d` (eq. 1.4).
    #[inline]
    pub fn transform_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// `p′ = Sᵀ (p − d)`.
    #[inline]
    pub fn inverse_transform_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.tr_mul(&(p - self.translation))
    }

    /// A spatial velocity given in the child frame (at its origin) expressed in the parent
    /// frame (at its origin): ω = S ω′, v = S v′ + d × (S ω′).
    #[inline]
    pub fn act_motion(&self, m: &SpatialMotion) -> SpatialMotion {
        let angular = self.rotation * m.angular;
        SpatialMotion::new(
            angular,
            self.rotation * m.linear + self.translation.cross(&angular),
        )
    }

    /// Inverse of [`Transform::act_motion`]: parent-frame spatial velocity to the child frame.
    #[inline]
    pub fn act_inv_motion(&self, m: &SpatialMotion) -> SpatialMotion {
        let linear = m.linear - self.translation.cross(&m.angular);
        SpatialMotion::new(
            self.rotation.tr_mul(&m.angular),
            self.rotation.tr_mul(&linear),
        )
    }

    /// A wrench given in the child frame (moment about its origin) expressed in the parent
    /// frame: f = S f′, n = S n′ + d × f.
    #[inline]
    pub fn act_force(&self, f: &SpatialForce) -> SpatialForce {
        let linear = self.rotation * f.linear;
        SpatialForce::new(
            self.rotation * f.angular + self.translation.cross(&linear),
            linear,
        )
    }

    /// Inverse of [`Transform::act_force`].
    #[inline]
    pub fn act_inv_force(&self, f: &SpatialForce) -> SpatialForce {
        let angular = f.angular - self.translation.cross(&f.linear);
        SpatialForce::new(
            self.rotation.tr_mul(&angular),
            self.rotation.tr_mul(&f.linear),
        )
    }

    /// Transforms a 6×6 (articulated or rigid, hence symmetric) inertia, [angular; linear]
    /// ordering, from the child frame to the parent frame: I_parent = X* I X⁻¹ with X* the force
    /// transform. Computed block-wise, without forming 6×6 transforms; only the lower triangle of
    /// `inertia` is read.
    pub fn act_inertia_matrix(&self, inertia: &Matrix6<f64>) -> Matrix6<f64> {
        let mut out = Matrix6::zeros();
        self.add_act_inertia_matrix(inertia, &mut out);
        out
    }

    /// `acc` += X* I X⁻¹ ([`Transform::act_inertia_matrix`]) for a symmetric `inertia`, without
    /// a temporary 6×6: with I = [A B; Bᵀ C], A′ = R A Rᵀ, B′ = R B Rᵀ, C′ = R C Rᵀ and D = [d]×,
    /// the result is [A′ + D B′ᵀ + (D B′ᵀ)ᵀ − D C′ D, B′ + D C′; (B′ + D C′)ᵀ, C′]. Only the lower
    /// triangle of the symmetric `inertia` is read.
    pub(crate) fn add_act_inertia_matrix(&self, inertia: &Matrix6<f64>, acc: &mut Matrix6<f64>) {
        let r = &self.rotation;
        let d = &self.translation;
        // R M Rᵀ for a symmetric block M at (offset, offset): the upper triangle of (R M) Rᵀ.
        let congruence = |offset: usize| {
            let m = inertia.fixed_view::<3, 3>(offset, offset);
            let mut rm = Matrix3::zeros();
            for i in 0..3 {
                for j in 0..3 {
                    // M symmetric: read its lower triangle.
                    let mut v = 0.0;
                    for k in 0..3 {
                        let mkj = if k >= j { m[(k, j)] } else { m[(j, k)] };
                        v += r[(i, k)] * mkj;
                    }
                    rm[(i, j)] = v;
                }
            }
            let mut out = Matrix3::zeros();
            for i in 0..3 {
                for j in i..3 {
                    let v =
                        rm[(i, 0)] * r[(j, 0)] + rm[(i, 1)] * r[(j, 1)] + rm[(i, 2)] * r[(j, 2)];
                    out[(i, j)] = v;
                    out[(j, i)] = v;
                }
            }
            out
        };
        let a = congruence(0);
        let c = congruence(3);
        // B = (lower-left block)ᵀ.
        let b = r * inertia.fixed_view::<3, 3>(3, 0).transpose() * r.transpose();
        // D M: cross products of d with the columns of M.
        let cross_columns = |m: &Matrix3<f64>| {
            Matrix3::from_columns(&[
                d.cross(&m.column(0).into_owned()),
                d.cross(&m.column(1).into_owned()),
                d.cross(&m.column(2).into_owned()),
            ])
        };
        let dc = cross_columns(&c);
        let top_right = b + dc;
        let db_t = cross_columns(&b.transpose());
        // D C′ D = −D (D C′)ᵀ (symmetric).
        let dcd = -cross_columns(&dc.transpose());
        for j in 0..3 {
            for i in 0..3 {
                acc[(i, j)] += a[(i, j)] + db_t[(i, j)] + db_t[(j, i)] - dcd[(i, j)];
                acc[(i, j + 3)] += top_right[(i, j)];
                acc[(j + 3, i)] += top_right[(i, j)];
                acc[(i + 3, j + 3)] += c[(i, j)];
            }
        }
    }

    /// The 6×6 motion transform (angular first) equivalent to [`Transform::act_motion`].
    pub fn motion_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rotation);
        x.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(skew(&self.translation) * self.rotation));
        x
    }
}

impl std::ops::Mul for Transform {
    type Output = Transform;
    #[inline]
    fn mul(self, rhs: Transform) -> Transform {
        self.compose(&rhs)
    }
}

impl std::ops::Mul<&Transform> for &Transform {
    type Output = Transform;
    #[inline]
    fn mul(self, rhs: &Transform) -> Transform {
        self.compose(rhs)
    }
}

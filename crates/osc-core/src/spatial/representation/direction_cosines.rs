//! Direction cosines (§1.3, eq. 1.16–1.17): the redundant 9-coordinate orientation
//! representation, with E_r (eq. 2.26) and its left inverse E_r⁺ = ½E_rᵀ (eq. 2.42).

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::{ROTATION_TOLERANCE, check_rotation};
use crate::error::{check_finite, check_vector};
use crate::spatial::skew;
use crate::{OscError, Result};

/// Direction cosines x_r = (s1; s2; s3) (eq. 1.17): the three columns of the rotation matrix
/// S = (s1 s2 s3) (eq. 1.16), i.e. the unit vectors x, y, z of the end-effector frame expressed
/// in R0, stacked. The storage order is that of S in column-major order.
///
/// The type does not enforce orthonormality: [`DirectionCosines::to_rotation`] checks it and
/// [`DirectionCosines::to_rotation_projected`] projects onto the nearest rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectionCosines(SVector<f64, 9>);

impl DirectionCosines {
    /// Name used in error messages.
    pub const NAME: &'static str = "direction cosines";

    /// x_r from the rotation matrix S = (s1 s2 s3) (eq. 1.16–1.17). Never fails.
    #[inline]
    pub fn from_rotation(r: &Matrix3<f64>) -> Self {
        Self(SVector::<f64, 9>::from_column_slice(r.as_slice()))
    }

    /// x_r from a 9-vector (s1; s2; s3).
    #[inline]
    pub const fn from_vector(x_r: SVector<f64, 9>) -> Self {
        Self(x_r)
    }

    /// x_r from a slice of length 9, (s1; s2; s3).
    ///
    /// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`].
    pub fn from_slice(x_r: &[f64]) -> Result<Self> {
        check_vector("x_r", x_r, 9)?;
        Ok(Self(SVector::<f64, 9>::from_column_slice(x_r)))
    }

    /// The 9-vector (s1; s2; s3).
    #[inline]
    pub const fn as_vector(&self) -> &SVector<f64, 9> {
        &self.0
    }

    /// s1, the first column (x axis of the end-effector frame in R0).
    #[inline]
    pub fn s1(&self) -> Vector3<f64> {
        self.0.fixed_rows::<3>(0).into_owned()
    }

    /// s2, the second column (y axis of the end-effector frame in R0).
    #[inline]
    pub fn s2(&self) -> Vector3<f64> {
        self.0.fixed_rows::<3>(3).into_owned()
    }

    /// s3, the third column (z axis of the end-effector frame in R0).
    #[inline]
    pub fn s3(&self) -> Vector3<f64> {
        self.0.fixed_rows::<3>(6).into_owned()
    }

    /// The matrix (s1 s2 s3), unchecked.
    #[inline]
    pub fn to_matrix(&self) -> Matrix3<f64> {
        Matrix3::from_column_slice(self.0.as_slice())
    }

    /// The rotation matrix S = (s1 s2 s3), after checking that it is one: every entry of
    /// |SᵀS − I| and |det S − 1| must be at most [`ROTATION_TOLERANCE`]. The matrix is returned
    /// as stored (not re-orthonormalised).
    ///
    /// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] if (s1 s2 s3) is not a
    /// rotation matrix within the tolerance.
    pub fn to_rotation(&self) -> Result<Matrix3<f64>> {
        let s = self.to_matrix();
        check_rotation("x_r", &s, ROTATION_TOLERANCE)?;
        Ok(s)
    }

    /// The rotation matrix nearest to (s1 s2 s3) in the Frobenius norm (its orthogonal polar
    /// factor, restricted to det = +1): with the SVD M = U Σ Vᵀ, R = U diag(1, 1, d) Vᵀ where
    /// d = sign det(U Vᵀ). Use it to re-orthonormalise direction cosines that have drifted,
    /// e.g. after integrating ẋ_r = E_r ω. No heap allocation.
    ///
    /// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] if the smallest singular
    /// value is below 1e-12 times the largest (the nearest rotation is then not well defined),
    /// or if the SVD does not converge.
    pub fn to_rotation_projected(&self) -> Result<Matrix3<f64>> {
        let m = self.to_matrix();
        check_finite("x_r", m.as_slice())?;
        let not_projectable = |reason: &str| OscError::InvalidArgument {
            argument: "x_r",
            reason: format!("(s1 s2 s3) cannot be projected onto a rotation: {reason}"),
        };
        let svd = m
            .try_svd(true, true, f64::EPSILON, 200)
            .ok_or_else(|| not_projectable("the SVD did not converge"))?;
        let sigma_max = svd.singular_values.max();
        let sigma_min = svd.singular_values.min();
        if sigma_min <= 1e-12 * sigma_max {
            return Err(not_projectable(&format!(
                "it is (nearly) rank-deficient, singular values {:?}",
                svd.singular_values.as_slice()
            )));
        }
        let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
            return Err(not_projectable("the SVD did not return U and Vᵀ"));
        };
        let mut correction = Matrix3::identity();
        if (u * v_t).determinant() < 0.0 {
            // Flip the direction of the smallest singular value, so that det R = +1.
            let (i_min, _) = svd.singular_values.argmin();
            correction[(i_min, i_min)] = -1.0;
        }
        Ok(u * correction * v_t)
    }

    /// E_r for direction cosines (eq. 2.26): the 9×3 matrix (−ŝ1; −ŝ2; −ŝ3), so that
    /// ẋ_r = E_r ω, i.e. ṡ_i = ω × s_i = −ŝ_i ω (eq. 2.20–2.25). Never fails.
    pub fn e_r(&self) -> SMatrix<f64, 9, 3> {
        let mut e_r = SMatrix::<f64, 9, 3>::zeros();
        for (block, s) in [self.s1(), self.s2(), self.s3()].iter().enumerate() {
            e_r.fixed_view_mut::<3, 3>(3 * block, 0)
                .copy_from(&skew(&(-s)));
        }
        e_r
    }

    /// The left inverse E_r⁺ = ½ E_rᵀ = ½ (−ŝ1ᵀ −ŝ2ᵀ −ŝ3ᵀ) for direction cosines (eq. 2.42), a
    /// 3×9 matrix with ω = E_r⁺ ẋ_r.
    ///
    /// It relies on E_rᵀE_r = Σ ŝ_iᵀŝ_i = 3I − SSᵀ = 2I₃, true when S is orthonormal; for
    /// drifted direction cosines it is only approximately a left inverse.
    pub fn e_r_left_inverse(&self) -> SMatrix<f64, 3, 9> {
        0.5 * self.e_r().transpose()
    }
}

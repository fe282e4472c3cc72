//! Euler parameters (Olinde-Rodrigues parameters, unit quaternion; §1.3, eq. 1.22–1.26): the
//! 4-coordinate orientation representation, with E_r = ½λ̌ (eq. 2.29–2.30) and its left inverse
//! E_r⁺ = 4E_rᵀ = 2λ̌ᵀ (eq. 2.45).

use std::ops::Neg;

use nalgebra::{Matrix3, Matrix3x4, Matrix4x3, Vector3, Vector4};

use crate::error::check_finite;
use crate::{OscError, Result};

/// Largest admissible |λ0² + λ1² + λ2² + λ3² − 1| (eq. 1.24) where unit Euler parameters are
/// required ([`super::orientation_from_coordinates`], [`super::EulerParameterTracker::new`]).
pub const EULER_PARAMETERS_NORMALITY_TOLERANCE: f64 = 1e-6;

/// Euler parameters λ = (λ0, λ1, λ2, λ3) of a rotation by θ about the unit axis w (eq. 1.23):
/// λ0 = cos θ/2, (λ1, λ2, λ3) = w sin θ/2.
///
/// λ and −λ describe the same rotation (eq. 1.25 is quadratic in λ). The fields are public and
/// nothing enforces the normality condition (eq. 1.24); the conversions document what they
/// assume.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EulerParameters {
    /// λ0 = cos θ/2.
    pub l0: f64,
    /// λ1 = w1 sin θ/2.
    pub l1: f64,
    /// λ2 = w2 sin θ/2.
    pub l2: f64,
    /// λ3 = w3 sin θ/2.
    pub l3: f64,
}

impl Default for EulerParameters {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Neg for EulerParameters {
    type Output = Self;

    /// −λ: the same rotation, the other sign.
    #[inline]
    fn neg(self) -> Self {
        Self::new(-self.l0, -self.l1, -self.l2, -self.l3)
    }
}

/// The sign function of eq. 1.26: −1, 0 or +1 (sgn 0 = 0).
#[inline]
fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The four radicands of eq. 1.26 / eq. 1.27, in the order λ0, λ1, λ2, λ3:
/// 1 + s11 + s22 + s33, 1 + s11 − s22 − s33, 1 − s11 + s22 − s33, 1 − s11 − s22 + s33.
/// For a rotation matrix they equal 4λ_k²; for any matrix they add up to 4.
#[inline]
pub(super) fn radicands(r: &Matrix3<f64>) -> [f64; 4] {
    let (s11, s22, s33) = (r[(0, 0)], r[(1, 1)], r[(2, 2)]);
    [
        1.0 + s11 + s22 + s33,
        1.0 + s11 - s22 - s33,
        1.0 - s11 + s22 - s33,
        1.0 - s11 - s22 + s33,
    ]
}

/// One column of Table 1.1: λ computed from `r` through its `k`-th component, given
/// Δ_k = ±2√(radicand_k) (eq. 1.27; Δ_k = 4λ_k). `delta` must be nonzero.
///
/// λ_k = Δ_k/4 and the other three are (sum or difference of symmetric off-diagonal entries)/Δ_k,
/// using s32 − s23 = 4λ0λ1, s13 − s31 = 4λ0λ2, s21 − s12 = 4λ0λ3, s21 + s12 = 4λ1λ2,
/// s13 + s31 = 4λ1λ3, s32 + s23 = 4λ2λ3 (all from eq. 1.25).
#[inline]
pub(super) fn table_1_1_column(r: &Matrix3<f64>, k: usize, delta: f64) -> EulerParameters {
    let s = |i: usize, j: usize| r[(i - 1, j - 1)];
    let d = delta;
    match k {
        0 => EulerParameters::new(
            d / 4.0,
            (s(3, 2) - s(2, 3)) / d,
            (s(1, 3) - s(3, 1)) / d,
            (s(2, 1) - s(1, 2)) / d,
        ),
        1 => EulerParameters::new(
            (s(3, 2) - s(2, 3)) / d,
            d / 4.0,
            (s(2, 1) + s(1, 2)) / d,
            (s(1, 3) + s(3, 1)) / d,
        ),
        2 => EulerParameters::new(
            (s(1, 3) - s(3, 1)) / d,
            (s(2, 1) + s(1, 2)) / d,
            d / 4.0,
            (s(3, 2) + s(2, 3)) / d,
        ),
        _ => EulerParameters::new(
            (s(2, 1) - s(1, 2)) / d,
            (s(1, 3) + s(3, 1)) / d,
            (s(3, 2) + s(2, 3)) / d,
            d / 4.0,
        ),
    }
}

impl EulerParameters {
    /// Name used in error messages.
    pub const NAME: &'static str = "Euler parameters";

    /// The identity rotation, λ = (1, 0, 0, 0).
    pub const IDENTITY: Self = Self::new(1.0, 0.0, 0.0, 0.0);

    /// λ = (λ0, λ1, λ2, λ3), unchecked.
    #[inline]
    pub const fn new(l0: f64, l1: f64, l2: f64, l3: f64) -> Self {
        Self { l0, l1, l2, l3 }
    }

    /// From the array (λ0, λ1, λ2, λ3), unchecked.
    #[inline]
    pub const fn from_array(x: &[f64; 4]) -> Self {
        Self::new(x[0], x[1], x[2], x[3])
    }

    /// The array (λ0, λ1, λ2, λ3).
    #[inline]
    pub const fn to_array(&self) -> [f64; 4] {
        [self.l0, self.l1, self.l2, self.l3]
    }

    /// The 4-vector (λ0, λ1, λ2, λ3).
    #[inline]
    pub fn to_vector(&self) -> Vector4<f64> {
        Vector4::new(self.l0, self.l1, self.l2, self.l3)
    }

    /// The vector part (λ1, λ2, λ3) = w sin θ/2.
    #[inline]
    pub fn vector_part(&self) -> Vector3<f64> {
        Vector3::new(self.l1, self.l2, self.l3)
    }

    /// The rotation by `angle` θ about `axis` w (eq. 1.23): λ0 = cos θ/2,
    /// (λ1, λ2, λ3) = w sin θ/2. `axis` need not be unit; it is normalised.
    ///
    /// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] for a zero axis.
    pub fn from_axis_angle(axis: &Vector3<f64>, angle: f64) -> Result<Self> {
        check_finite("axis", axis.as_slice())?;
        check_finite("angle", &[angle])?;
        // Scale by the largest magnitude first, so that the norm can neither overflow nor
        // underflow.
        let largest = axis.amax();
        if largest == 0.0 {
            return Err(OscError::InvalidArgument {
                argument: "axis",
                reason: "the rotation axis must be a nonzero vector".into(),
            });
        }
        let scaled = axis / largest;
        let w = scaled / scaled.norm();
        let (s, c) = (0.5 * angle).sin_cos();
        Ok(Self::new(c, w.x * s, w.y * s, w.z * s))
    }

    /// λ0² + λ1² + λ2² + λ3², which is 1 for Euler parameters (normality condition, eq. 1.24).
    #[inline]
    pub fn norm_squared(&self) -> f64 {
        self.l0 * self.l0 + self.l1 * self.l1 + self.l2 * self.l2 + self.l3 * self.l3
    }

    /// Whether |λ0² + λ1² + λ2² + λ3² − 1| ≤ `tolerance` (eq. 1.24). False for NaN.
    #[inline]
    pub fn is_normalized(&self, tolerance: f64) -> bool {
        (self.norm_squared() - 1.0).abs() <= tolerance
    }

    /// λ / ‖λ‖, which satisfies eq. 1.24.
    ///
    /// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] for λ = 0.
    pub fn normalized(&self) -> Result<Self> {
        check_finite("lambda", &self.to_array())?;
        // Scale by the largest magnitude first, so that squaring can neither overflow nor
        // underflow.
        let largest = self.to_array().iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if largest == 0.0 {
            return Err(OscError::InvalidArgument {
                argument: "lambda",
                reason: "Euler parameters (0, 0, 0, 0) cannot be normalised".into(),
            });
        }
        let scaled = self.scaled(1.0 / largest);
        Ok(scaled.scaled(1.0 / scaled.norm_squared().sqrt()))
    }

    /// λ · `factor`.
    #[inline]
    pub(super) fn scaled(&self, factor: f64) -> Self {
        Self::new(
            self.l0 * factor,
            self.l1 * factor,
            self.l2 * factor,
            self.l3 * factor,
        )
    }

    /// The Euclidean inner product λ·μ (positive when λ and μ have the "same sign").
    #[inline]
    pub fn dot(&self, other: &Self) -> f64 {
        self.l0 * other.l0 + self.l1 * other.l1 + self.l2 * other.l2 + self.l3 * other.l3
    }

    /// The rotation matrix of eq. 1.25. Assumes λ is unit (eq. 1.24); for a non-unit λ the
    /// result is not orthonormal.
    pub fn to_rotation(&self) -> Matrix3<f64> {
        let Self { l0, l1, l2, l3 } = *self;
        #[rustfmt::skip]
        let r = Matrix3::new(
            2.0 * (l0 * l0 + l1 * l1) - 1.0, 2.0 * (l1 * l2 - l0 * l3),       2.0 * (l1 * l3 + l0 * l2),
            2.0 * (l1 * l2 + l0 * l3),       2.0 * (l0 * l0 + l2 * l2) - 1.0, 2.0 * (l2 * l3 - l0 * l1),
            2.0 * (l1 * l3 - l0 * l2),       2.0 * (l2 * l3 + l0 * l1),       2.0 * (l0 * l0 + l3 * l3) - 1.0,
        );
        r
    }

    /// Euler parameters with λ0 ≥ 0 exactly as eq. 1.26 gives them:
    /// λ0 = ½√(s11 + s22 + s33 + 1), λ1 = ½ sgn(s32 − s23) √(s11 − s22 − s33 + 1), and so on.
    ///
    /// Provided as the reference for the formula of the notes; prefer
    /// [`EulerParameters::from_rotation`]. It is numerically poor in two ways:
    ///
    /// * each component comes from its own radicand 4λ_k², a sum of diagonal entries that
    ///   cancels when λ_k is small, so a small λ_k has an absolute error of order √ε ≈ 1e-8
    ///   (instead of ε);
    /// * the signs come from differences of off-diagonal entries equal to 4λ0λ_k, so near
    ///   θ = π (λ0 → 0) they are decided by round-off and the result may not describe `r` at
    ///   all; at θ = π exactly, sgn(0) = 0 wipes out the vector part.
    ///
    /// The only deviation from the printed formula: radicands that round-off makes slightly
    /// negative are clamped to 0 (otherwise √ would give NaN, e.g. at θ = 0).
    ///
    /// Errors: [`OscError::NonFinite`].
    pub fn from_rotation_eq_1_26(r: &Matrix3<f64>) -> Result<Self> {
        check_finite("r", r.as_slice())?;
        let s = |i: usize, j: usize| r[(i - 1, j - 1)];
        let root = |x: f64| 0.5 * x.max(0.0).sqrt();
        let [q0, q1, q2, q3] = radicands(r);
        Ok(Self::new(
            root(q0),
            sgn(s(3, 2) - s(2, 3)) * root(q1),
            sgn(s(1, 3) - s(3, 1)) * root(q2),
            sgn(s(2, 1) - s(1, 2)) * root(q3),
        ))
    }

    /// Euler parameters of the rotation matrix `r`, with the sign convention of eq. 1.26
    /// (λ0 ≥ 0, i.e. θ ∈ [0, π]), computed robustly.
    ///
    /// The component k with the largest radicand 4λ_k² (eq. 1.27) is computed from the
    /// diagonal, λ_k = ½√radicand_k, and the other three from the column k of Table 1.1. Since
    /// the four radicands of any matrix add up to 4, the chosen one is at least 1 (|λ_k| ≥ ½,
    /// Lemma 1) and no division is ill-conditioned, including at θ = π. The result is then
    /// normalised (eq. 1.24) and its sign chosen so that λ0 ≥ 0 (at λ0 = 0 either sign is
    /// correct and the one with λ_k > 0 is returned).
    ///
    /// `r` is assumed to be a rotation matrix; only finiteness is checked. Any finite `r` (short
    /// of entries so large, ≳ 1e300, that the radicands overflow) gives finite, unit Euler
    /// parameters.
    ///
    /// Errors: [`OscError::NonFinite`].
    pub fn from_rotation(r: &Matrix3<f64>) -> Result<Self> {
        check_finite("r", r.as_slice())?;
        let q = radicands(r);
        let mut k = 0;
        for i in 1..4 {
            if q[i] > q[k] {
                k = i;
            }
        }
        let lambda = table_1_1_column(r, k, 2.0 * q[k].sqrt());
        let lambda = lambda.scaled(1.0 / lambda.norm_squared().sqrt());
        Ok(if lambda.l0 < 0.0 { -lambda } else { lambda })
    }

    /// λ̌ of eq. 2.29, the 4×3 matrix with λ̇ = ½ λ̌ ω (eq. 2.28), ω in R0:
    ///
    /// ```text
    /// ⎛ −λ1  −λ2  −λ3 ⎞
    /// ⎜  λ0   λ3  −λ2 ⎟
    /// ⎜ −λ3   λ0   λ1 ⎟
    /// ⎝  λ2  −λ1   λ0 ⎠
    /// ```
    ///
    /// For unit λ its columns are orthonormal: λ̌ᵀλ̌ = I₃ (eq. 2.44).
    pub fn lambda_check(&self) -> Matrix4x3<f64> {
        let Self { l0, l1, l2, l3 } = *self;
        #[rustfmt::skip]
        let check = Matrix4x3::new(
            -l1, -l2, -l3,
            l0,  l3,  -l2,
            -l3, l0,  l1,
            l2,  -l1, l0,
        );
        check
    }

    /// E_r for Euler parameters (eq. 2.30): E_r = ½ λ̌ (4×3), so that λ̇ = E_r ω. Never fails.
    #[inline]
    pub fn e_r(&self) -> Matrix4x3<f64> {
        0.5 * self.lambda_check()
    }

    /// The left inverse E_r⁺ = 4 E_rᵀ = 2 λ̌ᵀ for Euler parameters (eq. 2.45), a 3×4 matrix with
    /// ω = E_r⁺ λ̇. It is a left inverse for unit λ (eq. 2.44).
    #[inline]
    pub fn e_r_left_inverse(&self) -> Matrix3x4<f64> {
        2.0 * self.lambda_check().transpose()
    }
}

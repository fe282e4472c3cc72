//! Position representations (§1.3): cylindrical and spherical coordinates, with E_p
//! (eq. 2.18, 2.19) and E_p⁻¹ (eq. 2.40, 2.41). Cartesian coordinates need no type: x_p = p and
//! E_p = E_p⁻¹ = I₃ (§2.1.3, §2.2.2).

use nalgebra::{Matrix3, Vector3};

use crate::error::check_finite;
use crate::{OscError, Result};

/// E_p does not exist where ρ (cylindrical) or ρ sin φ (spherical) is this close to zero (in the
/// length unit of the model, normally metres): |ρ| ≤ 1e-12 is reported as
/// [`OscError::SingularRepresentation`] rather than returning entries of size 1/ρ.
pub const POSITION_SINGULARITY_TOLERANCE: f64 = 1e-12;

/// Cylindrical coordinates x_p = (ρ, θ, z): x = ρ cos θ, y = ρ sin θ, z = z (§2.1.3).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Cylindrical {
    /// Distance ρ from the z axis.
    pub rho: f64,
    /// Azimuth θ about the z axis, from the x axis.
    pub theta: f64,
    /// Height z.
    pub z: f64,
}

impl Cylindrical {
    /// Name used in error messages.
    pub const NAME: &'static str = "cylindrical coordinates";

    /// (ρ, θ, z).
    #[inline]
    pub const fn new(rho: f64, theta: f64, z: f64) -> Self {
        Self { rho, theta, z }
    }

    /// From the array (ρ, θ, z).
    #[inline]
    pub const fn from_array(x: &[f64; 3]) -> Self {
        Self::new(x[0], x[1], x[2])
    }

    /// The array (ρ, θ, z).
    #[inline]
    pub const fn to_array(&self) -> [f64; 3] {
        [self.rho, self.theta, self.z]
    }

    /// The cylindrical coordinates of the point `p`: ρ = √(x² + y²) ≥ 0, θ = atan2(y, x) ∈
    /// [−π, π], z. On the z axis (ρ = 0) θ is returned as 0.
    #[inline]
    pub fn from_cartesian(p: &Vector3<f64>) -> Self {
        Self::new(p.x.hypot(p.y), p.y.atan2(p.x), p.z)
    }

    /// The point (ρ cos θ, ρ sin θ, z).
    #[inline]
    pub fn to_cartesian(&self) -> Vector3<f64> {
        let (s, c) = self.theta.sin_cos();
        Vector3::new(self.rho * c, self.rho * s, self.z)
    }

    /// E_p for cylindrical coordinates (eq. 2.18): ẋ_p = E_p v.
    ///
    /// ```text
    /// ⎛  cos θ     sin θ    0 ⎞
    /// ⎜ −sin θ/ρ   cos θ/ρ  0 ⎟
    /// ⎝  0         0        1 ⎠
    /// ```
    ///
    /// Errors: [`OscError::SingularRepresentation`] for |ρ| ≤
    /// [`POSITION_SINGULARITY_TOLERANCE`] (on the z axis θ̇ is not defined),
    /// [`OscError::NonFinite`] for NaN/inf coordinates.
    pub fn e_p(&self) -> Result<Matrix3<f64>> {
        check_finite("x_p", &self.to_array())?;
        if self.rho.abs() <= POSITION_SINGULARITY_TOLERANCE {
            return Err(OscError::SingularRepresentation {
                representation: Self::NAME,
                detail: format!(
                    "ρ = {:e} (|ρ| ≤ {POSITION_SINGULARITY_TOLERANCE:e}): the point is on the z \
                     axis, where θ̇ is not defined",
                    self.rho
                ),
            });
        }
        let (s, c) = self.theta.sin_cos();
        let inv_rho = 1.0 / self.rho;
        #[rustfmt::skip]
        let e_p = Matrix3::new(
            c,            s,           0.0,
            -s * inv_rho, c * inv_rho, 0.0,
            0.0,          0.0,         1.0,
        );
        Ok(e_p)
    }

    /// E_p⁻¹ for cylindrical coordinates (eq. 2.40, corrected): v = E_p⁻¹ ẋ_p; this is the
    /// Jacobian ∂(x, y, z)/∂(ρ, θ, z).
    ///
    /// ```text
    /// ⎛ cos θ  −ρ sin θ  0 ⎞
    /// ⎜ sin θ   ρ cos θ  0 ⎟
    /// ⎝ 0       0        1 ⎠
    /// ```
    ///
    /// Misprint in the notes: eq. 2.40 prints entry (2,1) as −sin θ; the derivative of
    /// y = ρ sin θ with respect to ρ is +sin θ (with −sin θ, E_p⁻¹E_p ≠ I).
    ///
    /// Finite for every finite input; of rank 2 at ρ = 0.
    pub fn e_p_inverse(&self) -> Matrix3<f64> {
        let (s, c) = self.theta.sin_cos();
        let rho = self.rho;
        #[rustfmt::skip]
        let e_p_inverse = Matrix3::new(
            c,   -rho * s, 0.0,
            s,   rho * c,  0.0,
            0.0, 0.0,      1.0,
        );
        e_p_inverse
    }
}

/// Spherical coordinates x_p = (ρ, θ, φ): x = ρ cos θ sin φ, y = ρ sin θ sin φ, z = ρ cos φ
/// (§2.1.3). θ is the azimuth about z, φ the polar angle from the z axis. (§1.3 calls the
/// radius r; §2.1.3 calls it ρ.)
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Spherical {
    /// Distance ρ from the origin.
    pub rho: f64,
    /// Azimuth θ about the z axis, from the x axis.
    pub theta: f64,
    /// Polar angle φ from the z axis.
    pub phi: f64,
}

impl Spherical {
    /// Name used in error messages.
    pub const NAME: &'static str = "spherical coordinates";

    /// (ρ, θ, φ).
    #[inline]
    pub const fn new(rho: f64, theta: f64, phi: f64) -> Self {
        Self { rho, theta, phi }
    }

    /// From the array (ρ, θ, φ).
    #[inline]
    pub const fn from_array(x: &[f64; 3]) -> Self {
        Self::new(x[0], x[1], x[2])
    }

    /// The array (ρ, θ, φ).
    #[inline]
    pub const fn to_array(&self) -> [f64; 3] {
        [self.rho, self.theta, self.phi]
    }

    /// The spherical coordinates of the point `p`: ρ = ‖p‖ ≥ 0, θ = atan2(y, x) ∈ [−π, π],
    /// φ = atan2(√(x² + y²), z) ∈ [0, π]. Undefined angles (on the z axis, at the origin) are
    /// returned as 0.
    #[inline]
    pub fn from_cartesian(p: &Vector3<f64>) -> Self {
        let rho_xy = p.x.hypot(p.y);
        Self::new(rho_xy.hypot(p.z), p.y.atan2(p.x), rho_xy.atan2(p.z))
    }

    /// The point (ρ cos θ sin φ, ρ sin θ sin φ, ρ cos φ).
    #[inline]
    pub fn to_cartesian(&self) -> Vector3<f64> {
        let (st, ct) = self.theta.sin_cos();
        let (sp, cp) = self.phi.sin_cos();
        self.rho * Vector3::new(ct * sp, st * sp, cp)
    }

    /// E_p for spherical coordinates (eq. 2.19): ẋ_p = E_p v.
    ///
    /// ```text
    /// ⎛  cos θ sin φ        sin θ sin φ        cos φ   ⎞
    /// ⎜ −sin θ/(ρ sin φ)    cos θ/(ρ sin φ)    0       ⎟
    /// ⎝  cos θ cos φ/ρ      sin θ cos φ/ρ     −sin φ/ρ ⎠
    /// ```
    ///
    /// Errors: [`OscError::SingularRepresentation`] for |ρ sin φ| ≤
    /// [`POSITION_SINGULARITY_TOLERANCE`] (on the z axis, including the origin),
    /// [`OscError::NonFinite`] for NaN/inf coordinates.
    pub fn e_p(&self) -> Result<Matrix3<f64>> {
        check_finite("x_p", &self.to_array())?;
        let (st, ct) = self.theta.sin_cos();
        let (sp, cp) = self.phi.sin_cos();
        let rho_sin_phi = self.rho * sp;
        // |ρ| ≥ |ρ sin φ|, so this also guards the 1/ρ of the third row.
        if rho_sin_phi.abs() <= POSITION_SINGULARITY_TOLERANCE {
            return Err(OscError::SingularRepresentation {
                representation: Self::NAME,
                detail: format!(
                    "ρ sin φ = {rho_sin_phi:e} (ρ = {:e}, φ = {}; |ρ sin φ| ≤ \
                     {POSITION_SINGULARITY_TOLERANCE:e}): the point is on the z axis, where θ̇ is \
                     not defined",
                    self.rho, self.phi
                ),
            });
        }
        let inv_rho = 1.0 / self.rho;
        let inv_rho_sin_phi = 1.0 / rho_sin_phi;
        #[rustfmt::skip]
        let e_p = Matrix3::new(
            ct * sp,                st * sp,                 cp,
            -st * inv_rho_sin_phi,  ct * inv_rho_sin_phi,    0.0,
            ct * cp * inv_rho,      st * cp * inv_rho,       -sp * inv_rho,
        );
        Ok(e_p)
    }

    /// E_p⁻¹ for spherical coordinates (eq. 2.41, corrected): v = E_p⁻¹ ẋ_p; this is the
    /// Jacobian ∂(x, y, z)/∂(ρ, θ, φ).
    ///
    /// ```text
    /// ⎛ cos θ sin φ   −ρ sin θ sin φ   ρ cos θ cos φ ⎞
    /// ⎜ sin θ sin φ    ρ cos θ sin φ   ρ sin θ cos φ ⎟
    /// ⎝ cos φ          0              −ρ sin φ       ⎠
    /// ```
    ///
    /// Misprint in the notes: eq. 2.41 prints entry (1,2) as +ρ sin θ sin φ and entry (2,1) as
    /// −sin θ sin φ; differentiating x = ρ cos θ sin φ and y = ρ sin θ sin φ gives the signs
    /// above (with the printed signs, E_p⁻¹E_p ≠ I).
    ///
    /// Finite for every finite input; rank-deficient at ρ sin φ = 0.
    pub fn e_p_inverse(&self) -> Matrix3<f64> {
        let (st, ct) = self.theta.sin_cos();
        let (sp, cp) = self.phi.sin_cos();
        let rho = self.rho;
        #[rustfmt::skip]
        let e_p_inverse = Matrix3::new(
            ct * sp, -rho * st * sp, rho * ct * cp,
            st * sp, rho * ct * sp,  rho * st * cp,
            cp,      0.0,            -rho * sp,
        );
        e_p_inverse
    }
}

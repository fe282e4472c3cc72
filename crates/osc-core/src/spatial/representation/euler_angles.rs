//! ZXZ Euler angles (§1.3, eq. 1.18–1.21): the minimal 3-coordinate orientation
//! representation, with E_r (eq. 2.27) and E_r⁻¹ (eq. 2.43), and the conversions to and from
//! Euler parameters (eq. 1.28).

use std::f64::consts::PI;

use nalgebra::Matrix3;

use super::EulerParameters;
use crate::error::check_finite;
use crate::{OscError, Result};

/// ZXZ Euler angles are treated as singular where sin²θ ≤ 1e-12, i.e. |sin θ| ≤ 1e-6.
///
/// In [`EulerAngles::from_rotation`] the test is 1 − s33² ≤ 1e-12 (s33 = cos θ, so this is
/// |s33| ≥ 1 − 5·10⁻¹³ approximately); in [`EulerAngles::e_r`] and
/// [`EulerAngles::from_euler_parameters`] it is sin²θ ≤ 1e-12. Near this set only ψ + φ
/// (θ ≈ 0) or ψ − φ (θ ≈ π) is well determined, and E_r has entries of size 1/sin θ ≤ 10⁶.
pub const EULER_ANGLES_SINGULARITY_TOLERANCE: f64 = 1e-12;

/// ZXZ Euler angles (ψ, θ, φ): S = S_ψ S_θ S_φ (eq. 1.18), a rotation ψ about z, then θ about
/// the new x, then φ about the new z.
///
/// [`EulerAngles::from_rotation`] returns ψ, φ ∈ [−π, π] and θ ∈ (0, π); any real values are
/// accepted elsewhere.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EulerAngles {
    /// ψ, first rotation, about z.
    pub psi: f64,
    /// θ, second rotation, about the new x axis.
    pub theta: f64,
    /// φ, third rotation, about the new z axis.
    pub phi: f64,
}

/// `angle` wrapped into (−π, π].
#[inline]
fn wrap_angle(angle: f64) -> f64 {
    let mut a = angle;
    if a > PI {
        a -= 2.0 * PI;
    } else if a <= -PI {
        a += 2.0 * PI;
    }
    a
}

impl EulerAngles {
    /// Name used in error messages.
    pub const NAME: &'static str = "ZXZ Euler angles";

    /// (ψ, θ, φ).
    #[inline]
    pub const fn new(psi: f64, theta: f64, phi: f64) -> Self {
        Self { psi, theta, phi }
    }

    /// From the array (ψ, θ, φ).
    #[inline]
    pub const fn from_array(x: &[f64; 3]) -> Self {
        Self::new(x[0], x[1], x[2])
    }

    /// The array (ψ, θ, φ).
    #[inline]
    pub const fn to_array(&self) -> [f64; 3] {
        [self.psi, self.theta, self.phi]
    }

    /// Whether sin²θ ≤ [`EULER_ANGLES_SINGULARITY_TOLERANCE`] (θ ≈ kπ), where E_r does not
    /// exist.
    #[inline]
    pub fn is_singular(&self) -> bool {
        let s = self.theta.sin();
        s.is_nan() || s * s <= EULER_ANGLES_SINGULARITY_TOLERANCE
    }

    /// The rotation matrix S = S_ψ S_θ S_φ (eq. 1.18), in the closed form of eq. 1.19:
    ///
    /// ```text
    /// ⎛ cψcφ − sψcθsφ   −cψsφ − sψcθcφ    sψsθ ⎞
    /// ⎜ sψcφ + cψcθsφ   −sψsφ + cψcθcφ   −cψsθ ⎟
    /// ⎝ sθsφ             sθcφ              cθ   ⎠
    /// ```
    pub fn to_rotation(&self) -> Matrix3<f64> {
        let (sps, cps) = self.psi.sin_cos();
        let (st, ct) = self.theta.sin_cos();
        let (sph, cph) = self.phi.sin_cos();
        #[rustfmt::skip]
        let r = Matrix3::new(
            cps * cph - sps * ct * sph, -cps * sph - sps * ct * cph, sps * st,
            sps * cph + cps * ct * sph, -sps * sph + cps * ct * cph, -cps * st,
            st * sph,                   st * cph,                    ct,
        );
        r
    }

    /// The ZXZ Euler angles of the rotation matrix `r` (eq. 1.21), with θ ∈ (0, π) and
    /// ψ, φ ∈ [−π, π].
    ///
    /// Computed as ψ = atan2(s13, −s23), θ = atan2(√(s31² + s32²), s33), φ = atan2(s31, s32).
    /// For a rotation matrix with sin θ > 0 this equals eq. 1.21: s13 = sψ sθ, −s23 = cψ sθ,
    /// s31 = sθ sφ, s32 = sθ cφ and s13² + s23² = s31² + s32² = 1 − s33², so
    /// atan2(s13, −s23) = sgn(s13) arccos(−s23/√(1 − s33²)) and likewise for θ and φ. The
    /// atan2 form is accurate where arccos is ill-conditioned (near its ends) and needs no
    /// normalisation; it also gives ψ = π (not sgn(0)·π = 0) when s13 = 0, −s23 < 0.
    ///
    /// Misprint in the notes: eq. 1.21 prints φ = sgn(s31) arccos(−s32/√(1 − s33²)); since
    /// s32 = sθ cφ (eq. 1.19) the argument is +s32/√(1 − s33²).
    ///
    /// `r` is assumed to be a rotation matrix; only finiteness is checked.
    ///
    /// Errors: [`OscError::SingularRepresentation`] when 1 − s33² ≤
    /// [`EULER_ANGLES_SINGULARITY_TOLERANCE`] (s33 ≈ ±1, θ ≈ 0 or π: only ψ ± φ is defined),
    /// [`OscError::NonFinite`].
    pub fn from_rotation(r: &Matrix3<f64>) -> Result<Self> {
        check_finite("r", r.as_slice())?;
        let s = |i: usize, j: usize| r[(i - 1, j - 1)];
        let s33 = s(3, 3);
        let sin_squared = 1.0 - s33 * s33;
        if sin_squared <= EULER_ANGLES_SINGULARITY_TOLERANCE {
            return Err(OscError::SingularRepresentation {
                representation: Self::NAME,
                detail: format!(
                    "s33 = {s33} (1 − s33² = {sin_squared:e} ≤ \
                     {EULER_ANGLES_SINGULARITY_TOLERANCE:e}): θ = 0 or π, only ψ ± φ is defined"
                ),
            });
        }
        let psi = s(1, 3).atan2(-s(2, 3));
        let theta = s(3, 1).hypot(s(3, 2)).atan2(s33);
        let phi = s(3, 1).atan2(s(3, 2));
        Ok(Self::new(psi, theta, phi))
    }

    /// E_r for ZXZ Euler angles (eq. 2.27): ẋ_r = (ψ̇, θ̇, φ̇) = E_r ω, ω in R0.
    ///
    /// ```text
    /// ⎛ −sψ cθ/sθ   cψ cθ/sθ   1 ⎞
    /// ⎜  cψ         sψ         0 ⎟
    /// ⎝  sψ/sθ     −cψ/sθ      0 ⎠
    /// ```
    ///
    /// Errors: [`OscError::SingularRepresentation`] when sin²θ ≤
    /// [`EULER_ANGLES_SINGULARITY_TOLERANCE`], [`OscError::NonFinite`].
    pub fn e_r(&self) -> Result<Matrix3<f64>> {
        check_finite("x_r", &self.to_array())?;
        let (st, ct) = self.theta.sin_cos();
        if st * st <= EULER_ANGLES_SINGULARITY_TOLERANCE {
            return Err(OscError::SingularRepresentation {
                representation: Self::NAME,
                detail: format!(
                    "θ = {} (sin²θ = {:e} ≤ {EULER_ANGLES_SINGULARITY_TOLERANCE:e}): E_r has \
                     1/sin θ entries",
                    self.theta,
                    st * st
                ),
            });
        }
        let (sps, cps) = self.psi.sin_cos();
        let inv_st = 1.0 / st;
        #[rustfmt::skip]
        let e_r = Matrix3::new(
            -sps * ct * inv_st, cps * ct * inv_st, 1.0,
            cps,                sps,               0.0,
            sps * inv_st,       -cps * inv_st,     0.0,
        );
        Ok(e_r)
    }

    /// E_r⁻¹ for ZXZ Euler angles (eq. 2.43): ω = E_r⁻¹ (ψ̇, θ̇, φ̇). Its columns are the
    /// rotation axes z, S_ψ x and S_ψ S_θ z in R0:
    ///
    /// ```text
    /// ⎛ 0   cψ    sψ sθ ⎞
    /// ⎜ 0   sψ   −cψ sθ ⎟
    /// ⎝ 1   0     cθ    ⎠
    /// ```
    ///
    /// Finite for every input; of rank 2 at sin θ = 0.
    pub fn e_r_inverse(&self) -> Matrix3<f64> {
        let (sps, cps) = self.psi.sin_cos();
        let (st, ct) = self.theta.sin_cos();
        #[rustfmt::skip]
        let e_r_inverse = Matrix3::new(
            0.0, cps, sps * st,
            0.0, sps, -cps * st,
            1.0, 0.0, ct,
        );
        e_r_inverse
    }

    /// The Euler parameters of the same rotation (eq. 1.28):
    /// λ0 = cos θ/2 cos (ψ+φ)/2, λ1 = sin θ/2 cos (ψ−φ)/2, λ2 = sin θ/2 sin (ψ−φ)/2,
    /// λ3 = cos θ/2 sin (ψ+φ)/2. Defined everywhere, including θ = kπ.
    pub fn to_euler_parameters(&self) -> EulerParameters {
        let (sh, ch) = (0.5 * self.theta).sin_cos();
        let (ss, cs) = (0.5 * (self.psi + self.phi)).sin_cos();
        let (sd, cd) = (0.5 * (self.psi - self.phi)).sin_cos();
        EulerParameters::new(ch * cs, sh * cd, sh * sd, ch * ss)
    }

    /// The ZXZ Euler angles of the rotation described by `lambda`, inverting eq. 1.28:
    /// (ψ + φ)/2 = atan2(λ3, λ0), (ψ − φ)/2 = atan2(λ2, λ1),
    /// θ/2 = atan2(√(λ1² + λ2²), √(λ0² + λ3²)) ∈ [0, π/2]; ψ and φ are then wrapped into
    /// (−π, π]. The result does not depend on the sign or the norm of λ and agrees with
    /// [`EulerAngles::from_rotation`] of eq. 1.25 (up to 2π at the ends of the ranges).
    ///
    /// Errors: [`OscError::SingularRepresentation`] where sin²θ = 4(λ1² + λ2²)(λ0² + λ3²)/‖λ‖⁴
    /// ≤ [`EULER_ANGLES_SINGULARITY_TOLERANCE`] (only ψ ± φ is defined),
    /// [`OscError::NonFinite`], [`OscError::InvalidArgument`] for λ = 0.
    pub fn from_euler_parameters(lambda: &EulerParameters) -> Result<Self> {
        // Normalising makes a and b exact sin²(θ/2) and cos²(θ/2) (and rejects λ = 0).
        let EulerParameters { l0, l1, l2, l3 } = lambda.normalized()?;
        let a = l1 * l1 + l2 * l2; // sin²(θ/2)
        let b = l0 * l0 + l3 * l3; // cos²(θ/2)
        let sin_squared = 4.0 * a * b;
        if sin_squared <= EULER_ANGLES_SINGULARITY_TOLERANCE {
            return Err(OscError::SingularRepresentation {
                representation: Self::NAME,
                detail: format!(
                    "sin²θ = {sin_squared:e} ≤ {EULER_ANGLES_SINGULARITY_TOLERANCE:e}: θ = 0 or \
                     π, only ψ ± φ is defined"
                ),
            });
        }
        let half_sum = l3.atan2(l0);
        let half_difference = l2.atan2(l1);
        let theta = 2.0 * a.sqrt().atan2(b.sqrt());
        Ok(Self::new(
            wrap_angle(half_sum + half_difference),
            theta,
            wrap_angle(half_sum - half_difference),
        ))
    }
}

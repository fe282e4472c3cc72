//! Representations of the end-effector configuration (§1.3) and their matrices E(x) and E⁺(x)
//! (§2.1.2–2.1.4 and §2.2.1–2.2.3).
//!
//! The end-effector configuration is x = (x_p; x_r) (eq. 1.15): position coordinates x_p and
//! orientation coordinates x_r. The basic kinematic model works with δx0 = (δp; δΦ), the linear
//! and angular velocities (v; ω) of eq. 2.8, *linear part first*. A representation is tied to it
//! by ẋ = E(x) (v; ω) (eq. 2.16, 2.35) with the block-diagonal
//! E(x) = diag(E_p(x_p), E_r(x_r)) of eq. 2.17, and back by (v; ω) = E⁺(x) ẋ (eq. 2.37, 2.39).
//!
//! | representation | type | coordinates | m | E | E⁺ |
//! |---|---|---|---|---|---|
//! | Cartesian | — | (x, y, z) | 3 | I₃ | I₃ |
//! | cylindrical | [`Cylindrical`] | (ρ, θ, z) | 3 | eq. 2.18 | eq. 2.40 |
//! | spherical | [`Spherical`] | (ρ, θ, φ) | 3 | eq. 2.19 | eq. 2.41 |
//! | direction cosines | [`DirectionCosines`] | (s1; s2; s3) | 9 | eq. 2.26 | eq. 2.42 |
//! | ZXZ Euler angles | [`EulerAngles`] | (ψ, θ, φ) | 3 | eq. 2.27 | eq. 2.43 |
//! | Euler parameters | [`EulerParameters`] | (λ0, λ1, λ2, λ3) | 4 | eq. 2.30 | eq. 2.45 |
//!
//! All vectors (positions, angular velocities) are expressed in the reference frame R0; ω is the
//! angular velocity of the end-effector frame in R0, so a rotation matrix evolves as Ṡ = ω̂ S.
//!
//! The typed API ([`Cylindrical`], [`EulerAngles`], …) works on fixed-size nalgebra types and
//! never allocates. The enums [`PositionRepresentation`] and [`OrientationRepresentation`] and the
//! free functions of this module select a representation at run time and work on slices; the
//! only dynamically sized object is the combined E / E⁺, which is written into a matrix the
//! caller allocates once ([`representation_matrix`], [`representation_left_inverse`]).
//!
//! Euler parameters computed from a rotation matrix alone are only defined up to sign; to follow
//! them continuously along a trajectory use [`EulerParameterTracker`] (Lemma 1, Table 1.1).
//!
//! ## Singularities
//!
//! E(x) does not exist where a representation is singular: cylindrical coordinates at ρ = 0,
//! spherical coordinates at ρ sin φ = 0, ZXZ Euler angles at sin θ = 0 (s33 = ±1). There the
//! functions that build E return [`OscError::SingularRepresentation`] instead of producing inf or
//! NaN. The closed-form inverses E⁻¹ (eq. 2.40, 2.41, 2.43) stay finite at those points — they
//! are the derivative of the coordinates-to-(p, S) map, which exists everywhere — but they lose
//! rank there, so they are no longer a left inverse of anything. They never fail on finite input.
//!
//! ## Misprints in the notes
//!
//! The notes were extracted from a PDF; the implementation follows the mathematics. Where the
//! printed formula is wrong the doc comment of the function says so. Summary:
//!
//! * eq. 1.21: φ = sgn(s31) arccos(**+**s32 / √(1 − s33²)) (printed with −s32);
//! * eq. 2.40: entry (2,1) of E_p⁻¹ for cylindrical coordinates is **+** sin θ;
//! * eq. 2.41: entries (1,2) and (2,1) of E_p⁻¹ for spherical coordinates are −ρ sin θ sin φ and
//!   **+** sin θ sin φ (printed with the signs exchanged);
//! * §2.2.3 writes x_r = (ŝ1ᵀ ŝ2ᵀ ŝ3ᵀ)ᵀ; the hats do not belong there (x_r stacks s1, s2, s3).

mod direction_cosines;
mod euler_angles;
mod euler_parameters;
mod position;
mod sign_continuity;

pub use direction_cosines::DirectionCosines;
pub use euler_angles::{EULER_ANGLES_SINGULARITY_TOLERANCE, EulerAngles};
pub use euler_parameters::{EULER_PARAMETERS_NORMALITY_TOLERANCE, EulerParameters};
pub use position::{Cylindrical, POSITION_SINGULARITY_TOLERANCE, Spherical};
pub use sign_continuity::EulerParameterTracker;

use nalgebra::{DMatrix, Matrix3, Matrix4x3, SMatrix, Vector3};

use crate::error::{check_finite, check_len_at_least, check_output_shape, check_vector};
use crate::{OscError, Result};

/// Largest admissible entry of |SᵀS − I| (and of |det S − 1|) for a matrix accepted as a
/// rotation matrix by the checked conversions ([`DirectionCosines::to_rotation`],
/// [`orientation_from_coordinates`]).
pub const ROTATION_TOLERANCE: f64 = 1e-9;

/// The position coordinates x_p (§1.3, "Position Representations").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PositionRepresentation {
    /// x_p = (x, y, z); E_p = I₃.
    Cartesian,
    /// x_p = (ρ, θ, z), see [`Cylindrical`].
    Cylindrical,
    /// x_p = (ρ, θ, φ), see [`Spherical`].
    Spherical,
}

impl PositionRepresentation {
    /// Number m_p of coordinates: always 3.
    #[inline]
    pub const fn dim(self) -> usize {
        3
    }

    /// Human-readable name (used in error messages).
    #[inline]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Cartesian => "Cartesian coordinates",
            Self::Cylindrical => Cylindrical::NAME,
            Self::Spherical => Spherical::NAME,
        }
    }

    /// E_p(x_p): I₃ (Cartesian), eq. 2.18 (cylindrical), eq. 2.19 (spherical).
    ///
    /// Errors: [`OscError::NonFinite`] for NaN/inf coordinates,
    /// [`OscError::SingularRepresentation`] at the singular set of the representation.
    pub fn e_p(self, x_p: &[f64; 3]) -> Result<Matrix3<f64>> {
        check_finite("x_p", x_p)?;
        match self {
            Self::Cartesian => Ok(Matrix3::identity()),
            Self::Cylindrical => Cylindrical::from_array(x_p).e_p(),
            Self::Spherical => Spherical::from_array(x_p).e_p(),
        }
    }

    /// E_p⁻¹(x_p): I₃ (Cartesian), eq. 2.40 (cylindrical), eq. 2.41 (spherical), with the
    /// misprints of the notes corrected. Finite for every finite x_p.
    pub fn e_p_inverse(self, x_p: &[f64; 3]) -> Result<Matrix3<f64>> {
        check_finite("x_p", x_p)?;
        Ok(match self {
            Self::Cartesian => Matrix3::identity(),
            Self::Cylindrical => Cylindrical::from_array(x_p).e_p_inverse(),
            Self::Spherical => Spherical::from_array(x_p).e_p_inverse(),
        })
    }
}

/// The orientation coordinates x_r (§1.3, "Orientation Representations").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum OrientationRepresentation {
    /// x_r = (s1; s2; s3), the 9 direction cosines, see [`DirectionCosines`].
    DirectionCosines,
    /// x_r = (ψ, θ, φ), ZXZ Euler angles, see [`EulerAngles`].
    EulerAngles,
    /// x_r = (λ0, λ1, λ2, λ3), see [`EulerParameters`].
    EulerParameters,
}

impl OrientationRepresentation {
    /// Number m_r of coordinates: 9, 3 or 4.
    #[inline]
    pub const fn dim(self) -> usize {
        match self {
            Self::DirectionCosines => 9,
            Self::EulerAngles => 3,
            Self::EulerParameters => 4,
        }
    }

    /// Human-readable name (used in error messages).
    #[inline]
    pub const fn name(self) -> &'static str {
        match self {
            Self::DirectionCosines => DirectionCosines::NAME,
            Self::EulerAngles => EulerAngles::NAME,
            Self::EulerParameters => EulerParameters::NAME,
        }
    }
}

/// The three entries of a slice already checked to have length 3.
#[inline]
fn array3(x: &[f64]) -> [f64; 3] {
    [x[0], x[1], x[2]]
}

/// Writes E(x) = diag(E_p(x_p), E_r(x_r)) (eq. 2.17) into `out`.
///
/// `x_p` holds the 3 position coordinates of `pos_rep`, `x_r` the `rot_rep.dim()` orientation
/// coordinates of `rot_rep`. `out` must already be (3 + m_r) × 6; its columns act on
/// (v; ω), linear velocity first (eq. 2.8). The off-diagonal blocks are set to zero. No
/// allocation.
///
/// Errors: [`OscError::DimensionMismatch`] for wrong lengths or a wrong shape of `out`,
/// [`OscError::NonFinite`] for NaN/inf coordinates, [`OscError::SingularRepresentation`] where
/// E_p or E_r does not exist (cylindrical ρ = 0, spherical ρ sin φ = 0, Euler angles sin θ = 0).
/// On error `out` is left unchanged.
pub fn representation_matrix(
    pos_rep: PositionRepresentation,
    x_p: &[f64],
    rot_rep: OrientationRepresentation,
    x_r: &[f64],
    out: &mut DMatrix<f64>,
) -> Result<()> {
    check_vector("x_p", x_p, pos_rep.dim())?;
    check_vector("x_r", x_r, rot_rep.dim())?;
    let m_p = pos_rep.dim();
    let m_r = rot_rep.dim();
    check_output_shape(out, m_p + m_r, 6)?;

    let e_p = pos_rep.e_p(&array3(x_p))?;
    // Evaluate E_r before touching `out`, so that an error leaves it unchanged.
    enum Block {
        Nine(SMatrix<f64, 9, 3>),
        Three(Matrix3<f64>),
        Four(Matrix4x3<f64>),
    }
    let e_r = match rot_rep {
        OrientationRepresentation::DirectionCosines => {
            Block::Nine(DirectionCosines::from_slice(x_r)?.e_r())
        }
        OrientationRepresentation::EulerAngles => {
            Block::Three(EulerAngles::from_array(&array3(x_r)).e_r()?)
        }
        OrientationRepresentation::EulerParameters => {
            Block::Four(EulerParameters::new(x_r[0], x_r[1], x_r[2], x_r[3]).e_r())
        }
    };

    out.fill(0.0);
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&e_p);
    match e_r {
        Block::Nine(b) => out.fixed_view_mut::<9, 3>(m_p, 3).copy_from(&b),
        Block::Three(b) => out.fixed_view_mut::<3, 3>(m_p, 3).copy_from(&b),
        Block::Four(b) => out.fixed_view_mut::<4, 3>(m_p, 3).copy_from(&b),
    }
    Ok(())
}

/// Writes the left inverse E⁺(x) = diag(E_p⁺(x_p), E_r⁺(x_r)) (eq. 2.39) into `out`.
///
/// The blocks are E_p⁻¹ (I₃, eq. 2.40, eq. 2.41) and E_r⁺ (eq. 2.42, eq. 2.43, eq. 2.45).
/// `out` must already be 6 × (3 + m_r); its rows give (v; ω), linear velocity first. No
/// allocation.
///
/// E⁺E = I₆ holds wherever E exists. E⁺ itself is finite for every finite x (it maps
/// coordinate rates to (v; ω), which is always possible), so this function does not report
/// singularities; at a singular x it simply has rank < 6. The direction-cosine block assumes an
/// orthonormal (s1 s2 s3) and the Euler-parameter block a unit λ (eq. 2.44); neither is
/// checked here.
///
/// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`]. On error `out` is left
/// unchanged.
pub fn representation_left_inverse(
    pos_rep: PositionRepresentation,
    x_p: &[f64],
    rot_rep: OrientationRepresentation,
    x_r: &[f64],
    out: &mut DMatrix<f64>,
) -> Result<()> {
    check_vector("x_p", x_p, pos_rep.dim())?;
    check_vector("x_r", x_r, rot_rep.dim())?;
    let m_p = pos_rep.dim();
    let m_r = rot_rep.dim();
    check_output_shape(out, 6, m_p + m_r)?;

    let e_p_inverse = pos_rep.e_p_inverse(&array3(x_p))?;
    out.fill(0.0);
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&e_p_inverse);
    match rot_rep {
        OrientationRepresentation::DirectionCosines => out
            .fixed_view_mut::<3, 9>(3, m_p)
            .copy_from(&DirectionCosines::from_slice(x_r)?.e_r_left_inverse()),
        OrientationRepresentation::EulerAngles => out
            .fixed_view_mut::<3, 3>(3, m_p)
            .copy_from(&EulerAngles::from_array(&array3(x_r)).e_r_inverse()),
        OrientationRepresentation::EulerParameters => out
            .fixed_view_mut::<3, 4>(3, m_p)
            .copy_from(&EulerParameters::new(x_r[0], x_r[1], x_r[2], x_r[3]).e_r_left_inverse()),
    }
    Ok(())
}

/// The position coordinates x_p of the point `p` (given in Cartesian coordinates of R0).
///
/// Cylindrical: (ρ, θ, z) with ρ ≥ 0 and θ = atan2(y, x) ∈ [−π, π]; spherical: (ρ, θ, φ) with
/// ρ = ‖p‖, θ = atan2(y, x), φ ∈ [0, π]. On the singular set of a representation the angles
/// that are not defined are returned as 0 (this is not an error; E_p is what fails there).
///
/// Errors: [`OscError::NonFinite`].
pub fn position_coordinates(rep: PositionRepresentation, p: &Vector3<f64>) -> Result<[f64; 3]> {
    check_finite("p", p.as_slice())?;
    Ok(match rep {
        PositionRepresentation::Cartesian => [p.x, p.y, p.z],
        PositionRepresentation::Cylindrical => Cylindrical::from_cartesian(p).to_array(),
        PositionRepresentation::Spherical => Spherical::from_cartesian(p).to_array(),
    })
}

/// The point (Cartesian coordinates in R0) with position coordinates `x` in representation
/// `rep`. Never fails; non-finite input gives non-finite output.
pub fn position_from_coordinates(rep: PositionRepresentation, x: &[f64; 3]) -> Vector3<f64> {
    match rep {
        PositionRepresentation::Cartesian => Vector3::new(x[0], x[1], x[2]),
        PositionRepresentation::Cylindrical => Cylindrical::from_array(x).to_cartesian(),
        PositionRepresentation::Spherical => Spherical::from_array(x).to_cartesian(),
    }
}

/// Writes the orientation coordinates x_r of the rotation matrix `r` into the first
/// `rep.dim()` entries of `out` and returns that count.
///
/// Direction cosines: the columns of `r` (eq. 1.16–1.17). Euler angles:
/// [`EulerAngles::from_rotation`] (eq. 1.21). Euler parameters: [`EulerParameters::from_rotation`]
/// (λ0 ≥ 0, eq. 1.26 convention) — a rotation matrix alone fixes λ only up to sign, so along a
/// trajectory use an [`EulerParameterTracker`] instead.
///
/// `r` is assumed to be a rotation matrix; only finiteness is checked. `out` may be longer than
/// needed (e.g. a `[f64; 9]` buffer for every representation); entries past the count are
/// untouched.
///
/// Errors: [`OscError::DimensionMismatch`] if `out` is shorter than `rep.dim()`,
/// [`OscError::NonFinite`], and [`OscError::SingularRepresentation`] for Euler angles at
/// s33 = ±1.
pub fn orientation_coordinates(
    rep: OrientationRepresentation,
    r: &Matrix3<f64>,
    out: &mut [f64],
) -> Result<usize> {
    let m = rep.dim();
    check_len_at_least("out", out, m)?;
    check_finite("r", r.as_slice())?;
    match rep {
        OrientationRepresentation::DirectionCosines => {
            out[..9].copy_from_slice(DirectionCosines::from_rotation(r).as_vector().as_slice());
        }
        OrientationRepresentation::EulerAngles => {
            out[..3].copy_from_slice(&EulerAngles::from_rotation(r)?.to_array());
        }
        OrientationRepresentation::EulerParameters => {
            out[..4].copy_from_slice(&EulerParameters::from_rotation(r)?.to_array());
        }
    }
    Ok(m)
}

/// The rotation matrix described by the orientation coordinates `x_r` (length `rep.dim()`).
///
/// Direction cosines must form a rotation within [`ROTATION_TOLERANCE`] (see
/// [`DirectionCosines::to_rotation`]); Euler parameters must satisfy the normality condition
/// (eq. 1.24) within [`EULER_PARAMETERS_NORMALITY_TOLERANCE`] and are normalised before eq. 1.25
/// is applied; Euler angles are always accepted (eq. 1.19).
///
/// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`],
/// [`OscError::InvalidArgument`] for coordinates that do not describe a rotation.
pub fn orientation_from_coordinates(
    rep: OrientationRepresentation,
    x_r: &[f64],
) -> Result<Matrix3<f64>> {
    check_vector("x_r", x_r, rep.dim())?;
    match rep {
        OrientationRepresentation::DirectionCosines => {
            DirectionCosines::from_slice(x_r)?.to_rotation()
        }
        OrientationRepresentation::EulerAngles => {
            Ok(EulerAngles::from_array(&array3(x_r)).to_rotation())
        }
        OrientationRepresentation::EulerParameters => {
            let lambda = EulerParameters::new(x_r[0], x_r[1], x_r[2], x_r[3]);
            if !lambda.is_normalized(EULER_PARAMETERS_NORMALITY_TOLERANCE) {
                return Err(OscError::InvalidArgument {
                    argument: "x_r",
                    reason: format!(
                        "Euler parameters must satisfy λ0² + λ1² + λ2² + λ3² = 1 (eq. 1.24), \
                         got {}",
                        lambda.norm_squared()
                    ),
                });
            }
            Ok(lambda.normalized()?.to_rotation())
        }
    }
}

/// Largest admissible entry of |SᵀS − I| (and of |det S − 1|) for a rotation given by a user
/// ([`rotation_argument`]): a float32 rotation (errors ~1e-7) or one printed to six decimals
/// (~1e-6) is a rotation, a scaled, rank-deficient or reflected matrix is not.
pub const ROTATION_INPUT_TOLERANCE: f64 = 2e-6;

/// The one validation of a rotation argument: finite, and within [`ROTATION_INPUT_TOLERANCE`]
/// of a rotation (entry-wise |SᵀS − I| and |det S − 1|). A matrix within
/// [`ROTATION_TOLERANCE`] is returned unchanged; one farther (but within the input tolerance)
/// is re-orthonormalised to the nearest rotation ([`DirectionCosines::to_rotation_projected`]).
///
/// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] naming `argument` for
/// anything that is not a rotation (zeros, ×2, det −1, rank-deficient).
///
/// ```
/// use nalgebra::{Matrix3, Rotation3, Vector3};
/// use osc_core::spatial::representation::rotation_argument;
/// let r = *Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3).matrix();
/// let rounded = r.map(|v: f64| (v * 1e6).round() / 1e6); // six printed decimals
/// let fixed = rotation_argument("r", &rounded).unwrap();
/// assert!((fixed.transpose() * fixed - Matrix3::identity()).amax() < 1e-15);
/// assert!((fixed - r).amax() < 1e-6);
/// assert!(rotation_argument("r", &(r * 2.0)).is_err());
/// assert!(rotation_argument("r", &Matrix3::zeros()).is_err());
/// assert!(rotation_argument("r", &Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0))).is_err());
/// ```
pub fn rotation_argument(argument: &'static str, r: &Matrix3<f64>) -> Result<Matrix3<f64>> {
    if check_rotation(argument, r, ROTATION_TOLERANCE).is_ok() {
        return Ok(*r);
    }
    check_rotation(argument, r, ROTATION_INPUT_TOLERANCE)?;
    DirectionCosines::from_rotation(r)
        .to_rotation_projected()
        .map_err(|e| OscError::InvalidArgument {
            argument,
            reason: e.to_string(),
        })
}

/// Checks that `r` is a rotation matrix: finite, |SᵀS − I| ≤ `tolerance` entry-wise and
/// |det S − 1| ≤ `tolerance`.
pub(crate) fn check_rotation(
    argument: &'static str,
    r: &Matrix3<f64>,
    tolerance: f64,
) -> Result<()> {
    check_finite(argument, r.as_slice())?;
    // max |SᵀS − I| over the six distinct entries of the symmetric SᵀS, and det S = c0·(c1 × c2).
    let (c0, c1, c2) = (r.column(0), r.column(1), r.column(2));
    let orthonormality = [
        c0.norm_squared() - 1.0,
        c1.norm_squared() - 1.0,
        c2.norm_squared() - 1.0,
        c0.dot(&c1),
        c0.dot(&c2),
        c1.dot(&c2),
    ]
    .iter()
    .fold(0.0f64, |m, v| m.max(v.abs()));
    let det = c0.dot(&c1.cross(&c2));
    if orthonormality > tolerance || (det - 1.0).abs() > tolerance {
        return Err(OscError::InvalidArgument {
            argument,
            reason: format!(
                "not a rotation matrix: max |SᵀS − I| = {orthonormality:e}, det S = {det} \
                 (tolerance {tolerance:e})"
            ),
        });
    }
    Ok(())
}

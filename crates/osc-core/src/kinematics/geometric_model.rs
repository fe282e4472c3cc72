//! The manipulator geometric model x = G(q) (§1.3, eq. 1.14–1.15) in a chosen representation,
//! its Jacobian J = E(x) J0 (eq. 2.16–2.17), and the map back to the basic variational model
//! δx0 = E⁺(x) δx (eq. 2.37).
//!
//! x = (x_p; x_r) stacks the position coordinates x_p (3: Cartesian, cylindrical or spherical)
//! of the frame origin and the orientation coordinates x_r (9 direction cosines, 3 ZXZ Euler
//! angles or 4 Euler parameters) of the frame, both with respect to the base frame R0; see
//! [`crate::spatial::representation`] for the conventions and the matrices E_p, E_r, E⁺. J0 has
//! rows (v; ω), linear first, so E = diag(E_p, E_r) applies to it directly.
//!
//! Nothing here allocates: x goes to a slice, J to an m × n matrix the caller allocates once.

use nalgebra::{DMatrix, DMatrixView, SVector, Vector3};

use super::{frame_jacobian_from_kinematics, frame_pose};
use crate::error::{check_len_at_least, check_output_shape, check_vector};
use crate::spatial::Transform;
use crate::spatial::representation::{
    DirectionCosines, EulerAngles, EulerParameters, OrientationRepresentation,
    PositionRepresentation, orientation_coordinates, position_coordinates,
};
use crate::{Data, FrameId, Model, OscError, Result};

/// The largest number of coordinates m of any representation: 3 + 9 (direction cosines).
pub const MAX_COORDINATES: usize = 12;

/// m = 3 + m_r, the number of configuration parameters of the representation (eq. 1.15).
#[inline]
pub const fn coordinate_count(
    pos_rep: PositionRepresentation,
    rot_rep: OrientationRepresentation,
) -> usize {
    pos_rep.dim() + rot_rep.dim()
}

/// x = G(q) (eq. 1.14–1.15) for frame `frame`: writes (x_p; x_r) to `out[..m]` and returns m.
/// `out` may be longer (e.g. a `[f64; MAX_COORDINATES]` buffer); entries past m are untouched.
///
/// Euler parameters are returned with λ0 ≥ 0 (eq. 1.26); along a trajectory, follow their sign
/// with an [`crate::spatial::representation::EulerParameterTracker`] and use
/// [`jacobian_from_basic`] with the tracked λ.
///
/// Errors: [`OscError::DimensionMismatch`] if `out` is shorter than m or q has the wrong
/// length, [`OscError::SingularRepresentation`] for ZXZ Euler angles at s33 = ±1,
/// [`OscError::NonFinite`], and the errors of [`frame_pose`].
#[allow(clippy::too_many_arguments)]
pub fn geometric_model(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    frame: FrameId,
    pos_rep: PositionRepresentation,
    rot_rep: OrientationRepresentation,
    out: &mut [f64],
) -> Result<usize> {
    check_len_at_least("out", out, coordinate_count(pos_rep, rot_rep))?;
    let pose = frame_pose(model, data, q, frame)?;
    pose_coordinates(&pose, pos_rep, rot_rep, out)
}

/// The coordinates x = (x_p; x_r) of a pose (origin and orientation of a frame in R0), written
/// to `out[..m]`; returns m. The representation part of [`geometric_model`].
///
/// Errors: as [`geometric_model`].
pub fn pose_coordinates(
    pose: &Transform,
    pos_rep: PositionRepresentation,
    rot_rep: OrientationRepresentation,
    out: &mut [f64],
) -> Result<usize> {
    let m = coordinate_count(pos_rep, rot_rep);
    check_len_at_least("out", out, m)?;
    let x_p = position_coordinates(pos_rep, &pose.translation)?;
    out[..3].copy_from_slice(&x_p);
    orientation_coordinates(rot_rep, &pose.rotation, &mut out[3..m])?;
    Ok(m)
}

/// The Jacobian J(q) = E(x) J0(q) (eq. 2.16) of the representation x = G(q) of frame `frame`,
/// written to `out`, which must be m × n: ẋ = J q̇ and J_ij = ∂G_i/∂q_j (eq. 2.2). x is
/// evaluated at q (Euler parameters with λ0 ≥ 0). The basic Jacobian is left in
/// `data.jacobian`. No allocation.
///
/// Errors: [`OscError::SingularRepresentation`] where E(x) does not exist (cylindrical ρ = 0,
/// spherical ρ sin φ = 0, Euler angles sin θ = 0), [`OscError::DimensionMismatch`] for a wrong
/// shape of `out`, and the errors of [`geometric_model`]. On error `out` is unchanged.
#[allow(clippy::too_many_arguments)]
pub fn representation_jacobian(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    frame: FrameId,
    pos_rep: PositionRepresentation,
    rot_rep: OrientationRepresentation,
    out: &mut DMatrix<f64>,
) -> Result<()> {
    let m = coordinate_count(pos_rep, rot_rep);
    check_output_shape(out, m, model.dof())?;
    let mut x = [0.0; MAX_COORDINATES];
    geometric_model(model, data, q, frame, pos_rep, rot_rep, &mut x)?;
    let j0 = frame_jacobian_from_kinematics(model, data, frame);
    jacobian_from_basic(pos_rep, &x[..3], rot_rep, &x[3..m], j0, out)
}

/// J = E(x) J0 (eq. 2.16–2.17) for given coordinates x = (x_p; x_r) and a basic Jacobian `j0`
/// (6 × n, rows (v; ω)), written to `out` (m × n) block by block: J_p = E_p(x_p) J0_v,
/// J_r = E_r(x_r) J0_ω. Use it with coordinates that are not those of [`geometric_model`], e.g.
/// sign-tracked Euler parameters. No allocation.
///
/// Errors: [`OscError::DimensionMismatch`] for wrong lengths or shapes,
/// [`OscError::NonFinite`], [`OscError::SingularRepresentation`] where E(x) does not exist. On
/// error `out` is unchanged.
pub fn jacobian_from_basic<'a>(
    pos_rep: PositionRepresentation,
    x_p: &[f64],
    rot_rep: OrientationRepresentation,
    x_r: &[f64],
    j0: impl Into<DMatrixView<'a, f64>>,
    out: &mut DMatrix<f64>,
) -> Result<()> {
    let j0 = j0.into();
    check_vector("x_p", x_p, 3)?;
    check_vector("x_r", x_r, rot_rep.dim())?;
    check_basic_jacobian(&j0)?;
    let n = j0.ncols();
    let m = coordinate_count(pos_rep, rot_rep);
    check_output_shape(out, m, n)?;
    let e_p = pos_rep.e_p(&[x_p[0], x_p[1], x_p[2]])?;
    let linear = j0.rows(0, 3);
    let angular = j0.rows(3, 3);
    // Evaluate E_r before writing, so that an error leaves `out` unchanged.
    match rot_rep {
        OrientationRepresentation::DirectionCosines => {
            let e_r = DirectionCosines::from_slice(x_r)?.e_r();
            out.rows_mut(0, 3).gemm(1.0, &e_p, &linear, 0.0);
            out.rows_mut(3, 9).gemm(1.0, &e_r, &angular, 0.0);
        }
        OrientationRepresentation::EulerAngles => {
            let e_r = EulerAngles::new(x_r[0], x_r[1], x_r[2]).e_r()?;
            out.rows_mut(0, 3).gemm(1.0, &e_p, &linear, 0.0);
            out.rows_mut(3, 3).gemm(1.0, &e_r, &angular, 0.0);
        }
        OrientationRepresentation::EulerParameters => {
            let e_r = EulerParameters::new(x_r[0], x_r[1], x_r[2], x_r[3]).e_r();
            out.rows_mut(0, 3).gemm(1.0, &e_p, &linear, 0.0);
            out.rows_mut(3, 4).gemm(1.0, &e_r, &angular, 0.0);
        }
    }
    Ok(())
}

/// The inverse mapping δx0 = E⁺(x) δx (eq. 2.37, 2.39): from a small change δx of the
/// coordinates x = (x_p; x_r) (length m) to the basic displacement δx0 = (δp; δΦ) (length 6,
/// base frame), written to `dx0`. The blocks are E_p⁻¹ (eq. 2.40–2.41) and E_r⁺ (eq. 2.42,
/// 2.43, 2.45). For the redundant representations (direction cosines, Euler parameters) a δx
/// off the tangent space (e.g. with ‖λ‖ changing) is projected in the least-squares sense.
/// Combined with [`super::generalized_inverse`], δq = J0⁺ E⁺ δx solves δx = J δq
/// (§2.2.1, eq. 2.35–2.36). No allocation.
///
/// E⁺ is finite for every x, so this function does not report representation singularities;
/// there the rank of E⁺ drops and some coordinate changes are lost.
///
/// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`].
pub fn basic_displacement(
    pos_rep: PositionRepresentation,
    x_p: &[f64],
    rot_rep: OrientationRepresentation,
    x_r: &[f64],
    dx: &[f64],
    dx0: &mut [f64],
) -> Result<()> {
    let m_r = rot_rep.dim();
    check_vector("x_p", x_p, 3)?;
    check_vector("x_r", x_r, m_r)?;
    check_vector("dx", dx, 3 + m_r)?;
    if dx0.len() != 6 {
        return Err(OscError::DimensionMismatch {
            argument: "dx0",
            expected: 6,
            actual: dx0.len(),
        });
    }
    let e_p_inverse = pos_rep.e_p_inverse(&[x_p[0], x_p[1], x_p[2]])?;
    let dp = e_p_inverse * Vector3::new(dx[0], dx[1], dx[2]);
    let dr = &dx[3..];
    let dphi: Vector3<f64> = match rot_rep {
        OrientationRepresentation::DirectionCosines => {
            DirectionCosines::from_slice(x_r)?.e_r_left_inverse()
                * SVector::<f64, 9>::from_column_slice(dr)
        }
        OrientationRepresentation::EulerAngles => {
            EulerAngles::new(x_r[0], x_r[1], x_r[2]).e_r_inverse()
                * Vector3::new(dr[0], dr[1], dr[2])
        }
        OrientationRepresentation::EulerParameters => {
            EulerParameters::new(x_r[0], x_r[1], x_r[2], x_r[3]).e_r_left_inverse()
                * SVector::<f64, 4>::from_column_slice(dr)
        }
    };
    dx0[..3].copy_from_slice(dp.as_slice());
    dx0[3..].copy_from_slice(dphi.as_slice());
    Ok(())
}

fn check_basic_jacobian(j0: &DMatrixView<'_, f64>) -> Result<()> {
    if j0.nrows() != 6 {
        return Err(OscError::DimensionMismatch {
            argument: "J0 (rows)",
            expected: 6,
            actual: j0.nrows(),
        });
    }
    match j0.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(OscError::NonFinite {
            argument: "J0",
            index,
        }),
        None => Ok(()),
    }
}

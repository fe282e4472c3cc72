//! §3.1.1–3.1.2 of the notes: Whitney's resolved motion-rate step on the basic Jacobian J0 of a
//! frame, δq = J0⁻¹ δx0 (eq. 3.2) when J0 is square, the general solution of eq. 3.3 otherwise,
//! with the generalized inverses of [`super::generalized_inverse`].

use nalgebra::{DMatrix, DVectorView, DVectorViewMut, Matrix6, Vector6};

use super::frame_jacobian;
use super::generalized_inverse::{
    DEFAULT_RANK_TOLERANCE, GeneralizedInverseWorkspace, check_tolerance, damped_pseudo_inverse,
    general_solution, null_space_projector, pseudo_inverse,
};
use crate::error::{check_len, check_vector};
use crate::{Data, FrameId, Model, OscError, Result};

/// How [`resolved_motion_rate_step`] inverts the basic Jacobian J0 (6 × n).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RateInverse {
    /// The notes' scheme: δq = J0⁻¹ δx0 when n = 6 (eq. 3.2, LU with full pivoting, an error at
    /// singular configurations), δq = J0⁺ δx0 + (I − J0⁺J0) δq0 otherwise (eq. 3.3, SVD with the
    /// relative rank tolerance `tolerance`).
    Exact { tolerance: f64 },
    /// Eq. 3.3 with the rank-truncated Moore–Penrose J0⁺ for every n, square included: the step
    /// keeps going through singular configurations (it then ignores the lost directions).
    PseudoInverse { tolerance: f64 },
    /// Damped least squares δq = J0ᵀ(J0J0ᵀ + λ²I)⁻¹ δx0 (see [`damped_pseudo_inverse`]); no
    /// null-space term, since I − J^λ J0 is not a projector onto N(J0).
    Damped { lambda: f64 },
}

impl Default for RateInverse {
    fn default() -> Self {
        RateInverse::Exact {
            tolerance: DEFAULT_RANK_TOLERANCE,
        }
    }
}

/// Preallocated storage of [`resolved_motion_rate_step`] and
/// [`inverse_kinematics`](super::inverse_kinematics::inverse_kinematics) for an
/// n-dof model.
#[derive(Debug)]
pub struct ResolvedRateWorkspace {
    dof: usize,
    pub(super) buffers: RateBuffers,
    /// The step δq, length n (used by inverse kinematics).
    pub(super) step: Vec<f64>,
    /// The null-space motion δq0, length n (used by inverse kinematics).
    pub(super) null_motion: Vec<f64>,
}

/// The matrices of one resolved-rate step.
#[derive(Debug)]
pub(super) struct RateBuffers {
    inverse: GeneralizedInverseWorkspace,
    /// J0⁺ (or J^λ), n × 6.
    j_sharp: DMatrix<f64>,
    /// I − J0⁺J0, n × n.
    projector: DMatrix<f64>,
}

impl ResolvedRateWorkspace {
    /// A workspace for `model` (allocates; call once).
    pub fn new(model: &Model) -> Self {
        let n = model.dof();
        Self {
            dof: n,
            buffers: RateBuffers {
                inverse: GeneralizedInverseWorkspace::new(6, n),
                j_sharp: DMatrix::zeros(n, 6),
                projector: DMatrix::zeros(n, n),
            },
            step: vec![0.0; n],
            null_motion: vec![0.0; n],
        }
    }

    /// The generalized inverse J0# (n × 6) used by the last step (not updated by the square
    /// [`RateInverse::Exact`] path, which solves with an LU factorisation instead).
    pub fn last_inverse(&self) -> &DMatrix<f64> {
        &self.buffers.j_sharp
    }

    pub(super) fn check(&self, model: &Model) -> Result<()> {
        if self.dof != model.dof() {
            return Err(OscError::WorkspaceMismatch {
                model_dof: model.dof(),
                data_dof: self.dof,
            });
        }
        Ok(())
    }
}

/// One resolved motion-rate step (Whitney; §3.1.1–3.1.2): the joint displacement δq that moves
/// frame `frame` by δx0 = (δp; δΦ) from configuration q, written to `dq`. δp is the displacement
/// of the frame origin and δΦ a small rotation (rotation vector), both in the base frame R0 —
/// the basic variational model δx0 = J0(q) δq (eq. 2.15).
///
/// * n = 6 with [`RateInverse::Exact`]: δq = J0⁻¹ δx0 (eq. 3.2); `dq0` is irrelevant (the null
///   space is {0}).
/// * otherwise, [`RateInverse::Exact`] / [`RateInverse::PseudoInverse`]: the general solution
///   δq = J0⁺ δx0 + (I − J0⁺J0) δq0 (eq. 3.3) with the Moore–Penrose J0⁺, `dq0` = None meaning
///   δq0 = 0. When δx0 is not consistent with J0 (Theorem 1) this is the least-squares step.
/// * [`RateInverse::Damped`]: δq = J0ᵀ(J0J0ᵀ + λ²I)⁻¹ δx0; `dq0` must be None.
///
/// Returns the rank of J0 used (6 for the square exact path; the damped path computes no rank
/// and returns min(6, n)). The Jacobian is left in `data.jacobian`. No allocation.
///
/// Errors: [`OscError::SingularMatrix`] on the square exact path at a singular configuration (an
/// LU pivot below `tolerance` times the largest), [`OscError::InvalidArgument`] for `dq0` with
/// the damped inverse or a bad tolerance / λ, [`OscError::DimensionMismatch`],
/// [`OscError::NonFinite`], [`OscError::WorkspaceMismatch`], and as [`frame_jacobian`].
#[allow(clippy::too_many_arguments)]
pub fn resolved_motion_rate_step(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    frame: FrameId,
    dx0: &[f64],
    dq0: Option<&[f64]>,
    method: RateInverse,
    ws: &mut ResolvedRateWorkspace,
    dq: &mut [f64],
) -> Result<usize> {
    ws.check(model)?;
    rate_step(model, data, q, frame, dx0, dq0, method, &mut ws.buffers, dq)
}

/// [`resolved_motion_rate_step`] on the step buffers.
#[allow(clippy::too_many_arguments)]
pub(super) fn rate_step(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    frame: FrameId,
    dx0: &[f64],
    dq0: Option<&[f64]>,
    method: RateInverse,
    ws: &mut RateBuffers,
    dq: &mut [f64],
) -> Result<usize> {
    let n = model.dof();
    check_vector("dx0", dx0, 6)?;
    if let Some(d) = dq0 {
        check_vector("dq0", d, n)?;
    }
    check_len("dq", dq, n)?;
    let j0 = frame_jacobian(model, data, q, frame)?;
    match method {
        RateInverse::Exact { tolerance } if n == 6 => {
            check_tolerance(tolerance)?;
            solve_square(j0, dx0, tolerance, dq)?;
            Ok(6)
        }
        RateInverse::Exact { tolerance } | RateInverse::PseudoInverse { tolerance } => {
            let r = pseudo_inverse(j0, tolerance, &mut ws.j_sharp, &mut ws.inverse)?;
            match dq0 {
                Some(d) => {
                    null_space_projector(j0, &ws.j_sharp, &mut ws.projector)?;
                    general_solution(&ws.j_sharp, &ws.projector, dx0, d, dq)?;
                }
                None => {
                    DVectorViewMut::from_slice(dq, n).gemv(
                        1.0,
                        &ws.j_sharp,
                        &DVectorView::from_slice(dx0, 6),
                        0.0,
                    );
                }
            }
            Ok(r)
        }
        RateInverse::Damped { lambda } => {
            if dq0.is_some() {
                return Err(OscError::InvalidArgument {
                    argument: "dq0",
                    reason: "the damped least-squares inverse has no null-space projector; pass \
                             None or use RateInverse::PseudoInverse"
                        .into(),
                });
            }
            damped_pseudo_inverse(j0, lambda, &mut ws.j_sharp, &mut ws.inverse)?;
            DVectorViewMut::from_slice(dq, n).gemv(
                1.0,
                &ws.j_sharp,
                &DVectorView::from_slice(dx0, 6),
                0.0,
            );
            Ok(n.min(6))
        }
    }
}

/// δq = J0⁻¹ δx0 (eq. 3.2) for a 6 × 6 J0, by LU with full pivoting on the stack.
fn solve_square(
    j0: &nalgebra::Matrix6xX<f64>,
    dx0: &[f64],
    tolerance: f64,
    dq: &mut [f64],
) -> Result<()> {
    let a = Matrix6::from_column_slice(j0.as_slice());
    let lu = a.full_piv_lu();
    let u = lu.u();
    let largest = u.diagonal().amax();
    let smallest = u
        .diagonal()
        .iter()
        .fold(f64::INFINITY, |m, v| m.min(v.abs()));
    if !largest.is_finite() || largest <= 0.0 || smallest <= tolerance * largest {
        return Err(OscError::SingularMatrix {
            what: "basic Jacobian J0 (singular configuration)",
        });
    }
    let x = lu
        .solve(&Vector6::from_column_slice(dx0))
        .ok_or(OscError::SingularMatrix {
            what: "basic Jacobian J0 (singular configuration)",
        })?;
    dq.copy_from_slice(x.as_slice());
    Ok(())
}

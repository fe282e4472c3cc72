//! §2.1.1 of the notes: the end-effector mobility, the rank of the basic Jacobian J0(q).

use super::frame_jacobian;
use super::generalized_inverse::{GeneralizedInverseWorkspace, rank};
use crate::{Data, FrameId, Model, Result};

/// End-effector mobility at q: the rank of the basic Jacobian J0(q) of frame `frame`
/// (§2.1.1). `ws` must be sized (6, n). The Jacobian is left in `data.jacobian`.
///
/// Errors: as [`frame_jacobian`] and [`rank`].
pub fn mobility(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    frame: FrameId,
    tol: f64,
    ws: &mut GeneralizedInverseWorkspace,
) -> Result<usize> {
    let j0 = frame_jacobian(model, data, q, frame)?;
    rank(j0, tol, ws)
}

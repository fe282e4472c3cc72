use nalgebra::Matrix6xX;

use super::point_jacobian_derivatives;
use crate::{Data, FrameId, Model, OscError, Result};

/// The matrix H(q) of eq. 4.16 for the origin of frame `frame`: h = J̇ q̇ = H [q̇q̇], with the
/// n(n+1)/2 velocity products of eq. 4.14 (q̇1², q̇1q̇2, …, q̇1q̇n, q̇2², …, q̇n²).
///
/// Column (j, k) of H is ∂J_j/∂q_k + ∂J_k/∂q_j for j < k and ∂J_j/∂q_j for j = k, where J_j is
/// column j of J0, because J̇ q̇ = Σ_j Σ_k (∂J_j/∂q_k) q̇_j q̇_k. `scratch` holds n matrices of
/// 6 × n (the ∂J/∂q_k); `out` is 6 × n(n+1)/2. Updates the kinematic state's
/// `data.joint_transforms` and `data.body_poses` at q.
pub fn frame_jacobian_hessian(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    frame: FrameId,
    scratch: &mut [Matrix6xX<f64>],
    out: &mut Matrix6xX<f64>,
) -> Result<()> {
    let n = model.dof();
    let pairs = n * (n + 1) / 2;
    if out.ncols() != pairs {
        return Err(OscError::DimensionMismatch {
            argument: "out (columns: n(n+1)/2)",
            expected: pairs,
            actual: out.ncols(),
        });
    }
    let (body, point) = {
        let f = model.frame(frame)?;
        (f.body, f.placement.translation)
    };
    out.fill(0.0);
    let Some(body) = body else {
        model.check_data(data)?;
        crate::error::check_vector("q", q, n)?;
        return Ok(());
    };
    point_jacobian_derivatives(model, data, q, body, &point, scratch)?;
    let mut col = 0;
    for j in 0..n {
        for k in j..n {
            for r in 0..6 {
                out[(r, col)] = if j == k {
                    scratch[j][(r, j)]
                } else {
                    scratch[k][(r, j)] + scratch[j][(r, k)]
                };
            }
            col += 1;
        }
    }
    Ok(())
}

use nalgebra::{Matrix6xX, Vector3};

use super::forward::update_body_poses;
use crate::error::{check_finite, check_vector};
use crate::model::JointKind;
use crate::spatial::Transform;
use crate::{Data, Model, OscError, Result};

/// The partial derivatives ∂J0/∂q_k (k = 1..n) of the basic Jacobian of a point fixed to body
/// `body` (coordinates `point` in the body frame), written to `out[k]` (each 6 × n).
///
/// With z_j the joint axes, o_j the joint-frame origins and d_j = p − o_j, all in the base
/// frame, for joints j, k that both move the point:
/// ∂z_j/∂q_k = z_k × z_j when k is a revolute joint at or before j, else 0;
/// ∂d_j/∂q_k = z_k × d_j (k revolute before or at j), z_k × (p − o_k) (k revolute after j),
/// z_k (k prismatic after j), 0 otherwise;
/// and column j is [z_j × d_j; z_j] (revolute) or [z_j; 0] (prismatic), eq. 2.9.
///
/// These give J̇ = Σ_k (∂J/∂q_k) q̇_k and the matrix H of eq. 4.16, and are the building block
/// of ∂A/∂q (Christoffel symbols, eq. 3.15). Updates the kinematic state's
/// `data.joint_transforms` and `data.body_poses` at q.
pub fn point_jacobian_derivatives(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    body: usize,
    point: &Vector3<f64>,
    out: &mut [Matrix6xX<f64>],
) -> Result<()> {
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    check_finite("point", point.as_slice())?;
    let n = model.dof();
    if body >= n {
        return Err(OscError::IndexOutOfRange {
            kind: "body",
            index: body,
            len: n,
        });
    }
    if out.len() != n {
        return Err(OscError::DimensionMismatch {
            argument: "out (number of 6 × n matrices)",
            expected: n,
            actual: out.len(),
        });
    }
    if let Some(bad) = out.iter().find(|m| m.ncols() != n) {
        return Err(OscError::DimensionMismatch {
            argument: "out[k] (columns of each 6 × n matrix)",
            expected: n,
            actual: bad.ncols(),
        });
    }
    update_body_poses(model, data, q);
    let p = data.body_poses[body].transform_point(point);
    accumulate_point_jacobian_derivatives(model, &data.body_poses, body, &p, out);
    Ok(())
}

/// Writes ∂J/∂q_k of the world point `p` carried by `body` into `out`, from the body poses
/// `body_poses`.
pub(crate) fn accumulate_point_jacobian_derivatives(
    model: &Model,
    body_poses: &[Transform],
    body: usize,
    p: &Vector3<f64>,
    out: &mut [Matrix6xX<f64>],
) {
    for m in out.iter_mut() {
        m.fill(0.0);
    }
    let support = model.support(body);
    let axis = |j: usize| body_poses[j].rotation * model.joints[j].axis.vector();
    let origin = |j: usize| body_poses[j].translation;
    // Support indices are increasing, so "k before j" along the chain is k < j.
    for &k in support {
        let zk = axis(k);
        let k_revolute = model.joints[k].kind == JointKind::Revolute;
        for &j in support {
            let zj = axis(j);
            let dj = p - origin(j);
            let dz = if k_revolute && k <= j {
                zk.cross(&zj)
            } else {
                Vector3::zeros()
            };
            let dd = match (k_revolute, k <= j) {
                (true, true) => zk.cross(&dj),
                (true, false) => zk.cross(&(p - origin(k))),
                (false, true) => Vector3::zeros(),
                (false, false) => zk,
            };
            let mut col = out[k].column_mut(j);
            match model.joints[j].kind {
                JointKind::Revolute => {
                    let dv = dz.cross(&dj) + zj.cross(&dd);
                    col[0] = dv.x;
                    col[1] = dv.y;
                    col[2] = dv.z;
                    col[3] = dz.x;
                    col[4] = dz.y;
                    col[5] = dz.z;
                }
                JointKind::Prismatic => {
                    col[0] = dz.x;
                    col[1] = dz.y;
                    col[2] = dz.z;
                }
            }
        }
    }
}

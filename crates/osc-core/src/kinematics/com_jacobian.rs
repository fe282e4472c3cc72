use nalgebra::Matrix6xX;

use super::forward::update_body_poses;
use super::jacobian::fill_point_jacobian;
use crate::error::check_vector;
use crate::{Data, Model, OscError, Result};

/// The centre-of-mass Jacobians of body `body`: rows 0–2 are J_vi (eq. 3.10), rows 3–5 are
/// J_ωi (eq. 3.11), in the base frame. Columns of joints beyond the body are zero.
pub fn com_jacobians<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    body: usize,
) -> Result<&'d Matrix6xX<f64>> {
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    if body >= model.dof() {
        return Err(OscError::IndexOutOfRange {
            kind: "body",
            index: body,
            len: model.dof(),
        });
    }
    update_body_poses(model, data, q);
    let c = data.body_poses[body].transform_point(&model.inertias[body].com());
    fill_point_jacobian(
        model,
        &data.body_poses,
        Some(body),
        &c,
        data.jacobian.as_mut_slice(),
    );
    Ok(&data.jacobian)
}

//! μ in the Christoffel form of eq. 4.17: the reference for the O(n) computation of μ.

use nalgebra::{DMatrix, DVector, Matrix6xX};

use super::TaskDynamics;
use crate::dynamics::christoffel::{
    ChristoffelWorkspace, coriolis_centrifugal_coefficients, velocity_products_full,
};
use crate::error::{check_len, check_output_shape, check_vector};
use crate::kinematics::frame_jacobian_hessian;
use crate::{Data, Model, OscError, Result};

/// Buffers for [`coriolis_centrifugal_force_coefficients`].
#[derive(Debug, Clone)]
pub struct ChristoffelForceWorkspace {
    christoffel: ChristoffelWorkspace,
    coriolis_full: DMatrix<f64>,
    hessian: Matrix6xX<f64>,
    derivatives: Vec<Matrix6xX<f64>>,
}

impl ChristoffelForceWorkspace {
    /// Buffers for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.dof();
        let pairs = n * (n + 1) / 2;
        Self {
            christoffel: ChristoffelWorkspace::new(model),
            coriolis_full: DMatrix::zeros(n, pairs),
            hessian: Matrix6xX::zeros(pairs),
            derivatives: vec![Matrix6xX::zeros(n); n],
        }
    }
}

/// The coefficient matrix M_μ = J̄ᵀ B − Λ H (m × n(n+1)/2) with μ = M_μ [q̇q̇] (eq. 4.17, with
/// J̄ᵀ in place of J⁻ᵀ so that it holds for redundant arms too, §5.1): B of eq. 4.13 and H of
/// eq. 4.16. These are the configuration-dependent coefficients of μ that the two-rate scheme of
/// §4.4.5 refreshes at the low rate. `task` must be up to date at `q`. Updates the kinematic
/// state of `data` at q (joint transforms and body poses, through the Jacobian derivatives); the
/// joint-space model is left alone.
pub fn coriolis_centrifugal_force_coefficients(
    model: &Model,
    data: &mut Data,
    ws: &mut ChristoffelForceWorkspace,
    task: &TaskDynamics,
    q: &[f64],
    out: &mut DMatrix<f64>,
) -> Result<()> {
    let n = model.dof();
    let m = task.dim();
    let pairs = n * (n + 1) / 2;
    check_output_shape(out, m, pairs)?;
    coriolis_centrifugal_coefficients(model, data, &mut ws.christoffel, q, &mut ws.coriolis_full)?;
    let frame = task.task().frame;
    frame_jacobian_hessian(model, data, q, frame, &mut ws.derivatives, &mut ws.hessian)?;
    let jbar = task.dynamically_consistent_inverse();
    let lambda = task.inertia();
    let selection = &task.task().selection;
    let mut h6 = [0.0; 6];
    let mut h_sel = [0.0; 6];
    for p in 0..pairs {
        h6.copy_from_slice(ws.hessian.column(p).as_slice());
        for (r, h) in h_sel.iter_mut().enumerate().take(m) {
            *h = selection.select(r, &h6);
        }
        for r in 0..m {
            let jb: f64 = (0..n)
                .map(|k| jbar[(k, r)] * ws.coriolis_full[(k, p)])
                .sum();
            let lh: f64 = (0..m).map(|k| lambda[(r, k)] * h_sel[k]).sum();
            out[(r, p)] = jb - lh;
        }
    }
    Ok(())
}

/// μ = M_μ [q̇q̇] (eq. 4.17) from the coefficients of [`coriolis_centrifugal_force_coefficients`].
pub fn coriolis_centrifugal_force_from_coefficients(
    coefficients: &DMatrix<f64>,
    qd: &[f64],
    products: &mut [f64],
    out: &mut DVector<f64>,
) -> Result<()> {
    let n = qd.len();
    let pairs = n * (n + 1) / 2;
    if coefficients.ncols() != pairs {
        return Err(OscError::DimensionMismatch {
            argument: "coefficients (columns: n(n+1)/2)",
            expected: pairs,
            actual: coefficients.ncols(),
        });
    }
    check_vector("qd", qd, n)?;
    velocity_products_full(qd, products)?;
    check_len("out", out.as_slice(), coefficients.nrows())?;
    for r in 0..coefficients.nrows() {
        out[r] = (0..pairs).map(|p| coefficients[(r, p)] * products[p]).sum();
    }
    Ok(())
}

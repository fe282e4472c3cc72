//! The partial derivatives ∂A/∂q_k of the kinetic energy matrix and its time derivative Ȧ.
//!
//! Differentiating eq. 3.12 term by term,
//!
//! ∂A/∂q_k = Σ_i m_i (∂J_viᵀ/∂q_k J_vi + J_viᵀ ∂J_vi/∂q_k)
//!         + ∂J_ωiᵀ/∂q_k I_Ci J_ωi + J_ωiᵀ I_Ci ∂J_ωi/∂q_k + J_ωiᵀ (∂I_Ci/∂q_k) J_ωi,
//!
//! where I_Ci = R_0i I_Ci^(i) R_0iᵀ is the centre-of-mass inertia in the base frame. A revolute
//! joint k that supports link i turns R_0i at the rate ∂R_0i/∂q_k = \[z_k\]× R_0i, so
//! ∂I_Ci/∂q_k = \[z_k\]× I_Ci − I_Ci \[z_k\]×; a prismatic joint, or a joint that does not support
//! link i, leaves I_Ci unchanged. The Jacobian derivatives come from
//! [`crate::kinematics::point_jacobian_derivatives`]. These a_ijk = ∂a_ij/∂q_k are the
//! ingredients of the Christoffel symbols (eq. 3.15) and of b(q, q̇) in eq. 3.14.

use nalgebra::{DMatrix, Matrix3, Matrix6xX, Vector3};

use crate::error::{check_output_shape, check_vector};
use crate::kinematics::forward::body_poses_into;
use crate::kinematics::jacobian::fill_point_jacobian;
use crate::kinematics::jacobian_derivative::accumulate_point_jacobian_derivatives;
use crate::model::JointKind;
use crate::spatial::skew;
use crate::{Data, Model, OscError, Result};

/// Preallocated buffers for ∂A/∂q and the Jacobian derivatives it is built from (n³ numbers
/// for ∂A/∂q, 6n² for the ∂J/∂q_k of one centre of mass).
///
/// Create it once per model with [`MassMatrixDerivativeWorkspace::new`];
/// [`mass_matrix_derivatives`] uses it as scratch and [`mass_matrix_time_derivative`] leaves
/// the ∂A/∂q_k in it ([`Self::mass_matrix_derivative`]). The Christoffel symbols build on it
/// ([`super::christoffel::ChristoffelWorkspace`]).
#[derive(Debug, Clone)]
pub struct MassMatrixDerivativeWorkspace {
    dof: usize,
    /// ∂J/∂q_k of one centre of mass (n matrices of 6 × n).
    jacobian_derivatives: Vec<Matrix6xX<f64>>,
    /// ∂A/∂q_k (n matrices of n × n).
    mass_matrix_derivatives: Vec<DMatrix<f64>>,
}

impl MassMatrixDerivativeWorkspace {
    /// A workspace sized for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.dof();
        Self {
            dof: n,
            jacobian_derivatives: vec![Matrix6xX::zeros(n); n],
            mass_matrix_derivatives: vec![DMatrix::zeros(n, n); n],
        }
    }

    /// Number of degrees of freedom this workspace was sized for.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// ∂A/∂q_k (0-based k) of the last computation that kept them here
    /// ([`mass_matrix_time_derivative`], or the Christoffel functions through their workspace).
    pub fn mass_matrix_derivative(&self, k: usize) -> Result<&DMatrix<f64>> {
        self.mass_matrix_derivatives
            .get(k)
            .ok_or(OscError::IndexOutOfRange {
                kind: "joint",
                index: k,
                len: self.dof,
            })
    }

    /// All ∂A/∂q_k of the last computation that kept them here.
    pub(crate) fn mass_matrix_derivatives(&self) -> &[DMatrix<f64>] {
        &self.mass_matrix_derivatives
    }

    /// Checks that this workspace was created for a model of the size of `model`.
    pub(crate) fn check_model(&self, model: &Model) -> Result<()> {
        if self.dof != model.dof() {
            return Err(OscError::WorkspaceMismatch {
                model_dof: model.dof(),
                data_dof: self.dof,
            });
        }
        Ok(())
    }

    /// Checks the inputs and fills the workspace's ∂A/∂q_k at q.
    pub(crate) fn update(&mut self, model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
        model.check_data(data)?;
        self.check_model(model)?;
        check_vector("q", q, model.dof())?;
        accumulate_mass_matrix_derivatives(
            model,
            data,
            &mut self.jacobian_derivatives,
            q,
            &mut self.mass_matrix_derivatives,
        );
        Ok(())
    }
}

/// ∂A/∂q_k for k = 0..n (the a_ijk = ∂a_ij/∂q_k of eq. 3.15), written to `out[k]` (n matrices
/// of n × n, each symmetric), by differentiating eq. 3.12 analytically (see the module
/// documentation). Rotor inertias are constant and do not appear.
///
/// `workspace` provides the scratch for the Jacobian derivatives; nothing is allocated, and
/// `data` is used for private scratch only (its kinematic state and joint-space model are left
/// alone).
///
/// Errors: [`OscError::WorkspaceMismatch`] when `data` or `workspace` belongs to a model of
/// another size, [`OscError::DimensionMismatch`] / [`OscError::NonFinite`] for a bad `q`, and
/// [`OscError::DimensionMismatch`] when `out` is not n matrices of n × n.
pub fn mass_matrix_derivatives(
    model: &Model,
    data: &mut Data,
    workspace: &mut MassMatrixDerivativeWorkspace,
    q: &[f64],
    out: &mut [DMatrix<f64>],
) -> Result<()> {
    model.check_data(data)?;
    workspace.check_model(model)?;
    let n = model.dof();
    check_vector("q", q, n)?;
    if out.len() != n {
        return Err(OscError::DimensionMismatch {
            argument: "out (number of ∂A/∂q_k matrices)",
            expected: n,
            actual: out.len(),
        });
    }
    for m in out.iter() {
        check_output_shape(m, n, n)?;
    }
    accumulate_mass_matrix_derivatives(model, data, &mut workspace.jacobian_derivatives, q, out);
    Ok(())
}

/// Ȧ = Σ_k (∂A/∂q_k) q̇_k, the time derivative of A(q) along q̇ (it appears in b = Ȧ q̇ − ½ (q̇ᵀ
/// A_qi q̇)_i, eq. 3.14), written to `out` (n × n, symmetric). The ∂A/∂q_k are left in
/// `workspace` (see [`MassMatrixDerivativeWorkspace::mass_matrix_derivative`]). No allocation.
///
/// Errors as [`mass_matrix_derivatives`], plus a bad `qd` and an `out` that is not n × n.
pub fn mass_matrix_time_derivative(
    model: &Model,
    data: &mut Data,
    workspace: &mut MassMatrixDerivativeWorkspace,
    q: &[f64],
    qd: &[f64],
    out: &mut DMatrix<f64>,
) -> Result<()> {
    let n = model.dof();
    check_vector("qd", qd, n)?;
    check_output_shape(out, n, n)?;
    workspace.update(model, data, q)?;
    out.fill(0.0);
    for (k, &qdk) in qd.iter().enumerate() {
        out.zip_apply(&workspace.mass_matrix_derivatives[k], |o, d| *o += d * qdk);
    }
    Ok(())
}

/// The computation behind [`mass_matrix_derivatives`], after the checks (q, data and the
/// shapes of `out` and `jacobian_derivatives` are valid). The body poses at q and the COM
/// Jacobians go to `data`'s private scratch.
fn accumulate_mass_matrix_derivatives(
    model: &Model,
    data: &mut Data,
    jacobian_derivatives: &mut [Matrix6xX<f64>],
    q: &[f64],
    out: &mut [DMatrix<f64>],
) {
    for m in out.iter_mut() {
        m.fill(0.0);
    }
    let s = &mut data.scratch;
    body_poses_into(model, q, &mut s.joint_transforms, &mut s.body_poses);
    let poses = &s.body_poses;
    for i in 0..model.dof() {
        let inertia = &model.inertias[i];
        let com_local = inertia.com();
        let pose = poses[i];
        let com = pose.transform_point(&com_local);
        // ∂J/∂q_k and J of the centre of mass of link i.
        accumulate_point_jacobian_derivatives(model, poses, i, &com, jacobian_derivatives);
        fill_point_jacobian(model, poses, Some(i), &com, s.jacobian.as_mut_slice());
        let link = LinkTerms {
            jacobian: &s.jacobian,
            mass: inertia.mass,
            inertia: pose.rotation * inertia.inertia_com() * pose.rotation.transpose(),
        };
        let support = model.support(i);
        for &k in support {
            let inertia_derivative = match model.joints[k].kind {
                JointKind::Revolute => {
                    let zk = skew(&(poses[k].rotation * model.joints[k].axis.vector()));
                    zk * link.inertia - link.inertia * zk
                }
                JointKind::Prismatic => Matrix3::zeros(),
            };
            link.add_derivative(
                &mut out[k],
                &jacobian_derivatives[k],
                &inertia_derivative,
                support,
            );
        }
    }
}
/// The quantities of one link i entering eq. 3.12: its COM Jacobian, mass and base-frame
/// inertia tensor about the COM.
struct LinkTerms<'a> {
    jacobian: &'a Matrix6xX<f64>,
    mass: f64,
    inertia: Matrix3<f64>,
}

impl LinkTerms<'_> {
    /// out += m (∂J_vᵀ J_v + J_vᵀ ∂J_v) + ∂J_ωᵀ I J_ω + J_ωᵀ I ∂J_ω + J_ωᵀ ∂I J_ω for one q_k,
    /// on the columns of the joints that support the link (the others are zero). The sum is
    /// symmetric in the two column indices, so only a ≤ b is computed.
    fn add_derivative(
        &self,
        out: &mut DMatrix<f64>,
        jacobian_derivative: &Matrix6xX<f64>,
        inertia_derivative: &Matrix3<f64>,
        support: &[usize],
    ) {
        let j = self.jacobian;
        let dj = jacobian_derivative;
        let linear = |m: &Matrix6xX<f64>, c: usize| Vector3::new(m[(0, c)], m[(1, c)], m[(2, c)]);
        let angular = |m: &Matrix6xX<f64>, c: usize| Vector3::new(m[(3, c)], m[(4, c)], m[(5, c)]);
        for (s, &a) in support.iter().enumerate() {
            let (va, wa) = (linear(j, a), angular(j, a));
            let (dva, dwa) = (linear(dj, a), angular(dj, a));
            let i_wa = self.inertia * wa;
            let i_dwa = self.inertia * dwa;
            let di_wa = inertia_derivative * wa;
            for &b in &support[s..] {
                let (vb, wb) = (linear(j, b), angular(j, b));
                let (dvb, dwb) = (linear(dj, b), angular(dj, b));
                let value = self.mass * (dva.dot(&vb) + va.dot(&dvb))
                    + i_wa.dot(&dwb)
                    + i_dwa.dot(&wb)
                    + di_wa.dot(&wb);
                out[(a, b)] += value;
                if a != b {
                    out[(b, a)] += value;
                }
            }
        }
    }
}

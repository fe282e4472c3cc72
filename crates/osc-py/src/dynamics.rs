//! Dynamics methods of `osc.Model` (chapter 3 of the notes): A(q) q̈ + b(q, q̇) + g(q) = Γ
//! (eq. 3.13) by CRBA, RNEA and ABA, the Christoffel forms of b (eq. 3.15-3.20), energies.
//!
//! The O(n) and O(n²) calls hold the GIL (releasing it would cost more than they take); the
//! Christoffel forms (O(n⁴)) always release it, A⁻¹ (O(n³)) for large models.

use nalgebra::DMatrix;
use osc_core::dynamics::christoffel::{coriolis_pair_count, velocity_product_count};
use osc_core::dynamics::{
    ChristoffelWorkspace, centrifugal_coefficients, christoffel_symbols, coriolis_centrifugal,
    coriolis_centrifugal_coefficients, coriolis_coefficients, coriolis_matrix, forward_dynamics,
    gravity_torques, inverse_dynamics, kinetic_energy, ltdl_factor, ltdl_solve_columns,
    mass_matrix, nonlinear_effects, potential_energy,
};
use osc_core::{Data, Model, Result as OscResult};
use pyo3::prelude::*;

use crate::arrays;
use crate::errors::{IntoPyResult, osc_error};
use crate::model::{PyModel, Workspace, detach_if};

/// A finite scalar result.
fn finite_scalar(name: &str, value: f64) -> PyResult<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(osc_error(format!(
            "the result of `{name}` is not finite (overflow: the inputs are too large)"
        )))
    }
}

#[pymethods]
impl PyModel {
    /// The joint-space kinetic energy matrix A(q) (n × n, eq. 3.5, 3.12), rotor inertias G² J_m
    /// included on the diagonal, by the composite rigid body algorithm. Symmetric positive
    /// definite.
    #[pyo3(signature = (q, *, out = None))]
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        let ws = &mut *ws;
        ws.read_q(q)?;
        let a = mass_matrix(&self.model, &mut ws.data, &ws.q).py()?;
        arrays::output_dmatrix(py, "mass_matrix", a, out)
    }

    /// A(q)⁻¹ (n × n), from the sparse LᵀDL factorisation of A (no general inverse).
    #[pyo3(signature = (q, *, out = None))]
    fn mass_matrix_inverse<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        let Workspace { data, q: q_buf, .. } = &mut *ws;
        arrays::read_vector(q, "q", q_buf)?;
        let model = &self.model;
        let n = model.dof();
        let mut inverse = DMatrix::identity(n, n);
        detach_if(py, self.is_large(), || {
            mass_matrix(model, data, q_buf)?;
            ltdl_factor(model, data)?;
            ltdl_solve_columns(model, data, &mut inverse)
        })
        .py()?;
        arrays::output_dmatrix(py, "mass_matrix_inverse", &inverse, out)
    }

    /// The gravity torques g(q) (n, eq. 3.22): the joint torques that hold the arm still
    /// against the gravity acceleration `gravity_acceleration` (g0).
    #[pyo3(signature = (q, *, out = None))]
    fn gravity_torques<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        let ws = &mut *ws;
        ws.read_q(q)?;
        let g = gravity_torques(&self.model, &mut ws.data, &ws.q).py()?;
        arrays::output_vector(py, "gravity_torques", g.as_slice(), out)
    }

    /// The centrifugal and Coriolis torques b(q, q̇) (n, eq. 3.14), without gravity (RNEA at
    /// q̈ = 0, g0 = 0).
    #[pyo3(signature = (q, qd, *, out = None))]
    fn coriolis_centrifugal<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        let ws = &mut *ws;
        ws.read_q_qd(q, qd)?;
        let b = coriolis_centrifugal(&self.model, &mut ws.data, &ws.q, &ws.qd).py()?;
        arrays::output_vector(py, "coriolis_centrifugal", b.as_slice(), out)
    }

    /// b(q, q̇) + g(q) (n): the joint torques at q̈ = 0 (recursive Newton–Euler).
    #[pyo3(signature = (q, qd, *, out = None))]
    fn nonlinear_effects<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        let ws = &mut *ws;
        ws.read_q_qd(q, qd)?;
        let h = nonlinear_effects(&self.model, &mut ws.data, &ws.q, &ws.qd).py()?;
        arrays::output_vector(py, "nonlinear_effects", h.as_slice(), out)
    }

    /// Inverse dynamics Γ = A(q) q̈ + b(q, q̇) + g(q) (n, eq. 3.13) by the recursive
    /// Newton–Euler algorithm.
    #[pyo3(signature = (q, qd, qdd, *, out = None))]
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        let ws = &mut *ws;
        ws.read_q_qd(q, qd)?;
        arrays::read_vector(qdd, "qdd", &mut ws.third)?;
        let tau = inverse_dynamics(&self.model, &mut ws.data, &ws.q, &ws.qd, &ws.third).py()?;
        arrays::output_vector(py, "inverse_dynamics", tau.as_slice(), out)
    }

    /// Forward dynamics q̈ = A⁻¹(Γ − b − g) (n) by the articulated body algorithm (O(n), A
    /// never formed).
    #[pyo3(signature = (q, qd, tau, *, out = None))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        let ws = &mut *ws;
        ws.read_q_qd(q, qd)?;
        arrays::read_vector(tau, "tau", &mut ws.third)?;
        let qdd = forward_dynamics(&self.model, &mut ws.data, &ws.q, &ws.qd, &ws.third).py()?;
        arrays::output_vector(py, "forward_dynamics", qdd.as_slice(), out)
    }

    /// The Coriolis coefficients B(q) (n × n(n−1)/2, eq. 3.17) of b(q, q̇) = B(q)[q̇q̇] +
    /// C(q)[q̇²] (eq. 3.16): B[:, (j,k)] = 2 b_i,jk for j < k in the order 12, 13, …, 1n, 23,
    /// …, (n−1)n (eq. 3.20). O(n⁴); releases the GIL.
    fn coriolis_coefficients<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.christoffel_matrix(
            py,
            q,
            "coriolis_coefficients",
            coriolis_pair_count,
            coriolis_coefficients,
        )
    }

    /// The centrifugal coefficients C(q) (n × n, eq. 3.18) of b(q, q̇) = B(q)[q̇q̇] + C(q)[q̇²]
    /// (eq. 3.16): C[i, j] = b_i,jj. O(n⁴); releases the GIL.
    fn centrifugal_coefficients<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.christoffel_matrix(
            py,
            q,
            "centrifugal_coefficients",
            |n| n,
            centrifugal_coefficients,
        )
    }

    /// The n × n(n+1)/2 matrix B(q) of eq. 4.13 with b = B(q)[q̇q̇] for the products
    /// (q̇_j q̇_k, j ≤ k) in the order 11, 12, …, 1n, 22, …, nn (eq. 4.14). Releases the GIL.
    fn coriolis_centrifugal_coefficients<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.christoffel_matrix(
            py,
            q,
            "coriolis_centrifugal_coefficients",
            velocity_product_count,
            coriolis_centrifugal_coefficients,
        )
    }

    /// The Christoffel symbols b_i,jk = ½(∂a_ij/∂q_k + ∂a_ik/∂q_j − ∂a_jk/∂q_i) (eq. 3.15) as
    /// an (n, n, n) array indexed [i, j, k] (0-based), so that b_i = Σ_jk b_i,jk q̇_j q̇_k.
    /// Releases the GIL.
    fn christoffel_symbols<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        ws.read_q(q)?;
        let model = &self.model;
        let n = model.dof();
        let (data, ch, q) = ws.christoffel_parts(model);
        py.detach(|| christoffel_symbols(model, data, ch, q)).py()?;
        let symbols = ch.symbols();
        arrays::output(py, "christoffel_symbols", &[n, n, n], None, |s| {
            s.copy_from_slice(symbols)
        })
    }

    /// ∂A/∂q_k for every k as an (n, n, n) array indexed [k, i, j]. Releases the GIL.
    fn mass_matrix_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        ws.read_q(q)?;
        let model = &self.model;
        let n = model.dof();
        let (data, ch, q) = ws.christoffel_parts(model);
        let mut values = vec![0.0; n * n * n];
        py.detach(|| -> osc_core::Result<()> {
            christoffel_symbols(model, data, ch, q)?;
            for k in 0..n {
                let d = ch.mass_matrix_derivative(k)?;
                for i in 0..n {
                    for j in 0..n {
                        values[(k * n + i) * n + j] = d[(i, j)];
                    }
                }
            }
            Ok(())
        })
        .py()?;
        arrays::output(py, "mass_matrix_derivatives", &[n, n, n], None, |s| {
            s.copy_from_slice(&values)
        })
    }

    /// The matrix C(q, q̇) (n × n) with C_ij = Σ_k b_i,jk q̇_k, so that b = C(q, q̇) q̇ and
    /// Ȧ − 2C is skew-symmetric. Releases the GIL.
    fn coriolis_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        ws.read_q_qd(q, qd)?;
        let model = &self.model;
        let n = model.dof();
        let mut c = DMatrix::zeros(n, n);
        let Workspace {
            data,
            christoffel,
            q,
            qd,
            ..
        } = &mut *ws;
        let ch = christoffel.get_or_insert_with(|| ChristoffelWorkspace::new(model));
        py.detach(|| coriolis_matrix(model, data, ch, q, qd, &mut c))
            .py()?;
        arrays::output_dmatrix(py, "coriolis_matrix", &c, None)
    }

    /// The kinetic energy T = ½ q̇ᵀ A(q) q̇ (eq. 3.5), rotors included.
    fn kinetic_energy(&self, q: &Bound<'_, PyAny>, qd: &Bound<'_, PyAny>) -> PyResult<f64> {
        let mut ws = self.workspace();
        let ws = &mut *ws;
        ws.read_q_qd(q, qd)?;
        let t = kinetic_energy(&self.model, &mut ws.data, &ws.q, &ws.qd).py()?;
        finite_scalar("kinetic_energy", t)
    }

    /// The potential energy U(q) = −Σ m_i p_Ciᵀ g0 (eq. 3.21), zero at the base origin.
    fn potential_energy(&self, q: &Bound<'_, PyAny>) -> PyResult<f64> {
        let mut ws = self.workspace();
        let ws = &mut *ws;
        ws.read_q(q)?;
        let u = potential_energy(&self.model, &mut ws.data, &ws.q).py()?;
        finite_scalar("potential_energy", u)
    }
}

/// An osc-core function writing a Christoffel-form matrix of the model at q.
type ChristoffelFn =
    fn(&Model, &mut Data, &mut ChristoffelWorkspace, &[f64], &mut DMatrix<f64>) -> OscResult<()>;

impl PyModel {
    /// A Christoffel-form matrix at q (n × `columns(n)`), computed by `compute` on the model's
    /// Christoffel workspace without the GIL.
    fn christoffel_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        name: &str,
        columns: fn(usize) -> usize,
        compute: ChristoffelFn,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        ws.read_q(q)?;
        let model = &self.model;
        let mut out = DMatrix::zeros(model.dof(), columns(model.dof()));
        let (data, ch, q) = ws.christoffel_parts(model);
        py.detach(|| compute(model, data, ch, q, &mut out)).py()?;
        arrays::output_dmatrix(py, name, &out, None)
    }
}

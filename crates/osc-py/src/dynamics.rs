//! Dynamics methods of `osc.Model` (chapter 3 of the notes): A(q) q̈ + b(q, q̇) + g(q) = Γ
//! (eq. 3.13) by CRBA, RNEA and ABA, the Christoffel forms of b (eq. 3.15-3.20), energies.

use nalgebra::DMatrix;
use osc_core::dynamics::christoffel::{coriolis_pair_count, velocity_product_count};
use osc_core::dynamics::{
    ChristoffelWorkspace, centrifugal_coefficients, christoffel_symbols, coriolis_centrifugal,
    coriolis_centrifugal_coefficients, coriolis_coefficients, coriolis_matrix, forward_dynamics,
    gravity_torques, inverse_dynamics, kinetic_energy, ltdl_factor, ltdl_solve_columns,
    mass_matrix, nonlinear_effects, potential_energy,
};
use pyo3::prelude::*;

use crate::arrays;
use crate::errors::{IntoPyResult, osc_error};
use crate::model::PyModel;

impl PyModel {
    /// The Christoffel workspace, created on first use.
    fn christoffel_workspace(&mut self) -> &mut ChristoffelWorkspace {
        if self.ws.christoffel.is_none() {
            self.ws.christoffel = Some(ChristoffelWorkspace::new(&self.model));
        }
        self.ws.christoffel.as_mut().expect("set above")
    }
}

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
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.read_q(q)?;
        let a = mass_matrix(&self.model, &mut self.data, &self.ws.q).py()?;
        arrays::output_dmatrix(py, "mass_matrix", a, out)
    }

    /// A(q)⁻¹ (n × n), from the sparse LᵀDL factorisation of A (no general inverse).
    #[pyo3(signature = (q, *, out = None))]
    fn mass_matrix_inverse<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.read_q(q)?;
        mass_matrix(&self.model, &mut self.data, &self.ws.q).py()?;
        ltdl_factor(&self.model, &mut self.data).py()?;
        let n = self.model.dof();
        let mut inverse = DMatrix::identity(n, n);
        ltdl_solve_columns(&self.model, &self.data, &mut inverse).py()?;
        arrays::output_dmatrix(py, "mass_matrix_inverse", &inverse, out)
    }

    /// The gravity torques g(q) (n, eq. 3.22): the joint torques that hold the arm still
    /// against gravity (`gravity_vector`).
    #[pyo3(signature = (q, *, out = None))]
    fn gravity<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.read_q(q)?;
        let g = gravity_torques(&self.model, &mut self.data, &self.ws.q).py()?;
        arrays::output_vector(py, "gravity", g.as_slice(), out)
    }

    /// The centrifugal and Coriolis torques b(q, q̇) (n, eq. 3.14), without gravity (RNEA at
    /// q̈ = 0, g0 = 0).
    #[pyo3(signature = (q, qd, *, out = None))]
    fn coriolis<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.read_q_qd(q, qd)?;
        let b = coriolis_centrifugal(&self.model, &mut self.data, &self.ws.q, &self.ws.qd).py()?;
        arrays::output_vector(py, "coriolis", b.as_slice(), out)
    }

    /// b(q, q̇) + g(q) (n): the joint torques at q̈ = 0 (recursive Newton–Euler).
    #[pyo3(signature = (q, qd, *, out = None))]
    fn nonlinear_effects<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.read_q_qd(q, qd)?;
        let h = nonlinear_effects(&self.model, &mut self.data, &self.ws.q, &self.ws.qd).py()?;
        arrays::output_vector(py, "nonlinear_effects", h.as_slice(), out)
    }

    /// Inverse dynamics Γ = A(q) q̈ + b(q, q̇) + g(q) (n, eq. 3.13) by the recursive
    /// Newton–Euler algorithm.
    #[pyo3(signature = (q, qd, qdd, *, out = None))]
    fn inverse_dynamics<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.read_q_qd(q, qd)?;
        arrays::read_vector(qdd, "qdd", &mut self.ws.third)?;
        let tau = inverse_dynamics(
            &self.model,
            &mut self.data,
            &self.ws.q,
            &self.ws.qd,
            &self.ws.third,
        )
        .py()?;
        arrays::output_vector(py, "inverse_dynamics", tau.as_slice(), out)
    }

    /// Forward dynamics q̈ = A⁻¹(Γ − b − g) (n) by the articulated body algorithm (O(n), A
    /// never formed).
    #[pyo3(signature = (q, qd, tau, *, out = None))]
    fn forward_dynamics<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.read_q_qd(q, qd)?;
        arrays::read_vector(tau, "tau", &mut self.ws.third)?;
        let qdd = forward_dynamics(
            &self.model,
            &mut self.data,
            &self.ws.q,
            &self.ws.qd,
            &self.ws.third,
        )
        .py()?;
        arrays::output_vector(py, "forward_dynamics", qdd.as_slice(), out)
    }

    /// The Coriolis matrix B(q) (n × n(n−1)/2, eq. 3.17) and the centrifugal matrix C(q)
    /// (n × n, eq. 3.18) with b(q, q̇) = B(q)[q̇q̇] + C(q)[q̇²] (eq. 3.16):
    /// B[:, (j,k)] = 2 b_i,jk for j < k in the order 12, 13, …, 1n, 23, …, (n−1)n (eq. 3.20),
    /// C[i, j] = b_i,jj. O(n⁴); releases the GIL.
    ///
    /// Returns:
    ///     (B, C).
    fn christoffel_b_c<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        self.read_q(q)?;
        let n = self.model.dof();
        let mut b = DMatrix::zeros(n, coriolis_pair_count(n));
        let mut c = DMatrix::zeros(n, n);
        self.christoffel_workspace();
        let Self { model, data, ws } = self;
        let ch = ws.christoffel.as_mut().expect("created above");
        let q = &ws.q;
        py.detach(|| {
            coriolis_coefficients(model, data, ch, q, &mut b)?;
            centrifugal_coefficients(model, data, ch, q, &mut c)
        })
        .py()?;
        Ok((
            arrays::output_dmatrix(py, "christoffel_b_c", &b, None)?,
            arrays::output_dmatrix(py, "christoffel_b_c", &c, None)?,
        ))
    }

    /// The n × n(n+1)/2 matrix B(q) of eq. 4.13 with b = B(q)[q̇q̇] for the products
    /// (q̇_j q̇_k, j ≤ k) in the order 11, 12, …, 1n, 22, …, nn (eq. 4.14). Releases the GIL.
    fn coriolis_matrix_full<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.read_q(q)?;
        let n = self.model.dof();
        let mut b = DMatrix::zeros(n, velocity_product_count(n));
        self.christoffel_workspace();
        let Self { model, data, ws } = self;
        let ch = ws.christoffel.as_mut().expect("created above");
        let q = &ws.q;
        py.detach(|| coriolis_centrifugal_coefficients(model, data, ch, q, &mut b))
            .py()?;
        arrays::output_dmatrix(py, "coriolis_matrix_full", &b, None)
    }

    /// The Christoffel symbols b_i,jk = ½(∂a_ij/∂q_k + ∂a_ik/∂q_j − ∂a_jk/∂q_i) (eq. 3.15) as
    /// an (n, n, n) array indexed [i, j, k] (0-based), so that b_i = Σ_jk b_i,jk q̇_j q̇_k.
    /// Releases the GIL.
    fn christoffel_symbols<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.read_q(q)?;
        let n = self.model.dof();
        self.christoffel_workspace();
        let Self { model, data, ws } = self;
        let ch = ws.christoffel.as_mut().expect("created above");
        let q = &ws.q;
        py.detach(|| christoffel_symbols(model, data, ch, q)).py()?;
        let symbols = ch.symbols();
        arrays::output(py, "christoffel_symbols", &[n, n, n], None, |s| {
            s.copy_from_slice(symbols)
        })
    }

    /// ∂A/∂q_k for every k as an (n, n, n) array indexed [k, i, j]. Releases the GIL.
    fn mass_matrix_derivatives<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.read_q(q)?;
        let n = self.model.dof();
        self.christoffel_workspace();
        let Self { model, data, ws } = self;
        let ch = ws.christoffel.as_mut().expect("created above");
        let q = &ws.q;
        py.detach(|| christoffel_symbols(model, data, ch, q)).py()?;
        let ch = &*ch;
        let mut values = vec![0.0; n * n * n];
        for k in 0..n {
            let d = ch.mass_matrix_derivative(k).py()?;
            for i in 0..n {
                for j in 0..n {
                    values[(k * n + i) * n + j] = d[(i, j)];
                }
            }
        }
        arrays::output(py, "mass_matrix_derivatives", &[n, n, n], None, |s| {
            s.copy_from_slice(&values)
        })
    }

    /// The matrix C(q, q̇) (n × n) with C_ij = Σ_k b_i,jk q̇_k, so that b = C(q, q̇) q̇ and
    /// Ȧ − 2C is skew-symmetric. Releases the GIL.
    fn coriolis_matrix<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.read_q_qd(q, qd)?;
        let n = self.model.dof();
        let mut c = DMatrix::zeros(n, n);
        self.christoffel_workspace();
        let Self { model, data, ws } = self;
        let ch = ws.christoffel.as_mut().expect("created above");
        let (q, qd) = (&ws.q, &ws.qd);
        py.detach(|| coriolis_matrix(model, data, ch, q, qd, &mut c))
            .py()?;
        arrays::output_dmatrix(py, "coriolis_matrix", &c, None)
    }

    /// The kinetic energy T = ½ q̇ᵀ A(q) q̇ (eq. 3.5), rotors included.
    fn kinetic_energy(&mut self, q: &Bound<'_, PyAny>, qd: &Bound<'_, PyAny>) -> PyResult<f64> {
        self.read_q_qd(q, qd)?;
        let t = kinetic_energy(&self.model, &mut self.data, &self.ws.q, &self.ws.qd).py()?;
        finite_scalar("kinetic_energy", t)
    }

    /// The potential energy U(q) = −Σ m_i p_Ciᵀ g0 (eq. 3.21), zero at the base origin.
    fn potential_energy(&mut self, q: &Bound<'_, PyAny>) -> PyResult<f64> {
        self.read_q(q)?;
        let u = potential_energy(&self.model, &mut self.data, &self.ws.q).py()?;
        finite_scalar("potential_energy", u)
    }
}

"""Joint-space dynamics of osc.Model against identities between independent algorithms,
finite differences and the published PUMA 560 values of Corke's Robotics Toolbox."""

import numpy as np
import pytest

import osc
from conftest import fd_gradient, random_state

QN = np.array([0, np.pi / 4, np.pi, 0, np.pi / 4, 0])
Q1 = np.array([0, np.pi / 4, -np.pi, 1, np.pi / 4, 0])
Q2 = np.array([0, np.pi / 2, -np.pi, 1, np.pi / 2, 0])
#: The published values carry 4 decimals: half a unit of the last digit, plus rounding of ours.
PUBLISHED_ATOL = 5.01e-5


def test_mass_matrix_symmetric_positive_definite(any_model):
    m, _ = any_model
    for seed in range(3):
        q, _, _ = random_state(m, seed)
        a = m.mass_matrix(q)
        assert a.shape == (m.dof, m.dof)
        np.testing.assert_allclose(a, a.T, atol=1e-14)
        assert np.linalg.eigvalsh(a).min() > 0


def test_mass_matrix_equals_rnea_columns(any_model):
    """A e_i = ID(q, 0, e_i) − ID(q, 0, 0): CRBA against RNEA."""
    m, _ = any_model
    q, _, _ = random_state(m, 1)
    n = m.dof
    g = m.inverse_dynamics(q, np.zeros(n), np.zeros(n))
    cols = np.column_stack([m.inverse_dynamics(q, np.zeros(n), e) - g for e in np.eye(n)])
    np.testing.assert_allclose(m.mass_matrix(q), cols, atol=1e-11)


def test_aba_inverts_rnea(any_model):
    """ABA(q, q̇, RNEA(q, q̇, q̈)) = q̈ and RNEA(q, q̇, ABA(q, q̇, τ)) = τ."""
    m, _ = any_model
    for seed in range(3):
        q, qd, qdd = random_state(m, seed)
        tau = m.inverse_dynamics(q, qd, qdd)
        np.testing.assert_allclose(m.forward_dynamics(q, qd, tau), qdd, atol=1e-9)
        np.testing.assert_allclose(m.inverse_dynamics(q, qd, m.forward_dynamics(q, qd, qdd)), qdd, atol=1e-9)


def test_forward_dynamics_equals_dense_solve(any_model):
    m, _ = any_model
    q, qd, tau = random_state(m, 2)
    a = m.mass_matrix(q)
    h = m.nonlinear_effects(q, qd)
    np.testing.assert_allclose(m.forward_dynamics(q, qd, tau), np.linalg.solve(a, tau - h), atol=1e-9)
    np.testing.assert_allclose(m.mass_matrix_inverse(q), np.linalg.inv(a), atol=1e-9 * np.abs(np.linalg.inv(a)).max())


def test_split_of_nonlinear_effects(any_model):
    m, _ = any_model
    q, qd, _ = random_state(m, 3)
    n = m.dof
    np.testing.assert_allclose(m.nonlinear_effects(q, qd), m.coriolis_centrifugal(q, qd) + m.gravity_torques(q), atol=1e-12)
    np.testing.assert_allclose(m.gravity_torques(q), m.inverse_dynamics(q, np.zeros(n), np.zeros(n)), atol=1e-12)
    np.testing.assert_allclose(m.coriolis_centrifugal(q, np.zeros(n)), 0, atol=1e-15)
    # b is quadratic in q̇
    np.testing.assert_allclose(m.coriolis_centrifugal(q, 2 * qd), 4 * m.coriolis_centrifugal(q, qd), atol=1e-11)


def test_gravity_is_gradient_of_potential_energy(any_model):
    m, _ = any_model
    q, _, _ = random_state(m, 4)
    np.testing.assert_allclose(m.gravity_torques(q), fd_gradient(m.potential_energy, q), atol=1e-7)


def test_kinetic_energy_is_quadratic_form(any_model):
    m, _ = any_model
    q, qd, _ = random_state(m, 5)
    assert m.kinetic_energy(q, qd) == pytest.approx(0.5 * qd @ m.mass_matrix(q) @ qd, rel=1e-12)


def test_mass_matrix_derivatives_finite_differences(any_model):
    m, _ = any_model
    q, _, _ = random_state(m, 6)
    d = m.mass_matrix_derivatives(q)
    h = 1e-6
    for k, e in enumerate(np.eye(m.dof)):
        fd = (m.mass_matrix(q + h * e) - m.mass_matrix(q - h * e)) / (2 * h)
        np.testing.assert_allclose(d[k], fd, atol=1e-7)


def test_christoffel_forms_of_b(any_model):
    """b = Σ b_ijk q̇_j q̇_k = B[q̇q̇] + C[q̇²] (eq. 3.16) = B_full[q̇q̇] (eq. 4.12) = C(q, q̇) q̇,
    all against RNEA's b, and Ȧ − 2C(q, q̇) skew-symmetric."""
    m, _ = any_model
    q, qd, _ = random_state(m, 7)
    n = m.dof
    b = m.coriolis_centrifugal(q, qd)
    sym = m.christoffel_symbols(q)
    np.testing.assert_allclose(np.einsum("ijk,j,k->i", sym, qd, qd), b, atol=1e-10)
    np.testing.assert_allclose(sym, sym.transpose(0, 2, 1), atol=1e-14)
    B, C = m.coriolis_coefficients(q), m.centrifugal_coefficients(q)
    assert B.shape == (n, n * (n - 1) // 2) and C.shape == (n, n)
    pairs = np.array([qd[j] * qd[k] for j in range(n) for k in range(j + 1, n)])
    np.testing.assert_allclose(B @ pairs + C @ qd**2, b, atol=1e-10)
    full = m.coriolis_centrifugal_coefficients(q)
    products = np.array([qd[j] * qd[k] for j in range(n) for k in range(j, n)])
    np.testing.assert_allclose(full @ products, b, atol=1e-10)
    cm = m.coriolis_matrix(q, qd)
    np.testing.assert_allclose(cm @ qd, b, atol=1e-10)
    a_dot = np.einsum("kij,k->ij", m.mass_matrix_derivatives(q), qd)
    s = a_dot - 2 * cm
    np.testing.assert_allclose(s, -s.T, atol=1e-10)


def test_rp_manipulator_b_c_closed_form():
    """RP arm (notes §3.2 Example 1): A = [[a11(q2), 0], [0, m2]] with a11 = I1 + I2 + m2 q2²
    (+ constants), so b_1,12 = m2 q2 and b_2,11 = −m2 q2: B = [[2 m2 q2], [0]],
    C = [[0, 0], [−m2 q2, 0]] (m2 = 1.5, models/README.md)."""
    m = osc.models.rp_manipulator()
    q = np.array([0.7, 0.35])
    B, C = m.coriolis_coefficients(q), m.centrifugal_coefficients(q)
    np.testing.assert_allclose(B, [[2 * 1.5 * 0.35], [0]], atol=1e-12)
    np.testing.assert_allclose(C, [[0, 0], [-1.5 * 0.35, 0]], atol=1e-12)


# ------------------------------------------------------------------- published PUMA values


def published(reference, group, key):
    return np.array(reference["reference_values"][group][key]["value"])


def test_puma_mass_matrix_published(puma_reference):
    m = osc.models.puma560_corke()
    for q, group, key in [
        (QN, "rtb_python_tests", "inertia_qn"),
        (Q1, "rtb_matlab_tests", "inertia_q1"),
        (Q2, "rtb_matlab_tests", "inertia_q2"),
    ]:
        np.testing.assert_allclose(m.mass_matrix(q), published(puma_reference, group, key), atol=PUBLISHED_ATOL)


def test_puma_gravity_published(puma_reference):
    m = osc.models.puma560_corke()
    for q, group, key in [
        (QN, "rtb_python_tests", "gravload_qn"),
        (Q1, "rtb_matlab_tests", "gravload_q1"),
        (Q2, "rtb_matlab_tests", "gravload_q2"),
    ]:
        np.testing.assert_allclose(m.gravity_torques(q), published(puma_reference, group, key), atol=PUBLISHED_ATOL)


def test_puma_inertia_torque_published(puma_reference):
    """itorque(qn, [1, 2, 3, 1, 2, 3]) = M(qn) q̈ = RNEA(qn, 0, q̈) − g(qn)."""
    m = osc.models.puma560_corke()
    qdd = np.array([1, 2, 3, 1, 2, 3.0])
    expected = published(puma_reference, "rtb_python_tests", "itorque_qn_qdd123123")
    np.testing.assert_allclose(m.inverse_dynamics(QN, np.zeros(6), qdd) - m.gravity_torques(QN), expected, atol=PUBLISHED_ATOL)
    expected = published(puma_reference, "rtb_matlab_tests", "itorque_q1_qdd05")
    np.testing.assert_allclose(m.mass_matrix(Q1) @ np.full(6, 0.5), expected, atol=PUBLISHED_ATOL)


def test_puma_coriolis_matrix_published(puma_reference):
    """The toolbox's velocity-coupling matrix C(q, q̇) (C q̇ = b) is the Christoffel form."""
    m = osc.models.puma560_corke()
    np.testing.assert_allclose(
        m.coriolis_matrix(QN, [1, 2, 3, 1, 2, 3.0]),
        published(puma_reference, "rtb_python_tests", "coriolis_qn_qd123123"),
        atol=PUBLISHED_ATOL,
    )
    np.testing.assert_allclose(
        m.coriolis_matrix(Q1, np.full(6, 0.5)),
        published(puma_reference, "rtb_matlab_tests", "coriolis_q1_qd05"),
        atol=PUBLISHED_ATOL,
    )

"""§7.1–7.2, macro/mini structures: osc.MacroMini against numpy from the Model API (the
composed Jacobian, A22, Λ0⁻¹, Λ_m⁻¹ and Λ̄_C of eq. 7.8), the notes' 3-dof example in closed
form (with the misprint of Λ0(1) corrected), Theorem 2 / Corollary 2.1 on random states, and
bad input."""

import numpy as np
import pytest

import osc

PLANAR = np.array([[1.0, 0, 0, 0, 0, 0], [0, 1.0, 0, 0, 0, 0]])
Q_PANDA = np.array([0.3, -0.6, 0.2, -2.0, 0.4, 1.6, 0.5])


@pytest.fixture(scope="module")
def panda():
    return osc.models.panda()


def skew(p):
    return np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])


def dense(model, q, frame, split, rows):
    """(J0, V, Λ0⁻¹, Λ_m⁻¹, Λ̄_C) by the notes' formulas (7.3, 7.4, 7.8) with numpy."""
    A = model.mass_matrix(q)
    J0 = model.jacobian(q, frame)
    J = J0[rows]
    A11, A21, A22 = A[:split, :split], A[split:, :split], A[split:, split:]
    JM, Jm = J[:, :split], J[:, split:]
    A22i = np.linalg.inv(A22)
    l0 = J @ np.linalg.solve(A, J.T)
    lm = Jm @ A22i @ Jm.T
    C = JM - Jm @ A22i @ A21
    lc = C @ np.linalg.inv(A11 - A21.T @ A22i @ A21) @ C.T
    return J0, l0, lm, lc


def test_matches_numpy_from_the_model_api(panda):
    for split, task, rows, frame in [
        (1, "pose", slice(0, 6), "hand_tcp"),
        (2, "position", slice(0, 3), "flange"),
        (4, "orientation", slice(3, 6), "hand_tcp"),
    ]:
        mm = osc.MacroMini(panda, split, frame, task=task)
        mm.update(Q_PANDA)
        J0, l0, lm, lc = dense(panda, Q_PANDA, frame, split, rows)
        np.testing.assert_allclose(mm.basic_jacobian(), J0, atol=1e-12)
        np.testing.assert_allclose(mm.jacobian(), J0[rows], atol=1e-12)
        A = panda.mass_matrix(Q_PANDA)
        np.testing.assert_allclose(mm.mini_mass_matrix(), A[split:, split:], atol=1e-12)
        scale = np.abs(l0).max()
        np.testing.assert_allclose(mm.inertia_inverse(), l0, atol=1e-10 * scale)
        np.testing.assert_allclose(mm.mini_inertia_inverse(), lm, atol=1e-10 * scale)
        np.testing.assert_allclose(mm.coupling_inertia_inverse(), lc, atol=1e-10 * scale)
        np.testing.assert_allclose(mm.inertia(), np.linalg.inv(l0), rtol=1e-8, atol=1e-8)
        np.testing.assert_allclose(mm.mini_inertia(), np.linalg.inv(lm), rtol=1e-7, atol=1e-7)
        # V (eq. 7.4) from the frame poses: p_m from R_M (the split joint's parent link) to the point.
        p = panda.frame_pose(Q_PANDA, frame)[:3, 3]
        r_m = panda.frame_pose(Q_PANDA, f"panda_link{split}")
        V = np.eye(6)
        V[:3, 3:] = -skew(p - r_m[:3, 3])
        np.testing.assert_allclose(mm.velocity_transformation(), V, atol=1e-12)
        np.testing.assert_allclose(mm.macro_rotation(), r_m[:3, :3], atol=1e-12)
        np.testing.assert_allclose(V @ mm.macro_jacobian(), J0[:, :split], atol=1e-12)
        np.testing.assert_allclose(mm.mini_jacobian(), J0[:, split:], atol=1e-12)
        assert (mm.split_joint, mm.macro_dof, mm.mini_dof, mm.dim) == (split, split, 7 - split, J0[rows].shape[0])
        # The task's Λ of the whole model is Λ0.
        np.testing.assert_allclose(mm.inertia(), panda.task_inertia(Q_PANDA, frame, task=task), rtol=1e-8, atol=1e-8)


def test_three_dof_example_in_closed_form():
    i1, m2, m3, q2, q3 = 1.0, 2.0, 1.0, 0.5, 0.5
    model = osc.MacroMini.three_dof_example(i1, m2, m3)
    eta = (i1 + m2 * q2**2) / (i1 + m2 * (q2**2 + q3**2))
    assert eta == pytest.approx(0.75, abs=1e-15)
    for q1 in [0.0, 0.9]:
        mm = osc.MacroMini(model, 1, "ee", task=PLANAR)
        mm.update([q1, q2, q3])
        om = np.array([[np.cos(q1), -np.sin(q1)], [np.sin(q1), np.cos(q1)]])
        # Λ0(1) = diag(m3 + m2 η, m3) = diag(2.5, 1): the notes print m2 + m3 η (= 2.75), a
        # misprint; their own A and J give m3 + m2 η.
        np.testing.assert_allclose(mm.inertia(), om @ np.diag([2.5, 1.0]) @ om.T, atol=1e-12)
        np.testing.assert_allclose(mm.mini_inertia(), om @ np.diag([3.0, 1.0]) @ om.T, atol=1e-12)
        assert abs(np.linalg.eigvalsh(mm.inertia()).max() - 2.75) > 0.2
    default = osc.MacroMini.three_dof_example()
    assert default.mass_matrix([0.1, 0.2, 0.3]).tolist() == osc.models.macro_mini().mass_matrix([0.1, 0.2, 0.3]).tolist()


def test_theorem_2_and_corollary_2_1_on_random_states(panda):
    rng = np.random.default_rng(7)
    worst = -np.inf
    for _ in range(50):
        q = rng.uniform(-2.5, 2.5, 7)
        mm = osc.MacroMini(panda, 1, "hand_tcp")
        mm.update(q)
        assert np.linalg.eigvalsh(mm.coupling_inertia_inverse()).min() >= -1e-12 * np.abs(mm.inertia_inverse()).max()
        for name in ["linear", "angular"]:
            b = mm.block(name)
            np.testing.assert_allclose(
                b["mini_inertia_inverse"] + b["coupling_inertia_inverse"], b["inertia_inverse"], atol=1e-12
            )
            for _ in range(10):
                u = rng.normal(size=3)
                u /= np.linalg.norm(u)
                m_u = 1.0 / (u @ b["inertia_inverse"] @ u)
                m_u_mini = 1.0 / (u @ b["mini_inertia_inverse"] @ u)
                worst = max(worst, (m_u - m_u_mini) / m_u_mini)
    assert worst <= 1e-12


def test_bad_input_raises_osc_error(panda):
    with pytest.raises(osc.OscError, match="n_M ≥ 1"):
        osc.MacroMini(panda, 0, "hand_tcp")
    with pytest.raises(osc.OscError, match="out of range"):
        osc.MacroMini(panda, 7, "hand_tcp")
    with pytest.raises(osc.OscError, match="n_m = 5.*m = 6"):
        osc.MacroMini(panda, 2, "hand_tcp", task="pose")
    osc.MacroMini(panda, 4, "hand_tcp", task="position")  # a 3-dof mini for a 3-dim task
    with pytest.raises(osc.OscError, match="n_m = 3"):
        osc.MacroMini(panda, 4, "hand_tcp", task="pose")
    with pytest.raises(osc.OscError, match="not carried by the mini"):
        osc.MacroMini(panda, 3, "panda_link2", task="position")
    with pytest.raises(osc.OscError):
        osc.MacroMini(panda, "no_such_joint", "hand_tcp")
    with pytest.raises(osc.OscError):
        osc.MacroMini(panda, -1, "hand_tcp")
    with pytest.raises(osc.OscError):
        osc.MacroMini(panda, 1, "nope")
    with pytest.raises(osc.OscError):
        osc.MacroMini(panda, 1, "hand_tcp", task="twist")
    mm = osc.MacroMini(panda, "panda_joint2", "hand_tcp")
    assert mm.split_joint == 1
    with pytest.raises(osc.OscError, match="update"):
        mm.inertia()
    for bad in [np.zeros(6), np.full(7, np.nan), "q"]:
        with pytest.raises(osc.OscError):
            mm.update(bad)
    mm.update(Q_PANDA)
    with pytest.raises(osc.OscError):
        mm.block("diagonal")
    pos = osc.MacroMini(panda, 1, "hand_tcp", task="position")
    pos.update(Q_PANDA)
    with pytest.raises(osc.OscError, match="pose"):
        pos.block("linear")
    with pytest.raises(osc.OscError):
        osc.MacroMini.three_dof_example(-1.0, 1.0, 1.0)
    assert "MacroMini" in repr(mm)

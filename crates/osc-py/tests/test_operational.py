"""Operational-space dynamics against numpy compositions of the joint-space quantities
(Λ⁻¹ = J A⁻¹ Jᵀ, J J̄ = I, J A⁻¹ Nᵀ = 0, μ, p) and the published PUMA 560 Λ."""

import numpy as np
import pytest

import osc
from conftest import random_state

QN = np.array([0, np.pi / 4, np.pi, 0, np.pi / 4, 0])
Q1 = np.array([0, np.pi / 4, -np.pi, 1, np.pi / 4, 0])

#: Non-singular (model, frame, task) combinations: the task Jacobian has full row rank at
#: the random states used (planar arms only with planar tasks).
PLANAR_XY = np.array([[1.0, 0, 0, 0, 0, 0], [0, 1.0, 0, 0, 0, 0]])
CASES = [
    ("puma560", "flange", "pose"),
    ("puma560_corke", "flange", "pose"),
    ("panda", "flange", "pose"),
    ("panda", "hand_tcp", "position"),
    ("panda_nohand", "flange", "orientation"),
    ("ur5", "tool0", "pose"),
    ("planar_3r", "ee", PLANAR_XY),
    ("rp_manipulator", "ee", PLANAR_XY),
]


def reference_model(m, q, qd, frame, task):
    """Λ, Λ⁻¹, J̄, μ, p, Nᵀ composed in numpy from A, b, g, J, J̇q̇ (eq. 5.1-5.11)."""
    j = m.jacobian(q, frame, task=task)
    a = m.mass_matrix(q)
    a_inv = np.linalg.inv(a)
    lam_inv = j @ a_inv @ j.T
    lam = np.linalg.inv(lam_inv)
    jbar = a_inv @ j.T @ lam
    b = m.coriolis_centrifugal(q, qd)
    g = m.gravity_torques(q)
    mu = jbar.T @ b - lam @ m.jacobian_dot_qdot(q, qd, frame, task=task)
    p = jbar.T @ g
    n_t = np.eye(m.dof) - j.T @ jbar.T
    return dict(j=j, a_inv=a_inv, lam_inv=lam_inv, lam=lam, jbar=jbar, mu=mu, p=p, n_t=n_t)


# The identity tests use models set to the exact inverse (`with_singularity_threshold(None)`):
# the default damped policy regularizes Λ wherever σ_min/σ_max(Λ⁻¹) < 1e-6, which for arms
# with light wrists (UR5) happens at regular configurations (see
# test_default_policy_matches_exact).


@pytest.fixture(params=range(len(CASES)), ids=lambda i: f"{CASES[i][0]}-{CASES[i][1]}")
def case(request):
    name, frame, task = CASES[request.param]
    return osc.models.load(name).with_singularity_threshold(None), frame, task


def test_task_inertia_and_inverse(case):
    m, frame, task = case
    for seed in range(2):
        q, qd, _ = random_state(m, seed)
        r = reference_model(m, q, qd, frame, task)
        lam = m.task_inertia(q, frame, task=task)
        np.testing.assert_allclose(m.task_inertia_inverse(q, frame, task=task), r["lam_inv"], atol=1e-10)
        # The O(n) recursion (no A) against the numpy reference J A⁻¹ Jᵀ.
        recursive = m.task_inertia_inverse(q, frame, task=task, method="recursive")
        np.testing.assert_allclose(recursive, r["lam_inv"], atol=1e-10 * max(1.0, np.abs(r["lam_inv"]).max()))
        np.testing.assert_allclose(lam, r["lam"], rtol=1e-8, atol=1e-8 * np.abs(r["lam"]).max())
        np.testing.assert_allclose(lam, lam.T, atol=1e-10 * np.abs(lam).max())
        assert np.linalg.eigvalsh(lam).min() > 0


def test_dynamically_consistent_inverse_identities(case):
    m, frame, task = case
    q, qd, _ = random_state(m, 2)
    r = reference_model(m, q, qd, frame, task)
    # the identities hold to rounding amplified by cond(Λ⁻¹) (up to 1e10 for UR5 states here)
    tol = max(1e-11, 10 * np.finfo(float).eps * np.linalg.cond(r["lam_inv"]))
    jbar = m.dynamically_consistent_inverse(q, frame, task=task)
    k = r["j"].shape[0]
    assert jbar.shape == (m.dof, k)
    np.testing.assert_allclose(r["j"] @ jbar, np.eye(k), atol=tol)  # J J̄ = I
    np.testing.assert_allclose(jbar, r["jbar"], atol=tol * max(1.0, np.abs(r["jbar"]).max()))
    n_t = m.null_space_projector(q, frame, task=task)
    np.testing.assert_allclose(n_t, r["n_t"], atol=tol * max(1.0, np.abs(r["n_t"]).max()))
    j_a_inv = r["j"] @ r["a_inv"]
    np.testing.assert_allclose(j_a_inv @ n_t, 0, atol=tol * np.abs(j_a_inv).max())  # J A⁻¹ Nᵀ = 0
    np.testing.assert_allclose(n_t @ n_t, n_t, atol=tol * max(1.0, np.abs(n_t).max()) ** 2)  # Nᵀ² = Nᵀ
    np.testing.assert_allclose(n_t.T @ jbar, 0, atol=tol * np.abs(jbar).max() * max(1.0, np.abs(n_t).max()))  # N J̄ = 0


def test_task_bias(case):
    m, frame, task = case
    q, qd, _ = random_state(m, 3)
    r = reference_model(m, q, qd, frame, task)
    mu, p = m.task_bias(q, qd, frame, task=task)
    scale = max(1.0, np.abs(r["mu"]).max())
    np.testing.assert_allclose(mu, r["mu"], atol=1e-8 * scale)
    np.testing.assert_allclose(p, r["p"], atol=1e-8 * max(1.0, np.abs(r["p"]).max()))


def test_operational_dynamics_dict(case):
    m, frame, task = case
    q, qd, _ = random_state(m, 4)
    d = m.operational_dynamics(q, qd, frame, task=task)
    # every array key but the two task forces is the name of the method returning that array
    # on its own (bit for bit: the same computation)
    method_keys = {  # key: (arguments before the frame, atol)
        "jacobian": ((q,), 1e-15),
        "jacobian_dot_qdot": ((q, qd), 1e-12),
        "task_inertia": ((q,), 1e-12),
        "task_inertia_inverse": ((q,), 1e-12),
        "dynamically_consistent_inverse": ((q,), 1e-12),
        "null_space_projector": ((q,), 1e-12),
    }
    assert set(d) == set(method_keys) | {"coriolis_centrifugal_force", "gravity_force", "conditioning"}
    for key, (state, atol) in method_keys.items():
        np.testing.assert_allclose(d[key], getattr(m, key)(*state, frame, task=task), atol=atol, err_msg=key)
    mu, p = m.task_bias(q, qd, frame, task=task)
    np.testing.assert_array_equal(d["coriolis_centrifugal_force"], mu)
    np.testing.assert_array_equal(d["gravity_force"], p)
    assert d["conditioning"]["regularized"] is False


def test_operational_equation_of_motion(case):
    """For any Γ = JᵀF, the task acceleration ẍ = J q̈ + J̇q̇ satisfies Λẍ + μ + p = F
    (eq. 4.11), with q̈ from the articulated-body algorithm."""
    m, frame, task = case
    q, qd, _ = random_state(m, 5)
    j = m.jacobian(q, frame, task=task)
    f = np.linspace(-1, 1, j.shape[0]) * 3
    qdd = m.forward_dynamics(q, qd, j.T @ f)
    xdd = j @ qdd + m.jacobian_dot_qdot(q, qd, frame, task=task)
    mu, p = m.task_bias(q, qd, frame, task=task)
    lhs = m.task_inertia(q, frame, task=task) @ xdd + mu + p
    np.testing.assert_allclose(lhs, f, atol=1e-8 * max(1.0, np.abs(f).max(), np.abs(p).max()))


def test_default_policy_matches_exact(case):
    """Where the default (damped) policy does not regularize, it is the exact inverse; where it
    does, it says so."""
    m, frame, task = case
    checked = 0
    for seed in range(6):
        q, qd, _ = random_state(m, seed)
        d = m.operational_dynamics(q, qd, frame, task=task, singularity_threshold=1e-6)
        if d["conditioning"]["regularized"]:
            continue
        checked += 1
        exact = m.task_inertia(q, frame, task=task)
        np.testing.assert_allclose(d["task_inertia"], exact, rtol=1e-12, atol=1e-12 * np.abs(exact).max())
    assert checked > 0


def test_puma_task_inertia_published(puma_reference):
    m = osc.models.puma560_corke()
    ref = puma_reference["reference_values"]
    np.testing.assert_allclose(
        m.task_inertia(QN, "flange"), np.array(ref["rtb_python_tests"]["inertia_x_qn"]["value"]), atol=5.01e-5
    )
    np.testing.assert_allclose(
        m.task_inertia(Q1, "flange"), np.array(ref["rtb_matlab_tests"]["cinertia_q1"]["value"]), atol=5.01e-5
    )
    # |det J0(q1)| = Yoshikawa manipulability 0.0786 (RTB maniplty_test)
    assert abs(np.linalg.det(m.jacobian(Q1, "flange"))) == pytest.approx(
        ref["rtb_matlab_tests"]["maniplty_q1"]["value"]["yoshikawa"], abs=5.01e-5
    )


def test_singular_task_damped_or_error():
    """The planar 3R arm cannot move its tip along z: a position task is singular. The default
    policy returns a finite, symmetric, damped Λ and reports it; the exact policy raises."""
    m = osc.models.planar_3r()
    q = np.array([0.2, 0.5, -0.3])
    d = m.operational_dynamics(q, np.zeros(3), "ee", task="position")
    assert d["conditioning"]["regularized"] is True
    lam = d["task_inertia"]
    assert np.all(np.isfinite(lam))
    np.testing.assert_allclose(lam, lam.T, atol=1e-9 * np.abs(lam).max())
    with pytest.raises(osc.OscError, match="singular"):
        m.task_inertia(q, "ee", task="position", singularity_threshold=None)
    with pytest.raises(osc.OscError, match="singular"):
        m.with_singularity_threshold(None).task_inertia(q, "ee", task="position")
    with pytest.raises(osc.OscError, match="singularity_threshold"):
        m.task_inertia(q, "ee", task="position", singularity_threshold=2.0)


#: Every operational-space method of Model, called on the planar 3R arm with a pose task (6
#: rows, 3 dof: Λ⁻¹ is singular at every q), with keyword arguments `kw`.
P3R_Q, P3R_QD = np.array([0.2, 0.5, -0.3]), np.array([0.3, -0.2, 0.1])
OPERATIONAL_CALLS = {
    "task_inertia": lambda m, **kw: m.task_inertia(P3R_Q, "ee", **kw),
    "task_bias": lambda m, **kw: m.task_bias(P3R_Q, P3R_QD, "ee", **kw),
    "dynamically_consistent_inverse": lambda m, **kw: m.dynamically_consistent_inverse(P3R_Q, "ee", **kw),
    "null_space_projector": lambda m, **kw: m.null_space_projector(P3R_Q, "ee", **kw),
    "operational_dynamics": lambda m, **kw: m.operational_dynamics(P3R_Q, P3R_QD, "ee", **kw),
    "task_inertia_in_representation": lambda m, **kw: m.task_inertia_in_representation(P3R_Q, "ee", **kw),
    "dissipative_torque": lambda m, **kw: m.dissipative_torque(P3R_Q, P3R_QD, "ee", 10.0, 2.0, **kw),
    "dissipation_matrix": lambda m, **kw: m.dissipation_matrix(P3R_Q, "ee", 10.0, 2.0, **kw),
}


def assert_same(a, b):
    """Bit-for-bit equality of two results (arrays, tuples of arrays, dicts of them)."""
    if isinstance(a, dict):
        assert set(a) == set(b)
        for k in a:
            assert_same(a[k], b[k])
    elif isinstance(a, tuple):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            assert_same(x, y)
    else:
        np.testing.assert_array_equal(a, b)


def test_singularity_threshold_is_a_model_setting():
    m = osc.models.planar_3r()
    assert m.singularity_threshold == 1e-6
    exact = m.with_singularity_threshold(None)
    assert exact.singularity_threshold is None
    assert m.singularity_threshold == 1e-6  # a copy: the original is unchanged
    coarse = m.with_singularity_threshold(1e-2)
    assert coarse.singularity_threshold == 1e-2
    assert coarse.with_singularity_threshold(...).singularity_threshold == 1e-2  # ... keeps it
    # the models derived from one keep its setting
    for derived in (coarse.copy(), coarse.with_gravity_acceleration([0, 0, -1.0]), coarse.with_scaled_inertias(2.0)):
        assert derived.singularity_threshold == 1e-2
    for bad in (0.0, 1.0, -1e-3, 2.0, float("nan"), float("inf"), "small", True, [1e-3]):
        with pytest.raises(osc.OscError, match="singularity_threshold"):
            m.with_singularity_threshold(bad)
    assert "singularity_threshold=1e-6" in repr(m) and "singularity_threshold=None" in repr(exact)


@pytest.mark.parametrize("name", sorted(OPERATIONAL_CALLS))
def test_singularity_threshold_per_call_override(name):
    """Every operational-space method: omitted (or ``...``) is the model's setting, a number
    or None overrides it for the call, bit for bit what a model with that setting gives."""
    call = OPERATIONAL_CALLS[name]
    damped = osc.models.planar_3r()
    exact = damped.with_singularity_threshold(None)
    coarse = damped.with_singularity_threshold(1e-2)
    reference = call(damped)
    assert_same(call(damped, singularity_threshold=...), reference)
    assert_same(call(exact, singularity_threshold=1e-6), reference)
    assert_same(call(damped, singularity_threshold=1e-2), call(coarse))
    with pytest.raises(osc.OscError, match="singular"):
        call(exact)
    with pytest.raises(osc.OscError, match="singular"):
        call(damped, singularity_threshold=None)
    with pytest.raises(osc.OscError, match="singularity_threshold"):
        call(damped, singularity_threshold=1.5)
    with pytest.raises(osc.OscError, match="singularity_threshold"):
        call(damped, singularity_threshold="small")
    # the setting matters: a coarser threshold damps more
    lam_damped = damped.task_inertia(P3R_Q, "ee")
    assert np.abs(coarse.task_inertia(P3R_Q, "ee")).max() < np.abs(lam_damped).max()


def test_singularity_threshold_in_signatures():
    """help() and inspect show the keyword with the default ``...`` (the model's setting)."""
    import inspect

    m = osc.models.panda()
    for name in OPERATIONAL_CALLS:
        parameter = inspect.signature(getattr(m, name)).parameters["singularity_threshold"]
        assert parameter.default is ..., name
        assert parameter.kind is inspect.Parameter.KEYWORD_ONLY, name


@pytest.mark.parametrize("pos_rep", ["cartesian", "cylindrical", "spherical"])
@pytest.mark.parametrize("rot_rep", ["direction_cosines", "euler_angles", "euler_parameters"])
def test_task_inertia_in_representation(pos_rep, rot_rep):
    """Λ(x) = E⁺ᵀ Λ0 E⁺ (eq. 4.45), and the kinetic energy ½ ẋᵀ Λ(x) ẋ = ½ ϑᵀ Λ0 ϑ for
    ẋ = E ϑ (exact also for the redundant representations)."""
    m = osc.models.puma560()
    q = np.array([0.3, -0.8, 1.1, 0.4, 0.9, -0.5])
    x = m.pose_coordinates(q, "flange", pos_rep, rot_rep)
    e_plus = osc.representation_left_inverse(pos_rep, rot_rep, x[:3], x[3:])
    e = osc.representation_matrix(pos_rep, rot_rep, x[:3], x[3:])
    lam0 = m.task_inertia(q, "flange")
    lam_x = m.task_inertia_in_representation(q, "flange", pos_rep, rot_rep)
    np.testing.assert_allclose(lam_x, e_plus.T @ lam0 @ e_plus, atol=1e-9 * np.abs(lam0).max())
    theta = np.array([0.1, -0.2, 0.3, 0.4, -0.5, 0.6])
    xdot = e @ theta
    assert 0.5 * xdot @ lam_x @ xdot == pytest.approx(0.5 * theta @ lam0 @ theta, rel=1e-9)


def test_null_space_torque_and_dissipation():
    """Γ0 = −A(∇V0 + k_vq q̇) (§5.1.4) and Γ_dis = −D q̇, D = (k_v − k_vq) JᵀΛJ + k_vq A ≻ 0
    (§5.1.3), against numpy."""
    m = osc.models.panda()
    q, qd, _ = random_state(m, 1)
    q0 = np.zeros(7)
    a = m.mass_matrix(q)
    g0 = m.null_space_torque(q, qd, q0, 25.0, 4.0)
    np.testing.assert_allclose(g0, -a @ (25.0 * (q - q0) + 4.0 * qd), atol=1e-10)
    # joint-limit band: joint 1 put 0.05 inside a 0.2 margin above its lower limit, so the
    # penalty ½ k d² with depth d = 0.15 adds −A (−k d e_1)
    q_low = q.copy()
    q_low[0] = m.lower_limits[0] + 0.05
    with_limits = m.null_space_torque(q_low, qd, q0, 25.0, 4.0, joint_limit_margin=0.2, joint_limit_stiffness=100.0)
    plain = m.null_space_torque(q_low, qd, q0, 25.0, 4.0)
    np.testing.assert_allclose(with_limits - plain, -m.mass_matrix(q_low) @ (-100.0 * 0.15 * np.eye(7)[0]), atol=1e-10)
    # the projected Γ0 produces no task acceleration
    n_t = m.null_space_projector(q, "flange", singularity_threshold=None)
    j = m.jacobian(q, "flange")
    np.testing.assert_allclose(j @ np.linalg.solve(a, n_t @ g0), 0, atol=1e-9)
    # dissipation
    k_v, k_vq = 20.0, 5.0
    lam = m.task_inertia(q, "flange")
    d = (k_v - k_vq) * j.T @ lam @ j + k_vq * a
    np.testing.assert_allclose(m.dissipation_matrix(q, "flange", k_v, k_vq), d, atol=1e-9 * np.abs(d).max())
    assert np.linalg.eigvalsh(0.5 * (d + d.T)).min() > 0
    np.testing.assert_allclose(m.dissipative_torque(q, qd, "flange", k_v, k_vq), -d @ qd, atol=1e-9 * np.abs(d).max())
    with pytest.raises(osc.OscError):
        m.null_space_torque(q, qd, q0, -1.0, 4.0)


def test_task_inertia_inverse_method_is_checked():
    m = osc.models.puma560()
    with pytest.raises(osc.OscError, match="method"):
        m.task_inertia_inverse(np.zeros(6), "flange", method="dense")
    with pytest.raises(osc.OscError):
        m.task_inertia_inverse(np.zeros(6), "flange", method=3)

"""Orientation and position representations: E(x), E⁺(x) against finite differences of the
coordinates along a known motion, conversions, δΦ, angular motion from trajectories, Ω/Ω̄."""

import numpy as np
import pytest

import osc

POS_REPS = ["cartesian", "cylindrical", "spherical"]
ROT_REPS = ["direction_cosines", "euler_angles", "euler_parameters"]


def expm_so3(w):
    """Rodrigues' formula, independent of osc."""
    th = np.linalg.norm(w)
    if th == 0:
        return np.eye(3)
    k = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]) / th
    return np.eye(3) + np.sin(th) * k + (1 - np.cos(th)) * k @ k


R0 = expm_so3(np.array([0.3, -0.5, 0.8]))
P0 = np.array([0.4, -0.3, 0.7])
V = np.array([0.2, 0.1, -0.3])
W = np.array([-0.4, 0.6, 0.25])


def coordinates(t, pos_rep, rot_rep):
    """x(t) for the motion p(t) = P0 + V t, R(t) = exp(ŵ t) R0 (ω = W in the base frame)."""
    x_p = osc.position_to_coordinates(P0 + V * t, pos_rep)
    x_r = osc.rotation_to_coordinates(expm_so3(W * t) @ R0, rot_rep)
    return np.concatenate([x_p, x_r])


@pytest.mark.parametrize("pos_rep", POS_REPS)
@pytest.mark.parametrize("rot_rep", ROT_REPS)
def test_representation_matrix_maps_velocities_to_rates(pos_rep, rot_rep):
    """ẋ = E(x) [v; ω] (eq. 2.16, 2.35), by central differences of x(t); E⁺E = I."""
    x = coordinates(0.0, pos_rep, rot_rep)
    m_r = {"direction_cosines": 9, "euler_angles": 3, "euler_parameters": 4}[rot_rep]
    e = osc.representation_matrix(pos_rep, rot_rep, x[:3], x[3:])
    assert e.shape == (3 + m_r, 6)
    h = 1e-6
    xdot = (coordinates(h, pos_rep, rot_rep) - coordinates(-h, pos_rep, rot_rep)) / (2 * h)
    np.testing.assert_allclose(e @ np.concatenate([V, W]), xdot, atol=1e-8)
    e_plus = osc.representation_left_inverse(pos_rep, rot_rep, x[:3], x[3:])
    assert e_plus.shape == (6, 3 + m_r)
    np.testing.assert_allclose(e_plus @ e, np.eye(6), atol=1e-12)


def test_singular_representations_raise():
    with pytest.raises(osc.OscError, match="singular"):
        osc.representation_matrix("cylindrical", "euler_parameters", [0, 0.3, 1], [1, 0, 0, 0])
    with pytest.raises(osc.OscError, match="singular"):
        osc.representation_matrix("cartesian", "euler_angles", [0, 0, 0], [0.1, 0.0, 0.2])
    with pytest.raises(osc.OscError, match="singular"):
        osc.rotation_to_euler_angles(np.eye(3))
    # E⁺ stays finite there
    assert np.all(np.isfinite(osc.representation_left_inverse("cylindrical", "euler_angles", [0, 0.3, 1], [0.1, 0, 0.2])))


def test_euler_angles_round_trip_and_zxz_convention():
    a = np.array([0.3, 1.1, -0.7])
    r = osc.euler_angles_to_rotation(a)
    rz = lambda t: np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0], [0, 0, 1]])
    rx = lambda t: np.array([[1, 0, 0], [0, np.cos(t), -np.sin(t)], [0, np.sin(t), np.cos(t)]])
    np.testing.assert_allclose(r, rz(0.3) @ rx(1.1) @ rz(-0.7), atol=1e-15)
    np.testing.assert_allclose(osc.rotation_to_euler_angles(r), a, atol=1e-12)


def test_euler_parameters_round_trip():
    r = R0
    lam = osc.rotation_to_euler_parameters(r)
    assert lam[0] >= 0 and np.linalg.norm(lam) == pytest.approx(1.0)
    np.testing.assert_allclose(osc.rotation_to_euler_parameters(r), lam)
    np.testing.assert_allclose(osc.euler_parameters_to_rotation(lam), r, atol=1e-14)
    np.testing.assert_allclose(osc.euler_parameters_to_rotation(-lam), r, atol=1e-14)
    # axis-angle: λ = (cos θ/2, sin θ/2 u)
    u = np.array([1.0, 2.0, 2.0]) / 3
    np.testing.assert_allclose(osc.axis_angle_to_euler_parameters(u, 0.8), np.r_[np.cos(0.4), np.sin(0.4) * u], atol=1e-15)
    np.testing.assert_allclose(osc.axis_angle_to_rotation(u, 0.8), expm_so3(0.8 * u), atol=1e-15)
    np.testing.assert_allclose(osc.rotation_vector(expm_so3(0.8 * u)), 0.8 * u, atol=1e-14)
    np.testing.assert_allclose(osc.rotation_to_direction_cosines(r), r.T.reshape(-1), atol=0)
    with pytest.raises(osc.OscError):
        osc.euler_parameters_to_rotation([0, 0, 0, 0])


def test_coordinates_round_trip():
    for rep in POS_REPS:
        x = osc.position_to_coordinates(P0, rep)
        np.testing.assert_allclose(osc.coordinates_to_position(x, rep), P0, atol=1e-15)
    for rep in ROT_REPS:
        x = osc.rotation_to_coordinates(R0, rep)
        np.testing.assert_allclose(osc.coordinates_to_rotation(x, rep), R0, atol=1e-14)
    with pytest.raises(osc.OscError, match="rotation"):
        osc.coordinates_to_rotation(np.ones(9), "direction_cosines")


def test_orientation_error_formulas():
    """R = exp(δΦ̂) R_d: exact θu, Euler parameters 2 sin(θ/2) u (eq. 4.61), direction cosines
    sin θ u (eq. 4.60)."""
    u = np.array([2.0, -1.0, 2.0]) / 3
    theta = 1.2
    r_d = R0
    r = expm_so3(theta * u) @ r_d
    np.testing.assert_allclose(osc.orientation_error(r, r_d, "exact"), theta * u, atol=1e-14)
    np.testing.assert_allclose(osc.orientation_error(r, r_d), 2 * np.sin(theta / 2) * u, atol=1e-14)
    np.testing.assert_allclose(osc.orientation_error(r, r_d, "direction_cosines"), np.sin(theta) * u, atol=1e-14)
    with pytest.raises(osc.OscError, match="orientation_error"):
        osc.orientation_error(r, r_d, "bad")


def test_angular_motion_from_trajectories():
    """ω_d, ω̇_d from λ_d(t) and from the direction cosines x_rd(t) of R(t) = exp(ŵ(t)) R0 with
    w(t) = W t + ½ A t² (ω = W + A t when W ∥ A): the analytic (W, A) at t = 0."""
    a = 0.5 * W  # parallel, so ω(t) = W + A t exactly
    h = 1e-4

    def r(t):
        return expm_so3(W * t + 0.5 * a * t * t) @ R0

    lam = [osc.rotation_to_euler_parameters(r(t)) for t in (-h, 0, h)]
    lam_dot = (lam[2] - lam[0]) / (2 * h)
    lam_ddot = (lam[2] - 2 * lam[1] + lam[0]) / h**2
    w, wd = osc.angular_motion_from_euler_parameters(lam[1], lam_dot, lam_ddot)
    np.testing.assert_allclose(w, W, atol=1e-7)
    np.testing.assert_allclose(wd, a, atol=1e-5)
    x = [r(t).T.reshape(-1) for t in (-h, 0, h)]
    w, wd = osc.angular_motion_from_direction_cosines(x[1], (x[2] - x[0]) / (2 * h), (x[2] - 2 * x[1] + x[0]) / h**2)
    np.testing.assert_allclose(w, W, atol=1e-7)
    np.testing.assert_allclose(wd, a, atol=1e-5)
    # and back: the rates of λ and of the direction cosines
    ld, ldd = osc.euler_parameter_rates(lam[1], W, a)
    np.testing.assert_allclose(ld, lam_dot, atol=1e-7)
    np.testing.assert_allclose(ldd, lam_ddot, atol=1e-5)
    xd, xdd = osc.direction_cosine_rates(r(0), W, a)
    np.testing.assert_allclose(xd, (x[2] - x[0]) / (2 * h), atol=1e-7)


def test_selection_matrices():
    frame = expm_so3(np.array([0.2, 0.4, -0.1]))
    omega, omega_bar = osc.selection_matrices([True, True, False], [False, True, True], frame, frame)
    np.testing.assert_allclose(omega + omega_bar, np.eye(6), atol=1e-15)
    np.testing.assert_allclose(omega @ omega, omega, atol=1e-15)
    np.testing.assert_allclose(omega @ omega_bar, 0, atol=1e-15)
    # the force-controlled direction is the z axis of the task frame
    z = frame[:, 2]
    np.testing.assert_allclose(omega_bar[:3, :3], np.outer(z, z), atol=1e-15)
    assert np.trace(omega) == pytest.approx(4)
    with pytest.raises(osc.OscError):
        osc.selection_matrices([True, True], [True, True, True])


def test_skew():
    v = np.array([1.0, -2.0, 3.0])
    w = np.array([0.5, 0.1, -0.7])
    np.testing.assert_allclose(osc.skew(v) @ w, np.cross(v, w), atol=1e-15)


ROTATION_FUNCTIONS = [
    ("rotation_to_euler_parameters", osc.rotation_to_euler_parameters),
    ("rotation_to_euler_angles", osc.rotation_to_euler_angles),
    ("rotation_to_direction_cosines", osc.rotation_to_direction_cosines),
    ("rotation_to_coordinates", lambda r: osc.rotation_to_coordinates(r, "euler_parameters")),
    ("rotation_vector", osc.rotation_vector),
    ("orientation_error", lambda r: osc.orientation_error(r, np.eye(3))),
    ("orientation_error(r_d)", lambda r: osc.orientation_error(np.eye(3), r)),
]


@pytest.mark.parametrize("name, f", ROTATION_FUNCTIONS, ids=[n for n, _ in ROTATION_FUNCTIONS])
def test_every_rotation_argument_is_validated(name, f):
    """One validation for every rotation argument: what is not a rotation raises, a rotation
    in float32 or rounded to six decimals is accepted and re-orthonormalised."""
    r = osc.axis_angle_to_rotation([1.0, 2.0, 3.0], 0.7)
    for bad in (np.zeros((3, 3)), 2.0 * r, r @ np.diag([1.0, 1.0, -1.0]), np.outer([1.0, 0, 0], [1.0, 0, 0])):
        with pytest.raises(osc.OscError, match="not a rotation"):
            f(bad)
    exact = f(r)
    for near in (r.astype(np.float32), np.round(r, 6)):
        np.testing.assert_allclose(f(near), exact, atol=1e-5)


def test_near_rotations_are_re_orthonormalised_to_the_nearest_rotation():
    r = osc.axis_angle_to_rotation([0.0, 0.6, 0.8], 1.1)
    rounded = np.round(r, 6)
    lam = osc.rotation_to_euler_parameters(rounded)
    assert abs(np.linalg.norm(lam) - 1.0) < 1e-15
    back = osc.euler_parameters_to_rotation(lam)
    np.testing.assert_allclose(back.T @ back, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(back, r, atol=2e-6)
    # An exact rotation is used as given (bit for bit the same result as before).
    np.testing.assert_array_equal(osc.rotation_to_direction_cosines(r), osc.rotation_to_direction_cosines(r.copy()))

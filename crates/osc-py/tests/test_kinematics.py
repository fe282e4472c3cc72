"""Kinematics of osc.Model against finite differences, closed forms and published poses."""

import numpy as np
import pytest

import osc
from interrupts import seconds_until_interrupted
from conftest import MODELS, fd_jacobian, random_state, vee


def test_frame_pose_is_rigid_and_consistent(any_model):
    m, frame = any_model
    q, _, _ = random_state(m, 0)
    t = m.frame_pose(q, frame)
    assert t.shape == (4, 4) and t.dtype == np.float64 and t.flags.c_contiguous
    r = t[:3, :3]
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_array_equal(t[3], [0, 0, 0, 1])
    np.testing.assert_allclose(m.frame_position(q, frame), t[:3, 3], atol=0)
    np.testing.assert_allclose(m.frame_rotation(q, frame), r, atol=0)
    all_poses = m.frame_poses(q)
    assert all_poses.shape == (len(m.frame_names), 4, 4)
    np.testing.assert_allclose(all_poses[m.frame_index(frame)], t, atol=1e-15)
    # frames by index
    np.testing.assert_array_equal(m.frame_pose(q, m.frame_index(frame)), t)


def test_frame_pose_is_composition_of_placements(any_model):
    """T_0f = T_0,body · placement (the frame's fixed placement on its body)."""
    m, _ = any_model
    q, _, _ = random_state(m, 4)
    poses = m.frame_poses(q)
    for k, (name, body) in enumerate(zip(m.frame_names, m.frame_bodies)):
        if body < 0:
            np.testing.assert_allclose(poses[k], m.frame_placement(name), atol=1e-12)


def test_published_poses():
    # models/README.md: Panda ERD "default" pose → flange at (0.30688, 0, 0.59028);
    # UR5 q = 0 → flange at (−0.81725, −0.19145, −0.005491) (UR's DH, 5-digit figures).
    panda = osc.models.panda()
    q = [0, -0.785398, 0, -2.35619, 0, 1.5707, 0.785398]
    np.testing.assert_allclose(panda.frame_position(q, "flange"), [0.30688, 0, 0.59028], atol=1e-5)
    ur5 = osc.models.ur5()
    np.testing.assert_allclose(
        ur5.frame_position(np.zeros(6), "flange"), [-0.81725, -0.19145, -0.005491], atol=1e-5
    )


def test_planar_3r_closed_form_jacobian():
    """Notes §2.2.4: the planar 3R tip Jacobian, rows (x, y) and the z rotation."""
    m = osc.models.planar_3r()
    q = np.array([0.2, 0.9, -0.4])
    c = np.cumsum(q)
    s1, s12, s123 = np.sin(c)
    c1, c12, c123 = np.cos(c)
    expected_xy = np.array(
        [
            [-s1 - s12 - s123, -s12 - s123, -s123],
            [c1 + c12 + c123, c12 + c123, c123],
        ]
    )
    j = m.jacobian(q, "ee")
    np.testing.assert_allclose(j[:2], expected_xy, atol=1e-12)
    np.testing.assert_allclose(j[5], [1, 1, 1], atol=1e-12)
    np.testing.assert_allclose(j[[2, 3, 4]], 0, atol=1e-12)


def test_jacobian_against_finite_differences(any_model):
    m, frame = any_model
    for seed in range(3):
        q, _, _ = random_state(m, seed)
        j = m.jacobian(q, frame)
        assert j.shape == (6, m.dof)
        np.testing.assert_allclose(j, fd_jacobian(m, q, frame), atol=2e-8)


def test_jacobian_task_rows(any_model):
    m, frame = any_model
    q, _, _ = random_state(m, 1)
    j = m.jacobian(q, frame)
    np.testing.assert_array_equal(m.jacobian(q, frame, task="position"), j[:3])
    np.testing.assert_array_equal(m.jacobian(q, frame, task="orientation"), j[3:])
    np.testing.assert_array_equal(m.jacobian(q, frame, task="pose"), j)
    s = np.array([[0, 0, 1.0, 0, 0, 0], [0, 0, 0, 0, 0, 1.0]])
    np.testing.assert_allclose(m.jacobian(q, frame, task=s), s @ j, atol=1e-15)
    with pytest.raises(osc.OscError, match="orthonormal"):
        m.jacobian(q, frame, task=np.ones((2, 6)))
    with pytest.raises(osc.OscError, match="task"):
        m.jacobian(q, frame, task="elbow")


def test_point_jacobian_against_finite_differences():
    m = osc.models.panda()
    q, _, _ = random_state(m, 2)
    point = np.array([0.05, -0.02, 0.1])

    def position(q):
        t = m.frame_pose(q, "panda_link5")
        return t[:3, :3] @ point + t[:3, 3]

    h = 1e-6
    fd = np.column_stack(
        [(position(q + h * e) - position(q - h * e)) / (2 * h) for e in np.eye(7)]
    )
    j = m.point_jacobian(q, "panda_link5", point)
    np.testing.assert_allclose(j[:3], fd, atol=1e-8)
    np.testing.assert_allclose(j[3:], m.jacobian(q, "panda_link5")[3:], atol=1e-15)


def test_jacobian_dot_qdot_against_finite_differences(any_model):
    """J̇q̇ = d/dt(J(q + t q̇)) q̇ at t = 0, by central differences of the Jacobian."""
    m, frame = any_model
    q, qd, _ = random_state(m, 3)
    h = 1e-6
    jdot = (m.jacobian(q + h * qd, frame) - m.jacobian(q - h * qd, frame)) / (2 * h)
    np.testing.assert_allclose(m.jacobian_dot_qdot(q, qd, frame), jdot @ qd, atol=1e-7)
    np.testing.assert_allclose(
        m.jacobian_dot_qdot(q, qd, frame, task="position"), (jdot @ qd)[:3], atol=1e-7
    )


def test_frame_velocity(any_model):
    m, frame = any_model
    q, qd, _ = random_state(m, 6)
    np.testing.assert_allclose(m.frame_velocity(q, qd, frame), m.jacobian(q, frame) @ qd, atol=1e-14)


@pytest.mark.parametrize("pos_rep", ["cartesian", "cylindrical", "spherical"])
@pytest.mark.parametrize("rot_rep", ["direction_cosines", "euler_angles", "euler_parameters"])
def test_representation_jacobian_against_finite_differences(pos_rep, rot_rep):
    """J = E(x) J0 = ∂G/∂q (eq. 2.2, 2.16), by central differences of pose_coordinates."""
    m = osc.models.puma560()
    q = np.array([0.3, -0.8, 1.1, 0.4, 0.9, -0.5])
    x = m.pose_coordinates(q, "flange", pos_rep, rot_rep)
    assert x.shape == ({"direction_cosines": 12, "euler_angles": 6, "euler_parameters": 7}[rot_rep],)
    h = 1e-6
    fd = np.column_stack(
        [
            (m.pose_coordinates(q + h * e, "flange", pos_rep, rot_rep)
             - m.pose_coordinates(q - h * e, "flange", pos_rep, rot_rep)) / (2 * h)
            for e in np.eye(6)
        ]
    )
    np.testing.assert_allclose(m.representation_jacobian(q, "flange", pos_rep, rot_rep), fd, atol=1e-7)


def test_pose_coordinates_round_trip():
    m = osc.models.ur5()
    q, _, _ = random_state(m, 8)
    t = m.frame_pose(q, "tool0")
    x = m.pose_coordinates(q, "tool0", "spherical", "euler_parameters")
    np.testing.assert_allclose(osc.coordinates_to_position(x[:3], "spherical"), t[:3, 3], atol=1e-12)
    np.testing.assert_allclose(osc.euler_parameters_to_rotation(x[3:]), t[:3, :3], atol=1e-12)


def test_inverse_kinematics_round_trip():
    m = osc.models.puma560()
    q_true = np.array([0.3, -0.8, 1.1, 0.4, 0.9, -0.5])
    target = m.frame_pose(q_true, "flange")
    q, info = m.inverse_kinematics("flange", target, q_true + 0.1)
    np.testing.assert_allclose(m.frame_pose(q, "flange"), target, atol=1e-9)
    assert info["iterations"] > 0 and info["position_error"] < 1e-9
    with pytest.raises(osc.OscError, match="converge"):
        far = target.copy()
        far[:3, 3] = [5.0, 0, 0]  # out of reach
        m.inverse_kinematics("flange", far, q_true, max_iterations=20)


def test_inverse_kinematics_counts_every_chunk_and_stops_on_ctrl_c():
    m = osc.models.puma560()
    q_true = np.array([0.3, -0.8, 1.1, 0.4, 0.9, -0.5])
    far = m.frame_pose(q_true, "flange")
    far[:3, 3] = [5.0, 0, 0]  # out of reach: the iteration never converges
    # More iterations than one GIL-free chunk (10 000): the message counts them all.
    with pytest.raises(osc.OscError, match="25000"):
        m.inverse_kinematics("flange", far, q_true, max_iterations=25_000)

    elapsed = seconds_until_interrupted(
        lambda: m.inverse_kinematics("flange", far, q_true, max_iterations=10**9))
    assert elapsed < 5.0, elapsed


def test_inverse_kinematics_redundant_with_posture():
    m = osc.models.panda()
    q0 = np.array([0, -0.785398, 0, -2.35619, 0, 1.5707, 0.785398])
    target = m.frame_pose(q0 + 0.05, "flange")
    q, _ = m.inverse_kinematics("flange", target, q0, posture=q0)
    np.testing.assert_allclose(m.frame_pose(q, "flange"), target, atol=1e-9)


def test_out_parameter_is_filled_and_returned():
    m = osc.models.panda()
    q, _, _ = random_state(m, 0)
    out = np.empty((6, 7))
    r = m.jacobian(q, "flange", out=out)
    assert r is out
    np.testing.assert_array_equal(out, m.jacobian(q, "flange"))
    for bad in (np.empty((7, 6)), np.empty((6, 7), np.float32), np.empty((6, 7), order="F"), np.empty((6, 14))[:, ::2], [[0.0] * 7] * 6):
        with pytest.raises(osc.OscError, match="out"):
            m.jacobian(q, "flange", out=bad)
    ro = np.empty((6, 7))
    ro.flags.writeable = False
    with pytest.raises(osc.OscError, match="writeable"):
        m.jacobian(q, "flange", out=ro)


def test_inputs_are_converted():
    """Lists, tuples, ints, float32, strided and non-native-endian arrays all read the same."""
    m = osc.models.panda()
    q = np.arange(7) * 0.1
    ref = m.jacobian(q, "flange")
    for variant in (
        list(q),
        tuple(q),
        np.repeat(q, 2)[::2],
        q.astype(">f8"),
    ):
        np.testing.assert_array_equal(m.jacobian(variant, "flange"), ref)
    qi = np.arange(7)
    np.testing.assert_array_equal(m.jacobian(qi, "flange"), m.jacobian(qi.astype(float), "flange"))
    np.testing.assert_allclose(
        m.jacobian(q.astype(np.float32), "flange"),
        m.jacobian(q.astype(np.float32).astype(float), "flange"),
        atol=0,
    )


def test_float64_fast_path_inputs_and_outputs():
    """The float64 fast path (arrays read and results written in place) accepts what the general
    path does: stride-0 broadcasts, read-only arrays, ndarray subclasses; and rejects the same
    shapes with the same errors."""

    class Sub(np.ndarray):
        pass

    m = osc.models.panda()
    q = np.arange(7) * 0.1
    qd = np.linspace(-1, 1, 7)
    ref = m.inverse_dynamics(q, qd, qd)
    ro = q.copy()
    ro.flags.writeable = False
    for variant in (ro, q.view(Sub), np.broadcast_to(q, (3, 7))[1]):
        np.testing.assert_array_equal(m.inverse_dynamics(variant, qd, qd), ref)
    np.testing.assert_array_equal(
        m.inverse_dynamics(np.broadcast_to(0.3, (7,)), qd, qd), m.inverse_dynamics(np.full(7, 0.3), qd, qd)
    )
    for bad, message in ((np.float64(0.1), r"shape \(7,\)"), (np.zeros((1, 7)), r"shape \(7,\)"), (np.zeros(6), r"shape \(7,\)")):
        with pytest.raises(osc.OscError, match=message):
            m.inverse_dynamics(bad, qd, qd)
    out = np.empty(7).view(Sub)
    assert m.inverse_dynamics(q, qd, qd, out=out) is out
    np.testing.assert_array_equal(out, ref)
    with pytest.raises(osc.OscError, match="shape"):
        m.inverse_dynamics(q, qd, qd, out=np.empty(()))
    with pytest.raises(osc.OscError, match="dtype float64"):
        m.inverse_dynamics(q, qd, qd, out=np.empty(7, ">f8"))
    for task, rows in (("pose", slice(0, 6)), ("position", slice(0, 3)), ("orientation", slice(3, 6))):
        j = m.jacobian(q, "flange", task=task)
        assert j.flags.c_contiguous and j.flags.owndata and j.shape == (rows.stop - rows.start, 7)
        np.testing.assert_array_equal(j, m.jacobian(q, "flange")[rows])


def test_strided_fortran_and_unaligned_inputs():
    """Inputs are read through their strides: reversed, Fortran-ordered and unaligned float64
    arrays give the results of their contiguous copies."""
    m = osc.models.panda()
    q = np.arange(7) * 0.1
    rev = q[::-1]
    np.testing.assert_array_equal(m.mass_matrix(rev), m.mass_matrix(rev.copy()))
    unaligned = np.zeros(16).view(np.uint8)[1:57].view(np.float64)
    unaligned[:] = q
    assert not unaligned.flags.aligned
    np.testing.assert_array_equal(m.mass_matrix(unaligned), m.mass_matrix(q))
    r = m.frame_rotation(q, "flange")
    np.testing.assert_array_equal(
        osc.rotation_to_euler_parameters(np.asfortranarray(r)), osc.rotation_to_euler_parameters(r)
    )
    t = m.frame_pose(q, "flange")
    np.testing.assert_array_equal(osc.rotation_vector(t[:3, :3]), osc.rotation_vector(r))  # a view

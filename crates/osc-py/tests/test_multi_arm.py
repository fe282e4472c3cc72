"""osc.MultiArmRig (chapter 8): the rig description, loops closed by construction, bad input."""
import numpy as np
import pytest

import osc

Q = np.array([0.1, -0.6, 0.4, 0.2, 0.7, -0.3, -0.2, -0.5, 0.5, 0.1, 0.6, 0.4])


def pose(xyz, yaw=0.0):
    c, s = np.cos(yaw), np.sin(yaw)
    h = np.eye(4)
    h[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    h[:3, 3] = xyz
    return h


def two_pumas(**kw):
    puma = osc.models.puma560()
    return osc.MultiArmRig.from_configuration(
        [puma, puma], [pose([0, 0, 0]), pose([0.9, 0, 0], np.pi)], ["flange", "flange"],
        Q, pose([0.4, 0.1, 0.3], 0.2), 2.0, object_inertia=np.eye(3) * 0.01, **kw)


def test_loops_close_at_the_configuration_and_open_elsewhere():
    rig = two_pumas()
    assert rig.arm_count == 2 and rig.dof == 12 and rig.joint_range(1) == (6, 12)
    dp, dr = rig.closure_error(Q, pose([0.4, 0.1, 0.3], 0.2))
    assert dp < 1e-14 and dr < 1e-14
    q2 = Q.copy()
    q2[1] += 0.01
    dp, dr = rig.closure_error(q2, pose([0.4, 0.1, 0.3], 0.2))
    assert dp > 1e-3 and dr > 1e-3


def test_grasp_poses_are_base_times_frame_pose():
    rig = two_pumas()
    puma = osc.models.puma560()
    poses = rig.grasp_poses(Q)
    assert poses.shape == (2, 4, 4)
    for i in range(2):
        a, b = rig.joint_range(i)
        expected = rig.base(i) @ puma.frame_pose(Q[a:b], "flange")
        np.testing.assert_allclose(poses[i], expected, atol=1e-14)
        # The placement on the object reproduces the same pose: world_T_O · O_T_grasp.
        np.testing.assert_allclose(pose([0.4, 0.1, 0.3], 0.2) @ rig.object_to_grasp(i), expected, atol=1e-14)


def test_object_and_gravity_in_each_base():
    g = np.array([0.0, 1.0, -9.0])
    rig = two_pumas(gravity_acceleration=g, object_com=[0.0, 0.0, 0.05])
    assert rig.object_mass == 2.0
    np.testing.assert_allclose(rig.object_com, [0, 0, 0.05])
    np.testing.assert_allclose(rig.object_inertia, np.eye(3) * 0.01, atol=1e-15)
    np.testing.assert_allclose(rig.gravity_acceleration, g)
    r1 = rig.base(1)[:3, :3]
    np.testing.assert_allclose(r1 @ rig.arm_model(1).gravity_acceleration, g, atol=1e-14)
    assert rig.grasp_frame(0) == "flange"
    assert "MultiArmRig" in repr(rig)


def test_constructor_with_explicit_placements_equals_from_configuration():
    rig = two_pumas()
    puma = osc.models.puma560()
    same = osc.MultiArmRig([puma, puma], [rig.base(0), rig.base(1)], ["flange", "flange"],
                           [rig.object_to_grasp(0), rig.object_to_grasp(1)], 2.0,
                           object_inertia=np.eye(3) * 0.01)
    assert same.closure_error(Q, pose([0.4, 0.1, 0.3], 0.2))[0] < 1e-14


@pytest.mark.parametrize("call, message", [
    (lambda p: osc.MultiArmRig([p, p], [np.eye(4)], ["flange", "flange"], [np.eye(4)] * 2, 1.0), "mismatched arm count"),
    (lambda p: osc.MultiArmRig([p], [np.eye(4)], ["flange"], [np.eye(4)] * 2, 1.0), "mismatched arm count"),
    (lambda p: osc.MultiArmRig([p], [np.eye(4)], ["no_such_frame"], [np.eye(4)], 1.0), "grasp_frames[0]"),
    (lambda p: osc.MultiArmRig([], [], [], [], 1.0), "at least one arm"),
    (lambda p: osc.MultiArmRig([p], [np.eye(4)], ["flange"], [np.eye(4)], 0.0), "object_mass"),
    (lambda p: osc.MultiArmRig([p], [np.eye(4)], ["flange"], [np.eye(4)], float("nan")), "object_mass"),
    (lambda p: osc.MultiArmRig([p], [np.eye(4) * 2], ["flange"], [np.eye(4)], 1.0), "bases[0]"),
    (lambda p: osc.MultiArmRig(["puma"], [np.eye(4)], ["flange"], [np.eye(4)], 1.0), "osc.Model"),
    (lambda p: osc.MultiArmRig(p, [np.eye(4)], ["flange"], [np.eye(4)], 1.0), "list"),
    (lambda p: osc.MultiArmRig([p], [np.eye(4)], "flange", [np.eye(4)], 1.0), "list"),
    (lambda p: osc.MultiArmRig([p], [np.eye(4)], ["flange"], [np.eye(4)], 1.0, object_inertia=-np.eye(3)), "not physical"),
    (lambda p: osc.MultiArmRig.from_configuration([p], [np.eye(4)], ["flange"], np.zeros(5), np.eye(4), 1.0), "q"),
])
def test_bad_rigs_raise_osc_error(call, message):
    with pytest.raises(osc.OscError, match=message.replace("[", r"\[").replace("]", r"\]")):
        call(osc.models.puma560())


def test_bad_calls_raise_osc_error():
    rig = two_pumas()
    with pytest.raises(osc.OscError, match="out of range"):
        rig.base(2)
    with pytest.raises(osc.OscError, match="out of range"):
        rig.joint_range(-1)
    with pytest.raises(osc.OscError):
        rig.grasp_poses(np.zeros(11))
    with pytest.raises(osc.OscError):
        rig.grasp_poses(np.full(12, np.nan))
    with pytest.raises(osc.OscError):
        rig.closure_error(Q, np.ones((4, 4)))

"""osc.Model: constructors, attributes, copies, bundled models."""

import copy
import math
import pathlib

import numpy as np
import pytest

import osc
from conftest import MODELS, REPO_ROOT, random_state

PANDA_JOINTS = [f"panda_joint{i}" for i in range(1, 8)]


def test_bundled_models_all_load():
    names = [n for n, _ in osc.models.available()]
    assert sorted(names) == sorted(MODELS)
    for name in names:
        m = osc.models.load(name)
        assert m.dof == len(m.joint_names) > 0
        assert isinstance(m, osc.Model)


def test_bundled_functions_match_names():
    assert osc.models.panda().name == osc.models.load("panda").name
    assert osc.models.puma560().dof == 6
    assert osc.models.puma560_corke().dof == 6
    assert osc.models.planar_3r().dof == 3
    assert osc.models.ur5().dof == 6
    assert osc.models.rp_manipulator().joint_types == ["revolute", "prismatic"]
    assert osc.models.macro_mini().joint_types == ["revolute", "prismatic", "prismatic"]
    assert osc.models.puma560_gantry().joint_types == ["prismatic"] * 2 + ["revolute"] * 6
    with pytest.raises(osc.OscError, match="no bundled model"):
        osc.models.load("nope")


def test_panda_names_and_frames():
    m = osc.models.panda()
    assert m.joint_names == PANDA_JOINTS
    # every URDF link is a frame, including the fixed hand, fingers and TCP
    for f in ["panda_link0", "panda_link7", "flange", "panda_hand", "panda_leftfinger", "hand_tcp"]:
        assert m.has_frame(f)
        assert m.frame_names[m.frame_index(f)] == f
    assert len(m.frame_bodies) == len(m.frame_names)
    assert m.frame_bodies[m.frame_index("panda_link0")] == -1
    assert m.parents == [-1, 0, 1, 2, 3, 4, 5]


def test_limits_from_urdf_text():
    """The limits are those written in the bundled URDF (parsed here independently)."""
    import xml.etree.ElementTree as ET

    m = osc.models.panda()
    root = ET.fromstring(osc.models.urdf("panda"))
    lower, upper, vel, eff = [], [], [], []
    for j in root.iter("joint"):
        if j.get("type") in ("revolute", "prismatic"):
            lim = j.find("limit")
            lower.append(float(lim.get("lower")))
            upper.append(float(lim.get("upper")))
            vel.append(float(lim.get("velocity")))
            eff.append(float(lim.get("effort")))
    np.testing.assert_array_equal(m.lower_limits, lower)
    np.testing.assert_array_equal(m.upper_limits, upper)
    np.testing.assert_array_equal(m.velocity_limits, vel)
    np.testing.assert_array_equal(m.effort_limits, eff)
    for a in (m.lower_limits, m.armature, m.damping, m.friction, m.link_masses):
        assert a.dtype == np.float64 and a.shape == (7,)


def test_puma_corke_armature_is_g2_jm():
    # models/README.md: G² Jm = 0.7840, 2.3248, 0.5769, 0.1908, 0.1707, 0.1941
    m = osc.models.puma560_corke()
    np.testing.assert_allclose(
        m.armature, [0.7840, 2.3248, 0.5769, 0.1908, 0.1707, 0.1941], atol=6e-5
    )


def test_from_urdf_path_and_string_agree():
    path = REPO_ROOT / "models" / "ur5.urdf"
    a = osc.Model.from_urdf(path)  # os.PathLike
    b = osc.Model.from_urdf(str(path))
    c = osc.Model.from_urdf_string(path.read_text())
    q, _, _ = random_state(a, 3)
    np.testing.assert_array_equal(a.mass_matrix(q), b.mass_matrix(q))
    np.testing.assert_array_equal(a.mass_matrix(q), c.mass_matrix(q))
    assert a.joint_names == c.joint_names and a.frame_names == c.frame_names


def test_from_urdf_errors():
    with pytest.raises(osc.OscError, match="cannot read"):
        osc.Model.from_urdf("/nonexistent/robot.urdf")
    with pytest.raises(osc.OscError, match="URDF"):
        osc.Model.from_urdf_string("<robot name='x'><link name='a'/>")
    with pytest.raises(osc.OscError):
        osc.Model.from_urdf(42)
    # strict mode rejects the PUMA link-3 tensor (triangle inequality violated)
    with pytest.raises(osc.OscError):
        osc.Model.from_urdf(REPO_ROOT / "models" / "puma560_corke.urdf", strict=True)


def test_gravity_acceleration_and_with_gravity_acceleration():
    m = osc.models.panda()
    q, _, _ = random_state(m, 1)
    np.testing.assert_array_equal(m.gravity_acceleration, [0, 0, -9.81])
    g1 = m.gravity_torques(q)
    m2 = m.with_gravity_acceleration([0, 0, -2 * 9.81])
    np.testing.assert_array_equal(m2.gravity_acceleration, [0, 0, -2 * 9.81])
    np.testing.assert_allclose(m2.gravity_torques(q), 2 * g1, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(m.gravity_acceleration, [0, 0, -9.81])  # unchanged
    np.testing.assert_array_equal(m.gravity_torques(q), g1)
    zero_g = m.with_gravity_acceleration((0, 0, 0))
    np.testing.assert_allclose(zero_g.gravity_torques(q), 0, atol=1e-15)
    with pytest.raises(osc.OscError, match="gravity_acceleration"):
        m.with_gravity_acceleration([0, np.nan, 0])
    with pytest.raises(osc.OscError, match="gravity_acceleration"):
        m.with_gravity_acceleration([0, 0])


def test_model_is_immutable():
    """No attribute of a model can be set (a model shared by threads or held by a controller
    cannot change under them); the with_* methods return modified copies."""
    m = osc.models.panda()
    before = m.gravity_acceleration.copy()
    for name, value in [
        ("gravity_acceleration", [0, 0, 0]),
        ("singularity_threshold", None),
        ("name", "other"),
        ("dof", 3),
        ("new_attribute", 1),
    ]:
        with pytest.raises(AttributeError):
            setattr(m, name, value)
    np.testing.assert_array_equal(m.gravity_acceleration, before)
    assert m.singularity_threshold == 1e-6
    # returned arrays are copies: writing into them does not reach the model
    m.gravity_acceleration[2] = 0.0
    np.testing.assert_array_equal(m.gravity_acceleration, before)


def test_gravity_acceleration_keyword_of_constructors():
    m = osc.models.rp_manipulator(gravity_acceleration=(0, -9.81, 0))
    np.testing.assert_array_equal(m.gravity_acceleration, [0, -9.81, 0])
    np.testing.assert_array_equal(osc.models.load("panda", gravity_acceleration=(0, 0, -1)).gravity_acceleration, [0, 0, -1])
    xml = osc.models.urdf("planar_3r")
    np.testing.assert_array_equal(osc.Model.from_urdf_string(xml, gravity_acceleration=(1, 2, 3)).gravity_acceleration, [1, 2, 3])
    np.testing.assert_array_equal(osc.Model.from_dh([(0, 1, 0, 0)], gravity_acceleration=(0, 0, 9.81)).gravity_acceleration, [0, 0, 9.81])


def test_rp_manipulator_gravity_closed_form():
    """g(q) = ∂U/∂q (eq. 3.21-3.22), with gravity along −y0 as in the notes' §3.2 Example 1:
    gravity_torques() (a backward pass over composite COMs) against the central difference of
    potential_energy() (a sum over the link COMs)."""
    from conftest import fd_gradient

    m = osc.models.rp_manipulator(gravity_acceleration=(0, -9.81, 0))
    for seed in range(3):
        q, _, _ = random_state(m, seed)
        g_fd = fd_gradient(m.potential_energy, q)
        np.testing.assert_allclose(m.gravity_torques(q), g_fd, atol=1e-7)


def test_copy_is_independent():
    m = osc.models.panda()
    for other in (m.copy(), copy.copy(m), copy.deepcopy(m)):
        assert other is not m
        np.testing.assert_array_equal(other.gravity_acceleration, m.gravity_acceleration)
        assert other.singularity_threshold == m.singularity_threshold
        q, _, _ = random_state(m, 2)
        np.testing.assert_array_equal(other.mass_matrix(q), m.mass_matrix(q))


def test_with_scaled_inertias():
    m = osc.models.panda_nohand()
    q, _, _ = random_state(m, 5)
    s = m.with_scaled_inertias(1.5)
    arm = np.diag(m.armature)
    np.testing.assert_allclose(s.mass_matrix(q) - arm, 1.5 * (m.mass_matrix(q) - arm), rtol=1e-12)
    np.testing.assert_allclose(s.gravity_torques(q), 1.5 * m.gravity_torques(q), rtol=1e-12, atol=1e-12)
    per_link = m.with_scaled_inertias(np.ones(7))
    np.testing.assert_array_equal(per_link.mass_matrix(q), m.mass_matrix(q))
    assert math.isclose(s.total_mass, 1.5 * m.total_mass)
    with pytest.raises(osc.OscError):
        m.with_scaled_inertias(-1.0)
    with pytest.raises(osc.OscError):
        m.with_scaled_inertias([1.0, 2.0])


def test_repr_and_help():
    m = osc.models.ur5()
    r = repr(m)
    assert "ur5" in r and "dof=6" in r
    assert "URDF" in osc.Model.from_urdf.__doc__
    assert osc.Model.mass_matrix.__doc__ and "A(q)" in osc.Model.mass_matrix.__doc__


def test_frame_placement():
    m = osc.models.panda()
    # flange = 0.107 along z7 (models/README.md)
    p = m.frame_placement("flange")
    np.testing.assert_allclose(p[:3, 3], [0, 0, 0.107], atol=1e-12)
    np.testing.assert_allclose(p[:3, :3], np.eye(3), atol=1e-12)


# ----------------------------------------------------------------------------- from_dh


def planar_3r_rows():
    """Modified DH of the notes' planar 3R (l = 1, 1, 1), with the URDF's uniform 1 kg rods
    (COM at 0.5 along x_i, Izz = Iyy = 1/12, Ixx = 0)."""
    rod = dict(mass=1.0, com=[0.5, 0, 0], inertia=[0.0, 1 / 12, 1 / 12, 0, 0, 0])
    return [
        dict(alpha=0, a=0, d=0, theta=0, **rod),
        dict(alpha=0, a=1, d=0, theta=0, **rod),
        dict(alpha=0, a=1, d=0, theta=0, **rod),
    ]


def test_from_dh_planar_3r_matches_notes():
    tool = np.eye(4)
    tool[0, 3] = 1.0  # the tip, l3 = 1 along x3
    m = osc.Model.from_dh(planar_3r_rows(), tool=tool)
    assert m.joint_names == ["joint1", "joint2", "joint3"]
    assert m.frame_names == ["link0", "link1", "link2", "link3", "tool"]
    # models/README.md: A(0) = [[9, 14/3, 4/3], [14/3, 8/3, 5/6], [4/3, 5/6, 1/3]]
    a0 = np.array([[9, 14 / 3, 4 / 3], [14 / 3, 8 / 3, 5 / 6], [4 / 3, 5 / 6, 1 / 3]])
    np.testing.assert_allclose(m.mass_matrix(np.zeros(3)), a0, atol=1e-12)
    q = np.array([0.3, -0.7, 1.1])
    c = np.cumsum(q)
    tip = [np.cos(c).sum(), np.sin(c).sum()]  # l1 c1 + l2 c12 + l3 c123
    np.testing.assert_allclose(m.frame_position(q, "tool")[:2], tip, atol=1e-12)
    # the bundled URDF of the same arm agrees
    u = osc.models.planar_3r()
    np.testing.assert_allclose(m.mass_matrix(q), u.mass_matrix(q), atol=1e-12)
    np.testing.assert_allclose(m.frame_position(q, "tool"), u.frame_position(q, "ee"), atol=1e-12)


def test_from_dh_tuples_and_standard_convention():
    # the same 2R arm in both conventions: link lengths 1 and 0.5
    tool = np.eye(4)
    tool[0, 3] = 0.5
    mod = osc.Model.from_dh([(0, 0, 0, 0), (0, 1, 0, 0)], tool=tool)
    std = osc.Model.from_dh([(0, 1, 0, 0), (0, 0.5, 0, 0)], convention="standard")
    q = np.array([0.4, 0.9])
    np.testing.assert_allclose(
        mod.frame_position(q, "tool"), std.frame_position(q, "link2"), atol=1e-12
    )
    np.testing.assert_allclose(std.frame_position(q, "link2")[:2], [np.cos(0.4) + 0.5 * np.cos(1.3), np.sin(0.4) + 0.5 * np.sin(1.3)], atol=1e-12)


def test_from_dh_prismatic_and_limits():
    m = osc.Model.from_dh([dict(type="prismatic", mass=2.0, lower=-0.5, upper=0.5, effort=10)])
    assert m.joint_types == ["prismatic"]
    np.testing.assert_array_equal(m.lower_limits, [-0.5])
    np.testing.assert_array_equal(m.effort_limits, [10])
    assert m.velocity_limits[0] == np.inf
    np.testing.assert_allclose(m.mass_matrix([0.1]), [[2.0]])
    np.testing.assert_allclose(m.frame_position([0.25], "link1"), [0, 0, 0.25])


def test_from_dh_rotor_inertia():
    row = dict(mass=0.0, rotor_inertia=2e-4, gear_ratio=-62.6111)
    m = osc.Model.from_dh([row])
    np.testing.assert_allclose(m.armature, [2e-4 * 62.6111**2])


@pytest.mark.parametrize(
    "rows, message",
    [
        ([dict(alpha=0, typo=1)], "unknown key"),
        ([dict(alpha_prev=0)], "unknown key"),  # modified DH: `alpha` is alpha_(i-1), no alias
        ([dict(d=np.nan)], "d"),
        ([dict(mass=-1)], "negative mass"),
        ([dict(mass=1, inertia=[1, 1, 1, 5, 0, 0])], "positive semi-definite"),
        ([dict(type="ball")], "type"),
        ([(0, 0, 0)], "shape"),
        ([], "at least one"),
        ("abc", "real numbers"),
        (None, "sequence"),
    ],
)
def test_from_dh_errors(rows, message):
    with pytest.raises(osc.OscError, match=message):
        osc.Model.from_dh(rows)


def test_from_dh_bad_convention_and_tool():
    with pytest.raises(osc.OscError, match="convention"):
        osc.Model.from_dh([(0, 0, 0, 0)], convention="weird")
    with pytest.raises(osc.OscError, match="tool"):
        osc.Model.from_dh([(0, 0, 0, 0)], tool=np.ones((4, 4)))


def test_puma_akb_dh_table_matches_urdf(puma_reference):
    """The AKB modified-DH table of puma560.json (kinematics, masses, COMs, inertias and the
    link-side rotor inertias Im) through from_dh reproduces the bundled AKB URDF: link frames,
    A(q) and g(q). (The URDF adds Ixx = Iyy = 0.175 to link 1, which never enters A or g
    because link 1 only turns about its z axis: models/README.md.)"""
    rows = []
    for l in puma_reference["akb_modified_dh"]["links"]:
        rows.append(
            dict(
                alpha=l["alpha_prev"]["value"],
                a=l["a_prev"]["value"],
                d=l["d"]["value"],
                theta=l["theta_offset"]["value"],
                mass=l["m"]["value"],
                com=l["r"]["value"],
                inertia=l["I"]["value"],
                rotor_inertia=l["Im_reflected"]["value"],
                gear_ratio=1.0,
            )
        )
    dh = osc.Model.from_dh(rows)
    urdf = osc.models.puma560()
    for seed in range(4):
        q, _, _ = random_state(urdf, seed)
        for i in range(1, 7):
            np.testing.assert_allclose(
                dh.frame_pose(q, f"link{i}"), urdf.frame_pose(q, f"link{i}"), atol=1e-12
            )
        np.testing.assert_allclose(dh.mass_matrix(q), urdf.mass_matrix(q), atol=1e-12)
        np.testing.assert_allclose(dh.gravity_torques(q), urdf.gravity_torques(q), atol=1e-12)
    with pytest.raises(osc.OscError):
        osc.Model.from_dh(rows, strict=True)  # link 1 and 3 tensors break the triangle rule

"""The URDFs robots ship: every file of the `example-robot-data` package (PyPI) loads in osc
(fixed base) wherever Pinocchio loads it, and A(q), g(q) and the pose of every link frame agree
with Pinocchio's at random configurations.

`.ci/run` installs `example-robot-data` and `pin` into the test venv; elsewhere the test is
skipped when they are missing, unless OSC_REQUIRE_EXAMPLE_ROBOT_DATA=1 (then it fails)."""
import glob
import os
import sysconfig

import numpy as np
import pytest

import osc

REQUIRED = os.environ.get("OSC_REQUIRE_EXAMPLE_ROBOT_DATA") == "1"


def robots_dir():
    for key in ("purelib", "platlib"):
        d = os.path.join(sysconfig.get_paths()[key], "cmeel.prefix", "share", "example-robot-data", "robots")
        if os.path.isdir(d):
            return d
    return None


ROBOTS = robots_dir()
try:
    import pinocchio as pin
except ImportError:  # pragma: no cover - depends on the venv
    pin = None

if ROBOTS is None or pin is None:
    if REQUIRED:
        raise RuntimeError("example-robot-data and pin must be installed (OSC_REQUIRE_EXAMPLE_ROBOT_DATA=1)")
    pytest.skip("example-robot-data or pin not installed", allow_module_level=True)

FILES = sorted(glob.glob(os.path.join(ROBOTS, "**", "*.urdf"), recursive=True))


def load_pin(path):
    try:
        return pin.buildModelFromUrdf(path)
    except Exception:
        return None


# Files osc rejects on purpose although Pinocchio (which checks no inertia) loads them:
# a principal moment of −0.0213 kg·m² against a trace of 0.130 is not a rounding error.
REAL_VIOLATIONS = {
    "romeo_description/urdf/romeo_laas_small.urdf": "link `body`: inertia tensor with principal moments",
}


def test_osc_loads_every_file_pinocchio_loads():
    assert len(FILES) >= 60, len(FILES)
    osc_ok, pin_ok, failures = 0, 0, []
    for path in FILES:
        pm = load_pin(path)
        pin_ok += pm is not None and pm.nv > 0
        try:
            osc.Model.from_urdf(path)
            osc_ok += 1
        except osc.OscError as e:
            rel = os.path.relpath(path, ROBOTS)
            if rel in REAL_VIOLATIONS:
                assert REAL_VIOLATIONS[rel] in str(e), str(e)
            elif pm is not None and pm.nv > 0:
                failures.append(f"{rel}: {e}")
    print(f"osc loads {osc_ok} of {len(FILES)} example-robot-data URDFs; Pinocchio {pin_ok}")
    assert not failures, "\n".join(failures)


def pin_configuration(pm, names, angles):
    """Pinocchio's q for the joint angles of osc's joints `names` (continuous joints take
    (cos, sin))."""
    q = pin.neutral(pm)
    for name, angle in zip(names, angles):
        j = pm.joints[pm.getJointId(name)]
        if j.nq == 2:
            q[j.idx_q:j.idx_q + 2] = [np.cos(angle), np.sin(angle)]
        else:
            q[j.idx_q] = angle
    return q


@pytest.mark.parametrize("path", FILES, ids=[os.path.relpath(f, ROBOTS) for f in FILES])
def test_dynamics_and_frames_agree_with_pinocchio(path):
    pm = load_pin(path)
    if pm is None or pm.nv == 0:
        pytest.skip("Pinocchio does not load this file with a fixed base")
    if os.path.relpath(path, ROBOTS) in REAL_VIOLATIONS:
        pytest.skip("osc rejects this file's inertia (REAL_VIOLATIONS)")
    mo = osc.Model.from_urdf(path)
    names = list(mo.joint_names)
    assert sorted(names) == sorted(pm.names[1:]), "same moving joints"
    assert mo.dof == pm.nv
    v_index = [pm.joints[pm.getJointId(n)].idx_v for n in names]
    pd = pm.createData()
    rng = np.random.default_rng(7)
    lower, upper = np.array(mo.lower_limits), np.array(mo.upper_limits)
    for _ in range(2):
        q = rng.uniform(-1.0, 1.0, mo.dof)
        q = np.where(np.isfinite(lower) & np.isfinite(upper), np.clip(q, lower, upper), q)
        qp = pin_configuration(pm, names, q)
        a_pin = pin.crba(pm, pd, qp)
        a_pin = np.triu(a_pin) + np.triu(a_pin, 1).T
        a_pin = a_pin[np.ix_(v_index, v_index)]
        a_osc = mo.mass_matrix(q)
        scale = max(1e-12, np.abs(a_pin).max())
        np.testing.assert_allclose(a_osc, a_pin, rtol=0, atol=1e-9 * scale)
        g_pin = pin.computeGeneralizedGravity(pm, pd, qp)[v_index]
        np.testing.assert_allclose(mo.gravity_torques(q), g_pin, rtol=0, atol=1e-9 * max(1.0, np.abs(g_pin).max()))
        pin.framesForwardKinematics(pm, pd, qp)
        for frame in mo.frame_names:
            if not pm.existFrame(frame, pin.BODY):
                continue
            expected = pd.oMf[pm.getFrameId(frame, pin.BODY)].homogeneous
            np.testing.assert_allclose(mo.frame_pose(q, frame), expected, rtol=0, atol=1e-9)

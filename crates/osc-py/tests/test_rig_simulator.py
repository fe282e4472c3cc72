"""osc.RigSimulator and osc.bundled_rig (chapter 8): closed loops, static hold, energy, errors."""
import numpy as np
import pytest

import osc
from interrupts import seconds_until_interrupted


@pytest.fixture(scope="module")
def box():
    return osc.bundled_rig("two_puma560_box")


def test_bundled_rigs_assemble(box):
    for name in ("two_puma560_box", "three_puma560_plate", "two_panda_box"):
        rig, q, pose = osc.bundled_rig(name)
        sim = osc.RigSimulator(rig)
        a = sim.assemble(q, object_pose=pose)
        assert a["position_error"] < 1e-12, (name, a)
        assert sim.grasp_wrenches.shape == (rig.arm_count, 6)
        dp, dr = rig.closure_error(sim.q, sim.object_pose)
        assert dp < 1e-12 and dr < 1e-12


def test_unactuated_rig_keeps_its_loops_closed_and_its_energy(box):
    rig, q, pose = box
    sim = osc.RigSimulator(rig)
    sim.assemble(q, object_pose=pose)
    e0 = sim.mechanical_energy()
    sim.step(np.zeros(rig.dof), steps=500)
    assert abs(sim.t - 0.5) < 1e-12
    assert sim.constraint_error < 1e-9
    moved = np.linalg.norm(sim.object_pose[:3, 3] - pose[:3, 3])
    assert moved > 1e-3  # the limp arms sag
    assert abs(sim.mechanical_energy() - e0) < 1e-5 * max(1.0, abs(e0))


def test_newton_on_the_object_from_the_grasp_wrenches(box):
    rig, q, pose = box
    sim = osc.RigSimulator(rig)
    sim.assemble(q, object_pose=pose)
    f_ext = np.array([1.0, -2.0, 3.0, 0.0, 0.0, 0.0])
    sim.step(np.full(rig.dof, 0.5), wrench=f_ext, steps=0)
    # At rest, with the object's COM at O: m a = Σ f_i + m g + f_ext.
    m = rig.object_mass
    force = sim.grasp_wrenches[:, :3].sum(axis=0) + m * rig.gravity_acceleration + f_ext[:3]
    np.testing.assert_allclose(m * sim.object_acceleration[:3], force, atol=1e-9)


def test_bad_input_raises_osc_error(box):
    rig, q, pose = box
    with pytest.raises(osc.OscError):
        osc.bundled_rig("no_such_rig")
    with pytest.raises(osc.OscError):
        osc.RigSimulator(rig, dt=0.0)
    with pytest.raises(osc.OscError):
        osc.RigSimulator(rig, integrator="symplectic_euler")
    sim = osc.RigSimulator(rig)
    with pytest.raises(osc.OscError):
        sim.step()  # no state assembled yet
    sim.assemble(q, object_pose=pose)
    with pytest.raises(osc.OscError):
        sim.step(np.zeros(rig.dof - 1))
    with pytest.raises(osc.OscError):
        sim.step(np.full(rig.dof, np.nan))
    with pytest.raises(osc.OscError):
        sim.step(wrench=np.zeros(5))
    with pytest.raises(osc.OscError):
        sim.grasp_pose(5)
    with pytest.raises(osc.OscError):
        sim.assemble(np.full(rig.dof, np.nan), object_pose=pose)
    with pytest.raises(osc.OscError):
        sim.assemble(q, object_pose=np.eye(4) * 2.0)
    assert "RigSimulator" in repr(sim)


def test_run_holds_the_box_with_the_commanded_tension(box):
    rig, q, pose = box
    sim = osc.RigSimulator(rig)
    sim.assemble(q, object_pose=pose)
    ctrl = osc.MultiArmTracking(rig, 400.0, 40.0)
    rec = sim.run(0.2, ctrl, dict(position=pose[:3, 3], orientation=pose[:3, :3],
                                  internal_forces=[10.0, 0, 0, 0, 0, 0]))
    k = rec["t"].shape[0]
    assert k == 201 and rec["grasp_wrenches"].shape == (k, 2, 6)
    assert abs(sim.t - 0.2) < 1e-12
    vl = osc.VirtualLinkage(2)
    for i in (0, k // 2, k - 2):
        q_i = rec["q"][i]
        vl.update(rig.grasp_poses(q_i)[:, :3, 3], rec["object_position"][i])
        tension = vl.internal_forces(rec["grasp_wrenches"][i])[0]
        assert abs(tension - 10.0) < 1e-6, (i, tension)
    assert np.abs(rec["object_position"] - pose[:3, 3]).max() < 1e-6
    assert rec["loop_closure_error"].max() < 1e-9
    # The same loop in Python gives the same trajectory.
    sim2 = osc.RigSimulator(rig)
    sim2.assemble(q, object_pose=pose)
    ctrl2 = osc.MultiArmTracking(rig, 400.0, 40.0)
    for _ in range(200):
        tau = ctrl2.torque(sim2.q, sim2.qd, pose[:3, 3], orientation=pose[:3, :3],
                           internal_forces=[10.0, 0, 0, 0, 0, 0])
        sim2.step(tau)
    np.testing.assert_allclose(sim2.q, sim.q, atol=1e-12)


def circle_reference(pose, radius=0.02, period=0.5):
    """t -> dict: the object's point on a horizontal circle about its start, tension 8 N."""
    c0 = pose[:3, 3]

    def reference(t):
        w = 2 * np.pi / period
        th = w * t
        return dict(
            position=c0 + radius * np.array([np.cos(th) - 1.0, np.sin(th), 0.0]),
            velocity=radius * w * np.array([-np.sin(th), np.cos(th), 0.0]),
            acceleration=-radius * w * w * np.array([np.cos(th), np.sin(th), 0.0]),
            orientation=pose[:3, :3],
            internal_forces=[8.0, 0, 0, 0, 0, 0],
        )

    return reference


def test_run_with_a_reference_function_equals_the_sampled_reference(box):
    rig, q, pose = box
    ref = circle_reference(pose)
    steps = 150
    times = []

    def logged(t):
        times.append(t)
        return ref(t)

    sim = osc.RigSimulator(rig)
    sim.assemble(q, object_pose=pose)
    rec = sim.run(steps * 1e-3, osc.MultiArmTracking(rig, 400.0, 40.0), logged)
    # Called once to check it, then at every step's time.
    np.testing.assert_allclose(times[1:], np.arange(steps) * 1e-3, atol=1e-12)
    samples = [ref(k * 1e-3) for k in range(steps)]
    sampled = {key: np.array([s[key] for s in samples]) for key in samples[0]}
    sim2 = osc.RigSimulator(rig)
    sim2.assemble(q, object_pose=pose)
    rec2 = sim2.run(steps * 1e-3, osc.MultiArmTracking(rig, 400.0, 40.0), sampled)
    np.testing.assert_array_equal(rec["q"], rec2["q"])
    np.testing.assert_array_equal(rec["tau"], rec2["tau"])
    # The circle starts at speed from rest: a transient of 1.8 mm on the 2 cm circle.
    assert np.abs(rec["position_error"]).max() < 5e-3


def test_run_reference_function_errors(box):
    rig, q, pose = box
    sim = osc.RigSimulator(rig)
    sim.assemble(q, object_pose=pose)
    ctrl = osc.MultiArmTracking(rig, 400.0, 40.0)
    ref = circle_reference(pose)

    def failing(t):
        if t > 0.01:
            raise ValueError("reference failed")
        return ref(t)

    with pytest.raises(ValueError, match="reference failed"):
        sim.run(0.05, ctrl, failing)
    # The state is that of the last completed step (t = 0.011 s).
    assert abs(sim.t - 0.011) < 1e-12 and np.all(np.isfinite(sim.q))
    with pytest.raises(osc.OscError, match="must return a dict"):
        sim.run(0.01, ctrl, lambda t: [0.0, 0.0, 0.0])
    with pytest.raises(osc.OscError, match="unknown entry"):
        sim.run(0.01, ctrl, lambda t: dict(ref(t), speed=1.0))
    with pytest.raises(osc.OscError, match="position"):
        sim.run(0.01, ctrl, lambda t: dict(orientation=pose[:3, :3]))
    with pytest.raises(osc.OscError, match="callable"):
        sim.run(0.01, ctrl, 3.0)


def test_run_stops_on_ctrl_c(box):
    rig, q, pose = box
    sim = osc.RigSimulator(rig)
    sim.assemble(q, object_pose=pose)
    ctrl = osc.MultiArmTracking(rig, 400.0, 40.0)

    # The run checks for signals every 256 steps.
    reference = dict(position=pose[:3, 3], orientation=pose[:3, :3])
    elapsed = seconds_until_interrupted(lambda: sim.run(1000.0, ctrl, reference))
    assert elapsed < 5.0, elapsed
    steps = sim.t / 1e-3
    assert abs(steps - round(steps)) < 1e-6 and 0 < steps < 1_000_000
    assert np.all(np.isfinite(sim.q))


def test_motion_force_control_of_the_object(box):
    # Force along world z (Ω̄), the environment returning −F_d as an external wrench on the
    # object: ẍ = Ω F*_motion + Ω̄ F*_force, F*_force = −kf (F_s − F_d) − kvf ẋ.
    rig, q, pose = box
    sim = osc.RigSimulator(rig)
    sim.assemble(q, object_pose=pose)
    kf, kvf = 0.05, 4.0
    ctrl = osc.MultiArmTracking(rig, 100.0, 20.0, force_axes=[False, False, True], kf=kf, kvf=kvf)
    f_d = np.array([0.5, 0.0, -8.0, 0.0, 0.0, 0.0])
    f_s = np.array([0.3, 0.1, -6.5, 0.2, 0.0, 0.0])
    tau = ctrl.torque(sim.q, sim.qd, pose[:3, 3] + [0.01, 0.0, 0.02], orientation=pose[:3, :3],
                      force=f_d, sensed_force=f_s)
    omega_bar = np.zeros((6, 6))
    omega_bar[2, 2] = 1.0
    sim.step(tau, wrench=-omega_bar @ f_d, steps=0)
    f_force = -kf * (f_s - f_d) - kvf * sim.object_velocity
    expected = (np.eye(6) - omega_bar) @ ctrl.acceleration_command + omega_bar @ f_force
    np.testing.assert_allclose(sim.object_acceleration, expected, atol=1e-9 * np.abs(expected).max())
    with pytest.raises(osc.OscError, match="force"):
        ctrl.torque(sim.q, sim.qd, pose[:3, 3], orientation=pose[:3, :3], force=np.zeros(5))
    with pytest.raises(osc.OscError, match="sensed_force"):
        ctrl.torque(sim.q, sim.qd, pose[:3, 3], orientation=pose[:3, :3], sensed_force=[np.nan] * 6)
    with pytest.raises(osc.OscError, match="kf"):
        osc.MultiArmTracking(rig, 100.0, 20.0, force_axes=[False, False, True], kf=-1.0)
    # The same entries in a run's reference.
    rec = sim.run(0.01, ctrl, dict(position=pose[:3, 3], orientation=pose[:3, :3], force=f_d))
    assert np.all(np.isfinite(rec["q"]))


def test_multi_arm_scenarios_return_what_every_scenario_returns():
    # The contract of osc.scenarios (module docs, scripts/check_wheel.sh): metrics, a one-line
    # `summary`, the `csv` text and the `runs`.
    r = osc.scenarios.multi_arm_plate_line()
    assert r["summary"].startswith("multi_arm_plate_line: position error ")
    assert r["csv"].splitlines()[0].startswith("run,t,")
    assert set(r["runs"]) == {"plate"} and r["runs"]["plate"]["q"].shape[1] == 18
    assert r["position_error"] < 1e-3 and r["internal_force_error"] < 1e-3
    for name in osc.scenarios.__all__:
        assert callable(getattr(osc.scenarios, name))

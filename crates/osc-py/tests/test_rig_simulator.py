"""osc.RigSimulator and osc.bundled_rig (chapter 8): closed loops, static hold, energy, errors."""
import numpy as np
import pytest

import osc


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

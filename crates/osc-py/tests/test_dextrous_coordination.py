"""osc.DextrousCoordination (section 7.3, eq. 7.19-7.21) on the PUMA 560 on a 2-axis gantry:
the null-space torque is dynamically consistent (checked with numpy), the controller runs in
Simulator.run, the mini returns to mid-range, bad input raises osc.OscError, and the scenario
binding reproduces the qualitative claims of section 7.3."""

import numpy as np
import pytest

import osc

SPLIT = 2
#: The scenario's working range of the PUMA joints (mid-range (0, 0, 0, 0.52, 0, 0)).
LOWER = [-np.pi / 2, -0.6, -0.6, -1.9198621771937625, -1.7453292519943295, -4.6425758103049164]
UPPER = [np.pi / 2, 0.6, 0.6, 2.9670597283903604, 1.7453292519943295, 4.6425758103049164]


@pytest.fixture(scope="module")
def rig():
    return osc.models.puma560_gantry()


def controller(rig, **kw):
    args = dict(task="position", mid_range_gain=160.0, dissipation=4.0, working_lower=LOWER, working_upper=UPPER)
    args.update(kw)
    return osc.DextrousCoordination(rig, "flange", SPLIT, 36.0, 12.0, **args)


def test_the_rig_model(rig):
    assert rig.dof == 8
    assert rig.joint_names == ["gantry_x", "gantry_y"] + [f"j{i}" for i in range(1, 7)]
    puma = osc.models.puma560()
    q_m = np.array([0.1, -0.4, 0.3, 0.2, 0.5, -0.1])
    q = np.concatenate([[0.3, -0.2], q_m])
    # Lemma 1 (eq. 7.6): the mini block of A is the PUMA's own A.
    np.testing.assert_allclose(rig.mass_matrix(q)[2:, 2:], puma.mass_matrix(q_m), atol=1e-12)
    np.testing.assert_allclose(np.diag(rig.mass_matrix(q))[:2], [323.45, 123.45], atol=1e-9)
    np.testing.assert_allclose(rig.lower_limits[2:], puma.lower_limits)
    np.testing.assert_allclose(rig.effort_limits[:2], [1000.0, 600.0])


@pytest.mark.parametrize("gradient", ["mass_weighted", "unweighted"])
@pytest.mark.parametrize("task", ["position", "pose"])
def test_null_space_torque_is_dynamically_consistent(rig, gradient, task):
    rng = np.random.default_rng(721)
    c = controller(rig, gradient=gradient, task=task, joint_limit_margin=0.3, joint_limit_stiffness=40.0)
    for _ in range(5):
        q = rng.uniform(rig.lower_limits, rig.upper_limits)
        qd = rng.uniform(-1, 1, 8)
        pose = rig.frame_pose(q, "flange")
        c.torque(q, qd, pose[:3, 3] + 0.05, orientation=pose[:3, :3])
        J = rig.jacobian(q, "flange")
        J = J[:3] if task == "position" else J
        a_inv = np.linalg.inv(rig.mass_matrix(q))
        g0 = c.unprojected_null_space_torque
        nd = c.null_space_torque
        assert np.linalg.norm(J @ a_inv @ nd) < 1e-10 * max(1.0, np.linalg.norm(J @ a_inv @ g0))
        assert np.linalg.norm(nd - g0) > 1e-6 * np.linalg.norm(g0)


def test_mid_range_and_potential(rig):
    c = osc.DextrousCoordination(rig, "flange", SPLIT, 36.0, 12.0, task="position", mid_range_gain=1.5)
    mid = np.concatenate([[0.0, 0.0], 0.5 * (rig.lower_limits[2:] + rig.upper_limits[2:])])
    np.testing.assert_allclose(c.mid_range, mid)
    assert c.split == SPLIT
    q = mid + 0.1
    assert c.mid_range_potential(q) == pytest.approx(1.5 * 6 * 0.01)
    assert "DextrousCoordination" in repr(c)


def test_runs_in_the_simulator_and_returns_the_mini_to_mid_range(rig):
    # Goal: the flange at the mid-range posture with the gantry at 0; start: that posture with
    # the gantry displaced. The task moves the flange back with the mini, then the potential
    # brings the gantry under it and the mini back to mid-range.
    c = controller(rig)
    mid = np.array(c.mid_range)
    x_goal = rig.frame_position(mid, "flange")
    q0 = mid.copy()
    q0[:2] = [0.15, -0.1]
    sim = osc.Simulator(rig, dt=1e-3, actuation="ideal")
    sim.set_state(q0)
    run = sim.run(12.0, c, {"position": x_goal})
    q, x = run["q"], run["x"]
    assert np.all(np.isfinite(q))
    assert np.max(np.abs(q[:, 2:] - mid[2:])) > 0.05  # the mini did move
    assert np.max(np.abs(x[-1] - x_goal)) < 1e-6
    assert np.max(np.abs(q[-1] - mid)) < 1e-4  # mini at mid-range, gantry back at 0
    # The controller came back from the loop with its last step.
    assert np.linalg.norm(c.position_error) < 1e-6
    # Without the dissipation the mini keeps oscillating about mid-range.
    c0 = controller(rig, dissipation=0.0)
    sim.set_state(q0)
    run0 = sim.run(12.0, c0, {"position": x_goal})
    tail = run0["q"][-2000:, 2:] - mid[2:]
    assert np.max(np.abs(tail)) > 0.03
    assert np.count_nonzero(np.diff(np.sign(run0["q"][:, 3] - mid[3]))) >= 4


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda m: osc.DextrousCoordination(m, "flange", 0, 1.0, 1.0), "split"),
        (lambda m: osc.DextrousCoordination(m, "flange", 8, 1.0, 1.0), "split"),
        (lambda m: osc.DextrousCoordination(m, "flange", -1, 1.0, 1.0), "split"),
        (lambda m: osc.DextrousCoordination(m, "flange", 2.5, 1.0, 1.0), "split"),
        (lambda m: osc.DextrousCoordination(m, "flange", 2, 1.0, 1.0, mid_range_gain=-1.0), "k_d"),
        (lambda m: osc.DextrousCoordination(m, "flange", 2, 1.0, 1.0, dissipation=np.nan), "k_vq"),
        (lambda m: osc.DextrousCoordination(m, "flange", 2, 1.0, 1.0, gradient="steepest"), "gradient"),
        (lambda m: osc.DextrousCoordination(m, "flange", 2, 1.0, 1.0, working_lower=LOWER), "working_upper"),
        (lambda m: osc.DextrousCoordination(m, "flange", 2, 1.0, 1.0, working_lower=LOWER[:5], working_upper=UPPER), "working_lower"),
        (lambda m: osc.DextrousCoordination(m, "flange", 2, 1.0, 1.0, working_lower=UPPER, working_upper=LOWER), "upper"),
        (lambda m: osc.DextrousCoordination(m, "flange", 2, 1.0, 1.0, joint_limit_margin=0.0), "margin"),
        (lambda m: osc.DextrousCoordination(m, "knee", 2, 1.0, 1.0), "knee"),
        (lambda m: osc.DextrousCoordination(m, "flange", 2, -1.0, 1.0), "kp"),
    ],
)
def test_bad_input_raises_osc_error(rig, make, message):
    with pytest.raises(osc.OscError, match=message):
        make(rig)


def test_bad_torque_input_raises_osc_error(rig):
    c = controller(rig)
    x = rig.frame_position(np.zeros(8), "flange")
    with pytest.raises(osc.OscError):
        c.torque(np.zeros(7), np.zeros(7), x)
    with pytest.raises(osc.OscError):
        c.torque(np.full(8, np.nan), np.zeros(8), x)
    with pytest.raises(osc.OscError):
        c.torque(np.zeros(8), np.zeros(8), [np.inf, 0, 0])
    tau = c.torque(np.zeros(8), np.zeros(8), x)
    assert tau.shape == (8,) and np.all(np.isfinite(tau))


def test_scenario_reproduces_the_claims_of_section_7_3():
    s = osc.scenarios.macro_mini_coordination()
    st = s["strategies"]
    assert set(st) == {"macro_alone", "whole_system", "dextrous"}
    assert st["macro_alone"]["rise_time"] > 1.5 * st["dextrous"]["rise_time"]
    assert abs(st["whole_system"]["rise_time"] - st["dextrous"]["rise_time"]) < 0.2 * st["dextrous"]["rise_time"]
    assert st["whole_system"]["final_mini_excursion"] > 1.0
    assert st["dextrous"]["final_mini_excursion"] < 0.2
    assert st["macro_alone"]["circle_peak_error"] > 3.0 * st["dextrous"]["circle_peak_error"]
    run = s["runs"]["dextrous_step"]
    assert run["q"].shape[1] == 8 and run["position_error"].shape == (len(run["t"]), 3)
    assert "dextrous" in s["summary"]
    with pytest.raises(osc.OscError):
        osc.scenarios.macro_mini_coordination(gradient="nope")
    with pytest.raises(osc.OscError):
        osc.scenarios.macro_mini_coordination(step=[0.1, 0.2])


def test_rapier_simulator_runs_the_controller(rig):
    c = controller(rig)
    mid = np.array(c.mid_range)
    x = rig.frame_position(mid, "flange")
    sim = osc.RapierSimulator(rig, dt=1e-3)
    sim.set_state(mid)
    run = sim.run(0.5, c, {"position": x + [0.02, 0.0, 0.0]})
    assert np.all(np.isfinite(run["q"]))
    # The flange moved towards the goal: 80 % of the way for ω = 6 rad/s (rapier integrates
    # differently from the ABA simulator, hence the loose bound).
    assert run["x"][-1][0] - x[0] > 0.01

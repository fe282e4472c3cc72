"""osc.RapierSimulator (rapier3d-f64 multibody plant): first-order agreement with osc.Simulator
RK4, rapier's M(q) against Model.mass_matrix, a static press whose contact force and F/T
reading are read back from rapier's impulses, determinism, the shared run loop, bad input."""

import numpy as np
import pytest

import osc

PUMA_Q = np.array([0.3, -0.6, 0.4, 0.5, -0.7, 0.2])
PUMA_QD = np.array([0.5, -0.3, 0.4, -0.6, 0.8, 0.3])
PRESS_Q = np.array([0.2, -0.5, 0.6, 0.1, 0.8, 0.0])


@pytest.fixture(scope="module")
def puma():
    return osc.models.puma560()


def zero_torque_error(model, ref_q, dt, substeps):
    sim = osc.RapierSimulator(model, dt, substeps, actuation="ideal")
    sim.set_state(PUMA_Q, PUMA_QD)
    sim.step(steps=round(1.0 / dt))
    assert sim.t == pytest.approx(1.0)
    return np.abs(sim.q - ref_q).max()


def test_zero_torque_trajectory_is_first_order_in_h(puma):
    # Reference: the ABA simulator with RK4 at 1e-4 s (its own error is ~1e-12 here).
    ref = osc.Simulator(puma, 1e-4, "rk4", actuation="ideal")
    ref.set_state(PUMA_Q, PUMA_QD)
    ref.step(steps=10000)
    assert np.abs(ref.q - PUMA_Q).max() > 0.3  # a real motion (gravity + initial velocity)
    # Measured max |q_rapier(1 s) − q_RK4(1 s)|: 5.54e-4 rad at dt = 1 ms × 4 substeps,
    # 2.77e-4 at 0.5 ms × 4 and 2.77e-4 at 1 ms × 8 (only h = dt/substeps matters): first order.
    e1 = zero_torque_error(puma, ref.q, 1e-3, 4)
    e_half_dt = zero_torque_error(puma, ref.q, 5e-4, 4)
    e_double_sub = zero_torque_error(puma, ref.q, 1e-3, 8)
    assert e1 < 2e-3
    assert 0.4 < e_half_dt / e1 < 0.6
    assert 0.4 < e_double_sub / e1 < 0.6
    assert e_double_sub == pytest.approx(e_half_dt, rel=1e-3)


def test_mass_matrix_equals_the_model_crba(puma):
    sim = osc.RapierSimulator(puma, 1e-3, 4, actuation="ideal")
    for q in [PRESS_Q, PUMA_Q]:
        sim.set_state(q)
        a = puma.mass_matrix(q)
        m = sim.mass_matrix()
        assert m.shape == (6, 6)
        # measured: 7.4e-16 relative
        assert np.abs(m - a).max() <= 1e-12 * np.abs(a).max()
    # after stepping, at the q reached
    sim.step(steps=50)
    a = puma.mass_matrix(sim.q)
    assert np.abs(sim.mass_matrix() - a).max() <= 1e-12 * np.abs(a).max()
    np.testing.assert_allclose(sim.frame_position("flange"), puma.frame_position(sim.q, "flange"), atol=1e-12)


def press_scene(model, desired_force=20.0, radius=0.01):
    sim = osc.RapierSimulator(model, 1e-3, 4, actuation="ideal")
    sim.set_state(PRESS_Q)
    p = sim.frame_position("flange")
    # The plane through the tool point: rapier's floor is moved down by the ball's radius.
    sim.set_plane_contact("flange", [0.0, 0.0, p[2]], [0, 0, 1], friction=0.8, tool_radius=radius)
    sim.set_force_torque_sensor("flange")

    def press(readings):
        q, qd = readings["q"], readings["qd"]
        jv = model.jacobian(q, "flange")[:3]
        return model.gravity_torques(q) + jv.T @ np.array([0.0, 0.0, -desired_force]) - 2.0 * qd

    return sim, press


def test_static_press_reads_back_the_commanded_force(puma):
    fd = 20.0
    sim, press = press_scene(puma, fd)
    out = sim.run(0.5, press)
    assert set(out) == {"t", "q", "qd", "tau", "contact_force"}
    assert out["contact_force"].shape == (501, 3)
    c = sim.contact
    assert c["active"]
    # measured: force (9e-8, 3e-8, −20.0000002) N, normal_force 20.0000002 N, drift of q 2.9e-5
    np.testing.assert_allclose(c["force"], [0.0, 0.0, -fd], atol=1e-3 * fd)
    assert c["normal_force"] == pytest.approx(fd, rel=1e-4)
    np.testing.assert_allclose(out["contact_force"][-1], c["force"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(out["contact_force"][-100:], np.tile([0.0, 0.0, -fd], (100, 1)), atol=1e-3 * fd)
    assert np.abs(sim.q - PRESS_Q).max() < 1e-3
    # The F/T sensor at the ball centre: force = F_contact, moment ≈ 0 (the contact point is
    # straight below the centre and the force vertical).
    w = sim.measure()["wrench_base"]
    np.testing.assert_allclose(w[3:], c["force"], atol=1e-6)
    assert np.abs(w[:3]).max() < 1e-5
    # Without a press there is no force: lifting the tool breaks the contact.
    sim.run(0.2, lambda r: puma.gravity_torques(r["q"]) + puma.jacobian(r["q"], "flange")[:3].T @ [0, 0, 30.0] - 2 * r["qd"])
    assert not sim.contact["active"]
    np.testing.assert_array_equal(sim.contact["force"], np.zeros(3))


def test_the_same_press_in_a_step_loop_matches_run(puma):
    """run(controller=f) is the loop measure → f → step (servo every step, ZOH)."""
    sim_a, press = press_scene(puma)
    out = sim_a.run(0.05, press)
    sim_b, _ = press_scene(puma)
    forces = []
    for _ in range(50):
        forces.append(sim_b.contact["force"])
        sim_b.step(press(sim_b.measure()))
    np.testing.assert_array_equal(sim_a.q, sim_b.q)
    np.testing.assert_array_equal(sim_a.qd, sim_b.qd)
    np.testing.assert_array_equal(out["contact_force"][:50], np.array(forces))


def test_runs_are_deterministic(puma):
    def once():
        sim, press = press_scene(puma)
        out = sim.run(0.2, press)
        ct = osc.ComputedTorque(puma, 100.0, 20.0)
        out2 = sim.run(0.1, ct, {"q_des": PRESS_Q + 0.01}, frame="flange")
        return out, out2, sim.q, sim.qd, sim.measure()["wrench"]

    a, b = once(), once()
    for d1, d2 in [(a[0], b[0]), (a[1], b[1])]:
        assert d1.keys() == d2.keys()
        for k in d1:
            np.testing.assert_array_equal(d1[k], d2[k])
    for x, y in zip(a[2:], b[2:]):
        np.testing.assert_array_equal(x, y)


def test_builtin_computed_torque_runs_in_rust(puma):
    sim = osc.RapierSimulator(puma, 1e-3, 4, actuation="ideal", servo_period=2e-3)
    sim.set_state(PUMA_Q)
    q_des = PUMA_Q + np.array([0.1, -0.1, 0.1, 0.0, 0.1, 0.0])
    ct = osc.ComputedTorque.critically_damped(puma, 10.0)
    out = sim.run(1.0, ct, {"q_des": q_des}, frame="flange", record_every=10)
    assert out["t"].shape == (101,) and out["x"].shape == (101, 3)
    assert "contact_force" not in out
    assert np.abs(sim.q - q_des).max() < 5e-3
    # zero-order hold at the servo period: the applied torque changes only every 2 steps
    full = osc.RapierSimulator(puma, 1e-3, 4, actuation="ideal", servo_period=2e-3)
    full.set_state(PUMA_Q)
    tau = full.run(0.01, ct, {"q_des": q_des})["tau"]
    np.testing.assert_array_equal(tau[0], tau[1])
    assert np.any(tau[1] != tau[2])


def test_python_controller_exception_is_reraised(puma):
    sim = osc.RapierSimulator(puma, actuation="ideal")
    calls = []

    def bad(r):
        calls.append(r["t"])
        if len(calls) == 3:
            raise KeyError("boom")
        return np.zeros(6)

    with pytest.raises(KeyError, match="boom"):
        sim.run(0.1, bad)
    assert sim.t == pytest.approx(2e-3)
    with pytest.raises(osc.OscError):
        sim.run(0.01, lambda r: np.zeros(5))
    with pytest.raises(osc.OscError):
        sim.run(0.01, lambda r: np.full(6, np.nan))


def test_properties_and_repr(puma):
    sim = osc.RapierSimulator(puma, 2e-3, 3, torque_refresh="per_substep", progress="off")
    assert (sim.dof, sim.dt, sim.substeps, sim.torque_refresh) == (6, 2e-3, 3, "per_substep")
    assert sim.t == 0.0
    np.testing.assert_array_equal(sim.q, np.zeros(6))
    assert set(sim.measure()) == {"t", "q", "qd"}
    assert sim.contact["active"] is False
    assert "RapierSimulator(dof=6" in repr(sim)
    sim.set_state(PUMA_Q, PUMA_QD)
    st = sim.state
    np.testing.assert_array_equal(st["q"], PUMA_Q)
    np.testing.assert_array_equal(st["qd"], PUMA_QD)
    sim.step(np.zeros(6), steps=5)
    assert sim.t == pytest.approx(1e-2)
    sim.set_plane_contact("link6", [0, 0, -5.0], tool_radius=0.02)  # a ball at link6's origin
    sim.set_force_torque_sensor("link6", damping=0.0)
    assert {"wrench", "wrench_base", "wrench_rate"} <= set(sim.measure())
    sim.remove_force_torque_sensor()
    assert "wrench" not in sim.measure()
    assert "contact_force" in sim.run(0.01)


@pytest.mark.parametrize(
    "make",
    [
        lambda m: osc.RapierSimulator(m, 0.0),
        lambda m: osc.RapierSimulator(m, -1e-3),
        lambda m: osc.RapierSimulator(m, float("nan")),
        lambda m: osc.RapierSimulator(m, 1e-3, 0),
        lambda m: osc.RapierSimulator(m, 1e-3, -2),
        lambda m: osc.RapierSimulator(m, 1e-3, True),
        lambda m: osc.RapierSimulator(m, 1e-3, 2.5),
        lambda m: osc.RapierSimulator(m, 1e-3, 4, torque_refresh="sometimes"),
        lambda m: osc.RapierSimulator(m, 1e-3, 4, actuation="perfect"),
        lambda m: osc.RapierSimulator(m, 1e-3, 4, actuation=3),
        lambda m: osc.RapierSimulator(m, 1e-3, 4, progress="loud"),
        lambda m: osc.RapierSimulator(m, 1e-3, 4, servo_period=1.5e-3),
        lambda m: osc.RapierSimulator(m, 1e-3, 4, servo_period=-1.0),
    ],
)
def test_bad_construction_raises_osc_error(puma, make):
    with pytest.raises(osc.OscError):
        make(puma)


@pytest.mark.parametrize(
    "call",
    [
        lambda s: s.set_state(np.zeros(5)),
        lambda s: s.set_state(np.zeros((6, 1))),
        lambda s: s.set_state(np.zeros(6), np.zeros(7)),
        lambda s: s.set_state([0, 0, np.nan, 0, 0, 0]),
        lambda s: s.set_state(np.zeros(6), [0, 0, 0, np.inf, 0, 0]),
        lambda s: s.step(np.zeros(7)),
        lambda s: s.step([np.nan] * 6),
        lambda s: s.set_plane_contact("nope"),
        lambda s: s.set_plane_contact("base_link"),
        lambda s: s.set_plane_contact("flange", tool_radius=0.0),
        lambda s: s.set_plane_contact("flange", tool_radius=-0.01),
        lambda s: s.set_plane_contact("flange", tool_radius=float("nan")),
        lambda s: s.set_plane_contact("flange", tool_radius="big"),
        lambda s: s.set_plane_contact("flange", friction=-1.0),
        lambda s: s.set_plane_contact("flange", friction=float("nan")),
        lambda s: s.set_plane_contact("flange", friction="rough"),
        lambda s: s.set_plane_contact(10_000),
        lambda s: s.set_plane_contact(True),
        lambda s: s.set_plane_contact(1.5),
        lambda s: s.set_plane_contact("flange", normal=[0, 0, 0]),
        lambda s: s.set_plane_contact("flange", normal=[0, 0, np.nan]),
        lambda s: s.set_plane_contact("flange", point=np.eye(3)),
        lambda s: s.set_plane_contact("flange", stiffness=1e4),
        lambda s: s.set_plane_contact("flange", damping=10.0),
        lambda s: s.set_force_torque_sensor("nope"),
        lambda s: s.set_force_torque_sensor("flange", stiffness=-1.0),
        lambda s: s.set_force_torque_sensor("flange", seed=-1),
        lambda s: s.frame_position("nope"),
        lambda s: s.frame_position(3.5),
        lambda s: s.run(-1.0),
        lambda s: s.run(float("nan")),
        lambda s: s.run(0.01, record_every=0),
        lambda s: s.run(0.01, "not a controller"),
        lambda s: s.run(0.01, frame="nope"),
        lambda s: s.run(0.01, osc.ComputedTorque(osc.models.puma560(), 1.0, 1.0)),
        lambda s: s.run(0.01, osc.ComputedTorque(osc.models.puma560(), 1.0, 1.0), {"q_des": np.zeros(5)}),
        lambda s: s.run(0.01, osc.ComputedTorque(osc.models.puma560(), 1.0, 1.0), {"q_des": [np.nan] * 6}),
    ],
)
def test_bad_input_raises_osc_error(puma, call):
    sim = osc.RapierSimulator(puma, actuation="ideal")
    with pytest.raises(osc.OscError):
        call(sim)
    # the simulator is still usable afterwards
    sim.step(steps=2)
    assert np.all(np.isfinite(sim.q))


def test_gil_is_released_during_a_builtin_run(puma):
    # RapierPlant is Send + Sync, so a run with a built-in controller (here zero torque) drops
    # the GIL: the main thread keeps running Python code meanwhile.
    import threading
    import time

    sim = osc.RapierSimulator(puma, 1e-3, 4, actuation="ideal")
    sim.set_state(PUMA_Q)
    worker = threading.Thread(target=sim.run, args=(5.0,), kwargs={"record_every": 1000})
    ticks = 0
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0)
    worker.join()
    assert sim.t == pytest.approx(5.0)
    assert ticks > 1000, ticks


def test_plane_contact_replaces_and_removes_like_the_simulator(puma):
    # set_plane_contact twice keeps one contact (the second); remove_contact leaves free space.
    sim, press = press_scene(puma)
    p = sim.frame_position("flange")
    sim.set_plane_contact("flange", [0.0, 0.0, p[2] - 0.05], friction=0.8, tool_radius=0.01)
    sim.run(0.05, press)
    assert not sim.contact["active"], "the first plane must be gone"
    sim.set_plane_contact("flange", [0.0, 0.0, p[2]], friction=0.8, tool_radius=0.01)
    sim.set_state(PRESS_Q)
    sim.run(0.2, press)
    assert sim.contact["active"]
    sim.remove_contact()
    sim.set_state(PRESS_Q, t=1.5)
    assert sim.t == 1.5
    out = sim.run(0.05, press)
    assert not sim.contact["active"] and "contact_force" not in out

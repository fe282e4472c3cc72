"""osc.Simulator environment and sensors: the compliant plane contact (a static press that
settles at the commanded force, §4.4 eq. 4.49), the wrist force/torque sensor against the
contact force, the encoders (quantisation, seeded noise), the contact force recorded by
`run`, and bad input (every error an osc.OscError)."""

import numpy as np
import pytest

import osc

PUMA_Q = np.array([0.3, -0.8, 0.5, 0.4, -0.6, 0.2])
PANDA_Q = np.array([0.1, -0.6, 0.2, -2.1, 0.3, 1.7, 0.5])
UP = np.array([0.0, 0.0, 1.0])


def press(model, q0, tool, force, steps, kd=20.0, gap=0.002, sensor=None):
    """A horizontal plane `gap` below the tool point and a Python loop commanding
    Γ = g(q) + J_vᵀ(−F_d n) − K_d q̇ (the damping vanishes at rest, so the static equilibrium
    is Γ − g = J_vᵀ F_contact with F_contact = −F_d n exactly, eq. 4.49)."""
    sim = osc.Simulator(model, 1e-3, "rk4", actuation="ideal")
    sim.set_state(q0)
    p = model.frame_position(q0, tool)
    sim.set_plane_contact(tool, (0.0, 0.0, p[2] - gap), UP)
    if sensor is not None:
        sim.set_force_torque_sensor(sensor)
    assert not sim.contact["active"]
    for _ in range(steps):
        q, qd = sim.q, sim.qd
        jv = model.jacobian(q, tool)[:3]
        sim.step(model.gravity_torques(q) + jv.T @ (-force * UP) - kd * qd)
    return sim


def test_static_press_settles_at_the_commanded_force():
    # PUMA, F_d = 10 N on the default contact (k = 1e4 N/m): after 3 s the tool rests on the
    # plane with F_contact = (0, 0, −10) N to 1e-4 N (measured error ~1e-6 N) and the
    # penetration is F_d / k = 1 mm.
    model = osc.models.puma560()
    sim = press(model, PUMA_Q, "flange", 10.0, 3000)
    c = sim.contact
    assert c["active"]
    np.testing.assert_allclose(c["force"], [0.0, 0.0, -10.0], rtol=0, atol=1e-4)
    assert c["normal_force"] == pytest.approx(10.0, abs=1e-4)
    assert c["penetration"] == pytest.approx(10.0 / 1e4, rel=1e-4)
    assert np.max(np.abs(c["velocity"])) < 1e-6
    np.testing.assert_allclose(c["point"], model.frame_position(sim.q, "flange"), atol=1e-12)
    # The stiffness passed in is the one used: with k = 5e3 N/m, 1 mm gives 5 N (up to the
    # damper on the residual velocity, d·|v| < 1e-4 N).
    sim.set_plane_contact("flange", c["point"] + 1e-3 * UP, UP, stiffness=5e3)
    assert sim.contact["penetration"] == pytest.approx(1e-3, rel=1e-9)
    assert sim.contact["normal_force"] == pytest.approx(5.0, abs=1e-4)


def test_force_torque_sensor_reads_the_contact_wrench():
    # Panda, contact at hand_tcp, sensor at the flange ~0.1 m before it: at equilibrium the
    # base-axes force equals F_contact, the moment (p_c − p_s) × F_contact (~0.4 N·m here, not
    # trivially zero), and the sensor-axes wrench is Rᵀ times the base one, [moment; force].
    model = osc.models.panda()
    sim = press(model, PANDA_Q, "hand_tcp", 15.0, 3000, kd=10.0, sensor="flange")
    c = sim.contact
    r = sim.measure()
    assert set(r) == {"t", "q", "qd", "wrench", "wrench_base", "wrench_rate"}
    np.testing.assert_allclose(c["force"], [0.0, 0.0, -15.0], atol=1e-4)
    wb = r["wrench_base"]
    np.testing.assert_allclose(wb[3:], c["force"], atol=1e-9)
    p_s = model.frame_position(sim.q, "flange")
    moment = np.cross(c["point"] - p_s, c["force"])
    assert np.linalg.norm(moment) > 0.1
    np.testing.assert_allclose(wb[:3], moment, atol=1e-9)
    rot = model.frame_pose(sim.q, "flange")[:3, :3]
    np.testing.assert_allclose(r["wrench"][:3], rot.T @ wb[:3], atol=1e-12)
    np.testing.assert_allclose(r["wrench"][3:], rot.T @ wb[3:], atol=1e-12)
    np.testing.assert_allclose(r["wrench_rate"], 0.0, atol=1e-6)
    # Removing the sensor removes the wrench from the readings; removing the contact makes it
    # inactive with zero force.
    sim.remove_force_torque_sensor()
    assert set(sim.measure()) == {"t", "q", "qd"}
    sim.remove_contact()
    assert not sim.contact["active"]
    np.testing.assert_array_equal(sim.contact["force"], 0.0)


def test_force_torque_sensor_lag_and_noise():
    # A contact set while penetrating: the sensor starts settled; with d_s = 0 it has no lag
    # and with noise the reading differs from the settled one by about the noise level, the
    # same for the same seed.
    model = osc.models.puma560()
    p = model.frame_position(PUMA_Q, "flange")

    def reading(**kw):
        sim = osc.Simulator(model, 1e-3, actuation="ideal")
        sim.set_state(PUMA_Q)
        sim.set_plane_contact("flange", p + 1e-3 * UP)
        sim.set_force_torque_sensor("flange", **kw)
        return sim.measure()["wrench_base"], sim.contact["force"]

    clean, force = reading(damping=0.0)
    np.testing.assert_allclose(clean[3:], force, atol=1e-12)
    np.testing.assert_allclose(clean[:3], 0.0, atol=1e-12)  # contact at the sensor origin
    a, _ = reading(force_noise=0.5, moment_noise=0.05, seed=3)
    b, _ = reading(force_noise=0.5, moment_noise=0.05, seed=3)
    d, _ = reading(force_noise=0.5, moment_noise=0.05, seed=4)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, d)
    assert 0 < np.max(np.abs(a[3:] - force)) < 5 * 0.5
    assert 0 < np.max(np.abs(a[:3])) < 5 * 0.05


def test_encoders_quantise_and_seeded_noise_is_reproducible():
    model = osc.models.puma560()
    sim = osc.Simulator(model, 1e-3, actuation="ideal")
    qd0 = np.array([0.5, -0.4, 0.8, -0.6, 0.7, -0.9])
    sim.set_state(PUMA_Q + 1.234e-4, qd0)
    q_true = sim.q
    # Perfect by default.
    r = sim.measure()
    np.testing.assert_array_equal(r["q"], q_true)
    np.testing.assert_array_equal(r["qd"], qd0)
    assert r["t"] == sim.t
    # Quantisation: q_meas = r·round(q/r), within r/2 of q, q̇ not quantised.
    res = 1e-3
    sim.set_encoders(resolution=res)
    r = sim.measure()
    np.testing.assert_allclose(r["q"], res * np.round(q_true / res), rtol=0, atol=1e-15)
    assert np.all(np.abs(r["q"] - q_true) <= res / 2 + 1e-15)
    assert not np.allclose(r["q"], q_true, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(r["qd"], qd0)

    # Seeded noise: the same seed gives the same sequence, another seed another one.
    def samples(seed, count=200):
        sim.set_encoders(position_noise=1e-3, velocity_noise=2e-3, seed=seed)
        rows = [sim.measure() for _ in range(count)]
        return np.array([x["q"] for x in rows]), np.array([x["qd"] for x in rows])

    q7, qd7 = samples(7)
    q7b, qd7b = samples(7)
    q8, _ = samples(8)
    np.testing.assert_array_equal(q7, q7b)
    np.testing.assert_array_equal(qd7, qd7b)
    assert not np.array_equal(q7, q8)
    # 1200 samples each: the standard deviations are the configured ones to ±10 % (the
    # sampling error is ~2 %), the means zero to 4 σ/√N.
    eq, ev = q7 - q_true, qd7 - qd0
    assert np.std(eq) == pytest.approx(1e-3, rel=0.1)
    assert np.std(ev) == pytest.approx(2e-3, rel=0.1)
    assert abs(np.mean(eq)) < 4 * 1e-3 / np.sqrt(eq.size)
    # Back to perfect encoders.
    sim.set_encoders()
    np.testing.assert_array_equal(sim.measure()["q"], q_true)


def test_run_records_the_contact_force():
    model = osc.models.puma560()
    sim = osc.Simulator(model, 1e-3, actuation="ideal")
    sim.set_state(PUMA_Q)
    assert "contact_force" not in sim.run(0.005)
    # The plane 1 mm above the tool point: at rest the first row is −k δ n = (0, 0, −10) N.
    sim.set_state(PUMA_Q)
    p = model.frame_position(PUMA_Q, "flange")
    sim.set_plane_contact("flange", p + 1e-3 * UP)
    before = sim.contact["force"]
    np.testing.assert_allclose(before, [0.0, 0.0, -10.0], atol=1e-9)
    out = sim.run(0.05)
    fc = out["contact_force"]
    assert fc.shape == (len(out["t"]), 3) == (51, 3)
    np.testing.assert_allclose(fc[0], before, atol=1e-12)
    np.testing.assert_allclose(fc[-1], sim.contact["force"], atol=1e-12)
    assert np.max(np.abs(fc[:, 2] - fc[0, 2])) > 1e-3  # the force changes over the run
    sim.remove_contact()
    assert "contact_force" not in sim.run(0.005)


def bad_calls(sim):
    return [
        lambda: sim.set_plane_contact("nope"),
        lambda: sim.set_plane_contact(99),
        lambda: sim.set_plane_contact(None),
        lambda: sim.set_plane_contact(1.5),
        lambda: sim.set_plane_contact("flange", normal=(0.0, 0.0, 0.0)),
        lambda: sim.set_plane_contact("flange", stiffness=-1.0),
        lambda: sim.set_plane_contact("flange", stiffness=0.0),
        lambda: sim.set_plane_contact("flange", damping=-1.0),
        lambda: sim.set_plane_contact("flange", friction=-0.1),
        lambda: sim.set_plane_contact("flange", slip_velocity=0.0),
        lambda: sim.set_plane_contact("flange", point=(0.0, 0.0)),
        lambda: sim.set_plane_contact("flange", normal=[[0.0, 0.0, 1.0]]),
        lambda: sim.set_plane_contact("flange", point=(np.nan, 0.0, 0.0)),
        lambda: sim.set_plane_contact("flange", normal=(0.0, np.inf, 1.0)),
        lambda: sim.set_plane_contact("flange", stiffness=np.nan),
        lambda: sim.set_plane_contact("flange", stiffness="stiff"),
        lambda: sim.set_plane_contact("flange", damping=True),
        lambda: sim.set_plane_contact("flange", point="abc"),
        lambda: sim.set_plane_contact("flange", friction=np.zeros(3)),
        lambda: sim.set_force_torque_sensor("nope"),
        lambda: sim.set_force_torque_sensor("flange", stiffness=-1.0),
        lambda: sim.set_force_torque_sensor("flange", damping=np.nan),
        lambda: sim.set_force_torque_sensor("flange", force_noise=-0.1),
        lambda: sim.set_force_torque_sensor("flange", moment_noise="x"),
        lambda: sim.set_force_torque_sensor("flange", seed=-1),
        lambda: sim.set_force_torque_sensor("flange", seed=1.5),
        lambda: sim.set_encoders(resolution=-1e-3),
        lambda: sim.set_encoders(position_noise=np.nan),
        lambda: sim.set_encoders(velocity_noise=np.inf),
        lambda: sim.set_encoders(resolution="fine"),
        lambda: sim.set_encoders(seed=True),
        lambda: sim.set_encoders(seed="1"),
    ]


@pytest.mark.parametrize("index", range(len(bad_calls(None))))
def test_bad_input_raises_osc_error_and_changes_nothing(index):
    model = osc.models.puma560()
    sim = osc.Simulator(model, 1e-3, actuation="ideal")
    sim.set_state(PUMA_Q)
    p = model.frame_position(PUMA_Q, "flange")
    sim.set_plane_contact("flange", p + 1e-3 * UP, stiffness=2e4)
    before = sim.contact
    with pytest.raises(osc.OscError):
        bad_calls(sim)[index]()
    # The previous contact (k = 2e4, δ = 1 mm) is still in place.
    after = sim.contact
    assert after["active"]
    assert after["normal_force"] == pytest.approx(20.0, rel=1e-9)
    np.testing.assert_array_equal(after["force"], before["force"])
    np.testing.assert_array_equal(sim.measure()["q"], PUMA_Q)


def test_errors_name_the_argument():
    sim = osc.Simulator(osc.models.puma560(), actuation="ideal")
    for call, word in [
        (lambda: sim.set_plane_contact("flange", normal=(0, 0, 0)), "normal"),
        (lambda: sim.set_plane_contact("flange", stiffness=-5.0), "stiffness"),
        (lambda: sim.set_plane_contact("nope"), "nope"),
        (lambda: sim.set_plane_contact("flange", point=(1, 2)), "point"),
        (lambda: sim.set_encoders(resolution=-1.0), "resolution"),
        (lambda: sim.set_force_torque_sensor("flange", seed=-3), "seed"),
    ]:
        with pytest.raises(osc.OscError, match=word):
            call()
    assert issubclass(osc.OscError, ValueError)

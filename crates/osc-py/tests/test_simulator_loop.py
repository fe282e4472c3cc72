"""Every controller class in `Simulator.run(duration, controller, reference)`: the loop runs in
Rust with the GIL released, and must give bit for bit the trajectory of the same loop written
in Python with `measure()`, `controller.torque(...)` and `step()` — for fixed references,
references sampled per servo tick and reference functions of time."""

import numpy as np
import pytest

import osc

PUMA_Q = np.array([0.0, -0.6, 1.2, 0.3, 0.8, -0.4])
PANDA_Q = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
SERVO_STEPS = 2
TICKS = 60
DT = 1e-3


def _sim(model, q0, **kw):
    sim = osc.Simulator(model, DT, servo_period=SERVO_STEPS * DT, **kw)
    sim.set_state(q0, np.zeros(model.dof))
    return sim


def _python_loop(sim, controller, reference_at, ticks=TICKS, extra=None):
    """The loop of run(), written in Python: measure, torque, hold for SERVO_STEPS steps."""
    for k in range(ticks):
        r = sim.measure()
        kwargs = dict(reference_at(k, r["t"]))
        if extra is not None:
            kwargs.update(extra(r))
        tau = controller.torque(r["q"], r["qd"], **kwargs)
        sim.step(tau, steps=SERVO_STEPS)
    return sim


def _assert_same(a, b, out):
    assert np.array_equal(a.q, b.q), np.abs(a.q - b.q).max()
    assert np.array_equal(a.qd, b.qd)
    assert a.t == b.t
    assert out["q"].shape[0] == TICKS * SERVO_STEPS + 1


def _circle(center, rot, k=None, t=None):
    """A pose trajectory sample (the entries of TrajectoryTracking.torque) at time t."""
    if t is None:
        t = k * SERVO_STEPS * DT
    w = 2.0
    return {
        "position": center + 0.05 * np.array([np.cos(w * t) - 1.0, np.sin(w * t), 0.0]),
        "velocity": 0.05 * w * np.array([-np.sin(w * t), np.cos(w * t), 0.0]),
        "acceleration": -0.05 * w * w * np.array([np.cos(w * t), np.sin(w * t), 0.0]),
        "orientation": rot,
    }


def _stack(samples):
    return {key: np.array([s[key] for s in samples]) for key in samples[0]}


PANDA = osc.models.panda()
PUMA = osc.models.puma560()
P0 = PANDA.frame_pose(PANDA_Q, "flange")
X0, R0 = P0[:3, 3], P0[:3, :3]
GOAL = {"position": X0 + np.array([0.05, -0.03, 0.02]), "orientation": R0}


def _with_posture(c):
    c.set_posture(PANDA_Q, 20.0, 8.0)
    return c


CASES = {
    "passive": (
        lambda: osc.PassiveController(PANDA, "flange", 50.0, 10.0, kp_rot=2.0, kv_rot=0.3),
        lambda k, t: GOAL,
    ),
    "decoupling": (
        lambda: _with_posture(osc.DynamicDecoupling(PANDA, "flange")),
        lambda k, t: {"f_star": np.array([0.3, -0.2, 0.1, 0.0, 0.5, -0.4]) * np.cos(3 * t)},
    ),
    "goal_position": (
        lambda: _with_posture(osc.GoalPositionController(PANDA, "flange", 100.0, 20.0, v_max=0.2)),
        lambda k, t: GOAL,
    ),
    "trajectory_tracking": (
        lambda: _with_posture(osc.TrajectoryTracking(PANDA, "flange", 400.0, 40.0)),
        lambda k, t: _circle(X0, R0, t=t),
    ),
    "two_rate": (
        lambda: _with_posture(
            osc.TwoRateController(
                PANDA, "flange", 400.0, 40.0, refresh_period=5 * SERVO_STEPS * DT,
                servo_period=SERVO_STEPS * DT,
            )
        ),
        lambda k, t: _circle(X0, R0, t=t),
    ),
    "hierarchy": (
        lambda: _with_posture(osc.TaskHierarchy(PANDA, [("flange", "position"), ("flange", "orientation")])),
        lambda k, t: {"f_stars": [np.array([0.2, 0.0, -0.1]) * np.cos(5 * t), np.zeros(3)]},
    ),
    "computed_torque": (
        lambda: osc.ComputedTorque(PANDA, 100.0, 20.0, ki=5.0, dt=SERVO_STEPS * DT),
        lambda k, t: {"q_des": PANDA_Q + 0.1 * np.sin(4 * t), "qd_des": np.full(7, 0.4 * np.cos(4 * t))},
    ),
    "pid": (
        lambda: osc.JointPid([30.0] * 4 + [5.0] * 3, 2.0, [3.0] * 4 + [0.3] * 3, dt=SERVO_STEPS * DT),
        lambda k, t: {"q_des": PANDA_Q + 0.1},
    ),
}


@pytest.mark.parametrize("name", sorted(CASES))
@pytest.mark.parametrize("source", ["fixed", "sampled", "callable"])
def test_every_controller_in_the_loop_equals_the_python_loop(name, source):
    make, reference_at = CASES[name]
    if source == "fixed":
        fixed = reference_at(0, 0.0)
        reference, at = fixed, (lambda k, t: fixed)
    elif source == "sampled":
        samples = [reference_at(k, k * SERVO_STEPS * DT) for k in range(TICKS)]
        if "f_stars" in samples[0]:
            reference = {"f_stars": [np.array([s["f_stars"][i] for s in samples]) for i in range(2)]}
        else:
            reference = _stack(samples)
        at = lambda k, t: samples[k]  # noqa: E731
    else:
        reference, at = (lambda t: reference_at(None, t)), reference_at
    a = _sim(PANDA, PANDA_Q, actuation="ideal")
    controller = make()
    out = a.run(TICKS * SERVO_STEPS * DT, controller, reference)
    python_controller = make()
    b = _python_loop(_sim(PANDA, PANDA_Q, actuation="ideal"), python_controller, at)
    _assert_same(a, b, out)
    assert np.abs(a.q - PANDA_Q).max() > 1e-6, "the controller must move the arm"
    # The controller after the run is the loop's: its diagnostics are those of the last tick.
    assert np.array_equal(DIAGNOSTIC[name](controller), DIAGNOSTIC[name](python_controller))


DIAGNOSTIC = {
    "passive": lambda c: c.force,
    "decoupling": lambda c: c.force,
    "goal_position": lambda c: c.commanded_velocity,
    "trajectory_tracking": lambda c: c.position_error,
    "two_rate": lambda c: c.coriolis_centrifugal_force_coefficients,
    "hierarchy": lambda c: np.concatenate(c.forces),
    "computed_torque": lambda c: c.integral,
    "pid": lambda c: c.integral,
}


def test_unified_motion_force_in_the_loop_reads_the_wrist_sensor():
    # The sensed wrench comes from the simulator's F/T sensor at the flange and is transported
    # by the controller to hand_tcp; the same loop in Python passes the reading explicitly.
    tool = PANDA.frame_pose(PANDA_Q, "hand_tcp")[:3, 3]

    def sim():
        s = _sim(PANDA, PANDA_Q)
        s.set_plane_contact("hand_tcp", tool - [0, 0, 0.002], [0, 0, 1])
        s.set_force_torque_sensor("flange")
        return s

    def make():
        c = osc.UnifiedMotionForce(PANDA, "hand_tcp", 400.0, 40.0, 0.04, 40.0, motion_axes=[True, True, False])
        c.set_posture(PANDA_Q, 25.0, 10.0)
        return c

    rot = PANDA.frame_pose(PANDA_Q, "hand_tcp")[:3, :3]
    reference = {"position": tool - [0, 0, 0.002], "orientation": rot, "desired_force": [0, 0, -10.0, 0, 0, 0]}
    a = sim()
    out = a.run(0.4, make(), reference)
    assert "contact_force" in out

    def sensed(r):
        w = r["wrench_base"]  # [moment; force] about the flange, base axes
        return {"sensed_force": np.r_[w[3:], w[:3]], "sensor_frame": "flange"}

    b = sim()
    c = make()
    for _ in range(200):
        r = b.measure()
        tau = c.torque(r["q"], r["qd"], **reference, **sensed(r))
        b.step(tau, steps=SERVO_STEPS)
    assert np.array_equal(a.q, b.q), np.abs(a.q - b.q).max()
    # The tool presses on the plane.
    assert out["contact_force"][-1, 2] < -1.0


def test_the_rapier_simulator_runs_every_controller_the_same_way():
    sim = osc.RapierSimulator(PANDA, DT, servo_period=SERVO_STEPS * DT, actuation="ideal")
    sim.set_state(PANDA_Q)
    out = sim.run(TICKS * SERVO_STEPS * DT, osc.GoalPositionController(PANDA, "flange", 100.0, 20.0), GOAL)
    b = osc.RapierSimulator(PANDA, DT, servo_period=SERVO_STEPS * DT, actuation="ideal")
    b.set_state(PANDA_Q)
    c = osc.GoalPositionController(PANDA, "flange", 100.0, 20.0)
    for _ in range(TICKS):
        r = b.measure()
        b.step(c.torque(r["q"], r["qd"], **GOAL), steps=SERVO_STEPS)
    assert np.array_equal(sim.q, b.q)
    assert out["x"].shape == (TICKS * SERVO_STEPS + 1, 3)


def test_a_reference_function_that_raises_stops_the_run():
    sim = _sim(PANDA, PANDA_Q)

    def reference(t):
        if t > 0.01:
            raise KeyError("no reference after 10 ms")
        return GOAL

    with pytest.raises(KeyError, match="no reference"):
        sim.run(0.1, osc.GoalPositionController(PANDA, "flange", 100.0, 20.0), reference)
    assert sim.t == pytest.approx(0.012)


def test_two_rate_in_the_loop_checks_the_servo_period():
    c = osc.TwoRateController(PANDA, "flange", 100.0, 20.0, refresh_period=0.01, servo_period=0.005)
    with pytest.raises(osc.OscError, match="servo period"):
        _sim(PANDA, PANDA_Q).run(0.1, c, GOAL)
    with pytest.raises(osc.OscError, match="whole number"):
        osc.TwoRateController(PANDA, "flange", 100.0, 20.0, refresh_period=0.01, servo_period=0.003)
    # Without a refresh period the two-rate controller has no coefficients: a clear error.
    with pytest.raises(osc.OscError, match="refresh"):
        _sim(PANDA, PANDA_Q).run(0.01, osc.TwoRateController(PANDA, "flange", 100.0, 20.0), GOAL)

"""osc.Simulator: energy conservation, one step against Model.forward_dynamics, the Rust servo
loop against the same loop written in Python, determinism, bad input, the GIL released."""

import threading
import time

import numpy as np
import pytest

import osc
from interrupts import seconds_until_interrupted

PUMA_Q = np.array([0.3, -0.8, 0.5, 0.4, -0.6, 0.2])
PUMA_QD = np.array([0.5, -0.4, 0.8, -0.6, 0.7, -0.9])


def puma_sim(integrator="rk4", **kw):
    sim = osc.Simulator(osc.models.puma560(), 1e-3, integrator, actuation="ideal", **kw)
    sim.set_state(PUMA_Q, PUMA_QD)
    return sim


def test_energy_is_conserved_with_zero_torque_rk4():
    # Zero torque, no friction, no stops: T + U is a constant of the motion, so its relative
    # change over 1 s measures the integration error (RK4 at 1 ms: far below 1e-6).
    sim = puma_sim()
    e0, t0 = sim.energy, sim.kinetic_energy
    scale = max(abs(e0), t0)
    sim.run(1.0)
    assert sim.t == pytest.approx(1.0)
    drift = abs(sim.energy - e0) / scale
    assert drift < 1e-6, drift
    # ... and the arm did move (the test is not trivially satisfied by a frozen state).
    assert np.max(np.abs(sim.q - PUMA_Q)) > 0.1


def test_semi_implicit_euler_energy_error_is_larger_but_small():
    # First order: its energy error must exceed RK4's (catches swapped integrators) yet stay
    # small over 10 s.
    rk4, eul = puma_sim("rk4"), puma_sim("semi_implicit_euler")
    e0 = rk4.energy
    scale = max(abs(e0), rk4.kinetic_energy)
    rk4.run(1.0)
    run = eul.run(10.0, record_every=100)
    assert eul.integrator == "semi_implicit_euler"
    d_rk4 = abs(rk4.energy - e0) / scale
    d_eul = abs(eul.energy - e0) / scale
    assert d_eul > 10 * d_rk4
    assert d_eul < 1e-2
    assert run["q"].shape == (101, 6)


def test_symplectic_euler_energy_error_does_not_grow():
    # Symplectic Euler in (q, p = A q̇): the energy error oscillates, O(h), without growth, so
    # the worst error of the last 4 s of a 20 s run is not larger than that of the first 4 s
    # (a sampling margin of 1.5). Semi-implicit Euler, not symplectic for a
    # configuration-dependent A, grows instead.
    sim = puma_sim("symplectic_euler")
    assert sim.integrator == "symplectic_euler"
    e0 = sim.energy
    scale = max(abs(e0), sim.kinetic_energy)
    errors = []
    for _ in range(2000):
        sim.run(0.01)
        errors.append(abs(sim.energy - e0) / scale)
    worst_first, worst_last = max(errors[:400]), max(errors[-400:])
    assert 0 < worst_first < 1e-2
    assert worst_last <= 1.5 * worst_first, (worst_first, worst_last)
    assert sim.t == pytest.approx(20.0)
    assert np.max(np.abs(sim.q - PUMA_Q)) > 0.1


def test_one_euler_step_matches_forward_dynamics():
    # Semi-implicit Euler: q̇₁ = q̇₀ + h q̈(q₀, q̇₀, Γ), q₁ = q₀ + h q̇₁, with q̈ from Model.forward_dynamics.
    model = osc.models.puma560()
    sim = osc.Simulator(model, 1e-3, "semi_implicit_euler", actuation="ideal")
    sim.set_state(PUMA_Q, PUMA_QD)
    tau = np.array([10.0, -20.0, 5.0, 1.0, -0.5, 0.2])
    sim.step(tau)
    qdd = model.forward_dynamics(PUMA_Q, PUMA_QD, tau)
    qd1 = PUMA_QD + 1e-3 * qdd
    np.testing.assert_allclose(sim.qd, qd1, rtol=0, atol=1e-12)
    np.testing.assert_allclose(sim.q, PUMA_Q + 1e-3 * qd1, rtol=0, atol=1e-12)
    assert sim.t == pytest.approx(1e-3)


def test_run_records_the_series():
    sim = puma_sim()
    out = sim.run(0.2, frame="flange", record_every=10)
    assert out["t"].shape == (21,)
    assert out["q"].shape == out["qd"].shape == out["tau"].shape == (21, 6)
    assert out["x"].shape == (21, 3)
    np.testing.assert_allclose(out["q"][0], PUMA_Q)
    np.testing.assert_allclose(out["q"][-1], sim.q)
    np.testing.assert_allclose(out["x"][-1], osc.models.puma560().frame_pose(sim.q, "flange")[:3, 3], atol=1e-12)
    np.testing.assert_allclose(np.diff(out["t"]), 0.01, atol=1e-12)


def test_goal_controller_loop_in_rust_equals_the_python_loop():
    # The Rust servo loop (zero-order hold, servo every step) must reproduce, bit for bit, the
    # same loop written in Python with controller.torque and Simulator.step.
    model = osc.models.puma560()
    goal = model.frame_pose(PUMA_Q, "flange")[:3, 3] + np.array([0.1, -0.05, 0.05])
    rot = model.frame_pose(PUMA_Q, "flange")[:3, :3]

    def controller():
        return osc.GoalPositionController(model, "flange", 100.0, 20.0, v_max=0.2, omega_max=1.0)

    a = osc.Simulator(model, actuation="ideal")
    a.set_state(PUMA_Q, np.zeros(6))
    out = a.run(0.3, controller(), {"position": goal, "orientation": rot})
    b = osc.Simulator(model, actuation="ideal")
    b.set_state(PUMA_Q, np.zeros(6))
    c = controller()
    for _ in range(300):
        b.step(c.torque(b.q, b.qd, goal, rot))
    assert np.array_equal(a.q, b.q) and np.array_equal(a.qd, b.qd)
    assert out["x"].shape == (301, 3)


def test_goal_controller_reaches_the_goal_at_bounded_speed():
    model = osc.models.puma560()
    pose = model.frame_pose(PUMA_Q, "flange")
    goal = pose[:3, 3] + np.array([0.15, 0.1, -0.05])
    ctrl = osc.GoalPositionController(model, "flange", 100.0, 20.0, v_max=0.25, omega_max=1.0)
    sim = osc.Simulator(model, actuation="ideal")
    sim.set_state(PUMA_Q)
    out = sim.run(3.0, ctrl, {"position": goal, "orientation": pose[:3, :3]})
    speed = np.linalg.norm(np.diff(out["x"], axis=0), axis=1) / 1e-3
    assert speed.max() < 0.25 * 1.05
    assert speed.max() > 0.25 * 0.9  # it did cruise at V_max
    assert np.linalg.norm(out["x"][-1] - goal) < 1e-3


def test_computed_torque_loop_settles_on_the_set_point():
    model = osc.models.puma560()
    ct = osc.ComputedTorque(model, 100.0, 20.0)
    sim = osc.Simulator(model, actuation="ideal")
    sim.set_state(PUMA_Q)
    q_des = PUMA_Q + 0.2
    sim.run(2.0, ct, {"q_des": q_des})
    np.testing.assert_allclose(sim.q, q_des, atol=1e-5)


def test_determinism():
    runs = []
    for _ in range(2):
        sim = osc.Simulator(osc.models.panda(), 1e-3, "rk4")  # friction and stops on
        sim.set_state(np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.7]), np.full(7, 0.3))
        runs.append(sim.run(0.5, frame="flange"))
    for key in ("t", "q", "qd", "tau", "x"):
        assert np.array_equal(runs[0][key], runs[1][key]), key


def test_gil_is_released_during_run():
    # While a long run executes in a worker thread, the main thread must keep running Python
    # code; with the GIL held it could not execute a single iteration until the run ends.
    sim = puma_sim()
    worker = threading.Thread(target=sim.run, args=(30.0,), kwargs={"record_every": 1000})
    ticks = 0
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0)
    worker.join()
    assert sim.t == pytest.approx(30.0)
    assert ticks > 1000, ticks


@pytest.mark.parametrize(
    "call",
    [
        lambda m: osc.Simulator(m, dt=0.0),
        lambda m: osc.Simulator(m, dt=float("nan")),
        lambda m: osc.Simulator(m, integrator="leapfrog"),
        lambda m: osc.Simulator(m, integrator="euler"),  # ambiguous: two Euler methods, no alias
        lambda m: osc.Simulator(m, integrator=3),
        lambda m: osc.Simulator(m, actuation="magic"),
        lambda m: osc.Simulator(m, servo_period=1.5e-3),
        lambda m: osc.Simulator(m).set_state(np.zeros(5)),
        lambda m: osc.Simulator(m).set_state(np.zeros(6), np.full(6, np.nan)),
        lambda m: osc.Simulator(m).set_state(["a"] * 6),
        lambda m: osc.Simulator(m).set_state(np.zeros((2, 6))),
        lambda m: osc.Simulator(m).step(np.zeros(7)),
        lambda m: osc.Simulator(m).step([np.inf] * 6),
        lambda m: osc.Simulator(m).run(-1.0),
        lambda m: osc.Simulator(m).run(float("inf")),
        lambda m: osc.Simulator(m).run(0.1, frame="no_such_frame"),
        lambda m: osc.Simulator(m).run(0.1, record_every=0),
        lambda m: osc.Simulator(m).run(0.1, controller="pd"),
        lambda m: osc.Simulator(m).run(0.1, osc.ComputedTorque(m, 1.0, 1.0)),
        lambda m: osc.Simulator(m).run(0.1, osc.GoalPositionController(m, "flange", 1.0, 1.0)),
        lambda m: osc.Simulator(m).run(
            0.1, osc.GoalPositionController(osc.models.panda(), "flange", 1.0, 1.0), {"position": [0, 0, 1]}
        ),
        lambda m: osc.Simulator(m).run(0.1, osc.ComputedTorque(m, 1.0, 1.0), {"q_des": np.zeros(3)}),
        lambda m: osc.Simulator(m).run(0.1, osc.ComputedTorque(m, 1.0, 1.0), {"q_dez": np.zeros(6)}),
        lambda m: osc.Simulator(m).run(0.1, osc.ComputedTorque(m, 1.0, 1.0), {"q_des": np.zeros((50, 6))}),
        lambda m: osc.Simulator(m).run(0.1, osc.ComputedTorque(m, 1.0, 1.0), {"q_des": np.zeros(6), "qd_des": np.zeros((200, 6))}),
        lambda m: osc.Simulator(m).run(0.1, osc.ComputedTorque(m, 1.0, 1.0), lambda t: [0.0] * 6),
        lambda m: osc.Simulator(m).run(0.1, osc.ComputedTorque(m, 1.0, 1.0), "q_des"),
        lambda m: osc.Simulator(m).run(0.1, None, {"q_des": np.zeros(6)}),
        lambda m: osc.Simulator(m).run(0.1, lambda r: np.zeros(6), {"q_des": np.zeros(6)}),
        lambda m: osc.scenarios.dynamic_consistency(dt=-1.0),
        lambda m: osc.scenarios.goal_position(integrator="rk5"),
        lambda m: osc.scenarios.goal_position(model=osc.models.panda()),
        lambda m: osc.scenarios.force_control(backend="mujoco"),
        lambda m: osc.scenarios.force_control(backend=3),
    ],
)
def test_bad_input_raises(call):
    with pytest.raises(ValueError):
        call(osc.models.puma560())
    with pytest.raises(osc.OscError):
        call(osc.models.puma560())


def test_diverging_simulation_raises_and_keeps_the_state():
    sim = osc.Simulator(osc.models.puma560(), dt=1e-3, actuation="ideal")
    sim.set_state(PUMA_Q)
    with pytest.raises(osc.OscError):
        sim.step(np.full(6, 1e300), steps=100)
    assert np.all(np.isfinite(sim.q))


def test_scenario_passive_vs_decoupling():
    # §4.3.1 vs §4.3.2: without decoupling the path is not straight (configuration-dependent
    # Λ); with it the deviation is at least 10× smaller. Both reach the goal.
    r = osc.scenarios.passive_vs_decoupling()
    assert r["decoupling"]["max_path_deviation"] * 10 < r["passive"]["max_path_deviation"]
    assert r["passive"]["final_error"] < 1e-3 and r["decoupling"]["final_error"] < 1e-3
    assert r["summary"].startswith("passive_vs_decoupling")
    run = r["runs"]["decoupling"] if "decoupling" in r["runs"] else next(iter(r["runs"].values()))
    assert run["x"].shape[1] == 3 and run["q"].shape[1] == 6


def test_scenario_robustness():
    # §4.3.2: a perturbed model (±10% masses) degrades tracking; dropping μ̂ degrades it more.
    r = osc.scenarios.robustness()
    assert r["exact"]["rms_position"] < r["perturbed"]["rms_position"]
    assert r["exact"]["rms_position"] < r["exact_without_coriolis"]["rms_position"]
    assert len(r["runs"]) == 4
    assert r["csv"].splitlines()[0].startswith("t,")


@pytest.mark.parametrize("backend", ["compliant", "rapier"])
def test_scenario_force_control_on_both_plants(backend):
    # §4.4.4 on the ABA simulator's compliant plane and on rapier's rigid contact (forces read
    # back from its impulses): the normal force settles at f_d and the slide is tracked.
    r = osc.scenarios.force_control(backend=backend, desired_force=10.0)
    assert r["rms_force_error"] < 0.15, r["summary"]
    assert r["max_tangential_error"] < 5e-4, r["summary"]
    assert 0.15 < r["contact_time"] < 0.35
    run = r["runs"]["force_control"]
    sliding = run["t"] >= 1.0
    # F_contact is the force of the tool on the plane: along −z, magnitude f_d while sliding.
    np.testing.assert_allclose(-run["contact_force"][sliding, 2], 10.0, atol=0.1)
    assert r["summary"].startswith("force_control")


def _pd_with_gravity(model, q_des, kp=200.0, kv=30.0):
    """A joint PD plus gravity compensation, written in Python."""

    def controller(readings):
        q, qd = readings["q"], readings["qd"]
        return kp * (q_des - q) - kv * qd + model.gravity_torques(q)

    return controller


def test_python_callable_controller_equals_the_python_step_loop():
    # Simulator.run with a callable: the Rust loop calls f(readings) at every servo tick and
    # holds the torque (zero-order hold); the same loop written with measure()/step() in Python
    # must give the same trajectory bit for bit, here at a servo period of 2 steps.
    model = osc.models.puma560()
    q_des = PUMA_Q + np.array([0.2, -0.1, 0.15, 0.3, -0.2, 0.25])
    f = _pd_with_gravity(model, q_des)
    a = osc.Simulator(model, 1e-3, servo_period=2e-3)
    a.set_state(PUMA_Q, np.zeros(6))
    calls = []

    def counted(readings):
        calls.append(readings["t"])
        return f(readings)

    out = a.run(0.5, counted)
    b = osc.Simulator(model, 1e-3)
    b.set_state(PUMA_Q, np.zeros(6))
    for _ in range(250):
        tau = f(b.measure())
        b.step(tau, steps=2)
    assert np.array_equal(a.q, b.q) and np.array_equal(a.qd, b.qd)
    assert len(calls) == 250
    np.testing.assert_allclose(np.diff(calls), 2e-3, atol=1e-12)
    assert out["q"].shape == (501, 6)
    # The PD converges towards q_des (friction and gravity compensated by g(q)).
    assert np.abs(a.q - q_des).max() < np.abs(PUMA_Q - q_des).max()


def test_python_controller_sees_the_wrist_wrench():
    model = osc.models.panda()
    q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
    sim = osc.Simulator(model, actuation="ideal")
    sim.set_state(q0)
    sim.set_force_torque_sensor("flange")
    seen = []

    def controller(readings):
        seen.append(sorted(readings))
        return model.gravity_torques(readings["q"])

    sim.run(0.01, controller)
    assert seen and all(keys == ["q", "qd", "t", "wrench", "wrench_base", "wrench_rate"] for keys in seen)


def test_python_controller_errors_stop_the_run():
    model = osc.models.puma560()
    sim = osc.Simulator(model, actuation="ideal")
    sim.set_state(PUMA_Q)

    def failing(readings):
        if readings["t"] >= 0.05:
            raise RuntimeError("controller failed at t = %.3f" % readings["t"])
        return np.zeros(6)

    with pytest.raises(RuntimeError, match="controller failed"):
        sim.run(1.0, failing)
    assert sim.t == pytest.approx(0.05)  # the state of the last completed step
    for bad in (lambda r: np.zeros(5), lambda r: np.full(6, np.nan), lambda r: "torque"):
        with pytest.raises(osc.OscError, match="torque"):
            sim.run(0.01, bad)
    with pytest.raises(osc.OscError, match="callable"):
        sim.run(0.01, 42)


@pytest.mark.parametrize("make", [
    lambda m: osc.Simulator(m, dt=1e-3),
    lambda m: osc.RapierSimulator(m, dt=1e-3),
], ids=["Simulator", "RapierSimulator"])
def test_ctrl_c_interrupts_a_long_step_with_a_consistent_state(make):
    sim = make(osc.models.panda())
    # The step's check between GIL-free chunks raises; a bounded step count keeps a failure
    # finite.
    elapsed = seconds_until_interrupted(lambda: sim.step(None, 5_000_000))
    assert elapsed < 5.0, elapsed
    # The state is that of a completed step: t is a whole number of steps, q finite.
    steps = sim.t / 1e-3
    assert abs(steps - round(steps)) < 1e-6 and 0 < steps < 5_000_000
    assert np.all(np.isfinite(sim.q)) and np.all(np.isfinite(sim.qd))
    sim.step(None, 10)  # and the simulator keeps working


@pytest.mark.parametrize("controller", ["none", "decoupling", "pid"])
def test_ctrl_c_interrupts_a_long_run_with_a_built_in_controller(controller):
    model = osc.models.panda()
    sim = osc.Simulator(model, dt=1e-3)
    q0 = sim.q.copy()
    if controller == "none":
        args = ()
    elif controller == "decoupling":
        args = (osc.DynamicDecoupling(model, "flange"), dict(f_star=np.zeros(6)))
    else:
        args = (osc.JointPid(np.full(7, 50.0), np.zeros(7), np.full(7, 5.0)), dict(q_des=q0))

    # The GIL-free run checks for signals every 256 servo ticks.
    elapsed = seconds_until_interrupted(lambda: sim.run(1e5, *args, record_every=1000))
    assert elapsed < 5.0, elapsed
    steps = sim.t / 1e-3
    assert abs(steps - round(steps)) < 1e-6 and 0 < steps < 1e8
    assert np.all(np.isfinite(sim.q))
    sim.step(None, 10)  # and the simulator keeps working

"""Timing of the osc Python bindings (a benchmark script, not a test).

Run after ``pip install ./crates/osc-py``::

    python benches/python_bench.py            # full run (about a minute)
    python benches/python_bench.py --quick    # fewer repetitions

Protocol (as in benches/kinematics_dynamics.rs and Pinocchio's): 1000 fixed random states per
robot (seeded; q uniform in [-π, π], q̇ and q̈/τ uniform in [-1, 1]), cycled through; every pass
over the 1000 states is timed with ``time.perf_counter`` and the table gives the median over
the passes of the time per call, in µs. The times include the Python loop that feeds the
states (its cost alone is printed as "empty loop"). Arrays are float64 numpy arrays; the
``out=`` column writes into preallocated arrays instead of returning new ones.

Reference: the issue's figures for Pinocchio's Python bindings on this machine class (UR5:
RNEA 2.3 µs, CRBA 2.0 µs, ABA 3.8 µs, frame Jacobian 1.7 µs; an operational-space step composed
from them with numpy about 52 µs). Targets: each simple call at most half of Pinocchio's time,
and a single-call operational-space control step under 5 µs on the Panda.
"""

import argparse
import statistics
import sys
import time

import numpy as np

import osc

PINOCCHIO_UR5 = {"rnea": 2.3, "crba": 2.0, "aba": 3.8, "jacobian": 1.7}


def states(model, count=1000, seed=42):
    rng = np.random.default_rng(seed)
    n = model.dof
    return [
        (rng.uniform(-np.pi, np.pi, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n))
        for _ in range(count)
    ]


def time_per_call(call, data, passes):
    """Median over `passes` passes of the time per call (µs); `call(state)` is timed over
    every state of `data` in each pass."""
    for s in data[:50]:  # warm up
        call(s)
    samples = []
    for _ in range(passes):
        t0 = time.perf_counter()
        for s in data:
            call(s)
        samples.append((time.perf_counter() - t0) / len(data) * 1e6)
    return statistics.median(samples)


def numpy_osc_step(m, frame, q, qd, x_d, r_d, q0, kp=100.0, kv=20.0):
    """The same control step composed in Python from the single calls and numpy (what one
    would write on top of a dynamics library without an operational-space layer)."""
    a = m.mass_matrix(q)
    h = m.nonlinear_effects(q, qd)
    g = m.gravity_torques(q)
    t = m.frame_pose(q, frame)
    j = m.jacobian(q, frame)
    jdqd = m.jacobian_dot_qdot(q, qd, frame)
    a_inv_jt = np.linalg.solve(a, j.T)
    lam = np.linalg.inv(j @ a_inv_jt)
    jbar = a_inv_jt @ lam
    mu = jbar.T @ (h - g) - lam @ jdqd
    p = jbar.T @ g
    v = j @ qd
    dphi = osc.rotation_vector(t[:3, :3] @ r_d.T)
    f_star = -kp * np.r_[t[:3, 3] - x_d, dphi] - kv * v
    f = lam @ f_star + mu + p
    gamma0 = a @ (-kp * (q - q0) - kv * qd)
    return j.T @ f + gamma0 - j.T @ (jbar.T @ gamma0)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer passes")
    args = parser.parse_args()
    passes = 7 if args.quick else 31

    rows = []

    def add(call_name, robot, fn, data, out_fn=None, reference=None, target=None):
        t = time_per_call(fn, data, passes)
        t_out = time_per_call(out_fn, data, passes) if out_fn else None
        rows.append((call_name, robot, t, t_out, reference, target))

    empty = states(osc.models.ur5())
    rows.append(("empty loop", "-", time_per_call(lambda s: None, empty, passes), None, None, None))

    for robot, frame in (("ur5", "tool0"), ("panda", "flange"), ("puma560", "flange")):
        m = osc.models.load(robot)
        data = states(m)
        n = m.dof
        o_n, o_nn, o_6n = np.empty(n), np.empty((n, n)), np.empty((6, n))
        pin = PINOCCHIO_UR5 if robot == "ur5" else {}

        def target(key):
            return pin[key] / 2 if key in pin else None

        add("inverse_dynamics (RNEA)", robot, lambda s: m.inverse_dynamics(s[0], s[1], s[2]), data,
            lambda s: m.inverse_dynamics(s[0], s[1], s[2], out=o_n), pin.get("rnea"), target("rnea"))
        add("nonlinear_effects (RNEA, q̈ = 0)", robot, lambda s: m.nonlinear_effects(s[0], s[1]), data,
            lambda s: m.nonlinear_effects(s[0], s[1], out=o_n))
        add("mass_matrix (CRBA)", robot, lambda s: m.mass_matrix(s[0]), data,
            lambda s: m.mass_matrix(s[0], out=o_nn), pin.get("crba"), target("crba"))
        add("forward_dynamics (ABA)", robot, lambda s: m.forward_dynamics(s[0], s[1], s[2]), data,
            lambda s: m.forward_dynamics(s[0], s[1], s[2], out=o_n), pin.get("aba"), target("aba"))
        add("jacobian (frame, 6 × n)", robot, lambda s: m.jacobian(s[0], frame), data,
            lambda s: m.jacobian(s[0], frame, out=o_6n), pin.get("jacobian"), target("jacobian"))
        add("gravity_torques", robot, lambda s: m.gravity_torques(s[0]), data, lambda s: m.gravity_torques(s[0], out=o_n))
        add("task_inertia (Λ0)", robot, lambda s: m.task_inertia(s[0], frame), data,
            lambda s: m.task_inertia(s[0], frame, out=np.empty((6, 6))))

        # one full operational-space control step: pose tracking + null-space posture
        t0 = m.frame_pose(np.zeros(n), frame)
        x_d, r_d = t0[:3, 3], t0[:3, :3]
        q0 = np.zeros(n)
        tracking = osc.TrajectoryTracking(m, frame, 100.0, 20.0, orientation_error="exact")
        tracking.set_posture(q0, 100.0, 20.0)
        tau = np.empty(n)
        step_target = 5.0 if robot == "panda" else None
        add("OSC step: TrajectoryTracking.torque", robot,
            lambda s: tracking.torque(s[0], s[1], x_d, orientation=r_d), data,
            lambda s: tracking.torque(s[0], s[1], x_d, orientation=r_d, out=tau), None, step_target)
        decoupling = osc.DynamicDecoupling(m, frame)
        f_star = np.zeros(6)
        add("OSC step: DynamicDecoupling.torque", robot,
            lambda s: decoupling.torque(s[0], s[1], f_star), data,
            lambda s: decoupling.torque(s[0], s[1], f_star, out=tau), None, step_target)
        add("OSC step composed with numpy", robot,
            lambda s: numpy_osc_step(m, frame, s[0], s[1], x_d, r_d, q0), data[:200],
            None, 52.0 if robot == "ur5" else None, None)

    header = ("call", "robot", "osc µs", "out= µs", "Pinocchio µs", "target µs", "")
    lines = [header]
    for name, robot, t, t_out, ref, tgt in rows:
        ok = "" if tgt is None else ("ok" if min(t, t_out or t) <= tgt else "MISSED")
        lines.append((
            name, robot, f"{t:.2f}", "" if t_out is None else f"{t_out:.2f}",
            "" if ref is None else f"{ref:.1f}", "" if tgt is None else f"{tgt:.2f}", ok,
        ))
    widths = [max(len(r[i]) for r in lines) for i in range(len(header))]
    print(f"osc {osc.__version__}, numpy {np.__version__}, Python {sys.version.split()[0]}; "
          f"median of {passes} passes over 1000 states")
    print("| " + " | ".join(h.ljust(w) for h, w in zip(header, widths)) + " |")
    print("|" + "|".join("-" * (w + 2) for w in widths) + "|")
    for r in lines[1:]:
        print("| " + " | ".join(c.ljust(w) for c, w in zip(r, widths)) + " |")


if __name__ == "__main__":
    main()

"""A Model shared by Python threads: every call is bit-for-bit the serial result (each running
call has a workspace of its own, also while another call has released the GIL), and the long
calls release the GIL so that other threads make progress meanwhile."""

import sys
import threading
import time

import numpy as np
import pytest

import osc

#: The degrees of freedom from which the O(n²)–O(n³) calls release the GIL (model.rs).
LARGE_MODEL_DOF = 24


def random_chain(n, seed=0):
    """A serial chain of n revolute joints with random modified-DH geometry and inertias."""
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(n):
        rows.append(
            dict(
                alpha=rng.uniform(-np.pi, np.pi),
                a=rng.uniform(0.02, 0.2),
                d=rng.uniform(0.0, 0.1),
                theta=rng.uniform(-np.pi, np.pi),
                mass=rng.uniform(0.5, 2.0),
                com=rng.uniform(-0.05, 0.05, 3),
                inertia=[0.01, 0.012, 0.008, 0.0, 0.0, 0.0],
            )
        )
    return osc.Model.from_dh(rows, name=f"chain{n}")


def states(model, count, seed=1):
    rng = np.random.default_rng(seed)
    n = model.dof
    return [(rng.uniform(-np.pi, np.pi, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)) for _ in range(count)]


def mixed_calls(model, frame, with_long_calls):
    """(name, f(state)) for a mix of calls; the long ones (GIL released) only if asked."""
    calls = [
        ("mass_matrix", lambda s: model.mass_matrix(s[0])),
        ("jacobian", lambda s: model.jacobian(s[0], frame)),
        ("task_inertia", lambda s: model.task_inertia(s[0], frame)),
        ("forward_dynamics", lambda s: model.forward_dynamics(s[0], s[1], s[2])),
    ]
    if with_long_calls:
        calls += [
            ("task_bias", lambda s: model.task_bias(s[0], s[1], frame)),
            ("null_space_projector", lambda s: model.null_space_projector(s[0], frame, task="position")),
            ("mass_matrix_inverse", lambda s: model.mass_matrix_inverse(s[0])),
        ]
    return calls


def as_bytes(result):
    """The exact bits of a result (an array or a tuple of arrays)."""
    if isinstance(result, tuple):
        return b"".join(as_bytes(r) for r in result)
    return np.ascontiguousarray(result).tobytes()


def run_shared(model, frame, calls_per_thread, with_long_calls, threads=4):
    """Runs the same call sequences serially and then from `threads` threads at once on one
    shared model; returns (serial, threaded) results as bytes, per thread."""
    data = states(model, 64)
    calls = mixed_calls(model, frame, with_long_calls)

    def sequence(t):
        # thread t walks the states and the calls with its own offsets, so that at any time
        # the threads run different calls on different states
        return [(calls[(k + t) % len(calls)][1], data[(3 * k + 7 * t) % len(data)]) for k in range(calls_per_thread)]

    sequences = [sequence(t) for t in range(threads)]
    serial = [[as_bytes(f(s)) for f, s in seq] for seq in sequences]
    threaded = [None] * threads
    errors = []
    barrier = threading.Barrier(threads)

    def worker(t):
        try:
            barrier.wait()
            threaded[t] = [as_bytes(f(s)) for f, s in sequences[t]]
        except BaseException as e:  # noqa: BLE001 - reported below
            errors.append(e)

    workers = [threading.Thread(target=worker, args=(t,)) for t in range(threads)]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    assert not errors, errors
    return serial, threaded


@pytest.fixture
def fast_switching():
    """Switch threads as often as CPython allows (interleaves the threads' calls finely)."""
    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        yield
    finally:
        sys.setswitchinterval(old)


def test_shared_model_bit_identical_to_serial(fast_switching):
    """12 000 calls from 4 threads on one Panda model (calls that hold the GIL)."""
    serial, threaded = run_shared(osc.models.panda(), "flange", 3000, with_long_calls=False)
    for t in range(4):
        assert threaded[t] == serial[t], f"thread {t} differs from the serial results"


def test_shared_large_model_bit_identical_to_serial(fast_switching):
    """A large model, whose operational-space calls and A⁻¹ release the GIL: calls of several
    threads then really run at the same time on the same model (each in its own
    workspace)."""
    model = random_chain(LARGE_MODEL_DOF + 6, seed=3)
    serial, threaded = run_shared(model, f"link{model.dof}", 300, with_long_calls=True)
    for t in range(4):
        assert threaded[t] == serial[t], f"thread {t} differs from the serial results"


# --------------------------------------------------------------------------- GIL release


class Ticker:
    """A thread that records a timestamp, then sleeps 0.5 ms (without the GIL), until stopped.
    Between two timestamps taken by the main thread, a tick can only fall if the main thread
    released the GIL in between: the switch interval is set far longer than any measurement,
    so CPython never takes the GIL away from a running thread."""

    def __enter__(self):
        if hasattr(sys, "_is_gil_enabled") and not sys._is_gil_enabled():
            pytest.skip("free-threaded Python: there is no GIL to release")
        self.times = []
        self.stop = threading.Event()
        self.old_interval = sys.getswitchinterval()
        sys.setswitchinterval(100.0)
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()
        while not self.times:  # running before any measurement
            time.sleep(0.001)
        return self

    def _run(self):
        while not self.stop.is_set():
            self.times.append(time.perf_counter())
            time.sleep(0.0005)

    def ticks_during(self, work, min_duration=0.3):
        """Repeats `work()` for at least `min_duration` s; returns (ticks that fell inside,
        elapsed s, repetitions)."""
        t0 = time.perf_counter()
        repetitions = 0
        while True:
            work()
            repetitions += 1
            t1 = time.perf_counter()
            if t1 - t0 >= min_duration:
                break
        inside = sum(1 for t in list(self.times) if t0 < t < t1)
        return inside, t1 - t0, repetitions

    def __exit__(self, *exc):
        sys.setswitchinterval(self.old_interval)
        self.stop.set()
        self.thread.join()


def unreachable_ik(model, frame, iterations):
    """Inverse kinematics towards a target far out of reach: runs all its iterations."""
    target = np.eye(4)
    target[:3, 3] = [100.0, 0.0, 0.0]
    q0 = np.full(model.dof, 0.1)

    def work():
        with pytest.raises(osc.OscError, match="converge"):
            model.inverse_kinematics(frame, target, q0, max_iterations=iterations, damping=0.1)

    return work


def test_long_calls_let_other_threads_run():
    big = random_chain(60, seed=5)
    large = random_chain(LARGE_MODEL_DOF + 6, seed=6)
    panda = osc.models.panda()
    qb, qdb = np.full(big.dof, 0.2), np.full(big.dof, 0.1)
    ql = np.full(large.dof, 0.3)
    qp = np.full(7, 0.3)
    releasing = {
        "inverse_kinematics": unreachable_ik(big, "link60", 2000),
        "mass_matrix_derivatives": lambda: big.mass_matrix_derivatives(qb),
        "christoffel_symbols": lambda: big.christoffel_symbols(qb),
        "coriolis_matrix": lambda: big.coriolis_matrix(qb, qdb),
        "task_inertia (large model)": lambda: large.task_inertia(ql, f"link{large.dof}"),
        "operational_dynamics (large model)": lambda: large.operational_dynamics(ql, ql, f"link{large.dof}"),
        "mass_matrix_inverse (large model)": lambda: large.mass_matrix_inverse(ql),
    }
    # Controls, which hold the GIL: short calls, and a long C loop of the interpreter itself.
    # They show that the measurement can fail.
    holding = {
        "task_inertia (Panda)": lambda: panda.task_inertia(qp, "flange"),
        "mass_matrix (large model)": lambda: large.mass_matrix(ql),
        "sum(range(...))": lambda: sum(range(200_000)),
    }
    report = {}
    with Ticker() as ticker:
        for name, work in holding.items():
            report[name] = ticker.ticks_during(work)
        for name, work in releasing.items():
            report[name] = ticker.ticks_during(work)
    for name in holding:
        assert report[name][0] == 0, (name, report[name])
    for name in releasing:
        assert report[name][0] > 0, (name, report[name])


def test_released_gil_never_shares_a_workspace():
    """While one thread is inside long calls without the GIL, the main thread keeps calling
    the same model: its calls get workspaces of their own and give the serial results; the
    long calls' results are unchanged too."""
    model = random_chain(40, seed=7)
    frame = f"link{model.dof}"
    data = states(model, 16)

    def short_calls(s):
        return (as_bytes(model.jacobian(s[0], frame)), as_bytes(model.mass_matrix(s[0])), as_bytes(model.task_inertia(s[0], frame)))

    expected = [short_calls(s) for s in data]
    q = data[0][0]
    symbols = as_bytes(model.christoffel_symbols(q))
    started, enough, done = threading.Event(), threading.Event(), threading.Event()
    long_results = []
    errors = []

    def long_calls():
        try:
            deadline = time.monotonic() + 30.0
            started.set()
            while not enough.is_set() and time.monotonic() < deadline:
                long_results.append(as_bytes(model.christoffel_symbols(q)))
        except BaseException as e:  # noqa: BLE001 - reported below
            errors.append(e)
        finally:
            done.set()

    worker = threading.Thread(target=long_calls)
    worker.start()
    started.wait()
    overlapped = 0
    while not done.is_set():
        k = overlapped % len(data)
        assert short_calls(data[k]) == expected[k]
        overlapped += 1
        if overlapped >= 200:
            enough.set()
    worker.join()
    assert not errors, errors
    assert overlapped >= 200  # calls ran while the long calls were in progress
    assert long_results and all(r == symbols for r in long_results)

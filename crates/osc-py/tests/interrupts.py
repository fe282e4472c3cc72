"""Ctrl-C in the tests: SIGALRM with a handler that raises KeyboardInterrupt.

The C-level handler trips Python's signal flag while a call runs without the GIL, and the
call's periodic signal check raises. (`_thread.interrupt_main` simulates SIGINT, which does
nothing in a process started in the background with SIGINT ignored — as `nohup … &` does.)
"""

import signal
import time

import pytest


def seconds_until_interrupted(call, after=0.3):
    """Runs `call()` with an alarm `after` s in; asserts that it raised KeyboardInterrupt and
    returns how long it took. The caller bounds the work of `call` so a failure stays finite."""

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGALRM, interrupt)
    try:
        signal.setitimer(signal.ITIMER_REAL, after)
        t0 = time.perf_counter()
        with pytest.raises(KeyboardInterrupt):
            call()
        return time.perf_counter() - t0
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)

"""The GIL is released during runs: Python code runs to its end while a run is inside.

A thread starts a long run and flags when it is done; meanwhile the main thread counts
to `COUNT` in Python. With the GIL held, the main thread could count only between the
run's Python lines: one switch interval (5 ms) at most before the run's thread takes the
GIL back and flags `done`, far less than the count takes, so `done` would be set before
the count ends. Released, the count (about 27 ms here) ends long before the run (0.9 s
for the simulation, 0.28 s for the estimator).
The test compares the order of two events, not durations.
"""

import threading
import time

import numpy as np

import nswrist

# Python increments the main thread makes while the run is inside: about five switch
# intervals of work.
COUNT = 500_000


def main_thread_counts_inside(task):
    entered, done = threading.Event(), threading.Event()

    def run():
        entered.set()
        task()
        done.set()

    t = threading.Thread(target=run)
    t.start()
    entered.wait()
    # Give the run's thread the GIL so that it enters the call (sleep releases it).
    time.sleep(0.05)
    n = 0
    for _ in range(COUNT):
        n += 1
    inside = not done.is_set()
    t.join()
    return inside


def test_python_runs_during_a_simulation():
    assert main_thread_counts_inside(lambda: nswrist.simulate("paper-smc", duration=2400.0))


def test_python_runs_during_an_estimator_track():
    readings = np.tile(nswrist.ik([0.0, 0.0, 0.0]), (3_000_000, 1))
    assert main_thread_counts_inside(lambda: nswrist.Estimator([0.0, 0.0, 0.0]).track(readings))

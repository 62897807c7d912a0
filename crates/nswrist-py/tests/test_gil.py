"""The GIL is released during runs: two runs in two threads overlap in time."""

import threading
import time

import numpy as np

import nswrist


def overlap_of(task):
    barrier = threading.Barrier(2)
    spans = [None, None]

    def work(k):
        barrier.wait()
        start = time.perf_counter()
        task()
        spans[k] = (start, time.perf_counter())

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    (s0, e0), (s1, e1) = spans
    shorter = min(e0 - s0, e1 - s1)
    return (min(e0, e1) - max(s0, s1)) / shorter


def test_two_simulations_overlap():
    # With the GIL held, the second call could only start once the first returned:
    # overlap <= 0. Released, both are inside the run together, even on one core.
    overlap = overlap_of(lambda: nswrist.simulate("paper-smc", duration=40.0))
    assert overlap > 0.5, overlap


def test_python_thread_runs_during_a_run():
    ticks = [0]
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks[0] += 1

    t = threading.Thread(target=ticker)
    t.start()
    try:
        time.sleep(0.01)
        before = ticks[0]
        nswrist.Estimator([0.0, 0.0, 0.0]).track(np.tile(nswrist.ik([0.0, 0.0, 0.0]), (300_000, 1)))
        nswrist.simulate("paper-smc", duration=20.0)
        during = ticks[0] - before
    finally:
        stop.set()
        t.join()
    assert during > 1000, during

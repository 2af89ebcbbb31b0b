"""The interpreter lock is released while the library integrates: two threads calling
poincare at once get the same numbers as one call alone, and another Python thread runs
while a call is inside the library."""
import threading
import time

import numpy as np

import humpdyn

# long enough (a few tenths of a second) that a thread switch inside it is certain
LONG = dict(speed=58.6, transient=8000, record=20, threads=1)


def test_concurrent_calls_agree():
    alone = humpdyn.poincare(**LONG)
    results = [None, None]

    def work(i):
        results[i] = humpdyn.poincare(**LONG)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        assert list(r) == list(alone)
        for name in alone:
            assert np.array_equal(r[name], alone[name]), name


def test_other_thread_runs_during_a_call():
    span = {}
    ticks = []
    stop = threading.Event()

    def integrate():
        span["start"] = time.perf_counter()
        humpdyn.poincare(**LONG)
        span["end"] = time.perf_counter()
        stop.set()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    worker = threading.Thread(target=integrate)
    counter.start()
    worker.start()
    worker.join()
    counter.join()
    duration = span["end"] - span["start"]
    assert duration > 0.05, "the call is too short to tell"
    # ticks in the middle half of the call: impossible if the call held the lock
    lo, hi = span["start"] + duration / 4, span["end"] - duration / 4
    inside = [t for t in ticks if lo <= t <= hi]
    assert len(inside) >= 5, (len(inside), duration)

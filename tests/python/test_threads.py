"""biobiped.simulate from several Python threads at once (issue 10): every run equals its own
serial run bit for bit: time series, metrics, set-points and final state.

The C run releases the GIL and keeps no global state, so runs of different configurations
(experiments 3 and 4, and variants with other gains and stiffnesses) may overlap in any order;
one thread also runs with a Python progress callback, which takes the GIL back during the run.
"""
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import biobiped as bb

# s: short runs (5-7 hops); the run with the progress callback calls it at least once, at
# its end, however fast it is
DURATION = 3.0
RATE = 500.0     # Hz of time series
ROUNDS = 3


def configs():
    """Short runs of experiments 3 and 4 and variants, by name."""
    c3, c4 = bb.experiment(3), bb.experiment(4)
    c3_kd = bb.experiment(3)
    c3_kd.kd[:, 1] = 10.0
    c4_gas = bb.experiment(4)
    c4_gas.legs[0].gas = c4_gas.legs[0].gas.replace(k=12000.0)
    c4_gas.legs[1].gas = c4_gas.legs[1].gas.replace(k=12000.0)
    return {"exp3": c3, "exp4": c4, "exp3-kd": c3_kd, "exp4-gas": c4_gas}


def run(cfg, progress=False):
    return bb.simulate(cfg, DURATION, rate=RATE, progress=progress)


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def assert_same(a, b, label):
    """Two runs agree bit for bit in everything they computed (not in their wall time)."""
    assert np.array_equal(bits(a.t), bits(b.t)), label
    assert a.series.keys() == b.series.keys()
    for k in a.series:
        assert np.array_equal(bits(a.series[k]), bits(b.series[k])), (label, k)
    assert a.metrics.keys() == b.metrics.keys()
    for k in a.metrics:
        assert np.array_equal(bits(a.metrics[k]), bits(b.metrics[k])), (label, k)
    for k in a.setpoints:
        assert np.array_equal(np.asarray(a.setpoints[k]), np.asarray(b.setpoints[k])), (label, k)
    assert np.array_equal(bits(a.x_end), bits(b.x_end)), label


def test_simulate_from_threads_equals_serial_runs():
    cfgs = configs()
    serial = {name: run(cfg) for name, cfg in cfgs.items()}
    # The runs differ from each other, so a mix-up between threads would show.
    assert serial["exp3"].energy["leg"] != serial["exp3-kd"].energy["leg"]
    assert serial["exp4"].energy["leg"] != serial["exp4-gas"].energy["leg"]
    jobs = [name for name in cfgs for _ in range(2)]      # 8 runs, two of each
    calls, overlapped = [], 0

    def callback(t, t_end):
        calls.append(t)
        return False

    for _ in range(ROUNDS):
        barrier = threading.Barrier(len(jobs))
        spans = []

        def job(i, name):
            barrier.wait()        # start together
            t0 = time.perf_counter()
            r = run(cfgs[name], progress=callback if i == 0 else False)
            spans.append((t0, time.perf_counter()))
            return name, r

        with ThreadPoolExecutor(max_workers=len(jobs)) as pool:
            results = list(pool.map(lambda a: job(*a), enumerate(jobs)))
        for name, r in results:
            assert_same(r, serial[name], name)
        # Pairs of runs that overlapped in time (the test means nothing without them).
        overlapped += sum(1 for i, (s1, e1) in enumerate(spans) for s2, e2 in spans[i + 1:]
                          if s1 < e2 and s2 < e1)
    print(f"{overlapped} overlapping pairs of runs in {ROUNDS} rounds of {len(jobs)}")
    assert overlapped > 0
    assert calls and all(0 <= t <= DURATION for t in calls)


def test_configs_are_not_changed_by_concurrent_runs():
    """A configuration shared by several threads is only read."""
    cfg = bb.experiment(3)
    before = {name: np.array(getattr(cfg, name), copy=True) for name in bb.sim.FIELDS}
    with ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(lambda _: run(cfg), range(4)))
    for r in results[1:]:
        assert_same(r, results[0], "shared config")
    for name in bb.sim.FIELDS:
        assert np.array_equal(np.asarray(getattr(cfg, name)), before[name]), name

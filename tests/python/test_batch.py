"""Batches and sweeps (issue 12): simulate_many and sweep_hop give the same numbers bit for bit
whatever runs them (C threads, a thread or process pool, a Dask LocalCluster), failures stay
in their slots, checkpoints resume without recomputing, and the core never imports Dask.
Runs are short (1 s) so that the file stays fast; identities, not today's energies, are
asserted."""
import copy
import os
import pickle
import signal
import subprocess
import sys
import textwrap
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

import biobiped
from biobiped import batch

DUR = 1.0


def gas_config(k, attach_x=None):
    c = biobiped.experiment(4)
    for leg in c.legs:
        leg.gas = leg.gas.replace(k=k)
        if attach_x is not None:
            leg.gas = leg.gas.replace(attach=(attach_x, leg.gas.attach[1]))
    return c


@pytest.fixture(scope="module")
def configs():
    out = [gas_config(k) for k in (2000.0, 8000.0, 20000.0, 32000.0)]
    diverging = biobiped.experiment(4)
    diverging.max_speed = 2.0            # accepted, but the run fails at once (step size)
    impossible = gas_config(8000.0)
    impossible.trunk_mass = -1.0         # refused when the model is set up
    return out[:2] + [diverging] + out[2:3] + [impossible] + out[3:]


def same(a, b):
    """Two slots are the same: results with equal metrics, series and final state, or errors
    with the same message and code."""
    if isinstance(a, biobiped.SimulationError):
        return (isinstance(b, biobiped.SimulationError) and str(a) == str(b) and
                a.code == b.code and (a.result is None) == (b.result is None))
    if not isinstance(b, biobiped.SimResult):
        return False
    if set(a.metrics) != set(b.metrics) or not np.array_equal(a.t, b.t):
        return False
    for k in a.metrics:
        if not np.array_equal(np.asarray(a.metrics[k]), np.asarray(b.metrics[k])):
            return False
    return (all(np.array_equal(a.series[k], b.series[k]) for k in a.series) and
            np.array_equal(a.x_end, b.x_end))


@pytest.fixture(scope="module")
def reference(configs):
    return biobiped.simulate_many(configs, DUR, rate=100.0, threads=1, progress=False)


def test_slots_hold_results_and_errors(configs, reference):
    kinds = [type(r).__name__ for r in reference]
    assert kinds == ["SimResult", "SimResult", "SimulationError", "SimResult",
                     "SimulationError", "SimResult"]
    run_error, setup_error = reference[2], reference[4]
    assert run_error.code == "BB_ERR_STEPSIZE" and run_error.result is not None
    assert setup_error.code == "BB_ERR_INVALID" and setup_error.result is None
    assert "trunk_mass" in str(setup_error) and isinstance(setup_error.__cause__, ValueError)
    # Each slot is simulate()'s own run of that config, bit for bit.
    for c, r in zip(configs, reference):
        if isinstance(r, biobiped.SimResult):
            assert same(r, biobiped.simulate(c, DUR, rate=100.0, progress=False))
    with pytest.raises(biobiped.SimulationError) as e:
        biobiped.simulate(configs[2], DUR, rate=100.0, progress=False)
    assert str(e.value) == str(run_error)
    # The designs differ, so a batch that mixed up its slots would be caught.
    assert reference[0].energy["leg"] != reference[1].energy["leg"]


@pytest.mark.parametrize("how", ["threads=2", "threads=6", "thread-pool", "process-pool"])
def test_bit_identical_whatever_runs_it(configs, reference, how):
    if how.startswith("threads="):
        got = biobiped.simulate_many(configs, DUR, rate=100.0, threads=int(how[8:]),
                                     progress=False)
    else:
        pool = ThreadPoolExecutor(3) if how == "thread-pool" else ProcessPoolExecutor(2)
        with pool:
            got = biobiped.simulate_many(configs, DUR, rate=100.0, executor=pool, chunk=2,
                                         progress=False)
    assert len(got) == len(reference)
    for a, b in zip(got, reference):
        assert same(a, b)


def test_pickling():
    c = gas_config(5000.0)
    c.kd[:, 1] = 3.0
    c2 = pickle.loads(pickle.dumps(c))
    assert c2.legs[0].gas == c.legs[0].gas and np.array_equal(c2.kd, c.kd)
    assert c2.experiment == 4 and c2.fields().keys() == c.fields().keys()
    far = biobiped.experiment(3, ap_numbering="far-first")
    for twin in (pickle.loads(pickle.dumps(far)), copy.deepcopy(far)):
        assert twin.ap_numbering == "far-first" and twin.legs[0].pl == far.legs[0].pl
    r = biobiped.simulate(c, 0.5, rate=50.0, progress=False)
    assert same(pickle.loads(pickle.dumps(r)), r)
    e = pickle.loads(pickle.dumps(biobiped.SimulationError("m", "BB_ERR_DIVERGED", r)))
    assert str(e) == "m" and e.code == "BB_ERR_DIVERGED" and same(e.result, r)


def test_refusals(configs):
    with pytest.raises(TypeError, match=r"configs\[1\]"):
        biobiped.simulate_many([configs[0], 3], DUR)
    with pytest.raises(ValueError, match="threads"):
        biobiped.simulate_many(configs, DUR, threads=0)
    with pytest.raises(ValueError, match="duration"):
        biobiped.simulate_many(configs, -1.0)
    with pytest.raises(ValueError, match="chunk"):
        biobiped.simulate_many(configs, DUR, executor=ThreadPoolExecutor(1), chunk=0)
    with pytest.raises(TypeError, match="executor"):
        biobiped.simulate_many(configs, DUR, executor=object())
    assert biobiped.simulate_many([], DUR) == []
    with pytest.raises(ValueError, match="gas.kk"):
        biobiped.sweep_hop(4, {"gas.kk": [1.0]}, duration=DUR)
    with pytest.raises(ValueError, match="does not attach gas"):
        biobiped.sweep_hop(3, {"gas.k": [1.0]}, duration=DUR)
    with pytest.raises(ValueError, match="metrics"):
        biobiped.sweep_hop(4, {"gas.k": [1e3]}, metrics=("energy",), duration=DUR)
    with pytest.raises(ValueError, match=r"grid\['kp'\]"):
        biobiped.sweep_hop(4, {"kp": [1.0]}, duration=DUR)
    with pytest.raises(ValueError, match=r"grid\['gas.k'\]"):
        biobiped.sweep_hop(4, {"gas.k": []}, duration=DUR)


GRID = {"gas.k": [2000.0, 8000.0, 32000.0], "gas.attach_x": [-0.05, -0.03, 0.3]}


@pytest.fixture(scope="module")
def sweep():
    return biobiped.sweep_hop(4, GRID, duration=DUR, threads=2, chunk=2, progress=False)


def test_sweep_labelled_and_equal_to_single_runs(sweep):
    assert sweep.names == ("gas.k", "gas.attach_x") and sweep.shape == (3, 3)
    assert [a.unit for a in sweep.axes] == ["N/m", "m"]
    assert set(sweep.metrics) == set(batch.DEFAULT_METRICS)
    e = sweep["energy.leg"]
    assert e.unit == "J" and e.names == sweep.names and e.shape == (3, 3)
    # attach_x = 0.3 m cannot be set up: failed, with its message, NaN everywhere.
    assert sweep.failed[:, 2].all() and not sweep.failed[:, :2].any()
    assert all("zero length" in m for m in sweep.messages[:, 2])
    assert all(m == "" for m in sweep.messages[:, :2].ravel())
    assert np.isnan(e.values[:, 2]).all() and (sweep.flights[:, 2] == -1).all()
    # Every point is simulate() of that design, bit for bit.
    for i, k in enumerate(GRID["gas.k"]):
        for j, x in enumerate(GRID["gas.attach_x"][:2]):
            r = biobiped.simulate(gas_config(k, x), DUR, rate=0.0, progress=False)
            assert e.values[i, j] == r.energy["leg"]
            assert sweep["duty_factor"].values[i, j] == r.duty_factor
            assert sweep["ground_clearance"].values[i, j] == r.ground_clearance
            assert sweep["max_voltage"].values[i, j] == r.max_voltage
            assert sweep.flights[i, j] == r.metrics["nflights"]
    assert sweep.hopping.shape == (3, 3) and not sweep.hopping[:, 2].any()


def test_sweep_same_whatever_runs_it(sweep, tmp_path):
    with ProcessPoolExecutor(2) as pool:
        other = biobiped.sweep_hop(4, GRID, duration=DUR, executor=pool, chunk=4,
                                   progress=False)
    serial = biobiped.sweep_hop(4, GRID, duration=DUR, threads=1, progress=False)
    for s in (other, serial):
        for m in sweep.metrics:
            np.testing.assert_array_equal(s[m].values, sweep[m].values)
        np.testing.assert_array_equal(s.failed, sweep.failed)
        np.testing.assert_array_equal(s.flights, sweep.flights)
    # Files: the .npz loads back the same; the CSV has one row per run.
    sweep.to_npz(tmp_path / "s.npz")
    back = batch.load_sweep(tmp_path / "s.npz")
    for m in sweep.metrics:
        np.testing.assert_array_equal(back[m].values, sweep[m].values)
        assert back[m].unit == sweep[m].unit
    assert back.names == sweep.names and (back.messages == sweep.messages).all()
    sweep.to_csv(tmp_path / "s.csv")
    rows = (tmp_path / "s.csv").read_text().splitlines()
    assert len(rows) == 10 and rows[0].startswith("gas.k [N/m],gas.attach_x [m],energy.leg [J]")


class CountingExecutor(ThreadPoolExecutor):
    """Counts the runs it is given."""

    def __init__(self):
        super().__init__(2)
        self.runs = 0

    def submit(self, fn, *args, **kwargs):
        self.runs += len(args[2])
        return super().submit(fn, *args, **kwargs)


KILLED_SWEEP = textwrap.dedent("""
    import sys, time
    from concurrent.futures import ThreadPoolExecutor
    import biobiped

    class Slow(ThreadPoolExecutor):
        # Every chunk after the first waits, so that the test can kill the sweep in the middle.
        def __init__(self):
            super().__init__(1)
            self.n = 0
        def submit(self, fn, *args):
            self.n += 1
            delay = 0.0 if self.n == 1 else 2.0
            def slow(*a):
                time.sleep(delay)
                return fn(*a)
            return super().submit(slow, *args)

    grid = {"gas.k": [2000.0, 8000.0, 32000.0], "gas.attach_x": [-0.05, -0.03, 0.3]}
    biobiped.sweep_hop(4, grid, duration=1.0, executor=Slow(), chunk=2,
                       checkpoint=sys.argv[1], progress=False)
    print("finished")
""")


def test_kill_and_resume(sweep, tmp_path):
    ck = tmp_path / "study.npz"
    script = tmp_path / "sweep.py"
    script.write_text(KILLED_SWEEP)
    proc = subprocess.Popen([sys.executable, str(script), str(ck)], stdout=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 60
        while not ck.exists():
            assert proc.poll() is None, "the sweep ended before its first checkpoint"
            assert time.monotonic() < deadline
            time.sleep(0.01)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    saved = batch.load_sweep(ck)
    nsaved = saved.info["resumed_chunks"]
    assert 1 <= nsaved < 5     # killed in the middle, after at least one chunk was saved
    # Resume: only the chunks not in the file run.
    ex = CountingExecutor()
    with ex:
        resumed = biobiped.sweep_hop(4, GRID, duration=DUR, executor=ex, chunk=2,
                                     checkpoint=ck, progress=False)
    assert resumed.info["resumed_chunks"] == nsaved
    assert resumed.info["computed_chunks"] == 5 - nsaved
    assert ex.runs == 9 - 2 * nsaved
    for m in sweep.metrics:
        np.testing.assert_array_equal(resumed[m].values, sweep[m].values)
    np.testing.assert_array_equal(resumed.failed, sweep.failed)
    assert (resumed.messages == sweep.messages).all()
    # Resuming a finished sweep runs nothing; another sweep's file is refused.
    ex2 = CountingExecutor()
    with ex2:
        again = biobiped.sweep_hop(4, GRID, duration=DUR, executor=ex2, chunk=2,
                                   checkpoint=ck, progress=False)
    assert ex2.runs == 0 and again.info["resumed_chunks"] == 5
    np.testing.assert_array_equal(again["energy.leg"].values, sweep["energy.leg"].values)
    with pytest.raises(ValueError, match="another sweep"):
        biobiped.sweep_hop(4, GRID, duration=2 * DUR, chunk=2, checkpoint=ck, progress=False)


def test_core_never_imports_dask():
    code = ("import sys, biobiped, biobiped.batch, biobiped.cli, biobiped.plot_hop; "
            "biobiped.cli.build_parser(); "
            "bad = [m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed')]; "
            "print(bad); sys.exit(1 if bad else 0)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_dask_local_cluster(sweep, configs, reference):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        ex = client.get_executor()
        got = biobiped.sweep_hop(4, GRID, duration=DUR, executor=ex, chunk=2, progress=False)
        runs = biobiped.simulate_many(configs, DUR, rate=100.0, executor=ex, chunk=2,
                                      progress=False)
        assert len(client.scheduler_info()["workers"]) == 2
    for m in sweep.metrics:
        np.testing.assert_array_equal(got[m].values, sweep[m].values)
    np.testing.assert_array_equal(got.failed, sweep.failed)
    for a, b in zip(runs, reference):
        assert same(a, b)

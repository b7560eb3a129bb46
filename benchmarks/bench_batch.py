"""Batches of simulations: serial against C threads against a Dask LocalCluster.

    python benchmarks/bench_batch.py [--runs 200] [--duration 10] [--repeat 2] [--full] [--json]

The workload is a design sweep of run 4 (``biobiped.sweep_hop``, metrics only, as a design
study runs it): ``--runs`` runs (default 200: GAS stiffness x heel attachment, 20 x 10) of
``--duration`` seconds each, computed

- serially: a plain loop of ``biobiped.simulate`` calls (the baseline), and
  ``sweep_hop(threads=1)`` (must cost the same);
- on C threads: ``sweep_hop(threads=2)`` (``bb_sim_run_many``, the GIL released);
- on a Dask ``LocalCluster(n_workers=2, processes=True, threads_per_worker=1)`` through
  ``client.get_executor()``, at the default chunk size and at chunk = 1.

It reports runs per second, the speed-up over the serial loop and the scaling efficiency
(speed-up / 2 cores); the Dask scheduler's cost per task (an empty task's round trip, measured)
and its share of a default-size chunk; the bytes shipped per task each way; the time a
4,000-run sweep takes (``--full`` measures it on threads; otherwise it is extrapolated from
the measured runs per second, and the report says which); and a computed estimate for 100
nodes from those figures. Goals on 2 cores: threads >= 1.8x serial, Dask within 15 % of
threads, scheduler overhead < 10 % at the default chunk, 4,000 runs of 10 s in < 2 minutes.
Every case is repeated (``--repeat``) and the best is reported; the machine may be shared, so
the load average is printed too. docs/batch.md has the method and the figures.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import pickle
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from bench_curves import machine  # noqa: E402  (CPU model, cores, versions, date)

import numpy as np  # noqa: E402

import biobiped  # noqa: E402
from biobiped import batch  # noqa: E402

CORES = 2


def grid(runs):
    nx = 10 if runs % 10 == 0 and runs >= 20 else 1
    return {"gas.k": np.linspace(1e3, 3.2e4, runs // nx),
            "gas.attach_x": np.linspace(-0.06, -0.02, nx)}


def best(fn, repeat):
    walls, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        walls.append(time.perf_counter() - t)
    return min(walls), out


def serial_loop(cfg, g, duration):
    names = list(g)
    out = []
    for p in np.stack([m.ravel() for m in np.meshgrid(*g.values(), indexing="ij")], axis=1):
        c = batch._apply(cfg, names, p)
        out.append(biobiped.simulate(c, duration, rate=0.0, progress=False).energy["leg"])
    return np.array(out)


def _noop(x):
    return x


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--full", action="store_true", help="measure the 4,000-run sweep")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    cfg = biobiped.experiment(4)
    g = grid(a.runs)
    n = int(np.prod([len(v) for v in g.values()]))
    chunk = batch.default_chunk(n)
    rep = {"machine": machine(), "load_before": os.getloadavg(), "runs": n,
           "duration_s": a.duration, "default_chunk": chunk}
    kw = dict(duration=a.duration, progress=False)
    biobiped.simulate(cfg, 1.0, rate=0.0, progress=False)   # warm-up

    try:
        import distributed
    except ImportError:
        distributed = None
    # The cases take turns, repeat by repeat, so that a change of the machine's speed (a
    # shared host) affects them alike; the best of each is reported.
    runs = {"serial loop of simulate()": lambda: serial_loop(cfg, g, a.duration),
            "sweep_hop, threads=1": lambda: biobiped.sweep_hop(cfg, g, threads=1, **kw),
            "sweep_hop, threads=2": lambda: biobiped.sweep_hop(cfg, g, threads=CORES, **kw)}
    dask = {}
    cluster = client = None
    if distributed is not None:
        t0 = time.perf_counter()
        cluster = distributed.LocalCluster(n_workers=CORES, processes=True,
                                           threads_per_worker=1, dashboard_address=None)
        client = distributed.Client(cluster)
        ex = client.get_executor()
        biobiped.sweep_hop(cfg, {"gas.k": [8e3, 9e3]}, duration=1.0, executor=ex,
                           progress=False)            # warm the workers' imports
        t_start = time.perf_counter() - t0             # cluster up, biobiped imported
        runs[f"Dask LocalCluster, 2 workers, chunk = {chunk}"] = \
            lambda: biobiped.sweep_hop(cfg, g, executor=ex, **kw)
        runs["Dask LocalCluster, 2 workers, chunk = 1"] = \
            lambda: biobiped.sweep_hop(cfg, g, executor=ex, chunk=1, **kw)
    cases, outs = {name: math.inf for name in runs}, {}
    try:
        for _ in range(a.repeat):
            for name, fn in runs.items():
                t, outs[name] = best(fn, 1)
                cases[name] = min(cases[name], t)
        if client is not None:
            # The scheduler's cost per task: empty tasks' round trips, 2 workers busy. Their
            # rate bounds the tasks per second this scheduler (and client) can hand out.
            m = 400
            t0 = time.perf_counter()
            for f in [ex.submit(_noop, i) for i in range(m)]:
                f.result()
            wall = time.perf_counter() - t0
            dask = {"empty_task_s": wall / m * CORES,   # worker-seconds per task
                    "task_rate_max": m / wall, "startup_s": t_start}
    finally:
        if client is not None:
            client.close()
            cluster.close()
    e_loop = outs["serial loop of simulate()"]
    for name, o in outs.items():
        v = o if isinstance(o, np.ndarray) else o["energy.leg"].values.ravel()
        assert np.array_equal(v, e_loop), name
    t_loop = cases["serial loop of simulate()"]
    t_thr = cases["sweep_hop, threads=2"]
    per_run = t_loop / n   # one core's seconds per run
    out = {name: {"wall_s": t, "runs_per_s": n / t, "speedup": t_loop / t,
                  "efficiency": t_loop / t / (CORES if "threads=1" not in name and
                                               "loop" not in name else 1)}
           for name, t in cases.items()}
    rep["cases"] = out
    rep["seconds_per_run"] = per_run
    # What a task ships: its arguments (the config and a chunk of grid points) and its result.
    pts = np.zeros((chunk, len(g)))
    payload = len(pickle.dumps((batch._sweep_chunk, cfg, tuple(g), pts, batch.DEFAULT_METRICS,
                                a.duration)))
    result = len(pickle.dumps(batch._sweep_chunk(cfg, tuple(g), np.array(
        [[8e3, -0.034]] * chunk), batch.DEFAULT_METRICS + ("flights",), 1.0)))
    rep["task_bytes"] = {"arguments": payload, "result": result}
    if dask:
        task_cost = chunk * per_run
        rep["dask"] = dict(dask, task_compute_s=task_cost,
                           overhead_at_default_chunk=dask["empty_task_s"] / task_cost,
                           measured_overhead=1.0 - (t_thr / cases[
                               f"Dask LocalCluster, 2 workers, chunk = {chunk}"]))
    thr_rate = n / t_thr
    if a.full:
        g4 = {"gas.k": np.linspace(1e3, 3.2e4, 20), "gas.attach_x": np.linspace(-0.06, -0.02, 20),
              "vas.q0": np.linspace(-1.8, -1.4, 10)}
        t4, _ = best(lambda: biobiped.sweep_hop(cfg, g4, threads=CORES, **kw), 1)
        rep["sweep_4000"] = {"wall_s": t4, "how": "measured (threads=2)"}
    else:
        rep["sweep_4000"] = {"wall_s": 4000 / thr_rate,
                             "how": f"extrapolated from {n} runs at {thr_rate:.1f} runs/s"}
    # 100 nodes of 2 cores, computed from the figures measured here: the workers' rate is the
    # per-core rate times the cores; the scheduler hands out one task at a time, so the
    # empty tasks' rate bounds the task rate; a 4,000-run sweep takes ceil(tasks / workers)
    # rounds of one chunk each, at the default chunk and at a chunk that gives 4 rounds.
    if dask:
        workers = 100 * CORES
        runs_per_s = workers / per_run
        est = {"workers": workers, "runs_per_s": runs_per_s}
        for label, c in (("default", batch.default_chunk(4000)),
                         ("balanced", math.ceil(4000 / (4 * workers)))):
            tasks = math.ceil(4000 / c)
            compute = math.ceil(tasks / workers) * c * per_run
            sched = tasks / dask["task_rate_max"]
            est[label] = {"chunk": c, "tasks": tasks, "compute_s": compute,
                          "scheduler_s": sched,
                          "scheduler_busy": (workers / (c * per_run)) / dask["task_rate_max"],
                          "bytes": tasks * (payload + result * c / chunk),
                          "sweep_4000_s": max(compute, sched)}
        rep["nodes_100"] = est
    rep["load_after"] = os.getloadavg()
    if a.json:
        print(json.dumps(rep, indent=2))
        return 0
    print(f"{rep['machine']}; load average before {rep['load_before'][0]:.2f}, after "
          f"{rep['load_after'][0]:.2f}")
    print(f"{n} runs of {a.duration:g} s (run 4, gas.k x gas.attach_x), best of {a.repeat}")
    print(f"{'case':48s} {'wall [s]':>9s} {'runs/s':>8s} {'x serial':>9s} {'efficiency':>11s}")
    for name, c in out.items():
        print(f"{name:48s} {c['wall_s']:9.2f} {c['runs_per_s']:8.1f} {c['speedup']:8.2f}x "
              f"{c['efficiency']:10.0%}")
    thr = out["sweep_hop, threads=2"]
    print(f"goal threads >= 1.8x serial: {thr['speedup']:.2f}x "
          f"({'met' if thr['speedup'] >= 1.8 else 'MISSED'})")
    if dask:
        d = rep["dask"]
        dk = out[f"Dask LocalCluster, 2 workers, chunk = {chunk}"]
        print(f"goal Dask within 15 % of threads: {dk['runs_per_s'] / thr['runs_per_s']:.1%} of "
              f"threads' rate ({'met' if dk['runs_per_s'] >= 0.85 * thr['runs_per_s'] else 'MISSED'})")
        print(f"Dask: an empty task costs {d['empty_task_s'] * 1e3:.2f} ms of a worker; a chunk of "
              f"{chunk} runs computes {d['task_compute_s']:.2f} s: overhead "
              f"{d['overhead_at_default_chunk']:.2%} (goal < 10 %: "
              f"{'met' if d['overhead_at_default_chunk'] < 0.1 else 'MISSED'})")
    print(f"bytes per task: arguments {payload}, result {result}")
    s4 = rep["sweep_4000"]
    print(f"4,000 runs of {a.duration:g} s on {CORES} cores: {s4['wall_s']:.0f} s, {s4['how']} "
          f"(goal < 120 s: {'met' if s4['wall_s'] < 120 else 'MISSED'})")
    if dask:
        h = rep["nodes_100"]
        print(f"Dask: cluster start-up with imports {rep['dask']['startup_s']:.1f} s; empty tasks "
              f"at {rep['dask']['task_rate_max']:.0f} tasks/s")
        print(f"100 nodes x {CORES} cores (computed): {h['workers']} workers, "
              f"{h['runs_per_s']:.0f} runs/s")
        for label in ("default", "balanced"):
            e = h[label]
            print(f"  chunk {e['chunk']:3d} ({label}): 4,000 runs = {e['tasks']} tasks, compute "
                  f"{e['compute_s']:.2f} s, scheduler {e['scheduler_s']:.2f} s (busy "
                  f"{e['scheduler_busy']:.0%} at full rate), {e['bytes'] / 1e6:.2f} MB shipped: "
                  f"about {e['sweep_4000_s']:.1f} s plus start-up")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Accuracy of the integrator settings over a design sweep, against a converged reference.

    python benchmarks/sweep_accuracy.py [--points 60] [--duration 10] [--seed 1] [--json]

A sweep's speed depends on the integrator setting, so what a faster setting costs in accuracy
has to be measured over the designs a sweep visits, not on the default design alone (run 4's
energy is sensitive to the step: near some designs a coarser step lets it settle into another
hopping pattern). This draws ``--points`` designs of run 4 uniformly from the bench_batch
sweep's box (GAS stiffness 1e3..3.2e4 N/m x heel attachment -0.06..-0.02 m) and runs each with

- the reference: adaptive ROS34PW2 at rtol 1e-7, and rtol 1e-6 beside it;
- the default: adaptive at rtol 1e-4;
- adaptive at rtol 3e-4 and 1e-3;
- adaptive at rtol 1e-4 with the speeds' absolute tolerance (``atol_rate``, default 10 /s)
  raised to 100 and 1000 /s;
- the fixed step (``integrator = 1``) at h = 1 ms and 0.5 ms;

A design is *regular* when its energy at rtol 1e-6 lies within 0.5 % of the reference's;
else it is *sensitive*: there the 10 s run has no converged energy at any affordable
tolerance (it switches between hopping patterns, e.g. 12 flights of 0.39 m clearance against
20 of 0.15 m, as the tolerance changes). The report counts the sensitive designs and gives,
per setting, the cost (integrator steps and CPU milliseconds per 10 s run, from the runs' own
wall times on threads) and, over the regular designs, the error against the reference: the
energy per leg (median, 90th percentile and largest relative error), the duty factor and the
clearance (largest absolute error), and the designs whose "hops" verdict differs.
docs/batch.md gives the figures and what they mean for a sweep.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from bench_curves import machine  # noqa: E402

import numpy as np  # noqa: E402

import biobiped  # noqa: E402
from biobiped import batch  # noqa: E402

BOX = {"gas.k": (1e3, 3.2e4), "gas.attach_x": (-0.06, -0.02)}
SETTINGS = {"reference: adaptive, rtol 1e-7": {"integrator": 0, "rtol": 1e-7},
            "adaptive, rtol 1e-6": {"integrator": 0, "rtol": 1e-6},
            "default: adaptive, rtol 1e-4": {},
            "adaptive, rtol 3e-4": {"integrator": 0, "rtol": 3e-4},
            "adaptive, rtol 1e-3": {"integrator": 0, "rtol": 1e-3},
            "rtol 1e-4, atol_rate 100 /s": {"integrator": 0, "atol_rate": 100.0},
            "rtol 1e-4, atol_rate 1000 /s": {"integrator": 0, "atol_rate": 1000.0},
            "fixed step, h = 1 ms": {"integrator": 1, "h_fixed": 1e-3},
            "fixed step, h = 0.5 ms": {"integrator": 1, "h_fixed": 5e-4}}


def designs(n, seed):
    rng = np.random.default_rng(seed)
    return np.stack([rng.uniform(lo, hi, n) for lo, hi in BOX.values()], axis=1)


def run_setting(points, settings, duration):
    base = biobiped.experiment(4)
    for name, value in settings.items():
        setattr(base, name, value)
    configs = [batch._apply(base, list(BOX), p) for p in points]
    out = biobiped.simulate_many(configs, duration, progress=False)
    rows = []
    for r in out:
        if isinstance(r, biobiped.SimulationError):
            rows.append(None)
            continue
        m = r.metrics
        rows.append({"energy": m["energy_leg"], "duty": max(m["duty_factor"]),
                     "clearance": min(m["ground_clearance"]), "steps": m["nsteps"],
                     "cpu_s": r.wall_time, "hops": m["nflights"] > 0})
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--points", type=int, default=60)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    points = designs(a.points, a.seed)
    results = {name: run_setting(points, s, a.duration) for name, s in SETTINGS.items()}
    ref = results["reference: adaptive, rtol 1e-7"]
    near = results["adaptive, rtol 1e-6"]
    regular = [i for i in range(a.points) if ref[i] is not None and near[i] is not None
               and abs(near[i]["energy"] / ref[i]["energy"] - 1.0) <= 0.005]
    rep = {"machine": machine(), "points": a.points, "duration_s": a.duration,
           "regular": len(regular), "sensitive": a.points - len(regular), "settings": {}}
    for name, rows in results.items():
        ok = [i for i in regular if rows[i] is not None]
        rel = np.array([abs(rows[i]["energy"] / ref[i]["energy"] - 1.0) for i in ok])
        rep["settings"][name] = {
            "failed": sum(r is None for r in rows),
            "steps_median_all": float(np.median([r["steps"] for r in rows if r is not None])),
            "steps_median": float(np.median([rows[i]["steps"] for i in ok])),
            "cpu_ms_per_run": 1e3 * float(np.mean([rows[i]["cpu_s"] for i in ok]))
            * 10.0 / a.duration,
            "energy_rel_median": float(np.median(rel)),
            "energy_rel_p90": float(np.percentile(rel, 90)),
            "energy_rel_max": float(rel.max()),
            "duty_abs_max": max(abs(rows[i]["duty"] - ref[i]["duty"]) for i in ok),
            "clearance_abs_max_m": max(abs(rows[i]["clearance"] - ref[i]["clearance"])
                                       for i in ok),
            "hops_verdict_differs": sum(rows[i]["hops"] != ref[i]["hops"] for i in ok)}
    if a.json:
        print(json.dumps(rep, indent=1))
        return 0
    print(f"{rep['machine']}")
    print(f"{a.points} designs of run 4 (gas.k x gas.attach_x, seed {a.seed}), {a.duration:g} s "
          f"each: {rep['regular']} regular, {rep['sensitive']} sensitive (rtol 1e-6 more than "
          f"0.5 % off rtol 1e-7); errors over the regular ones against the reference")
    print(f"{'setting':34s} {'steps':>7s} {'ms/run':>7s} {'E med':>7s} {'E p90':>7s} "
          f"{'E max':>7s} {'duty':>6s} {'clear mm':>8s} {'hops':>4s} {'fail':>4s}")
    for name, s in rep["settings"].items():
        print(f"{name:34s} {s['steps_median']:7.0f} {s['cpu_ms_per_run']:7.1f} "
              f"{100 * s['energy_rel_median']:6.2f}% {100 * s['energy_rel_p90']:6.2f}% "
              f"{100 * s['energy_rel_max']:6.2f}% {s['duty_abs_max']:6.3f} "
              f"{1e3 * s['clearance_abs_max_m']:8.2f} {s['hops_verdict_differs']:4d} "
              f"{s['failed']:4d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

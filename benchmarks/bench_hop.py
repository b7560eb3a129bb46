"""Speed of the hopping simulator: simulated seconds per wall-clock second.

    python benchmarks/bench_hop.py [--json] [--repeat N] [--duration S]

Runs the paper's experiments 3 and 4 (hopping on the ground, the expensive ones) with the two
integrators at their converged settings: the adaptive Rosenbrock-W ROS34PW2 with its default
tolerance (``integrator = 0``), and the same scheme with the fixed step ``h_fixed = 1e-3`` s
(``integrator = 1``; halving h changes every Table V figure by less than 0.5 %, the C tests
check it). Each case runs ``--repeat`` times on one core (the process is pinned to one CPU
where the OS allows it), computing the metrics only (rate 0, as an optimizer would) and, once
more, sampling the time series at 500 Hz. It reports the best and the median real-time factor,
the integrator's steps and the energy per leg (the two integrators must agree), with the
machine and the date. Goal: >= 200x real time computing the metrics (the time series cost
extra and are reported beside); the exit status is 1 when the best run of a case misses it.
Beside them, the adaptive runs evaluating both legs (``mirror_legs = 0``): the baseline of the
mirrored legs, with the same steps and energies (checked), and the speed-up over it.
The machine may be shared: repeat, and read the median beside the best.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from bench_curves import machine  # noqa: E402  (CPU model, cores, versions, date)

import biobiped  # noqa: E402

GOAL = 200.0
GOAL_TEXT = {True: "met", False: "MISSED", None: ""}
INTEGRATORS = {"adaptive ROS34PW2 (rtol default)": {"integrator": 0},
               "fixed-step ROS34PW2, h = 1 ms": {"integrator": 1, "h_fixed": 1e-3}}
# The baseline of the mirrored legs: the default run evaluating both legs (no goal; the same
# results bit for bit, docs/simulator.md "Mirrored legs").
FULL_LEGS = ("adaptive, both legs evaluated", {"integrator": 0, "mirror_legs": 0})


def pin_to_one_core():
    """Run on one CPU (the first this process may use); returns its number or None."""
    try:
        cpu = min(os.sched_getaffinity(0))
        os.sched_setaffinity(0, {cpu})
        return cpu
    except (AttributeError, OSError):
        return None


def bench_case(n, settings, duration, repeat, rate):
    cfg = biobiped.experiment(n)
    for name, value in settings.items():
        setattr(cfg, name, value)
    biobiped.simulate(cfg, duration=1.0, rate=rate, progress=False)   # warm-up
    walls, res = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        res = biobiped.simulate(cfg, duration=duration, rate=rate, progress=False)
        walls.append(time.perf_counter() - t)
    factors = [duration / w for w in walls]
    return {"experiment": n, "rate_hz": rate, "best_x": max(factors),
            "median_x": statistics.median(factors), "best_wall_s": min(walls),
            "steps": int(res.metrics["nsteps"]), "rejected": int(res.metrics["nrejected"]),
            "energy_leg_J": float(res.energy["leg"]),
            "ok": max(factors) >= GOAL if rate == 0 else None}


def print_table(results, info, duration, repeat):
    print(f"biobiped {info['biobiped']} (Python {info['python']}) on {info['cpu']}, "
          f"{info['cores']} cores, pinned to CPU {info['pinned_cpu']}, {info['date']}")
    print(f"{duration:g} s simulated per run, best and median of {repeat} runs; goal >= "
          f"{GOAL:g}x real time")
    head = (f"{'integrator':34} {'run':>3} {'output':>9} {'best':>8} {'median':>8} "
            f"{'steps':>7} {'rejected':>8} {'E_leg [J]':>10}  goal")
    print(head)
    print("-" * len(head))
    for r in results:
        output = "metrics" if r["rate_hz"] == 0 else f"{r['rate_hz']:g} Hz"
        print(f"{r['integrator']:34} {r['experiment']:>3} {output:>9} {r['best_x']:7.0f}x "
              f"{r['median_x']:7.0f}x {r['steps']:>7} {r['rejected']:>8} "
              f"{r['energy_leg_J']:10.2f}  {GOAL_TEXT[r['ok']]}")
    for r in results:
        if "mirrored_speedup" in r:
            print(f"run {r['experiment']}: mirrored legs (the default) {r['mirrored_speedup']:.2f}x "
                  f"faster than evaluating both, the same results")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", action="store_true", help="print the results as JSON")
    ap.add_argument("--repeat", type=int, default=7, help="runs per case (default: 7)")
    ap.add_argument("--duration", type=float, default=10.0,
                    help="simulated seconds per run (default: 10)")
    args = ap.parse_args(argv)
    if args.repeat < 1 or not args.duration > 0:
        ap.error("--repeat must be >= 1 and --duration > 0")
    info = {**machine(), "pinned_cpu": pin_to_one_core()}
    results = []
    for label, settings in INTEGRATORS.items():
        for n in (3, 4):
            for rate in (0.0, 500.0):
                r = bench_case(n, settings, args.duration, args.repeat, rate)
                results.append({"integrator": label, "settings": settings, **r})
    for n in (3, 4):
        r = bench_case(n, FULL_LEGS[1], args.duration, args.repeat, 0.0)
        mirrored = next(q for q in results if q["experiment"] == n and q["rate_hz"] == 0)
        assert r["energy_leg_J"] == mirrored["energy_leg_J"] and r["steps"] == mirrored["steps"]
        results.append({"integrator": FULL_LEGS[0], "settings": FULL_LEGS[1], **r, "ok": None,
                        "mirrored_speedup": mirrored["best_x"] / r["best_x"]})
    if args.json:
        print(json.dumps({"machine": info, "duration_s": args.duration, "repeat": args.repeat,
                          "goal_x": GOAL, "results": results}, indent=1))
    else:
        print_table(results, info, args.duration, args.repeat)
    return 0 if all(r["ok"] is not False for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())

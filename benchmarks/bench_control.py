"""Speed of user control at 1 kHz: simulated seconds per wall-clock second.

    python benchmarks/bench_control.py [--json] [--repeat N] [--duration S]

Experiment 3 with control at 1 kHz, each case pinned to one core, and the built-in control's
one-call run beside them as the baseline of the same machine and moment (the default model for
the built-in gait and the observer; ``control.controller_model()``, the model the apex-height
controller was tuned on, for the apex-height cases, with its own one-call run):

- C callback, built-in gait: a callback (benchmarks/bench_control_callback.c) that writes the
  built-in reference as interpolated points every 1 ms: the same physics as the baseline
  (tests: the energies within 0.05 %), so the difference is the cost of the control at 1 kHz;
- C callback, apex height: examples/hop_height.c (10 cm, then 15 cm), whose gait needs
  shorter integrator steps than the built-in one (tendons going slack and taut in flight);
- Python controller: the same apex-height controller through ``simulate(controller=...)``
  (``biobiped.control.ApexHeightController``), one Python call per control period;
- Python observer: a controller that only observes (returns None), the Python loop itself.

The C programs are built as ``make examples`` builds the examples (against a staging install,
through pkg-config); their wall time includes starting the process (under a millisecond).
Goals: >= 150x real time with the C callback (built-in gait; set when the default model ran
about 250x in one call, before issue 8's physical gear and rtol 1e-4 made it 3-4 times
slower: read its ratio to the one-call run beside it), >= 10x with the Python controller; the exit status is 1 when the best run of either misses its goal. The machine may
be shared: repeat, and read the median beside the best.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
from bench_curves import machine  # noqa: E402  (CPU model, cores, versions, date)
from bench_hop import pin_to_one_core  # noqa: E402

import biobiped  # noqa: E402
from biobiped.control import ApexHeightController  # noqa: E402

GOALS = {"C callback, built-in gait": 150.0, "Python controller, apex height": 10.0}


def timed(fn, repeat):
    walls = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        walls.append(time.perf_counter() - t)
    return walls


def build_programs():
    """The examples and the callback benchmark, against the staging install of make examples."""
    subprocess.run(["make", "-s", "--no-print-directory", "examples"], cwd=ROOT, check=True,
                   capture_output=True)
    stage = ROOT / "build" / "stage" / "lib"
    flags = subprocess.run(["pkg-config", "--cflags", "--libs", "biobiped"], check=True,
                           capture_output=True, text=True,
                           env={**os.environ, "PKG_CONFIG_PATH": str(stage / "pkgconfig")})
    exe = ROOT / "build" / "bench_control_callback"
    subprocess.run([os.environ.get("CC", "cc"), "-std=c99", "-O2",
                    str(HERE / "bench_control_callback.c"), "-o", str(exe),
                    *flags.stdout.split(), f"-Wl,-rpath,{stage}"], check=True)
    return exe, ROOT / "build" / "examples" / "hop_height"


def cases(duration):
    callback, hop_height = build_programs()
    from biobiped.control import controller_model
    # The built-in gait on the default model (bench_control_callback.c uses bb_sim_default),
    # the apex-height controller on the model it was tuned on, each beside its own one-call run.
    cfg = biobiped.experiment(3)
    tuned = controller_model()

    def program(exe):
        return lambda: subprocess.run([str(exe), str(duration)], check=True, capture_output=True)

    def python_controller():
        c = ApexHeightController([(0.0, 0.10), (0.5 * duration, 0.15)])
        biobiped.simulate(tuned, duration, rate=0, controller=c, progress=False)

    def python_observer():
        biobiped.simulate(cfg, duration, rate=0, controller=lambda t, obs: None, progress=False)

    def builtin():
        biobiped.simulate(cfg, duration, rate=0, progress=False)

    def builtin_tuned():
        biobiped.simulate(tuned, duration, rate=0, progress=False)

    return {"built-in control, one call": builtin,
            "C callback, built-in gait": program(callback),
            "Python observer (no control)": python_observer,
            "built-in control, controller's model, one call": builtin_tuned,
            "C callback, apex height": program(hop_height),
            "Python controller, apex height": python_controller}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", action="store_true", help="print the results as JSON")
    ap.add_argument("--repeat", type=int, default=5, help="runs per case (default: 5)")
    ap.add_argument("--duration", type=float, default=16.0,
                    help="simulated seconds per run (default: 16)")
    args = ap.parse_args(argv)
    if args.repeat < 1 or not args.duration > 1:
        ap.error("--repeat must be >= 1 and --duration > 1")
    info = {**machine(), "pinned_cpu": pin_to_one_core(), "load": os.getloadavg()}
    results = []
    for label, fn in cases(args.duration).items():
        fn()   # warm-up
        f = [args.duration / w for w in timed(fn, args.repeat)]
        goal = GOALS.get(label)
        results.append({"case": label, "best_x": max(f), "median_x": statistics.median(f),
                        "goal_x": goal, "ok": None if goal is None else max(f) >= goal})
    if args.json:
        print(json.dumps({"machine": info, "duration_s": args.duration, "repeat": args.repeat,
                          "results": results}, indent=1))
    else:
        print(f"biobiped {info['biobiped']} (Python {info['python']}) on {info['cpu']}, "
              f"{info['cores']} cores, pinned to CPU {info['pinned_cpu']}, {info['date']}, "
              f"load average {info['load'][0]:.2f}")
        print(f"experiment 3, {args.duration:g} s simulated per run, 1 kHz control, best and "
              f"median of {args.repeat} runs")
        head = f"{'case':47} {'best':>8} {'median':>8}  goal"
        print(head)
        print("-" * len(head))
        for r in results:
            goal = "" if r["goal_x"] is None else (f">= {r['goal_x']:g}x "
                                                   + ("met" if r["ok"] else "MISSED"))
            print(f"{r['case']:47} {r['best_x']:7.0f}x {r['median_x']:7.0f}x  {goal}")
    return 0 if all(r["ok"] is not False for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())

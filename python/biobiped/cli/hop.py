"""``biobiped hop`` and ``biobiped table5``: the paper's hopping experiments (Section V).

    biobiped hop --experiment N [--duration S] [--out DIR] [--json] [--rate HZ]
                 [--window T0,T1] [--gif | --no-gif]
    biobiped table5 [--duration S] [--json]

``hop`` runs experiment N of Table III (1, 2: held in the air; 3, 4: hopping on the ground; 0:
every structure attached) and prints its figures: energy per joint and leg beside the paper's
Table V, duty factor, ground clearance, hop height, peak ground force, voltages, the
integrator's steps and the real-time factor. With ``--out DIR`` it also writes ``expN_*.png``
(angles, torques, ground forces, voltage, energy bars) and the stick-figure animation
``expN_hop.gif``. ``table5`` runs experiments 1-4 and prints Table V, ours beside the paper's.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys

import numpy as np

from .. import hopping
from ._common import CLIError, need_matplotlib as _need_matplotlib, out_dir as _out_dir
from ..sim import PAPER_TABLE5, SimulationError, experiment, simulate

#: Longest simulated duration a command accepts [s] (about 20 s of computing).
MAX_DURATION = 3600.0
#: Sampling rates [Hz] for the plots: at least a GIF frame per sample, at most 20 kHz.
RATE_RANGE = (25.0, 20000.0)
#: Largest number of samples kept for plots (150 channels of 8 bytes: 180 MB).
MAX_SAMPLES = 150_000
#: Seconds of the run the plots and the GIF show by default, and the longest GIF.
PLOT_SECONDS = 4.0
GIF_SECONDS = 10.0
#: The shortest window [s]: a few samples and GIF frames at the lowest rate.
MIN_WINDOW = 0.1


def _experiment(text):
    if text not in ("0", "1", "2", "3", "4"):
        raise CLIError(f"--experiment: expected 1..4 (Table III) or 0 (every structure), got "
                       f"{text!r}")
    return int(text)


def _number(option, text, ok, what):
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not ok(value):   # NaN fails every comparison
        raise CLIError(f"{option}: expected {what}, got {text!r}")
    return value


def _duration(text):
    return _number("--duration", text, lambda v: 0.0 < v <= MAX_DURATION,
                   f"simulated seconds > 0 and <= {MAX_DURATION:g}")


def _rate(text):
    lo, hi = RATE_RANGE
    return _number("--rate", text, lambda v: lo <= v <= hi,
                   f"a sampling rate from {lo:g} to {hi:g} Hz")


def _window(text, duration):
    """``T0,T1`` [s] inside the run, or the first PLOT_SECONDS when ``text`` is None."""
    if text is None:
        return 0.0, min(duration, PLOT_SECONDS)
    parts = text.split(",")
    try:
        t0, t1 = (float(p) for p in parts)
    except ValueError:
        t0 = t1 = math.nan
    if not (0.0 <= t0 and t0 + MIN_WINDOW <= t1 <= duration):
        raise CLIError(f"--window: expected T0,T1 [s] with 0 <= T0, T1 >= T0 + {MIN_WINDOW:g} "
                       f"and T1 <= the duration ({duration:g} s), got {text!r}")
    return t0, t1


def _run(n, duration, rate, budget=False):
    """Experiment ``n`` for ``duration`` s, sampled at ``rate`` Hz (0: metrics only), with the
    simulator's progress bar on a terminal for runs that last; ``budget``: with the energy
    budget."""
    try:
        return simulate(experiment(n), duration, rate=rate, budget=True if budget else None)
    except SimulationError as e:
        raise CLIError(f"experiment {n}: the simulation failed: {e}") from None


def write_hop(result, out_dir, window=None, gif=True) -> list:
    """The figures of one run as ``expN_<name>.png`` in ``out_dir`` (names of
    :func:`biobiped.plot_hop.figures`), and its stick figure over ``window`` = (t0, t1) [s]
    (at most GIF_SECONDS of it) as ``expN_hop.gif``: 25 frames per second in real time, with
    a progress bar on a terminal.
    Returns the paths written."""
    from .. import plot_hop  # matplotlib only here: `import biobiped` does not need it

    n = result.config.experiment
    files = []
    for name, fig in plot_hop.figures(result, window=window).items():
        files.append(os.path.join(out_dir, f"exp{n}_{name}.png"))
        fig.savefig(files[-1], dpi=100)
    if gif:
        t0, t1 = window if window is not None else (0.0, PLOT_SECONDS)
        files.append(os.path.join(out_dir, f"exp{n}_hop.gif"))
        plot_hop.animation(result, files[-1], start=t0, length=min(t1 - t0, GIF_SECONDS))
    return files


def hop_summary(result) -> dict:
    """:meth:`SimResult.summary` with the paper's Table V figures of the experiment (or None),
    the attached structures, and the largest |u| and time at the voltage limit per motor."""
    s = result.summary()
    m = result.metrics
    s["structures"] = list(result.config.legs[0].structures)
    s["ground"] = bool(result.config.ground_enabled)
    s["paper"] = PAPER_TABLE5.get(s["experiment"])
    s["voltage_limit_V"] = float(result.config.voltage_limit)
    s["max_voltage_per_motor_V"] = m["max_voltage_motors"].tolist()
    s["time_at_voltage_limit_per_motor_s"] = m["time_at_limit"].tolist()
    return s


def _print_hop(s):
    paper = s["paper"] or {}
    where = "on the ground" if s["ground"] else "held in the air"
    print(f"Experiment {s['experiment']} ({', '.join(s['structures'])}; {where}): "
          f"{s['duration_s']:g} s simulated, {s['steps']} steps, "
          f"{s['realtime_factor']:.0f}x real time")
    for label, energy, note in (("energy, one leg [J]", s["energy_J"], ""),
                                ("paper's Table V [J]", paper, "  (its duration is not given)")):
        if energy:
            print(f"{label}  " + "  ".join(f"{k} {energy[k]:5.1f}" for k in s["energy_J"]) + note)
    if s["ground"]:
        df = f" (paper {paper['duty_factor']:.2f})" if "duty_factor" in paper else ""
        gc = (f" (paper {100 * paper['ground_clearance']:.0f} cm)" if "ground_clearance" in paper
              else "")
        print(f"duty factor {s['duty_factor']:.2f}{df}, ground clearance "
              f"{100 * s['ground_clearance_m']:.1f} cm{gc}, hop height "
              f"{100 * s['hop_height_m']:.1f} cm, {s['flights']} flights")
        print(f"peak ground force {s['peak_grf_bw']:.2f} body weights (mean of the peaks "
              f"{s['mean_peak_grf_bw']:.2f})")
    print(f"largest |u| {s['max_voltage_V']:.1f} V of {s['voltage_limit_V']:g} V, "
          f"{s['time_at_voltage_limit_s']:.3f} s at the limit")
    for path in s.get("files", ()):
        print(f"wrote {path}")


def cmd_hop(args):
    n, duration, rate = _experiment(args.experiment), _duration(args.duration), _rate(args.rate)
    window = _window(args.window, duration)
    if args.out is None:
        for option, given in (("--gif", args.gif), ("--window", args.window)):
            if given:
                raise CLIError(f"{option}: needs --out DIR to write into")
    else:
        if duration * rate > MAX_SAMPLES:
            raise CLIError(f"--rate: {rate:g} Hz over {duration:g} s makes "
                           f"{duration * rate:.0f} samples for the plots, more than "
                           f"{MAX_SAMPLES}; lower --rate or --duration")
        _need_matplotlib()
        out = _out_dir(args.out)
    # Without --out nothing uses the time series: metrics only, faster and with no memory
    # bound (the same steps and the same metrics, bit for bit).
    result = _run(n, duration, rate if args.out else 0.0, args.budget)
    summary = hop_summary(result)
    if args.budget:
        summary["energy_budget"] = result.energy_budget.to_dict()
    if args.out:
        gif = True if args.gif is None else args.gif
        summary["files"] = write_hop(result, out, window, gif)
    if args.json:
        print(json.dumps(summary, indent=1))
    else:
        _print_hop(summary)
        if args.budget:
            print(f"\nenergy budget of experiment {n} over {duration:g} s (docs/energy.md):")
            print(result.energy_budget.to_table())
    return 0


def run_table5(duration=10.0, rate=0.0, stream=None, budget=False) -> dict:
    """Experiments 1-4 for ``duration`` s each (sampled at ``rate`` Hz, 0: metrics only; with
    the energy budget when ``budget``), with a line per run on ``stream`` (default: stderr).
    Returns experiment -> SimResult."""
    stream = sys.stderr if stream is None else stream
    runs = {}
    for i, n in enumerate(hopping.TABLE5_EXPERIMENTS):
        runs[n] = res = _run(n, duration, rate, budget)
        print(f"table5: [{i + 1}/{len(hopping.TABLE5_EXPERIMENTS)}] experiment {n}: "
              f"{duration:g} s simulated in {res.wall_time:.2f} s", file=stream, flush=True)
    return runs


def write_table5(runs, out_dir) -> list:
    """Table V of ``runs`` (experiment -> SimResult) in ``out_dir``: ``table5.txt`` (as
    printed), ``table5.csv``, ``table5.json`` (the rows of :func:`biobiped.hopping.table5`)
    and the energy bars ``table5_energy.png``. Returns the paths written."""
    from .. import plot_hop

    rows = hopping.table5(runs)
    files = [os.path.join(out_dir, f"table5.{ext}") for ext in ("txt", "csv", "json")]
    with open(files[0], "w") as f:
        f.write(hopping.format_table5(rows) + "\n")
    hopping.write_table5_csv(files[1], rows)
    with open(files[2], "w") as f:
        json.dump({"rows": rows}, f, indent=1)
    files.append(os.path.join(out_dir, "table5_energy.png"))
    plot_hop.energy_bars(runs).savefig(files[-1], dpi=100)
    return files


def write_demo(out_dir, duration=10.0) -> list:
    """The hopping part of ``biobiped demo``: Table V (experiments 1-4, ``duration`` s each,
    printed and written by :func:`write_table5`) and experiment 3's plots and GIF
    (:func:`write_hop`). Returns the paths written."""
    runs = run_table5(duration, rate=500.0)
    print(hopping.format_table5(hopping.table5(runs)))
    return write_table5(runs, out_dir) + write_hop(runs[3], out_dir,
                                                  (0.0, min(duration, PLOT_SECONDS)))


def format_budgets(runs) -> str:
    """The energy budgets of ``runs`` (experiment -> SimResult) side by side: one leg's
    share of every entry, the mean of both legs (the trunk's entries: the robot's) [J]."""
    budgets = {n: r.energy_budget for n, r in runs.items()}
    first = next(iter(budgets.values()))
    head = f"{'per leg [J]':22s} {'role':6s}" + "".join(f"{'run ' + str(n):>10s}" for n in budgets)
    lines = [head, "-" * len(head)]
    for k, role in first.roles.items():
        vals = [b.leg(k) if np.ndim(b.values[k]) else b.total(k) for b in budgets.values()]
        lines.append(f"{k:22s} {role:6s}" + "".join(f"{v:10.3f}" for v in vals))
    lines.append("-" * len(head))
    for label, attr in (("input (net, robot)", "input"), ("losses (robot)", "losses"),
                        ("change of the stores", "stored"), ("residual (first law)", "residual")):
        lines.append(f"{label:29s}" + "".join(f"{getattr(b, attr):10.3f}" for b in budgets.values()))
    return "\n".join(lines)


def cmd_table5(args):
    duration = _duration(args.duration)
    runs = run_table5(duration, budget=args.budget)
    rows = hopping.table5(runs)
    if args.json:
        out = {"rows": rows, "note": hopping.TABLE5_NOTE}
        if args.budget:
            out["energy_budget"] = {str(n): r.energy_budget.to_dict() for n, r in runs.items()}
        print(json.dumps(out, indent=1))
    else:
        print(hopping.format_table5(rows))
        if args.budget:
            print(f"\nenergy budgets over {duration:g} s (docs/energy.md):")
            print(format_budgets(runs))
    return 0


def register(subparsers):
    """Add the ``hop`` and ``table5`` subcommands to the ``biobiped`` parser."""
    p = subparsers.add_parser("hop", help="run one hopping experiment (Table III), with plots",
                              description="Run one of the paper's experiments and print its "
                              "figures beside Table V; with --out, write plots and a GIF.")
    p.add_argument("--experiment", metavar="N", default="3",
                   help="1..4 as in Table III, 0 for every structure (default: 3)")
    p.add_argument("--duration", metavar="S", default="10",
                   help="simulated seconds (default: 10)")
    p.add_argument("--out", metavar="DIR", help="folder for the PNG plots and the GIF")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.add_argument("--budget", action="store_true",
                   help="integrate and print the run's energy budget (docs/energy.md; in "
                        "the JSON summary with --json); off by default, which keeps the run "
                        "fast")
    p.add_argument("--rate", metavar="HZ", default="500",
                   help="sampling rate of the plotted time series (default: 500)")
    p.add_argument("--window", metavar="T0,T1",
                   help=f"the seconds of the run the plots and the GIF show (default: the "
                        f"first {PLOT_SECONDS:g} s; the GIF at most {GIF_SECONDS:g} s)")
    p.add_argument("--gif", action=argparse.BooleanOptionalAction, default=None,
                   help="write the stick-figure animation with --out (default: yes)")
    p.set_defaults(func=cmd_hop)
    t = subparsers.add_parser("table5", help="Table V: experiments 1-4 beside the paper's",
                              description="Run experiments 1-4 and print Table V (energy per "
                              "joint and leg, duty factor, clearance) beside the paper's.")
    t.add_argument("--duration", metavar="S", default="10",
                   help="simulated seconds per run (default: 10)")
    t.add_argument("--json", action="store_true", help="print JSON instead of a table")
    t.add_argument("--budget", action="store_true",
                   help="integrate and print each run's energy budget per leg "
                        "(docs/energy.md); off by default")
    t.set_defaults(func=cmd_table5)

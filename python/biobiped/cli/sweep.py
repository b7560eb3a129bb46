"""``biobiped sweep``: the hopper over a grid of design parameters (biobiped.sweep_hop).

    biobiped sweep --experiment 4 --vary gas.k=1e3:3.2e4:20 --vary gas.attach_x=-0.06:-0.02:20
                   [--metrics energy.leg,duty_factor,...] [--duration 10] [--threads N]
                   [--scheduler tcp://HOST:PORT | --scheduler local]
                   [--scheduler-timeout SECONDS] [--chunk N] [--checkpoint FILE]
                   [--out DIR] [--json]

Each ``--vary NAME=LO:HI:N`` adds an axis of N evenly spaced values from LO to HI (SI units;
``NAME=V1,V2,...`` lists them); names are the hop problem's design variables (``gas.k``,
``gas.attach_x``, ``vas.q0``, ...) or scalar fields of the configuration. Writes
``sweep.npz`` and ``sweep.csv`` into DIR, and for a 2-D sweep the heat map ``sweep_map.png``
(energy in colour, contour lines of duty factor and clearance, failed and non-hopping runs
hatched). The runs go to C threads (``--threads``, default every core) or, with
``--scheduler``, to a Dask cluster (``local``: a LocalCluster of ``--threads`` worker
processes started for the sweep; needs ``pip install biobiped[dask]``); a scheduler that does
not answer within ``--scheduler-timeout`` seconds (default 3) is an error. At most
``MAX_RUNS`` runs (``biobiped.batch.MAX_RUNS``), checked before any value is generated; the
checkpoint's folder is checked writable before any run.
"""
from __future__ import annotations

import json
import math
import os
import sys

from ._common import (CLIError, add_batch_args, check_batch_args, need_matplotlib, out_dir,
                      scheduler_executor)

#: Most runs one command starts (a 100 x 100 x 10 grid; biobiped.batch.MAX_RUNS, the Python
#: API's default cap, is the same).
MAX_RUNS = 100_000

#: Seconds to wait for a Dask scheduler (--scheduler-timeout).
SCHEDULER_TIMEOUT = 3.0


def _vary(text):
    """``NAME=LO:HI:N`` or ``NAME=V1,V2,...`` -> (name, list of values)."""
    name, sep, spec = text.partition("=")
    name = name.strip()
    if not sep or not name or not spec:
        raise CLIError(f"--vary: expected NAME=LO:HI:N or NAME=V1,V2,..., got {text!r}")
    try:
        if ":" in spec:
            lo, hi, n = spec.split(":")
            lo, hi, count = float(lo), float(hi), int(n)
            if count < 1 or not (math.isfinite(lo) and math.isfinite(hi)):
                raise ValueError
            if count > MAX_RUNS:        # before linspace allocates them
                raise CLIError(f"--vary: {text} asks for {count} values, more than {MAX_RUNS} "
                               f"runs (the most one command starts)")
            import numpy as np
            values = [float(v) for v in np.linspace(lo, hi, count)]
        else:
            values = [float(v) for v in spec.split(",")]
            if not all(math.isfinite(v) for v in values):
                raise ValueError
    except ValueError:
        raise CLIError(f"--vary: expected NAME=LO:HI:N (N >= 1 an integer) or NAME=V1,V2,... "
                       f"with finite numbers, got {text!r}") from None
    return name, values


def cmd_sweep(args):
    from .. import batch
    from ..sim import experiment
    if args.experiment not in (0, 1, 2, 3, 4):
        raise CLIError(f"--experiment: expected 1..4 (Table III) or 0, got {args.experiment}")
    if not args.vary:
        raise CLIError("--vary: name at least one parameter, e.g. --vary gas.k=1e3:3.2e4:20")
    grid = {}
    for text in args.vary:
        name, values = _vary(text)
        if name in grid:
            raise CLIError(f"--vary: {name} given twice")
        grid[name] = values
    runs = math.prod(len(v) for v in grid.values())
    if runs > MAX_RUNS:
        raise CLIError(f"--vary: {runs} runs, more than {MAX_RUNS} (the most one command "
                       f"starts)")
    metrics = tuple(m.strip() for m in args.metrics.split(",") if m.strip())
    check_batch_args(args)
    if args.checkpoint is not None:
        try:                            # before any cluster starts or any run
            batch._check_checkpoint(args.checkpoint)
        except (TypeError, ValueError) as e:
            raise CLIError(f"--{e}") from None
    if len(grid) == 2:
        need_matplotlib()
    folder = out_dir(args.out)
    config = experiment(args.experiment)
    with scheduler_executor(args.scheduler, args.threads, args.scheduler_timeout) as executor:
        try:
            s = batch.sweep_hop(config, grid, metrics or batch.DEFAULT_METRICS, args.duration,
                                executor=executor, threads=args.threads, chunk=args.chunk,
                                checkpoint=args.checkpoint, progress=True)
        except (TypeError, ValueError) as e:
            raise CLIError(str(e)) from None
        except OSError as e:            # the checkpoint could not be written mid-sweep
            raise CLIError(f"--checkpoint: {e}") from None
    files = [os.path.join(folder, "sweep.npz"), os.path.join(folder, "sweep.csv")]
    s.to_npz(files[0])
    s.to_csv(files[1])
    if len(grid) == 2:
        from .. import plot_hop
        fig = plot_hop.sweep_map(s, contours=[c for c in ("duty_factor", "ground_clearance")
                                              if c in s.metrics])
        files.append(os.path.join(folder, "sweep_map.png"))
        fig.savefig(files[-1], dpi=120)
    summary = s.summary()
    summary["files"] = files
    wall = s.info["wall_time"]
    summary["wall_time_s"] = wall
    if args.json:
        json.dump(summary, sys.stdout, indent=2)
        print()
        return 0
    print(f"{runs} runs of {args.duration:g} s over {' x '.join(s.names)} "
          f"({s.info['computed_chunks']} chunks computed, {s.info['resumed_chunks']} resumed) "
          f"in {wall:.1f} s")
    print(f"failed: {summary['failed']}, not hopping: {summary['not_hopping']}")
    best = summary.get("least_energy_hopping")
    if best:
        print("least energy among hopping runs: " +
              ", ".join(f"{k} = {v:.6g}" for k, v in best.items()))
    for f in files:
        print(f"wrote {f}")
    return 0


def register(sub):
    p = sub.add_parser("sweep", help="simulate the hopper over a grid of design parameters",
                       description="Simulate the hopper at every point of a grid of design "
                       "parameters and write NPZ, CSV and (2-D) a heat map.")
    p.add_argument("--experiment", type=int, default=4, help="Table III run (default 4)")
    p.add_argument("--vary", action="append", metavar="NAME=LO:HI:N",
                   help="an axis: N values from LO to HI (or NAME=V1,V2,...); repeat for more")
    p.add_argument("--metrics", default=",".join(("energy.leg", "duty_factor",
                                                  "ground_clearance", "max_voltage")),
                   help="comma-separated metrics (biobiped.batch.SWEEP_METRICS)")
    p.add_argument("--out", default="sweep", metavar="DIR", help="output folder (sweep)")
    add_batch_args(p, SCHEDULER_TIMEOUT)
    p.set_defaults(func=cmd_sweep)

"""``biobiped ablate``: which structures are essential? (biobiped.ablate)

    biobiped ablate [--model M] [--experiment N] [--structures pl,ta,gas,rf,bf]
                    [--motors knee,ankle | --motors none] [--duration 10] [--threads N]
                    [--scheduler tcp://HOST:PORT | local]
                    [--chunk N] [--checkpoint FILE] [--max-runs N] [--out DIR] [--json]

Simulates the model with every subset of the chosen structures (default PL, TA, GAS, RF and
BF) removed from both legs and of the chosen motors (default the knee's and the ankle's;
``none``: no motor axis) switched off on both legs (motor_mode "none": the motor's u-SEA a
passive spring, its pulley held at the stretched set-point), 2**(structures + motors) runs,
and prints the ranked table: hopping runs by energy
consumed per leg first, then the runs that do not hop, then failures with their reason. A run
hops when leg 0 has at least one flight phase per two cycles after the transient and its hop
height is positive (docs/ablation.md). ``--model`` is a model file or a shipped model's name
(default biobiped1), ``--experiment N`` its variant ``runN`` (Table III's runs for BioBiped1);
a chosen structure the variant does not attach takes its parameters from the file's base. With
``--out DIR``: ablation.json, ablation.md (the table) and ablation.png (energy against the
structures present, hopping runs marked).
"""
from __future__ import annotations

import json
import os
import sys

from ._common import (CLIError, add_batch_args, check_batch_args, load_model_option,
                      need_matplotlib, out_dir, plain, scheduler_executor)

#: Seconds to wait for a Dask scheduler (--scheduler-timeout).
SCHEDULER_TIMEOUT = 3.0


def _names(text, option):
    names = [s.strip().lower() for s in text.split(",")]
    if not text.strip() or any(not s for s in names):
        raise CLIError(f"{option}: expected comma-separated names, got {text!r}")
    return names


def _load(model, experiment):
    from ..model import load_model
    base = load_model_option(model)
    if experiment is None:
        return base, base
    variant = f"run{experiment}"
    try:
        return load_model(model, variant=variant), base
    except ValueError as e:
        raise CLIError(f"--experiment: {model} has no variant {variant!r} ({e})") from None


def cmd_ablate(args):
    from .. import ablation, batch
    from ..structures import STRUCTURES
    from ..structures import JOINTS
    try:
        motors = [] if args.motors.strip().lower() == "none" else _names(args.motors, "--motors")
        ablation._check_names(motors, "--motors", JOINTS, "a joint's motor", " (or none)")
        structures = _names(args.structures, "--structures")
        ablation._check_names(structures, "--structures", STRUCTURES, "a structure")
    except ValueError as e:
        raise CLIError(str(e)) from None
    limit = args.max_runs if args.max_runs is not None else batch.MAX_RUNS
    if limit < 1:
        raise CLIError(f"--max-runs: expected an int >= 1, got {limit}")
    n = 2 ** (len(structures) + len(motors))
    if n > limit:
        raise CLIError(f"--structures: {len(structures)} structures and {len(motors)} motors "
                       f"make {n} subsets, more than --max-runs {limit}")
    check_batch_args(args)
    if args.checkpoint is not None:
        try:
            batch._check_checkpoint(args.checkpoint)
        except (TypeError, ValueError) as e:
            raise CLIError(f"--{e}") from None
    folder = None
    if args.out is not None:
        need_matplotlib()
        folder = out_dir(args.out)
    config, base = _load(args.model, args.experiment)
    with scheduler_executor(args.scheduler, args.threads, args.scheduler_timeout) as executor:
        try:
            a = ablation.ablate(config, structures, motors, duration=args.duration, source=base,
                                executor=executor, threads=args.threads, chunk=args.chunk,
                                checkpoint=args.checkpoint, progress=not args.json,
                                max_runs=limit)
        except ValueError as e:
            raise CLIError(f"--{e}") from None
        except OSError as e:
            raise CLIError(f"--checkpoint: {e}") from None
    summary = a.to_dict()
    summary["model"] = args.model
    summary["experiment"] = args.experiment
    files = []
    if folder is not None:
        files = [os.path.join(folder, n) for n in ("ablation.json", "ablation.md",
                                                   "ablation.png")]
        summary["files"] = files
        with open(files[0], "w") as f:
            json.dump(summary, f, indent=1)
        with open(files[1], "w") as f:
            f.write(a.table() + "\n")
        a.figure().savefig(files[2], dpi=110)
    if args.json:
        json.dump(summary, sys.stdout, indent=1)
        print()
        return 0
    print(f"{args.model}{'' if args.experiment is None else f' run {args.experiment}'}: "
          f"{len(a.rows)} subsets of {', '.join(structures)}"
          f"{' and the motors of ' + ', '.join(motors) if motors else ''}, "
          f"{args.duration:g} s each, in "
          f"{a.info['wall_time']:.1f} s; {summary['hopping']} hop, {summary['failed']} failed "
          f"(hops: >= {a.min_flights} flights of leg 0 and hop height > 0)")
    print(a.table())
    for f in files:
        print(f"wrote {f}")
    return 0


def register(sub):
    p = sub.add_parser("ablate", help="which structures and motors are essential: every subset, ranked",
                       description=plain(__doc__.split("\n\n", 2)[2]))
    p.add_argument("--model", default="biobiped1",
                   help="model file or shipped model name (default: %(default)s)")
    p.add_argument("--experiment", type=int, default=None, metavar="N",
                   help="the model's variant runN (BioBiped1: Table III's run; default: the "
                   "file's base)")
    p.add_argument("--structures", default="pl,ta,gas,rf,bf",
                   help="comma-separated structures to vary (default: %(default)s)")
    p.add_argument("--motors", default="knee,ankle", metavar="knee,ankle",
                   help="joints whose motors are varied on and off (default: %(default)s; "
                   "none: no motor axis)")
    p.add_argument("--max-runs", type=int, default=None, metavar="N",
                   help="most subsets to run (default: biobiped.batch.MAX_RUNS)")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="write ablation.json, ablation.md and ablation.png into DIR")
    add_batch_args(p, SCHEDULER_TIMEOUT)
    p.set_defaults(func=cmd_ablate)

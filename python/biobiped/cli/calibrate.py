"""``biobiped calibrate``: can any plausible parameter set reproduce Table V? (docs/calibration.md)

    biobiped calibrate [--budget N] [--json] [--out DIR] [--hypothesis G/A/U/R ...]
                       [--seed S] [--threads T]

Fits every structural hypothesis (gear model x AP numbering x gain unit x set-point rule) to
runs 1-3 within physical bounds (biobiped.calibration, docs/calibration.md), predicts the
held-out findings, and prints the verdict (``--json``: the report as JSON, one record per
hypothesis). ``--out DIR`` writes calibration.json, calibration.md and the figures there.
``--budget`` is evaluations of runs 1-3 per hypothesis (the full study: 400; a few for a
quick run).
"""
from __future__ import annotations

import os
import sys

from ._common import CLIError, need_matplotlib, out_dir


def _budget(text):
    try:
        n = int(text)
    except ValueError:
        n = 0
    if not 2 <= n <= 100000:
        raise CLIError(f"--budget: expected evaluations per hypothesis, 2..100000, got {text!r}")
    return n


def _int_option(option, text, low, high=None):
    """The int ``text`` of ``option`` within [low, high], else a one-line CLIError."""
    rule = f"an int {low}..{high}" if high is not None else f"an int >= {low}"
    try:
        n = int(text)
    except (TypeError, ValueError):
        raise CLIError(f"{option}: expected {rule}, got {text!r}") from None
    if n < low or (high is not None and n > high):
        raise CLIError(f"{option}: expected {rule}, got {n}")
    return n


def cmd_calibrate(args):
    from .. import calibration as cal
    budget = _budget(args.budget) if args.budget is not None else cal.DEFAULT_BUDGET
    threads = _int_option("--threads", args.threads, 1, 64)
    seed = _int_option("--seed", args.seed, 0)
    try:
        hyps = ([cal.Hypothesis.parse(h) for h in args.hypothesis] if args.hypothesis
                else list(cal.HYPOTHESES))
    except ValueError as e:
        raise CLIError(str(e)) from None
    folder = out_dir(args.out) if args.out else None
    if folder:
        need_matplotlib()

    def progress(done, total, f):
        if not args.json:
            print(f"  [{done}/{total}] {f.hypothesis.name}: residual "
                  f"{f.score.get('objective') or float('nan'):.0f}, {f.evaluations} "
                  f"evaluations, {f.seconds:.0f} s", file=sys.stderr, flush=True)

    report = cal.calibrate(hyps, budget, seed=seed, threads=threads,
                           progress=progress, history=bool(folder))
    text = report.to_json()
    if folder:
        with open(os.path.join(folder, "calibration.json"), "w") as fh:
            fh.write(text)
        figs = cal.figures(report, folder)
        with open(os.path.join(folder, "calibration.md"), "w") as fh:
            fh.write(cal.to_markdown(report))
            for name in figs:
                fh.write(f"\n![{os.path.basename(name)}]({os.path.basename(name)})\n")
    if args.json:
        print(text)
    else:
        v = report.verdict()
        print(cal.to_markdown(report))
        if v["reproduced_by"]:
            print("verdict: reproduced by " + ", ".join(v["reproduced_by"]))
        else:
            m = v["min_E3/E2_with_E2/E1_within_15"]
            print(f"verdict: no hypothesis reproduces Table V; closest {v['closest']} "
                  f"(residual {v['closest_residual']:.0f}); lowest E3/E2 with E2/E1 within "
                  f"15 %: {'none' if m is None else f'{m:.2f}'} (paper 0.775)")
    return 0


def register(subparsers):
    c = subparsers.add_parser("calibrate", help="fit every structural hypothesis to Table V "
                              "and say whether any reproduces it")
    c.add_argument("--budget", default=None, help="evaluations of runs 1-3 per hypothesis "
                   "(default: the full study's)")
    c.add_argument("--json", action="store_true", help="print the report as JSON")
    c.add_argument("--out", default=None, help="write calibration.json, calibration.md and "
                   "figures to this folder")
    c.add_argument("--hypothesis", action="append", default=None, metavar="G/A/U/R",
                   help="only this hypothesis, e.g. physical/near-first/voltage/own "
                   "(repeatable)")
    c.add_argument("--seed", default="1", help="random seed of the Latin hypercube, an int >= 0 "
                   "(default 1)")
    c.add_argument("--threads", default="2", help="worker threads, 1..64 (default 2)")
    c.set_defaults(func=cmd_calibrate)

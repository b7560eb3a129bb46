"""``biobiped curves``: the paper's Fig. 5 and 6 as image files, with the data behind them.

    biobiped curves --out DIR [--format png,pdf,svg] [--points N] [--json]
    biobiped curves --model M --structure NAME [--leg left|right] --out DIR [...]

writes ``fig5.<fmt>`` and ``fig6.<fmt>`` for every format, and ``fig5.csv`` and ``fig6.csv``:
the plotted numbers in long form (one row per point, one column per axis and quantity, in the
plots' units, named in the header). CSV, not NPZ, because these tables are small (under 1 MB)
and open in any spreadsheet, plotting tool or language without numpy; the same arrays in SI
units and full precision are one call away in Python (:func:`biobiped.curves.fig5`).

With ``--structure NAME``: the characteristic curves of the structure called NAME in the model
file ``--model`` (a path or a shipped model's name, default biobiped1) on leg ``--leg`` (a leg's
name in the file, default the first that declares it): its joint torque (both joints of a
biarticular one), the motor torque of a u-SEA or b-SEA, the tendon force and lever, against the
first joint's angle over its limits, one curve per value of the second input (the motor angle,
or the second joint's angle). Writes ``NAME_LEG.<fmt>`` and ``NAME_LEG.csv``
(:func:`biobiped.curves.structure_curves`).
"""
from __future__ import annotations

import json
import os

import numpy as np

from .. import curves
from ._common import (CLIError, load_model_option, need_matplotlib as _need_matplotlib,
                      out_dir as _out_dir, plain)

FORMATS = ("png", "pdf", "svg")


def _formats(text):
    formats = [f.strip().lower() for f in text.split(",") if f.strip()]
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise CLIError(f"--format: {', '.join(bad) or repr(text)} is not one of "
                       f"{', '.join(FORMATS)} (give a comma-separated list)")
    return tuple(dict.fromkeys(formats))


def _points(text):
    try:
        n = int(text)
    except ValueError:
        n = 0
    if not 2 <= n <= 2001:
        raise CLIError(f"--points: expected an integer from 2 to 2001, got {text!r}")
    return n


def _range(arr, scale=1.0):
    return [float(arr.values.min() * scale), float(arr.values.max() * scale)]


def write_figures(out_dir, formats=("png",), points=91) -> dict:
    """Compute Fig. 5 and 6, write them to ``out_dir`` in each of ``formats`` with their CSV
    data, and return a summary: the files written, the grid sizes, the torque ranges [N m],
    the lever range [mm] and the slack fraction of Fig. 5's grid."""
    from .. import plot  # matplotlib only here: `import biobiped` does not need it

    d5, d6 = curves.fig5(points), curves.fig6(points)
    files = []
    for name, fig in (("fig5", plot.fig5(d5)), ("fig6", plot.fig6(d6))):
        for fmt in formats:
            files.append(os.path.join(out_dir, f"{name}.{fmt}"))
            fig.savefig(files[-1], dpi=110)
    for name, data in (("fig5", d5), ("fig6", d6)):
        files.append(os.path.join(out_dir, f"{name}.csv"))
        curves.to_csv(files[-1], data.values())
    t5 = d5["tau_joint"]
    return {
        "files": files,
        "fig5": {"grid": dict(zip(t5.names, t5.shape)),
                 "tau_motor_Nm": _range(d5["tau_motor"]), "tau_joint_Nm": _range(t5),
                 "slack_fraction": t5.slack_fraction},
        "fig6": {"grid": dict(zip(d6["tau_joint"].names, d6["tau_joint"].shape)),
                 "theta_deg": float(np.degrees(curves.FIG_THETA)),
                 "tau_motor_Nm": _range(d6["tau_motor"]), "tau_joint_Nm": _range(d6["tau_joint"]),
                 "lever_mm": _range(d6["lever"], 1e3)},
    }


def _print_summary(s):
    f5, f6 = s["fig5"], s["fig6"]
    print(f"Fig. 5: grid q x theta = {f5['grid']['q']} x {f5['grid']['theta']}, motor torque "
          f"{f5['tau_motor_Nm'][0]:.2f} .. {f5['tau_motor_Nm'][1]:.2f} N m, joint torque "
          f"{f5['tau_joint_Nm'][0]:.2f} .. {f5['tau_joint_Nm'][1]:.2f} N m, slack on "
          f"{100 * f5['slack_fraction']:.1f} % of the grid")
    print(f"Fig. 6: AP1..AP5 x {f6['grid']['q']} knee angles at theta = {f6['theta_deg']:g} deg, "
          f"lever {f6['lever_mm'][0]:.1f} .. {f6['lever_mm'][1]:.1f} mm")
    for path in s["files"]:
        print(f"wrote {path}")


def write_structure_figures(out_dir, model, name, leg=None, formats=("png",), points=91):
    """The curves of one structure of a model file (:func:`curves.structure_curves`) as
    images and CSV in ``out_dir``; a JSON-ready summary (files, ranges in SI units)."""
    import matplotlib.pyplot as plt

    from .. import plot
    d = curves.structure_curves(model, name, leg, points)
    arrays = d["arrays"]
    fig, axes = plt.subplots(1, len(arrays), figsize=(4.6 * len(arrays), 4.0), squeeze=False)
    for ax, arr in zip(axes[0], arrays.values()):
        plot.lines(arr, along=arr.names[0], ax=ax)
        ax.set_title(arr.label, fontsize=9)
    fig.suptitle(f"{model.name}: {name} ({d['kind']}, {' - '.join(d['joints'])}) on leg "
                 f"{d['leg']}")
    fig.tight_layout()
    stem = f"{name}_{d['leg']}"
    files = []
    for fmt in formats:
        files.append(os.path.join(out_dir, f"{stem}.{fmt}"))
        fig.savefig(files[-1], dpi=110)
    plt.close(fig)
    files.append(os.path.join(out_dir, f"{stem}.csv"))
    curves.to_csv(files[-1], arrays.values())
    return {"files": files, "model": model.name, "structure": name, "slot": d["slot"],
            "kind": d["kind"], "leg": d["leg"], "joints": d["joints"],
            "ranges": {q: [float(np.min(a.values)), float(np.max(a.values))]
                       for q, a in arrays.items()},
            "units": {q: a.unit for q, a in arrays.items()}}


def _structure(args, formats, points, out):
    model = load_model_option(args.model or "biobiped1")
    try:
        summary = write_structure_figures(out, model, args.structure, args.leg, formats, points)
    except ValueError as e:
        raise CLIError(f"--{e}") from None
    if args.json:
        print(json.dumps(summary, indent=1))
    else:
        print(f"{summary['model']}: {summary['structure']} ({summary['kind']}, "
              f"{' - '.join(summary['joints'])}) on leg {summary['leg']}")
        for q, (lo, hi) in summary["ranges"].items():
            print(f"  {q}: {lo:.4g} .. {hi:.4g} {summary['units'][q]}")
        for path in summary["files"]:
            print(f"wrote {path}")
    return 0


def cmd_curves(args):
    formats, points = _formats(args.format), _points(args.points)
    if args.structure is None and (args.model is not None or args.leg is not None):
        raise CLIError(f"--{'model' if args.model is not None else 'leg'}: needs --structure "
                       f"NAME (the structure whose curves to draw)")
    out = _out_dir(args.out)
    _need_matplotlib()
    if args.structure is not None:
        return _structure(args, formats, points, out)
    summary = write_figures(out, formats, points)
    if args.json:
        print(json.dumps(summary, indent=1))
    else:
        _print_summary(summary)
    return 0


def register(subparsers):
    """Add the ``curves`` subcommand to the ``biobiped`` parser."""
    p = subparsers.add_parser("curves", help="the paper's Fig. 5 and 6 (images and CSV data)",
                              description=plain(__doc__))
    p.add_argument("--out", default="biobiped-curves", help="output folder (default: %(default)s)")
    p.add_argument("--format", default="png",
                   help="image formats, comma-separated from png, pdf, svg (default: png)")
    p.add_argument("--points", default="91",
                   help="grid points along q and theta (default: 91, 1 deg steps)")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.add_argument("--model", default=None, metavar="M",
                   help="with --structure: a model file or shipped model (default biobiped1)")
    p.add_argument("--structure", default=None, metavar="NAME",
                   help="draw this structure of the model file (its name in the file)")
    p.add_argument("--leg", default=None, metavar="LEG",
                   help="with --structure: the leg's name in the file (default: the first "
                   "that declares it)")
    p.set_defaults(func=cmd_curves)

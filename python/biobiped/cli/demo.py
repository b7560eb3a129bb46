"""``biobiped demo``: the main job on the built-in BioBiped1 defaults: the knee table, Fig. 5/6,
Table V and experiment 3's plots and animation."""
from __future__ import annotations

import os

from ._common import out_dir as _out_dir
from .table import _print_knee_table, knee_table


def cmd_demo(args):
    out = _out_dir(args.out)
    q, rows = knee_table(66.0)
    _print_knee_table(q, rows, 66.0)
    path = os.path.join(out, "knee_table.csv")
    with open(path, "w") as f:
        f.write("q_deg," + ",".join(f"ap{ap}_tau_joint,ap{ap}_tau_motor,ap{ap}_lever_m" for ap in rows) + "\n")
        for i, qi in enumerate(q):
            f.write(f"{qi:g}," + ",".join(f"{e.tau_joint[i]:.6g},{e.tau_motor[i]:.6g},{e.lever[i]:.6g}"
                                          for e in rows.values()) + "\n")
    print(f"\nwrote {path}")
    from .curves import write_figures
    from .hop import write_demo

    for path in write_figures(out)["files"]:
        print(f"wrote {path}")
    print("\nTable V: the hopping experiments 1-4 (10 s each), and experiment 3's plots")
    for path in write_demo(out):
        print(f"wrote {path}")
    print(f"\nEverything is in {out}/.")
    return 0


def register(subparsers):
    d = subparsers.add_parser("demo", help="the main job on the built-in BioBiped1 defaults")
    d.add_argument("--out", default="biobiped-demo", help="output folder (default: %(default)s)")
    d.set_defaults(func=cmd_demo)

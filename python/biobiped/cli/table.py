"""``biobiped table``: the VAS knee characteristic table for AP1..AP5 (the setting of the
paper's Fig. 6)."""
from __future__ import annotations

import json
import sys

import numpy as np

from .. import presets
from ._common import DEG, finite_float


def knee_table(theta_deg=66.0, q0_deg=-90.0, step_deg=10.0):
    """Joint torque, motor torque and lever length of the VAS over the knee angle for AP1..AP5
    (the setting of the paper's Fig. 6). Returns (q_deg, {ap: evaluation})."""
    q = np.arange(-90.0, 0.0 + 1e-9, step_deg)
    rows = {}
    for ap in range(1, 6):
        s = presets.vas(ap=ap, q0=q0_deg * DEG)
        rows[ap] = s.evaluate(q * DEG, theta_deg * DEG)
    return q, rows


def _print_knee_table(q, rows, theta_deg, out=sys.stdout):
    print(f"VAS u-SEA at theta = {theta_deg:g} deg, k = 15 N/mm, q0 = -90 deg "
          "(tau_J, tau_M in N m; lever in mm)", file=out)
    head = f"{'q [deg]':>8}" + "".join(f" | {'AP%d' % ap:>4} tau_J  tau_M  lever" for ap in rows)
    print(head, file=out)
    for i, qi in enumerate(q):
        line = f"{qi:8.0f}"
        for ap, e in rows.items():
            line += f" | {e.tau_joint[i]:10.2f} {e.tau_motor[i]:6.1f} {1000 * e.lever[i]:6.1f}"
        print(line, file=out)


def cmd_table(args):
    q, rows = knee_table(args.theta)
    if args.json:
        print(json.dumps({"q_deg": q.tolist(), "theta_deg": args.theta,
                          "ap": {str(ap): {"tau_joint": e.tau_joint.tolist(),
                                           "tau_motor": e.tau_motor.tolist(),
                                           "lever_m": e.lever.tolist()} for ap, e in rows.items()}},
                         indent=1))
    else:
        _print_knee_table(q, rows, args.theta)
    return 0


def register(subparsers):
    t = subparsers.add_parser("table", help="VAS knee characteristic table for AP1..AP5")
    t.add_argument("--theta", type=finite_float("--theta"), default=66.0,
                   help="motor angle [deg] (default: 66)")
    t.add_argument("--json", action="store_true", help="print JSON instead of a table")
    t.set_defaults(func=cmd_table)

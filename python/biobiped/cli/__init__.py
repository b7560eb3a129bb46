"""The biobiped command line.

Commands:
    biobiped demo [--out DIR]      the main job on the built-in BioBiped1 defaults: knee table,
                                   Fig. 5/6, Table V and experiment 3's plots and animation
    biobiped table [--json]        knee characteristic table of the VAS for AP1..AP5
    biobiped curves ...            the paper's Fig. 5 and 6 as image files and data
    biobiped hop, table5 ...       the paper's hopping experiments (Section V)
    biobiped optimize PROBLEM ...  design optimization on NLopt
    biobiped sweep --vary ...      the hopper over a grid of design parameters (NPZ, CSV, map)
    biobiped calibrate [--budget N] fit every reading of the paper to Table V
    biobiped export mjcf --experiment N -o robot.xml   the model as MuJoCo's MJCF
    biobiped ablate [--experiment N] [--structures pl,ta,...] [--motors knee,ankle]
                                   every subset of the structures and motors, ranked: which
                                   are essential? (docs/ablation.md)

One module per command in this package, each with a ``register(subparsers)`` function that
adds its parsers (see ``COMMAND_MODULES``); what they share is in ``_common``, which imports
nothing of the package, so there is no import cycle.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from ._common import DEG, CLIError, need_matplotlib, out_dir
from .table import _print_knee_table, cmd_table, knee_table
from .demo import cmd_demo

# The names this module had when it was one file.
_out_dir = out_dir
_need_matplotlib = need_matplotlib

#: Modules that add commands, in help order.
COMMAND_MODULES = ("biobiped.cli.curves", "biobiped.cli.hop", "biobiped.cli.optimize",
                   "biobiped.cli.demo", "biobiped.cli.table", "biobiped.cli.sweep",
                   "biobiped.cli.calibrate", "biobiped.cli.export", "biobiped.cli.ablate")
_SUBCOMMAND_MODULES = COMMAND_MODULES

__all__ = ["main", "build_parser", "CLIError", "knee_table", "cmd_table", "cmd_demo", "DEG"]


def build_parser():
    p = argparse.ArgumentParser(
        prog="biobiped", description="Analytic models and simulation of BioBiped's "
        "tendon-driven, series-elastic legs (Radkhah, Lens and von Stryk, IROS 2012).")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return p


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return args.func(args)
    except CLIError as e:
        print(f"biobiped {args.command}: {e}", file=sys.stderr)
        return 2

"""``biobiped export mjcf``: a simulator model as MuJoCo's MJCF (docs/mujoco.md).

Writing the file needs no mujoco package; ``--check`` compiles it with MuJoCo (the extra
``biobiped[mujoco]``)."""
from __future__ import annotations

import os
import warnings

from ._common import CLIError

TRUNK_MODES = {"fixed": 0, "vertical": 1, "planar": 2, "boom": 3}


def cmd_export_mjcf(args):
    from .. import sim
    from .. import mujoco as bm
    if args.model is not None:
        if args.experiment is not None:
            raise CLIError("MODEL and --experiment: give one of them")
        from ..model import load_model
        try:
            cfg = load_model(args.model, args.variant)
        except FileNotFoundError:
            raise CLIError(f"MODEL: no model file or shipped model {args.model!r}") from None
        except ValueError as e:
            raise CLIError(f"MODEL: {e}") from None
    else:
        if args.variant is not None:
            raise CLIError("--variant: needs MODEL (a model file or a shipped model's name)")
        cfg = sim.experiment(3 if args.experiment is None else args.experiment)
    what = args.model if args.model is not None else f"experiment {cfg.experiment}"
    if args.trunk_mode is not None:
        cfg.trunk_mode = TRUNK_MODES[args.trunk_mode]
        if cfg.trunk_mode == 0 and cfg.trunk_height <= 0:
            raise CLIError(f"--trunk-mode fixed: {what} starts on the "
                           f"ground (trunk_height {cfg.trunk_height:g}); a held trunk needs a "
                           "height > 0")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", bm.ExportWarning)
        xml = bm.export(cfg)
    for w in caught:
        if issubclass(w.category, bm.ExportWarning):
            print(f"biobiped export mjcf: not exact: {w.message}")
    if args.check:
        try:
            import mujoco
        except ImportError:
            raise CLIError(bm.INSTALL_HINT) from None
        model = mujoco.MjModel.from_xml_string(xml)
        print(f"biobiped export mjcf: MuJoCo {mujoco.__version__} loads it: nq {model.nq}, "
              f"nv {model.nv}, {model.ntendon} tendons, {model.nu} actuators")
    out = args.output
    d = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(d):
        raise CLIError(f"-o: the folder {d!r} does not exist")
    try:
        with open(out, "w", encoding="utf-8") as f:
            f.write(xml)
    except OSError as e:
        raise CLIError(f"-o: cannot write {out!r}: {e.strerror}") from None
    print(f"biobiped export mjcf: wrote {out}")
    if not args.check:
        try:
            import mujoco  # noqa: F401
        except ImportError:
            print(f"biobiped export mjcf: to load or simulate it, {bm.INSTALL_HINT}")
    return 0


def register(subparsers):
    p = subparsers.add_parser("export", help="export a model to another engine's format")
    sub = p.add_subparsers(dest="format", metavar="FORMAT", required=True)
    m = sub.add_parser("mjcf", help="MuJoCo's MJCF (docs/mujoco.md)")
    m.add_argument("model", nargs="?", default=None, metavar="MODEL",
                   help="a model file or a shipped model's name (biobiped1, "
                        "biobiped1_no_ankle_motors, biobiped1_rigid, biobiped1_planar)")
    m.add_argument("--variant", default=None, help="one of MODEL's variants (e.g. run3)")
    m.add_argument("--experiment", type=int, choices=range(5), default=None, metavar="N",
                   help="the paper's experiment 0..4 instead of MODEL (default: 3)")
    m.add_argument("--trunk-mode", choices=tuple(TRUNK_MODES), default=None,
                   help="override the experiment's trunk mode")
    m.add_argument("-o", "--output", required=True, help="the MJCF file to write")
    m.add_argument("--check", action="store_true",
                   help="compile the file with MuJoCo before writing it (needs mujoco)")
    m.set_defaults(func=cmd_export_mjcf)

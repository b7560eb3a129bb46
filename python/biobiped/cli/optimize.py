"""``biobiped optimize PROBLEM``: design optimization on NLopt.

    biobiped optimize fit-knee [--algorithm A] [--budget N] [--seed S] [--json] [--out DIR]
                               [--progress | --no-progress]
    biobiped optimize hop-energy [--experiment {3,4}] [--limits {start,paper,none}]
                                 [--duration T] + the same options

Each problem is a function ``add_<problem>(sub)`` in :data:`PROBLEMS` that adds its parser to
the ``optimize`` sub-subparsers, with :func:`add_common_arguments` for the shared options and
``set_defaults(func=...)``; its command runs the problem with :class:`ProgressBar` as the
progress callback and reports through :func:`report`. docs/design.md, "Adding a problem".
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys

import numpy as np

from .. import _progress, design
from ._common import CLIError, out_dir as _out_dir


class ProgressBar:
    """A one-line progress bar on stderr (:class:`biobiped._progress.Bar`), usable as the
    ``progress=`` callback of the :mod:`biobiped.design` functions:
    ``fit-knee [#######.....] 412/1000  41%  best 4.11  0.3 s, ETA 0.4 s``.

    ``enabled`` None (the default) draws only when the stream is a terminal, True always.
    Redraws at most ten times a second; :meth:`close` ends the line.
    """

    def __init__(self, label, total=0, enabled=None, stream=None, width=28):
        self.label, self.total = label, int(total)
        self._bar = _progress.Bar(self.total, label, enabled, stream, width=width,
                                  noun="evaluations")

    @property
    def enabled(self):
        return self._bar.enabled

    def __call__(self, p):
        if self._bar.enabled:
            self._bar.total = self.total or p.budget
            best = p.best_objective
            self._bar.update(p.evaluation + 1,
                             f"best {best:.6g}" if math.isfinite(best) else "best -")
        return False

    def close(self):
        self._bar.close()


def add_common_arguments(p, budget):
    """The options every problem takes: --algorithm, --budget, --seed, --json, --out,
    --progress / --no-progress."""
    p.add_argument("--algorithm", default=None, metavar="NAME",
                   help="NLopt algorithm, e.g. LD_SLSQP, LD_MMA, LN_COBYLA, GN_ISRES, "
                        "LN_AUGLAG (default: the problem's)")
    p.add_argument("--budget", type=int, default=budget, metavar="N",
                   help="evaluation budget (default: %(default)s)")
    p.add_argument("--seed", type=int, default=1, help="seed of the stochastic algorithms "
                   "(default: %(default)s)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--out", metavar="DIR", help="write plots (PNG) to DIR")
    bar = p.add_mutually_exclusive_group()
    bar.add_argument("--progress", dest="progress", action="store_true", default=None,
                     help="draw a progress bar on stderr (default: only on a terminal)")
    bar.add_argument("--no-progress", dest="progress", action="store_false")


def run_problem(args, label, solve):
    """Call ``solve(progress)`` with a progress bar for ``args``; turn argument errors into
    CLIError. Returns the result, or None after printing an optimizer failure."""
    if args.budget < 1:
        raise CLIError("--budget: must be at least 1")
    bar = ProgressBar(label, args.budget, enabled=args.progress)
    try:
        return solve(bar)
    except (TypeError, ValueError) as e:
        raise CLIError(str(e)) from None
    except design.OptimizationError as e:
        bar.close()  # end the bar's line before the message
        print(f"biobiped optimize {label}: the optimizer failed: {e} (status {e.status})",
              file=sys.stderr)
        return None
    finally:
        bar.close()


def report(result, args, extra, text_lines, plots):
    """Print a result (JSON with the common keys and ``extra``, or text) and write ``plots``
    (name -> function(figure, result)) to ``args.out``; returns the exit status."""
    out = _out_dir(args.out) if args.out else None
    doc = {"algorithm": result.algorithm, "local_algorithm": result.local_algorithm,
           "status": result.status, "message": result.message,
           "start_objective": result.start_objective, "best_objective": result.objective,
           "evaluations": result.evaluations, "seconds": result.seconds,
           "constraints_satisfied": result.constraints_satisfied,
           "max_violation": result.max_violation, "parameters": result.x,
           "start_parameters": result.x0}
    doc.update(extra)
    written = []
    if out:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        for name, draw in plots.items():
            fig = plt.figure(figsize=(6.4, 4.2))
            draw(fig, result)
            path = os.path.join(out, name)
            fig.tight_layout()
            fig.savefig(path, dpi=120)
            plt.close(fig)
            written.append(path)
        doc["plots"] = written
    if args.json:
        print(json.dumps(doc, indent=1))
    else:
        for line in text_lines:
            print(line)
        for path in written:
            print(f"wrote {path}")
    return 0


def plot_convergence(fig, result):
    """The best objective so far against the evaluation number (log scale)."""
    ax = fig.add_subplot()
    best = result.history.best()
    ax.semilogy(np.arange(1, len(best) + 1), best, color="C0", label="best so far")
    ax.semilogy(np.arange(1, len(best) + 1), result.history.f, ".", ms=2, color="C7",
                label="evaluated")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("objective")
    ax.set_title(f"{result.algorithm}: {result.evaluations} evaluations, {result.status}")
    ax.legend()


# ---- fit-knee -------------------------------------------------------------------------------

FIT_KNEE_HELP = """Fit BioBiped1's knee u-SEA (VAS) to the torque-angle curve of a spring leg.

Target: the knee extensor torque that makes the leg (hip to ankle) a linear spring of a
spring-mass hopper with the paper's figures: 10 kg, hopping cycle 0.4 s, duty factor 0.30
(run 3), so contact lasts 0.12 s and each of the two legs needs k = m (pi / t_c)^2 / 2 =
3427 N/m; the knee alone holds it, tau = k (r(0) - r(q)) l1 l2 sin(-q) / r(q), over the knee
flexion such a leg reaches at its half-sine peak force (0 to -60 deg). The VAS starts from
Table III (15 N/mm, AP5) with the motor at theta = 0 and the rest angle at the straight knee,
and varies k, the attachment point (kept 36.4 to 66.5 mm from the knee, the AP1..AP5 bar) and
q0. See docs/design.md."""


def cmd_fit_knee(args):
    r = run_problem(args, "fit-knee", lambda bar: design.fit_knee(
        args.algorithm, maxeval=args.budget, seed=args.seed, progress=bar))
    if r is None:
        return 1
    q_deg = np.degrees(np.linspace(*design.FIT_KNEE_RANGE, len(r.target)))
    x = r.x
    extra = {"target": "spring leg: 3427 N/m per leg (10 kg, 0.4 s cycle, duty factor 0.30), "
                       "knee 0 to -60 deg",
             "leg_stiffness_n_per_m": design.spring_leg_stiffness(),
             "rms_error_nm": r.rms_error,
             "max_error_nm": float(np.max(np.abs(r.fitted - r.target))),
             "attach_radius_m": math.hypot(x["attach_x"], x["attach_y"]),
             "units": {"k": "N/m", "attach_x": "m", "attach_y": "m", "q0": "rad",
                       "objective": "N^2 m^2"}}
    lines = [f"fit-knee: {r.algorithm}, {r.evaluations} evaluations, {r.seconds * 1e3:.1f} ms, "
             f"{r.status}",
             f"  objective {r.start_objective:.6g} -> {r.objective:.6g} (N m)^2, rms error "
             f"{r.rms_error:.3g} N m, constraints "
             f"{'hold' if r.constraints_satisfied else 'VIOLATED'}",
             f"  k       {r.x0['k'] / 1000:8.3f} -> {x['k'] / 1000:8.3f} N/mm",
             f"  attach  ({1000 * r.x0['attach_x']:.1f}, {1000 * r.x0['attach_y']:.1f}) -> "
             f"({1000 * x['attach_x']:.1f}, {1000 * x['attach_y']:.1f}) mm, "
             f"{1000 * extra['attach_radius_m']:.1f} mm from the knee",
             f"  q0      {math.degrees(r.x0['q0']):8.2f} -> {math.degrees(x['q0']):8.2f} deg"]

    def curves(fig, res):
        ax = fig.add_subplot()
        ax.plot(q_deg, res.target, "k-", lw=2, label="target: spring leg")
        ax.plot(q_deg, res.start_values, "C7--", label="start (Table III VAS, q0 = 0)")
        ax.plot(q_deg, res.fitted, "C0-", label=f"fitted (rms {res.rms_error:.2f} N m)")
        ax.set_xlabel("knee angle q [deg]")
        ax.set_ylabel("knee torque [N m]")
        ax.legend()

    return report(r, args, extra, lines, {"fit_knee_curves.png": curves,
                                          "fit_knee_convergence.png": plot_convergence})


def add_fit_knee(sub):
    p = sub.add_parser("fit-knee", help="fit the knee u-SEA to a spring-leg torque curve",
                       description=FIT_KNEE_HELP,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    add_common_arguments(p, budget=1000)
    p.set_defaults(func=cmd_fit_knee)


# ---- hop-energy ------------------------------------------------------------------------------

HOP_ENERGY_HELP = """Minimise the energy of hopping (run 4 or 3) under hopping constraints.

Every evaluation simulates the hopper for --duration seconds (default 10, as Table V) with the
design on both legs. Objective: the energy one leg consumes (Table V's hip + knee + ankle,
eq. (27), positive power only). Constraints: each leg's duty factor <= duty_max, each leg's
ground clearance >= clearance_min, and the PD controllers never demand more than the 24 V
supply (no motor saturates). --limits start (default) takes duty_max and clearance_min from
Table III's design itself (hop no worse than it); --limits paper from Table V's figures (run 3:
0.30 and 13 cm, run 4: 0.29 and 14 cm; Table III's design does not meet them in this model, so
a global algorithm such as GN_ISRES serves better); --limits none keeps the voltage only.

Variables: run 4 the GAS stiffness (1 to 32 N/mm) and its heel attachment point (x in -60 to
-20 mm, y in -40 to 0 mm in the ankle frame); run 3 (no GAS) the VAS and SOL stiffnesses.
Default algorithm LN_COBYLA. See docs/design.md, "The hop-energy problem"."""


def _display_unit(name):
    """Scale and unit to show a variable in: N/mm for stiffnesses, mm for lengths."""
    unit = design._param_unit(name)
    return (1e-3, "N/mm") if unit == "N/m" else (1e3, "mm") if unit == "m" else (1.0, unit)


def cmd_hop_energy(args):
    if args.duration <= 0 or not math.isfinite(args.duration):
        raise CLIError(f"--duration: must be a positive number of seconds (got {args.duration})")
    r = run_problem(args, "hop-energy", lambda bar: design.hop_energy(
        args.experiment, args.algorithm, maxeval=args.budget, duration=args.duration,
        limits=args.limits, seed=args.seed, progress=bar))
    if r is None:
        return 1
    start, best = r.figures("start"), r.figures()
    joints = ("hip", "knee", "ankle")
    extra = {"experiment": args.experiment, "duration_s": r.duration, "limits": r.limits,
             "limits_from": args.limits, "start": start, "answer": best,
             "energy_per_joint_J": {
                 "start": dict(zip(joints, map(float, r.start_metrics["energy_joint"]))),
                 "answer": dict(zip(joints, map(float, r.metrics["energy_joint"])))},
             "energy_saved_J": r.energy_saved, "saved_fraction": r.saved_fraction,
             "answer_constraints": list(r.answer_constraints),
             "failed_evaluations": r.failed_evaluations,
             "units": {n: design._param_unit(n) for n in r.x} | {"objective": "J"}}
    lim = r.limits
    lines = [f"hop-energy, experiment {args.experiment} ({r.duration:g} s per simulation): "
             f"{r.algorithm}, {r.evaluations} simulations, {r.seconds:.1f} s, {r.status}",
             f"  energy per leg {r.start_objective:.1f} -> {best['energy_J']:.1f} J "
             f"({100 * r.saved_fraction:.1f} % saved), constraints "
             f"{'hold' if r.constraints_satisfied else 'VIOLATED'}",
             f"  duty factor    {start['duty_factor']:.3f} -> {best['duty_factor']:.3f} "
             f"(limit <= {lim['duty_max']:.3f})",
             f"  clearance      {100 * start['ground_clearance_m']:.1f} -> "
             f"{100 * best['ground_clearance_m']:.1f} cm (limit >= "
             f"{100 * lim['clearance_min']:.1f} cm)",
             f"  demanded |u|   {start['max_command_voltage_V']:.1f} -> "
             f"{best['max_command_voltage_V']:.1f} V (limit <= {lim['voltage_max']:g} V)"]
    for name in r.x:
        scale, shown = _display_unit(name)
        lines.append(f"  {name:<14} {r.x0[name] * scale:9.2f} -> {r.x[name] * scale:9.2f} "
                     f"{shown}")
    if r.failed_evaluations:
        lines.append(f"  {r.failed_evaluations} designs could not be simulated (infeasible)")

    def energies(fig, res):
        ax = fig.add_subplot()
        labels = list(joints) + ["leg"]
        s0 = list(res.start_metrics["energy_joint"]) + [res.start_metrics["energy_leg"]]
        s1 = list(res.metrics["energy_joint"]) + [res.metrics["energy_leg"]]
        xs = np.arange(len(labels))
        ax.bar(xs - 0.2, s0, 0.4, color="C7", label="start (Table III)")
        ax.bar(xs + 0.2, s1, 0.4, color="C0", label="optimised")
        ax.set_xticks(xs, labels)
        ax.set_ylabel(f"consumed energy, one leg, {res.duration:g} s [J]")
        f0, f1 = res.figures("start"), res.figures()
        ax.set_title(f"duty {f0['duty_factor']:.3f} -> {f1['duty_factor']:.3f}, clearance "
                     f"{100 * f0['ground_clearance_m']:.1f} -> "
                     f"{100 * f1['ground_clearance_m']:.1f} cm", fontsize=10)
        ax.legend()

    def designs(fig, res):
        ax = fig.add_subplot()
        names = list(res.x)
        h = res.history
        ok = np.all(h.c <= 1e-8, axis=1)
        (sx, ux) = _display_unit(names[0])
        if len(names) == 1:
            xs, ys, ylabel = h.x[:, 0] * sx, h.f, "energy [J]"
        else:
            sy, uy = _display_unit(names[1])
            xs, ys, ylabel = h.x[:, 0] * sx, h.x[:, 1] * sy, f"{names[1]} [{uy}]"
        sc = ax.scatter(xs[ok], ys[ok], c=h.f[ok], cmap="viridis", s=14, label="feasible")
        ax.scatter(xs[~ok], ys[~ok], marker="x", color="C3", s=14, label="infeasible")
        ax.plot(xs[0], ys[0], "k*", ms=12, label="start")
        best_i = int(np.argmin(np.where(ok, h.f, np.inf))) if ok.any() else 0
        ax.plot(xs[best_i], ys[best_i], "*", color="C1", ms=14, mec="k", label="best")
        if ok.any():
            fig.colorbar(sc, ax=ax, label="energy [J]")
        ax.set_xlabel(f"{names[0]} [{ux}]")
        ax.set_ylabel(ylabel)
        ax.set_title("evaluated designs" + (f" (first two of {len(names)} variables)"
                                            if len(names) > 2 else ""))
        ax.legend(fontsize=8)

    return report(r, args, extra, lines, {"hop_energy_convergence.png": plot_convergence,
                                          "hop_energy_joints.png": energies,
                                          "hop_energy_designs.png": designs})


def add_hop_energy(sub):
    p = sub.add_parser("hop-energy", help="minimise the energy of hopping (runs 3, 4)",
                       description=HOP_ENERGY_HELP,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--experiment", type=int, choices=sorted(design.HOP_PROBLEMS), default=4,
                   help="hopping run (default: %(default)s)")
    p.add_argument("--limits", choices=("start", "paper", "none"), default="start",
                   help="duty-factor and clearance limits (default: %(default)s)")
    p.add_argument("--duration", type=float, default=10.0, metavar="T",
                   help="simulated seconds per evaluation (default: %(default)s)")
    add_common_arguments(p, budget=200)
    p.set_defaults(func=cmd_hop_energy)


#: The problems of ``biobiped optimize``, in help order (append new ones here).
PROBLEMS = [add_fit_knee, add_hop_energy]


def register(subparsers):
    p = subparsers.add_parser("optimize", help="design optimization on NLopt (fit-knee, hop-energy)",
                              description="Design optimization problems on NLopt.")
    sub = p.add_subparsers(dest="problem", metavar="PROBLEM")
    for add in PROBLEMS:
        add(sub)

    def no_problem(args):
        p.print_help()
        return 2

    p.set_defaults(func=no_problem)

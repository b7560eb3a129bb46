"""Which structures are essential? Every subset of a set of structures and motors, removed from
both legs.

>>> import biobiped
>>> a = biobiped.ablate(biobiped.experiment(3), duration=10.0)
>>> # PL, TA, GAS, RF, BF, and the knee and ankle motors on or off: 2**7 = 128 runs
>>> print(a.table())                  # ranked: hopping runs by energy per leg first
>>> a.rows[0]["present"], a.rows[0]["energy.leg"]
>>> a.figure().savefig("ablation.png")

The study is one :func:`biobiped.sweep_hop` over axes ``"NAME.attached"`` = (1, 0), one per
chosen structure, and ``"JOINT.motor"`` = (1, 0), one per chosen motor (0: the joint's
motor_mode "none", no motor; its u-SEA or b-SEA stays as a passive spring whose pulley is held
at the stretched posture's set-point, docs/simulator.md "Motors: sea, none, direct"): the
same executors, chunks, checkpoints, progress bar, Ctrl-C and caps, and
numbers bit for bit those of :func:`biobiped.simulate` on each subset's configuration
(:func:`subset`). A chosen structure that ``config`` does not attach (run 3 has no GAS, RF or
BF) is taken, with its parameters, from ``source`` (default: BioBiped1's base model, run 0, in
which every structure is attached), so the full set is ``config`` plus those; the row of the
structures ``config`` attaches itself, every motor on, is ``config`` as given (``baseline``).

A run **hops** when it succeeds, leg 0 has at least ``min_flights`` flight phases after the
metrics' transient (the sweep's rule, :attr:`biobiped.batch.SweepResult.hopping`: one per two
cycles of the built-in motion, ``max(1, floor(0.5 * (duration - metrics_skip) / period))``,
11 for a 10 s run of BioBiped1), **and** its hop height is above :data:`MIN_HOP_HEIGHT` (0: the
hip's mean apex over those flights is above its standing height). The second condition is
there because a leg that sinks into a crouch has feet that chatter off the ground dozens of
times (BioBiped1 run 3 without PL and TA: 78 "flights" in 10 s with the hip 0.35 m below
standing); such a row is marked "crouched". A run that diverges, runs out of steps or cannot
be set up is *failed*, with the reason in its row. docs/ablation.md has BioBiped1's answer.
"""
from __future__ import annotations

import itertools
import json
import math
from dataclasses import dataclass, field

import numpy as np

from . import batch
from .batch import ATTACHED, MOTOR, _MOTOR_NONE, _apply
from .sim import SimConfig
from .structures import JOINTS, STRUCTURES

__all__ = ["ablate", "subset", "AblationResult", "DEFAULT_STRUCTURES", "DEFAULT_MOTORS",
           "METRICS", "MIN_HOP_HEIGHT"]

#: The structures varied by default: BioBiped1's passive and biarticular ones and its ankle
#: u-SEA's companions (PL, TA, GAS, RF, BF); GLIL, VAS and SOL carry the motors' work.
DEFAULT_STRUCTURES = ("pl", "ta", "gas", "rf", "bf")

#: The motors varied by default (on or off): those the paper suggests omitting.
DEFAULT_MOTORS = ("knee", "ankle")

#: The least hop height [m] (mean apex hip height over flights minus the standing hip
#: height) of a run that hops; below it the trunk only sinks and the feet chatter.
MIN_HOP_HEIGHT = 0.0

#: What each row records (names of :data:`biobiped.batch.SWEEP_METRICS`).
METRICS = ("energy.leg", "energy.hip", "energy.knee", "energy.ankle", "duty_factor",
           "ground_clearance", "hop_height", "peak_grf", "max_voltage", "flights")


def _check_names(names, what, known, noun, hint=""):
    """ValueError unless every one of names is one of known, each once; the message starts
    with what (an argument or a command-line option) and ends the list of known names with
    hint."""
    for s in names:
        if not isinstance(s, str) or s not in known:
            raise ValueError(f"{what}: {s!r} is not {noun}; known: {', '.join(known)}{hint}")
    dup = sorted({s for s in names if names.count(s) > 1})
    if dup:
        raise ValueError(f"{what}: {', '.join(dup)} given twice")


def _structures(structures):
    if isinstance(structures, str):
        structures = [s for s in structures.split(",") if s.strip()]
    try:
        names = [s.strip().lower() if isinstance(s, str) else s for s in structures]
    except TypeError:
        raise TypeError(f"structures: expected a sequence of structure names, got "
                        f"{type(structures).__name__}") from None
    if not names:
        raise ValueError(f"structures: name at least one of {', '.join(STRUCTURES)}")
    _check_names(names, "structures", STRUCTURES, "a structure")
    return tuple(names)


def _motors(motors, config=None):
    if motors is None:
        return ()
    if isinstance(motors, str):
        motors = [m for m in motors.split(",") if m.strip()]
    try:
        names = [m.strip().lower() if isinstance(m, str) else m for m in motors]
    except TypeError:
        raise TypeError(f"motors: expected a sequence of joint names, got "
                        f"{type(motors).__name__}") from None
    _check_names(names, "motors", JOINTS, "a joint's motor")
    if config is not None:
        modes = np.asarray(config.motor_mode)
        for m in names:
            if np.any(modes[:, JOINTS.index(m)] == _MOTOR_NONE):
                raise ValueError(f"motors: the configuration has no {m} motor (motor_mode "
                                 f"'none') to remove")
    return tuple(names)


def _default_source(config):
    from .model import Model, load_model
    from .sim import experiment
    if isinstance(config, Model) and config.path is not None:
        return load_model(config.path)          # the file's base: its declared structures
    return experiment(0)


def _full_config(config, structures, source):
    """config with every chosen structure attached on every leg: its own where it has them,
    else the source's (same leg index)."""
    full = config.copy()
    for s in structures:
        for i, leg in enumerate(full.legs):
            if getattr(leg, s) is not None:
                continue
            if source is None:
                source = _default_source(config)
            if i >= len(source.legs) or getattr(source.legs[i], s) is None:
                raise ValueError(f"structures: {s} is attached neither in config (leg {i}) nor "
                                 f"in source, so it has no parameters to add")
            setattr(leg, s, getattr(source.legs[i], s))
    return full


def subset(config, present, structures=DEFAULT_STRUCTURES, source=None, *,
           motors_off=()) -> SimConfig:
    """The configuration of one row: ``config`` with every chosen structure in ``present``
    attached (from ``source`` where config has none, as :func:`ablate` does), the other
    chosen ones removed from both legs, and the motors of the joints ``motors_off`` removed.
    Built by the sweep's own code (``batch._apply``), so
    ``biobiped.simulate(subset(...))`` gives the row's numbers bit for bit."""
    from .design.hop_problem import _hop_config
    config = _hop_config(config)
    structures = _structures(structures)
    present = set(_structures(present)) if present else set()
    extra = present - set(structures)
    if extra:
        raise ValueError(f"present: {', '.join(sorted(extra))} not among structures")
    motors_off = _motors(motors_off, config)
    full = _full_config(config, structures, source)
    names = [s + ATTACHED for s in structures] + [m + MOTOR for m in motors_off]
    return _apply(full, names, [1.0 if s in present else 0.0 for s in structures] +
                  [0.0] * len(motors_off))


@dataclass(eq=False)
class AblationResult:
    """The study: one row per subset, ranked.

    ``rows``: dicts, best first: ``rank`` (1 = best), ``present`` and ``removed`` (structure
    names), ``motors_off`` and ``motors_on`` (joints), ``hops`` (module docstring),
    ``failed``, ``message`` (why it failed, "" else), ``baseline`` (the
    structures of the config as given), and every metric of :data:`METRICS` (SI; None where the
    run failed). Ranked: hopping runs by energy per leg, then non-hopping runs by energy per
    leg, then failures. ``sweep``: the :class:`biobiped.batch.SweepResult` behind it (axes
    ``"NAME.attached"``, then ``"JOINT.motor"``)."""

    structures: tuple
    motors: tuple
    rows: list
    sweep: object
    duration: float
    min_flights: int
    info: dict = field(default_factory=dict)

    def row(self, present, motors_off=()) -> dict:
        """The row whose present structures are ``present`` and whose removed motors are
        ``motors_off`` (any order)."""
        want, off = set(present), set(motors_off)
        for r in self.rows:
            if set(r["present"]) == want and set(r["motors_off"]) == off:
                return r
        raise KeyError(f"present: no row with exactly {sorted(want)} and motors off "
                       f"{sorted(off)}")

    def to_dict(self) -> dict:
        """JSON-ready: the study's settings and its ranked rows."""
        return {"structures": list(self.structures), "motors": list(self.motors),
                "duration_s": self.duration,
                "runs": len(self.rows), "min_flights": self.min_flights,
                "hopping": sum(r["hops"] for r in self.rows),
                "failed": sum(r["failed"] for r in self.rows),
                "metrics": {m: batch.SWEEP_METRICS[m][0] for m in METRICS},
                "info": dict(self.info), "rows": self.rows}

    def to_json(self, **kw) -> str:
        return json.dumps(self.to_dict(), **kw)

    def table(self) -> str:
        """The ranked table as Markdown (energies in J, clearance and hop height in mm)."""
        head = ("| rank | present | removed | motors off | hops | E/leg [J] | E knee [J] | "
                "E ankle [J] | duty | clearance [mm] | hop height [mm] | peak GRF [BW] | "
                "flights | note |")
        lines = [head, "|" + "---|" * (head.count("|") - 1)]

        def f(v, scale=1.0, fmt=".3f"):
            return "" if v is None else format(v * scale, fmt)
        for r in self.rows:
            note = r["message"] if r["failed"] else "; ".join(
                (["baseline"] if r["baseline"] else []) + ([] if r["hops"] else
                [f"{int(r['flights'])} < {self.min_flights} flights"]
                if r["flights"] < self.min_flights else ["crouched (hop height <= 0)"]))
            lines.append(
                f"| {r['rank']} | {'+'.join(r['present']) or '(none)'} | "
                f"{'+'.join(r['removed']) or '(none)'} | "
                f"{'+'.join(r['motors_off']) or '-'} | "
                f"{'failed' if r['failed'] else ('yes' if r['hops'] else 'no')} | "
                f"{f(r['energy.leg'])} | {f(r['energy.knee'])} | {f(r['energy.ankle'])} | "
                f"{f(r['duty_factor'])} | {f(r['ground_clearance'], 1e3, '.1f')} | "
                f"{f(r['hop_height'], 1e3, '.1f')} | {f(r['peak_grf'], 1.0, '.2f')} | "
                f"{'' if r['flights'] is None else int(r['flights'])} | {note} |")
        return "\n".join(lines)

    #: Most rows the ranked bars of :meth:`figure` show.
    FIGURE_ROWS = 40

    def _label(self, r):
        text = "+".join(x.upper() for x in r["present"]) or "(none)"
        if r["motors_off"]:
            text += " | no " + "+".join(r["motors_off"]) + " motor"
        return text + (" *" if r["baseline"] else "")

    def figure(self):
        """Energy per leg against the number of structures present (left; a marker per motor
        combination, hopping runs filled, the others open, failures as x at 0) and the best
        ranked rows (right, at most :attr:`FIGURE_ROWS`)."""
        import matplotlib.pyplot as plt
        shown = self.rows[:self.FIGURE_ROWS]
        fig, (ax, bx) = plt.subplots(1, 2, figsize=(14, 0.9 + 0.2 * max(12, len(shown))),
                                     gridspec_kw={"width_ratios": [1, 1.2]})
        k = len(self.structures)
        combos = [tuple(m for m, bit in zip(self.motors, bits) if bit)
                  for bits in itertools.product((0, 1), repeat=len(self.motors))]
        markers = dict(zip(combos, "o^vsDP"))
        colors = dict(zip(combos, ("tab:blue", "tab:green", "tab:purple", "tab:brown",
                                   "tab:olive", "tab:cyan")))
        for r in self.rows:
            n = len(r["present"])
            jitter = 0.3 * (sum(1 << i for i, s in enumerate(self.structures)
                                if s in r["present"]) / max(1, 2**k - 1) - 0.5)
            c = tuple(r["motors_off"])
            if r["failed"]:
                ax.plot(n + jitter, 0.0, "x", color="tab:red", ms=8)
                continue
            ax.plot(n + jitter, r["energy.leg"], markers[c], ms=7, color=colors[c],
                    mfc=colors[c] if r["hops"] else "none")
            if r["baseline"]:
                ax.plot(n + jitter, r["energy.leg"], "s", ms=14, mfc="none", color="k")
        for c in combos:
            ax.plot([], [], markers[c], color=colors[c],
                    label="all motors" if not c else "no " + "+".join(c) + " motor")
        ax.plot([], [], "o", color="gray", label="filled: hops")
        ax.plot([], [], "o", color="gray", mfc="none", label="open: does not hop")
        ax.plot([], [], "x", color="tab:red", label="failed")
        ax.plot([], [], "s", color="k", mfc="none", ms=10, label="baseline (config as given)")
        ax.set_xticks(range(k + 1))
        ax.set_xlabel(f"structures present (of {', '.join(s.upper() for s in self.structures)})")
        ax.set_ylabel("energy consumed per leg [J]")
        ax.set_title(f"{len(self.rows)} subsets, {self.duration:g} s each")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        y = np.arange(len(shown))[::-1]
        e = [0.0 if r["failed"] else r["energy.leg"] for r in shown]
        bx.barh(y, e, color=["tab:red" if r["failed"] else ("tab:blue" if r["hops"] else
                                                             "tab:orange") for r in shown])
        bx.set_yticks(y)
        bx.set_yticklabels([self._label(r) for r in shown], fontsize=7)
        bx.set_xlabel("energy consumed per leg [J]")
        top = f"the best {len(shown)} of {len(self.rows)}" if len(shown) < len(self.rows) \
            else "ranked"
        bx.set_title(f"{top} (blue: hops, orange: does not, red: failed; * baseline)",
                     fontsize=9)
        bx.grid(axis="x", alpha=0.3)
        fig.tight_layout()
        return fig

    def __repr__(self):
        return (f"AblationResult({', '.join(self.structures + self.motors)}: "
                f"{len(self.rows)} runs, "
                f"{sum(r['hops'] for r in self.rows)} hop, "
                f"{sum(r['failed'] for r in self.rows)} failed)")


def ablate(config, structures=DEFAULT_STRUCTURES, motors=DEFAULT_MOTORS,
           duration: float = 10.0, *, source=None, executor=None, threads=None, chunk=None,
           checkpoint=None, progress=True, max_runs=None, max_bytes=None) -> AblationResult:
    """Run ``config`` with every subset of ``structures`` (removed from both legs) and of
    ``motors`` (switched off on both legs), and rank them.

    Parameters
    ----------
    config : SimConfig, Model or int
        The hopper (``biobiped.experiment(3)``, ``biobiped.load_model(path, variant=...)``) or
        an experiment number.
    structures : sequence of str
        The structures to vary, names of :data:`biobiped.STRUCTURES` (default
        :data:`DEFAULT_STRUCTURES`).
    motors : sequence of str
        The joints whose motors are varied on and off (default :data:`DEFAULT_MOTORS`, knee
        and ankle; () for none): off is motor_mode "none", the motor's structure a passive
        spring. 2**(len(structures) + len(motors)) runs.
    duration : float
        Simulated seconds of each run.
    source : SimConfig, optional
        Where a chosen structure that ``config`` does not attach takes its parameters from
        (default: the model file's base for a Model with a path, else ``experiment(0)``).
    executor, threads, chunk, checkpoint, progress, max_runs, max_bytes
        As in :func:`biobiped.sweep_hop`, which runs the study. ``max_runs`` caps the subsets,
        refused before anything runs.
    """
    from .design.hop_problem import _hop_config
    config = _hop_config(config)
    structures = _structures(structures)
    motors = _motors(motors, config)
    k = len(structures) + len(motors)
    n = 2 ** k
    limit = batch._limit(max_runs, "max_runs", batch.MAX_RUNS)
    if n > limit:
        raise ValueError(f"structures: {len(structures)} structures and {len(motors)} motors "
                         f"make {n} subsets, more than max_runs = {limit}; vary fewer or pass "
                         f"max_runs=")
    if source is not None and not isinstance(source, SimConfig):
        raise TypeError(f"source: expected a SimConfig, got {type(source).__name__}")
    own = {s for s in structures if all(getattr(leg, s) is not None for leg in config.legs)}
    full = _full_config(config, structures, source)
    grid = {s + ATTACHED: [1.0, 0.0] for s in structures}
    grid.update({m + MOTOR: [1.0, 0.0] for m in motors})
    sw = batch.sweep_hop(full, grid, METRICS, duration, executor=executor, threads=threads,
                         chunk=chunk, checkpoint=checkpoint, progress=progress,
                         max_runs=max_runs, max_bytes=max_bytes)
    hopping = sw.hopping
    rows = []
    ns = len(structures)
    for index in itertools.product((0, 1), repeat=k):
        present = [s for s, i in zip(structures, index[:ns]) if i == 0]
        off = [m for m, i in zip(motors, index[ns:]) if i == 1]
        failed = bool(sw.failed[index])
        row = {"present": present, "removed": [s for s in structures if s not in present],
               "motors_off": off, "motors_on": [m for m in motors if m not in off],
               "hops": bool(hopping[index]) and
               float(sw["hop_height"].values[index]) > MIN_HOP_HEIGHT, "failed": failed,
               "message": str(sw.messages[index]),
               "baseline": set(present) == own and not off}
        for m in METRICS:
            v = float(sw[m].values[index])
            row[m] = None if failed or not math.isfinite(v) else v
        rows.append(row)

    def key(r):
        return (r["failed"], not r["hops"], math.inf if r["energy.leg"] is None
                else r["energy.leg"], -len(r["present"]), len(r["motors_off"]))
    rows.sort(key=key)
    for i, r in enumerate(rows, 1):
        r["rank"] = i
    rows = [{"rank": r.pop("rank"), **r} for r in rows]
    info = {k: v for k, v in sw.info.items() if k in ("chunk", "chunks", "computed_chunks",
                                                       "resumed_chunks", "wall_time")}
    info["experiment"] = config.experiment
    return AblationResult(structures, motors, rows, sw, sw.duration,
                          int(sw.info["min_flights"]), info)

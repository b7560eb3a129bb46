"""Thousands of simulations: batches of runs, and sweeps of the hopper over design grids.

>>> import biobiped
>>> cfgs = [biobiped.experiment(4) for _ in range(8)]
>>> for c, k in zip(cfgs, range(1000, 33000, 4000)):
...     for leg in c.legs:
...         leg.gas = leg.gas.replace(k=k)
>>> runs = biobiped.simulate_many(cfgs, 10.0)                 # C threads, the GIL released
>>> s = biobiped.sweep_hop(4, {"gas.k": [1e3, 8e3, 3.2e4]}, duration=10.0)
>>> s["energy.leg"].values, s.failed

Both run in C threads (``bb_sim_run_many``) by default or on any
:class:`concurrent.futures.Executor` (``executor=``): a ``ProcessPoolExecutor``, or a Dask
cluster through ``distributed.Client(...).get_executor()``. Work travels in chunks of runs per
task, as plain parameters (a configuration pickles as its fields; the workers rebuild it), and
the results are the same, bit for bit, whatever runs them: every run is one ``bb_sim_run`` of
its own model. Nothing here imports Dask. docs/batch.md has the design and the measurements.
"""
from __future__ import annotations

import hashlib
import math
import os
import pickle
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from dataclasses import dataclass, field

import numpy as np

from . import _core, _progress
from .curves import Axis, LabelledArray
from .sim import (BUDGET, CHANNELS, FIELDS, EnergyBudget, SimConfig, SimulationError,
                  _budget_config, _duration_rate, _result)

__all__ = ["simulate_many", "sweep_hop", "SweepResult", "SWEEP_METRICS", "DEFAULT_METRICS",
           "load_sweep", "default_chunk", "MAX_RUNS", "MAX_OUTPUT_BYTES"]

#: Most runs one call of :func:`simulate_many` or :func:`sweep_hop` starts unless its
#: ``max_runs=`` allows more (a 100 x 100 x 10 grid; ``biobiped sweep`` has the same cap).
MAX_RUNS = 100_000

#: Most bytes a call may allocate for its results unless its ``max_bytes=`` allows more:
#: :func:`simulate_many`'s time series (runs x rows x channels x 8 bytes) and
#: :func:`sweep_hop`'s arrays over the grid (8 GiB).
MAX_OUTPUT_BYTES = 8 * 2**30

_C_INT_MAX = 2**31 - 1

#: How long an interrupted sweep waits for the chunks already running on its own threads to
#: see the cancellation (they stop at their next poll, about every 0.1 s) [s].
_STOP_WAIT = 1.0


class _Progress(_progress.Bar):
    """A batch's bar over its runs: on a terminal's stderr only (``progress=True``, the
    default) or never (False), drawn once a batch has lasted half a second, with an ETA."""

    DELAY = 0.5

    def __init__(self, total, label, enabled):
        if enabled is not None and not isinstance(enabled, bool):
            raise TypeError(f"progress: expected True, False or None, got {enabled!r}")
        enabled = True if enabled is None else enabled
        super().__init__(total, label, None if enabled and total > 1 else False, noun="runs")


def _short(value, most=40):
    """repr(value), cut to ``most`` characters (an int of 400 digits says how many it has)."""
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool) and \
            abs(int(value)) >= 10**most:
        return f"an int of {len(str(abs(int(value))))} digits"
    text = repr(value)
    return text if len(text) <= most else text[:most - 3] + "..."


def _threads(threads):
    if threads is None:
        return os.cpu_count() or 1
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or \
            not 1 <= threads <= _C_INT_MAX:
        raise ValueError(f"threads: expected None or an int from 1 to {_C_INT_MAX} (the C "
                         f"batch uses at most 256), got {_short(threads)}")
    return int(threads)


def _limit(value, name, default):
    """``max_runs`` / ``max_bytes``: None (the module's constant, read now) or an int >= 1."""
    if value is None:
        return default
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name}: expected None or an int >= 1, got {_short(value)}")
    return int(value)


def _size(nbytes):
    """A number of bytes for a message: '48.3 GiB (51840000000 bytes)'."""
    if not math.isfinite(nbytes):
        return "more than can be counted"
    for unit, scale in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if nbytes >= scale:
            return f"{nbytes / scale:.1f} {unit} ({int(nbytes)} bytes)"
    return f"{int(nbytes)} bytes"


def _check_runs(n, max_runs, what):
    limit = _limit(max_runs, "max_runs", MAX_RUNS)
    if n > limit:
        raise ValueError(f"{what}: {n} runs, more than max_runs = {limit} (the default is "
                         f"biobiped.batch.MAX_RUNS); pass max_runs= to allow more")


def _check_bytes(nbytes, max_bytes, what, hint):
    limit = _limit(max_bytes, "max_bytes", MAX_OUTPUT_BYTES)
    if nbytes > limit:
        raise ValueError(f"{what} = {_size(nbytes)}, more than max_bytes = {_size(limit)} (the "
                         f"default is biobiped.batch.MAX_OUTPUT_BYTES); {hint}, or pass "
                         f"max_bytes= to allow more")


def _seconds_rate(duration, rate):
    """``_duration_rate`` with the inputs it would take or fail on unclearly refused first: a
    bool or a string is no number of seconds or Hz, and an int too large for a float is named
    as such (not a bare OverflowError)."""
    for name, value, unit in (("duration", duration, "seconds"), ("rate", rate, "Hz")):
        if isinstance(value, (bool, np.bool_, str, bytes)):
            raise TypeError(f"{name}: expected a number of {unit}, got {_short(value)}")
        try:
            float(value)
        except OverflowError:
            raise ValueError(f"{name}: must be a finite number of {unit} (got "
                             f"{_short(value)}, too large for a float)") from None
        except (TypeError, ValueError):
            pass                        # _duration_rate names it
    return _duration_rate(duration, rate)


def _check_executor(executor):
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise TypeError(f"executor: expected a concurrent.futures.Executor (with submit), got "
                        f"{type(executor).__name__}")


def default_chunk(n: int) -> int:
    """The default number of runs per task for ``n`` runs: at most 16 (a 10 s run takes about
    40 ms, so a task lasts about 0.6 s and a scheduler's few milliseconds per task stay near
    1 %), and small enough that there are at least 8 tasks to share out."""
    return max(1, min(16, math.ceil(n / 8)))


def _check_chunk(chunk, n):
    if chunk is None:
        return default_chunk(n)
    if isinstance(chunk, bool) or not isinstance(chunk, (int, np.integer)) or chunk < 1:
        raise ValueError(f"chunk: expected None or an int >= 1 (runs per task), got "
                         f"{_short(chunk)}")
    return int(chunk)


# ---- batches of runs -------------------------------------------------------------------------

def _run_items(configs, duration, rate, threads, callback=None, owned=False):
    """Run configs in C threads; one SimResult or SimulationError per config. owned: the
    configs are the caller's private copies, which the results may keep instead of copying
    them again (a sweep's, built per run by _apply)."""
    items, slots = [], [None] * len(configs)
    for i, c in enumerate(configs):
        try:
            items.append((c._c_fields(), c._leg_tuples()))
        except (TypeError, ValueError) as e:
            slots[i] = _config_error(e)
            items.append(None)
    run = [i for i, it in enumerate(items) if it is not None]
    t0 = time.perf_counter()
    # The output's size was checked against max_bytes= by the caller: none again in C.
    outs = _core.sim_run_many([items[i] for i in run], duration, rate, threads, callback,
                              math.inf)
    wall = time.perf_counter() - t0
    per_run = wall * min(threads, max(1, len(run))) / max(1, len(run))
    for i, out in zip(run, outs):
        slots[i] = _config_error(out) if isinstance(out, BaseException) else \
            _result(configs[i], duration, per_run, out, copy_config=not owned)
    return slots


def _config_error(exc):
    """A configuration that could not be set up, as the SimulationError of its slot (code
    BB_ERR_INVALID, no result; the original exception is its cause)."""
    err = SimulationError(f"BB_ERR_INVALID: {exc}", "BB_ERR_INVALID", None)
    err.__cause__ = exc
    return err


def _run_chunk(configs, duration, rate):
    """One task of an executor: a chunk of configs on one thread of the worker."""
    return _run_items(configs, duration, rate, 1)


def simulate_many(configs, duration: float = 10.0, *, rate: float = 0.0, threads=None,
                  executor=None, chunk=None, progress=True, max_runs=None,
                  max_bytes=None, budget=None) -> list:
    """Run many simulations; a list with each config's :class:`SimResult`, or the
    :class:`SimulationError` of a run that failed, in its slot (a failure never stops the
    batch; a configuration that cannot be set up gives a SimulationError with code
    ``"BB_ERR_INVALID"``, no result, and the original error as ``__cause__``).

    Every run is :func:`biobiped.simulate` with the built-in control (``rate`` [Hz] samples the
    time series, 0: metrics only) and gives the same numbers bit for bit, whatever runs it:

    - ``executor=None``: C threads with the GIL released (``bb_sim_run_many``), ``threads``
      of them (None: every core);
    - ``executor``: any :class:`concurrent.futures.Executor` (threads, processes, a Dask
      cluster's ``client.get_executor()``), given chunks of ``chunk`` runs per task (None:
      :func:`default_chunk`), each run on one thread of its worker.

    Caps, checked before anything is allocated or run (ValueError stating the size and the
    limit): at most ``max_runs`` configurations (None: :data:`MAX_RUNS`, 100,000), and at most
    ``max_bytes`` of time series, runs x rows (``duration * rate + 1``) x channels x 8 bytes
    (None: :data:`MAX_OUTPUT_BYTES`, 8 GiB).

    ``wall_time`` of each result is its batch's wall time times the threads used divided by
    the runs (the cost per run, not the run's own time). ``progress=True`` shows a bar with an
    ETA on a terminal's stderr; Ctrl-C stops a threaded batch and raises KeyboardInterrupt
    (with an executor: the chunks not started are cancelled).
    ``budget``: True integrates every run's energy budget, False none, None (default) as each
    config's ``energy_budget`` says (:func:`biobiped.simulate`).
    """
    if isinstance(configs, SimConfig):
        raise TypeError("configs: expected a sequence of SimConfig, got a single SimConfig; "
                        "pass [config]")
    try:
        configs = list(configs)
    except TypeError:
        raise TypeError(f"configs: expected a sequence of SimConfig, got "
                        f"{type(configs).__name__}") from None
    for i, c in enumerate(configs):
        if not isinstance(c, SimConfig):
            raise TypeError(f"configs[{i}]: expected a SimConfig (biobiped.experiment(n)), "
                            f"got {type(c).__name__}")
    if budget is not None:
        configs = [_budget_config(c, budget) for c in configs]
    duration, rate = _seconds_rate(duration, rate)
    _check_executor(executor)
    nthreads = _threads(threads) if executor is None else None
    chunk = _check_chunk(chunk, len(configs)) if executor is not None else None
    n = len(configs)
    _check_runs(n, max_runs, "configs")
    if rate > 0:
        dr = duration * rate
        rows = math.floor(dr + 1e-9) + 1 if math.isfinite(dr) else math.inf
        _check_bytes(n * rows * len(CHANNELS) * 8, max_bytes,
                     f"rate: {n} runs x {rows} rows ({duration:g} s at {rate:g} Hz) x "
                     f"{len(CHANNELS)} channels x 8 bytes of time series",
                     "lower the rate (0: the metrics only) or run fewer configurations")
    else:
        _limit(max_bytes, "max_bytes", MAX_OUTPUT_BYTES)
    bar = _Progress(n, "simulating", progress)
    try:
        if executor is None:
            return _run_items(configs, duration, rate, nthreads,
                              lambda done, n: bar.update(done))
        slots = [None] * n
        futures = {}
        try:
            for start in range(0, n, chunk):
                f = executor.submit(_run_chunk, configs[start:start + chunk], duration, rate)
                futures[f] = start
            done = 0
            pending = set(futures)
            while pending:
                finished, pending = wait(pending, return_when=FIRST_COMPLETED)
                for f in finished:
                    part = f.result()
                    start = futures[f]
                    slots[start:start + len(part)] = part
                    done += len(part)
                    bar.update(done)
        except BaseException:
            for f in futures:           # Ctrl-C or a failed task: start nothing more
                f.cancel()
            raise
        return slots
    finally:
        bar.close()


# ---- sweeps of the hopper --------------------------------------------------------------------

def _mean(v):
    return float(np.mean(v))


#: What a sweep can record of each run: name -> (unit, label, function of the C metrics dict).
#: "energy.*" is one leg's consumed energy (Table V), the legs' means elsewhere as in
#: :class:`biobiped.SimResult`.
SWEEP_METRICS = {
    "energy.leg": ("J", "energy per leg", lambda m: m["energy_leg"]),
    "energy.hip": ("J", "hip energy", lambda m: m["energy_joint"][0]),
    "energy.knee": ("J", "knee energy", lambda m: m["energy_joint"][1]),
    "energy.ankle": ("J", "ankle energy", lambda m: m["energy_joint"][2]),
    "duty_factor": ("1", "duty factor", lambda m: _mean(m["duty_factor"])),
    "ground_clearance": ("m", "ground clearance", lambda m: _mean(m["ground_clearance"])),
    "hop_height": ("m", "hop height", lambda m: m["hop_height"]),
    "max_voltage": ("V", "largest |u|", lambda m: m["max_abs_voltage"]),
    "max_command_voltage": ("V", "largest demanded |u|", lambda m: m["max_command_voltage"]),
    "time_at_limit": ("s", "longest time at the voltage limit",
                      lambda m: float(np.max(m["time_at_limit"]))),
    "peak_grf": ("1", "peak ground force / weight", lambda m: m["peak_grf"]),
    "mean_peak_grf": ("1", "mean contact peak / weight", lambda m: m["mean_peak_grf"]),
    "flights": ("1", "flight phases of leg 0", lambda m: float(m["nflights"])),
}

# Every entry of the energy budget (docs/energy.md) as "budget.NAME": one leg's share, the
# robot's total / 2 (a store's change), from the C table (sim.BUDGET).
def _budget_share(m, name):
    return EnergyBudget.from_metrics(m).total(name) / 2.0


SWEEP_METRICS.update({
    f"budget.{_k}": ("J", f"{_doc.split(':')[0].split(' (')[0]}, one leg",
                     lambda m, _k=_k: _budget_share(m, _k))
    for _k, (_doc, _shape) in BUDGET.items()})

#: The metrics a sweep records unless told otherwise.
DEFAULT_METRICS = ("energy.leg", "duty_factor", "ground_clearance", "max_voltage")


#: The suffix of a grid name that attaches (1) or removes (0) a structure on every leg:
#: ``"gas.attached": [1, 0]`` (biobiped.ablate's axes).
ATTACHED = ".attached"


def _attached_name(name):
    """The structure of a ``"NAME.attached"`` grid name, or None for any other name."""
    from .structures import STRUCTURES
    if isinstance(name, str) and name.endswith(ATTACHED) and \
            name[:-len(ATTACHED)] in STRUCTURES:
        return name[:-len(ATTACHED)]
    return None


#: The suffix of a grid name that keeps (1) or removes (0) a joint's motor on every leg:
#: ``"ankle.motor": [1, 0]`` (0 sets its motor_mode to "none": no motor, its structure a
#: passive spring held at the stretched posture's set-point; docs/simulator.md).
MOTOR = ".motor"

#: motor_mode's value of a joint without a motor (BB_MOTOR_NONE).
_MOTOR_NONE = 1.0


def _motor_joint(name):
    """The joint index of a ``"JOINT.motor"`` grid name, or None for any other name."""
    from .structures import JOINTS
    if isinstance(name, str) and name.endswith(MOTOR) and name[:-len(MOTOR)] in JOINTS:
        return JOINTS.index(name[:-len(MOTOR)])
    return None


def _grid_unit(name):
    if _attached_name(name) is not None or _motor_joint(name) is not None:
        return "1"
    if name in FIELDS:
        return FIELDS[name][2]
    from .design.hop_problem import _param_unit
    return _param_unit(name)


def _check_grid(config, grid):
    """The grid as (names, value arrays), or the error naming the entry that is wrong. Names
    are the hop problem's design variables ("gas.k", "vas.q0", ...: both legs alike), scalar
    float fields of SimConfig ("period", "ground_friction", ...), "NAME.attached" (1 keeps
    structure NAME on every leg, 0 removes it) or "JOINT.motor" (1 keeps the joint's motor on
    every leg, 0 sets its motor_mode to "none")."""
    from .design.hop_problem import HOP_VARIABLES, _check_hop_vary, _hop_get
    if not isinstance(grid, dict) or not grid:
        raise TypeError("grid: expected a non-empty dict name -> 1-D list of values")
    names, values = [], []
    for name, vals in grid.items():
        if not isinstance(name, str):
            raise TypeError(f"grid: expected names (str), got {name!r}")
        structure = _attached_name(name)
        joint = _motor_joint(name)
        if joint is not None:
            modes = np.asarray(config.motor_mode)[:, joint]
            if np.any(modes == _MOTOR_NONE):
                raise ValueError(f"grid[{name!r}]: the configuration has no motor at that joint "
                                 f"on leg {int(np.argmax(modes == _MOTOR_NONE))} (motor_mode "
                                 f"'none'); a motor axis can only remove a motor")
        elif structure is not None:
            missing = [i for i, leg in enumerate(config.legs) if getattr(leg, structure) is None]
            if missing:
                raise ValueError(f"grid[{name!r}]: the configuration does not attach "
                                 f"{structure} on leg {missing[0]}; an attached axis can only "
                                 f"remove a structure (attach it to config.legs first)")
        elif name in FIELDS:
            kind, shape, _, _ = FIELDS[name]
            if kind != "d" or shape != ():
                raise ValueError(f"grid[{name!r}]: only scalar float fields of SimConfig can "
                                 f"be swept ({name} has shape {shape or 'scalar'}, kind {kind})")
        else:
            _check_hop_vary([name])
            if name not in HOP_VARIABLES:   # pragma: no cover - _check_hop_vary raised
                raise ValueError(name)
            _hop_get(config, name)          # the structure must be attached
        try:
            v = np.asarray(vals, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(f"grid[{name!r}]: expected a 1-D list of numbers") from None
        if v.ndim != 1 or v.size == 0 or not np.all(np.isfinite(v)):
            raise ValueError(f"grid[{name!r}]: expected a non-empty 1-D list of finite numbers")
        if (structure is not None or joint is not None) and \
                not np.all((v == 0.0) | (v == 1.0)):
            raise ValueError(f"grid[{name!r}]: expected values 1 (attached) or 0 (removed), "
                             f"got {[float(x) for x in v]}")
        names.append(name)
        values.append(v)
    return tuple(names), tuple(values)


def _apply(config, names, point):
    """A copy of config with the grid point (one value per name) set."""
    from .design.hop_problem import _hop_apply
    hop = {n: float(v) for n, v in zip(names, point)
           if n not in FIELDS and _attached_name(n) is None and _motor_joint(n) is None}
    out = _hop_apply(config, hop) if hop else config.copy()
    for n, v in zip(names, point):
        structure, joint = _attached_name(n), _motor_joint(n)
        if joint is not None:
            if v == 0.0:
                modes = np.array(out.motor_mode, dtype=float)
                modes[:, joint] = _MOTOR_NONE
                out.motor_mode = modes
        elif structure is not None:
            if v == 0.0:
                for leg in out.legs:
                    setattr(leg, structure, None)
        elif n in FIELDS:
            setattr(out, n, float(v))
    return out


class _Cancelled(Exception):
    """A chunk stopped because its sweep was interrupted (never seen by the caller)."""


def _cancel_poll(cancel):
    """A progress callback for the C batch that stops it once ``cancel`` is set."""
    def poll(done, n):
        if cancel.is_set():
            raise _Cancelled("the sweep was interrupted")
    return poll


def _sweep_chunk(config, names, points, metrics, duration, threads=1, cancel=None):
    """One task of a sweep: the runs at ``points`` (rows of grid values), on ``threads``
    threads. Returns (values (k, len(metrics)), failed (k,), messages (k,)), small enough that
    a cluster's result traffic stays a few hundred bytes per run. ``cancel``: a
    threading.Event (a task on a thread of this process) that, once set, stops the chunk
    before it starts or at the C batch's next poll (_Cancelled)."""
    if cancel is not None and cancel.is_set():
        raise _Cancelled("the sweep was interrupted")
    k = len(points)
    configs, errors = [], {}
    for i, p in enumerate(points):
        try:
            configs.append(_apply(config, names, p))
        except (TypeError, ValueError) as e:
            errors[i] = f"BB_ERR_INVALID: {e}"
            configs.append(None)
    run = [i for i in range(k) if configs[i] is not None]
    res = _run_items([configs[i] for i in run], duration, 0.0, threads,
                     None if cancel is None else _cancel_poll(cancel), owned=True) if run else []
    values = np.full((k, len(metrics)), np.nan)
    failed = np.zeros(k, bool)
    messages = [""] * k
    for i, msg in errors.items():
        failed[i], messages[i] = True, msg
    for i, r in zip(run, res):
        if isinstance(r, SimulationError):
            failed[i], messages[i] = True, str(r)
            continue
        values[i] = [SWEEP_METRICS[m][2](r.metrics) for m in metrics]
    return values, failed, messages


@dataclass(eq=False)
class SweepResult:
    """A sweep of the hopper: one labelled array per metric over the grid's axes.

    Attributes
    ----------
    axes : tuple of :class:`biobiped.curves.Axis`
        One per grid parameter, in the grid's order (SI values, units).
    metrics : dict
        metric name -> :class:`biobiped.curves.LabelledArray` over ``axes`` (NaN where the
        run failed); ``s["energy.leg"]`` is ``s.metrics["energy.leg"]``.
    failed : ndarray of bool
        True where the run failed (diverged, ran out of steps, or the design could not be set
        up); ``messages`` (str array, "" elsewhere) says why.
    flights : ndarray
        Flight phases of leg 0 counted in each run's metrics (-1 where it failed).
    duration : float
        Simulated seconds of each run.
    info : dict
        How it was computed: ``chunk`` (runs per task), ``chunks``, ``computed_chunks`` and
        ``resumed_chunks`` (taken from the checkpoint), ``wall_time`` [s], ``experiment``.
    """

    axes: tuple
    metrics: dict
    failed: np.ndarray
    messages: np.ndarray
    flights: np.ndarray
    duration: float
    info: dict = field(default_factory=dict)

    def __getitem__(self, name) -> LabelledArray:
        if name not in self.metrics:
            raise KeyError(f"{name!r}: not a metric of this sweep ({', '.join(self.metrics)})")
        return self.metrics[name]

    @property
    def names(self) -> tuple:
        return tuple(a.name for a in self.axes)

    @property
    def shape(self) -> tuple:
        return self.failed.shape

    @property
    def hopping(self) -> np.ndarray:
        """True where the run succeeded and hops: at least one flight phase of leg 0 per two
        cycles of the built-in motion after the metrics' transient (``info["min_flights"]``
        flights; at least 1). A run with fewer mostly stands or shuffles on the ground."""
        return ~self.failed & (self.flights >= self.info.get("min_flights", 1))

    def to_npz(self, path) -> None:
        """Every array, the axes and the messages in one .npz (written atomically)."""
        _save_npz(path, _sweep_arrays(self))

    def to_csv(self, path) -> None:
        """One row per run: the grid values, every metric (SI), flights, failed, message."""
        import csv
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow([f"{a.name} [{a.unit}]" for a in self.axes] +
                       [f"{m} [{self.metrics[m].unit}]" for m in self.metrics] +
                       ["flights", "failed", "message"])
            for index in np.ndindex(*self.shape):
                w.writerow([repr(float(a.values[i])) for a, i in zip(self.axes, index)] +
                           [repr(float(self.metrics[m].values[index])) for m in self.metrics] +
                           [int(self.flights[index]), int(self.failed[index]),
                            str(self.messages[index])])

    def summary(self) -> dict:
        """JSON-ready: the axes, the runs, failures, and the best (least energy) hopping run."""
        out = {"axes": {a.name: {"unit": a.unit, "values": [float(v) for v in a.values]}
                        for a in self.axes},
               "duration_s": self.duration, "runs": int(self.failed.size),
               "failed": int(self.failed.sum()), "not_hopping": int((~self.hopping).sum()),
               "metrics": {m: self.metrics[m].unit for m in self.metrics},
               "info": {k: v for k, v in self.info.items()}}
        if "energy.leg" in self.metrics and self.hopping.any():
            e = np.where(self.hopping, self.metrics["energy.leg"].values, np.inf)
            best = np.unravel_index(int(np.argmin(e)), e.shape)
            out["least_energy_hopping"] = {
                **{a.name: float(a.values[i]) for a, i in zip(self.axes, best)},
                **{m: float(self.metrics[m].values[best]) for m in self.metrics}}
        return out

    def __repr__(self):
        axes = ", ".join(f"{a.name}: {len(a)}" for a in self.axes)
        return (f"SweepResult({axes}; metrics {', '.join(self.metrics)}; "
                f"{int(self.failed.sum())} failed of {self.failed.size})")


def _fingerprint(config, duration, metrics, names, values, chunk) -> str:
    """A digest of everything that decides a sweep's numbers, to refuse resuming a checkpoint
    of another sweep."""
    h = hashlib.sha256()
    for name in sorted(config._c_fields()):
        h.update(name.encode())
        h.update(np.asarray(config._c_fields()[name], dtype=float).tobytes())
    h.update(pickle.dumps([None if s is None else (type(s).__name__, s.params())
                           for leg in config._leg_tuples() for s in leg], protocol=4))
    h.update(repr((float(duration), tuple(metrics), tuple(names), int(chunk))).encode())
    for v in values:
        h.update(np.asarray(v, dtype=float).tobytes())
    return h.hexdigest()


def _sweep_arrays(s: SweepResult, extra=None) -> dict:
    arrays = {"grid_names": np.array(s.names), "grid_units": np.array([a.unit for a in s.axes]),
              "metric_names": np.array(list(s.metrics)),
              "metric_units": np.array([s.metrics[m].unit for m in s.metrics]),
              "failed": s.failed, "flights": s.flights,
              "messages": np.asarray(s.messages, dtype=str), "duration": np.float64(s.duration),
              "min_flights": np.int64(s.info.get("min_flights", 1))}
    for i, a in enumerate(s.axes):
        arrays[f"grid_{i}"] = a.values
    for m in s.metrics:
        arrays[f"metric:{m}"] = s.metrics[m].values
    arrays.update(extra or {})
    return arrays


#: The member of a sweep's .npz that holds the SHA-256 of every other member (name, dtype,
#: shape and bytes), checked when the file is read.
_DIGEST = "values_digest"


def _values_digest(arrays) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        if name == _DIGEST:
            continue
        a = np.ascontiguousarray(arrays[name])
        h.update(repr((name, a.dtype.str, a.shape)).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _file_path(path, what):
    """``path`` (str or os.PathLike) as a str, or the error naming ``what``."""
    try:
        p = os.fspath(path)
    except TypeError:
        raise TypeError(f"{what}: expected a file path (str or os.PathLike), got "
                        f"{type(path).__name__}") from None
    if isinstance(p, bytes):
        p = os.fsdecode(p)
    if not p:
        raise ValueError(f"{what}: expected a file path, got {path!r}")
    return p


def _tmp_path(path):
    return f"{path}.tmp-{os.getpid()}"


def _check_checkpoint(path):
    """The checkpoint's path as a str, after checking that it can be written the way
    _save_npz writes it (a temporary file beside it, renamed over it): ValueError naming the
    path otherwise, before any run starts."""
    p = _file_path(path, "checkpoint")
    if os.path.isdir(p):
        raise ValueError(f"checkpoint: {p} is a directory; name a file (.npz)")
    folder = os.path.dirname(os.path.abspath(p))
    if not os.path.isdir(folder):
        raise ValueError(f"checkpoint: cannot write {p}: its folder {folder} does not exist")
    tmp = _tmp_path(p)
    try:
        with open(tmp, "wb"):
            pass
        os.unlink(tmp)
    except OSError as e:
        raise ValueError(f"checkpoint: cannot write {p} ({e.strerror or e})") from None
    return p


def _save_npz(path, arrays) -> None:
    """Write an .npz atomically: into a temporary file beside it, then renamed over it, so a
    kill at any moment leaves the old file or the new one, never half of one; an exception
    (Ctrl-C included) on the way removes the temporary file. The arrays are saved with their
    digest (_DIGEST)."""
    path = _file_path(path, "path")
    arrays = {k: np.asarray(v) for k, v in arrays.items() if k != _DIGEST}
    arrays[_DIGEST] = np.array(_values_digest(arrays))
    tmp = _tmp_path(path)
    try:
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


_NPZ_MAGIC = b"PK\x03\x04"     # a zip archive's first local header; np.savez writes one


def _read_npz(path, what, need_digest):
    """Every member of a sweep's .npz as a dict of arrays, checked: readable as an archive of
    plain arrays (never pickles), holding a sweep's arrays with consistent shapes, and equal to
    its digest (required if ``need_digest``; files written before the digest existed have
    none). Else ValueError naming ``what`` and the path."""
    p = _file_path(path, what)
    bad = f"{what}: {p} is unreadable or is not a sweep checkpoint"
    try:
        with open(p, "rb") as f:
            if f.read(len(_NPZ_MAGIC)) != _NPZ_MAGIC:
                raise _NotSweep("not an .npz archive")
            f.seek(0)
            with np.load(f, allow_pickle=False) as z:
                arrays = {k: z[k] for k in z.files}
    except _NotSweep as e:
        raise ValueError(f"{bad} ({e})") from None
    except OSError as e:
        raise ValueError(f"{what}: {p} is unreadable ({e.strerror or e})") from None
    except Exception as e:       # a damaged archive: BadZipFile, zlib.error, ValueError, ...
        raise ValueError(f"{bad} ({type(e).__name__}: {e})") from e
    try:
        _check_sweep_arrays(arrays)
    except _NotSweep as e:
        raise ValueError(f"{bad} ({e})") from None
    if _DIGEST in arrays:
        if str(arrays[_DIGEST]) != _values_digest(arrays):
            raise ValueError(f"{what}: {p} holds values that do not match their digest (edited "
                             f"or damaged since they were written); remove it or name another "
                             f"file")
    elif need_digest:
        raise ValueError(f"{what}: {p} has no digest of its values (written by an older "
                         f"biobiped?), so they cannot be trusted; remove it or name another file")
    return arrays


class _NotSweep(Exception):
    """What makes a file no sweep's .npz (inside _read_npz)."""


def _check_sweep_arrays(z):
    def need(name, kinds, ndim=None):
        if name not in z:
            raise _NotSweep(f"no {name!r}")
        a = z[name]
        if not isinstance(a, np.ndarray) or a.dtype.kind not in kinds or \
                (ndim is not None and a.ndim != ndim):
            raise _NotSweep(f"{name!r} is not the array of a sweep")
        return a
    names = need("grid_names", "U", 1)
    need("grid_units", "U", 1)
    metric_names = need("metric_names", "U", 1)
    need("metric_units", "U", 1)
    if z["grid_units"].shape != names.shape or z["metric_units"].shape != metric_names.shape:
        raise _NotSweep("names and units differ in number")
    shape = tuple(need(f"grid_{i}", "f", 1).size for i in range(names.size))
    for name, kinds in (("failed", "b"), ("flights", "iu"), ("messages", "U")):
        if need(name, kinds).shape != shape:
            raise _NotSweep(f"{name!r} has shape {z[name].shape}, the grid {shape}")
    for m in metric_names:
        if need(f"metric:{m}", "f").shape != shape:
            raise _NotSweep(f"'metric:{m}' has shape {z[f'metric:{m}'].shape}, the grid {shape}")
    need("duration", "f", 0)
    if "min_flights" in z:
        need("min_flights", "iu", 0)
    if "chunk_done" in z:
        need("chunk_done", "b", 1)
    if "fingerprint" in z:
        need("fingerprint", "U", 0)
    if _DIGEST in z:
        need(_DIGEST, "U", 0)


def load_sweep(path) -> SweepResult:
    """A :class:`SweepResult` from a file of :meth:`SweepResult.to_npz` (or a checkpoint).
    ValueError naming the file if it is unreadable, not a sweep's, or its values do not match
    the digest saved with them (docs/batch.md, "Checkpoints")."""
    z = _read_npz(path, "load_sweep", need_digest=False)
    names = [str(n) for n in z["grid_names"]]
    units = [str(u) for u in z["grid_units"]]
    axes = tuple(Axis(n, z[f"grid_{i}"], u) for i, (n, u) in enumerate(zip(names, units)))
    failed = z["failed"]
    metrics = {str(m): LabelledArray(str(m), str(u), SWEEP_METRICS.get(str(m), ("", m))[1],
                                     axes, z[f"metric:{m}"])
               for m, u in zip(z["metric_names"], z["metric_units"])}
    info = {"min_flights": int(z["min_flights"])} if "min_flights" in z else {}
    if "chunk_done" in z:
        info.update(chunks=int(z["chunk_done"].size),
                    resumed_chunks=int(z["chunk_done"].sum()))
    return SweepResult(axes, metrics, failed, z["messages"], z["flights"],
                       float(z["duration"]), info)


def sweep_hop(config, grid: dict, metrics=DEFAULT_METRICS, duration: float = 10.0, *,
              executor=None, threads=None, chunk=None, checkpoint=None,
              progress=True, max_runs=None, max_bytes=None) -> SweepResult:
    """Simulate the hopper at every point of a design grid and return labelled arrays.

    Parameters
    ----------
    config : SimConfig or int
        The hopper (``biobiped.experiment(4)``, edited as you like) or an experiment number.
    grid : dict
        name -> 1-D list of values; the sweep runs the outer product, in the dict's order.
        Names are those of :func:`biobiped.design.optimize_hop_energy` ("gas.k",
        "gas.attach_x", "vas.q0", ...: set on both legs; :data:`design.HOP_VARIABLES`) or
        scalar float fields of :class:`SimConfig` ("period", "ground_friction", ...), or
        ``"NAME.attached"`` with values 1 and 0: structure NAME (attached on every leg of
        ``config``) kept or removed from both legs, or ``"JOINT.motor"`` with values 1 and 0:
        the joint's motor kept or removed (motor_mode "none": its structure a passive spring)
        on both legs (the axes of :func:`biobiped.ablate`).
    metrics : sequence of str
        Names of :data:`SWEEP_METRICS` (default: energy per leg, duty factor, ground clearance,
        largest voltage). A ``budget.*`` metric turns the runs' energy budget on
        (``energy_budget = 1``, docs/energy.md); without one they run without it.
    duration : float
        Simulated seconds of each run.
    executor : concurrent.futures.Executor, optional
        Where the chunks run (a process pool, ``distributed.Client(...).get_executor()``);
        None: ``threads`` threads in this process (None: every core), each running whole
        chunks in C with the GIL released.
    chunk : int, optional
        Runs per task and per checkpoint write (None: :func:`default_chunk`).
    checkpoint : path, optional
        An .npz that receives every finished chunk as it arrives (written atomically; checked
        writable before any run). If the file exists, the sweep resumes from it and recomputes
        nothing saved there; a file of another sweep (other config, grid, metrics, duration or
        chunk), one whose values do not match the digest saved with them, or one that is no
        sweep's checkpoint is refused (ValueError naming the file).
    progress : bool
        A bar with an ETA on a terminal's stderr.
    max_runs, max_bytes : int, optional
        Caps checked before anything is allocated or run: the grid's runs (None:
        :data:`MAX_RUNS`, 100,000) and the bytes of the sweep's arrays over the grid (None:
        :data:`MAX_OUTPUT_BYTES`, 8 GiB); a grid beyond either is a ValueError stating its
        size and the limit.

    The values are the same, bit for bit, whatever the executor, the thread count, the chunk
    size or a resume: every run is one ``bb_sim_run`` of its own model. Ctrl-C
    (KeyboardInterrupt) cancels the chunks not started, stops those running on this process's
    threads at their next poll (waiting at most a second for them) and leaves the checkpoint
    with every chunk stored before it.
    """
    from .design.hop_problem import _hop_config
    config = _hop_config(config)
    names, values = _check_grid(config, grid)
    if isinstance(metrics, str):
        metrics = (metrics,)
    metrics = tuple(metrics)
    if not metrics:
        raise ValueError("metrics: name at least one of " + ", ".join(SWEEP_METRICS))
    for m in metrics:
        if m not in SWEEP_METRICS:
            raise ValueError(f"metrics: {m!r} is not a sweep metric; known: "
                             f"{', '.join(SWEEP_METRICS)}")
    if len(set(metrics)) != len(metrics):
        raise ValueError(f"metrics: {list(metrics)} names one twice")
    if any(m.startswith("budget.") for m in metrics) and not config.energy_budget:
        config = _budget_config(config, True)  # a budget metric: its runs integrate the budget
    duration, _ = _seconds_rate(duration, 0.0)
    _check_executor(executor)
    nthreads = _threads(threads)
    shape = tuple(len(v) for v in values)
    n = math.prod(shape)
    _check_runs(n, max_runs, f"grid: {' x '.join(map(str, shape))}")
    # What the arrays over the grid take: the points and their meshgrid (8 bytes per axis
    # each), the values and the result's copy (8 bytes per metric each), the messages (an
    # object and a str), the failure flags and flights (and their copies).
    per_run = 16 * len(names) + 16 * (len(metrics) + 1) + 16 + 2 * (1 + 8)
    _check_bytes(n * per_run, max_bytes,
                 f"grid: {n} runs x about {per_run} bytes of the sweep's arrays",
                 "sweep a coarser grid")
    chunk = _check_chunk(chunk, n)
    if checkpoint is not None:
        checkpoint = _check_checkpoint(checkpoint)
    nchunk = -(-n // chunk)
    points = np.stack([g.ravel() for g in np.meshgrid(*values, indexing="ij")], axis=1)
    axes = tuple(Axis(nm, v, _grid_unit(nm)) for nm, v in zip(names, values))
    key = _fingerprint(config, duration, metrics, names, values, chunk)
    # Hopping: a flight per two cycles after the transient (of the base config's period).
    min_flights = max(1, math.floor(0.5 * (duration - config.metrics_skip) / config.period))

    vals = np.full((n, len(metrics)), np.nan)
    failed = np.zeros(n, bool)
    messages = np.full(n, "", dtype=object)
    flights = np.full(n, -1, dtype=np.int64)
    done = np.zeros(nchunk, bool)
    want = tuple(metrics) if "flights" in metrics else tuple(metrics) + ("flights",)
    if checkpoint is not None and os.path.exists(checkpoint):
        vals, failed, messages, flights, done = _resume(checkpoint, key, metrics, n, nchunk)
    resumed = int(done.sum())

    def result(wall):
        labelled = {m: LabelledArray(m, SWEEP_METRICS[m][0], SWEEP_METRICS[m][1], axes,
                                     vals[:, j].reshape(shape).copy())
                    for j, m in enumerate(metrics)}
        return SweepResult(axes, labelled, failed.reshape(shape).copy(),
                           messages.astype(str).reshape(shape), flights.reshape(shape).copy(),
                           duration, {"chunk": chunk, "chunks": nchunk,
                                      "computed_chunks": int(done.sum()) - resumed,
                                      "resumed_chunks": resumed, "wall_time": wall,
                                      "experiment": config.experiment,
                                      "min_flights": min_flights})

    def store(c, out):
        v, f, msg = out
        sl = slice(c * chunk, min(n, (c + 1) * chunk))
        vals[sl] = v[:, :len(metrics)]
        fl = np.nan_to_num(v[:, want.index("flights")], nan=-1.0)
        flights[sl] = np.where(f, -1, fl).astype(np.int64)
        failed[sl], messages[sl] = f, msg
        done[c] = True
        if checkpoint is not None:
            s = result(time.perf_counter() - t0)
            _save_npz(checkpoint, _sweep_arrays(s, {"fingerprint": np.array(key),
                                                    "chunk_done": done.copy()}))

    todo = [c for c in range(nchunk) if not done[c]]
    bar = _Progress(n, "sweep", progress)
    bar.update(resumed * chunk if resumed < nchunk else n)
    t0 = time.perf_counter()
    # Without an executor, `threads` Python threads each run whole chunks in C without the
    # GIL: chunks finish independently (no barrier between them) and are stored as they come.
    own = None
    if executor is None and todo:
        executor = own = ThreadPoolExecutor(max_workers=min(nthreads, len(todo)))
    # Tasks on threads of this process watch `cancel`, set when the sweep stops early (Ctrl-C,
    # a failed task): the C batch's poll raises in them, so they end within about 0.1 s.
    cancel = threading.Event()
    watch = (cancel,) if isinstance(executor, ThreadPoolExecutor) else ()
    futures = {}
    stopped = False
    try:
        for c in todo:
            futures[executor.submit(_sweep_chunk, config, names,
                                    points[c * chunk:min(n, (c + 1) * chunk)], want, duration,
                                    *((1,) + watch if watch else ()))] = c
        pending = set(futures)
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for f in finished:
                store(futures[f], f.result())
                bar.update(min(n, int(done.sum()) * chunk))
    except BaseException:
        stopped = True
        cancel.set()
        for f in futures:
            f.cancel()
        raise
    finally:
        bar.close()
        if own is not None:
            if stopped:
                wait(list(futures), timeout=_STOP_WAIT)
            own.shutdown(wait=not stopped, cancel_futures=True)
    return result(time.perf_counter() - t0)


def _resume(path, key, metrics, n, nchunk):
    """The arrays of a checkpoint of this very sweep, or ValueError naming the file."""
    z = _read_npz(path, "checkpoint", need_digest=True)
    p = os.fspath(path)
    if "fingerprint" not in z or str(z["fingerprint"]) != key:
        raise ValueError(f"checkpoint: {p} holds another sweep (other configuration, grid, "
                         f"metrics, duration or chunk); remove it or name another file")
    if "chunk_done" not in z or any(f"metric:{m}" not in z for m in metrics) or \
            z["failed"].size != n or z["chunk_done"].size != nchunk:
        raise ValueError(f"checkpoint: {p} does not match this sweep's size")
    vals = np.stack([z[f"metric:{m}"].ravel() for m in metrics], axis=1)
    failed = z["failed"].ravel().copy()
    messages = z["messages"].ravel().astype(object)
    flights = z["flights"].ravel().astype(np.int64)
    done = z["chunk_done"].astype(bool)
    return vals, failed, messages, flights, done

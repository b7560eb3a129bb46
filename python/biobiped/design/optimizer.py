"""The generic optimizer front end: any design problem given as a Python function on the C
optimizer layer (``include/biobiped/opt.h``), and what every design run returns.

:func:`minimize` runs NLopt by name; :class:`OptimizeResult`, :class:`History`,
:class:`Progress` and :class:`OptimizationError` describe a run; the helpers here check the
arguments the curve fits (:mod:`.fit`) and the hop-energy problem (:mod:`.hop_problem`) share.
"""
from __future__ import annotations

import collections
import dataclasses
import math
import numbers

import numpy as np

from .. import _core

#: NLopt's result codes: name (for example ``"XTOL_REACHED"``) -> one-line meaning.
STATUS = {name: meaning for _, (name, meaning) in sorted(_core.opt_statuses().items())}


#: Every algorithm NLopt knows, name -> description (those marked "NOT COMPILED" are refused).
ALGORITHMS = dict(_core.opt_algorithms())


#: What a progress callback receives after every evaluation (evaluation 0 is the start).
Progress = collections.namedtuple(
    "Progress", "evaluation budget objective best_objective violation best_violation seconds")


class OptimizationError(RuntimeError):
    """NLopt (or a problem's evaluation) failed. ``status`` is NLopt's code as text (for
    example ``"ROUNDOFF_LIMITED"``), ``result`` the best design found before the failure."""

    def __init__(self, message, status, result):
        super().__init__(message)
        self.status = status
        self.result = result


@dataclasses.dataclass(frozen=True)
class History:
    """Every evaluation of a run, in order: ``x`` (evaluations x variables, columns named by
    ``names``), ``f`` (objective) and ``c`` (evaluations x constraints, feasible when <= 0)."""

    names: tuple
    x: np.ndarray
    f: np.ndarray
    c: np.ndarray

    def best(self, ctol=1e-8):
        """The best objective so far after each evaluation, counting only designs whose
        constraints hold within ``ctol`` (NaN until the first such design)."""
        ok = np.all(self.c <= ctol, axis=1) if self.c.size else np.ones(len(self.f), bool)
        f = np.where(ok, self.f, np.inf)
        best = np.minimum.accumulate(f) if len(f) else f
        return np.where(np.isfinite(best), best, np.nan)


@dataclasses.dataclass(frozen=True)
class OptimizeResult:
    """The outcome of a run.

    ``x`` and ``x0`` map variable names to the best and the start design; ``objective`` and
    ``start_objective`` are their objectives; ``constraints_satisfied`` tells whether every
    constraint holds at ``x`` (``max_violation`` is the largest ``c_i``, 0 when they hold);
    ``status`` is NLopt's code as text and ``message`` its meaning; ``evaluations`` counts
    the problem's evaluations (the start included), ``seconds`` the wall time.
    """

    x: dict
    x0: dict
    objective: float
    start_objective: float
    constraints_satisfied: bool
    max_violation: float
    status: str
    message: str
    evaluations: int
    seconds: float
    algorithm: str
    local_algorithm: str | None
    history: History


def _check_unique(vary):
    dup = sorted({n for n in vary if vary.count(n) > 1})
    if dup:
        raise ValueError(f"vary: {', '.join(dup)} named more than once")


def _is_real(value):
    """A real number (numpy's too), not a bool (True is no bound or tolerance) nor a str."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def _real(value, what, *, optional=False, finite=False, low=None):
    """``value`` as a float, or the TypeError / ValueError that names ``what``: a real number
    (None too if ``optional``), finite if ``finite``, > ``low`` if given."""
    if optional and value is None:
        return None
    if not _is_real(value):
        raise TypeError(f"{what}: expected {'None or ' if optional else ''}a number, got "
                        f"{type(value).__name__}")
    x = float(value)
    if finite and not math.isfinite(x):
        rule = "a finite number" + (f" > {low:g}" if low is not None else "")
        raise ValueError(f"{what}: must be {rule} (got {value!r})")
    if low is not None and not x > low:
        raise ValueError(f"{what}: must be a finite number > {low:g} (got {value!r})")
    return x


def _count(value, what, low):
    """``value`` as an int >= low (numpy integers too, never a bool)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{what}: expected an int >= {low}, got {type(value).__name__}")
    if value < low:
        raise ValueError(f"{what}: expected an int >= {low}, got {value}")
    return int(value)


def _pair(value, what):
    try:
        lo, hi = value
    except (TypeError, ValueError):
        lo = hi = None
    if not (_is_real(lo) and _is_real(hi)):
        raise TypeError(f"{what}: expected a pair (low, high) of numbers, got {value!r}")
    if math.isnan(lo) or math.isnan(hi):
        raise ValueError(f"{what}: must not be NaN (got {value!r})")
    return float(lo), float(hi)


def _check_bounds(bounds, vary):
    if not isinstance(bounds, dict):
        raise TypeError(f"bounds: expected a dict name -> (low, high), got "
                        f"{type(bounds).__name__}")
    extra = [n for n in bounds if n not in vary]
    if extra:
        raise ValueError(f"bounds: {', '.join(map(repr, extra))} not in vary")
    missing = [n for n in vary if n not in bounds]
    if missing:
        raise ValueError(f"bounds: no (low, high) for {', '.join(map(repr, missing))}")
    pairs = [_pair(bounds[n], f"bounds[{n!r}]") for n in vary]
    return [p[0] for p in pairs], [p[1] for p in pairs]


def _start(current, vary, x0):
    """The start values of ``vary``: ``x0`` (a dict of some of them) over ``current`` (a dict
    name -> value holding every name in ``vary``)."""
    if x0 is None:
        return [current[n] for n in vary]
    if not isinstance(x0, dict):
        raise TypeError(f"x0: expected a dict name -> value, got {type(x0).__name__}")
    extra = [n for n in x0 if n not in vary]
    if extra:
        raise ValueError(f"x0: {', '.join(map(repr, extra))} not in vary")
    return [_real(x0[n], f"x0[{n!r}]", finite=True) if n in x0 else current[n] for n in vary]


#: The options that are real numbers (the C layer checks their ranges, this layer their type).
_REAL_OPTIONS = ("xtol_rel", "ftol_rel", "ftol_abs", "stopval", "maxtime", "ctol")


def _options(algorithm, local_algorithm, progress, **stop):
    for name in _REAL_OPTIONS:
        if isinstance(stop.get(name), (bool, np.bool_)):
            raise TypeError(f"{name}: expected a real number, got bool")
    opts = {"algorithm": algorithm, "local_algorithm": local_algorithm}
    opts.update({k: v for k, v in stop.items() if v is not None})
    if progress is not None:
        if not callable(progress):
            raise TypeError(f"progress: expected a callable, got {type(progress).__name__}")
        opts["progress"] = lambda *a: progress(Progress(*a))
    return opts


def _result_fields(d, names, x0):
    """The OptimizeResult fields of a run dict from the C layer (:func:`_raise_if_failed`
    raises for a failed run)."""
    return dict(
        x=dict(zip(names, map(float, d["x"]))), x0=dict(zip(names, map(float, x0))),
        objective=d["objective"], start_objective=d["objective_start"],
        constraints_satisfied=bool(d["feasible"]), max_violation=d["violation"],
        status=d["status"], message=d["message"], evaluations=d["evaluations"],
        seconds=d["seconds"], algorithm=d["algorithm"], local_algorithm=d["local_algorithm"],
        history=History(tuple(names), d["history_x"], d["history_f"], d["history_c"]))


def _raise_if_failed(d, result):
    if d["code"] not in ("BB_OK", "BB_ERR_INTERRUPTED"):
        raise OptimizationError(d["message"], d["status"], result)
    return result


def minimize(fun, x0, bounds, *, constraints=0, jac=False, names=None, algorithm=None,
             local_algorithm=None, xtol_rel=1e-8, ftol_rel=0.0, ftol_abs=0.0, stopval=None,
             maxeval=0, maxtime=0.0, ctol=1e-8, seed=1, population=0,
             progress=None) -> OptimizeResult:
    """Minimise ``fun`` over a box with the optimizer layer (any NLopt algorithm by name).

    ``fun(x)`` (``x`` a float64 array) returns the objective ``f``; with ``constraints=m > 0``
    it returns ``(f, c)`` with ``m`` values that must be ``<= 0``; with ``jac=True`` it
    returns ``(f, grad)`` or ``(f, grad, c, jac)`` (``jac`` m x n). ``bounds`` is a sequence
    of ``(low, high)`` (infinite allowed for local algorithms). Defaults: LD_SLSQP with
    gradients, else LN_COBYLA with constraints, else LN_BOBYQA; no evaluation budget. The
    other options are those of :func:`fit_torque_curve`. Exceptions raised by ``fun`` or
    ``progress`` stop the run and propagate.
    """
    if not callable(fun):
        raise TypeError(f"fun: expected a callable, got {type(fun).__name__}")
    x0 = np.asarray(x0, dtype=float).ravel()
    pairs = [_pair(p, f"bounds[{i}]") for i, p in enumerate(bounds)]
    if len(pairs) != len(x0):
        raise ValueError(f"bounds: {len(pairs)} pairs for {len(x0)} variables")
    if names is None:
        names = [f"x[{i}]" for i in range(len(x0))]
    names = [str(n) for n in names]
    if (isinstance(constraints, (bool, np.bool_)) or not isinstance(constraints, (int, np.integer))
            or constraints < 0):
        raise ValueError(f"constraints: expected a count >= 0, got {constraints!r}")
    constraints = int(constraints)
    opts = _options(algorithm, local_algorithm, progress, xtol_rel=xtol_rel, ftol_rel=ftol_rel,
                    ftol_abs=ftol_abs, stopval=stopval, maxeval=maxeval, maxtime=maxtime,
                    ctol=ctol, seed=seed, population=population)
    d = _core.minimize(fun, x0, [p[0] for p in pairs], [p[1] for p in pairs], constraints,
                       bool(jac), names, opts)
    return _raise_if_failed(d, OptimizeResult(**_result_fields(d, names, x0)))

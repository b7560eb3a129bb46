"""The hop-energy problem: the structure parameters of the hopper that use the least energy
over a hopping run, under duty-factor, clearance and voltage limits; each evaluation is one
simulation (``include/biobiped/hop.h``, docs/design.md). "hop energy" here is the
optimisation; the runs themselves are :mod:`biobiped.sim` (``biobiped hop``) and their
post-processing :mod:`biobiped.hopping`.
"""
from __future__ import annotations

import collections
import dataclasses
import math

import numpy as np

from .. import _core
from .optimizer import (OptimizationError, OptimizeResult, _check_bounds, _check_unique,
                        _is_real, _options, _raise_if_failed, _real, _result_fields, _start)
from .fit import _flat_params, _with_params

#: Every design variable of the hop problem, ``"structure.parameter"`` (both legs alike).
HOP_VARIABLES = tuple(_core.hop_variables())


#: The default problem of each hopping experiment (``biobiped optimize hop-energy``): the
#: variables and their bounds (SI). Run 4: the GAS spring (1 to 32 N/mm around Table III's
#: 8) and its attachment on the heel, in a 40 x 40 mm box behind and below the ankle around
#: Table III's AP1 point (-34, -12) mm (the heel contact point is at (-42, -43) mm); run 3,
#: which has no GAS: the stiffness of the knee and ankle u-SEAs.
HOP_PROBLEMS = {
    4: {"gas.k": (1000.0, 32000.0), "gas.attach_x": (-0.06, -0.02),
        "gas.attach_y": (-0.04, 0.0)},
    3: {"vas.k": (5000.0, 40000.0), "sol.k": (2000.0, 30000.0)},
}


#: Units of the variables' parameters, for reports.
_PARAM_UNITS = {"k": "N/m", "d": "N m s/rad", "r_m": "m", "q0": "rad", "q0_1": "rad",
                "q0_2": "rad"}


def _param_unit(name):
    structure, param = name.split(".", 1)
    if structure == "glil" and param == "k":
        return "N m/rad"
    return _PARAM_UNITS.get(param, "m")


@dataclasses.dataclass(frozen=True)
class HopResult(OptimizeResult):
    """A hop-energy run's outcome: an :class:`OptimizeResult` (objective: the energy one leg
    consumes over the run, Table V's sum, in J) and

    ``config`` (a :class:`biobiped.sim.SimConfig` with the answer on both legs) and
    ``start_config``; ``duration`` [s] of every simulation; ``limits`` (``duty_max``,
    ``clearance_min`` [m], ``voltage_max`` [V]: the constraints' thresholds); ``metrics`` (a
    fresh simulation of the answer, after the run) and ``start_metrics`` (the start's), as
    :attr:`biobiped.sim.SimResult.metrics`; ``answer_constraints`` (the fresh run's three
    constraint values, feasible when <= 0: duty, clearance, voltage); ``failed_evaluations``
    (designs the simulator could not run, counted as infeasible); ``energy_saved`` [J] and
    ``saved_fraction`` against the start.
    """

    config: object = None
    start_config: object = None
    duration: float = 10.0
    limits: dict = None
    metrics: dict = None
    start_metrics: dict = None
    answer_constraints: tuple = ()
    failed_evaluations: int = 0
    #: A multi-start's every local search (HopResult, or the OptimizationError of one that
    #: failed), in start order; () for a single run.
    starts: tuple = ()

    @property
    def energy_saved(self) -> float:
        return self.start_objective - self.metrics["energy_leg"]

    @property
    def saved_fraction(self) -> float:
        return self.energy_saved / self.start_objective if self.start_objective else math.nan

    def figures(self, which="answer") -> dict:
        """The hopping figures the constraints use, of the answer or the start: energy [J],
        duty factor (largest of the legs), ground clearance [m] (smallest), largest
        demanded voltage [V]."""
        m = self.metrics if which == "answer" else self.start_metrics
        return {"energy_J": m["energy_leg"], "duty_factor": max(m["duty_factor"]),
                "ground_clearance_m": min(m["ground_clearance"]),
                "max_command_voltage_V": m["max_command_voltage"]}


def _hop_config(config):
    from .. import sim
    if isinstance(config, (int, np.integer)) and not isinstance(config, bool):
        return sim.experiment(int(config))
    if not isinstance(config, sim.SimConfig):
        raise TypeError(f"config: expected a SimConfig (biobiped.experiment(n)) or an "
                        f"experiment number, got {type(config).__name__}")
    return config


def _hop_objective(objective):
    """The C hop problem's objective index of ``objective``: -1 for "energy", else the budget
    entry's place in the C table."""
    from .. import sim
    if isinstance(objective, str) and objective == "energy":
        return -1
    names = list(sim.BUDGET)
    if not isinstance(objective, str) or objective not in names:
        raise ValueError(f"objective: expected 'energy' or a budget entry "
                         f"({', '.join(names)}), got {objective!r}")
    return names.index(objective)


def _hop_get(config, name):
    structure, param = name.split(".", 1)
    obj = getattr(config.legs[0], structure)
    if obj is None:
        raise ValueError(f"vary: {name}: the configuration does not attach {structure} "
                         f"(experiment 3 has no gas; attach it to config.legs or start from "
                         f"experiment 4 or 0)")
    return _flat_params(obj)[param]


def _hop_apply(config, values):
    """A copy of config with the variables (name -> value) set on both legs."""
    out = config.copy()
    by_structure = collections.defaultdict(dict)
    for name, v in values.items():
        structure, param = name.split(".", 1)
        by_structure[structure][param] = v
    for leg in out.legs:
        for structure, vals in by_structure.items():
            setattr(leg, structure, _with_params(getattr(leg, structure), vals))
    return out


# The message of a start that never touches the ground under limits="start" (the single run
# raises the same from C, csrc/pyext/py_hop.c).
NO_STANCE = ("duty_max: the start design never touches the ground in the run (duty factor 0), "
             "so it gives no duty-factor limit to keep; set duty_max (1: none), or a longer "
             "duration")


def _hop_limits(config, limits, duty_max, clearance_min, voltage_max):
    from .. import sim
    if limits not in ("start", "paper", "none"):
        raise ValueError(f"limits: expected 'start', 'paper' or 'none', got {limits!r}")
    duty, clear = None, None   # None: the start's own, measured in C
    if limits == "paper":
        if config.experiment not in (3, 4):
            raise ValueError("limits: 'paper' needs experiment 3 or 4 (the paper reports the "
                             f"duty factor and clearance of those), not {config.experiment}")
        row = sim.PAPER_TABLE5[config.experiment]
        duty, clear = row["duty_factor"], row["ground_clearance"]
    elif limits == "none":
        duty, clear = 1.0, 0.0
    # The types here; the ranges (duty in (0, 1], clearance >= 0, voltage > 0) in C.
    if duty_max is not None:
        duty = _real(duty_max, "duty_max", optional=True)
    if clearance_min is not None:
        clear = _real(clearance_min, "clearance_min", optional=True)
    volt = _real(voltage_max, "voltage_max", optional=True)
    return duty, clear, volt


def _check_hop_vary(vary):
    """``vary`` as a list of distinct names of :data:`HOP_VARIABLES`, or the error that names
    the first one that is not."""
    if isinstance(vary, str) or not hasattr(vary, "__iter__"):
        raise TypeError(f"vary: expected a list of names like 'gas.k', got {vary!r}")
    vary = list(vary)
    if not vary:
        raise ValueError("vary: no design variable; name at least one, for example 'gas.k' "
                         "(biobiped.design.HOP_VARIABLES)")
    for name in vary:
        if not isinstance(name, str):
            raise TypeError(f"vary: expected names (str), got {name!r}")
        if name not in HOP_VARIABLES:
            structure = name.split(".", 1)[0]
            known = [v for v in HOP_VARIABLES if v.startswith(structure + ".")]
            hint = (f"{structure} has {', '.join(k.split('.', 1)[1] for k in known)}" if known
                    else "a name is structure.parameter, for example gas.k")
            raise ValueError(f"vary: {name!r} is not a design variable of the hopper; {hint}")
    _check_unique(vary)
    return vary


def optimize_hop_energy(config, vary, bounds, algorithm=None, *, duration=10.0, limits="start",
                        duty_max=None, clearance_min=None, voltage_max=None, x0=None,
                        local_algorithm=None, xtol_rel=1e-4, ftol_rel=0.0, ftol_abs=0.0,
                        stopval=None, maxeval=200, maxtime=0.0, ctol=1e-8, seed=1,
                        population=0, progress=None, starts=1, executor=None,
                        objective="energy") -> HopResult:
    """Choose structure parameters that minimise the energy of hopping, under constraints.

    Every evaluation simulates ``duration`` seconds of the hopper (``config``, with the
    design on both legs) and takes as objective the energy one leg consumes (Table V's sum
    of hip, knee and ankle, eq. (27) with positive power only, in J), subject to

    * duty factor of each leg ``<= duty_max``,
    * ground clearance of each leg ``>= clearance_min`` [m],
    * the largest voltage the PD controllers demand ``<= voltage_max`` [V] (the default,
      the supply voltage ``config.voltage_limit``, means: no motor ever saturates).

    Parameters
    ----------
    config : SimConfig or int
        The hopper (trunk on the guide, on the ground): ``biobiped.experiment(3)`` or ``(4)``,
        edited as you like, or the experiment number.
    vary : list of str
        Variables ``"structure.parameter"`` (:data:`HOP_VARIABLES`), for example
        ``["gas.k", "gas.attach_x", "gas.attach_y"]``; the structure must be attached.
    bounds : dict
        ``name -> (low, high)`` for every variable, finite (:data:`HOP_PROBLEMS` has the
        defaults of runs 3 and 4). Bounds that let a tendon reach zero length are refused.
    algorithm : str, optional
        An NLopt algorithm that takes inequality constraints: ``"LN_COBYLA"`` (default),
        ``"GN_ISRES"`` (global; set ``maxeval``), ``"LN_AUGLAG"`` (with ``local_algorithm``
        ``"LN_BOBYQA"`` or ``"LN_SBPLX"``). The problem has no gradients.
    duration : float
        Simulated seconds per evaluation (default 10, Table V's runs); the metrics leave out
        the first ``config.metrics_skip`` seconds.
    objective : str
        What is minimised: ``"energy"`` (default), the energy one leg consumes (Table V), or
        the name of an entry of the energy budget (:data:`biobiped.sim.BUDGET`,
        docs/energy.md), one leg's share: ``"copper"`` minimises the copper loss, say. The
        result's ``objective`` is then that entry [J]; ``metrics["budget"]`` has the rest
        (its runs integrate the budget, ``energy_budget = 1``; with "energy" they do not).
    limits : str
        Where ``duty_max`` and ``clearance_min`` come from: ``"start"`` (default: the start
        design's own figures, i.e. hop no worse than it), ``"paper"`` (Table V's figures of
        the experiment: 0.30 and 13 cm for run 3, 0.29 and 14 cm for run 4) or ``"none"``.
    duty_max, clearance_min, voltage_max : float, optional
        Explicit thresholds, overriding ``limits`` (``voltage_max=math.inf`` turns the
        voltage constraint off).
    x0 : dict, optional
        Start values of some variables (default: the configuration's own), inside bounds.
    local_algorithm, xtol_rel, ftol_rel, ftol_abs, stopval, maxeval, maxtime, ctol, seed, population
        As in :func:`fit_torque_curve`; the budget ``maxeval`` defaults to 200 simulations,
        ``xtol_rel`` to 1e-4.
    progress : callable, optional
        ``progress(p)`` with a :class:`Progress` after every simulation; returning a true
        value stops the run. Ctrl-C stops it too (KeyboardInterrupt). Not with ``executor``.
    starts : int or list of dict
        A multi-start: that many local searches (``algorithm``, each with the budget
        ``maxeval``), the first from ``x0`` (or the configuration's design), the others from
        points drawn uniformly inside the bounds (``seed``), or one search per given start
        dict. All use the limits of the configuration's own design (``limits="start"``: its
        duty factor and clearance, measured once), so that they solve the same problem; the
        answer is the best feasible one (the least violating if none is), with every search
        in ``starts``.
    executor : concurrent.futures.Executor, optional
        Runs the local searches of a multi-start in parallel (a process pool, a Dask
        cluster's ``client.get_executor()``); the answers are those of the serial run.

    Returns
    -------
    HopResult
        With ``metrics`` from a fresh simulation of the answer.

    A design the simulator cannot run (it diverges or needs too many steps) counts as
    infeasible: every constraint +1 and the start's energy as objective.

    Raises
    ------
    TypeError, ValueError
        For a bad problem (naming the argument and the rule), or a start the simulator
        cannot run.
    OptimizationError
        When NLopt fails.
    """
    config = _hop_config(config)
    if not _is_real(duration):
        raise TypeError(f"duration: expected a number of seconds, got {duration!r}")
    vary = _check_hop_vary(vary)
    lower, upper = _check_bounds(bounds, vary)
    start = _start({n: _hop_get(config, n) for n in vary}, vary, x0)
    if not (isinstance(starts, (int, np.integer)) and not isinstance(starts, bool)
            and starts == 1) or executor is not None:
        return _multistart(config, vary, bounds, lower, upper, start, starts, executor,
                           progress, dict(
                               algorithm=algorithm, duration=duration, limits=limits,
                               duty_max=duty_max, clearance_min=clearance_min,
                               voltage_max=voltage_max, local_algorithm=local_algorithm,
                               xtol_rel=xtol_rel, ftol_rel=ftol_rel, ftol_abs=ftol_abs,
                               stopval=stopval, maxeval=maxeval, maxtime=maxtime, ctol=ctol,
                               seed=seed, population=population, objective=objective))
    try:
        duration = float(duration)
    except (TypeError, ValueError):
        raise TypeError(f"duration: expected a number of seconds, got {duration!r}") from None
    lim = _hop_limits(config, limits, duty_max, clearance_min, voltage_max)
    opts = _options(algorithm, local_algorithm, progress, xtol_rel=xtol_rel, ftol_rel=ftol_rel,
                    ftol_abs=ftol_abs, stopval=stopval, maxeval=maxeval, maxtime=maxtime,
                    ctol=ctol, seed=seed, population=population)
    # Always a callback: each evaluation is a simulation, so Ctrl-C is looked for after each.
    opts.setdefault("progress", lambda *a: False)
    d = _core.hop_optimize(config._c_fields(), config._leg_tuples(), vary, lower, upper, start,
                           duration, lim, opts, _hop_objective(objective))
    fields = _result_fields(d, vary, start)
    c = d["history_c"]
    failed = int(np.sum(np.all(c == 1.0, axis=1) & (d["history_f"] == d["failure_objective"])))
    if d["answer_code"] != "BB_OK":
        raise OptimizationError(f"the answer could not be simulated again: "
                                f"{d['answer_message']}", d["status"], None)
    result = HopResult(
        **fields, config=_hop_apply(config, fields["x"]), start_config=config.copy(),
        duration=duration,
        limits=dict(zip(("duty_max", "clearance_min", "voltage_max"), d["limits"])),
        metrics=d["answer_metrics"], start_metrics=d["start_metrics"],
        answer_constraints=tuple(d["answer_constraints"]), failed_evaluations=failed)
    return _raise_if_failed(d, result)


def _local_search(config, vary, bounds, x0, options):
    """One local search of a multi-start (a task of an executor)."""
    try:
        return optimize_hop_energy(config, vary, bounds, x0=x0, **options)
    except OptimizationError as e:
        return e


def _multistart(config, vary, bounds, lower, upper, start, starts, executor, progress, options):
    """optimize_hop_energy's multi-start: local searches from many starts, maybe in parallel."""
    from .. import sim
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise TypeError(f"executor: expected a concurrent.futures.Executor, got "
                        f"{type(executor).__name__}")
    if progress is not None:
        raise ValueError("progress: not available for a multi-start (its searches may run "
                         "in other processes)")
    if isinstance(starts, (int, np.integer)) and not isinstance(starts, bool):
        if starts < 1:
            raise ValueError(f"starts: expected an int >= 1 or a list of start dicts, got "
                             f"{starts}")
        rng = np.random.default_rng(options["seed"])
        points = [dict(zip(vary, start))] + [
            dict(zip(vary, (float(v) for v in rng.uniform(lower, upper))))
            for _ in range(int(starts) - 1)]
    elif isinstance(starts, (list, tuple)) and starts and all(isinstance(p, dict)
                                                                for p in starts):
        points = [dict(p) for p in starts]
        for p in points:
            _start({n: _hop_get(config, n) for n in vary}, vary, p)   # names, bounds
    else:
        raise TypeError(f"starts: expected an int >= 1 or a non-empty list of dicts, got "
                        f"{starts!r}")
    # Every search with the limits of the configuration's own design, as one run would.
    duty, clear, volt = _hop_limits(config, options["limits"], options["duty_max"],
                                    options["clearance_min"], options["voltage_max"])
    if duty is None or clear is None:
        r = sim.simulate(config, options["duration"], rate=0.0, progress=False)
        if duty is None and not max(r.metrics["duty_factor"]) > 0.0:
            raise ValueError(NO_STANCE)
        duty = max(r.metrics["duty_factor"]) if duty is None else duty
        clear = min(r.metrics["ground_clearance"]) if clear is None else clear
    options = dict(options, limits="none", duty_max=duty, clearance_min=clear,
                   voltage_max=volt)
    if executor is None:
        results = [_local_search(config, vary, bounds, p, options) for p in points]
    else:
        futures = [executor.submit(_local_search, config, vary, bounds, p, options)
                   for p in points]
        results = [f.result() for f in futures]
    ok = [r for r in results if isinstance(r, HopResult)]
    if not ok:
        raise results[0]
    best = min(ok, key=lambda r: (not r.constraints_satisfied, r.max_violation
                                  if not r.constraints_satisfied else r.objective))
    return dataclasses.replace(best, starts=tuple(results))


def hop_energy(experiment=4, algorithm=None, maxeval=200, duration=10.0, limits="start",
               seed=1, progress=None) -> HopResult:
    """The default hop-energy problem of an experiment (the command ``biobiped optimize
    hop-energy``): :data:`HOP_PROBLEMS` ``[experiment]`` from Table III's design, with
    :func:`optimize_hop_energy`'s defaults (LN_COBYLA, the start's duty factor and clearance
    as limits, no motor saturating)."""
    if experiment not in HOP_PROBLEMS:
        raise ValueError(f"experiment: the hop problem is defined for runs "
                         f"{' and '.join(map(str, sorted(HOP_PROBLEMS)))} (got {experiment!r})")
    bounds = HOP_PROBLEMS[experiment]
    return optimize_hop_energy(experiment, list(bounds), bounds, algorithm, duration=duration,
                               limits=limits, maxeval=maxeval, seed=seed, progress=progress)

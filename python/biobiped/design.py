"""Design optimization on NLopt: torque-curve fits with exact gradients, energy-optimal hopping
designs (each evaluation a simulation), motor set-points, and any design problem given as a
Python function.

The optimizer layer lives in C (``include/biobiped/opt.h``, docs/design.md); this module
checks arguments, converts them and builds result objects.

>>> import numpy as np
>>> from biobiped import presets, design
>>> vas = presets.vas()                                     # Table III's knee u-SEA
>>> q = np.radians(np.linspace(-90, 0, 46))
>>> want = presets.vas(k=11000.0, q0=-0.9).evaluate(q, 0.6).tau_joint
>>> r = design.fit_torque_curve(vas, q, want, ["k", "q0"],
...                             {"k": (1e3, 5e4), "q0": (-1.6, 0.5)}, theta=0.6)
>>> round(r.x["k"]), round(r.x["q0"], 6), r.status
(11000, -0.9, 'XTOL_REACHED')

Units are SI (m, rad, N, N m, N/m); parameter names and conventions follow docs/conventions.md.
"""
from __future__ import annotations

import collections
import dataclasses
import math

import numpy as np

from . import _core
from .structures import USEA, Passive, Biarticular, Leg

__all__ = ["fit_torque_curve", "minimize", "set_point", "spring_leg_knee_torque",
           "spring_leg_stiffness", "fit_knee", "optimize_hop_energy", "hop_energy",
           "FitResult", "HopResult", "OptimizeResult", "History", "Progress",
           "OptimizationError", "STATUS", "ALGORITHMS", "PARAMETERS", "QUANTITIES",
           "HOP_VARIABLES", "HOP_PROBLEMS"]

#: NLopt's result codes: name (for example ``"XTOL_REACHED"``) -> one-line meaning.
STATUS = {name: meaning for _, (name, meaning) in sorted(_core.opt_statuses().items())}

#: Every algorithm NLopt knows, name -> description (those marked "NOT COMPILED" are refused).
ALGORITHMS = dict(_core.opt_algorithms())

#: The parameters each structure type can vary, in the C library's order.
PARAMETERS = {"USEA": _core.param_names(0), "Passive": _core.param_names(1),
              "Biarticular": _core.param_names(2)}

#: The quantities a fit can target, per structure type.
QUANTITIES = {"USEA": ("tau_joint", "tau_motor", "stiffness"),
              "Passive": ("tau_joint", "stiffness"), "Biarticular": ("tau_joint", "stiffness")}
_QUANTITY_CODE = {"tau_joint": 0, "tau_motor": 1, "stiffness": 2}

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


@dataclasses.dataclass(frozen=True)
class FitResult(OptimizeResult):
    """A fit's outcome: an :class:`OptimizeResult` and ``structure`` (a new object with the
    fitted parameters), ``quantity``, ``target``, ``fitted`` and ``start_values`` (the
    structure's output at the answer and at the start, shaped like ``target``) and
    ``rms_error``, the weighted root-mean-square residual ``sqrt(objective / sum(weights))``
    in the quantity's unit."""

    structure: object = None
    quantity: str = "tau_joint"
    target: np.ndarray = None
    fitted: np.ndarray = None
    start_values: np.ndarray = None
    rms_error: float = math.nan


# ---- argument handling --------------------------------------------------------------------

def _kind(structure):
    for cls in (USEA, Passive, Biarticular):
        if isinstance(structure, cls):
            return cls.__name__
    raise TypeError(f"structure: expected a USEA, Passive or Biarticular, got "
                    f"{type(structure).__name__}")


def _check_vary(vary, kind):
    if isinstance(vary, str) or not hasattr(vary, "__iter__"):
        raise TypeError(f"vary: expected a list of parameter names, got {vary!r}")
    vary = list(vary)
    names = PARAMETERS[kind]
    if not vary:
        raise ValueError(f"vary: no parameter to vary; name at least one of {', '.join(names)}")
    for name in vary:
        if name in names:
            continue
        if kind == "Passive" and name == "r_m":
            raise ValueError("vary: 'r_m' is not a parameter of a Passive tendon (it has no "
                             f"motor pulley); its parameters are {', '.join(names)}")
        raise ValueError(f"vary: unknown parameter {name!r}; a {kind} has {', '.join(names)}")
    _check_unique(vary)
    return vary


def _check_unique(vary):
    dup = sorted({n for n in vary if vary.count(n) > 1})
    if dup:
        raise ValueError(f"vary: {', '.join(dup)} named more than once")


def _pair(value, what):
    try:
        lo, hi = value
        return float(lo), float(hi)
    except (TypeError, ValueError):
        raise TypeError(f"{what}: expected a pair (low, high) of numbers, got {value!r}") from None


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


def _flat_params(structure):
    """Every parameter of a structure under its flat name ("attach_x", "q0_1", ...)."""
    out = {}
    for field, value in structure.params().items():
        if isinstance(value, tuple):
            suffix = ("_1", "_2") if field == "q0" else ("_x", "_y")
            out.update({field + s: v for s, v in zip(suffix, value)})
        else:
            out[field] = value
    return out


def _with_params(structure, values):
    """A copy of the structure with some flat parameters changed."""
    p = structure.params()
    for name, v in values.items():
        for field, suffix in (("attach", ("_x", "_y")), ("fixed", ("_x", "_y")),
                              ("offset", ("_x", "_y")), ("q0", ("_1", "_2"))):
            if name.startswith(field) and name[len(field):] in suffix:
                pair = list(p[field])
                pair[suffix.index(name[len(field):])] = v
                p[field] = tuple(pair)
                break
        else:
            p[name] = v
    return type(structure)(**p)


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
    return [float(x0.get(n, current[n])) for n in vary]


def _options(algorithm, local_algorithm, progress, **stop):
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


# ---- the curve fit --------------------------------------------------------------------------

def _fit_inputs(kind, q, theta, target, weights, quantity):
    """Flat inputs (q, b, target, weights) of the C fit and the target's shape."""
    q = np.asarray(q, dtype=float)
    target = np.asarray(target, dtype=float)
    if kind == "Biarticular":
        if theta is not None:
            raise TypeError("theta: a Biarticular tendon has no motor; give q with a last axis "
                            "of 2 (q1, q2) instead")
        if q.ndim == 0 or q.shape[-1] != 2:
            raise ValueError(f"q: a Biarticular fit needs joint-angle pairs, a last axis of 2 "
                             f"(q1, q2); got shape {q.shape}")
        shape = q.shape[:-1]
        a, b = q[..., 0].ravel(), q[..., 1].ravel()
        tail = (2,) if quantity == "tau_joint" else (2, 2)
    else:
        if kind == "Passive" and theta is not None:
            raise TypeError("theta: a Passive tendon has no motor angle; leave theta out")
        try:
            q, th = np.broadcast_arrays(q, 0.0 if theta is None else np.asarray(theta, float))
        except ValueError:
            raise ValueError(f"q, theta: shapes {np.shape(q)} and {np.shape(theta)} cannot be "
                             "broadcast") from None
        shape = q.shape
        a, b = q.ravel(), (None if kind == "Passive" else th.ravel())
        tail = ()
    if target.shape != shape + tail:
        raise ValueError(f"target: shape {target.shape} does not match q (expected "
                         f"{shape + tail} for {quantity} of a {kind})")
    w = None
    if weights is not None:
        try:
            w = np.broadcast_to(np.asarray(weights, dtype=float), target.shape)
        except ValueError:
            raise ValueError(f"weights: shape {np.shape(weights)} cannot be broadcast to the "
                             f"target's {target.shape}") from None
    if tail == (2, 2):
        # The symmetric matrix as (S11, S12, S22); S12 weighted for both off-diagonal entries.
        scale = max(1.0, float(np.nanmax(np.abs(target)))) if target.size else 1.0
        if np.any(np.abs(target[..., 0, 1] - target[..., 1, 0]) > 1e-12 * scale):
            raise ValueError("target: a stiffness matrix is symmetric, but target[..., 0, 1] "
                             "differs from target[..., 1, 0]")
        flat_t = np.stack([target[..., 0, 0], target[..., 0, 1], target[..., 1, 1]], -1)
        if w is not None:
            w = np.stack([w[..., 0, 0], w[..., 0, 1] + w[..., 1, 0], w[..., 1, 1]], -1)
    else:
        flat_t = target
    return a, b, flat_t.ravel(), None if w is None else w.ravel(), target.shape


def _unflatten(values, shape, quantity, kind):
    if kind == "Biarticular" and quantity == "stiffness":
        s11, s12, s22 = values[:, 0], values[:, 1], values[:, 2]
        return np.stack([np.stack([s11, s12], -1), np.stack([s12, s22], -1)], -2).reshape(shape)
    return values.reshape(shape)


def fit_torque_curve(structure, q, target, vary, bounds, algorithm=None, *, theta=None,
                     quantity="tau_joint", weights=None, x0=None, attach_radius=None,
                     local_algorithm=None, xtol_rel=1e-10, ftol_rel=0.0, ftol_abs=0.0,
                     stopval=None, maxeval=1000, maxtime=0.0, ctol=1e-8, seed=1, population=0,
                     progress=None) -> FitResult:
    """Choose parameters of ``structure`` so that its output over ``q`` matches ``target``.

    Minimises ``sum w (y(q) - target)^2`` over the parameters named in ``vary`` within
    ``bounds``, with the exact gradient of the C kernels; ``structure`` itself is not changed.

    Parameters
    ----------
    structure : USEA, Passive or Biarticular
        The structure to fit; parameters not varied keep its values.
    q : array_like
        Joint angles [rad]. A Biarticular tendon takes pairs: a last axis of 2, (q1, q2).
    target : array_like
        The target: shaped like ``q`` (USEA, Passive), ``q.shape[:-1] + (2,)`` for a
        Biarticular's two joint torques or ``+ (2, 2)`` for its stiffness matrix.
    vary : list of str
        Parameters to vary: ``k``, ``attach_x``, ``attach_y``, ``fixed_x``, ``fixed_y``,
        ``q0``, ``r_m`` (USEA; a Passive has no ``r_m``); a Biarticular has ``k``,
        ``fixed_x/y``, ``offset_x/y``, ``attach_x/y``, ``q0_1``, ``q0_2``
        (:data:`PARAMETERS`).
    bounds : dict
        ``name -> (low, high)`` for every varied parameter, finite. Bounds that contain a
        design whose tendon can reach zero length are refused (``ValueError``), so every design
        the search tries is valid; ``k`` and ``r_m`` need ``low >= 0``.
    algorithm : str, optional
        An NLopt algorithm by name (``"LD_SLSQP"``, the default, ``"LD_MMA"``, ``"LN_BOBYQA"``,
        ``"LN_COBYLA"``, ``"GN_ISRES"``, ``"G_MLSL_LDS"``, ...; :data:`ALGORITHMS`).
    theta : float or array_like, optional
        Motor angle [rad] of a USEA, broadcast against ``q`` (default 0). Not for the others.
    quantity : str
        ``"tau_joint"`` (default), ``"stiffness"`` (d tau / d q; a Biarticular's 2 x 2 matrix)
        or ``"tau_motor"`` (USEA). The stiffness jumps from ``-k L'^2`` to 0 where the tendon
        turns slack, so a stiffness fit over slack points has a discontinuous objective.
    weights : array_like, optional
        Non-negative weights broadcast to ``target``'s shape (default 1).
    x0 : dict, optional
        Start values of some varied parameters (default: the structure's own), inside bounds.
    attach_radius : (float, float), optional
        ``(r_min, r_max)`` [m]: keep the attachment point that far from the joint axis (two
        inequality constraints; the AP1..AP5 bar of BioBiped1 spans 0.0364 to 0.0665 m).
    local_algorithm, xtol_rel, ftol_rel, ftol_abs, stopval, maxeval, maxtime, ctol, seed, population
        Options of the run (docs/design.md): the local optimizer of MLSL/AUGLAG; stopping
        tolerances; the evaluation budget (default 1000, 0 for none) and time budget [s];
        the constraint tolerance; the random seed; the population of global algorithms.
    progress : callable, optional
        ``progress(p)`` after every evaluation with a :class:`Progress`; returning a true value
        stops the run (the result then has status ``"FORCED_STOP"``).

    Returns
    -------
    FitResult

    Raises
    ------
    TypeError, ValueError
        For a bad problem; the message names the argument and the rule.
    OptimizationError
        When NLopt fails, with its code (``.status``), message and the best design so far.
    """
    kind = _kind(structure)
    vary = _check_vary(vary, kind)
    if quantity not in QUANTITIES[kind]:
        raise ValueError(f"quantity: {quantity!r} is not an output of a {kind}; choose "
                         f"{' or '.join(QUANTITIES[kind])}")
    lower, upper = _check_bounds(bounds, vary)
    start = _start(_flat_params(structure), vary, x0)
    a, b, t, w, shape = _fit_inputs(kind, q, theta, target, weights, quantity)
    if attach_radius is not None:
        attach_radius = _pair(attach_radius, "attach_radius")
    index = [PARAMETERS[kind].index(n) for n in vary]
    opts = _options(algorithm, local_algorithm, progress, xtol_rel=xtol_rel, ftol_rel=ftol_rel,
                    ftol_abs=ftol_abs, stopval=stopval, maxeval=maxeval, maxtime=maxtime,
                    ctol=ctol, seed=seed, population=population)
    d = _core.fit(structure, _QUANTITY_CODE[quantity], a, b, t, w, index, lower, upper, start,
                  attach_radius, opts)
    total_w = float(np.sum(w)) if w is not None else float(t.size)
    fields = _result_fields(d, vary, start)
    result = FitResult(
        **fields, structure=_with_params(structure, fields["x"]), quantity=quantity,
        target=np.asarray(target, dtype=float),
        fitted=_unflatten(d["fitted"], shape, quantity, kind),
        start_values=_unflatten(d["start_values"], shape, quantity, kind),
        rms_error=math.sqrt(d["objective"] / total_w) if total_w > 0 else math.nan)
    return _raise_if_failed(d, result)


# ---- any problem ------------------------------------------------------------------------------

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
    if not isinstance(constraints, int) or isinstance(constraints, bool) or constraints < 0:
        raise ValueError(f"constraints: expected a count >= 0, got {constraints!r}")
    opts = _options(algorithm, local_algorithm, progress, xtol_rel=xtol_rel, ftol_rel=ftol_rel,
                    ftol_abs=ftol_abs, stopval=stopval, maxeval=maxeval, maxtime=maxtime,
                    ctol=ctol, seed=seed, population=population)
    d = _core.minimize(fun, x0, [p[0] for p in pairs], [p[1] for p in pairs], constraints,
                       bool(jac), names, opts)
    return _raise_if_failed(d, OptimizeResult(**_result_fields(d, names, x0)))


# ---- the set-point --------------------------------------------------------------------------

def set_point(leg, joint, q, tau=0.0) -> float:
    """The motor angle [rad] that holds ``joint`` at joint angles ``q`` = (hip, knee, ankle)
    [rad] with output torque ``tau`` [N m] (0: the tendons' equilibrium).

    Closed form (``bb_leg_setpoint``): for the hip b-SEA ``theta = q + (tau - others) / k``;
    for a knee or ankle u-SEA the smallest ``theta >= 0`` with ``k max(dl, 0) m = tau -
    others``, which for ``tau = 0`` alone on the joint is the angle where the tendon just turns
    taut (the paper's "equilibrium length of the tendon"). Raises ``ValueError`` when the motor
    cannot produce the torque (a tendon only pulls). Same as :meth:`biobiped.Leg.setpoint`.
    """
    if not isinstance(leg, Leg):
        raise TypeError(f"leg: expected a biobiped.Leg, got {type(leg).__name__}")
    return leg.setpoint(joint, q, tau)


# ---- the fit-knee problem -------------------------------------------------------------------

#: The paper's figures behind the fit-knee target (Section V): the robot's mass [kg], the
#: hopping cycle [s] and the duty factor of run 3.
HOP_MASS, HOP_CYCLE, HOP_DUTY = 10.0, 0.4, 0.30


def spring_leg_stiffness(mass=HOP_MASS, cycle=HOP_CYCLE, duty=HOP_DUTY, legs=2) -> float:
    """Stiffness [N/m] of each leg of a spring-mass hopper whose ground contact lasts
    ``duty * cycle`` seconds: a linear spring gives a half-sine force over half its period,
    ``t_c = pi sqrt(m / k)``, so ``k = m (pi / t_c)^2`` for the whole robot, shared by ``legs``
    legs in parallel. With the paper's 10 kg, 0.4 s and 0.30: 3427 N/m per leg."""
    contact = duty * cycle
    return mass * (math.pi / contact) ** 2 / legs


def spring_leg_knee_torque(q, leg_stiffness=None, thigh=None, shank=None):
    """Knee torque [N m] that makes a leg a linear spring between hip and ankle, at knee angles
    ``q`` [rad] (0 straight, < 0 flexed).

    The leg length is ``r(q) = sqrt(l1^2 + l2^2 + 2 l1 l2 cos q)`` (thigh ``l1``, shank
    ``l2``; default BioBiped1's, docs/parameters.md); a spring of stiffness ``leg_stiffness``
    (default :func:`spring_leg_stiffness`) at rest with the straight leg pushes with
    ``F = k (r(0) - r(q))``, which the knee alone holds with ``tau = F dr/dq =
    F l1 l2 sin(-q) / r(q)`` (positive: an extensor torque), hip and ankle taken as rigid.
    """
    p = _core.preset_default()
    l1 = p["thigh_length"] if thigh is None else float(thigh)
    l2 = p["shank_length"] if shank is None else float(shank)
    k = spring_leg_stiffness() if leg_stiffness is None else float(leg_stiffness)
    q = np.asarray(q, dtype=float)
    r = np.sqrt(l1 * l1 + l2 * l2 + 2 * l1 * l2 * np.cos(q))
    return k * ((l1 + l2) - r) * l1 * l2 * np.sin(-q) / r


#: The fit-knee problem: the VAS of Table III (k 15 N/mm, AP5) at motor angle 0, its stiffness,
#: attachment and rest angle varied (from q0 = 0), over the stance range of the knee.
FIT_KNEE_VARY = ("k", "attach_x", "attach_y", "q0")
FIT_KNEE_BOUNDS = {"k": (1000.0, 60000.0), "attach_x": (0.0, 0.07), "attach_y": (0.0, 0.07),
                   "q0": (math.radians(-90.0), math.radians(30.0))}
FIT_KNEE_RANGE = (math.radians(-60.0), 0.0)
FIT_KNEE_START = {"q0": 0.0}


def fit_knee(algorithm=None, maxeval=1000, npoint=31, leg_stiffness=None, seed=1,
             progress=None) -> FitResult:
    """Fit BioBiped1's knee u-SEA (VAS) to the spring-leg knee torque (the command
    ``biobiped optimize fit-knee``; docs/design.md says why this target).

    Starts from Table III's VAS (k = 15 N/mm, AP5 on its 45 deg bar) with the motor at
    theta = 0 and the rest angle at the straight knee (q0 = 0, where the target torque is 0;
    Table III's -60 deg would leave the tendon slack over the whole range at theta = 0, where
    torque and gradient vanish and a gradient-based fit cannot start) and varies ``k``,
    ``attach_x``, ``attach_y`` and ``q0`` within :data:`FIT_KNEE_BOUNDS`, keeping the
    attachment on the AP1..AP5 bar radii (36.4 to 66.5 mm, two constraints). The target is
    :func:`spring_leg_knee_torque` at ``npoint`` knee angles over :data:`FIT_KNEE_RANGE`
    (-60 to 0 deg: the knee flexion a leg spring of 3427 N/m reaches under the half-sine peak
    force, pi / (2 D) body weights per leg).
    """
    from . import presets
    q = np.linspace(FIT_KNEE_RANGE[0], FIT_KNEE_RANGE[1], npoint)
    ap = presets.AP_RADIUS
    return fit_torque_curve(presets.vas(), q, spring_leg_knee_torque(q, leg_stiffness),
                            list(FIT_KNEE_VARY), FIT_KNEE_BOUNDS, algorithm, theta=0.0,
                            x0=FIT_KNEE_START, attach_radius=(ap[0], ap[-1]), maxeval=maxeval,
                            seed=seed, progress=progress)


# ---- the hop-energy problem -----------------------------------------------------------------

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
    from . import sim
    if isinstance(config, (int, np.integer)) and not isinstance(config, bool):
        return sim.experiment(int(config))
    if not isinstance(config, sim.SimConfig):
        raise TypeError(f"config: expected a SimConfig (biobiped.experiment(n)) or an "
                        f"experiment number, got {type(config).__name__}")
    return config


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


def _hop_limits(config, limits, duty_max, clearance_min, voltage_max):
    from . import sim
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
    if duty_max is not None:
        duty = float(duty_max)
    if clearance_min is not None:
        clear = float(clearance_min)
    volt = None if voltage_max is None else float(voltage_max)
    return duty, clear, volt


def optimize_hop_energy(config, vary, bounds, algorithm=None, *, duration=10.0, limits="start",
                        duty_max=None, clearance_min=None, voltage_max=None, x0=None,
                        local_algorithm=None, xtol_rel=1e-4, ftol_rel=0.0, ftol_abs=0.0,
                        stopval=None, maxeval=200, maxtime=0.0, ctol=1e-8, seed=1,
                        population=0, progress=None) -> HopResult:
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
        value stops the run. Ctrl-C stops it too (KeyboardInterrupt).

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
    lower, upper = _check_bounds(bounds, vary)
    start = _start({n: _hop_get(config, n) for n in vary}, vary, x0)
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
                           duration, lim, opts)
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

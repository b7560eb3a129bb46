"""Curve fits: a structure's torque or stiffness over joint angles fitted to a target curve
with NLopt and exact gradients (``include/biobiped/fit.h``), the motor set-point in closed
form, and the spring-leg physics behind the paper's knee target (the fit-knee problem).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from .. import _core
from ..structures import Biarticular, Leg, Passive, USEA
from .optimizer import (OptimizeResult, _check_bounds, _check_unique, _count, _options, _pair,
                        _raise_if_failed, _real, _result_fields, _start)

#: The parameters each structure type can vary, in the C library's order.
PARAMETERS = {"USEA": _core.param_names(0), "Passive": _core.param_names(1),
              "Biarticular": _core.param_names(2)}


#: The quantities a fit can target, per structure type.
QUANTITIES = {"USEA": ("tau_joint", "tau_motor", "stiffness"),
              "Passive": ("tau_joint", "stiffness"), "Biarticular": ("tau_joint", "stiffness")}


_QUANTITY_CODE = {"tau_joint": 0, "tau_motor": 1, "stiffness": 2}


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


#: The paper's figures behind the fit-knee target (Section V): the robot's mass [kg], the
#: hopping cycle [s] and the duty factor of run 3.
HOP_MASS, HOP_CYCLE, HOP_DUTY = 10.0, 0.4, 0.30


def spring_leg_stiffness(mass=HOP_MASS, cycle=HOP_CYCLE, duty=HOP_DUTY, legs=2) -> float:
    """Stiffness [N/m] of each leg of a spring-mass hopper whose ground contact lasts
    ``duty * cycle`` seconds: a linear spring gives a half-sine force over half its period,
    ``t_c = pi sqrt(m / k)``, so ``k = m (pi / t_c)^2`` for the whole robot, shared by ``legs``
    legs in parallel. With the paper's 10 kg, 0.4 s and 0.30: 3427 N/m per leg."""
    mass = _real(mass, "mass", finite=True, low=0.0)
    cycle = _real(cycle, "cycle", finite=True, low=0.0)
    duty = _real(duty, "duty")
    if not 0.0 < duty <= 1.0:
        raise ValueError(f"duty: must be in (0, 1], the share of the cycle in contact (got "
                         f"{duty!r})")
    legs = _count(legs, "legs", 1)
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
    l1 = _real(thigh, "thigh", optional=True, finite=True, low=0.0)
    l2 = _real(shank, "shank", optional=True, finite=True, low=0.0)
    k = _real(leg_stiffness, "leg_stiffness", optional=True, finite=True, low=0.0)
    l1 = p["thigh_length"] if l1 is None else l1
    l2 = p["shank_length"] if l2 is None else l2
    k = spring_leg_stiffness() if k is None else k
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
    from .. import presets
    npoint = _count(npoint, "npoint", 2)
    q = np.linspace(FIT_KNEE_RANGE[0], FIT_KNEE_RANGE[1], npoint)
    ap = presets.AP_RADIUS
    return fit_torque_curve(presets.vas(), q, spring_leg_knee_torque(q, leg_stiffness),
                            list(FIT_KNEE_VARY), FIT_KNEE_BOUNDS, algorithm, theta=0.0,
                            x0=FIT_KNEE_START, attach_radius=(ap[0], ap[-1]), maxeval=maxeval,
                            seed=seed, progress=progress)

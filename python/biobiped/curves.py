"""Characteristic curves: any quantity of any structure or leg over angles and design parameters.

Two functions compute, the paper's figures are two settings of them:

- :func:`sample` evaluates quantities of one structure (:class:`~biobiped.USEA`,
  :class:`~biobiped.Passive`, :class:`~biobiped.Biarticular`, :class:`~biobiped.BSEA`) or of a
  :class:`~biobiped.Leg` on the outer product of angle axes:
  ``sample(vas, "tau_joint", q=q, theta=theta)`` is a (len(q), len(theta)) surface,
  ``sample(vas, "tau_joint", q=q, theta=1.15)`` a curve over q.
- :func:`sweep` does the same over a grid of design parameters as well (attachment point,
  stiffness, rest angle, pulley radius, anything a structure's ``replace`` or a factory such as
  :func:`biobiped.presets.vas` takes), on both cores, with a progress bar for long sweeps.
- :func:`fig5` and :func:`fig6` are the paper's settings.

Both return a :class:`LabelledArray` (or a dict of them, one per quantity): the values with
their named axes, units and slack mask, the one object :mod:`biobiped.plot` draws, so the
numbers and the pictures come from the same call. Everything is in SI units (m, rad, N, N m,
N/m); :func:`paper_units` converts to the paper's mm, deg and N/mm for plots and tables.
"""
from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace

import numpy as np

from . import _progress, presets
from .structures import BSEA, JOINTS, SPANS, STRUCTURES, Biarticular, Leg, Passive, USEA

__all__ = ["Axis", "LabelledArray", "sample", "sweep", "quantities", "inputs", "paper_units",
           "paper_vas", "fig5", "fig6", "to_csv", "LEG_INPUTS", "FIG_K", "FIG_Q0", "FIG_THETA"]

DEG = math.pi / 180.0

#: The Fig. 5/6 setting: VAS stiffness [N/m], rest angle [rad] and the motor angle of the
#: black curve and of Fig. 6 [rad].
FIG_K = 15e3
FIG_Q0 = -90.0 * DEG
FIG_THETA = 66.0 * DEG

#: The inputs of a leg: joint angles then motor angles, (hip, knee, ankle) each [rad].
LEG_INPUTS = ("q_hip", "q_knee", "q_ankle", "theta_hip", "theta_knee", "theta_ankle")


# ---- labelled arrays ------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Axis:
    """One axis of a :class:`LabelledArray`: its name, values (SI units), unit and a label.

    Angle and design axes have float or int values; component axes (``joint``, ``structure``)
    have string values.
    """

    name: str
    values: np.ndarray
    unit: str = ""
    label: str = ""

    def __post_init__(self):
        object.__setattr__(self, "values", np.asarray(self.values))
        if not self.label:
            object.__setattr__(self, "label", self.name)

    def __len__(self):
        return len(self.values)

    @property
    def numeric(self) -> bool:
        """True for numbers (angles, parameters), False for names (joints, structures)."""
        return self.values.dtype.kind in "iuf"

    def index(self, value) -> int:
        """The position of ``value`` on the axis (numbers: equal to 1e-9 relative)."""
        if self.numeric:
            hits = np.flatnonzero(np.isclose(self.values, value, rtol=1e-9, atol=1e-12))
        else:
            hits = np.flatnonzero(self.values == value)
        if hits.size == 0:
            shown = (f"{len(self)} values from {self.values.min():.6g} to "
                     f"{self.values.max():.6g} {self.unit}".rstrip() if self.numeric
                     else ", ".join(map(str, self.values)))
            raise ValueError(f"{self.name}: {value!r} is not on the axis ({shown})")
        return int(hits[0])


@dataclass(frozen=True, eq=False)
class LabelledArray:
    """A quantity sampled on the outer product of named axes.

    Attributes
    ----------
    quantity : str
        The output name (``"tau_joint"``, ...), as in ``evaluate``.
    unit, label : str
        Its SI unit and a readable name.
    axes : tuple of Axis
        One per dimension of ``values``: sweep parameters first, then angles, then component
        axes (for example ``joint`` of a biarticular torque).
    values : ndarray
        float64, shape ``tuple(len(a) for a in axes)``.
    slack : ndarray of bool or None
        Same shape: True where the tendons the value depends on are slack (force, torques
        and their derivatives are then exactly zero; geometric quantities such as the lever
        are not affected). None for a b-SEA, which has no tendon.
    fixed : dict
        The inputs held constant (name -> value, SI), including axes removed by :meth:`sel`.
    fixed_units : dict
        The units of the numbers in ``fixed`` (name -> unit).
    """

    quantity: str
    unit: str
    label: str
    axes: tuple
    values: np.ndarray
    slack: np.ndarray | None = None
    fixed: dict = field(default_factory=dict)
    fixed_units: dict = field(default_factory=dict)

    def __post_init__(self):
        want = tuple(len(a) for a in self.axes)
        if self.values.shape != want:
            raise ValueError(f"values: shape {self.values.shape} does not match the axes {want}")
        if self.slack is not None and self.slack.shape != want:
            raise ValueError(f"slack: shape {self.slack.shape} does not match the axes {want}")

    @property
    def shape(self) -> tuple:
        return self.values.shape

    @property
    def ndim(self) -> int:
        return self.values.ndim

    @property
    def names(self) -> tuple:
        """The axis names, in order."""
        return tuple(a.name for a in self.axes)

    def axis(self, name: str) -> Axis:
        """The axis called ``name``."""
        return self.axes[self._position(name)]

    def _position(self, name):
        if name not in self.names:
            raise ValueError(f"{name}: not an axis of this {self.quantity}; axes are "
                             f"{', '.join(self.names)}")
        return self.names.index(name)

    @property
    def slack_fraction(self) -> float:
        """The fraction of points at which the tendons are slack (0 without a tendon)."""
        return float(self.slack.mean()) if self.slack is not None and self.slack.size else 0.0

    def sel(self, **coords) -> "LabelledArray":
        """The values at given axis values, with those axes removed and moved to ``fixed``:
        ``surface.sel(theta=math.radians(66))`` is the curve over q at theta = 66 deg, and
        ``leg_torque.sel(joint="knee")`` the knee's torque."""
        index = [slice(None)] * self.ndim
        fixed, units = dict(self.fixed), dict(self.fixed_units)
        for name, value in coords.items():
            i = self._position(name)
            index[i] = self.axes[i].index(value)
            fixed[name] = self.axes[i].values[index[i]].item()
            units[name] = self.axes[i].unit
        index = tuple(index)
        axes = tuple(a for a, ix in zip(self.axes, index) if isinstance(ix, slice))
        slack = None if self.slack is None else self.slack[index]
        return LabelledArray(self.quantity, self.unit, self.label, axes, self.values[index],
                             slack, fixed, units)

    def describe_fixed(self, names=None) -> str:
        """The fixed inputs (or those among ``names``) in the paper's units, for titles:
        ``"theta = 66 deg"``."""
        parts = []
        for name, value in self.fixed.items():
            if names is not None and name not in names:
                continue
            if isinstance(value, str):
                parts.append(f"{name} = {value}")
            else:
                v, unit = paper_units(value, self.fixed_units.get(name, ""))
                parts.append(f"{name} = {float(v):.4g} {unit}".rstrip())
        return ", ".join(parts)

    def __repr__(self):
        axes = ", ".join(f"{a.name}: {len(a)}" for a in self.axes)
        return f"LabelledArray({self.quantity} [{self.unit}]; {axes})"


#: SI unit -> (the paper's unit, factor): applied only for plots and tables.
_PAPER_UNITS = {"rad": ("deg", 1.0 / DEG), "rad/s": ("deg/s", 1.0 / DEG), "m": ("mm", 1e3),
                "N/m": ("N/mm", 1e-3)}


def paper_units(values, unit: str):
    """``(values, unit)`` converted to the paper's units: rad -> deg, m -> mm, N/m -> N/mm;
    other units unchanged."""
    name, factor = _PAPER_UNITS.get(unit, (unit, 1.0))
    return np.asarray(values) * factor if factor != 1.0 else np.asarray(values), name


# ---- what each target computes --------------------------------------------------------------

#: quantity -> (label, SI unit)
_QUANTITY = {
    "length": ("tendon length", "m"),
    "elongation": ("spring elongation", "m"),
    "force": ("tendon force", "N"),
    "lever": ("lever length", "m"),
    "lever_vector": ("lever-arm vector", "m"),
    "moment_arm": ("moment arm", "m"),
    "tau_joint": ("joint torque", "N·m"),
    "tau_motor": ("motor torque", "N·m"),
    "dtau_joint_dq": ("joint stiffness dτ_J/dq", "N·m/rad"),
    "dtau_joint_dtheta": ("dτ_J/dθ", "N·m/rad"),
    "dtau_motor_dq": ("dτ_M/dq", "N·m/rad"),
    "dtau_motor_dtheta": ("motor stiffness dτ_M/dθ", "N·m/rad"),
    "stiffness": ("stiffness dτ_i/dq_j", "N·m/rad"),
    "jacobian": ("joint torque Jacobian", "N·m/rad"),
    "motor_jacobian": ("motor torque Jacobian", "N·m/rad"),
    "stiffness_sum": ("output stiffness (22)-(23)", "N·m/rad"),
    "tau_structure": ("structure torque", "N·m"),
    "tau_structure_motor": ("structure motor torque", "N·m"),
}

#: input -> (label, SI unit)
_INPUT = {"q": ("joint angle q", "rad"), "theta": ("motor angle θ", "rad"),
          "q1": ("joint 1 angle q1", "rad"), "q2": ("joint 2 angle q2", "rad"),
          "qdot": ("joint speed", "rad/s"), "thetadot": ("motor speed", "rad/s")}
_INPUT.update({f"q_{j}": (f"{j} angle", "rad") for j in JOINTS})
_INPUT.update({f"theta_{j}": (f"{j} motor angle", "rad") for j in JOINTS})

#: design parameter -> (label, SI unit); a b-SEA's k is in N m/rad (see _param_axis).
_PARAM = {"ap": ("attachment point", ""), "k": ("stiffness k", "N/m"),
          "r_m": ("pulley radius r_m", "m"), "q0": ("rest angle q0", "rad"),
          "d": ("damping d", "N·m·s/rad")}

_J12 = Axis("joint", np.array(["1", "2"]), label="joint (1 proximal, 2 distal)")
_WRT12 = Axis("wrt", np.array(["q1", "q2"]), label="with respect to")
_XY = Axis("component", np.array(["x", "y"]), label="component (distal frame)")
_JOINT = Axis("joint", np.array(JOINTS))
_WRT = Axis("wrt", np.array(LEG_INPUTS), label="with respect to")
_STRUCT = Axis("structure", np.array(STRUCTURES))
_SIDE = Axis("side", np.array(["proximal", "distal"]), label="joint")

_MONO = {"length": (), "elongation": (), "force": (), "lever": (), "lever_vector": (_XY,),
         "moment_arm": (), "tau_joint": ()}


@dataclass(frozen=True)
class _Kind:
    """How a target type is evaluated: its inputs, its outputs with their component axes, and
    its slack mask: ``"tendon"`` (one per sample point), ``"leg"`` (per joint or structure,
    the first component axis of each output) or None (a b-SEA is never slack)."""

    inputs: tuple
    outputs: dict
    slack: str | None


_KINDS = {
    USEA: _Kind(("q", "theta"),
                dict(_MONO, tau_motor=(), dtau_joint_dq=(), dtau_joint_dtheta=(),
                     dtau_motor_dq=(), dtau_motor_dtheta=()), "tendon"),
    Passive: _Kind(("q",), dict(_MONO, dtau_joint_dq=()), "tendon"),
    Biarticular: _Kind(("q1", "q2"),
                       {"length": (), "elongation": (), "force": (), "lever": (_J12,),
                        "moment_arm": (_J12,), "tau_joint": (_J12,),
                        "stiffness": (_J12, _WRT12)}, "tendon"),
    BSEA: _Kind(("q", "theta", "qdot", "thetadot"),
                {"tau_joint": (), "tau_motor": (), "dtau_joint_dq": (), "dtau_joint_dtheta": ()},
                None),
    Leg: _Kind(LEG_INPUTS,
               {"tau_joint": (_JOINT,), "tau_motor": (_JOINT,), "jacobian": (_JOINT, _WRT),
                "motor_jacobian": (_JOINT, _WRT), "stiffness_sum": (_JOINT,),
                "tau_structure": (_STRUCT, _SIDE), "tau_structure_motor": (_STRUCT,),
                "force": (_STRUCT,)}, "leg"),
}


def _kind(target) -> _Kind:
    for cls, kind in _KINDS.items():
        if isinstance(target, cls):
            return kind
    raise TypeError(f"target: expected a USEA, Passive, Biarticular, BSEA or Leg, got "
                    f"{type(target).__name__}")


def quantities(target) -> dict:
    """The quantities ``target`` (a structure or a Leg) computes: name -> (label, SI unit)."""
    return {name: _QUANTITY[name] for name in _kind(target).outputs}


def inputs(target) -> tuple:
    """The names of the angle (and rate) inputs of ``target``, the keywords of :func:`sample`."""
    return _kind(target).inputs


def _names(kind, target, quantity) -> tuple:
    names = (quantity,) if isinstance(quantity, str) else tuple(quantity)
    if not names:
        raise ValueError("quantity: expected a name or a non-empty sequence of names")
    for name in names:
        if name not in kind.outputs:
            raise ValueError(f"quantity: {name!r} is not a quantity of {type(target).__name__}; "
                             f"choose from {', '.join(kind.outputs)}")
    return names


# ---- evaluation on the outer product of axes -----------------------------------------------

def _split_coords(kind, target, coords):
    """Angle axes (1-D values) and fixed inputs (numbers; 0 for inputs not given)."""
    axes, fixed = [], {}
    for name, value in coords.items():
        if name not in kind.inputs:
            raise ValueError(f"{name}: not an input of {type(target).__name__}; its inputs are "
                             f"{', '.join(kind.inputs)}")
        v = np.asarray(value, dtype=float)
        if not np.all(np.isfinite(v)):
            raise ValueError(f"{name}: must be finite")
        if v.ndim == 0:
            fixed[name] = float(v)
        elif v.ndim == 1:
            label, unit = _INPUT[name]
            axes.append(Axis(name, v, unit, label))
        else:
            raise ValueError(f"{name}: expected a number or a 1-D array, got shape {v.shape}")
    for name in kind.inputs:
        if name not in coords:
            fixed[name] = 0.0
    return tuple(axes), fixed


def _outer(axes, name):
    """Axis ``name``'s values shaped to broadcast along its own dimension of the outer product."""
    shape = [1] * len(axes)
    i = [a.name for a in axes].index(name)
    shape[i] = -1
    return axes[i].values.reshape(shape)


def _fill_structure(target, axes, fixed, values, slack, threads=None):
    """Evaluate a structure on the outer product of ``axes`` straight into ``values`` (name ->
    array) and the slack mask ``slack[""]`` (sample shape), through the kernels' grid path
    (``threads``: as for ``evaluate``)."""
    args = {name: _outer(axes, name) if name not in fixed else fixed[name]
            for name in _kind(target).inputs}
    out = dict(values)
    if slack and "elongation" not in out:
        out["elongation"] = np.empty(slack[""].shape)
    target.evaluate(**args, outputs=tuple(out), out=out, threads=threads)
    if slack:
        np.less_equal(out["elongation"], 0.0, out=slack[""])


#: The structures acting on each joint (indices into STRUCTURES).
_ACTING = tuple([STRUCTURES.index(s) for s in STRUCTURES if joint in SPANS[s]] for joint in JOINTS)


def _fill_leg(leg, axes, fixed, values, slack, threads=None):
    """Evaluate a leg on the outer product of ``axes``; ``slack["structure"]`` marks the slack
    (or absent) structures, ``slack["joint"]`` the joints on which every structure is slack."""
    shape = tuple(len(a) for a in axes)
    x = np.empty(shape + (len(LEG_INPUTS),))
    for i, name in enumerate(LEG_INPUTS):
        x[..., i] = fixed[name] if name in fixed else _outer(axes, name)
    e = leg.evaluate(x[..., :3], x[..., 3:])
    for name, v in values.items():
        v[...] = e[name]
    free = e.force == 0.0
    free[..., 0] = leg.glil is None  # a b-SEA is never slack
    if "structure" in slack:
        slack["structure"][...] = free
    if "joint" in slack:
        for j, acting in enumerate(_ACTING):
            slack["joint"][..., j] = free[..., acting].all(axis=-1)


def _fill(target, axes, fixed, values, slack, threads=None):
    """Evaluate ``target`` on the outer product of ``axes`` into ``values`` (name -> array of
    the sample shape plus component axes) and its slack masks."""
    fill = _fill_leg if isinstance(target, Leg) else _fill_structure
    fill(target, axes, fixed, values, slack, threads)


# ---- sweeps ---------------------------------------------------------------------------------

class _Progress(_progress.Bar):
    """The sweep's bar (:mod:`biobiped._progress`): on a terminal's stderr only, drawn once a
    run has lasted DELAY seconds, never for a single design point."""

    DELAY = 0.5

    def __init__(self, total, label, enabled, stream=None):
        super().__init__(total, label, None if enabled and total > 1 else False, stream)


#: A sweep uses threads by default only when each design point computes at least this many
#: values: smaller points are bound by the page faults of the fresh result arrays and by
#: thread hand-offs, and a second thread slows them down (benchmarks/bench_curves.py).
THREADS_MIN_VALUES = 250_000


def _param_axis(name, values) -> Axis:
    if isinstance(values, Axis):
        return values
    v = np.asarray(values)
    if v.ndim != 1 or v.size == 0 or v.dtype.kind not in "iuf":
        raise ValueError(f"params[{name!r}]: expected a non-empty 1-D array of numbers")
    label, unit = _PARAM.get(name, (name, ""))
    return Axis(name, v, unit, label)


def _point(design_axes, index) -> dict:
    """The design parameters at ``index`` of the design grid, as Python numbers."""
    return {a.name: a.values[i].item() for a, i in zip(design_axes, index)}


def _allocate(kind, names, shape):
    """Result arrays of every quantity and the slack masks, for sample points of ``shape``
    (design axes, then angle axes)."""
    values = {n: np.empty(shape + tuple(len(c) for c in kind.outputs[n])) for n in names}
    if kind.slack == "tendon":
        slack = {"": np.empty(shape, bool)}
    elif kind.slack == "leg":
        slack = {kind.outputs[n][0].name: np.empty(shape + (len(kind.outputs[n][0]),), bool)
                 for n in names}
    else:
        slack = {}
    return values, slack


def _run(make, quantity, params, coords, progress, workers):
    """The engine of :func:`sample` and :func:`sweep`: build the target at every design point
    and fill its slice of the result arrays, in threads."""
    design = tuple(_param_axis(n, v) for n, v in params.items())
    first = make(**_point(design, (0,) * len(design)))
    kind = _kind(first)
    if isinstance(first, BSEA) and "k" in params and not isinstance(params["k"], Axis):
        design = tuple(replace(a, unit="N·m/rad") if a.name == "k" else a for a in design)
    names = _names(kind, first, quantity)
    axes, fixed = _split_coords(kind, first, coords)
    dshape = tuple(len(a) for a in design)
    values, slack = _allocate(kind, names, dshape + tuple(len(a) for a in axes))
    if workers is None:
        per_point = sum(v.size for v in values.values()) // math.prod(dshape)
        workers = (os.cpu_count() or 1) if per_point >= THREADS_MIN_VALUES else 1
    if not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers: expected an int >= 1, got {workers!r}")

    def run(index, target=None):
        if target is None:
            target = make(**_point(design, index))
            if type(target) is not type(first):
                raise TypeError(f"design: built a {type(target).__name__} at "
                                f"{_point(design, index)} but a {type(first).__name__} at "
                                f"{_point(design, (0,) * len(design))}")
        at = index + (Ellipsis,)
        # Design points in parallel threads each run their kernels on one thread; a single
        # stream of points lets each evaluate() use every core for a large point.
        _fill(target, axes, fixed, {n: v[at] for n, v in values.items()},
              {k: s[at] for k, s in slack.items()}, threads=1 if workers > 1 else None)

    points = list(np.ndindex(*dshape))
    bar = _Progress(len(points), "sweep", progress)
    try:
        run(points[0], first)
        bar.update()
        if workers == 1 or len(points) <= 2:
            for index in points[1:]:
                run(index)
                bar.update()
        else:
            with ThreadPoolExecutor(max_workers=min(workers, len(points) - 1)) as pool:
                for _ in pool.map(run, points[1:]):
                    bar.update()
    finally:
        bar.close()
    return _wrap(kind, names, design + axes, fixed, values, slack, quantity)


def _wrap(kind, names, axes, fixed, values, slack, quantity):
    """LabelledArrays of the filled results; slack masks broadcast to each value's shape."""
    result = {}
    for n in names:
        comps = kind.outputs[n]
        mask = None
        if kind.slack is not None:
            m = slack[""] if kind.slack == "tendon" else slack[comps[0].name]
            trailing = (1,) * (values[n].ndim - m.ndim)
            mask = np.broadcast_to(m.reshape(m.shape + trailing), values[n].shape)
        label, unit = _QUANTITY[n]
        result[n] = LabelledArray(n, unit, label, axes + comps, values[n], mask, dict(fixed),
                                  {name: _INPUT[name][1] for name in fixed})
    return result[names[0]] if isinstance(quantity, str) else result


def sample(target, quantity, **coords):
    """Quantities of a structure or a leg on the outer product of angle axes.

    Parameters
    ----------
    target : USEA, Passive, Biarticular, BSEA or Leg
    quantity : str or sequence of str
        Output names (see :func:`quantities`), for example ``"tau_joint"``, ``"lever"``,
        ``"dtau_joint_dq"``; for a Leg also ``"stiffness_sum"`` (22)-(23) and ``"jacobian"``.
    **coords
        The target's inputs (see :func:`inputs`) [rad, rad/s]: a 1-D array makes an axis, in
        the order given; a number holds the input fixed. Inputs not given are 0.

    Returns
    -------
    LabelledArray, or a dict name -> LabelledArray when ``quantity`` is a sequence. Component
    axes (``joint``, ``wrt``, ``structure``, ...) follow the angle axes.

    A surface over two angle axes of a structure runs the kernels' grid path and writes
    straight into the result arrays (``evaluate(..., outputs=..., out=...)``).
    """
    return _run(lambda: target, quantity, {}, coords, progress=False, workers=1)


def sweep(design, quantity, params, *, progress=True, workers=None, **coords):
    """Quantities over a grid of design parameters and angles.

    Parameters
    ----------
    design : structure or callable
        A structure whose parameters are changed with ``design.replace(**point)``, or a
        callable that builds the structure or Leg from keyword parameters, for example
        :func:`biobiped.presets.vas` (``ap``, ``k``, ``q0``) or
        ``lambda ap, r_m: presets.vas(ap=ap).replace(r_m=r_m)``.
    quantity : str or sequence of str
        As in :func:`sample`.
    params : dict
        Parameter name -> 1-D values (SI units; ``ap`` as integers 1..5), or an :class:`Axis`
        to give a parameter its own unit and label. The result's first axes, in this order.
    progress : bool
        Show a progress bar on stderr when it is a terminal.
    workers : int, optional
        Threads evaluating design points in parallel (the C loops release the GIL). Default:
        the number of CPUs when each design point computes at least
        :data:`THREADS_MIN_VALUES` values, else 1. The result does not depend on it.
    **coords
        Angle axes and fixed inputs, as in :func:`sample`.
    """
    if callable(design):
        make = design
    elif hasattr(design, "replace"):
        make = design.replace
    else:
        raise TypeError("design: expected a structure (changed with replace) or a callable "
                        f"that builds one from the parameters, got {type(design).__name__}")
    if not isinstance(params, dict):
        raise TypeError(f"params: expected a dict of parameter name -> values, got "
                        f"{type(params).__name__}")
    return _run(make, quantity, params, coords, progress, workers)


# ---- the paper's figures --------------------------------------------------------------------

def paper_vas(ap: int = 5) -> USEA:
    """The knee u-SEA VAS of Fig. 5/6: attachment point ``ap``, k = 15 N/mm, q0 = -90 deg."""
    return presets.vas(ap=ap, k=FIG_K, q0=FIG_Q0)


def _knee_axis(points):
    if not isinstance(points, int) or points < 2:
        raise ValueError(f"points: expected an int >= 2, got {points!r}")
    return np.linspace(-90.0, 0.0, points) * DEG


def fig5(points: int = 91) -> dict:
    """Fig. 5: motor and joint torque of the VAS (AP5, k = 15 N/mm, q0 = -90 deg) over
    q in [-90, 0] deg and theta in [0, 90] deg, ``points`` values each (theta also at 66 deg,
    the black curve). Returns ``{"tau_motor": surface, "tau_joint": surface}``, axes (q, theta).
    """
    q = _knee_axis(points)
    theta = np.union1d(np.linspace(0.0, 90.0, points) * DEG, [FIG_THETA])
    return sample(paper_vas(5), ("tau_motor", "tau_joint"), q=q, theta=theta)


def fig6(points: int = 91) -> dict:
    """Fig. 6: motor torque, joint torque and lever length of the VAS against q in [-90, 0] deg
    at theta = 66 deg, for AP1..AP5. Returns ``{"tau_motor", "tau_joint", "lever"}``, each with
    axes (ap, q)."""
    return sweep(paper_vas, ("tau_motor", "tau_joint", "lever"), {"ap": np.arange(1, 6)},
                 progress=False, workers=1, q=_knee_axis(points), theta=FIG_THETA)


def to_csv(path, arrays) -> None:
    """Write labelled arrays with the same axes to ``path`` as CSV in long form: one column per
    axis, one per quantity, then ``slack`` (1 where the tendons are slack); in the paper's
    units, named in the header (``q [deg]``)."""
    arrays = list(arrays)
    first = arrays[0]
    for a in arrays[1:]:
        if a.names != first.names or not all(np.array_equal(x.values, y.values)
                                             for x, y in zip(a.axes, first.axes)):
            raise ValueError("arrays: every array must have the same axes")
    masks = [a.slack for a in arrays if a.slack is not None]
    if any(not np.array_equal(m, masks[0]) for m in masks[1:]):
        raise ValueError("arrays: the slack masks differ; write them to separate files")
    columns, header = [], []
    grids = np.meshgrid(*(a.values for a in first.axes), indexing="ij")
    for ax, g in zip(first.axes, grids):
        v, unit = paper_units(g, ax.unit) if ax.numeric else (g, "")
        columns.append(v.ravel())
        header.append(f"{ax.name} [{unit}]" if unit else ax.name)
    for a in arrays:
        v, unit = paper_units(a.values, a.unit)
        columns.append(v.ravel())
        header.append(f"{a.quantity} [{unit}]")
    if masks:
        columns.append(masks[0].ravel().astype(int))
        header.append("slack")
    with open(path, "w", encoding="utf-8") as f:
        f.write(",".join(header) + "\n")
        for row in zip(*columns):
            f.write(",".join(x if isinstance(x, str) else f"{x:.10g}" for x in row) + "\n")


# ---- any structure of any model --------------------------------------------------------------

#: The second input's values of a structure's family of curves (:func:`structure_curves`).
FAMILY = 5


def _model_structure(model, name, leg):
    """(structure object, leg index, leg name, slot) of the structure called ``name`` in the
    model file, on leg ``leg`` (a name of the file, or None: the first leg that declares it)."""
    from .structures import STRUCTURES
    info = model.names
    if info is None:
        raise ValueError("model: expected a model read from a file (biobiped.load_model)")
    legs = info["legs"]
    leg_names = [lg["name"] for lg in legs]
    if leg is not None and leg not in leg_names:
        raise ValueError(f"leg: {leg!r} is not a leg of {model.name}; its legs are "
                         f"{', '.join(leg_names)}")
    order = [leg_names.index(leg)] if leg is not None else range(len(legs))
    declared = sorted({n for lg in legs for n in lg["structures"] if n})
    for i in order:
        names = legs[i]["structures"]
        if name in names:
            slot = STRUCTURES[names.index(name)]
            obj = getattr(model.legs[i], slot)
            if obj is None:
                raise ValueError(f"structure: {name!r} is declared on leg {leg_names[i]} but "
                                 f"not attached in this model (variant)")
            return obj, i, leg_names[i], slot
    where = f"on leg {leg}" if leg is not None else f"in {model.name}"
    valid = sorted({n for n in legs[order[0]]["structures"] if n}) if leg is not None \
        else declared
    raise ValueError(f"structure: {name!r} is not a structure {where}; valid: "
                     f"{', '.join(valid)}")


def structure_curves(model, name, leg=None, points: int = 91) -> dict:
    """The characteristic curves of the structure called ``name`` in a model file
    (:func:`biobiped.load_model`; ``leg``: a leg's name, default the first leg declaring it).

    The first input (``q``, or ``q1`` for a biarticular one) spans its joint's limits in
    ``points`` values; the second (the motor angle ``theta`` of a u-SEA or b-SEA, ``q2`` of a
    biarticular structure) takes :data:`FAMILY` values over its own joint's limits, one curve
    each. Returns ``{"structure", "slot", "kind", "leg", "joints", "arrays"}``: arrays is a dict
    quantity -> :class:`LabelledArray` (``tau_joint``, ``tau_motor`` of a motor-driven one,
    ``force`` and ``lever`` of a tendon; a biarticular one's joint torques as ``tau_joint.1``
    and ``tau_joint.2`` for its proximal and distal joint)."""
    from .structures import JOINTS, KINDS, SPANS
    obj, i, leg_name, slot = _model_structure(model, name, leg)
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or \
            not 2 <= points <= 2001:
        raise ValueError(f"points: expected an int from 2 to 2001, got {points!r}")
    span = [JOINTS.index(j) for j in SPANS[slot]]
    lo, hi = np.asarray(model.limit_lo)[i], np.asarray(model.limit_hi)[i]
    first = np.linspace(lo[span[0]], hi[span[0]], int(points))
    kind = KINDS[slot]
    if kind == "biarticular":
        coords = dict(q1=first, q2=np.linspace(lo[span[1]], hi[span[1]], FAMILY))
        quantity = ("tau_joint", "force", "lever")
    elif kind == "passive":
        coords = dict(q=first)
        quantity = ("tau_joint", "force", "lever")
    else:
        coords = dict(q=first, theta=np.linspace(lo[span[0]], hi[span[0]], FAMILY))
        quantity = ("tau_joint", "tau_motor") + (("force", "lever") if kind == "usea" else ())
    res = sample(obj, quantity, **coords)
    arrays = {}
    for q, arr in res.items():
        if "joint" in arr.names and kind == "biarticular":
            if q == "tau_joint":
                for j in arr.axis("joint").values:
                    part = arr.sel(joint=str(j))
                    label = f"{part.label} at joint {SPANS[slot][int(j) - 1]}"
                    arrays[f"tau_joint.{j}"] = LabelledArray(
                        f"tau_joint.{j}", part.unit, label, part.axes, part.values,
                        slack=part.slack)
            continue                    # a biarticular lever per joint: the torques say it
        if q == "lever" and arr.ndim > len(coords):
            continue
        arrays[q] = arr
    if kind == "biarticular":
        arrays["force"] = res["force"]
    return {"structure": name, "slot": slot, "kind": kind, "leg": leg_name,
            "joints": list(SPANS[slot]), "arrays": arrays}

"""BioBiped1's structures and the paper's Table III experiments.

The numbers the paper leaves open (fixed points, pulley radius, directions of the attachment
bars, segment lengths) are chosen once, in the C library (``csrc/core/bb_preset.c``), and documented
with their source or reasoning in ``docs/parameters.md``. This module reads them from there:

>>> import biobiped
>>> from biobiped import presets
>>> vas = presets.vas(ap=5)                       # Table III's knee u-SEA, AP5
>>> leg = presets.leg(experiment=4)               # the leg of the 4th simulation
>>> p = presets.defaults()                        # every default, as a dict (SI units)
>>> p["r_m"] = 0.025                              # replace any of them ...
>>> vas25 = presets.vas(ap=5, preset=p)           # ... and build from the modified set

Every function accepts ``preset=`` (a full or partial dict in the format of
:func:`defaults`) and keyword overrides for the structure's own Table III values.
"""
from __future__ import annotations

import copy
import math

from . import _core
from .structures import _TYPES, DESCRIPTIONS, KINDS, Leg, Passive, STRUCTURES

__all__ = ["defaults", "AP_RADIUS", "EXPERIMENTS", *STRUCTURES, "structure", "leg", "TABLE3"]

_DEFAULTS = _core.preset_default()

#: Distance of the attachment points AP1..AP5 from the joint axis [m] (Fig. 3: 36.4 mm to
#: 66.5 mm; equal spacing assumed).
AP_RADIUS = tuple(_DEFAULTS["ap_radius"])

#: The paper's experiments (Table III): which structures each one attaches.
EXPERIMENTS = {n: tuple(_core.preset_leg(n)["enabled"]) for n in (1, 2, 3, 4)}

#: Table III as printed in the paper: experiment -> structure -> (stiffness [N/mm],
#: attachment number(s), rest angle(s) [deg]).
TABLE3 = {
    1: {"vas": (15, 5, -60), "sol": (8, 4, 3)},
    2: {"vas": (15, 5, -60), "pl": (8, 1, -60), "sol": (8, 4, 3), "ta": (3, 3, 3)},
    3: {"vas": (15, 5, -60), "pl": (8, 3, -60), "sol": (8, 4, 3), "ta": (3, 3, 3)},
    4: {"vas": (15, 5, -60), "pl": (8, 3, -60), "gas": (8, (1, 1), (-45, -10)),
        "sol": (8, 4, 3), "ta": (3, 3, 3)},
}


def defaults() -> dict:
    """A fresh copy of every BioBiped1 default (SI units; angles in rad).

    Keys: ``ap_radius`` (AP1..AP5 [m]), ``r_m`` (u-SEA pulley radius [m]), ``thigh_length``
    and ``shank_length`` [m], ``fixed`` (fixed points of vas, sol, pl, ta [m]), ``fixed_angle``
    (direction of the proximal bar of gas, rf, bf [rad]), ``attach_angle`` (direction of each
    tendon's distal bar [rad]), and each structure's default ``k`` [N/m; glil N m/rad], ``ap``
    and ``q0`` [rad], and ``glil_d`` [N m s/rad].
    """
    return copy.deepcopy(_DEFAULTS)


def structure(name: str, ap=None, k=None, q0=None, preset=None):
    """Build structure ``name`` (one of :data:`biobiped.STRUCTURES`) from the presets.

    ``ap`` is the attachment number 1..5 (a pair ``(proximal, distal)`` for gas, rf, bf),
    ``k`` the stiffness [N/m] (glil: [N m/rad]) and ``q0`` the rest angle [rad] (a pair for
    biarticular tendons); ``None`` takes the default.
    """
    if name not in STRUCTURES:
        raise ValueError(f"name: unknown structure {name!r}; choose from {', '.join(STRUCTURES)}")
    return _build(name, _core.preset_structure(name, ap, k, q0, preset))


def _build(name, params):
    """Structure ``name`` from its parameters dict of the C presets (a Passive takes no r_m)."""
    cls = _TYPES[name]
    if cls is Passive:
        params = {k: v for k, v in params.items() if k != "r_m"}
    return cls(**params)


def _table3_note(name):
    """Where Table III sets structure ``name``: its values, or that no run uses it."""
    uses = [row[name] for row in TABLE3.values() if name in row]
    if not uses:
        return "not used by Table III (our placeholder defaults, docs/parameters.md)"
    k, ap, q0 = max(uses, key=uses.count)   # the values most experiments use
    same = all(v == (k, ap, q0) for v in uses)
    aps = ", ".join(f"AP{a}" for a in (ap if isinstance(ap, tuple) else (ap,)))
    rest = ", ".join(f"{r:g}" for r in (q0 if isinstance(q0, tuple) else (q0,)))
    note = f"Table III: {k:g} N/mm, {aps}, rest {rest} deg"
    return note if same else note + " in most experiments (TABLE3 has each)"


def _make(name):
    """The builder function of structure ``name``: ``name(ap, k, q0, preset)``, or
    ``name(k, preset)`` for a b-SEA (it has no geometry)."""
    cls = _TYPES[name]
    if KINDS[name] == "bsea":
        def build(k=None, preset=None):
            return structure(name, k=k, preset=preset)
        note = f"{_DEFAULTS['k'][name]:g} N m/rad"
    else:
        def build(ap=None, k=None, q0=None, preset=None):
            return structure(name, ap, k, q0, preset)
        note = _table3_note(name)
    d = DESCRIPTIONS[name]
    build.__name__ = build.__qualname__ = name
    build.__doc__ = f"{d[0].upper()}{d[1:]}; {note}."
    build.__annotations__ = {"return": cls.__name__}
    return build


#: One builder per structure, made from the C table: glil(k=None, preset=None) and, for the
#: tendons, vas(ap=None, k=None, q0=None, preset=None) and so on.
for _name in STRUCTURES:
    globals()[_name] = _make(_name)
del _name


def leg(experiment: int = 0, preset=None) -> Leg:
    """The leg of experiment 1..4 of Table III, or with all eight structures (0).

    In experiments 1..4 the stiffness, attachment number and rest angle of every structure
    Table III lists are Table III's; the geometry (and everything else) comes from ``preset``.
    Experiment 0 takes every structure's ``k``, ``ap`` and ``q0`` from ``preset``. To change a
    structure of an experiment, edit the returned leg (``leg.vas = leg.vas.replace(k=...)``).
    """
    if not isinstance(experiment, int) or isinstance(experiment, bool):
        raise TypeError(f"experiment: expected an int 0..4, got {type(experiment).__name__}")
    d = _core.preset_leg(experiment, preset)
    return Leg(**{name: _build(name, d[name]) for name in d["enabled"]})


def deg(x):
    """Degrees to radians (a convenience for the paper's units)."""
    return math.radians(x)

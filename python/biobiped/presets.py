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
from .structures import _TYPES, BSEA, USEA, Passive, Biarticular, Leg, STRUCTURES

__all__ = ["defaults", "AP_RADIUS", "EXPERIMENTS", "glil", "vas", "sol", "pl", "ta", "gas",
           "rf", "bf", "structure", "leg", "TABLE3"]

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


def glil(k=None, preset=None) -> BSEA:
    """Hip b-SEA IL-GL: 280 N m/rad (Section V)."""
    return structure("glil", k=k, preset=preset)


def vas(ap=None, k=None, q0=None, preset=None) -> USEA:
    """Knee u-SEA VAS (extensor); Table III: 15 N/mm, AP5, rest -60 deg."""
    return structure("vas", ap, k, q0, preset)


def sol(ap=None, k=None, q0=None, preset=None) -> USEA:
    """Ankle u-SEA SOL (plantarflexor); Table III: 8 N/mm, AP4, rest 3 deg."""
    return structure("sol", ap, k, q0, preset)


def pl(ap=None, k=None, q0=None, preset=None) -> Passive:
    """Passive knee flexor PL; Table III: 8 N/mm, AP3 (AP1 in experiment 2), rest -60 deg."""
    return structure("pl", ap, k, q0, preset)


def ta(ap=None, k=None, q0=None, preset=None) -> Passive:
    """Passive ankle dorsiflexor TA; Table III: 3 N/mm, AP3, rest 3 deg."""
    return structure("ta", ap, k, q0, preset)


def gas(ap=None, k=None, q0=None, preset=None) -> Biarticular:
    """Biarticular GAS, knee (joint 1) to ankle (joint 2); Table III: 8 N/mm, AP (1, 1),
    rest (-45, -10) deg."""
    return structure("gas", ap, k, q0, preset)


def rf(ap=None, k=None, q0=None, preset=None) -> Biarticular:
    """Biarticular RF, hip (joint 1) to knee (joint 2); not used by Table III (our
    placeholder defaults, docs/parameters.md)."""
    return structure("rf", ap, k, q0, preset)


def bf(ap=None, k=None, q0=None, preset=None) -> Biarticular:
    """Biarticular BF, hip (joint 1) to knee (joint 2); not used by Table III (our
    placeholder defaults, docs/parameters.md)."""
    return structure("bf", ap, k, q0, preset)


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
